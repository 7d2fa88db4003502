"""Push sweeps: per controller, direction and phase, the largest impulse survived (bisection frontiers)."""

import csv
import math
import time
from concurrent.futures import FIRST_COMPLETED, wait
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import WalkConfig
from ..core.capture import directional_impulse_bounds
from ..core.push import Push
from ..errors import ConfigError, SimregError
from ..sim.outputs import atomic_write
from .trials import TrialSpec, check_controller, classify, nominal_events, nominal_result, run_trial, sweep_spec

PUSH_DURATION_S = 0.1
"""Duration of the sweeps' pushes (s): force = impulse / this."""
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


BOUND_STEPS = (0, 1, 2, math.inf)
"""Step counts of the capture bound reported with each cell (:func:`capture_bounds`)."""


def _nearest_sample(result, t_s: float) -> int:
    return int(np.argmin(np.abs(np.asarray(result.t) - t_s)))


def capture_offset(result, t_s: float, omega: float) -> tuple[float, float]:
    """The capture point's offset (x, y; m, world) from the pivot foot at ``t_s`` in a walk's ``result``.

    xi = (x + xdot / omega, y + ydot / omega) of the logged COM state at the
    sample nearest ``t_s``, minus the position of that sample's pivot foot
    (the stance foot of the step under way, or in double support the foot
    that will pivot next).
    """
    i = _nearest_sample(result, t_s)
    x, y, vx, vy = (float(v) for v in result.com_state[i])
    g = result.gait(i)
    px, py = g.foot_xy(g.pivot_foot)
    return x + vx / omega - px, y + vy / omega - py


def support_extents(result, t_s: float, sole) -> tuple | None:
    """In double support at ``t_s``, how far (toe, heel, left, right; m) the two soles reach around the pivot
    foot (their bounding box; ``sole`` the reach of one sole); None in single support."""
    g = result.gait(_nearest_sample(result, t_s))
    if g.is_single:
        return None
    px, py = g.foot_xy(g.pivot_foot)
    ox, oy = g.foot_xy(1 - g.pivot_foot)
    toe, heel, left, right = (float(v) for v in sole)
    dx, dy = ox - px, oy - py
    return max(toe, dx + toe), max(heel, heel - dx), max(left, dy + left), max(right, right - dy)


def first_landing_s(events, t_s: float, min_swing_s: float) -> float:
    """How soon (s) after ``t_s`` a foot can land in a walk with ``events``: in single support, when the
    swing under way reaches ``min_swing_s`` (0 if it has); in double support, a whole ``min_swing_s``."""
    lift = None
    for e in sorted(events, key=lambda e: e["t"]):
        if e["t"] > t_s:
            break
        if e["event"] == "liftoff":
            lift = e["t"]
        elif e["event"] == "touchdown":
            lift = None
    return min_swing_s if lift is None else max(lift + min_swing_s - t_s, 0.0)


