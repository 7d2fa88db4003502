"""IP observer: the desired COM equivalent to the desired ZMP (the paper's ref. [18])."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from .config import WalkConfig


class IpObserver(LeafSystem):
    """Desired COM d p_G whose pendulum dynamics realise the desired ZMP.

    Continuous state [x, y, xdot, ydot] (m, m/s, world) integrating

        d^2/dt^2 p_d = omega^2 (p_d - d p_Z) + L_p (p_m - p_d) + L_v (v_m - v_d)

    i.e. the inverted pendulum of eq. (1)-(2) driven by the desired ZMP, plus
    an observer correction toward the measured COM state [p_m, v_m].  L_p =
    omega^2 + w_o^2, L_v = 2 w_o make the error dynamics critically damped
    at w_o = ``observer_bandwidth_radps``; with the pendulum plant (where
    the desired ZMP is the real one) the correction is identically zero.
    ``desired_com`` adds the constant COM height z (m) for the IK.

    .. pydrake_system::

        name: IpObserver
        input_ports:
        - desired_zmp
        - com_state
        output_ports:
        - desired_com_state
        - desired_com
    """

    def __init__(self, config: WalkConfig, observer_bandwidth_radps: float = 20.0):
        super().__init__()
        config.validate()
        self._omega2 = config.gravity_mps2 / config.com_height_m
        self._lp = self._omega2 + observer_bandwidth_radps ** 2
        self._lv = 2.0 * observer_bandwidth_radps
        self._z = config.com_height_m
        x0, y0 = config.initial_com_m
        self._state_index = self.DeclareContinuousState(BasicVector([x0, y0, 0.0, 0.0]), 2, 2, 0)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self.desired_com_state_output = self.DeclareStateOutputPort("desired_com_state", self._state_index)
        self.desired_com_output = self.DeclareVectorOutputPort(
            "desired_com", 3, self._calc_desired_com, prerequisites_of_calc={self.xc_ticket()})

    def DoCalcTimeDerivatives(self, context, derivatives):
        s = context.get_continuous_state_vector().CopyToVector()
        m = self.com_state_input.Eval(context)
        zmp = self.desired_zmp_input.Eval(context)
        acc = self._omega2 * (s[0:2] - zmp) + self._lp * (m[0:2] - s[0:2]) + self._lv * (m[2:4] - s[2:4])
        derivatives.get_mutable_vector().SetFromVector(np.concatenate([s[2:4], acc]))

    def _calc_desired_com(self, context, output):
        s = context.get_continuous_state_vector().CopyToVector()
        output.SetFromVector([s[0], s[1], self._z])
