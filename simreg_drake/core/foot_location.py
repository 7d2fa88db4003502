"""Eq. (6)-(8): where the kicking foot goes so that the support will cover the simulated ZMP.

Plain floats in and out (the foot planner runs them every 1 kHz tick); world
x/y, metres.
"""

import math
from typing import NamedTuple


class FootLocationParams(NamedTuple):
    """The constants of eq. (6)-(8).

    ``lambda_x``, ``lambda_y`` (> 1): step ratios of eq. (6); ``a_m2`` (m^2):
    the smoothing of eq. (8); ``inner_boundary_offset_m``: y-bar of eq. (8)
    relative to the pivot foot.  Beyond the paper: ``max_foot_lag_m`` > 0
    keeps the x target at most that far behind the COM (0: the paper).
    """

    lambda_x: float
    lambda_y: float
    a_m2: float
    inner_boundary_offset_m: float
    max_foot_lag_m: float = 0.0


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


def kicking_foot_target(p: FootLocationParams, cx, cy, sx, sy, dx, dy, px, py, fx, fy,
                        kicking_left: bool) -> tuple[float, float]:
    """Desired horizontal position (x, y) of the kicking foot, eq. (6)-(8).

    Arguments (m, world): the COM (cx, cy), the simulated ZMP (sx, sy), the
    desired ZMP (dx, dy), the pivot foot (px, py) and the kicking foot's
    current (filtered) position (fx, fy).  Per axis, when iota (eq. 7) < 0
    the target is lambda * x~_Z + (1 - lambda) * x_S (eq. 6), otherwise the
    foot's current position.  The lateral target is then kept on the
    kicking foot's side of the inner boundary y-bar = y_S +- offset by
    eq. (8) (+ for the left leg, - for the right).  Eq. (8) acts only when a
    lateral step is commanded: applied to a held foot it would push it
    outward every tick.
    """
    x = step_target(p.lambda_x, sx, px, fx, iota(cx, sx, dx))
    if p.max_foot_lag_m > 0.0:
        # Beyond the paper: a leg reaches only so far behind the hip, so a
        # held kicking foot is drawn along once the COM leaves it that far behind.
        x = max(x, cx - p.max_foot_lag_m)
    iota_y = iota(cy, sy, dy)
    if iota_y < 0.0:
        sign = 1.0 if kicking_left else -1.0
        y_prime = step_target(p.lambda_y, sy, py, fy, iota_y)
        y_bar = py + sign * p.inner_boundary_offset_m
        y = self_collision_transform(y_prime, y_bar, p.a_m2, sign)
    else:
        y = fy
    return x, y


def landing_point_on_circle(y: float, x0: float, y0: float, radius: float) -> list:
    """Beyond the paper (``swing_to_landing_point``): the point of eq. (10)'s landing circle ahead of p_K0 at y.

    The circle is centred on p_K0 = (x0, y0) with the landing radius; y is
    kept within the radius of y0 (a lateral target farther out lands at the
    circle's side), x is the circle's forward (+x) crossing at that y, put a
    hair (1e-9 relative) outside the circle so that a foot resting on it has
    theta = 1 despite rounding.  Plain floats, m.
    """
    dy = min(max(y - y0, -radius), radius)
    reach = radius * (1.0 + 1e-9)
    return [x0 + math.sqrt(max(reach * reach - dy * dy, 0.0)), y0 + dy]


def within_landing_circle(x: float, y: float, x0: float, y0: float, radius: float) -> list:
    """Beyond the paper (``land_on_circle``): (x, y) moved onto the landing circle of eq. (10) if outside it.

    The circle is centred on p_K0 = (x0, y0) with the landing radius; the
    point is put a hair (1e-9 relative) outside it so that a foot resting on
    it has theta = 1 despite rounding.  Plain floats, m.
    """
    dx, dy = x - x0, y - y0
    d = math.hypot(dx, dy)
    reach = radius * (1.0 + 1e-9)
    if d <= reach or d == 0.0:
        return [x, y]
    return [x0 + dx * reach / d, y0 + dy * reach / d]
