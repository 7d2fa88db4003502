"""The simulated COM-ZMP regulator (section II-A, eq. 4-5)."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..core.regulator import realigned_zmp_rate, regulator_gains, zmp_rate
from ..errors import ConfigError


def placed_gains(omega2: float, poles, name: str) -> np.ndarray:
    """:func:`~simreg_drake.core.regulator.regulator_gains`; ConfigError naming ``name`` if they cannot be placed."""
    try:
        gains = regulator_gains(omega2, poles)
    except (ValueError, np.linalg.LinAlgError) as e:
        raise ConfigError(f"{name}: these poles cannot be placed for omega^2 = {omega2:g} 1/s^2 "
                          f"(python-control: {e}), got {list(poles)}") from None
    if not np.all(np.isfinite(gains)):
        raise ConfigError(f"{name}: the gains placing these poles are not finite, got {list(poles)}")
    return gains


class SimulatedRegulator(LeafSystem):
    """Pole-placed regulator whose ZMP is not bounded: the *simulated* ZMP.

    Per axis the regulator's state is [x, xdot, x_Z] (eq. 4); the COM part
    [x, xdot] is the measured ``com_state`` and the ZMP part is this
    system's discrete state, the simulated ZMP (m, world x/y).  Each control
    tick it integrates the rate of eq. (5),

        d/dt x~_Z = k^T ([ref, 0, ref] - [x, xdot, x~_Z]),

    with k placed by python-control at ``poles_x`` / ``poles_y`` (1/s) for
    ``omega2`` = g / z (1/s^2).  At touchdown (``touchdown`` > 0.5) it is
    instead reset to the desired ZMP of the support before landing (section
    II-A: "the motion continuity at the moment of landing is held by
    resetting the simulated ZMP for the actually desired ZMP").

    Sampled every ``period_s`` (zero-order hold on u, exact for the
    integrator x~_Z); starts at ``initial_zmp_m`` (x, y).  Beyond the paper,
    the value it resets to comes on ``zmp_reset`` when connected (the gait
    transition's: the desired ZMP at a touchdown, or its new value at an
    adaptive-stepping transfer lift-off), else the desired ZMP.

    Walk-anywhere: with the optional ``heading`` (rad) connected, eq. (5)
    is evaluated in the frame realigned with it ("x- and y-axes are again
    realigned with respect to the moving direction", section III): the x
    gains act along the heading, the y gains across it; the errors are
    turned into that frame and the rate turned back.  The simulated ZMP
    stays a world-frame state, continuous when the frame turns.

    .. pydrake_system::

        name: SimulatedRegulator
        input_ports:
        - com_state
        - reference_com
        - desired_zmp
        - touchdown
        - zmp_reset (optional)
        - heading (optional)
        output_ports:
        - simulated_zmp
    """

    def __init__(self, *, omega2: float, poles_x, poles_y, period_s: float, initial_zmp_m=(0.0, 0.0)):
        super().__init__()
        self.gains_x = placed_gains(omega2, poles_x, "poles_x")
        self.gains_y = placed_gains(omega2, poles_y, "poles_y")
        # Plain floats for the 1 kHz update (numpy indexing costs more than the arithmetic).
        self._kx = tuple(float(v) for v in self.gains_x)
        self._ky = tuple(float(v) for v in self.gains_y)
        self._period = period_s
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self.reference_com_input = self.DeclareVectorInputPort("reference_com", 2)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.touchdown_input = self.DeclareVectorInputPort("touchdown", 1)
        self.zmp_reset_input = self.DeclareVectorInputPort("zmp_reset", 2)
        self.heading_input = self.DeclareVectorInputPort("heading", 1)
        self._zmp_index = self.DeclareDiscreteState(BasicVector(np.asarray(initial_zmp_m, float)))
        self.simulated_zmp_output = self.DeclareStateOutputPort("simulated_zmp", self._zmp_index)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def simulated_zmp_rate(self, com_state, reference_com, zmp_sim) -> np.ndarray:
        """Eq. (5) for x and y (m/s)."""
        return np.array([
            zmp_rate(self.gains_x, reference_com[0], com_state[0], com_state[2], zmp_sim[0]),
            zmp_rate(self.gains_y, reference_com[1], com_state[1], com_state[3], zmp_sim[1]),
        ])

    def _update(self, context, discrete_state):
        if self.touchdown_input.Eval(context)[0] > 0.5:
            reset = self.zmp_reset_input if self.zmp_reset_input.HasValue(context) else self.desired_zmp_input
            new = reset.Eval(context)
        else:
            zx, zy = context.get_discrete_state(self._zmp_index).get_value().tolist()
            x, y, vx, vy = self.com_state_input.Eval(context).tolist()
            rx, ry = self.reference_com_input.Eval(context).tolist()
            T = self._period
            if self.heading_input.HasValue(context):
                rate = realigned_zmp_rate(self._kx, self._ky, self.heading_input.Eval(context)[0],
                                          (x, y, vx, vy), (rx, ry), (zx, zy))
                new = (zx + T * rate[0], zy + T * rate[1])
            else:
                new = (zx + T * zmp_rate(self._kx, rx, x, vx, zx), zy + T * zmp_rate(self._ky, ry, y, vy, zy))
        discrete_state.get_mutable_vector(self._zmp_index).SetFromVector(new)
