"""Beyond the paper: foot force difference control of the full body in double support.

In double support a position-servoed biped is statically indeterminate:
how its weight splits between the soles, hence where the real ZMP lies
between them, follows from millimetres of servo compliance, not from the
desired ZMP.  This block moves the two soles' height targets apart so the
measured split follows the desired one (Kajita et al., "Biped walking
stabilization based on linear inverted pendulum tracking", IROS 2010,
foot force difference control).
"""

from __future__ import annotations

import math

from pydrake.systems.framework import BasicVector, LeafSystem

from ..core.gait import SUPPORT_SIZE, Support
from ..errors import ConfigError


def desired_left_share(zmp_xy, left_xy, right_xy) -> float:
    """Share (0 - 1) of the weight the left sole carries for the ZMP at ``zmp_xy`` between the soles.

    The ZMP projected on the segment from the right to the left sole's
    point: 1 at the left sole, 0 at the right one, linear between (the
    lever rule of two point supports), clamped to [0, 1].
    """
    # Plain floats: this runs every control tick of every double support.
    rx, ry = float(right_xy[0]), float(right_xy[1])
    dx, dy = float(left_xy[0]) - rx, float(left_xy[1]) - ry
    n2 = dx * dx + dy * dy
    if not n2 > 0.0:
        return 0.5
    s = ((float(zmp_xy[0]) - rx) * dx + (float(zmp_xy[1]) - ry) * dy) / n2
    return min(max(s, 0.0), 1.0)


def force_difference_rate(dz: float, share_des: float, f_left: float, f_right: float, gain: float,
                          leak_s: float) -> float:
    """d(dz)/dt (m/s) of the soles' height difference dz = z_left - z_right (m).

    The normal-force difference wanted, (2 s - 1)(f_l + f_r) for the left
    share s, against the measured f_l - f_r (N): a left sole carrying less
    than its share is lowered (dz decreases) at ``gain`` (m/(N s)) per newton
    of error; dz leaks back to 0 with the time constant ``leak_s`` (s).
    """
    total = f_left + f_right
    error = (2.0 * share_des - 1.0) * total - (f_left - f_right)
    return -gain * error - dz / leak_s


class FootForceDifferenceControl(LeafSystem):
    """The controller's sole targets with their heights moved apart so the weight splits as the desired ZMP asks.

    Discrete state dz (m): z_left - z_right added to the targets (left
    +dz/2, right -dz/2), and the measured normal forces low-passed with
    ``force_filter_s`` (N); dz is updated every ``period_s`` by
    :func:`force_difference_rate` (explicit Euler) on the filtered forces
    while both soles are down in the controller's support and carry a
    load; otherwise dz
    leaks to 0 with ``swing_leak_s``.  |dz| is held within ``max_dz_m``
    (anti-windup: a sole that loses contact cannot wind the integrator up).

    .. pydrake_system::

        name: FootForceDifferenceControl
        input_ports:
        - foot_positions
        - support
        - desired_zmp
        - foot_normal_forces
        output_ports:
        - foot_positions
    """

    def __init__(self, period_s: float, gain_m_per_ns: float, leak_s: float, *, swing_leak_s: float = 0.05,
                 max_dz_m: float = 0.01, min_load_n: float = 5.0, force_filter_s: float = 0.02):
        super().__init__()
        for name, v in (("period_s", period_s), ("gain_m_per_ns", gain_m_per_ns), ("leak_s", leak_s),
                        ("swing_leak_s", swing_leak_s), ("max_dz_m", max_dz_m), ("force_filter_s", force_filter_s)):
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"FootForceDifferenceControl {name}: must be > 0, got {v}")
        self._period, self._gain, self._leak = period_s, gain_m_per_ns, leak_s
        # The measured forces are low-passed first (their 50 Hz servo-contact mode would otherwise
        # be fed back: standing, the loop rang at 50 Hz).
        self._alpha = min(1.0, period_s / force_filter_s)
        self._swing_leak, self._max_dz, self._min_load = swing_leak_s, max_dz_m, min_load_n
        self.foot_positions_input = self.DeclareVectorInputPort("foot_positions", 6)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.foot_normal_forces_input = self.DeclareVectorInputPort("foot_normal_forces", 2)
        # [dz (m), filtered left normal force (N), filtered right normal force (N)]
        self._dz_index = self.DeclareDiscreteState(BasicVector([0.0, 0.0, 0.0]))
        self.foot_positions_output = self.DeclareVectorOutputPort(
            "foot_positions", 6, self._calc_feet,
            prerequisites_of_calc={self.xd_ticket(), self.foot_positions_input.ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def _calc_feet(self, context, output):
        dz = context.get_discrete_state(self._dz_index).GetAtIndex(0)
        p = self.foot_positions_input.Eval(context).tolist()
        p[2] += 0.5 * dz
        p[5] -= 0.5 * dz
        output.SetFromVector(p)

    def _update(self, context, discrete_state):
        dz, f_l, f_r = context.get_discrete_state(self._dz_index).get_value().tolist()
        s = Support(*self.support_input.Eval(context).tolist())
        m_l, m_r = self.foot_normal_forces_input.Eval(context).tolist()
        f_l += self._alpha * (m_l - f_l)
        f_r += self._alpha * (m_r - f_r)
        if s.left_down > 0.5 and s.right_down > 0.5 and f_l + f_r > self._min_load:
            share = desired_left_share(self.desired_zmp_input.Eval(context), s.foot_xy(0), s.foot_xy(1))
            rate = force_difference_rate(dz, share, f_l, f_r, self._gain, self._leak)
        else:
            rate = -dz / self._swing_leak
        dz = min(max(dz + self._period * rate, -self._max_dz), self._max_dz)
        discrete_state.get_mutable_vector(self._dz_index).SetFromVector([dz, f_l, f_r])
