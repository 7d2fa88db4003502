"""The time-slaved baseline: Drake's ZmpPlanner (preview control) through scheduled footsteps.

The approach the paper argues against, made as good as Drake makes it:
a ZMP reference through the soles of a fixed footstep schedule
(:func:`~simreg_drake.baseline.schedule.zmp_reference_knots`), Drake's
``pydrake.planning.ZmpPlanner`` (Tedrake et al., Humanoids 2015: the
closed-form optimal COM for that ZMP and its LQR value function), and its
optimal feedback policy comdd = K (x - x_f) + u0(t) evaluated on the
measured COM every control tick.  The COM acceleration is realised as the
ZMP x_Z = x - comdd / omega^2, which the project's ZmpSaturator then moves
into the real support polygon of the scheduled feet.

Re-planning from the measured COM state at each scheduled touchdown (the
stronger-looking variant) gives the same controller: for this linear
system the optimal policy depends on the ZMP reference and the weights,
not on the plan's initial state (measured: the same COM acceleration to
the last bit at any time and state; docs/push_recovery.md).
"""

import numpy as np
from pydrake.planning import ZmpPlanner
from pydrake.systems.framework import BasicVector, LeafSystem
from pydrake.trajectories import PiecewisePolynomial

from ..core.polygon import Sole
from ..errors import ConfigError
from .schedule import FootstepSchedule, zmp_reference_knots

DEFAULT_ZMP_WEIGHT = 1.0
"""Q_y of ZmpPlanner's cost (1/m^2): weight of the ZMP tracking error."""
DEFAULT_COMDD_WEIGHT = 1e-5
"""R of ZmpPlanner's cost (s^4/m^2): weight of the COM acceleration (docs/push_recovery.md gives the choice:
1e-6 and 1e-5 tie for the most robust, 1e-4 is within a bisection step, 1e-3 weaker)."""


def plan_zmp_preview(schedule: FootstepSchedule, horizon_s: float, *, com_height_m: float, gravity_mps2: float,
                     sole: Sole, initial_com_m=(0.0, 0.0), zmp_weight: float = DEFAULT_ZMP_WEIGHT,
                     comdd_weight: float = DEFAULT_COMDD_WEIGHT) -> ZmpPlanner:
    """Drake's ZmpPlanner planned on the schedule's ZMP reference (through ``sole``'s centres) from
    ``initial_com_m`` at rest, for the pendulum of height ``com_height_m`` under ``gravity_mps2``."""
    for name, v in (("zmp_weight", zmp_weight), ("comdd_weight", comdd_weight)):
        if not (np.isfinite(v) and v > 0):
            raise ConfigError(f"{name}: must be > 0, got {v}")
    times, points = zmp_reference_knots(schedule, sole, initial_com_m, horizon_s)
    planner = ZmpPlanner()
    x0 = np.array([*initial_com_m, 0.0, 0.0])
    planner.Plan(PiecewisePolynomial.FirstOrderHold(times, points), x0, com_height_m,
                 gravity_mps2, zmp_weight * np.eye(2), comdd_weight * np.eye(2))
    return planner


class ZmpPreviewController(LeafSystem):
    """Commanded ZMP from Drake's ZmpPlanner optimal policy on the measured COM.

    Discrete state ``zmp_command`` (m, world x/y), updated every control
    tick from the measured ``com_state`` [x, y, xdot, ydot] (m, m/s):

        comdd = ZmpPlanner.ComputeOptimalCoMdd(t, x),   zmp = p - comdd / omega^2

    (held over the tick, as the simulated regulator's ZMP is).  It is not
    yet bounded by the support: connect it to a ZmpSaturator with the
    scheduled support.  ``nominal_com`` and ``reference_zmp`` (m) are the
    plan's COM and its desired ZMP at the context's time.  After the
    plan's end the policy of its last instant is used.

    .. pydrake_system::

        name: ZmpPreviewController
        input_ports:
        - com_state
        output_ports:
        - zmp_command
        - nominal_com
        - reference_zmp
    """

    def __init__(self, schedule: FootstepSchedule, horizon_s: float, *, com_height_m: float, gravity_mps2: float,
                 sole: Sole, initial_com_m=(0.0, 0.0), period_s: float = 0.001,
                 zmp_weight: float = DEFAULT_ZMP_WEIGHT, comdd_weight: float = DEFAULT_COMDD_WEIGHT):
        super().__init__()
        self._planner = plan_zmp_preview(schedule, horizon_s, com_height_m=com_height_m, gravity_mps2=gravity_mps2,
                                         sole=sole, initial_com_m=initial_com_m, zmp_weight=zmp_weight,
                                         comdd_weight=comdd_weight)
        self._omega2 = gravity_mps2 / com_height_m
        self._nominal = self._planner.get_nominal_com()
        self._desired = self._planner.get_desired_zmp()
        self._t_end = self._desired.end_time()
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self._zmp_index = self.DeclareDiscreteState(BasicVector(np.asarray(initial_com_m, float)))
        self.zmp_command_output = self.DeclareStateOutputPort("zmp_command", self._zmp_index)
        t = {self.time_ticket()}
        self.nominal_com_output = self.DeclareVectorOutputPort(
            "nominal_com", 2, lambda c, o: o.SetFromVector(self._nominal.value(self._clip(c.get_time()))[:, 0]),
            prerequisites_of_calc=t)
        self.reference_zmp_output = self.DeclareVectorOutputPort(
            "reference_zmp", 2, lambda c, o: o.SetFromVector(self._desired.value(self._clip(c.get_time()))[:, 0]),
            prerequisites_of_calc=t)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    @property
    def planner(self) -> ZmpPlanner:
        """The planned ZmpPlanner (nominal COM, desired ZMP, value function)."""
        return self._planner

    def _clip(self, t: float) -> float:
        return min(t, self._t_end)

    def zmp_command(self, t: float, com_state) -> np.ndarray:
        """The commanded ZMP (m) for the COM state [x, y, xdot, ydot] at time t (s)."""
        x = np.asarray(com_state, float)
        comdd = self._planner.ComputeOptimalCoMdd(self._clip(t), x)
        return x[:2] - comdd / self._omega2

    def _update(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._zmp_index).SetFromVector(
            self.zmp_command(context.get_time(), self.com_state_input.Eval(context)))
