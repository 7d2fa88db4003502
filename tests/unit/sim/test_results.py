"""simreg_drake.sim.results: WalkResult, ReplayResult and FullBodyResult and their summaries."""

import math

import numpy as np
import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.core.command import WalkCommand
from simreg_drake.core.gait import DOUBLE, LEFT, RIGHT, SINGLE, WALKING, GaitState
from simreg_drake.core.heading import Pose2
from simreg_drake.core.push import Push
from simreg_drake.sim.results import FullBodyResult, ReplayResult, WalkResult

CFG = WalkConfig().validate()
FY = CFG.foot_y_m
SUMMARY_KEYS = {"steps", "steps_commanded", "recovery_steps", "adaptive_stepping", "stride_m", "reading", "fell",
                "fall_reason", "fall_time_s", "partial",
                "final_com_speed", "final_com", "final_feet_midpoint", "max_zmp_outside_support",
                "first_liftoff_time", "first_touchdown_time", "sim_time", "wall_time", "controller", "pushes",
                "goal", "goal_position_error_m", "goal_yaw_error_deg"}


def synthetic(n=4, **extra):
    """A 4-sample result: double support, then the right foot swinging half-way, then landing at 0.3 m."""
    standing = GaitState(phase=DOUBLE, pivot=float(LEFT), left_x=0.0, left_y=FY, right_x=0.0, right_y=-FY,
                         kick0_x=0.0, kick0_y=0.0, radius=0.0, steps_done=0.0, stage=WALKING, ref_x=0.27, ref_y=FY)
    swinging = standing._replace(phase=SINGLE, kick0_y=-FY, radius=0.3)
    landed = swinging._replace(phase=DOUBLE, pivot=float(RIGHT), right_x=0.3, steps_done=1.0, ref_x=0.57, ref_y=-FY)
    g = [standing, swinging, swinging, landed]
    feet = np.array([[0, FY, 0, 0, -FY, 0], [0, FY, 0, 0.15, -FY, 0.01], [0, FY, 0, 0.3, -FY, 0],
                     [0, FY, 0, 0.3, -FY, 0]], float)
    support = np.array([list(x.support()) for x in g])
    base = dict(config=CFG, t=np.array([0.0, 0.1, 0.2, 0.3]), reference_com=np.zeros((n, 2)),
                com_state=np.array([[0, 0, 0, 0], [0.05, 0, 0.3, 0], [0.1, 0, 0.3, 0], [0.15, 0.0, 0.03, 0.04]]),
                simulated_zmp=np.zeros((n, 2)),
                desired_zmp=np.array([[0.0, 0.0], [0.0, FY], [0.0, FY + CFG.sole_side_m + 0.002], [0.1, 0.0]]),
                foot_targets=np.zeros((n, 4)), foot_positions=feet, gait_state=np.array([list(x) for x in g]),
                support=support, sim_time=0.3, wall_time=0.05, fell=False,
                events=[{"t": 0.1, "event": "liftoff", "foot": "right", "x": 0.0, "y": -FY},
                        {"t": 0.3, "event": "touchdown", "foot": "right", "x": 0.3, "y": -FY}])
    return base


def test_gait_rows_labels_and_swing_progress():
    """gait(i) reads a row as GaitState; support labels name the grounded soles; theta is eq. (10) in the swing."""
    r = WalkResult(**synthetic())
    assert r.gait(3).steps_done == 1.0 and r.gait(-1).pivot_foot == 1
    assert r.support_labels() == ["double", "left", "left", "double"]
    np.testing.assert_allclose(r.swing_progress(), [0.0, 0.5, 1.0, 0.0])


def test_max_zmp_outside_support():
    """The desired ZMP's largest distance outside the grounded soles' hull (2 mm here, beside the left sole)."""
    assert WalkResult(**synthetic()).max_zmp_outside_support() == pytest.approx(0.002, abs=1e-12)


