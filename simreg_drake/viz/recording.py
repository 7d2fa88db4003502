"""Meshcat for the walks: a quiet Meshcat, the camera on the walk, recording and its offline export."""

from __future__ import annotations

import contextlib
import logging
from pathlib import Path

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizerParams

from ..sim.outputs import atomic_write

ROBOT_OPACITY = 0.6
"""Opacity of the robot in the recordings and the live view, so the support region under its soles shows
(the COM and ZMP balls are drawn on top of it anyway)."""


class _DropMessages(logging.Filter):
    def __init__(self, *starts):
        super().__init__()
        self._starts = starts

    def filter(self, record):
        return not any(record.getMessage().startswith(s) for s in self._starts)


def make_meshcat(announce: bool = False) -> Meshcat:
    """A new ``pydrake.geometry.Meshcat``; Drake's ``Meshcat listening ...`` line only when ``announce``.

    A Meshcat serves the live view and records the run for ``recording.html``;
    without ``--meshcat`` the server is an implementation detail the user
    need not hear about.
    """
    if announce:
        return Meshcat()
    drake_log = logging.getLogger("drake")
    quiet = _DropMessages("Meshcat listening")
    drake_log.addFilter(quiet)
    try:
        return Meshcat()
    finally:
        drake_log.removeFilter(quiet)


@contextlib.contextmanager
def recording(visualizer, enabled: bool = True):
    """Within ``with``, ``visualizer`` (a ``MeshcatVisualizer``) records; published into its Meshcat at the end.

    Nothing happens when ``visualizer`` is None or ``enabled`` is False.
    """
    on = enabled and visualizer is not None
    if on:
        visualizer.StartRecording(set_transforms_while_recording=True)
    try:
        yield
    finally:
        if on:
            visualizer.StopRecording()
            visualizer.PublishRecording()


def visualizer_params(**kwargs) -> MeshcatVisualizerParams:
    """``MeshcatVisualizerParams(**kwargs)`` with the robot at :data:`ROBOT_OPACITY` (an alpha slider live)."""
    params = MeshcatVisualizerParams(**kwargs)
    params.enable_alpha_slider = True
    params.initial_alpha_slider_value = ROBOT_OPACITY
    return params


def set_walk_camera(meshcat: Meshcat, length_m: float, com_height_m: float = 0.26) -> None:
    """Looks at a walk of ``length_m`` along world +x from the robot's right, a little ahead and above.

    The robot walks from left to right across the view; the whole walk,
    from the start to the stop, stays in the frame.
    """
    length = max(0.3, float(length_m))
    target = np.array([0.5 * length, 0.0, 0.5 * com_height_m])
    meshcat.SetCameraPose(target + np.array([0.25 + 0.2 * length, -(0.6 + 0.75 * length), 0.3 + 0.2 * length]),
                          target)


def save_recording(meshcat: Meshcat, path: str | Path) -> Path:
    """Writes the Meshcat scene and its published recording as one offline HTML file (atomically).

    The file (``Meshcat.StaticHtml``) embeds meshcat's JavaScript and every
    mesh, so it opens from disk with no server and no network.
    """
    path = Path(path)
    html = meshcat.StaticHtml()
    atomic_write(path, lambda f: f.write(html))
    return path
