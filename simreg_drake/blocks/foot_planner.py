"""Foot location from the simulated ZMP (section II-B, eq. 6-8)."""

from pydrake.systems.framework import LeafSystem

from ..core.foot_location import (FootLocationParams, iota, kicking_foot_target, landing_point_on_circle,
                                  self_collision_transform, within_landing_circle)
from ..core.gait import GAIT_STATE_SIZE, LEFT, GaitState
from ..core.heading import angle_difference, realigned_foot_target, to_heading, to_world
from ..core.stepping import (AdaptiveStepping, capture_point, clamp_to_step_bounds, predicted_capture_point,
                             shifted_target)
from ..core.swing import landing_radius


class FootPlanner(LeafSystem):
    """Unfiltered desired foot positions d p_L, d p_R (m, world x/y), eq. (6)-(8).

    Feet on the ground keep their standing position; the kicking foot in
    single support goes where
    :func:`~simreg_drake.core.foot_location.kicking_foot_target` says with
    the constants ``params`` (:class:`~simreg_drake.core.foot_location.FootLocationParams`).
    Beyond the paper, ``land_on_circle`` keeps that target inside the
    landing circle of eq. (10) (:func:`~simreg_drake.core.foot_location.within_landing_circle`);
    ``swing_to_landing`` makes it the circle's forward point at the target's y
    (:func:`~simreg_drake.core.foot_location.landing_point_on_circle`, after
    adaptive stepping's lateral choice; a recovery step keeps its capture
    point).
    Beyond the paper, with ``adaptive`` (:class:`~simreg_drake.core.stepping.AdaptiveStepping`)
    and the walk's ``stride_m``: when the gait transition has grown the
    landing circle beyond eq. (10)'s, the target moves forward by as much
    (:func:`~simreg_drake.core.stepping.shifted_target`); until the minimum
    swing time has passed it is kept within the step bounds.

    **Walk-anywhere** (a gait state with ``commanded`` = 1, from
    :class:`~simreg_drake.blocks.commanded_gait.CommandedGaitTransition`):
    eq. (6)-(8) in the pivot sole's heading frame
    (:func:`~simreg_drake.core.heading.realigned_foot_target`) around the
    planned landing instead of the foot's current position (where iota >=
    0 the foot goes to the plan), aimed ``target_beyond`` of the step beyond
    it so the filtered foot crosses theta = 1; iota within
    ``iota_deadband_m2`` below 0 counts as 0 (a COM at rest has iota of
    rounding size); eq. (8)'s y-bar grows with the sole's yaw (``sole``
    gives its corners).  Eq. (6) still relocates the foot wherever balance
    needs it: the plan places the feet, the simulated regulator overrides.
    ``foot_yaw_targets`` (rad, left, right): the standing soles' yaws and
    the kicking sole's landing yaw (0 in the paper's walk).

    .. pydrake_system::

        name: FootPlanner
        input_ports:
        - com_state
        - simulated_zmp
        - desired_zmp
        - gait_state
        - filtered_foot_positions
        output_ports:
        - foot_targets
        - foot_yaw_targets
    """

    def __init__(self, params: FootLocationParams, *, land_on_circle: bool = False, swing_to_landing: bool = False,
                 adaptive: AdaptiveStepping | None = None, stride_m: float = 0.0, lead_s: float = 0.04,
                 sole=(0.055, 0.04, 0.035), target_beyond: float = 0.05, iota_deadband_m2: float = 1e-6):
        super().__init__()
        self._params = FootLocationParams(*params)
        self._land_on_circle = bool(land_on_circle)
        self._to_landing = bool(swing_to_landing)
        self._adaptive = None if adaptive is None else AdaptiveStepping(*adaptive)
        self._stride = float(stride_m)
        self._lead_s = float(lead_s)
        self._sole = tuple(float(v) for v in sole)
        self._beyond = float(target_beyond)
        self._deadband = float(iota_deadband_m2)
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self.simulated_zmp_input = self.DeclareVectorInputPort("simulated_zmp", 2)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.gait_state_input = self.DeclareVectorInputPort("gait_state", GAIT_STATE_SIZE)
        self.filtered_foot_positions_input = self.DeclareVectorInputPort("filtered_foot_positions", 4)
        self.foot_targets_output = self.DeclareVectorOutputPort(
            "foot_targets", 4, self._calc_foot_targets,
            prerequisites_of_calc={p.ticket() for p in (
                self.com_state_input, self.simulated_zmp_input, self.desired_zmp_input,
                self.gait_state_input, self.filtered_foot_positions_input)} | {self.time_ticket()})
        self.foot_yaw_targets_output = self.DeclareVectorOutputPort(
            "foot_yaw_targets", 2, self._calc_foot_yaw_targets,
            prerequisites_of_calc={self.gait_state_input.ticket()})

    def _calc_foot_yaw_targets(self, context, output):
        g = GaitState(*self.gait_state_input.Eval(context).tolist())
        yaws = [g.left_yaw, g.right_yaw]
        if g.is_single:
            yaws[g.kicking_foot] = g.landing_yaw
        output.SetFromVector(yaws)

    def _commanded_target(self, g: GaitState, context) -> tuple:
        """Walk-anywhere: the kicking foot's target (x, y), eq. (6)-(8) realigned around the planned landing."""
        k = g.kicking_foot
        pivot = g.foot_pose(1 - k)
        com = self.com_state_input.Eval(context).tolist()
        zs = self.simulated_zmp_input.Eval(context).tolist()
        zd = self.desired_zmp_input.Eval(context).tolist()
        lu, lw = to_heading(pivot, g.landing_x, g.landing_y)
        ku, kw = to_heading(pivot, g.kick0_x, g.kick0_y)
        b = self._beyond
        aim = to_world(pivot, lu + b * (lu - ku), lw + b * (lw - kw))
        cu, cw = to_heading(pivot, com[0], com[1])
        su, sw = to_heading(pivot, zs[0], zs[1])
        du, dw = to_heading(pivot, zd[0], zd[1])
        if -self._deadband < (cu - su) * (cu - du) < 0.0:
            su = cu
        if -self._deadband < (cw - sw) * (cw - dw) < 0.0:
            sw = cw
        yaws = (angle_difference(g.kick0_yaw, pivot.yaw), angle_difference(g.landing_yaw, pivot.yaw))
        return realigned_foot_target(self._params, pivot, com[:2], to_world(pivot, su, sw), zd, aim, k == LEFT,
                                     yaws, self._sole)

    def _calc_foot_targets(self, context, output):
        g = GaitState(*self.gait_state_input.Eval(context).tolist())
        targets = [g.left_x, g.left_y, g.right_x, g.right_y]
        if g.is_single and g.is_commanded:
            k = g.kicking_foot
            targets[2 * k:2 * k + 2] = self._commanded_target(g, context)
        elif g.is_single:
            k = g.kicking_foot
            px, py = g.foot_xy(1 - k)
            feet = self.filtered_foot_positions_input.Eval(context).tolist()
            cx, cy = self.com_state_input.Eval(context).tolist()[0:2]
            sx, sy = self.simulated_zmp_input.Eval(context).tolist()
            dx, dy = self.desired_zmp_input.Eval(context).tolist()
            x, y = kicking_foot_target(self._params, cx, cy, sx, sy, dx, dy, px, py, feet[2 * k], feet[2 * k + 1],
                                       k == LEFT)
            if self._land_on_circle:
                x, y = within_landing_circle(x, y, g.kick0_x, g.kick0_y, g.radius)
            a = self._adaptive
            if a is not None:
                vx, vy = self.com_state_input.Eval(context).tolist()[2:4]
                xi_x, xi_y = capture_point(cx, vx, a.omega), capture_point(cy, vy, a.omega)
                if g.capture > 0.5:
                    # A recovery step goes for where the capture point will be when the foot can land
                    # (the minimum swing time, and at least the foot filter's lag, ahead; the centre of
                    # pressure held at the desired ZMP), kept on its side of the inner boundary by eq. (8).
                    dt = max(g.liftoff_t + a.bounds.min_swing_s - context.get_time(), self._lead_s)
                    x = predicted_capture_point(xi_x, dx, a.omega, dt)
                    y = predicted_capture_point(xi_y, dy, a.omega, dt)
                    sign = 1.0 if k == LEFT else -1.0
                    y = self_collision_transform(y, py + sign * a.inner_boundary_offset_m, self._params.a_m2, sign)
                else:
                    if iota(cy, sy, dy) >= 0.0:
                        # No lateral step asked: the walk's stance width from the pivot (in the undisturbed
                        # walk the foot's own y), so that a step after a recovery step restores the stance.
                        y = py + (a.stance_width_m if k == LEFT else -a.stance_width_m)
                    grown = g.radius - landing_radius(px, g.kick0_x, self._stride)
                    if grown > 0.0 and not self._to_landing:  # (the landing point is on the grown circle)
                        x, y = shifted_target(x, y, grown)
                        x = max(x, xi_x + a.capture_margin_m)
            if self._to_landing and not (a is not None and g.capture > 0.5):
                x, y = landing_point_on_circle(y, g.kick0_x, g.kick0_y, g.radius)
            if a is not None and context.get_time() - g.liftoff_t < a.bounds.min_swing_s:
                x, y = clamp_to_step_bounds(x, y, px, py, a.bounds)
            targets[2 * k:2 * k + 2] = x, y
        output.SetFromVector(targets)
