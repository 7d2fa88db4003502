"""simreg_drake.blocks.ik_observer: IkObserver, the motion rate resolver (desired COM and soles -> mighty's q)."""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JointIndex
from pydrake.systems.analysis import Simulator

from simreg_drake.blocks.ik_observer import IkObserver, IkUnreachableWarning
from simreg_drake.core.gait import SUPPORT_SIZE, Support
from simreg_drake.core.rotation import rotation_error
from simreg_drake.errors import ConfigError
from simreg_drake.models.mighty_replay import ik_observer_for, mighty_walk_config
from simreg_drake.plants import mighty
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, ports

CFG = mighty_walk_config()
DT = CFG.control_period_s
H = CFG.com_height_m
Y = CFG.foot_y_m
STANDING_FEET = [0.0, Y, 0.0, 0.0, -Y, 0.0]


@pytest.fixture(scope="module")
def ik(mighty_ik):
    return mighty_ik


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
    """The last tick's solution: the first half of the state group [q, q_prev]."""
    return ctx.get_discrete_state(0).get_value()[:ik.plant.num_positions()].copy()


def stored_q_prev(ik, ctx):
    """The solution of the tick before the last: the second half of [q, q_prev]."""
    return ctx.get_discrete_state(0).get_value()[ik.plant.num_positions():].copy()


def test_ports(ik):
    """desired_com (3), foot_positions (6), support, foot_yaws (2), sole_pitch (2), sole_roll (2) -> mighty_positions
    (27), errors, residuals (2)."""
    assert ports(ik) == ([("desired_com", 3), ("foot_positions", 6), ("support", SUPPORT_SIZE), ("foot_yaws", 2),
                          ("sole_pitch", 2), ("sole_roll", 2)],
                         [("mighty_positions", 27), ("com_error", 1), ("foot_error", 1), ("residuals", 2)])
    assert ik.plant.num_positions() == 27 and ik.plant.num_velocities() == 26


def test_feedthrough(ik):
    """Every output is the solve of the current inputs (no lag): each depends directly on each input."""
    assert all(feedthrough(ik).values())


def test_constructor_refuses_a_wrong_plant(mighty_config):
    """The plant must be finalized and hold mighty alone; tuning values must be positive."""
    unfinalized = MultibodyPlant(0.0)
    mighty.add_mighty(unfinalized)
    with pytest.raises(ConfigError, match="^IkObserver"):
        IkObserver(unfinalized, com_height_m=H, foot_y_m=Y)
    empty = MultibodyPlant(0.0)
    empty.Finalize()
    with pytest.raises(ConfigError, match="^IkObserver.*'mighty'"):
        IkObserver(empty, com_height_m=H, foot_y_m=Y)
    two = MultibodyPlant(0.0)
    mighty.add_mighty(two)
    mighty.add_mighty(two, model_name_prefix="other")
    two.Finalize()
    with pytest.raises(ConfigError, match="^IkObserver"):
        IkObserver(two, com_height_m=H, foot_y_m=Y)
    for name in ("tolerance_m", "unreachable_m", "damping_m", "orientation_length_m", "max_step_rad"):
        with pytest.raises(ConfigError, match=f"^IkObserver {name}"):
            ik_observer_for(mighty_config, **{name: 0.0})


def test_initial_state_is_the_standing_pose(ik, fk_plant):
    """The state starts at the standing pose: COM at (0, 0, h), soles flat at (0, +-y, 0), within limits."""
    q0 = ik.initial_positions()
    assert np.array_equal(stored_q(ik, ik.CreateDefaultContext()), q0)
    com, X_L, X_R, X_B = fk(fk_plant, q0)
    assert np.allclose(com, [0.0, 0.0, H], atol=1e-5)
    assert np.allclose(X_L.translation(), [0.0, Y, 0.0], atol=1e-5)
    assert np.allclose(X_R.translation(), [0.0, -Y, 0.0], atol=1e-5)
    assert np.allclose(q0[0:4], [1.0, 0.0, 0.0, 0.0])
    assert_within_limits(fk_plant, q0)


