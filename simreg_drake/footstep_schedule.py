"""Time-slaved footsteps for the baseline controller (issue 5): the gait as a function of time.

A :class:`FootstepSchedule` is the footsteps and step times of a run
(usually the undisturbed simulated-regulator walk, from
:func:`simreg_drake.walk.extract_events`): each step lifts a foot at a
time, sets it down at another time at a given place, whatever the COM
does.  The kernels below turn it into the gait-state vector of
:mod:`simreg_drake.gait_state`, the 3-D feet and a ZMP reference through
the soles; :class:`ScheduledGait` is the Drake system that plays it.
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from . import gait_state as gs
from .config import WalkConfig
from .errors import SimregError
from .kernels import box_swing_height, swing_height
from .zmp_saturator import SUPPORT_SIZE

EVENT_EPS_S = 1e-6
"""Tolerance (s) on the schedule's times: an event logged at a control tick takes effect in the
update of that tick whatever the rounding of the simulator's time (a tick is 1 ms)."""


@dataclass(frozen=True)
class ScheduledStep:
    """One step: ``foot`` (gs.LEFT / gs.RIGHT) lifts at ``liftoff_s`` from ``from_xy`` and lands at
    ``touchdown_s`` on ``to_xy`` (s, m, world x/y)."""

    foot: int
    liftoff_s: float
    touchdown_s: float
    from_xy: tuple
    to_xy: tuple


@dataclass(frozen=True)
class FootstepSchedule:
    """Initial feet (m), the first pivot (gs.LEFT / gs.RIGHT) and the steps in time order."""

    left_xy: tuple
    right_xy: tuple
    first_pivot: int
    steps: tuple

    @classmethod
    def from_events(cls, events, config: WalkConfig) -> "FootstepSchedule":
        """The schedule of a run's ``liftoff`` / ``touchdown`` events (other events are ignored).

        Each lift-off is paired with the next touchdown of the same foot; a
        foot still in the air when the run ended is left out.  Raises
        SimregError if the events are not in time order or do not alternate.
        """
        config.validate()
        names = {n: i for i, n in enumerate(gs.FOOT_NAMES)}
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
        first_pivot = gs.LEFT if config.first_swing_foot == "right" else gs.RIGHT
        return cls((0.0, config.foot_y_m), (0.0, -config.foot_y_m), first_pivot, tuple(steps))

    @property
    def end_s(self) -> float:
        """Time of the last touchdown (0 with no step)."""
        return self.steps[-1].touchdown_s if self.steps else 0.0

    def double_support_s(self) -> float:
        """Mean duration (s) of the double supports between steps (0.2 s with fewer than two steps)."""
        gaps = [b.liftoff_s - a.touchdown_s for a, b in zip(self.steps, self.steps[1:])]
        return float(np.mean(gaps)) if gaps else 0.2


def gait_state_at(schedule: FootstepSchedule, t: float) -> np.ndarray:
    """The gait-state vector (:mod:`~simreg_drake.gait_state`) the schedule prescribes at ``t`` (s).

    Single support from a step's lift-off (included) to its touchdown
    (excluded); KICK0 is the lift-off spot, RADIUS the step length (so
    theta of eq. 10 runs 0 to 1 along it); STAGE is WALKING until the last
    touchdown, then SETTLED.  REF is left at 0 (the baseline has no eq. 11).
    """
    g = np.zeros(gs.SIZE)
    feet = [list(schedule.left_xy), list(schedule.right_xy)]
    pivot, phase, done = schedule.first_pivot, gs.DOUBLE, 0
    for step in schedule.steps:
        if t < step.liftoff_s - EVENT_EPS_S:
            break
        if t < step.touchdown_s - EVENT_EPS_S:
            phase, pivot = gs.SINGLE, 1 - step.foot
            g[gs.KICK0_X:gs.KICK0_Y + 1] = step.from_xy
            g[gs.RADIUS] = math.dist(step.from_xy, step.to_xy)
            break
        feet[step.foot] = list(step.to_xy)
        pivot, done = step.foot, done + 1
    g[gs.PHASE], g[gs.PIVOT], g[gs.STEPS_DONE] = phase, pivot, done
    g[gs.LEFT_X:gs.LEFT_Y + 1] = feet[gs.LEFT]
    g[gs.RIGHT_X:gs.RIGHT_Y + 1] = feet[gs.RIGHT]
    g[gs.STAGE] = gs.WALKING if done < len(schedule.steps) else gs.SETTLED
    return g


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
    out = np.array([g[gs.LEFT_X], g[gs.LEFT_Y], 0.0, g[gs.RIGHT_X], g[gs.RIGHT_Y], 0.0])
    if gs.is_single(g):
        step = next(s for s in schedule.steps if s.liftoff_s - EVENT_EPS_S <= t < s.touchdown_s - EVENT_EPS_S)
        s = (t - step.liftoff_s) / max(step.touchdown_s - step.liftoff_s, 1e-9)
        k = step.foot
        a, b = np.asarray(step.from_xy), np.asarray(step.to_xy)
        out[3 * k:3 * k + 2] = a + _min_jerk(s) * (b - a)
        height = box_swing_height if profile == "box" else swing_height
        out[3 * k + 2] = height(min(max(s, 0.0), 1.0), swing_height_m)
    return out


