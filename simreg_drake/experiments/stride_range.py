"""The full body over its stride range: the 20-step walk at each stride of its gait schedule.

    python -m simreg_drake.experiments.stride_range [--strides S ...] [--steps N] [--duration T] [--json FILE]

For each stride (default 0.07 - 0.116 m), the walk of
:func:`~simreg_drake.models.mighty_dynamic.mighty_dynamic_walk_config` at
that stride (what ``walk --model mighty-dynamic --stride S`` runs): whether
it fell, the steps, whether it came to rest, the largest landing error
(the sole 50 ms after each touchdown against its landing point), the
walking speed (the touchdowns' mean advance, first to last, m/s), the
measured - desired ZMP (RMS and max), the largest torque as a fraction of
its motor's limit, the lowest torso height as a fraction of standing and
the real-time factor.  Each line is printed as it is measured.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings

from ..errors import ConfigError

#: The strides measured by default (m): the default walk's to the legs' flat-foot limit.
STRIDES = (0.07, 0.08, 0.09, 0.1, 0.108, 0.116)


def walking_speed_mps(events) -> float:
    """The touchdowns' mean forward advance (m/s), first to last touchdown; NaN with fewer than two."""
    td = [e for e in events if e["event"] == "touchdown"]
    if len(td) < 2 or td[-1]["t"] <= td[0]["t"]:
        return math.nan
    return (td[-1]["x"] - td[0]["x"]) / (td[-1]["t"] - td[0]["t"])


def measure(stride_m: float, steps: int, duration_s: float) -> dict:
    """The walk at ``stride_m``: the figures of the module docstring."""
    from ..models.mighty_dynamic import mighty_dynamic_walk_config, run_mighty_dynamic_walk
    config = mighty_dynamic_walk_config(stride_m).with_overrides(steps=steps)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = run_mighty_dynamic_walk(config, duration_s, record=False)
    s = r.summary()
    return {"stride_m": stride_m, "fell": s["fell"], "fall_time_s": s["fall_time_s"], "fall_reason": s["fall_reason"],
            "steps": s["steps"], "recovery_steps": s["recovery_steps"],
            "at_rest": bool(not s["fell"] and s["final_com_speed"] < config.settle_speed_mps),
            "final_com_speed_mps": s["final_com_speed"], "max_landing_error_m": s["max_landing_error_m"],
            "walking_speed_mps": walking_speed_mps(r.events), "zmp_error_rms_m": s["zmp_error_rms_m"],
            "zmp_error_max_m": s["zmp_error_max_m"], "max_torque_fraction": s["max_torque_fraction"],
            "min_torso_height_fraction": s["min_torso_height_fraction"], "real_time_factor": s["real_time_factor"]}


def _line(m: dict) -> str:
    fell = f"FELL at {m['fall_time_s']:.2f} s ({m['fall_reason']})" if m["fell"] else "no fall"
    rest = "at rest" if m["at_rest"] else f"not at rest ({m['final_com_speed_mps']:.3f} m/s)"
    return (f"stride {m['stride_m']:.3f} m: {fell}, {m['steps']} steps (+{m['recovery_steps']} recovery), {rest}, "
            f"landings within {1e3 * m['max_landing_error_m']:.1f} mm, {m['walking_speed_mps']:.3f} m/s, "
            f"ZMP error {1e3 * m['zmp_error_rms_m']:.1f} mm RMS / {1e3 * m['zmp_error_max_m']:.0f} mm max, "
            f"torque <= {100 * m['max_torque_fraction']:.0f} % of its limit, "
            f"torso >= {100 * m['min_torso_height_fraction']:.1f} %, real-time factor {m['real_time_factor']:.2f}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m simreg_drake.experiments.stride_range", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--strides", nargs="+", type=float, default=list(STRIDES), metavar="S",
                   help=f"strides (m; default {' '.join(f'{s:g}' for s in STRIDES)})")
    p.add_argument("--steps", type=int, default=20, help="steps of each walk (default 20)")
    p.add_argument("--duration", type=float, default=15.0, help="simulated time of each walk (s, default 15)")
    p.add_argument("--json", metavar="FILE", help="write every figure to FILE")
    args = p.parse_args(argv)
    from ..models.mighty_dynamic import stride_schedule
    try:
        for s in args.strides:
            stride_schedule(s)
        if args.steps < 1:
            raise ConfigError(f"--steps: must be >= 1, got {args.steps}")
        if not (math.isfinite(args.duration) and args.duration > 0):
            raise ConfigError(f"--duration: must be > 0 s, got {args.duration}")
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    out = {"steps": args.steps, "duration_s": args.duration, "walks": []}
    for s in args.strides:
        m = measure(s, args.steps, args.duration)
        out["walks"].append(m)
        print(_line(m), flush=True)
    out["wall_time_s"] = time.perf_counter() - t0
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
