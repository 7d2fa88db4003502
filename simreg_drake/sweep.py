"""Push-recovery trials in parallel: push sweeps (bisection frontiers) and Monte Carlo (issue 5).

A :class:`TrialSpec` (model, controller, configuration, pushes, model
errors) is run by :func:`run_trial` into a :class:`TrialOutcome`.  Each
worker process builds a diagram once per (model, controller, config,
model errors) and runs every further trial on a fresh default context of
it (:func:`simreg_drake.walk.simulate_walking` with the trial's pushes set
in the context), so a sweep pays the build once per worker.

**Survived** (:func:`classify`): the run did not fall -- no state became
NaN and the COM never got farther than
:data:`~simreg_drake.walk.FALL_DISTANCE_M` from the desired ZMP, the test
every walk uses -- and it went on to its stop: at the end of the run the
COM is at rest (speed < :data:`REST_SPEED_MPS`) inside the final support
polygon.

Executors (:func:`open_executor`): in-process for one job, a
``concurrent.futures.ProcessPoolExecutor`` of ``jobs`` spawned workers
(Drake and ``fork`` do not mix), or a Dask distributed cluster
(``distributed.Client(address).get_executor()``, the optional ``dask``
extra).  Models are looked up by name in :data:`MODELS`, so another model
(the full body) registers a :class:`ModelSpec` there.
"""

import csv
import dataclasses
import math
import multiprocessing
import sys
import threading
import time
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .config import WalkConfig, dump_config
from .errors import ConfigError, SimregError
from .kernels import point_in_polygon
from .push import Push, validate_pushes
from .walk import CONTROLLERS, FALL_DISTANCE_M, WalkResult, _atomic_write, simulate_walking
from .zmp_saturator import support_region

REST_SPEED_MPS = 0.05
"""A trial has gone on to its stop when its final COM speed is below this (m/s) inside the final support."""
PUSH_DURATION_S = 0.1
"""Duration of the sweep's pushes (s): force = impulse / this."""
PHASES = ("double", "early", "mid", "late")
"""Sweep phases: the middle of the double support before the sweep's step, and 20 / 50 / 80 % of that
step's single support."""
PHASE_FRACTIONS = {"early": 0.2, "mid": 0.5, "late": 0.8}
SWEEP_STEP = 2
"""The sweep pushes during the second step (1-based): the walk is under way, far from its stop."""
DEFAULT_TOLERANCE_NS = 0.02
"""Bisection stops when the bracket [survived, fell] is narrower than this (N s)."""
DEFAULT_MAX_IMPULSE_NS = 10.0
"""Bisection's upper bound (N s); a cell that survives it is reported at the bound (``at_bound``)."""


# ----------------------------------------------------------------------------
# Models


@dataclass(frozen=True)
class ModelSpec:
    """What the sweeps need of a model, by name in :data:`MODELS`.

    ``default_config()``: its WalkConfig; ``build(controller, config,
    schedule, horizon_s, plant_config)``: a walking diagram (with a
    ``push_force`` system, see :mod:`~simreg_drake.push`) for that
    controller, ``schedule`` the baseline's
    :class:`~simreg_drake.footstep_schedule.FootstepSchedule` (None for
    simreg), ``plant_config`` the plant's own configuration (model
    errors); ``simulate(walking, duration_s, setup)``: runs it into a
    WalkResult; ``pushed_mass_kg(config)``: the mass a push accelerates
    (delta v = impulse / mass); ``trial_duration_s``: the default run;
    ``directions``: the sweep's default number of push directions.
    """

    name: str
    default_config: Callable[[], WalkConfig]
    build: Callable
    simulate: Callable
    pushed_mass_kg: Callable[[WalkConfig], float]
    trial_duration_s: float = 8.0
    directions: int = 8


def _build_pendulum(controller, config, schedule, horizon_s, plant_config):
    if controller == "simreg":
        from .diagram import build_walking_diagram
        return build_walking_diagram(config, plant_config=plant_config)
    from .baseline_diagram import build_zmp_preview_diagram
    return build_zmp_preview_diagram(config, schedule, horizon_s, plant_config=plant_config)


