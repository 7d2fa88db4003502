"""Coupled support-state / goal-state transition (section III, eq. 11)."""

import math

from pydrake.systems.framework import BasicVector, LeafSystem

from ..core.gait import (DOUBLE, LEFT, RIGHT, SETTLED, SINGLE, STOPPING, WALKING,
                         GaitState)
from ..core.polygon import Sole, inside_edges, sole_edges
from ..core.swing import landing_radius, swing_progress


class GaitTransition(LeafSystem):
    """Which soles are on the ground, which foot pivots, and the referential COM.

    Discrete state: a :class:`~simreg_drake.core.gait.GaitState`, updated
    every ``period_s`` by these rules (no clock, no walking period):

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
      >= ``contact_touchdown_theta``.  It stands where it landed, becomes
      the pivoting foot, and the step count increases.
    * **Goal state**, eq. (11): ref x = x_S + r s, ref y = y_S on the pivot.
      In the ``modified`` reading the lateral reference is blended with the
      swing progress, ref y = (1 - theta) y_S + theta y_K0, so it reaches the
      landing foot at touchdown instead of jumping there (docs/paper.md,
      "Readings").
    * **Stop**: after ``steps`` touchdowns the reference goes to the feet
      midpoint (``literal``), or first to (midpoint x, landed foot y) and
      to the midpoint once the COM is slower than ``settle_speed_mps``
      (``modified``).

    ``touchdown`` is 1 during the tick whose update lands the foot, so the
    simulated regulator can reset its ZMP in the same tick.  ``support`` is
    the gait state's :class:`~simreg_drake.core.gait.Support`, kept as a
    discrete state group of its own that the update writes with the gait
    state (so that port, read by half the Diagram, is a state output port:
    no Python call to read it).  Arguments:
    ``sole`` the controller's sole rectangle, ``stride_m`` s and ``r`` of
    eq. (10)-(11), ``initial_feet`` ((left x, y), (right x, y)) in m,
    ``first_swing_foot`` ``"left"`` or ``"right"``.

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

    def __init__(self, *, sole: Sole, stride_m: float, r: float, steps: int, initial_feet,
                 first_swing_foot: str = "right", modified_reading: bool = True, settle_speed_mps: float = 0.05,
                 period_s: float = 0.001, contact_touchdown_theta: float = 1.0):
        super().__init__()
        self._sole = tuple(sole)
        self._stride, self._r, self._steps = float(stride_m), float(r), int(steps)
        self._initial_feet = tuple(tuple(float(v) for v in xy) for xy in initial_feet)
        self._first_pivot = LEFT if first_swing_foot == "right" else RIGHT
        self._modified = bool(modified_reading)
        self._settle_speed = float(settle_speed_mps)
        self._contact_theta = float(contact_touchdown_theta)
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.filtered_foot_positions_input = self.DeclareVectorInputPort("filtered_foot_positions", 4)
        # Optional (the full body): which feet the plant reports on the ground, 1/0 (left, right).
        self.foot_contact_input = self.DeclareVectorInputPort("foot_contact", 2)
        g0 = self.initial_gait_state()
        self._state_index = self.DeclareDiscreteState(BasicVector(list(g0)))
        self._support_index = self.DeclareDiscreteState(BasicVector(list(g0.support())))
        xd = {self.xd_ticket()}
        feet = {self.filtered_foot_positions_input.ticket(), self.foot_contact_input.ticket()}
        self.gait_state_output = self.DeclareStateOutputPort("gait_state", self._state_index)
        self.reference_com_output = self.DeclareVectorOutputPort(
            "reference_com", 2, self._calc_reference_com, prerequisites_of_calc=xd | feet)
        self.support_output = self.DeclareStateOutputPort("support", self._support_index)
        self.touchdown_output = self.DeclareVectorOutputPort(
            "touchdown", 1, self._calc_touchdown, prerequisites_of_calc=xd | feet)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    # ------------------------------------------------------------------ state
    def initial_gait_state(self) -> GaitState:
        """Both feet down at ``initial_feet``, the non-swinging foot pivots, eq. (11) reference."""
        (lx, ly), (rx, ry) = self._initial_feet
        g = GaitState(phase=DOUBLE, pivot=float(self._first_pivot), left_x=lx, left_y=ly, right_x=rx, right_y=ry,
                      kick0_x=0.0, kick0_y=0.0, radius=0.0, steps_done=0.0, stage=WALKING, ref_x=0.0, ref_y=0.0)
        if self._steps == 0:
            return g._replace(stage=SETTLED)
        return self._walking_reference(g)

    def set_gait_state(self, context, gait: GaitState) -> None:
        """Write ``gait`` into ``context``, with the support group that follows from it."""
        context.SetDiscreteState(self._state_index, list(gait))
        context.SetDiscreteState(self._support_index, list(GaitState(*gait).support()))

    def _walking_reference(self, g: GaitState) -> GaitState:
        sx, sy = g.foot_xy(g.pivot_foot)
        return g._replace(ref_x=sx + self._r * self._stride, ref_y=sy)  # eq. (11)

    def _state(self, context) -> GaitState:
        # The 1 kHz calcs read the state once as floats (numpy scalars cost more than the arithmetic).
        return GaitState(*context.get_discrete_state(self._state_index).get_value().tolist())

    def _progress(self, g: GaitState, feet) -> float:
        k = g.kicking_foot
        return swing_progress(feet[2 * k:2 * k + 2], g.kick0_xy, g.radius)

    def _lands(self, g: GaitState, feet, context) -> bool:
        if not g.is_single:
            return False
        theta = self._progress(g, feet)
        if theta >= 1.0:
            return True
        if theta < self._contact_theta or not self.foot_contact_input.HasValue(context):
            return False
        return self.foot_contact_input.Eval(context)[g.kicking_foot] > 0.5

    # ---------------------------------------------------------------- outputs
    def _calc_reference_com(self, context, output):
        g = self._state(context)
        ref_y = g.ref_y
        if self._modified and g.is_single and g.stage == WALKING:
            theta = self._progress(g, self.filtered_foot_positions_input.Eval(context).tolist())
            ref_y = (1.0 - theta) * g.ref_y + theta * g.kick0_y
        output.SetFromVector((g.ref_x, ref_y))

    def _calc_touchdown(self, context, output):
        g = self._state(context)
        lands = self._lands(g, self.filtered_foot_positions_input.Eval(context).tolist(), context)
        output.SetAtIndex(0, 1.0 if lands else 0.0)

    # ----------------------------------------------------------------- update
    def _update(self, context, discrete_state):
        # discrete_state arrives holding the current state: a tick that changes
        # nothing (most of them) returns without writing.
        g = self._state(context)
        if g.is_single:
            feet = self.filtered_foot_positions_input.Eval(context).tolist()
            if not self._lands(g, feet, context):
                return
            k = g.kicking_foot
            g = g.with_foot(k, feet[2 * k:2 * k + 2])._replace(phase=DOUBLE, pivot=float(k),
                                                               steps_done=g.steps_done + 1)
            if g.steps_done < self._steps:
                g = self._walking_reference(g)
            else:
                mid_x, mid_y = g.feet_midpoint()
                if self._modified:
                    g = g._replace(stage=STOPPING, ref_x=mid_x, ref_y=g.foot_xy(k)[1])
                else:
                    g = g._replace(stage=SETTLED, ref_x=mid_x, ref_y=mid_y)
        elif g.stage == WALKING:
            p = g.pivot_foot
            px, py = g.foot_xy(p)
            sole = sole_edges(px, py, *self._sole)
            # A step is needed only while eq. (11) puts the reference outside the
            # pivot sole ("locating ref p_G out of the supporting region on
            # purpose"); otherwise the pivot alone can hold the COM there.
            zx, zy = self.desired_zmp_input.Eval(context).tolist()
            if not (inside_edges(sole, zx, zy) and not inside_edges(sole, g.ref_x, g.ref_y)):
                return
            kx, ky = g.foot_xy(1 - p)
            g = g._replace(phase=SINGLE, kick0_x=kx, kick0_y=ky, radius=landing_radius(px, kx, self._stride))
        elif g.stage == STOPPING:
            vx, vy = self.com_state_input.Eval(context).tolist()[2:4]
            if not math.hypot(vx, vy) < self._settle_speed:
                return
            mid_x, mid_y = g.feet_midpoint()
            g = g._replace(stage=SETTLED, ref_x=mid_x, ref_y=mid_y)
        else:
            return
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(g)
        discrete_state.get_mutable_vector(self._support_index).SetFromVector(g.support())
