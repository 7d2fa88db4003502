"""Eq. (9)-(10): the swing foot's progress over its landing circle and its height."""

import math

from ..errors import ConfigError

SWING_PROFILES = ("ellipse", "box")
"""``ellipse``: eq. (9), the paper; ``box``: beyond the paper, :func:`box_swing_height`."""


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


def smoothstep(u: float) -> float:
    """u^2 (3 - 2 u) of u clamped to [0, 1]: 0 to 1 with zero slope at both ends."""
    u = min(max(u, 0.0), 1.0)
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
        return h * smoothstep(theta / BOX_RISE)
    if theta <= 1.0 - BOX_DESCENT:
        return h
    return h * (1.0 - smoothstep((theta - 1.0 + BOX_DESCENT) / BOX_DESCENT))


ARRIVED_THETA = 1.0 - 1e-9
"""The swing progress from which the foot is over its landing point: the bounded swing stops on a
point of the landing circle, so |p_K - p_K0| / radius = 1 only to rounding."""


def height_with_clearance(height, theta: float, h: float, clearance_m: float) -> float:
    """Beyond the paper (landing by descent): ``height(theta, h)`` brought down to ``clearance_m``, not 0.

    Up to theta = 1/2 (the ellipse's apex; the box holds h there) the
    profile is unchanged; after it z = c + (h - c) height(theta, h) / h, so
    the foot arrives over its landing point (theta = 1) at the clearance c
    (m) with the profile's slope scaled, and comes down from there by
    :func:`descent_height`.  c = 0: the profile itself.
    """
    z = height(theta, h)
    if clearance_m <= 0.0 or theta <= 0.5 or h <= 0.0:
        return z
    return clearance_m + (h - clearance_m) * z / h


def descent_height(clearance_m: float, speed_mps: float, elapsed_s: float, depth_m: float) -> float:
    """Beyond the paper (landing by descent): the foot's height (m) ``elapsed_s`` after it arrived over
    its landing point at ``clearance_m``, coming straight down at ``speed_mps`` to at most ``depth_m``
    below the ground it expected: z = max(c - v t, -depth)."""
    return max(clearance_m - speed_mps * max(elapsed_s, 0.0), -depth_m)


def descent_duration_s(clearance_m: float, speed_mps: float, depth_m: float) -> float:
    """How long (s) the descent of :func:`descent_height` takes to reach its lowest point."""
    return (clearance_m + depth_m) / speed_mps


def swing_height_function(profile: str):
    """The height function (theta, h) -> z (m) of a ``swing_profile`` name (:data:`SWING_PROFILES`)."""
    if profile not in SWING_PROFILES:
        raise ConfigError(f"swing_profile: must be one of {SWING_PROFILES}, got {profile!r}")
    return box_swing_height if profile == "box" else swing_height
