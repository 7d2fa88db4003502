"""simreg_drake.blocks.ik_observer: the optional sole_pitch and sole_roll inputs (a sole pitched about its y axis,
rolled about its x axis)."""

import math

import numpy as np
import pytest
from pydrake.math import RotationMatrix

from simreg_drake.models.mighty_replay import ik_observer_for, mighty_walk_config
from simreg_drake.plants import mighty


@pytest.fixture(scope="module")
def ik():
    return ik_observer_for(mighty_walk_config())


def _sole_rotations(ik, q):
    plant = ik.plant
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    return [plant.GetFrameByName(mighty.SOLE_FRAMES[s]).CalcPoseInWorld(ctx) for s in ("left", "right")]


def test_a_pitched_sole_reaches_its_pitch_and_position(ik):
    """The right sole pitched 15 deg toe down (a heel lift) about the world y axis, the left flat: both reached."""
    q = ik.initial_positions()
    feet = [0.0, 0.042, 0.0, -0.02, -0.042, 0.012]
    for _ in range(60):
        q, com_err, foot_err, ori_err = ik.solve(q, [0.0, 0.0, 0.26], feet, (True, True), sole_pitch=(0.0, math.radians(15)))
    assert max(com_err, foot_err) < 1e-6 and ori_err < 1e-5
    X_L, X_R = _sole_rotations(ik, q)
    assert np.allclose(X_R.rotation().matrix(), RotationMatrix.MakeYRotation(math.radians(15)).matrix(), atol=1e-5)
    assert np.allclose(X_L.rotation().matrix(), np.eye(3), atol=1e-5)
    assert np.allclose(X_R.translation(), feet[3:6], atol=1e-6)
    # The toe points down: the sole's x axis has a negative z component.
    assert X_R.rotation().matrix()[2, 0] < -0.2


def test_a_rolled_and_pitched_sole_reaches_its_orientation(ik):
    """The right sole rolled 4 deg (left edge up) and pitched -3 deg: its target Ry(pitch) Rx(roll) is reached."""
    q = ik.initial_positions()
    feet = [0.0, 0.042, 0.0, 0.0, -0.042, 0.003]
    roll, pitch = math.radians(4), math.radians(-3)
    for _ in range(60):
        q, com_err, foot_err, ori_err = ik.solve(q, [0.0, 0.0, 0.26], feet, (True, True), sole_pitch=(0.0, pitch),
                                                 sole_roll=(0.0, roll))
    assert max(com_err, foot_err) < 1e-6 and ori_err < 1e-5
    X_L, X_R = _sole_rotations(ik, q)
    R_d = RotationMatrix.MakeYRotation(pitch).multiply(RotationMatrix.MakeXRotation(roll))
    assert np.allclose(X_R.rotation().matrix(), R_d.matrix(), atol=1e-5)
    assert np.allclose(X_L.rotation().matrix(), np.eye(3), atol=1e-5)
    assert X_R.rotation().matrix()[2, 1] > 0.05  # the sole's y axis (its left edge) points up


def test_unconnected_sole_pitch_is_flat(ik):
    """Without the input both soles stay flat (the paper's IK), as solve with zero pitch gives."""
    ctx = ik.CreateDefaultContext()
    ik.desired_com_input.FixValue(ctx, [0.005, 0.0, 0.26])
    ik.foot_positions_input.FixValue(ctx, [0.0, 0.042, 0.0, 0.0, -0.042, 0.0])
    q = ik.mighty_positions_output.Eval(ctx)
    X_L, X_R = _sole_rotations(ik, q)
    assert np.allclose(X_L.rotation().matrix(), np.eye(3), atol=1e-6)
    ik.sole_pitch_input.FixValue(ctx, [math.radians(-3), math.radians(-3)])
    for _ in range(30):
        ctx.get_mutable_discrete_state().SetFrom(ik.EvalUniquePeriodicDiscreteUpdate(ctx))
    X_L, X_R = _sole_rotations(ik, ik.mighty_positions_output.Eval(ctx))
    assert np.allclose(X_L.rotation().matrix(), RotationMatrix.MakeYRotation(math.radians(-3)).matrix(), atol=1e-6)
