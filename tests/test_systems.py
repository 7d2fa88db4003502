"""Tests of each Drake system of simreg_drake: ports, outputs, updates, feedthrough, contexts."""

import math

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake import gait_state as gs
from simreg_drake.config import WalkConfig
from simreg_drake.foot_planner import FootPlanner
from simreg_drake.gait_transition import GaitTransition
from simreg_drake.ip_observer import IpObserver
from simreg_drake.kernels import regulator_gains
from simreg_drake.low_pass_filter import FootTargetFilter
from simreg_drake.pendulum_plant import InvertedPendulumPlant
from simreg_drake.simulated_regulator import SimulatedRegulator
from simreg_drake.swing_foot import SwingFootTrajectory
from simreg_drake.zmp_saturator import ZmpSaturator

CFG = WalkConfig().validate()
OMEGA2 = CFG.gravity_mps2 / CFG.com_height_m
T = CFG.control_period_s
FY = CFG.foot_y_m
TOE, HEEL, SIDE = CFG.sole_toe_m, CFG.sole_heel_m, CFG.sole_side_m
FEET0 = np.array([0.0, FY, 0.0, -FY])


def _ports(system):
    ins = [(system.get_input_port(i).get_name(), system.get_input_port(i).size())
           for i in range(system.num_input_ports())]
    outs = [(system.get_output_port(i).get_name(), system.get_output_port(i).size())
            for i in range(system.num_output_ports())]
    return ins, outs


def _feedthrough(system):
    """{(input name, output name): bool} for every pair."""
    return {(system.get_input_port(i).get_name(), system.get_output_port(o).get_name()):
            system.HasDirectFeedthrough(i, o)
            for i in range(system.num_input_ports()) for o in range(system.num_output_ports())}


def _fix(system, context, **values):
    for name, v in values.items():
        system.GetInputPort(name).FixValue(context, np.atleast_1d(np.asarray(v, dtype=float)))


def _update_once(system, context):
    """Applies one periodic discrete update to context (returns the new discrete state)."""
    new = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector(0).CopyToVector()
    context.SetDiscreteState(new)
    return new


def _gait(phase=gs.DOUBLE, pivot=gs.LEFT, left=(0.0, FY), right=(0.0, -FY), kick0=(0.0, 0.0), radius=0.0,
          steps=0, stage=gs.WALKING, ref=(0.27, FY)):
    g = np.zeros(gs.SIZE)
    g[gs.PHASE], g[gs.PIVOT] = phase, pivot
    g[gs.LEFT_X:gs.LEFT_Y + 1] = left
    g[gs.RIGHT_X:gs.RIGHT_Y + 1] = right
    g[gs.KICK0_X:gs.KICK0_Y + 1] = kick0
    g[gs.RADIUS], g[gs.STEPS_DONE], g[gs.STAGE] = radius, steps, stage
    g[gs.REF_X:gs.REF_Y + 1] = ref
    return g


# ============================================================================
# InvertedPendulumPlant


def test_pendulum_ports():
    """Pendulum: inputs zmp(2), external_force(2); output com_state(4)."""
    assert _ports(InvertedPendulumPlant(CFG)) == (
        [("zmp", 2), ("external_force", 2)], [("com_state", 4)])


def test_pendulum_derivatives_analytic():
    """Pendulum derivatives are [xdot, ydot, omega^2 (p - p_Z) + F / m]."""
    plant = InvertedPendulumPlant(CFG)
    ctx = plant.CreateDefaultContext()
    s = np.array([0.02, -0.01, 0.1, 0.2])
    ctx.SetContinuousState(s)
    zmp, force = np.array([0.05, 0.01]), np.array([3.0, -2.0])
    _fix(plant, ctx, zmp=zmp, external_force=force)
    d = plant.EvalTimeDerivatives(ctx).CopyToVector()
    np.testing.assert_allclose(d[0:2], s[2:4], rtol=0, atol=1e-15)
    np.testing.assert_allclose(d[2:4], OMEGA2 * (s[0:2] - zmp) + force / CFG.mass_kg, rtol=1e-14)
    np.testing.assert_array_equal(plant.com_state_output.Eval(ctx), s)


def test_pendulum_unconnected_force_reads_zero():
    """With external_force not connected the acceleration is omega^2 (p - p_Z)."""
    plant = InvertedPendulumPlant(CFG)
    ctx = plant.CreateDefaultContext()
    s = np.array([0.03, 0.02, 0.0, 0.0])
    ctx.SetContinuousState(s)
    _fix(plant, ctx, zmp=[0.0, 0.05])
    d = plant.EvalTimeDerivatives(ctx).CopyToVector()
    np.testing.assert_allclose(d[2:4], OMEGA2 * (s[0:2] - [0.0, 0.05]), rtol=1e-14)


def test_pendulum_default_state_and_no_feedthrough():
    """Default state is the initial COM at rest; com_state has no direct feedthrough."""
    cfg = WalkConfig(initial_com_m=[0.01, -0.02]).validate()
    plant = InvertedPendulumPlant(cfg)
    ctx = plant.CreateDefaultContext()
    np.testing.assert_array_equal(ctx.get_continuous_state_vector().CopyToVector(), [0.01, -0.02, 0, 0])
    assert not any(_feedthrough(plant).values())


