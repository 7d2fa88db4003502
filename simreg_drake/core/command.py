"""The walk command of walk-anywhere and the step planner that turns it into the next step.

A :class:`WalkCommand` is what the controller's ``walk_command`` input port
carries: a velocity (vx forward and vy leftward in m/s in the robot's
heading frame, wz in rad/s) or a goal pose (x, y in m and yaw in rad, world
frame), with a stop flag.  It is a ``typing.NamedTuple`` like
:class:`~simreg_drake.core.gait.GaitState`: read a port value as
``WalkCommand(*value)``.

The command line gives it as ``--command T,VX,VY,WZ`` (repeatable, a
piecewise-constant schedule in time, WZ in deg/s) or ``--goal X,Y[,YAW_DEG]``;
:func:`parse_command`, :func:`parse_goal` and :func:`command_at` read them.

The step planner (:func:`plan_step`) decides, at each touchdown, the next
step from the pivot foot's pose and the command: where the kicking foot
should land and with which yaw (relative to the pivot, in its heading frame,
within :class:`StepLimits`), and the step vector s of eq. (11) realigned
(:func:`~simreg_drake.core.heading.realigned_reference`).  Frames: the body
frame of a foot is the pose half the stance width beside it (where the
feet midpoint would be with the other foot beside it, same yaw); a step
moves the body frame of the pivot to the body frame of the landed foot, and
s is that move in the pivot's heading frame.  In the paper's straight walk
s = (stride, 0) and the kicking foot lands (stride, -+stance width) from
the pivot.

Plain floats, SI units (m, s, rad); degrees only on the command line.
"""

import math
from bisect import bisect_right
from typing import NamedTuple

from ..errors import ConfigError
from .heading import (Pose2, angle_difference, arc_displacement, compose, disjoint_lateral_offset,
                      inner_boundary_offset, relative_pose, to_heading)
from .polygon import Sole
from .push import TIME_EPS_S

VELOCITY, GOAL = 0.0, 1.0
"""``WalkCommand.mode``: a velocity command, a goal pose."""

MAX_VX_MPS = 1.0
"""Largest accepted |VX| of ``--command`` (m/s)."""
MAX_VY_MPS = 0.5
"""Largest accepted |VY| of ``--command`` (m/s)."""
MAX_WZ_DEGPS = 180.0
"""Largest accepted |WZ| of ``--command`` (deg/s)."""
MAX_GOAL_M = 100.0
"""Largest accepted |X|, |Y| of ``--goal`` (m)."""
MAX_GOAL_YAW_DEG = 360.0
"""Largest accepted |YAW_DEG| of ``--goal`` (deg)."""
MAX_COMMAND_T_S = 3600.0
"""Latest accepted T of ``--command`` (s)."""


def _finite(v) -> bool:
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


class WalkCommand(NamedTuple):
    """The walk command: velocity mode or goal mode, and a stop flag (the ``walk_command`` port's vector)."""

    mode: float
    """:data:`VELOCITY` or :data:`GOAL`."""
    vx_mps: float
    """Velocity mode: forward speed in the robot's heading frame (m/s)."""
    vy_mps: float
    """Velocity mode: leftward speed in the robot's heading frame (m/s)."""
    wz_radps: float
    """Velocity mode: yaw rate (rad/s, counter-clockwise seen from above)."""
    goal_x_m: float
    """Goal mode: where the COM is to stand, between the feet (m, world)."""
    goal_y_m: float
    goal_yaw_rad: float
    """Goal mode: the heading to face there (rad, world, from +x toward +y)."""
    stop: float
    """1: come to rest standing (finish the step, feet side by side); 0: walk as commanded."""

    @classmethod
    def velocity(cls, vx_mps: float = 0.0, vy_mps: float = 0.0, wz_radps: float = 0.0) -> "WalkCommand":
        """A velocity command; all zero is a stop (``stop`` = 1)."""
        stop = 1.0 if vx_mps == 0.0 and vy_mps == 0.0 and wz_radps == 0.0 else 0.0
        return cls(VELOCITY, float(vx_mps), float(vy_mps), float(wz_radps), 0.0, 0.0, 0.0, stop)

    @classmethod
    def goal(cls, x_m: float, y_m: float, yaw_rad: float = 0.0) -> "WalkCommand":
        """A goal pose (m, m, rad; world frame)."""
        return cls(GOAL, 0.0, 0.0, 0.0, float(x_m), float(y_m), float(yaw_rad), 0.0)

    @classmethod
    def stand(cls) -> "WalkCommand":
        """Stop and stand: the zero velocity command."""
        return cls.velocity()

    @property
    def is_goal(self) -> bool:
        return self.mode > 0.5

    @property
    def is_stop(self) -> bool:
        return self.stop > 0.5

    @property
    def goal_pose(self) -> Pose2:
        """The goal as a :class:`~simreg_drake.core.heading.Pose2`."""
        return Pose2(self.goal_x_m, self.goal_y_m, self.goal_yaw_rad)

    def validate(self, name: str = "walk_command") -> "WalkCommand":
        """Raises ConfigError naming the field out of its accepted range."""
        for field, v in zip(self._fields, self):
            if not _finite(v):
                raise ConfigError(f"{name}.{field}: must be a finite number, got {v!r}")
        if self.mode not in (VELOCITY, GOAL):
            raise ConfigError(f"{name}.mode: must be {VELOCITY:g} (velocity) or {GOAL:g} (goal), got {self.mode!r}")
        if self.stop not in (0.0, 1.0):
            raise ConfigError(f"{name}.stop: must be 0 or 1, got {self.stop!r}")
        return self


