"""simreg_drake.sim.outputs: events.csv, trajectory.csv, summary.json, written atomically."""

import csv
import json
import os

import numpy as np
import pytest

from simreg_drake.core.push import Push
from simreg_drake.models.pendulum import run_walk
from simreg_drake.sim import outputs
from simreg_drake.core.command import WalkCommand
from simreg_drake.sim.outputs import (EVENT_COLUMNS, TRAJECTORY_COLUMNS, WALK_ANYWHERE_COLUMNS, atomic_write,
                                      file_mode, write_events_csv, write_outputs, write_trajectory_csv)
from simreg_drake.sim.results import FullBodyResult, WalkResult


@pytest.fixture(scope="module")
def short_walk(default_config):
    return run_walk(default_config, 0.3)


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_write_outputs_writes_the_three_files(default_walk, tmp_path):
    """write_outputs writes events.csv, trajectory.csv and summary.json (no figures) in their formats."""
    summary = write_outputs(default_walk, tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["events.csv", "summary.json", "trajectory.csv"]

    with open(tmp_path / "events.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == EVENT_COLUMNS == ("t", "event", "foot", "x", "y", "fx", "fy", "duration", "yaw")
    body = rows[1:]
    assert {r[1] for r in body} == {"liftoff", "touchdown"} and {r[2] for r in body} <= {"left", "right"}
    assert sum(r[1] == "touchdown" for r in body) == 6
    assert all(r[5:8] == ["", "", ""] for r in body)  # no push: its columns are empty
    assert all(r[8] == "0.000000" for r in body)  # the straight walk: soles at yaw 0
    ts = [float(r[0]) for r in body]
    assert ts == sorted(ts) and ts[0] == pytest.approx(default_walk.events[0]["t"], abs=1e-4)

    with open(tmp_path / "trajectory.csv", newline="") as f:
        reader = csv.DictReader(f)
        header, traj = reader.fieldnames, list(reader)
    assert tuple(header) == TRAJECTORY_COLUMNS + WALK_ANYWHERE_COLUMNS
    assert header[21:23] == ["support", "theta"] and header[23:] == ["ref_yaw", "left_yaw", "right_yaw", "cmd_vx",
                                                                     "cmd_vy", "cmd_wz"]
    assert len(traj) == len(default_walk.t) == 5001
    t = np.array([float(r["t"]) for r in traj])
    assert np.all(np.diff(t) > 0) and np.max(np.diff(t)) <= 0.001 + 1e-9 and t[-1] == pytest.approx(5.0)
    assert {r["support"] for r in traj} == {"double", "left", "right"}
    theta = np.array([float(r["theta"]) for r in traj])
    assert theta.min() == 0.0 and theta.max() == pytest.approx(1.0, abs=1e-3)
    for r in traj[:: max(1, len(traj) // 50)]:
        for c in TRAJECTORY_COLUMNS + WALK_ANYWHERE_COLUMNS:
            if c != "support":
                float(r[c])

    data = json.loads((tmp_path / "summary.json").read_text())
    assert data == json.loads(json.dumps(summary))
    assert data["steps"] == 6 and data["fell"] is False and data["fall_time_s"] is None
    assert data["max_zmp_outside_support"] < 1e-9 and data["final_com_speed"] < 0.01
    assert data["sim_time"] == pytest.approx(5.0, abs=1e-6)
    assert _leftovers(tmp_path) == []


def test_push_rows_in_events_csv(default_config, tmp_path):
    """A push is a 'push' row: t, the COM at its start, fx, fy, duration; foot events keep those columns empty."""
    push = Push(0.3, 5.0, 0.0, 0.1)
    r = run_walk(default_config, 0.6, pushes=(push,))
    write_events_csv(r, tmp_path / "events.csv")
    with open(tmp_path / "events.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    (row,) = [x for x in rows if x["event"] == "push"]
    assert (row["t"], row["foot"], row["fx"], row["fy"], row["duration"]) == ("0.3000", "", "5.000000", "0.000000",
                                                                             "0.100000")
    i = int(np.searchsorted(r.t, 0.3))
    assert float(row["x"]) == pytest.approx(r.com_state[i, 0], abs=1e-6)
    assert all(x["fx"] == "" for x in rows if x["event"] != "push")
    assert row["yaw"] == "" and all(x["yaw"] == "0.000000" for x in rows if x["event"] != "push")


def test_failed_write_keeps_the_old_file_and_no_temp(tmp_path):
    """A writer that raises half-way (or is interrupted) leaves the previous file whole and no temp file."""
    path = tmp_path / "summary.json"
    path.write_text("old content\n")
    for error in (OSError("disk full"), KeyboardInterrupt()):
        def write(f, error=error):
            f.write("half of the new ")
            raise error
        with pytest.raises(type(error)):
            atomic_write(path, write)
        assert path.read_text() == "old content\n"
        assert _leftovers(tmp_path) == []
    atomic_write(path, lambda f: f.write("new\n"))
    assert path.read_text() == "new\n"
    assert _leftovers(tmp_path) == []
    assert os.stat(path).st_mode & 0o777 == file_mode()


def test_atomic_write_binary_and_new_folders(tmp_path):
    """binary=True writes bytes; missing parent folders are created."""
    path = tmp_path / "a" / "b" / "x.bin"
    atomic_write(path, lambda f: f.write(b"\x00\x01"), binary=True)
    assert path.read_bytes() == b"\x00\x01"


def test_file_mode_follows_the_umask():
    """file_mode is 0666 less the process umask."""
    old = os.umask(0o027)
    try:
        assert file_mode() == 0o640
    finally:
        os.umask(old)


def test_crash_in_a_csv_writer_keeps_previous_outputs(short_walk, tmp_path, monkeypatch):
    """write_outputs failing inside trajectory.csv leaves every earlier file as it was, and no temp file."""
    write_outputs(short_walk, tmp_path)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    rows = outputs.trajectory_rows

    def broken_rows(result):
        yield from list(rows(result))[:10]
        raise OSError("no space left on device")
    monkeypatch.setattr(outputs, "trajectory_rows", broken_rows)
    with pytest.raises(OSError):
        write_outputs(short_walk, tmp_path)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    assert _leftovers(tmp_path) == []


def test_partial_run_is_written_as_such(default_config, tmp_path):
    """A run stopped by Ctrl-C is written with partial true in summary.json."""
    def progress(t):
        if t >= 0.2 - 1e-9:
            raise KeyboardInterrupt
    r = run_walk(default_config, 60.0, progress=progress)
    assert write_outputs(r, tmp_path)["partial"] is True
    assert json.loads((tmp_path / "summary.json").read_text())["partial"] is True
    assert len((tmp_path / "trajectory.csv").read_text().splitlines()) == len(r.t) + 1


def _csv(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        return reader.fieldnames, list(reader)


def test_paper_walk_writes_zeros_in_the_walk_anywhere_columns(default_config, tmp_path):
    """A 1.5 s paper walk: trajectory.csv ends with the six walk-anywhere columns, all 0; events' yaw 0; goal null."""
    r = run_walk(default_config, 1.5)
    summary = write_outputs(r, tmp_path)
    header, rows = _csv(tmp_path / "trajectory.csv")
    assert tuple(header[-6:]) == WALK_ANYWHERE_COLUMNS == ("ref_yaw", "left_yaw", "right_yaw", "cmd_vx", "cmd_vy",
                                                            "cmd_wz")
    assert len(rows) == len(r.t) == 1501
    assert {row[c] for row in rows for c in WALK_ANYWHERE_COLUMNS} == {"0.000000"}
    assert {row["support"] for row in rows} == {"double", "left", "right"}  # it walked
    _, events = _csv(tmp_path / "events.csv")
    assert events and {e["yaw"] for e in events} == {"0.000000"}
    data = json.loads((tmp_path / "summary.json").read_text())
    assert data["goal"] is None and data["goal_position_error_m"] is None and data["goal_yaw_error_deg"] is None
    assert summary["goal"] is None


def test_walk_anywhere_columns_come_from_the_logs_after_the_models_own(default_config, tmp_path):
    """With foot_yaws and walk_command logged, trajectory.csv writes them; a model's own columns keep their place."""
    base = run_walk(default_config, 0.05)
    n = len(base.t)
    yaws = np.column_stack([np.linspace(0.0, 0.1, n), np.linspace(0.0, -0.2, n)])
    r = FullBodyResult.extending(
        base, measured_zmp=np.zeros((n, 2)), com_position=np.zeros((n, 3)), torso_z=np.full(n, 0.3),
        foot_yaws=yaws, walk_command=np.tile(list(WalkCommand.velocity(0.2, 0.05, 0.5)), (n, 1)))
    write_trajectory_csv(r, tmp_path / "trajectory.csv")
    header, rows = _csv(tmp_path / "trajectory.csv")
    assert tuple(header) == TRAJECTORY_COLUMNS + r.extra_trajectory_columns() + WALK_ANYWHERE_COLUMNS
    last = rows[-1]
    assert (float(last["left_yaw"]), float(last["right_yaw"])) == (0.1, -0.2)
    assert (last["cmd_vx"], last["cmd_vy"], last["cmd_wz"]) == ("0.200000", "0.050000", "0.500000")
    assert last["pelvis_z"] == "0.300000" and last["ref_yaw"] == "0.000000"


def test_events_csv_writes_each_foot_events_yaw(tmp_path):
    """events.csv's yaw column: the event's yaw (0 when an event carries none), empty for a push."""
    r = WalkResult(config=None, t=np.zeros(0), reference_com=None, com_state=None, simulated_zmp=None,
                   desired_zmp=None, foot_targets=None, foot_positions=None, gait_state=None, support=None,
                   sim_time=0.0, wall_time=0.0, fell=False,
                   events=[{"t": 0.1, "event": "liftoff", "foot": "right", "x": 0.0, "y": -0.05, "yaw": -0.25},
                           {"t": 0.2, "event": "push", "foot": "", "x": 0.0, "y": 0.0, "fx": 1.0, "fy": 0.0,
                            "duration": 0.1},
                           {"t": 0.3, "event": "touchdown", "foot": "right", "x": 0.2, "y": -0.05}])
    write_events_csv(r, tmp_path / "events.csv")
    _, rows = _csv(tmp_path / "events.csv")
    assert [row["yaw"] for row in rows] == ["-0.250000", "", "0.000000"]
