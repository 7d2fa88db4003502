"""Coupled support-state / goal-state transition (section III, eq. 11)."""

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from . import gait_state as gs
from .config import WalkConfig
from .kernels import inside_edges, landing_radius, sole_edges, swing_progress
from .zmp_saturator import SUPPORT_SIZE


class GaitTransition(LeafSystem):
    """Which soles are on the ground, which foot pivots, and the referential COM.

    Discrete state: the gait-state vector of :mod:`simreg_drake.gait_state`,
    updated every control tick by these rules (no clock, no walking period):

    * **Lift-off** (double -> single support): while steps remain and the
      reference is outside the pivoting sole (a step is needed), the kicking
      foot lifts when the desired ZMP is inside the pivoting sole (section
      II-B, "ZMP is required to be within the pivoting sole ... in order to
      detach the kicking foot").  p_K0 and the landing radius
      |x_S - x_K0 + s| of eq. (10) are stored.
    * **Touchdown** (single -> double): when the filtered swing foot has
      travelled the landing radius, theta of eq. (10) = 1, i.e. when eq. (9)
      brings it back to the ground; or, with the optional ``foot_contact``
      input connected (the full body: 1 for a foot the plant reports on the
      ground), as soon as the swinging foot touches the ground once theta
      >= ``full_body.contact_touchdown_theta``.  It stands where it landed, becomes the
      pivoting foot, and the step count increases.
    * **Goal state**, eq. (11): ref x = x_S + r s, ref y = y_S on the pivot.
      In the ``modified`` reading the lateral reference is blended with the
      swing progress, ref y = (1 - theta) y_S + theta y_K0, so it reaches the
      landing foot at touchdown instead of jumping there (README, "Readings").
    * **Stop**: after ``steps`` touchdowns the reference goes to the feet
      midpoint (``literal``), or first to (midpoint x, landed foot y) and
      to the midpoint once the COM is slower than ``settle_speed_mps``
      (``modified``).

    ``touchdown`` is 1 during the tick whose update lands the foot, so the
    simulated regulator can reset its ZMP in the same tick.

    .. pydrake_system::

        name: GaitTransition
        input_ports:
        - com_state
        - desired_zmp
        - filtered_foot_positions
        - foot_contact (optional)
        output_ports:
        - gait_state
        - reference_com
        - support
        - touchdown
    """

    def __init__(self, config: WalkConfig):
        super().__init__()
        config.validate()
        self._cfg = config
        self._sole = (config.sole_toe_m, config.sole_heel_m, config.sole_side_m)
        self._modified = config.reading == "modified"
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.filtered_foot_positions_input = self.DeclareVectorInputPort("filtered_foot_positions", 4)
        # Optional (the full body): which feet the plant reports on the ground, 1/0 (left, right).
        self.foot_contact_input = self.DeclareVectorInputPort("foot_contact", 2)
        self._contact_theta = config.full_body.contact_touchdown_theta
        self._state_index = self.DeclareDiscreteState(BasicVector(self.initial_gait_state()))
        xd = {self.xd_ticket()}
        feet = {self.filtered_foot_positions_input.ticket(), self.foot_contact_input.ticket()}
        self.gait_state_output = self.DeclareStateOutputPort("gait_state", self._state_index)
        self.reference_com_output = self.DeclareVectorOutputPort(
            "reference_com", 2, self._calc_reference_com, prerequisites_of_calc=xd | feet)
        self.support_output = self.DeclareVectorOutputPort(
            "support", SUPPORT_SIZE, self._calc_support, prerequisites_of_calc=xd)
        self.touchdown_output = self.DeclareVectorOutputPort(
            "touchdown", 1, self._calc_touchdown, prerequisites_of_calc=xd | feet)
        self.DeclarePeriodicDiscreteUpdateEvent(config.control_period_s, 0.0, self._update)

    # ------------------------------------------------------------------ state
    def initial_gait_state(self) -> np.ndarray:
        """Both feet down at (0, +-foot_y), the non-swinging foot pivots, eq. (11) reference."""
        c = self._cfg
        g = np.zeros(gs.SIZE)
        g[gs.PHASE] = gs.DOUBLE
        g[gs.PIVOT] = gs.LEFT if c.first_swing_foot == "right" else gs.RIGHT
        g[gs.LEFT_X:gs.LEFT_Y + 1] = (0.0, c.foot_y_m)
        g[gs.RIGHT_X:gs.RIGHT_Y + 1] = (0.0, -c.foot_y_m)
        if c.steps == 0:
            g[gs.STAGE] = gs.SETTLED
            g[gs.REF_X:gs.REF_Y + 1] = 0.0, 0.0
        else:
            self._set_walking_reference(g)
        return g

    def _set_walking_reference(self, g):
        s = gs.foot_xy(g, gs.pivot(g))
        g[gs.REF_X] = s[0] + self._cfg.r * self._cfg.stride_m  # eq. (11)
        g[gs.REF_Y] = s[1]

    def _progress(self, g, feet) -> float:
        k = gs.kicking(g)
        return swing_progress(feet[2 * k:2 * k + 2], g[gs.KICK0_X:gs.KICK0_Y + 1], g[gs.RADIUS])

    def _lands(self, g, feet, context) -> bool:
        if not gs.is_single(g):
            return False
        theta = self._progress(g, feet)
        if theta >= 1.0:
            return True
        if theta < self._contact_theta or not self.foot_contact_input.HasValue(context):
            return False
        return self.foot_contact_input.Eval(context)[gs.kicking(g)] > 0.5

    # ---------------------------------------------------------------- outputs
    # The 1 kHz calcs read the state once as a list of floats (numpy scalars
    # cost more than the arithmetic here) and write only what changes.
    def _calc_reference_com(self, context, output):
        g = context.get_discrete_state(self._state_index).get_value().tolist()
        ref_y = g[gs.REF_Y]
        if self._modified and g[gs.PHASE] > 0.5 and g[gs.STAGE] == gs.WALKING:
            theta = self._progress(g, self.filtered_foot_positions_input.Eval(context).tolist())
            ref_y = (1.0 - theta) * g[gs.REF_Y] + theta * g[gs.KICK0_Y]
        output.SetFromVector((g[gs.REF_X], ref_y))

    def _calc_support(self, context, output):
        g = context.get_discrete_state(self._state_index).get_value().tolist()
        left, right = gs.grounded(g)
        output.SetFromVector(g[gs.LEFT_X:gs.RIGHT_Y + 1] + [float(left), float(right)])

    def _calc_touchdown(self, context, output):
        g = context.get_discrete_state(self._state_index).get_value().tolist()
        lands = self._lands(g, self.filtered_foot_positions_input.Eval(context).tolist(), context)
        output.SetAtIndex(0, 1.0 if lands else 0.0)

    # ----------------------------------------------------------------- update
    def _update(self, context, discrete_state):
        # discrete_state arrives holding the current state: a tick that changes
        # nothing (most of them) returns without writing.
        g = context.get_discrete_state(self._state_index).get_value().tolist()
        c = self._cfg
        if gs.is_single(g):
            feet = self.filtered_foot_positions_input.Eval(context).tolist()
            if not self._lands(g, feet, context):
                return
            k = gs.kicking(g)
            g[gs.LEFT_X + 2 * k:gs.LEFT_X + 2 * k + 2] = feet[2 * k:2 * k + 2]
            g[gs.PHASE] = gs.DOUBLE
            g[gs.PIVOT] = k
            g[gs.STEPS_DONE] += 1
            if g[gs.STEPS_DONE] < c.steps:
                self._set_walking_reference(g)
            else:
                mid_x, mid_y = 0.5 * (g[gs.LEFT_X] + g[gs.RIGHT_X]), 0.5 * (g[gs.LEFT_Y] + g[gs.RIGHT_Y])
                if self._modified:
                    g[gs.STAGE] = gs.STOPPING
                    g[gs.REF_X], g[gs.REF_Y] = mid_x, g[gs.LEFT_Y + 2 * k]
                else:
                    g[gs.STAGE] = gs.SETTLED
                    g[gs.REF_X], g[gs.REF_Y] = mid_x, mid_y
        elif g[gs.STAGE] == gs.WALKING:
            p = gs.pivot(g)
            sole = sole_edges(g[gs.LEFT_X + 2 * p], g[gs.LEFT_Y + 2 * p], *self._sole)
            # A step is needed only while eq. (11) puts the reference outside the
            # pivot sole ("locating ref p_G out of the supporting region on
            # purpose"); otherwise the pivot alone can hold the COM there.
            zx, zy = self.desired_zmp_input.Eval(context).tolist()
            if not (inside_edges(sole, zx, zy) and not inside_edges(sole, g[gs.REF_X], g[gs.REF_Y])):
                return
            k = 1 - p
            g[gs.PHASE] = gs.SINGLE
            g[gs.KICK0_X:gs.KICK0_Y + 1] = g[gs.LEFT_X + 2 * k:gs.LEFT_X + 2 * k + 2]
            g[gs.RADIUS] = landing_radius(g[gs.LEFT_X + 2 * p], g[gs.LEFT_X + 2 * k], c.stride_m)
        elif g[gs.STAGE] == gs.STOPPING:
            vx, vy = self.com_state_input.Eval(context).tolist()[2:4]
            if not math.hypot(vx, vy) < c.settle_speed_mps:
                return
            g[gs.STAGE] = gs.SETTLED
            g[gs.REF_X], g[gs.REF_Y] = 0.5 * (g[gs.LEFT_X] + g[gs.RIGHT_X]), 0.5 * (g[gs.LEFT_Y] + g[gs.RIGHT_Y])
        else:
            return
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(g)
