"""simreg_drake.viz.figures: Fig. 10 / 11 of a run and the push-recovery frontier (PNG, written atomically)."""

import dataclasses
import math

import matplotlib.figure
import numpy as np
import pytest

from simreg_drake.core.push import Push
from simreg_drake.models.pendulum import run_walk
from simreg_drake.viz import figures
from simreg_drake.viz.figures import save_fig10, save_frontier, save_walk_figures

PNG = b"\x89PNG\r\n\x1a\n"


def _png(path):
    data = path.read_bytes()
    assert data[:8] == PNG, path
    return data


def test_save_walk_figures_writes_fig10_fig11_and_path(default_walk, tmp_path):
    """save_walk_figures writes fig10.png, fig11.png and path.png (PNG, not empty) and returns their paths."""
    paths = save_walk_figures(default_walk, tmp_path)
    assert [p.name for p in paths] == ["fig10.png", "fig11.png", "path.png"]
    for p in paths:
        assert len(_png(p)) > 10000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig10.png", "fig11.png", "path.png"]


def test_path_png_draws_the_feet_the_paths_and_the_goal(default_walk, tmp_path, monkeypatch):
    """path.png: the initial feet and every touchdown with its yaw, the COM and reference paths, the goal if set."""
    seen = []
    real = figures.path_figure
    monkeypatch.setattr(figures, "path_figure", lambda **kw: seen.append(kw) or real(**kw))
    save_walk_figures(default_walk, tmp_path)
    goal = dataclasses.replace(default_walk, goal=(1.0, 0.2, math.pi / 2))
    save_walk_figures(goal, tmp_path / "goal")
    plain, with_goal = seen
    touchdowns = [e for e in default_walk.events if e["event"] == "touchdown"]
    cfg = default_walk.config
    assert plain["footprints"] == [("left", 0.0, cfg.foot_y_m, 0.0), ("right", 0.0, -cfg.foot_y_m, 0.0)] + [
        (e["foot"], e["x"], e["y"], e["yaw"]) for e in touchdowns]
    assert len(touchdowns) == 6 and plain["goal"] is None and tuple(plain["sole"]) == tuple(cfg.sole)
    np.testing.assert_array_equal(plain["com_xy"], default_walk.com_state[:, 0:2])
    np.testing.assert_array_equal(plain["reference_xy"], default_walk.reference_com)
    assert tuple(with_goal["goal"]) == (1.0, 0.2, math.pi / 2) and "goal" in with_goal["title"]
    assert _png(tmp_path / "goal" / "path.png") != _png(tmp_path / "path.png")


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
