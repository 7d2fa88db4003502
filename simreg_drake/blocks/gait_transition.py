"""Coupled support-state / goal-state transition (section III, eq. 11)."""

import math

from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from ..core.gait import (DOUBLE, LEFT, RIGHT, SETTLED, SINGLE, STOPPING, WALKING, GaitState,
                         support_region)
from ..core.polygon import Sole, inside_edges, polygon_edges, project_edges, sole_edges
from ..core.stepping import (AdaptiveStepping, adapted_radius, capture_point, clamp_outside_inner_boundary,
                             clamp_to_step_bounds, pushed_toward_stance, recovery_kicking_foot,
                             within_step_bounds)
from ..core.swing import ARRIVED_THETA, landing_radius, swing_progress

# The transition a tick's update makes (the ``transition`` cache entry): (kind, ...).
_STAY = ("stay",)
_LAND = ("land",)
_SETTLE = ("settle",)
# ("radius", r): adaptive stepping re-sizes the landing circle of the swing under way (m).
# ("lift", pivot, recovery, capture): the foot other than ``pivot`` lifts; ``recovery``: not one of the
# walk's steps; ``capture``: lifted by the recovery rule (the desired ZMP is transferred into the pivot
# sole at once and the swing goes for the capture point).


class GaitTransition(LeafSystem):
    """Which soles are on the ground, which foot pivots, and the referential COM.

    Discrete state: a :class:`~simreg_drake.core.gait.GaitState`, updated
    every ``period_s`` by these rules (no clock, no walking period):

    * **Lift-off** (double -> single support): while steps remain and the
      reference is outside the pivoting sole (a step is needed), the kicking
      foot lifts when the desired ZMP is inside the pivoting sole (section
      II-B, "ZMP is required to be within the pivoting sole ... in order to
      detach the kicking foot").  p_K0 and the landing radius
      |x_S - x_K0 + s| of eq. (10) are stored.  Beyond the paper, with
      ``liftoff_tolerance_m`` > 0 the desired ZMP may still be that far
      outside the pivoting sole (m; the saturator then moves it into the
      sole at the lift-off, by at most that much).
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

    Beyond the paper, with ``adaptive`` (an
    :class:`~simreg_drake.core.stepping.AdaptiveStepping`; docs/paper.md,
    "Adaptive stepping"), every tick of a swing re-decides it:

    * the landing radius grows to reach the capture margin beyond the COM's
      capture point xi = x + xdot / omega along x
      (:func:`~simreg_drake.core.stepping.adapted_radius`);
    * no touchdown before ``min_swing_s``; after it, also when the foot
      reaches the step bounds, and when the capture point has gone beyond the
      pivot sole's outer edge (a push toward the stance side: the swing foot
      lands so that the other foot can step out);
    * in double support, in any stage, a **recovery step** is taken while
      the simulated ZMP is more than ``recovery_margin_m`` outside the support
      and the capture point outside it too, by the foot on the capture
      point's side when it is beyond the feet laterally (the other foot would
      cross the legs), else by the foot the walk would kick; it lifts at once
      (the desired ZMP is transferred into the pivot sole, and the simulated
      ZMP reset to it as at a touchdown).  A step out of the walk's
      alternation or after its ``steps`` is a recovery step: it counts in
      ``recovery_steps``, not in ``steps_done``, and its swing lands as soon
      as the support covers the capture point (with the capture margin);
    * the landed foot stands within the step bounds and outside eq. (8)'s
      inner boundary.

    Beyond the paper, with ``descent_s`` > 0 (landing by descent, config
    ``touchdown_clearance_m``): theta = 1 does not land the foot.  The tick
    it gets there stores ``arrival_t``; from then the landing radius stays
    what it is (adaptive stepping changes it no more) while the swing foot comes straight down, and
    the foot lands when ``foot_contact`` reports it on the ground, or
    ``descent_s`` after its arrival (the descent's lowest point) if it
    found no ground.  A contact at theta >= ``contact_touchdown_theta``
    still lands it before it arrives.

    ``touchdown`` is 1 during the tick whose update lands the foot (or makes
    a transfer lift-off), so the simulated regulator can reset its ZMP to
    ``zmp_reset`` in the same tick: the desired ZMP before landing, or at a
    transfer lift-off the simulated ZMP's nearest point of the pivot sole.
    Arguments: ``sole`` the controller's sole rectangle, ``stride_m`` s and
    ``r`` of eq. (10)-(11), ``initial_feet`` ((left x, y), (right x, y)) in
    m, ``first_swing_foot`` ``"left"`` or ``"right"``.  ``support`` is the
    gait state's :class:`~simreg_drake.core.gait.Support`, kept as a discrete
    state group of its own that the update writes with the gait state (so
    that port, read by half the Diagram, is a state output port: no Python
    call to read it).

    .. pydrake_system::

        name: GaitTransition
        input_ports:
        - com_state
        - desired_zmp
        - simulated_zmp
        - filtered_foot_positions
        - foot_contact (optional)
        output_ports:
        - gait_state
        - reference_com
        - support
        - touchdown
        - zmp_reset
    """

    def __init__(self, *, sole: Sole, stride_m: float, r: float, steps: int, initial_feet,
                 first_swing_foot: str = "right", modified_reading: bool = True, settle_speed_mps: float = 0.05,
                 period_s: float = 0.001, contact_touchdown_theta: float = 1.0,
                 adaptive: AdaptiveStepping | None = None, liftoff_tolerance_m: float = 0.0,
                 descent_s: float = 0.0):
        super().__init__()
        self._sole = tuple(sole)
        self._stride, self._r, self._steps = float(stride_m), float(r), int(steps)
        self._initial_feet = tuple(tuple(float(v) for v in xy) for xy in initial_feet)
        self._first_pivot = LEFT if first_swing_foot == "right" else RIGHT
        self._modified = bool(modified_reading)
        self._settle_speed = float(settle_speed_mps)
        self._contact_theta = float(contact_touchdown_theta)
        # inside_edges' tolerance: a distance outside the polygon that still counts as inside (1e-12: none).
        self._liftoff_tol = max(float(liftoff_tolerance_m), 1e-12)
        self._adaptive = None if adaptive is None else AdaptiveStepping(*adaptive)
        self._descent_s = float(descent_s)
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        # Read by adaptive stepping only: its excursion outside the support asks for a recovery step.
        self.simulated_zmp_input = self.DeclareVectorInputPort("simulated_zmp", 2)
        self.filtered_foot_positions_input = self.DeclareVectorInputPort("filtered_foot_positions", 4)
        # Optional (the full body): which feet the plant reports on the ground, 1/0 (left, right).
        self.foot_contact_input = self.DeclareVectorInputPort("foot_contact", 2)
        g0 = self.initial_gait_state()
        self._state_index = self.DeclareDiscreteState(BasicVector(list(g0)))
        self._support_index = self.DeclareDiscreteState(BasicVector(list(g0.support())))
        xd = {self.xd_ticket()}
        feet = {self.filtered_foot_positions_input.ticket(), self.foot_contact_input.ticket()}
        # The tick's transition, read by the update and by the outputs that announce it.
        inputs = {p.ticket() for p in (self.com_state_input, self.desired_zmp_input, self.simulated_zmp_input)}
        self.transition_cache = self.DeclareCacheEntry(
            "transition", ValueProducer(allocate=lambda: AbstractValue.Make(_STAY), calc=self._calc_transition),
            prerequisites_of_calc=xd | feet | inputs | {self.time_ticket()})
        # The support polygon's edges change a dozen times a walk: this cache entry holds (support, edges)
        # and rebuilds the hull only when the support differs (as the ZMP saturator's does).
        self.support_edges_cache = self.DeclareCacheEntry(
            "support_edges", ValueProducer(allocate=lambda: AbstractValue.Make((None, ())),
                                           calc=self._calc_support_edges), prerequisites_of_calc=xd)
        self.gait_state_output = self.DeclareStateOutputPort("gait_state", self._state_index)
        self.reference_com_output = self.DeclareVectorOutputPort(
            "reference_com", 2, self._calc_reference_com, prerequisites_of_calc=xd | feet)
        self.support_output = self.DeclareStateOutputPort("support", self._support_index)
        self.touchdown_output = self.DeclareVectorOutputPort(
            "touchdown", 1, self._calc_touchdown, prerequisites_of_calc={self.transition_cache.ticket()})
        self.zmp_reset_output = self.DeclareVectorOutputPort(
            "zmp_reset", 2, self._calc_zmp_reset,
            prerequisites_of_calc={self.transition_cache.ticket(), self.desired_zmp_input.ticket()})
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

    def _capture_point(self, context) -> tuple:
        x, y, vx, vy = self.com_state_input.Eval(context).tolist()
        w = self._adaptive.omega
        return capture_point(x, vx, w), capture_point(y, vy, w)

    def _calc_support_edges(self, context, value):
        support = tuple(self._state(context).support())
        if value.get_value()[0] != support:
            value.set_value((support, polygon_edges(support_region(support, *self._sole))))

    # ------------------------------------------------------------- transition
    def _calc_transition(self, context, value):
        value.set_value(self._decide(context))

    def _decide(self, context) -> tuple:
        g = self._state(context)
        if g.is_single:
            feet = self.filtered_foot_positions_input.Eval(context).tolist()
            theta = self._progress(g, feet)
            if self._lands(g, theta, feet, context):
                return _LAND
            if self._descent_s > 0.0:
                if g.arrival_t > 0.0:
                    return _STAY  # coming down: the landing radius stays what it is
                if theta >= ARRIVED_THETA:
                    return ("arrive", context.get_time())
            if self._adaptive is None:
                return _STAY
            radius = self._swing_radius(g, context)
            return _STAY if radius == g.radius else ("radius", radius)
        if self._adaptive is not None:
            k = self._recovery_foot(g, context)
            if k is not None:
                # A step of the foot the walk kicks next, while walking, is one of the walk's steps.
                recovery = k != g.kicking_foot or g.stage != WALKING
                return ("lift", 1 - k, recovery, True)
        if g.stage == WALKING:
            return ("lift", g.pivot_foot, False, False) if self._walk_liftoff(g, context) else _STAY
        if g.stage == STOPPING:
            vx, vy = self.com_state_input.Eval(context).tolist()[2:4]
            return _SETTLE if math.hypot(vx, vy) < self._settle_speed else _STAY
        return _STAY

    def _walk_liftoff(self, g: GaitState, context) -> bool:
        """The walk's lift-off rule: a step is needed and the desired ZMP is inside the pivot sole (within
        ``liftoff_tolerance_m``)."""
        if g.stage != WALKING:
            return False
        px, py = g.foot_xy(g.pivot_foot)
        sole = sole_edges(px, py, *self._sole)
        # A step is needed only while eq. (11) puts the reference outside the
        # pivot sole ("locating ref p_G out of the supporting region on
        # purpose"); otherwise the pivot alone can hold the COM there.
        zx, zy = self.desired_zmp_input.Eval(context).tolist()
        return inside_edges(sole, zx, zy, self._liftoff_tol) and not inside_edges(sole, g.ref_x, g.ref_y)

    def _lands(self, g: GaitState, theta: float, feet, context) -> bool:
        """Does the swing under way land this tick?  ``theta``: its progress of eq. (10)."""
        if self._adaptive is not None:
            a = self._adaptive
            if context.get_time() - g.liftoff_t < a.bounds.min_swing_s - 1e-9:
                return False
        if self._descent_s > 0.0 and (g.arrival_t > 0.0 or theta >= ARRIVED_THETA):
            # Landing by descent: over its landing point the foot comes down until it touches the
            # ground, or until the descent's lowest point (the ground is not where it was expected).
            t = context.get_time()
            t_arrival = g.arrival_t if g.arrival_t > 0.0 else t
            return t - t_arrival >= self._descent_s - 1e-9 or self._touches(g, context)
        if self._adaptive is not None:
            k = g.kicking_foot
            fx, fy = feet[2 * k:2 * k + 2]
            px, py = g.foot_xy(1 - k)
            if theta >= 1.0 or not within_step_bounds(fx, fy, px, py, a.bounds):
                return True
            cx, cy = self._capture_point(context)
            if g.capture > 0.5:
                if self._covers(g, fx, fy, cx, cy):
                    return True
            elif pushed_toward_stance(cy, py, k == LEFT, a.side_m, a.cover_margin_m):
                return True
        elif theta >= 1.0:
            return True
        return theta >= self._contact_theta and self._touches(g, context)

    def _touches(self, g: GaitState, context) -> bool:
        """Does the plant report the kicking foot on the ground (``foot_contact``, when connected)?"""
        if not self.foot_contact_input.HasValue(context):
            return False
        return self.foot_contact_input.Eval(context)[g.kicking_foot] > 0.5

    def _covers(self, g: GaitState, fx, fy, cx, cy) -> bool:
        """Would the support, the kicking foot landing at (fx, fy), hold (cx, cy) within the capture margin?"""
        sup = g.with_foot(g.kicking_foot, (fx, fy))._replace(phase=DOUBLE).support()
        edges = polygon_edges(support_region(sup, *self._sole))
        return inside_edges(edges, cx, cy, -self._adaptive.cover_margin_m)

    def _swing_radius(self, g: GaitState, context) -> float:
        """Adaptive stepping: the landing radius (m) of the swing under way at this tick."""
        a = self._adaptive
        cx, cy = self._capture_point(context)
        if g.capture > 0.5:  # no nominal step: the circle through the capture point, plus the margin
            return math.hypot(cx - g.kick0_x, cy - g.kick0_y) + a.cover_margin_m
        px = g.foot_xy(g.pivot_foot)[0]
        return adapted_radius(landing_radius(px, g.kick0_x, self._stride), cx, g.kick0_x, a.capture_margin_m)

    def _recovery_foot(self, g: GaitState, context):
        """Adaptive stepping, double support: the foot to kick for a recovery step, or None if none is needed.

        A step is needed while the simulated ZMP is more than the recovery
        margin outside the support (the paper's own trigger of a foot
        relocation) and the capture point is outside it too (else the
        support alone can still bring the COM to rest).
        """
        a = self._adaptive
        zx, zy = self.simulated_zmp_input.Eval(context).tolist()
        edges = self.support_edges_cache.Eval(context)[1]
        nx, ny = project_edges(edges, zx, zy)
        if math.hypot(zx - nx, zy - ny) <= a.recovery_margin_m:
            return None
        cx, cy = self._capture_point(context)
        if inside_edges(edges, cx, cy):
            return None
        return recovery_kicking_foot(cx, cy, g.foot_xy(LEFT), g.foot_xy(RIGHT), self._sole)

    # ---------------------------------------------------------------- outputs
    def _calc_reference_com(self, context, output):
        g = self._state(context)
        ref_y = g.ref_y
        if self._modified and g.is_single and g.stage == WALKING:
            theta = self._progress(g, self.filtered_foot_positions_input.Eval(context).tolist())
            ref_y = (1.0 - theta) * g.ref_y + theta * g.kick0_y
        output.SetFromVector((g.ref_x, ref_y))

    def _calc_touchdown(self, context, output):
        t = self.transition_cache.Eval(context)
        output.SetAtIndex(0, 1.0 if t is _LAND or (t[0] == "lift" and t[3]) else 0.0)

    def _calc_zmp_reset(self, context, output):
        t = self.transition_cache.Eval(context)
        if t[0] == "lift" and t[3]:
            px, py = self._state(context).foot_xy(t[1])
            zx, zy = self.simulated_zmp_input.Eval(context).tolist()
            output.SetFromVector(project_edges(sole_edges(px, py, *self._sole), zx, zy))
        else:
            output.SetFromVector(self.desired_zmp_input.Eval(context))

    # ----------------------------------------------------------------- update
    def _update(self, context, discrete_state):
        # discrete_state arrives holding the current state: a tick that changes
        # nothing (most of them) returns without writing.
        t = self.transition_cache.Eval(context)
        if t is _STAY:
            return
        g = self._state(context)
        kind = t[0]
        if kind == "radius":
            g = g._replace(radius=t[1])
        elif kind == "arrive":
            g = g._replace(arrival_t=t[1])
        elif kind == "land":
            g = self._touchdown(g, self.filtered_foot_positions_input.Eval(context).tolist())
        elif kind == "lift":
            g = self._liftoff(g, t[1], t[2], t[3], context)
        else:  # settle
            mid_x, mid_y = g.feet_midpoint()
            g = g._replace(stage=SETTLED, ref_x=mid_x, ref_y=mid_y)
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(g)
        discrete_state.get_mutable_vector(self._support_index).SetFromVector(g.support())

    def _liftoff(self, g: GaitState, pivot: int, recovery: bool, capture: bool, context) -> GaitState:
        px = g.foot_xy(pivot)[0]
        kx, ky = g.foot_xy(1 - pivot)
        g = g._replace(phase=SINGLE, pivot=float(pivot), kick0_x=kx, kick0_y=ky,
                       radius=landing_radius(px, kx, self._stride))
        if self._adaptive is None:
            return g
        g = g._replace(liftoff_t=context.get_time(), recovery=1.0 if recovery else 0.0,
                       capture=1.0 if capture else 0.0)
        return g._replace(radius=self._swing_radius(g, context))

    def _touchdown(self, g: GaitState, feet) -> GaitState:
        k = g.kicking_foot
        xy = feet[2 * k:2 * k + 2]
        if self._adaptive is not None:
            a = self._adaptive
            px, py = g.foot_xy(1 - k)
            fx, fy = clamp_to_step_bounds(xy[0], xy[1], px, py, a.bounds)
            xy = fx, clamp_outside_inner_boundary(fy, py, k == LEFT, a.inner_boundary_offset_m)
        recovery = g.recovery > 0.5
        g = g.with_foot(k, xy)._replace(phase=DOUBLE, pivot=float(k), recovery=0.0, capture=0.0, arrival_t=0.0)
        if recovery:  # not one of the walk's steps
            g = g._replace(recovery_steps=g.recovery_steps + 1)
        else:
            g = g._replace(steps_done=g.steps_done + 1)
        if g.stage == WALKING and g.steps_done < self._steps:
            return self._walking_reference(g)
        mid_x, mid_y = g.feet_midpoint()
        if self._modified:
            return g._replace(stage=STOPPING, ref_x=mid_x, ref_y=g.foot_xy(k)[1])
        return g._replace(stage=SETTLED, ref_x=mid_x, ref_y=mid_y)