def zmp_reference_knots(schedule: FootstepSchedule, config: WalkConfig, end_s: float):
    """Knots (times (n,), points (2, n), s and m) of the piecewise-linear ZMP reference through the soles.

    The ZMP stands at the pivot sole's centre through each single support,
    moves linearly to the next pivot's centre over each double support (the
    first one from the initial COM), and after the last touchdown moves to
    the middle of the two soles over the schedule's mean double-support
    time, where it stays until ``end_s`` (the last two knots equal: a
    stationary end, as Drake's ZmpPlanner wants).
    """
    centre = np.array([0.5 * (config.sole_toe_m - config.sole_heel_m), 0.0])
    g0 = gait_state_at(schedule, 0.0)
    feet = [g0[gs.LEFT_X:gs.LEFT_Y + 1].copy(), g0[gs.RIGHT_X:gs.RIGHT_Y + 1].copy()]
    times, points = [0.0], [np.asarray(config.initial_com_m, float)]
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
    keep = np.concatenate([[True], np.diff(times) > 1e-9])  # drop repeated knots (t_mid = 0)
    return times[keep], points[:, keep]


class ScheduledGait(LeafSystem):
    """Plays a :class:`FootstepSchedule`: the time-slaved counterpart of GaitTransition and SwingFootTrajectory.

    Discrete state: the gait-state vector, set every control tick to
    :func:`gait_state_at` (schedule, t + T) -- the feet follow the clock,
    not the COM.  (The update of the tick at t holds over [t, t + T) and
    the loggers sample it at t + T, before that tick's update: with t + T
    the logged events fall on the schedule's times, as the simulated
    regulator's, logged the same way, did.)  Outputs: ``gait_state``; ``support`` (the
    :data:`~simreg_drake.zmp_saturator.SUPPORT_SIZE` vector of the soles on
    the ground, from the state); ``foot_targets`` [left x, y, right x, y]
    (m: standing feet, the swing foot's landing spot); ``foot_positions``
    (:func:`scheduled_feet`, m, a function of time).

    .. pydrake_system::

        name: ScheduledGait
        output_ports:
        - gait_state
        - support
        - foot_targets
        - foot_positions
    """

    def __init__(self, config: WalkConfig, schedule: FootstepSchedule):
        super().__init__()
        config.validate()
        self._schedule = schedule
        self._h = config.swing_height_m
        self._profile = config.swing_profile
        self._period = config.control_period_s
        self._state_index = self.DeclareDiscreteState(BasicVector(gait_state_at(schedule, 0.0)))
        xd = {self.xd_ticket()}
        self.gait_state_output = self.DeclareStateOutputPort("gait_state", self._state_index)
        self.support_output = self.DeclareVectorOutputPort(
            "support", SUPPORT_SIZE, self._calc_support, prerequisites_of_calc=xd)
        self.foot_targets_output = self.DeclareVectorOutputPort(
            "foot_targets", 4, self._calc_foot_targets, prerequisites_of_calc=xd)
        self.foot_positions_output = self.DeclareVectorOutputPort(
            "foot_positions", 6, self._calc_foot_positions, prerequisites_of_calc={self.time_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(config.control_period_s, 0.0, self._update)

    @property
    def schedule(self) -> FootstepSchedule:
        return self._schedule

    def _calc_support(self, context, output):
        g = context.get_discrete_state(self._state_index).get_value()
        left, right = gs.grounded(g)
        output.SetFromVector(list(g[gs.LEFT_X:gs.RIGHT_Y + 1]) + [float(left), float(right)])

    def _calc_foot_targets(self, context, output):
        g = context.get_discrete_state(self._state_index).get_value()
        out = np.array(g[gs.LEFT_X:gs.RIGHT_Y + 1])
        if gs.is_single(g):
            done = int(round(g[gs.STEPS_DONE]))
            step = self._schedule.steps[done]
            out[2 * step.foot:2 * step.foot + 2] = step.to_xy
        output.SetFromVector(out)

    def _calc_foot_positions(self, context, output):
        output.SetFromVector(scheduled_feet(self._schedule, context.get_time(), self._h, self._profile))

    def _update(self, context, discrete_state):
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(
            gait_state_at(self._schedule, context.get_time() + self._period))