WALK_COMMAND_SIZE = len(WalkCommand._fields)


class TimedCommand(NamedTuple):
    """One entry of a command schedule: ``command`` from ``t_s`` (s) on."""

    t_s: float
    command: WalkCommand


# ------------------------------------------------------------ command line
def _numbers(option: str, fields, text: str, n_min: int) -> list:
    parts = [p.strip() for p in str(text).split(",")]
    if not n_min <= len(parts) <= len(fields):
        count = f"{n_min} or {len(fields)}" if n_min < len(fields) else f"{len(fields)}"
        raise ConfigError(f"{option}: needs {','.join(fields)}, {count} numbers, got {text!r}")
    values = []
    for field, p in zip(fields, parts):
        try:
            v = float(p)
        except ValueError:
            raise ConfigError(f"{option} {field}: must be a number, got {p!r} in {text!r}") from None
        if not math.isfinite(v):
            raise ConfigError(f"{option} {field}: must be a finite number, got {p!r} in {text!r}")
        values.append(v)
    return values


def _within(option: str, field: str, v: float, limit: float, unit: str) -> None:
    if not -limit <= v <= limit:
        raise ConfigError(f"{option} {field}: must be in [-{limit:g}, {limit:g}] {unit}, got {v:g}")


def parse_command(text: str) -> TimedCommand:
    """``"T,VX,VY,WZ"`` (s, m/s forward, m/s leftward, deg/s) -> a :class:`TimedCommand` (WZ in rad/s).

    T in [0, :data:`MAX_COMMAND_T_S`] s; |VX| <= :data:`MAX_VX_MPS`, |VY| <=
    :data:`MAX_VY_MPS`, |WZ| <= :data:`MAX_WZ_DEGPS`.  ``0,0,0`` after T is a
    stop.  Raises ConfigError (message starting ``--command``) naming the
    bad field and its range.
    """
    t, vx, vy, wz = _numbers("--command", ("T", "VX", "VY", "WZ"), text, 4)
    if not 0.0 <= t <= MAX_COMMAND_T_S:
        raise ConfigError(f"--command T: must be in [0, {MAX_COMMAND_T_S:g}] s, got {t:g}")
    _within("--command", "VX", vx, MAX_VX_MPS, "m/s")
    _within("--command", "VY", vy, MAX_VY_MPS, "m/s")
    _within("--command", "WZ", wz, MAX_WZ_DEGPS, "deg/s")
    return TimedCommand(t, WalkCommand.velocity(vx, vy, math.radians(wz)))


def parse_goal(text: str) -> WalkCommand:
    """``"X,Y[,YAW_DEG]"`` (m, m, degrees; world frame) -> a goal :class:`WalkCommand` (yaw in rad).

    |X|, |Y| <= :data:`MAX_GOAL_M`; |YAW_DEG| <= :data:`MAX_GOAL_YAW_DEG`
    (default 0).  Raises ConfigError (message starting ``--goal``) naming the
    bad field and its range.
    """
    values = _numbers("--goal", ("X", "Y", "YAW_DEG"), text, 2)
    x, y = values[0], values[1]
    yaw = values[2] if len(values) == 3 else 0.0
    _within("--goal", "X", x, MAX_GOAL_M, "m")
    _within("--goal", "Y", y, MAX_GOAL_M, "m")
    _within("--goal", "YAW_DEG", yaw, MAX_GOAL_YAW_DEG, "deg")
    return WalkCommand.goal(x, y, math.radians(yaw))