def test_pendulum_simulation_matches_cosh():
    """From rest at x0 with the ZMP at 0 the pendulum follows x0 cosh(omega t)."""
    plant = InvertedPendulumPlant(CFG)
    sim = Simulator(plant)
    ctx = sim.get_mutable_context()
    ctx.SetContinuousState([0.01, -0.005, 0.0, 0.0])
    _fix(plant, ctx, zmp=[0.0, 0.0], external_force=[0.0, 0.0])
    sim.get_mutable_integrator().set_target_accuracy(1e-10)
    sim.get_mutable_integrator().set_maximum_step_size(1e-3)
    sim.AdvanceTo(0.3)
    w = math.sqrt(OMEGA2)
    s = ctx.get_continuous_state_vector().CopyToVector()
    np.testing.assert_allclose(s[0:2], np.array([0.01, -0.005]) * math.cosh(0.3 * w), rtol=1e-6)
    np.testing.assert_allclose(s[2:4], np.array([0.01, -0.005]) * w * math.sinh(0.3 * w), rtol=1e-6)


# ============================================================================
# SimulatedRegulator


def _regulator_context(reg, com=(0.05, 0.01, 0.2, -0.1), ref=(0.27, FY), des=(0.01, 0.02), touchdown=0.0,
                       zmp_sim=(0.02, -0.01)):
    ctx = reg.CreateDefaultContext()
    _fix(reg, ctx, com_state=com, reference_com=ref, desired_zmp=des, touchdown=[touchdown])
    ctx.SetDiscreteState(np.asarray(zmp_sim, float))
    return ctx


def test_regulator_ports():
    """Regulator: inputs com_state(4), reference_com(2), desired_zmp(2), touchdown(1); output simulated_zmp(2)."""
    assert _ports(SimulatedRegulator(CFG)) == (
        [("com_state", 4), ("reference_com", 2), ("desired_zmp", 2), ("touchdown", 1)],
        [("simulated_zmp", 2)])


def test_regulator_gains_are_the_placed_ones():
    """The regulator's gains are eq. (5)'s pole-placed gains for poles_x / poles_y."""
    reg = SimulatedRegulator(CFG)
    np.testing.assert_allclose(reg.gains_x, regulator_gains(OMEGA2, CFG.poles_x), rtol=1e-12)
    np.testing.assert_allclose(reg.gains_y, regulator_gains(OMEGA2, CFG.poles_y), rtol=1e-12)


def test_regulator_one_update_is_euler_step_of_eq5():
    """One discrete update gives x~_Z + T k^T([ref, 0, ref] - [x, xdot, x~_Z]) per axis."""
    reg = SimulatedRegulator(CFG)
    com, ref, zs = np.array([0.05, 0.01, 0.2, -0.1]), np.array([0.27, FY]), np.array([0.02, -0.01])
    ctx = _regulator_context(reg, com=com, ref=ref, zmp_sim=zs)
    new = _update_once(reg, ctx)
    expected = []
    for axis, poles in ((0, CFG.poles_x), (1, CFG.poles_y)):
        k = regulator_gains(OMEGA2, poles)
        u = k[0] * (ref[axis] - com[axis]) + k[1] * (0.0 - com[2 + axis]) + k[2] * (ref[axis] - zs[axis])
        expected.append(zs[axis] + T * u)
    np.testing.assert_allclose(new, expected, rtol=1e-12)
    np.testing.assert_allclose(reg.simulated_zmp_output.Eval(ctx), expected, rtol=1e-12)


def test_regulator_touchdown_resets_to_desired_zmp():
    """With touchdown = 1 the update sets the simulated ZMP to the desired ZMP input."""
    reg = SimulatedRegulator(CFG)
    ctx = _regulator_context(reg, des=(0.355, -0.03), touchdown=1.0)
    np.testing.assert_array_equal(_update_once(reg, ctx), [0.355, -0.03])


def test_regulator_default_state_and_output():
    """Default simulated ZMP is the initial COM; the output is the discrete state."""
    reg = SimulatedRegulator(WalkConfig(initial_com_m=[0.01, 0.02]).validate())
    ctx = reg.CreateDefaultContext()
    np.testing.assert_array_equal(reg.simulated_zmp_output.Eval(ctx), [0.01, 0.02])


def test_regulator_no_feedthrough():
    """simulated_zmp does not depend directly on any input (it is the discrete state)."""
    assert not any(_feedthrough(SimulatedRegulator(CFG)).values())


def test_regulator_simulation_converges_geometrically():
    """With the COM at rest on ref, N ticks give ref - (ref - x~_Z0)(1 - T k_3)^N per axis."""
    reg = SimulatedRegulator(CFG)
    ref = np.array([0.1, -0.05])
    sim = Simulator(reg)
    ctx = sim.get_mutable_context()
    _fix(reg, ctx, com_state=[ref[0], ref[1], 0, 0], reference_com=ref, desired_zmp=[0, 0], touchdown=[0])
    ctx.SetDiscreteState([0.0, 0.0])
    sim.AdvanceTo(0.01)  # updates at t = 0, T, ..., 9T
    k3 = np.array([reg.gains_x[2], reg.gains_y[2]])
    np.testing.assert_allclose(reg.simulated_zmp_output.Eval(ctx), ref - ref * (1 - T * k3) ** 10, rtol=1e-9)


def test_regulator_contexts_independent_and_outputs_pure():
    """Advancing one regulator context leaves another unchanged; Eval is repeatable and stateless."""
    reg = SimulatedRegulator(CFG)
    a, b = _regulator_context(reg), _regulator_context(reg)
    before_b = b.get_discrete_state_vector().CopyToVector()
    sim = Simulator(reg, a)
    sim.AdvanceTo(0.02)
    assert not np.allclose(a.get_discrete_state_vector().CopyToVector(), before_b)
    np.testing.assert_array_equal(b.get_discrete_state_vector().CopyToVector(), before_b)
    np.testing.assert_array_equal(reg.simulated_zmp_output.Eval(b), before_b)
    state_a = a.get_discrete_state_vector().CopyToVector()
    y1 = reg.simulated_zmp_output.Eval(a).copy()
    y2 = reg.simulated_zmp_output.Eval(a).copy()
    np.testing.assert_array_equal(y1, y2)
    np.testing.assert_array_equal(a.get_discrete_state_vector().CopyToVector(), state_a)
    # Evaluating the update does not apply it.
    reg.EvalUniquePeriodicDiscreteUpdate(b)
    np.testing.assert_array_equal(b.get_discrete_state_vector().CopyToVector(), before_b)


