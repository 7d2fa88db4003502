"""simreg_drake.blocks.simulated_regulator: SimulatedRegulator, the unbounded simulated ZMP (eq. 4-5)."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from simreg_drake.blocks.simulated_regulator import SimulatedRegulator, placed_gains
from simreg_drake.config import WalkConfig
from simreg_drake.core.regulator import realigned_zmp_rate, regulator_gains
from simreg_drake.errors import ConfigError
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, fix, ports, update_once

CFG = WalkConfig().validate()
OMEGA2 = CFG.omega2
T = CFG.control_period_s
FY = CFG.foot_y_m


def make_regulator(initial_zmp_m=(0.0, 0.0), **overrides):
    args = dict(omega2=OMEGA2, poles_x=CFG.poles_x, poles_y=CFG.poles_y, period_s=T, initial_zmp_m=initial_zmp_m)
    return SimulatedRegulator(**{**args, **overrides})


REG = make_regulator()


def _context(reg=REG, com=(0.05, 0.01, 0.2, -0.1), ref=(0.27, FY), des=(0.01, 0.02), touchdown=0.0,
             zmp_sim=(0.02, -0.01)):
    ctx = reg.CreateDefaultContext()
    fix(reg, ctx, com_state=com, reference_com=ref, desired_zmp=des, touchdown=[touchdown])
    ctx.SetDiscreteState(np.asarray(zmp_sim, float))
    return ctx


def test_regulator_ports():
    """Regulator: com_state(4), reference_com(2), desired_zmp(2), touchdown(1), zmp_reset(2), heading(1)
    -> simulated_zmp(2)."""
    assert ports(REG) == ([("com_state", 4), ("reference_com", 2), ("desired_zmp", 2), ("touchdown", 1),
                           ("zmp_reset", 2), ("heading", 1)], [("simulated_zmp", 2)])


def test_regulator_gains_are_the_placed_ones():
    """The regulator's gains are eq. (5)'s pole-placed gains for poles_x / poles_y."""
    np.testing.assert_allclose(REG.gains_x, regulator_gains(OMEGA2, CFG.poles_x), rtol=1e-12)
    np.testing.assert_allclose(REG.gains_y, regulator_gains(OMEGA2, CFG.poles_y), rtol=1e-12)


def test_unplaceable_poles_are_refused_naming_the_axis():
    """Poles python-control cannot place (here 1e-9 1/s apart) raise ConfigError naming poles_x / poles_y."""
    with pytest.raises(ConfigError, match="^poles_x"):
        make_regulator(poles_x=[-1.0e-9, -2.0e-9, -3.0e-9])
    with pytest.raises(ConfigError, match="^poles_y"):
        placed_gains(OMEGA2, [-1.0e-9, -2.0e-9, -3.0e-9], "poles_y")


def test_regulator_one_update_is_euler_step_of_eq5():
    """One discrete update gives x~_Z + T k^T([ref, 0, ref] - [x, xdot, x~_Z]) per axis."""
    com, ref, zs = np.array([0.05, 0.01, 0.2, -0.1]), np.array([0.27, FY]), np.array([0.02, -0.01])
    ctx = _context(com=com, ref=ref, zmp_sim=zs)
    expected = []
    for axis, poles in ((0, CFG.poles_x), (1, CFG.poles_y)):
        k = regulator_gains(OMEGA2, poles)
        u = k[0] * (ref[axis] - com[axis]) + k[1] * (0.0 - com[2 + axis]) + k[2] * (ref[axis] - zs[axis])
        expected.append(zs[axis] + T * u)
    np.testing.assert_allclose(REG.simulated_zmp_rate(com, ref, zs), (np.array(expected) - zs) / T, rtol=1e-12)
    new = update_once(REG, ctx)
    np.testing.assert_allclose(new, expected, rtol=1e-12)
    np.testing.assert_allclose(REG.simulated_zmp_output.Eval(ctx), expected, rtol=1e-12)


def test_regulator_touchdown_resets_to_desired_zmp():
    """With touchdown = 1 and zmp_reset unconnected the update sets the simulated ZMP to the desired ZMP input."""
    ctx = _context(des=(0.355, -0.03), touchdown=1.0)
    np.testing.assert_array_equal(update_once(REG, ctx), [0.355, -0.03])


def test_regulator_touchdown_resets_to_zmp_reset_when_connected():
    """With zmp_reset connected a touchdown resets the simulated ZMP to it; without touchdown it is not read."""
    ctx = _context(des=(0.355, -0.03), touchdown=1.0)
    fix(REG, ctx, zmp_reset=[0.02, 0.04])
    np.testing.assert_array_equal(update_once(REG, ctx), [0.02, 0.04])
    plain, with_reset = _context(), _context()
    fix(REG, with_reset, zmp_reset=[0.02, 0.04])
    np.testing.assert_array_equal(update_once(REG, with_reset), update_once(REG, plain))


def test_regulator_default_state_and_output():
    """Default simulated ZMP is initial_zmp_m; the output is the discrete state."""
    reg = make_regulator(initial_zmp_m=(0.01, 0.02))
    np.testing.assert_array_equal(reg.simulated_zmp_output.Eval(reg.CreateDefaultContext()), [0.01, 0.02])


def test_regulator_no_feedthrough():
    """simulated_zmp does not depend directly on any input (it is the discrete state)."""
    assert not any(feedthrough(REG).values())


def test_regulator_simulation_converges_geometrically():
    """With the COM at rest on ref, N ticks give ref - (ref - x~_Z0)(1 - T k_3)^N per axis."""
    ref = np.array([0.1, -0.05])
    sim = Simulator(REG)
    ctx = sim.get_mutable_context()
    fix(REG, ctx, com_state=[ref[0], ref[1], 0, 0], reference_com=ref, desired_zmp=[0, 0], touchdown=[0])
    ctx.SetDiscreteState([0.0, 0.0])
    sim.AdvanceTo(0.01)  # updates at t = 0, T, ..., 9T
    k3 = np.array([REG.gains_x[2], REG.gains_y[2]])
    np.testing.assert_allclose(REG.simulated_zmp_output.Eval(ctx), ref - ref * (1 - T * k3) ** 10, rtol=1e-9)


def test_regulator_two_contexts_side_by_side():
    """Two contexts advanced alternately end as each alone; Eval and the update's evaluation change nothing."""
    check_pure_and_side_by_side(REG, lambda: _context(), lambda: _context(ref=(0.1, -FY), zmp_sim=(0.0, 0.0)), 0.02)



