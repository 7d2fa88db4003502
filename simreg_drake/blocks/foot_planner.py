"""Foot location from the simulated ZMP (section II-B, eq. 6-8)."""

from pydrake.systems.framework import LeafSystem

from ..core.foot_location import (FootLocationParams, iota, kicking_foot_target, self_collision_transform,
                                  within_landing_circle)
from ..core.gait import GAIT_STATE_SIZE, LEFT, GaitState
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
    landing circle of eq. (10) (:func:`~simreg_drake.core.foot_location.within_landing_circle`).
    Beyond the paper, with ``adaptive`` (:class:`~simreg_drake.core.stepping.AdaptiveStepping`)
    and the walk's ``stride_m``: when the gait transition has grown the
    landing circle beyond eq. (10)'s, the target moves forward by as much
    (:func:`~simreg_drake.core.stepping.shifted_target`); until the minimum
    swing time has passed it is kept within the step bounds.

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
    """

    def __init__(self, params: FootLocationParams, *, land_on_circle: bool = False,
                 adaptive: AdaptiveStepping | None = None, stride_m: float = 0.0, lead_s: float = 0.04):
        super().__init__()
        self._params = FootLocationParams(*params)
        self._land_on_circle = bool(land_on_circle)
        self._adaptive = None if adaptive is None else AdaptiveStepping(*adaptive)
        self._stride = float(stride_m)
        self._lead_s = float(lead_s)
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

    def _calc_foot_targets(self, context, output):
        g = GaitState(*self.gait_state_input.Eval(context).tolist())
        targets = [g.left_x, g.left_y, g.right_x, g.right_y]
        if g.is_single:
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
                    if grown > 0.0:
                        x, y = shifted_target(x, y, grown)
                        x = max(x, xi_x + a.capture_margin_m)
                if context.get_time() - g.liftoff_t < a.bounds.min_swing_s:
                    x, y = clamp_to_step_bounds(x, y, px, py, a.bounds)
            targets[2 * k:2 * k + 2] = x, y
        output.SetFromVector(targets)
