"""The markers of the paper's Fig. 12, drawn in Meshcat (live and in recordings)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Cylinder, Meshcat, MeshcatCone, MeshcatVisualizerParams, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import EventStatus, LeafSystem

from ..core.gait import SUPPORT_SIZE, Support
from ..core.polygon import Sole, sole_polygon
from ..errors import ConfigError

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
MARKER_RENDER_ORDER = 10
"""three.js render order of the COM and ZMP balls: after the robot, which they are drawn over."""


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
      ``com_height_m`` (m);
    * green ball: the simulated ZMP, on the ground;
    * small blue ball: the desired ZMP, on the ground;
    * small orange ball: the desired COM (``desired_com`` input, optional;
      hidden when unconnected);
    * magenta area: the support region, the convex hull of the grounded
      soles (each ``sole``: ``toe_m`` ahead, ``heel_m`` behind and
      ``side_m`` to each side of its foot point);
    * dark outlines: the footprints, each sole's rectangle at its foot's
      standing position (``support`` x/y).

    Inputs (m, world x/y): ``reference_com`` (2), ``simulated_zmp`` (2),
    ``desired_zmp`` (2), ``support`` (6: left x, y, right x, y, left
    grounded, right grounded) and the optional ``desired_com`` (3, x, y, z).

    The balls are drawn on top of everything (no depth test), so they show
    inside the robot.  Every object is created once, in the constructor, under ``prefix``;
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

    def __init__(self, meshcat: Meshcat, sole: Sole, com_height_m: float, *, prefix: str = "/drake/markers",
                 publish_period_s: float | None = None):
        super().__init__()
        if meshcat is None:
            raise ConfigError("WalkMarkers needs a pydrake.geometry.Meshcat")
        if publish_period_s is None:
            publish_period_s = MeshcatVisualizerParams().publish_period
        if not (math.isfinite(publish_period_s) and publish_period_s > 0):
            raise ConfigError(f"publish_period_s: must be > 0 s, got {publish_period_s}")
        self._meshcat = meshcat
        self._sole = tuple(sole)
        self._com_z = float(com_height_m)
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
        for name in ("reference_com", "simulated_zmp", "desired_zmp", "desired_com"):
            # Drawn on top of the robot (three.js: no depth test, in the transparent pass, rendered
            # last), so the balls inside mighty's body stay visible live and in recordings.
            obj = f"{P[name]}/<object>"
            m.SetProperty(obj, "material.depthTest", False)
            m.SetProperty(obj, "material.transparent", True)
            m.SetProperty(obj, "renderOrder", float(MARKER_RENDER_ORDER))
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
        sup = Support(*self.support_input.Eval(context).tolist())
        m.SetTransform(P["reference_com"], RigidTransform([ref[0], ref[1], self._com_z]), time_in_recording=t)
        m.SetTransform(P["simulated_zmp"], RigidTransform([zs[0], zs[1], 0.0]), time_in_recording=t)
        m.SetTransform(P["desired_zmp"], RigidTransform([zd[0], zd[1], 0.0]), time_in_recording=t)
        has_com = self.desired_com_input.HasValue(context)
        if has_com:
            com = self.desired_com_input.Eval(context)
            m.SetTransform(P["desired_com"], RigidTransform(np.asarray(com, dtype=float)), time_in_recording=t)
        m.SetProperty(P["desired_com"], "visible", bool(has_com), time_in_recording=t)

        toe, heel, side = self._sole
        left, right = sup.foot_xy(0), sup.foot_xy(1)
        left_down, right_down = sup.grounded()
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
    :class:`~simreg_drake.plants.push.PushForce`'s ``external_force``) and
    ``body_poses`` (a MultibodyPlant's ``body_poses`` output): the arrow
    ends at the point ``p_BoBq_B`` (m, the body frame) of body
    ``body_index``, where :class:`~simreg_drake.plants.push.PushSpatialForce`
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
            raise ConfigError("PushArrow needs a pydrake.geometry.Meshcat")
        if not (math.isfinite(length_per_newton_m) and length_per_newton_m > 0):
            raise ConfigError(f"length_per_newton_m: must be > 0 m/N, got {length_per_newton_m}")
        if publish_period_s is None:
            publish_period_s = MeshcatVisualizerParams().publish_period
        if not (math.isfinite(publish_period_s) and publish_period_s > 0):
            raise ConfigError(f"publish_period_s: must be > 0 s, got {publish_period_s}")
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


def connect_walk_markers(builder, markers: WalkMarkers, systems: dict) -> None:
    """Wires the markers to the controller blocks of :func:`~simreg_drake.models.controller.add_walking_controller`."""
    gait, sat = systems["gait_transition"], systems["zmp_saturator"]
    builder.Connect(gait.reference_com_output, markers.reference_com_input)
    builder.Connect(systems["simulated_regulator"].simulated_zmp_output, markers.simulated_zmp_input)
    builder.Connect(sat.desired_zmp_output, markers.desired_zmp_input)
    builder.Connect(gait.support_output, markers.support_input)
    builder.Connect(systems["ip_observer"].desired_com_output, markers.desired_com_input)