def _simulate_pendulum(walking, duration_s, setup):
    return simulate_walking(walking, duration_s, setup=setup)[0]


def _dynamic_config() -> WalkConfig:
    """mighty_dynamic_walk_config with four steps: the full-body walk that starts, walks and stops (issue 4)."""
    from .config import mighty_dynamic_walk_config
    return dataclasses.replace(mighty_dynamic_walk_config(), steps=4).validate()


def _build_mighty_dynamic(controller, config, schedule, horizon_s, plant_config):
    if plant_config is not None:
        raise ConfigError("--mass-error / --height-error: model errors are not available for --model "
                          "mighty-dynamic (its plant is mighty's URDF)")
    from .full_body import build_mighty_dynamic_diagram
    return build_mighty_dynamic_diagram(config, controller=controller, schedule=schedule, horizon_s=horizon_s)


def _simulate_mighty_dynamic(walking, duration_s, setup):
    from .full_body import simulate_mighty_dynamic
    return simulate_mighty_dynamic(walking, duration_s, setup=setup)


MODELS: dict[str, ModelSpec] = {
    "pendulum": ModelSpec("pendulum", WalkConfig, _build_pendulum, _simulate_pendulum,
                          lambda c: c.mass_kg, trial_duration_s=8.0, directions=8),
    "mighty-dynamic": ModelSpec("mighty-dynamic", _dynamic_config, _build_mighty_dynamic, _simulate_mighty_dynamic,
                                lambda c: c.mass_kg, trial_duration_s=6.0, directions=4),
}
"""Models the sweeps can run, by ``--model`` name."""


def model_spec(name: str) -> ModelSpec:
    try:
        return MODELS[name]
    except KeyError:
        raise ConfigError(f"--model: {name!r} is not available for the sweeps yet; accepted: {sorted(MODELS)}") from None


def check_controller(name: str) -> str:
    if name not in CONTROLLERS:
        raise ConfigError(f"--controller: must be one of {CONTROLLERS}, got {name!r}")
    return name


# ----------------------------------------------------------------------------
# Trials


@dataclass(frozen=True)
class TrialSpec:
    """One trial: a model under a controller, with pushes and model errors.

    ``mass_scale`` and ``com_height_scale`` multiply the *plant's* mass and
    COM height (the controller keeps ``config``).  ``duration_s`` None: the
    model's ``trial_duration_s``.  ``tag``: free bookkeeping (returned in
    the outcome).
    """

    model: str
    controller: str
    config: WalkConfig
    pushes: tuple = ()
    mass_scale: float = 1.0
    com_height_scale: float = 1.0
    duration_s: float | None = None
    tag: tuple = ()

    def validate(self) -> "TrialSpec":
        spec = model_spec(self.model)
        check_controller(self.controller)
        self.config.validate()
        validate_pushes(self.pushes)
        for name in ("mass_scale", "com_height_scale"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"{name}: must be > 0, got {v!r}")
        d = self.run_duration_s(spec)
        if not (math.isfinite(d) and d > 0):
            raise ConfigError(f"duration: must be > 0 s, got {d}")
        return self

    def run_duration_s(self, spec: ModelSpec | None = None) -> float:
        return (spec or model_spec(self.model)).trial_duration_s if self.duration_s is None else self.duration_s

    def plant_config(self) -> WalkConfig | None:
        if self.mass_scale == 1.0 and self.com_height_scale == 1.0:
            return None
        return dataclasses.replace(self.config, mass_kg=self.config.mass_kg * self.mass_scale,
                                   com_height_m=self.config.com_height_m * self.com_height_scale).validate()


@dataclass
class TrialOutcome:
    """What became of a trial (see the module docstring for ``survived``)."""

    survived: bool
    fell: bool
    nan: bool
    final_speed_mps: float
    final_com_in_support: bool
    steps: int
    max_com_zmp_distance_m: float
    sim_time_s: float
    wall_time_s: float
    error: str = ""
    tag: tuple = ()


