"""Command line: ``simreg-drake walk``, ``config``, ``diagrams`` and ``bench``."""

import argparse
import json
import math
import os
import sys
from pathlib import Path

from .config import READINGS, WalkConfig, dump_config, load_config, mighty_walk_config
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
                        "replayed on the robot mighty by inverse kinematics (writes recording.html)")
    w.add_argument("--meshcat", action="store_true",
                   help="serve the live Meshcat view (--model mighty), print its URL, run in real time")
    w.add_argument("--steps", type=_int("--steps"), help="number of steps (default 6)")
    w.add_argument("--stride", type=_float("--stride"), metavar="S", help="stride s in metres (default 0.3)")
    w.add_argument("--reading", choices=READINGS, help="method reading (default modified; see README)")
    w.add_argument("--duration", type=_float("--duration"), default=None, metavar="T",
                   help="simulated time in seconds (default 5; 8 for --model mighty, whose "
                        "shorter strides take longer)")
    w.add_argument("--out", default="out", metavar="DIR", help="output folder (default out)")
    w.add_argument("--no-figures", action="store_true", help="skip fig10.png / fig11.png")
    sub.add_parser("config", help="print the default configuration as YAML")
    d = sub.add_parser("diagrams", help="regenerate the Diagram pictures (DOT + SVG)")
    d.add_argument("--out", default="diagrams", metavar="DIR", help="output folder (default diagrams)")
    b = sub.add_parser("bench", help="time the pendulum walk, the controller tick and their growth")
    b.add_argument("--repeats", type=_int("--repeats"), default=5, metavar="N",
                   help=f"repetitions of each figure, 1 - {MAX_REPEATS} (default 5: about a minute)")
    return p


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


MODELS = ("pendulum", "mighty")
DEFAULT_DURATION_S = {"pendulum": 5.0, "mighty": 8.0}


def _config_from_args(args) -> WalkConfig:
    model = getattr(args, "model", "pendulum")
    if args.config:
        cfg = load_config(args.config)
    else:
        cfg = mighty_walk_config() if model == "mighty" else WalkConfig()
    overrides = {}
    if args.steps is not None:
        overrides["steps"] = args.steps
    if args.stride is not None:
        overrides["stride_m"] = args.stride
    if args.reading is not None:
        overrides["reading"] = args.reading
    try:
        cfg = cfg.with_overrides(**overrides)
        if model == "mighty":
            from .mighty_diagram import validate_mighty_config
            validate_mighty_config(cfg)
        return cfg
    except ConfigError as e:
        # Name the option the user typed, not only the configuration field.
        option = {"steps": "--steps", "stride_m": "--stride", "reading": "--reading"}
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
    if args.meshcat and args.model != "mighty":
        raise SimregError("--meshcat: only with --model mighty")
    cfg = _config_from_args(args)
    out = Path(args.out)
    _check_out_dir(out)
    progress = terminal_progress(args.duration) or _started_notice(args.duration)
    written = ["events.csv", "trajectory.csv", "summary.json"]
    if args.model == "mighty":
        result, meshcat = _run_mighty(cfg, args, progress)
    else:
        result, meshcat = run_walk(cfg, args.duration, progress=progress), None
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
    """The mighty replay, with a Meshcat for the recording (served live with --meshcat)."""
    import warnings

    from pydrake.geometry import Meshcat

    from .ik_observer import IkUnreachableWarning
    from .mighty_diagram import run_mighty_walk
    meshcat = Meshcat()
    if args.meshcat:
        print(f"Meshcat: {meshcat.web_url()}", file=sys.stderr)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", IkUnreachableWarning)
        result = run_mighty_walk(cfg, args.duration, meshcat=meshcat, progress=progress,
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


def cmd_bench(args) -> int:
    if not 1 <= args.repeats <= MAX_REPEATS:
        raise SimregError(f"--repeats: must be an integer from 1 to {MAX_REPEATS}, got {args.repeats}")
    from .bench import run_bench
    run_bench(repeats=args.repeats)
    return 0


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        commands = {"walk": cmd_walk, "config": cmd_config, "diagrams": cmd_diagrams, "bench": cmd_bench}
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
