"""`simreg-drake walk --model mighty`: the replay's files and its refusal of unreachable strides."""

import json
import subprocess
import sys


def _run(*args, cwd):
    return subprocess.run([sys.executable, "-m", "simreg_drake", *args], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def test_mighty_walk_writes_recording_and_ik_figures(tmp_path):
    """--model mighty writes recording.html and the IK's error and joint-margin figures in summary.json."""
    r = _run("walk", "--model", "mighty", "--duration", "1.0", "--no-figures", "--out", str(tmp_path / "o"),
             cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "o"
    html = (out / "recording.html").read_text()
    assert "<html" in html.lower()
    summary = json.loads((out / "summary.json").read_text())
    for key in ("ik_max_com_error_m", "ik_max_foot_error_m", "ik_min_joint_limit_margin_rad"):
        assert key in summary
    assert summary["ik_max_com_error_m"] < 1e-3
    assert summary["ik_max_foot_error_m"] < 1e-3
    assert (out / "events.csv").read_text().startswith("t,event,foot,x,y")


def test_unreachable_stride_is_refused_naming_the_limit(tmp_path):
    """A stride beyond mighty's reach exits 2 with the limit in metres and no traceback."""
    r = _run("walk", "--model", "mighty", "--stride", "0.3", "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 2
    assert "--stride" in r.stderr and "at most" in r.stderr and " m " in r.stderr
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "o").exists()


def test_meshcat_needs_the_mighty_model(tmp_path):
    """--meshcat with the pendulum model is refused (there is nothing to draw but markers)."""
    r = _run("walk", "--meshcat", "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 2 and "--meshcat" in r.stderr and "Traceback" not in r.stderr
