"""What headless Chromium shows of a local HTML page (the offline recordings)."""

import os
import shutil
import signal
import subprocess
import tempfile
import time

import numpy as np
import pytest

CHROMIUM = "/usr/bin/chromium"


def chromium() -> str:
    """Chromium's executable (a test that needs it fails, naming scripts/setup.sh, when it is missing)."""
    path = CHROMIUM if os.access(CHROMIUM, os.X_OK) else shutil.which("chromium")
    if path is None:
        pytest.fail("chromium is not installed (needed to check the recording): run scripts/setup.sh")
    return path


def _run_until_screenshot(cmd, png, timeout_s: float = 120.0) -> str:
    """Runs Chromium until it exits or its screenshot is written and stable; returns its stderr."""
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
                os.killpg(proc.pid, signal.SIGKILL)  # our own Chromium's process group only
                proc.wait()
        log.seek(0)
        return log.read()


def screenshot(html, png, profile_dir) -> np.ndarray:
    """What headless Chromium shows of a local HTML file: an 800 x 600 RGB image (int array)."""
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


def robot_pixels(image: np.ndarray) -> int:
    """Pixels of mighty's pink shell (URDF colour 0.7 0.5 0.5, shaded): red above green and blue, green ~ blue.

    The grey background and grid have R ~ G ~ B; the markers are saturated (red, green, blue,
    magenta) and do not count.
    """
    r, g, b = image[..., 0], image[..., 1], image[..., 2]
    return int(np.count_nonzero((r > g + 20) & (r > b + 20) & (np.abs(g - b) < 30) & (g > 50)))


def changed_pixels(a: np.ndarray, b: np.ndarray) -> int:
    """Pixels whose colour differs by more than 60 (summed over R, G, B) between two images."""
    return int(np.count_nonzero(np.abs(a - b).sum(axis=2) > 60))