def capture_bounds(config: WalkConfig, direction_deg: float, *, mass_kg: float, sole,
                   xi0_m=(0.0, 0.0), first_step_s: float | None = None, support=None) -> dict:
    """The largest impulse (N s) of a :data:`PUSH_DURATION_S` push recoverable along ``direction_deg`` with
    0, 1, 2 and infinitely many steps (:func:`~simreg_drake.core.capture.directional_impulse_bounds`).

    The pendulum of ``mass_kg`` at the config's COM height, standing at rest,
    the centre of pressure reaching ``sole`` (toe, heel, left, right; m),
    steps within the config's step bounds (``max_step_length_m``,
    ``max_step_width_m``) and no faster than ``min_swing_s``: the ideal
    reaction, which no controller of this model can beat from rest.  With
    ``xi0_m`` (:func:`capture_offset` of the undisturbed walk at the push)
    ``first_step_s`` (:func:`first_landing_s`) and ``support``
    (:func:`support_extents`) the pendulum starts from the walk's state
    instead: its velocity lowers the bound along the walk and raises it
    against it, a foot already swinging lands sooner, and in double support
    the other sole widens the support before the first step.
    """
    b = config.step_bounds
    return directional_impulse_bounds(mass_kg, config.omega, tuple(sole), b.half_extents(), b.min_swing_s,
                                      direction_deg, PUSH_DURATION_S, BOUND_STEPS, xi0_m, first_step_s, support)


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
               progress=print, stats: dict | None = None) -> list[dict]:
    """The push-recovery frontier: per controller, direction and phase, the largest impulse survived.

    Bisection on the impulse (N s) of a :data:`PUSH_DURATION_S` push, in
    [0, ``max_impulse_ns``], until the bracket is narrower than
    ``tolerance_ns``; the reported impulse is the bracket's survived end
    (a lower bound within ``tolerance_ns`` of the threshold, assuming
    survival is monotone in the impulse).  A cell that survives
    ``max_impulse_ns`` is reported there with ``at_bound``.  The cells are
    independent: each cell's next trial is submitted to ``executor`` as
    soon as its last one is done, so a worker starts a trial as soon as it
    is free (no round waits for its slowest trial); each cell's sequence of
    impulses, hence the frontier, is the same whatever the order in which
    trials finish.  The undisturbed simreg walk is the nominal run itself
    (not run again); every trial carries its events (the baseline's
    schedule).  ``progress(message)`` about every 10 s; ``stats`` (a dict,
    optional) receives ``trials``, ``wall_time_s`` and ``trials_per_minute``.
    Returns rows ``controller, direction_deg, phase, t_s, max_impulse_ns,
    max_delta_v_mps, at_bound, trials`` and the direction's capture bound
    (:func:`capture_bounds`): ``bound_0_ns``, ``bound_1_ns``, ``bound_2_ns``,
    ``bound_inf_ns`` and ``bound_fraction`` (``max_impulse_ns`` over
    ``bound_inf_ns``); and the infinite-step bound from the undisturbed
    walk's state at the push (:func:`capture_offset`, :func:`first_landing_s`,
    :func:`support_extents`), ``walking_bound_inf_ns``, with
    ``walking_bound_fraction``.
    """
    spec = sweep_spec(model)
    config = (config or spec.trial_preset()).validate()
    controllers = [spec.check_controller(check_controller(c)) for c in controllers]
    n_dir = spec.sweep_directions if directions is None else directions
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
    events = nominal_events(nominal)
    times = push_phase_times(nominal.events, config)
    mass = spec.pushed_mass_kg(config)

    def trial(controller, pushes):
        return TrialSpec(model, controller, config, pushes, duration_s=duration, nominal_events=events).validate()

    # The undisturbed walk of each controller must itself survive (simreg's is the nominal run).
    if "simreg" in controllers:
        base = classify(nominal, duration)
        if not base.survived:
            raise SimregError(f"push sweep: the undisturbed simreg walk does not survive ({base}); no frontier")
    cells = [FrontierCell(c, 360.0 * k / n_dir, p, times[p], 0.0, max_impulse_ns)
             for c in controllers for k in range(n_dir) for p in phases]
    rounds = max(0, math.ceil(math.log2(max_impulse_ns / tolerance_ns)))
    pending = {}

    def submit(key, impulse):
        cell = key if isinstance(key, FrontierCell) else None
        pushes = () if cell is None else (Push.from_impulse(cell.t_s, impulse, cell.direction_deg, PUSH_DURATION_S),)
        controller = key if cell is None else cell.controller
        pending[executor.submit(run_trial, trial(controller, pushes))] = (key, impulse)

    for c in controllers:
        if c != "simreg":
            submit(c, 0.0)
    for cell in cells:
        submit(cell, cell.hi)  # the upper bound first
    start = last = time.perf_counter()
    done = 0
    try:
        while pending:
            finished, _ = wait(list(pending), return_when=FIRST_COMPLETED)
            for f in finished:
                key, impulse = pending.pop(f)
                outcome = f.result()
                done += 1
                if not isinstance(key, FrontierCell):
                    if not outcome.survived:
                        raise SimregError(f"push sweep: the undisturbed {key} walk does not survive ({outcome}); "
                                          "no frontier")
                    continue
                cell = key
                cell.trials += 1
                if cell.trials == 1:
                    if outcome.survived:
                        cell.lo, cell.at_bound = cell.hi, True
                elif outcome.survived:
                    cell.lo = impulse
                else:
                    cell.hi = impulse
                if cell.hi - cell.lo > tolerance_ns and cell.trials <= rounds:
                    submit(cell, 0.5 * (cell.lo + cell.hi))
            now = time.perf_counter()
            if progress is not None and (now - last >= 10.0 or not pending):
                last = now
                open_cells = sum(1 for c in cells if c.hi - c.lo > tolerance_ns and c.trials <= rounds)
                progress(f"push-sweep: {done} trials, {open_cells} of {len(cells)} cells open, "
                         f"{now - start:.1f} s, {60.0 * done / max(now - start, 1e-9):.1f} trials/min")
    finally:
        for f in pending:
            f.cancel()
    wall = time.perf_counter() - start
    if stats is not None:
        stats.update(trials=done, wall_time_s=wall, trials_per_minute=60.0 * done / wall if wall > 0 else math.nan)
    sole = spec.bound_sole(config)
    bounds = {d: capture_bounds(config, d, mass_kg=mass, sole=sole) for d in dict.fromkeys(c.direction_deg
                                                                                           for c in cells)}
    # The bound from the walk's state depends on the cell's direction and phase, not on its controller.
    walking_bounds = {}
    for p in dict.fromkeys(c.phase for c in cells):
        t = times[p]
        state = dict(xi0_m=capture_offset(nominal, t, config.omega), support=support_extents(nominal, t, sole),
                     first_step_s=first_landing_s(nominal.events, t, config.step_bounds.min_swing_s))
        for d in bounds:
            walking_bounds[(d, p)] = capture_bounds(config, d, mass_kg=mass, sole=sole, **state)[math.inf]
    rows = []
    for c in cells:
        b = bounds[c.direction_deg]
        walking = walking_bounds[(c.direction_deg, c.phase)]
        rows.append({"controller": c.controller, "direction_deg": c.direction_deg, "phase": c.phase, "t_s": c.t_s,
                     "max_impulse_ns": c.lo, "max_delta_v_mps": c.lo / mass, "at_bound": c.at_bound,
                     "trials": c.trials, "bound_0_ns": b[0], "bound_1_ns": b[1], "bound_2_ns": b[2],
                     "bound_inf_ns": b[math.inf], "bound_fraction": c.lo / b[math.inf],
                     "walking_bound_inf_ns": walking,
                     "walking_bound_fraction": c.lo / walking if walking > 0 else math.inf})
    return rows


