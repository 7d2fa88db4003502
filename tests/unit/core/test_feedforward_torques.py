"""The feed-forward's compiled update (simreg_drake.core.feedforward_torques) on mighty: balance and limits."""

import warnings

import numpy as np
import pytest

from simreg_drake.core import kinematic_tree as kt
from simreg_drake.core.feedforward_torques import (_moment, _task_jacobians, clamp_in_sole, clip_cop, cop_limits,
                                                    double_support_wrench, feedforward_update)
from simreg_drake.core.heading import rotated_sole_edges
from simreg_drake.core.polygon import inside_edges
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


TOE, HEEL, SIDE = 0.055, 0.04, 0.035


@pytest.mark.parametrize("cx, cy", [(0.3, 0.2), (0.0, 0.0), (0.26, 0.19), (0.1, 0.4), (0.5, -0.3), (0.2, 0.2)])
def test_clamp_in_sole_at_yaw_zero_is_the_world_axis_clamp(cx, cy):
    """yaw 0: exactly (bit for bit) the world-axis clamp to [px - heel, px + toe] x [py - side, py + side]."""
    px, py = 0.25, 0.21
    expected = (min(max(cx, px - HEEL), px + TOE), min(max(cy, py - SIDE), py + SIDE))
    assert clamp_in_sole(cx, cy, px, py, 0.0, TOE, HEEL, SIDE) == expected


@pytest.mark.parametrize("point, expected", [
    ((0.0, TOE - 0.001), (0.0, TOE - 0.001)),     # inside, near the toe (ahead along +y)
    ((0.0, TOE + 0.05), (0.0, TOE)),              # beyond the toe: onto it
    ((0.0, -HEEL - 0.1), (0.0, -HEEL)),           # behind the heel
    ((SIDE + 0.01, 0.0), (SIDE, 0.0)),            # to the sole's right (world +x): onto its side
    ((-SIDE - 0.01, 0.02), (-SIDE, 0.02)),        # to its left
    ((TOE - 0.001, 0.0), (SIDE, 0.0)),            # inside an unturned sole, outside the turned one
    ((0.1, 0.1), (SIDE, TOE)),                    # beyond a corner: the corner
    ((-0.1, -0.1), (-SIDE, -HEEL)),
    ((0.01, -0.02), (0.01, -0.02)),
])
def test_clamp_in_sole_at_yaw_half_pi_lays_the_sole_along_y(point, expected):
    """yaw pi/2: the sole reaches toe along +y, heel along -y and side across x (offsets from the foot point)."""
    px, py = 0.3, -0.1
    out = clamp_in_sole(px + point[0], py + point[1], px, py, 0.5 * np.pi, TOE, HEEL, SIDE)
    np.testing.assert_allclose(out, (px + expected[0], py + expected[1]), rtol=0, atol=1e-15)


def test_clamp_in_sole_points_inside_stay_and_the_result_is_inside_the_turned_sole():
    """Random points and yaws: the result is inside the turned rectangle; a point already inside is unchanged."""
    rng = np.random.default_rng(20261218)
    for _ in range(400):
        px, py = rng.uniform(-1.0, 1.0, 2)
        yaw = rng.uniform(-4.0, 4.0)
        cx, cy = px + rng.uniform(-0.15, 0.15), py + rng.uniform(-0.15, 0.15)
        kx, ky = clamp_in_sole(cx, cy, px, py, yaw, TOE, HEEL, SIDE)
        edges = rotated_sole_edges(px, py, yaw, TOE, HEEL, SIDE)
        assert inside_edges(edges, kx, ky, 1e-9), (px, py, yaw, cx, cy)
        if inside_edges(edges, cx, cy, -1e-9):  # well inside: left where it is (to rounding)
            assert (kx, ky) == pytest.approx((cx, cy), abs=1e-14)
        else:  # moved onto the boundary, never farther than the point was from the foot point along each axis
            c, s = np.cos(yaw), np.sin(yaw)
            u, w = c * (kx - px) + s * (ky - py), -s * (kx - px) + c * (ky - py)
            assert abs(u - TOE) < 1e-12 or abs(u + HEEL) < 1e-12 or abs(abs(w) - SIDE) < 1e-12


