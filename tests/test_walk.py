"""End-to-end tests of the pendulum walk (section IV of the paper) and its output files."""

import csv
import json

import numpy as np
import pytest

from simreg_drake import gait_state as gs
from simreg_drake.config import WalkConfig
from simreg_drake.walk import run_walk, write_outputs
from simreg_drake.zmp_saturator import support_region
from simreg_drake.kernels import point_in_polygon

REQUIRED_TRAJECTORY_COLUMNS = (
    "t,ref_x,ref_y,com_x,com_y,comdot_x,comdot_y,zmp_sim_x,zmp_sim_y,zmp_des_x,zmp_des_y,"
    "left_target_x,left_target_y,right_target_x,right_target_y,left_x,left_y,left_z,right_x,right_y,"
    "right_z,support").split(",")


@pytest.fixture(scope="module")
def default_walk():
    return run_walk(WalkConfig().validate(), 5.0)


def _events(result, kind):
    return [e for e in result.events if e["event"] == kind]


def _strides(result):
    """Each landed x minus the other foot's standing x at that touchdown."""
    stand = {"left": 0.0, "right": 0.0}
    strides = []
    for e in result.events:
        if e["event"] != "touchdown":
            continue
        other = "right" if e["foot"] == "left" else "left"
        strides.append(e["x"] - stand[other])
        stand[e["foot"]] = e["x"]
    return strides


def _max_lateral_drift(result):
    y0 = np.array([result.config.foot_y_m, -result.config.foot_y_m])
    return float(np.max(np.abs(result.foot_positions[:, [1, 4]] - y0)))


def test_default_walk_first_events_match_paper(default_walk):
    """First lift-off at 0.15 +- 0.05 s and first touchdown at 0.5 +- 0.1 s (Fig. 10)."""
    lift, touch = _events(default_walk, "liftoff"), _events(default_walk, "touchdown")
    assert lift and touch
    assert lift[0]["t"] == pytest.approx(0.15, abs=0.05)
    assert touch[0]["t"] == pytest.approx(0.5, abs=0.1)
    assert lift[0]["foot"] == "right" and touch[0]["foot"] == "right"


def test_default_walk_six_touchdowns_with_strides(default_walk):
    """Exactly six touchdowns, alternating feet, each stride 0.3 +- 0.05 m."""
    touch = _events(default_walk, "touchdown")
    assert len(touch) == 6
    assert [e["foot"] for e in touch] == ["right", "left"] * 3
    strides = _strides(default_walk)
    assert np.all(np.abs(np.array(strides) - 0.3) <= 0.05), strides
    # Same foot's successive footprints are two strides apart.
    for foot in ("left", "right"):
        xs = [0.0] + [e["x"] for e in touch if e["foot"] == foot]
        assert np.all(np.abs(np.diff(xs)[1:] / 2 - 0.3) <= 0.05), xs
    assert default_walk.summary()["steps"] == 6


def test_default_walk_no_sideward_step(default_walk):
    """Each foot's y stays within 0.01 m of its start at every sample and at every event."""
    assert _max_lateral_drift(default_walk) <= 0.01
    y0 = {"left": default_walk.config.foot_y_m, "right": -default_walk.config.foot_y_m}
    for e in default_walk.events:
        assert abs(e["y"] - y0[e["foot"]]) <= 0.01


def test_default_walk_stops_inside_final_support(default_walk):
    """At t = 5 s the COM is at rest (< 0.01 m/s) between the two feet."""
    r = default_walk
    assert r.sim_time == pytest.approx(5.0, abs=1e-9)
    assert not r.fell
    com, v = r.com_state[-1, 0:2], r.com_state[-1, 2:4]
    assert np.hypot(*v) < 0.01
    sup = r.support[-1]
    assert sup[4] > 0.5 and sup[5] > 0.5  # double support at the end
    lx, ly, rx, ry = sup[0:4]
    assert min(lx, rx) <= com[0] <= max(lx, rx)
    assert min(ly, ry) <= com[1] <= max(ly, ry)
    cfg = r.config
    assert point_in_polygon(support_region(sup, cfg.sole_toe_m, cfg.sole_heel_m, cfg.sole_side_m), com)


def test_default_walk_desired_zmp_inside_support(default_walk):
    """The desired ZMP never leaves the grounded soles' hull (< 1e-9 m) and the walk does not fall."""
    assert not default_walk.fell
    assert default_walk.max_zmp_outside_support() < 1e-9
    assert default_walk.summary()["fell"] is False


def test_default_walk_logs_consistent(default_walk):
    """Logs are sampled every control tick and the gait-state log ends with six steps done."""
    r = default_walk
    dt = np.diff(r.t)
    assert np.all(dt > 0) and np.max(dt) <= r.config.control_period_s + 1e-9
    assert int(round(r.gait_state[-1, gs.STEPS_DONE])) == 6
    assert len(r.t) == len(r.com_state) == len(r.desired_zmp) == len(r.support)