# ============================================================================
# ZmpSaturator

DOUBLE_SUPPORT = [0.0, FY, 0.0, -FY, 1.0, 1.0]
LEFT_ONLY = [0.0, FY, 0.0, -FY, 1.0, 0.0]
RIGHT_ONLY = [0.0, FY, 0.0, -FY, 0.0, 1.0]


def _saturate(sat, zmp, support):
    ctx = sat.CreateDefaultContext()
    _fix(sat, ctx, simulated_zmp=zmp, support=support)
    return sat.desired_zmp_output.Eval(ctx).copy()


def test_saturator_ports_and_feedthrough():
    """Saturator: inputs simulated_zmp(2), support(6) -> desired_zmp(2), feedthrough from both."""
    sat = ZmpSaturator(CFG)
    assert _ports(sat) == ([("simulated_zmp", 2), ("support", 6)], [("desired_zmp", 2)])
    ft = _feedthrough(sat)
    assert ft[("simulated_zmp", "desired_zmp")] and ft[("support", "desired_zmp")]


@pytest.mark.parametrize("zmp,support", [
    ((0.0, 0.0), DOUBLE_SUPPORT),
    ((0.05, -0.07), DOUBLE_SUPPORT),
    ((0.0, 0.05), LEFT_ONLY),
    ((-0.03, -0.02), RIGHT_ONLY),
])
def test_saturator_inside_point_unchanged(zmp, support):
    """A simulated ZMP inside the support polygon passes unchanged."""
    np.testing.assert_array_equal(_saturate(ZmpSaturator(CFG), zmp, support), zmp)


@pytest.mark.parametrize("zmp,support,expected", [
    ((0.1, 0.0), DOUBLE_SUPPORT, (TOE, 0.0)),                    # ahead of both toes
    ((-0.1, 0.02), DOUBLE_SUPPORT, (-HEEL, 0.02)),               # behind the heels
    ((0.0, 0.2), DOUBLE_SUPPORT, (0.0, FY + SIDE)),              # left of the left sole
    ((0.1, 0.1), DOUBLE_SUPPORT, (TOE, FY + SIDE)),              # corner
    ((0.0, 0.0), LEFT_ONLY, (0.0, FY - SIDE)),                   # between feet, left only
    ((0.0, 0.0), RIGHT_ONLY, (0.0, -FY + SIDE)),                 # between feet, right only
    ((0.1, -0.1), LEFT_ONLY, (TOE, FY - SIDE)),                  # corner of the left sole
])
def test_saturator_outside_point_goes_to_nearest(zmp, support, expected):
    """An outside simulated ZMP goes to the nearest point of the grounded soles' hull."""
    np.testing.assert_allclose(_saturate(ZmpSaturator(CFG), zmp, support), expected, atol=1e-15)


def test_saturator_offset_double_support_uses_hull():
    """With offset feet, a point between the soles is inside the hull; one beside the diagonal edge projects on it."""
    support = [0.3, FY, 0.0, -FY, 1.0, 1.0]
    sat = ZmpSaturator(CFG)
    np.testing.assert_array_equal(_saturate(sat, (0.15, 0.0), support), (0.15, 0.0))
    # Diagonal hull edge from the right sole's front-outer corner to the left sole's front-inner corner.
    a, b = np.array([TOE, -FY - SIDE]), np.array([0.3 + TOE, FY - SIDE])
    q = np.array([0.2, -0.1])
    t = (q - a) @ (b - a) / ((b - a) @ (b - a))
    assert 0.0 < t < 1.0
    expected = a + t * (b - a)
    got = _saturate(sat, q, support)
    np.testing.assert_allclose(got, expected, atol=1e-12)
    assert abs((q - got) @ (b - a)) < 1e-12  # perpendicular foot on the edge


def test_saturator_output_pure():
    """Evaluating the desired ZMP twice gives the same value."""
    sat = ZmpSaturator(CFG)
    ctx = sat.CreateDefaultContext()
    _fix(sat, ctx, simulated_zmp=(0.2, 0.3), support=DOUBLE_SUPPORT)
    y1 = sat.desired_zmp_output.Eval(ctx).copy()
    np.testing.assert_array_equal(sat.desired_zmp_output.Eval(ctx), y1)


# ============================================================================
# GaitTransition


def _gait_context(gt, g=None, com=(0, 0, 0, 0), des=(0.0, 0.0), feet=FEET0):
    ctx = gt.CreateDefaultContext()
    _fix(gt, ctx, com_state=com, desired_zmp=des, filtered_foot_positions=feet)
    if g is not None:
        ctx.SetDiscreteState(g)
    return ctx


def _state(ctx):
    return ctx.get_discrete_state_vector().CopyToVector()


def test_gait_transition_ports():
    """GaitTransition ports: com_state(4), desired_zmp(2), filtered_foot_positions(4), foot_contact(2) -> 13, 2, 6, 1."""
    assert _ports(GaitTransition(CFG)) == (
        [("com_state", 4), ("desired_zmp", 2), ("filtered_foot_positions", 4), ("foot_contact", 2)],
        [("gait_state", gs.SIZE), ("reference_com", 2), ("support", 6), ("touchdown", 1)])


def test_gait_transition_feedthrough():
    """gait_state and support have no feedthrough; reference_com and touchdown only from the feet and their contact."""
    ft = _feedthrough(GaitTransition(CFG))
    for (i, o), v in ft.items():
        expected = i in ("filtered_foot_positions", "foot_contact") and o in ("reference_com", "touchdown")
        assert v == expected, (i, o)