def attach_option_values(argv, options=("--goal", "--command")) -> list:
    """``argv`` with ``OPTION VALUE`` joined into ``OPTION=VALUE`` for the given options.

    argparse takes ``-0.5,0`` for an option of its own (it accepts only a
    plain negative number as a value), so ``--goal -0.5,0`` would fail; the
    joined form ``--goal=-0.5,0`` is always read as the value.
    """
    out, args, i = [], list(argv), 0
    while i < len(args):
        a = args[i]
        if a in options and i + 1 < len(args):
            out.append(f"{a}={args[i + 1]}")
            i += 2
        else:
            out.append(a)
            i += 1
    return out


def command_schedule(entries) -> tuple:
    """A validated schedule: the :class:`TimedCommand` s sorted by time; two at the same time are refused."""
    out = []
    for i, e in enumerate(entries):
        if not isinstance(e, TimedCommand):
            raise ConfigError(f"commands[{i}]: must be a TimedCommand, got {e!r}")
        if not _finite(e.t_s) or e.t_s < 0.0:
            raise ConfigError(f"commands[{i}].t_s: must be a finite time >= 0 s, got {e.t_s!r}")
        out.append(TimedCommand(float(e.t_s), WalkCommand(*e.command).validate(f"commands[{i}]")))
    out.sort(key=lambda e: e.t_s)
    for a, b in zip(out, out[1:]):
        if a.t_s == b.t_s:
            raise ConfigError(f"--command T: two commands at {a.t_s:g} s; each T must differ")
    return tuple(out)


def command_at(schedule, t: float) -> WalkCommand:
    """The command of a sorted schedule at time ``t`` (s): the last entry with t_s <= t; stand before the first.

    The switch times are read with the pushes' tolerance
    (:data:`~simreg_drake.core.push.TIME_EPS_S`), so an entry on the step
    grid takes effect on its tick whatever the rounding of the clock.
    """
    i = bisect_right([e.t_s for e in schedule], t + TIME_EPS_S)
    return schedule[i - 1].command if i > 0 else WalkCommand.stand()


# ------------------------------------------------------------ step planner
class StepLimits(NamedTuple):
    """What one step may do (m, rad, s), and when a goal counts as reached.

    The step is the kicking foot's landing pose relative to the pivot foot,
    in the pivot's heading frame: forward u in [-``max_backward_m``,
    ``max_forward_m``]; lateral distance, on the kicking foot's side, from
    the soles' disjoint clearance (:func:`~simreg_drake.core.heading.disjoint_lateral_offset`
    for the sole's yaw, plus ``clearance_m``) up to ``stance_width_m`` +
    ``max_sideways_m``; the sole yaws at most ``max_yaw_rad`` over its swing
    and stands at most that much turned from the pivot.  The body frame's
    move over a step (s of eq. 11) differs from the last step's by at most
    ``max_stride_change_m`` per axis, so the walk speeds up and brakes over
    steps instead of stopping dead (the COM cannot).  A long step turns
    less: the yaw limit falls linearly with the forward step to
    ``yaw_fraction_at_full_stride`` of it at ``max_forward_m``.
    """

    max_forward_m: float = 0.3
    max_backward_m: float = 0.15
    max_sideways_m: float = 0.1
    """How much wider than ``stance_width_m`` the feet may stand (the leading foot of a side step)."""
    max_yaw_rad: float = math.radians(30.0)
    max_stride_change_m: float = 0.1
    """Largest change (m) of the body frame's move from one step to the next, per axis."""
    yaw_fraction_at_full_stride: float = 0.5
    """The fraction of ``max_yaw_rad`` a sole may turn in a step of ``max_forward_m`` (linearly up to
    all of it in place): turning fast while striding fast upsets the COM."""
    stance_width_m: float = 0.09
    """Lateral distance between the feet standing side by side (2 ``foot_y_m``)."""
    clearance_m: float = 0.002
    """Least gap (m) the planner leaves between the soles, beyond touching."""
    nominal_step_s: float = 0.4
    """Step duration (s) assumed before a step has been measured (velocity mode)."""
    min_step_s: float = 0.2
    max_step_s: float = 1.0
    """Bounds (s) of the measured step duration the velocity mode uses."""
    position_tolerance_m: float = 0.005
    yaw_tolerance_rad: float = math.radians(1.0)
    """A foot is at its goal slot within these (m, rad)."""
    inner_boundary_offset_m: float = 0.0
    """Eq. (8)'s y-bar offset of the walk (the foot planner's ``inner_boundary_offset_m``): a landing is
    planned at least this far beside the pivot (grown with the yaw as the foot planner grows it, plus
    ``clearance_m``), so eq. (8) never holds the foot short of its landing.  0: the soles' clearance only."""

    @classmethod
    def for_walk(cls, stride_m: float, foot_y_m: float, **overrides) -> "StepLimits":
        """Limits for a walk of the given stride and initial foot spacing: forward ``stride_m``,
        backward half of it, sideways and the stride change a third, stance 2 ``foot_y_m``;
        ``overrides`` replace fields."""
        return cls(max_forward_m=stride_m, max_backward_m=0.5 * stride_m, max_sideways_m=stride_m / 3.0,
                   max_stride_change_m=stride_m / 3.0, stance_width_m=2.0 * foot_y_m)._replace(**overrides)

    def validate(self, sole: Sole) -> "StepLimits":
        """Raises ConfigError naming the first field out of its range (the stance must clear the soles)."""
        for field, v in zip(self._fields, self):
            if not _finite(v):
                raise ConfigError(f"step_limits.{field}: must be a finite number, got {v!r}")
        for field in ("max_forward_m", "max_backward_m", "max_stride_change_m", "stance_width_m",
                      "nominal_step_s", "min_step_s",
                      "position_tolerance_m", "yaw_tolerance_rad"):
            if not getattr(self, field) > 0.0:
                raise ConfigError(f"step_limits.{field}: must be > 0, got {getattr(self, field):g}")
        for field in ("max_sideways_m", "clearance_m"):
            if getattr(self, field) < 0.0:
                raise ConfigError(f"step_limits.{field}: must be >= 0 m, got {getattr(self, field):g}")
        if not 0.0 < self.max_yaw_rad <= math.radians(45.0):
            raise ConfigError(f"step_limits.max_yaw_rad: must be in (0, {math.radians(45.0):.4f}] rad (45 deg), "
                              f"got {self.max_yaw_rad:g}")
        if not 0.0 < self.yaw_fraction_at_full_stride <= 1.0:
            raise ConfigError(f"step_limits.yaw_fraction_at_full_stride: must be in (0, 1], "
                              f"got {self.yaw_fraction_at_full_stride:g}")
        if not self.min_step_s <= self.max_step_s:
            raise ConfigError(f"step_limits.max_step_s: must be >= min_step_s ({self.min_step_s:g} s), "
                              f"got {self.max_step_s:g}")
        least = disjoint_lateral_offset(0.0, sole) + self.clearance_m
        if not self.stance_width_m > least:
            raise ConfigError(f"step_limits.stance_width_m: must be > {least:g} m (two sole half widths plus "
                              f"clearance_m), got {self.stance_width_m:g}")
        return self


