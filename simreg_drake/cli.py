"""Command line: ``simreg-drake walk``, ``config``, ``diagrams`` and ``bench``."""

import argparse
import dataclasses
import json
import math
import os
import sys
from pathlib import Path

from .config import READINGS, WalkConfig, dump_config, load_config, mighty_dynamic_walk_config, mighty_walk_config
from .errors import ConfigError
from .errors import SimregError

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130
MAX_DURATION_S = 600.0
"""Longest --duration: 10 simulated minutes log ~250 MB at 1 kHz (and as much again in the results)."""
MAX_REPEATS = 100


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors also exit 2, without a traceback
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _float(name):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be a number, got {text!r}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{name} must be finite, got {text!r}")
        return v
    return parse


def _int(name):
    def parse(text):
        try:
            return int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} must be an integer, got {text!r}") from None
    return parse


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="simreg-drake", description=(
        "Simulated-regulator biped walking (Sugihara, ICRA 2008) as a Drake Diagram."))
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    w = sub.add_parser("walk", help="run the paper's walk headless and write its results")
    w.add_argument("--config", metavar="FILE.yaml", help="configuration (see `simreg-drake config`)")
    w.add_argument("--model", choices=MODELS, default="pendulum",
                   help="pendulum: the paper's inverted pendulum (default); mighty: the same walk "
                        "replayed on the robot mighty by inverse kinematics (writes recording.html); "
                        "mighty-dynamic: mighty in Drake's full dynamics with contact, the controller "
                        "closing its loop on the plant (writes recording.html with contact forces)")
    w.add_argument("--meshcat", action="store_true",
                   help="serve the live Meshcat view (--model mighty, mighty-dynamic), print its URL, "
                        "run in real time")
    w.add_argument("--steps", type=_int("--steps"), help="number of steps (default 6; 20 for mighty-dynamic)")
    w.add_argument("--stride", type=_float("--stride"), metavar="S",
                   help="stride s in metres (default 0.3; 0.1 for mighty, 0.07 for mighty-dynamic)")
    w.add_argument("--reading", choices=READINGS, help="method reading (default modified; see README)")
    w.add_argument("--duration", type=_float("--duration"), default=None, metavar="T",
                   help="simulated time in seconds (default 5; 8 for --model mighty, whose "
                        "shorter strides take longer; 15 for mighty-dynamic)")
    w.add_argument("--urdf", metavar="FILE.urdf",
                   help="a URDF of mighty (same robot, joint and frame names) instead of the bundled "
                        "models/mighty.urdf (--model mighty, mighty-dynamic)")
    w.add_argument("--out", default="out", metavar="DIR", help="output folder (default out)")
    w.add_argument("--no-figures", action="store_true", help="skip fig10.png / fig11.png")
    w.add_argument("--push", action="append", default=[], metavar="T,FX,FY,DURATION",
                   help="push the COM with a horizontal force FX, FY (N, world) from T for DURATION (s); "
                        "repeatable (--model pendulum)")
    w.add_argument("--controller", choices=CONTROLLERS, default="simreg",
                   help="simreg: the simulated regulator (default); zmp-preview: the time-slaved baseline "
                        "(Drake's ZmpPlanner on the undisturbed simreg walk's footsteps; --model pendulum)")
    sub.add_parser("config", help="print the default configuration as YAML")
    d = sub.add_parser("diagrams", help="regenerate the Diagram pictures (DOT + SVG)")
    d.add_argument("--out", default="diagrams", metavar="DIR", help="output folder (default diagrams)")
    b = sub.add_parser("bench", help="time the pendulum walk, the controller tick, their growth and the "
                                     "full-body model")
    b.add_argument("--repeats", type=_int("--repeats"), default=5, metavar="N",
                   help=f"repetitions of each figure, 1 - {MAX_REPEATS} (default 5: about a minute)")
    _add_sweep_parsers(sub)
    return p


CONTROLLERS = ("simreg", "zmp-preview")
"""``--controller`` choices (= :data:`simreg_drake.walk.CONTROLLERS`, kept here so the parser imports no Drake)."""
SWEEP_PHASES = ("double", "early", "mid", "late")
"""= :data:`simreg_drake.sweep.PHASES`."""