def test_gait_transition_initial_state():
    """Initially double support, the non-swinging foot pivots and ref = (x_S + r s, y_S)."""
    gt = GaitTransition(CFG)
    ctx = _gait_context(gt)
    g = _state(ctx)
    assert g[gs.PHASE] == gs.DOUBLE and g[gs.PIVOT] == gs.LEFT and g[gs.STAGE] == gs.WALKING
    np.testing.assert_allclose(g[gs.LEFT_X:gs.RIGHT_Y + 1], FEET0)
    np.testing.assert_allclose(gt.reference_com_output.Eval(ctx), [CFG.r * CFG.stride_m, FY])
    np.testing.assert_allclose(gt.support_output.Eval(ctx), [0, FY, 0, -FY, 1, 1])
    assert gt.touchdown_output.Eval(ctx)[0] == 0.0
    gt2 = GaitTransition(WalkConfig(first_swing_foot="left").validate())
    g2 = _state(_gait_context(gt2))
    assert g2[gs.PIVOT] == gs.RIGHT
    np.testing.assert_allclose(g2[gs.REF_X:gs.REF_Y + 1], [CFG.r * CFG.stride_m, -FY])


def test_gait_transition_liftoff_when_desired_zmp_in_pivot_sole():
    """One update lifts the kicking foot when the desired ZMP is inside the pivot sole, storing p_K0 and radius."""
    gt = GaitTransition(CFG)
    ctx = _gait_context(gt, des=(0.01, FY - SIDE + 1e-4))
    g = _update_once(gt, ctx)
    assert g[gs.PHASE] == gs.SINGLE and g[gs.PIVOT] == gs.LEFT
    np.testing.assert_allclose(g[gs.KICK0_X:gs.KICK0_Y + 1], [0.0, -FY])
    assert g[gs.RADIUS] == pytest.approx(abs(0.0 - 0.0 + CFG.stride_m))
    assert g[gs.STEPS_DONE] == 0
    np.testing.assert_allclose(gt.support_output.Eval(ctx), [0, FY, 0, -FY, 1, 0])


@pytest.mark.parametrize("des", [(0.0, 0.0), (0.0, -FY), (TOE + 0.01, FY), (0.0, FY - SIDE - 1e-4)])
def test_gait_transition_no_liftoff_outside_pivot_sole(des):
    """The state does not change when the desired ZMP is outside the pivot sole."""
    gt = GaitTransition(CFG)
    ctx = _gait_context(gt, des=des)
    before = _state(ctx)
    np.testing.assert_array_equal(_update_once(gt, ctx), before)


@pytest.mark.parametrize("stride,pivot,left,right,expected", [
    (0.3, gs.LEFT, (0.3, FY), (0.0, -FY), 0.6),
    (0.3, gs.RIGHT, (0.3, FY), (0.6, -FY), 0.6),
    (0.2, gs.LEFT, (0.3, FY), (0.0, -FY), 0.5),
    (0.1, gs.RIGHT, (0.5, FY), (0.2, -FY), 0.2),
])
def test_gait_transition_radius_formula(stride, pivot, left, right, expected):
    """The stored landing radius is |x_S - x_K0 + s|."""
    cfg = WalkConfig(stride_m=stride).validate()
    gt = GaitTransition(cfg)
    p = left if pivot == gs.LEFT else right
    g0 = _gait(pivot=pivot, left=left, right=right, ref=(p[0] + cfg.r * stride, p[1]))
    ctx = _gait_context(gt, g0, des=p, feet=np.concatenate([left, right]))
    g = _update_once(gt, ctx)
    assert g[gs.PHASE] == gs.SINGLE
    k = right if pivot == gs.LEFT else left
    np.testing.assert_allclose(g[gs.KICK0_X:gs.KICK0_Y + 1], k)
    assert g[gs.RADIUS] == pytest.approx(expected, rel=1e-12)


def _single_right_swing(steps=0, radius=0.3, ref=(0.27, FY)):
    return _gait(phase=gs.SINGLE, pivot=gs.LEFT, kick0=(0.0, -FY), radius=radius, steps=steps, ref=ref)


def test_gait_transition_touchdown_at_landing_radius():
    """At the landing radius touchdown = 1; the update lands the foot, switches pivot, counts, sets eq. (11)."""
    gt = GaitTransition(CFG)
    landed = (0.3, -FY - 0.005)  # |p - p_K0| = hypot(0.3, 0.005) > radius 0.3
    ctx = _gait_context(gt, _single_right_swing(), feet=[0.0, FY, *landed])
    assert gt.touchdown_output.Eval(ctx)[0] == 1.0
    g = _update_once(gt, ctx)
    assert g[gs.PHASE] == gs.DOUBLE
    assert g[gs.PIVOT] == gs.RIGHT
    assert g[gs.STEPS_DONE] == 1
    np.testing.assert_allclose(g[gs.RIGHT_X:gs.RIGHT_Y + 1], landed)
    np.testing.assert_allclose(g[gs.LEFT_X:gs.LEFT_Y + 1], [0.0, FY])
    assert g[gs.STAGE] == gs.WALKING
    np.testing.assert_allclose(g[gs.REF_X:gs.REF_Y + 1], [landed[0] + CFG.r * CFG.stride_m, landed[1]])
    np.testing.assert_allclose(gt.reference_com_output.Eval(ctx), [landed[0] + CFG.r * CFG.stride_m, landed[1]])
    assert gt.touchdown_output.Eval(ctx)[0] == 0.0
    np.testing.assert_allclose(gt.support_output.Eval(ctx), [0, FY, *landed, 1, 1])


