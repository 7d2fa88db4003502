"""The IK's compiled solve (simreg_drake.core.rate_resolver) on mighty, checked with Drake's own kinematics."""

import math
import warnings

import numpy as np
import pytest

from simreg_drake.core.heading import mean_angle
from simreg_drake.core.rate_resolver import ik_solve, ik_tick, target_yaws, warm_start, wrap_yaw
from simreg_drake.models.mighty_replay import ik_observer_for, mighty_walk_config
from simreg_drake.plants import mighty


@pytest.fixture(scope="module")
def ik():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ik_observer_for(mighty_walk_config())


def _feet(dx=0.0, dz=0.0):
    return np.array([dx, 0.042, dz, 0.0, -0.042, 0.0])


NO_YAWS = np.zeros(3)
NO_PITCH = np.zeros(3)
"""The paper's orientation targets: the identity (yaw 0) for both soles and the torso."""


def test_reachable_target_converges(ik):
    """A sole 3 cm ahead and 1 cm up, the COM 1 cm forward: below 1 um in Drake's forward kinematics."""
    q0 = ik.initial_positions()
    com = np.array([0.01, 0.0, 0.26])
    feet = _feet(0.03, 0.01)
    tree, tasks = ik._tree, ik._tasks._replace(max_iterations=20)
    out = ik_solve(tree, tasks, q0, com, feet, False, True, NO_YAWS, NO_PITCH, NO_PITCH)
    q = out[:tree.nq]
    assert max(out[tree.nq:tree.nq + 2]) < 1e-6
    c, left, right = ik.forward_kinematics(q)
    assert np.linalg.norm(c - com) < 1e-6
    assert np.linalg.norm(left - feet[0:3]) < 1e-6 and np.linalg.norm(right - feet[3:6]) < 1e-6
    assert np.linalg.norm(q[0:4]) == pytest.approx(1.0, abs=1e-15)
    idx, lower, upper = ik.joint_limits()
    assert np.all(q[idx] >= lower) and np.all(q[idx] <= upper)


def test_unreachable_target_stays_within_limits(ik):
    """A sole 0.4 m ahead: a finite pose within the joint limits, its residual reported (centimetres)."""
    tree, tasks = ik._tree, ik._tasks._replace(max_iterations=30)
    out = ik_solve(tree, tasks, ik.initial_positions(), np.array([0.0, 0.0, 0.26]), _feet(0.4), True, True,
                   NO_YAWS, NO_PITCH, NO_PITCH)
    q = out[:tree.nq]
    assert np.all(np.isfinite(out))
    assert out[tree.nq + 1] > 0.05
    idx, lower, upper = ik.joint_limits()
    assert np.all(q[idx] >= lower - 1e-15) and np.all(q[idx] <= upper + 1e-15)


def test_non_finite_targets_hold_q(ik):
    """A NaN target: the start pose back, infinite errors."""
    q0 = ik.initial_positions()
    out = ik_solve(ik._tree, ik._tasks, q0, np.array([math.nan, 0.0, 0.26]), _feet(), True, True, NO_YAWS, NO_PITCH,
                   NO_PITCH)
    np.testing.assert_array_equal(out[:q0.size], q0)
    assert np.all(np.isinf(out[q0.size:]))


def test_tick_is_the_warm_started_solve(ik):
    """ik_tick (plain tuples) = ik_solve from q + (q - q_prev), the quaternion renormalised."""
    q0 = ik.initial_positions()
    q1 = q0.copy()
    q1[7:] += 0.01
    start = warm_start(ik._tasks, q1, q0)
    expected = 2.0 * q1 - q0
    expected[0:4] /= np.linalg.norm(expected[0:4])
    idx, lower, upper = ik.joint_limits()
    expected[idx] = np.clip(expected[idx], lower, upper)
    np.testing.assert_array_equal(start, expected)
    com, feet = np.array([0.0, 0.0, 0.26]), _feet(0.01)
    np.testing.assert_array_equal(ik_tick(tuple(ik._tree), tuple(ik._tasks), np.concatenate([q1, q0]), com, feet,
                                          True, True, np.zeros(2), np.zeros(2), np.zeros(2)),
                                  ik_solve(ik._tree, ik._tasks, start, com, feet, True, True, NO_YAWS, NO_PITCH, NO_PITCH))


