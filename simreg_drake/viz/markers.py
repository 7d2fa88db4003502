"""The markers of the paper's Fig. 12, drawn in Meshcat (live and in recordings)."""

from __future__ import annotations

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.geometry import Box, Cylinder, Meshcat, MeshcatCone, MeshcatVisualizerParams, Rgba, Sphere
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import EventStatus, LeafSystem

from ..core.gait import SUPPORT_SIZE, Support, support_region
from ..core.polygon import Sole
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
GOAL_Z_M = 0.003
"""Height of the goal arrow's centre above the ground (m): over the support region and the footprints."""
GOAL_SHAFT_M = (0.10, 0.012)
"""The goal arrow's shaft (m): length from the goal point along its yaw, width."""
GOAL_HEAD_M = (0.035, 0.04)
"""The goal arrow's head (m): length beyond the shaft, width at its base."""
GOAL_THICKNESS_M = 0.002
GOAL_DISC_RADIUS_M = 0.015
"""A disc at the goal point itself, the arrow's tail."""
MAX_FAN_TRIANGLES = 6
"""Triangles of the double-support region's fan: the hull of two rectangles has at most 8 vertices."""
_MIN_SCALE = 1e-6
MARKER_RENDER_ORDER = 10
"""three.js render order of the COM and ZMP balls: after the robot, which they are drawn over."""

UNIT_TRIANGLE = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
"""The unit right triangle's vertices (x, y), counter-clockwise: the fan's mesh before its affine map."""


def _rot_z(R2: np.ndarray) -> RotationMatrix:
    """The 3-D rotation about z of a proper 2-D rotation matrix."""
    return RotationMatrix(np.array([[R2[0, 0], R2[0, 1], 0.0], [R2[1, 0], R2[1, 1], 0.0], [0.0, 0.0, 1.0]]))


def flat_prism(outline_xy, thickness: float):
    """(vertices (3, 2n), faces (3, m) int32) of a convex outline extruded down from z = 0 to -``thickness``.

    ``outline_xy`` (n, 2), counter-clockwise seen from +z; the top face at
    z = 0 faces up, the bottom down, the sides out (for
    ``Meshcat.SetTriangleMesh``).
    """
    xy = np.asarray(outline_xy, dtype=float)
    n = len(xy)
    top = np.column_stack([xy, np.zeros(n)])
    bottom = np.column_stack([xy, np.full(n, -float(thickness))])
    faces = [(0, i, i + 1) for i in range(1, n - 1)]  # top fan, CCW from above
    faces += [(n, n + i + 1, n + i) for i in range(1, n - 1)]  # bottom, CCW from below
    for i in range(n):
        j = (i + 1) % n
        faces += [(i, n + i, n + j), (i, n + j, j)]
    return np.asfortranarray(np.vstack([top, bottom]).T), np.asfortranarray(np.array(faces, dtype=np.int32).T)


def sole_box_transform(pose, sole: Sole, z: float = SUPPORT_Z_M - 0.5 * SUPPORT_THICKNESS_M) -> RigidTransform:
    """Pose of a sole's box (a ``Box(toe + heel, 2 side, ...)``, centred) for a foot pose (x, y, yaw; m, m, rad).

    The box's centre is (toe - heel) / 2 ahead of the foot point along the
    yaw, at height ``z`` (m); its x axis along the yaw.  At yaw 0 the
    rotation is the identity, exactly.
    """
    toe, heel, _ = sole
    yaw = float(pose[2])
    dx = 0.5 * (toe - heel)
    c, s = math.cos(yaw), math.sin(yaw)
    return RigidTransform(RotationMatrix.MakeZRotation(yaw),
                          [float(pose[0]) + c * dx, float(pose[1]) + s * dx, float(z)])


def footprint_transform(pose, z: float = FOOTPRINT_Z_M) -> RigidTransform:
    """Pose of a footprint outline (drawn around its foot point in the sole's frame) for a foot pose (x, y, yaw)."""
    return RigidTransform(RotationMatrix.MakeZRotation(float(pose[2])), [float(pose[0]), float(pose[1]), float(z)])


