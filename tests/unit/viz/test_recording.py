"""simreg_drake.viz.recording: a quiet Meshcat, the walk's camera, recording, recording.html."""

import logging
import re

import numpy as np
import pytest
from pydrake.geometry import Rgba, Sphere
from pydrake.math import RigidTransform

from simreg_drake.viz.recording import ROBOT_OPACITY, make_meshcat, recording, save_recording, set_walk_camera
from tests.helpers.meshcat import animation_clips, static_html_commands


def _urls(records):
    return [r.getMessage() for r in records if "http://" in r.getMessage()]


def test_make_meshcat_is_quiet_unless_asked(caplog):
    """Without announce no log line carries the server's URL; with announce Drake's line with it is logged."""
    with caplog.at_level(logging.INFO, logger="drake"):
        quiet = make_meshcat()
        assert _urls(caplog.records) == []
        loud = make_meshcat(announce=True)
        assert len(_urls(caplog.records)) == 1 and loud.web_url() in _urls(caplog.records)[0]
    assert quiet.web_url().startswith("http://")
    logging.getLogger("drake").info("Meshcat listening for connections at http://elsewhere")
    assert _urls(caplog.records)[-1].endswith("http://elsewhere")  # the filter was removed again


class FakeVisualizer:
    def __init__(self):
        self.calls = []

    def StartRecording(self, set_transforms_while_recording):
        self.calls.append(("start", set_transforms_while_recording))

    def StopRecording(self):
        self.calls.append(("stop",))

    def PublishRecording(self):
        self.calls.append(("publish",))


def test_recording_starts_stops_and_publishes():
    """Within recording(v) the visualizer records (transforms too); at the end, even on an error, it publishes."""
    v = FakeVisualizer()
    with recording(v):
        assert v.calls == [("start", True)]
    assert v.calls == [("start", True), ("stop",), ("publish",)]
    v = FakeVisualizer()
    with pytest.raises(RuntimeError):
        with recording(v):
            raise RuntimeError("boom")
    assert v.calls[-2:] == [("stop",), ("publish",)]
    v = FakeVisualizer()
    with recording(v, enabled=False):
        pass
    assert v.calls == []
    with recording(None):
        pass


class FakeCamera:
    def __init__(self):
        self.poses = []

    def SetCameraPose(self, camera, target):
        self.poses.append((np.asarray(camera), np.asarray(target)))


def test_walk_camera_looks_at_the_walk_from_the_right():
    """The camera looks at the walk from its right and above; farther for longer walks, 0.3 m at least."""
    cam = FakeCamera()
    for length in (1.0, 2.0, 0.0, 0.3):
        set_walk_camera(cam, length, 0.26)
    (c1, t1), (c2, t2), (c0, t0), (c3, t3) = cam.poses
    assert 0.0 < t1[0] < 1.0 and t1[1] == 0.0 and 0.0 < t1[2] < 0.26
    assert c1[1] < 0.0 and c1[2] > t1[2]
    assert np.linalg.norm(c2 - t2) > np.linalg.norm(c1 - t1)
    np.testing.assert_allclose(np.concatenate([c0, t0]), np.concatenate([c3, t3]))


def test_save_recording_writes_a_self_contained_page(tmp_path):
    """save_recording writes the scene and its recording as one offline HTML file: no external script or link."""
    meshcat = make_meshcat()
    meshcat.SetObject("/test/ball", Sphere(0.01), Rgba(1, 0, 0, 1))
    meshcat.StartRecording(frames_per_second=10.0)
    for k in range(3):
        meshcat.SetTransform("/test/ball", RigidTransform([0.1 * k, 0.0, 0.0]), time_in_recording=0.1 * k)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    path = save_recording(meshcat, tmp_path / "sub" / "recording.html")
    assert path == tmp_path / "sub" / "recording.html"
    html = path.read_text()
    assert '<script src="http' not in html
    for tag in re.findall(r"<(?:script|link|img|iframe)\b[^>]*>", html):
        assert not re.search(r"""(?:src|href)\s*=\s*["']?(?:https?:)?//""", tag), tag
    assert any(c["type"] == "set_object" and c["path"] == "/test/ball" for c in static_html_commands(html))
    keys = animation_clips(html)["/test/ball"][".position"]
    assert [k["value"][0] for k in keys] == pytest.approx([0.0, 0.1, 0.2])
    assert not [p.name for p in (tmp_path / "sub").iterdir() if p.name.startswith(".")]


def test_robot_opacity_lets_the_markers_show():
    """The robot is drawn translucent (between 0 and 1 exclusive)."""
    assert 0.0 < ROBOT_OPACITY < 1.0