class StepPlan(NamedTuple):
    """The next step: where the kicking foot lands, relative to the pivot, and eq. (11)'s step vector.

    Positions in m and the yaw in rad, in the pivot's heading frame.
    """

    step: float
    """1: take this step; 0: no step (stopped, or the goal reached): stand."""
    landing_u_m: float
    """The kicking foot's landing point: forward of the pivot foot ..."""
    landing_w_m: float
    """... and to its left (negative: to its right)."""
    landing_yaw_rad: float
    """The kicking sole's yaw at landing minus the pivot's."""
    stride_u_m: float
    """s of eq. (11): the body frame's move over this step, forward ..."""
    stride_w_m: float
    """... and leftward, in the pivot's heading frame."""
    reached: float
    """Goal mode: 1 when both feet stand at the goal within the tolerances."""

    def landing_pose(self, pivot) -> Pose2:
        """The landing pose in the world (x, y, yaw) for a pivot pose."""
        return compose(pivot, self.landing_u_m, self.landing_w_m, self.landing_yaw_rad)


STEP_PLAN_SIZE = len(StepPlan._fields)


def _side(kicking_left: bool) -> float:
    return 1.0 if kicking_left else -1.0


def body_frame(foot, foot_is_left: bool, stance_width_m: float) -> Pose2:
    """The body frame a foot pose implies: half the stance width beside it, toward the other foot, same yaw."""
    return compose(foot, 0.0, -_side(foot_is_left) * 0.5 * stance_width_m, 0.0)


def foot_slot(body, left: bool, stance_width_m: float) -> Pose2:
    """Where the left (``left``) or right foot stands in a body frame: half the stance width to its side."""
    return compose(body, 0.0, _side(left) * 0.5 * stance_width_m, 0.0)


def poses_close(a, b, limits: StepLimits) -> bool:
    """Two poses within ``position_tolerance_m`` and ``yaw_tolerance_rad`` of each other."""
    return (math.hypot(b[0] - a[0], b[1] - a[1]) <= limits.position_tolerance_m
            and abs(angle_difference(b[2], a[2])) <= limits.yaw_tolerance_rad)


def goal_reached(left, right, goal, limits: StepLimits) -> bool:
    """Both feet (poses) stand in their slots beside the goal pose (:func:`foot_slot`) within the tolerances."""
    w = limits.stance_width_m
    return poses_close(left, foot_slot(goal, True, w), limits) and poses_close(right, foot_slot(goal, False, w),
                                                                                 limits)


