"""simreg_drake.core.toe_off: the heel lift's target and the sole's offset pitched about its toe edge."""

import math

import pytest

from simreg_drake.core.toe_off import heel_lift_target, pitched_offset

EDGE = 0.0544
MAX = math.radians(20.0)


def test_heel_lift_target_and_pitched_offset():
    """No lift before start_m, the full lift from full_m; a sole pitched about its toe edge rises by e sin(phi)."""
    assert heel_lift_target(0.05, 0.07, 0.13, MAX) == 0.0
    assert heel_lift_target(0.14, 0.07, 0.13, MAX) == pytest.approx(MAX)
    assert heel_lift_target(0.10, 0.07, 0.13, MAX) == pytest.approx(MAX / 2)
    dx, dz = pitched_offset(MAX, EDGE)
    assert dz == pytest.approx(EDGE * math.sin(MAX)) and dx == pytest.approx(EDGE * (1 - math.cos(MAX)))
    # The toe edge stays where it was: flat it is EDGE ahead of the footprint, pitched too.
    toe_x = dx + EDGE * math.cos(MAX)
    toe_z = dz - EDGE * math.sin(MAX)
    assert toe_x == pytest.approx(EDGE) and toe_z == pytest.approx(0.0)