def _check_walk(result, steps):
    assert not result.fell
    assert result.summary()["steps"] == steps
    assert len(_events(result, "touchdown")) == steps
    assert np.hypot(*result.com_state[-1, 2:4]) < 0.01
    assert result.max_zmp_outside_support() < 1e-9


@pytest.mark.parametrize("stride", [0.1, 0.15, 0.2, 0.25, 0.3])
def test_strides_walk_six_steps_and_stop(stride):
    """Every stride 0.1-0.3 m walks the six commanded steps, stops and keeps the ZMP inside."""
    r = run_walk(WalkConfig(stride_m=stride, steps=6).validate(), 8.0)
    _check_walk(r, 6)
    strides = _strides(r)
    assert np.all(np.abs(np.array(strides) - stride) <= 0.05), strides
    assert _max_lateral_drift(r) <= 0.01


@pytest.mark.parametrize("steps", [1, 3, 10])
def test_step_counts_walk_and_stop(steps):
    """At stride 0.3 m the walk takes 1, 3 or 10 steps as commanded, then stops."""
    r = run_walk(WalkConfig(stride_m=0.3, steps=steps).validate(), 8.0)
    _check_walk(r, steps)
    assert _max_lateral_drift(r) <= 0.01


def test_literal_reading_first_step_then_fails():
    """Literal reading: the first step matches the paper, but six 0.3 m steps end in a fall or a sideward step."""
    r = run_walk(WalkConfig(reading="literal", stride_m=0.3).validate(), 5.0)
    lift, touch = _events(r, "liftoff"), _events(r, "touchdown")
    assert lift[0]["t"] == pytest.approx(0.15, abs=0.05)
    assert touch[0]["t"] == pytest.approx(0.5, abs=0.1)
    completed = r.summary()["steps"] == 6 and not r.fell and _max_lateral_drift(r) <= 0.01
    assert not completed
    assert r.fell or _max_lateral_drift(r) > 0.01


def test_write_outputs_files(default_walk, tmp_path):
    """write_outputs writes events.csv, trajectory.csv, summary.json, fig10.png and fig11.png in their formats."""
    summary = write_outputs(default_walk, tmp_path, figures=True)

    with open(tmp_path / "events.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ["t", "event", "foot", "x", "y", "fx", "fy", "duration"]  # push columns empty here
    body = rows[1:]
    assert body
    assert {r[1] for r in body} == {"liftoff", "touchdown"}
    assert {r[2] for r in body} <= {"left", "right"}
    assert sum(r[1] == "touchdown" for r in body) == 6
    ts = [float(r[0]) for r in body]
    assert ts == sorted(ts)

    with open(tmp_path / "trajectory.csv", newline="") as f:
        reader = csv.DictReader(f)
        header = reader.fieldnames
        traj = list(reader)
    assert set(REQUIRED_TRAJECTORY_COLUMNS) <= set(header)
    assert len(traj) > 100
    t = np.array([float(r["t"]) for r in traj])
    assert np.all(np.diff(t) > 0) and np.max(np.diff(t)) <= 0.005 + 1e-9
    assert t[-1] == pytest.approx(5.0, abs=0.005)
    assert {r["support"] for r in traj} <= {"double", "left", "right"}
    assert {r["support"] for r in traj} == {"double", "left", "right"}
    for r in traj[:: max(1, len(traj) // 50)]:
        for c in REQUIRED_TRAJECTORY_COLUMNS:
            if c != "support":
                float(r[c])

    data = json.loads((tmp_path / "summary.json").read_text())
    for key in ("steps", "fell", "final_com_speed", "max_zmp_outside_support", "sim_time", "wall_time"):
        assert key in data, key
    assert data["steps"] == 6 and data["fell"] is False
    assert data["max_zmp_outside_support"] < 1e-9
    assert data["final_com_speed"] < 0.01
    assert data["sim_time"] == pytest.approx(5.0, abs=1e-6)
    assert summary["steps"] == data["steps"]

    for name in ("fig10.png", "fig11.png"):
        png = (tmp_path / name).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n", name
        assert len(png) > 1000


def test_tiny_stride_does_not_leave_robot_on_one_foot():
    """Stride 0.03 m (ref inside the pivot sole): no step is taken, so no foot should lift and stay lifted."""
    r = run_walk(WalkConfig(stride_m=0.03).validate(), 2.0)
    assert not r.fell
    assert r.summary()["steps"] == 0  # README: "With a stride of 0.03 m no step happens"
    # A lift-off that is never followed by a touchdown leaves the robot in single support for good.
    assert _events(r, "liftoff") == [], r.events
    assert r.support_labels()[-1] == "double"
