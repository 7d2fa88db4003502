"""simreg_drake.core.push: Push, parse_push, validate_pushes and push_force_at."""

import math

import pytest

from simreg_drake.core.push import (MAX_PUSH_DURATION_S, MAX_PUSH_FORCE_N, Push, parse_push, push_force_at,
                                    validate_pushes)
from simreg_drake.errors import ConfigError


def test_parse_push_reads_t_fx_fy_duration():
    """"T,FX,FY,DURATION" becomes a Push in s, N, N, s; impulse, end and direction follow."""
    p = parse_push(" 1.5, 30, -40 ,0.1")
    assert p == Push(1.5, 30.0, -40.0, 0.1)
    assert p.impulse_ns == pytest.approx(5.0)
    assert p.t_end_s == pytest.approx(1.6)
    assert p.direction_deg == pytest.approx(360.0 - math.degrees(math.atan2(40, 30)))


def test_from_impulse_points_the_force():
    """from_impulse gives impulse / duration newtons in the direction (deg from +x toward +y)."""
    q = Push.from_impulse(0.2, 2.0, 90.0, 0.1)
    assert (q.fx_n, q.fy_n) == pytest.approx((0.0, 20.0), abs=1e-12)
    assert q.impulse_ns == pytest.approx(2.0) and q.direction_deg == pytest.approx(90.0)
    with pytest.raises(ConfigError, match="^push DURATION"):
        Push.from_impulse(0.2, 2.0, 0.0, -0.1)


@pytest.mark.parametrize("text, field", [
    ("1,2,3", "--push"),
    ("1,2,3,0.1,5", "--push"),
    ("a,2,3,0.1", "--push T"),
    ("1,2,x,0.1", "--push FY"),
    ("-1,2,3,0.1", "--push T"),
    ("1,2,3,0", "--push DURATION"),
    ("1,2,3,-0.1", "--push DURATION"),
    ("1,2,3,100", "--push DURATION"),
    ("1,nan,3,0.1", "--push FX"),
    ("1,1e5,0,0.1", "--push FX,FY"),
])
def test_parse_push_errors_name_the_field(text, field):
    """A malformed or out-of-range --push raises ConfigError starting with the option and its field."""
    with pytest.raises(ConfigError, match=f"^{field}[:]"):
        parse_push(text)


def test_parse_push_errors_give_the_range():
    """The range's numbers are in the message: 4 numbers, >= 0 s, the longest push, the largest force."""
    with pytest.raises(ConfigError, match="4"):
        parse_push("1,2,3")
    with pytest.raises(ConfigError, match=f"{MAX_PUSH_DURATION_S:g}"):
        parse_push("1,2,3,100")
    with pytest.raises(ConfigError, match=f"{MAX_PUSH_FORCE_N:g}"):
        parse_push("1,1e5,0,0.1")


def test_validate_pushes_names_the_push():
    """validate_pushes returns a tuple; a bad push or a non-Push is named by its index."""
    assert validate_pushes([Push(0.0, 1.0, 0.0, 0.1)]) == (Push(0.0, 1.0, 0.0, 0.1),)
    assert validate_pushes(()) == ()
    with pytest.raises(ConfigError, match=r"^pushes\[1\] DURATION"):
        validate_pushes([Push(0.0, 1.0, 0.0, 0.1), Push(0.0, 1.0, 1.0, -1.0)])
    with pytest.raises(ConfigError, match=r"^pushes\[0\]"):
        validate_pushes([(0.0, 1.0, 1.0, 1.0)])
    with pytest.raises(ConfigError, match=r"^pushes\[0\] T"):
        validate_pushes([Push(True, 1.0, 1.0, 1.0)])


def test_push_force_at_sums_active_pushes_half_open():
    """push_force_at sums the pushes with t_s <= t < t_s + duration."""
    pushes = (Push(1.0, 10.0, 0.0, 0.5), Push(1.2, 1.0, 2.0, 0.1))
    assert push_force_at(pushes, 0.999) == (0.0, 0.0)
    assert push_force_at(pushes, 1.0) == (10.0, 0.0)
    assert push_force_at(pushes, 1.25) == (11.0, 2.0)
    assert push_force_at(pushes, 1.3) == (10.0, 0.0)
    assert push_force_at(pushes, 1.5) == (0.0, 0.0)
    assert push_force_at((), 1.0) == (0.0, 0.0)


def test_push_window_tolerates_the_simulators_rounding():
    """The window is shifted by a nanosecond at both ends, so a time a hair before the start counts."""
    p = (Push(0.3, 1.0, 0.0, 0.1),)
    assert push_force_at(p, 0.3 - 1e-12) == (1.0, 0.0)
    assert push_force_at(p, 0.4 - 1e-12) == (0.0, 0.0)
