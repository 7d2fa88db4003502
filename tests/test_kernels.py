"""Tests of the pure numeric kernels of simreg_drake.kernels (paper eq. 4-11)."""

import math

import numpy as np
import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.kernels import (
    convex_hull,
    iota,
    landing_radius,
    lip_zmp_model,
    point_in_polygon,
    project_to_polygon,
    regulator_gains,
    self_collision_transform,
    signed_distance_outside,
    sole_polygon,
    step_target,
    swing_height,
    swing_progress,
    zmp_rate,
)

CFG = WalkConfig().validate()
OMEGA2 = CFG.gravity_mps2 / CFG.com_height_m
TOE, HEEL, SIDE = CFG.sole_toe_m, CFG.sole_heel_m, CFG.sole_side_m


def _signed_area(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _is_strictly_convex_ccw(poly):
    n = len(poly)
    for i in range(n):
        a, b, c = poly[i], poly[(i + 1) % n], poly[(i + 2) % n]
        cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
        if cross <= 0.0:
            return False
    return True


def _closed_loop_eigs(omega2, poles):
    A, b = lip_zmp_model(omega2)
    k = regulator_gains(omega2, poles)
    return np.sort(np.linalg.eigvals(A - b @ k.reshape(1, 3)))


# ----------------------------------------------------------------------------
# Eq. (4)-(5)


def test_lip_zmp_model_matches_eq4():
    """(A, b) of eq. (4) are [[0,1,0],[w2,0,-w2],[0,0,0]] and [0,0,1]."""
    A, b = lip_zmp_model(OMEGA2)
    np.testing.assert_array_equal(A, [[0, 1, 0], [OMEGA2, 0, -OMEGA2], [0, 0, 0]])
    np.testing.assert_array_equal(b.reshape(3), [0, 0, 1])


@pytest.mark.parametrize("poles", [CFG.poles_x, CFG.poles_y])
def test_regulator_gains_place_default_poles(poles):
    """eig(A - b k^T) equals the default x and y pole sets of section IV."""
    eig = _closed_loop_eigs(OMEGA2, poles)
    np.testing.assert_allclose(eig.imag, 0.0, atol=1e-8)
    np.testing.assert_allclose(eig.real, np.sort(poles), rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("omega2,poles", [
    (OMEGA2, [-1.0, -2.0, -3.0]),
    (OMEGA2, [-5.0, -7.0, -20.0]),
    (9.8 / 0.5, [-4.0, -8.0, -12.0]),
    (9.8 / 0.8, [-0.5, -15.0, -40.0]),
])
def test_regulator_gains_place_other_stable_poles(omega2, poles):
    """eig(A - b k^T) equals other stable pole sets for other pendulum heights."""
    eig = _closed_loop_eigs(omega2, poles)
    np.testing.assert_allclose(eig.imag, 0.0, atol=1e-7)
    np.testing.assert_allclose(eig.real, np.sort(poles), rtol=1e-7, atol=1e-7)


def test_regulator_gains_shape_and_characteristic_polynomial():
    """k has 3 entries and det(sI - A + b k^T) has the coefficients of prod(s - p)."""
    poles = CFG.poles_x
    k = regulator_gains(OMEGA2, poles)
    assert k.shape == (3,)
    A, b = lip_zmp_model(OMEGA2)
    np.testing.assert_allclose(np.poly(A - b @ k.reshape(1, 3)), np.poly(poles), rtol=1e-9, atol=1e-9)


def test_zmp_rate_matches_eq5_by_hand():
    """zmp_rate = k^T([ref, 0, ref] - [x, xdot, x~_Z]) of eq. (5)."""
    k = np.array([-23.9, -3.9, 19.0])
    ref, com, comdot, zs = 0.27, 0.05, 0.3, -0.01
    by_hand = k[0] * (ref - com) + k[1] * (0.0 - comdot) + k[2] * (ref - zs)
    assert zmp_rate(k, ref, com, comdot, zs) == pytest.approx(by_hand, rel=1e-14)
    kk = regulator_gains(OMEGA2, CFG.poles_x)
    state = np.array([com, comdot, zs])
    assert zmp_rate(kk, ref, com, comdot, zs) == pytest.approx(float(kk @ (np.array([ref, 0.0, ref]) - state)),
                                                                rel=1e-12)


def test_zmp_rate_zero_at_reference_equilibrium():
    """At the referential state [ref, 0, ref] the simulated ZMP rate is zero."""
    k = regulator_gains(OMEGA2, CFG.poles_y)
    assert zmp_rate(k, 0.12, 0.12, 0.0, 0.12) == pytest.approx(0.0, abs=1e-14)


# ----------------------------------------------------------------------------
# Support polygons


def test_sole_polygon_is_ccw_rectangle():
    """sole_polygon is the CCW rectangle [x-heel, x+toe] x [y-side, y+side]."""
    poly = sole_polygon((0.1, -0.045), TOE, HEEL, SIDE)
    assert poly.shape == (4, 2)
    assert _signed_area(poly) == pytest.approx((TOE + HEEL) * 2 * SIDE, rel=1e-12)
    assert _is_strictly_convex_ccw(poly)
    assert poly[:, 0].min() == pytest.approx(0.1 - HEEL)
    assert poly[:, 0].max() == pytest.approx(0.1 + TOE)
    assert poly[:, 1].min() == pytest.approx(-0.045 - SIDE)
    assert poly[:, 1].max() == pytest.approx(-0.045 + SIDE)


def test_convex_hull_of_diagonally_offset_soles_has_six_vertices():
    """Two equal soles offset in x and y give a CCW hexagon of the right corners."""
    left = sole_polygon((0.0, 0.045), TOE, HEEL, SIDE)
    right = sole_polygon((0.3, -0.045), TOE, HEEL, SIDE)
    hull = convex_hull(np.vstack([left, right]))
    assert len(hull) == 6
    assert _is_strictly_convex_ccw(hull)
    expected = {(-0.04, 0.01), (-0.04, 0.08), (0.055, 0.08), (0.26, -0.08), (0.355, -0.08), (0.355, -0.01)}
    got = {(round(float(x), 9), round(float(y), 9)) for x, y in hull}
    assert got == expected
    assert _signed_area(hull) > 0


def test_convex_hull_of_side_by_side_soles_drops_collinear_corners():
    """Two soles at the same x give a 4-vertex rectangle (inner corners are collinear)."""
    left = sole_polygon((0.0, 0.045), TOE, HEEL, SIDE)
    right = sole_polygon((0.0, -0.045), TOE, HEEL, SIDE)
    hull = convex_hull(np.vstack([left, right]))
    assert len(hull) == 4
    assert _is_strictly_convex_ccw(hull)
    assert _signed_area(hull) == pytest.approx((TOE + HEEL) * 2 * (0.045 + SIDE), rel=1e-12)


def test_convex_hull_of_crossed_soles_has_eight_vertices():
    """A wide and a tall sole crossing at one point give an octagon (all 8 corners on the hull)."""
    wide = sole_polygon((0.0, 0.0), 0.1, 0.1, 0.01)
    tall = sole_polygon((0.0, 0.0), 0.01, 0.01, 0.1)
    hull = convex_hull(np.vstack([wide, tall]))
    assert len(hull) == 8
    assert _is_strictly_convex_ccw(hull)


def test_convex_hull_removes_collinear_and_duplicate_points():
    """Edge midpoints, duplicates and interior points are not hull vertices."""
    pts = [(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0), (1, 0.5), (0.5, 1), (0, 0.5), (0.5, 0.5), (1, 1), (0, 0)]
    hull = convex_hull(pts)
    assert len(hull) == 4
    assert _is_strictly_convex_ccw(hull)
    assert {tuple(p) for p in hull} == {(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)}


def test_convex_hull_random_points_contains_all_points():
    """The hull of random points is strictly convex, CCW and contains every input point."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        pts = rng.uniform(-1, 1, size=(30, 2))
        hull = convex_hull(pts)
        assert _is_strictly_convex_ccw(hull)
        assert all(point_in_polygon(hull, p, tol=1e-12) for p in pts)


def test_point_in_polygon_inside_outside_boundary():
    """Inside and boundary points are in, points beyond tol are out."""
    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert point_in_polygon(sq, (0.5, 0.5))
    assert point_in_polygon(sq, (1.0, 0.5))
    assert point_in_polygon(sq, (0.0, 0.0))
    assert not point_in_polygon(sq, (1.1, 0.5))
    assert not point_in_polygon(sq, (-0.5, -0.5))
    assert point_in_polygon(sq, (1.0 + 1e-13, 0.5), tol=1e-12)
    assert not point_in_polygon(sq, (1.0 + 1e-9, 0.5), tol=1e-12)


def test_project_to_polygon_leaves_inside_points_alone():
    """A point inside (or on) the polygon is its own nearest point."""
    hull = convex_hull(np.vstack([sole_polygon((0.0, 0.045), TOE, HEEL, SIDE),
                                  sole_polygon((0.3, -0.045), TOE, HEEL, SIDE)]))
    for q in [(0.0, 0.0), (0.15, 0.0), (0.0, 0.05), (0.3, -0.05), (0.355, -0.05)]:
        np.testing.assert_array_equal(project_to_polygon(hull, q), q)


def _dense_boundary(poly, per_edge=4000):
    pts = []
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        t = np.linspace(0.0, 1.0, per_edge, endpoint=False)[:, None]
        pts.append(a + t * (b - a))
    return np.vstack(pts)


def test_project_to_polygon_is_nearest_boundary_point_bruteforce():
    """For random outside points around random hulls the projection is the nearest boundary point."""
    rng = np.random.default_rng(12345)
    checked = 0
    for _ in range(25):
        center = rng.uniform(-0.5, 0.5, size=2)
        hull = convex_hull(center + rng.uniform(-0.2, 0.2, size=(rng.integers(3, 12), 2)))
        if len(hull) < 3:
            continue
        boundary = _dense_boundary(hull)
        spacing = max(np.hypot(*(hull[(i + 1) % len(hull)] - hull[i])) for i in range(len(hull))) / 4000
        for _ in range(20):
            q = center + rng.uniform(-0.6, 0.6, size=2)
            if point_in_polygon(hull, q, tol=0.0):
                continue
            p = project_to_polygon(hull, q)
            d = np.hypot(*(q - p))
            d_samples = np.hypot(*(boundary - q).T)
            i_best = int(np.argmin(d_samples))
            # p is on the boundary ...
            assert point_in_polygon(hull, p, tol=1e-9)
            assert np.min(np.hypot(*(boundary - p).T)) <= spacing
            # ... no sample is nearer, and the nearest sample is at most one spacing farther.
            assert d <= d_samples[i_best] + 1e-12
            assert d_samples[i_best] - d <= spacing
            assert np.hypot(*(boundary[i_best] - p)) <= 1e-2
            assert signed_distance_outside(hull, q) == pytest.approx(d, rel=1e-12)
            checked += 1
    assert checked > 200


def test_signed_distance_outside_values():
    """Distance is 0 inside, the edge distance beside an edge and the corner distance diagonally."""
    sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert signed_distance_outside(sq, (0.5, 0.5)) == 0.0
    assert signed_distance_outside(sq, (1.0, 0.3)) == 0.0
    assert signed_distance_outside(sq, (1.25, 0.3)) == pytest.approx(0.25)
    assert signed_distance_outside(sq, (0.4, -0.1)) == pytest.approx(0.1)
    assert signed_distance_outside(sq, (1.3, 1.4)) == pytest.approx(0.5)
    assert signed_distance_outside(sq, (-3.0, -4.0)) == pytest.approx(5.0)


# ----------------------------------------------------------------------------
# Eq. (6)-(8)


def test_iota_sign_eq7():
    """iota < 0 exactly when the COM lies strictly between the simulated and desired ZMP."""
    assert iota(0.1, 0.2, 0.055) < 0.0
    assert iota(0.1, 0.0, 0.2) < 0.0
    assert iota(0.1, 0.2, 0.15) > 0.0
    assert iota(0.1, -0.2, 0.0) > 0.0
    assert iota(0.1, 0.1, 0.3) == 0.0
    assert iota(0.3, 0.5, 0.1) == pytest.approx((0.3 - 0.5) * (0.3 - 0.1))


def test_step_target_eq6_both_branches():
    """iota < 0: lambda x~_Z + (1 - lambda) x_S; iota >= 0: the current foot position."""
    assert step_target(2.0, 0.2, 0.05, 0.9, -1e-6) == pytest.approx(2.0 * 0.2 - 1.0 * 0.05)
    assert step_target(3.0, -0.02, 0.045, 0.9, -0.5) == pytest.approx(3.0 * -0.02 - 2.0 * 0.045)
    assert step_target(2.0, 0.2, 0.05, 0.9, 0.0) == 0.9
    assert step_target(2.0, 0.2, 0.05, 0.9, 1.0) == 0.9


A = CFG.a_m2


@pytest.mark.parametrize("y_bar", [0.0, 0.115, -0.025])
def test_self_collision_left_leg_asymptotes(y_bar):
    """Left leg (sign +1): -> y' far above y-bar, -> y-bar far below, within a/(4|d|)."""
    for d in (0.5, 1.0, 5.0):
        y = self_collision_transform(y_bar + d, y_bar, A, +1.0)
        assert 0.0 < y - (y_bar + d) <= A / (4 * d)
        y = self_collision_transform(y_bar - d, y_bar, A, +1.0)
        assert 0.0 < y - y_bar <= A / (4 * d)


@pytest.mark.parametrize("y_bar", [0.0, -0.115, 0.025])
def test_self_collision_right_leg_asymptotes(y_bar):
    """Right leg (sign -1): -> y' far below y-bar, -> y-bar far above (mirror of the left)."""
    for d in (0.5, 1.0, 5.0):
        y = self_collision_transform(y_bar - d, y_bar, A, -1.0)
        assert 0.0 < (y_bar - d) - y <= A / (4 * d)
        y = self_collision_transform(y_bar + d, y_bar, A, -1.0)
        assert 0.0 < y_bar - y <= A / (4 * d)


@pytest.mark.parametrize("a", [1e-4, 1e-3, 4e-2])
def test_self_collision_break_point(a):
    """At y' = y-bar the result is y-bar + sign sqrt(a) / 2."""
    y_bar = 0.115
    assert self_collision_transform(y_bar, y_bar, a, +1.0) == pytest.approx(y_bar + math.sqrt(a) / 2, rel=1e-12)
    assert self_collision_transform(y_bar, y_bar, a, -1.0) == pytest.approx(y_bar - math.sqrt(a) / 2, rel=1e-12)


def test_self_collision_monotone_and_never_across_boundary():
    """Eq. (8) is strictly increasing in y' and keeps left > y-bar, right < y-bar."""
    for y_bar in (-0.025, 0.0, 0.115):
        ys = y_bar + np.linspace(-0.3, 0.3, 2001)
        left = np.array([self_collision_transform(v, y_bar, A, +1.0) for v in ys])
        right = np.array([self_collision_transform(v, y_bar, A, -1.0) for v in ys])
        assert np.all(np.diff(left) > 0.0)
        assert np.all(np.diff(right) > 0.0)
        assert np.all(left > y_bar)
        assert np.all(right < y_bar)
        # Smooth max / min: never below max(y', y_bar) for left, never above min for right.
        assert np.all(left >= np.maximum(ys, y_bar))
        assert np.all(right <= np.minimum(ys, y_bar))


def test_self_collision_mirror_symmetry():
    """Right-leg transform is the mirror image of the left-leg one about y-bar."""
    y_bar = 0.02
    for d in np.linspace(-0.2, 0.2, 41):
        left = self_collision_transform(y_bar + d, y_bar, A, +1.0)
        right = self_collision_transform(y_bar - d, y_bar, A, -1.0)
        assert (left - y_bar) == pytest.approx(-(right - y_bar), rel=1e-12, abs=1e-15)


# ----------------------------------------------------------------------------
# Eq. (9)-(10)


def test_landing_radius():
    """landing_radius = |x_S - x_K0 + s|."""
    assert landing_radius(0.0, 0.0, 0.3) == pytest.approx(0.3)
    assert landing_radius(0.3, 0.0, 0.3) == pytest.approx(0.6)
    assert landing_radius(0.3, 0.6, 0.2) == pytest.approx(0.1)
    assert landing_radius(0.0, 0.5, 0.1) == pytest.approx(0.4)
    assert landing_radius(0.2, 0.2, 0.0) == 0.0


def test_swing_progress_value():
    """theta = |p_K - p_K0| / radius (a 3-4-5 triangle gives 5 / radius)."""
    assert swing_progress((0.3, 0.4), (0.0, 0.0), 1.0) == pytest.approx(0.5)
    assert swing_progress((0.15, -0.045), (0.0, -0.045), 0.3) == pytest.approx(0.5)
    assert swing_progress((0.0, -0.045), (0.0, -0.045), 0.3) == 0.0


def test_swing_progress_is_dimensionless():
    """Scaling both the travelled distance and the radius by 10 gives the same theta."""
    rng = np.random.default_rng(7)
    for _ in range(50):
        p0 = rng.uniform(-1, 1, 2)
        p = p0 + rng.uniform(-0.2, 0.2, 2)
        radius = rng.uniform(0.1, 0.6)
        th = swing_progress(p, p0, radius)
        th10 = swing_progress(10 * p, 10 * p0, 10 * radius)
        assert th10 == pytest.approx(th, rel=1e-12, abs=1e-15)


def test_swing_progress_clamps_and_zero_radius():
    """theta is clamped at 1 beyond the radius, and a zero radius gives 1."""
    assert swing_progress((0.5, 0.0), (0.0, 0.0), 0.3) == 1.0
    assert swing_progress((0.3, 0.0), (0.0, 0.0), 0.3) == pytest.approx(1.0)
    assert swing_progress((0.1, 0.0), (0.0, 0.0), 0.0) == 1.0
    assert swing_progress((0.0, 0.0), (0.0, 0.0), 0.0) == 1.0


def test_swing_height_shape():
    """Eq. (9): apex h at theta 1/2, 0 at 0 and 1, never outside [0, h]."""
    h = 0.01
    assert swing_height(0.5, h) == pytest.approx(h, rel=1e-12)
    assert swing_height(0.0, h) == 0.0
    assert swing_height(1.0, h) == 0.0
    for th in np.linspace(-0.5, 1.5, 401):
        z = swing_height(th, h)
        assert 0.0 <= z <= h + 1e-15
        if 0.0 <= th <= 1.0:
            assert z == pytest.approx(2 * h * math.sqrt(th * (1 - th)), abs=1e-15)
    assert swing_height(0.25, h) == pytest.approx(swing_height(0.75, h), rel=1e-12)