def _clamp(v: float, lo: float, hi: float) -> float:
    return min(max(v, lo), hi)


def yaw_limit(step_u_m: float, limits: StepLimits) -> float:
    """The yaw limit (rad) of a step ``step_u_m`` forward or backward: ``max_yaw_rad`` in place, falling
    linearly to ``yaw_fraction_at_full_stride`` of it at ``max_forward_m``."""
    f = min(1.0, abs(step_u_m) / limits.max_forward_m)
    return limits.max_yaw_rad * (1.0 - (1.0 - limits.yaw_fraction_at_full_stride) * f)


def clamp_landing_yaw(yaw: float, kick0_yaw: float, limits: StepLimits, step_u_m: float = 0.0) -> float:
    """A landing yaw (rad, relative to the pivot) within the :func:`yaw_limit` of the pivot and of the
    lift-off yaw, for a step ``step_u_m`` forward.

    The swing's own turn is always kept within the limit; the splay to the
    pivot too, unless the sole lifted off turned more than twice the limit.
    """
    y = yaw_limit(step_u_m, limits)
    return _clamp(_clamp(yaw, -y, y), kick0_yaw - y, kick0_yaw + y)


def lateral_range(landing_yaw: float, kick0_yaw: float, kicking_left: bool, limits: StepLimits,
                  sole: Sole) -> tuple[float, float]:
    """(least, most) lateral distance (m, on the kicking side, > 0) of the landing from the pivot.

    The least keeps the soles disjoint through the swing (the offset for the
    larger of the lift-off and landing yaws, plus ``clearance_m``); the most
    is ``stance_width_m`` + ``max_sideways_m``.
    """
    side = _side(kicking_left)
    least = max(disjoint_lateral_offset(landing_yaw, sole, side), disjoint_lateral_offset(kick0_yaw, sole, side),
                inner_boundary_offset(limits.inner_boundary_offset_m, (landing_yaw, kick0_yaw), sole, side)
                if limits.inner_boundary_offset_m > 0.0 else 0.0) + limits.clearance_m
    return least, max(least, limits.stance_width_m + limits.max_sideways_m)


def clamp_landing(rel, kick0_yaw: float, kicking_left: bool, limits: StepLimits, sole: Sole,
                  previous=None) -> Pose2:
    """A landing pose relative to the pivot (u, w, yaw) moved into the :class:`StepLimits`.

    The yaw within :func:`clamp_landing_yaw` (for the body frame's forward
    move), the forward position within the step's reach, the lateral one
    within :func:`lateral_range`.  With ``previous`` (the last step's
    move, :func:`previous_stride`) the body frame's move is also kept
    within ``max_stride_change_m`` of it, where the reach and the soles'
    clearance allow: those win.
    """
    side = _side(kicking_left)
    half = 0.5 * limits.stance_width_m
    # The body frame's move of a landing (u, w, yaw): s = (u + side h sin yaw, w - side h (1 + cos yaw)).
    yaw = clamp_landing_yaw(rel[2], kick0_yaw, limits, rel[0] + side * half * math.sin(rel[2]))
    u, w = rel[0], rel[1]
    if previous is not None:
        d = limits.max_stride_change_m
        du, dw = side * half * math.sin(yaw), -side * half * (1.0 + math.cos(yaw))
        u = _clamp(u, previous[0] - d - du, previous[0] + d - du)
        w = _clamp(w, previous[1] - d - dw, previous[1] + d - dw)
    u = _clamp(u, -limits.max_backward_m, limits.max_forward_m)
    least, most = lateral_range(yaw, kick0_yaw, kicking_left, limits, sole)
    return Pose2(u, side * _clamp(side * w, least, most), yaw)


def _plan(landing_rel, kicking_left: bool, limits: StepLimits, step: float = 1.0,
          reached: float = 0.0) -> StepPlan:
    """The plan of a landing (relative to the pivot): its s is the move of the body frame, pivot to landed foot."""
    w = limits.stance_width_m
    body_s = body_frame(Pose2(0.0, 0.0, 0.0), not kicking_left, w)
    body_k = body_frame(Pose2(*landing_rel), kicking_left, w)
    return StepPlan(step, landing_rel[0], landing_rel[1], landing_rel[2], body_k.x - body_s.x,
                    body_k.y - body_s.y, reached)


def previous_stride(pivot, kicking, kicking_left: bool, limits: StepLimits) -> tuple[float, float]:
    """The body frame's move over the last step (m, in the pivot's frame): from the kicking foot's body
    frame (that foot pivoted then) to the pivot's.  (0, 0) with the feet side by side."""
    w = limits.stance_width_m
    bu, bw = to_heading(pivot, *body_frame(kicking, kicking_left, w)[:2])
    return -bu, _side(kicking_left) * 0.5 * w - bw


