"""The N-step capturability bound of the linear inverted pendulum (simreg_drake.core.capture)."""

import math

import pytest

from simreg_drake.core.capture import (capture_region_radius, capture_region_radius_closed_form,
                                       directional_impulse_bounds, max_recoverable_impulse, support_reach)

OMEGA = math.sqrt(9.8 / 0.27)
MASS = 5.53
R, L, DT, T_PUSH = 0.055, 0.45, 0.15, 0.1


@pytest.mark.parametrize("n", [0, 1, 2, 3, 7, math.inf])
def test_recursion_matches_closed_form(n):
    """d_N of the recursion equals r + l e (1 - e^N) / (1 - e)."""
    assert capture_region_radius(R, L, DT, OMEGA, n) == pytest.approx(
        capture_region_radius_closed_form(R, L, DT, OMEGA, n), rel=1e-12)


def test_recursion_grows_to_its_limit():
    """d_0 = r, d_N increases with N and converges to d_inf (mighty, l = 0.12 m: 134 mm at dt = 0.15 s)."""
    d = [capture_region_radius(R, L, DT, OMEGA, n) for n in range(30)]
    assert d[0] == R
    assert all(b > a for a, b in zip(d, d[1:]))
    assert d[-1] == pytest.approx(capture_region_radius(R, L, DT, OMEGA, math.inf), rel=1e-9)
    mighty = capture_region_radius(0.0564, 0.12, 0.15, math.sqrt(9.8 / 0.26), math.inf)
    assert mighty == pytest.approx(0.134, abs=0.002)


def _survives(impulse_ns, n_steps, dt_sim=1e-5, v0=0.0, first=DT, r0=R):
    """Integrates the ideal reaction: centre of pressure at the toe, a step of L at ``first`` after the push's onset
    and every DT after it; the COM over the foot point moving at ``v0`` (m/s) at the onset."""
    force = impulse_ns / T_PUSH
    x, v, foot, t, steps = 0.0, v0, 0.0, 0.0, 0
    while t < 3.0:
        if steps < n_steps and t >= first + steps * DT - 1e-12:
            foot, steps = foot + L, steps + 1
        cop = foot + (R if steps else r0)
        a = OMEGA ** 2 * (x - cop) + (force / MASS if t < T_PUSH else 0.0)
        x, v, t = x + v * dt_sim + 0.5 * a * dt_sim ** 2, v + a * dt_sim, t + dt_sim
        if steps == n_steps and t > max(T_PUSH, first + (n_steps - 1) * DT):
            return x + v / OMEGA <= cop + 1e-9  # the capture point is within the last support
    return False


@pytest.mark.parametrize("n", [0, 1, 2])
def test_impulse_bound_is_the_threshold_of_the_ideal_reaction(n):
    """Integrating the pendulum: 1 % under the bound is recovered with n steps, 1 % over it is not."""
    bound = max_recoverable_impulse(MASS, OMEGA, R, L, DT, n, T_PUSH)
    assert _survives(0.99 * bound, n)
    assert not _survives(1.01 * bound, n)


@pytest.mark.parametrize("n,v0", [(0, -0.1), (1, 0.3), (2, -0.4), (2, 0.5)])
def test_impulse_bound_from_a_moving_state_is_the_threshold(n, v0):
    """With the capture point xi0 = v0 / omega ahead of the foot at the onset, 1 % under the bound is recovered."""
    bound = max_recoverable_impulse(MASS, OMEGA, R, L, DT, n, T_PUSH, xi0_m=v0 / OMEGA)
    assert bound != pytest.approx(max_recoverable_impulse(MASS, OMEGA, R, L, DT, n, T_PUSH), rel=1e-3)
    assert _survives(0.99 * bound, n, v0=v0)
    assert not _survives(1.01 * bound, n, v0=v0)


@pytest.mark.parametrize("n,v0,first", [(1, 0.3, 0.05), (1, 0.0, 0.1), (2, 0.6, 0.0), (2, -0.2, 0.12)])
def test_impulse_bound_with_an_earlier_first_step_is_the_threshold(n, v0, first):
    """A foot already swinging lands ``first`` s after the onset (even during the push): 1 % under is recovered."""
    bound = max_recoverable_impulse(MASS, OMEGA, R, L, DT, n, T_PUSH, xi0_m=v0 / OMEGA, first_step_s=first)
    assert _survives(0.99 * bound, n, v0=v0, first=first)
    assert not _survives(1.01 * bound, n, v0=v0, first=first)