def test_gait_transition_touchdown_exactly_at_radius():
    """theta = 1 exactly at the radius lands; just inside it does not."""
    gt = GaitTransition(CFG)
    ctx = _gait_context(gt, _single_right_swing(), feet=[0.0, FY, 0.3, -FY])
    assert gt.touchdown_output.Eval(ctx)[0] == 1.0
    ctx = _gait_context(gt, _single_right_swing(), feet=[0.0, FY, 0.299, -FY])
    assert gt.touchdown_output.Eval(ctx)[0] == 0.0
    before = _state(ctx)
    np.testing.assert_array_equal(_update_once(gt, ctx), before)


def test_gait_transition_touchdown_on_contact_late_in_the_swing():
    """With foot_contact connected the swinging foot lands on contact once theta >= contact_touchdown_theta."""
    import dataclasses
    cfg = dataclasses.replace(CFG, full_body=dataclasses.replace(CFG.full_body, contact_touchdown_theta=0.8))
    gt = GaitTransition(cfg.validate())
    for x, contact, lands in ((0.27, (1, 1), True), (0.27, (1, 0), False), (0.21, (1, 1), False)):
        ctx = _gait_context(gt, _single_right_swing(), feet=[0.0, FY, x, -FY])
        assert gt.touchdown_output.Eval(ctx)[0] == 0.0  # not connected: theta = 0.9 or 0.7 < 1
        _fix(gt, ctx, foot_contact=contact)
        assert gt.touchdown_output.Eval(ctx)[0] == float(lands), (x, contact)
        g = _update_once(gt, ctx)
        assert (g[gs.PHASE] == gs.DOUBLE) == lands
        if lands:
            np.testing.assert_allclose(g[gs.RIGHT_X:gs.RIGHT_Y + 1], [x, -FY])  # where it touched
    # The paper's default (1.0): contact before theta = 1 does not land.
    gt1 = GaitTransition(CFG)
    ctx = _gait_context(gt1, _single_right_swing(), feet=[0.0, FY, 0.29, -FY])
    _fix(gt1, ctx, foot_contact=(1, 1))
    assert gt1.touchdown_output.Eval(ctx)[0] == 0.0


def test_gait_transition_left_swing_touchdown():
    """A left swing (pivot right) lands the left foot and makes it the pivot."""
    gt = GaitTransition(CFG)
    g0 = _gait(phase=gs.SINGLE, pivot=gs.RIGHT, right=(0.3, -FY), kick0=(0.0, FY), radius=0.6, steps=1,
               ref=(0.57, -FY))
    ctx = _gait_context(gt, g0, feet=[0.6, FY, 0.3, -FY])
    assert gt.touchdown_output.Eval(ctx)[0] == 1.0
    g = _update_once(gt, ctx)
    assert g[gs.PIVOT] == gs.LEFT and g[gs.STEPS_DONE] == 2 and g[gs.PHASE] == gs.DOUBLE
    np.testing.assert_allclose(g[gs.REF_X:gs.REF_Y + 1], [0.6 + CFG.r * CFG.stride_m, FY])


def test_gait_transition_stop_modified_reading():
    """Modified: after the last step ref = (mid x, landed y), then the midpoint once the COM is slow."""
    cfg = WalkConfig(steps=1, reading="modified").validate()
    gt = GaitTransition(cfg)
    landed = (0.3, -FY - 0.005)
    ctx = _gait_context(gt, _single_right_swing(), com=(0.1, 0.0, 0.3, 0.0), feet=[0.0, FY, *landed])
    g = _update_once(gt, ctx)
    assert g[gs.STAGE] == gs.STOPPING and g[gs.STEPS_DONE] == 1
    np.testing.assert_allclose(g[gs.REF_X:gs.REF_Y + 1], [0.15, landed[1]])
    np.testing.assert_allclose(gt.reference_com_output.Eval(ctx), [0.15, landed[1]])
    # COM still fast: nothing changes, even with the desired ZMP in the pivot sole (no more lift-off).
    _fix(gt, ctx, com_state=(0.1, 0.0, 0.04, 0.04), desired_zmp=landed)
    g2 = _update_once(gt, ctx)
    np.testing.assert_array_equal(g2, g)
    # COM slower than settle_speed_mps: reference to the feet midpoint.
    _fix(gt, ctx, com_state=(0.1, 0.0, 0.03, -0.03))
    g3 = _update_once(gt, ctx)
    assert g3[gs.STAGE] == gs.SETTLED and g3[gs.PHASE] == gs.DOUBLE
    np.testing.assert_allclose(g3[gs.REF_X:gs.REF_Y + 1], [0.15, 0.5 * (FY + landed[1])])
    # Settled: the state stays.
    np.testing.assert_array_equal(_update_once(gt, ctx), g3)


def test_gait_transition_stop_literal_reading():
    """Literal: after the last step the reference goes straight to the feet midpoint."""
    cfg = WalkConfig(steps=1, reading="literal").validate()
    gt = GaitTransition(cfg)
    landed = (0.3, -FY - 0.005)
    ctx = _gait_context(gt, _single_right_swing(), com=(0.1, 0.0, 0.3, 0.0), feet=[0.0, FY, *landed])
    g = _update_once(gt, ctx)
    assert g[gs.STAGE] == gs.SETTLED and g[gs.STEPS_DONE] == 1
    np.testing.assert_allclose(g[gs.REF_X:gs.REF_Y + 1], [0.15, 0.5 * (FY + landed[1])])


def test_gait_transition_zero_steps_never_lifts():
    """With steps = 0 the walk is settled from the start and never lifts a foot."""
    gt = GaitTransition(WalkConfig(steps=0).validate())
    ctx = _gait_context(gt, des=(0.0, FY))
    g = _update_once(gt, ctx)
    assert g[gs.PHASE] == gs.DOUBLE and g[gs.STAGE] == gs.SETTLED


