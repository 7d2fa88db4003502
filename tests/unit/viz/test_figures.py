"""simreg_drake.viz.figures: Fig. 10 / 11 of a run and the push-recovery frontier (PNG, written atomically)."""

import matplotlib.figure
import pytest

from simreg_drake.core.push import Push
from simreg_drake.models.pendulum import run_walk
from simreg_drake.viz.figures import save_fig10, save_frontier, save_walk_figures

PNG = b"\x89PNG\r\n\x1a\n"


def _png(path):
    data = path.read_bytes()
    assert data[:8] == PNG, path
    return data


def test_save_walk_figures_writes_fig10_and_fig11(default_walk, tmp_path):
    """save_walk_figures writes fig10.png and fig11.png (PNG, not empty) and returns their paths."""
    paths = save_walk_figures(default_walk, tmp_path)
    assert [p.name for p in paths] == ["fig10.png", "fig11.png"]
    for p in paths:
        assert len(_png(p)) > 10000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig10.png", "fig11.png"]


def test_a_pushed_run_draws_its_push(default_config, tmp_path):
    """The figure of a pushed run differs from the unpushed one's (the push is drawn: shading and arrow)."""
    pushed = run_walk(default_config, 1.2, pushes=(Push(0.8, -15.0, 0.0, 0.1),))
    plain = run_walk(default_config, 1.2)
    save_fig10(pushed, tmp_path / "pushed.png")
    save_fig10(plain, tmp_path / "plain.png")
    assert _png(tmp_path / "pushed.png") != _png(tmp_path / "plain.png")


def test_save_frontier_draws_both_controllers(tmp_path):
    """save_frontier writes a polar PNG of a frontier of both controllers and several phases."""
    rows = [{"controller": c, "direction_deg": d, "phase": p, "max_delta_v_mps": 0.1 + 0.001 * d}
            for c in ("simreg", "zmp-preview") for d in (0.0, 90.0, 180.0, 270.0) for p in ("double", "mid")]
    save_frontier(rows, tmp_path / "frontier.png", no_step_limit_mps=0.33)
    assert len(_png(tmp_path / "frontier.png")) > 10000


def test_crash_while_saving_a_figure_keeps_the_old_png(default_walk, tmp_path, monkeypatch):
    """Figures are atomic: a savefig that dies after writing some bytes leaves the old PNG and no temp file."""
    save_walk_figures(default_walk, tmp_path)
    old = _png(tmp_path / "fig10.png")

    def broken_savefig(self, fname, *args, **kwargs):
        fname.write(b"\x89PNG truncated")  # the temporary file atomic_write opened
        raise OSError("disk full")
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", broken_savefig)
    with pytest.raises(OSError):
        save_walk_figures(default_walk, tmp_path)
    assert (tmp_path / "fig10.png").read_bytes() == old
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".")]
