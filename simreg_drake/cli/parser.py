"""The command line's arguments: ``simreg-drake walk | config | diagrams | bench | push-sweep | monte-carlo``.

Choices of model and controller come from :mod:`simreg_drake.models.registry`;
argparse's errors exit 2 like every bad input, with a "did you mean" for a
mistyped option or choice.
"""

import argparse
import math
import re
import sys

from ..config import READINGS, did_you_mean
from ..core.command import parse_command, parse_goal
from ..errors import ConfigError
from ..experiments.push_sweep import PHASES
from ..models.registry import CONTROLLERS, MODELS, SWEEP_MODELS

EXIT_USAGE = 2
MAX_DURATION_S = 600.0
"""Longest --duration: 10 simulated minutes log ~250 MB at 1 kHz (and as much again in the results)."""
MAX_REPEATS = 100


class Parser(argparse.ArgumentParser):
    """argparse that exits 2 without a traceback and suggests the nearest option or choice.

    Abbreviated options are refused (``--strid``): a mistyped option gets a
    suggestion instead of silently meaning another one.
    """

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message):
        message += self._suggestion(message)
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")

    def _suggestion(self, message: str) -> str:
        m = re.search(r"unrecognized arguments: (\S+)", message)
        if m and m.group(1).startswith("-"):
            options = [o for a in self._all_actions() for o in a.option_strings]
            return did_you_mean(m.group(1).split("=")[0], options)
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if m:
            return did_you_mean(m.group(1), re.findall(r"'([^']*)'", m.group(2)) or m.group(2).split(", "))
        return ""

    def _all_actions(self):
        # A subcommand's unknown option is reported by the top parser: offer every subcommand's options.
        actions = list(self._actions)
        for a in self._actions:
            if isinstance(a, argparse._SubParsersAction):
                for sub in a.choices.values():
                    actions += sub._actions
        return actions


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


def _option_value(option: str, parse):
    """``parse`` as an argparse type: its ConfigError (``OPTION FIELD: ...``) becomes argparse's error
    (``argument OPTION: FIELD: ...``), which exits 2 naming the option and the field."""
    def convert(text):
        try:
            return parse(text)
        except ConfigError as e:
            message = str(e)
            if message.startswith(option):
                message = message[len(option):].lstrip(" :") or message
            raise argparse.ArgumentTypeError(message) from None
    convert.__name__ = parse.__name__
    return convert


def _model_help() -> str:
    return "; ".join(f"{name}: {spec.summary}" for name, spec in MODELS.items())


