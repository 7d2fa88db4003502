"""simreg_drake.models.mighty_dynamic: the full body's gait for each stride, and ``walk --stride`` using it."""

import argparse
import dataclasses

import pytest

from simreg_drake.cli.commands import config_from_args
from simreg_drake.errors import ConfigError
from simreg_drake.models.mighty_dynamic import (DEFAULT_STRIDE_M, FLAT_FOOT_STRIDE_M, LONGEST_SCHEDULED_STRIDE_M,
                                                SCHEDULED_TOE_OFF_DEG, TOUCHDOWN_CLEARANCE_M, TOUCHDOWN_DESCENT_MPS,
                                                mighty_dynamic_walk_config, stride_schedule)
from simreg_drake.models.mighty_replay import mighty_stride_limit_m, validate_mighty_config
from simreg_drake.models.registry import model_spec


def test_the_default_stride_keeps_the_default_walk():
    """Up to the default 0.07 m the schedule sets nothing: the preset is the default walk's, stride aside."""
    assert stride_schedule(DEFAULT_STRIDE_M) == {} and stride_schedule(0.05) == {}
    assert mighty_dynamic_walk_config() == mighty_dynamic_walk_config(0.07)
    short = mighty_dynamic_walk_config(0.05)
    assert short == dataclasses.replace(mighty_dynamic_walk_config(), stride_m=0.05)


def test_the_preset_swings_to_the_landing_point_and_lands_by_descent():
    """The default walk's swing goes straight to its landing point and lands by descent (2 mm, 0.1 m/s)."""
    base = mighty_dynamic_walk_config()
    assert base.swing_to_landing_point and base.touchdown_descent_s > 0.0
    assert (base.touchdown_clearance_m, base.touchdown_descent_mps) == (TOUCHDOWN_CLEARANCE_M, TOUCHDOWN_DESCENT_MPS)


def test_the_schedule_runs_linearly_to_the_flat_foot_limit():
    """Beyond 0.07 m: lift-off tolerance 0.01 m, x pole -2.9, the preset's swing and landing by descent at the
    default walk's bounds, flat feet; r linear to 0.6 at the flat-foot limit."""
    base = mighty_dynamic_walk_config()
    end = mighty_dynamic_walk_config(FLAT_FOOT_STRIDE_M)
    assert end.liftoff_tolerance_m == 0.01 and end.poles_x[0] == -2.9 and end.swing_to_landing_point
    assert (end.foot_max_speed_mps, end.foot_max_accel_mps2) == (base.foot_max_speed_mps, base.foot_max_accel_mps2)
    assert end.r == pytest.approx(0.6)
    assert (end.touchdown_clearance_m, end.touchdown_descent_mps) == (TOUCHDOWN_CLEARANCE_M, TOUCHDOWN_DESCENT_MPS)
    assert end.toe_off_max_deg == 0.0 and base.toe_off_max_deg == 0.0
    mid = stride_schedule(0.5 * (DEFAULT_STRIDE_M + FLAT_FOOT_STRIDE_M))
    assert mid["r"] == pytest.approx(0.75)


def test_past_the_flat_foot_limit_the_schedule_lifts_the_rear_heel():
    """Past 0.116 m: the toe-off and the step bound of its reach, r linear on to 0.35 at 0.14 m, no landing by
    descent; without the toe-off the legs do not reach it."""
    end = mighty_dynamic_walk_config(LONGEST_SCHEDULED_STRIDE_M)
    assert end.toe_off_max_deg == SCHEDULED_TOE_OFF_DEG and end.r == pytest.approx(0.35)
    assert end.touchdown_clearance_m == 0.0 and end.swing_to_landing_point  # the toe-off's walks land on contact
    assert (end.toe_off_start_m, end.toe_off_full_m) == (0.06, 0.12)
    assert end.max_step_length_m == pytest.approx(mighty_stride_limit_m(end), abs=1e-4) and end.max_step_length_m > 0.15
    assert stride_schedule(0.128)["r"] == pytest.approx(0.475)
    assert mighty_stride_limit_m(end) >= LONGEST_SCHEDULED_STRIDE_M
    with pytest.raises(ConfigError, match="^stride_m: mighty's legs reach"):
        validate_mighty_config(end.with_overrides(toe_off_max_deg=0.0))


@pytest.mark.parametrize("stride", [0.0, -0.1, 0.15, float("nan"), True])
def test_strides_outside_the_schedule_are_refused(stride):
    """A stride the schedule does not cover: ConfigError naming stride_m and the range."""
    with pytest.raises(ConfigError, match=r"^stride_m: .*0\.14"):
        stride_schedule(stride)


def _args(**kw):
    fields = dict(config=None, steps=None, stride=None, reading=None, urdf=None, realistic=False)
    fields.update(kw)
    return argparse.Namespace(**fields)


def test_walk_stride_starts_from_that_strides_preset():
    """walk --model mighty-dynamic --stride 0.1: the schedule's gait; the pendulum's --stride only sets the stride."""
    spec = model_spec("mighty-dynamic")
    cfg = config_from_args(_args(stride=0.1), spec)
    assert cfg == mighty_dynamic_walk_config(0.1)
    assert config_from_args(_args(), spec) == mighty_dynamic_walk_config()
    pend = model_spec("pendulum")
    assert config_from_args(_args(stride=0.2), pend) == pend.preset().with_overrides(stride_m=0.2)
    with pytest.raises(ConfigError, match="^--stride"):
        config_from_args(_args(stride=0.2), spec)
