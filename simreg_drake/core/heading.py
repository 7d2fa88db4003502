"""The realigned frame of walk-anywhere: poses with a yaw, rotated soles, and eq. (6)-(8), (10)-(11) in it.

The paper walks along +x and notes (section III) that "in cases where the
robot changes the orientation, x- and y-axes are again realigned with
respect to the moving direction".  This module is that realignment as
plain-float kernels (the 1 kHz blocks call them):

* 2-D rotations, angle wrapping, the signed difference and the mean of two
  angles; a :class:`Pose2` (x, y in m, yaw in rad, world frame) and the
  heading frame it defines: u forward along its yaw, w to its left;
* the rotated sole rectangle (toe ahead along the yaw, heel behind, side
  to each side), its edges for :func:`~simreg_drake.core.polygon.inside_edges`
  and :func:`~simreg_drake.core.polygon.project_edges`, and the support
  region of two rotated soles (their convex hull);
* whether two convex polygons overlap (separating axis) and the lateral
  clearance two soles with a relative yaw need to stay disjoint (eq. 8's
  inner boundary y-bar, grown with the yaw difference);
* eq. (11) realigned: the referential COM for a pivot pose and a step vector
  in its heading frame; eq. (6)-(8) evaluated in the pivot's heading frame;
  eq. (10)'s swing progress with the sole's yaw.

At yaw 0 each kernel gives the paper's numbers: the sole corners, the hull
and the reference of eq. (11) bit for bit (cos 0 = 1, sin 0 = 0 exactly), the
foot target of eq. (6)-(8) to rounding (it is computed relative to the pivot).
"""

import math
from typing import NamedTuple

import numpy as np

from .foot_location import FootLocationParams, kicking_foot_target
from .polygon import Sole, convex_hull, polygon_edges

TWO_PI = 2.0 * math.pi


class Pose2(NamedTuple):
    """A horizontal pose: position (m, world x/y) and yaw (rad, from +x toward +y)."""

    x: float
    y: float
    yaw: float


# ------------------------------------------------------------------ angles
def wrap_angle(a: float) -> float:
    """``a`` (rad) wrapped into [-pi, pi); an angle already in that range is returned unchanged."""
    if -math.pi <= a < math.pi:
        return a
    return (a + math.pi) % TWO_PI - math.pi


def angle_difference(a: float, b: float) -> float:
    """The signed difference a - b (rad) wrapped into [-pi, pi): how far ``a`` is turned from ``b``."""
    return wrap_angle(a - b)


def mean_angle(a: float, b: float) -> float:
    """The angle halfway from ``b`` to ``a`` along the shorter arc (rad, wrapped)."""
    return wrap_angle(b + 0.5 * angle_difference(a, b))


def interpolate_yaw(yaw0: float, yaw1: float, theta: float) -> float:
    """The yaw a fraction ``theta`` (clipped to [0, 1]) of the way from ``yaw0`` to ``yaw1``, shorter arc."""
    theta = min(max(theta, 0.0), 1.0)
    return wrap_angle(yaw0 + theta * angle_difference(yaw1, yaw0))


# --------------------------------------------------------------- rotations
def rotate(x: float, y: float, yaw: float) -> tuple[float, float]:
    """The vector (x, y) rotated by ``yaw`` (rad, counter-clockwise)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return c * x - s * y, s * x + c * y


def rotation_matrix(yaw: float) -> np.ndarray:
    """The 2 x 2 rotation matrix R(yaw): R @ v rotates v counter-clockwise by ``yaw`` (rad)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s], [s, c]])


def to_heading(pose, x: float, y: float) -> tuple[float, float]:
    """World point (x, y) in the heading frame of ``pose``: (u forward, w leftward), m."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    dx, dy = x - pose[0], y - pose[1]
    return c * dx + s * dy, -s * dx + c * dy


def to_world(pose, u: float, w: float) -> tuple[float, float]:
    """The point (u forward, w leftward) of the heading frame of ``pose`` in the world (x, y), m."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return pose[0] + (c * u - s * w), pose[1] + (s * u + c * w)


