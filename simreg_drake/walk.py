"""Running the walk headless and turning the logs into results and files."""

import csv
import json
import math
import os
import signal
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import EventStatus

from . import gait_state as gs
from .config import WalkConfig
from .diagram import build_walking_diagram
from .errors import ConfigError
from .kernels import polygon_edges, project_edges, swing_progress
from .zmp_saturator import support_region

FALL_DISTANCE_M = 0.3
"""The walk has failed when the COM is farther than this from the desired ZMP."""

TRAJECTORY_COLUMNS = (
    "t", "ref_x", "ref_y", "com_x", "com_y", "comdot_x", "comdot_y", "zmp_sim_x", "zmp_sim_y",
    "zmp_des_x", "zmp_des_y", "left_target_x", "left_target_y", "right_target_x", "right_target_y",
    "left_x", "left_y", "left_z", "right_x", "right_y", "right_z", "support", "theta")


@dataclass
class WalkResult:
    """Logged signals of one run, sampled every control tick (arrays of shape (n, k))."""

    config: WalkConfig
    t: np.ndarray
    reference_com: np.ndarray
    com_state: np.ndarray
    simulated_zmp: np.ndarray
    desired_zmp: np.ndarray
    foot_targets: np.ndarray
    foot_positions: np.ndarray
    gait_state: np.ndarray
    support: np.ndarray
    sim_time: float
    wall_time: float
    fell: bool
    events: list = field(default_factory=list)
    partial: bool = False
    """True when the run was interrupted (Ctrl-C) before ``duration_s``: the logs end there."""
    pushes: tuple = ()
    """The :class:`~simreg_drake.push.Push` es applied during the run (issue 5)."""
    controller: str = "simreg"
    """``simreg`` (the paper) or ``zmp-preview`` (the time-slaved baseline)."""

    def support_labels(self) -> list[str]:
        return [gs.support_label(g) for g in self.gait_state]

    def extra_trajectory_columns(self) -> tuple:
        """Columns a model adds after :data:`TRAJECTORY_COLUMNS` in ``trajectory.csv`` (none here)."""
        return ()

    def extra_trajectory_values(self, i: int) -> list:
        """The values of :meth:`extra_trajectory_columns` at sample ``i``."""
        return []

    def max_zmp_outside_support(self) -> float:
        """Largest distance (m) of the desired ZMP outside the hull of the grounded soles."""
        c = self.config
        worst = 0.0
        regions = {}  # the support changes a few times a walk: one hull per distinct support
        for (zx, zy), sup in zip(self.desired_zmp.tolist(), map(tuple, self.support.tolist())):
            edges = regions.get(sup)
            if edges is None:
                edges = regions[sup] = polygon_edges(support_region(sup, c.sole_toe_m, c.sole_heel_m,
                                                                    c.sole_side_m))
            nx, ny = project_edges(edges, zx, zy)
            worst = max(worst, math.hypot(zx - nx, zy - ny))
        return worst

    def summary(self) -> dict:
        v = self.com_state[-1, 2:4]
        steps = int(round(self.gait_state[-1, gs.STEPS_DONE]))
        return {
            "steps": steps,
            "steps_commanded": self.config.steps,
            "stride_m": self.config.stride_m,
            "reading": self.config.reading,
            "fell": bool(self.fell),
            "partial": bool(self.partial),
            "final_com_speed": float(np.hypot(*v)),
            "final_com": [float(x) for x in self.com_state[-1, 0:2]],
            "final_feet_midpoint": [float(x) for x in 0.5 * (self.support[-1, 0:2] + self.support[-1, 2:4])],
            "max_zmp_outside_support": float(self.max_zmp_outside_support()),
            "first_liftoff_time": _first(self.events, "liftoff"),
            "first_touchdown_time": _first(self.events, "touchdown"),
            "sim_time": float(self.sim_time),
            "wall_time": float(self.wall_time),
            "controller": self.controller,
            "pushes": [[p.t_s, p.fx_n, p.fy_n, p.duration_s] for p in self.pushes],
        }


def _first(events, kind):
    for e in events:
        if e["event"] == kind:
            return e["t"]
    return None


def extract_events(t: np.ndarray, gait: np.ndarray) -> list[dict]:
    """Lift-off and touchdown rows from the gait-state log (foot position at that moment)."""
    events = []
    for i in range(1, len(t)):
        before, after = gait[i - 1], gait[i]
        if before[gs.PHASE] == after[gs.PHASE]:
            continue
        if after[gs.PHASE] == gs.SINGLE:
            foot = gs.kicking(after)
            kind = "liftoff"
        else:
            foot = gs.kicking(before)
            kind = "touchdown"
        x, y = gs.foot_xy(after, foot)
        events.append({"t": float(t[i]), "event": kind, "foot": gs.FOOT_NAMES[foot], "x": float(x), "y": float(y)})
    return events


