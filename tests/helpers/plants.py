"""Helpers for tests of plant sensors: a small MultibodyPlant resting on the ground."""

import numpy as np
from pydrake.geometry import HalfSpace, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, CoulombFriction, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia


def add_box_on_ground(builder, mass_kg=2.0, com_offset_m=(0.01, -0.02)):
    """A 0.1 x 0.1 x 0.02 m box of ``mass_kg`` (COM offset (x, y) in its frame) on four corner spheres over a
    ground half space, in a 1 ms SAP plant added to ``builder`` and finalized; returns (plant, body)."""
    plant, _ = AddMultibodyPlant(MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="sap"),
                                 builder)
    inertia = SpatialInertia(mass_kg, np.array([com_offset_m[0], com_offset_m[1], 0.0]),
                             UnitInertia.SolidBox(0.1, 0.1, 0.02))
    body = plant.AddRigidBody("box", inertia)
    friction = CoulombFriction(1.0, 1.0)
    plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(), HalfSpace(), "ground", friction)
    for dx in (-0.05, 0.05):
        for dy in (-0.05, 0.05):
            plant.RegisterCollisionGeometry(body, RigidTransform([dx, dy, -0.01]), Sphere(0.002), f"c{dx}{dy}",
                                            friction)
    plant.Finalize()
    return plant, body
