"""Reading a Meshcat ``StaticHtml()`` page back: its msgpack commands, the scene, the recorded animation."""

import base64
import re

import msgpack
import numpy as np

_DATA_URL = re.compile(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)')

TYPED_ARRAYS = {0x12: np.uint8, 0x15: np.int32, 0x16: np.uint32, 0x17: np.float32}
"""Meshcat's msgpack extension codes of JavaScript typed arrays (little-endian) and their dtypes."""


def _ext_hook(code, data):
    dtype = TYPED_ARRAYS.get(code)
    if dtype is None:
        return msgpack.ExtType(code, data)
    return np.frombuffer(data, dtype=np.dtype(dtype).newbyteorder("<")).copy()


def static_html_commands(html: str) -> list[dict]:
    """The Meshcat commands embedded in a ``Meshcat.StaticHtml()`` page, in order.

    Each is a dict such as ``{"type": "set_transform", "path": ..., "matrix": [16 floats,
    column-major]}``, ``set_object``, ``set_property`` (``property``, ``value``) or
    ``set_animation`` (``animations``: per path, the recorded tracks).  The page holds them as
    base64 msgpack ``data:`` URLs; typed arrays (mesh vertices, line points) come back as numpy
    arrays.  No network, no browser.
    """
    return [msgpack.unpackb(base64.b64decode(payload), raw=False, strict_map_key=False, ext_hook=_ext_hook)
            for payload in _DATA_URL.findall(html)]


def scene(meshcat):
    """(last transform (4 x 4) by path, last property value by (path, property)) of a Meshcat's scene."""
    transforms, properties = {}, {}
    for c in static_html_commands(meshcat.StaticHtml()):
        if c["type"] == "set_transform":
            transforms[c["path"]] = np.array(c["matrix"]).reshape(4, 4).T
        elif c["type"] == "set_property":
            properties[(c["path"], c["property"])] = c["value"]
    return transforms, properties


def animation_clips(html: str) -> dict:
    """{path: {track name (e.g. ``.position``, ``.visible``): keys}} of a page's recorded animation."""
    return {a["path"]: {t["name"]: t["keys"] for t in a["clip"]["tracks"]}
            for c in static_html_commands(html) if c.get("type") == "set_animation" for a in c["animations"]}
