"""mighty's MultibodyPlant for the full-body model: ground contact on the soles' corners, PD servos.

Contact: Drake's discrete SAP solver, point contact, a small sphere at each
sole corner (the sole boxes themselves are kept out of contact with the
ground, so the soles touch at their four corners, as flat soles on flat
ground do), Coulomb friction ``full_body.friction``; the 20 joints are
Drake PD-controlled actuators within the URDF's effort limits.

The realistic plant (each off by default, ``full_body``): the ground of
:mod:`~simreg_drake.plants.ground` (a slope, uneven tiles), viscous joint
friction (Drake's joint damping), Coulomb joint friction
(:class:`~simreg_drake.plants.joint_friction.JointFriction`), the motors'
reflected rotor inertia taken out for comparison (``rotor_inertia``
false; the URDF carries it), and model errors set per Context
(:mod:`~simreg_drake.plants.model_errors`).
"""

import contextlib
import logging

import numpy as np

from pydrake.geometry import CollisionFilterDeclaration, GeometrySet, HalfSpace, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import JointActuatorIndex, PdControllerGains
from pydrake.systems.framework import DiagramBuilder

from ..config import FullBodyConfig
from . import mighty
from .ground import Terrain, register_ground
from .joint_friction import JointFriction


@contextlib.contextmanager
def _without_drake_message(start: str):
    """Drops Drake's log messages starting with ``start`` within ``with`` (one known, harmless message)."""
    class Drop(logging.Filter):
        def filter(self, record):
            return not record.getMessage().startswith(start)
    log, f = logging.getLogger("drake"), Drop()
    log.addFilter(f)
    try:
        yield
    finally:
        log.removeFilter(f)


def add_ground_and_sole_contacts(plant, full_body: FullBodyConfig):
    """Ground half space at z = 0 and four corner spheres under each sole; returns the sole box ids.

    Call before ``plant.Finalize()``; pass the returned sole bodies to
    :func:`exclude_sole_boxes_from_contact` afterwards.
    """
    fb = full_body
    friction = CoulombFriction(fb.friction, fb.friction)
    # The ground is rigid point contact; Drake's note that half spaces take no part in deformable
    # contact (which this plant has none of) says nothing to the user.
    with _without_drake_message("Rigid (non-deformable) half spaces"):
        terrain = Terrain.from_config(fb)
        if terrain.is_flat:
            plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", friction)
        else:
            register_ground(plant, terrain, friction)
    r = fb.contact_sphere_radius_m
    bodies = []
    for side in ("left", "right"):
        frame = plant.GetFrameByName(mighty.SOLE_FRAMES[side])
        body = frame.body()
        bodies.append(body)
        X_BF = frame.GetFixedPoseInBodyFrame()
        for dx in (mighty.SOLE_TOE_M - r, -mighty.SOLE_HEEL_M + r):
            for dy in (mighty.SOLE_HALF_WIDTH_M - r, -(mighty.SOLE_HALF_WIDTH_M - r)):
                plant.RegisterCollisionGeometry(
                    body, X_BF.multiply(RigidTransform([dx, dy, r])), Sphere(r),
                    f"{side}_sole_corner_{dx:+.4f}_{dy:+.4f}", friction)
    return bodies


def exclude_sole_boxes_from_contact(scene_graph, plant, sole_bodies) -> None:
    """Keeps the sole boxes out of contact with the ground (the corner spheres carry the soles).

    Call after ``plant.Finalize()``.
    """
    inspector = scene_graph.model_inspector()
    boxes = [g for body in sole_bodies for g in plant.GetCollisionGeometriesForBody(body)
             if not isinstance(inspector.GetShape(g), Sphere)]
    ground = plant.GetCollisionGeometriesForBody(plant.world_body())
    scene_graph.collision_filter_manager().Apply(
        CollisionFilterDeclaration().ExcludeBetween(GeometrySet(boxes), GeometrySet(ground)))


def add_mighty_dynamic_plant(builder: DiagramBuilder, full_body: FullBodyConfig, mighty_urdf: str = ""):
    """mighty's finalized discrete MultibodyPlant of the full-body model: (plant, scene_graph, instance).

    ``mighty_urdf``: a URDF of mighty instead of the bundled one.

    ``full_body.time_step_s``, SAP, point contact on the sole corner spheres
    (:func:`add_ground_and_sole_contacts`), PD-controlled actuators
    (``full_body.kp_nm_per_rad`` / ``kd_nms_per_rad``).  Joint damping
    ``full_body.joint_damping_nms_per_rad`` on every revolute joint; without
    ``full_body.rotor_inertia`` the actuators' rotor inertia is 0; with
    ``full_body.joint_coulomb_friction_fraction`` a ``joint_friction``
    (:class:`~simreg_drake.plants.joint_friction.JointFriction`) is added to
    ``builder`` and drives the plant's applied generalized force.

    Output ports not sampled (``use_sampled_output_ports=False``): the
    plant steps in the same discrete update as the controller, so every
    block of a tick reads the same measured state x_k.  Sampled, the plant
    stepped first (an unrestricted update) and the controller's update
    then read x_k+1, so the IK solved twice a tick (once for the servos
    from x_k, once for its own state from x_k+1); the contact results are
    now those of the step being taken (computed once, shared with it).
    """
    fb = full_body
    plant, scene_graph = AddMultibodyPlant(
        MultibodyPlantConfig(time_step=fb.time_step_s, discrete_contact_approximation="sap",
                             contact_model="point", use_sampled_output_ports=False), builder)
    instance = mighty.add_mighty(plant, urdf_path=mighty_urdf)
    sole_bodies = add_ground_and_sole_contacts(plant, fb)
    for i in range(plant.num_actuators()):
        plant.get_mutable_joint_actuator(JointActuatorIndex(i)).set_controller_gains(
            PdControllerGains(p=fb.kp_nm_per_rad, d=fb.kd_nms_per_rad))
    joints = [plant.GetJointByName(name, instance) for name in mighty.JOINT_NAMES]
    if fb.joint_damping_nms_per_rad > 0.0:
        for joint in joints:
            joint.set_default_damping(fb.joint_damping_nms_per_rad)
    if not fb.rotor_inertia:
        for i in range(plant.num_actuators()):
            plant.get_mutable_joint_actuator(JointActuatorIndex(i)).set_default_rotor_inertia(0.0)
    plant.Finalize()
    exclude_sole_boxes_from_contact(scene_graph, plant, sole_bodies)
    if fb.joint_coulomb_friction_fraction > 0.0:
        limits = [plant.GetJointActuatorByName(f"{name}_motor", instance).effort_limit()
                  for name in mighty.JOINT_NAMES]
        friction = builder.AddNamedSystem("joint_friction", JointFriction(
            plant, instance, joints, fb.joint_coulomb_friction_fraction * np.array(limits),
            fb.joint_coulomb_speed_radps))
        builder.Connect(plant.get_state_output_port(instance), friction.plant_state_input)
        builder.Connect(friction.generalized_force_output, plant.get_applied_generalized_force_input_port())
    return plant, scene_graph, instance
