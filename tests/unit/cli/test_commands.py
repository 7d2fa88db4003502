"""simreg_drake.cli.commands and cli.main in process: bad input exits 2 naming it, configs, presets, exit codes."""

import os
import sys

import pytest

from simreg_drake import cli
from simreg_drake.cli import commands
from simreg_drake.cli.commands import check_out_dir, config_from_args
from simreg_drake.cli.parser import build_parser
from simreg_drake.config import load_config_text
from simreg_drake.errors import ConfigError, SimregError
from simreg_drake.models.registry import MODELS
from tests.helpers.cli import ERROR_PREFIX, error_lines, main_exit_code

# Files the bad-input table refers to, written into the test's folder.
BAD_FILES = {
    "binary.yaml": b"\xff\xfe\x00steps: 1\n",
    "dup.yaml": b"steps: 1\nsteps: 2\n",
    "list.yaml": b"- 1\n- 2\n",
    "tab.yaml": b"\tsteps: 1\n",
    "poles_tiny.yaml": b"poles_x: [-1.0e-9, -2.0e-9, -3.0e-9]\n",
    "period.yaml": b"control_period_s: 1.0e-6\n",
    "nan.yaml": b"stride_m: .nan\n",
    "steps_float.yaml": b"steps: 1.5\n",
    "foot_int.yaml": b"first_swing_foot: 3\n",
    "reading.yaml": b"reading: sideways\n",
    "com3.yaml": b"initial_com_m: [0, 0, 0]\n",
    "poles2.yaml": b"poles_y: [-2.5, -25]\n",
    "stride_mm.yaml": b"stride_mm: 0.2\n",
    "kp.yaml": b"full_body:\n  kp_nm_per_radd: 100.0\n",
    "afile": b"not a folder\n",
}

