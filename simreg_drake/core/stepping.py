"""Adaptive stepping (beyond the paper): where and when the swing under way lands, the legs' step bounds.

The paper fixes the landing circle of eq. (10) at lift-off.  With
``adaptive_stepping`` the gait transition re-decides it every control tick
from the measured COM and the simulated ZMP, within the legs' bounds
(:class:`StepBounds`):

* **lengthen**: the landing radius grows beyond eq. (10)'s when the COM's
  capture point xi = x + xdot / omega (plus a margin) is beyond the
  nominal landing point (:func:`adapted_radius`), and the eq. (6) target
  moves out with it (:func:`shifted_target`), so the foot crosses the
  grown circle at speed as it crosses the nominal one;
* **land sooner**: the foot lands when it leaves the step bounds
  (:func:`within_step_bounds`) and, for a push toward the stance side
  (which the swing foot cannot answer without crossing the legs), as soon
  as the minimum swing time allows (:func:`pushed_toward_stance`);
* **recovery steps**: in double support a step is needed while the
  simulated ZMP is outside the support by more than a margin, by the foot
  whose relocation covers it without crossing (:func:`recovery_kicking_foot`).

Plain floats in and out (the 1 kHz blocks call them); world x/y, metres,
x the walking direction.
"""

import math
from typing import NamedTuple

from .gait import LEFT, RIGHT


class StepBounds(NamedTuple):
    """What a leg can do in one step (the same for every controller and for the capture bound).

    ``max_length_m``: the landing foot at most this far from the pivot foot
    along x (ahead or behind); ``max_width_m``: at most this far across (y);
    ``min_swing_s``: a swing lasts at least this long.
    """

    max_length_m: float = 0.45
    max_width_m: float = 0.25
    min_swing_s: float = 0.15

    def half_extents(self) -> tuple:
        """(ahead, behind, left, right) reach of a step around the pivot foot (m), for
        :func:`~simreg_drake.core.capture.support_reach`."""
        return (self.max_length_m, self.max_length_m, self.max_width_m, self.max_width_m)


class AdaptiveStepping(NamedTuple):
    """The constants of adaptive stepping.

    ``bounds`` (:class:`StepBounds`); ``omega`` (1/s) of the capture
    point; ``capture_margin_m``: how far beyond the capture point the
    landing point of a walk's step goes (negative: the circle grows only
    once the capture point is that far beyond the nominal landing point);
    ``recovery_margin_m``: how far outside the support
    the simulated ZMP goes before a recovery step is taken in double
    support; ``inner_boundary_offset_m``: eq. (8)'s y-bar from the pivot
    (a landing foot never comes closer laterally); ``side_m``: the sole's
    half width; ``stance_width_m``: the lateral distance of the feet in the
    initial stance, where a walk's step holds its lateral target while
    eq. (6) asks for no lateral step.
    """

    bounds: StepBounds
    omega: float
    capture_margin_m: float
    recovery_margin_m: float
    inner_boundary_offset_m: float
    side_m: float
    stance_width_m: float = 0.09

    @property
    def cover_margin_m(self) -> float:
        """How far inside the support a recovery step's landing puts the capture point (m, >= 0)."""
        return max(self.capture_margin_m, 0.0)


def capture_point(pos: float, vel: float, omega: float) -> float:
    """xi = x + xdot / omega (m): where the COM of the LIPM comes to rest over a point foot."""
    return pos + vel / omega


def predicted_capture_point(capture: float, cop: float, omega: float, dt: float) -> float:
    """The capture point ``dt`` (s) ahead with the centre of pressure held at ``cop``: it diverges from the
    centre of pressure, xi(t + dt) = p + (xi(t) - p) e^(omega dt) (m)."""
    return cop + (capture - cop) * math.exp(omega * max(dt, 0.0))


def adapted_radius(nominal_radius: float, capture_x: float, kick0_x: float, margin: float) -> float:
    """The landing radius (m): eq. (10)'s, grown to reach ``margin`` beyond the capture point along x."""
    return max(nominal_radius, capture_x + margin - kick0_x)


def shifted_target(tx: float, ty: float, grown_by: float) -> tuple:
    """The eq. (6) target moved forward (+x) by the radius' growth ``grown_by`` (m, >= 0).

    In the undisturbed walk the eq. (6) target runs ahead of the landing
    circle when the foot crosses it; moved with the grown circle it keeps
    that lead, so the foot crosses the grown circle at speed instead of
    slowing onto it.
    """
    return tx + grown_by, ty


def within_step_bounds(fx: float, fy: float, px: float, py: float, bounds: StepBounds) -> bool:
    """True while the foot (fx, fy) is within the step bounds around the pivot (px, py)."""
    return abs(fx - px) <= bounds.max_length_m and abs(fy - py) <= bounds.max_width_m


def clamp_to_step_bounds(fx: float, fy: float, px: float, py: float, bounds: StepBounds) -> tuple:
    """(fx, fy) moved into the step bounds around the pivot (px, py), per axis."""
    lx, ly = bounds.max_length_m, bounds.max_width_m
    return min(max(fx, px - lx), px + lx), min(max(fy, py - ly), py + ly)


def clamp_outside_inner_boundary(fy: float, py: float, kicking_left: bool, offset: float) -> float:
    """The kicking foot's y kept on its side of eq. (8)'s inner boundary y_S +- ``offset``: the soles never
    overlap or cross."""
    return max(fy, py + offset) if kicking_left else min(fy, py - offset)


def pushed_toward_stance(capture_y: float, py: float, kicking_left: bool, side: float, margin: float) -> bool:
    """True when the capture point is beyond the pivot sole's outer edge (by ``margin``), on the side away
    from the kicking foot: a push the swing foot cannot answer without crossing the legs."""
    if kicking_left:
        return capture_y < py - side - margin
    return capture_y > py + side + margin


def recovery_kicking_foot(cx: float, cy: float, left_xy, right_xy, sole) -> int:
    """Which foot steps to catch the capture point (cx, cy) outside the double support.

    Beyond the outer edge of a sole laterally: the foot on that side (the
    other one would cross the legs).  Otherwise the foot whose sole is
    farther from the capture point: the nearer sole pivots, and the capture
    point diverges from the pivot's centre of pressure the slower the
    nearer it is (xi' = omega (xi - p)).  ``sole`` = (toe, heel, side), m.
    """
    toe, heel, side = sole
    ly, ry = left_xy[1], right_xy[1]
    if cy < min(ly, ry) - side:
        return LEFT if ly < ry else RIGHT
    if cy > max(ly, ry) + side:
        return LEFT if ly > ry else RIGHT
    return LEFT if _sole_distance(cx, cy, left_xy, toe, heel, side) > \
        _sole_distance(cx, cy, right_xy, toe, heel, side) else RIGHT


def _sole_distance(cx, cy, xy, toe, heel, side) -> float:
    dx = max(xy[0] - heel - cx, 0.0, cx - xy[0] - toe)
    dy = max(xy[1] - side - cy, 0.0, cy - xy[1] - side)
    return math.hypot(dx, dy)
