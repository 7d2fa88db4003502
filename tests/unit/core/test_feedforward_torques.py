"""The feed-forward's compiled update (simreg_drake.core.feedforward_torques) on mighty: balance and limits."""

import warnings

import numpy as np
import pytest

from simreg_drake.core import kinematic_tree as kt
from simreg_drake.core.feedforward_torques import (_task_jacobians, clip_cop, cop_limits, double_support_wrench,
                                                    feedforward_update)
from simreg_drake.extensions.feedforward import InverseDynamicsFeedForward
from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config
from simreg_drake.models.mighty_replay import ik_observer_for
from simreg_drake.plants import mighty


@pytest.fixture(scope="module")
def setup():
    config = mighty_dynamic_walk_config()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        q0 = ik_observer_for(config).initial_positions()
    ff = InverseDynamicsFeedForward(mighty.make_mighty_plant(), gravity_mps2=config.gravity_mps2,
                                    period_s=config.control_period_s)
    return ff, q0


def _base_rows(model, J, wrench):
    return J[:, model.base].T @ wrench


def test_double_support_balances_the_base(setup):
    """The two sole wrenches carry exactly the floating base's rows of the inverse dynamics (weight 54 N)."""
    ff, q0 = setup
    tree, model = ff._tree, ff._model
    R, p, h, o = kt.poses(tree, q0)
    _, J_l, J_r, p_l, p_r = _task_jacobians(tree, model, R, p, h, o)
    base = np.array([0.1, -0.2, 0.05, 0.5, -0.3, model.weight_n])
    for zmp in ([0.0, 0.0], [0.02, 0.03], [0.0, -0.2]):
        w = double_support_wrench(model, J_l, J_r, np.array([p_l, p_r]), base, np.array(zmp))
        np.testing.assert_allclose(_base_rows(model, J_l, w[0:6]) + _base_rows(model, J_r, w[6:12]), base,
                                   atol=1e-9)
    # The desired ZMP on the left sole: the left foot takes most of the weight.
    w = double_support_wrench(model, J_l, J_r, np.array([p_l, p_r]), base, np.array(p_l[0:2]))
    assert w[5] > 0.75 * model.weight_n


def test_clip_cop_keeps_the_centre_of_pressure(setup):
    """A single-support wrench whose centre of pressure is 10 cm ahead of the sole: moved onto the limit."""
    ff, _ = setup
    model = ff._model
    sole = np.array([0.1, 0.04, 0.0])
    F = np.array([1.0, 0.5, 50.0])
    wrench = np.concatenate([np.cross([0.1, 0.0, 0.0], F), F])
    out = clip_cop(model, 0, sole, wrench)
    np.testing.assert_array_equal(out[3:6], F)
    cx = sole[0] + (-out[1] - sole[2] * F[0]) / F[2]
    toe, heel, side = cop_limits(model, 0, F[2])
    assert cx == pytest.approx(sole[0] + toe, abs=1e-12)
    assert toe <= model.cop_box[0]


def test_standing_update(setup):
    """At rest on both feet: gravity torques within the effort limits, no ZMP offset, the ticks counted."""
    ff, q0 = setup
    tree, model = ff._tree, ff._model
    R, p, h, o = kt.poses(tree, q0)
    c = kt.com_position(tree, R, p)
    _, _, _, p_l, p_r = _task_jacobians(tree, model, R, p, h, o)
    feet = np.concatenate([p_l, p_r])
    support = np.array([p_l[0], p_l[1], p_r[0], p_r[1], 1.0, 1.0])
    nu = model.actuated.size
    memory = np.zeros(25)
    for tick in range(3):
        out = feedforward_update(tuple(tree), tuple(model), memory, c, feet, q0, support, c[0:2].copy(),
                                 np.zeros(2))
        assert np.all(np.isfinite(out))
        memory = out[:25]
    u = out[25:25 + nu]
    assert np.all(np.abs(u) <= model.effort_limits)
    assert np.abs(u).max() > 0.1  # the knees and hips hold the weight
    np.testing.assert_allclose(out[25 + nu:], 0.0, atol=1e-12)
    assert memory[24] == 3.0
