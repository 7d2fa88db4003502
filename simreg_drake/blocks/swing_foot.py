"""Swing-foot trajectory: the half-ellipse lift of eq. (9)-(10)."""

from pydrake.systems.framework import LeafSystem

from ..core.gait import GAIT_STATE_SIZE, GaitState
from ..core.swing import swing_height_function, swing_progress


class SwingFootTrajectory(LeafSystem):
    """Desired 3-D foot positions [left x, y, z, right x, y, z] (m, world).

    A standing foot is at its standing position, z = 0.  The kicking foot
    follows the filtered horizontal target and rises by eq. (9),
    z = 2 h sqrt(theta (1 - theta)), h = ``swing_height_m``, with theta of
    eq. (10) read dimensionally: theta = min(|p_K - p_K0| / |x_S - x_K0 + s|, 1),
    the distance travelled over the landing radius.  The foot therefore
    draws half an ellipse of height h and lands on the circle of that
    radius around p_K0 (Fig. 7).  Beyond the paper, ``profile`` ``box``
    (:func:`~simreg_drake.core.swing.box_swing_height`) for the full body.

    .. pydrake_system::

        name: SwingFootTrajectory
        input_ports:
        - gait_state
        - filtered_foot_positions
        output_ports:
        - foot_positions
    """

    def __init__(self, swing_height_m: float, profile: str = "ellipse"):
        super().__init__()
        self._h = float(swing_height_m)
        self._height = swing_height_function(profile)
        self.gait_state_input = self.DeclareVectorInputPort("gait_state", GAIT_STATE_SIZE)
        self.filtered_foot_positions_input = self.DeclareVectorInputPort("filtered_foot_positions", 4)
        self.foot_positions_output = self.DeclareVectorOutputPort(
            "foot_positions", 6, self._calc_foot_positions,
            prerequisites_of_calc={self.gait_state_input.ticket(), self.filtered_foot_positions_input.ticket()})

    def _calc_foot_positions(self, context, output):
        g = GaitState(*self.gait_state_input.Eval(context).tolist())
        out = [g.left_x, g.left_y, 0.0, g.right_x, g.right_y, 0.0]
        if g.is_single:
            k = g.kicking_foot
            feet = self.filtered_foot_positions_input.Eval(context).tolist()
            p = feet[2 * k:2 * k + 2]
            theta = swing_progress(p, g.kick0_xy, g.radius)
            out[3 * k:3 * k + 2] = p
            out[3 * k + 2] = self._height(theta, self._h)
        output.SetFromVector(out)