def classify(result: WalkResult, duration_s: float, tag: tuple = (), wall_time_s: float = 0.0) -> TrialOutcome:
    """The :class:`TrialOutcome` of a finished run (module docstring: fell, went on to its stop)."""
    from . import gait_state as gs
    c = result.config
    nan = not (np.all(np.isfinite(result.com_state)) and np.all(np.isfinite(result.desired_zmp)))
    if len(result.t) == 0:
        return TrialOutcome(False, True, nan, math.nan, False, 0, math.nan, 0.0, wall_time_s, "no samples", tag)
    x, y, vx, vy = result.com_state[-1]
    speed = float(math.hypot(vx, vy))
    inside = False
    if not nan:
        poly = support_region(result.support[-1], c.sole_toe_m, c.sole_heel_m, c.sole_side_m)
        inside = bool(point_in_polygon(poly, (x, y), tol=1e-9))
    dist = np.hypot(result.com_state[:, 0] - result.desired_zmp[:, 0], result.com_state[:, 1] - result.desired_zmp[:, 1])
    max_dist = float(np.nanmax(dist)) if np.any(np.isfinite(dist)) else math.nan
    fell = bool(result.fell or nan)
    ended = result.sim_time >= duration_s - 1e-9
    survived = bool(not fell and ended and speed < REST_SPEED_MPS and inside)
    return TrialOutcome(survived, fell, bool(nan), speed, inside, int(round(result.gait_state[-1, gs.STEPS_DONE])),
                        max_dist, float(result.sim_time), wall_time_s, "", tag)


_WORKER = threading.local()  # per worker thread: built diagrams and nominal runs


def _cache(name):
    d = getattr(_WORKER, name, None)
    if d is None:
        d = {}
        setattr(_WORKER, name, d)
    return d


def nominal_result(model: str, config: WalkConfig, duration_s: float) -> WalkResult:
    """The undisturbed simreg run of a model (cached per worker): the baseline's schedule, the sweep's phases."""
    key = (model, dump_config(config), float(duration_s))
    cache = _cache("nominal")
    if key not in cache:
        spec = model_spec(model)
        walking = spec.build("simreg", config, None, duration_s, None)
        cache[key] = spec.simulate(walking, duration_s, None)
    return cache[key]


def trial_diagram(spec: TrialSpec):
    """The built diagram of a trial's (model, controller, config, model errors), cached per worker."""
    duration = spec.run_duration_s()
    key = (spec.model, spec.controller, dump_config(spec.config), spec.mass_scale, spec.com_height_scale, duration)
    cache = _cache("diagrams")
    if key not in cache:
        model = model_spec(spec.model)
        schedule = None
        if spec.controller == "zmp-preview":
            from .footstep_schedule import FootstepSchedule
            schedule = FootstepSchedule.from_events(nominal_result(spec.model, spec.config, duration).events,
                                                    spec.config)
        if len(cache) >= 64:  # model errors make every key new: keep the memory bounded
            cache.clear()
        cache[key] = model.build(spec.controller, spec.config, schedule, duration, spec.plant_config())
    return cache[key]


def run_trial(spec: TrialSpec) -> TrialOutcome:
    """Runs one trial in this process (the function the executors call).

    An exception inside the simulation is returned as the outcome's
    ``error`` (counted as not survived) so that one bad trial does not
    stop a sweep; a bad spec raises.
    """
    spec.validate()
    t0 = time.perf_counter()
    duration = spec.run_duration_s()
    try:
        walking = trial_diagram(spec)
        push_system = walking.system("push_force")

        def setup(context):
            push_system.set_pushes(push_system.GetMyMutableContextFromRoot(context), spec.pushes)
        result = model_spec(spec.model).simulate(walking, duration, setup)
        if result.partial:  # Ctrl-C stopped the run: that is the user's, not an outcome of the trial
            raise KeyboardInterrupt
    except SimregError:
        raise
    except Exception as e:  # noqa: BLE001 -- reported in the outcome, see the docstring
        return TrialOutcome(False, True, False, math.nan, False, 0, math.nan, 0.0, time.perf_counter() - t0,
                            f"{type(e).__name__}: {e}", spec.tag)
    return classify(result, duration, spec.tag, time.perf_counter() - t0)