def goal_transform(goal_pose, z: float = GOAL_Z_M) -> RigidTransform:
    """Pose of the goal arrow (its x axis along the arrow, the goal point at its origin) for a goal (x, y, yaw)."""
    return RigidTransform(RotationMatrix.MakeZRotation(float(goal_pose[2])),
                          [float(goal_pose[0]), float(goal_pose[1]), float(z)])


def parallelogram_transforms(origin, sides):
    """(X_outer, scale (3,), X_inner) so that outer * scale * inner maps the unit square onto the parallelogram.

    The unit square [0, 1]^2 goes to origin + sides @ [a, b]: sides = U S V^T
    (singular value decomposition, U and V^T proper rotations), so a rotation
    V^T, a non-uniform scale S and a rotation U plus the translation: rigid
    transforms and a ``scale`` property, both of which Meshcat records.  A
    reflection (det(sides) < 0) is avoided by swapping the sides, which
    spans the same parallelogram (and the same triangle, origin + the two
    sides, for :func:`triangle_transforms`), so the z scale stays +1 and
    the faces keep facing up.
    """
    A = np.asarray(sides, dtype=float)
    if np.linalg.det(A) < 0.0:
        A = A[:, ::-1]  # same parallelogram, counter-clockwise sides
    U, S, Vt = np.linalg.svd(A)
    if np.linalg.det(U) < 0.0:  # det(A) >= 0: U and Vt are both improper; flip both
        U[:, 1] *= -1.0
        Vt[1, :] *= -1.0
    if np.linalg.det(Vt) < 0.0:  # only for a degenerate A (S[1] = 0): that row does not count
        Vt[1, :] *= -1.0
    X_outer = RigidTransform(_rot_z(U), [float(origin[0]), float(origin[1]), 0.0])
    scale = [max(float(S[0]), _MIN_SCALE), max(float(S[1]), _MIN_SCALE), 1.0]
    return X_outer, scale, RigidTransform(_rot_z(Vt))


def triangle_transforms(a, b, c):
    """(X_outer, scale (3,), X_inner): outer * scale * inner maps :data:`UNIT_TRIANGLE` onto triangle a, b, c.

    The affine map p -> a + [b - a, c - a] p of the unit right triangle,
    decomposed as in :func:`parallelogram_transforms` (rotation, ``scale``
    property, rotation: recordable).  For a counter-clockwise a, b, c the
    unit vertices (0, 0), (1, 0), (0, 1) go to a, b, c; for a clockwise one
    (a reflection) to a, c, b: the same triangle, without a negative scale.
    """
    a = np.asarray(a, dtype=float)[:2]
    return parallelogram_transforms(a, np.column_stack([np.asarray(b, dtype=float)[:2] - a,
                                                        np.asarray(c, dtype=float)[:2] - a]))


def affine_matrix(X_outer: RigidTransform, scale, X_inner: RigidTransform) -> np.ndarray:
    """The 4 x 4 matrix X_outer * diag(scale, 1) * X_inner that Meshcat draws for the three nested frames."""
    return X_outer.GetAsMatrix4() @ np.diag([*map(float, scale), 1.0]) @ X_inner.GetAsMatrix4()


