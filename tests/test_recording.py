"""The mighty replay (Fig. 13) end to end: IK statistics, the offline recording, what a browser shows."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import warnings

import numpy as np
import pytest
from pydrake.geometry import Meshcat

from simreg_drake import mighty
from simreg_drake.config import mighty_walk_config
from simreg_drake.diagram import LOGGED_PORTS
from simreg_drake.errors import ConfigError
from simreg_drake.ik_observer import IkUnreachableWarning
from simreg_drake.markers import static_html_commands
from simreg_drake.mighty_diagram import (IK_LOGGED_PORTS, MightyWalkResult, build_mighty_replay_diagram,
                                         run_mighty_walk, save_recording, set_replay_camera)

CFG = mighty_walk_config()
DURATION_S = 1.2
CHROMIUM = "/usr/bin/chromium"


def chromium() -> str:
    path = CHROMIUM if os.access(CHROMIUM, os.X_OK) else shutil.which("chromium")
    if path is None:
        pytest.fail("chromium is not installed (needed to check the recording): run scripts/setup.sh")
    return path


def screenshot(html, png, profile_dir) -> np.ndarray:
    """What headless Chromium shows of a local HTML file (800 x 600 RGB, int)."""
    from PIL import Image

    cmd = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--virtual-time-budget=5000", f"--user-data-dir={profile_dir}", f"--screenshot={png}",
           "--window-size=800,600", f"file://{html}"]
    err = ""
    for attempt in range(2):  # headless Chromium occasionally hangs on a loaded machine: one retry
        attempt_cmd = cmd if attempt == 0 else [c + "-retry" if c.startswith("--user-data-dir=") else c
                                                for c in cmd]
        err = _run_until_screenshot(attempt_cmd, png)
        if png.is_file() and png.stat().st_size > 0:
            return np.asarray(Image.open(png).convert("RGB")).astype(int)
    pytest.fail(f"chromium wrote no screenshot in two tries: {err[-2000:]}")


def _run_until_screenshot(cmd, png, timeout_s: float = 120.0) -> str:
    """Runs Chromium until it exits or its screenshot is written and stable; returns its stderr."""
    import signal
    import tempfile
    import time

    with tempfile.TemporaryFile("w+") as log:
        proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=log, start_new_session=True)
        start, last_size, stable_since = time.monotonic(), -1, None
        try:
            while proc.poll() is None and time.monotonic() - start < timeout_s:
                time.sleep(0.2)
                size = png.stat().st_size if png.is_file() else -1
                if size > 0 and size == last_size:
                    stable_since = stable_since or time.monotonic()
                    if time.monotonic() - stable_since > 1.0:
                        break  # written; Chromium sometimes lingers after writing it
                else:
                    stable_since = None
                last_size = size
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
        log.seek(0)
        return log.read()


def robot_pixels(image: np.ndarray) -> int:
    """Pixels of mighty's pink shell (URDF colour 0.7 0.5 0.5, shaded): red above green and blue, green ~ blue.

    The grey background and grid have R ~ G ~ B; the markers are saturated
    (red, green, blue, magenta) and do not count.
    """
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return int(np.count_nonzero((r > g + 20) & (r > b + 20) & (np.abs(g - b) < 30) & (g > 50)))


def changed_pixels(a: np.ndarray, b: np.ndarray) -> int:
    return int(np.count_nonzero(np.abs(a - b).sum(axis=2) > 60))


ROBOT_MIN_PIXELS = 3000
"""An 800 x 600 view of the walk shows mighty on well over this many pixels (about 13 000)."""


@pytest.fixture(scope="module")
def replay(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("recording")
    meshcat = Meshcat()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = run_mighty_walk(CFG, DURATION_S, meshcat=meshcat)
    html = save_recording(meshcat, tmp / "recording.html")
    # The same scene with the robot hidden, and a scene with only background and grid.
    meshcat.SetProperty("/drake/visualizer", "visible", False)
    hidden = tmp / "hidden.html"
    hidden.write_text(meshcat.StaticHtml())
    meshcat.SetProperty("/drake/visualizer", "visible", True)
    empty_meshcat = Meshcat()
    set_replay_camera(empty_meshcat, CFG)
    empty = tmp / "empty.html"
    empty.write_text(empty_meshcat.StaticHtml())
    return {"result": result, "html": html, "hidden": hidden, "empty": empty, "tmp": tmp,
            "warnings": [w for w in caught if issubclass(w.category, IkUnreachableWarning)]}


def test_diagram_systems_and_loggers():
    walking = build_mighty_replay_diagram(CFG)
    names = {s.get_name() for s in walking.diagram.GetSystems()}
    for name in ("plant", "simulated_regulator", "zmp_saturator", "gait_transition", "foot_planner",
                 "foot_target_hold", "foot_filter", "swing_foot", "ip_observer", "ik_observer",
                 "mighty_to_pose", "scene_graph"):
        assert name in names
    assert "meshcat_visualizer" not in names and "markers" not in names
    assert set(walking.loggers) == {n for n, _, _ in LOGGED_PORTS + IK_LOGGED_PORTS}
    assert walking.plant.num_positions() == 27


def test_refuses_a_stride_mighty_cannot_reach():
    with pytest.raises(ConfigError, match="stride_m"):
        build_mighty_replay_diagram(CFG.with_overrides(stride_m=0.3))
    with pytest.raises(ConfigError, match="stride_m"):
        run_mighty_walk(CFG.with_overrides(stride_m=0.3), 0.1)


def test_replay_walks_and_reports_the_ik(replay):
    r = replay["result"]
    assert isinstance(r, MightyWalkResult)
    assert not r.fell
    n = len(r.t)
    assert n == pytest.approx(DURATION_S / CFG.control_period_s, abs=2)
    assert r.mighty_positions.shape == (n, 27)
    assert np.all(np.isfinite(r.mighty_positions))
    assert [e["event"] for e in r.events][:2] == ["liftoff", "touchdown"]
    # The mighty configuration's walk stays within the legs' reach: every tick within 1 mm.
    assert r.max_com_error_m < 1e-3
    assert r.max_foot_error_m < 1e-3
    assert not replay["warnings"], [str(w.message) for w in replay["warnings"]]
    # Joint limits hold on every tick.
    plant = build_mighty_replay_diagram(CFG).plant
    for i, name in enumerate(mighty.JOINT_NAMES):
        joint = plant.GetJointByName(name)
        angles = r.mighty_positions[:, joint.position_start()]
        assert np.all(angles >= joint.position_lower_limits()[0] - 1e-12), name
        assert np.all(angles <= joint.position_upper_limits()[0] + 1e-12), name
    assert np.all(r.joint_limit_margin_rad >= 0.0)
    assert np.all((r.joint_range_fraction >= 0.0) & (r.joint_range_fraction <= 1.0))
    s = r.summary()
    for key in ("ik_max_com_error_m", "ik_max_foot_error_m", "ik_max_joint_range_fraction",
                "ik_min_joint_limit_margin_rad", "steps", "fell"):
        assert key in s
    assert s["ik_min_joint_limit_margin_joint"] in mighty.JOINT_NAMES
    assert math.isfinite(s["ik_max_foot_error_m"])


def test_recording_is_self_contained(replay):
    html = replay["html"].read_text()
    assert '<script src="http' not in html
    for tag in re.findall(r"<(?:script|link|img|iframe)\b[^>]*>", html):
        assert not re.search(r"""(?:src|href)\s*=\s*["']?(?:https?:)?//""", tag), tag