# ----------------------------------------------------------------------------
# Executors


class InlineExecutor(Executor):
    """A ``concurrent.futures.Executor`` that runs each call at submit, in this process (``--jobs 1``)."""

    def submit(self, fn, /, *args, **kwargs):
        f = Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as e:  # noqa: BLE001 -- delivered through the future
            if isinstance(e, KeyboardInterrupt):
                raise
            f.set_exception(e)
        return f


MAX_JOBS = 256


@contextmanager
def open_executor(jobs: int = 1, dask_address: str | None = None):
    """The executor of ``--jobs`` / ``--dask`` (a context manager that shuts it down).

    ``dask_address`` (e.g. ``tcp://host:8786``): the Dask distributed
    scheduler's, whose ``Client.get_executor()`` is used; else ``jobs``
    worker processes (spawned), or this process for ``jobs`` = 1.
    """
    if dask_address:
        try:
            from distributed import Client
        except ImportError:
            raise SimregError("--dask: needs the optional Dask extra: pip install 'simreg_drake[dask]'") from None
        try:
            client = Client(dask_address, timeout="20s")
        except (OSError, TimeoutError) as e:
            raise SimregError(f"--dask: cannot reach the Dask scheduler at {dask_address}: {e}") from None
        try:
            yield client.get_executor()
        finally:
            client.close()
        return
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= MAX_JOBS:
        raise ConfigError(f"--jobs: must be an integer from 1 to {MAX_JOBS}, got {jobs!r}")
    if jobs == 1:
        yield InlineExecutor()
        return
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"))
    try:
        yield pool
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def run_trials(executor, specs, progress=None) -> list[TrialOutcome]:
    """Outcomes of ``specs`` (in their order), run on ``executor``; ``progress(done, total)`` as they finish."""
    specs = [s.validate() for s in specs]
    futures = {executor.submit(run_trial, s): i for i, s in enumerate(specs)}
    out = [None] * len(specs)
    for done, f in enumerate(as_completed(futures), 1):
        out[futures[f]] = f.result()
        if progress is not None:
            progress(done, len(specs))
    return out


def stderr_progress(label: str, every_s: float = 5.0):
    """A ``progress(done, total)`` printing a line on stderr at most every ``every_s`` seconds (and at the end)."""
    start = time.perf_counter()
    last = [-math.inf]

    def progress(done, total):
        now = time.perf_counter()
        if done == total or now - last[0] >= every_s:
            last[0] = now
            print(f"{label}: {done}/{total} trials, {now - start:.1f} s", file=sys.stderr, flush=True)
    return progress


# ----------------------------------------------------------------------------
# Push sweep


def push_phase_times(events, config: WalkConfig, step: int = SWEEP_STEP) -> dict:
    """Push start times (s) of :data:`PHASES` from a run's events, rounded to the control tick.

    ``double``: the middle of the double support before step ``step``
    (1-based); ``early`` / ``mid`` / ``late``: 20 / 50 / 80 % of that
    step's single support.
    """
    lifts = [e["t"] for e in events if e["event"] == "liftoff"]
    downs = [e["t"] for e in events if e["event"] == "touchdown"]
    if len(lifts) < step or len(downs) < step or step < 1:
        raise SimregError(f"push sweep: the undisturbed walk has {len(downs)} steps, the sweep pushes during "
                          f"step {step}")
    t_lift, t_down = lifts[step - 1], downs[step - 1]
    t_before = downs[step - 2] if step >= 2 else 0.0
    T = config.control_period_s
    times = {"double": 0.5 * (t_before + t_lift)}
    times.update({p: t_lift + f * (t_down - t_lift) for p, f in PHASE_FRACTIONS.items()})
    return {p: round(t / T) * T for p, t in times.items()}


