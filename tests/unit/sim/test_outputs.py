"""simreg_drake.sim.outputs: events.csv, trajectory.csv, summary.json, written atomically."""

import csv
import json
import os

import numpy as np
import pytest

from simreg_drake.core.push import Push
from simreg_drake.models.pendulum import run_walk
from simreg_drake.sim import outputs
from simreg_drake.sim.outputs import (EVENT_COLUMNS, TRAJECTORY_COLUMNS, atomic_write, file_mode,
                                      write_events_csv, write_outputs)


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
    assert tuple(rows[0]) == EVENT_COLUMNS == ("t", "event", "foot", "x", "y", "fx", "fy", "duration")
    body = rows[1:]
    assert {r[1] for r in body} == {"liftoff", "touchdown"} and {r[2] for r in body} <= {"left", "right"}
    assert sum(r[1] == "touchdown" for r in body) == 6
    assert all(r[5:] == ["", "", ""] for r in body)  # no push: its columns are empty
    ts = [float(r[0]) for r in body]
    assert ts == sorted(ts) and ts[0] == pytest.approx(default_walk.events[0]["t"], abs=1e-4)

    with open(tmp_path / "trajectory.csv", newline="") as f:
        reader = csv.DictReader(f)
        header, traj = reader.fieldnames, list(reader)
    assert tuple(header) == TRAJECTORY_COLUMNS and header[-2:] == ["support", "theta"]
    assert len(traj) == len(default_walk.t) == 5001
    t = np.array([float(r["t"]) for r in traj])
    assert np.all(np.diff(t) > 0) and np.max(np.diff(t)) <= 0.001 + 1e-9 and t[-1] == pytest.approx(5.0)
    assert {r["support"] for r in traj} == {"double", "left", "right"}
    theta = np.array([float(r["theta"]) for r in traj])
    assert theta.min() == 0.0 and theta.max() == pytest.approx(1.0, abs=1e-3)
    for r in traj[:: max(1, len(traj) // 50)]:
        for c in TRAJECTORY_COLUMNS:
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
