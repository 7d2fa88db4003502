"""Talking to a live Meshcat over its websocket as the browser does: Meshcat's own UI messages.

Drake's own tests click a button the same way (``geometry/test/meshcat_test.cc``
sends ``{"type": "button", "name": ...}`` through
``meshcat_websocket_client.py``); this is a standard-library client (RFC
6455: the HTTP upgrade, one masked binary frame of msgpack) so the tests
need no websocket package.
"""

import base64
import os
import socket
import time
from urllib.parse import urlparse

import msgpack


def send_message(ws_url: str, message: dict, timeout_s: float = 10.0) -> None:
    """Opens a websocket to ``ws_url`` (``Meshcat.ws_url()``), sends ``message`` msgpack-packed, closes."""
    url = urlparse(ws_url)
    with socket.create_connection((url.hostname, url.port), timeout=timeout_s) as sock:
        key = base64.b64encode(os.urandom(16)).decode()
        sock.sendall((f"GET {url.path or '/'} HTTP/1.1\r\nHost: {url.hostname}:{url.port}\r\n"
                      "Upgrade: websocket\r\nConnection: Upgrade\r\n"
                      f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
        response = b""
        while b"\r\n\r\n" not in response:
            chunk = sock.recv(4096)
            if not chunk:
                break
            response += chunk
        status = response.split(b"\r\n", 1)[0]
        if b" 101 " not in status + b" ":
            raise ConnectionError(f"websocket upgrade refused: {status!r}")
        sock.sendall(_frame(0x2, msgpack.packb(message)))
        sock.sendall(_frame(0x8, b""))  # close
        # Read until the server closes: Meshcat sends the scene to every new client, and a socket closed
        # with that unread resets the connection (TCP RST), which can drop the message before Meshcat reads it.
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                if not sock.recv(65536):
                    break
            except (socket.timeout, ConnectionError):
                break


def _frame(opcode: int, payload: bytes) -> bytes:
    """One final, client-masked websocket frame."""
    mask = os.urandom(4)
    n = len(payload)
    if n < 126:
        header = bytes([0x80 | opcode, 0x80 | n])
    elif n < 1 << 16:
        header = bytes([0x80 | opcode, 0x80 | 126]) + n.to_bytes(2, "big")
    else:
        header = bytes([0x80 | opcode, 0x80 | 127]) + n.to_bytes(8, "big")
    return header + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload))


def click_button(meshcat, name: str, timeout_s: float = 10.0) -> int:
    """Clicks Meshcat button ``name`` through the websocket; waits until Meshcat has counted it.

    Returns the new click count.  Meshcat reads its websocket on its own
    thread, so the count is polled (``GetButtonClicks``) until it grows.
    """
    before = meshcat.GetButtonClicks(name)
    send_message(meshcat.ws_url(), {"type": "button", "name": name}, timeout_s)
    deadline = time.monotonic() + timeout_s
    while meshcat.GetButtonClicks(name) == before:
        if time.monotonic() > deadline:
            raise TimeoutError(f"Meshcat did not count the click of {name!r}")
        time.sleep(0.01)
    return meshcat.GetButtonClicks(name)


def send_gamepad(meshcat, index: int, button_values, axes, timeout_s: float = 10.0) -> None:
    """Sends the browser's gamepad message (as meshcat.html does); waits until ``GetGamepad`` reports it."""
    send_message(meshcat.ws_url(), {"type": "gamepad", "name": "", "gamepad": {
        "index": int(index), "button_values": [float(v) for v in button_values],
        "axes": [float(v) for v in axes]}}, timeout_s)
    deadline = time.monotonic() + timeout_s
    while True:
        pad = meshcat.GetGamepad()
        if pad.index == index and list(pad.axes) == [float(v) for v in axes] and \
                list(pad.button_values) == [float(v) for v in button_values]:
            return
        if time.monotonic() > deadline:
            raise TimeoutError("Meshcat did not report the gamepad message")
        time.sleep(0.01)


def set_slider_from_browser(meshcat, name: str, value: float, timeout_s: float = 10.0) -> None:
    """Moves slider ``name`` as the browser does (a ``slider`` message); waits until Meshcat reports it."""
    send_message(meshcat.ws_url(), {"type": "slider", "name": name, "value": float(value)}, timeout_s)
    deadline = time.monotonic() + timeout_s
    while abs(meshcat.GetSliderValue(name) - value) > 1e-9:
        if time.monotonic() > deadline:
            raise TimeoutError(f"Meshcat did not report slider {name!r} at {value}")
        time.sleep(0.01)
