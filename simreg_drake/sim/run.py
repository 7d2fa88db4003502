"""Running any walking Diagram headless: the simulation loop, the fall test, events and pushes.

:func:`simulate_walking` runs a :class:`~simreg_drake.sim.diagram.WalkingDiagram`
(the pendulum, the mighty replay, the full body) from a fresh context into
a :class:`~simreg_drake.sim.results.WalkResult`.  Pushes take one route:
``pushes`` are set on the Diagram's ``push_force`` system in the run's
context, and whatever that context holds is listed in the result's events.
"""

import math
import signal
import threading
import time

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import EventStatus

from ..config import WalkConfig
from ..core.gait import FOOT_NAMES, SINGLE, GaitState
from ..core.push import validate_pushes
from ..errors import ConfigError
from .results import WalkResult

FALL_DISTANCE_M = 0.3
"""The walk has failed when the COM is farther than this from the desired ZMP."""

PUSH_SYSTEM = "push_force"
"""Name of the system that holds a Diagram's pushes (:class:`~simreg_drake.plants.push.PushForce`)."""


def extract_events(t: np.ndarray, gait: np.ndarray) -> list[dict]:
    """Lift-off and touchdown rows from the gait-state log (the foot's position, m, and yaw, rad, at that moment)."""
    events = []
    rows = gait.tolist()
    for i in range(1, len(t)):
        before, after = GaitState(*rows[i - 1]), GaitState(*rows[i])
        if before.phase == after.phase:
            continue
        if after.phase == SINGLE:
            foot, kind = after.kicking_foot, "liftoff"
        else:
            foot, kind = before.kicking_foot, "touchdown"
        x, y, yaw = after.foot_pose(foot)
        events.append({"t": float(t[i]), "event": kind, "foot": FOOT_NAMES[foot], "x": float(x), "y": float(y),
                       "yaw": float(yaw)})
    return events


def add_push_events(result: WalkResult, pushes) -> None:
    """Records ``pushes`` in ``result``: ``result.pushes`` and a ``push`` row in ``result.events`` each
    (t = start, x/y = the COM there, m; fx/fy = the force, N; duration, s), in time order."""
    result.pushes = tuple(pushes)
    rows = []
    for p in pushes:
        if len(result.t) == 0 or p.t_s > result.t[-1]:
            continue  # after the end of the run (or of a fall): never applied
        i = min(int(np.searchsorted(result.t, p.t_s)), len(result.t) - 1)
        rows.append({"t": float(p.t_s), "event": "push", "foot": "", "x": float(result.com_state[i, 0]),
                     "y": float(result.com_state[i, 1]), "fx": float(p.fx_n), "fy": float(p.fy_n),
                     "duration": float(p.duration_s)})
    result.events = sorted(result.events + rows, key=lambda e: e["t"])


MAX_STEPS_PER_TICK = 100
"""Bound on :func:`integration_step`'s split, so that an absurd configuration (a time constant of
nanoseconds) ends, falling, instead of taking billions of steps."""


def integration_step(config: WalkConfig, observer_bandwidth_radps: float = 20.0) -> float:
    """The fixed RK3 step (s) of :func:`simulate_walking`: the control period, split if needed.

    Every continuous block (pendulum, IP observer, foot filters) is linear
    and sees inputs held constant over each control tick, so one RK3 step
    per tick is accurate as long as the step is short against their fastest
    time constant (1 / omega, ``filter_tau_s``, 1 / observer bandwidth): the
    period is split into equal steps of at most 1/20 of it (the default
    1 ms tick is 1/20 of the 20 ms filter: one step per tick, local error
    ~ (h / tau)^4 / 24 ~ 3e-7 of the step, ~1e-6 m on a 0.3 m stride).
    """
    rate = max(1.0 / config.filter_tau_s, config.omega, observer_bandwidth_radps)
    n = max(1, math.ceil(min(config.control_period_s * rate / 0.05, MAX_STEPS_PER_TICK) - 1e-9))
    return config.control_period_s / n