FRONTIER_COLUMNS = ("controller", "direction_deg", "phase", "max_impulse_ns", "max_delta_v_mps", "t_s",
                    "at_bound", "trials", "bound_0_ns", "bound_1_ns", "bound_2_ns", "bound_inf_ns",
                    "bound_fraction", "walking_bound_inf_ns", "walking_bound_fraction")


def write_frontier_csv(rows, path: Path) -> None:
    def write(f):
        w = csv.writer(f)
        w.writerow(FRONTIER_COLUMNS)
        for r in rows:
            w.writerow([r["controller"], f"{r['direction_deg']:g}", r["phase"], f"{r['max_impulse_ns']:.4f}",
                        f"{r['max_delta_v_mps']:.5f}", f"{r['t_s']:.4f}", int(r["at_bound"]), r["trials"],
                        *(f"{r[k]:.4f}" for k in ("bound_0_ns", "bound_1_ns", "bound_2_ns", "bound_inf_ns")),
                        f"{r['bound_fraction']:.4f}", f"{r['walking_bound_inf_ns']:.4f}",
                        f"{r['walking_bound_fraction']:.4f}"])
    atomic_write(Path(path), write)


def frontier_ratios(rows) -> list[dict]:
    """Per direction and phase: simreg's and zmp-preview's impulse, their ratio (inf when the baseline's is
    0) and each one's fraction of the infinite-step capture bound."""
    by = {(r["controller"], r["direction_deg"], r["phase"]): r for r in rows}
    out = []
    for (c, d, p), r in by.items():
        if c != "simreg" or ("zmp-preview", d, p) not in by:
            continue
        v, b = r["max_impulse_ns"], by[("zmp-preview", d, p)]["max_impulse_ns"]
        out.append({"direction_deg": d, "phase": p, "simreg_ns": v, "zmp_preview_ns": b,
                    "ratio": v / b if b > 0 else math.inf, "bound_inf_ns": r["bound_inf_ns"],
                    "simreg_bound_fraction": r["bound_fraction"],
                    "zmp_preview_bound_fraction": by[("zmp-preview", d, p)]["bound_fraction"],
                    "walking_bound_inf_ns": r["walking_bound_inf_ns"],
                    "simreg_walking_bound_fraction": r["walking_bound_fraction"],
                    "zmp_preview_walking_bound_fraction": by[("zmp-preview", d, p)]["walking_bound_fraction"]})
    return out


def frontier_summary(rows) -> dict:
    """The sweep's figures: per controller the median fraction of the bound; with both controllers the
    cells where simreg is at or above the baseline and the median ratio."""
    import statistics
    out = {}
    for c in dict.fromkeys(r["controller"] for r in rows):
        fr = [r["bound_fraction"] for r in rows if r["controller"] == c]
        out[f"{c}_median_bound_fraction"] = statistics.median(fr) if fr else math.nan
        fw = [r["walking_bound_fraction"] for r in rows if r["controller"] == c]
        out[f"{c}_median_walking_bound_fraction"] = statistics.median(fw) if fw else math.nan
    ratios = frontier_ratios(rows)
    if ratios:
        out["cells"] = len(ratios)
        out["simreg_at_or_above"] = sum(r["simreg_ns"] >= r["zmp_preview_ns"] for r in ratios)
        out["median_ratio"] = statistics.median(r["ratio"] for r in ratios)
    return out
