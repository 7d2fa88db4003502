"""Property tests (hypothesis) of the kernels and of the controller systems' output calcs.

Random convex support regions (random soles in single or double support, and
hulls of random points) and random points; eq. (8), eq. (9) and the pole
placement over random arguments; no NaN from any finite input.  "Finite" is
taken as any value a walk can meet, |x| <= 1e3 m (the kernels are not
guarded against overflow near 1e308).
"""

import math

import numpy as np
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from simreg_drake import gait_state as gs
from simreg_drake.config import WalkConfig
from simreg_drake.foot_planner import FootPlanner
from simreg_drake.gait_transition import GaitTransition
from simreg_drake.kernels import (
    convex_hull,
    iota,
    landing_radius,
    lip_zmp_model,
    point_in_polygon,
    polygon_edges,
    project_edges,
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
from simreg_drake.swing_foot import SwingFootTrajectory
from simreg_drake.zmp_saturator import ZmpSaturator, support_region

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CFG = WalkConfig().validate()

coord = st.floats(-1.0, 1.0)                      # positions around the feet (m)
far = st.floats(-1e3, 1e3)                        # any finite value a walk can meet
half_size = st.floats(0.005, 0.2)                 # sole toe / heel / side (m)
grounded = st.sampled_from([(1.0, 1.0), (1.0, 0.0), (0.0, 1.0)])


def _dense_boundary(poly, per_edge=2000):
    n = len(poly)
    t = np.linspace(0.0, 1.0, per_edge, endpoint=False)[:, None]
    pts = np.vstack([poly[i] + t * (poly[(i + 1) % n] - poly[i]) for i in range(n)])
    spacing = max(np.hypot(*(poly[(i + 1) % n] - poly[i])) for i in range(n)) / per_edge
    return pts, spacing


def _assert_nearest_point(poly, q, p):
    """p is q when q is inside, else on the boundary and no boundary sample is nearer."""
    q, p = np.asarray(q, float), np.asarray(p, float)
    assert point_in_polygon(poly, p, tol=1e-9), (poly, q, p)
    if point_in_polygon(poly, q, tol=0.0):
        np.testing.assert_array_equal(p, q)
        return
    boundary, spacing = _dense_boundary(poly)
    d = math.hypot(*(q - p))
    d_samples = np.hypot(*(boundary - q).T)
    assert d <= d_samples.min() + 1e-12
    assert d_samples.min() - d <= spacing + 1e-12
    assert np.hypot(*(boundary - p).T).min() <= spacing + 1e-12  # p lies on the boundary


@st.composite
def support_case(draw):
    """(toe, heel, side), a support vector with at least one sole down, and a query point."""
    sole = (draw(half_size), draw(half_size), draw(half_size))
    support = np.array([draw(coord), draw(coord), draw(coord), draw(coord), *draw(grounded)])
    return sole, support, (draw(st.floats(-1.5, 1.5)), draw(st.floats(-1.5, 1.5)))


@st.composite
def hull_case(draw):
    pts = draw(st.lists(st.tuples(coord, coord), min_size=3, max_size=12))
    hull = convex_hull(pts)
    assume(len(hull) >= 3)
    x, y = hull[:, 0], hull[:, 1]
    assume(0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) > 1e-4)
    return hull, (draw(st.floats(-2.0, 2.0)), draw(st.floats(-2.0, 2.0)))


# ----------------------------------------------------------------------------
# Saturation: inside and nearest


@FAST
@given(hull_case())
def test_projection_on_random_hull_is_inside_and_nearest(case):
    """project_to_polygon (and its float form) gives the nearest point of random convex hulls."""
    hull, q = case
    p = project_to_polygon(hull, q)
    _assert_nearest_point(hull, q, p)
    assert project_edges(polygon_edges(hull), *q) == tuple(p)
    assert signed_distance_outside(hull, q) == math.hypot(q[0] - p[0], q[1] - p[1])


@FAST
@given(support_case())
def test_saturator_output_on_random_soles_is_inside_and_nearest(case):
    """ZmpSaturator's desired ZMP is inside the grounded soles' hull and nearest to the simulated ZMP."""
    (toe, heel, side), support, q = case
    cfg = WalkConfig(sole_toe_m=toe, sole_heel_m=heel, sole_side_m=side, foot_y_m=side + 0.01).validate()
    sat = ZmpSaturator(cfg)
    ctx = sat.CreateDefaultContext()
    sat.simulated_zmp_input.FixValue(ctx, np.array(q))
    sat.support_input.FixValue(ctx, support)
    p = sat.desired_zmp_output.Eval(ctx).copy()
    _assert_nearest_point(support_region(support, toe, heel, side), q, p)
    # The cached polygon follows a change of support.
    moved = support.copy()
    moved[0:4] += 0.3
    sat.support_input.FixValue(ctx, moved)
    _assert_nearest_point(support_region(moved, toe, heel, side), q, sat.desired_zmp_output.Eval(ctx))


# ----------------------------------------------------------------------------
# Eq. (8): never across the inner boundary


