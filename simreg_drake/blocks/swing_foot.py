"""Swing-foot trajectory: the half-ellipse lift of eq. (9)-(10)."""

from pydrake.systems.framework import LeafSystem

from ..core.gait import GAIT_STATE_SIZE, GaitState
from ..core.heading import Pose2, pose_swing_progress, timed_swing_progress
from ..core.swing import descent_height, height_with_clearance, swing_height_function, swing_progress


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

    Beyond the paper, landing by descent (``clearance_m`` > 0, config
    ``touchdown_clearance_m``): the profile comes down to ``clearance_m``
    instead of 0 (:func:`~simreg_drake.core.swing.height_with_clearance`),
    and once the gait state says the foot arrived over its landing point
    (``arrival_t`` > 0) the foot comes straight down at ``descent_mps`` to
    at most ``search_depth_m`` below the ground
    (:func:`~simreg_drake.core.swing.descent_height`), until the gait
    transition lands it.

    Walk-anywhere (a gait state with ``commanded`` = 1): theta is eq. (10)
    with yaw toward the planned landing pose
    (:func:`~simreg_drake.core.heading.pose_swing_progress`, the yaw
    weighted by ``yaw_length_m``, at most the elapsed fraction of
    ``min_swing_s`` as the gait transition reads it), the kicking sole's yaw from the optional
    ``filtered_foot_yaws`` (rad, left, right).  ``foot_yaws`` (rad): the
    standing soles' yaws of the gait state, the kicking sole's filtered yaw
    (0 in the paper's walk).

    .. pydrake_system::

        name: SwingFootTrajectory
        input_ports:
        - gait_state
        - filtered_foot_positions
        - filtered_foot_yaws (optional)
        output_ports:
        - foot_positions
        - foot_yaws
    """

    def __init__(self, swing_height_m: float, profile: str = "ellipse", yaw_length_m: float = 0.0475,
                 min_swing_s: float = 0.0, *, clearance_m: float = 0.0, descent_mps: float = 0.05,
                 search_depth_m: float = 0.005):
        super().__init__()
        self._h = float(swing_height_m)
        self._clearance = float(clearance_m)
        self._descent_mps = float(descent_mps)
        self._depth = float(search_depth_m)
        self._height = swing_height_function(profile)
        self._yaw_length = float(yaw_length_m)
        self._min_swing = float(min_swing_s)
        self.gait_state_input = self.DeclareVectorInputPort("gait_state", GAIT_STATE_SIZE)
        self.filtered_foot_positions_input = self.DeclareVectorInputPort("filtered_foot_positions", 4)
        self.filtered_foot_yaws_input = self.DeclareVectorInputPort("filtered_foot_yaws", 2)
        inputs = {p.ticket() for p in (self.gait_state_input, self.filtered_foot_positions_input,
                                       self.filtered_foot_yaws_input)}
        self.foot_positions_output = self.DeclareVectorOutputPort(
            "foot_positions", 6, self._calc_foot_positions, prerequisites_of_calc=inputs | {self.time_ticket()})
        self.foot_yaws_output = self.DeclareVectorOutputPort(
            "foot_yaws", 2, self._calc_foot_yaws,
            prerequisites_of_calc={self.gait_state_input.ticket(), self.filtered_foot_yaws_input.ticket()})

    def _kicking_yaw(self, g: GaitState, context) -> float:
        if not self.filtered_foot_yaws_input.HasValue(context):
            return g.kick0_yaw
        return self.filtered_foot_yaws_input.Eval(context)[g.kicking_foot]

    def _calc_foot_yaws(self, context, output):
        g = GaitState(*self.gait_state_input.Eval(context).tolist())
        yaws = [g.left_yaw, g.right_yaw]
        if g.is_single:
            yaws[g.kicking_foot] = self._kicking_yaw(g, context)
        output.SetFromVector(yaws)

    def _calc_foot_positions(self, context, output):
        g = GaitState(*self.gait_state_input.Eval(context).tolist())
        out = [g.left_x, g.left_y, 0.0, g.right_x, g.right_y, 0.0]
        if g.is_single:
            k = g.kicking_foot
            feet = self.filtered_foot_positions_input.Eval(context).tolist()
            p = feet[2 * k:2 * k + 2]
            if g.is_commanded:
                foot = Pose2(p[0], p[1], self._kicking_yaw(g, context))
                theta = timed_swing_progress(pose_swing_progress(foot, g.kick0_pose, g.landing_pose, self._yaw_length),
                                             context.get_time() - g.liftoff_t, self._min_swing)
            else:
                theta = swing_progress(p, g.kick0_xy, g.radius)
            out[3 * k:3 * k + 2] = p
            if self._clearance <= 0.0:
                out[3 * k + 2] = self._height(theta, self._h)
            elif g.arrival_t > 0.0:
                out[3 * k + 2] = descent_height(self._clearance, self._descent_mps,
                                                context.get_time() - g.arrival_t, self._depth)
            else:
                out[3 * k + 2] = height_with_clearance(self._height, theta, self._h, self._clearance)
        output.SetFromVector(out)