@pytest.mark.parametrize("n", [0, 1, 2])
def test_impulse_bound_with_a_wider_support_before_the_step(n):
    """A double support reaching r0 = 0.3 m behind the foot point before the first step: 1 % under is recovered."""
    bound = max_recoverable_impulse(MASS, OMEGA, R, L, DT, n, T_PUSH, xi0_m=0.05, first_step_s=DT, r0=0.3)
    assert bound > max_recoverable_impulse(MASS, OMEGA, R, L, DT, n, T_PUSH, xi0_m=0.05)
    assert _survives(0.99 * bound, n, v0=0.05 * OMEGA, r0=0.3)
    assert not _survives(1.01 * bound, n, v0=0.05 * OMEGA, r0=0.3)


def test_more_steps_recover_more():
    """The impulse bound grows with the number of steps and is largest for infinitely many."""
    b = [max_recoverable_impulse(MASS, OMEGA, R, L, DT, n, T_PUSH) for n in (0, 1, 2, math.inf)]
    assert b == sorted(b) and b[0] < b[1] < b[2] < b[3]


def test_support_reach_of_a_box():
    """The reach of a sole (toe, heel, sides) along a direction is its support function."""
    sole = (0.055, 0.04, 0.035, 0.035)
    assert support_reach(sole, 0.0) == pytest.approx(0.055)
    assert support_reach(sole, math.pi) == pytest.approx(0.04)
    assert support_reach(sole, math.pi / 2) == pytest.approx(0.035)
    assert support_reach(sole, math.pi / 4) == pytest.approx((0.055 + 0.035) / math.sqrt(2))


def test_directional_bounds_per_step_count():
    """directional_impulse_bounds gives the bound along a push direction for each step count."""
    out = directional_impulse_bounds(MASS, OMEGA, (R, 0.04, 0.035, 0.035), (L, L, 0.25, 0.25), DT, 0.0)
    assert out[0] == pytest.approx(max_recoverable_impulse(MASS, OMEGA, R, L, DT, 0))
    assert out[math.inf] == pytest.approx(max_recoverable_impulse(MASS, OMEGA, R, L, DT, math.inf))
    side = directional_impulse_bounds(MASS, OMEGA, (R, 0.04, 0.035, 0.035), (L, L, 0.25, 0.25), DT, 90.0)
    assert side[math.inf] < out[math.inf]
    # A capture point offset (x, y) counts by its component along the push: here (0.03, 0.04) at 90 deg.
    moving = directional_impulse_bounds(MASS, OMEGA, (R, 0.04, 0.035, 0.035), (L, L, 0.25, 0.25), DT, 90.0,
                                        xi0_m=(0.03, 0.04))
    assert moving[math.inf] == pytest.approx(max_recoverable_impulse(MASS, OMEGA, 0.035, 0.25, DT, math.inf,
                                                                     xi0_m=0.04))


def test_bad_arguments_raise():
    """A non-positive length, time or omega, or a push longer than a step, is refused naming it."""
    with pytest.raises(ValueError, match="^dt"):
        capture_region_radius(R, L, 0.0, OMEGA, 1)
    with pytest.raises(ValueError, match="^n"):
        capture_region_radius(R, L, DT, OMEGA, -1)
    with pytest.raises(ValueError, match="^push_s"):
        max_recoverable_impulse(MASS, OMEGA, R, L, 0.05, 1, 0.1)
    with pytest.raises(ValueError, match="^r0"):
        max_recoverable_impulse(MASS, OMEGA, R, L, DT, 1, 0.1, r0=0.01)
    with pytest.raises(ValueError, match="^first_step_s"):
        max_recoverable_impulse(MASS, OMEGA, R, L, DT, 1, 0.1, first_step_s=0.2)
    with pytest.raises(ValueError, match="^xi0_m"):
        max_recoverable_impulse(MASS, OMEGA, R, L, DT, 1, 0.1, xi0_m=math.nan)
