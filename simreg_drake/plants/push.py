"""Drake systems that push a plant: :class:`PushForce` (the pendulum) and :class:`PushSpatialForce` (a body).

Both output the sum of the pushes (:class:`~simreg_drake.core.push.Push`)
active at the context's time; the pushes are an abstract parameter of the
Context, so one built Diagram runs any pushes: set them per trial with
``set_pushes(context, pushes)``.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import AbstractParameterIndex, LeafSystem

from ..core.push import push_force_at, validate_pushes


class PushForce(LeafSystem):
    """The horizontal push force at the COM (N, world x/y) as a function of time.

    Output ``external_force`` = :func:`push_force_at` (pushes, t): a pure
    function of the Context's time and of its abstract parameter, the tuple
    of :class:`Push` (default: the ``pushes`` given to the constructor).
    A worker changes the pushes of a trial with :meth:`set_pushes` on the
    context; no rebuild.  Wire it to ``InvertedPendulumPlant.external_force``.

    The force is discontinuous in time and declares no witness: integrate
    with steps shorter than the pushes (``simulate_walking`` takes fixed
    steps of the control period); an error-controlled integrator can step
    over a push it has not seen.

    .. pydrake_system::

        name: PushForce
        output_ports:
        - external_force
    """

    def __init__(self, pushes=()):
        super().__init__()
        self._pushes_index = self.DeclareAbstractParameter(AbstractValue.Make(validate_pushes(pushes)))
        prereq = {self.time_ticket(), self.abstract_parameter_ticket(AbstractParameterIndex(self._pushes_index))}
        self.external_force_output = self.DeclareVectorOutputPort(
            "external_force", 2, self._calc_external_force, prerequisites_of_calc=prereq)

    def pushes(self, context) -> tuple:
        """The pushes of this context."""
        return context.get_abstract_parameter(self._pushes_index).get_value()

    def set_pushes(self, context, pushes) -> None:
        """Replaces the pushes of this context (validated)."""
        context.get_mutable_abstract_parameter(self._pushes_index).set_value(validate_pushes(pushes))

    def _calc_external_force(self, context, output):
        output.SetFromVector(push_force_at(self.pushes(context), context.get_time()))


class PushSpatialForce(PushForce):
    """:class:`PushForce` that also pushes one body of a MultibodyPlant.

    Besides ``external_force`` (N, world x/y), output ``spatial_forces``: a
    ``std::vector<ExternallyAppliedSpatialForce>`` for
    ``MultibodyPlant.get_applied_spatial_force_input_port()``, while a push
    is active one element: the push force [fx, fy, 0] (N, expressed in the
    world frame, no torque) applied at the point ``p_BoBq_B`` (m, the body's
    frame B, e.g. the torso's COM) of the body ``body_index``; empty the
    rest of the time (no force; the 1 kHz calc then builds no Drake object).

    .. pydrake_system::

        name: PushSpatialForce
        output_ports:
        - external_force
        - spatial_forces
    """

    def __init__(self, body_index, p_BoBq_B=(0.0, 0.0, 0.0), pushes=()):
        super().__init__(pushes)
        self._body_index = body_index
        self._p_BoBq_B = np.asarray(p_BoBq_B, dtype=float).reshape(3)
        prereq = {self.time_ticket(), self.abstract_parameter_ticket(AbstractParameterIndex(self._pushes_index))}
        self.spatial_forces_output = self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_spatial_forces, prerequisites_of_calc=prereq)

    def _calc_spatial_forces(self, context, output):
        fx, fy = push_force_at(self.pushes(context), context.get_time())
        if fx == 0.0 and fy == 0.0:
            output.set_value([])
            return
        f = ExternallyAppliedSpatialForce()
        f.body_index = self._body_index
        f.p_BoBq_B = self._p_BoBq_B
        f.F_Bq_W = SpatialForce(np.zeros(3), np.array([fx, fy, 0.0]))
        output.set_value([f])
