"""simreg_drake.models.mighty_dynamic: the full-body preset and mighty's full-dynamics Diagram."""

import dataclasses

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake.blocks.ik_observer import IkObserver
from simreg_drake.config import WalkConfig
from simreg_drake.errors import ConfigError
from simreg_drake.models.controller import LOGGED_PORTS
from simreg_drake.models.mighty_dynamic import (FULL_BODY_LOGGED_PORTS, build_mighty_dynamic_diagram,
                                                mighty_dynamic_walk_config)
from simreg_drake.models.mighty_replay import IK_RESIDUAL_LOGGED_PORTS, mighty_walk_config

EXTRAS = {"feedforward", "stance_feedback", "foot_force_control", "observer_zmp"}


@pytest.fixture(scope="module")
def dynamic():
    """The full-body Diagram of the preset (every beyond-the-paper piece on), with its loggers."""
    return build_mighty_dynamic_diagram(mighty_dynamic_walk_config())


@pytest.fixture(scope="module")
def plain():
    """The full-body Diagram of the replay's preset (the paper's controller alone), without loggers."""
    return build_mighty_dynamic_diagram(mighty_walk_config(), with_loggers=False)


def _names(walking):
    return {s.get_name() for s in walking.diagram.GetSystems()}


def test_preset_switches_on_the_full_body_pieces():
    """The full-body preset: 20 steps of 0.07 m, smaller soles, box swing, every extension on."""
    c = mighty_dynamic_walk_config()
    base = mighty_walk_config()
    assert (c.steps, c.stride_m, c.swing_profile, c.land_on_circle) == (20, 0.07, "box", False)
    assert c.sole_toe_m < base.sole_toe_m and c.sole_side_m < base.sole_side_m
    assert c.foot_max_speed_mps > 0 and c.foot_max_accel_mps2 > 0 and c.observer_bandwidth_radps == 1.5
    fb = c.full_body
    assert fb.feedforward and fb.momentum_compensation and fb.stance_feedback
    assert fb.contact_touchdown_theta == 0.8 and fb.force_difference_gain_m_per_ns > 0
    assert (c.poles_x, c.poles_y, c.r) == (WalkConfig().poles_x, WalkConfig().poles_y, WalkConfig().r)


def test_diagram_systems_follow_the_config(dynamic, plain):
    """The plant, sensors, controller, IK and servo targets always; the beyond-the-paper blocks only when set."""
    always = {"plant", "scene_graph", "com_estimator", "contact_zmp", "push_force", "simulated_regulator",
              "zmp_saturator", "gait_transition", "foot_planner", "swing_foot", "ip_observer", "ik_observer",
              "joint_targets", "joint_state_targets"}
    assert always | EXTRAS <= _names(dynamic)
    assert always <= _names(plain) and not (EXTRAS & _names(plain))
    assert dynamic.controller == "simreg" and dynamic.com_source == "com_estimator"
    assert dynamic.plant.num_positions() == 27 and 0.2 < dynamic.standing_torso_height_m < 0.35


def test_loggers(dynamic, plain):
    """The walk's, the sensors', the IK's, the plant state and net actuation loggers; none when asked."""
    expected = {n for n, _, _ in LOGGED_PORTS + FULL_BODY_LOGGED_PORTS + IK_RESIDUAL_LOGGED_PORTS}
    assert set(dynamic.loggers) == expected | {"plant_state", "net_actuation"}
    assert plain.loggers == {}


def test_initialize_stands_the_plant_in_the_iks_pose(dynamic):
    """initialize puts the plant in the IK's standing pose with the servo targets on it."""
    ctx = dynamic.diagram.CreateDefaultContext()
    dynamic.initialize(ctx)
    q = dynamic.plant.GetPositions(dynamic.plant.GetMyContextFromRoot(ctx))
    np.testing.assert_array_equal(q, dynamic.initial_positions)
    interp = dynamic.system("joint_state_targets")
    target = interp.get_output_port().Eval(interp.GetMyContextFromRoot(ctx))
    np.testing.assert_allclose(target[:20], dynamic.system("joint_targets").D() @ q)
    np.testing.assert_allclose(target[20:], 0.0)


