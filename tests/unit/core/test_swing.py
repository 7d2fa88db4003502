"""simreg_drake.core.swing: eq. (9)-(10), the landing radius, the swing progress and the swing height."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from simreg_drake.core.swing import (ARRIVED_THETA, BOX_DESCENT, BOX_RISE, SWING_PROFILES, box_swing_height,
                                     descent_duration_s, descent_height, height_with_clearance, landing_radius,
                                     swing_height, swing_height_function, swing_progress)
from simreg_drake.errors import ConfigError

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
far = st.floats(-1e3, 1e3)


def test_landing_radius():
    """landing_radius = |x_S - x_K0 + s|."""
    assert landing_radius(0.0, 0.0, 0.3) == pytest.approx(0.3)
    assert landing_radius(0.3, 0.0, 0.3) == pytest.approx(0.6)
    assert landing_radius(0.3, 0.6, 0.2) == pytest.approx(0.1)
    assert landing_radius(0.0, 0.5, 0.1) == pytest.approx(0.4)
    assert landing_radius(0.2, 0.2, 0.0) == 0.0


def test_swing_progress_value():
    """theta = |p_K - p_K0| / radius (a 3-4-5 triangle gives 5 / radius)."""
    assert swing_progress((0.3, 0.4), (0.0, 0.0), 1.0) == pytest.approx(0.5)
    assert swing_progress((0.15, -0.045), (0.0, -0.045), 0.3) == pytest.approx(0.5)
    assert swing_progress((0.0, -0.045), (0.0, -0.045), 0.3) == 0.0


def test_swing_progress_is_dimensionless():
    """Scaling both the travelled distance and the radius by 10 gives the same theta."""
    rng = np.random.default_rng(7)
    for _ in range(50):
        p0 = rng.uniform(-1, 1, 2)
        p = p0 + rng.uniform(-0.2, 0.2, 2)
        radius = rng.uniform(0.1, 0.6)
        assert swing_progress(10 * p, 10 * p0, 10 * radius) == pytest.approx(swing_progress(p, p0, radius),
                                                                             rel=1e-12, abs=1e-15)


def test_swing_progress_clamps_and_zero_radius():
    """theta is clamped at 1 beyond the radius, and a zero radius gives 1."""
    assert swing_progress((0.5, 0.0), (0.0, 0.0), 0.3) == 1.0
    assert swing_progress((0.3, 0.0), (0.0, 0.0), 0.3) == pytest.approx(1.0)
    assert swing_progress((0.1, 0.0), (0.0, 0.0), 0.0) == 1.0
    assert swing_progress((0.0, 0.0), (0.0, 0.0), 0.0) == 1.0


def test_swing_height_shape():
    """Eq. (9): apex h at theta 1/2, 0 at 0 and 1, never outside [0, h]."""
    h = 0.01
    assert swing_height(0.5, h) == pytest.approx(h, rel=1e-12)
    assert swing_height(0.0, h) == 0.0
    assert swing_height(1.0, h) == 0.0
    for th in np.linspace(-0.5, 1.5, 401):
        z = swing_height(th, h)
        assert 0.0 <= z <= h + 1e-15
        if 0.0 <= th <= 1.0:
            assert z == pytest.approx(2 * h * math.sqrt(th * (1 - th)), abs=1e-15)
    assert swing_height(0.25, h) == pytest.approx(swing_height(0.75, h), rel=1e-12)


@FAST
@given(st.floats(-1e6, 1e6), st.floats(0.0, 1.0))
def test_swing_height_within_zero_and_h(theta, h):
    """Eq. (9) stays within [0, h] for any theta."""
    assert 0.0 <= swing_height(theta, h) <= h * (1 + 1e-15)


def test_box_swing_height_profile():
    """Box profile: 0 at lift-off and touchdown, h in between, continuous, flat at both ends."""
    h = 0.015
    thetas = np.linspace(0.0, 1.0, 2001)
    z = np.array([box_swing_height(t, h) for t in thetas])
    assert z[0] == 0.0 and z[-1] == 0.0
    assert np.all(z >= 0.0) and z.max() == pytest.approx(h)
    assert np.all(z[(thetas >= BOX_RISE) & (thetas <= 1.0 - BOX_DESCENT)] == pytest.approx(h))
    assert np.max(np.abs(np.diff(z))) < 0.01 * h  # continuous
    assert box_swing_height(1e-4, h) < 1e-5 and box_swing_height(1.0 - 1e-4, h) < 1e-5  # zero slope
    assert box_swing_height(-1.0, h) == 0.0 and box_swing_height(2.0, h) == 0.0


def test_swing_height_function_by_profile_name():
    """'ellipse' is eq. (9), 'box' the box profile; another name is refused naming swing_profile."""
    assert SWING_PROFILES == ("ellipse", "box")
    assert swing_height_function("ellipse") is swing_height
    assert swing_height_function("box") is box_swing_height
    with pytest.raises(ConfigError, match="^swing_profile"):
        swing_height_function("square")


@FAST
@given(st.lists(far, min_size=6, max_size=6), st.floats(0.0, 10.0))
def test_swing_kernels_finite(v, radius):
    """The landing radius, theta and both heights of finite arguments are finite."""
    values = [landing_radius(v[0], v[1], v[2]), swing_progress((v[0], v[1]), (v[2], v[3]), radius),
              swing_height(v[4], abs(v[5])), box_swing_height(v[4], abs(v[5]))]
    assert all(math.isfinite(x) for x in values), values


@pytest.mark.parametrize("height", [swing_height, box_swing_height])
def test_height_with_clearance_ends_at_the_clearance(height):
    """With a clearance c the profile is unchanged up to theta = 1/2, then ends at c (not 0), continuously."""
    h, c = 0.012, 0.003
    for theta in (0.0, 0.1, 0.3, 0.5):
        assert height_with_clearance(height, theta, h, c) == height(theta, h)
    assert height_with_clearance(height, 1.0, h, c) == pytest.approx(c, abs=1e-15)
    assert height_with_clearance(height, 0.5 + 1e-9, h, c) == pytest.approx(h, abs=1e-6)
    for theta in np.linspace(0.5, 1.0, 11):  # above the clearance all the way down
        assert c - 1e-15 <= height_with_clearance(height, theta, h, c) <= h + 1e-15
    assert height_with_clearance(height, 0.9, h, 0.0) == height(0.9, h)


def test_descent_height_and_duration():
    """The descent: z = max(c - v t, -depth); it reaches its lowest point after (c + depth) / v."""
    c, v, d = 0.003, 0.05, 0.005
    assert descent_height(c, v, 0.0, d) == c
    assert descent_height(c, v, -1.0, d) == c  # before the arrival: at the clearance
    assert descent_height(c, v, 0.02, d) == pytest.approx(0.002)
    assert descent_height(c, v, 0.06, d) == pytest.approx(0.0, abs=1e-15)
    assert descent_height(c, v, 1.0, d) == -d
    assert descent_duration_s(c, v, d) == pytest.approx(0.16)
    assert descent_height(c, v, descent_duration_s(c, v, d), d) == pytest.approx(-d)


def test_arrived_theta_admits_rounding_only():
    """A point put on the landing circle by its coordinates counts as arrived; 1 um inside does not."""
    r = 0.21
    for a in np.linspace(-1.2, 1.2, 25):
        p = (0.01 + r * math.cos(a), -0.04 + r * math.sin(a))
        assert swing_progress(p, (0.01, -0.04), r) >= ARRIVED_THETA
    assert swing_progress((0.01 + r - 1e-6, -0.04), (0.01, -0.04), r) < ARRIVED_THETA
