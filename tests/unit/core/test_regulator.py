"""simreg_drake.core.regulator: eq. (4)-(5), the COM-ZMP model and its pole-placed gains."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from simreg_drake.config import WalkConfig
from simreg_drake.core.regulator import lip_zmp_model, realigned_zmp_rate, regulator_gains, zmp_rate

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CFG = WalkConfig().validate()
OMEGA2 = CFG.omega2
far = st.floats(-1e3, 1e3)


def _closed_loop_eigs(omega2, poles):
    A, b = lip_zmp_model(omega2)
    k = regulator_gains(omega2, poles)
    return np.sort(np.linalg.eigvals(A - b @ k.reshape(1, 3)))


def test_lip_zmp_model_matches_eq4():
    """(A, b) of eq. (4) are [[0,1,0],[w2,0,-w2],[0,0,0]] and [0,0,1]."""
    A, b = lip_zmp_model(OMEGA2)
    np.testing.assert_array_equal(A, [[0, 1, 0], [OMEGA2, 0, -OMEGA2], [0, 0, 0]])
    np.testing.assert_array_equal(b.reshape(3), [0, 0, 1])


@pytest.mark.parametrize("poles", [CFG.poles_x, CFG.poles_y], ids=["x", "y"])
def test_regulator_gains_place_default_poles(poles):
    """eig(A - b k^T) equals the default x and y pole sets of section IV."""
    eig = _closed_loop_eigs(OMEGA2, poles)
    np.testing.assert_allclose(eig.imag, 0.0, atol=1e-8)
    np.testing.assert_allclose(eig.real, np.sort(poles), rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("omega2,poles", [
    (OMEGA2, [-1.0, -2.0, -3.0]),
    (OMEGA2, [-5.0, -7.0, -20.0]),
    (9.8 / 0.5, [-4.0, -8.0, -12.0]),
    (9.8 / 0.8, [-0.5, -15.0, -40.0]),
])
def test_regulator_gains_place_other_stable_poles(omega2, poles):
    """eig(A - b k^T) equals other stable pole sets for other pendulum heights."""
    eig = _closed_loop_eigs(omega2, poles)
    np.testing.assert_allclose(eig.imag, 0.0, atol=1e-7)
    np.testing.assert_allclose(eig.real, np.sort(poles), rtol=1e-7, atol=1e-7)


def test_regulator_gains_shape_and_characteristic_polynomial():
    """k has 3 entries and det(sI - A + b k^T) has the coefficients of prod(s - p)."""
    poles = CFG.poles_x
    k = regulator_gains(OMEGA2, poles)
    assert k.shape == (3,)
    A, b = lip_zmp_model(OMEGA2)
    np.testing.assert_allclose(np.poly(A - b @ k.reshape(1, 3)), np.poly(poles), rtol=1e-9, atol=1e-9)


def test_zmp_rate_matches_eq5_by_hand():
    """zmp_rate = k^T([ref, 0, ref] - [x, xdot, x~_Z]) of eq. (5)."""
    k = np.array([-23.9, -3.9, 19.0])
    ref, com, comdot, zs = 0.27, 0.05, 0.3, -0.01
    by_hand = k[0] * (ref - com) + k[1] * (0.0 - comdot) + k[2] * (ref - zs)
    assert zmp_rate(k, ref, com, comdot, zs) == pytest.approx(by_hand, rel=1e-14)
    kk = regulator_gains(OMEGA2, CFG.poles_x)
    state = np.array([com, comdot, zs])
    assert zmp_rate(kk, ref, com, comdot, zs) == pytest.approx(float(kk @ (np.array([ref, 0.0, ref]) - state)),
                                                                rel=1e-12)


def test_zmp_rate_zero_at_reference_equilibrium():
    """At the referential state [ref, 0, ref] the simulated ZMP rate is zero."""
    k = regulator_gains(OMEGA2, CFG.poles_y)
    assert zmp_rate(k, 0.12, 0.12, 0.0, 0.12) == pytest.approx(0.0, abs=1e-14)


@FAST
@given(st.lists(st.floats(-60.0, -0.2), min_size=3, max_size=3), st.floats(0.1, 2.0))
def test_gains_place_random_stable_distinct_poles(poles, com_height):
    """Random stable, distinct real poles for random pendulum heights are placed (finite gains)."""
    poles = sorted(poles)
    assume(min(b - a for a, b in zip(poles, poles[1:])) >= 0.2)
    omega2 = 9.8 / com_height
    k = regulator_gains(omega2, poles)
    assert k.shape == (3,) and np.all(np.isfinite(k))
    A, b = lip_zmp_model(omega2)
    closed = A - b @ k.reshape(1, 3)
    np.testing.assert_allclose(np.poly(closed), np.poly(poles), rtol=1e-8, atol=1e-8)
    eig = np.sort(np.linalg.eigvals(closed))
    np.testing.assert_allclose(eig.imag, 0.0, atol=1e-5 * max(1.0, -poles[0]))
    np.testing.assert_allclose(eig.real, poles, rtol=1e-6, atol=1e-6)


@FAST
@given(st.lists(far, min_size=7, max_size=7))
def test_zmp_rate_finite(v):
    """zmp_rate of finite arguments (|x| <= 1e3 m, gains <= 1e4) is finite."""
    k = np.array(v[0:3]) * 10.0
    assert math.isfinite(zmp_rate(k, v[3], v[4], v[5], v[6]))


# ----------------------------------------------------------------------------
# Walk-anywhere: eq. (5) realigned with the pivot's heading (rule 7)

KX = tuple(float(v) for v in regulator_gains(OMEGA2, CFG.poles_x))
KY = tuple(float(v) for v in regulator_gains(OMEGA2, CFG.poles_y))
unit = st.floats(-1.0, 1.0)
angle = st.floats(-math.pi, math.pi)


def _rot(yaw, v):
    c, s = math.cos(yaw), math.sin(yaw)
    return c * v[0] - s * v[1], s * v[0] + c * v[1]


@FAST
@given(st.lists(unit, min_size=8, max_size=8))
def test_realigned_zmp_rate_at_heading_zero_is_eq5_per_axis(v):
    """Heading 0: realigned_zmp_rate equals zmp_rate with the x gains on x and the y gains on y, exactly."""
    com, ref, zs = v[0:4], v[4:6], v[6:8]
    rate = realigned_zmp_rate(KX, KY, 0.0, com, ref, zs)
    assert rate == (zmp_rate(KX, ref[0], com[0], com[2], zs[0]), zmp_rate(KY, ref[1], com[1], com[3], zs[1]))


def test_realigned_zmp_rate_at_a_quarter_turn_swaps_the_gains():
    """Heading pi/2: the x gains act along world y, the y gains along world -x (by hand)."""
    com, ref, zs = (0.05, 0.01, 0.2, -0.1), (0.27, 0.045), (0.02, -0.01)
    rate = realigned_zmp_rate(KX, KY, 0.5 * math.pi, com, ref, zs)
    np.testing.assert_allclose(rate, [zmp_rate(KY, ref[0], com[0], com[2], zs[0]),
                                      zmp_rate(KX, ref[1], com[1], com[3], zs[1])], rtol=0, atol=1e-12)
    assert CFG.poles_x != CFG.poles_y  # so the swap is visible
    assert abs(rate[0] - zmp_rate(KX, ref[0], com[0], com[2], zs[0])) > 1e-3


@FAST
@given(st.lists(unit, min_size=8, max_size=8), angle, angle)
def test_realigned_zmp_rate_is_rotation_equivariant(v, psi, heading):
    """Rotating the COM state, reference and ZMP by psi about the origin and the heading by psi rotates the rate."""
    com, ref, zs = v[0:4], v[4:6], v[6:8]
    rate = realigned_zmp_rate(KX, KY, heading, com, ref, zs)
    turned = realigned_zmp_rate(KX, KY, heading + psi, (*_rot(psi, com[0:2]), *_rot(psi, com[2:4])),
                                _rot(psi, ref), _rot(psi, zs))
    np.testing.assert_allclose(turned, _rot(psi, rate), rtol=0, atol=1e-12)
    if heading == 0.0:
        np.testing.assert_allclose(_rot(-psi, turned), realigned_zmp_rate(KX, KY, 0.0, com, ref, zs), atol=1e-12)


@FAST
@given(st.lists(unit, min_size=8, max_size=8), angle, angle)
def test_realigned_zmp_rate_with_equal_poles_ignores_the_heading(v, a, b):
    """poles_x == poles_y: eq. (5) is isotropic, so the rate does not depend on the heading."""
    com, ref, zs = v[0:4], v[4:6], v[6:8]
    np.testing.assert_allclose(realigned_zmp_rate(KX, KX, a, com, ref, zs),
                               realigned_zmp_rate(KX, KX, b, com, ref, zs), rtol=0, atol=1e-12)
    world = (zmp_rate(KX, ref[0], com[0], com[2], zs[0]), zmp_rate(KX, ref[1], com[1], com[3], zs[1]))
    np.testing.assert_allclose(realigned_zmp_rate(KX, KX, a, com, ref, zs), world, rtol=0, atol=1e-12)
