"""simreg_drake.models.mighty_replay: the preset, mighty's reach, and the replay Diagram (Fig. 13)."""

import numpy as np
import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.core.push import Push
from simreg_drake.errors import ConfigError
from simreg_drake.models.controller import LOGGED_PORTS
from simreg_drake.models.mighty_replay import (IK_LOGGED_PORTS, IK_RESIDUAL_LOGGED_PORTS, build_mighty_replay_diagram,
                                               mighty_stride_limit_m, mighty_walk_config, run_mighty_walk,
                                               validate_mighty_config, visualizer_params, walk_length_m)
from simreg_drake.plants import mighty
from simreg_drake.viz.recording import ROBOT_OPACITY, make_meshcat

CFG = mighty_walk_config()
REPLAY_SYSTEMS = {"plant", "simulated_regulator", "zmp_saturator", "gait_transition", "foot_planner",
                  "foot_target_hold", "foot_filter", "swing_foot", "ip_observer", "ik_observer", "mighty_to_pose",
                  "scene_graph"}


def test_preset_is_the_paper_on_mightys_feet():
    """mighty_walk_config: the paper's controller with mighty's sole and ankles, stride 0.1 m, COM 0.26 m."""
    assert CFG.sole == (mighty.SOLE_TOE_M, mighty.SOLE_HEEL_M, mighty.SOLE_HALF_WIDTH_M)
    assert (CFG.foot_y_m, CFG.stride_m, CFG.com_height_m, CFG.max_foot_lag_m) == (mighty.ANKLE_Y_M, 0.1, 0.26, 0.08)
    assert (CFG.poles_x, CFG.poles_y, CFG.r) == (WalkConfig().poles_x, WalkConfig().poles_y, WalkConfig().r)
    assert CFG.inner_boundary_offset_m == 2.0 * mighty.SOLE_HALF_WIDTH_M


def test_stride_limit_from_the_model():
    """The stride limit is the rear leg's reach behind the COM: ~0.1 m, longer with lower hips."""
    limit = mighty_stride_limit_m(CFG)
    assert 0.09 < limit < 0.15  # the hip's -30 deg extension limit keeps the rear sole within ~0.1 m
    assert mighty_stride_limit_m(CFG.with_overrides(com_height_m=0.25)) > limit
    assert validate_mighty_config(CFG) is CFG  # the preset's own stride is reachable
    with pytest.raises(ConfigError, match="^stride_m"):
        validate_mighty_config(CFG.with_overrides(stride_m=limit + 0.01))


def test_unreachable_stride_is_refused_naming_the_limit():
    """The message names stride_m and gives the limit in metres; a COM too high to stand names com_height_m."""
    limit = mighty_stride_limit_m(CFG)
    with pytest.raises(ConfigError, match=r"^stride_m: .*0\.\d+ m") as info:
        validate_mighty_config(CFG.with_overrides(stride_m=0.3))
    assert f"{limit:.3f}" in str(info.value)
    with pytest.raises(ConfigError, match="^com_height_m"):
        validate_mighty_config(WalkConfig(com_height_m=0.35, stride_m=0.1, sole_side_m=0.036, foot_y_m=0.042))


def test_replay_diagram_systems_and_loggers():
    """The walk plus IK, pose and scene graph; walk and IK loggers; no visualizer without a Meshcat."""
    walking = build_mighty_replay_diagram(CFG)
    names = {s.get_name() for s in walking.diagram.GetSystems()}
    assert REPLAY_SYSTEMS <= names and "meshcat_visualizer" not in names and "markers" not in names
    assert set(walking.loggers) == {n for n, _, _ in LOGGED_PORTS + IK_LOGGED_PORTS}
    assert IK_LOGGED_PORTS[1:] == IK_RESIDUAL_LOGGED_PORTS
    assert walking.plant.num_positions() == 27
    assert walking.visualizer is None and walking.markers is None and walking.meshcat is None
    q = walking.system("ik_observer").initial_positions()
    ctx = walking.mighty_context(q)
    np.testing.assert_array_equal(walking.plant.GetPositions(ctx), q)


def test_replay_diagram_with_a_meshcat_draws_the_robot_and_the_markers():
    """With a Meshcat: meshcat_visualizer and markers are added and the markers are in the scene."""
    meshcat = make_meshcat()
    walking = build_mighty_replay_diagram(CFG, meshcat, with_loggers=False)
    names = {s.get_name() for s in walking.diagram.GetSystems()}
    assert {"meshcat_visualizer", "markers"} <= names and walking.loggers == {}
    assert meshcat.HasPath(walking.markers.paths["reference_com"])


def test_refuses_a_stride_mighty_cannot_reach():
    """Building or running the replay at a stride beyond the legs' reach is refused naming stride_m."""
    with pytest.raises(ConfigError, match="^stride_m"):
        build_mighty_replay_diagram(CFG.with_overrides(stride_m=0.3))
    with pytest.raises(ConfigError, match="^stride_m"):
        run_mighty_walk(CFG.with_overrides(stride_m=0.3), 0.1)
    build_mighty_replay_diagram(CFG.with_overrides(stride_m=0.3), validate=False)  # when asked not to check


def test_a_kinematic_replay_takes_no_push_and_only_simreg():
    """run_mighty_walk refuses pushes (naming --push) and the baseline (naming --controller)."""
    with pytest.raises(ConfigError, match="^--push"):
        run_mighty_walk(CFG, 0.1, pushes=(Push(0.05, 1.0, 0.0, 0.01),))
    with pytest.raises(ConfigError, match="^--controller"):
        run_mighty_walk(CFG, 0.1, controller="zmp-preview")


def test_walk_length_and_visualizer_params():
    """walk_length_m is the steps at the stride plus a sole; the visualizer's robot starts translucent."""
    assert walk_length_m(CFG) == pytest.approx(CFG.steps * CFG.stride_m + 0.1)
    p = visualizer_params()
    assert p.enable_alpha_slider and p.initial_alpha_slider_value == ROBOT_OPACITY