def fan_triangles(polygon) -> np.ndarray:
    """The fan of a convex polygon ((n, 2), m) from its vertex 0: (n - 2, 3, 2), triangles (v0, v_i, v_i+1).

    The triangles cover the polygon exactly, without overlap, in its
    orientation (counter-clockwise for a hull of
    :func:`~simreg_drake.core.polygon.convex_hull`).
    """
    P = np.asarray(polygon, dtype=float).reshape(-1, 2)
    if len(P) < 3:
        return np.zeros((0, 3, 2))
    return np.array([[P[0], P[i], P[i + 1]] for i in range(1, len(P) - 1)])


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
      ``side_m`` to each side of its foot point, turned by its yaw);
    * dark outlines: the footprints, each sole's rectangle at its foot's
      standing pose (``support`` x/y and yaw);
    * green arrow: the goal pose (``goal_pose`` input, optional), a disc at
      the goal point and an arrow along its yaw; hidden when unconnected.

    Inputs (m, world x/y; rad): ``reference_com`` (2), ``simulated_zmp`` (2),
    ``desired_zmp`` (2), ``support`` (:data:`~simreg_drake.core.gait.SUPPORT_SIZE`,
    a :class:`~simreg_drake.core.gait.Support`: left x, y, right x, y, left
    grounded, right grounded, left yaw, right yaw), the optional
    ``desired_com`` (3, x, y, z) and the optional ``goal_pose`` (3, x, y,
    yaw).

    The balls are drawn on top of everything (no depth test), so they show
    inside the robot.  Every object is created once, in the constructor, under ``prefix``;
    the publish events only move them (``SetTransform``), scale them
    (``SetProperty`` "scale") and switch them on and off (``SetProperty``
    "visible"), always with ``time_in_recording``, so a recording started
    with ``Meshcat.StartRecording`` (or ``MeshcatVisualizer.StartRecording``,
    which records into the same Meshcat animation) replays them with the
    robot.  The support region is exact and recordable: one thin magenta
    box per sole, turned by its yaw and shown while that sole is grounded,
    and in double support (the ``bridge`` group) the soles' convex hull (up to 8 vertices when the
    yaws differ) as a fan of up to :data:`MAX_FAN_TRIANGLES` triangles from
    its vertex 0 (:func:`fan_triangles`), each a thin unit right triangle
    under a rotation, a ``scale`` property and a rotation
    (:func:`triangle_transforms`); the unused triangles are hidden.  At
    yaw 0 it is the paper's region, the same picture as the former
    parallelogram bridge.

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
        - goal_pose (optional)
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
            "left_footprint": f"{p}/footprints/left",
            "right_footprint": f"{p}/footprints/right",
            "bridge": f"{p}/support/bridge",
            "goal": f"{p}/goal",
        }
        """Meshcat path of each marker (the ones moved or toggled by the publish events).

        ``bridge`` is the double-support fan's group (shown in double
        support); its triangle ``i`` (0 to :data:`MAX_FAN_TRIANGLES` - 1) is
        ``fan_{i}`` (moved and toggled), ``fan_{i}_scale`` (scaled),
        ``fan_{i}_rotation`` (turned) and ``fan_{i}_mesh`` (the unit triangle)."""
        for i in range(MAX_FAN_TRIANGLES):
            base = f"{p}/support/bridge/{i}"
            self.paths[f"fan_{i}"] = base
            self.paths[f"fan_{i}_scale"] = f"{base}/scale"
            self.paths[f"fan_{i}_rotation"] = f"{base}/scale/rotation"
            self.paths[f"fan_{i}_mesh"] = f"{base}/scale/rotation/triangle"
        self.reference_com_input = self.DeclareVectorInputPort("reference_com", 2)
        self.simulated_zmp_input = self.DeclareVectorInputPort("simulated_zmp", 2)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        self.desired_com_input = self.DeclareVectorInputPort("desired_com", 3)
        self.goal_pose_input = self.DeclareVectorInputPort("goal_pose", 3)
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
        # The fan's unit right triangle, as thin as the sole boxes, its top face at z = 0 of its frame.
        vertices, faces = flat_prism(UNIT_TRIANGLE, SUPPORT_THICKNESS_M)
        for i in range(MAX_FAN_TRIANGLES):
            m.SetTriangleMesh(P[f"fan_{i}_mesh"], vertices, faces, MAGENTA)
            m.SetProperty(P[f"fan_{i}"], "visible", False)
        outline = np.array([[toe, side], [toe, -side], [-heel, -side], [-heel, side], [toe, side]])
        vertices = np.vstack([outline.T, np.zeros(5)])
        for name in ("left_footprint", "right_footprint"):
            m.SetLine(P[name], vertices, 2.0, FOOTPRINT)
        # The goal: a disc at the goal point, a shaft and a head along +x of its frame (the goal's yaw).
        g = P["goal"]
        shaft_m, shaft_w = GOAL_SHAFT_M
        head_m, head_w = GOAL_HEAD_M
        m.SetObject(f"{g}/disc", Cylinder(GOAL_DISC_RADIUS_M, GOAL_THICKNESS_M), GREEN)
        m.SetObject(f"{g}/shaft", Box(shaft_m, shaft_w, GOAL_THICKNESS_M), GREEN)
        m.SetTransform(f"{g}/shaft", RigidTransform([0.5 * shaft_m, 0.0, 0.0]))
        head = np.array([[shaft_m, -0.5 * head_w], [shaft_m + head_m, 0.0], [shaft_m, 0.5 * head_w]])
        vertices, faces = flat_prism(head, GOAL_THICKNESS_M)
        m.SetTriangleMesh(f"{g}/head", vertices, faces, GREEN)
        m.SetTransform(f"{g}/head", RigidTransform([0.0, 0.0, 0.5 * GOAL_THICKNESS_M]))
        for name in ("left_sole", "right_sole", "bridge", "desired_com", "goal"):
            m.SetProperty(P[name], "visible", False)

    def _publish(self, context):
        m, P = self._meshcat, self.paths
        t = context.get_time()
        ref = self.reference_com_input.Eval(context)
        zs = self.simulated_zmp_input.Eval(context)
        zd = self.desired_zmp_input.Eval(context)
        support = self.support_input.Eval(context).tolist()
        sup = Support(*support)
        m.SetTransform(P["reference_com"], RigidTransform([ref[0], ref[1], self._com_z]), time_in_recording=t)
        m.SetTransform(P["simulated_zmp"], RigidTransform([zs[0], zs[1], 0.0]), time_in_recording=t)
        m.SetTransform(P["desired_zmp"], RigidTransform([zd[0], zd[1], 0.0]), time_in_recording=t)
        has_com = self.desired_com_input.HasValue(context)
        if has_com:
            com = self.desired_com_input.Eval(context)
            m.SetTransform(P["desired_com"], RigidTransform(np.asarray(com, dtype=float)), time_in_recording=t)
        m.SetProperty(P["desired_com"], "visible", bool(has_com), time_in_recording=t)
        has_goal = self.goal_pose_input.HasValue(context)
        if has_goal:
            m.SetTransform(P["goal"], goal_transform(self.goal_pose_input.Eval(context)), time_in_recording=t)
        m.SetProperty(P["goal"], "visible", bool(has_goal), time_in_recording=t)

        left_down, right_down = sup.grounded()
        for foot, name, down in ((0, "left", left_down), (1, "right", right_down)):
            pose = sup.foot_pose(foot)
            m.SetTransform(P[f"{name}_sole"], sole_box_transform(pose, self._sole), time_in_recording=t)
            m.SetProperty(P[f"{name}_sole"], "visible", down, time_in_recording=t)
            m.SetTransform(P[f"{name}_footprint"], footprint_transform(pose), time_in_recording=t)
        double = left_down and right_down
        triangles = fan_triangles(support_region(support, *self._sole)) if double else ()
        if len(triangles) > MAX_FAN_TRIANGLES:  # two rectangles' hull: at most 8 vertices
            raise ValueError(f"support region: {len(triangles) + 2} vertices, more than {MAX_FAN_TRIANGLES + 2}")
        lift = RigidTransform([0.0, 0.0, SUPPORT_Z_M])
        for i in range(MAX_FAN_TRIANGLES):
            shown = i < len(triangles)
            if shown:
                X_outer, scale, X_inner = triangle_transforms(*triangles[i])
                m.SetTransform(P[f"fan_{i}"], lift.multiply(X_outer), time_in_recording=t)
                m.SetProperty(P[f"fan_{i}_scale"], "scale", scale, time_in_recording=t)
                m.SetTransform(P[f"fan_{i}_rotation"], X_inner, time_in_recording=t)
            m.SetProperty(P[f"fan_{i}"], "visible", shown, time_in_recording=t)
        m.SetProperty(P["bridge"], "visible", double, time_in_recording=t)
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
