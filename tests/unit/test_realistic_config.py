"""simreg_drake.config: the realistic plant's fields (off by default), realistic() and their validation."""

import dataclasses

import pytest

from simreg_drake.config import REALISTIC_EFFECTS, FullBodyConfig, WalkConfig, dump_config, load_config_text, realistic
from simreg_drake.errors import ConfigError


def test_every_effect_is_off_by_default():
    """A default FullBodyConfig has no realistic effect on but the rotor inertia the URDF always had."""
    fb = FullBodyConfig()
    assert (fb.joint_damping_nms_per_rad, fb.joint_coulomb_friction_fraction, fb.sensors, fb.mass_scale,
            fb.link_com_shift_m, fb.ground_slope_deg, fb.ground_bump_height_m, fb.friction) == \
        (0.0, 0.0, False, 1.0, 0.0, 0.0, 0.0, 1.0)
    assert fb.rotor_inertia is True


def test_realistic_sets_the_documented_levels():
    """realistic(): friction 0.5, 2 ms, 1 mrad, 0.5 deg, 2 %, +10 % mass, 5 mm, 3 deg, 3 mm; one effect alone too."""
    fb = realistic(WalkConfig()).full_body
    assert (fb.friction, fb.sensor_latency_s, fb.encoder_noise_rad, fb.attitude_noise_deg,
            fb.foot_force_noise_fraction, fb.mass_scale, fb.link_com_shift_m, fb.ground_slope_deg,
            fb.ground_bump_height_m) == (0.5, 0.002, 0.001, 0.5, 0.02, 1.1, 0.005, 3.0, 0.003)
    assert fb.sensors and fb.joint_damping_nms_per_rad > 0 and fb.joint_coulomb_friction_fraction > 0
    one = realistic(WalkConfig(), ["latency"]).full_body
    assert one.sensors and one.sensor_latency_s == 0.002 and one.encoder_noise_rad == 0.0 and one.friction == 1.0
    assert set(REALISTIC_EFFECTS) >= {"latency", "slope", "bumps", "mass_error", "com_shift", "joint_friction"}
    with pytest.raises(ConfigError, match="realistic effect"):
        realistic(WalkConfig(), ["latncy"])


def test_realistic_fields_round_trip_through_yaml():
    """The realistic configuration dumps and loads back unchanged."""
    c = realistic(WalkConfig())
    assert load_config_text(dump_config(c)).full_body == c.full_body


@pytest.mark.parametrize("fields, message", [
    ({"encoder_noise_rad": 0.001}, "needs full_body.sensors"),
    ({"sensors": True, "sensor_latency_s": 0.0015}, "whole number of control periods"),
    ({"mass_scale": 0.0}, "mass_scale"),
    ({"ground_slope_deg": 30.0}, "ground_slope_deg"),
    ({"link_com_shift_m": -0.001}, "link_com_shift_m"),
    ({"sensor_seed": -1}, "sensor_seed"),
    ({"joint_coulomb_friction_fraction": 0.7}, "joint_coulomb_friction_fraction"),
    ({"ground_bump_size_m": 0.0}, "ground_bump_size_m"),
])
def test_out_of_range_values_name_their_field(fields, message):
    """Each realistic field out of its range raises ConfigError naming it."""
    c = WalkConfig()
    with pytest.raises(ConfigError, match=message):
        dataclasses.replace(c, full_body=dataclasses.replace(c.full_body, **fields)).validate()
