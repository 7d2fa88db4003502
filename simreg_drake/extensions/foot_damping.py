"""Beyond the paper: foot damping control, the soles' ankles turned so their pressure goes where the desired ZMP asks.

On uneven ground the controller's flat soles stand on three corners or
rock on two, and a position-servoed ankle then tilts the whole robot with
its sole.  This block turns each grounded sole's orientation target (the
IK observer's ``sole_pitch`` and ``sole_roll``) so the sole's measured
centre of pressure moves toward its desired one (Kajita et al., "Biped
walking stabilization based on linear inverted pendulum tracking", IROS
2010, foot damping control): the kernels are :mod:`simreg_drake.core.foot_damping`.
"""

from __future__ import annotations

import math

from pydrake.systems.framework import BasicVector, LeafSystem

from ..core.foot_damping import damping_rates, desired_sole_cop, measured_sole_cop
from ..core.gait import SUPPORT_SIZE, Support
from ..errors import ConfigError


class FootDampingControl(LeafSystem):
    """Each grounded sole's pitch and roll targets turned by foot damping control (rad, the sole's own axes).

    Discrete state [pitch left, pitch right, roll left, roll right] (rad),
    updated every ``period_s`` (explicit Euler of
    :func:`~simreg_drake.core.foot_damping.damping_rates`) from the
    measured ``foot_wrenches`` (each foot's [F_z (N), M_x, M_y (N m)] in its
    sole frame, about the frame's origin on the sole's bottom face), the
    ``desired_zmp`` (m, world) and the controller's ``support``:

    * a sole down in single support and carrying more than ``min_load_n``:
      pitch and roll, its desired centre of pressure the desired ZMP's
      nearest point of the controller's sole (``toe_m``, ``heel_m``,
      ``side_m``);
    * a sole down in double support: roll only, with that same desired
      centre of pressure (the pitch is held: the desired ZMP between the
      feet would otherwise pitch the rear sole onto its toe, a toe-off the
      legs' reach at the longer strides does not allow);
    * a sole in the air: both angles return to level with ``return_s`` (s),
      so it lands flat.

    Each angle stays within ``limit_rad`` (the correction saturates there,
    the ankle's range the control may use).  ``sole_pitch`` is the optional
    upstream pitch (a slope's, the toe-off's; rad) plus the state's pitch;
    ``sole_roll`` the state's roll.

    .. pydrake_system::

        name: FootDampingControl
        input_ports:
        - foot_wrenches
        - desired_zmp
        - support
        - sole_pitch (optional)
        output_ports:
        - sole_pitch
        - sole_roll
    """

    def __init__(self, period_s: float, damping_nms_per_rad: float, leak_s: float, limit_rad: float, *,
                 toe_m: float, heel_m: float, side_m: float, min_load_n: float = 5.0, return_s: float = 0.05):
        super().__init__()
        for name, v in (("period_s", period_s), ("damping_nms_per_rad", damping_nms_per_rad), ("leak_s", leak_s),
                        ("limit_rad", limit_rad), ("toe_m", toe_m), ("heel_m", heel_m), ("side_m", side_m),
                        ("min_load_n", min_load_n), ("return_s", return_s)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"FootDampingControl {name}: must be > 0, got {v!r}")
        self._period, self._damping, self._leak, self._limit = period_s, damping_nms_per_rad, leak_s, limit_rad
        self._sole = (toe_m, heel_m, side_m)
        self._min_load = min_load_n
        self._return = min(1.0, period_s / return_s)
        self.foot_wrenches_input = self.DeclareVectorInputPort("foot_wrenches", 6)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        self.sole_pitch_input = self.DeclareVectorInputPort("sole_pitch", 2)
        self._angles_index = self.DeclareDiscreteState(BasicVector([0.0, 0.0, 0.0, 0.0]))
        self.sole_pitch_output = self.DeclareVectorOutputPort(
            "sole_pitch", 2, self._calc_pitch, prerequisites_of_calc={self.xd_ticket(), self.sole_pitch_input.ticket()})
        self.sole_roll_output = self.DeclareVectorOutputPort(
            "sole_roll", 2, self._calc_roll, prerequisites_of_calc={self.xd_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def angles(self, context) -> list:
        """[pitch left, pitch right, roll left, roll right] (rad) of ``context``."""
        return context.get_discrete_state(self._angles_index).get_value().tolist()

    def _calc_pitch(self, context, output):
        pl, pr = self.angles(context)[0:2]
        if self.sole_pitch_input.HasValue(context):
            ul, ur = self.sole_pitch_input.Eval(context).tolist()
            pl, pr = pl + ul, pr + ur
        output.SetFromVector((pl, pr))

    def _calc_roll(self, context, output):
        output.SetFromVector(self.angles(context)[2:4])

    def _update(self, context, discrete_state):
        a = self.angles(context)
        s = Support(*self.support_input.Eval(context).tolist())
        down = (s.left_down > 0.5, s.right_down > 0.5)
        single = down[0] != down[1]
        wrenches = None
        lim = self._limit
        for k in (0, 1):
            pitch, roll = a[k], a[2 + k]
            if not down[k]:
                pitch -= self._return * pitch
                roll -= self._return * roll
            else:
                if wrenches is None:
                    wrenches = self.foot_wrenches_input.Eval(context).tolist()
                    zx, zy = self.desired_zmp_input.Eval(context).tolist()
                fz, mx, my = wrenches[3 * k:3 * k + 3]
                if fz > self._min_load:
                    fx, fy = s.foot_xy(k)
                    yaw = s.left_yaw if k == 0 else s.right_yaw
                    desired = desired_sole_cop(zx, zy, fx, fy, yaw, *self._sole)
                    d_pitch, d_roll = damping_rates(pitch, roll, fz, measured_sole_cop(fz, mx, my), desired,
                                                    self._damping, self._leak)
                    if single:
                        pitch = min(max(pitch + self._period * d_pitch, -lim), lim)
                    roll = min(max(roll + self._period * d_roll, -lim), lim)
            a[k], a[2 + k] = pitch, roll
        discrete_state.get_mutable_vector(self._angles_index).SetFromVector(a)
