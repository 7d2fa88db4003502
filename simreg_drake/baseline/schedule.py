"""Time-slaved footsteps for the baseline controller: the gait as a function of time.

A :class:`FootstepSchedule` is the footsteps and step times of a run
(usually the undisturbed simulated-regulator walk, from
:func:`simreg_drake.sim.run.extract_events`): each step lifts a foot at a
time, sets it down at another time at a given place, whatever the COM
does.  The kernels below turn it into a :class:`~simreg_drake.core.gait.GaitState`,
the 3-D feet and a ZMP reference through the soles; :class:`ScheduledGait`
is the Drake system that plays it.
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..core.gait import (DOUBLE, FOOT_NAMES, LEFT, RIGHT, SETTLED, SINGLE, SUPPORT_SIZE,
                         WALKING, GaitState)
from ..core.polygon import Sole
from ..core.stepping import StepBounds
from ..core.swing import swing_height_function
from ..errors import SimregError

EVENT_EPS_S = 1e-6
"""Tolerance (s) on the schedule's times: an event logged at a control tick takes effect in the
update of that tick whatever the rounding of the simulator's time (a tick is 1 ms)."""


@dataclass(frozen=True)
class ScheduledStep:
    """One step: ``foot`` (LEFT / RIGHT) lifts at ``liftoff_s`` from ``from_xy`` and lands at
    ``touchdown_s`` on ``to_xy`` (s, m, world x/y)."""

    foot: int
    liftoff_s: float
    touchdown_s: float
    from_xy: tuple
    to_xy: tuple


@dataclass(frozen=True)
class FootstepSchedule:
    """Initial feet (m), the first pivot (LEFT / RIGHT) and the steps in time order."""

    left_xy: tuple
    right_xy: tuple
    first_pivot: int
    steps: tuple

    @classmethod
    def from_events(cls, events, initial_feet, first_swing_foot: str = "right") -> "FootstepSchedule":
        """The schedule of a run's ``liftoff`` / ``touchdown`` events (other events are ignored).

        ``initial_feet``: ((left x, y), (right x, y)) of the initial stance
        (m); ``first_swing_foot``: ``"left"`` or ``"right"``.  Each lift-off
        is paired with the next touchdown of the same foot; a foot still in
        the air when the run ended is left out.  Raises SimregError if the
        events are not in time order or do not alternate.
        """
        names = {n: i for i, n in enumerate(FOOT_NAMES)}
        steps, open_step, last_t = [], None, -math.inf
        for e in events:
            if e["event"] not in ("liftoff", "touchdown"):
                continue
            if e["t"] < last_t:
                raise SimregError(f"footstep schedule: events out of time order at t = {e['t']}")
            last_t = e["t"]
            foot = names[e["foot"]]
            if e["event"] == "liftoff":
                if open_step is not None:
                    raise SimregError(f"footstep schedule: lift-off at t = {e['t']} with a foot in the air")
                open_step = (foot, float(e["t"]), (float(e["x"]), float(e["y"])))
            else:
                if open_step is None or open_step[0] != foot:
                    raise SimregError(f"footstep schedule: touchdown of the {e['foot']} foot at t = {e['t']} "
                                      "without its lift-off")
                steps.append(ScheduledStep(foot, open_step[1], float(e["t"]), open_step[2],
                                           (float(e["x"]), float(e["y"]))))
                open_step = None
        first_pivot = LEFT if first_swing_foot == "right" else RIGHT
        left, right = (tuple(float(v) for v in xy) for xy in initial_feet)
        return cls(left, right, first_pivot, tuple(steps))

    @property
    def end_s(self) -> float:
        """Time of the last touchdown (0 with no step)."""
        return self.steps[-1].touchdown_s if self.steps else 0.0

    def check_step_bounds(self, bounds: StepBounds) -> "FootstepSchedule":
        """Raises SimregError naming the first step outside the legs' ``bounds`` (a
        :class:`~simreg_drake.core.stepping.StepBounds`: landing within ``max_length_m`` along x and
        ``max_width_m`` across from the pivot foot, a swing of at least ``min_swing_s``); returns self."""
        b = StepBounds(*bounds)
        feet = [tuple(self.left_xy), tuple(self.right_xy)]
        for i, step in enumerate(self.steps, 1):
            px, py = feet[1 - step.foot]
            dx, dy = step.to_xy[0] - px, step.to_xy[1] - py
            swing = step.touchdown_s - step.liftoff_s
            if abs(dx) > b.max_length_m + 1e-9 or abs(dy) > b.max_width_m + 1e-9 or swing < b.min_swing_s - 1e-9:
                raise SimregError(
                    f"footstep schedule: step {i} ({FOOT_NAMES[step.foot]} foot, t = {step.liftoff_s:g} - "
                    f"{step.touchdown_s:g} s) lands {dx:+.3f} m along, {dy:+.3f} m across the pivot after a "
                    f"{swing:.3f} s swing, outside the step bounds ({b.max_length_m} m, {b.max_width_m} m, "
                    f"{b.min_swing_s} s)")
            feet[step.foot] = tuple(step.to_xy)
        return self

    def double_support_s(self) -> float:
        """Mean duration (s) of the double supports between steps (0.2 s with fewer than two steps)."""
        gaps = [b.liftoff_s - a.touchdown_s for a, b in zip(self.steps, self.steps[1:])]
        return float(np.mean(gaps)) if gaps else 0.2