def test_summary_keys_and_values():
    """summary(): its keys; steps from the gait state; the first events' times; no fall: reason '' and time None."""
    r = WalkResult(**synthetic(), pushes=(Push(0.2, 1.0, 0.0, 0.1),))
    s = r.summary()
    assert set(s) == SUMMARY_KEYS
    assert (s["steps"], s["steps_commanded"], s["stride_m"], s["reading"]) == (1, 6, 0.3, "modified")
    assert (s["recovery_steps"], s["adaptive_stepping"]) == (0, CFG.adapts_steps) == (0, True)
    assert (s["fell"], s["fall_reason"], s["fall_time_s"], s["partial"]) == (False, "", None, False)
    assert (s["first_liftoff_time"], s["first_touchdown_time"]) == (0.1, 0.3)
    assert s["final_com_speed"] == pytest.approx(0.05) and s["final_com"] == [0.15, 0.0]
    assert s["final_feet_midpoint"] == pytest.approx([0.15, 0.0])
    assert (s["controller"], s["pushes"]) == ("simreg", [[0.2, 1.0, 0.0, 0.1]])
    fallen = WalkResult(**{**synthetic(), "fell": True}, fall_reason="why", fall_time_s=0.25).summary()
    assert (fallen["fell"], fallen["fall_reason"], fallen["fall_time_s"]) == (True, "why", 0.25)
    # recovery_steps from the last gait row; adaptive_stepping whether it acted (not under the literal reading).
    base = synthetic()
    rows = base["gait_state"].copy()
    rows[-1] = list(GaitState(*rows[-1].tolist())._replace(recovery_steps=2.0))
    literal = WalkConfig(reading="literal").validate()
    recovered = WalkResult(**{**base, "gait_state": rows, "config": literal}).summary()
    assert (recovered["recovery_steps"], recovered["adaptive_stepping"], recovered["steps"]) == (2, False, 1)


def test_extending_keeps_every_field_of_the_base():
    """extending(base, **extra) makes a subclass result with the base's fields and the model's own."""
    base = WalkResult(**synthetic(), fall_reason="x", controller="zmp-preview")
    r = ReplayResult.extending(base, com_error=np.array([0.0, 1e-4, 2e-3, 0.0]), foot_error=np.zeros(4))
    assert isinstance(r, ReplayResult) and r.events == base.events and r.controller == "zmp-preview"
    np.testing.assert_array_equal(r.com_state, base.com_state)
    assert r.fall_reason == "x" and r.max_com_error_m == 2e-3 and r.max_foot_error_m == 0.0


def test_replay_summary_adds_the_iks_figures():
    """ReplayResult: time beyond the IK's tolerance, joint range and margin extremes with their joints."""
    r = ReplayResult(**synthetic(), com_error=np.array([0.0, 2e-3, 2e-3, 0.0]), foot_error=np.zeros(4),
                     joint_names=("a", "b"), joint_range_fraction=np.array([0.2, 0.6]),
                     joint_limit_margin_rad=np.array([0.05, 0.3]))
    assert r.unreachable_time_s() == pytest.approx(0.2)
    s = r.summary()
    assert SUMMARY_KEYS < set(s)
    assert (s["ik_max_com_error_m"], s["ik_unreachable_time_s"]) == (2e-3, pytest.approx(0.2))
    assert (s["ik_max_joint_range_fraction"], s["ik_max_joint_range_fraction_joint"]) == (0.6, "b")
    assert (s["ik_min_joint_limit_margin_rad"], s["ik_min_joint_limit_margin_joint"]) == (0.05, "a")
    empty = ReplayResult(**synthetic()).summary()
    assert empty["ik_max_joint_range_fraction_joint"] is None and empty["ik_max_com_error_m"] == 0.0


def test_full_body_result_columns_and_zmp_error():
    """FullBodyResult adds the measured ZMP and heights to trajectory.csv; the ZMP error skips unloaded samples."""
    measured = np.array([[0.0, 0.003], [np.nan, np.nan], [0.0, FY], [0.1, -0.004]])
    r = FullBodyResult(**synthetic(), measured_zmp=measured, com_position=np.tile([0.0, 0.0, 0.26], (4, 1)),
                       torso_z=np.full(4, 0.3), torque_fraction=np.full((4, 20), 0.5), desired_com=np.zeros((4, 2)),
                       standing_torso_height_m=0.31, landing_errors_m=[0.001, 0.002])
    assert r.extra_trajectory_columns() == ("zmp_meas_x", "zmp_meas_y", "com_z", "pelvis_z")
    assert r.extra_trajectory_values(1)[0:2] == [pytest.approx(np.nan, nan_ok=True)] * 2
    assert r.extra_trajectory_values(3) == [0.1, -0.004, 0.26, 0.3]
    rms, worst = r.zmp_error_stats()
    errors = [0.003, CFG.sole_side_m + 0.002, 0.004]  # rows 0, 2, 3 (row 1 has no load)
    assert worst == pytest.approx(max(errors)) and rms == pytest.approx(math.sqrt(np.mean(np.square(errors))))
    s = r.summary()
    assert s["model"] == "mighty-dynamic" and s["max_torque_fraction"] == 0.5
    assert s["max_landing_error_m"] == 0.002 and s["min_torso_height_fraction"] == pytest.approx(0.3 / 0.31)
    unloaded = FullBodyResult(**synthetic(), measured_zmp=np.full((4, 2), np.nan))
    assert all(math.isnan(v) for v in unloaded.zmp_error_stats())


