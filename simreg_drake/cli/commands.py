"""The commands of ``simreg-drake``: each turns parsed arguments into library calls and files."""

import dataclasses
import json
import os
import sys
import time
from pathlib import Path

from ..config import WalkConfig, dump_config, load_config, realistic
from ..core.command import command_schedule
from ..core.push import parse_push
from ..errors import ConfigError, IkUnreachableWarning, SimregError
from ..models.registry import CONTROLLERS, MODELS, model_spec
from ..sim.outputs import write_outputs, write_summary_json
from ..sim.progress import Progress
from .parser import MAX_DURATION_S, MAX_REPEATS

EXIT_FELL = 1
EXIT_INTERRUPTED = 130

_OPTION_OF_FIELD = {"steps": "--steps", "stride_m": "--stride", "reading": "--reading", "mighty_urdf": "--urdf"}


def check_out_dir(path: Path, option: str = "--out") -> None:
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


def _check_duration(duration_s):
    if duration_s is not None and not 0 < duration_s <= MAX_DURATION_S:
        raise SimregError(f"--duration: must be > 0 s and at most {MAX_DURATION_S:g} s, got {duration_s:g}")


def model_preset(spec, stride_m: float | None = None, realistic_plant: bool = False) -> WalkConfig:
    """What ``walk`` starts from before ``--config`` and the options: the model's preset, for ``stride_m``
    when given and the model's gait depends on its stride (``spec.stride_preset``: the full body), with
    the realistic plant when asked (``--realistic``)."""
    if stride_m is not None and spec.stride_preset is not None:
        try:
            base = spec.stride_preset(stride_m)
        except ConfigError as e:
            raise ConfigError(f"--stride ({e})") from None
    else:
        base = spec.preset()
    return _realistic_base(realistic_plant, spec, base)


def config_from_args(args, spec, base: WalkConfig | None = None) -> WalkConfig:
    """The run's configuration: the model's preset (or ``base``; :func:`model_preset`), ``--config`` over
    it, the options over that."""
    realistic_plant = bool(getattr(args, "realistic", False))
    if base is None:
        base = model_preset(spec, getattr(args, "stride", None), realistic_plant)
    else:
        base = _realistic_base(realistic_plant, spec, base)
    cfg = load_config(args.config, defaults=base) if args.config else base
    overrides = {}
    for name, field in (("steps", "steps"), ("stride", "stride_m"), ("reading", "reading"), ("urdf", "mighty_urdf")):
        value = getattr(args, name, None)
        if value is not None:
            overrides[field] = value
    if "mighty_urdf" in overrides and not spec.draws:
        raise ConfigError(f"--urdf: needs --model mighty or mighty-dynamic (the {spec.name} has no URDF)")
    try:
        return spec.validate(cfg.with_overrides(**overrides))
    except ConfigError as e:
        # Name the option the user typed, not only the configuration field.
        field_name = str(e).split(":", 1)[0]
        if field_name in overrides and field_name in _OPTION_OF_FIELD:
            raise ConfigError(f"{_OPTION_OF_FIELD[field_name]} ({e})") from None
        raise


def takes_commands(spec) -> bool:
    """Whether a model's runner takes ``walk_command=`` and ``interactive=`` (``spec.takes_commands``)."""
    return bool(getattr(spec, "takes_commands", False))


def walk_command_from_args(args, spec):
    """The keywords walk-anywhere adds to ``spec.run``: ``walk_command`` (the ``--goal`` WalkCommand or the
    ``--command`` schedule of TimedCommand s) and ``interactive``, each only when given (so the paper's walk
    calls every runner as before); SimregError naming the option when the model takes no commands."""
    if getattr(args, "goal", None) is not None and getattr(args, "commands", None):
        raise SimregError("--goal: not with --command (a goal or a velocity schedule, not both)")
    interactive = bool(getattr(args, "interactive", False))
    if interactive and not args.meshcat:
        raise SimregError("--interactive: needs --meshcat (the controls are Meshcat's)")
    extra = {}
    if getattr(args, "goal", None) is not None:
        option, extra["walk_command"] = "--goal", args.goal
    elif getattr(args, "commands", None):
        option, extra["walk_command"] = "--command", command_schedule(args.commands)
    if interactive:
        option, extra["interactive"] = ("--interactive" if not extra else option), True
    if extra and not takes_commands(spec):
        takers = [n for n, s in MODELS.items() if takes_commands(s)]
        raise SimregError(f"{option}: not with --model {spec.name} (it takes no walk commands); "
                          + (f"use --model {' or '.join(takers)}" if takers else "no model takes walk commands yet"))
    return extra


INTERACTIVE_DURATION_S = 600.0
"""``walk --interactive`` without ``--duration`` runs this long (s), or until Ctrl-C."""


def _realistic_base(realistic_plant: bool, spec, base: WalkConfig) -> WalkConfig:
    """``base`` with the realistic plant (``--realistic``; the full-body model only)."""
    if not realistic_plant:
        return base
    if spec.name != "mighty-dynamic":
        raise ConfigError(f"--realistic: only with --model mighty-dynamic (the full body), not {spec.name}")
    return realistic(base)