def test_recording_holds_the_animation(replay):
    commands = static_html_commands(replay["html"].read_text())
    (animation,) = [c for c in commands if c["type"] == "set_animation"]
    tracks = {a["path"]: a["clip"]["tracks"] for a in animation["animations"]}
    robot = [p for p in tracks if p.startswith("/drake/visualizer/mighty/")]
    assert any(p.endswith("/left_ankle_abduction_link") for p in robot)
    markers = [p for p in tracks if p.startswith("/drake/markers/")]
    assert "/drake/markers/reference_com" in markers and "/drake/markers/support/bridge" in markers
    frames = max(k["time"] for t in tracks["/drake/markers/reference_com"] for k in t["keys"])
    assert frames == pytest.approx(DURATION_S * 64, abs=2)
    # The robot's objects are in the file (the animation only moves them).
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    assert any(p.startswith("/drake/visualizer/mighty/") for p in objects)


def test_browser_shows_the_robot(replay):
    tmp = replay["tmp"]
    shown = screenshot(replay["html"], tmp / "recording.png", tmp / "profile")
    hidden = screenshot(replay["hidden"], tmp / "hidden.png", tmp / "profile")
    empty = screenshot(replay["empty"], tmp / "empty.png", tmp / "profile")
    assert shown.shape == (600, 800, 3)
    # The check: mighty's colours cover a good part of the view ...
    assert robot_pixels(shown) > ROBOT_MIN_PIXELS
    # ... and hiding the robot changes about as many pixels.
    assert changed_pixels(shown, hidden) > ROBOT_MIN_PIXELS
    # The same check fails on the scene without the robot and on background and grid only.
    assert robot_pixels(hidden) < ROBOT_MIN_PIXELS / 10
    assert robot_pixels(empty) < ROBOT_MIN_PIXELS / 10
    assert changed_pixels(hidden, empty) < ROBOT_MIN_PIXELS