# (id, argv, tokens of the error message: the field, option or file it names, and its range's numbers).
# Every case exits 2 without a traceback and writes nothing.
BAD_CLI_INPUTS = [
    ("walk_config_is_directory", ["walk", "--config", "adir"], ["adir"]),
    ("walk_config_not_utf8", ["walk", "--config", "binary.yaml"], ["binary.yaml"]),
    ("walk_config_duplicate_field", ["walk", "--config", "dup.yaml"], ["dup.yaml", "'steps'"]),
    ("walk_config_not_mapping", ["walk", "--config", "list.yaml"], ["list.yaml"]),
    ("walk_config_device", ["walk", "--config", os.devnull], [os.devnull]),
    ("walk_config_missing", ["walk", "--config", "nope.yaml"], ["nope.yaml"]),
    ("walk_config_tab", ["walk", "--config", "tab.yaml"], ["tab.yaml", "line 1"]),
    ("walk_config_unplaceable_poles", ["walk", "--config", "poles_tiny.yaml"], ["poles_x"]),
    ("walk_config_period_too_short", ["walk", "--config", "period.yaml"], ["control_period_s", "0.0001"]),
    ("walk_config_nan", ["walk", "--config", "nan.yaml"], ["stride_m", "nan"]),
    ("walk_config_float_steps", ["walk", "--config", "steps_float.yaml"], ["steps"]),
    ("walk_config_int_foot", ["walk", "--config", "foot_int.yaml"], ["first_swing_foot"]),
    ("walk_config_bad_reading", ["walk", "--config", "reading.yaml"], ["reading", "sideways"]),
    ("walk_config_com_3_values", ["walk", "--config", "com3.yaml"], ["initial_com_m", "2"]),
    ("walk_config_2_poles", ["walk", "--config", "poles2.yaml"], ["poles_y", "3"]),
    ("walk_config_mistyped_key", ["walk", "--config", "stride_mm.yaml"], ["stride_mm", "'stride_m'"]),
    ("walk_config_mistyped_nested_key", ["walk", "--config", "kp.yaml"], ["kp_nm_per_radd", "'kp_nm_per_rad'"]),
    ("walk_duration_too_long", ["walk", "--duration", "601"], ["--duration", "600"]),
    ("walk_duration_nan", ["walk", "--duration", "nan"], ["--duration"]),
    ("walk_duration_text", ["walk", "--duration", "abc"], ["--duration", "abc"]),
    ("walk_steps_float", ["walk", "--steps", "1.5"], ["--steps", "1.5"]),
    ("walk_steps_negative", ["walk", "--steps", "-3"], ["--steps", ">= 0"]),
    ("walk_stride_inf", ["walk", "--stride", "inf"], ["--stride", "inf"]),
    ("walk_stride_negative", ["walk", "--stride", "-1"], ["--stride", ">= 0"]),
    ("walk_mistyped_stride", ["walk", "--strid", "0.1"], ["--strid", "'--stride'"]),
    ("walk_abbreviated_duration", ["walk", "--dur", "1"], ["--dur"]),
    ("walk_reading_unknown", ["walk", "--reading", "x"], ["--reading", "'x'"]),
    ("walk_model_unknown", ["walk", "--model", "x"], ["--model", "'x'"]),
    ("walk_model_mistyped", ["walk", "--model", "mighty-dynamik"], ["--model", "'mighty-dynamic'"]),
    ("walk_out_is_file", ["walk", "--out", "afile"], ["--out", "afile"]),
    ("walk_out_under_file", ["walk", "--out", "afile/sub"], ["--out", "afile"]),
    ("walk_unknown_option", ["walk", "--bogus"], ["--bogus"]),
    ("walk_push_duration", ["walk", "--push", "1,2,3,-1"], ["--push DURATION", "0"]),
    ("walk_push_on_the_replay", ["walk", "--model", "mighty", "--push", "1,2,3,0.1"], ["--push", "mighty"]),
    ("walk_baseline_on_the_replay", ["walk", "--model", "mighty", "--controller", "zmp-preview"],
     ["--controller", "zmp-preview"]),
    ("walk_meshcat_on_the_pendulum", ["walk", "--meshcat"], ["--meshcat"]),
    ("walk_urdf_on_the_pendulum", ["walk", "--urdf", "x.urdf"], ["--urdf"]),
    ("walk_goal_and_command", ["walk", "--goal", "-0.5,0", "--command", "0,0.2,0,0"], ["--goal", "--command"]),
    ("walk_goal_out_of_range", ["walk", "--goal", "-200,0"], ["--goal", "X", "100"]),
    ("walk_command_twice_at_one_time", ["walk", "--command", "1,0,0,0", "--command", "1,0.1,0,0"],
     ["--command", "1"]),
    ("walk_interactive_without_meshcat", ["walk", "--interactive"], ["--interactive", "--meshcat"]),
    ("walk_stride_beyond_mightys_reach", ["walk", "--model", "mighty", "--stride", "0.3"], ["--stride", "0.1"]),
    ("config_unknown_option", ["config", "--x"], ["--x"]),
    ("config_extra_argument", ["config", "extra"], ["extra"]),
    ("config_unknown_model", ["config", "--model", "migthy"], ["--model", "'mighty'"]),
    ("bench_repeats_zero", ["bench", "--repeats", "0"], ["--repeats", "1", "100"]),
    ("bench_repeats_too_many", ["bench", "--repeats", "101"], ["--repeats", "100"]),
    ("bench_repeats_text", ["bench", "--repeats", "x"], ["--repeats"]),
    ("bench_unknown_option", ["bench", "--bogus"], ["--bogus"]),
    ("diagrams_out_is_file", ["diagrams", "--out", "afile"], ["--out", "afile"]),
    ("diagrams_unknown_option", ["diagrams", "--bogus"], ["--bogus"]),
    ("sweep_replay_model", ["push-sweep", "--model", "mighty"], ["--model", "mighty"]),
    ("sweep_jobs_zero", ["push-sweep", "--jobs", "0"], ["--jobs", "256"]),
    ("sweep_unknown_phase", ["push-sweep", "--phases", "mid,late,swing"], ["--phases", "swing"]),
    ("sweep_tolerance_zero", ["push-sweep", "--tolerance", "0"], ["--tolerance", "0"]),
    ("sweep_duration_too_long", ["push-sweep", "--duration", "700"], ["--duration", "600"]),
    ("sweep_mistyped_option", ["push-sweep", "--direction", "4"], ["--direction", "'--directions'"]),
    ("monte_carlo_trials_zero", ["monte-carlo", "--trials", "0"], ["--trials", "1"]),
    ("monte_carlo_mass_error", ["monte-carlo", "--mass-error", "2"], ["--mass-error", "1"]),
    ("monte_carlo_dask_and_jobs", ["monte-carlo", "--dask", "tcp://127.0.0.1:9", "--jobs", "2"], ["--jobs"]),
    ("monte_carlo_model_errors_on_the_full_body", ["monte-carlo", "--model", "mighty-dynamic", "--mass-error", "0.1"],
     ["--mass-error", "mighty-dynamic"]),
    ("no_command", [], ["command"]),
    ("unknown_command", ["fly"], ["'fly'"]),
]


