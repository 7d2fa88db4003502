"""The small humanoid "mighty" in Drake: its URDF, how to load it, a standing pose.

The model is ``models/mighty.urdf`` (the repository's ``models/`` folder,
installed as ``simreg_drake/plants/urdf``) in the ROS-style package
``simreg_drake_models`` (``models/package.xml``), written by
``tools/make_mighty_urdf.py`` from the authors' RoKi model of the robot.

Frames and units: SI units (m, kg, rad, N m) throughout. World z is up and
x is forward. At the zero pose (every joint at 0, the torso frame at the world
origin, unrotated) every link frame is aligned with the world and sits on its
joint's axis; the sole frames are then 0.3667 m below the torso frame.

The floating torso body is :data:`TORSO_BODY`; Drake gives it a quaternion
floating base, so a plant holding only mighty has 7 + 20 = 27 positions and
26 velocities. Each revolute joint has an actuator of the same name plus
``_motor``, whose effort limit is its motor's stall torque.

The sole frames :data:`LEFT_SOLE_FRAME` and :data:`RIGHT_SOLE_FRAME` lie on the
bottom face of each sole, directly below the ankle-pitch axis, x forward and z
up. The sole is the box ``SOLE_HEEL_M`` behind to ``SOLE_TOE_M`` ahead of that
frame, ``SOLE_HALF_WIDTH_M`` to each side, ``SOLE_THICKNESS_M`` thick; it is the
model's only collision geometry.
"""

from __future__ import annotations

import math
import numbers
from pathlib import Path
from typing import Mapping

import numpy as np
from pydrake.autodiffutils import ExtractGradient, ExtractValue, InitializeAutoDiff
from pydrake.math import RigidTransform
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.multibody.parsing import PackageMap, Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, ModelInstanceIndex
from pydrake.solvers import Solve
from pydrake.systems.framework import Context

from ..errors import ConfigError, ModelFilesNotFoundError, StandingPoseError



def _find_models_dir() -> Path:
    """The models shipped inside the installed package (``plants/urdf``), else the checkout's ``models/``."""
    here = Path(__file__).resolve().parent
    packaged = here / "urdf"
    if (packaged / "package.xml").is_file():
        return packaged
    return here.parent.parent / "models"


MODELS_DIR: Path = _find_models_dir()
"""Folder holding ``package.xml`` and ``mighty.urdf``."""

MODELS_PACKAGE = "simreg_drake_models"
MIGHTY_URDF_URL = "package://simreg_drake_models/mighty.urdf"
MODEL_NAME = "mighty"
"""Name of the model instance that :func:`add_mighty` creates (before any prefix)."""

TORSO_BODY = "body"
LEFT_SOLE_FRAME = "left_sole"
RIGHT_SOLE_FRAME = "right_sole"
SOLE_FRAMES = {"left": LEFT_SOLE_FRAME, "right": RIGHT_SOLE_FRAME}
FOOT_BODIES = {"left": "left_ankle_abduction_link", "right": "right_ankle_abduction_link"}
"""The bodies that carry each foot's mass (the sole frames are welded to them)."""

LEFT_LEG_JOINTS = (
    "left_hip_flexion",
    "left_hip_abduction",
    "left_knee_rotation",
    "left_knee_flexion",
    "left_ankle_flexion",
    "left_ankle_abduction",
)
RIGHT_LEG_JOINTS = tuple(name.replace("left_", "right_", 1) for name in LEFT_LEG_JOINTS)
LEFT_ARM_JOINTS = (
    "left_shoulder_flexion",
    "left_shoulder_abduction",
    "left_elbow_rotation",
    "left_elbow_flexion",
)
RIGHT_ARM_JOINTS = tuple(name.replace("left_", "right_", 1) for name in LEFT_ARM_JOINTS)
LEG_JOINTS = {"left": LEFT_LEG_JOINTS, "right": RIGHT_LEG_JOINTS}
"""Leg joints per side, hip to ankle."""
ARM_JOINTS = {"left": LEFT_ARM_JOINTS, "right": RIGHT_ARM_JOINTS}
"""Arm joints per side, shoulder to elbow."""
JOINT_NAMES = LEFT_ARM_JOINTS + LEFT_LEG_JOINTS + RIGHT_ARM_JOINTS + RIGHT_LEG_JOINTS
"""The 20 revolute joints in model order (as in the URDF)."""

