"""The full body on the realistic plant: each effect alone on the walk, and standing with all of them.

    python -m simreg_drake.experiments.realistic_plant [--effects NAME ...] [--stride S] [--steps N]
        [--config FILE] [--duration T] [--stand-s T] [--no-stand] [--json FILE]

For each effect of :data:`~simreg_drake.config.REALISTIC_EFFECTS` alone at its
documented level (and besides: ``slope_down``, the slope at -3 deg;
``sensors``, the sensors and the state estimator with no noise and no
latency, the estimator's own share of the sensing effects), the
walk of :func:`~simreg_drake.models.mighty_dynamic.mighty_dynamic_walk_config`
(at ``--stride``: that stride's preset, as ``walk --stride`` runs it; with
``--config``, that preset with the file's fields, e.g. the controller's
``full_body.foot_damping_nms_per_rad``):
whether it fell (and when), the steps taken, the largest landing error,
the measured - desired ZMP (RMS, max), the lowest torso height as a
fraction of standing and the real-time factor.
Then standing ``--stand-s`` s with every effect on (``--realistic``): the
COM's drift from its first position.  Each line is printed as it is measured.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time

from ..config import REALISTIC_EFFECTS, WalkConfig, load_config, realistic
from ..errors import ConfigError
from ..sim.outputs import write_summary_json
from .full_body_walks import figures_line, walk_figures

#: The effects measured alone: every realistic effect, the slope downhill besides uphill, and the
#: sensors' estimator without noise or latency.
EFFECTS = tuple(REALISTIC_EFFECTS) + ("slope_down", "sensors")


def effect_config(base: WalkConfig, effect: str) -> WalkConfig:
    """``base`` with one effect on at its documented level (``slope_down``: the slope at -3 deg; ``sensors``:
    the sensors exact); ``none``: ``base``.  ConfigError naming the accepted names for another."""
    if effect == "none":
        return base
    if effect == "sensors":
        return dataclasses.replace(base, full_body=dataclasses.replace(base.full_body, sensors=True)).validate()
    if effect == "slope_down":
        up = realistic(base, ["slope"])
        return dataclasses.replace(up, full_body=dataclasses.replace(
            up.full_body, ground_slope_deg=-up.full_body.ground_slope_deg)).validate()
    if effect not in REALISTIC_EFFECTS:
        raise ConfigError(f"--effects: each must be one of {', '.join(('none',) + EFFECTS)}, got {effect!r}")
    return realistic(base, [effect])


def _line(name: str, m: dict) -> str:
    return f"{name:>18}: {figures_line(m)}"


def main(argv=None) -> int:
    from ..models.mighty_dynamic import mighty_dynamic_walk_config
    p = argparse.ArgumentParser(prog="python -m simreg_drake.experiments.realistic_plant", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--effects", nargs="+", default=None, metavar="NAME",
                   help=f"the effects to walk with, one at a time (default: all: {', '.join(EFFECTS)}; "
                        "none: the nominal plant)")
    p.add_argument("--stride", type=float, default=None, help="stride (m; default the model's)")
    p.add_argument("--steps", type=int, default=None, help="steps (default the model's, 20)")
    p.add_argument("--config", metavar="FILE", default=None,
                   help="a YAML file of fields to change in the stride's preset before each effect is set")
    p.add_argument("--duration", type=float, default=15.0, help="simulated time of each walk (s, default 15)")
    p.add_argument("--stand-s", type=float, default=10.0, help="standing time with every effect (s, default 10)")
    p.add_argument("--no-stand", action="store_true", help="skip the standing run")
    p.add_argument("--json", metavar="FILE", help="write every figure to FILE")
    args = p.parse_args(argv)
    try:
        # The stride's own preset (its gait schedule), as walk --stride gives it.
        base = mighty_dynamic_walk_config() if args.stride is None else mighty_dynamic_walk_config(args.stride)
        if args.config is not None:
            base = load_config(args.config, defaults=base)
        if args.steps is not None:
            base = base.with_overrides(steps=args.steps)
        configs = {e: effect_config(base, e) for e in (args.effects or EFFECTS)}
        for name, value in (("--duration", args.duration), ("--stand-s", args.stand_s)):
            if not (math.isfinite(value) and value > 0):
                raise ConfigError(f"{name}: must be > 0 s, got {value}")
    except ConfigError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    out = {"stride_m": base.stride_m, "steps": base.steps, "duration_s": args.duration, "walks": {}}
    print(f"walk: {base.steps} steps of {base.stride_m} m, {args.duration:g} s, each effect alone", flush=True)
    t0 = time.perf_counter()
    for name, cfg in configs.items():
        m = out["walks"][name] = walk_figures(cfg, args.duration)
        print(_line(name, m), flush=True)
    if not args.no_stand:
        stand = dataclasses.replace(realistic(base), steps=0).validate()
        m = out["standing_all_effects"] = walk_figures(stand, args.stand_s)
        print(_line(f"standing {args.stand_s:g} s, all", m), flush=True)
    out["wall_time_s"] = time.perf_counter() - t0
    if args.json:
        write_summary_json(out, args.json)
    return 0


if __name__ == "__main__":
    sys.exit(main())