def test_com_estimator_matches_mighty_plant_in_motion(plain):
    """On mighty's full-body plant, in motion, ComEstimator = CalcCenterOfMass{Position,TranslationalVelocity}."""
    sim = Simulator(plain.diagram)
    plain.initialize(sim.get_mutable_context())
    plant, est = plain.plant, plain.system("com_estimator")
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    plant.SetVelocities(pc, np.random.default_rng(4).normal(0.0, 0.3, plant.num_velocities()))
    ec = est.GetMyContextFromRoot(sim.get_context())
    p = plant.CalcCenterOfMassPositionInWorld(pc, [plain.model_instance])
    v = plant.CalcCenterOfMassTranslationalVelocityInWorld(pc, [plain.model_instance])
    assert np.allclose(est.com_position_output.Eval(ec), p)
    assert np.allclose(est.com_state_output.Eval(ec), [p[0], p[1], v[0], v[1]])
    assert p[2] == pytest.approx(mighty_walk_config().com_height_m, abs=1e-4)


def test_diagram_solves_the_ik_once_a_tick(monkeypatch):
    """The plant and the controller update from the same state, so the IK's solution is computed once a tick."""
    solves = []
    original = IkObserver._calc_solution

    def counting(self, context, value):
        solves.append(context.get_time())
        original(self, context, value)
    monkeypatch.setattr(IkObserver, "_calc_solution", counting)  # before the cache binds it
    walking = build_mighty_dynamic_diagram(mighty_dynamic_walk_config())
    simulator = Simulator(walking.diagram)
    walking.initialize(simulator.get_mutable_context())
    simulator.Initialize()
    solves.clear()
    ticks = 50
    simulator.AdvanceTo(ticks * walking.config.control_period_s)
    assert len(solves) == ticks


def test_refusals():
    """The baseline needs a schedule and horizon; another controller, or a stride beyond reach, is refused."""
    c = mighty_dynamic_walk_config()
    with pytest.raises(ConfigError, match="^controller zmp-preview"):
        build_mighty_dynamic_diagram(c, controller="zmp-preview")
    with pytest.raises(ConfigError, match="^controller"):
        build_mighty_dynamic_diagram(c, controller="lqr")
    with pytest.raises(ConfigError, match="^stride_m"):
        build_mighty_dynamic_diagram(dataclasses.replace(c, stride_m=0.3))


@pytest.mark.parametrize("sensors", [False, True])
def test_foot_damping_drives_the_iks_sole_orientation(sensors):
    """With full_body.foot_damping_nms_per_rad the damping feeds the IK's sole pitch and roll, from the feet's
    exact wrenches (a sensor of its own) or, with the sensors, from their measured (delayed, noisy) ones."""
    c = mighty_dynamic_walk_config()
    c = dataclasses.replace(c, full_body=dataclasses.replace(c.full_body, foot_damping_nms_per_rad=10.0,
                                                             sensors=sensors, sensor_latency_s=0.002 if sensors else 0.0)).validate()
    walking = build_mighty_dynamic_diagram(c, with_loggers=False)
    damping, ik = walking.system("foot_damping"), walking.system("ik_observer")
    ctx = walking.diagram.CreateDefaultContext()
    walking.initialize(ctx)
    ik_ctx = ik.GetMyContextFromRoot(ctx)
    assert ik.sole_roll_input.HasValue(ik_ctx) and ik.sole_pitch_input.HasValue(ik_ctx)
    np.testing.assert_array_equal(ik.sole_roll_input.Eval(ik_ctx), [0.0, 0.0])
    source = walking.diagram.connection_map()[(damping, damping.foot_wrenches_input.get_index())][0]
    assert source.get_name() == ("wrench_latency" if sensors else "foot_wrench_sensor")