# Sole box in its sole frame [m] and the ankle-pitch axis height above it.
SOLE_TOE_M = 0.0564
SOLE_HEEL_M = 0.0426
SOLE_HALF_WIDTH_M = 0.036
SOLE_THICKNESS_M = 0.0092
ANKLE_HEIGHT_M = 0.0577
ANKLE_Y_M = 0.042
"""Lateral distance of each ankle (and sole frame) from the midline at the zero pose (m)."""
ZERO_POSE_TORSO_HEIGHT_M = 0.3667
"""Height of the torso frame above the soles at the zero pose."""

ARM_NEUTRAL_ANGLES: Mapping[str, float] = {
    **{f"{side}_shoulder_flexion": 0.0 for side in ("left", "right")},
    **{f"{side}_shoulder_abduction": 0.1 for side in ("left", "right")},
    **{f"{side}_elbow_rotation": 0.0 for side in ("left", "right")},
    **{f"{side}_elbow_flexion": 0.2 for side in ("left", "right")},
}
"""Arms hanging at the sides [rad], clear of the 0 rad joint limits: upper arms
0.1 rad out from the torso, elbows bent 0.2 rad (with the elbow rotation at 0
the elbow bends sideways, toward the torso), so each hand hangs about 5 mm
outward of where it is at the zero pose."""


def add_mighty_package(package_map: PackageMap) -> None:
    """Register the ``simreg_drake_models`` package (:data:`MODELS_DIR`).

    Does nothing if the package is already registered at the same folder.

    Raises:
        ModelFilesNotFoundError: ``MODELS_DIR/package.xml`` does not exist.
        ConfigError: the package name is registered at another folder.
    """
    package_xml = MODELS_DIR / "package.xml"
    if not package_xml.is_file():
        raise ModelFilesNotFoundError(f"no package.xml in the models folder {MODELS_DIR}")
    if package_map.Contains(MODELS_PACKAGE):
        registered = Path(package_map.GetPath(MODELS_PACKAGE)).resolve()
        if registered != MODELS_DIR.resolve():
            raise ConfigError(
                f"package {MODELS_PACKAGE!r} is already registered at {registered}, "
                f"not at {MODELS_DIR}"
            )
        return
    package_map.AddPackageXml(str(package_xml))


def add_mighty(plant: MultibodyPlant, *, model_name_prefix: str = "", urdf_path: str = "") -> ModelInstanceIndex:
    """Parse mighty from :data:`MIGHTY_URDF_URL` (or ``urdf_path``) into ``plant``; return its instance.

    The instance is named ``mighty`` (``<prefix>::mighty`` with a
    ``model_name_prefix``). The torso is left free: Drake gives it a
    quaternion floating base when the plant is finalized. If ``plant`` is
    registered with a SceneGraph, the visual and sole collision geometry is
    registered too.

    ``urdf_path`` (the config's ``mighty_urdf``): a URDF file of mighty to
    load instead of the bundled one, with the same robot, joint, link and
    frame names (its ``package://simreg_drake_models/`` meshes resolve to
    the bundled ones).

    Raises:
        ConfigError: ``plant`` is already finalized; ``urdf_path`` does not
            exist, does not parse, or is not mighty (a joint, body or frame
            missing).
        ModelFilesNotFoundError: the models folder is missing.
    """
    if plant.is_finalized():
        raise ConfigError("add_mighty needs a MultibodyPlant that is not finalized yet")
    parser = Parser(plant, model_name_prefix) if model_name_prefix else Parser(plant)
    add_mighty_package(parser.package_map())
    if not urdf_path:
        (instance,) = parser.AddModelsFromUrl(MIGHTY_URDF_URL)
        return instance
    path = Path(urdf_path)
    if not path.is_file():
        raise ConfigError(f"mighty_urdf: no such file: {urdf_path}")
    try:
        instances = parser.AddModels(str(path))
    except Exception as e:  # Drake reports parse errors as RuntimeError with the file and line
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ConfigError(f"mighty_urdf: {urdf_path} does not parse as a robot model: {first}") from None
    if len(instances) != 1:
        raise ConfigError(f"mighty_urdf: {urdf_path} must hold one robot, got {len(instances)}")
    (instance,) = instances
    name = plant.GetModelInstanceName(instance)
    if name.split("::")[-1] != MODEL_NAME:
        raise ConfigError(f"mighty_urdf: {urdf_path} is not mighty: robot name {name!r}, expected {MODEL_NAME!r}")
    for joint in JOINT_NAMES:
        if not plant.HasJointNamed(joint, instance):
            raise ConfigError(f"mighty_urdf: {urdf_path} is not mighty: it has no joint {joint!r}")
    for frame in (LEFT_SOLE_FRAME, RIGHT_SOLE_FRAME):
        if not plant.HasFrameNamed(frame, instance):
            raise ConfigError(f"mighty_urdf: {urdf_path} is not mighty: it has no frame {frame!r}")
    if not plant.HasBodyNamed(TORSO_BODY, instance):
        raise ConfigError(f"mighty_urdf: {urdf_path} is not mighty: it has no body {TORSO_BODY!r}")
    return instance


