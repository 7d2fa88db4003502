"""Desired ZMP: the simulated ZMP moved into the real support region (Fig. 3)."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from .config import WalkConfig
from .kernels import convex_hull, project_to_polygon, sole_polygon

SUPPORT_SIZE = 6
"""Layout of the ``support`` vector: [left x, left y, right x, right y, left on ground, right on ground]."""


def support_region(support: np.ndarray, toe: float, heel: float, side: float) -> np.ndarray:
    """Convex hull (CCW, (n, 2), m) of the soles on the ground given a ``support`` vector."""
    corners = []
    if support[4] > 0.5:
        corners.append(sole_polygon(support[0:2], toe, heel, side))
    if support[5] > 0.5:
        corners.append(sole_polygon(support[2:4], toe, heel, side))
    if not corners:
        raise ValueError("support: no sole on the ground")
    return convex_hull(np.vstack(corners))


class ZmpSaturator(LeafSystem):
    """d p_Z = nearest point of the supporting region to the simulated ZMP.

    The supporting region is the convex hull of the soles on the ground
    (the sole rectangles of ``sole_toe_m`` / ``sole_heel_m`` / ``sole_side_m``
    around each standing foot).  Inside points pass unchanged; outside
    points go to the Euclidean nearest point, so the desired ZMP never
    leaves the real polygon.  Positions in m, world x/y.

    .. pydrake_system::

        name: ZmpSaturator
        input_ports:
        - simulated_zmp
        - support
        output_ports:
        - desired_zmp
    """

    def __init__(self, config: WalkConfig):
        super().__init__()
        config.validate()
        self._sole = (config.sole_toe_m, config.sole_heel_m, config.sole_side_m)
        self.simulated_zmp_input = self.DeclareVectorInputPort("simulated_zmp", 2)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        self.desired_zmp_output = self.DeclareVectorOutputPort(
            "desired_zmp", 2, self._calc_desired_zmp,
            prerequisites_of_calc={self.simulated_zmp_input.ticket(), self.support_input.ticket()})

    def region(self, support: np.ndarray) -> np.ndarray:
        """The support polygon (CCW (n, 2), m) of a ``support`` vector."""
        return support_region(support, *self._sole)

    def _calc_desired_zmp(self, context, output):
        poly = self.region(self.support_input.Eval(context))
        output.SetFromVector(project_to_polygon(poly, self.simulated_zmp_input.Eval(context)))
