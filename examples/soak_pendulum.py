"""Soak test of the walk: long runs and repeated walk / stop / stand cycles in one process.

    python examples/soak_pendulum.py [--duration 60] [--cycles 8] [--cycle-duration 10] [--tracemalloc]
    python examples/soak_pendulum.py --model mighty-dynamic [--cycles 8] [--cycle-duration 7.5]

Two parts, both in this process:

1. ``--cycles`` walk / stop / stand runs (6 steps, ``--cycle-duration`` s each;
   for ``--model mighty-dynamic``, mighty in full dynamics, 4 steps, the
   walk it takes without falling, 7.5 s each), a new Diagram each time;
2. one long run: 40 steps then standing, ``--duration`` simulated seconds
   (the pendulum only: the full body's 60 s are its cycles).

For every run it checks that no logged signal is NaN or infinite, that the
standing COM does not drift (largest displacement over the standing part,
from 2 s after the reference settled on the feet midpoint to the end) and
how far it stands from the feet midpoint, both within 5 mm.  Memory: the
process resident size after each run (``/proc/self/statm``, C++ included;
the cycles come first so that a growth is not hidden by the heap a long
run frees), its peak (``getrusage``), and with ``--tracemalloc`` the Python
heap (current and peak per run; it slows the runs several times).  Flat
means no growth from run to run; pydrake 1.51 never frees a Diagram that
holds Python systems (upstream drake#22515, #23930, #24162), which shows as
a growth per Diagram built.  Exit status 1 if a check fails.  Not a CI
test: it takes a minute or so.
"""

import argparse
import gc
import math
import resource
import sys
import time
import tracemalloc

import numpy as np

from simreg_drake.core.gait import SETTLED, GaitState
from simreg_drake.config import WalkConfig
from simreg_drake.models.pendulum import run_walk

LIMIT_M = 0.005


def _rss_mb() -> float:
    try:
        with open("/proc/self/statm") as f:
            return int(f.read().split()[1]) * resource.getpagesize() / 2**20
    except OSError:
        return float("nan")


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def check_run(r) -> dict:
    """NaN check, standing drift and offset from the feet midpoint (m) of one result."""
    arrays = (r.com_state, r.simulated_zmp, r.desired_zmp, r.foot_targets, r.foot_positions, r.gait_state,
              r.support, r.reference_com)
    finite = all(bool(np.all(np.isfinite(a))) for a in arrays)
    settled = np.flatnonzero(np.array([GaitState(*g).stage for g in r.gait_state.tolist()]) == SETTLED)
    drift = offset = math.nan
    standing_s = 0.0
    if len(settled):
        t_rest = r.t[settled[0]] + 2.0
        window = r.t >= t_rest
        if np.any(window):
            com = r.com_state[window, 0:2]
            drift = float(np.max(np.hypot(*(com - com[0]).T)))
            standing_s = float(r.t[-1] - t_rest)
        sup = r.support[-1]
        mid = 0.5 * (sup[0:2] + sup[2:4])
        offset = float(math.hypot(*(r.com_state[-1, 0:2] - mid)))
    return {"finite": finite, "drift": drift, "offset": offset, "standing_s": standing_s,
            "steps": r.summary()["steps"], "fell": r.fell, "speed": float(np.hypot(*r.com_state[-1, 2:4]))}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=60.0, help="simulated seconds of the long run (default 60)")
    p.add_argument("--cycles", type=int, default=8, help="walk / stop / stand cycles (default 8)")
    p.add_argument("--cycle-duration", type=float, default=10.0, help="simulated seconds per cycle (default 10)")
    p.add_argument("--tracemalloc", action="store_true", help="also trace the Python heap (slower)")
    p.add_argument("--model", choices=("pendulum", "mighty-dynamic"), default="pendulum",
                   help="the pendulum (default) or mighty in full dynamics")
    args = p.parse_args()

    if args.model == "mighty-dynamic":
        import dataclasses
        import warnings

        from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config, run_mighty_dynamic_walk
        warnings.simplefilter("ignore")  # the IK's reach warnings; the checks below decide
        if args.cycle_duration == 10.0:
            args.cycle_duration = 7.5
        cfg = dataclasses.replace(mighty_dynamic_walk_config(), steps=4).validate()
        runs = [(f"cycle {i + 1}, 4 steps", cfg, args.cycle_duration) for i in range(args.cycles)]
        run = run_mighty_dynamic_walk
        args.duration = 0.0
    else:
        runs = [(f"cycle {i + 1}, 6 steps", WalkConfig(steps=6).validate(), args.cycle_duration)
                for i in range(args.cycles)]
        runs += [("long run, 40 steps", WalkConfig(steps=40).validate(), args.duration)]
        run = run_walk
    if args.tracemalloc:
        tracemalloc.start()
    print(f"{'run':22} {'sim s':>6} {'wall s':>6} {'steps':>5} {'fell':>5} {'finite':>6} {'stand s':>7} "
          f"{'drift mm':>8} {'offset mm':>9} {'v_end mm/s':>10} {'py MB':>6} {'py peak':>7} {'RSS MB':>7}")
    ok, rss = True, []
    t_total = time.perf_counter()
    for name, cfg, duration in runs:
        if args.tracemalloc:
            tracemalloc.reset_peak()
        t0 = time.perf_counter()
        r = run(cfg, duration)
        wall = time.perf_counter() - t0
        c = check_run(r)
        del r
        gc.collect()
        current, peak = tracemalloc.get_traced_memory() if args.tracemalloc else (math.nan, math.nan)
        rss.append(_rss_mb())
        good = (c["finite"] and not c["fell"] and c["drift"] <= LIMIT_M and c["offset"] <= LIMIT_M)
        ok &= good
        print(f"{name:22} {duration:6.1f} {wall:6.2f} {c['steps']:5d} {str(c['fell']):>5} {str(c['finite']):>6} "
              f"{c['standing_s']:7.1f} {1e3 * c['drift']:8.3f} {1e3 * c['offset']:9.3f} {1e3 * c['speed']:10.4f} "
              f"{current / 2**20:6.1f} {peak / 2**20:7.1f} {rss[-1]:7.1f}" + ("" if good else "  FAIL"))
    sim = args.duration + args.cycles * args.cycle_duration
    cycles = rss[:args.cycles]
    slope = (cycles[-1] - cycles[1]) / (len(cycles) - 2) if len(cycles) > 2 else math.nan
    print(f"\n{sim:.0f} s simulated in {time.perf_counter() - t_total:.1f} s wall; peak RSS {_peak_rss_mb():.0f} MB; "
          f"resident size after cycles 2 - {args.cycles}: {cycles[1]:.1f} -> {cycles[-1]:.1f} MB "
          f"({slope:+.2f} MB per cycle, i.e. per Diagram built)"
          + (f"; after the long run {rss[-1]:.1f} MB" if args.duration > 0 else ""))
    print(f"checks (no NaN, no fall, standing drift and offset <= {1e3 * LIMIT_M:g} mm): "
          + ("all passed" if ok else "FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
