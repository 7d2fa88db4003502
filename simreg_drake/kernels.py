"""Pure numeric kernels of the simulated regulator (no Drake systems here).

The LeafSystems only move data between their Context and these functions, so
each equation of the paper is testable on its own.  Frames: world, x forward,
y left, ground z = 0; all lengths in metres.
"""

import math

import numpy as np

# ----------------------------------------------------------------------------
# Eq. (4)-(5): the COM-ZMP model with the ZMP in the state and its rate as input.


def lip_zmp_model(omega2: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) of eq. (4): state [x, xdot, x_Z], input u = d/dt x_Z; omega2 in 1/s^2."""
    A = np.array([[0.0, 1.0, 0.0], [omega2, 0.0, -omega2], [0.0, 0.0, 0.0]])
    b = np.array([[0.0], [0.0], [1.0]])
    return A, b


def regulator_gains(omega2: float, poles) -> np.ndarray:
    """Gain k of eq. (5), u = k^T (ref_x - x), placing eig(A - b k^T) at ``poles``.

    Pole placement by python-control (``control.place``); poles in 1/s.
    """
    import control  # here, not at the top: importing it (scipy.signal) takes ~2 s
    A, b = lip_zmp_model(omega2)
    K = control.place(A, b, list(poles))
    return np.asarray(K, dtype=float).reshape(3)


def zmp_rate(k: np.ndarray, ref: float, com: float, comdot: float, zmp_sim: float) -> float:
    """Eq. (5) for one axis with ref_x = [ref, 0, ref]: the simulated ZMP rate (m/s)."""
    return k[0] * (ref - com) - k[1] * comdot + k[2] * (ref - zmp_sim)


# ----------------------------------------------------------------------------
# Support region (Fig. 3): convex polygons, counter-clockwise, as (n, 2) arrays.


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


# Plain-float forms of the two functions above, for the 1 kHz systems: a
# polygon is prepared once into its edges (tuples of floats) and then tested
# or projected on without numpy (numpy's per-call overhead dominates on
# 2-vectors).  Same arithmetic, same edge order, so the same results.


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


# ----------------------------------------------------------------------------
# Eq. (6)-(8): foot location from the simulated ZMP.


def iota(com: float, zmp_sim: float, zmp_des: float) -> float:
    """Eq. (7): negative when the simulated and desired COM accelerations oppose."""
    return (com - zmp_sim) * (com - zmp_des)


def step_target(lam: float, zmp_sim: float, pivot: float, current: float, iota_value: float) -> float:
    """Eq. (6) for one axis: lam * zmp_sim + (1 - lam) * pivot when iota < 0, else current."""
    if iota_value < 0.0:
        return lam * zmp_sim + (1.0 - lam) * pivot
    return current


def self_collision_transform(y_prime: float, y_bar: float, a: float, sign: float) -> float:
    """Eq. (8): smooth max (sign=+1, left leg) or min (sign=-1, right leg) of y' and y-bar.

    Asymptotes d y_K = y' away from the boundary and d y_K = y-bar across it;
    break point (y-bar, y-bar + sign * sqrt(a) / 2).  a in m^2.
    """
    d = y_prime - y_bar
    return y_bar + 0.5 * (d + sign * math.sqrt(d * d + a))


# ----------------------------------------------------------------------------
# Eq. (9)-(10): swing-foot height.


def landing_radius(x_pivot: float, x_kick0: float, stride: float) -> float:
    """|x_S - x_K0 + s| (m): the radius of the landing circle around p_K0 (eq. 10)."""
    return abs(x_pivot - x_kick0 + stride)


def swing_progress(foot_xy, kick0_xy, radius: float) -> float:
    """Eq. (10), read dimensionally: theta = min(|p_K - p_K0| / radius, 1).

    The paper prints a squared distance over a distance; theta must be
    dimensionless for eq. (9) to give a half ellipse of height h that lands
    on the circle of the given radius, so the distance is not squared.
    p_K is the (filtered) horizontal swing-foot position.
    """
    if radius <= 0.0:
        return 1.0
    d = math.hypot(foot_xy[0] - kick0_xy[0], foot_xy[1] - kick0_xy[1])
    return min(d / radius, 1.0)


def swing_height(theta: float, h: float) -> float:
    """Eq. (9): d z_K = 2 h sqrt(theta (1 - theta)); apex h at theta = 1/2, 0 at 0 and 1."""
    theta = min(max(theta, 0.0), 1.0)
    return 2.0 * h * math.sqrt(theta * (1.0 - theta))


BOX_RISE = 0.2
"""``box`` swing profile: fraction of theta over which the foot rises to h."""
BOX_DESCENT = 0.3
"""``box`` swing profile: last fraction of theta over which it comes down."""


def _smoothstep(u: float) -> float:
    return u * u * (3.0 - 2.0 * u)


def box_swing_height(theta: float, h: float) -> float:
    """Beyond the paper (``swing_profile: box``): rise, hold h, come down with zero slope at the ground.

    z = h s(u) with the smoothstep s(u) = u^2 (3 - 2 u), u = theta / BOX_RISE,
    over the first BOX_RISE of theta; h up to 1 - BOX_DESCENT; then
    h (1 - s(u)), u = (theta - 1 + BOX_DESCENT) / BOX_DESCENT.  Height and
    slope are continuous, and the slope is zero at lift-off and at
    touchdown, so a foot decelerating onto its landing point comes down
    slowly near the ground instead of slamming into it.
    """
    theta = min(max(theta, 0.0), 1.0)
    if theta < BOX_RISE:
        return h * _smoothstep(theta / BOX_RISE)
    if theta <= 1.0 - BOX_DESCENT:
        return h
    return h * (1.0 - _smoothstep((theta - 1.0 + BOX_DESCENT) / BOX_DESCENT))