def _limit_change(au: float, aw: float, prev, limits: StepLimits) -> tuple[float, float]:
    d = limits.max_stride_change_m
    return _clamp(au, prev[0] - d, prev[0] + d), _clamp(aw, prev[1] - d, prev[1] + d)


def braking_stride(distance_m: float, limits: StepLimits) -> float:
    """The longest step (m) from which the walk can still brake to rest within ``distance_m``.

    Braking shortens each step by ``max_stride_change_m`` (delta): from a
    step s the body travels s + (s - delta) + (s - 2 delta) + ... until
    the steps reach 0; the largest s whose total is at most the distance.
    """
    delta, d = limits.max_stride_change_m, max(0.0, distance_m)
    n = 0
    while True:  # s in [n delta, (n + 1) delta): total (n + 1) s - delta n (n + 1) / 2
        s = (d + delta * n * (n + 1) / 2.0) / (n + 1)
        if s < (n + 1) * delta:
            return max(s, n * delta)
        n += 1


def stand_plan(pivot, kicking, kicking_left: bool, limits: StepLimits, sole: Sole, reached: float = 0.0
               ) -> StepPlan:
    """Stop: the kicking foot beside the pivot (same yaw, stance width), a step only if it is not there yet.

    The body frame stays (s = 0), so eq. (11) keeps the COM over the pivot
    during the squaring step.  After a step longer than
    ``max_stride_change_m`` the walk first brakes: a straight step that
    much shorter than the last one.
    """
    kick0 = relative_pose(pivot, kicking)
    prev = previous_stride(pivot, kicking, kicking_left, limits)
    if max(abs(prev[0]), abs(prev[1])) > limits.max_stride_change_m + 1e-12:
        w = limits.stance_width_m
        au, aw = _limit_change(0.0, 0.0, prev, limits)
        landing = foot_slot(compose(body_frame(pivot, not kicking_left, w), au, aw, 0.0), kicking_left, w)
        rel = clamp_landing(relative_pose(pivot, landing), kick0.yaw, kicking_left, limits, sole, prev)
        return _plan(rel, kicking_left, limits, 1.0, reached)
    rel = clamp_landing((0.0, _side(kicking_left) * limits.stance_width_m, 0.0), kick0.yaw, kicking_left,
                        limits, sole)
    step = 0.0 if poses_close(kicking, compose(pivot, *rel), limits) else 1.0
    plan = _plan(rel, kicking_left, limits, step, reached)
    return plan._replace(stride_u_m=0.0, stride_w_m=0.0) if step == 0.0 else plan


def step_duration(last_step_s: float, limits: StepLimits) -> float:
    """The step duration (s) the velocity mode plans with: the last one measured, or the nominal one, bounded."""
    t = last_step_s if _finite(last_step_s) and last_step_s > 0.0 else limits.nominal_step_s
    return _clamp(t, limits.min_step_s, limits.max_step_s)


def plan_velocity_step(pivot, kicking, kicking_left: bool, command: WalkCommand, last_step_s: float,
                       limits: StepLimits, sole: Sole, lag=(0.0, 0.0, 0.0)) -> StepPlan:
    """Velocity mode: the step that moves the body frame as the command would over one step duration.

    T = :func:`step_duration` (the last step's duration, so the mean speed
    tracks the command: s = v T per step).  The landing yaw is wz T
    relative to the pivot, bounded (:func:`clamp_landing_yaw`); the body
    frame moves along the arc of the commanded (vx, vy) turning at the yaw
    actually taken (:func:`~simreg_drake.core.heading.arc_displacement`);
    the kicking foot lands in its slot of the moved body frame, moved into
    the limits (:func:`clamp_landing`), and s is what the body frame then
    moves.  A side step of the leading foot (the one on the side of vy)
    also takes the part of the trailing step that the soles' clearance
    holds back, so the lateral mean speed tracks vy too.  The move differs
    from the last step's by at most ``max_stride_change_m`` per axis.  A
    stop command gives :func:`stand_plan`.  Poses (x, y, yaw) in m and rad,
    world frame; ``kicking`` is the kicking foot's pose at lift-off.
    ``lag`` (m, m, rad, in the pivot's body frame): how far the commanded
    body (the command integrated over time) is ahead of where the walk's
    body frame is; the step adds it, within the limits, so the walk catches
    up after a start or a change of command and the mean speed follows the
    command rather than trailing it by the ramp.
    """
    if command.is_stop:
        return stand_plan(pivot, kicking, kicking_left, limits, sole)
    w = limits.stance_width_m
    t = step_duration(last_step_s, limits)
    kick0 = relative_pose(pivot, kicking)
    yaw = clamp_landing_yaw(command.wz_radps * t + lag[2], kick0.yaw, limits, command.vx_mps * t + lag[0])
    au, aw = arc_displacement(command.vx_mps, command.vy_mps, yaw / t, t)
    au, aw = au + lag[0], aw + lag[1]
    side = _side(kicking_left)
    if side * aw > 0.0:
        # A leading side step also takes what the trailing one cannot: that one is held at the
        # soles' clearance, so the body frame moves v T per step on average.
        trailing = max(0.0, w - lateral_range(yaw, kick0.yaw, not kicking_left, limits, sole)[0])
        aw += side * max(0.0, abs(aw) - trailing)
    prev = previous_stride(pivot, kicking, kicking_left, limits)
    au, aw = _limit_change(au, aw, prev, limits)
    body = body_frame(pivot, not kicking_left, w)
    landing = foot_slot(compose(body, au, aw, yaw), kicking_left, w)
    rel = clamp_landing(relative_pose(pivot, landing), kick0.yaw, kicking_left, limits, sole, prev)
    return _plan(rel, kicking_left, limits)