@pytest.mark.parametrize("x", [0.0, 0.075, 0.15, 0.225, 0.3])
def test_gait_transition_modified_blends_lateral_reference(x):
    """Modified single support: ref y = (1 - theta) y_S + theta y_K0; ref x = x_S + r s."""
    gt = GaitTransition(WalkConfig(reading="modified").validate())
    ctx = _gait_context(gt, _single_right_swing(), feet=[0.0, FY, x, -FY])
    theta = min(x / 0.3, 1.0)
    np.testing.assert_allclose(gt.reference_com_output.Eval(ctx),
                               [0.27, (1 - theta) * FY + theta * (-FY)], atol=1e-15)


@pytest.mark.parametrize("x", [0.0, 0.15, 0.3])
def test_gait_transition_literal_does_not_blend(x):
    """Literal single support: ref = (x_S + r s, y_S) whatever the swing progress."""
    gt = GaitTransition(WalkConfig(reading="literal").validate())
    ctx = _gait_context(gt, _single_right_swing(), feet=[0.0, FY, x, -FY])
    np.testing.assert_allclose(gt.reference_com_output.Eval(ctx), [0.27, FY], atol=1e-15)


def test_gait_transition_contexts_independent_and_outputs_pure():
    """Updating one GaitTransition context leaves another alone; Eval is repeatable and stateless."""
    gt = GaitTransition(CFG)
    a = _gait_context(gt, des=(0.0, FY))
    b = _gait_context(gt, des=(0.0, FY))
    before = _state(b)
    _update_once(gt, a)
    assert _state(a)[gs.PHASE] == gs.SINGLE
    np.testing.assert_array_equal(_state(b), before)
    np.testing.assert_array_equal(gt.gait_state_output.Eval(b), before)
    _fix(gt, a, filtered_foot_positions=[0.0, FY, 0.15, -FY])
    sa = _state(a)
    for port in (gt.reference_com_output, gt.touchdown_output, gt.support_output, gt.gait_state_output):
        y1 = port.Eval(a).copy()
        np.testing.assert_array_equal(port.Eval(a), y1)
    np.testing.assert_array_equal(_state(a), sa)
    gt.EvalUniquePeriodicDiscreteUpdate(b)
    np.testing.assert_array_equal(_state(b), before)


def test_gait_transition_simulation_lifts_and_lands():
    """Simulated alone with fixed inputs the transition lifts off, then lands when the foot input arrives."""
    gt = GaitTransition(CFG)
    sim = Simulator(gt)
    ctx = sim.get_mutable_context()
    _fix(gt, ctx, com_state=(0, 0, 0, 0), desired_zmp=(0.0, FY), filtered_foot_positions=FEET0)
    sim.AdvanceTo(0.005)
    g = _state(ctx)
    assert g[gs.PHASE] == gs.SINGLE and g[gs.STEPS_DONE] == 0
    _fix(gt, ctx, filtered_foot_positions=[0.0, FY, 0.31, -FY], desired_zmp=(0.3, -FY))
    sim.AdvanceTo(0.01)
    g = _state(ctx)
    assert g[gs.STEPS_DONE] == 1 and g[gs.PIVOT] == gs.RIGHT
    # After landing with the desired ZMP in the new pivot (right) sole the left foot lifts.
    assert g[gs.PHASE] == gs.SINGLE
    np.testing.assert_allclose(g[gs.KICK0_X:gs.KICK0_Y + 1], [0.0, FY])
    assert g[gs.RADIUS] == pytest.approx(0.31 + 0.3)


# ============================================================================
# FootPlanner


def _planner_eval(cfg, g, com=(0, 0, 0, 0), zs=(0, 0), zd=(0, 0), feet=FEET0):
    fp = FootPlanner(cfg)
    ctx = fp.CreateDefaultContext()
    _fix(fp, ctx, com_state=com, simulated_zmp=zs, desired_zmp=zd, gait_state=g, filtered_foot_positions=feet)
    y1 = fp.foot_targets_output.Eval(ctx).copy()
    np.testing.assert_array_equal(fp.foot_targets_output.Eval(ctx), y1)  # pure
    return y1


def _eq8(y_prime, y_bar, a, sign):
    d = y_prime - y_bar
    return y_bar + 0.5 * (d + sign * math.sqrt(d * d + a))


def test_planner_ports_and_feedthrough():
    """FootPlanner: five inputs -> foot_targets(4), with feedthrough from every input."""
    fp = FootPlanner(CFG)
    assert _ports(fp) == (
        [("com_state", 4), ("simulated_zmp", 2), ("desired_zmp", 2), ("gait_state", gs.SIZE),
         ("filtered_foot_positions", 4)], [("foot_targets", 4)])
    assert all(_feedthrough(fp).values())


def test_planner_double_support_holds_standing_feet():
    """In double support the targets are the standing positions, whatever the ZMPs."""
    g = _gait(left=(0.3, FY), right=(0.0, -FY))
    out = _planner_eval(CFG, g, com=(0.1, 0, 0.3, 0), zs=(0.4, -0.1), zd=(0.055, 0.0),
                        feet=[0.29, FY, 0.01, -FY])
    np.testing.assert_array_equal(out, [0.3, FY, 0.0, -FY])


def test_planner_iota_negative_both_axes_right_leg():
    """iota < 0: x target = lambda_x x~_Z + (1 - lambda_x) x_S; y from eq. (6) then eq. (8), sign -1."""
    g = _single_right_swing()
    com, zs, zd = (0.1, 0.0, 0.3, 0.0), (0.2, -0.02), (0.055, 0.01)
    out = _planner_eval(CFG, g, com=com, zs=zs, zd=zd, feet=[0.0, FY, 0.05, -FY])
    assert (com[0] - zs[0]) * (com[0] - zd[0]) < 0 and (com[1] - zs[1]) * (com[1] - zd[1]) < 0
    x = CFG.lambda_x * zs[0] + (1 - CFG.lambda_x) * 0.0
    y_prime = CFG.lambda_y * zs[1] + (1 - CFG.lambda_y) * FY
    y_bar = FY - CFG.inner_boundary_offset_m
    y = _eq8(y_prime, y_bar, CFG.a_m2, -1.0)
    np.testing.assert_allclose(out, [0.0, FY, x, y], rtol=1e-12)
    assert out[3] < y_bar


