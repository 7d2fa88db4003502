"""Nothing lost: atomic output files and interrupted runs (the CLI side is in test_cli.py)."""

import json
import os

import matplotlib.figure
import pytest

from simreg_drake import walk
from simreg_drake.config import WalkConfig
from simreg_drake.walk import _atomic_write, run_walk, write_outputs


@pytest.fixture(scope="module")
def short_walk():
    return run_walk(WalkConfig().validate(), 0.3)


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.startswith("."))


def test_failed_write_keeps_the_old_file_and_no_temp(tmp_path):
    """A writer that raises half-way (or is interrupted) leaves the previous file whole and no temp file."""
    path = tmp_path / "summary.json"
    path.write_text("old content\n")
    for error in (OSError("disk full"), KeyboardInterrupt()):
        def write(f, error=error):
            f.write("half of the new ")
            raise error
        with pytest.raises(type(error)):
            _atomic_write(path, write)
        assert path.read_text() == "old content\n"
        assert _leftovers(tmp_path) == []
    _atomic_write(path, lambda f: f.write("new\n"))
    assert path.read_text() == "new\n"
    assert _leftovers(tmp_path) == []
    assert os.stat(path).st_mode & 0o777 == walk.file_mode()


def test_crash_in_a_csv_writer_keeps_previous_outputs(short_walk, tmp_path, monkeypatch):
    """write_outputs failing inside trajectory.csv leaves every earlier file as it was."""
    write_outputs(short_walk, tmp_path, figures=False)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    assert set(before) == {"events.csv", "trajectory.csv", "summary.json"}

    rows = walk.trajectory_rows

    def broken_rows(result):
        yield from list(rows(result))[:10]
        raise OSError("no space left on device")
    monkeypatch.setattr(walk, "trajectory_rows", broken_rows)
    with pytest.raises(OSError):
        write_outputs(short_walk, tmp_path, figures=False)
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before
    assert _leftovers(tmp_path) == []


def test_crash_while_saving_a_figure_keeps_the_old_png(short_walk, tmp_path, monkeypatch):
    """Figures are atomic too: a savefig that dies after writing some bytes leaves the old PNG."""
    write_outputs(short_walk, tmp_path, figures=True)
    old = (tmp_path / "fig10.png").read_bytes()
    assert old[:8] == b"\x89PNG\r\n\x1a\n"

    def broken_savefig(self, fname, *args, **kwargs):
        with open(fname, "wb") as f:
            f.write(b"\x89PNG truncated")
        raise OSError("disk full")
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", broken_savefig)
    with pytest.raises(OSError):
        write_outputs(short_walk, tmp_path, figures=True)
    assert (tmp_path / "fig10.png").read_bytes() == old
    assert _leftovers(tmp_path) == []


def test_interrupted_run_returns_what_was_simulated(tmp_path):
    """Ctrl-C during run_walk (here raised by the progress callback) gives a partial result, written as such."""
    def progress(t):
        if t >= 0.5 - 1e-9:
            raise KeyboardInterrupt
    r = run_walk(WalkConfig().validate(), 60.0, progress=progress)
    assert r.partial and not r.fell
    assert r.sim_time == pytest.approx(0.5, abs=1e-6)
    assert len(r.t) == len(r.com_state) == len(r.gait_state) == len(r.support) > 400
    assert r.events and r.events[0]["event"] == "liftoff"
    summary = write_outputs(r, tmp_path, figures=False)
    assert summary["partial"] is True
    assert json.loads((tmp_path / "summary.json").read_text())["partial"] is True
    assert run_walk(WalkConfig().validate(), 0.2).summary()["partial"] is False