def gait_state_at(schedule: FootstepSchedule, t: float) -> GaitState:
    """The :class:`~simreg_drake.core.gait.GaitState` the schedule prescribes at ``t`` (s).

    Single support from a step's lift-off (included) to its touchdown
    (excluded); kick0 is the lift-off spot, radius the step length (so
    theta of eq. 10 runs 0 to 1 along it); stage is WALKING until the last
    touchdown, then SETTLED.  The reference is left at 0 (the baseline has
    no eq. 11).
    """
    feet = [tuple(schedule.left_xy), tuple(schedule.right_xy)]
    pivot, phase, done = schedule.first_pivot, DOUBLE, 0
    kick0, radius = (0.0, 0.0), 0.0
    for step in schedule.steps:
        if t < step.liftoff_s - EVENT_EPS_S:
            break
        if t < step.touchdown_s - EVENT_EPS_S:
            phase, pivot = SINGLE, 1 - step.foot
            kick0 = tuple(float(v) for v in step.from_xy)
            radius = math.dist(step.from_xy, step.to_xy)
            break
        feet[step.foot] = tuple(step.to_xy)
        pivot, done = step.foot, done + 1
    stage = WALKING if done < len(schedule.steps) else SETTLED
    (lx, ly), (rx, ry) = feet
    return GaitState(phase=phase, pivot=float(pivot), left_x=float(lx), left_y=float(ly), right_x=float(rx),
                     right_y=float(ry), kick0_x=kick0[0], kick0_y=kick0[1], radius=float(radius),
                     steps_done=float(done), stage=stage, ref_x=0.0, ref_y=0.0)


def _min_jerk(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s))


def scheduled_feet(schedule: FootstepSchedule, t: float, swing_height_m: float,
                   profile: str = "ellipse") -> np.ndarray:
    """Desired 3-D feet [left x, y, z, right x, y, z] (m, world) at ``t`` (s).

    A standing foot is where it stands, z = 0.  The swing foot moves from
    its lift-off spot to its landing spot along a minimum-jerk profile of
    the swing time s in [0, 1], and rises by eq. (9) (``ellipse``) or the
    ``box`` profile of theta = s (the same heights as the simulated
    regulator's swing foot).
    """
    g = gait_state_at(schedule, t)
    out = np.array([g.left_x, g.left_y, 0.0, g.right_x, g.right_y, 0.0])
    if g.is_single:
        step = next(s for s in schedule.steps if s.liftoff_s - EVENT_EPS_S <= t < s.touchdown_s - EVENT_EPS_S)
        s = (t - step.liftoff_s) / max(step.touchdown_s - step.liftoff_s, 1e-9)
        k = step.foot
        a, b = np.asarray(step.from_xy), np.asarray(step.to_xy)
        out[3 * k:3 * k + 2] = a + _min_jerk(s) * (b - a)
        out[3 * k + 2] = swing_height_function(profile)(min(max(s, 0.0), 1.0), swing_height_m)
    return out