MAX_STEPS_PER_TICK = 100
"""Bound on :func:`integration_step`'s split, so that an absurd configuration (a time constant of
nanoseconds) ends, falling, instead of taking billions of steps."""


def integration_step(config: WalkConfig, observer_bandwidth_radps: float = 20.0) -> float:
    """The fixed RK3 step (s) of :func:`run_walk`: the control period, split if needed.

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


def run_walk(config: WalkConfig, duration_s: float, progress=None, pushes=(),
             controller: str = "simreg") -> WalkResult:
    """Simulates the pendulum walk for ``duration_s`` seconds and returns its logs.

    ``pushes`` (:class:`~simreg_drake.push.Push` es) push the pendulum's
    mass; they are listed in ``events`` (event ``push``).  ``controller``:
    ``simreg`` (the paper, default) or ``zmp-preview``, the time-slaved
    baseline on the footsteps and step times of the undisturbed simreg walk
    of the same configuration and duration
    (:mod:`~simreg_drake.baseline_diagram`).

    ``progress(t_sim)`` is called about every 0.1 s of simulated time.  The
    run ends early (``fell``) when a state is not finite or the COM is more
    than :data:`FALL_DISTANCE_M` from the desired ZMP.  Interrupted by
    Ctrl-C (KeyboardInterrupt) during the simulation, it returns what was
    simulated so far with ``partial`` set (the interrupt propagates if
    nothing was logged yet).  See :func:`simulate_walking`.
    """
    config.validate()
    _check_duration(duration_s)
    from .push import validate_pushes
    pushes = validate_pushes(pushes)
    if controller == "simreg":
        walking = build_walking_diagram(config, pushes=pushes)
    elif controller == "zmp-preview":
        from .baseline_diagram import build_zmp_preview_diagram
        from .footstep_schedule import FootstepSchedule
        nominal = simulate_walking(build_walking_diagram(config), duration_s)[0]
        schedule = FootstepSchedule.from_events(nominal.events, config)
        walking = build_zmp_preview_diagram(config, schedule, duration_s, pushes=pushes)
    else:
        raise ConfigError(f"controller: must be one of {CONTROLLERS}, got {controller!r}")
    result = simulate_walking(walking, duration_s, progress)[0]
    result.controller = controller
    add_push_events(result, pushes)
    return result


CONTROLLERS = ("simreg", "zmp-preview")
"""``simreg``: the simulated regulator (the paper); ``zmp-preview``: the time-slaved baseline (issue 5)."""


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


def _check_duration(duration_s):
    if not (isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s > 0):
        raise ConfigError(f"duration: must be > 0 s, got {duration_s}")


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


def simulate_walking(walking, duration_s: float, progress=None, realtime_rate: float | None = None,
                     fall_check=None, setup=None):
    """Simulates any built walking diagram (pendulum, mighty replay, full body) and collects its logs.

    Returns (WalkResult, the simulator's context, every log's data by name as
    (n, size) arrays).  The COM for the fall test is the ``com_state_output``
    of the system named ``walking.com_source`` (default ``plant``);
    ``fall_check(context)``, if given, is called every step too and returns
    a reason (str) once the robot has fallen, else None.  ``realtime_rate``
    (e.g. 1.0) slows the run down for a live view.  ``setup(context)``, if
    given, is called on the simulator's new (default) context after
    ``walking.initialize``, e.g. to set a trial's pushes: each call
    simulates from a fresh context of the same built diagram.

    Integration: Drake's RK3 with fixed steps of :func:`integration_step`
    (one step per control tick by default), so the integrator never steps
    across a tick.
    """
    config = walking.config
    _check_duration(duration_s)
    diagram = walking.diagram
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    walking.initialize(context)
    if setup is not None:
        setup(context)
    observer = walking.system("ip_observer")
    ApplySimulatorConfig(SimulatorConfig(
        integration_scheme="runge_kutta3", use_error_control=False,
        max_step_size=integration_step(config, observer.observer_bandwidth_radps)), simulator)
    if realtime_rate:
        simulator.set_target_realtime_rate(realtime_rate)
    com_system = walking.system(getattr(walking, "com_source", "plant"))
    saturator = walking.system("zmp_saturator")
    com_context = com_system.GetMyContextFromRoot(context)
    sat_context = saturator.GetMyContextFromRoot(context)
    com_port, zmp_port = com_system.com_state_output, saturator.desired_zmp_output
    fell = {"value": False, "reason": ""}
    succeeded = EventStatus.Succeeded()
    stop = _SigintFlag()

    def monitor(ctx):
        if stop.raised:
            return EventStatus.ReachedTermination(diagram, "interrupted")
        x, y, vx, vy = com_port.Eval(com_context).tolist()
        zx, zy = zmp_port.Eval(sat_context).tolist()
        # Written so that a NaN anywhere counts as a fall.
        if not (math.hypot(x - zx, y - zy) <= FALL_DISTANCE_M and math.isfinite(vx + vy)):
            fell["value"] = True
            return EventStatus.ReachedTermination(diagram, "fell")
        if fall_check is not None:
            reason = fall_check(ctx)
            if reason:
                fell["value"], fell["reason"] = True, reason
                return EventStatus.ReachedTermination(diagram, f"fell: {reason}")
        return succeeded

    simulator.set_monitor(monitor)
    simulator.Initialize()
    t_wall = time.perf_counter()
    chunk = 0.1
    interrupted = False
    try:
        with stop:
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
        sim_time=float(context.get_time()), wall_time=wall, fell=fell["value"], partial=interrupted)
    if not np.all(np.isfinite(result.com_state)):
        result.fell = True
    result.events = extract_events(result.t, result.gait_state)
    return result, context, data


# ----------------------------------------------------------------------------
# Files


def file_mode() -> int:
    """0666 less the process umask: the mode ``open()`` would give a new file."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def _atomic_write(path: Path, write) -> None:
    """Writes through a temporary file in the same folder and renames it into place.

    The old file stays whole until the new one is complete and flushed to disk
    (``fsync``), and the temporary file is removed whatever goes wrong
    (an exception, Ctrl-C); a crash of the machine leaves at worst a stray
    ``.NAME.*`` file next to an intact old one.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        os.chmod(tmp, file_mode())  # mkstemp makes 0600; outputs are ordinary files
        with os.fdopen(fd, "w", newline="") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


EVENT_COLUMNS = ("t", "event", "foot", "x", "y", "fx", "fy", "duration")
"""``events.csv``: ``liftoff`` / ``touchdown`` rows give the foot and its position (m), fx/fy/duration
empty; ``push`` rows the COM position at the push's start (m), its force (N) and duration (s), foot empty."""


