"""Beyond the paper: toe-off, the rear sole's heel lifting in double support (``toe_off_max_deg``).

A flat-footed walk at a constant COM height reaches mighty's stride limit
when the rear leg, at its hip-extension limit, is straight while the COM
passes over the front foot (docs/full_body.md).  Lifting the rear heel
about the sole's toe edge raises and advances the rear ankle: with the
heel up 20 deg the COM may be 3 - 4 cm further ahead of the rear footprint
(measured with the IK).  :class:`ToeOff` does it and tells the others:

* **When.**  In double support the rear foot (the one that lifts next)
  pitches about its toe edge, ``edge_m`` ahead of its sole frame, by
  phi* = ``max_rad`` * smoothstep((d - ``start_m``) / (``full_m`` - ``start_m``)),
  d = desired COM x - the rear footprint's x, rate-bounded to ``rate_radps``.
  It starts only once the desired ZMP is ahead of that toe edge (where the
  lifted foot can still carry it); the pivot sole stays flat, and once the
  walk stops (its last touchdown) the heel comes down.
* **Support.**  While a grounded foot's heel is up, its support is its toe
  edge only: ``toe_off`` flags it for
  :class:`~simreg_drake.blocks.zmp_saturator.ZmpSaturator`, which then
  saturates the desired ZMP on the hull of that edge and the other sole.
* **The IK's targets.**  The sole frame of a foot pitched by phi about the
  toe edge lies at (e (1 - cos phi), 0, e sin phi) from its flat footprint
  (e = ``edge_m``): ``foot_positions`` adds that offset and ``sole_pitch``
  gives phi (the IK's ``sole_pitch`` input, positive toe down).
* **The swing starts from the pitched sole.**  At lift-off the kicking
  foot keeps its pitch and offset and loses them over the first
  ``unpitch_theta`` of its swing progress theta (eq. 10), smoothstepped, so
  its target is continuous at lift-off and flat well before it lands.

Discrete state: the two feet's pitch phi and their pitch at lift-off,
updated every ``period_s``; the outputs are functions of the state (and,
for ``foot_positions``, of the controller's foot positions).
"""

import math

from pydrake.systems.framework import BasicVector, LeafSystem

from ..core.gait import GAIT_STATE_SIZE, WALKING, GaitState
from ..core.swing import smoothstep, swing_progress
from ..core.toe_off import heel_lift_target, pitched_offset
from ..errors import ConfigError


class ToeOff(LeafSystem):
    """The rear heel lifted about the toe edge in double support (module docstring).

    .. pydrake_system::

        name: ToeOff
        input_ports:
        - gait_state
        - desired_com
        - desired_zmp
        - foot_positions
        output_ports:
        - foot_positions
        - sole_pitch
        - toe_off
    """

    def __init__(self, *, edge_m: float, start_m: float, full_m: float, max_rad: float, rate_radps: float = 3.0,
                 unpitch_theta: float = 0.3, period_s: float = 0.001):
        super().__init__()
        for name, v in (("edge_m", edge_m), ("full_m", full_m), ("max_rad", max_rad), ("rate_radps", rate_radps),
                        ("unpitch_theta", unpitch_theta), ("period_s", period_s)):
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"ToeOff {name}: must be > 0, got {v}")
        if not (math.isfinite(start_m) and 0.0 <= start_m < full_m):
            raise ConfigError(f"ToeOff start_m: must be in [0, full_m = {full_m}) m, got {start_m}")
        if max_rad >= 1.0:
            raise ConfigError(f"ToeOff max_rad: must be below 1 rad, got {max_rad}")
        self._edge, self._start, self._full, self._max = float(edge_m), float(start_m), float(full_m), float(max_rad)
        self._step = float(rate_radps) * period_s
        self._unpitch = float(unpitch_theta)
        self.gait_state_input = self.DeclareVectorInputPort("gait_state", GAIT_STATE_SIZE)
        self.desired_com_input = self.DeclareVectorInputPort("desired_com", 3)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.foot_positions_input = self.DeclareVectorInputPort("foot_positions", 6)
        # [phi left, phi right, phi at lift-off left, right] (rad)
        self._state_index = self.DeclareDiscreteState(BasicVector([0.0, 0.0, 0.0, 0.0]))
        xd = {self.xd_ticket()}
        self.foot_positions_output = self.DeclareVectorOutputPort(
            "foot_positions", 6, self._calc_feet, prerequisites_of_calc=xd | {self.foot_positions_input.ticket()})
        self.sole_pitch_output = self.DeclareVectorOutputPort(
            "sole_pitch", 2, lambda c, o: o.SetFromVector(self._phi(c)), prerequisites_of_calc=xd)
        self.toe_off_output = self.DeclareVectorOutputPort(
            "toe_off", 2, self._calc_toe_off, prerequisites_of_calc=xd | {self.gait_state_input.ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    @property
    def edge_m(self) -> float:
        """The toe edge's distance (m) ahead of the sole frame: the pivot of the heel lift."""
        return self._edge

    def _phi(self, context):
        return context.get_discrete_state(self._state_index).get_value()[0:2].tolist()

    def _calc_feet(self, context, output):
        phi = self._phi(context)
        p = self.foot_positions_input.Eval(context).tolist()
        for k in (0, 1):
            if phi[k] != 0.0:
                dx, dz = pitched_offset(phi[k], self._edge)
                p[3 * k] += dx
                p[3 * k + 2] += dz
        output.SetFromVector(p)

    def _calc_toe_off(self, context, output):
        phi = self._phi(context)
        down = GaitState(*self.gait_state_input.Eval(context).tolist()).grounded()
        output.SetFromVector([1.0 if down[k] and phi[k] > 0.0 else 0.0 for k in (0, 1)])

    def _update(self, context, discrete_state):
        phi_l, phi_r, lift_l, lift_r = context.get_discrete_state(self._state_index).get_value().tolist()
        phi, lift = [phi_l, phi_r], [lift_l, lift_r]
        g = GaitState(*self.gait_state_input.Eval(context).tolist())
        k = g.kicking_foot
        if g.is_single:
            # The kicking foot loses its lift-off pitch over the first part of its swing; the pivot is flat.
            feet = self.foot_positions_input.Eval(context).tolist()
            theta = swing_progress(feet[3 * k:3 * k + 2], g.kick0_xy, g.radius)
            phi[k] = lift[k] * (1.0 - smoothstep(theta / self._unpitch))
            phi[1 - k] = 0.0
        else:
            rear_x, _ = g.foot_xy(k)
            front_x, _ = g.foot_xy(1 - k)
            target = 0.0
            if rear_x < front_x and g.stage == WALKING:  # a step is under way: the kicking foot is behind
                d = float(self.desired_com_input.Eval(context)[0]) - rear_x
                target = heel_lift_target(d, self._start, self._full, self._max)
                # Start only with the desired ZMP ahead of the toe edge (the lifted foot's only support).
                if phi[k] == 0.0 and float(self.desired_zmp_input.Eval(context)[0]) < rear_x + self._edge:
                    target = 0.0
            phi[k] = min(max(target, phi[k] - self._step), phi[k] + self._step)
            phi[1 - k] = max(0.0, phi[1 - k] - self._step)
            lift = [phi[0], phi[1]]
        discrete_state.get_mutable_vector(self._state_index).SetFromVector([*phi, *lift])