def _bad_input_folder(path):
    for name, data in BAD_FILES.items():
        (path / name).write_bytes(data)
    (path / "adir").mkdir()
    return path


@pytest.mark.parametrize("case", BAD_CLI_INPUTS, ids=[c[0] for c in BAD_CLI_INPUTS])
def test_bad_input_every_command_exit_2(case, tmp_path, monkeypatch, capsys):
    """Each bad option, field or file: exit 2, one error line naming it, no traceback, nothing written."""
    name, argv, tokens = case
    monkeypatch.chdir(_bad_input_folder(tmp_path))
    if argv[:1] in (["walk"], ["push-sweep"], ["monte-carlo"]) and "--out" not in argv:
        argv = argv + ["--out", "o"]
    if argv[:1] == ["walk"] and "--duration" not in argv:
        argv = argv + ["--duration", "0.2"]
    code = main_exit_code(argv)
    err = capsys.readouterr().err
    assert code == 2, (code, err)
    lines = error_lines(err)
    assert len(lines) == 1, err
    for token in tokens:
        assert token in lines[0], (token, err)
    assert "Traceback" not in err
    assert not (tmp_path / "o").exists() and not (tmp_path / "out").exists()
    assert not (tmp_path / "afile").is_dir()


URDFS = {
    "broken.urdf": '<robot name="mighty"><link name="a"/>\n',
    "other.urdf": '<robot name="other"><link name="a"/></robot>\n',
    "nojoints.urdf": '<robot name="mighty"><link name="body"/></robot>\n',
}


@pytest.mark.parametrize("name, tokens", [
    ("missing.urdf", ["--urdf", "missing.urdf"]),
    ("broken.urdf", ["--urdf", "broken.urdf"]),
    ("other.urdf", ["--urdf", "'other'"]),
    ("nojoints.urdf", ["--urdf", "'left_shoulder_flexion'"]),
])
def test_bad_urdf_is_refused_naming_what_is_wrong(name, tokens, tmp_path, capsys):
    """A missing, broken or non-mighty --urdf exits 2 naming --urdf and the file or what it lacks."""
    for n, text in URDFS.items():
        (tmp_path / n).write_text(text)
    code = main_exit_code(["walk", "--model", "mighty-dynamic", "--urdf", tmp_path / name, "--out", tmp_path / "o",
                           "--duration", "0.1"])
    err = capsys.readouterr().err
    assert code == 2, err
    (line,) = error_lines(err)
    assert line.startswith(ERROR_PREFIX + "--urdf")
    for token in tokens:
        assert token in line, (token, err)
    assert "Traceback" not in err and not (tmp_path / "o").exists()


@pytest.mark.parametrize("model", list(MODELS))
def test_config_prints_the_models_preset(model, capsys):
    """`config --model M` prints M's preset as YAML that parses back to it (over that preset or not)."""
    assert main_exit_code(["config", "--model", model]) == 0
    text = capsys.readouterr().out
    preset = MODELS[model].preset()
    assert load_config_text(text, defaults=preset) == preset
    assert load_config_text(text) == preset