def test_planner_iota_nonnegative_holds_current_position():
    """iota >= 0 on an axis: the kicking foot target holds its current filtered position on that axis."""
    g = _single_right_swing()
    com, zs, zd = (0.05, 0.0, 0.3, 0.0), (0.2, 0.02), (0.055, 0.01)
    assert (com[0] - zs[0]) * (com[0] - zd[0]) >= 0 and (com[1] - zs[1]) * (com[1] - zd[1]) >= 0
    out = _planner_eval(CFG, g, com=com, zs=zs, zd=zd, feet=[0.0, FY, 0.123, -0.051])
    np.testing.assert_array_equal(out, [0.0, FY, 0.123, -0.051])


def test_planner_iota_per_axis():
    """Each axis follows its own iota: x jumps while y holds, and the other way round."""
    g = _single_right_swing()
    feet = [0.0, FY, 0.05, -0.05]
    # x: iota < 0, y: iota > 0
    out = _planner_eval(CFG, g, com=(0.1, 0.0, 0, 0), zs=(0.2, 0.02), zd=(0.055, 0.01), feet=feet)
    np.testing.assert_allclose(out[2:], [CFG.lambda_x * 0.2, -0.05], rtol=1e-12)
    # x: iota > 0, y: iota < 0
    out = _planner_eval(CFG, g, com=(0.05, 0.0, 0, 0), zs=(0.2, -0.02), zd=(0.055, 0.01), feet=feet)
    y = _eq8(CFG.lambda_y * -0.02 + (1 - CFG.lambda_y) * FY, FY - CFG.inner_boundary_offset_m, CFG.a_m2, -1.0)
    np.testing.assert_allclose(out[2:], [0.05, y], rtol=1e-12)


def test_planner_eq8_keeps_right_kicking_foot_outside_ybar():
    """A lateral target across y-bar (toward the pivot) is pulled back below y-bar for the right leg."""
    g = _single_right_swing()
    com, zs, zd = (0.0, 0.02, 0, 0), (0.0, 0.03), (0.0, 0.01)
    out = _planner_eval(CFG, g, com=com, zs=zs, zd=zd, feet=[0.0, FY, 0.0, -FY])
    y_prime = CFG.lambda_y * 0.03 + (1 - CFG.lambda_y) * FY
    y_bar = FY - CFG.inner_boundary_offset_m
    assert y_prime > y_bar  # eq. (6) alone would cross the inner boundary
    assert out[3] == pytest.approx(_eq8(y_prime, y_bar, CFG.a_m2, -1.0), rel=1e-12)
    assert out[3] < y_bar


def test_planner_eq8_keeps_left_kicking_foot_outside_ybar():
    """Left kicking foot (pivot right): eq. (8) with sign +1 keeps the target above y-bar."""
    g = _gait(phase=gs.SINGLE, pivot=gs.RIGHT, right=(0.3, -FY), kick0=(0.0, FY), radius=0.6, steps=1,
              ref=(0.57, -FY))
    com, zs, zd = (0.0, -0.02, 0, 0), (0.0, -0.03), (0.0, -0.01)
    out = _planner_eval(CFG, g, com=com, zs=zs, zd=zd, feet=[0.1, FY, 0.3, -FY])
    y_prime = CFG.lambda_y * -0.03 + (1 - CFG.lambda_y) * -FY
    y_bar = -FY + CFG.inner_boundary_offset_m
    assert y_prime < y_bar
    np.testing.assert_allclose(out, [0.1, _eq8(y_prime, y_bar, CFG.a_m2, +1.0), 0.3, -FY], rtol=1e-12)
    assert out[1] > y_bar


# ============================================================================
# SwingFootTrajectory


def _swing_eval(g, feet):
    sw = SwingFootTrajectory(CFG)
    ctx = sw.CreateDefaultContext()
    _fix(sw, ctx, gait_state=g, filtered_foot_positions=feet)
    return sw.foot_positions_output.Eval(ctx).copy()


def test_swing_ports_and_feedthrough():
    """SwingFootTrajectory: gait_state(13), filtered_foot_positions(4) -> foot_positions(6), both feed through."""
    sw = SwingFootTrajectory(CFG)
    assert _ports(sw) == ([("gait_state", gs.SIZE), ("filtered_foot_positions", 4)], [("foot_positions", 6)])
    assert all(_feedthrough(sw).values())


def test_swing_apex_half_way():
    """Half-way along the landing radius the kicking foot is at height h; the pivot stays at its stand, z = 0."""
    out = _swing_eval(_single_right_swing(), [0.01, FY + 0.01, 0.15, -FY])
    np.testing.assert_allclose(out, [0.0, FY, 0.0, 0.15, -FY, CFG.swing_height_m], atol=1e-15)


def test_swing_zero_height_at_landing_and_liftoff():
    """At theta = 0 and at the landing radius the kicking foot height is 0."""
    out = _swing_eval(_single_right_swing(), [0.0, FY, 0.0, -FY])
    assert out[5] == 0.0
    out = _swing_eval(_single_right_swing(), [0.0, FY, 0.3, -FY])
    assert out[5] == 0.0
    out = _swing_eval(_single_right_swing(), [0.0, FY, 0.075, -FY])
    assert out[5] == pytest.approx(2 * CFG.swing_height_m * math.sqrt(0.25 * 0.75), rel=1e-12)


