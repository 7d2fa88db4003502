"""The full-body pieces that work today: measured ZMP, measured COM, mighty standing in Drake's physics."""

import dataclasses
import warnings

import numpy as np
import pytest
from pydrake.geometry import Box, HalfSpace, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from simreg_drake.com_estimator import ComEstimator
from simreg_drake.config import mighty_walk_config
from simreg_drake.contact_zmp import ContactZmpSensor, center_of_pressure
from simreg_drake.errors import SimregError


def test_center_of_pressure_weights_points_by_normal_force():
    """The ZMP of forces on the ground is their normal-force-weighted mean; no load gives NaN."""
    points = np.array([[0.0, 0.0, 0.0], [0.1, 0.2, 0.0]])
    forces = np.array([[0.0, 0.0, 30.0], [0.0, 0.0, 10.0]])
    zmp, total = center_of_pressure(points, forces)
    assert total == pytest.approx(40.0)
    assert np.allclose(zmp, [0.025, 0.05])
    zmp, total = center_of_pressure(points, np.zeros((2, 3)))
    assert total == 0.0 and np.all(np.isnan(zmp))


def test_center_of_pressure_accounts_for_tangential_forces_above_ground():
    """A tangential force applied above the plane shifts the ZMP by its moment: x = -h f_x / f_z."""
    zmp, _ = center_of_pressure(np.array([[0.0, 0.0, 0.01]]), np.array([[2.0, 0.0, 20.0]]))
    assert zmp[0] == pytest.approx(-0.001)


def _box_on_ground(mass=2.0, com_offset=(0.01, -0.02)):
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="sap"),
                                 builder)
    inertia = SpatialInertia(mass, np.array([com_offset[0], com_offset[1], 0.0]),
                             UnitInertia.SolidBox(0.1, 0.1, 0.02))
    body = plant.AddRigidBody("box", inertia)
    friction = CoulombFriction(1.0, 1.0)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", friction)
    for dx in (-0.05, 0.05):
        for dy in (-0.05, 0.05):
            plant.RegisterCollisionGeometry(body, RigidTransform([dx, dy, -0.01]), Sphere(0.002),
                                            f"c{dx}{dy}", friction)
    plant.RegisterVisualGeometry(body, RigidTransform(), Box(0.1, 0.1, 0.02), "v", [1, 1, 1, 1])
    plant.Finalize()
    sensor = builder.AddSystem(ContactZmpSensor(plant, [body], [], contact_threshold_n=1.0))
    builder.Connect(plant.get_contact_results_output_port(), sensor.contact_results_input)
    estimator = builder.AddSystem(ComEstimator(plant, [plant.GetModelInstanceByName("DefaultModelInstance")]))
    builder.Connect(plant.get_state_output_port(), estimator.plant_state_input)
    diagram = builder.Build()
    sim = Simulator(diagram)
    plant.SetFreeBodyPose(plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), body,
                          RigidTransform([0.0, 0.0, 0.012]))
    return plant, body, sensor, estimator, sim


def test_contact_zmp_sensor_measures_a_resting_box():
    """A box resting on four corner spheres: normal force = weight, measured ZMP under its COM."""
    plant, body, sensor, estimator, sim = _box_on_ground()
    sim.AdvanceTo(1.0)
    ctx = sim.get_context()
    forces = sensor.foot_normal_forces_output.Eval(sensor.GetMyContextFromRoot(ctx))
    assert forces[0] == pytest.approx(2.0 * 9.81, rel=1e-3)
    assert forces[1] == 0.0
    contact = sensor.foot_contact_output.Eval(sensor.GetMyContextFromRoot(ctx))
    assert list(contact) == [1.0, 0.0]
    zmp = sensor.measured_zmp_output.Eval(sensor.GetMyContextFromRoot(ctx))
    com = plant.CalcCenterOfMassPositionInWorld(plant.GetMyContextFromRoot(ctx))
    assert np.allclose(zmp, com[:2], atol=1e-4)


def test_com_estimator_matches_the_plant():
    """ComEstimator's COM position and velocity equal the plant's own COM computations."""
    plant, body, sensor, estimator, sim = _box_on_ground()
    sim.AdvanceTo(0.05)  # still settling: a non-zero velocity
    ctx = sim.get_context()
    pc = plant.GetMyContextFromRoot(ctx)
    ec = estimator.GetMyContextFromRoot(ctx)
    p = plant.CalcCenterOfMassPositionInWorld(pc)
    v = plant.CalcCenterOfMassTranslationalVelocityInWorld(pc)
    assert np.allclose(estimator.com_position_output.Eval(ec), p)
    assert np.allclose(estimator.com_state_output.Eval(ec), [p[0], p[1], v[0], v[1]])


def test_contact_threshold_must_be_positive():
    """A non-positive contact threshold is refused with the field name."""
    plant, body, *_ = _box_on_ground()
    with pytest.raises(SimregError, match="contact_threshold_n"):
        ContactZmpSensor(plant, [body], [], contact_threshold_n=0.0)


def test_mighty_stands_in_full_dynamics():
    """With no command mighty stands 1.5 s on its PD servos: no fall, COM within 5 mm of the start."""
    from simreg_drake.full_body import run_mighty_dynamic_walk
    config = dataclasses.replace(mighty_walk_config(), steps=0).validate()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = run_mighty_dynamic_walk(config, 1.5)
    assert not r.fell, r.fall_reason
    drift = np.linalg.norm(r.com_position[-1, :2] - r.com_position[0, :2])
    assert drift < 5e-3
    assert np.min(r.torso_z) > 0.95 * r.standing_torso_height_m
    # Both feet carry the robot and the measured ZMP stays between them.
    loaded = np.all(np.isfinite(r.measured_zmp), axis=1)
    assert loaded[-1]
    assert np.max(np.abs(r.measured_zmp[loaded][-500:, 1])) < 0.042