def check_duration(duration_s) -> float:
    """``duration_s`` if it is a finite number > 0 (s), else ConfigError."""
    if not (isinstance(duration_s, (int, float)) and not isinstance(duration_s, bool)
            and math.isfinite(duration_s) and duration_s > 0):
        raise ConfigError(f"duration: must be > 0 s, got {duration_s}")
    return float(duration_s)


class _SigintFlag:
    """Within ``with``: Ctrl-C (SIGINT) sets ``raised`` instead of raising KeyboardInterrupt.

    A KeyboardInterrupt raised at an arbitrary point can land inside a
    pybind11 argument conversion of a system's calc, where it surfaces as a
    TypeError instead; so the simulation loop stops itself at the next
    monitor call.  Only in the main thread and over Python's default
    handler (anything else is left alone, and KeyboardInterrupt still works).
    """

    def __init__(self):
        self.raised = False
        self._previous = None

    def _handle(self, signum, frame):
        self.raised = True

    def __enter__(self):
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
            self._previous = signal.signal(signal.SIGINT, self._handle)
        return self

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
            self._previous = None
        return False


def set_pushes(walking, context, pushes) -> None:
    """Sets ``pushes`` on the Diagram's ``push_force`` system in ``context`` (ConfigError if it has none)."""
    pushes = validate_pushes(pushes)
    if not walking.has_system(PUSH_SYSTEM):
        if pushes:
            raise ConfigError(f"--push: the {walking.diagram.get_name()} diagram takes no pushes (no "
                              f"{PUSH_SYSTEM} system)")
        return
    system = walking.system(PUSH_SYSTEM)
    system.set_pushes(system.GetMyMutableContextFromRoot(context), pushes)