def zmp_reference_knots(schedule: FootstepSchedule, sole: Sole, initial_com_m, end_s: float):
    """Knots (times (n,), points (2, n), s and m) of the piecewise-linear ZMP reference through the soles.

    The ZMP stands at the pivot sole's centre through each single support,
    moves linearly to the next pivot's centre over each double support (the
    first one from the initial COM), and after the last touchdown moves to
    the middle of the two soles over the schedule's mean double-support
    time, where it stays until ``end_s`` (the last two knots equal: a
    stationary end, as Drake's ZmpPlanner wants).
    """
    sole = Sole(*sole)
    centre = np.array([0.5 * (sole.toe_m - sole.heel_m), 0.0])
    g0 = gait_state_at(schedule, 0.0)
    feet = [np.array(g0.foot_xy(LEFT)), np.array(g0.foot_xy(RIGHT))]
    times, points = [0.0], [np.asarray(initial_com_m, float)]
    for step in schedule.steps:
        pivot = feet[1 - step.foot] + centre
        times += [step.liftoff_s, step.touchdown_s]
        points += [pivot, pivot]
        feet[step.foot] = np.asarray(step.to_xy, float)
    t_last = times[-1]
    mid = 0.5 * (feet[0] + feet[1]) + centre
    t_mid = t_last + schedule.double_support_s()
    if not schedule.steps:
        t_mid = 0.0
    end = max(end_s, t_mid + 1.0)
    times += [t_mid, end]
    points += [mid, mid]
    times, points = np.array(times), np.array(points).T
    # Drop repeated knots (t_mid = 0 with no step), keeping the last: the stationary end.
    keep = np.concatenate([np.diff(times) > 1e-9, [True]])
    return times[keep], points[:, keep]


class ScheduledGait(LeafSystem):
    """Plays a :class:`FootstepSchedule`: the time-slaved counterpart of GaitTransition and SwingFootTrajectory.

    Discrete state: a :class:`~simreg_drake.core.gait.GaitState`, set every
    ``period_s`` T to :func:`gait_state_at` (schedule, t + T) -- the feet follow the clock,
    not the COM.  (The update of the tick at t holds over [t, t + T) and
    the loggers sample it at t + T, before that tick's update: with t + T
    the logged events fall on the schedule's times, as the simulated
    regulator's, logged the same way, did.)  Outputs: ``gait_state``;
    ``support`` (the :class:`~simreg_drake.core.gait.Support` of the soles on
    the ground, from the state); ``foot_targets`` [left x, y, right x, y]
    (m: standing feet, the swing foot's landing spot); ``foot_positions``
    (:func:`scheduled_feet`, m, a function of time, the swing ``profile``
    of height ``swing_height_m``).

    .. pydrake_system::

        name: ScheduledGait
        output_ports:
        - gait_state
        - support
        - foot_targets
        - foot_positions
    """

    def __init__(self, schedule: FootstepSchedule, *, swing_height_m: float, profile: str = "ellipse",
                 period_s: float = 0.001):
        super().__init__()
        self._schedule = schedule
        self._h = float(swing_height_m)
        self._profile = profile
        swing_height_function(profile)  # refuses an unknown profile here, not at the first tick
        self._period = period_s
        self._state_index = self.DeclareDiscreteState(BasicVector(list(gait_state_at(schedule, 0.0))))
        xd = {self.xd_ticket()}
        self.gait_state_output = self.DeclareStateOutputPort("gait_state", self._state_index)
        self.support_output = self.DeclareVectorOutputPort(
            "support", SUPPORT_SIZE, self._calc_support, prerequisites_of_calc=xd)
        self.foot_targets_output = self.DeclareVectorOutputPort(
            "foot_targets", 4, self._calc_foot_targets, prerequisites_of_calc=xd)
        self.foot_positions_output = self.DeclareVectorOutputPort(
            "foot_positions", 6, self._calc_foot_positions, prerequisites_of_calc={self.time_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    @property
    def schedule(self) -> FootstepSchedule:
        return self._schedule

    def _state(self, context) -> GaitState:
        return GaitState(*context.get_discrete_state(self._state_index).get_value().tolist())

    def _calc_support(self, context, output):
        output.SetFromVector(self._state(context).support())

    def _calc_foot_targets(self, context, output):
        g = self._state(context)
        out = np.array([g.left_x, g.left_y, g.right_x, g.right_y])
        if g.is_single:
            done = int(round(g.steps_done))
            step = self._schedule.steps[done]
            out[2 * step.foot:2 * step.foot + 2] = step.to_xy
        output.SetFromVector(out)

    def _calc_foot_positions(self, context, output):
        output.SetFromVector(scheduled_feet(self._schedule, context.get_time(), self._h, self._profile))

    def _update(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(
            list(gait_state_at(self._schedule, context.get_time() + self._period)))