def _is_finite_number(value: object) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _checked_plant_context(plant: MultibodyPlant, context: Context) -> Context:
    """``context`` if it is ``plant``'s context, else ``plant``'s in a root context."""
    try:
        plant.ValidateContext(context)
        return context
    except RuntimeError:
        pass
    try:
        return plant.GetMyContextFromRoot(context)
    except RuntimeError as error:
        raise ConfigError("context is neither the plant's context nor its diagram's") from error


def _com_function(plant: MultibodyPlant, model_instance: ModelInstanceIndex):
    """q -> p_WCcm of ``model_instance`` (world frame, m), for a MathematicalProgram.

    Drake's ComPositionConstraint accepts only the COM of all instances; this
    one takes mighty's alone, with its gradient from the COM Jacobian.
    """
    context = plant.CreateDefaultContext()
    world = plant.world_frame()

    def com(q):
        if q.dtype != object:
            plant.SetPositions(context, q)
            return plant.CalcCenterOfMassPositionInWorld(context, [model_instance])
        plant.SetPositions(context, ExtractValue(q).reshape(-1))
        p_WC = plant.CalcCenterOfMassPositionInWorld(context, [model_instance])
        J = plant.CalcJacobianCenterOfMassTranslationalVelocity(
            context, [model_instance], JacobianWrtVariable.kQDot, world, world
        )
        return InitializeAutoDiff(p_WC, J @ ExtractGradient(q))

    return com


