"""simreg_drake.core.polygon: sole rectangles, convex hulls, point-in-polygon and nearest points (Fig. 3)."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from simreg_drake.config import WalkConfig
from simreg_drake.core.polygon import (Sole, convex_hull, inside_edges, point_in_polygon, polygon_edges,
                                       project_edges, project_to_polygon, signed_distance_outside, sole_edges,
                                       sole_polygon)
from tests.helpers.geometry import assert_nearest_point, dense_boundary

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CFG = WalkConfig().validate()
TOE, HEEL, SIDE = CFG.sole_toe_m, CFG.sole_heel_m, CFG.sole_side_m
coord = st.floats(-1.0, 1.0)
far = st.floats(-1e3, 1e3)
half_size = st.floats(0.005, 0.2)
SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def _signed_area(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _is_strictly_convex_ccw(poly):
    n = len(poly)
    for i in range(n):
        a, b, c = poly[i], poly[(i + 1) % n], poly[(i + 2) % n]
        if (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]) <= 0.0:
            return False
    return True


# ----------------------------------------------------------------------------
# Soles and hulls


def test_sole_is_a_named_tuple():
    """Sole(toe_m, heel_m, side_m) unpacks in that order."""
    s = Sole(0.055, 0.04, 0.035)
    assert tuple(s) == (0.055, 0.04, 0.035) and s.heel_m == 0.04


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


def test_sole_edges_are_the_edges_of_the_sole_polygon():
    """sole_edges (no numpy) equals polygon_edges of sole_polygon, edge for edge."""
    assert sole_edges(0.1, -0.045, TOE, HEEL, SIDE) == polygon_edges(sole_polygon((0.1, -0.045), TOE, HEEL, SIDE))


def test_convex_hull_of_diagonally_offset_soles_has_six_vertices():
    """Two equal soles offset in x and y give a CCW hexagon of the right corners."""
    left = sole_polygon((0.0, 0.045), TOE, HEEL, SIDE)
    right = sole_polygon((0.3, -0.045), TOE, HEEL, SIDE)
    hull = convex_hull(np.vstack([left, right]))
    assert len(hull) == 6
    assert _is_strictly_convex_ccw(hull)
    expected = {(-0.04, 0.01), (-0.04, 0.08), (0.055, 0.08), (0.26, -0.08), (0.355, -0.08), (0.355, -0.01)}
    assert {(round(float(x), 9), round(float(y), 9)) for x, y in hull} == expected
    assert _signed_area(hull) > 0


def test_convex_hull_of_side_by_side_soles_drops_collinear_corners():
    """Two soles at the same x give a 4-vertex rectangle (inner corners are collinear)."""
    hull = convex_hull(np.vstack([sole_polygon((0.0, 0.045), TOE, HEEL, SIDE),
                                  sole_polygon((0.0, -0.045), TOE, HEEL, SIDE)]))
    assert len(hull) == 4
    assert _is_strictly_convex_ccw(hull)
    assert _signed_area(hull) == pytest.approx((TOE + HEEL) * 2 * (0.045 + SIDE), rel=1e-12)


def test_convex_hull_of_crossed_soles_has_eight_vertices():
    """A wide and a tall sole crossing at one point give an octagon (all 8 corners on the hull)."""
    hull = convex_hull(np.vstack([sole_polygon((0.0, 0.0), 0.1, 0.1, 0.01), sole_polygon((0.0, 0.0), 0.01, 0.01, 0.1)]))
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


# ----------------------------------------------------------------------------
# Inside, nearest, distance


def test_point_in_polygon_inside_outside_boundary():
    """Inside and boundary points are in, points beyond tol are out; inside_edges agrees."""
    cases = [((0.5, 0.5), True), ((1.0, 0.5), True), ((0.0, 0.0), True), ((1.1, 0.5), False),
             ((-0.5, -0.5), False)]
    for q, inside in cases:
        assert point_in_polygon(SQUARE, q) is inside
        assert inside_edges(polygon_edges(SQUARE), *q) is inside
    assert point_in_polygon(SQUARE, (1.0 + 1e-13, 0.5), tol=1e-12)
    assert not point_in_polygon(SQUARE, (1.0 + 1e-9, 0.5), tol=1e-12)


def test_polygon_edges_values():
    """polygon_edges gives (a_x, a_y, e_x, e_y, |e|^2, |e|) per edge, e to the next vertex."""
    edges = polygon_edges(np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]))
    assert edges[0] == (0.0, 0.0, 3.0, 0.0, 9.0, 3.0)
    assert edges[2] == (3.0, 4.0, -3.0, -4.0, 25.0, 5.0)


def test_project_to_polygon_leaves_inside_points_alone():
    """A point inside (or on) the polygon is its own nearest point."""
    hull = convex_hull(np.vstack([sole_polygon((0.0, 0.045), TOE, HEEL, SIDE),
                                  sole_polygon((0.3, -0.045), TOE, HEEL, SIDE)]))
    for q in [(0.0, 0.0), (0.15, 0.0), (0.0, 0.05), (0.3, -0.05), (0.355, -0.05)]:
        np.testing.assert_array_equal(project_to_polygon(hull, q), q)


def test_project_to_polygon_is_nearest_boundary_point_bruteforce():
    """For random outside points around random hulls the projection is the nearest boundary point."""
    rng = np.random.default_rng(12345)
    checked = 0
    for _ in range(25):
        center = rng.uniform(-0.5, 0.5, size=2)
        hull = convex_hull(center + rng.uniform(-0.2, 0.2, size=(rng.integers(3, 12), 2)))
        if len(hull) < 3:
            continue
        for _ in range(20):
            q = center + rng.uniform(-0.6, 0.6, size=2)
            if point_in_polygon(hull, q, tol=0.0):
                continue
            p = project_to_polygon(hull, q)
            assert_nearest_point(hull, q, p)
            boundary, _ = dense_boundary(hull)
            best = boundary[int(np.argmin(np.hypot(*(boundary - q).T)))]
            assert np.hypot(*(best - p)) <= 1e-2  # the nearest sample is where p is
            assert signed_distance_outside(hull, q) == pytest.approx(math.hypot(*(q - p)), rel=1e-12)
            checked += 1
    assert checked > 200


def test_signed_distance_outside_values():
    """Distance is 0 inside, the edge distance beside an edge and the corner distance diagonally."""
    assert signed_distance_outside(SQUARE, (0.5, 0.5)) == 0.0
    assert signed_distance_outside(SQUARE, (1.0, 0.3)) == 0.0
    assert signed_distance_outside(SQUARE, (1.25, 0.3)) == pytest.approx(0.25)
    assert signed_distance_outside(SQUARE, (0.4, -0.1)) == pytest.approx(0.1)
    assert signed_distance_outside(SQUARE, (1.3, 1.4)) == pytest.approx(0.5)
    assert signed_distance_outside(SQUARE, (-3.0, -4.0)) == pytest.approx(5.0)


def test_projection_on_degenerate_polygons():
    """A point projects everything onto itself; a segment onto its nearest point (no inside); no edges: q."""
    point = np.array([[0.1, 0.2]])
    np.testing.assert_array_equal(project_to_polygon(point, (1.0, -1.0)), [0.1, 0.2])
    segment = convex_hull([(0.0, 0.0), (1.0, 0.0)])
    np.testing.assert_allclose(project_to_polygon(segment, (2.0, 0.0)), [1.0, 0.0])
    np.testing.assert_allclose(project_to_polygon(segment, (0.5, 0.3)), [0.5, 0.0])
    assert project_edges((), 0.3, 0.4) == (0.3, 0.4)


# ----------------------------------------------------------------------------
# Properties


@st.composite
def hull_case(draw):
    pts = draw(st.lists(st.tuples(coord, coord), min_size=3, max_size=12))
    hull = convex_hull(pts)
    assume(len(hull) >= 3)
    assume(_signed_area(hull) > 1e-4)
    return hull, (draw(st.floats(-2.0, 2.0)), draw(st.floats(-2.0, 2.0)))


@FAST
@given(hull_case())
def test_projection_on_random_hull_is_inside_and_nearest(case):
    """project_to_polygon (and its float form) gives the nearest point of random convex hulls."""
    hull, q = case
    p = project_to_polygon(hull, q)
    assert_nearest_point(hull, q, p)
    assert project_edges(polygon_edges(hull), *q) == tuple(p)
    assert signed_distance_outside(hull, q) == math.hypot(q[0] - p[0], q[1] - p[1])


@FAST
@given(st.lists(st.tuples(far, far), min_size=1, max_size=12), far, far, half_size, half_size, half_size)
def test_polygon_kernels_finite(points, qx, qy, toe, heel, side):
    """Hulls, projections and distances of finite points (|x| <= 1e3 m) are finite."""
    hull = convex_hull(points)
    assert np.all(np.isfinite(hull))
    sole = sole_polygon((qx, qy), toe, heel, side)
    for poly in (hull, sole):
        assert np.all(np.isfinite(project_to_polygon(poly, (qy, qx))))
        assert math.isfinite(signed_distance_outside(poly, (qy, qx)))
        point_in_polygon(poly, (qy, qx))