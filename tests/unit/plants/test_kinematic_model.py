"""The compiled tree kernels (simreg_drake.core.kinematic_tree) against Drake's MultibodyPlant on mighty."""

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces, PrismaticJoint, SpatialInertia

from simreg_drake.core import kinematic_tree as kt
from simreg_drake.errors import ConfigError
from simreg_drake.plants import mighty
from simreg_drake.plants.kinematic_model import kinematic_tree, tree_frame


@pytest.fixture(scope="module")
def plant():
    return mighty.make_mighty_plant()


def _states(plant, n=8, seed=3):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = np.zeros(plant.num_positions())
        quat = rng.normal(size=4)
        q[0:4] = quat / np.linalg.norm(quat)
        q[4:7] = rng.normal(size=3) * 0.3
        q[7:] = rng.normal(size=plant.num_positions() - 7) * 0.5
        yield q, rng.normal(size=plant.num_velocities()), rng.normal(size=plant.num_velocities())


def test_tree_layout(plant):
    """Parents before children, mighty's 26 bodies (the sole and hand links welded), Drake's q and v sizes."""
    tree, index = kinematic_tree(plant)
    assert len(tree.parent) == plant.num_bodies() - 1
    assert all(p < b for b, p in enumerate(tree.parent))
    assert (tree.nq, tree.nv) == (plant.num_positions(), plant.num_velocities())
    assert list(tree.joint).count(kt.FLOATING) == 1 and list(tree.joint).count(kt.WELD) == 4
    assert tree.mass.sum() == pytest.approx(plant.CalcTotalMass(plant.CreateDefaultContext()), rel=1e-14)


def test_kinematics_match_drake(plant):
    """Poses, Jacobians, bias accelerations and qdot of the sole and torso frames and of the COM, to 1e-13."""
    tree, index = kinematic_tree(plant)
    ctx = plant.CreateDefaultContext()
    W, kV = plant.world_frame(), JacobianWrtVariable.kV
    frames = [plant.GetFrameByName(n) for n in (mighty.LEFT_SOLE_FRAME, mighty.RIGHT_SOLE_FRAME)]
    frames.append(plant.GetBodyByName(mighty.TORSO_BODY).body_frame())
    for q, v, _ in _states(plant):
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, v)
        R, p, h, o = kt.poses(tree, q)
        w, vo = kt.velocities(tree, R, p, h, o, v)
        alpha, ao = kt.accelerations(tree, p, h, o, w, v, np.zeros(tree.nv))
        for frame in frames:
            body, R_BF, p_BF = tree_frame(plant, index, frame)
            R_WF, p_WF = kt.frame_pose(R, p, body, R_BF, p_BF)
            X = frame.CalcPoseInWorld(ctx)
            np.testing.assert_allclose(R_WF, X.rotation().matrix(), atol=1e-13)
            np.testing.assert_allclose(p_WF, X.translation(), atol=1e-13)
            np.testing.assert_allclose(kt.frame_jacobian(tree, h, o, body, p_WF),
                                       plant.CalcJacobianSpatialVelocity(ctx, kV, frame, np.zeros(3), W, W),
                                       atol=1e-13)
            A = plant.CalcBiasSpatialAcceleration(ctx, kV, frame, np.zeros(3), W, W)
            np.testing.assert_allclose(alpha[body], A.rotational(), atol=1e-12)
            np.testing.assert_allclose(kt.point_acceleration(alpha, ao, w, p, body, p_WF), A.translational(),
                                       atol=1e-12)
        np.testing.assert_allclose(kt.com_position(tree, R, p), plant.CalcCenterOfMassPositionInWorld(ctx),
                                   atol=1e-14)
        np.testing.assert_allclose(kt.com_jacobian(tree, R, p, h, o),
                                   plant.CalcJacobianCenterOfMassTranslationalVelocity(ctx, kV, W, W), atol=1e-14)
        np.testing.assert_allclose(kt.com_acceleration(tree, R, p, w, alpha, ao),
                                   plant.CalcBiasCenterOfMassTranslationalAcceleration(ctx, kV, W, W), atol=1e-13)
        np.testing.assert_array_equal(kt.velocity_to_qdot(tree, q, v), plant.MapVelocityToQDot(ctx, v))


def test_dynamics_match_drake(plant):
    """Inverse dynamics with gravity (rotor inertias included) and the angular momentum about the COM."""
    tree, _ = kinematic_tree(plant)
    ctx = plant.CreateDefaultContext()
    for q, v, vdot in _states(plant):
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, v)
        R, p, h, o = kt.poses(tree, q)
        w, vo = kt.velocities(tree, R, p, h, o, v)
        alpha, ao = kt.accelerations(tree, p, h, o, w, v, vdot)
        forces = MultibodyForces(plant)
        plant.CalcForceElementsContribution(ctx, forces)
        np.testing.assert_allclose(kt.inverse_dynamics(tree, R, p, h, o, w, alpha, ao, vdot),
                                   plant.CalcInverseDynamics(ctx, vdot, forces), atol=1e-12)
        com = plant.CalcCenterOfMassPositionInWorld(ctx)
        np.testing.assert_allclose(kt.angular_momentum(tree, R, p, w, vo, com),
                                   plant.CalcSpatialMomentumInWorldAboutPoint(ctx, com).rotational(), atol=1e-13)


def test_other_joints_refused():
    """A prismatic joint is not a tree these kernels know: ConfigError naming it."""
    plant = MultibodyPlant(0.0)
    body = plant.AddRigidBody("slider", SpatialInertia.SolidSphereWithMass(1.0, 0.1))
    plant.AddJoint(PrismaticJoint("rail", plant.world_frame(), body.body_frame(), [1.0, 0.0, 0.0]))
    plant.Finalize()
    with pytest.raises(ConfigError, match="rail"):
        kinematic_tree(plant)