def test_standing_targets_match_forward_kinematics(ik, fk_plant):
    """Standing targets, 5 ticks: the pose reaches them, errors are its residuals, soles flat, torso up."""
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
    assert np.allclose(ik.GetOutputPort("residuals").Eval(ctx), [np.linalg.norm(com - [0, 0, H]), foot], atol=1e-9)
    # Soles flat, torso upright.
    for X in (X_L, X_R, X_B):
        assert np.linalg.norm(rotation_error(X.rotation().matrix())) < 1e-4
    assert_within_limits(fk_plant, q)


def test_com_moved_forward_is_tracked(ik, fk_plant):
    """The COM moved 1 cm forward is reached within 1 mm in 3 ticks; the stored state is that solution."""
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
    q, q_prev = stored_q(ik, ctx), stored_q_prev(ik, ctx)
    assert not np.allclose(q, q_prev)
    start = ik.warm_start(ctx)
    expected = 2.0 * q - q_prev
    assert np.allclose(start[7:], expected[7:]) and np.allclose(start[4:7], expected[4:7])
    assert_within_limits(fk_plant, start)
    ik.set_positions(ctx, q)
    assert np.allclose(ik.warm_start(ctx), q)


def test_unreachable_target_warns_once_and_stays_finite(ik, fk_plant):
    """Feet 1 m apart: one IkUnreachableWarning per episode stating the residual, the nearest pose within limits."""
    feet_apart = [0.0, 0.5, 0.0, 0.0, -0.5, 0.0]  # 1 m apart
    ctx = fixed_context(ik, [0.0, 0.0, H], feet_apart)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sim = advance(ik, ctx, 20)
    unreachable = [w for w in caught if issubclass(w.category, IkUnreachableWarning)]
    assert len(unreachable) == 1, [str(w.message) for w in caught]
    q = ik.GetOutputPort("mighty_positions").Eval(ctx)
    assert_within_limits(fk_plant, q)
    foot_error = ik.GetOutputPort("foot_error").Eval(ctx)[0]
    assert math.isfinite(foot_error) and foot_error > 0.1
    # The warning states the residual (in mm): a number of more than 100 in it.
    numbers = [float(x) for x in re.findall(r"\d+\.\d+", str(unreachable[0].message))]
    assert max(numbers) > 100.0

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
    """A NaN target holds q, reports an infinite (not NaN) error and warns."""
    ctx = fixed_context(ik, [math.nan, 0.0, H], STANDING_FEET)
    with pytest.warns(IkUnreachableWarning):
        advance(ik, ctx, 2)
    q = ik.GetOutputPort("mighty_positions").Eval(ctx)
    assert np.allclose(q, ik.initial_positions())
    assert ik.GetOutputPort("com_error").Eval(ctx)[0] == math.inf
    assert ik.GetOutputPort("foot_error").Eval(ctx)[0] == math.inf


def test_swing_foot_gives_way_when_support_is_known(ik, fk_plant):
    """A swing foot 0.25 m behind the COM cannot be reached; the COM and the standing sole stay put."""
    com = [0.05, -0.03, H]
    feet = [-0.20, Y, 0.0, 0.05, -Y, 0.0]
    ctx = fixed_context(ik, com, feet, support=list(Support(-0.2, Y, 0.05, -Y, 0.0, 1.0)))  # right sole grounded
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
    """Two contexts advanced alternately end exactly as each alone (the scratch context carries nothing)."""
    check_pure_and_side_by_side(ik, lambda: fixed_context(ik, [0.01, 0.005, H], STANDING_FEET),
                                lambda: fixed_context(ik, [-0.008, -0.01, H], STANDING_FEET), 6 * DT + 1e-9, steps=6)


