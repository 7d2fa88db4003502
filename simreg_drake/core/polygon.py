"""The support region (Fig. 3): sole rectangles, convex hulls, and the nearest point of a polygon.

Polygons are convex and counter-clockwise, as (n, 2) arrays of world x/y
(m).  The 1 kHz systems use the plain-float forms (:func:`polygon_edges`,
:func:`inside_edges`, :func:`project_edges`): a polygon is prepared once into
its edges (tuples of floats) and then tested or projected on without numpy,
whose per-call overhead dominates on 2-vectors.  Same arithmetic, same edge
order, so the same results as the array forms.
"""

import math
from typing import NamedTuple

import numpy as np


class Sole(NamedTuple):
    """A sole rectangle around its foot point (m): ``toe_m`` ahead, ``heel_m`` behind, ``side_m`` to each side."""

    toe_m: float
    heel_m: float
    side_m: float


def sole_polygon(foot_xy, toe: float, heel: float, side: float) -> np.ndarray:
    """The sole rectangle around a foot reference point, CCW (4, 2), feet aligned with x."""
    x, y = float(foot_xy[0]), float(foot_xy[1])
    return np.array([[x + toe, y - side], [x + toe, y + side], [x - heel, y + side], [x - heel, y - side]])


def sole_edges(x: float, y: float, toe: float, heel: float, side: float) -> tuple:
    """:func:`polygon_edges` of :func:`sole_polygon` around (x, y), without numpy."""
    return polygon_edges(((x + toe, y - side), (x + toe, y + side), (x - heel, y + side), (x - heel, y - side)))


def convex_hull(points) -> np.ndarray:
    """Convex hull of 2-D points, CCW, without collinear vertices (Andrew's monotone chain)."""
    pts = sorted(set((float(p[0]), float(p[1])) for p in points))
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def signed_distance_outside(poly: np.ndarray, q) -> float:
    """Distance (m) from q to the convex polygon, 0 inside (negative never returned)."""
    qx, qy = float(q[0]), float(q[1])
    nx, ny = project_edges(polygon_edges(poly), qx, qy)
    return math.hypot(qx - nx, qy - ny)


def point_in_polygon(poly: np.ndarray, q, tol: float = 1e-12) -> bool:
    """True when q is inside the CCW convex polygon or within tol (m) of its boundary."""
    return inside_edges(polygon_edges(poly), float(q[0]), float(q[1]), tol)


def project_to_polygon(poly: np.ndarray, q) -> np.ndarray:
    """Nearest point of the convex polygon to q (Euclidean): q itself when inside.

    This is the paper's "proximity of the simulated ZMP to the supporting
    region" (Fig. 3) read as the Euclidean nearest point: the feasible COM
    acceleration omega^2 (p - p_Z) nearest to the simulated one.
    """
    return np.array(project_edges(polygon_edges(poly), float(q[0]), float(q[1])))


def polygon_edges(poly) -> tuple:
    """Edges (a_x, a_y, e_x, e_y, |e|^2, |e|) of a CCW polygon, e = next vertex - a (m)."""
    pts = [(float(p[0]), float(p[1])) for p in poly]
    n = len(pts)
    edges = []
    for i in range(n):
        ax, ay = pts[i]
        bx, by = pts[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        edges.append((ax, ay, ex, ey, ex * ex + ey * ey, math.hypot(ex, ey)))
    return tuple(edges)


def inside_edges(edges: tuple, qx: float, qy: float, tol: float = 1e-12) -> bool:
    """:func:`point_in_polygon` on prepared edges (:func:`polygon_edges`)."""
    for ax, ay, ex, ey, _, length in edges:
        # Signed distance of q to the edge's supporting line, positive inside.
        if (ex * (qy - ay) - ey * (qx - ax)) < -tol * length:
            return False
    return True


def project_edges(edges: tuple, qx: float, qy: float) -> tuple[float, float]:
    """:func:`project_to_polygon` on prepared edges: the nearest (x, y) as floats.

    A degenerate polygon (a segment or a point: fewer than 3 edges) has no
    inside; the nearest point of the segment or the point is returned.
    """
    if not edges or (len(edges) >= 3 and inside_edges(edges, qx, qy, 0.0)):
        return qx, qy
    best, best_d2 = None, math.inf
    for ax, ay, ex, ey, denom, _ in edges:
        t = 0.0 if denom == 0.0 else min(1.0, max(0.0, ((qx - ax) * ex + (qy - ay) * ey) / denom))
        cx, cy = ax + t * ex, ay + t * ey
        dx, dy = qx - cx, qy - cy
        d2 = dx * dx + dy * dy
        if d2 < best_d2 or best is None:  # the first edge when every distance overflows (or is NaN)
            best, best_d2 = (cx, cy), d2
    return best