# ----------------------------------------------------------------------------
# Walk-anywhere: the optional heading input (rule 7)

def test_regulator_heading_zero_is_the_unconnected_update():
    """heading fixed to 0: the update equals the unconnected one (the world's axes), bit for bit."""
    plain, headed = _context(), _context()
    fix(REG, headed, heading=[0.0])
    assert REG.heading_input.HasValue(headed) and not REG.heading_input.HasValue(plain)
    np.testing.assert_array_equal(update_once(REG, headed), update_once(REG, plain))


@pytest.mark.parametrize("psi", [0.3, -1.2, 0.5 * np.pi, 3.0])
def test_regulator_heading_update_is_the_realigned_euler_step(psi):
    """heading psi: the update is x~_Z + T realigned_zmp_rate(k_x, k_y, psi, ...), and differs from the world's."""
    com, ref, zs = (0.05, 0.01, 0.2, -0.1), (0.27, FY), (0.02, -0.01)
    ctx = _context(com=com, ref=ref, zmp_sim=zs)
    fix(REG, ctx, heading=[psi])
    rate = realigned_zmp_rate(tuple(REG.gains_x), tuple(REG.gains_y), psi, com, ref, zs)
    expected = [zs[0] + T * rate[0], zs[1] + T * rate[1]]
    new = update_once(REG, ctx)
    np.testing.assert_allclose(new, expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(REG.simulated_zmp_output.Eval(ctx), expected, rtol=0, atol=1e-15)
    assert np.max(np.abs(new - update_once(REG, _context(com=com, ref=ref, zmp_sim=zs)))) > 1e-6


def test_regulator_heading_touchdown_still_resets():
    """With heading connected a touchdown still resets the simulated ZMP to the desired ZMP."""
    ctx = _context(des=(0.355, -0.03), touchdown=1.0)
    fix(REG, ctx, heading=[0.7])
    np.testing.assert_array_equal(update_once(REG, ctx), [0.355, -0.03])


def test_regulator_heading_two_contexts_side_by_side():
    """Two headed contexts advanced alternately end as each alone, and differ by their heading."""
    def headed(psi):
        ctx = _context()
        fix(REG, ctx, heading=[psi])
        return ctx
    check_pure_and_side_by_side(REG, lambda: headed(0.0), lambda: headed(1.0), 0.02)
