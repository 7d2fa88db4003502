"""Beyond the paper: the toe-off's kernels, the heel lift's target and the pitched sole's offset (pure, SI units)."""

import math

from .swing import smoothstep


def heel_lift_target(d: float, start_m: float, full_m: float, max_rad: float) -> float:
    """phi* (rad): 0 while the COM is less than ``start_m`` ahead of the rear footprint, ``max_rad`` from
    ``full_m``, a smoothstep between."""
    return max_rad * smoothstep((d - start_m) / (full_m - start_m))


def pitched_offset(phi: float, edge_m: float) -> tuple[float, float]:
    """(dx, dz) (m) of a sole frame pitched by ``phi`` about the toe edge ``edge_m`` ahead of it, from flat."""
    return edge_m * (1.0 - math.cos(phi)), edge_m * math.sin(phi)
