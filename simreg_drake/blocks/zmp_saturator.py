"""Desired ZMP: the simulated ZMP moved into the real support region (Fig. 3)."""

import numpy as np
from pydrake.systems.framework import LeafSystem

from ..core.gait import SUPPORT_SIZE, support_region, support_region_edges
from ..core.polygon import Sole, project_edges


class ZmpSaturator(LeafSystem):
    """d p_Z = nearest point of the supporting region to the simulated ZMP.

    The supporting region is the convex hull of the soles on the ground
    (``sole``'s rectangle around each standing foot of ``support``, a
    :class:`~simreg_drake.core.gait.Support` vector).  Inside points pass
    unchanged; outside points go to the Euclidean nearest point, so the
    desired ZMP never leaves the real polygon.  Positions in m, world x/y.

    .. pydrake_system::

        name: ZmpSaturator
        input_ports:
        - simulated_zmp
        - support
        output_ports:
        - desired_zmp
    """

    def __init__(self, sole: Sole):
        super().__init__()
        self._sole = tuple(sole)
        self.simulated_zmp_input = self.DeclareVectorInputPort("simulated_zmp", 2)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        # The polygon depends only on the support vector (a function of the gait state), which changes a
        # dozen times a walk: support_region_edges memoises the hull by value (a pure function).
        self.desired_zmp_output = self.DeclareVectorOutputPort(
            "desired_zmp", 2, self._calc_desired_zmp,
            prerequisites_of_calc={self.simulated_zmp_input.ticket(), self.support_input.ticket()})

    def region(self, support) -> np.ndarray:
        """The support polygon (CCW (n, 2), m) of a ``support`` vector."""
        return support_region(support, *self._sole)

    def _calc_desired_zmp(self, context, output):
        edges = support_region_edges(self.support_input.Eval(context).tolist(), *self._sole)
        qx, qy = self.simulated_zmp_input.Eval(context).tolist()
        output.SetFromVector(project_edges(edges, qx, qy))