def test_config_stride_prints_that_strides_preset(capsys):
    """`config --model mighty-dynamic --stride 0.1 [--realistic]` prints what walk starts from; bad input: exit 2."""
    from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config
    assert main_exit_code(["config", "--model", "mighty-dynamic", "--stride", "0.1"]) == 0
    assert load_config_text(capsys.readouterr().out) == mighty_dynamic_walk_config(0.1)
    assert main_exit_code(["config", "--stride", "0.2"]) == 0
    assert load_config_text(capsys.readouterr().out) == MODELS["pendulum"].preset().with_overrides(stride_m=0.2)
    assert main_exit_code(["config", "--model", "mighty-dynamic", "--stride", "0.3"]) == 2
    assert "--stride" in capsys.readouterr().err
    from simreg_drake.config import realistic
    assert main_exit_code(["config", "--model", "mighty-dynamic", "--stride", "0.1", "--realistic"]) == 0
    assert load_config_text(capsys.readouterr().out) == realistic(mighty_dynamic_walk_config(0.1))
    assert main_exit_code(["config", "--realistic"]) == 2  # the pendulum has no realistic plant


def _args(*argv):
    return build_parser().parse_args(["walk", *map(str, argv)])


def test_config_from_args_starts_from_the_models_preset(tmp_path):
    """The run's configuration: the model's preset, the --config file over it, the options over the file."""
    spec = MODELS["mighty"]
    f = tmp_path / "c.yaml"
    f.write_text("steps: 2\nswing_height_m: 0.02\n")
    cfg = config_from_args(_args("--model", "mighty", "--config", f), spec)
    preset = spec.preset()
    assert (cfg.steps, cfg.swing_height_m) == (2, 0.02)
    assert (cfg.stride_m, cfg.com_height_m, cfg.sole_toe_m) == (preset.stride_m, preset.com_height_m,
                                                                preset.sole_toe_m)
    cfg = config_from_args(_args("--model", "mighty", "--config", f, "--steps", "5", "--stride", "0.08"), spec)
    assert (cfg.steps, cfg.stride_m, cfg.swing_height_m) == (5, 0.08, 0.02)
    assert config_from_args(_args(), MODELS["pendulum"]) == MODELS["pendulum"].preset()


def test_config_from_args_names_the_option_typed():
    """An out-of-range option is reported under the option's name (with its field's message)."""
    with pytest.raises(ConfigError, match=r"^--steps \(steps: "):
        config_from_args(_args("--steps", "-1"), MODELS["pendulum"])
    with pytest.raises(ConfigError, match="^--urdf"):
        config_from_args(_args("--urdf", "x.urdf"), MODELS["pendulum"])


def test_check_out_dir(tmp_path):
    """An output folder may exist or be created; a file, or a folder under a file, is refused naming the option."""
    check_out_dir(tmp_path)
    check_out_dir(tmp_path / "new" / "deeper")
    (tmp_path / "f").write_text("x")
    for bad in (tmp_path / "f", tmp_path / "f" / "sub"):
        with pytest.raises(SimregError, match="^--out") as e:
            check_out_dir(bad)
        assert str(tmp_path / "f") in str(e.value)
    with pytest.raises(SimregError, match="^--where"):
        check_out_dir(tmp_path / "f", option="--where")


def test_main_exit_codes(monkeypatch, capsys):
    """main: a SimregError exits 2 with the documented prefix; Ctrl-C 130; a closed stdout 1; success 0."""
    def raising(error):
        def command(args):
            raise error
        return command
    cases = ((SimregError("--thing: must be > 0, got -1"), 2), (KeyboardInterrupt(), 130))
    for error, code in cases:
        monkeypatch.setitem(commands.COMMANDS, "config", raising(error))
        monkeypatch.setitem(cli.COMMANDS, "config", raising(error))
        assert cli.main(["config"]) == code
    err = capsys.readouterr().err
    assert err.splitlines()[0] == ERROR_PREFIX + "--thing: must be > 0, got -1"


def test_main_stops_quietly_on_a_closed_stdout(monkeypatch):
    """A BrokenPipeError (stdout closed early, `config | head`) exits 1 after pointing stdout at /dev/null."""
    fd = sys.stdout.fileno()
    saved = os.dup(fd)
    try:
        def broken(args):
            raise BrokenPipeError
        monkeypatch.setitem(cli.COMMANDS, "config", broken)
        assert cli.main(["config"]) == 1
        assert os.path.samefile(f"/proc/self/fd/{fd}", os.devnull)
    finally:
        os.dup2(saved, fd)
        os.close(saved)


