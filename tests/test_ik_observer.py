"""System-level tests of simreg_drake.ik_observer.IkObserver (the motion rate resolver)."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JointIndex
from pydrake.systems.analysis import Simulator

from simreg_drake import mighty
from simreg_drake.config import WalkConfig, mighty_walk_config
from simreg_drake.errors import ConfigError
from simreg_drake.ik_observer import IkObserver, IkUnreachableWarning, rotation_error
from simreg_drake.mighty_diagram import mighty_stride_limit_m, validate_mighty_config

CFG = mighty_walk_config()
DT = CFG.control_period_s
H = CFG.com_height_m
Y = CFG.foot_y_m
STANDING_FEET = [0.0, Y, 0.0, 0.0, -Y, 0.0]


@pytest.fixture(scope="module")
def ik():
    return IkObserver(CFG)


@pytest.fixture(scope="module")
def fk_plant():
    """An independent plant of mighty for forward kinematics (not the observer's)."""
    plant = MultibodyPlant(0.0)
    mighty.add_mighty(plant)
    plant.Finalize()
    return plant, plant.CreateDefaultContext()


def fk(fk_plant, q):
    plant, ctx = fk_plant
    plant.SetPositions(ctx, q)
    inst = plant.GetModelInstanceByName(mighty.MODEL_NAME)
    com = plant.CalcCenterOfMassPositionInWorld(ctx, [inst])
    X_L = plant.GetFrameByName(mighty.LEFT_SOLE_FRAME).CalcPoseInWorld(ctx)
    X_R = plant.GetFrameByName(mighty.RIGHT_SOLE_FRAME).CalcPoseInWorld(ctx)
    X_B = plant.GetBodyByName(mighty.TORSO_BODY).body_frame().CalcPoseInWorld(ctx)
    return com, X_L, X_R, X_B


def assert_within_limits(fk_plant, q):
    plant, _ = fk_plant
    assert np.all(np.isfinite(q))
    for i in range(plant.num_joints()):
        joint = plant.get_joint(JointIndex(i))
        if joint.num_positions() != 1:
            continue
        angle = q[joint.position_start()]
        lo, hi = joint.position_lower_limits()[0], joint.position_upper_limits()[0]
        assert lo - 1e-12 <= angle <= hi + 1e-12, f"{joint.name()} = {angle} outside [{lo}, {hi}]"
    assert abs(np.linalg.norm(q[0:4]) - 1.0) < 1e-12


def fixed_context(ik, com, feet, support=None):
    ctx = ik.CreateDefaultContext()
    ik.desired_com_input.FixValue(ctx, np.asarray(com, dtype=float))
    ik.foot_positions_input.FixValue(ctx, np.asarray(feet, dtype=float))
    if support is not None:
        ik.support_input.FixValue(ctx, np.asarray(support, dtype=float))
    return ctx


def advance(ik, ctx, ticks):
    sim = Simulator(ik, ctx)
    sim.AdvanceTo(ctx.get_time() + ticks * DT + 1e-9)
    return sim


def stored_q(ik, ctx):
    return ctx.get_discrete_state(0).get_value().copy()


def test_ports(ik):
    assert ik.num_input_ports() == 3
    assert ik.GetInputPort("desired_com").size() == 3
    assert ik.GetInputPort("foot_positions").size() == 6
    assert ik.GetInputPort("support").size() == 6
    assert ik.num_output_ports() == 3
    assert ik.GetOutputPort("mighty_positions").size() == 27
    assert ik.GetOutputPort("com_error").size() == 1
    assert ik.GetOutputPort("foot_error").size() == 1
    assert ik.plant.num_positions() == 27 and ik.plant.num_velocities() == 26


def test_initial_state_is_the_standing_pose(ik, fk_plant):
    q0 = ik.initial_positions()
    assert np.array_equal(stored_q(ik, ik.CreateDefaultContext()), q0)
    com, X_L, X_R, X_B = fk(fk_plant, q0)
    assert np.allclose(com, [0.0, 0.0, H], atol=1e-5)
    assert np.allclose(X_L.translation(), [0.0, Y, 0.0], atol=1e-5)
    assert np.allclose(X_R.translation(), [0.0, -Y, 0.0], atol=1e-5)
    assert np.allclose(q0[0:4], [1.0, 0.0, 0.0, 0.0])
    assert_within_limits(fk_plant, q0)


def test_standing_targets_match_forward_kinematics(ik, fk_plant):
    ctx = fixed_context(ik, [0.0, 0.0, H], STANDING_FEET)
    advance(ik, ctx, 5)
    q = ik.GetOutputPort("mighty_positions").Eval(ctx)
    com, X_L, X_R, X_B = fk(fk_plant, q)
    assert np.linalg.norm(com - [0.0, 0.0, H]) < 1e-3
    assert np.linalg.norm(X_L.translation() - STANDING_FEET[0:3]) < 1e-3
    assert np.linalg.norm(X_R.translation() - STANDING_FEET[3:6]) < 1e-3
    # The error outputs are the residuals of that q against the inputs.
    assert ik.GetOutputPort("com_error").Eval(ctx)[0] == pytest.approx(np.linalg.norm(com - [0, 0, H]), abs=1e-9)
    foot = max(np.linalg.norm(X_L.translation() - STANDING_FEET[0:3]),
               np.linalg.norm(X_R.translation() - STANDING_FEET[3:6]))
    assert ik.GetOutputPort("foot_error").Eval(ctx)[0] == pytest.approx(foot, abs=1e-9)
    # Soles flat, torso upright.
    for X in (X_L, X_R, X_B):
        assert np.linalg.norm(rotation_error(X.rotation().matrix())) < 1e-4
    assert_within_limits(fk_plant, q)


def test_com_moved_forward_is_tracked(ik, fk_plant):
    target = np.array([0.01, 0.0, H])
    ctx = fixed_context(ik, target, STANDING_FEET)
    advance(ik, ctx, 3)
    q = ik.GetOutputPort("mighty_positions").Eval(ctx)
    com, X_L, X_R, X_B = fk(fk_plant, q)
    assert np.linalg.norm(com - target) < 1e-3
    assert np.linalg.norm(X_L.translation() - STANDING_FEET[0:3]) < 1e-3
    assert np.linalg.norm(X_R.translation() - STANDING_FEET[3:6]) < 1e-3
    assert np.linalg.norm(rotation_error(X_B.rotation().matrix())) < 1e-3
    # The stored state is the last tick's solution: the warm start.
    assert np.allclose(stored_q(ik, ctx), q, atol=1e-9)
    assert not np.allclose(q, ik.initial_positions())
    assert_within_limits(fk_plant, q)


def test_moving_targets_are_tracked_tick_by_tick(ik, fk_plant):
    """A swing foot lifted and moved forward 5 cm while the COM shifts over the other foot."""
    ctx = ik.CreateDefaultContext()
    sim = Simulator(ik, ctx)
    worst = 0.0
    for k in range(1, 101):
        s = k / 100
        com = [0.01 * s, -0.02 * s, H]
        feet = [0.05 * s, Y, 0.01 * math.sin(math.pi * s), 0.0, -Y, 0.0]
        ik.desired_com_input.FixValue(ctx, com)
        ik.foot_positions_input.FixValue(ctx, feet)
        sim.AdvanceTo(k * DT + 1e-9)
        q = ik.GetOutputPort("mighty_positions").Eval(ctx)
        c, X_L, X_R, _ = fk(fk_plant, q)
        worst = max(worst, np.linalg.norm(c - com), np.linalg.norm(X_L.translation() - feet[0:3]),
                    np.linalg.norm(X_R.translation() - feet[3:6]))
        assert_within_limits(fk_plant, q)
    assert worst < 1e-3


def test_warm_start_extrapolates_the_last_two_solutions(ik, fk_plant):
    """After ticks on a moving target the warm start is 2 q - q_prev (within limits); set_positions resets it to q."""
    ctx = ik.CreateDefaultContext()
    sim = Simulator(ik, ctx)
    assert np.allclose(ik.warm_start(ctx), ik.initial_positions())  # no motion yet: the standing pose
    for k in range(1, 4):
        ik.desired_com_input.FixValue(ctx, [0.002 * k, 0.0, H])
        ik.foot_positions_input.FixValue(ctx, STANDING_FEET)
        sim.AdvanceTo(k * DT + 1e-9)
    q, q_prev = ctx.get_discrete_state(0).get_value(), ctx.get_discrete_state(1).get_value()
    assert not np.allclose(q, q_prev)
    start = ik.warm_start(ctx)
    expected = 2.0 * q - q_prev
    assert np.allclose(start[7:], expected[7:]) and np.allclose(start[4:7], expected[4:7])
    assert_within_limits(fk_plant, start)
    ik.set_positions(ctx, q)
    assert np.allclose(ik.warm_start(ctx), q)


def test_unreachable_target_warns_once_and_stays_finite(ik, fk_plant):
    feet_apart = [0.0, 0.5, 0.0, 0.0, -0.5, 0.0]  # 1 m apart
    ctx = fixed_context(ik, [0.0, 0.0, H], feet_apart)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim = advance(ik, ctx, 20)
    unreachable = [w for w in caught if issubclass(w.category, IkUnreachableWarning)]
    assert len(unreachable) == 1, [str(w.message) for w in caught]
    message = str(unreachable[0].message)
    assert "mm" in message and "soles" in message
    q = ik.GetOutputPort("mighty_positions").Eval(ctx)
    assert_within_limits(fk_plant, q)
    foot_error = ik.GetOutputPort("foot_error").Eval(ctx)[0]
    assert math.isfinite(foot_error) and foot_error > 0.1
    # The warning states the residual: the number in it is that error in mm.
    soles_mm = float(message.split("soles ")[1].split(" mm")[0])
    assert soles_mm > 100.0

    # Reachable again, then unreachable again: a second episode, a second warning.
    ik.foot_positions_input.FixValue(ctx, STANDING_FEET)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim.AdvanceTo(ctx.get_time() + 200 * DT)
        assert ik.GetOutputPort("foot_error").Eval(ctx)[0] < 1e-3
        ik.foot_positions_input.FixValue(ctx, feet_apart)
        sim.AdvanceTo(ctx.get_time() + 5 * DT)
    assert len([w for w in caught if issubclass(w.category, IkUnreachableWarning)]) == 1


def test_non_finite_target_never_gives_nan(ik, fk_plant):
    ctx = fixed_context(ik, [math.nan, 0.0, H], STANDING_FEET)
    with pytest.warns(IkUnreachableWarning, match="not finite"):
        advance(ik, ctx, 2)
    q = ik.GetOutputPort("mighty_positions").Eval(ctx)
    assert np.allclose(q, ik.initial_positions())
    assert not math.isnan(ik.GetOutputPort("com_error").Eval(ctx)[0])


def test_swing_foot_gives_way_when_support_is_known(ik, fk_plant):
    """A swing foot 0.25 m behind the COM cannot be reached; the COM and the standing sole stay put."""
    com = [0.05, -0.03, H]
    feet = [-0.20, Y, 0.0, 0.05, -Y, 0.0]
    ctx = fixed_context(ik, com, feet, support=[-0.2, Y, 0.05, -Y, 0.0, 1.0])  # right sole grounded
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IkUnreachableWarning)
        advance(ik, ctx, 300)
    q = ik.GetOutputPort("mighty_positions").Eval(ctx)
    c, X_L, X_R, X_B = fk(fk_plant, q)
    assert np.linalg.norm(c - com) < 1e-3
    assert np.linalg.norm(X_R.translation() - feet[3:6]) < 1e-3
    assert np.linalg.norm(X_L.translation() - feet[0:3]) > 0.03
    assert_within_limits(fk_plant, q)


