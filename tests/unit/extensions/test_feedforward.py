"""simreg_drake.extensions.feedforward: InverseDynamicsFeedForward, inverse-dynamics torques (beyond the paper)."""

import numpy as np
import pytest
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.analysis import Simulator

from simreg_drake.core.gait import SUPPORT_SIZE, Support
from simreg_drake.extensions.feedforward import InverseDynamicsFeedForward
from simreg_drake.plants import mighty
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, fix, ports, update_once


@pytest.fixture(scope="module")
def setup(mighty_ik, mighty_config):
    """The feed-forward on a plant of mighty alone, the IK's standing pose, and the standing targets."""
    plant = mighty.make_mighty_plant()
    ff = InverseDynamicsFeedForward(plant, gravity_mps2=mighty_config.gravity_mps2,
                                    period_s=mighty_config.control_period_s)
    h, y = mighty_config.com_height_m, mighty_config.foot_y_m
    targets = dict(mighty_positions=mighty_ik.initial_positions(), desired_com=[0.0, 0.0, h],
                   foot_positions=[0.0, y, 0.0, 0.0, -y, 0.0], support=list(Support(0.0, y, 0.0, -y, 1.0, 1.0)),
                   desired_zmp=[0.007, 0.0], ik_error=[0.0, 0.0])
    return plant, ff, targets


def context(ff, targets, **changes):
    ctx = ff.CreateDefaultContext()
    fix(ff, ctx, **{**targets, **changes})
    return ctx


def ground_wrenches(plant, q, u, soles):
    """The sole wrenches (least squares) that hold q static under gravity with the joint torques u, and the residual."""
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    W = plant.world_frame()
    J = np.vstack([plant.CalcJacobianSpatialVelocity(ctx, JacobianWrtVariable.kV, f, np.zeros(3), W, W)
                   for f in soles])
    rhs = -(plant.CalcGravityGeneralizedForces(ctx) + plant.MakeActuationMatrix() @ u)
    w, *_ = np.linalg.lstsq(J.T, rhs, rcond=None)
    return w, float(np.linalg.norm(J.T @ w - rhs)), [f.CalcPoseInWorld(ctx).translation() for f in soles]


def test_ports_and_feedthrough(setup):
    """Six inputs -> actuation (20), zmp_offset (2); outputs come from the discrete state (no feedthrough)."""
    _, ff, _ = setup
    assert ports(ff) == ([("mighty_positions", 27), ("desired_com", 3), ("foot_positions", 6),
                          ("support", SUPPORT_SIZE), ("desired_zmp", 2), ("ik_error", 2)],
                         [("actuation", 20), ("zmp_offset", 2)])
    assert not any(feedthrough(ff).values())


def test_before_the_first_tick_the_outputs_are_zero(setup):
    """The default state gives no torque and no ZMP offset."""
    _, ff, targets = setup
    ctx = context(ff, targets)
    np.testing.assert_array_equal(ff.actuation_output.Eval(ctx), np.zeros(20))
    np.testing.assert_array_equal(ff.zmp_offset_output.Eval(ctx), [0.0, 0.0])


def test_standing_torques_hold_the_robot_on_its_soles(setup):
    """Standing torques let the soles hold the pose: weight carried, about half each, COPs inside."""
    plant, ff, targets = setup
    ctx = context(ff, targets)
    update_once(ff, ctx)
    u = ff.actuation_output.Eval(ctx).copy()
    assert np.any(u != 0.0)
    soles = [plant.GetFrameByName(mighty.SOLE_FRAMES[s]) for s in ("left", "right")]
    w, residual, p = ground_wrenches(plant, targets["mighty_positions"], u, soles)
    weight = plant.CalcTotalMass(plant.CreateDefaultContext()) * 9.81  # the plant's gravity
    assert residual < 1e-6 * weight
    fz = [w[5], w[11]]
    assert sum(fz) == pytest.approx(weight, rel=1e-6)
    assert fz[0] == pytest.approx(0.5 * weight, rel=0.1) and fz[1] == pytest.approx(0.5 * weight, rel=0.1)
    for k in (0, 1):
        m, f = w[6 * k:6 * k + 3], w[6 * k + 3:6 * k + 6]
        cop_x = p[k][0] + (-m[1] - p[k][2] * f[0]) / f[2]
        cop_y = p[k][1] + (m[0] - p[k][2] * f[1]) / f[2]
        assert -mighty.SOLE_HEEL_M < cop_x - p[k][0] < mighty.SOLE_TOE_M
        assert abs(cop_y - p[k][1]) < mighty.SOLE_HALF_WIDTH_M
    np.testing.assert_array_equal(ff.zmp_offset_output.Eval(ctx), [0.0, 0.0])


def test_short_simulation_of_standing_is_steady(setup):
    """Standing targets held for 10 ticks: the torques stay those of the first tick, the ZMP offset 0."""
    _, ff, targets = setup
    first = context(ff, targets)
    update_once(ff, first)
    ctx = context(ff, targets)
    Simulator(ff, ctx).AdvanceTo(0.0095)
    np.testing.assert_allclose(ff.actuation_output.Eval(ctx), ff.actuation_output.Eval(first), atol=1e-9)
    np.testing.assert_allclose(ff.zmp_offset_output.Eval(ctx), [0.0, 0.0], atol=1e-12)


def test_a_missed_ik_target_gets_gravity_only(setup):
    """A moving COM target adds motion torques; with the IK's error above tolerance, gravity's alone."""
    _, ff, targets = setup
    standing = context(ff, targets)
    update_once(ff, standing)
    results = []
    for ik_error in ([0.0, 0.0], [0.01, 0.0]):
        ctx = context(ff, targets, ik_error=ik_error)
        sim = Simulator(ff, ctx)
        for k in range(4):
            ff.desired_com_input.FixValue(ctx, [0.002 * k * k, 0.0, targets["desired_com"][2]])
            sim.AdvanceTo((k + 0.5) * 1e-3)
        results.append(ff.actuation_output.Eval(ctx).copy())
    assert not np.allclose(results[0], ff.actuation_output.Eval(standing), atol=1e-6)
    np.testing.assert_allclose(results[1], ff.actuation_output.Eval(standing), atol=1e-9)


def test_two_contexts_side_by_side(setup):
    """Double and single support contexts advanced alternately end as each alone; Eval changes nothing."""
    _, ff, targets = setup
    y = targets["foot_positions"][1]
    check_pure_and_side_by_side(ff, lambda: context(ff, targets),
                                lambda: context(ff, targets, support=list(Support(0.0, y, 0.0, -y, 1.0, 0.0))),
                                0.005, steps=5)
