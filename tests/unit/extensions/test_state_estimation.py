"""simreg_drake.extensions.state_estimation: leg odometry from the pivot sole, the feet's forces, contact and ZMP."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw

from simreg_drake.core.gait import DOUBLE, WALKING, GaitState
from simreg_drake.extensions.state_estimation import KinematicStateEstimator
from simreg_drake.plants import mighty
from simreg_drake.plants.sensors import KINEMATIC_SIZE


@pytest.fixture(scope="module")
def robot():
    plant = mighty.make_mighty_plant()
    q0 = mighty.standing_pose(plant, plant.CreateDefaultContext(), 0.26, mighty.ANKLE_Y_M)
    return plant, q0


def _measurement(plant, q):
    instance = plant.GetModelInstanceByName("mighty")
    torso = plant.GetBodyByName(mighty.TORSO_BODY)
    m = np.empty(KINEMATIC_SIZE)
    m[0:20] = [q[plant.GetJointByName(n, instance).position_start()] for n in mighty.JOINT_NAMES]
    s = torso.floating_positions_start()
    m[20:24] = q[s:s + 4]
    return m


def _truth(plant, q):
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    soles = [plant.GetFrameByName(mighty.SOLE_FRAMES[s]).CalcPoseInWorld(ctx) for s in ("left", "right")]
    return plant.CalcCenterOfMassPositionInWorld(ctx), soles


def _gait(pivot):
    return GaitState(DOUBLE, float(pivot), 0, 0, 0, 0, 0, 0, 0, 0, WALKING, 0, 0)


def _estimator(plant, pivot, position, force_noise=0.0):
    est = KinematicStateEstimator(plant, period_s=0.001, initial_pivot=pivot, initial_pivot_position=position,
                                  contact_threshold_n=2.0, force_noise_n=force_noise)
    return est, est.CreateDefaultContext()


def _moved_pose(plant, q0):
    """q0 with the torso moved and tilted, and a knee bent: a pose whose base the estimator must recover."""
    q = q0.copy()
    torso = plant.GetBodyByName(mighty.TORSO_BODY)
    s = torso.floating_positions_start()
    X = RigidTransform(RollPitchYaw(0.02, -0.05, 0.1), [0.31, -0.07, 0.33])
    q[s:s + 4] = X.rotation().ToQuaternion().wxyz()
    q[s + 4:s + 7] = X.translation()
    q[plant.GetJointByName("right_knee_flexion").position_start()] += 0.2
    return q


def test_exact_measurement_recovers_com_and_soles_from_the_pivot(robot):
    """Exact joint angles and attitude, the pivot sole at its true place: COM and soles are the plant's."""
    plant, q0 = robot
    q = _moved_pose(plant, q0)
    com, soles = _truth(plant, q)
    est, ctx = _estimator(plant, 0, soles[0].translation())
    est.kinematic_measurement_input.FixValue(ctx, _measurement(plant, q))
    est.wrench_measurement_input.FixValue(ctx, np.zeros(6))
    est.gait_state_input.FixValue(ctx, list(_gait(0)))
    assert np.allclose(est.com_position_output.Eval(ctx), com, atol=1e-12)
    assert np.allclose(est.sole_positions_output.Eval(ctx), np.concatenate([s.translation() for s in soles]),
                       atol=1e-12)


def test_a_new_pivot_starts_where_the_estimate_put_it(robot):
    """When the gait's pivot changes, the new pivot's position is the estimate's: the COM estimate is continuous."""
    plant, q0 = robot
    q = _moved_pose(plant, q0)
    com, soles = _truth(plant, q)
    offset = np.array([0.002, -0.001, 0.0])  # the first pivot believed 2 mm off: the estimate carries it
    est, ctx = _estimator(plant, 0, soles[0].translation() + offset)
    est.kinematic_measurement_input.FixValue(ctx, _measurement(plant, q))
    est.wrench_measurement_input.FixValue(ctx, np.zeros(6))
    est.gait_state_input.FixValue(ctx, list(_gait(1)))
    before = est.com_position_output.Eval(ctx).copy()
    ctx.SetDiscreteState(est.EvalUniquePeriodicDiscreteUpdate(ctx).value())
    assert ctx.get_discrete_state_vector().GetAtIndex(0) == 1.0
    assert np.allclose(ctx.get_discrete_state_vector().get_value()[1:4], soles[1].translation() + offset)
    assert np.allclose(est.com_position_output.Eval(ctx), before, atol=1e-12)
    assert np.allclose(before, com + offset, atol=1e-12)


def test_forces_contact_and_zmp_from_the_wrenches(robot):
    """Each foot's CoP from its moments, weighted by its force; contact above max(threshold, 5 sigma)."""
    plant, q0 = robot
    com, soles = _truth(plant, q0)
    est, ctx = _estimator(plant, 0, soles[0].translation(), force_noise=1.0)
    assert est.contact_threshold_n == 5.0
    est.kinematic_measurement_input.FixValue(ctx, _measurement(plant, q0))
    est.gait_state_input.FixValue(ctx, list(_gait(0)))
    # Left: 30 N with its CoP 1 cm ahead of the sole origin (M_y = -0.3); right: 10 N, 1 cm to its left.
    est.wrench_measurement_input.FixValue(ctx, [30.0, 0.0, -0.3, 10.0, 0.1, 0.0])
    pl, pr = soles[0].translation(), soles[1].translation()
    expected = (30 * (pl[0:2] + [0.01, 0]) + 10 * (pr[0:2] + [0, 0.01])) / 40
    assert np.allclose(est.measured_zmp_output.Eval(ctx), expected, atol=1e-9)
    assert np.allclose(est.foot_normal_forces_output.Eval(ctx), [30.0, 10.0])
    assert list(est.foot_contact_output.Eval(ctx)) == [1.0, 1.0]
    est.wrench_measurement_input.FixValue(ctx, [30.0, 0.0, 0.0, 4.0, 0.0, 0.0])  # 4 N: noise, not contact
    assert list(est.foot_contact_output.Eval(ctx)) == [1.0, 0.0]
    assert np.allclose(est.measured_zmp_output.Eval(ctx), pl[0:2], atol=1e-9)
    est.wrench_measurement_input.FixValue(ctx, np.zeros(6))
    assert np.all(np.isnan(est.measured_zmp_output.Eval(ctx)))


def test_the_kinematics_do_not_depend_on_the_wrenches(robot):
    """No direct feedthrough from the wrenches to the COM and the soles (no algebraic loop through the IK)."""
    plant, _ = robot
    est, _ = _estimator(plant, 0, [0.0, 0.042, 0.0])
    w = est.wrench_measurement_input.get_index()
    assert not est.HasDirectFeedthrough(w, est.com_position_output.get_index())
    assert not est.HasDirectFeedthrough(w, est.sole_positions_output.get_index())
    assert est.HasDirectFeedthrough(w, est.measured_zmp_output.get_index())