def test_set_positions_and_bad_arguments(ik, mighty_config):
    """set_positions normalises the quaternion and refuses NaN; bad iteration counts and weights are named."""
    ctx = ik.CreateDefaultContext()
    q = ik.initial_positions()
    q[0:4] *= 2.0
    ik.set_positions(ctx, q)
    assert np.linalg.norm(stored_q(ik, ctx)[0:4]) == pytest.approx(1.0)
    with pytest.raises(ConfigError, match="^IkObserver.set_positions"):
        ik.set_positions(ctx, np.full(27, np.nan))
    with pytest.raises(ConfigError, match="max_iterations"):
        ik_observer_for(mighty_config, max_iterations=0)
    with pytest.raises(ConfigError, match="swing_weight"):
        ik_observer_for(mighty_config, swing_weight=-1.0)


def test_solve_is_pure_and_reports_its_residuals(ik, fk_plant):
    """solve() from the standing pose reaches a shifted COM; the residuals it returns are the pose's."""
    target = np.array([0.005, 0.002, H])
    q, com_err, foot_err, ori_err = ik.solve(ik.initial_positions(), target, STANDING_FEET)
    com, X_L, X_R, _ = fk(fk_plant, q)
    assert com_err == pytest.approx(np.linalg.norm(com - target), abs=1e-12) and com_err < 1e-3
    assert foot_err < 1e-3 and ori_err < 1e-2
    q2, *_ = ik.solve(ik.initial_positions(), target, STANDING_FEET)
    np.testing.assert_array_equal(q, q2)
    c, l, r = ik.forward_kinematics(q)
    np.testing.assert_allclose(c, com, atol=1e-12)
    np.testing.assert_allclose(l, X_L.translation(), atol=1e-12)


def test_joint_limits_are_the_urdfs(ik, fk_plant):
    """joint_limits gives the 20 revolute joints' position indices and limits (rad)."""
    plant, _ = fk_plant
    idx, lower, upper = ik.joint_limits()
    assert len(idx) == 20
    for name, i, lo, hi in zip(mighty.JOINT_NAMES, idx, lower, upper):
        joint = plant.GetJointByName(name)
        assert i == joint.position_start()
        assert (lo, hi) == (joint.position_lower_limits()[0], joint.position_upper_limits()[0])


def test_a_copy_of_the_bundled_urdf_gives_the_same_standing_pose(ik, mighty_config, tmp_path):
    """mighty_urdf pointing at a copy of models/mighty.urdf loads the same robot (IK standing pose equal)."""
    import shutil
    copy = tmp_path / "mighty_copy.urdf"
    shutil.copy(mighty.MODELS_DIR / "mighty.urdf", copy)
    ours = ik_observer_for(mighty_config.with_overrides(mighty_urdf=str(copy))).initial_positions()
    np.testing.assert_allclose(ours, ik.initial_positions(), atol=1e-9)




# ------------------------------------------------------------ foot_yaws (walk anywhere)
YAWS = (0.3, 0.1)  # left, right sole (rad); their mean 0.2 rad is the torso's


def yaw_of(X):
    """The yaw (rad, about world z from +x toward +y) of a pose's x axis."""
    R = X.rotation().matrix()
    return math.atan2(R[1, 0], R[0, 0])


def tilt_of(X):
    """The angle (rad) between a pose's z axis and world z."""
    return math.acos(min(1.0, X.rotation().matrix()[2, 2]))