def test_target_yaws_are_the_soles_and_their_circular_mean():
    """target_yaws: each sole its own yaw, the torso the shorter-arc mean (heading.mean_angle); zeros exactly zeros."""
    np.testing.assert_array_equal(target_yaws(np.zeros(2)), np.zeros(3))
    np.testing.assert_allclose(target_yaws(np.array([0.3, 0.1])), [0.3, 0.1, 0.2], atol=1e-15)
    # Across +-pi the mean is pi (wrapped to -pi), not 0.
    assert target_yaws(np.array([3.0, -3.0]))[2] == pytest.approx(-math.pi, abs=1e-12)
    rng = np.random.default_rng(1)
    for left, right in rng.uniform(-4.0, 4.0, (200, 2)):
        torso = target_yaws(np.array([left, right]))[2]
        assert -math.pi <= torso < math.pi
        assert abs(wrap_yaw(torso - mean_angle(left, right))) < 1e-12


def test_yaw_targets_are_reached(ik):
    """Yaws (0.3, 0.1, 0.2) rad, the standing feet turned by 0.2 rad: soles and torso at those yaws in Drake's FK."""
    c, s = math.cos(0.2), math.sin(0.2)
    feet = np.array([-s * 0.042, c * 0.042, 0.0, s * 0.042, -c * 0.042, 0.0])
    com = np.array([0.0, 0.0, 0.26])
    tree, tasks = ik._tree, ik._tasks._replace(max_iterations=30, tolerance_m=1e-9)
    out = ik_solve(tree, tasks, ik.initial_positions(), com, feet, True, True, np.array([0.3, 0.1, 0.2]), NO_PITCH,
                   NO_PITCH)
    q = out[:tree.nq]
    assert max(out[tree.nq:tree.nq + 2]) < 1e-6 and out[tree.nq + 2] < 1e-6
    plant, ctx = ik.plant, ik.plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    frames = (plant.GetFrameByName(mighty.LEFT_SOLE_FRAME), plant.GetFrameByName(mighty.RIGHT_SOLE_FRAME),
              plant.GetBodyByName(mighty.TORSO_BODY).body_frame())
    for frame, yaw in zip(frames, (0.3, 0.1, 0.2)):
        R = frame.CalcPoseInWorld(ctx).rotation().matrix()
        assert abs(math.atan2(R[1, 0], R[0, 0]) - yaw) < 1e-6 and R[2, 2] > math.cos(1e-6)
    c_, left, right = ik.forward_kinematics(q)
    assert np.linalg.norm(c_ - com) < 1e-6
    assert np.linalg.norm(left - feet[0:3]) < 1e-6 and np.linalg.norm(right - feet[3:6]) < 1e-6


def test_non_finite_yaw_holds_q(ik):
    """A NaN yaw target: the start pose back, infinite errors (as any non-finite target)."""
    q0 = ik.initial_positions()
    out = ik_solve(ik._tree, ik._tasks, q0, np.array([0.0, 0.0, 0.26]), _feet(), True, True,
                   np.array([math.nan, 0.0, 0.0]), NO_PITCH, NO_PITCH)
    np.testing.assert_array_equal(out[:q0.size], q0)
    assert np.all(np.isinf(out[q0.size:]))


def test_tick_turns_the_foot_yaws_into_target_yaws(ik):
    """ik_tick's foot_yaws (2) = ik_solve's yaws (3) of target_yaws (the torso the mean)."""
    q0 = ik.initial_positions()
    com, feet, foot_yaws = np.array([0.0, 0.0, 0.26]), _feet(), np.array([0.05, -0.03])
    np.testing.assert_array_equal(
        ik_tick(tuple(ik._tree), tuple(ik._tasks), np.concatenate([q0, q0]), com, feet, True, True, foot_yaws,
                np.zeros(2), np.zeros(2)),
        ik_solve(ik._tree, ik._tasks, warm_start(ik._tasks, q0, q0), com, feet, True, True, target_yaws(foot_yaws), NO_PITCH,
                 NO_PITCH))
