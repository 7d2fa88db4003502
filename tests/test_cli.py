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