def test_full_body_torso_height_is_above_the_ground_plane():
    """On a slope the lowest torso fraction is of its height above the plane, pelvis_z stays the world z."""
    r = FullBodyResult(**synthetic(), measured_zmp=np.zeros((4, 2)), com_position=np.zeros((4, 3)),
                       torso_z=np.array([0.31, 0.28, 0.25, 0.22]), torso_height_m=np.array([0.31, 0.30, 0.305, 0.3]),
                       torque_fraction=np.zeros((4, 20)), desired_com=np.zeros((4, 2)), standing_torso_height_m=0.31)
    assert r.summary()["min_torso_height_fraction"] == pytest.approx(0.3 / 0.31)
    assert r.extra_trajectory_values(3)[3] == 0.22


def _turned(left_yaw, right_yaw, **extra):
    """The synthetic result with the last gait row's soles turned to ``left_yaw`` and ``right_yaw`` (rad)."""
    base = synthetic()
    rows = base["gait_state"].copy()
    full = [list(GaitState(*row.tolist())) for row in rows]
    full[-1] = list(GaitState(*full[-1])._replace(left_yaw=left_yaw, right_yaw=right_yaw, commanded=1.0))
    return WalkResult(**{**base, "gait_state": np.array(full)}, **extra)


def test_summary_goal_fields_are_null_without_a_goal():
    """No goal (the paper's walk): goal, goal_position_error_m and goal_yaw_error_deg are None."""
    s = WalkResult(**synthetic()).summary()
    assert (s["goal"], s["goal_position_error_m"], s["goal_yaw_error_deg"]) == (None, None, None)


def test_summary_goal_errors_from_the_final_com_and_feet_heading():
    """With a goal: [x, y, yaw_deg], the final COM's distance to it and |feet heading - goal yaw| in degrees."""
    r = _turned(1.5, 1.7, goal=Pose2(0.2, 0.1, math.pi / 2))
    s = r.summary()
    assert s["goal"] == pytest.approx([0.2, 0.1, 90.0])
    assert s["goal_position_error_m"] == pytest.approx(math.hypot(0.15 - 0.2, 0.0 - 0.1))
    assert s["goal_yaw_error_deg"] == pytest.approx(math.degrees(1.6 - math.pi / 2))
    # Wrapped across +-180 deg; a goal as (x, y, yaw) or a goal WalkCommand reads the same.
    across = _turned(3.13, 3.13, goal=(0.15, 0.0, math.radians(-179.0))).summary()
    assert across["goal_position_error_m"] == pytest.approx(0.0, abs=1e-12)
    assert across["goal_yaw_error_deg"] == pytest.approx(360.0 - 179.0 - math.degrees(3.13))
    command = _turned(0.0, 0.0, goal=WalkCommand.goal(0.15, 0.0, 0.0)).summary()
    assert command["goal"] == [0.15, 0.0, 0.0] and command["goal_yaw_error_deg"] == 0.0
    assert _turned(0.0, 0.0, goal=(1.0, 2.0)).summary()["goal"] == [1.0, 2.0, 0.0]


def test_walk_anywhere_values_are_zero_for_the_paper():
    """ref_yaw, the feet's yaws and the commanded velocity are all 0 without yaws or command logs (old rows too)."""
    r = WalkResult(**synthetic())
    assert (r.walk_command, r.foot_yaws, r.goal) == (None, None, None)
    np.testing.assert_array_equal(r.walk_anywhere_values(), np.zeros((4, 6)))
    old = WalkResult(**{**synthetic(), "gait_state": synthetic()["gait_state"][:, :13]})  # rows before the yaws
    np.testing.assert_array_equal(old.walk_anywhere_values(), np.zeros((4, 6)))


def test_walk_anywhere_values_read_the_gait_state_and_the_logs():
    """ref_yaw is the pivot's yaw; the feet's yaws come from foot_yaws when logged, the velocity from walk_command."""
    r = _turned(0.3, -0.2)
    v = r.walk_anywhere_values()
    assert v[-1].tolist() == [-0.2, 0.3, -0.2, 0.0, 0.0, 0.0]  # the last row pivots on the right foot
    yaws = np.array([[0.0, 0.0], [0.0, 0.1], [0.0, 0.2], [0.05, 0.25]])
    cmd = np.array([list(WalkCommand.velocity(0.2, -0.05, 0.5))] * 4)
    r.add_walk_anywhere_logs({"foot_yaws": yaws, "walk_command": cmd, "gait_state": None})
    v = r.walk_anywhere_values()
    np.testing.assert_array_equal(v[:, 1:3], yaws)
    np.testing.assert_array_equal(v[:, 3:6], np.tile([0.2, -0.05, 0.5], (4, 1)))
    assert v[-1, 0] == -0.2
    extended = ReplayResult.extending(r)
    np.testing.assert_array_equal(extended.foot_yaws, yaws)
    r.add_walk_anywhere_logs({})  # absent logs leave the result as it is
    np.testing.assert_array_equal(r.walk_command, cmd)
