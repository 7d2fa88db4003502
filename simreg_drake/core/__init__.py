"""Pure numeric kernels: the paper's equations, the gait state and the support as named vectors.

No Drake system here; the LeafSystems of :mod:`simreg_drake.blocks` only move
data between their Context and these functions, so each equation is testable
on its own.  World frame: x forward, y left, z up, ground at z = 0; SI units.

* :mod:`~simreg_drake.core.regulator`: eq. (4)-(5), the COM-ZMP model and its pole-placed gains;
* :mod:`~simreg_drake.core.polygon`: Fig. 3, sole rectangles, convex hulls, nearest points;
* :mod:`~simreg_drake.core.foot_location`: eq. (6)-(8), the kicking foot's target;
* :mod:`~simreg_drake.core.swing`: eq. (9)-(10), the swing progress and height;
* :mod:`~simreg_drake.core.gait`: :class:`GaitState` and :class:`Support`;
* :mod:`~simreg_drake.core.push`: :class:`Push`, horizontal pushes;
* :mod:`~simreg_drake.core.rotation`: angle-axis orientation errors.
"""

from .foot_location import FootLocationParams, iota, kicking_foot_target, self_collision_transform, step_target
from .gait import GaitState, Support, support_region
from .polygon import (Sole, convex_hull, point_in_polygon, polygon_edges, project_edges, project_to_polygon,
                      sole_polygon)
from .push import Push, parse_push, push_force_at
from .regulator import lip_zmp_model, regulator_gains, zmp_rate
from .swing import box_swing_height, landing_radius, swing_height, swing_progress

__all__ = [
    "FootLocationParams", "iota", "kicking_foot_target", "self_collision_transform", "step_target",
    "GaitState", "Support", "support_region", "Sole", "convex_hull", "point_in_polygon", "polygon_edges",
    "project_edges", "project_to_polygon", "sole_polygon", "Push", "parse_push", "push_force_at",
    "lip_zmp_model", "regulator_gains", "zmp_rate", "box_swing_height", "landing_radius", "swing_height",
    "swing_progress",
]
