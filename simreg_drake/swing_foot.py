"""Swing-foot trajectory: the half-ellipse lift of eq. (9)-(10)."""

from pydrake.systems.framework import LeafSystem

from . import gait_state as gs
from .config import WalkConfig
from .kernels import box_swing_height, swing_height, swing_progress


class SwingFootTrajectory(LeafSystem):
    """Desired 3-D foot positions [left x, y, z, right x, y, z] (m, world).

    A standing foot is at its standing position, z = 0.  The kicking foot
    follows the filtered horizontal target and rises by eq. (9),
    z = 2 h sqrt(theta (1 - theta)), with theta of eq. (10) read
    dimensionally: theta = min(|p_K - p_K0| / |x_S - x_K0 + s|, 1), the
    distance travelled over the landing radius.  The foot therefore draws
    half an ellipse of height h and lands on the circle of that radius
    around p_K0 (Fig. 7).

    .. pydrake_system::

        name: SwingFootTrajectory
        input_ports:
        - gait_state
        - filtered_foot_positions
        output_ports:
        - foot_positions
    """

    def __init__(self, config: WalkConfig):
        super().__init__()
        self._h = config.validate().swing_height_m
        # Beyond the paper (config ``swing_profile``): the box profile for the full-body model.
        self._height = box_swing_height if config.swing_profile == "box" else swing_height
        self.gait_state_input = self.DeclareVectorInputPort("gait_state", gs.SIZE)
        self.filtered_foot_positions_input = self.DeclareVectorInputPort("filtered_foot_positions", 4)
        self.foot_positions_output = self.DeclareVectorOutputPort(
            "foot_positions", 6, self._calc_foot_positions,
            prerequisites_of_calc={self.gait_state_input.ticket(), self.filtered_foot_positions_input.ticket()})

    def _calc_foot_positions(self, context, output):
        g = self.gait_state_input.Eval(context).tolist()
        out = [g[gs.LEFT_X], g[gs.LEFT_Y], 0.0, g[gs.RIGHT_X], g[gs.RIGHT_Y], 0.0]
        if gs.is_single(g):
            k = gs.kicking(g)
            feet = self.filtered_foot_positions_input.Eval(context).tolist()
            p = feet[2 * k:2 * k + 2]
            theta = swing_progress(p, g[gs.KICK0_X:gs.KICK0_Y + 1], g[gs.RADIUS])
            out[3 * k:3 * k + 2] = p
            out[3 * k + 2] = self._height(theta, self._h)
        output.SetFromVector(out)
