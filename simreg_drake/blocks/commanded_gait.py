"""The support-state / goal-state transition of walk-anywhere: eq. (11) realigned with a commanded walk.

The paper (section III): "in cases where the robot changes the orientation,
x- and y-axes are again realigned with respect to the moving direction".
:class:`CommandedGaitTransition` is the gait transition of Fig. 8 with the
rules of docs/walk_anywhere.md ("The rules"): the next step comes from the
step planner (:func:`~simreg_drake.core.command.plan_step`) for the
``walk_command`` input, eq. (11), (10) and the lift-off and touchdown rules
are evaluated in the pivot sole's heading frame, and the soles turn.  No
clock, no walking period: the walk still emerges from the two transitions.
"""

import math

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from ..core.command import (WALK_COMMAND_SIZE, StepLimits, WalkCommand, advance_commanded_body, body_frame,
                            capped_lag, plan_step)
from ..core.gait import DOUBLE, LEFT, SETTLED, SINGLE, STOPPING, WALKING, GaitState
from ..core.heading import (Pose2, angle_difference, compose, feet_heading, pose_swing_progress, realigned_reference,
                            rotated_sole_edges, timed_swing_progress, to_heading, to_world)
from ..core.polygon import Sole, inside_edges

_STAY = ("stay",)
_LAND = ("land",)
_CONTACT = ("contact",)  # a touchdown on the full body's contact before theta = 1
_LIFT = ("lift",)
# ("plan", gait): the gait state with a re-planned reference or landing (no phase change).


def reference_stride(stride_u: float, stride_w: float, kicking_left: bool) -> tuple:
    """Eq. (11)'s s for the reference: the lateral part of a leading side step dropped (m, m).

    Moving the COM toward the kicking foot would load the foot that must
    lift, and the lift-off would never come (docs/walk_anywhere.md, rule 1).
    """
    leading = (stride_w > 0.0) if kicking_left else (stride_w < 0.0)
    return stride_u, (0.0 if leading else stride_w)


def continuous_yaw(yaw: float, near: float) -> float:
    """``yaw`` moved by whole turns to within pi of ``near`` (rad): the gait state's yaws never jump 2 pi."""
    return near + angle_difference(yaw, near)