def _cop(wrench, sole):
    """The centre of pressure (x, y) of a sole wrench [moment about the sole point, force] on the ground z = 0."""
    M, F = wrench[0:3], wrench[3:6]
    return sole[0] + (-M[1] - sole[2] * F[0]) / F[2], sole[1] + (M[0] - sole[2] * F[1]) / F[2]


def _wrench_with_cop(sole, cop, F):
    """The wrench [moment, force] about ``sole`` (x, y, z) of force F acting at the ground point ``cop``."""
    return np.concatenate([np.cross([cop[0] - sole[0], cop[1] - sole[1], -sole[2]], F), F])


@pytest.mark.parametrize("yaw", [0.5 * np.pi, 0.7, -2.4, 3.0])
def test_clip_cop_keeps_the_centre_of_pressure_in_the_turned_sole(setup, yaw):
    """A turned sole: the clipped CoP lies in the sole's (toe, heel, side) limits turned by yaw; a CoP inside stays."""
    ff, _ = setup
    model = ff._model
    sole = np.array([0.1, 0.04, 0.002])
    F = np.array([1.0, 0.5, 50.0])
    toe, heel, side = cop_limits(model, 0, F[2])
    edges = rotated_sole_edges(sole[0], sole[1], yaw, toe, heel, side)
    rng = np.random.default_rng(7)
    for _ in range(50):
        cop = sole[0:2] + rng.uniform(-0.12, 0.12, 2)
        out = clip_cop(model, 0, sole, _wrench_with_cop(sole, cop, F), yaw)
        np.testing.assert_array_equal(out[3:6], F)
        kx, ky = _cop(out, sole)
        assert inside_edges(edges, kx, ky, 1e-9)
        expected = clamp_in_sole(cop[0], cop[1], sole[0], sole[1], yaw, toe, heel, side)
        np.testing.assert_allclose((kx, ky), expected, rtol=0, atol=1e-12)
    # 10 cm ahead in the world: across a sole turned pi/2 it is held at the sole's side (world +x = its right).
    out = clip_cop(model, 0, sole, _wrench_with_cop(sole, (sole[0] + 0.1, sole[1]), F), 0.5 * np.pi)
    np.testing.assert_allclose(_cop(out, sole), (sole[0] + side, sole[1]), rtol=0, atol=1e-12)
    # A CoP inside the turned sole: the wrench as it is (to rounding: the turned clamp rotates the point there
    # and back, so it may come back an ulp away and the wrench be rebuilt).
    inside = _wrench_with_cop(sole, (sole[0] + 0.5 * side * -np.sin(yaw), sole[1] + 0.5 * side * np.cos(yaw)), F)
    np.testing.assert_allclose(clip_cop(model, 0, sole, inside, yaw), inside, rtol=0, atol=1e-12)


def test_clip_cop_at_yaw_zero_is_the_old_world_axis_clip(setup):
    """yaw = 0 (given or left out): the old clip, the CoP clamped per world axis, bit for bit; the yaw moment kept."""
    ff, _ = setup
    model = ff._model
    sole = np.array([0.1, 0.04, 0.002])
    rng = np.random.default_rng(3)
    for k in (0, 1):
        for _ in range(30):
            F = np.array([rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(5, 60)])
            wrench = _wrench_with_cop(sole, sole[0:2] + rng.uniform(-0.12, 0.12, 2), F)
            wrench[2] = rng.uniform(-0.5, 0.5)
            M = wrench[0:3]
            cx = sole[0] + (-M[1] - sole[2] * F[0]) / F[2]
            cy = sole[1] + (M[0] - sole[2] * F[1]) / F[2]
            toe, heel, side = cop_limits(model, k, F[2])
            kx, ky = min(max(cx, sole[0] - heel), sole[0] + toe), min(max(cy, sole[1] - side), sole[1] + side)
            if kx == cx and ky == cy:
                old = wrench
            else:
                old = np.concatenate([_moment(kx - sole[0], ky - sole[1], -sole[2], F), F])
                old[2] = M[2]
            np.testing.assert_array_equal(clip_cop(model, k, sole, wrench, 0.0), old)
            np.testing.assert_array_equal(clip_cop(model, k, sole, wrench), old)
