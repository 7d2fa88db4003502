"""simreg_drake.plants.contact_zmp: center_of_pressure and ContactZmpSensor (measured ZMP, foot forces, contact)."""

import numpy as np
import pytest
from pydrake.geometry import Box, HalfSpace, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from simreg_drake.errors import SimregError
from simreg_drake.plants.contact_zmp import ContactZmpSensor, center_of_pressure
from tests.helpers.plants import add_box_on_ground
from tests.helpers.systems import feedthrough, ports

G = 9.81  # MultibodyPlant's default gravity


def test_center_of_pressure_of_vertical_forces():
    """Vertical forces only: the ZMP is their force-weighted mean, the total their sum."""
    points = np.array([[0.1, 0.0, 0.0], [-0.1, 0.0, 0.0], [0.0, 0.05, 0.0]])
    forces = np.array([[0.0, 0.0, 10.0], [0.0, 0.0, 10.0], [0.0, 0.0, 20.0]])
    zmp, total = center_of_pressure(points, forces)
    assert total == pytest.approx(40.0)
    assert np.allclose(zmp, [0.0, 0.025])
    zmp, total = center_of_pressure(np.array([[0.0, 0.0, 0.0], [0.1, 0.2, 0.0]]),
                                    np.array([[0.0, 0.0, 30.0], [0.0, 0.0, 10.0]]))
    assert total == pytest.approx(40.0) and np.allclose(zmp, [0.025, 0.05])


def test_center_of_pressure_without_load_is_nan():
    """No load (zero or pulling forces): the ZMP is NaN and the total is what the forces sum to."""
    points = np.array([[0.0, 0.0, 0.0], [0.1, 0.2, 0.0]])
    zmp, total = center_of_pressure(points, np.zeros((2, 3)))
    assert total == 0.0 and np.all(np.isnan(zmp))
    zmp, total = center_of_pressure(points, np.array([[0.0, 0.0, -5.0], [0.0, 0.0, -5.0]]))
    assert total == pytest.approx(-10.0) and np.all(np.isnan(zmp))


def test_center_of_pressure_moment_of_tangential_forces():
    """Tangential forces at contact points above the plane shift the ZMP by -h f_t / f_z (both axes)."""
    zmp, _ = center_of_pressure(np.array([[0.0, 0.0, 0.02]]), np.array([[1.0, -2.0, 10.0]]))
    assert np.allclose(zmp, [-0.002, 0.004])
    zmp, _ = center_of_pressure(np.array([[0.0, 0.0, 0.02]]), np.array([[1.0, -2.0, 10.0]]), ground_z=0.02)
    assert np.allclose(zmp, [0.0, 0.0])
    zmp, _ = center_of_pressure(np.array([[0.0, 0.0, 0.01]]), np.array([[2.0, 0.0, 20.0]]))
    assert zmp[0] == pytest.approx(-0.001)


def two_feet_on_ground(masses=(1.0, 3.0), y=(0.1, -0.1), threshold=1.0):
    """Two boxes ('left', 'right' feet) resting on four corner spheres each, with a ContactZmpSensor."""
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="sap"),
                                 builder)
    friction = CoulombFriction(1.0, 1.0)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", friction)
    bodies = []
    for name, m in zip(("left", "right"), masses):
        body = plant.AddRigidBody(name, SpatialInertia(m, np.zeros(3), UnitInertia.SolidBox(0.08, 0.06, 0.02)))
        for dx in (-0.04, 0.04):
            for dy in (-0.03, 0.03):
                plant.RegisterCollisionGeometry(body, RigidTransform([dx, dy, -0.01]), Sphere(0.002),
                                                f"{name}{dx}{dy}", friction)
        plant.RegisterVisualGeometry(body, RigidTransform(), Box(0.08, 0.06, 0.02), name, [1, 1, 1, 1])
        bodies.append(body)
    plant.Finalize()
    sensor = builder.AddSystem(ContactZmpSensor(plant, [bodies[0]], [bodies[1]], contact_threshold_n=threshold))
    builder.Connect(plant.get_contact_results_output_port(), sensor.contact_results_input)
    sim = Simulator(builder.Build())
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    for body, yk in zip(bodies, y):
        plant.SetFreeBodyPose(pc, body, RigidTransform([0.0, yk, 0.012]))
    return plant, bodies, sensor, sim


@pytest.fixture(scope="module")
def feet():
    return two_feet_on_ground()


