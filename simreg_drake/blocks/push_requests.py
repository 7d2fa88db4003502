"""Pushes requested at run time (the live panel's buttons) as a force on a plant."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import LeafSystem

from ..core.push import push_force_at


class RequestedPushForce(LeafSystem):
    """The sum of the requested pushes active at the Context's time, as a force on a plant.

    Input ``pushes``: a tuple of :class:`~simreg_drake.core.push.Push`
    (abstract), e.g. the live panel's ``pushes`` output
    (:class:`~simreg_drake.viz.live_control.LiveControlPanel`), which grows
    as buttons are pressed.  Output ``external_force`` (N, world x/y) =
    :func:`~simreg_drake.core.push.push_force_at` (pushes, t), for
    ``InvertedPendulumPlant.external_force`` and ``PushArrow.push_force``;
    with ``body_index`` given, also ``spatial_forces``: the same force
    applied at the point ``p_BoBq_B`` (m, body frame) of that body, a
    one-element list of ``ExternallyAppliedSpatialForce`` for
    ``MultibodyPlant.get_applied_spatial_force_input_port()`` (as
    :class:`~simreg_drake.plants.push.PushSpatialForce` does for pushes
    known in advance).  No state; the same time windows as those pushes
    (integrate with steps shorter than a push).

    .. pydrake_system::

        name: RequestedPushForce
        input_ports:
        - pushes
        output_ports:
        - external_force
        - spatial_forces (with body_index)
    """

    def __init__(self, body_index=None, p_BoBq_B=(0.0, 0.0, 0.0)):
        super().__init__()
        self._body_index = body_index
        self._p_BoBq_B = np.asarray(p_BoBq_B, dtype=float).reshape(3)
        self.pushes_input = self.DeclareAbstractInputPort("pushes", AbstractValue.Make(()))
        prereq = {self.time_ticket(), self.pushes_input.ticket()}
        self.external_force_output = self.DeclareVectorOutputPort(
            "external_force", 2, self._calc_external_force, prerequisites_of_calc=prereq)
        self.spatial_forces_output = None
        if body_index is not None:
            self.spatial_forces_output = self.DeclareAbstractOutputPort(
                "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
                self._calc_spatial_forces, prerequisites_of_calc=prereq)

    def _force(self, context):
        return push_force_at(self.pushes_input.Eval(context), context.get_time())

    def _calc_external_force(self, context, output):
        output.SetFromVector(self._force(context))

    def _calc_spatial_forces(self, context, output):
        fx, fy = self._force(context)
        f = ExternallyAppliedSpatialForce()
        f.body_index = self._body_index
        f.p_BoBq_B = self._p_BoBq_B
        f.F_Bq_W = SpatialForce(np.zeros(3), np.array([fx, fy, 0.0]))
        output.set_value([f])
