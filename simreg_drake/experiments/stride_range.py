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
import math
import sys
import time

from ..errors import ConfigError
from ..sim.outputs import write_summary_json
from .full_body_walks import figures_line, walk_figures

#: The strides measured by default (m): the default walk's to the legs' flat-foot limit.
STRIDES = (0.07, 0.08, 0.09, 0.1, 0.108, 0.116)


def measure(stride_m: float, steps: int, duration_s: float) -> dict:
    """The walk at ``stride_m``: :func:`~simreg_drake.experiments.full_body_walks.walk_figures` and the stride."""
    from ..models.mighty_dynamic import mighty_dynamic_walk_config
    return {"stride_m": stride_m,
            **walk_figures(mighty_dynamic_walk_config(stride_m).with_overrides(steps=steps), duration_s)}


def _line(m: dict) -> str:
    return f"stride {m['stride_m']:.3f} m: {figures_line(m)}"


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
        write_summary_json(out, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
