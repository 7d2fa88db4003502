"""simreg_drake.plants.joint_friction and the plant's joint damping and rotor inertia (full_body fields)."""

import math

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from simreg_drake.config import FullBodyConfig
from simreg_drake.errors import ConfigError
from simreg_drake.plants import mighty
from simreg_drake.plants.full_body import add_mighty_dynamic_plant
from simreg_drake.plants.joint_friction import JointFriction, coulomb_friction_torque


def _plant(**fields):
    builder = DiagramBuilder()
    plant, _, instance = add_mighty_dynamic_plant(builder, FullBodyConfig(**fields))
    return builder, plant, instance


def test_coulomb_friction_torque_at_known_rates():
    """-tau_c tanh(v / v_s): opposes the motion, tau_c tanh(2) at twice the regularising speed, 0 at rest."""
    tau = coulomb_friction_torque([0.1, -0.1, 0.0, 5.0], [0.2, 0.2, 0.2, 0.08], 0.05)
    assert tau[0] == pytest.approx(-0.2 * math.tanh(2.0))
    assert tau[1] == pytest.approx(0.2 * math.tanh(2.0))
    assert tau[2] == 0.0
    assert tau[3] == pytest.approx(-0.08, rel=1e-9)


def test_joint_friction_in_the_plant_is_the_fraction_of_each_stall_torque():
    """With 3 % Coulomb friction each joint's generalized force at 1 rad/s is -0.03 x its effort limit (x tanh(20))."""
    builder, plant, instance = _plant(joint_coulomb_friction_fraction=0.03, joint_coulomb_speed_radps=0.05)
    diagram = builder.Build()
    friction = diagram.GetSubsystemByName("joint_friction")
    ctx = diagram.CreateDefaultContext()
    plant_ctx = plant.GetMyMutableContextFromRoot(ctx)
    v = np.zeros(plant.num_velocities())
    knee = plant.GetJointByName("left_knee_flexion")
    ankle = plant.GetJointByName("left_ankle_flexion")
    v[knee.velocity_start()] = 1.0
    v[ankle.velocity_start()] = -0.02
    plant.SetVelocities(plant_ctx, v)
    tau = friction.generalized_force_output.Eval(friction.GetMyContextFromRoot(ctx))
    limit_knee = plant.GetJointActuatorByName("left_knee_flexion_motor").effort_limit()
    limit_ankle = plant.GetJointActuatorByName("left_ankle_flexion_motor").effort_limit()
    assert tau[knee.velocity_start()] == pytest.approx(-0.03 * limit_knee * math.tanh(20.0))
    assert tau[ankle.velocity_start()] == pytest.approx(0.03 * limit_ankle * math.tanh(0.4))
    assert limit_ankle == pytest.approx(2.785, abs=1e-3)  # mighty's own asymmetry: the left ankle's RE-max21
    others = np.delete(tau, [knee.velocity_start(), ankle.velocity_start()])
    assert np.all(others == 0.0)


def test_no_friction_system_by_default():
    """The default plant has no Coulomb friction system and no joint damping."""
    builder, plant, _ = _plant()
    diagram = builder.Build()
    assert not diagram.HasSubsystemNamed("joint_friction")
    assert all(plant.GetJointByName(n).default_damping() == 0.0 for n in mighty.JOINT_NAMES)


def test_joint_damping_is_drakes_viscous_joint_damping():
    """joint_damping_nms_per_rad sets every joint's damping: the plant's generalized force at a rate is -b v."""
    from pydrake.multibody.tree import MultibodyForces
    _, plant, _ = _plant(joint_damping_nms_per_rad=0.05)
    assert all(plant.GetJointByName(n).default_damping() == 0.05 for n in mighty.JOINT_NAMES)
    ctx = plant.CreateDefaultContext()
    hip = plant.GetJointByName("right_hip_flexion")
    v = np.zeros(plant.num_velocities())
    v[hip.velocity_start()] = 2.0
    plant.SetVelocities(ctx, v)
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    forces = MultibodyForces(plant)
    plant.CalcForceElementsContribution(ctx, forces)
    assert forces.generalized_forces()[hip.velocity_start()] == pytest.approx(-0.05 * 2.0)


def test_rotor_inertia_is_reflected_through_the_gear_ratio():
    """The plant's mass matrix holds G^2 (rotor + gear inertia) from mighty.ztk (0.0133 kg m^2 at a hip); without
    rotor_inertia it does not."""
    _, plant, _ = _plant()
    _, bare, _ = _plant(rotor_inertia=False)
    hip = plant.GetJointByName("left_hip_flexion").velocity_start()
    motor = plant.GetJointActuatorByName("left_hip_flexion_motor")
    assert motor.default_gear_ratio() == 120.0
    reflected = 120.0 ** 2 * (4.99e-7 + 4.27e-7)  # RE-max24-belt: rotor + gear inertia, gear 120
    assert motor.default_reflected_inertia() == pytest.approx(reflected)
    M = plant.CalcMassMatrix(plant.CreateDefaultContext())
    M0 = bare.CalcMassMatrix(bare.CreateDefaultContext())
    assert M[hip, hip] - M0[hip, hip] == pytest.approx(reflected)


def test_joint_friction_refuses_bad_arguments():
    """A speed <= 0 or a wrong number of torques is refused."""
    builder, plant, instance = _plant()
    joints = [plant.GetJointByName(n) for n in mighty.JOINT_NAMES]
    with pytest.raises(ConfigError, match="speed_radps"):
        JointFriction(plant, instance, joints, np.zeros(20), 0.0)
    with pytest.raises(ConfigError, match="tau_c"):
        JointFriction(plant, instance, joints, np.zeros(3), 0.05)
