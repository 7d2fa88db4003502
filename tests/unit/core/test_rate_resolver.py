"""The IK's compiled solve (simreg_drake.core.rate_resolver) on mighty, checked with Drake's own kinematics."""

import math
import warnings

import numpy as np
import pytest

from simreg_drake.core.rate_resolver import ik_solve, ik_tick, warm_start
from simreg_drake.models.mighty_replay import ik_observer_for, mighty_walk_config


@pytest.fixture(scope="module")
def ik():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return ik_observer_for(mighty_walk_config())


def _feet(dx=0.0, dz=0.0):
    return np.array([dx, 0.042, dz, 0.0, -0.042, 0.0])


def test_reachable_target_converges(ik):
    """A sole 3 cm ahead and 1 cm up, the COM 1 cm forward: below 1 um in Drake's forward kinematics."""
    q0 = ik.initial_positions()
    com = np.array([0.01, 0.0, 0.26])
    feet = _feet(0.03, 0.01)
    tree, tasks = ik._tree, ik._tasks._replace(max_iterations=20)
    out = ik_solve(tree, tasks, q0, com, feet, False, True)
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
    out = ik_solve(tree, tasks, ik.initial_positions(), np.array([0.0, 0.0, 0.26]), _feet(0.4), True, True)
    q = out[:tree.nq]
    assert np.all(np.isfinite(out))
    assert out[tree.nq + 1] > 0.05
    idx, lower, upper = ik.joint_limits()
    assert np.all(q[idx] >= lower - 1e-15) and np.all(q[idx] <= upper + 1e-15)


def test_non_finite_targets_hold_q(ik):
    """A NaN target: the start pose back, infinite errors."""
    q0 = ik.initial_positions()
    out = ik_solve(ik._tree, ik._tasks, q0, np.array([math.nan, 0.0, 0.26]), _feet(), True, True)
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
                                          True, True),
                                  ik_solve(ik._tree, ik._tasks, start, com, feet, True, True))