def test_two_contexts_do_not_disturb_each_other(ik):
    a_com, b_com = [0.01, 0.005, H], [-0.008, -0.01, H]
    solo = []
    for com in (a_com, b_com):
        ctx = fixed_context(ik, com, STANDING_FEET)
        advance(ik, ctx, 6)
        solo.append(ik.GetOutputPort("mighty_positions").Eval(ctx).copy())
    ctx_a = fixed_context(ik, a_com, STANDING_FEET)
    ctx_b = fixed_context(ik, b_com, STANDING_FEET)
    sim_a, sim_b = Simulator(ik, ctx_a), Simulator(ik, ctx_b)
    for k in range(1, 7):
        sim_a.AdvanceTo(k * DT + 1e-9)
        ik.GetOutputPort("mighty_positions").Eval(ctx_b)
        sim_b.AdvanceTo(k * DT + 1e-9)
        ik.GetOutputPort("mighty_positions").Eval(ctx_a)
    assert np.array_equal(ik.GetOutputPort("mighty_positions").Eval(ctx_a), solo[0])
    assert np.array_equal(ik.GetOutputPort("mighty_positions").Eval(ctx_b), solo[1])


def test_set_positions_and_bad_arguments(ik):
    ctx = ik.CreateDefaultContext()
    q = ik.initial_positions()
    q[0:4] *= 2.0
    ik.set_positions(ctx, q)
    assert np.linalg.norm(stored_q(ik, ctx)[0:4]) == pytest.approx(1.0)
    with pytest.raises(ConfigError):
        ik.set_positions(ctx, np.full(27, np.nan))
    with pytest.raises(ConfigError, match="max_iterations"):
        IkObserver(CFG, max_iterations=0)
    with pytest.raises(ConfigError, match="swing_weight"):
        IkObserver(CFG, swing_weight=-1.0)