@FAST
@given(st.floats(-10.0, 10.0), st.floats(-10.0, 10.0), st.floats(1e-6, 0.1))
def test_eq8_never_across_inner_boundary(y_prime, y_bar, a):
    """Left leg: y >= y-bar (> when near it); right leg: y <= y-bar; each never on the wrong side of y'."""
    left = self_collision_transform(y_prime, y_bar, a, +1.0)
    right = self_collision_transform(y_prime, y_bar, a, -1.0)
    assert left >= y_bar and left >= y_prime
    assert right <= y_bar and right <= y_prime
    if abs(y_prime - y_bar) <= 1.0:
        assert left > y_bar and right < y_bar


PLANNER = FootPlanner(CFG)
PLANNER_CTX = PLANNER.CreateDefaultContext()


def _gait(draw, phase=None):
    g = np.zeros(gs.SIZE)
    g[gs.PHASE] = draw(st.sampled_from([gs.DOUBLE, gs.SINGLE])) if phase is None else phase
    g[gs.PIVOT] = draw(st.sampled_from([gs.LEFT, gs.RIGHT]))
    g[gs.LEFT_X:gs.RIGHT_Y + 1] = [draw(coord) for _ in range(4)]
    g[gs.KICK0_X:gs.KICK0_Y + 1] = draw(coord), draw(coord)
    g[gs.RADIUS] = draw(st.floats(0.0, 1.0))
    g[gs.STEPS_DONE] = draw(st.integers(0, 10))
    g[gs.STAGE] = draw(st.sampled_from([gs.WALKING, gs.STOPPING, gs.SETTLED]))
    g[gs.REF_X:gs.REF_Y + 1] = draw(coord), draw(coord)
    return g


@st.composite
def planner_case(draw, phase=None, bound=coord):
    return (_gait(draw, phase), [draw(bound) for _ in range(4)], [draw(bound) for _ in range(2)],
            [draw(bound) for _ in range(2)], [draw(bound) for _ in range(4)])


def _plan(g, com, zs, zd, feet):
    for port, v in ((PLANNER.gait_state_input, g), (PLANNER.com_state_input, com),
                    (PLANNER.simulated_zmp_input, zs), (PLANNER.desired_zmp_input, zd),
                    (PLANNER.filtered_foot_positions_input, feet)):
        port.FixValue(PLANNER_CTX, np.asarray(v, float))
    return PLANNER.foot_targets_output.Eval(PLANNER_CTX).copy()


@FAST
@given(planner_case(phase=gs.SINGLE))
def test_planner_kicking_foot_never_across_inner_boundary(case):
    """When eq. (8) acts (iota_y < 0) the kicking foot's target stays on its side of y_S +- y-bar."""
    g, com, zs, zd, feet = case
    out = _plan(g, com, zs, zd, feet)
    k = gs.kicking(g)
    pivot_y = g[gs.LEFT_Y + 2 * gs.pivot(g)]
    y = out[2 * k + 1]
    if iota(com[1], zs[1], zd[1]) < 0.0:
        if k == gs.LEFT:
            assert y >= pivot_y + CFG.inner_boundary_offset_m
        else:
            assert y <= pivot_y - CFG.inner_boundary_offset_m
    else:
        assert y == feet[2 * k + 1]  # held
    # The pivot keeps its standing position.
    p = gs.pivot(g)
    np.testing.assert_array_equal(out[2 * p:2 * p + 2], g[gs.LEFT_X + 2 * p:gs.LEFT_X + 2 * p + 2])


# ----------------------------------------------------------------------------
# Eq. (9): swing height in [0, h]


@FAST
@given(st.floats(-1e6, 1e6), st.floats(0.0, 1.0))
def test_swing_height_within_zero_and_h(theta, h):
    z = swing_height(theta, h)
    assert 0.0 <= z <= h * (1 + 1e-15)


SWING = SwingFootTrajectory(CFG)
SWING_CTX = SWING.CreateDefaultContext()


@st.composite
def swing_case(draw, bound=coord):
    return _gait(draw), [draw(bound) for _ in range(4)]


@FAST
@given(swing_case())
def test_swing_system_height_within_zero_and_h(case):
    """The kicking foot's z is in [0, h]; standing feet are at their stand with z = 0."""
    g, feet = case
    SWING.gait_state_input.FixValue(SWING_CTX, g)
    SWING.filtered_foot_positions_input.FixValue(SWING_CTX, np.asarray(feet, float))
    out = SWING.foot_positions_output.Eval(SWING_CTX)
    assert np.all(np.isfinite(out))
    for foot in (gs.LEFT, gs.RIGHT):
        z = out[3 * foot + 2]
        if gs.is_single(g) and foot == gs.kicking(g):
            assert 0.0 <= z <= CFG.swing_height_m * (1 + 1e-15)
        else:
            assert z == 0.0
            np.testing.assert_array_equal(out[3 * foot:3 * foot + 2], gs.foot_xy(g, foot))


# ----------------------------------------------------------------------------
# Eq. (5): the gains place random stable distinct real poles