def cmd_walk(args) -> int:
    spec = model_spec(args.model)
    interactive = bool(getattr(args, "interactive", False))
    default = INTERACTIVE_DURATION_S if interactive else spec.default_duration_s
    duration = default if args.duration is None else args.duration
    _check_duration(duration)
    if args.meshcat and not spec.draws and not interactive:
        raise SimregError(f"--meshcat: only with --model {' or '.join(n for n, s in MODELS.items() if s.draws)} "
                          "(or with --interactive: the pendulum draws its markers)")
    commanded = walk_command_from_args(args, spec)
    pushes = tuple(parse_push(text) for text in args.push)
    if pushes and not spec.takes_pushes:
        raise SimregError(f"--push: not with --model {spec.name} (a kinematic replay); push --model "
                          + " or ".join(n for n, s in MODELS.items() if s.takes_pushes))
    spec.check_controller(args.controller)
    cfg = config_from_args(args, spec)
    out = Path(args.out)
    check_out_dir(out)
    meshcat = None
    if (spec.draws and (args.meshcat or not args.no_figures)) or interactive:
        from ..viz.recording import make_meshcat
        meshcat = make_meshcat(announce=args.meshcat)
        if args.meshcat:
            print(f"Meshcat: {meshcat.web_url()}", file=sys.stderr)
    import warnings
    with warnings.catch_warnings(record=True) as caught, Progress(duration, "simulating", "s") as progress:
        warnings.simplefilter("always", IkUnreachableWarning)
        result = spec.run(cfg, duration, meshcat=meshcat, progress=progress,
                          realtime_rate=1.0 if args.meshcat else None, pushes=pushes, controller=args.controller,
                          **commanded)
    for w in caught:
        if issubclass(w.category, IkUnreachableWarning):
            print(f"simreg-drake: warning: {w.message}", file=sys.stderr)
    written = ["events.csv", "trajectory.csv", "summary.json"]
    try:
        summary = write_outputs(result, out)
        if not args.no_figures:
            from ..viz.figures import save_walk_figures
            written += [p.name for p in save_walk_figures(result, out)]
            if meshcat is not None and spec.draws:
                from ..viz.recording import save_recording
                save_recording(meshcat, out / "recording.html")
                written.append("recording.html")
    except OSError as e:
        raise SimregError(f"--out: cannot write the results into {out}: {e.strerror or e}") from None
    print(json.dumps(summary, indent=2))
    if result.partial:
        print(f"simreg-drake: interrupted at t = {result.sim_time:.3f} s of {duration:g} s; wrote what was "
              f"simulated into {out}/ (summary.json has \"partial\": true)", file=sys.stderr)
        return EXIT_INTERRUPTED
    print(f"wrote {', '.join(f'{out}/{name}' for name in written)}", file=sys.stderr)
    if result.fell:
        print(f"simreg-drake: fell at t = {result.fall_time_s:.3f} s: {result.fall_reason}", file=sys.stderr)
    if args.meshcat and sys.stdin.isatty():
        input(f"Meshcat still serving at {meshcat.web_url()} (the recording is under Animations); "
              "press Enter to quit. ")
    return EXIT_FELL if result.fell else 0


def cmd_config(args) -> int:
    spec = model_spec(args.model)
    config = model_preset(spec, args.stride, args.realistic)
    if args.stride is not None:
        config = spec.validate(config.with_overrides(stride_m=args.stride))
    sys.stdout.write(dump_config(config))
    return 0


def cmd_diagrams(args) -> int:
    from ..models.registry import picture_diagrams
    from ..viz.graphviz import export_diagrams
    out = Path(args.out)
    check_out_dir(out)
    try:
        paths = export_diagrams(picture_diagrams(), out)
    except OSError as e:
        raise SimregError(f"--out: cannot write the pictures into {out}: {e.strerror or e}") from None
    for path in paths:
        print(path)
    return 0


def _sweep_setup(args):
    """The validated model, config, controllers and output folder of push-sweep / monte-carlo."""
    from ..experiments.trials import sweep_spec
    spec = sweep_spec(args.model)
    _check_duration(args.duration)
    if args.dask and args.jobs != 1:
        raise SimregError("--jobs: not with --dask (the cluster's workers run the trials)")
    base = _realistic_base(bool(getattr(args, "realistic", False)), spec, spec.trial_preset())
    cfg = load_config(args.config, defaults=base) if args.config else base
    controllers = [spec.check_controller(c) for c in dict.fromkeys(args.controller or CONTROLLERS)]
    out = Path(args.out)
    check_out_dir(out)
    return spec, cfg.validate(), controllers, out