def _add_sweep_parsers(sub):
    common = _Parser(add_help=False)
    common.add_argument("--model", default="pendulum", metavar="MODEL",
                        help="the model (default pendulum; the sweeps' models are simreg_drake.sweep.MODELS)")
    common.add_argument("--config", metavar="FILE.yaml", help="configuration (see `simreg-drake config`)")
    common.add_argument("--jobs", type=_int("--jobs"), default=1, metavar="N",
                        help="worker processes on this machine (default 1: in this process)")
    common.add_argument("--dask", metavar="ADDRESS", default=None,
                        help="run the trials on the Dask distributed cluster at ADDRESS (e.g. tcp://host:8786; "
                             "needs the dask extra) instead of --jobs")
    common.add_argument("--duration", type=_float("--duration"), default=None, metavar="T",
                        help="simulated time of each trial in seconds (default: the model's, 8 for the pendulum)")
    common.add_argument("--out", default="out", metavar="DIR", help="output folder (default out)")
    s = sub.add_parser("push-sweep", parents=[common],
                       help="push-recovery frontier: the largest impulse survived per direction and phase")
    s.add_argument("--controller", action="append", default=None, choices=CONTROLLERS,
                   help="controller to sweep, repeatable (default: both)")
    s.add_argument("--directions", type=_int("--directions"), default=None, metavar="N",
                   help="push directions around the circle (default: the model's, 8 for the pendulum)")
    s.add_argument("--phases", default=",".join(SWEEP_PHASES), metavar="LIST",
                   help=f"comma-separated phases among {','.join(SWEEP_PHASES)} (default all)")
    s.add_argument("--max-impulse", type=_float("--max-impulse"), default=10.0, metavar="NS",
                   help="bisection's upper bound in N s (default 10)")
    s.add_argument("--tolerance", type=_float("--tolerance"), default=0.02, metavar="NS",
                   help="bisection's tolerance in N s (default 0.02)")
    m = sub.add_parser("monte-carlo", parents=[common],
                       help="random pushes (and model errors) over N trials: the fall rate of each controller")
    m.add_argument("--controller", action="append", default=None, choices=CONTROLLERS,
                   help="controller, repeatable (default: both, on the same random draws)")
    m.add_argument("--trials", type=_int("--trials"), default=1000, metavar="N", help="trials (default 1000)")
    m.add_argument("--seed", type=_int("--seed"), default=0, metavar="S", help="random seed (default 0)")
    m.add_argument("--max-impulse", type=_float("--max-impulse"), default=3.0, metavar="NS",
                   help="push impulse uniform in [0, NS] N s (default 3); direction uniform; a 0.1 s push "
                        "starting uniformly over the walk's stepping")
    m.add_argument("--mass-error", type=_float("--mass-error"), default=0.0, metavar="F",
                   help="plant mass scaled by a factor uniform in [1-F, 1+F] (default 0; the controller keeps its own)")
    m.add_argument("--height-error", type=_float("--height-error"), default=0.0, metavar="F",
                   help="plant COM height scaled by a factor uniform in [1-F, 1+F] (default 0)")


def _check_out_dir(path: Path, option: str = "--out") -> None:
    """Refuses, before anything runs, an output folder that cannot be created or written."""
    probe = path
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        what = "is a file" if probe == path else f"cannot be created: {probe} is a file"
        raise SimregError(f"{option}: {path} {what}, not a folder")
    if probe.exists() and not os.access(probe, os.W_OK | os.X_OK):
        raise SimregError(f"{option}: {path} is not writable (no write permission on {probe})")


MODELS = ("pendulum", "mighty", "mighty-dynamic")
DEFAULT_DURATION_S = {"pendulum": 5.0, "mighty": 8.0, "mighty-dynamic": 15.0}


def _config_from_args(args) -> WalkConfig:
    model = getattr(args, "model", "pendulum")
    if args.config:
        cfg = load_config(args.config)
    else:
        cfg = {"mighty": mighty_walk_config, "mighty-dynamic": mighty_dynamic_walk_config}.get(model, WalkConfig)()
    overrides = {}
    if args.steps is not None:
        overrides["steps"] = args.steps
    if args.stride is not None:
        overrides["stride_m"] = args.stride
    if args.reading is not None:
        overrides["reading"] = args.reading
    if getattr(args, "urdf", None) is not None:
        if model not in ("mighty", "mighty-dynamic"):
            raise ConfigError("--urdf: needs --model mighty or mighty-dynamic (the pendulum has no URDF)")
        overrides["mighty_urdf"] = args.urdf
    try:
        cfg = cfg.with_overrides(**overrides)
        if model in ("mighty", "mighty-dynamic"):
            from .mighty_diagram import validate_mighty_config
            validate_mighty_config(cfg)
        return cfg
    except ConfigError as e:
        # Name the option the user typed, not only the configuration field.
        option = {"steps": "--steps", "stride_m": "--stride", "reading": "--reading", "mighty_urdf": "--urdf"}
        field_name = str(e).split(":", 1)[0]
        if field_name in overrides and field_name in option:
            raise ConfigError(f"{option[field_name]} ({e})") from None
        raise


