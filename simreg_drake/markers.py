"""The markers of the paper's Fig. 12, drawn in Meshcat (live and in recordings)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Cylinder, Meshcat, MeshcatCone, MeshcatVisualizerParams, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import EventStatus, LeafSystem

from .config import WalkConfig
from .kernels import sole_polygon
from .zmp_saturator import SUPPORT_SIZE

RED = Rgba(0.9, 0.05, 0.05, 1.0)
GREEN = Rgba(0.05, 0.8, 0.1, 1.0)
BLUE = Rgba(0.1, 0.2, 0.95, 1.0)
ORANGE = Rgba(1.0, 0.55, 0.0, 1.0)
MAGENTA = Rgba(1.0, 0.0, 1.0, 1.0)
FOOTPRINT = Rgba(0.1, 0.1, 0.1, 1.0)

SUPPORT_Z_M = 0.001
"""Height of the support region's top face above the ground (m): above the grid, below the soles' edges."""
SUPPORT_THICKNESS_M = 0.001
FOOTPRINT_Z_M = 0.0025
_MIN_SCALE = 1e-6


def _rot_z(R2: np.ndarray) -> RotationMatrix:
    """The 3-D rotation about z of a proper 2-D rotation matrix."""
    return RotationMatrix(np.array([[R2[0, 0], R2[0, 1], 0.0], [R2[1, 0], R2[1, 1], 0.0], [0.0, 0.0, 1.0]]))


def bridge_parallelogram(left_xy, right_xy, toe: float, heel: float, side: float):
    """The parallelogram that joins two equal sole rectangles into their convex hull.

    For soles R and R + d (d = right - left), hull(R u (R + d)) = R (+) [0, d]
    (Minkowski sum) = R u (R + d) u P, where P = {v- + a (v+ - v-) + b d :
    a, b in [0, 1]} and v+, v- are R's corners farthest along +-n, n
    perpendicular to d (a diagonal of R).  Returns (origin v- (2,), side
    vectors (2, 2) as columns [v+ - v-, d]), m, world x/y.
    """
    left_xy = np.asarray(left_xy, dtype=float)
    d = np.asarray(right_xy, dtype=float) - left_xy
    corners = sole_polygon(left_xy, toe, heel, side)
    n = np.array([-d[1], d[0]])
    proj = corners @ n
    v_minus, v_plus = corners[int(np.argmin(proj))], corners[int(np.argmax(proj))]
    return v_minus, np.column_stack([v_plus - v_minus, d])


def parallelogram_transforms(origin, sides):
    """(X_outer, scale (3,), X_inner) so that outer * scale * inner maps the unit square onto the parallelogram.

    The unit square [0, 1]^2 goes to origin + sides @ [a, b]: sides = U S V^T
    (singular value decomposition, U and V^T proper rotations), so a rotation
    V^T, a non-uniform scale S and a rotation U plus the translation: rigid
    transforms and a ``scale`` property, both of which Meshcat records.
    """
    A = np.asarray(sides, dtype=float)
    if np.linalg.det(A) < 0.0:
        A = A[:, ::-1]  # same parallelogram, counter-clockwise sides
    U, S, Vt = np.linalg.svd(A)
    if np.linalg.det(U) < 0.0:  # det(A) >= 0: U and Vt are both improper; flip both
        U[:, 1] *= -1.0
        Vt[1, :] *= -1.0
    X_outer = RigidTransform(_rot_z(U), [float(origin[0]), float(origin[1]), 0.0])
    scale = [max(float(S[0]), _MIN_SCALE), max(float(S[1]), _MIN_SCALE), 1.0]
    return X_outer, scale, RigidTransform(_rot_z(Vt))


class WalkMarkers(LeafSystem):
    """The markers of Fig. 12 in a Meshcat scene, for live viewing and recordings.

    * red ball: the referential COM (eq. 11), at the pendulum height
      ``com_height_m``;
    * green ball: the simulated ZMP, on the ground;
    * small blue ball: the desired ZMP, on the ground;
    * small orange ball: the desired COM (``desired_com`` input, optional;
      hidden when unconnected);
    * magenta area: the support region, the convex hull of the grounded
      soles (each sole is ``sole_toe_m`` ahead, ``sole_heel_m`` behind and
      ``sole_side_m`` to each side of its foot point);
    * dark outlines: the footprints, each sole's rectangle at its foot's
      standing position (``support`` x/y).

    Inputs (m, world x/y): ``reference_com`` (2), ``simulated_zmp`` (2),
    ``desired_zmp`` (2), ``support`` (6: left x, y, right x, y, left
    grounded, right grounded) and the optional ``desired_com`` (3, x, y, z).

    Every object is created once, in the constructor, under ``prefix``;
    the publish events only move them (``SetTransform``) and switch them on
    and off (``SetProperty`` "visible"), always with ``time_in_recording``,
    so a recording started with ``Meshcat.StartRecording`` (or
    ``MeshcatVisualizer.StartRecording``, which records into the same
    Meshcat animation) replays them with the robot.  The support region is
    exact and recordable: one thin magenta box per sole, shown while that
    sole is grounded, and in double support a parallelogram bridging them
    (see :func:`bridge_parallelogram`), drawn as a unit square under a
    rotation, a ``scale`` property and a rotation.

    Publishes every ``publish_period_s`` (default: MeshcatVisualizer's,
    so the markers land on the recording's frames) and on ForcedPublish.
    The Meshcat is the caller's: this system never creates one.  Meshcat
    calls must come from the thread that created the Meshcat.

    .. pydrake_system::

        name: WalkMarkers
        input_ports:
        - reference_com
        - simulated_zmp
        - desired_zmp
        - support
        - desired_com (optional)
    """

    def __init__(self, meshcat: Meshcat, config: WalkConfig, *, prefix: str = "/drake/markers",
                 publish_period_s: float | None = None):
        super().__init__()
        config.validate()
        if meshcat is None:
            raise ValueError("WalkMarkers needs a pydrake.geometry.Meshcat")
        if publish_period_s is None:
            publish_period_s = MeshcatVisualizerParams().publish_period
        if not (math.isfinite(publish_period_s) and publish_period_s > 0):
            raise ValueError(f"publish_period_s: must be > 0 s, got {publish_period_s}")
        self._meshcat = meshcat
        self._sole = (config.sole_toe_m, config.sole_heel_m, config.sole_side_m)
        self._com_z = config.com_height_m
        self._prefix = prefix.rstrip("/")
        p = self._prefix
        self.paths = {
            "reference_com": f"{p}/reference_com",
            "simulated_zmp": f"{p}/simulated_zmp",
            "desired_zmp": f"{p}/desired_zmp",
            "desired_com": f"{p}/desired_com",
            "left_sole": f"{p}/support/left_sole",
            "right_sole": f"{p}/support/right_sole",
            "bridge": f"{p}/support/bridge",
            "bridge_scale": f"{p}/support/bridge/scale",
            "bridge_rotation": f"{p}/support/bridge/scale/rotation",
            "bridge_square": f"{p}/support/bridge/scale/rotation/square",
            "left_footprint": f"{p}/footprints/left",
            "right_footprint": f"{p}/footprints/right",
        }
        """Meshcat path of each marker (the ones moved or toggled by the publish events)."""
        self.reference_com_input = self.DeclareVectorInputPort("reference_com", 2)
        self.simulated_zmp_input = self.DeclareVectorInputPort("simulated_zmp", 2)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        self.desired_com_input = self.DeclareVectorInputPort("desired_com", 3)
        self._create_objects()
        self.DeclarePeriodicPublishEvent(publish_period_s, 0.0, self._publish)
        self.DeclareForcedPublishEvent(self._publish)

    @property
    def prefix(self) -> str:
        return self._prefix

    def _create_objects(self) -> None:
        m, P = self._meshcat, self.paths
        m.SetObject(P["reference_com"], Sphere(0.012), RED)
        m.SetObject(P["simulated_zmp"], Sphere(0.01), GREEN)
        m.SetObject(P["desired_zmp"], Sphere(0.006), BLUE)
        m.SetObject(P["desired_com"], Sphere(0.008), ORANGE)
        toe, heel, side = self._sole
        sole_box = Box(toe + heel, 2.0 * side, SUPPORT_THICKNESS_M)
        for name in ("left_sole", "right_sole"):
            m.SetObject(P[name], sole_box, MAGENTA)
        m.SetObject(P["bridge_square"], Box(1.0, 1.0, SUPPORT_THICKNESS_M), MAGENTA)
        m.SetTransform(P["bridge_square"], RigidTransform([0.5, 0.5, 0.0]))
        outline = np.array([[toe, side], [toe, -side], [-heel, -side], [-heel, side], [toe, side]])
        vertices = np.vstack([outline.T, np.zeros(5)])
        for name in ("left_footprint", "right_footprint"):
            m.SetLine(P[name], vertices, 2.0, FOOTPRINT)
        for name in ("left_sole", "right_sole", "bridge", "desired_com"):
            m.SetProperty(P[name], "visible", False)

    def _publish(self, context):
        m, P = self._meshcat, self.paths
        t = context.get_time()
        ref = self.reference_com_input.Eval(context)
        zs = self.simulated_zmp_input.Eval(context)
        zd = self.desired_zmp_input.Eval(context)
        sup = self.support_input.Eval(context)
        m.SetTransform(P["reference_com"], RigidTransform([ref[0], ref[1], self._com_z]), time_in_recording=t)
        m.SetTransform(P["simulated_zmp"], RigidTransform([zs[0], zs[1], 0.0]), time_in_recording=t)
        m.SetTransform(P["desired_zmp"], RigidTransform([zd[0], zd[1], 0.0]), time_in_recording=t)
        has_com = self.desired_com_input.HasValue(context)
        if has_com:
            com = self.desired_com_input.Eval(context)
            m.SetTransform(P["desired_com"], RigidTransform(np.asarray(com, dtype=float)), time_in_recording=t)
        m.SetProperty(P["desired_com"], "visible", bool(has_com), time_in_recording=t)

        toe, heel, side = self._sole
        left, right = sup[0:2], sup[2:4]
        left_down, right_down = bool(sup[4] > 0.5), bool(sup[5] > 0.5)
        # A sole box's centre is (toe - heel) / 2 ahead of its foot point.
        dx = 0.5 * (toe - heel)
        z = SUPPORT_Z_M - 0.5 * SUPPORT_THICKNESS_M
        for name, xy, down in (("left", left, left_down), ("right", right, right_down)):
            m.SetTransform(P[f"{name}_sole"], RigidTransform([xy[0] + dx, xy[1], z]), time_in_recording=t)
            m.SetProperty(P[f"{name}_sole"], "visible", down, time_in_recording=t)
            m.SetTransform(P[f"{name}_footprint"], RigidTransform([xy[0], xy[1], FOOTPRINT_Z_M]),
                           time_in_recording=t)
        X_outer, scale, X_inner = parallelogram_transforms(*bridge_parallelogram(left, right, toe, heel, side))
        X_outer = RigidTransform(X_outer.rotation(), X_outer.translation() + [0.0, 0.0, z])
        m.SetTransform(P["bridge"], X_outer, time_in_recording=t)
        m.SetProperty(P["bridge_scale"], "scale", scale, time_in_recording=t)
        m.SetTransform(P["bridge_rotation"], X_inner, time_in_recording=t)
        m.SetProperty(P["bridge"], "visible", left_down and right_down, time_in_recording=t)
        return EventStatus.Succeeded()

    def delete(self) -> None:
        """Removes every marker from the Meshcat scene."""
        self._meshcat.Delete(self._prefix)



PUSH_COLOR = Rgba(1.0, 0.85, 0.0, 1.0)


class PushArrow(LeafSystem):
    """An arrow in Meshcat for the push force, its tip at the pushed point (live and in recordings).

    Inputs: ``push_force`` (N, world x/y; e.g.
    :class:`~simreg_drake.push.PushForce`'s ``external_force``) and
    ``body_poses`` (a MultibodyPlant's ``body_poses`` output): the arrow
    ends at the point ``p_BoBq_B`` (m, the body frame) of body
    ``body_index``, where :class:`~simreg_drake.push.PushSpatialForce`
    applies the force, and points along it, ``length_per_newton_m`` long
    per newton.  It is hidden while the force is zero.  Publishes only
    (periodic, ``publish_period_s``, and forced).

    .. pydrake_system::

        name: PushArrow
        input_ports:
        - push_force
        - body_poses
    """

    def __init__(self, meshcat: Meshcat, body_index, p_BoBq_B=(0.0, 0.0, 0.0), *,
                 length_per_newton_m: float = 0.02, path: str = "/drake/markers/push",
                 publish_period_s: float | None = None):
        super().__init__()
        if meshcat is None:
            raise ValueError("PushArrow needs a pydrake.geometry.Meshcat")
        if not (math.isfinite(length_per_newton_m) and length_per_newton_m > 0):
            raise ValueError(f"length_per_newton_m: must be > 0 m/N, got {length_per_newton_m}")
        if publish_period_s is None:
            publish_period_s = MeshcatVisualizerParams().publish_period
        if not (math.isfinite(publish_period_s) and publish_period_s > 0):
            raise ValueError(f"publish_period_s: must be > 0 s, got {publish_period_s}")
        self._meshcat = meshcat
        self._body = int(body_index)
        self._p_BoBq_B = np.asarray(p_BoBq_B, dtype=float).reshape(3)
        self._m_per_n = float(length_per_newton_m)
        p = path.rstrip("/")
        self.paths = {"arrow": p, "shaft_scale": f"{p}/shaft_scale", "shaft": f"{p}/shaft_scale/shaft",
                      "head": f"{p}/head"}
        """Meshcat paths: ``arrow`` (moved and toggled), its ``shaft_scale`` (scaled to the length)."""
        self.push_force_input = self.DeclareVectorInputPort("push_force", 2)
        self.body_poses_input = self.DeclareAbstractInputPort(
            "body_poses", AbstractValue.Make([RigidTransform()]))
        self._head_m = 0.015
        P = self.paths
        # The arrow's frame: z along the force, origin at the tail.  The shaft is a unit
        # cylinder on [0, 1] in z under a scaled frame; the head's apex is at the tip.
        meshcat.SetObject(P["shaft"], Cylinder(0.003, 1.0), PUSH_COLOR)
        meshcat.SetTransform(P["shaft"], RigidTransform([0.0, 0.0, 0.5]))
        meshcat.SetObject(P["head"], MeshcatCone(self._head_m, 0.007, 0.007), PUSH_COLOR)
        meshcat.SetProperty(P["arrow"], "visible", False)
        self.DeclarePeriodicPublishEvent(publish_period_s, 0.0, self._publish)
        self.DeclareForcedPublishEvent(self._publish)

    def arrow_pose(self, force_xy, X_WB: RigidTransform):
        """(X_WA, shaft length m) of the arrow for a force (N, world x/y) on a body at X_WB; None for no force."""
        f = np.array([float(force_xy[0]), float(force_xy[1]), 0.0])
        norm = float(np.linalg.norm(f))
        if not norm > 0.0:
            return None
        u = f / norm
        tip = X_WB.multiply(self._p_BoBq_B)
        length = norm * self._m_per_n
        tail = tip - u * (length + self._head_m)
        return RigidTransform(RotationMatrix.MakeFromOneVector(u, 2), tail), length

    def _publish(self, context):
        m, P = self._meshcat, self.paths
        t = context.get_time()
        pose = self.arrow_pose(self.push_force_input.Eval(context),
                               self.body_poses_input.Eval(context)[self._body])
        if pose is not None:
            X_WA, length = pose
            m.SetTransform(P["arrow"], X_WA, time_in_recording=t)
            m.SetProperty(P["shaft_scale"], "scale", [1.0, 1.0, max(length, _MIN_SCALE)], time_in_recording=t)
            # MeshcatCone's apex is at its origin and it opens along +z: flip it to point along the arrow.
            m.SetTransform(P["head"], RigidTransform(RotationMatrix.MakeXRotation(math.pi),
                                                     [0.0, 0.0, length + self._head_m]), time_in_recording=t)
        m.SetProperty(P["arrow"], "visible", pose is not None, time_in_recording=t)
        return EventStatus.Succeeded()


# ----------------------------------------------------------------------------
# Reading a Meshcat.StaticHtml() file back (checks and tests)


def _unpack(buf: bytes, i: int):
    """One msgpack value from buf at i: (value, next index). Ext values come back as (code, bytes)."""
    b = buf[i]
    i += 1
    if b <= 0x7F:
        return b, i
    if b >= 0xE0:
        return b - 0x100, i
    if 0x80 <= b <= 0x8F:
        return _unpack_map(buf, i, b & 0x0F)
    if 0x90 <= b <= 0x9F:
        return _unpack_array(buf, i, b & 0x0F)
    if 0xA0 <= b <= 0xBF:
        n = b & 0x1F
        return buf[i:i + n].decode("utf-8"), i + n
    if b == 0xC0:
        return None, i
    if b in (0xC2, 0xC3):
        return b == 0xC3, i
    if b in (0xC4, 0xC5, 0xC6):  # bin 8/16/32
        size = {0xC4: 1, 0xC5: 2, 0xC6: 4}[b]
        n = int.from_bytes(buf[i:i + size], "big")
        i += size
        return bytes(buf[i:i + n]), i + n
    if b in (0xC7, 0xC8, 0xC9):  # ext 8/16/32
        size = {0xC7: 1, 0xC8: 2, 0xC9: 4}[b]
        n = int.from_bytes(buf[i:i + size], "big")
        i += size
        return (buf[i], bytes(buf[i + 1:i + 1 + n])), i + 1 + n
    if b == 0xCA:
        return float(np.frombuffer(buf[i:i + 4], ">f4")[0]), i + 4
    if b == 0xCB:
        return float(np.frombuffer(buf[i:i + 8], ">f8")[0]), i + 8
    if 0xCC <= b <= 0xCF:  # uint 8..64
        size = 1 << (b - 0xCC)
        return int.from_bytes(buf[i:i + size], "big"), i + size
    if 0xD0 <= b <= 0xD3:  # int 8..64
        size = 1 << (b - 0xD0)
        return int.from_bytes(buf[i:i + size], "big", signed=True), i + size
    if 0xD4 <= b <= 0xD8:  # fixext 1..16
        n = 1 << (b - 0xD4)
        return (buf[i], bytes(buf[i + 1:i + 1 + n])), i + 1 + n
    if b in (0xD9, 0xDA, 0xDB):  # str 8/16/32
        size = {0xD9: 1, 0xDA: 2, 0xDB: 4}[b]
        n = int.from_bytes(buf[i:i + size], "big")
        i += size
        return buf[i:i + n].decode("utf-8"), i + n
    if b in (0xDC, 0xDD):
        size = 2 if b == 0xDC else 4
        return _unpack_array(buf, i + size, int.from_bytes(buf[i:i + size], "big"))
    if b in (0xDE, 0xDF):
        size = 2 if b == 0xDE else 4
        return _unpack_map(buf, i + size, int.from_bytes(buf[i:i + size], "big"))
    raise ValueError(f"msgpack: unknown type byte 0x{b:02x} at {i - 1}")


def _unpack_array(buf, i, n):
    out = []
    for _ in range(n):
        v, i = _unpack(buf, i)
        out.append(v)
    return out, i


def _unpack_map(buf, i, n):
    out = {}
    for _ in range(n):
        k, i = _unpack(buf, i)
        v, i = _unpack(buf, i)
        out[k if not isinstance(k, list) else tuple(k)] = v
    return out, i


def static_html_commands(html: str) -> list[dict]:
    """The Meshcat commands embedded in a ``Meshcat.StaticHtml()`` page, in order.

    Each is a dict such as ``{"type": "set_transform", "path": ...,
    "matrix": [16 floats, column-major]}``, ``set_object``,
    ``set_property`` (``property``, ``value``) or ``set_animation``
    (``animations``: per path, the recorded tracks).  Reads the page's
    base64 msgpack ``data:`` URLs; no network, no browser.
    """
    import base64
    import re

    commands = []
    for payload in re.findall(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)', html):
        value, _ = _unpack(base64.b64decode(payload), 0)
        commands.append(value)
    return commands


def connect_walk_markers(builder, markers: WalkMarkers, systems: dict) -> None:
    """Wires the markers to the controller blocks of :func:`~simreg_drake.diagram.add_walking_controller`."""
    gait, sat = systems["gait_transition"], systems["zmp_saturator"]
    builder.Connect(gait.reference_com_output, markers.reference_com_input)
    builder.Connect(systems["simulated_regulator"].simulated_zmp_output, markers.simulated_zmp_input)
    builder.Connect(sat.desired_zmp_output, markers.desired_zmp_input)
    builder.Connect(gait.support_output, markers.support_input)
    builder.Connect(systems["ip_observer"].desired_com_output, markers.desired_com_input)