def _box_reach(bearing: float, forward: float, backward: float, lateral: float) -> float:
    """How far (m) a box [-backward, forward] x [-lateral, lateral] reaches from its centre along ``bearing``."""
    c, s = math.cos(bearing), math.sin(bearing)
    reach = math.inf
    if c > 1e-12:
        reach = forward / c
    elif c < -1e-12:
        reach = backward / -c
    if abs(s) > 1e-12:
        reach = min(reach, lateral / abs(s))
    return reach


def goal_facing(body, goal, limits: StepLimits, sole: Sole) -> float:
    """The heading (rad, relative to ``body``'s yaw) to turn toward while walking to ``goal``: the first
    of :func:`goal_strategy`."""
    return goal_strategy(body, goal, limits, sole)[0]


def goal_strategy(body, goal, limits: StepLimits, sole: Sole):
    """(heading to turn toward, rad relative to ``body``'s yaw; the walking direction) toward ``goal``.

    The cheapest in estimated steps of: facing the goal's yaw all along
    (holonomic steps along the bearing; only within ``max_forward_m`` of
    the goal), or facing so that the goal lies
    straight ahead, behind, to the left or to the right, walking there
    with forward, backward or side steps and turning to the goal's yaw at
    the end.  A step turns the body by about half of ``max_yaw_rad`` in a
    steady turn; a side step reaches ``max_sideways_m`` when it leads and
    the stance width less the disjoint clearance when it trails.  Forward
    wins ties, then backward, then the sides.  The walking direction is
    None for the holonomic steps, else the direction of the steps in the
    body frame (rad: 0 forward, pi backward, +-pi/2 leftward / rightward).
    """
    gu, gw = to_heading(body, goal[0], goal[1])
    d = math.hypot(gu, gw)
    to_yaw = angle_difference(goal[2], body[2])
    if d <= limits.max_sideways_m:
        return to_yaw, None
    turn = 0.5 * limits.max_yaw_rad
    lateral = 0.5 * (limits.max_sideways_m + limits.stance_width_m
                     - disjoint_lateral_offset(0.0, sole) - limits.clearance_m)
    bearing = math.atan2(gw, gu)
    best, best_cost = (to_yaw, None), math.inf
    if d <= limits.max_forward_m:  # holonomic steps only near the goal: crabbing at speed upsets the COM
        best_cost = max(d / _box_reach(bearing, limits.max_forward_m, limits.max_backward_m, lateral),
                        abs(to_yaw) / turn)
    for alpha, reach in ((0.0, limits.max_forward_m), (math.pi, limits.max_backward_m),
                         (0.5 * math.pi, lateral), (-0.5 * math.pi, lateral)):
        face = angle_difference(bearing, alpha)
        cost = max(d / reach, abs(face) / turn) + abs(angle_difference(to_yaw, face)) / turn
        if cost < best_cost - 1e-9:
            best, best_cost = (face, alpha), cost
    return best


