"""tools/compare_runs.py: two walk output folders match when their events are identical and trajectories close."""

import csv
import shutil
import subprocess
import sys

import pytest

from simreg_drake.models.pendulum import run_walk
from simreg_drake.sim.outputs import write_outputs
from tests.helpers.cli import ROOT

TOOL = ROOT / "tools" / "compare_runs.py"


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory, default_config):
    """The output folder of a short walk."""
    folder = tmp_path_factory.mktemp("before")
    write_outputs(run_walk(default_config, 0.6), folder)
    return folder


def _compare(before, after, *extra):
    return subprocess.run([sys.executable, str(TOOL), str(before), str(after), *extra], capture_output=True,
                          text=True, timeout=120)


def _edit_trajectory(folder, row, column, delta):
    path = folder / "trajectory.csv"
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    j = rows[0].index(column)
    rows[row][j] = f"{float(rows[row][j]) + delta:.6f}"
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(rows)


def test_identical_folders_match(run_folder, tmp_path):
    """A copy of a run's folder matches it (exit 0)."""
    copy = tmp_path / "after"
    shutil.copytree(run_folder, copy)
    assert _compare(run_folder, copy).returncode == 0


def test_a_number_changed_beyond_the_tolerance_does_not_match(run_folder, tmp_path):
    """A trajectory number moved by 1e-3 differs (exit 1) at --tol 1e-4 and matches at --tol 1e-2."""
    copy = tmp_path / "after"
    shutil.copytree(run_folder, copy)
    _edit_trajectory(copy, 200, "com_x", 1e-3)
    assert _compare(run_folder, copy, "--tol", "1e-4").returncode == 1
    assert _compare(run_folder, copy, "--tol", "1e-2").returncode == 0
    assert _compare(run_folder, copy).returncode == 1  # the default tolerance is 1e-9


def test_events_must_be_identical(run_folder, tmp_path):
    """Any change of events.csv is a difference, whatever the tolerance."""
    copy = tmp_path / "after"
    shutil.copytree(run_folder, copy)
    text = (copy / "events.csv").read_text().splitlines()
    text[1] = text[1].replace("liftoff", "touchdown")
    (copy / "events.csv").write_text("\n".join(text) + "\n")
    assert _compare(run_folder, copy, "--tol", "1").returncode == 1


def test_a_missing_file_exits_2(run_folder, tmp_path):
    """A folder without trajectory.csv exits 2."""
    copy = tmp_path / "after"
    shutil.copytree(run_folder, copy)
    (copy / "trajectory.csv").unlink()
    assert _compare(run_folder, copy).returncode == 2