@dataclass
class FrontierCell:
    controller: str
    direction_deg: float
    phase: str
    t_s: float
    lo: float = 0.0
    hi: float = DEFAULT_MAX_IMPULSE_NS
    at_bound: bool = False
    trials: int = 0


def push_sweep(model: str, controllers, executor, *, config: WalkConfig | None = None, directions: int | None = None,
               phases=PHASES, max_impulse_ns: float = DEFAULT_MAX_IMPULSE_NS,
               tolerance_ns: float = DEFAULT_TOLERANCE_NS, duration_s: float | None = None,
               progress=print) -> list[dict]:
    """The push-recovery frontier: per controller, direction and phase, the largest impulse survived.

    Bisection on the impulse (N s) of a :data:`PUSH_DURATION_S` push, in
    [0, ``max_impulse_ns``], until the bracket is narrower than
    ``tolerance_ns``; the reported impulse is the bracket's survived end
    (a lower bound within ``tolerance_ns`` of the threshold, assuming
    survival is monotone in the impulse).  A cell that survives
    ``max_impulse_ns`` is reported there with ``at_bound``.  All cells
    advance together, each round's trials in parallel on ``executor``.
    Returns rows ``controller, direction_deg, phase, t_s, max_impulse_ns,
    max_delta_v_mps, at_bound, trials``.
    """
    spec = model_spec(model)
    config = (config or spec.default_config()).validate()
    controllers = [check_controller(c) for c in controllers]
    n_dir = spec.directions if directions is None else directions
    if isinstance(n_dir, bool) or not isinstance(n_dir, int) or not 1 <= n_dir <= 360:
        raise ConfigError(f"--directions: must be an integer from 1 to 360, got {n_dir!r}")
    for name, v in (("--max-impulse", max_impulse_ns), ("--tolerance", tolerance_ns)):
        if not (math.isfinite(v) and v > 0):
            raise ConfigError(f"{name}: must be > 0 N s, got {v}")
    for p in phases:
        if p not in PHASES:
            raise ConfigError(f"--phases: each must be one of {PHASES}, got {p!r}")
    duration = spec.trial_duration_s if duration_s is None else duration_s
    nominal = nominal_result(model, config, duration)
    times = push_phase_times(nominal.events, config)
    mass = spec.pushed_mass_kg(config)

    def trial(cell, impulse):
        push = Push.from_impulse(cell.t_s, impulse, cell.direction_deg, PUSH_DURATION_S)
        return TrialSpec(model, cell.controller, config, (push,), duration_s=duration)

    # Round 0: the undisturbed walk of each controller must itself survive.
    base = run_trials(executor, [TrialSpec(model, c, config, (), duration_s=duration) for c in controllers])
    for c, o in zip(controllers, base):
        if not o.survived:
            raise SimregError(f"push sweep: the undisturbed {c} walk does not survive ({o}); no frontier")
    cells = [FrontierCell(c, 360.0 * k / n_dir, p, times[p], 0.0, max_impulse_ns)
             for c in controllers for k in range(n_dir) for p in phases]
    # Round 1: the upper bound.
    outs = run_trials(executor, [trial(cell, cell.hi) for cell in cells])
    for cell, o in zip(cells, outs):
        cell.trials += 1
        if o.survived:
            cell.lo, cell.at_bound = cell.hi, True
    rounds = max(0, math.ceil(math.log2(max_impulse_ns / tolerance_ns)))
    start = time.perf_counter()
    for r in range(rounds):
        open_cells = [c for c in cells if c.hi - c.lo > tolerance_ns]
        if not open_cells:
            break
        mids = [0.5 * (c.lo + c.hi) for c in open_cells]
        outs = run_trials(executor, [trial(c, m) for c, m in zip(open_cells, mids)])
        for c, m, o in zip(open_cells, mids, outs):
            c.trials += 1
            if o.survived:
                c.lo = m
            else:
                c.hi = m
        if progress is not None:
            progress(f"push-sweep: bisection round {r + 1}/{rounds}, {len(open_cells)} trials, "
                     f"{time.perf_counter() - start:.1f} s")
    return [{"controller": c.controller, "direction_deg": c.direction_deg, "phase": c.phase, "t_s": c.t_s,
             "max_impulse_ns": c.lo, "max_delta_v_mps": c.lo / mass, "at_bound": c.at_bound, "trials": c.trials}
            for c in cells]


