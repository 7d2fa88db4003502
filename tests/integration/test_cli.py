"""`python -m simreg_drake` end to end, as subprocesses: exit codes, the files written, and the error lines."""

import csv
import json
import math
import select
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

from simreg_drake.config import WalkConfig, dump_config, load_config_text
from simreg_drake.models.registry import MODELS
from tests.helpers.cli import error_lines, run_cli, subprocess_env
from tests.helpers.meshcat import animation_clips

# Each bad input: (id, YAML config text or None, extra CLI args, tokens of its error line: the field or option
# it names and its accepted range's numbers).  Each fails before simulating, writing nothing.  (Every other
# bad input is checked in process, through simreg_drake.cli.main: tests/unit/cli/test_commands.py.)
BAD_INPUTS = [
    ("pole_nonnegative", "poles_x: [1.0, -6.0, -10.0]\n", [], ["poles_x"]),
    ("lambda_x_one", "lambda_x: 1.0\n", [], ["lambda_x", "1"]),
    ("lambda_y_half", "lambda_y: 0.5\n", [], ["lambda_y", "1"]),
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
    ("missing_config", None, ["--config", "does_not_exist.yaml"], ["does_not_exist.yaml"]),
    ("malformed_yaml", "poles_x: [1\n", [], ["bad.yaml"]),
    ("unknown_key", "foo: 1\n", [], ["'foo'"]),
    ("mistyped_key", "stride_mm: 0.2\n", [], ["'stride_m'"]),
    ("wrong_type", "steps: abc\n", [], ["steps"]),
    ("urdf_missing", "mighty_urdf: nope.urdf\n", [], ["mighty_urdf", "nope.urdf"]),
    ("mistyped_option", None, ["--strid", "0.1"], ["--strid", "'--stride'"]),
    ("baseline_on_the_replay", None, ["--model", "mighty", "--controller", "zmp-preview"], ["--controller"]),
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
        return name, run_cli(args, d, timeout=120), d

    with ThreadPoolExecutor(max_workers=4) as pool:
        return {name: (proc, d) for name, proc, d in pool.map(one, BAD_INPUTS)}


@pytest.mark.slow  # the fixture runs 22 subprocesses, 4 at a time
@pytest.mark.parametrize("case", BAD_INPUTS, ids=[c[0] for c in BAD_INPUTS])
def test_bad_input_exit_2_naming_the_field(case, bad_results):
    """A bad input exits 2 with one error line naming the field/option (and its range), no traceback, no output."""
    name, _, _, tokens = case
    proc, d = bad_results[name]
    assert proc.returncode == 2, (proc.returncode, proc.stderr)
    assert "Traceback" not in proc.stderr + proc.stdout
    (line,) = error_lines(proc.stderr)
    for token in tokens:
        assert token in line, (token, proc.stderr)
    assert not (d / "out").exists(), "a bad input must fail before writing results"


def test_bad_input_exit_codes_of_every_command(tmp_path):
    """The real entry point, one bad input per command in parallel: exit 2, an error line, no traceback."""
    (tmp_path / "adir").mkdir()
    (tmp_path / "afile").write_text("x")
    cases = [["walk", "--config", "adir", "--out", "o"], ["config", "--x"], ["bench", "--repeats", "0"],
             ["diagrams", "--out", "afile"], ["push-sweep", "--jobs", "0", "--out", "o"],
             ["monte-carlo", "--trials", "0", "--out", "o"]]
    with ThreadPoolExecutor(max_workers=3) as pool:
        procs = list(pool.map(lambda args: run_cli(args, tmp_path, timeout=120), cases))
    for args, proc in zip(cases, procs):
        assert proc.returncode == 2, (args, proc.returncode, proc.stderr)
        assert len(error_lines(proc.stderr)) == 1 and "Traceback" not in proc.stderr, (args, proc.stderr)
    assert not (tmp_path / "o").exists()


def test_config_prints_yaml_accepted_back_by_walk(tmp_path):
    """`config`'s YAML parses to the defaults and `walk --config` takes it; --no-figures writes 3 files."""
    proc = run_cli(["config"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    text = proc.stdout
    assert load_config_text(text) == WalkConfig().validate() and text == dump_config(WalkConfig())
    cfg_file = tmp_path / "defaults.yaml"
    cfg_file.write_text(text)
    out = tmp_path / "out"
    proc = run_cli(["walk", "--config", cfg_file, "--duration", "0.3", "--out", out, "--no-figures"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr and error_lines(proc.stderr) == []
    summary = json.loads((out / "summary.json").read_text())
    assert summary["sim_time"] == pytest.approx(0.3, abs=1e-6) and summary["fell"] is False
    assert sorted(p.name for p in out.iterdir()) == ["events.csv", "summary.json", "trajectory.csv"]
    assert json.loads(proc.stdout) == summary


def test_config_of_each_robot_model_parses_back_to_its_preset(tmp_path):
    """`config --model mighty|mighty-dynamic` prints that model's preset (parsed back over the preset, and alone)."""
    models = ["mighty", "mighty-dynamic"]
    with ThreadPoolExecutor(max_workers=2) as pool:
        procs = list(pool.map(lambda m: run_cli(["config", "--model", m], tmp_path), models))
    for model, proc in zip(models, procs):
        assert proc.returncode == 0, proc.stderr
        preset = MODELS[model].preset()
        assert load_config_text(proc.stdout, defaults=preset) == preset
        assert load_config_text(proc.stdout) == preset
        assert proc.stdout != dump_config(WalkConfig())


def test_walk_with_the_baseline_writes_figures_and_pushes(tmp_path):
    """`walk --controller zmp-preview --push` runs the baseline pushed: the push row, the summary, the two figures."""
    proc = run_cli(["walk", "--controller", "zmp-preview", "--duration", "1.2", "--push", "0.8,-15,0,0.1", "--out",
                    "o"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "o"
    with open(out / "events.csv", newline="") as f:
        pushes = [r for r in csv.DictReader(f) if r["event"] == "push"]
    assert [(r["t"], r["fx"], r["fy"], r["duration"]) for r in pushes] == [("0.8000", "-15.000000", "0.000000",
                                                                            "0.100000")]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["pushes"] == [[0.8, -15.0, 0.0, 0.1]] and summary["controller"] == "zmp-preview"
    assert summary["fell"] is False
    for name in ("fig10.png", "fig11.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and (out / name).stat().st_size > 10000
    assert not (out / "recording.html").exists()


def test_a_fall_exits_1_with_its_reason_and_time(tmp_path):
    """A fall exits 1: summary fell with reason and time, one stderr line `simreg-drake: fell at t = `."""
    proc = run_cli(["walk", "--duration", "2", "--push", "0.3,500,0,0.1", "--no-figures", "--out", "o"], tmp_path)
    assert proc.returncode == 1, proc.stderr
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert summary["fell"] is True and summary["fall_reason"] and 0.3 < summary["fall_time_s"] < 1.0
    assert summary["sim_time"] < 2.0
    fell = [line for line in proc.stderr.splitlines() if line.startswith("simreg-drake: fell at t = ")]
    assert len(fell) == 1 and f"{summary['fall_time_s']:.3f}" in fell[0]
    assert "Traceback" not in proc.stderr and error_lines(proc.stderr) == []


def test_mighty_walk_from_a_config_file_records_without_a_url(tmp_path):
    """--model mighty --config: preset for left-out fields, recording and figures written, no URL shown."""
    (tmp_path / "c.yaml").write_text("steps: 1\n")
    proc = run_cli(["walk", "--model", "mighty", "--config", "c.yaml", "--duration", "1.0", "--out", "o"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "http://" not in proc.stderr and "https://" not in proc.stderr
    out = tmp_path / "o"
    summary = json.loads((out / "summary.json").read_text())
    preset = MODELS["mighty"].preset()
    assert (summary["steps_commanded"], summary["stride_m"]) == (1, preset.stride_m)
    for key in ("ik_max_com_error_m", "ik_max_foot_error_m", "ik_min_joint_limit_margin_rad"):
        assert key in summary
    assert summary["ik_max_com_error_m"] < 1e-3 and summary["ik_max_foot_error_m"] < 1e-3
    assert "<html" in (out / "recording.html").read_text().lower()
    assert any(p.startswith("/drake/visualizer/mighty/") for p in animation_clips((out / "recording.html").read_text()))
    for name in ("fig10.png", "fig11.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (out / "events.csv").read_text().startswith("t,event,foot,x,y")


def test_no_figures_writes_neither_figures_nor_recording(tmp_path):
    """--model mighty --no-figures writes the three result files only (no fig*.png, no recording.html)."""
    proc = run_cli(["walk", "--model", "mighty", "--no-figures", "--duration", "0.3", "--out", "o"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["events.csv", "summary.json", "trajectory.csv"]


def test_mighty_dynamic_walk_with_the_baseline_writes_measured_columns_and_contact_forces(tmp_path):
    """mighty-dynamic takes the baseline and a push: measured columns, recorded contact forces, the push's arrow."""
    proc = run_cli(["walk", "--model", "mighty-dynamic", "--controller", "zmp-preview", "--steps", "0", "--duration",
                    "0.3", "--push", "0.05,0.5,0,0.05", "--out", "f"], tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = tmp_path / "f"
    with open(out / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 301
    for col in ("zmp_meas_x", "zmp_meas_y", "com_z", "pelvis_z"):
        assert col in rows[0]
    last = rows[-1]
    assert abs(float(last["zmp_meas_x"]) - float(last["zmp_des_x"])) < 0.01  # standing on both soles
    assert float(last["com_z"]) == pytest.approx(0.26, abs=0.005)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"] == "mighty-dynamic" and summary["controller"] == "zmp-preview" and not summary["fell"]
    for key in ("zmp_error_rms_m", "zmp_error_max_m", "com_tracking_error_rms_m", "max_torque_fraction",
                "real_time_factor"):
        assert math.isfinite(summary[key]), key
    assert 0.0 < summary["max_torque_fraction"] < 1.0
    clips = animation_clips((out / "recording.html").read_text())
    assert any(p.startswith("/drake/contact_forces/") for p in clips)  # contact force arrows recorded
    shown = [k["value"] for k in clips["/drake/markers/push"][".visible"]]
    assert True in shown and shown[-1] is False
    assert ",push,," in (out / "events.csv").read_text() and summary["pushes"] == [[0.05, 0.5, 0.0, 0.05]]
    assert (out / "fig10.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _interrupted_walk(out, cwd, delay_s):
    """Starts a long walk, sends SIGINT ``delay_s`` after its first progress line; (returncode, stdout, stderr)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "simreg_drake", "walk", "--steps", "1000", "--duration", "600", "--out", str(out)],
        cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=subprocess_env(),
        # A child started with SIGINT ignored (a background CI job) would not raise KeyboardInterrupt.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        ready, _, _ = select.select([proc.stderr], [], [], 120.0)
        assert ready, "the walk printed nothing in 120 s"
        err_head = proc.stderr.readline()
        time.sleep(delay_s)
        proc.send_signal(signal.SIGINT)
        stdout, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
    return proc.returncode, stdout, err_head + err


def test_ctrl_c_writes_partial_results_and_exits_130(tmp_path):
    """SIGINT during a long walk: exit 130 and the files of what was simulated, marked partial."""
    # A SIGINT that lands before the first sample (the diagram still being built on a loaded machine) exits 130
    # with nothing to write: then the walk is interrupted again, later.
    for attempt, delay_s in enumerate((1.0, 4.0, 10.0)):
        out = tmp_path / f"out{attempt}"
        code, stdout, err = _interrupted_walk(out, tmp_path, delay_s)
        assert code == 130, (code, err)
        assert "Traceback" not in err, err
        if (out / "summary.json").exists():
            break
        assert not out.exists() or not any(out.iterdir()), "an interrupt before any sample writes nothing"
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


def test_monte_carlo_writes_trials_and_summary(tmp_path):
    """`monte-carlo --trials 2` writes trials.csv (a row per trial and controller) and summary.json (exit 0)."""
    r = run_cli(["monte-carlo", "--trials", "2", "--seed", "5", "--duration", "5", "--out", "mc"], tmp_path,
                timeout=600)
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "mc" / "trials.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 4 and {row["controller"] for row in rows} == {"simreg", "zmp-preview"}
    assert {row["trial"] for row in rows} == {"0", "1"}
    summary = json.loads((tmp_path / "mc" / "summary.json").read_text())
    assert set(summary["controllers"]) == {"simreg", "zmp-preview"}
    assert summary["controllers"]["simreg"]["trials"] == 2 and summary["settings"]["seed"] == 5
    assert summary["model"] == "pendulum" and summary["jobs"] == 1
    assert json.loads(r.stdout) == summary


@pytest.mark.slow
def test_push_sweep_writes_the_frontier(tmp_path):
    """`push-sweep` (one cell, no bisection round) writes frontier.csv, frontier.png and summary.json (exit 0)."""
    r = run_cli(["push-sweep", "--controller", "simreg", "--directions", "1", "--phases", "mid", "--max-impulse",
                 "0.5", "--tolerance", "1", "--duration", "5", "--out", "ps"], tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "ps" / "frontier.csv", newline="") as f:
        (row,) = list(csv.DictReader(f))
    assert (row["controller"], row["direction_deg"], row["phase"]) == ("simreg", "0", "mid")
    assert float(row["max_impulse_ns"]) == 0.5 and row["at_bound"] == "1"  # 0.5 N s forward is survived
    assert (tmp_path / "ps" / "frontier.png").read_bytes()[:4] == b"\x89PNG"
    summary = json.loads((tmp_path / "ps" / "summary.json").read_text())
    assert summary["model"] == "pendulum" and summary["controllers"] == ["simreg"] and summary["ratios"] == []
    assert summary["no_step_limit_forward_mps"] == pytest.approx(WalkConfig().omega * WalkConfig().sole_toe_m)