def turned_standing_feet(yaw):
    """STANDING_FEET turned by ``yaw`` about the COM's vertical (the standing pose moved accordingly)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return [-s * Y, c * Y, 0.0, s * Y, -c * Y, 0.0]


@pytest.fixture(scope="module")
def tight_ik(mighty_config):
    """An IkObserver whose stopping tolerance (1e-8 m, 2e-7 rad) leaves orientations well inside 1e-6 rad."""
    return ik_observer_for(mighty_config, tolerance_m=1e-8)


def test_foot_yaws_port_is_optional_and_feeds_through(ik):
    """foot_yaws (2) is an input every output depends on directly; unconnected it has no value."""
    assert ("foot_yaws", 2) in ports(ik)[0]
    assert ik.GetInputPort("foot_yaws") is ik.foot_yaws_input
    through = feedthrough(ik)
    assert all(through[("foot_yaws", o)] for o in ("mighty_positions", "com_error", "foot_error", "residuals"))
    assert not ik.foot_yaws_input.HasValue(fixed_context(ik, [0.0, 0.0, H], STANDING_FEET))


def test_turned_soles_reach_their_yaws_and_the_torso_their_mean(tight_ik, fk_plant):
    """foot_yaws (0.3, 0.1) rad, the standing feet turned by 0.2 rad: soles flat at those yaws, torso at 0.2 rad."""
    feet = turned_standing_feet(0.2)
    ctx = fixed_context(tight_ik, [0.0, 0.0, H], feet)
    tight_ik.foot_yaws_input.FixValue(ctx, np.array(YAWS))
    with warnings.catch_warnings():
        warnings.simplefilter("error", IkUnreachableWarning)
        advance(tight_ik, ctx, 30)
    q = tight_ik.GetOutputPort("mighty_positions").Eval(ctx)
    com, X_L, X_R, X_B = fk(fk_plant, q)
    assert abs(yaw_of(X_L) - YAWS[0]) < 1e-6 and abs(yaw_of(X_R) - YAWS[1]) < 1e-6
    assert abs(yaw_of(X_B) - 0.2) < 1e-6
    assert max(tilt_of(X_L), tilt_of(X_R), tilt_of(X_B)) < 1e-6  # level soles, upright torso
    assert np.linalg.norm(com - [0.0, 0.0, H]) < 1e-6
    assert np.linalg.norm(X_L.translation() - feet[0:3]) < 1e-6
    assert np.linalg.norm(X_R.translation() - feet[3:6]) < 1e-6
    assert_within_limits(fk_plant, q)
    # solve() with the same yaws reaches the same pose.
    q2, com_err, foot_err, ori_err = tight_ik.solve(q, [0.0, 0.0, H], feet, foot_yaws=YAWS)
    assert max(com_err, foot_err) < 1e-6 and ori_err < 1e-6
    np.testing.assert_allclose(q2, q, atol=1e-6)


def test_unconnected_foot_yaws_equal_fixed_zeros(ik):
    """Moving targets and a support, 40 ticks: foot_yaws unconnected or fixed to (0, 0), outputs and state equal."""
    def run(yaws):
        ctx = ik.CreateDefaultContext()
        if yaws is not None:
            ik.foot_yaws_input.FixValue(ctx, np.array(yaws))
        sim = Simulator(ik, ctx)
        outputs = []
        for k in range(1, 41):
            s = k / 40
            ik.desired_com_input.FixValue(ctx, [0.01 * s, -0.02 * s, H])
            ik.foot_positions_input.FixValue(ctx, [0.05 * s, Y, 0.01 * math.sin(math.pi * s), 0.0, -Y, 0.0])
            ik.support_input.FixValue(ctx, list(Support(0.0, Y, 0.0, -Y, float(k < 20), 1.0)))
            sim.AdvanceTo(k * DT + 1e-9)
            outputs.append(np.concatenate([ik.GetOutputPort(n).Eval(ctx) for n in
                                           ("mighty_positions", "com_error", "foot_error", "residuals")]))
        state = ctx.get_discrete_state()
        groups = [state.get_vector(i).CopyToVector() for i in range(state.num_groups())]
        return np.array(outputs), np.concatenate(groups)

    (out_a, x_a), (out_b, x_b) = run(None), run((0.0, 0.0))
    np.testing.assert_array_equal(out_a, out_b)
    np.testing.assert_array_equal(x_a, x_b)
    assert not np.allclose(out_a[-1, :27], ik.initial_positions())  # the targets did move the pose