class _CommandableSpec:
    """A model spec like ``base`` whose runner records its keywords (and sets the goal as a model would)."""

    def __init__(self, base, takes_commands=True):
        self._base, self.takes_commands, self.calls = base, takes_commands, []

    def __getattr__(self, name):
        return getattr(self._base, name)

    def run(self, config, duration_s, **kwargs):
        from simreg_drake.core.command import WalkCommand
        self.calls.append(kwargs)
        result = self._base.run(config, duration_s, **{k: v for k, v in kwargs.items()
                                                       if k not in ("walk_command", "interactive")})
        command = kwargs.get("walk_command")
        if isinstance(command, WalkCommand):
            result.goal = command.goal_pose
        return result


def _walk_with(monkeypatch, spec, tmp_path, *argv):
    monkeypatch.setattr(commands, "model_spec", lambda name: spec)
    return main_exit_code(["walk", "--duration", "0.2", "--no-figures", "--out", tmp_path / "o", *argv])


def test_walk_passes_the_commands_to_the_runner_only_when_given(monkeypatch, tmp_path, capsys):
    """The paper's walk calls spec.run as before; --goal passes its WalkCommand, --command the sorted schedule."""
    import json
    import math

    from simreg_drake.core.command import TimedCommand, WalkCommand
    spec = _CommandableSpec(MODELS["pendulum"])
    assert _walk_with(monkeypatch, spec, tmp_path) == 0
    assert "walk_command" not in spec.calls[-1] and "interactive" not in spec.calls[-1]
    assert json.loads((tmp_path / "o" / "summary.json").read_text())["goal"] is None
    assert _walk_with(monkeypatch, spec, tmp_path, "--goal", "-0.5,0,90") == 0
    assert spec.calls[-1]["walk_command"] == WalkCommand.goal(-0.5, 0.0, math.radians(90.0))
    assert "interactive" not in spec.calls[-1]
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["goal"] == [-0.5, 0.0, 90.0] and summary["goal_position_error_m"] > 0.4
    assert _walk_with(monkeypatch, spec, tmp_path, "--command", "3,0,0,30", "--command", "0,0.2,0,0") == 0
    assert spec.calls[-1]["walk_command"] == (TimedCommand(0.0, WalkCommand.velocity(0.2, 0.0, 0.0)),
                                              TimedCommand(3.0, WalkCommand.velocity(0.0, 0.0, math.radians(30.0))))
    capsys.readouterr()


def test_walk_commands_need_a_model_that_takes_them(monkeypatch, tmp_path, capsys):
    """--goal / --command with a model whose spec has no takes_commands: exit 2 naming the option, nothing run."""
    spec = _CommandableSpec(MODELS["pendulum"], takes_commands=False)
    for argv, option in ((["--goal", "1,0"], "--goal"), (["--command", "0,0.2,0,0"], "--command")):
        assert _walk_with(monkeypatch, spec, tmp_path, *argv) == 2
        (line,) = error_lines(capsys.readouterr().err)
        assert line.startswith(ERROR_PREFIX + option) and "pendulum" in line
    assert spec.calls == [] and not (tmp_path / "o").exists()


def test_walk_command_keywords_of_interactive():
    """--interactive --meshcat adds interactive=True (alone or beside a goal); without --meshcat it is refused."""
    import argparse

    from simreg_drake.core.command import WalkCommand
    spec = _CommandableSpec(MODELS["mighty"])
    args = argparse.Namespace(goal=None, commands=None, interactive=True, meshcat=True)
    assert commands.walk_command_from_args(args, spec) == {"interactive": True}
    args.goal = WalkCommand.goal(1.0, 0.0)
    assert commands.walk_command_from_args(args, spec) == {"walk_command": args.goal, "interactive": True}
    args.meshcat = False
    with pytest.raises(SimregError, match="^--interactive: needs --meshcat"):
        commands.walk_command_from_args(args, spec)
    with pytest.raises(SimregError, match="^--interactive"):
        commands.walk_command_from_args(argparse.Namespace(goal=None, commands=None, interactive=True,
                                                           meshcat=True), _CommandableSpec(spec, False))
    plain = argparse.Namespace(goal=None, commands=None, interactive=False, meshcat=False)
    assert commands.walk_command_from_args(plain, _CommandableSpec(spec, False)) == {}
