"""simreg_drake.cli.parser: the commands, their options and choices, and argparse's errors (exit 2)."""

import pytest

from simreg_drake.config import READINGS
from simreg_drake.cli.parser import MAX_DURATION_S, MAX_REPEATS, build_parser
from simreg_drake.experiments.push_sweep import PHASES
from simreg_drake.models.registry import CONTROLLERS, MODELS, SWEEP_MODELS


def _parse(*argv):
    return build_parser().parse_args(list(argv))


def _refused(capsys, *argv):
    """The exit code and stderr of a parse that argparse refuses."""
    with pytest.raises(SystemExit) as e:
        _parse(*argv)
    return e.value.code, capsys.readouterr().err


def _choices(parser, command, option):
    sub = next(a for a in parser._actions if a.dest == "command").choices[command]
    return next(a for a in sub._actions if option in a.option_strings).choices


def test_commands_and_walk_defaults():
    """walk's defaults: the pendulum, simreg, out/, figures on, no push, the model's own steps/stride/duration."""
    a = _parse("walk")
    assert a.command == "walk"
    assert (a.model, a.controller, a.out, a.no_figures, a.push, a.meshcat) == ("pendulum", "simreg", "out", False,
                                                                               [], False)
    assert (a.steps, a.stride, a.duration, a.reading, a.config, a.urdf) == (None,) * 6
    for command in ("config", "diagrams", "bench", "push-sweep", "monte-carlo"):
        assert _parse(command).command == command
    assert _parse("bench").repeats == 5 and _parse("diagrams").out == "diagrams"


def test_choices_come_from_the_registry():
    """--model, --controller and --phases offer what the library has."""
    p = build_parser()
    assert tuple(_choices(p, "walk", "--model")) == tuple(MODELS)
    assert tuple(_choices(p, "walk", "--controller")) == CONTROLLERS
    assert tuple(_choices(p, "walk", "--reading")) == READINGS
    assert tuple(_choices(p, "config", "--model")) == tuple(MODELS)
    assert tuple(_choices(p, "push-sweep", "--model")) == SWEEP_MODELS
    assert tuple(_choices(p, "monte-carlo", "--controller")) == CONTROLLERS
    assert _parse("push-sweep").phases == ",".join(PHASES)


def test_options_are_parsed_with_their_types():
    """Numbers are parsed as floats or integers; --push repeats; --controller repeats in the sweeps."""
    a = _parse("walk", "--model", "mighty-dynamic", "--steps", "3", "--stride", "0.05", "--duration", "1.5",
               "--push", "1,2,3,0.1", "--push", "2,0,0,0.1", "--no-figures", "--controller", "zmp-preview")
    assert (a.model, a.steps, a.stride, a.duration, a.no_figures, a.controller) == (
        "mighty-dynamic", 3, 0.05, 1.5, True, "zmp-preview")
    assert a.push == ["1,2,3,0.1", "2,0,0,0.1"]
    m = _parse("monte-carlo", "--controller", "simreg", "--controller", "zmp-preview", "--trials", "7",
               "--mass-error", "0.1")
    assert (m.controller, m.trials, m.mass_error, m.jobs, m.dask) == (["simreg", "zmp-preview"], 7, 0.1, 1, None)
    assert MAX_DURATION_S == 600.0 and MAX_REPEATS == 100


@pytest.mark.parametrize("argv, token", [
    (("walk", "--stride", "abc"), "--stride"),
    (("walk", "--stride", "inf"), "--stride"),
    (("walk", "--duration", "nan"), "--duration"),
    (("walk", "--steps", "1.5"), "--steps"),
    (("bench", "--repeats", "x"), "--repeats"),
    (("monte-carlo", "--seed", "s"), "--seed"),
])
def test_bad_values_exit_2_naming_the_option(capsys, argv, token):
    """A value of the wrong type (or not finite) exits 2 naming the option."""
    code, err = _refused(capsys, *argv)
    assert code == 2 and token in err


@pytest.mark.parametrize("argv, suggestion", [
    (("walk", "--strid", "0.1"), "'--stride'"),
    (("walk", "--no-figure"), "'--no-figures'"),
    (("walk", "--model", "mighty-dynamik"), "'mighty-dynamic'"),
    (("walk", "--controller", "zmp_preview"), "'zmp-preview'"),
    (("push-sweep", "--max-impuls", "3"), "'--max-impulse'"),
    (("wakl",), "'walk'"),
])
def test_a_mistyped_option_or_choice_exits_2_with_the_right_name(capsys, argv, suggestion):
    """A mistyped option, choice or command exits 2 and the message names the correct one."""
    code, err = _refused(capsys, *argv)
    assert code == 2 and suggestion in err


@pytest.mark.parametrize("argv", [("walk", "--dur", "1"), ("walk", "--str", "0.1"), ("bench", "--rep", "2"),
                                  ("monte-carlo", "--trial", "3")])
def test_abbreviated_options_are_refused(capsys, argv):
    """An abbreviation of an option is not taken for it: exit 2, naming the abbreviation."""
    code, err = _refused(capsys, *argv)
    assert code == 2 and argv[1] in err


def test_a_command_is_required(capsys):
    """No command exits 2 naming the missing 'command'."""
    code, err = _refused(capsys)
    assert code == 2 and "command" in err


def _parse_joined(*argv):
    from simreg_drake.core.command import attach_option_values
    return build_parser().parse_args(attach_option_values(list(argv)))


def test_walk_goal_and_command_options():
    """--goal X,Y[,YAW_DEG] is a goal WalkCommand (a negative X too, once joined); --command repeats; off by default."""
    import math

    from simreg_drake.core.command import TimedCommand, WalkCommand
    a = _parse("walk")
    assert (a.goal, a.commands, a.interactive) == (None, None, False)
    assert _parse_joined("walk", "--goal", "-0.5,0").goal == WalkCommand.goal(-0.5, 0.0, 0.0)
    assert _parse("walk", "--goal", "0.6,0.4,90").goal == WalkCommand.goal(0.6, 0.4, math.radians(90.0))
    b = _parse_joined("walk", "--command", "0,0.2,0,0", "--command", "3,-0.1,0,30", "--meshcat", "--interactive")
    assert b.commands == [TimedCommand(0.0, WalkCommand.velocity(0.2, 0.0, 0.0)),
                          TimedCommand(3.0, WalkCommand.velocity(-0.1, 0.0, math.radians(30.0)))]
    assert b.command == "walk" and b.interactive and b.meshcat and b.goal is None


@pytest.mark.parametrize("argv, tokens", [
    (("walk", "--goal", "1,0", "--command", "0,0.2,0,0"), ["--command", "--goal", "not allowed"]),
    (("walk", "--goal", "1,200"), ["--goal", "Y", "100"]),
    (("walk", "--goal", "1"), ["--goal", "X,Y,YAW_DEG"]),
    (("walk", "--command", "0,2,0,0"), ["--command", "VX", "1"]),
    (("walk", "--command", "0,0.1,0"), ["--command", "T,VX,VY,WZ"]),
])
def test_bad_goal_or_command_exits_2_naming_it(capsys, argv, tokens):
    """--goal with --command, or a value out of range, exits 2 naming the option and the field."""
    with pytest.raises(SystemExit) as e:
        _parse_joined(*argv)
    err = capsys.readouterr().err
    assert e.value.code == 2
    for token in tokens:
        assert token in err, (token, err)