def write_events_csv(result: WalkResult, path: Path) -> None:
    def write(f):
        w = csv.writer(f)
        w.writerow(EVENT_COLUMNS)
        for e in result.events:
            push = [f"{e[k]:.6f}" for k in ("fx", "fy", "duration")] if e["event"] == "push" else ["", "", ""]
            w.writerow([f"{e['t']:.4f}", e["event"], e["foot"], f"{e['x']:.6f}", f"{e['y']:.6f}", *push])
    _atomic_write(path, write)


def trajectory_rows(result: WalkResult):
    labels = result.support_labels()
    for i in range(len(result.t)):
        g = result.gait_state[i]
        theta = 0.0
        if gs.is_single(g):
            k = gs.kicking(g)
            theta = swing_progress(result.foot_positions[i, 3 * k:3 * k + 2], g[gs.KICK0_X:gs.KICK0_Y + 1],
                                   g[gs.RADIUS])
        yield [result.t[i], *result.reference_com[i], *result.com_state[i],
               *result.simulated_zmp[i], *result.desired_zmp[i], *result.foot_targets[i],
               *result.foot_positions[i], labels[i], theta]


def write_trajectory_csv(result: WalkResult, path: Path) -> None:
    def write(f):
        w = csv.writer(f)
        w.writerow(TRAJECTORY_COLUMNS + tuple(result.extra_trajectory_columns()))
        for i, row in enumerate(trajectory_rows(result)):
            row += result.extra_trajectory_values(i)
            w.writerow([r if isinstance(r, str) else f"{r:.6f}" for r in row])
    _atomic_write(path, write)


def write_outputs(result: WalkResult, out_dir: Path, figures: bool = True) -> dict:
    """Writes events.csv, trajectory.csv, summary.json (and fig10/fig11.png) into out_dir."""
    out_dir = Path(out_dir)
    write_events_csv(result, out_dir / "events.csv")
    write_trajectory_csv(result, out_dir / "trajectory.csv")
    summary = result.summary()
    if figures:
        from .figures import save_fig10, save_fig11
        save_fig10(result, out_dir / "fig10.png")
        save_fig11(result, out_dir / "fig11.png")
    _atomic_write(out_dir / "summary.json", lambda f: json.dump(summary, f, indent=2))
    return summary


def terminal_progress(duration_s: float):
    """A progress callback that redraws one line on a terminal, or None when not a tty."""
    if not sys.stderr.isatty():
        return None
    start = time.perf_counter()

    def progress(t):
        frac = min(1.0, t / duration_s)
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\r  simulating [{bar:<30}] {t:6.2f} / {duration_s:.2f} s  "
                         f"({time.perf_counter() - start:5.1f} s wall)")
        if frac >= 1.0:
            sys.stderr.write("\n")
        sys.stderr.flush()
    return progress