class CommandedGaitTransition(LeafSystem):
    """Which soles are on the ground, where the next step goes, and the referential COM, on command.

    Discrete state: a :class:`~simreg_drake.core.gait.GaitState` with
    ``commanded`` = 1 and the soles' yaws, updated every ``period_s``:

    * **Double support**: every tick the step planner plans the next step
      for the ``walk_command`` (:class:`~simreg_drake.core.command.WalkCommand`).
      A step: eq. (11) realigned, ref = p_S + r R(yaw_S) s (the lateral part
      of a leading side step dropped, :func:`reference_stride`), and the
      kicking foot lifts when the desired ZMP is inside the pivot's turned
      sole (the paper's lift-off rule; its second condition, the reference
      outside the sole, is dropped: a turn in place must still step) and,
      with ``liftoff_capture_margin_m`` >= 0, the COM's capture point
      (``omega`` in 1/s) is within that margin of the pivot sole across its
      heading (a robot whose COM lags its ZMP lifts only once its weight is
      on the pivot).  No
      step (stopped, or the goal reached): the two-stage stop of the
      ``modified`` reading in the feet's heading frame, ref = (feet
      midpoint along the heading, the landed foot across it), then the
      midpoint once the COM is slower than ``settle_speed_mps``.
    * **Single support**: until the swing progress reaches
      ``replan_before_theta`` the landing follows the command (planned
      again from the pivot and the lift-off pose).  Touchdown when theta of
      eq. (10) with yaw (:func:`~simreg_drake.core.heading.pose_swing_progress`,
      the yaw weighted by the sole's half length, and at most the elapsed
      fraction of ``min_swing_s``, so a short step still swings that long)
      reaches 1, or on the
      ``foot_contact`` input (optional, the full body) once theta >=
      ``contact_touchdown_theta``: the foot stands where it is, with the
      landing yaw (on contact: turned as it is), becomes the pivot, and the step's duration is kept (the
      velocity mode's step time).
    * **Reference in single support** (the ``modified`` reading's blend,
      realigned): for a step whose reference is outside the pivot sole,
      ref = to_world(pivot, r s_u, (1 - theta) r s_w + theta w_landing); a
      short step keeps its reference (on the pendulum it swings faster than
      the COM can follow a blend), unless ``blend_short_steps`` (with a
      minimum swing time: the full body, whose COM lags its reference,
      needs the lateral transfer spread over the swing).

    ``heading`` is the pivot sole's yaw (rad): the realigned frame the
    simulated regulator, the foot planner and eq. (11) work in.  ``touchdown`` and
    ``zmp_reset`` as in :class:`~simreg_drake.blocks.gait_transition.GaitTransition`.
    Arguments: ``sole``, ``r`` of eq. (11), ``limits``
    (:class:`~simreg_drake.core.command.StepLimits`), ``initial_feet``
    ((left x, y), (right x, y), m, yaw 0), ``initial_com_m`` (the
    reference at rest), ``first_swing_foot``.  ``steps`` of the paper's walk
    does not apply: the command says when to stop.

    .. pydrake_system::

        name: CommandedGaitTransition
        input_ports:
        - com_state
        - desired_zmp
        - simulated_zmp
        - filtered_foot_positions
        - filtered_foot_yaws
        - walk_command
        - foot_contact (optional)
        output_ports:
        - gait_state
        - reference_com
        - support
        - touchdown
        - zmp_reset
        - heading
    """

    def __init__(self, *, sole: Sole, r: float, limits: StepLimits, initial_feet, initial_com_m=(0.0, 0.0),
                 first_swing_foot: str = "right", settle_speed_mps: float = 0.05, period_s: float = 0.001,
                 contact_touchdown_theta: float = 1.0, replan_before_theta: float = 0.5, min_swing_s: float = 0.0,
                 liftoff_capture_margin_m: float = -1.0, omega: float = 6.0, catch_up: bool = True,
                 blend_short_steps: bool = False):
        super().__init__()
        self._sole = tuple(sole)
        self._r = float(r)
        self._limits = StepLimits(*limits)
        self._initial_feet = tuple(tuple(float(v) for v in xy) for xy in initial_feet)
        self._initial_com = tuple(float(v) for v in initial_com_m)
        self._first_pivot = LEFT if first_swing_foot == "right" else 1
        self._settle_speed = float(settle_speed_mps)
        self._contact_theta = float(contact_touchdown_theta)
        self._replan_theta = float(replan_before_theta)
        self._min_swing = float(min_swing_s)
        self._capture_margin = float(liftoff_capture_margin_m)
        self._omega = float(omega)
        self._catch_up = bool(catch_up)
        self._blend_short = bool(blend_short_steps)
        self._period = float(period_s)
        # The yaw weight of eq. (10) with yaw: the toe's travel when the sole turns.
        self._yaw_length = 0.5 * (self._sole[0] + self._sole[1])
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.simulated_zmp_input = self.DeclareVectorInputPort("simulated_zmp", 2)
        self.filtered_foot_positions_input = self.DeclareVectorInputPort("filtered_foot_positions", 4)
        self.filtered_foot_yaws_input = self.DeclareVectorInputPort("filtered_foot_yaws", 2)
        self.walk_command_input = self.DeclareVectorInputPort("walk_command", WALK_COMMAND_SIZE)
        self.foot_contact_input = self.DeclareVectorInputPort("foot_contact", 2)
        g0 = self.initial_gait_state()
        self._state_index = self.DeclareDiscreteState(BasicVector(list(g0)))
        self._support_index = self.DeclareDiscreteState(BasicVector(list(g0.support())))
        # The commanded body (velocity mode): the command integrated over time (x, y, yaw; started at the COM,
        # facing the feet, whenever the command changes), the walk's lag behind it taken at the last
        # touchdown (u, w, yaw, in the body frame), 1 while a velocity command is integrated, the COM's
        # offset across the body frame at the last touchdown (m), and the command it integrates (vx, vy, wz).
        self._body_index = self.DeclareDiscreteState(BasicVector([0.0] * 11))
        xd = {self.xd_ticket()}
        feet = {p.ticket() for p in (self.filtered_foot_positions_input, self.filtered_foot_yaws_input,
                                     self.foot_contact_input)}
        inputs = {p.ticket() for p in (self.com_state_input, self.desired_zmp_input, self.walk_command_input)}
        self.transition_cache = self.DeclareCacheEntry(
            "transition", ValueProducer(allocate=lambda: AbstractValue.Make(_STAY), calc=self._calc_transition),
            prerequisites_of_calc=xd | feet | inputs | {self.time_ticket()})
        self.gait_state_output = self.DeclareStateOutputPort("gait_state", self._state_index)
        self.reference_com_output = self.DeclareVectorOutputPort(
            "reference_com", 2, self._calc_reference_com, prerequisites_of_calc=xd | feet | {self.time_ticket()})
        self.support_output = self.DeclareStateOutputPort("support", self._support_index)
        self.touchdown_output = self.DeclareVectorOutputPort(
            "touchdown", 1, self._calc_touchdown, prerequisites_of_calc={self.transition_cache.ticket()})
        self.zmp_reset_output = self.DeclareVectorOutputPort(
            "zmp_reset", 2, self._calc_zmp_reset, prerequisites_of_calc={self.desired_zmp_input.ticket()})
        self.heading_output = self.DeclareVectorOutputPort("heading", 1, self._calc_heading,
                                                           prerequisites_of_calc=xd)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    # ------------------------------------------------------------------ state
    def initial_gait_state(self) -> GaitState:
        """Both feet down at ``initial_feet`` facing +x, at rest (settled), the reference on the COM."""
        (lx, ly), (rx, ry) = self._initial_feet
        cx, cy = self._initial_com
        return GaitState(phase=DOUBLE, pivot=float(self._first_pivot), left_x=lx, left_y=ly, right_x=rx,
                         right_y=ry, kick0_x=0.0, kick0_y=0.0, radius=0.0, steps_done=0.0, stage=SETTLED,
                         ref_x=cx, ref_y=cy, commanded=1.0)

    def set_gait_state(self, context, gait: GaitState) -> None:
        """Write ``gait`` into ``context``, with the support group that follows from it."""
        context.SetDiscreteState(self._state_index, list(gait))
        context.SetDiscreteState(self._support_index, list(GaitState(*gait).support()))

    def _state(self, context) -> GaitState:
        return GaitState(*context.get_discrete_state(self._state_index).get_value().tolist())

    def _foot_pose(self, g: GaitState, context) -> Pose2:
        """The kicking foot's filtered pose (x, y, yaw)."""
        k = g.kicking_foot
        feet = self.filtered_foot_positions_input.Eval(context).tolist()
        yaws = self.filtered_foot_yaws_input.Eval(context).tolist()
        return Pose2(feet[2 * k], feet[2 * k + 1], yaws[k])

    def progress(self, g: GaitState, foot_pose, t: float) -> float:
        """Theta of eq. (10) with yaw for the kicking foot at ``foot_pose`` at time ``t`` (s), at most the
        elapsed fraction of the minimum swing time (:func:`~simreg_drake.core.heading.timed_swing_progress`)."""
        return timed_swing_progress(pose_swing_progress(foot_pose, g.kick0_pose, g.landing_pose, self._yaw_length),
                                    t - g.liftoff_t, self._min_swing)

    def _body(self, g: GaitState) -> Pose2:
        """The walk's body frame: half the stance width beside the pivot, with its yaw."""
        p = g.pivot_foot
        return body_frame(g.foot_pose(p), p == LEFT, self._limits.stance_width_m)

    def commanded_body(self, context) -> tuple:
        """(the commanded body pose, the COM's lag behind it taken at the last touchdown (m, m, rad, in the
        body frame), active) of this context."""
        v = context.get_discrete_state(self._body_index).get_value().tolist()
        return Pose2(*v[0:3]), Pose2(*v[3:6]), v[6] > 0.5

    def _plan(self, g: GaitState, kicking, context):
        cmd = WalkCommand(*self.walk_command_input.Eval(context).tolist())
        p = g.pivot_foot
        lag = (0.0, 0.0, 0.0)
        if self._catch_up:
            _, last_lag, active = self.commanded_body(context)
            if active and not cmd.is_goal and not cmd.is_stop:
                lag = last_lag
        return plan_step(g.foot_pose(p), kicking, p != LEFT, cmd, g.last_step_s, self._limits, self._sole, lag)

    def _next_commanded_body(self, g_new: GaitState, landed: bool, context) -> list:
        """The commanded body's state after this tick (see the constructor's comment)."""
        cmd = WalkCommand(*self.walk_command_input.Eval(context).tolist())
        v = context.get_discrete_state(self._body_index).get_value().tolist()
        body, lag, active, last_w, last_cmd = Pose2(*v[0:3]), Pose2(*v[3:6]), v[6] > 0.5, v[7], v[8:11]
        if cmd.is_goal or cmd.is_stop:
            return [0.0] * 11
        now = [cmd.vx_mps, cmd.vy_mps, cmd.wz_radps]
        started = active and now == last_cmd
        if started and not landed:  # most ticks: the commanded body only moves on
            return [*advance_commanded_body(body, cmd, self._period), *lag, 1.0, last_w, *now]
        x, y = self.com_state_input.Eval(context).tolist()[0:2]
        b = self._body(g_new)
        u, w = to_heading(b, x, y)
        heading = feet_heading(g_new.foot_pose(LEFT), g_new.foot_pose(1)).yaw
        if not started:
            # A new command starts afresh at the walk: its COM, facing the feet.
            return [x, y, heading, 0.0, 0.0, 0.0, 1.0, w, *now]
        body = advance_commanded_body(body, cmd, self._period)
        # Where the walk is: forward, the COM (the body frame runs half a step ahead of it at a touchdown);
        # across, while the command walks sideways the COM too, its offset averaged over this touchdown and
        # the last (it sways to the other side at every touchdown), else the body frame (turning, the sway
        # is no lag); its heading, the feet's.
        here = compose(b, u, 0.5 * (w + last_w) if cmd.vy_mps != 0.0 else 0.0, 0.0)
        lag = capped_lag(here, Pose2(body.x, body.y, here.yaw + angle_difference(body.yaw, heading)),
                         self._limits)
        # Beyond what a step can catch up the commanded body is pulled back: no debt that would run on.
        pulled = compose(here, lag.x, lag.y, 0.0)
        return [pulled.x, pulled.y, heading + lag.yaw, *lag, 1.0, w, *now]

    # ------------------------------------------------------------- transition
    def _calc_transition(self, context, value):
        value.set_value(self._decide(context))

    def _decide(self, context) -> tuple:
        g = self._state(context)
        t = context.get_time()
        if g.is_single:
            foot = self._foot_pose(g, context)
            theta = self.progress(g, foot, t)
            if theta >= 1.0:
                return _LAND
            if theta >= self._contact_theta and self.foot_contact_input.HasValue(context) \
                    and self.foot_contact_input.Eval(context)[g.kicking_foot] > 0.5:
                return _CONTACT
            if g.stage != WALKING or theta >= self._replan_theta:
                return _STAY
            # The landing follows the command until mid-swing, so a new command acts in this step.
            plan = self._plan(g, g.kick0_pose, context)
            if not plan.step:
                return _STAY
            new = self._with_step(g, plan)
            return _STAY if new == g else ("plan", new)
        p, k = g.pivot_foot, g.kicking_foot
        pivot = g.foot_pose(p)
        plan = self._plan(g, g.foot_pose(k), context)
        if plan.step:
            su, sw = reference_stride(plan.stride_u_m, plan.stride_w_m, k == LEFT)
            rx, ry = realigned_reference(pivot, su, sw, self._r)  # eq. (11) realigned
            g2 = g._replace(stage=WALKING, ref_x=rx, ref_y=ry)
            zx, zy = self.desired_zmp_input.Eval(context).tolist()
            if inside_edges(rotated_sole_edges(*pivot, *self._sole), zx, zy) and self._capture_over(pivot, context):
                kick = g.foot_pose(k)
                g2 = self._with_step(g2._replace(phase=SINGLE, kick0_x=kick.x, kick0_y=kick.y,
                                                 kick0_yaw=kick.yaw, liftoff_t=t), plan)
                if g2.last_step_s <= 0.0:  # the first step: its duration counts from a nominal start
                    g2 = g2._replace(t_touchdown=t - self._limits.nominal_step_s)
                return ("lift", g2)
            return _STAY if g2 == g else ("plan", g2)
        # No step: the two-stage stop in the feet's heading frame.
        h = feet_heading(g.foot_pose(LEFT), g.foot_pose(1))
        if g.stage == WALKING:
            rx, ry = to_world(h, 0.0, to_heading(h, pivot.x, pivot.y)[1])
            return ("plan", g._replace(stage=STOPPING, ref_x=rx, ref_y=ry))
        if g.stage == STOPPING:
            vx, vy = self.com_state_input.Eval(context).tolist()[2:4]
            if math.hypot(vx, vy) < self._settle_speed:
                return ("plan", g._replace(stage=SETTLED, ref_x=h.x, ref_y=h.y))
            return _STAY
        g2 = g._replace(ref_x=h.x, ref_y=h.y)
        return _STAY if g2 == g else ("plan", g2)

    def _capture_over(self, pivot, context) -> bool:
        """With ``liftoff_capture_margin_m`` >= 0: is the COM's capture point within that margin of the pivot
        sole across the pivot's heading (the weight moved onto the pivot)?  Always True when it is negative."""
        if self._capture_margin < 0.0:
            return True
        x, y, vx, vy = self.com_state_input.Eval(context).tolist()
        w = to_heading(pivot, x + vx / self._omega, y + vy / self._omega)[1]
        return abs(w) <= self._sole[2] + self._capture_margin

    def _with_step(self, g: GaitState, plan) -> GaitState:
        """``g`` with the planned landing pose (its yaw continuous from the lift-off yaw) and s."""
        p = g.pivot_foot
        land = plan.landing_pose(g.foot_pose(p))
        su, sw = reference_stride(plan.stride_u_m, plan.stride_w_m, p != LEFT)
        return g._replace(landing_x=land.x, landing_y=land.y, landing_yaw=continuous_yaw(land.yaw, g.kick0_yaw),
                          stride_u=su, stride_w=sw)

    # ---------------------------------------------------------------- outputs
    def _calc_reference_com(self, context, output):
        g = self._state(context)
        rx, ry = g.ref_x, g.ref_y
        if g.is_single and g.stage == WALKING:
            pivot = g.foot_pose(g.pivot_foot)
            if self._blend_short or not inside_edges(rotated_sole_edges(*pivot, *self._sole), g.ref_x, g.ref_y):
                theta = self.progress(g, self._foot_pose(g, context), context.get_time())
                lw = to_heading(pivot, g.landing_x, g.landing_y)[1]
                rx, ry = to_world(pivot, self._r * g.stride_u, (1.0 - theta) * self._r * g.stride_w + theta * lw)
        output.SetFromVector((rx, ry))

    def _calc_touchdown(self, context, output):
        t = self.transition_cache.Eval(context)
        output.SetAtIndex(0, 1.0 if t is _LAND or t is _CONTACT else 0.0)

    def _calc_zmp_reset(self, context, output):
        output.SetFromVector(self.desired_zmp_input.Eval(context))

    def _calc_heading(self, context, output):
        g = self._state(context)
        output.SetAtIndex(0, g.left_yaw if g.pivot_foot == LEFT else g.right_yaw)

    # ----------------------------------------------------------------- update
    def _landed(self, g: GaitState, context, on_contact: bool) -> GaitState:
        """The touchdown: the kicking foot stands where it is and becomes the pivot, with the landing's yaw
        (theta = 1), or on contact as it is turned (a foot landing on contact before theta = 1 is still
        turning, and a grounded sole told to turn on would twist against the ground)."""
        k = g.kicking_foot
        foot = self._foot_pose(g, context)
        now = context.get_time()
        return g.with_pose(k, (foot.x, foot.y, foot.yaw if on_contact else g.landing_yaw))._replace(
            phase=DOUBLE, pivot=float(k), steps_done=g.steps_done + 1, last_step_s=now - g.t_touchdown,
            t_touchdown=now)

    def _update(self, context, discrete_state):
        t = self.transition_cache.Eval(context)
        landed = t is _LAND or t is _CONTACT
        if landed:
            g = self._landed(self._state(context), context, t is _CONTACT)
        elif t is not _STAY:
            g = t[1]
        if self._catch_up:
            new = self._next_commanded_body(self._state(context) if t is _STAY else g, landed, context)
            # Goal mode and standing write nothing (all zeros, already so).
            if any(new) or any(context.get_discrete_state(self._body_index).get_value()):
                discrete_state.get_mutable_vector(self._body_index).SetFromVector(new)
        if t is _STAY:
            return
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(g)
        discrete_state.get_mutable_vector(self._support_index).SetFromVector(g.support())