@FAST
@given(st.lists(st.floats(-60.0, -0.2), min_size=3, max_size=3), st.floats(0.1, 2.0))
def test_gains_place_random_stable_distinct_poles(poles, com_height):
    poles = sorted(poles)
    assume(min(b - a for a, b in zip(poles, poles[1:])) >= 0.2)
    omega2 = 9.8 / com_height
    k = regulator_gains(omega2, poles)
    assert k.shape == (3,) and np.all(np.isfinite(k))
    A, b = lip_zmp_model(omega2)
    closed = A - b @ k.reshape(1, 3)
    np.testing.assert_allclose(np.poly(closed), np.poly(poles), rtol=1e-8, atol=1e-8)
    eig = np.sort(np.linalg.eigvals(closed))
    np.testing.assert_allclose(eig.imag, 0.0, atol=1e-5 * max(1.0, -poles[0]))
    np.testing.assert_allclose(eig.real, poles, rtol=1e-6, atol=1e-6)


# ----------------------------------------------------------------------------
# No NaN from finite inputs


@FAST
@given(st.lists(far, min_size=12, max_size=12), st.floats(1.0 + 1e-9, 10.0), st.floats(1e-9, 1.0),
       st.sampled_from([-1.0, 1.0]), st.floats(0.0, 10.0))
def test_scalar_kernels_finite(v, lam, a, sign, radius):
    k = np.array(v[0:3]) * 10.0
    values = [
        zmp_rate(k, v[3], v[4], v[5], v[6]),
        iota(v[3], v[4], v[5]),
        step_target(lam, v[4], v[5], v[6], v[7]),
        self_collision_transform(v[8], v[9], a, sign),
        landing_radius(v[3], v[4], v[5]),
        swing_progress((v[6], v[7]), (v[8], v[9]), radius),
        swing_height(v[10], abs(v[11])),
    ]
    assert all(math.isfinite(x) for x in values), values


@FAST
@given(st.lists(st.tuples(far, far), min_size=1, max_size=12), far, far, half_size, half_size, half_size)
def test_polygon_kernels_finite(points, qx, qy, toe, heel, side):
    hull = convex_hull(points)
    assert np.all(np.isfinite(hull))
    sole = sole_polygon((qx, qy), toe, heel, side)
    for poly in (hull, sole):
        p = project_to_polygon(poly, (qy, qx))
        assert np.all(np.isfinite(p))
        assert math.isfinite(signed_distance_outside(poly, (qy, qx)))
        point_in_polygon(poly, (qy, qx))


SAT = ZmpSaturator(CFG)
SAT_CTX = SAT.CreateDefaultContext()
GAIT = GaitTransition(CFG)
GAIT_CTX = GAIT.CreateDefaultContext()


@FAST
@given(st.lists(far, min_size=6, max_size=6), grounded, far, far)
def test_saturator_output_finite(feet_and_pad, down, qx, qy):
    SAT.support_input.FixValue(SAT_CTX, np.array([*feet_and_pad[0:4], *down]))
    SAT.simulated_zmp_input.FixValue(SAT_CTX, np.array([qx, qy]))
    assert np.all(np.isfinite(SAT.desired_zmp_output.Eval(SAT_CTX)))


@FAST
@given(planner_case(bound=far))
def test_planner_output_finite(case):
    assert np.all(np.isfinite(_plan(*case)))


@FAST
@given(swing_case(bound=far))
def test_swing_output_finite(case):
    g, feet = case
    SWING.gait_state_input.FixValue(SWING_CTX, g)
    SWING.filtered_foot_positions_input.FixValue(SWING_CTX, np.asarray(feet, float))
    assert np.all(np.isfinite(SWING.foot_positions_output.Eval(SWING_CTX)))


@FAST
@given(planner_case(bound=far))
def test_gait_transition_outputs_and_update_finite(case):
    g, com, _, zd, feet = case
    GAIT_CTX.SetDiscreteState(g)
    GAIT.com_state_input.FixValue(GAIT_CTX, np.asarray(com, float))
    GAIT.desired_zmp_input.FixValue(GAIT_CTX, np.asarray(zd, float))
    GAIT.filtered_foot_positions_input.FixValue(GAIT_CTX, np.asarray(feet, float))
    for port in (GAIT.reference_com_output, GAIT.support_output, GAIT.touchdown_output):
        assert np.all(np.isfinite(port.Eval(GAIT_CTX)))
    assert np.all(np.isfinite(GAIT.EvalUniquePeriodicDiscreteUpdate(GAIT_CTX).get_vector(0).CopyToVector()))


def test_projection_on_degenerate_polygons():
    """A point projects everything onto itself; a segment onto its nearest point (no inside)."""
    point = np.array([[0.1, 0.2]])
    np.testing.assert_array_equal(project_to_polygon(point, (1.0, -1.0)), [0.1, 0.2])
    segment = convex_hull([(0.0, 0.0), (1.0, 0.0)])
    np.testing.assert_allclose(project_to_polygon(segment, (2.0, 0.0)), [1.0, 0.0])
    np.testing.assert_allclose(project_to_polygon(segment, (0.5, 0.3)), [0.5, 0.0])
