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
    Beyond the paper, the optional ``toe_off`` input (left, right: 1 while
    that foot's heel is lifted, :class:`~simreg_drake.extensions.toe_off.ToeOff`)
    replaces such a foot's rectangle by its toe edge, ``toe_edge_m`` ahead of
    its foot point.

    .. pydrake_system::

        name: ZmpSaturator
        input_ports:
        - simulated_zmp
        - support
        - toe_off (optional)
        output_ports:
        - desired_zmp
    """

    def __init__(self, sole: Sole, toe_edge_m: float = 0.0):
        super().__init__()
        self._sole = tuple(sole)
        self._toe_edge = float(toe_edge_m)
        self.simulated_zmp_input = self.DeclareVectorInputPort("simulated_zmp", 2)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        self.toe_off_input = self.DeclareVectorInputPort("toe_off", 2)
        # The polygon depends only on the support vector (a function of the gait state) and the toe-off
        # flags, which change a dozen times a walk: support_region_edges memoises the hull by value.
        self.desired_zmp_output = self.DeclareVectorOutputPort(
            "desired_zmp", 2, self._calc_desired_zmp,
            prerequisites_of_calc={self.simulated_zmp_input.ticket(), self.support_input.ticket(),
                                   self.toe_off_input.ticket()})

    def region(self, support, toe_off=(0.0, 0.0)) -> np.ndarray:
        """The support polygon (CCW (n, 2), m) of a ``support`` vector (and ``toe_off`` flags)."""
        return support_region(support, *self._sole, toe_off, self._toe_edge)

    def _calc_desired_zmp(self, context, output):
        toe_off = self.toe_off_input.Eval(context).tolist() if self.toe_off_input.HasValue(context) else (0.0, 0.0)
        edges = support_region_edges(self.support_input.Eval(context).tolist(), *self._sole, toe_off, self._toe_edge)
        qx, qy = self.simulated_zmp_input.Eval(context).tolist()
        output.SetFromVector(project_edges(edges, qx, qy))
