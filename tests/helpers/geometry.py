"""Helpers for tests of polygon projection: a densely sampled boundary and the nearest-point check."""

import math

import numpy as np

from simreg_drake.core.polygon import point_in_polygon


def dense_boundary(poly, per_edge=2000):
    """(points on the boundary of ``poly``, ``per_edge`` per edge; the largest spacing between them, m)."""
    n = len(poly)
    t = np.linspace(0.0, 1.0, per_edge, endpoint=False)[:, None]
    pts = np.vstack([poly[i] + t * (poly[(i + 1) % n] - poly[i]) for i in range(n)])
    spacing = max(np.hypot(*(poly[(i + 1) % n] - poly[i])) for i in range(n)) / per_edge
    return pts, spacing


def assert_nearest_point(poly, q, p):
    """p is q when q is inside, else on the boundary, no boundary sample nearer and one within the spacing."""
    q, p = np.asarray(q, float), np.asarray(p, float)
    assert point_in_polygon(poly, p, tol=1e-9), (poly, q, p)
    if point_in_polygon(poly, q, tol=0.0):
        np.testing.assert_array_equal(p, q)
        return
    boundary, spacing = dense_boundary(poly)
    d = math.hypot(*(q - p))
    d_samples = np.hypot(*(boundary - q).T)
    assert d <= d_samples.min() + 1e-12 and d_samples.min() - d <= spacing + 1e-12
