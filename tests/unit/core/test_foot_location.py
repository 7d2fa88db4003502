"""simreg_drake.core.foot_location: eq. (6)-(8), the kicking foot's target."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from simreg_drake.config import WalkConfig
from simreg_drake.core.foot_location import (FootLocationParams, iota, kicking_foot_target,
                                             self_collision_transform, step_target, within_landing_circle,
                                             landing_point_on_circle)

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
CFG = WalkConfig().validate()
A = CFG.a_m2
P = CFG.foot_location
FY = CFG.foot_y_m
far = st.floats(-1e3, 1e3)


def _eq8(y_prime, y_bar, a, sign):
    d = y_prime - y_bar
    return y_bar + 0.5 * (d + sign * math.sqrt(d * d + a))


def test_params_default_no_foot_lag():
    """FootLocationParams takes eq. (6)-(8)'s constants; the foot lag (beyond the paper) defaults to 0."""
    p = FootLocationParams(2.0, 3.0, 0.001, 0.07)
    assert p.max_foot_lag_m == 0.0 and p.lambda_y == 3.0


def test_iota_sign_eq7():
    """iota < 0 exactly when the COM lies strictly between the simulated and desired ZMP."""
    assert iota(0.1, 0.2, 0.055) < 0.0
    assert iota(0.1, 0.0, 0.2) < 0.0
    assert iota(0.1, 0.2, 0.15) > 0.0
    assert iota(0.1, -0.2, 0.0) > 0.0
    assert iota(0.1, 0.1, 0.3) == 0.0
    assert iota(0.3, 0.5, 0.1) == pytest.approx((0.3 - 0.5) * (0.3 - 0.1))


def test_step_target_eq6_both_branches():
    """iota < 0: lambda x~_Z + (1 - lambda) x_S; iota >= 0: the current foot position."""
    assert step_target(2.0, 0.2, 0.05, 0.9, -1e-6) == pytest.approx(2.0 * 0.2 - 1.0 * 0.05)
    assert step_target(3.0, -0.02, 0.045, 0.9, -0.5) == pytest.approx(3.0 * -0.02 - 2.0 * 0.045)
    assert step_target(2.0, 0.2, 0.05, 0.9, 0.0) == 0.9
    assert step_target(2.0, 0.2, 0.05, 0.9, 1.0) == 0.9


@pytest.mark.parametrize("y_bar", [0.0, 0.115, -0.025])
def test_self_collision_left_leg_asymptotes(y_bar):
    """Left leg (sign +1): -> y' far above y-bar, -> y-bar far below, within a/(4|d|)."""
    for d in (0.5, 1.0, 5.0):
        y = self_collision_transform(y_bar + d, y_bar, A, +1.0)
        assert 0.0 < y - (y_bar + d) <= A / (4 * d)
        y = self_collision_transform(y_bar - d, y_bar, A, +1.0)
        assert 0.0 < y - y_bar <= A / (4 * d)


@pytest.mark.parametrize("y_bar", [0.0, -0.115, 0.025])
def test_self_collision_right_leg_asymptotes(y_bar):
    """Right leg (sign -1): -> y' far below y-bar, -> y-bar far above (mirror of the left)."""
    for d in (0.5, 1.0, 5.0):
        y = self_collision_transform(y_bar - d, y_bar, A, -1.0)
        assert 0.0 < (y_bar - d) - y <= A / (4 * d)
        y = self_collision_transform(y_bar + d, y_bar, A, -1.0)
        assert 0.0 < y_bar - y <= A / (4 * d)


@pytest.mark.parametrize("a", [1e-4, 1e-3, 4e-2])
def test_self_collision_break_point(a):
    """At y' = y-bar the result is y-bar + sign sqrt(a) / 2."""
    y_bar = 0.115
    assert self_collision_transform(y_bar, y_bar, a, +1.0) == pytest.approx(y_bar + math.sqrt(a) / 2, rel=1e-12)
    assert self_collision_transform(y_bar, y_bar, a, -1.0) == pytest.approx(y_bar - math.sqrt(a) / 2, rel=1e-12)


def test_self_collision_monotone_and_never_across_boundary():
    """Eq. (8) is strictly increasing in y' and keeps left > y-bar, right < y-bar."""
    for y_bar in (-0.025, 0.0, 0.115):
        ys = y_bar + np.linspace(-0.3, 0.3, 2001)
        left = np.array([self_collision_transform(v, y_bar, A, +1.0) for v in ys])
        right = np.array([self_collision_transform(v, y_bar, A, -1.0) for v in ys])
        assert np.all(np.diff(left) > 0.0)
        assert np.all(np.diff(right) > 0.0)
        assert np.all(left > y_bar)
        assert np.all(right < y_bar)
        # Smooth max / min: never below max(y', y_bar) for left, never above min for right.
        assert np.all(left >= np.maximum(ys, y_bar))
        assert np.all(right <= np.minimum(ys, y_bar))


def test_self_collision_mirror_symmetry():
    """Right-leg transform is the mirror image of the left-leg one about y-bar."""
    y_bar = 0.02
    for d in np.linspace(-0.2, 0.2, 41):
        left = self_collision_transform(y_bar + d, y_bar, A, +1.0)
        right = self_collision_transform(y_bar - d, y_bar, A, -1.0)
        assert (left - y_bar) == pytest.approx(-(right - y_bar), rel=1e-12, abs=1e-15)


