"""Walk-anywhere end to end: goal poses and velocity commands on the pendulum and the replay, the live panel."""

import math

import numpy as np
import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.core.command import TimedCommand, WalkCommand
from simreg_drake.core.gait import GaitState
from simreg_drake.experiments.walk_anywhere import (COMMAND_SEQUENCE, GOALS, goal_errors, min_sole_gap_m,
                                                    segment_means)
from simreg_drake.models.mighty_replay import mighty_walk_config, run_mighty_walk
from simreg_drake.models.pendulum import build_walking_diagram, run_walk
from simreg_drake.sim.run import simulate_walking
from simreg_drake.viz.recording import make_meshcat
from tests.helpers.meshcat_ws import click_button

CFG = WalkConfig().validate()


def _goal(x, y, yaw_deg=0.0) -> WalkCommand:
    return WalkCommand.goal(x, y, math.radians(yaw_deg))


def _assert_reached(result, cmd, position_m, yaw_deg):
    assert not result.fell, result.fall_reason
    assert result.gait(len(result.t) - 1).stage == 2.0  # settled
    pos, yaw = goal_errors(result, cmd.goal_pose)
    assert pos < position_m and yaw < yaw_deg
    assert result.max_zmp_outside_support() <= 1e-9
    assert min_sole_gap_m(result) > 0.0


@pytest.mark.parametrize("goal", GOALS, ids=lambda g: f"{g[0]:g},{g[1]:g},{g[2]:g}")
def test_pendulum_reaches_each_goal_and_stands(goal):
    """The pendulum walks to each of the five test goals, stops within 2 cm and 5 deg, ZMP inside, soles disjoint."""
    cmd = _goal(*goal)
    _assert_reached(run_walk(CFG, 16.0, walk_command=cmd), cmd, 0.02, 5.0)


@pytest.mark.slow
def test_replay_turns_to_a_goal_with_mighty_following():
    """The replay reaches (0.6, 0.4, 90 deg): the IK turns mighty's soles with the feet's yaws."""
    cmd = _goal(0.6, 0.4, 90.0)
    result = run_mighty_walk(mighty_walk_config(), 18.0, walk_command=cmd, record=False)
    _assert_reached(result, cmd, 0.02, 5.0)
    assert np.max(result.foot_error) < 0.01 and np.max(result.com_error) < 0.005
    final = result.gait(len(result.t) - 1)
    assert final.left_yaw == pytest.approx(math.pi / 2, abs=math.radians(2))


def test_command_sequence_segment_means_follow_the_command():
    """Forward, turning, leftward and stop on the pendulum: each segment's mean within 10 %, at rest at the end."""
    result = run_walk(CFG, 13.0, walk_command=COMMAND_SEQUENCE)
    assert not result.fell
    forward = segment_means(result, 0.0, 3.0)
    turning = segment_means(result, 3.0, 6.0)
    leftward = segment_means(result, 6.0, 9.0)
    assert forward["forward_mps"] == pytest.approx(0.2, rel=0.1)
    assert turning["yaw_rate_degps"] == pytest.approx(30.0, rel=0.1)
    assert leftward["leftward_mps"] == pytest.approx(0.05, rel=0.1)
    assert math.hypot(*result.com_state[-1][2:4]) < 1e-3
    assert result.gait(len(result.t) - 1).stage == 2.0
    assert min_sole_gap_m(result) > 0.0
    logged = result.walk_command
    assert logged is not None and logged[-1][1] == 0.0 and logged[int(4.0 / CFG.control_period_s)][3] > 0.0


def test_velocity_command_turns_the_feet_without_crossing():
    """Turning in place at 30 deg/s: the soles yaw step by step, never overlapping, and the walk keeps its place."""
    result = run_walk(CFG, 6.0, walk_command=(TimedCommand(0.0, WalkCommand.velocity(0.0, 0.0, math.radians(30))),))
    assert not result.fell
    final = result.gait(len(result.t) - 1)
    assert final.left_yaw > math.radians(90) and final.right_yaw > math.radians(90)
    assert min_sole_gap_m(result, every=1) > 0.0
    assert np.max(np.hypot(result.com_state[:, 0], result.com_state[:, 1])) < 0.05