FRONTIER_COLUMNS = ("controller", "direction_deg", "phase", "max_impulse_ns", "max_delta_v_mps", "t_s",
                    "at_bound", "trials")


def write_frontier_csv(rows, path: Path) -> None:
    def write(f):
        w = csv.writer(f)
        w.writerow(FRONTIER_COLUMNS)
        for r in rows:
            w.writerow([r["controller"], f"{r['direction_deg']:g}", r["phase"], f"{r['max_impulse_ns']:.4f}",
                        f"{r['max_delta_v_mps']:.5f}", f"{r['t_s']:.4f}", int(r["at_bound"]), r["trials"]])
    _atomic_write(Path(path), write)


def frontier_ratios(rows) -> list[dict]:
    """Per direction and phase: simreg's and zmp-preview's impulse and their ratio (inf when the baseline's is 0)."""
    by = {(r["controller"], r["direction_deg"], r["phase"]): r["max_impulse_ns"] for r in rows}
    out = []
    for (c, d, p), v in by.items():
        if c != "simreg" or ("zmp-preview", d, p) not in by:
            continue
        b = by[("zmp-preview", d, p)]
        out.append({"direction_deg": d, "phase": p, "simreg_ns": v, "zmp_preview_ns": b,
                    "ratio": v / b if b > 0 else math.inf})
    return out


# ----------------------------------------------------------------------------
# Monte Carlo