@FAST
@given(st.floats(-10.0, 10.0), st.floats(-10.0, 10.0), st.floats(1e-6, 0.1))
def test_eq8_never_across_inner_boundary(y_prime, y_bar, a):
    """Left leg: y >= y-bar (> when near it); right leg: y <= y-bar; each never on the wrong side of y'."""
    left = self_collision_transform(y_prime, y_bar, a, +1.0)
    right = self_collision_transform(y_prime, y_bar, a, -1.0)
    assert left >= y_bar and left >= y_prime
    assert right <= y_bar and right <= y_prime
    if abs(y_prime - y_bar) <= 1.0:
        assert left > y_bar and right < y_bar


# ----------------------------------------------------------------------------
# kicking_foot_target: eq. (6)-(8) together


def test_kicking_foot_target_both_axes_step():
    """iota < 0 on both axes (right leg kicking): x = eq. (6), y = eq. (8) of eq. (6), sign -1."""
    cx, cy, sx, sy, dx, dy = 0.1, 0.0, 0.2, -0.02, 0.055, 0.01
    x, y = kicking_foot_target(P, cx, cy, sx, sy, dx, dy, 0.0, FY, 0.05, -FY, kicking_left=False)
    assert x == pytest.approx(P.lambda_x * sx + (1 - P.lambda_x) * 0.0)
    y_prime = P.lambda_y * sy + (1 - P.lambda_y) * FY
    assert y == pytest.approx(_eq8(y_prime, FY - P.inner_boundary_offset_m, P.a_m2, -1.0), rel=1e-12)


def test_kicking_foot_target_holds_when_iota_nonnegative():
    """iota >= 0 on both axes: the foot's current position is kept (eq. 8 not applied to a held foot)."""
    x, y = kicking_foot_target(P, 0.05, 0.0, 0.2, 0.02, 0.055, 0.01, 0.0, FY, 0.123, -0.051, kicking_left=False)
    assert (x, y) == (0.123, -0.051)


def test_kicking_foot_target_left_leg_stays_above_ybar():
    """Left leg kicking (pivot right): the lateral target stays above y_S + offset."""
    x, y = kicking_foot_target(P, 0.0, -0.02, 0.0, -0.03, 0.0, -0.01, 0.3, -FY, 0.1, FY, kicking_left=True)
    assert y > -FY + P.inner_boundary_offset_m and x == 0.1


def test_kicking_foot_target_max_foot_lag_draws_the_foot_along():
    """Beyond the paper: with max_foot_lag_m the x target never trails the COM by more than it."""
    lagged = P._replace(max_foot_lag_m=0.08)
    args = (0.3, 0.0, 0.2, 0.02, 0.25, 0.01, 0.0, FY, 0.05, -FY)
    assert kicking_foot_target(P, *args, kicking_left=False)[0] == 0.05  # held (iota_x >= 0)
    assert kicking_foot_target(lagged, *args, kicking_left=False)[0] == pytest.approx(0.3 - 0.08)


def test_within_landing_circle():
    """Outside the landing circle a target is moved onto it (just outside, theta = 1); inside it is kept."""
    x, y = within_landing_circle(0.3, 0.0, 0.0, 0.0, 0.2)
    assert math.hypot(x, y) >= 0.2 and x == pytest.approx(0.2) and y == 0.0
    assert within_landing_circle(0.1, 0.05, 0.0, 0.0, 0.2) == [0.1, 0.05]
    assert within_landing_circle(0.5, 0.5, 0.5, 0.5, 0.0) == [0.5, 0.5]


def test_landing_point_on_circle():
    """The circle's forward point at the target's y (theta = 1 there); a y beyond the radius lands at its side."""
    from simreg_drake.core.swing import swing_progress
    assert landing_point_on_circle(-0.04, 0.1, -0.04, 0.2) == pytest.approx([0.3, -0.04])
    x, y = landing_point_on_circle(0.08, 0.1, -0.04, 0.2)  # 0.12 across: 0.16 ahead
    assert (x, y) == pytest.approx((0.26, 0.08)) and swing_progress((x, y), (0.1, -0.04), 0.2) == 1.0
    assert landing_point_on_circle(1.0, 0.0, 0.0, 0.2) == pytest.approx([0.0, 0.2], abs=1e-5)
    assert landing_point_on_circle(-1.0, 0.0, 0.0, 0.2)[1] == pytest.approx(-0.2)


@FAST
@given(st.lists(far, min_size=5, max_size=5), st.floats(1.0 + 1e-9, 10.0), st.floats(1e-9, 1.0),
       st.sampled_from([-1.0, 1.0]))
def test_scalar_kernels_finite(v, lam, a, sign):
    """iota, eq. (6) and eq. (8) of finite arguments (|x| <= 1e3 m) are finite."""
    values = [iota(v[0], v[1], v[2]), step_target(lam, v[1], v[2], v[3], v[4]),
              self_collision_transform(v[3], v[4], a, sign)]
    assert all(math.isfinite(x) for x in values), values
