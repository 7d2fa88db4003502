"""Beyond the paper: the COM state from a measured COM position and ZMP, a Kalman filter on the LIPM.

With ``full_body.sensors`` the COM position comes from the kinematics of
noisy joint angles and a noisy torso attitude
(:class:`~simreg_drake.extensions.state_estimation.KinematicStateEstimator`),
white noise of a few millimetres at 1 kHz, whose difference quotient
would be metres per second of noise.  :class:`ComKalmanFilter` estimates
[c, cdot] per axis with the linear inverted pendulum the controller itself
assumes, c'' = omega^2 (c - p), driven by the measured ZMP p: the
steady-state Kalman gain of that model, with the position measured with
standard deviation ``position_noise_m`` and the model's acceleration
wrong by ``acceleration_noise_mps2`` (the full body is not a point mass:
the legs' angular momentum, the servos).  The estimate is then predicted
forward over the sensors' known ``latency_s`` with the last measured ZMP.
"""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from ..errors import ConfigError


def lipm_transition(omega: float, dt: float):
    """(A (2x2), B (2,)) of c'' = omega^2 (c - p) over dt with p held: s' = A s + B p, s = [c, cdot]."""
    ch, sh = math.cosh(omega * dt), math.sinh(omega * dt)
    A = np.array([[ch, sh / omega], [omega * sh, ch]])
    B = np.array([1.0 - ch, -omega * sh])
    return A, B


def steady_state_gain(A, position_noise_m: float, acceleration_noise_mps2: float, dt: float,
                      iterations: int = 100000) -> np.ndarray:
    """The steady-state Kalman gain K (2,) of s' = A s + w, y = c + v (Riccati iteration).

    w: a constant acceleration of standard deviation ``acceleration_noise_mps2``
    over each step (G = [dt^2 / 2, dt]); v: ``position_noise_m``.
    """
    G = np.array([0.5 * dt * dt, dt])
    Q = np.outer(G, G) * acceleration_noise_mps2 ** 2
    R = position_noise_m ** 2
    C = np.array([1.0, 0.0])
    P = Q.copy()
    K = np.zeros(2)
    for _ in range(iterations):
        P_pred = A @ P @ A.T + Q
        K_new = P_pred @ C / (C @ P_pred @ C + R)
        P = P_pred - np.outer(K_new, C @ P_pred)
        if np.max(np.abs(K_new - K)) < 1e-13:
            return K_new
        K = K_new
    return K


class ComKalmanFilter(LeafSystem):
    """[x, y, xdot, ydot] of the COM from its measured position and the measured ZMP (module docstring).

    Inputs ``com_position`` (3, m, world; z unused) and ``measured_zmp``
    (2, m; NaN with no load: then no pendulum acceleration).  Discrete
    state [x, xdot, y, ydot, last ZMP x, y, initialised], updated every
    ``period_s`` with the posterior and the ZMP measured that tick; output
    ``com_state``, the posterior at the measurement's time predicted over
    ``latency_s`` with the last tick's ZMP: a function of the state and of
    ``com_position`` only (the ZMP comes from the contact forces, which the
    plant computes with the servo targets; were the COM state to feed
    through from them, every evaluation of the continuous IP observer's
    derivatives would solve the IK and the contact again).  The first tick
    takes the measured position at rest.  ``omega`` = sqrt(g / z) (1/s).

    .. pydrake_system::

        name: ComKalmanFilter
        input_ports:
        - com_position
        - measured_zmp
        output_ports:
        - com_state
    """

    def __init__(self, *, omega: float, period_s: float, position_noise_m: float, acceleration_noise_mps2: float,
                 latency_s: float = 0.0, initial_com_m=(0.0, 0.0)):
        super().__init__()
        for name, v in (("omega", omega), ("period_s", period_s), ("position_noise_m", position_noise_m),
                        ("acceleration_noise_mps2", acceleration_noise_mps2)):
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"ComKalmanFilter {name}: must be > 0, got {v}")
        if not (math.isfinite(latency_s) and latency_s >= 0):
            raise ConfigError(f"ComKalmanFilter latency_s: must be >= 0 s, got {latency_s}")
        self._A, self._B = lipm_transition(omega, period_s)
        self._K = steady_state_gain(self._A, position_noise_m, acceleration_noise_mps2, period_s)
        self._A_lat, self._B_lat = lipm_transition(omega, latency_s) if latency_s > 0 else (np.eye(2), np.zeros(2))
        self.com_position_input = self.DeclareVectorInputPort("com_position", 3)
        self.measured_zmp_input = self.DeclareVectorInputPort("measured_zmp", 2)
        x0, y0 = (float(v) for v in initial_com_m)
        self._state_index = self.DeclareDiscreteState(BasicVector([x0, 0.0, y0, 0.0, x0, y0, 0.0]))
        self.posterior_cache = self.DeclareCacheEntry(
            "posterior", ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(6)), calc=self._calc_posterior),
            prerequisites_of_calc={self.xd_ticket(), self.com_position_input.ticket()})
        self.com_state_output = self.DeclareVectorOutputPort(
            "com_state", 4, self._calc_com_state, prerequisites_of_calc={self.posterior_cache.ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    @property
    def gain(self) -> np.ndarray:
        """The steady-state Kalman gain [position, velocity] (per axis)."""
        return self._K.copy()

    def _calc_posterior(self, context, value):
        x = context.get_discrete_state(self._state_index).get_value()
        y = self.com_position_input.Eval(context)
        out = np.empty(6)
        for axis in (0, 1):
            s = x[2 * axis:2 * axis + 2]
            if x[6] < 0.5:
                post = np.array([y[axis], 0.0])
            else:
                p_prev = x[4 + axis] if math.isfinite(x[4 + axis]) else s[0]
                pred = self._A @ s + self._B * p_prev
                post = pred + self._K * (y[axis] - pred[0])
            out[2 * axis:2 * axis + 2] = post
            # The ZMP that drives the prediction over the latency: the last tick's.
            out[4 + axis] = x[4 + axis] if x[6] > 0.5 and math.isfinite(x[4 + axis]) else post[0]
        value.set_value(out)

    def _calc_com_state(self, context, output):
        post = self.posterior_cache.Eval(context)
        sx = self._A_lat @ post[0:2] + self._B_lat * post[4]
        sy = self._A_lat @ post[2:4] + self._B_lat * post[5]
        output.SetFromVector([sx[0], sy[0], sx[1], sy[1]])

    def _update(self, context, discrete_state):
        post = self.posterior_cache.Eval(context).copy()
        p = self.measured_zmp_input.Eval(context)
        for axis in (0, 1):
            post[4 + axis] = p[axis] if math.isfinite(p[axis]) else post[2 * axis]
        discrete_state.get_mutable_vector(self._state_index).SetFromVector([*post, 1.0])