def standing_pose(
    plant: MultibodyPlant,
    context: Context,
    com_height_m: float,
    foot_y_m: float,
    *,
    model_instance: ModelInstanceIndex | None = None,
    arm_angles: Mapping[str, float] | None = None,
) -> np.ndarray:
    """A nominal standing pose of mighty, solved by inverse kinematics.

    The pose has the torso upright and facing +x, both soles flat on the
    ground plane z = 0 with their sole frames at world (0, +foot_y_m, 0)
    (left) and (0, -foot_y_m, 0) (right), and mighty's center of mass at
    world (0, 0, com_height_m): over the midpoint of the feet, at the x of the
    sole frames (below the ankle-pitch axes). The arms are held at
    ``arm_angles`` (default :data:`ARM_NEUTRAL_ANGLES`); the legs are solved,
    within the joint limits.

    Args:
        plant: a finalized plant holding mighty with its floating torso.
        context: the plant's context, or a root context of its diagram; it is
            only read (for the positions of other model instances, kept
            as they are) and is not modified. The solve uses the plant's
            default parameters (masses, geometry).
        com_height_m: COM height above the ground [m]; 0.27 m is the seed
            paper's pendulum length. With the feet at +-0.045 m the joint
            limits allow about 0.23 m (knees bent) to 0.292 m (legs almost
            straight; the straight-leg COM height is 0.293 m).
        foot_y_m: lateral distance of each sole frame from the feet midpoint
            [m]; at least SOLE_HALF_WIDTH_M so the soles do not overlap; the
            zero pose has 0.042 m, the seed paper 0.045 m.
        model_instance: mighty's instance; default the one named ``mighty``.
        arm_angles: angles [rad] of some or all of the 8 arm joints; the others
            keep their :data:`ARM_NEUTRAL_ANGLES`.

    Returns:
        The plant's full generalized position vector q (``plant.num_positions()``);
        mighty's torso quaternion is exactly (1, 0, 0, 0).

    Raises:
        ConfigError: a bad argument (not finite, out of range, unknown arm
            joint or arm angle outside its limits, plant not finalized or
            without mighty, torso not a quaternion floating base).
        StandingPoseError: no pose within the joint limits meets the request
            (e.g. a COM height above what the straight legs reach).
    """
    if not plant.is_finalized():
        raise ConfigError("standing_pose needs a finalized MultibodyPlant")
    plant_context = _checked_plant_context(plant, context)
    if not _is_finite_number(com_height_m) or com_height_m <= 0:
        raise ConfigError(f"com_height_m must be a positive finite number, got {com_height_m!r}")
    if not _is_finite_number(foot_y_m):
        raise ConfigError(f"foot_y_m must be a finite number, got {foot_y_m!r}")
    if foot_y_m < SOLE_HALF_WIDTH_M:
        raise ConfigError(
            f"foot_y_m = {foot_y_m} m puts the soles over each other "
            f"(each sole is {SOLE_HALF_WIDTH_M} m to each side of its frame)"
        )
    if model_instance is None:
        if not plant.HasModelInstanceNamed(MODEL_NAME):
            raise ConfigError(f"the plant has no model instance named {MODEL_NAME!r}")
        model_instance = plant.GetModelInstanceByName(MODEL_NAME)
    if not plant.HasBodyNamed(TORSO_BODY, model_instance):
        raise ConfigError(f"model instance {plant.GetModelInstanceName(model_instance)!r} is not mighty")
    torso = plant.GetBodyByName(TORSO_BODY, model_instance)
    if not (torso.is_floating_base_body() and torso.has_quaternion_dofs()):
        raise ConfigError("mighty's torso must be a floating base body with a quaternion")
    arms = dict(ARM_NEUTRAL_ANGLES)
    for name, angle in (arm_angles or {}).items():
        if name not in arms:
            raise ConfigError(f"{name!r} is not an arm joint of mighty")
        joint = plant.GetJointByName(name, model_instance)
        lower, upper = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
        if not (_is_finite_number(angle) and lower <= angle <= upper):
            raise ConfigError(f"{name} = {angle!r} rad is outside its limits [{lower}, {upper}]")
        arms[name] = float(angle)

    # Initial guess: the caller's positions, mighty crouched over its feet.
    guess_context = plant.CreateDefaultContext()
    plant.SetPositions(guess_context, plant.GetPositions(plant_context))
    crouch = {"hip_flexion": 0.3, "knee_flexion": 0.6, "ankle_flexion": 0.3}
    for name in JOINT_NAMES:
        joint = plant.GetJointByName(name, model_instance)
        part = name.split("_", 1)[1]
        joint.set_angle(guess_context, arms.get(name, crouch.get(part, 0.0)))
    plant.SetFreeBodyPose(guess_context, torso, RigidTransform())
    p_WC = plant.CalcCenterOfMassPositionInWorld(guess_context, [model_instance])
    p_WT = np.array([-p_WC[0], -p_WC[1], com_height_m - p_WC[2]])
    plant.SetFreeBodyPose(guess_context, torso, RigidTransform(p_WT))
    q_guess = plant.GetPositions(guess_context)

    ik = InverseKinematics(plant, with_joint_limits=True)
    q = ik.q()
    prog = ik.get_mutable_prog()
    world = plant.world_frame()
    # Each sole frame: its origin on the ground point, its x axis along world x
    # and its y axis level; six well-conditioned equalities that fix its pose
    # (an OrientationConstraint with a zero angle bound is satisfied only to
    # about 1e-3 rad).
    for side, sign in (("left", 1.0), ("right", -1.0)):
        sole = plant.GetFrameByName(SOLE_FRAMES[side], model_instance)
        p_W = np.array([0.0, sign * foot_y_m, 0.0])
        ik.AddPositionConstraint(sole, np.zeros(3), world, p_W, p_W)
        free_x = np.array([-np.inf, 0.0, 0.0])
        ik.AddPositionConstraint(sole, [0.05, 0.0, 0.0], world, p_W + free_x, p_W - free_x)
        free_xy = np.array([-np.inf, -np.inf, 0.0])
        ik.AddPositionConstraint(sole, [0.0, 0.03, 0.0], world, p_W + free_xy, p_W - free_xy)
    # The torso is the floating base: upright and facing +x is its quaternion.
    base = list(range(torso.floating_positions_start(), torso.floating_positions_start() + 7))
    prog.AddBoundingBoxConstraint([1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], q[base[:4]])
    com_target = np.array([0.0, 0.0, com_height_m])
    prog.AddConstraint(
        _com_function(plant, model_instance), com_target, com_target, q,
        description="mighty COM position in world",
    )
    # The legs are solved, near the crouch; every other position stays put.
    legs = [
        plant.GetJointByName(name, model_instance).position_start()
        for name in LEFT_LEG_JOINTS + RIGHT_LEG_JOINTS
    ]
    for i in sorted(set(range(plant.num_positions())) - set(base) - set(legs)):
        prog.AddBoundingBoxConstraint(q_guess[i], q_guess[i], q[i])
    prog.AddQuadraticErrorCost(1e-2 * np.eye(len(legs)), q_guess[legs], q[legs])
    prog.SetInitialGuess(q, q_guess)

    result = Solve(prog)
    if not result.is_success():
        raise StandingPoseError(
            f"no standing pose with the COM at {com_height_m} m and the feet at "
            f"+-{foot_y_m} m within mighty's joint limits "
            f"({result.get_solver_id().name()}: {result.get_solution_result()})"
        )
    return result.GetSolution(q)


