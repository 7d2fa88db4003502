"""Headless Chromium driven through the Chrome DevTools protocol: open a live page, click, press keys, screenshot.

Standard library only (the protocol is JSON over a websocket).  Used to
drive the live Meshcat page as a user does: Meshcat's own JavaScript then
sends its ``button`` / ``slider`` messages.
"""

import base64
import json
import os
import signal
import socket
import struct
import subprocess
import time
from pathlib import Path
from urllib.parse import urlparse

from .browser import chromium


class _Socket:
    """A websocket client for text messages (RFC 6455), enough for DevTools."""

    def __init__(self, url: str, timeout_s: float):
        u = urlparse(url)
        self._sock = socket.create_connection((u.hostname, u.port), timeout=timeout_s)
        key = base64.b64encode(os.urandom(16)).decode()
        self._sock.sendall((f"GET {u.path} HTTP/1.1\r\nHost: {u.hostname}:{u.port}\r\nUpgrade: websocket\r\n"
                            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
                            ).encode())
        buf = b""
        while b"\r\n\r\n" not in buf:
            chunk = self._sock.recv(4096)
            if not chunk:
                raise ConnectionError("DevTools closed the connection during the handshake")
            buf += chunk
        self._rest = buf.split(b"\r\n\r\n", 1)[1]

    def _read(self, n: int) -> bytes:
        while len(self._rest) < n:
            chunk = self._sock.recv(1 << 16)
            if not chunk:
                raise ConnectionError("DevTools closed the connection")
            self._rest += chunk
        out, self._rest = self._rest[:n], self._rest[n:]
        return out

    def send(self, text: str) -> None:
        payload, mask = text.encode(), os.urandom(4)
        n = len(payload)
        if n < 126:
            header = bytes([0x81, 0x80 | n])
        elif n < 1 << 16:
            header = bytes([0x81, 0x80 | 126]) + struct.pack(">H", n)
        else:
            header = bytes([0x81, 0x80 | 127]) + struct.pack(">Q", n)
        self._sock.sendall(header + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))

    def recv(self) -> str:
        data = b""
        while True:
            b0, b1 = self._read(2)
            n = b1 & 0x7F
            if n == 126:
                n = struct.unpack(">H", self._read(2))[0]
            elif n == 127:
                n = struct.unpack(">Q", self._read(8))[0]
            data += self._read(n)
            if b0 & 0x80:
                return data.decode()

    def close(self) -> None:
        self._sock.close()


class Browser:
    """One headless Chromium with one page, for ``with Browser(profile_dir) as b: b.open(url) ...``."""

    def __init__(self, profile_dir, size=(1100, 800), timeout_s: float = 120.0):
        self._profile = Path(profile_dir)
        self._size = size
        self._timeout = timeout_s
        self._proc = None
        self._ws = None
        self._id = 0

    def __enter__(self) -> "Browser":
        self._profile.mkdir(parents=True, exist_ok=True)
        port_file = self._profile / "DevToolsActivePort"
        if port_file.exists():
            port_file.unlink()
        cmd = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--use-gl=angle", "--use-angle=swiftshader",
               "--enable-unsafe-swiftshader", "--no-first-run", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--remote-debugging-port=0",
               f"--user-data-dir={self._profile}", f"--window-size={self._size[0]},{self._size[1]}", "about:blank"]
        self._proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                      start_new_session=True)
        deadline = time.monotonic() + self._timeout
        while not (port_file.exists() and len(port_file.read_text().splitlines()) >= 2):
            if time.monotonic() > deadline or self._proc.poll() is not None:
                self.__exit__(None, None, None)
                raise TimeoutError("Chromium did not open its DevTools port")
            time.sleep(0.1)
        port = port_file.read_text().splitlines()[0]
        browser = _Socket(f"ws://127.0.0.1:{port}{port_file.read_text().splitlines()[1]}", self._timeout)
        self._ws = browser
        target = self.call("Target.createTarget", url="about:blank")["targetId"]
        self._ws = _Socket(f"ws://127.0.0.1:{port}/devtools/page/{target}", self._timeout)
        browser.close()
        self.call("Page.enable")
        self.call("Emulation.setDeviceMetricsOverride", width=self._size[0], height=self._size[1],
                  deviceScaleFactor=1, mobile=False)
        return self

    def __exit__(self, *exc) -> None:
        if self._ws is not None:
            self._ws.close()
        if self._proc is not None and self._proc.poll() is None:
            os.killpg(self._proc.pid, signal.SIGKILL)  # our own Chromium's process group only
            self._proc.wait()

    def call(self, method: str, **params) -> dict:
        """One DevTools command; its result (events arriving meanwhile are skipped)."""
        self._id += 1
        i = self._id
        self._ws.send(json.dumps({"id": i, "method": method, "params": params}))
        while True:
            msg = json.loads(self._ws.recv())
            if msg.get("id") == i:
                if "error" in msg:
                    raise RuntimeError(f"DevTools {method}: {msg['error']}")
                return msg.get("result", {})

    def evaluate(self, expression: str):
        """The value of a JavaScript expression in the page."""
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        return result.get("result", {}).get("value")

    def open(self, url: str) -> None:
        self.call("Page.navigate", url=url)

    def wait_for(self, expression: str, timeout_s: float = 60.0):
        """Polls a JavaScript expression until it is truthy; returns its value."""
        deadline = time.monotonic() + timeout_s
        while True:
            value = self.evaluate(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                raise TimeoutError(f"the page never had {expression}")
            time.sleep(0.2)

    def click_at(self, x: float, y: float) -> None:
        """A left mouse click at the page point (x, y) (CSS pixels), as a user's."""
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", type=kind, x=x, y=y, button="left", clickCount=1)

    def press_key(self, code: str, key: str, key_code: int) -> None:
        """A key press (keyDown, keyUp) as from the keyboard: ``code`` e.g. "KeyI", ``key`` "i", ``key_code`` 73."""
        for kind in ("keyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", type=kind, code=code, key=key, windowsVirtualKeyCode=key_code)

    def screenshot(self, png) -> Path:
        """Writes what the page shows as a PNG."""
        png = Path(png)
        png.write_bytes(base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"]))
        return png