def cmd_walk(args) -> int:
    from .walk import run_walk, terminal_progress, write_outputs
    if args.duration is None:
        args.duration = DEFAULT_DURATION_S[args.model]
    if not 0 < args.duration <= MAX_DURATION_S:
        raise SimregError(f"--duration: must be > 0 s and at most {MAX_DURATION_S:g} s, got {args.duration:g}")
    if args.meshcat and args.model == "pendulum":
        raise SimregError("--meshcat: only with --model mighty or mighty-dynamic")
    from .push import parse_push
    pushes = tuple(parse_push(text) for text in args.push)
    if pushes and args.model == "mighty":
        raise SimregError("--push: not with --model mighty (a kinematic replay); push --model pendulum or "
                          "mighty-dynamic")
    if args.controller != "simreg" and args.model != "pendulum":
        raise SimregError(f"--controller: not available yet for --model {args.model} (only --model pendulum)")
    args.pushes = pushes
    cfg = _config_from_args(args)
    out = Path(args.out)
    _check_out_dir(out)
    progress = terminal_progress(args.duration) or _started_notice(args.duration)
    written = ["events.csv", "trajectory.csv", "summary.json"]
    if args.model in ("mighty", "mighty-dynamic"):
        result, meshcat = _run_mighty(cfg, args, progress)
    else:
        result, meshcat = run_walk(cfg, args.duration, progress=progress, pushes=pushes,
                                   controller=args.controller), None
    try:
        summary = write_outputs(result, out, figures=not args.no_figures)
    except OSError as e:
        raise SimregError(f"--out: cannot write the results into {out}: {e.strerror or e}") from None
    if getattr(result, "partial", False):
        print(json.dumps(summary, indent=2))
        print(f"simreg-drake: interrupted at t = {result.sim_time:.3f} s of {args.duration:g} s; wrote what was "
              f"simulated into {out}/ (summary.json has \"partial\": true)", file=sys.stderr)
        return EXIT_INTERRUPTED
    if not args.no_figures:
        written += ["fig10.png", "fig11.png"]
    if meshcat is not None:
        from .mighty_diagram import save_recording
        save_recording(meshcat, out / "recording.html")
        written.append("recording.html")
    print(json.dumps(summary, indent=2))
    print(f"wrote {', '.join(f'{out}/{name}' for name in written)}", file=sys.stderr)
    if args.meshcat and sys.stdin.isatty():
        input(f"Meshcat still serving at {meshcat.web_url()} (the recording is under Animations); "
              "press Enter to quit. ")
    return 1 if summary["fell"] else 0


def _run_mighty(cfg, args, progress):
    """The mighty replay or full-body run, with a Meshcat for the recording (served live with --meshcat)."""
    import functools
    import warnings

    from pydrake.geometry import Meshcat

    from .ik_observer import IkUnreachableWarning
    if args.model == "mighty-dynamic":
        from .full_body import run_mighty_dynamic_walk
        run = functools.partial(run_mighty_dynamic_walk, pushes=args.pushes)
    else:
        from .mighty_diagram import run_mighty_walk as run
    meshcat = Meshcat()
    if args.meshcat:
        print(f"Meshcat: {meshcat.web_url()}", file=sys.stderr)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", IkUnreachableWarning)
        result = run(cfg, args.duration, meshcat=meshcat, progress=progress,
                     realtime_rate=1.0 if args.meshcat else None)
    for w in caught:
        if issubclass(w.category, IkUnreachableWarning):
            print(f"simreg-drake: warning: {w.message}", file=sys.stderr)
    return result, meshcat


def _started_notice(duration_s: float):
    """A progress callback (when stderr is not a terminal) that says once that the simulation runs."""
    def progress(t):
        if not progress.done:
            progress.done = True
            print(f"simreg-drake: simulating {duration_s:g} s (Ctrl-C stops and writes what was simulated)",
                  file=sys.stderr, flush=True)
    progress.done = False
    return progress


def cmd_config(args) -> int:
    sys.stdout.write(dump_config(WalkConfig()))
    return 0


def cmd_diagrams(args) -> int:
    from .diagram_export import export_diagrams
    out = Path(args.out)
    _check_out_dir(out)
    try:
        paths = export_diagrams(out)
    except OSError as e:
        raise SimregError(f"--out: cannot write the pictures into {out}: {e.strerror or e}") from None
    for path in paths:
        print(path)
    return 0


def _sweep_setup(args):
    """The validated model, config, controllers and output folder of push-sweep / monte-carlo."""
    from .sweep import model_spec
    spec = model_spec(args.model)
    if args.duration is not None and not 0 < args.duration <= MAX_DURATION_S:
        raise SimregError(f"--duration: must be > 0 s and at most {MAX_DURATION_S:g} s, got {args.duration:g}")
    if args.dask and args.jobs != 1:
        raise SimregError("--jobs: not with --dask (the cluster's workers run the trials)")
    cfg = load_config(args.config) if args.config else spec.default_config()
    controllers = list(dict.fromkeys(args.controller or CONTROLLERS))
    out = Path(args.out)
    _check_out_dir(out)
    return spec, cfg.validate(), controllers, out