@dataclass(frozen=True)
class MonteCarloSettings:
    """Random pushes and model errors of :func:`monte_carlo` (uniform distributions)."""

    trials: int = 1000
    seed: int = 0
    max_impulse_ns: float = 3.0
    """Push impulse uniform in [0, this] (N s), direction uniform in [0, 360) deg, a PUSH_DURATION_S push."""
    mass_error: float = 0.0
    """Plant mass scaled by a factor uniform in [1 - this, 1 + this] (the controller keeps its mass)."""
    com_height_error: float = 0.0
    """Plant COM height scaled by a factor uniform in [1 - this, 1 + this]."""

    def validate(self) -> "MonteCarloSettings":
        if isinstance(self.trials, bool) or not isinstance(self.trials, int) or not 1 <= self.trials <= 10 ** 6:
            raise ConfigError(f"--trials: must be an integer from 1 to 1000000, got {self.trials!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ConfigError(f"--seed: must be an integer >= 0, got {self.seed!r}")
        if not (math.isfinite(self.max_impulse_ns) and self.max_impulse_ns >= 0):
            raise ConfigError(f"--max-impulse: must be >= 0 N s, got {self.max_impulse_ns}")
        for name, v in (("--mass-error", self.mass_error), ("--height-error", self.com_height_error)):
            if not (math.isfinite(v) and 0 <= v < 1):
                raise ConfigError(f"{name}: must be in [0, 1) (a fraction), got {v}")
        return self


def monte_carlo_specs(model: str, controllers, settings: MonteCarloSettings, config: WalkConfig | None = None,
                      duration_s: float | None = None) -> list[TrialSpec]:
    """The trials of a Monte Carlo run: the same random draws for every controller (paired), seeded.

    Push start uniform over the undisturbed walk's stepping, from its first
    lift-off to its last touchdown.  ``tag`` = (trial index,).
    """
    spec = model_spec(model)
    settings.validate()
    config = (config or spec.default_config()).validate()
    controllers = [check_controller(c) for c in controllers]
    duration = spec.trial_duration_s if duration_s is None else duration_s
    ev = nominal_result(model, config, duration).events
    t0 = next(e["t"] for e in ev if e["event"] == "liftoff")
    t1 = [e["t"] for e in ev if e["event"] == "touchdown"][-1]
    rng = np.random.default_rng(settings.seed)
    n = settings.trials
    impulse = rng.uniform(0.0, settings.max_impulse_ns, n)
    direction = rng.uniform(0.0, 360.0, n)
    t_push = rng.uniform(t0, t1, n)
    mass = 1.0 + settings.mass_error * rng.uniform(-1.0, 1.0, n)
    height = 1.0 + settings.com_height_error * rng.uniform(-1.0, 1.0, n)
    specs = []
    for i in range(n):
        push = Push.from_impulse(float(t_push[i]), float(impulse[i]), float(direction[i]), PUSH_DURATION_S)
        for c in controllers:
            specs.append(TrialSpec(model, c, config, (push,), float(mass[i]), float(height[i]), duration, (i,)))
    return specs


def wilson_interval(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a proportion k / n (95 % by default)."""
    if n <= 0:
        return (0.0, 1.0)
    p = k / n
    d = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / d
    return (max(0.0, centre - half), min(1.0, centre + half))


TRIAL_COLUMNS = ("trial", "controller", "t_s", "impulse_ns", "direction_deg", "fx_n", "fy_n", "duration_s",
                 "plant_mass_kg", "plant_com_height_m", "survived", "fell", "nan", "final_speed_mps",
                 "final_com_in_support", "steps", "max_com_zmp_distance_m", "error", "wall_time_s")


def trial_rows(specs, outcomes):
    for s, o in zip(specs, outcomes):
        p = s.pushes[0] if s.pushes else None
        yield {"trial": s.tag[0] if s.tag else "", "controller": s.controller,
               "t_s": p.t_s if p else "", "impulse_ns": p.impulse_ns if p else 0.0,
               "direction_deg": p.direction_deg if p else "", "fx_n": p.fx_n if p else 0.0,
               "fy_n": p.fy_n if p else 0.0, "duration_s": p.duration_s if p else "",
               "plant_mass_kg": s.config.mass_kg * s.mass_scale,
               "plant_com_height_m": s.config.com_height_m * s.com_height_scale,
               "survived": int(o.survived), "fell": int(o.fell), "nan": int(o.nan),
               "final_speed_mps": o.final_speed_mps, "final_com_in_support": int(o.final_com_in_support),
               "steps": o.steps, "max_com_zmp_distance_m": o.max_com_zmp_distance_m, "error": o.error,
               "wall_time_s": o.wall_time_s}


def write_trials_csv(specs, outcomes, path: Path) -> None:
    def fmt(v):
        return f"{v:.6g}" if isinstance(v, float) else v

    def write(f):
        w = csv.writer(f)
        w.writerow(TRIAL_COLUMNS)
        for row in trial_rows(specs, outcomes):
            w.writerow([fmt(row[c]) for c in TRIAL_COLUMNS])
    _atomic_write(Path(path), write)


def monte_carlo_summary(specs, outcomes) -> dict:
    """Per controller: trials, not survived (the fall rate's count), toppled, NaN, errors, fall rate and
    its Wilson 95 % interval."""
    out = {}
    for c in dict.fromkeys(s.controller for s in specs):
        sel = [o for s, o in zip(specs, outcomes) if s.controller == c]
        n, k = len(sel), sum(not o.survived for o in sel)
        lo, hi = wilson_interval(k, n)
        out[c] = {"trials": n, "not_survived": k, "fell": sum(o.fell for o in sel), "nan": sum(o.nan for o in sel),
                  "errors": sum(bool(o.error) for o in sel), "fall_rate": k / n if n else math.nan,
                  "fall_rate_wilson95": [lo, hi]}
    return out


__all__ = ["MODELS", "ModelSpec", "TrialSpec", "TrialOutcome", "run_trial", "run_trials", "open_executor",
           "push_sweep", "monte_carlo_specs", "monte_carlo_summary", "wilson_interval", "FALL_DISTANCE_M",
           ]