def plan_goal_step(pivot, kicking, kicking_left: bool, goal, limits: StepLimits, sole: Sole) -> StepPlan:
    """Goal mode: the next step toward standing at ``goal`` (x, y, yaw; world) with the feet beside it.

    * Both feet in their goal slots (:func:`goal_reached`): no step,
      ``reached`` = 1.
    * The kicking foot's goal slot within reach of the pivot (the
      :class:`StepLimits`, and a move of the body frame within
      ``max_stride_change_m`` of the last step's and of 0, the move of the
      step after it): it lands there (the final steps: this one, and the
      other foot's into its slot).
    * Otherwise the body frame turns toward :func:`goal_strategy`'s
      heading (bounded) and moves toward the goal: along the body frame's
      own axis of the chosen walking direction (forward, backward or
      sideways: the turn takes out the rest, no crab walk at speed), or
      straight at the goal for holonomic steps; the move scaled into the
      box of one step and to :func:`braking_stride` of the distance (so the
      walk brakes in time), then within ``max_stride_change_m`` of the last
      step's; the kicking foot lands in its slot of the moved body frame,
      moved into the limits.

    Poses (x, y, yaw) in m and rad, world frame; ``kicking`` is the kicking
    foot's pose at lift-off.
    """
    w = limits.stance_width_m
    k_slot, s_slot = foot_slot(goal, kicking_left, w), foot_slot(goal, not kicking_left, w)
    if poses_close(pivot, s_slot, limits) and poses_close(kicking, k_slot, limits):
        return stand_plan(pivot, kicking, kicking_left, limits, sole, reached=1.0)._replace(step=0.0)
    kick0 = relative_pose(pivot, kicking)
    prev = previous_stride(pivot, kicking, kicking_left, limits)
    final = relative_pose(pivot, k_slot)
    rel = clamp_landing(final, kick0.yaw, kicking_left, limits, sole, prev)
    plan = _plan(final, kicking_left, limits)
    if (abs(rel.x - final.x) <= 1e-12 and abs(rel.y - final.y) <= 1e-12
            and abs(angle_difference(rel.yaw, final.yaw)) <= 1e-12
            and max(abs(plan.stride_u_m), abs(plan.stride_w_m)) <= limits.max_stride_change_m + 1e-12):
        return plan  # the other foot's step into its slot then moves the body frame by 0: brakable
    body = body_frame(pivot, not kicking_left, w)
    face, alpha = goal_strategy(body, goal, limits, sole)
    gu, gw = to_heading(body, goal[0], goal[1])
    if alpha is not None:  # along the walking direction's own axis, never away from the goal
        if abs(math.sin(alpha)) < 0.5:
            gu, gw = (max(gu, 0.0) if math.cos(alpha) > 0.0 else min(gu, 0.0)), 0.0
        else:
            gu, gw = 0.0, (max(gw, 0.0) if math.sin(alpha) > 0.0 else min(gw, 0.0))
    scale = 1.0
    if gu > limits.max_forward_m:
        scale = limits.max_forward_m / gu
    elif gu < -limits.max_backward_m:
        scale = limits.max_backward_m / -gu
    if abs(gw) > limits.max_sideways_m:
        scale = min(scale, limits.max_sideways_m / abs(gw))
    d = math.hypot(gu, gw)
    if scale * d > 0.0:
        scale = min(scale, braking_stride(d, limits) / d)
    au, aw = _limit_change(scale * gu, scale * gw, prev, limits)
    yaw = clamp_landing_yaw(face, kick0.yaw, limits, au)
    landing = foot_slot(compose(body, au, aw, yaw), kicking_left, w)
    rel = clamp_landing(relative_pose(pivot, landing), kick0.yaw, kicking_left, limits, sole, prev)
    return _plan(rel, kicking_left, limits)


def plan_step(pivot, kicking, kicking_left: bool, command: WalkCommand, last_step_s: float, limits: StepLimits,
              sole: Sole, lag=(0.0, 0.0, 0.0)) -> StepPlan:
    """The next step for a command: :func:`plan_goal_step` in goal mode (unless stopped), else
    :func:`plan_velocity_step` (with its ``lag``)."""
    command = WalkCommand(*command)
    if command.is_goal and not command.is_stop:
        return plan_goal_step(pivot, kicking, kicking_left, command.goal_pose, limits, sole)
    return plan_velocity_step(pivot, kicking, kicking_left, command, last_step_s, limits, sole, lag)


def advance_commanded_body(body, command: WalkCommand, dt: float) -> Pose2:
    """The commanded body pose ``dt`` (s) later: moved along the arc of the command's (vx, vy) turning at wz
    (in its own heading frame)."""
    du, dw = arc_displacement(command.vx_mps, command.vy_mps, command.wz_radps, dt)
    return compose(body, du, dw, command.wz_radps * dt)


def capped_lag(body, commanded_body, limits: StepLimits) -> Pose2:
    """The commanded body seen from the walk's ``body`` frame (m, m, rad), each part capped at what one
    step can catch up (``max_stride_change_m``; ``max_yaw_rad``): the velocity mode's ``lag``."""
    rel = relative_pose(body, commanded_body)
    d, a = limits.max_stride_change_m, limits.max_yaw_rad
    return Pose2(_clamp(rel.x, -d, d), _clamp(rel.y, -d, d), _clamp(rel.yaw, -a, a))