def cmd_push_sweep(args) -> int:
    import time

    from .figures import save_frontier
    from .sweep import frontier_ratios, open_executor, push_sweep, write_frontier_csv
    from .walk import _atomic_write
    spec, cfg, controllers, out = _sweep_setup(args)
    phases = [p.strip() for p in args.phases.split(",") if p.strip()]
    with open_executor(args.jobs, args.dask) as executor:
        t0 = time.perf_counter()
        rows = push_sweep(spec.name, controllers, executor, config=cfg, directions=args.directions, phases=phases,
                          max_impulse_ns=args.max_impulse, tolerance_ns=args.tolerance, duration_s=args.duration,
                          progress=lambda msg: print(msg, file=sys.stderr, flush=True))
        wall = time.perf_counter() - t0
    no_step = cfg.omega * cfg.sole_toe_m
    try:
        write_frontier_csv(rows, out / "frontier.csv")
        save_frontier(rows, out / "frontier.png", title=f"Push-recovery frontier, --model {spec.name}",
                      no_step_limit_mps=no_step)
        summary = {"model": spec.name, "controllers": controllers, "wall_time_s": wall, "jobs": args.jobs,
                   "dask": args.dask, "tolerance_ns": args.tolerance, "max_impulse_ns": args.max_impulse,
                   "no_step_limit_forward_mps": no_step, "ratios": frontier_ratios(rows)}
        _atomic_write(out / "summary.json", lambda f: json.dump(summary, f, indent=2))
    except OSError as e:
        raise SimregError(f"--out: cannot write the results into {out}: {e.strerror or e}") from None
    for r in rows:
        print(f"{r['controller']:12s} {r['direction_deg']:6.1f} deg {r['phase']:7s} {r['max_impulse_ns']:7.3f} N s "
              f"{r['max_delta_v_mps']:6.3f} m/s{'  (at the bound)' if r['at_bound'] else ''}")
    print(f"wrote {out}/frontier.csv, {out}/frontier.png, {out}/summary.json ({wall:.1f} s)", file=sys.stderr)
    return 0


def cmd_monte_carlo(args) -> int:
    import time

    from .sweep import (MonteCarloSettings, monte_carlo_specs, monte_carlo_summary, open_executor, run_trials,
                        stderr_progress, write_trials_csv)
    from .walk import _atomic_write
    spec, cfg, controllers, out = _sweep_setup(args)
    settings = MonteCarloSettings(trials=args.trials, seed=args.seed, max_impulse_ns=args.max_impulse,
                                  mass_error=args.mass_error, com_height_error=args.height_error).validate()
    specs = monte_carlo_specs(spec.name, controllers, settings, cfg, args.duration)
    with open_executor(args.jobs, args.dask) as executor:
        t0 = time.perf_counter()
        outcomes = run_trials(executor, specs, progress=stderr_progress("monte-carlo"))
        wall = time.perf_counter() - t0
    summary = {"model": spec.name, "settings": dataclasses.asdict(settings), "jobs": args.jobs, "dask": args.dask,
               "wall_time_s": wall, "controllers": monte_carlo_summary(specs, outcomes)}
    try:
        write_trials_csv(specs, outcomes, out / "trials.csv")
        _atomic_write(out / "summary.json", lambda f: json.dump(summary, f, indent=2))
    except OSError as e:
        raise SimregError(f"--out: cannot write the results into {out}: {e.strerror or e}") from None
    print(json.dumps(summary, indent=2))
    print(f"wrote {out}/trials.csv, {out}/summary.json ({wall:.1f} s)", file=sys.stderr)
    return 1 if any(c["errors"] for c in summary["controllers"].values()) else 0


def cmd_bench(args) -> int:
    if not 1 <= args.repeats <= MAX_REPEATS:
        raise SimregError(f"--repeats: must be an integer from 1 to {MAX_REPEATS}, got {args.repeats}")
    from .bench import run_bench
    run_bench(repeats=args.repeats)
    return 0


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        commands = {"walk": cmd_walk, "config": cmd_config, "diagrams": cmd_diagrams, "bench": cmd_bench,
                    "push-sweep": cmd_push_sweep, "monte-carlo": cmd_monte_carlo}
        return commands[args.command](args)
    except SimregError as e:
        print(f"simreg-drake: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("simreg-drake: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # stdout closed early (`simreg-drake config | head`): stop quietly, without the
        # "Exception ignored" message Python prints when it flushes stdout at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())