def test_sensor_ports_and_feedthrough(feet):
    """contact_results -> measured_zmp, foot_normal_forces, foot_contact (2), each fed through."""
    _, _, sensor, _ = feet
    assert ports(sensor) == ([("contact_results", 0)],
                             [("measured_zmp", 2), ("foot_normal_forces", 2), ("foot_contact", 2)])
    assert all(feedthrough(sensor).values())


def test_sensor_two_feet_at_rest(feet):
    """Two feet at rest: each foot carries its weight, both in contact, the ZMP under the COM."""
    plant, _, sensor, sim = feet
    sim.AdvanceTo(0.5)
    ctx = sim.get_context()
    sc = sensor.GetMyContextFromRoot(ctx)
    assert sensor.foot_normal_forces_output.Eval(sc) == pytest.approx([1.0 * G, 3.0 * G], rel=1e-3)
    assert list(sensor.foot_contact_output.Eval(sc)) == [1.0, 1.0]
    com = plant.CalcCenterOfMassPositionInWorld(plant.GetMyContextFromRoot(ctx))
    assert np.allclose(sensor.measured_zmp_output.Eval(sc), com[0:2], atol=1e-4)
    assert sensor.measured_zmp_output.Eval(sc)[1] == pytest.approx(-0.05, abs=1e-4)


def test_sensor_without_load():
    """A foot in the air: no force, no contact, and with no foot loaded the measured ZMP is NaN."""
    plant, bodies, sensor, sim = two_feet_on_ground()
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    plant.SetFreeBodyPose(pc, bodies[1], RigidTransform([0.0, -0.1, 0.5]))
    sc = sensor.GetMyContextFromRoot(sim.get_context())
    sim.AdvanceTo(0.2)
    assert sensor.foot_normal_forces_output.Eval(sc)[1] == 0.0
    assert list(sensor.foot_contact_output.Eval(sc)) == [1.0, 0.0]
    plant.SetFreeBodyPose(pc, bodies[0], RigidTransform([0.0, 0.1, 0.5]))
    plant.SetFreeBodyPose(pc, bodies[1], RigidTransform([0.0, -0.1, 0.5]))
    sim.AdvanceTo(0.21)  # the discrete plant's contact results are sampled at its steps
    assert list(sensor.foot_normal_forces_output.Eval(sc)) == [0.0, 0.0]
    assert np.all(np.isnan(sensor.measured_zmp_output.Eval(sc)))


def test_sensor_contact_threshold():
    """A foot counts as on the ground only above the threshold: 1 kg (9.8 N) is not in contact at 20 N."""
    plant, _, sensor, sim = two_feet_on_ground(threshold=20.0)
    sim.AdvanceTo(0.3)
    assert list(sensor.foot_contact_output.Eval(sensor.GetMyContextFromRoot(sim.get_context()))) == [0.0, 1.0]


def test_contact_threshold_must_be_positive(feet):
    """A non-positive contact threshold is refused naming it."""
    plant, bodies, _, _ = feet
    with pytest.raises(SimregError, match="^contact_threshold_n"):
        ContactZmpSensor(plant, [bodies[0]], [], contact_threshold_n=0.0)


def test_sensor_measures_a_resting_box_as_one_foot():
    """A resting box as the only (left) foot: its weight, left contact only, the ZMP under its COM."""
    builder = DiagramBuilder()
    plant, body = add_box_on_ground(builder)
    sensor = builder.AddSystem(ContactZmpSensor(plant, [body], [], contact_threshold_n=1.0))
    builder.Connect(plant.get_contact_results_output_port(), sensor.contact_results_input)
    sim = Simulator(builder.Build())
    plant.SetFreeBodyPose(plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), body,
                          RigidTransform([0.0, 0.0, 0.012]))
    sim.AdvanceTo(1.0)
    ctx = sim.get_context()
    sc = sensor.GetMyContextFromRoot(ctx)
    forces = sensor.foot_normal_forces_output.Eval(sc)
    assert forces[0] == pytest.approx(2.0 * G, rel=1e-3) and forces[1] == 0.0
    assert list(sensor.foot_contact_output.Eval(sc)) == [1.0, 0.0]
    com = plant.CalcCenterOfMassPositionInWorld(plant.GetMyContextFromRoot(ctx))
    assert np.allclose(sensor.measured_zmp_output.Eval(sc), com[:2], atol=1e-4)