def test_paper_walk_has_no_command_and_keeps_yaw_zero():
    """Without a command the Diagram is the paper's (no walk_command system) and every yaw stays 0."""
    walking = build_walking_diagram(CFG)
    assert not walking.has_system("walk_command")
    result = simulate_walking(walking, 3.0)[0]
    rows = [GaitState(*r) for r in result.gait_state.tolist()]
    assert all(g.commanded == 0.0 and g.left_yaw == 0.0 and g.right_yaw == 0.0 for g in rows)
    assert result.walk_command is None and result.foot_yaws is None


def test_exported_walk_command_port_drives_the_walk():
    """With walk_anywhere.enabled the Diagram exports walk_command; a goal fixed on it walks there."""
    import dataclasses
    cfg = dataclasses.replace(CFG, walk_anywhere=dataclasses.replace(CFG.walk_anywhere, enabled=True))
    walking = build_walking_diagram(cfg)
    port = walking.diagram.GetInputPort("walk_command")
    cmd = _goal(0.5, 0.0)

    def setup(context):
        port.FixValue(context, list(cmd))

    result = simulate_walking(walking, 10.0, setup=setup)[0]
    _assert_reached(result, cmd, 0.02, 5.0)


def _panel_walk(meshcat, vx_mps: float, push_left: bool):
    walking = build_walking_diagram(CFG, meshcat, interactive=True)
    panel = walking.system("walk_command_source")
    try:
        meshcat.SetSliderValue(panel.labels["vx"], vx_mps)
        if push_left:
            click_button(meshcat, panel.labels["push_left"])
        result, context, _ = simulate_walking(walking, 3.0)
        return result, panel.pushes(walking.diagram.GetSubsystemContext(panel, context))
    finally:
        panel.delete()


def test_live_panel_drives_the_walk_forward_and_pushes_it():
    """The panel's vx slider walks the pendulum forward; its 'push left' button adds 1 N s toward +y."""
    meshcat = make_meshcat()
    plain, none = _panel_walk(meshcat, 0.2, False)
    pushed, (push,) = _panel_walk(meshcat, 0.2, True)
    assert none == () and not plain.fell and not pushed.fell
    touchdowns = [e for e in plain.events if e["event"] == "touchdown"]
    assert len(touchdowns) >= 3 and touchdowns[-1]["x"] > 0.2
    assert plain.com_state[-1][0] > 0.3
    # The push: 1 N s toward +y (the heading is +x) from the panel's first poll; the COM is sped up to +y.
    assert (push.fx_n * push.duration_s, push.fy_n * push.duration_s) == pytest.approx((0.0, 1.0))
    i = int((push.t_s + push.duration_s) / CFG.control_period_s)
    assert pushed.com_state[i][3] - plain.com_state[i][3] > 0.05


@pytest.mark.slow
def test_full_body_turns_to_a_goal_in_contact():
    """mighty in full dynamics walks to (0.3, 0.3, 90 deg) and stands, within 3 cm and 8 deg, soles disjoint."""
    from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config, run_mighty_dynamic_walk
    cmd = _goal(0.3, 0.3, 90.0)
    result = run_mighty_dynamic_walk(mighty_dynamic_walk_config(), 12.0, walk_command=cmd, record=False)
    _assert_reached(result, cmd, 0.03, 8.0)
    final = result.gait(len(result.t) - 1)
    assert final.right_yaw == pytest.approx(math.pi / 2, abs=math.radians(8))


@pytest.mark.slow
def test_replay_command_sequence_segment_means_follow_the_command():
    """The command sequence on the replay: each segment's mean within 10 % of its command, at rest at the end."""
    result = run_mighty_walk(mighty_walk_config(), 13.0, walk_command=COMMAND_SEQUENCE, record=False)
    assert not result.fell
    assert segment_means(result, 0.0, 3.0)["forward_mps"] == pytest.approx(0.2, rel=0.1)
    assert segment_means(result, 3.0, 6.0)["yaw_rate_degps"] == pytest.approx(30.0, rel=0.1)
    assert segment_means(result, 6.0, 9.0)["leftward_mps"] == pytest.approx(0.05, rel=0.1)
    assert math.hypot(*result.com_state[-1][2:4]) < 1e-3 and min_sole_gap_m(result) > 0.0