def build_parser() -> Parser:
    p = Parser(prog="simreg-drake", description=(
        "Simulated-regulator biped walking (Sugihara, ICRA 2008) as a Drake Diagram."))
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)

    pushers = ", ".join(name for name, spec in MODELS.items() if spec.takes_pushes)
    drawers = ", ".join(name for name, spec in MODELS.items() if spec.draws)
    w = sub.add_parser("walk", help="run a walk headless and write its results")
    w.add_argument("--model", choices=tuple(MODELS), default="pendulum",
                   help=f"the model (default pendulum). {_model_help()}")
    w.add_argument("--config", metavar="FILE.yaml",
                   help="configuration (see `simreg-drake config --model M`); fields it leaves out keep the "
                        "model's defaults")
    w.add_argument("--meshcat", action="store_true",
                   help=f"serve the live Meshcat view ({drawers}), print its URL, run in real time")
    w.add_argument("--steps", type=_int("--steps"), help="number of steps (default: the model's, 6 for the pendulum)")
    w.add_argument("--stride", type=_float("--stride"), metavar="S",
                   help="stride s in metres (default: the model's, 0.3 for the pendulum)")
    w.add_argument("--reading", choices=READINGS, help="method reading (default modified; docs/paper.md)")
    w.add_argument("--duration", type=_float("--duration"), default=None, metavar="T",
                   help="simulated time in seconds (default: the model's, "
                        + ", ".join(f"{s.default_duration_s:g} for {n}" for n, s in MODELS.items()) + ")")
    w.add_argument("--urdf", metavar="FILE.urdf",
                   help="a URDF of mighty (same robot, joint and frame names) instead of the bundled "
                        "models/mighty.urdf (mighty, mighty-dynamic)")
    w.add_argument("--out", default="out", metavar="DIR", help="output folder (default out)")
    w.add_argument("--no-figures", action="store_true",
                   help="skip the pictures: fig10.png, fig11.png, path.png and recording.html")
    w.add_argument("--push", action="append", default=[], metavar="T,FX,FY,DURATION",
                   help="push the COM with a horizontal force FX, FY (N, world) from T for DURATION (s); "
                        f"repeatable ({pushers})")
    w.add_argument("--realistic", action="store_true",
                   help="the realistic plant (mighty-dynamic): joint friction, sensor noise and latency, model errors, "
                        "ground friction 0.5, a 3 deg slope and +-3 mm bumps (config.realistic(); docs/full_body.md); "
                        "a --config file's fields go over it")
    w.add_argument("--controller", choices=CONTROLLERS, default="simreg",
                   help="simreg: the simulated regulator (default); zmp-preview: the time-slaved baseline "
                        "(Drake's ZmpPlanner on the undisturbed simreg walk's footsteps; "
                        + ", ".join(n for n, s in MODELS.items() if "zmp-preview" in s.controllers) + ")")
    where = w.add_mutually_exclusive_group()
    where.add_argument("--goal", type=_option_value("--goal", parse_goal), default=None, metavar="X,Y[,YAW_DEG]",
                       help="walk to the goal pose X, Y (m, world) facing YAW_DEG (deg, default 0) and stop there "
                            "(docs/walk_anywhere.md); not with --command")
    where.add_argument("--command", type=_option_value("--command", parse_command), action="append", default=None,
                       dest="commands", metavar="T,VX,VY,WZ",
                       help="from T (s) walk at VX forward, VY leftward (m/s, the robot's heading frame) turning at "
                            "WZ (deg/s); repeatable, a schedule in time (0,0,0: stop); not with --goal")
    w.add_argument("--interactive", action="store_true",
                   help="drive the walk live from Meshcat's controls (sliders, buttons, keys, a gamepad) until "
                        "Ctrl-C or --duration; needs --meshcat")
    c = sub.add_parser("config", help="print a model's default configuration as YAML")
    c.add_argument("--model", choices=tuple(MODELS), default="pendulum", help="the model (default pendulum)")
    c.add_argument("--stride", type=_float("--stride"), default=None, metavar="S",
                   help="the preset for this stride (m): mighty-dynamic's gait schedule, as walk --stride S "
                        "starts from (docs/full_body.md); the other models' preset with stride S")
    c.add_argument("--realistic", action="store_true",
                   help="mighty-dynamic: with the realistic plant's effects on, as walk --realistic")
    d = sub.add_parser("diagrams", help="regenerate the Diagram pictures (DOT + SVG)")
    d.add_argument("--out", default="diagrams", metavar="DIR", help="output folder (default diagrams)")
    b = sub.add_parser("bench", help="time the pendulum walk, the controller tick, their growth and the "
                                     "full-body model")
    b.add_argument("--repeats", type=_int("--repeats"), default=5, metavar="N",
                   help=f"repetitions of each figure, 1 - {MAX_REPEATS} (default 5: a few minutes)")
    b.add_argument("--json", metavar="FILE.json", default=None,
                   help="also write every figure, the machine and the commit to FILE.json (to compare runs)")
    b.add_argument("--full-body-walk", type=float, default=1.6, metavar="S",
                   help="simulated seconds of the full-body walk timed against the plant alone (default 1.6: two "
                        "steps; 15: the 20 steps and the stop)")
    _add_sweep_parsers(sub)
    return p


def _add_sweep_parsers(sub):
    common = Parser(add_help=False)
    common.add_argument("--model", default="pendulum", choices=SWEEP_MODELS,
                        help="the model (default pendulum)")
    common.add_argument("--config", metavar="FILE.yaml",
                        help="configuration of the trials (fields it leaves out keep the model's trial defaults)")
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
    s.add_argument("--phases", default=",".join(PHASES), metavar="LIST",
                   help=f"comma-separated phases among {','.join(PHASES)} (default all)")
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
    m.add_argument("--realistic", action="store_true",
                   help="mighty-dynamic: the trials on the realistic plant (as walk --realistic), each trial drawing "
                        "its own plant mass (within the configured error), links' COM shifts, sensor noise, bumps and "
                        "slope (uniform within the configured one, uphill or downhill); the same draws for every "
                        "controller")
