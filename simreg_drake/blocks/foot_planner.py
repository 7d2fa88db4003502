"""Foot location from the simulated ZMP (section II-B, eq. 6-8)."""

from pydrake.systems.framework import LeafSystem

from ..core.foot_location import FootLocationParams, kicking_foot_target, within_landing_circle
from ..core.gait import GAIT_STATE_SIZE, LEFT, GaitState


class FootPlanner(LeafSystem):
    """Unfiltered desired foot positions d p_L, d p_R (m, world x/y), eq. (6)-(8).

    Feet on the ground keep their standing position; the kicking foot in
    single support goes where
    :func:`~simreg_drake.core.foot_location.kicking_foot_target` says with
    the constants ``params`` (:class:`~simreg_drake.core.foot_location.FootLocationParams`).
    Beyond the paper, ``land_on_circle`` keeps that target inside the
    landing circle of eq. (10) (:func:`~simreg_drake.core.foot_location.within_landing_circle`).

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

    def __init__(self, params: FootLocationParams, *, land_on_circle: bool = False):
        super().__init__()
        self._params = FootLocationParams(*params)
        self._land_on_circle = bool(land_on_circle)
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self.simulated_zmp_input = self.DeclareVectorInputPort("simulated_zmp", 2)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.gait_state_input = self.DeclareVectorInputPort("gait_state", GAIT_STATE_SIZE)
        self.filtered_foot_positions_input = self.DeclareVectorInputPort("filtered_foot_positions", 4)
        self.foot_targets_output = self.DeclareVectorOutputPort(
            "foot_targets", 4, self._calc_foot_targets,
            prerequisites_of_calc={p.ticket() for p in (
                self.com_state_input, self.simulated_zmp_input, self.desired_zmp_input,
                self.gait_state_input, self.filtered_foot_positions_input)})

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
            targets[2 * k:2 * k + 2] = x, y
        output.SetFromVector(targets)