def test_rotation_error():
    from pydrake.math import RollPitchYaw
    R = RollPitchYaw(0.1, -0.2, 0.3).ToRotationMatrix()
    w = rotation_error(R.matrix())
    from pydrake.math import RotationMatrix
    from pydrake.common.eigen_geometry import AngleAxis
    angle = np.linalg.norm(w)
    back = RotationMatrix(AngleAxis(angle, w / angle)) @ R
    assert np.allclose(back.matrix(), np.eye(3), atol=1e-12)
    assert np.allclose(rotation_error(np.eye(3)), 0.0)
    # Half a turn: still an angle of pi.
    assert np.linalg.norm(rotation_error(np.diag([1.0, -1.0, -1.0]))) == pytest.approx(math.pi)


# ----------------------------------------------------------------------------
# What the legs reach


def test_stride_limit_from_the_model():
    """The stride limit is the rear leg's reach behind the COM: ~0.1 m, longer with lower hips."""
    limit = mighty_stride_limit_m(CFG)
    # The hip's -30 deg extension limit keeps the rear sole within ~0.1 m of the COM.
    assert 0.09 < limit < 0.15
    # Lower hips reach farther.
    assert mighty_stride_limit_m(CFG.with_overrides(com_height_m=0.25)) > limit
    validate_mighty_config(CFG)  # the mighty config's own stride is reachable
    with pytest.raises(ConfigError, match="at most"):
        validate_mighty_config(CFG.with_overrides(stride_m=limit + 0.01))


def test_unreachable_stride_is_refused_naming_the_limit():
    limit = mighty_stride_limit_m(CFG)
    with pytest.raises(ConfigError, match=r"stride_m: .*at most 0\.\d+ m") as info:
        validate_mighty_config(CFG.with_overrides(stride_m=0.3))
    assert f"{limit:.3f}" in str(info.value)
    with pytest.raises(ConfigError, match="com_height_m"):
        validate_mighty_config(WalkConfig(com_height_m=0.35, stride_m=0.1, sole_side_m=0.036, foot_y_m=0.042))
