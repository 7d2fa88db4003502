"""simreg_drake.plants.pendulum: InvertedPendulumPlant (eq. 1-2) and OptionalVectorInput."""

import math

import numpy as np
from pydrake.systems.analysis import Simulator

from simreg_drake.config import WalkConfig
from simreg_drake.plants.pendulum import InvertedPendulumPlant, OptionalVectorInput
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, fix, ports, simulate_open_loop

CFG = WalkConfig().validate()
OMEGA2 = CFG.omega2


def _plant(initial_com_m=(0.0, 0.0)):
    return InvertedPendulumPlant(gravity_mps2=CFG.gravity_mps2, com_height_m=CFG.com_height_m, mass_kg=CFG.mass_kg,
                                 initial_com_m=initial_com_m)


def test_pendulum_ports():
    """Pendulum: inputs zmp(2), external_force(2); output com_state(4)."""
    assert ports(_plant()) == ([("zmp", 2), ("external_force", 2)], [("com_state", 4)])
    assert _plant().mass_kg == CFG.mass_kg


def test_pendulum_derivatives_analytic():
    """Pendulum derivatives are [xdot, ydot, omega^2 (p - p_Z) + F / m]; com_state is the state."""
    plant = _plant()
    ctx = plant.CreateDefaultContext()
    s = np.array([0.02, -0.01, 0.1, 0.2])
    ctx.SetContinuousState(s)
    zmp, force = np.array([0.05, 0.01]), np.array([3.0, -2.0])
    fix(plant, ctx, zmp=zmp, external_force=force)
    d = plant.EvalTimeDerivatives(ctx).CopyToVector()
    np.testing.assert_allclose(d[0:2], s[2:4], rtol=0, atol=1e-15)
    np.testing.assert_allclose(d[2:4], OMEGA2 * (s[0:2] - zmp) + force / CFG.mass_kg, rtol=1e-14)
    np.testing.assert_array_equal(plant.com_state_output.Eval(ctx), s)


def test_pendulum_unconnected_force_reads_zero():
    """With external_force not connected the acceleration is omega^2 (p - p_Z)."""
    plant = _plant()
    ctx = plant.CreateDefaultContext()
    s = np.array([0.03, 0.02, 0.0, 0.0])
    ctx.SetContinuousState(s)
    fix(plant, ctx, zmp=[0.0, 0.05])
    d = plant.EvalTimeDerivatives(ctx).CopyToVector()
    np.testing.assert_allclose(d[2:4], OMEGA2 * (s[0:2] - [0.0, 0.05]), rtol=1e-14)


def test_pendulum_default_state_and_no_feedthrough():
    """Default state is the initial COM at rest; com_state has no direct feedthrough."""
    plant = _plant(initial_com_m=(0.01, -0.02))
    ctx = plant.CreateDefaultContext()
    np.testing.assert_array_equal(ctx.get_continuous_state_vector().CopyToVector(), [0.01, -0.02, 0, 0])
    assert not any(feedthrough(plant).values())


def test_pendulum_simulation_matches_cosh():
    """From rest at x0 with the ZMP at 0 the pendulum follows x0 cosh(omega t)."""
    plant = _plant()
    sim = Simulator(plant)
    ctx = sim.get_mutable_context()
    ctx.SetContinuousState([0.01, -0.005, 0.0, 0.0])
    fix(plant, ctx, zmp=[0.0, 0.0], external_force=[0.0, 0.0])
    sim.get_mutable_integrator().set_target_accuracy(1e-10)
    sim.get_mutable_integrator().set_maximum_step_size(1e-3)
    sim.AdvanceTo(0.3)
    w = math.sqrt(OMEGA2)
    s = ctx.get_continuous_state_vector().CopyToVector()
    np.testing.assert_allclose(s[0:2], np.array([0.01, -0.005]) * math.cosh(0.3 * w), rtol=1e-6)
    np.testing.assert_allclose(s[2:4], np.array([0.01, -0.005]) * w * math.sinh(0.3 * w), rtol=1e-6)


def test_pendulum_two_contexts_side_by_side():
    """Two contexts (different start and ZMP) advanced alternately end as each does alone."""
    plant = _plant()

    def make(x0, zmp):
        def f():
            ctx = plant.CreateDefaultContext()
            ctx.SetContinuousState([x0, 0.0, 0.0, 0.0])
            fix(plant, ctx, zmp=zmp, external_force=[1.0, 0.0])
            return ctx
        return f
    check_pure_and_side_by_side(plant, make(0.01, [0.0, 0.0]), make(-0.02, [0.01, 0.03]), 0.1)


def test_optional_vector_input_passes_or_zeros():
    """OptionalVectorInput: u(n) -> y(n), fed through; y = u when connected, zeros when not."""
    s = OptionalVectorInput(3)
    assert ports(s) == ([("u", 3)], [("y", 3)])
    assert feedthrough(s) == {("u", "y"): True}
    ctx = s.CreateDefaultContext()
    np.testing.assert_array_equal(s.y_output.Eval(ctx), [0.0, 0.0, 0.0])
    fix(s, ctx, u=[1.0, -2.0, 3.0])
    np.testing.assert_array_equal(s.y_output.Eval(ctx), [1.0, -2.0, 3.0])


def test_optional_vector_input_short_simulation():
    """Simulated with a ramp on u, y logs the ramp; the pendulum with nothing on external_force runs force-free."""
    out = simulate_open_loop(OptionalVectorInput(2), {"u": ([0.0, 0.1], [[0.0, 1.0], [1.0, 1.0]])}, 0.1)
    t, y = out["y"]
    np.testing.assert_allclose(y[:, 0], t / 0.1, atol=1e-12)
    np.testing.assert_allclose(y[:, 1], 1.0)
    t, com = simulate_open_loop(_plant(initial_com_m=(0.01, 0.0)), {"zmp": [0.01, 0.0]}, 0.1)["com_state"]
    np.testing.assert_allclose(com, [[0.01, 0.0, 0.0, 0.0]] * len(t), atol=1e-12)  # balanced over its ZMP
