"""Drake systems that push a plant: :class:`PushForce` (the pendulum) and :class:`PushSpatialForce` (a body).

Both apply the sum of the pushes (:class:`~simreg_drake.core.push.Push`)
active at the start of each control tick, held over the tick; the pushes are
an abstract parameter of the Context, so one built Diagram runs any pushes:
set them per trial with ``set_pushes(context, pushes)``.  Pushes requested
while the walk runs (the live panel's buttons) come on the optional
abstract input ``requested_pushes`` (a tuple of pushes) and are added.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.plant import ExternallyAppliedSpatialForce
from pydrake.systems.framework import AbstractParameterIndex, BasicVector, LeafSystem

from ..core.push import push_force_at, validate_pushes


class _Pushes(LeafSystem):
    """The pushes of a Context: an abstract parameter (default: the ``pushes`` given to the constructor)."""

    def __init__(self, pushes=()):
        super().__init__()
        self._pushes_index = self.DeclareAbstractParameter(AbstractValue.Make(validate_pushes(pushes)))
        # Optional: pushes requested during the run (e.g. LiveControlPanel.pushes), added to the parameter's.
        self.requested_pushes_input = self.DeclareAbstractInputPort("requested_pushes", AbstractValue.Make(()))

    def pushes(self, context) -> tuple:
        """The pushes of this context (the parameter; see :meth:`active_pushes`)."""
        return context.get_abstract_parameter(self._pushes_index).get_value()

    def active_pushes(self, context) -> tuple:
        """The parameter's pushes and, when connected, the ``requested_pushes``."""
        pushes = self.pushes(context)
        if self.requested_pushes_input.HasValue(context):
            pushes = pushes + tuple(self.requested_pushes_input.Eval(context))
        return pushes

    def set_pushes(self, context, pushes) -> None:
        """Replaces the pushes of this context (validated)."""
        context.get_mutable_abstract_parameter(self._pushes_index).set_value(validate_pushes(pushes))

    def _pushes_ticket(self):
        return self.abstract_parameter_ticket(AbstractParameterIndex(self._pushes_index))

    def _pushes_tickets(self) -> set:
        return {self._pushes_ticket(), self.requested_pushes_input.ticket()}


class PushForce(_Pushes):
    """The horizontal push force at the COM (N, world x/y), held over each control tick.

    Discrete state, updated every ``period_s`` (at t_k = k ``period_s``):
    :func:`push_force_at` (pushes, t_k), the force of the pushes active at the
    start of the tick, held until the next; output ``external_force`` is that
    state.  The pushes are the Context's abstract parameter, a tuple of
    :class:`Push` (default: the ``pushes`` given to the constructor); a
    worker changes the pushes of a trial with :meth:`set_pushes` on the
    context, no rebuild.  Wire it to ``InvertedPendulumPlant.external_force``.

    A push starting on a tick (the sweeps round their push times to it)
    acts exactly over [t_s, t_s + duration): its impulse is exact whatever
    integrator steps the plant, with no witness function.  (Up to commit
    7dda14a the force was a function of time read at every Runge-Kutta
    stage: the stage at the end of the tick before a push saw it already,
    and the pendulum walk called into Python six times a tick for it.)

    .. pydrake_system::

        name: PushForce
        input_ports:
        - requested_pushes (optional)
        output_ports:
        - external_force
    """

    def __init__(self, pushes=(), period_s: float = 0.001):
        super().__init__(pushes)
        self._force_index = self.DeclareDiscreteState(BasicVector(np.zeros(2)))
        self.external_force_output = self.DeclareStateOutputPort("external_force", self._force_index)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _update(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._force_index).SetFromVector(
            push_force_at(self.active_pushes(context), context.get_time()))


class PushSpatialForce(_Pushes):
    """The pushes on one body of a discrete MultibodyPlant, as a function of time.

    Output ``external_force`` (N, world x/y) = :func:`push_force_at` (pushes,
    t), a pure function of the Context's time and of its pushes (an abstract
    parameter, as :class:`PushForce`'s), and ``spatial_forces``: a
    ``std::vector<ExternallyAppliedSpatialForce>`` for
    ``MultibodyPlant.get_applied_spatial_force_input_port()``, while a push
    is active one element: the push force [fx, fy, 0] (N, expressed in the
    world frame, no torque) applied at the point ``p_BoBq_B`` (m, the body's
    frame B, e.g. the torso's COM) of the body ``body_index``; empty the
    rest of the time (no force; the 1 kHz calc then builds no Drake object).
    The discrete plant reads it once a tick, at the tick's start: the force
    is held over the tick as :class:`PushForce`'s.

    .. pydrake_system::

        name: PushSpatialForce
        input_ports:
        - requested_pushes (optional)
        output_ports:
        - external_force
        - spatial_forces
    """

    def __init__(self, body_index, p_BoBq_B=(0.0, 0.0, 0.0), pushes=()):
        super().__init__(pushes)
        self._body_index = body_index
        self._p_BoBq_B = np.asarray(p_BoBq_B, dtype=float).reshape(3)
        prereq = {self.time_ticket()} | self._pushes_tickets()
        self.external_force_output = self.DeclareVectorOutputPort(
            "external_force", 2, self._calc_external_force, prerequisites_of_calc=prereq)
        self.spatial_forces_output = self.DeclareAbstractOutputPort(
            "spatial_forces", lambda: AbstractValue.Make([ExternallyAppliedSpatialForce()]),
            self._calc_spatial_forces, prerequisites_of_calc=prereq)

    def _calc_external_force(self, context, output):
        output.SetFromVector(push_force_at(self.active_pushes(context), context.get_time()))

    def _calc_spatial_forces(self, context, output):
        fx, fy = push_force_at(self.active_pushes(context), context.get_time())
        if fx == 0.0 and fy == 0.0:
            output.set_value([])
            return
        f = ExternallyAppliedSpatialForce()
        f.body_index = self._body_index
        f.p_BoBq_B = self._p_BoBq_B
        f.F_Bq_W = SpatialForce(np.zeros(3), np.array([fx, fy, 0.0]))
        output.set_value([f])