def torso_z_index(plant: MultibodyPlant, model_instance: ModelInstanceIndex | None = None) -> int:
    """Index in the plant's positions q of the torso's height (the floating base's z, m)."""
    instance = plant.GetModelInstanceByName(MODEL_NAME) if model_instance is None else model_instance
    torso = plant.GetBodyByName(TORSO_BODY, instance)
    # A quaternion floating base's positions are [qw, qx, qy, qz, x, y, z].
    return torso.floating_positions_start() + 6


def make_mighty_plant(urdf_path: str = "") -> MultibodyPlant:
    """A finalized continuous MultibodyPlant holding only mighty (27 positions, 26 velocities).

    ``urdf_path``: a URDF of mighty instead of the bundled one (the config's ``mighty_urdf``).
    """
    plant = MultibodyPlant(0.0)
    add_mighty(plant, urdf_path=urdf_path)
    plant.Finalize()
    return plant


def task_jacobians(plant: MultibodyPlant, context: Context, sole_frames, torso_frame, com_instances=None):
    """(J_com (3, nv), J_left (6, nv), J_right (6, nv), J_torso (6, nv)) at ``context``'s positions.

    The whole-body COM's translational Jacobian (of ``com_instances``, all
    instances when None) and the spatial velocity Jacobians (rotational
    rows first) of the two sole frames' and the torso frame's origins, with
    respect to the generalized velocities v, measured and expressed in the
    world frame: the tasks of the IK observer and of the feed-forward.
    """
    W, kV = plant.world_frame(), JacobianWrtVariable.kV
    if com_instances is None:
        J_com = plant.CalcJacobianCenterOfMassTranslationalVelocity(context, kV, W, W)
    else:
        J_com = plant.CalcJacobianCenterOfMassTranslationalVelocity(context, list(com_instances), kV, W, W)
    zero = np.zeros(3)
    J_l = plant.CalcJacobianSpatialVelocity(context, kV, sole_frames[0], zero, W, W)
    J_r = plant.CalcJacobianSpatialVelocity(context, kV, sole_frames[1], zero, W, W)
    J_b = plant.CalcJacobianSpatialVelocity(context, kV, torso_frame, zero, W, W)
    return J_com, J_l, J_r, J_b