def cmd_push_sweep(args) -> int:
    from ..experiments.executors import open_executor
    from ..experiments.push_sweep import frontier_ratios, frontier_summary, push_sweep, write_frontier_csv
    from ..viz.figures import save_frontier
    spec, cfg, controllers, out = _sweep_setup(args)
    phases = [p.strip() for p in args.phases.split(",") if p.strip()]
    stats = {}
    with open_executor(args.jobs, args.dask) as executor:
        t0 = time.perf_counter()
        rows = push_sweep(spec.name, controllers, executor, config=cfg, directions=args.directions, phases=phases,
                          max_impulse_ns=args.max_impulse, tolerance_ns=args.tolerance, duration_s=args.duration,
                          progress=lambda msg: print(msg, file=sys.stderr, flush=True), stats=stats)
        wall = time.perf_counter() - t0
    trials_per_minute = 60.0 * stats["trials"] / wall if wall > 0 else None
    no_step = cfg.omega * cfg.sole_toe_m
    try:
        write_frontier_csv(rows, out / "frontier.csv")
        mass = spec.pushed_mass_kg(cfg)
        save_frontier(rows, out / "frontier.png", title=f"Push-recovery frontier, --model {spec.name}",
                      no_step_limit_mps=no_step,
                      bound_mps={r["direction_deg"]: r["bound_inf_ns"] / mass for r in rows})
        summary = {"model": spec.name, "controllers": controllers, "wall_time_s": wall, "jobs": args.jobs,
                   "dask": args.dask, "trials": stats["trials"], "trials_per_minute": trials_per_minute,
                   "tolerance_ns": args.tolerance, "max_impulse_ns": args.max_impulse,
                   "no_step_limit_forward_mps": no_step, **frontier_summary(rows), "ratios": frontier_ratios(rows)}
        write_summary_json(summary, out / "summary.json")
    except OSError as e:
        raise SimregError(f"--out: cannot write the results into {out}: {e.strerror or e}") from None
    for r in rows:
        print(f"{r['controller']:12s} {r['direction_deg']:6.1f} deg {r['phase']:7s} {r['max_impulse_ns']:7.3f} N s "
              f"{r['max_delta_v_mps']:6.3f} m/s {100 * r['walking_bound_fraction']:5.1f} % of the bound from the walk "
              f"({100 * r['bound_fraction']:.1f} % at rest)"
              f"{'  (at --max-impulse)' if r['at_bound'] else ''}")
    print(f"wrote {out}/frontier.csv, {out}/frontier.png, {out}/summary.json ({wall:.1f} s, {stats['trials']} "
          f"trials, {trials_per_minute:.1f} trials/min)", file=sys.stderr)
    return 0


def cmd_monte_carlo(args) -> int:
    from ..experiments.executors import open_executor, run_trials
    from ..experiments.monte_carlo import (MonteCarloSettings, monte_carlo_specs, monte_carlo_summary,
                                           write_trials_csv)
    spec, cfg, controllers, out = _sweep_setup(args)
    settings = MonteCarloSettings(trials=args.trials, seed=args.seed, max_impulse_ns=args.max_impulse,
                                  mass_error=args.mass_error, com_height_error=args.height_error,
                                  plant_draws=args.realistic).validate()
    if (settings.mass_error or settings.com_height_error) and not spec.model_errors:
        raise ConfigError(f"--mass-error / --height-error: model errors are not available for --model {spec.name}")
    specs = monte_carlo_specs(spec.name, controllers, settings, cfg, args.duration)
    with open_executor(args.jobs, args.dask) as executor:
        t0 = time.perf_counter()
        with Progress(len(specs), "monte-carlo", "trials", integer=True, rate=True) as progress:
            outcomes = run_trials(executor, specs, progress=progress)
        wall = time.perf_counter() - t0
    summary = {"model": spec.name, "settings": dataclasses.asdict(settings), "jobs": args.jobs, "dask": args.dask,
               "wall_time_s": wall, "trials": len(specs),
               "trials_per_minute": 60.0 * len(specs) / wall if wall > 0 else None,
               "controllers": monte_carlo_summary(specs, outcomes)}
    try:
        write_trials_csv(specs, outcomes, out / "trials.csv")
        write_summary_json(summary, out / "summary.json")
    except OSError as e:
        raise SimregError(f"--out: cannot write the results into {out}: {e.strerror or e}") from None
    print(json.dumps(summary, indent=2))
    print(f"wrote {out}/trials.csv, {out}/summary.json ({wall:.1f} s)", file=sys.stderr)
    return 1 if any(c["errors"] for c in summary["controllers"].values()) else 0


def cmd_bench(args) -> int:
    if not 1 <= args.repeats <= MAX_REPEATS:
        raise SimregError(f"--repeats: must be an integer from 1 to {MAX_REPEATS}, got {args.repeats}")
    if not 0 < args.full_body_walk <= MAX_DURATION_S:
        raise SimregError(f"--full-body-walk: must be > 0 s and at most {MAX_DURATION_S:g} s, got {args.full_body_walk:g}")
    if args.json:
        check_out_dir(Path(args.json).parent if str(Path(args.json).parent) else Path("."), "--json")
    from ..experiments.bench import run_bench
    run_bench(repeats=args.repeats, full_body=(3.0, args.full_body_walk), json_path=args.json)
    return 0


COMMANDS = {"walk": cmd_walk, "config": cmd_config, "diagrams": cmd_diagrams, "bench": cmd_bench,
            "push-sweep": cmd_push_sweep, "monte-carlo": cmd_monte_carlo}
