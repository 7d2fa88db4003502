"""The mighty replay (Fig. 13) end to end: IK statistics, the offline recording, and what a browser shows of it."""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest

from simreg_drake.blocks.ik_observer import IkUnreachableWarning
from simreg_drake.models.mighty_replay import build_mighty_replay_diagram, run_mighty_walk, walk_length_m
from simreg_drake.plants import mighty
from simreg_drake.sim.results import ReplayResult
from simreg_drake.viz.recording import make_meshcat, save_recording, set_walk_camera
from tests.helpers.browser import changed_pixels, robot_pixels, screenshot
from tests.helpers.meshcat import animation_clips, static_html_commands

DURATION_S = 1.2
ROBOT_MIN_PIXELS = 3000
"""An 800 x 600 view of the walk shows mighty on well over this many pixels (about 13 000)."""


@pytest.fixture(scope="module")
def replay(tmp_path_factory, mighty_config):
    """A 1.2 s replay drawn and recorded in a Meshcat, its recording.html, the same scene with the robot hidden,
    and a scene of background and grid only."""
    tmp = tmp_path_factory.mktemp("recording")
    meshcat = make_meshcat()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = run_mighty_walk(mighty_config, DURATION_S, meshcat=meshcat)
    html = save_recording(meshcat, tmp / "recording.html")
    meshcat.SetProperty("/drake/visualizer", "visible", False)
    hidden = tmp / "hidden.html"
    hidden.write_text(meshcat.StaticHtml())
    meshcat.SetProperty("/drake/visualizer", "visible", True)
    empty_meshcat = make_meshcat()
    set_walk_camera(empty_meshcat, walk_length_m(mighty_config), mighty_config.com_height_m)
    empty = tmp / "empty.html"
    empty.write_text(empty_meshcat.StaticHtml())
    return {"result": result, "html": html, "hidden": hidden, "empty": empty, "tmp": tmp,
            "warnings": [w for w in caught if issubclass(w.category, IkUnreachableWarning)]}


def test_replay_walks_and_reports_the_ik(replay, mighty_config):
    """The replay walks, the IK within 1 mm and the joint limits at every tick; the summary has its figures."""
    r = replay["result"]
    assert isinstance(r, ReplayResult) and not r.fell
    n = len(r.t)
    assert n == pytest.approx(DURATION_S / mighty_config.control_period_s, abs=2)
    assert r.mighty_positions.shape == (n, 27) and np.all(np.isfinite(r.mighty_positions))
    assert [e["event"] for e in r.events][:2] == ["liftoff", "touchdown"]
    assert r.max_com_error_m < 1e-3 and r.max_foot_error_m < 1e-3
    assert not replay["warnings"], [str(w.message) for w in replay["warnings"]]
    plant = build_mighty_replay_diagram(mighty_config).plant
    for name in mighty.JOINT_NAMES:
        joint = plant.GetJointByName(name)
        angles = r.mighty_positions[:, joint.position_start()]
        assert np.all(angles >= joint.position_lower_limits()[0] - 1e-12), name
        assert np.all(angles <= joint.position_upper_limits()[0] + 1e-12), name
    assert np.all(r.joint_limit_margin_rad >= 0.0)
    assert np.all((r.joint_range_fraction >= 0.0) & (r.joint_range_fraction <= 1.0))
    s = r.summary()
    for key in ("ik_max_com_error_m", "ik_max_foot_error_m", "ik_max_joint_range_fraction",
                "ik_min_joint_limit_margin_rad", "ik_unreachable_time_s", "steps", "fell"):
        assert key in s
    assert s["ik_min_joint_limit_margin_joint"] in mighty.JOINT_NAMES and s["ik_unreachable_time_s"] == 0.0
    assert math.isfinite(s["ik_max_foot_error_m"])


def test_recording_is_self_contained(replay):
    """recording.html loads nothing from the network: no external script, link, image or frame."""
    html = replay["html"].read_text()
    assert '<script src="http' not in html
    for tag in re.findall(r"<(?:script|link|img|iframe)\b[^>]*>", html):
        assert not re.search(r"""(?:src|href)\s*=\s*["']?(?:https?:)?//""", tag), tag


def test_recording_holds_the_animation(replay):
    """The recording animates the robot's links and the Fig. 12 markers over the run (64 frames a second)."""
    html = replay["html"].read_text()
    clips = animation_clips(html)
    robot = [p for p in clips if p.startswith("/drake/visualizer/mighty/")]
    assert any(p.endswith("/left_ankle_abduction_link") for p in robot)
    markers = [p for p in clips if p.startswith("/drake/markers/")]
    assert "/drake/markers/reference_com" in markers and "/drake/markers/support/bridge" in markers
    frames = max(k["time"] for keys in clips["/drake/markers/reference_com"].values() for k in keys)
    assert frames == pytest.approx(DURATION_S * 64, abs=2)
    objects = {c["path"] for c in static_html_commands(html) if c["type"] == "set_object"}
    assert any(p.startswith("/drake/visualizer/mighty/") for p in objects)  # the animation only moves them


@pytest.mark.slow
def test_browser_shows_the_robot(replay):
    """Headless Chromium shows mighty in recording.html; the same check fails on the scene without the robot."""
    tmp = replay["tmp"]
    shown = screenshot(replay["html"], tmp / "recording.png", tmp / "profile")
    hidden = screenshot(replay["hidden"], tmp / "hidden.png", tmp / "profile")
    empty = screenshot(replay["empty"], tmp / "empty.png", tmp / "profile")
    assert shown.shape == (600, 800, 3)
    assert robot_pixels(shown) > ROBOT_MIN_PIXELS  # mighty's colours cover a good part of the view ...
    assert changed_pixels(shown, hidden) > ROBOT_MIN_PIXELS  # ... and hiding the robot changes about as many
    assert robot_pixels(hidden) < ROBOT_MIN_PIXELS / 10
    assert robot_pixels(empty) < ROBOT_MIN_PIXELS / 10
    assert changed_pixels(hidden, empty) < ROBOT_MIN_PIXELS