def simulate_walking(walking, duration_s: float, progress=None, realtime_rate: float | None = None,
                     fall_check=None, setup=None, pushes=None):
    """Simulates a built walking diagram (pendulum, mighty replay, full body) and collects its logs.

    Returns (WalkResult, the simulator's context, every log's data by name as
    (n, size) arrays).  Each call starts from a fresh default context of the
    diagram (``walking.initialize`` sets it up), so one built diagram runs
    many trials.

    * ``pushes`` (None: those of the default context, i.e. none) are set on
      the ``push_force`` system; the pushes of the run's context are listed
      in the result (``pushes`` and ``push`` events).
    * The run ends early (``fell``, with ``fall_reason`` and
      ``fall_time_s``) when the COM (the ``com_state_output`` of the system
      named ``walking.com_source``) is farther than :data:`FALL_DISTANCE_M`
      from the desired ZMP or not finite, or when ``fall_check(context)``
      returns a reason (str).
    * ``progress(t_sim)`` is called about every 0.1 s of simulated time;
      ``realtime_rate`` (e.g. 1.0) slows the run down for a live view;
      ``setup(context)`` is called on the fresh context after
      ``walking.initialize`` and the pushes.
    * Interrupted by Ctrl-C, it returns what was simulated so far with
      ``partial`` set (the interrupt propagates if nothing was logged yet).

    Integration: Drake's RK3 with fixed steps of :func:`integration_step`
    (one step per control tick by default), so the integrator never steps
    across a tick.
    """
    config = walking.config
    check_duration(duration_s)
    diagram = walking.diagram
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    walking.initialize(context)
    if pushes is not None:
        set_pushes(walking, context, pushes)
    if setup is not None:
        setup(context)
    observer = walking.system("ip_observer")
    ApplySimulatorConfig(SimulatorConfig(
        integration_scheme="runge_kutta3", use_error_control=False,
        max_step_size=integration_step(config, observer.observer_bandwidth_radps)), simulator)
    if realtime_rate:
        simulator.set_target_realtime_rate(realtime_rate)
    com_system = walking.system(walking.com_source)
    saturator = walking.system("zmp_saturator")
    com_context = com_system.GetMyContextFromRoot(context)
    sat_context = saturator.GetMyContextFromRoot(context)
    com_port, zmp_port = com_system.com_state_output, saturator.desired_zmp_output
    fell = {"value": False, "reason": "", "t": math.nan}
    succeeded = EventStatus.Succeeded()
    stop = _SigintFlag()

    def monitor(ctx):
        if stop.raised:
            return EventStatus.ReachedTermination(diagram, "interrupted")
        x, y, vx, vy = com_port.Eval(com_context).tolist()
        zx, zy = zmp_port.Eval(sat_context).tolist()
        # Written so that a NaN anywhere counts as a fall.
        if not (math.hypot(x - zx, y - zy) <= FALL_DISTANCE_M and math.isfinite(vx + vy)):
            d = math.hypot(x - zx, y - zy)
            fell.update(value=True, t=ctx.get_time(),
                        reason=(f"the COM {d:.3f} m from the desired ZMP (more than {FALL_DISTANCE_M:g} m)"
                                if math.isfinite(d + vx + vy) else "the COM state is not finite"))
            return EventStatus.ReachedTermination(diagram, "fell")
        if fall_check is not None:
            reason = fall_check(ctx)
            if reason:
                fell.update(value=True, reason=reason, t=ctx.get_time())
                return EventStatus.ReachedTermination(diagram, f"fell: {reason}")
        return succeeded

    simulator.set_monitor(monitor)
    chunk = 0.1
    interrupted = False
    t_wall = time.perf_counter()
    try:
        # Initialize() runs Python calcs from C++ too: a SIGINT there must also only set the flag.
        with stop:
            simulator.Initialize()
            t_wall = time.perf_counter()
            i = 0
            while context.get_time() < duration_s - 1e-12 and not fell["value"] and not stop.raised:
                i += 1
                status = simulator.AdvanceTo(min(duration_s, i * chunk))
                if progress is not None:
                    progress(context.get_time())
                if status.reason() == status.ReturnReason.kReachedTerminationCondition:
                    break
        interrupted = stop.raised
    except KeyboardInterrupt:
        interrupted = True
    finally:
        # The monitor closes over the diagram and its context, which the Simulator
        # holds: a reference cycle through C++ that Python's collector cannot see,
        # so without this every run would leak its Simulator and logs.
        simulator.clear_monitor()
    wall = time.perf_counter() - t_wall

    logs = {name: sink.FindLog(context) for name, sink in walking.loggers.items()}
    # An interrupt can land between two loggers' samples: keep the common part.
    n = min(log.num_samples() for log in logs.values())
    if interrupted and n == 0:
        raise KeyboardInterrupt
    t = logs["gait_state"].sample_times()[:n]
    data = {name: log.data().T[:n] for name, log in logs.items()}
    result = WalkResult(
        config=config, t=t, reference_com=data["reference_com"], com_state=data["com_state"],
        simulated_zmp=data["simulated_zmp"], desired_zmp=data["desired_zmp"],
        foot_targets=data["foot_targets"], foot_positions=data["foot_positions"],
        gait_state=data["gait_state"], support=data["support"],
        sim_time=float(context.get_time()), wall_time=wall, fell=fell["value"], partial=interrupted,
        fall_reason=fell["reason"], fall_time_s=fell["t"])
    result.add_walk_anywhere_logs(data)
    if not np.all(np.isfinite(result.com_state)) and not result.fell:
        result.fell, result.fall_reason = True, "the COM state is not finite"
        bad = np.flatnonzero(~np.all(np.isfinite(result.com_state), axis=1))
        result.fall_time_s = float(t[bad[0]]) if len(bad) else math.nan
    result.events = extract_events(result.t, result.gait_state)
    if walking.has_system(PUSH_SYSTEM):
        push = walking.system(PUSH_SYSTEM)
        add_push_events(result, push.pushes(push.GetMyContextFromRoot(context)))
    return result, context, data