def compose(pose, du: float, dw: float, dyaw: float) -> Pose2:
    """``pose`` moved by (du, dw) in its own heading frame (m) and turned by ``dyaw`` (rad)."""
    x, y = to_world(pose, du, dw)
    return Pose2(x, y, wrap_angle(pose[2] + dyaw))


def relative_pose(a, b) -> Pose2:
    """Pose ``b`` seen from pose ``a``: (u, w) of b's point in a's heading frame and b's yaw minus a's."""
    u, w = to_heading(a, b[0], b[1])
    return Pose2(u, w, angle_difference(b[2], a[2]))


def feet_heading(left, right) -> Pose2:
    """The robot's heading frame of two foot poses: the feet midpoint, the mean of their yaws."""
    return Pose2(0.5 * (left[0] + right[0]), 0.5 * (left[1] + right[1]), mean_angle(left[2], right[2]))


def arc_displacement(vu: float, vw: float, wz: float, t: float) -> tuple[float, float]:
    """Where a frame moving at (vu, vw) (m/s, in its own axes) turning at ``wz`` (rad/s) is after ``t`` s.

    The displacement (m) in the frame's initial axes: the integral of
    R(wz tau) (vu, vw) over [0, t], an arc of radius |v| / |wz| (a straight
    segment when wz = 0).
    """
    a = wz * t
    if abs(a) < 1e-9:  # the series to second order: exact to 1e-27 relative there
        k_sin, k_cos = t * (1.0 - a * a / 6.0), t * 0.5 * a
    else:
        k_sin, k_cos = math.sin(a) / wz, (1.0 - math.cos(a)) / wz
    return k_sin * vu - k_cos * vw, k_cos * vu + k_sin * vw