def test_swing_double_support_grounded():
    """In double support both feet are at their standing positions with z = 0."""
    out = _swing_eval(_gait(left=(0.3, FY), right=(0.0, -FY)), [0.2, 0.1, 0.1, -0.1])
    np.testing.assert_array_equal(out, [0.3, FY, 0.0, 0.0, -FY, 0.0])


def test_swing_left_foot_swing():
    """A left swing (pivot right) lifts the left foot; the right stays grounded."""
    g = _gait(phase=gs.SINGLE, pivot=gs.RIGHT, right=(0.3, -FY), kick0=(0.0, FY), radius=0.6)
    out = _swing_eval(g, [0.3, FY, 0.3, -FY])
    np.testing.assert_allclose(out, [0.3, FY, CFG.swing_height_m, 0.3, -FY, 0.0], atol=1e-15)


# ============================================================================
# IpObserver


def test_ip_observer_ports_and_feedthrough():
    """IpObserver: desired_zmp(2), com_state(4) -> desired_com_state(4), desired_com(3); no feedthrough."""
    obs = IpObserver(CFG)
    assert _ports(obs) == ([("desired_zmp", 2), ("com_state", 4)],
                           [("desired_com_state", 4), ("desired_com", 3)])
    assert not any(_feedthrough(obs).values())


def test_ip_observer_derivatives_analytic():
    """Derivatives: omega^2 (p_d - p_Z) + L_p (p_m - p_d) + L_v (v_m - v_d), L_p = omega^2 + w^2, L_v = 2 w."""
    w = 20.0
    obs = IpObserver(CFG, observer_bandwidth_radps=w)
    ctx = obs.CreateDefaultContext()
    s = np.array([0.02, -0.01, 0.1, 0.05])
    m = np.array([0.025, -0.012, 0.08, 0.06])
    zmp = np.array([0.05, 0.01])
    ctx.SetContinuousState(s)
    _fix(obs, ctx, desired_zmp=zmp, com_state=m)
    d = obs.EvalTimeDerivatives(ctx).CopyToVector()
    acc = OMEGA2 * (s[0:2] - zmp) + (OMEGA2 + w * w) * (m[0:2] - s[0:2]) + 2 * w * (m[2:4] - s[2:4])
    np.testing.assert_allclose(d, np.concatenate([s[2:4], acc]), rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(obs.desired_com_state_output.Eval(ctx), s)
    np.testing.assert_allclose(obs.desired_com_output.Eval(ctx), [s[0], s[1], CFG.com_height_m])
    # With the measured state equal to the observer's, the correction vanishes (pure pendulum).
    _fix(obs, ctx, com_state=s)
    d = obs.EvalTimeDerivatives(ctx).CopyToVector()
    np.testing.assert_allclose(d[2:4], OMEGA2 * (s[0:2] - zmp), rtol=1e-12)


def test_ip_observer_simulation_critically_damped():
    """Measured COM at rest on the ZMP: the observer error decays as e0 (1 + w t) exp(-w t)."""
    w = 20.0
    obs = IpObserver(CFG, observer_bandwidth_radps=w)
    sim = Simulator(obs)
    ctx = sim.get_mutable_context()
    ctx.SetContinuousState([0.01, -0.02, 0.0, 0.0])
    _fix(obs, ctx, desired_zmp=[0.0, 0.0], com_state=[0.0, 0.0, 0.0, 0.0])
    sim.get_mutable_integrator().set_target_accuracy(1e-10)
    sim.get_mutable_integrator().set_maximum_step_size(1e-3)
    for t in (0.05, 0.1, 0.2):
        sim.AdvanceTo(t)
        s = ctx.get_continuous_state_vector().CopyToVector()
        np.testing.assert_allclose(s[0:2], np.array([0.01, -0.02]) * (1 + w * t) * math.exp(-w * t),
                                   rtol=1e-6, atol=1e-10)


# ============================================================================
# FootTargetFilter


def test_filter_ports_and_feedthrough():
    """FootTargetFilter: foot_targets(4) -> filtered_foot_positions(4), no direct feedthrough."""
    f = FootTargetFilter(CFG.filter_tau_s, 4)
    assert _ports(f) == ([("foot_targets", 4)], [("filtered_foot_positions", 4)])
    assert not f.HasDirectFeedthrough(0, 0)


def test_filter_step_response_matches_second_order():
    """The simulated step response is 1 - (1 + t/tau) exp(-t/tau) of 1/(tau s + 1)^2, to 1e-4."""
    tau = CFG.filter_tau_s
    f = FootTargetFilter(tau, 4)
    sim = Simulator(f)
    ctx = sim.get_mutable_context()
    amp = np.array([1.0, -0.5, 0.3, 2.0])
    f.foot_targets_input.FixValue(ctx, amp)
    sim.get_mutable_integrator().set_maximum_step_size(1e-3)
    sim.Initialize()
    for t in np.linspace(0.005, 0.2, 40):
        sim.AdvanceTo(t)
        y = f.filtered_foot_positions_output.Eval(ctx)
        np.testing.assert_allclose(y, amp * (1 - (1 + t / tau) * math.exp(-t / tau)), rtol=0, atol=1e-4)


def test_filter_set_steady_output():
    """set_steady_output puts the output at the value with zero derivatives."""
    f = FootTargetFilter(CFG.filter_tau_s, 4)
    ctx = f.CreateDefaultContext()
    f.set_steady_output(ctx, FEET0)
    f.foot_targets_input.FixValue(ctx, FEET0)
    np.testing.assert_allclose(f.filtered_foot_positions_output.Eval(ctx), FEET0, atol=1e-15)
    np.testing.assert_allclose(f.EvalTimeDerivatives(ctx).CopyToVector(), 0.0, atol=1e-12)
