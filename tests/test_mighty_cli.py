"""`simreg-drake walk --model mighty`: the replay's files and its refusal of unreachable strides."""

import json
import subprocess
import sys

import pytest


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


def test_mighty_dynamic_walk_writes_measured_columns_and_contact_forces(tmp_path):
    """--model mighty-dynamic writes the measured ZMP / heights columns, the physics figures, contact arrows, pushes."""
    import csv
    import math

    from simreg_drake.markers import static_html_commands
    r = _run("walk", "--model", "mighty-dynamic", "--steps", "0", "--duration", "0.3", "--no-figures",
             "--push", "0.05,0.5,0,0.05", "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "o"
    with open(out / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 301
    for col in ("zmp_meas_x", "zmp_meas_y", "com_z", "pelvis_z"):
        assert col in rows[0]
    last = rows[-1]
    assert abs(float(last["zmp_meas_x"]) - float(last["zmp_des_x"])) < 0.01  # standing on both soles
    assert float(last["com_z"]) == pytest.approx(0.26, abs=0.005)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["model"] == "mighty-dynamic" and not summary["fell"]
    for key in ("zmp_error_rms_m", "zmp_error_max_m", "com_tracking_error_rms_m", "max_torque_fraction",
                "real_time_factor"):
        assert math.isfinite(summary[key]), key
    assert 0.0 < summary["max_torque_fraction"] < 1.0
    animated = {a["path"] for c in static_html_commands((out / "recording.html").read_text())
                if c.get("type") == "set_animation" for a in c["animations"]}
    assert any(p.startswith("/drake/contact_forces/") for p in animated)  # contact force arrows recorded
    clips = {a["path"]: {t["name"]: t["keys"] for t in a["clip"]["tracks"]}
             for c in static_html_commands((out / "recording.html").read_text())
             if c.get("type") == "set_animation" for a in c["animations"]}
    shown = [k["value"] for k in clips["/drake/markers/push"][".visible"]]
    assert True in shown and shown[-1] is False  # the push's arrow, shown during the push only
    assert ",push,," in (out / "events.csv").read_text() and summary["pushes"] == [[0.05, 0.5, 0.0, 0.05]]


URDFS = {
    "missing.urdf": None,
    "broken.urdf": '<robot name="mighty"><link name="a"/>\n',
    "other.urdf": '<robot name="other"><link name="a"/></robot>\n',
    "nojoints.urdf": '<robot name="mighty"><link name="body"/></robot>\n',
}


@pytest.mark.parametrize("name, words", [
    ("missing.urdf", ["--urdf", "no such file"]),
    ("broken.urdf", ["--urdf", "does not parse"]),
    ("other.urdf", ["--urdf", "not mighty", "'other'"]),
    ("nojoints.urdf", ["--urdf", "not mighty", "no joint"]),
])
def test_bad_urdf_is_refused_naming_what_is_wrong(name, words, tmp_path, capsys):
    """--urdf that does not exist, does not parse or is not mighty: exit 2, the reason, no traceback, no output."""
    from simreg_drake.cli import main
    for n, text in URDFS.items():
        if text is not None:
            (tmp_path / n).write_text(text)
    code = main(["walk", "--model", "mighty-dynamic", "--urdf", str(tmp_path / name), "--out",
                 str(tmp_path / "o"), "--duration", "0.1"])
    err = capsys.readouterr().err
    assert code == 2, err
    for w in words:
        assert w in err, (w, err)
    assert "Traceback" not in err and not (tmp_path / "o").exists()


def test_urdf_needs_a_mighty_model(tmp_path, capsys):
    """--urdf with the pendulum is refused: the pendulum has no URDF."""
    from simreg_drake.cli import main
    assert main(["walk", "--urdf", "x.urdf", "--out", str(tmp_path / "o")]) == 2
    assert "--urdf" in capsys.readouterr().err


def test_a_copy_of_the_bundled_urdf_gives_the_same_standing_pose(tmp_path):
    """mighty_urdf pointing at a copy of models/mighty.urdf loads the same robot (IK standing pose equal)."""
    import shutil

    import numpy as np

    from simreg_drake import mighty
    from simreg_drake.config import mighty_walk_config
    from simreg_drake.ik_observer import IkObserver
    copy = tmp_path / "mighty_copy.urdf"
    shutil.copy(mighty.MODELS_DIR / "mighty.urdf", copy)
    cfg = mighty_walk_config()
    ours = IkObserver(cfg.with_overrides(mighty_urdf=str(copy))).initial_positions()
    np.testing.assert_allclose(ours, IkObserver(cfg).initial_positions(), atol=1e-9)