# ------------------------------------------------------------------- soles
def sole_corners(x: float, y: float, yaw: float, toe: float, heel: float, side: float) -> tuple:
    """The 4 corners ((x, y), m) of a sole rectangle around its foot point turned by ``yaw``, CCW.

    ``toe`` ahead along the yaw, ``heel`` behind, ``side`` to each side (m);
    the corners in :func:`~simreg_drake.core.polygon.sole_polygon`'s order
    (front right, front left, rear left, rear right), its values at yaw 0.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    return tuple((x + (c * a - s * b), y + (s * a + c * b))
                 for a, b in ((toe, -side), (toe, side), (-heel, side), (-heel, -side)))


def rotated_sole_polygon(pose, sole: Sole) -> np.ndarray:
    """:func:`sole_corners` of a foot pose (x, y, yaw) as a CCW (4, 2) array (m)."""
    return np.array(sole_corners(pose[0], pose[1], pose[2], *sole))


def rotated_sole_edges(x: float, y: float, yaw: float, toe: float, heel: float, side: float) -> tuple:
    """:func:`~simreg_drake.core.polygon.polygon_edges` of a rotated sole, for ``inside_edges``/``project_edges``."""
    return polygon_edges(sole_corners(x, y, yaw, toe, heel, side))


def posed_support_region(left, right, left_down: bool, right_down: bool, sole: Sole) -> np.ndarray:
    """The support region (CCW (n, 2), m): convex hull of the grounded rotated soles.

    ``left`` and ``right`` are foot poses (x, y, yaw); ``sole`` the sole
    rectangle (:class:`~simreg_drake.core.polygon.Sole`).  At yaw 0 the same
    hull as :func:`~simreg_drake.core.gait.support_region`.
    """
    corners = []
    if left_down:
        corners.extend(sole_corners(left[0], left[1], left[2], *sole))
    if right_down:
        corners.extend(sole_corners(right[0], right[1], right[2], *sole))
    if not corners:
        raise ValueError("support: no sole on the ground")
    return convex_hull(corners)


def posed_support_edges(left, right, left_down: bool, right_down: bool, sole: Sole) -> tuple:
    """:func:`~simreg_drake.core.polygon.polygon_edges` of :func:`posed_support_region`."""
    return polygon_edges(posed_support_region(left, right, left_down, right_down, sole))


# ------------------------------------------------------------- separation
def separating_gap(poly_a, poly_b) -> float:
    """The largest gap (m) between the projections of two convex polygons on any of their edge normals.

    Separating-axis theorem: positive when the polygons are disjoint (then
    a lower bound of their distance), 0 when they touch, negative when they
    overlap (then minus the depth of the overlap: the shortest translation
    that separates them).  Vertices in order (either orientation).
    """
    pa = [(float(p[0]), float(p[1])) for p in poly_a]
    pb = [(float(p[0]), float(p[1])) for p in poly_b]
    best = -math.inf
    for poly in (pa, pb):
        n = len(poly)
        for i in range(n):
            ex, ey = poly[(i + 1) % n][0] - poly[i][0], poly[(i + 1) % n][1] - poly[i][1]
            length = math.hypot(ex, ey)
            if length == 0.0:
                continue
            nx, ny = -ey / length, ex / length
            a = [nx * x + ny * y for x, y in pa]
            b = [nx * x + ny * y for x, y in pb]
            best = max(best, min(b) - max(a), min(a) - max(b))
    return best


def polygons_overlap(poly_a, poly_b, tol: float = 1e-12) -> bool:
    """True when the interiors of two convex polygons intersect by more than ``tol`` (m); touching is not."""
    return separating_gap(poly_a, poly_b) < -tol


def disjoint_lateral_offset(relative_yaw: float, sole: Sole, side: float = 1.0) -> float:
    """The smallest lateral distance (m) that keeps two soles disjoint at every fore-aft offset.

    The pivot sole stands at the origin of its own heading frame; the
    kicking sole, turned by ``relative_yaw`` (rad) from it, stands at
    (u, w) with ``side`` = +1 to the left of it (w > 0) or -1 to the right.
    For any u the two are disjoint exactly when side * w is at least

        side_m (1 + |cos yaw|) + max(-side sin(yaw) toe_m, side sin(yaw) heel_m),

    the pivot's half width plus the kicking sole's reach toward the pivot:
    two half widths (0.07 m for the paper's sole) at yaw 0, growing as the
    heel or the toe of the turned sole swings inward.  Eq. (8)'s inner
    boundary y-bar grows with it (:func:`inner_boundary_offset`).
    """
    toe, heel, half = sole
    c, s = math.cos(relative_yaw), math.sin(relative_yaw)
    return half * (1.0 + abs(c)) + max(-side * s * toe, side * s * heel)


def inner_boundary_offset(base_offset_m: float, relative_yaws, sole: Sole, side: float = 1.0) -> float:
    """Eq. (8)'s y-bar offset (m) in the pivot's frame for a swing through the given relative yaws.

    ``base_offset_m`` (the configured ``inner_boundary_offset_m``, two sole
    half widths in the paper) grown by the increase of
    :func:`disjoint_lateral_offset` over its value at yaw 0, for the largest
    of ``relative_yaws`` (the kicking sole's yaw relative to the pivot at
    lift-off and at landing: the offset grows monotonically with |yaw| up to
    atan(heel / side) or atan(toe / side), about 45 deg, so a swing that turns
    the sole linearly between them never needs more).  At yaw 0 it is
    ``base_offset_m``.
    """
    zero = disjoint_lateral_offset(0.0, sole, side)
    grow = max(disjoint_lateral_offset(a, sole, side) - zero for a in relative_yaws)
    return base_offset_m + max(grow, 0.0)


# ---------------------------------------------------------- eq. (11), (6)-(8)
def realigned_reference(pivot, step_u: float, step_w: float, r: float) -> tuple[float, float]:
    """Eq. (11) realigned: ref p_G = p_S + r R(yaw_S) s (m, world), s = (forward, leftward) in the pivot's frame.

    ``pivot`` is the pivoting foot's pose (x_S, y_S, yaw_S); ``(step_u,
    step_w)`` the step vector s (m) in its heading frame; ``r`` in (0, 1).
    At yaw 0 with s = (stride, 0) it is the paper's (x_S + r s, y_S), bit
    for bit.
    """
    c, s = math.cos(pivot[2]), math.sin(pivot[2])
    return pivot[0] + r * (c * step_u - s * step_w), pivot[1] + r * (s * step_u + c * step_w)


def realigned_foot_target(params: FootLocationParams, pivot, com_xy, zmp_sim_xy, zmp_des_xy, hold_xy,
                          kicking_left: bool, relative_yaws, sole: Sole) -> tuple[float, float]:
    """Eq. (6)-(8) in the pivot's heading frame: the kicking foot's target (x, y), m, world.

    Every point (the COM, the simulated and desired ZMP, the held target
    ``hold_xy``: the kicking foot's current position in the paper, the
    planned landing in a walk-anywhere command) is expressed in the heading
    frame of ``pivot`` (x_S, y_S, yaw_S), where
    :func:`~simreg_drake.core.foot_location.kicking_foot_target` applies
    iota (eq. 7) and eq. (6) per realigned axis, and eq. (8) keeps the
    lateral target outside the inner boundary y-bar = +-
    :func:`inner_boundary_offset` (the configured offset grown with the
    sole's yaw ``relative_yaws`` relative to the pivot).  A held lateral
    target inside that boundary (the boundary grows as the sole turns) is
    put on it.  The target is turned back into the world.  At yaw 0, with
    the held target outside the boundary (always so in the paper's walk), it
    equals ``kicking_foot_target`` to rounding.
    """
    side = 1.0 if kicking_left else -1.0
    offset = inner_boundary_offset(params.inner_boundary_offset_m, relative_yaws, sole, side)
    p = FootLocationParams(*params)._replace(inner_boundary_offset_m=offset)
    cu, cw = to_heading(pivot, com_xy[0], com_xy[1])
    su, sw = to_heading(pivot, zmp_sim_xy[0], zmp_sim_xy[1])
    du, dw = to_heading(pivot, zmp_des_xy[0], zmp_des_xy[1])
    hu, hw = to_heading(pivot, hold_xy[0], hold_xy[1])
    tu, tw = kicking_foot_target(p, cu, cw, su, sw, du, dw, 0.0, 0.0, hu, hw, kicking_left)
    if side * tw < offset:
        tw = side * offset
    return to_world(pivot, tu, tw)


# ---------------------------------------------------------------- eq. (10)
def pose_distance(a, b, yaw_length_m: float) -> float:
    """sqrt(dx^2 + dy^2 + (L dyaw)^2) (m) between two poses, the yaw weighted by the length L (m).

    With L the sole's half length, L |dyaw| is about how far the toe moves
    when the foot turns: a foot that only turns still travels.
    """
    dyaw = angle_difference(b[2], a[2])
    return math.sqrt((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2 + (yaw_length_m * dyaw) ** 2)


def pose_swing_progress(foot, kick0, landing, yaw_length_m: float) -> float:
    """Eq. (10) with yaw: theta = min(d(p_K, p_K0) / d(landing, p_K0), 1), d of :func:`pose_distance`.

    ``foot`` is the (filtered) swing foot's pose, ``kick0`` its pose at
    lift-off and ``landing`` where it is planned to land (x, y, yaw).  With
    no yaw and the landing on the paper's circle it is eq. (10) as read in
    :func:`~simreg_drake.core.swing.swing_progress`; a step in place with no
    turn (landing = lift-off) has theta = 1.
    """
    radius = pose_distance(kick0, landing, yaw_length_m)
    if radius <= 0.0:
        return 1.0
    return min(pose_distance(kick0, foot, yaw_length_m) / radius, 1.0)


def timed_swing_progress(theta: float, elapsed_s: float, min_swing_s: float) -> float:
    """Theta held to at most the elapsed fraction of a minimum swing time: min(theta, elapsed / min_swing).

    A short step (a turn in place, a step of a few cm) would otherwise land
    a few ticks after it lifts, before the COM has moved onto the pivot;
    with ``min_swing_s`` = 0 theta is unchanged.
    """
    if min_swing_s <= 0.0:
        return theta
    return min(theta, max(elapsed_s, 0.0) / min_swing_s)
