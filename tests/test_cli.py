"""Tests of the command line `python -m simreg_drake` (exit codes, messages, config round trip)."""

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import pytest

from simreg_drake.config import WalkConfig, dump_config, load_config_text


def _run(args, cwd, timeout=120):
    return subprocess.run([sys.executable, "-m", "simreg_drake", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=timeout)


# Each bad input: (id, YAML config text or None, extra CLI args, substrings the message must contain).
# The substrings name the field or option and its accepted range.
BAD_INPUTS = [
    ("pole_nonnegative", "poles_x: [1.0, -6.0, -10.0]\n", [], ["poles_x", "negative"]),
    ("lambda_x_one", "lambda_x: 1.0\n", [], ["lambda_x", "> 1"]),
    ("lambda_y_half", "lambda_y: 0.5\n", [], ["lambda_y", "> 1"]),
    ("r_zero", "r: 0\n", [], ["r:", "(0, 1)"]),
    ("r_one", "r: 1.0\n", [], ["r:", "(0, 1)"]),
    ("sole_toe_zero", "sole_toe_m: 0\n", [], ["sole_toe_m", "> 0"]),
    ("sole_side_negative", "sole_side_m: -0.01\n", [], ["sole_side_m", "> 0"]),
    ("swing_height_negative", "swing_height_m: -0.01\n", [], ["swing_height_m", ">= 0"]),
    ("a_zero", "a_m2: 0\n", [], ["a_m2", "> 0"]),
    ("com_height_zero", "com_height_m: 0\n", [], ["com_height_m", "> 0"]),
    ("duration_zero", None, ["--duration", "0"], ["--duration", "> 0"]),
    ("duration_negative", None, ["--duration", "-1"], ["--duration", "> 0"]),
    ("steps_negative", None, ["--steps", "-1"], ["--steps", ">= 0"]),
    ("stride_negative", None, ["--stride", "-0.1"], ["--stride", ">= 0"]),
    ("missing_config", None, ["--config", "does_not_exist.yaml"], ["does_not_exist.yaml", "not found"]),
    ("malformed_yaml", "poles_x: [1\n", [], ["bad.yaml"]),
    ("unknown_key", "foo: 1\n", [], ["foo", "unknown"]),
    ("wrong_type", "steps: abc\n", [], ["steps", "integer"]),
    ("urdf_missing", "mighty_urdf: nope.urdf\n", [], ["mighty_urdf", "no such file"]),
]


@pytest.fixture(scope="module")
def bad_results(tmp_path_factory):
    """Runs every bad input once, a few subprocesses at a time (each fails before simulating)."""
    dirs = {case[0]: tmp_path_factory.mktemp(case[0]) for case in BAD_INPUTS}  # not thread-safe: make first

    def one(case):
        name, text, extra, _ = case
        d = dirs[name]
        args = ["walk"]
        if text is not None:
            (d / "bad.yaml").write_text(text)
            args += ["--config", "bad.yaml"]
        args += extra
        if "--duration" not in extra:
            args += ["--duration", "0.3"]
        args += ["--out", "out", "--no-figures"]
        return name, _run(args, d), d

    with ThreadPoolExecutor(max_workers=4) as pool:
        return {name: (proc, d) for name, proc, d in pool.map(one, BAD_INPUTS)}


@pytest.mark.parametrize("case", BAD_INPUTS, ids=[c[0] for c in BAD_INPUTS])
def test_bad_input_exit_2_with_message(case, bad_results):
    """A bad input exits with code 2, names the field/option and its range, and prints no traceback."""
    name, _, _, needles = case
    proc, d = bad_results[name]
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr
    assert "Traceback" not in proc.stdout
    for needle in needles:
        assert needle in proc.stderr, (needle, proc.stderr)
    assert not (d / "out").exists(), "a bad input must fail before writing results"


def test_config_prints_yaml_accepted_back_by_walk(tmp_path):
    """`config` prints YAML that `walk --config` accepts (exit 0) and that parses to the defaults."""
    proc = _run(["config"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    text = proc.stdout
    assert "poles_x" in text and "stride_m" in text
    assert load_config_text(text) == WalkConfig().validate()
    assert text == dump_config(WalkConfig())
    cfg_file = tmp_path / "defaults.yaml"
    cfg_file.write_text(text)
    out = tmp_path / "out"
    proc = _run(["walk", "--config", str(cfg_file), "--duration", "0.3", "--out", str(out), "--no-figures"],
                tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sim_time"] == pytest.approx(0.3, abs=1e-6)
    assert summary["fell"] is False
    assert (out / "events.csv").is_file() and (out / "trajectory.csv").is_file()
    assert not (out / "fig10.png").exists()
    assert json.loads(proc.stdout)["steps"] == summary["steps"]


# ----------------------------------------------------------------------------
# Bad input across every command, Ctrl-C during a walk.

import os  # noqa: E402
import select  # noqa: E402
import signal  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import simreg_drake  # noqa: E402
from simreg_drake.cli import main  # noqa: E402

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
    "afile": b"not a folder\n",
}

# (id, argv, substrings of the message).  Every case exits 2 without a traceback
# and writes nothing; the walk cases write to `o` (checked absent).
BAD_CLI_INPUTS = [
    ("walk_config_is_directory", ["walk", "--config", "adir"], ["adir", "directory"]),
    ("walk_config_not_utf8", ["walk", "--config", "binary.yaml"], ["binary.yaml", "UTF-8"]),
    ("walk_config_duplicate_field", ["walk", "--config", "dup.yaml"], ["steps", "twice"]),
    ("walk_config_not_mapping", ["walk", "--config", "list.yaml"], ["list.yaml", "mapping"]),
    ("walk_config_device", ["walk", "--config", os.devnull], [os.devnull, "not a regular file"]),
    ("walk_config_missing", ["walk", "--config", "nope.yaml"], ["nope.yaml", "not found"]),
    ("walk_config_tab", ["walk", "--config", "tab.yaml"], ["tab.yaml", "malformed YAML", "line 1"]),
    ("walk_config_unplaceable_poles", ["walk", "--config", "poles_tiny.yaml"], ["poles_x", "cannot be placed"]),
    ("walk_config_period_too_short", ["walk", "--config", "period.yaml"], ["control_period_s", "0.0001"]),
    ("walk_config_nan", ["walk", "--config", "nan.yaml"], ["stride_m", "nan"]),
    ("walk_config_float_steps", ["walk", "--config", "steps_float.yaml"], ["steps", "integer"]),
    ("walk_config_int_foot", ["walk", "--config", "foot_int.yaml"], ["first_swing_foot", "string"]),
    ("walk_config_bad_reading", ["walk", "--config", "reading.yaml"], ["reading", "sideways"]),
    ("walk_config_com_3_values", ["walk", "--config", "com3.yaml"], ["initial_com_m", "2 finite"]),
    ("walk_config_2_poles", ["walk", "--config", "poles2.yaml"], ["poles_y", "exactly 3"]),
    ("walk_duration_too_long", ["walk", "--duration", "601"], ["--duration", "600"]),
    ("walk_duration_nan", ["walk", "--duration", "nan"], ["--duration", "finite"]),
    ("walk_duration_text", ["walk", "--duration", "abc"], ["--duration", "number"]),
    ("walk_steps_float", ["walk", "--steps", "1.5"], ["--steps", "integer"]),
    ("walk_steps_negative", ["walk", "--steps", "-3"], ["--steps", ">= 0"]),
    ("walk_stride_inf", ["walk", "--stride", "inf"], ["--stride", "finite"]),
    ("walk_stride_negative", ["walk", "--stride", "-1"], ["--stride", ">= 0"]),
    ("walk_reading_unknown", ["walk", "--reading", "x"], ["--reading", "invalid choice"]),
    ("walk_model_unknown", ["walk", "--model", "x"], ["--model", "invalid choice"]),
    ("walk_out_is_file", ["walk", "--out", "afile"], ["--out", "afile", "is a file"]),
    ("walk_out_under_file", ["walk", "--out", "afile/sub"], ["--out", "afile is a file"]),
    ("walk_unknown_option", ["walk", "--bogus"], ["unrecognized arguments", "--bogus"]),
    ("config_unknown_option", ["config", "--x"], ["unrecognized arguments", "--x"]),
    ("config_extra_argument", ["config", "extra"], ["unrecognized arguments", "extra"]),
    ("bench_repeats_zero", ["bench", "--repeats", "0"], ["--repeats", "1 to 100"]),
    ("bench_repeats_too_many", ["bench", "--repeats", "101"], ["--repeats", "1 to 100"]),
    ("bench_repeats_text", ["bench", "--repeats", "x"], ["--repeats", "integer"]),
    ("bench_unknown_option", ["bench", "--bogus"], ["unrecognized arguments"]),
    ("diagrams_out_is_file", ["diagrams", "--out", "afile"], ["--out", "afile", "is a file"]),
    ("diagrams_unknown_option", ["diagrams", "--bogus"], ["unrecognized arguments"]),
    ("no_command", [], ["required", "command"]),
    ("unknown_command", ["fly"], ["invalid choice", "fly"]),
]


def _bad_input_folder(path):
    for name, data in BAD_FILES.items():
        (path / name).write_bytes(data)
    (path / "adir").mkdir()
    return path


@pytest.mark.parametrize("case", BAD_CLI_INPUTS, ids=[c[0] for c in BAD_CLI_INPUTS])
def test_bad_input_every_command_exit_2(case, tmp_path, monkeypatch, capsys):
    """Each bad option, field or file of walk / config / bench / diagrams: exit 2, a message naming it, no traceback."""
    name, argv, needles = case
    monkeypatch.chdir(_bad_input_folder(tmp_path))
    if argv[:1] == ["walk"] and "--out" not in argv:
        argv = argv + ["--out", "o", "--duration", "0.2"] if "--duration" not in argv else argv + ["--out", "o"]
    try:
        code = main(argv)
    except SystemExit as e:  # argparse's own errors
        code = e.code
    err = capsys.readouterr().err
    assert code == 2, (code, err)
    for needle in needles:
        assert needle in err, (needle, err)
    assert "Traceback" not in err
    assert not (tmp_path / "o").exists() and not (tmp_path / "out").exists()
    assert not (tmp_path / "afile").is_dir()


def _subprocess_env():
    """The package under test for the child too (not whichever copy is pip-installed)."""
    root = str(Path(simreg_drake.__file__).resolve().parents[1])
    return {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [root, os.environ.get("PYTHONPATH")]))}


def test_bad_input_exit_codes_end_to_end(tmp_path):
    """The real entry point, one bad input per command in parallel: exit 2 and no traceback."""
    _bad_input_folder(tmp_path)
    cases = [["walk", "--config", "adir", "--out", "o"], ["config", "--x"], ["bench", "--repeats", "0"],
             ["diagrams", "--out", "afile"]]

    def one(args):
        return subprocess.run([sys.executable, "-m", "simreg_drake", *args], cwd=tmp_path, capture_output=True,
                              text=True, timeout=120, env=_subprocess_env())
    with ThreadPoolExecutor(max_workers=4) as pool:
        procs = list(pool.map(one, cases))
    for args, proc in zip(cases, procs):
        assert proc.returncode == 2, (args, proc.returncode, proc.stderr)
        assert "error:" in proc.stderr and "Traceback" not in proc.stderr, (args, proc.stderr)
    assert not (tmp_path / "o").exists()


def test_ctrl_c_writes_partial_results_and_exits_130(tmp_path):
    """SIGINT during a long walk: exit 130, a clear message, and the files of what was simulated (partial)."""
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "simreg_drake", "walk", "--steps", "1000", "--duration", "600", "--out", str(out)],
        cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_subprocess_env(),
        # A child started with SIGINT ignored (a background CI job) would not raise KeyboardInterrupt.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        deadline, started, err_head = time.monotonic() + 120, False, ""
        while not started and time.monotonic() < deadline:
            ready, _, _ = select.select([proc.stderr], [], [], 1.0)
            if ready:
                line = proc.stderr.readline()
                err_head += line
                started = "simulating" in line or not line
        assert started and "simulating" in err_head, err_head
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        stdout, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    err = err_head + err
    assert proc.returncode == 130, (proc.returncode, err)
    assert "interrupted" in err and "partial" in err and "Traceback" not in err, err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["partial"] is True and summary["fell"] is False
    assert 0.1 < summary["sim_time"] < 600
    assert json.loads(stdout)["partial"] is True
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert len(rows) > 100
    assert float(rows[-1].split(",")[0]) == pytest.approx(summary["sim_time"], abs=0.01)
    assert (out / "events.csv").read_text().startswith("t,event,foot,x,y")
    for name in ("fig10.png", "fig11.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not [p for p in out.iterdir() if p.name.startswith(".")], "a temporary file was left"
