"""simreg_drake.viz.figures.path_figure / save_path_figure: the top view of a walk (rotated footprints, paths, goal)."""

import math

import matplotlib.colors
import matplotlib.figure
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.patches import Polygon as PolygonPatch

from simreg_drake.config import WalkConfig
from simreg_drake.core.heading import sole_corners
from simreg_drake.viz.figures import FOOT_COLOURS, path_figure, save_path_figure

PNG = b"\x89PNG\r\n\x1a\n"
SOLE = WalkConfig().validate().sole
FOOTPRINTS = [("left", 0.0, 0.045, 0.0), ("right", 0.0, -0.045, 0.0), ("right", 0.25, -0.06, math.radians(15)),
              (0, 0.45, 0.05, math.radians(30))]
COM = np.column_stack([np.linspace(0, 0.5, 50), 0.1 * np.sin(np.linspace(0, 3, 50))])
REF = COM + 0.02
GOAL = (0.6, 0.3, math.pi / 2)


def test_footprints_are_the_rotated_sole_rectangles():
    """Each footprint is a patch with the four corners of its sole turned by its yaw, in the foot's colour."""
    fig = path_figure(footprints=FOOTPRINTS, com_xy=COM, sole=SOLE, reference_xy=REF, goal=GOAL)
    ax = fig.axes[0]
    patches = [p for p in ax.patches if isinstance(p, PolygonPatch)]
    assert len(patches) == len(FOOTPRINTS)
    for patch, (foot, x, y, yaw) in zip(patches, FOOTPRINTS):
        name = foot if isinstance(foot, str) else ("left", "right")[foot]
        xy = patch.get_xy()[:4]
        assert xy == pytest.approx(np.array(sole_corners(x, y, yaw, *SOLE)))
        assert patch.get_facecolor()[:3] == pytest.approx(matplotlib.colors.to_rgb(FOOT_COLOURS[name]))
    plt.close(fig)


def test_paths_goal_and_equal_axes():
    """The COM path and its reference are drawn, the goal has a star and an arrow along its yaw, the axes are square."""
    fig = path_figure(footprints=FOOTPRINTS, com_xy=COM, sole=SOLE, reference_xy=REF, goal=GOAL)
    ax = fig.axes[0]
    lines = {l.get_label(): l for l in ax.get_lines()}
    assert np.array_equal(lines["COM"].get_xydata(), COM)
    assert np.array_equal(lines["reference COM (eq. 11)"].get_xydata(), REF)
    assert lines["goal"].get_xydata().tolist() == [[0.6, 0.3]]
    (arrow,) = [t for t in ax.texts if getattr(t, "arrow_patch", None) is not None]
    tip, tail = np.array(arrow.xy), np.array(arrow.xyann)
    assert tail == pytest.approx([0.6, 0.3])
    assert math.atan2(*(tip - tail)[::-1]) == pytest.approx(math.pi / 2)
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    assert x1 - x0 == pytest.approx(y1 - y0)
    assert x0 < -0.04 and x1 > 0.6 and y0 < -0.1 and y1 > 0.3
    plt.close(fig)


def test_without_reference_or_goal():
    """Only footprints and a COM path: no reference line and no goal."""
    fig = path_figure(footprints=FOOTPRINTS[:2], com_xy=COM[:3], sole=SOLE)
    labels = [l.get_label() for l in fig.axes[0].get_lines()]
    assert labels == ["COM"]
    plt.close(fig)


def test_save_path_figure_writes_a_png(tmp_path):
    """save_path_figure writes path.png (a PNG) and returns its path, no temporary file left."""
    out = save_path_figure(tmp_path / "path.png", footprints=FOOTPRINTS, com_xy=COM, sole=SOLE, reference_xy=REF,
                           goal=GOAL)
    assert out == tmp_path / "path.png"
    assert out.read_bytes()[:8] == PNG and out.stat().st_size > 10000
    assert [p.name for p in tmp_path.iterdir()] == ["path.png"]


def test_a_crash_while_saving_keeps_the_old_png(tmp_path, monkeypatch):
    """Atomic: a savefig that dies midway leaves the previous path.png and no temporary file."""
    path = save_path_figure(tmp_path / "path.png", footprints=FOOTPRINTS, com_xy=COM, sole=SOLE)
    old = path.read_bytes()

    def broken_savefig(self, fname, *args, **kwargs):
        fname.write(b"\x89PNG truncated")
        raise OSError("disk full")
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", broken_savefig)
    with pytest.raises(OSError):
        save_path_figure(path, footprints=FOOTPRINTS, com_xy=COM, sole=SOLE, goal=GOAL)
    assert path.read_bytes() == old
    assert [p.name for p in tmp_path.iterdir()] == ["path.png"]
