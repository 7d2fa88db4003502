"""simreg_drake.config (WalkConfig, FullBodyConfig, the YAML round trip) and simreg_drake.errors."""

import dataclasses
import math
import os

import pytest

from simreg_drake.config import (FullBodyConfig, WalkAnywhereConfig, WalkConfig, did_you_mean, dump_config,
                                 load_config, load_config_text)
from simreg_drake.core.command import StepLimits, lateral_range
from simreg_drake.core.foot_location import FootLocationParams
from simreg_drake.core.polygon import Sole
from simreg_drake.core.stepping import AdaptiveStepping, StepBounds
from simreg_drake.errors import (ConfigError, IkUnreachableWarning, ModelFilesNotFoundError, SimregError,
                                 StandingPoseError)

# ----------------------------------------------------------------------------
# errors


def test_error_hierarchy():
    """Every error is a SimregError; ConfigError is a ValueError, the missing models a FileNotFoundError."""
    assert issubclass(ConfigError, SimregError) and issubclass(ConfigError, ValueError)
    assert issubclass(ModelFilesNotFoundError, SimregError) and issubclass(ModelFilesNotFoundError, FileNotFoundError)
    assert issubclass(StandingPoseError, ConfigError)
    assert issubclass(IkUnreachableWarning, UserWarning) and not issubclass(IkUnreachableWarning, SimregError)


# ----------------------------------------------------------------------------
# WalkConfig: defaults and derived values


def test_defaults_are_section_iv(default_config):
    """The defaults are the paper's section IV values."""
    c = default_config
    assert (c.gravity_mps2, c.com_height_m, c.mass_kg) == (9.8, 0.27, 5.53)
    assert (c.poles_x, c.poles_y) == ([-3.0, -6.0, -10.0], [-2.5, -25.0, -30.0])
    assert (c.lambda_x, c.lambda_y, c.a_m2, c.r, c.stride_m, c.steps) == (2.0, 3.0, 0.001, 0.9, 0.3, 6)
    assert (c.swing_height_m, c.filter_tau_s, c.control_period_s) == (0.01, 0.02, 0.001)
    assert (c.first_swing_foot, c.reading) == ("right", "modified")


def test_derived_values(default_config):
    """omega, omega2, sole, initial_feet, foot_location, step_bounds and adaptive follow from the fields."""
    c = default_config
    assert c.omega2 == pytest.approx(9.8 / 0.27)
    assert c.omega == pytest.approx(math.sqrt(9.8 / 0.27))
    assert c.sole == Sole(0.055, 0.04, 0.035)
    assert c.initial_feet == ((0.0, 0.045), (0.0, -0.045))
    assert c.step_bounds == StepBounds(c.max_step_length_m, c.max_step_width_m, c.min_swing_s)
    # Adaptive stepping acts by default (reading modified): eq. (6)'s lateral ratio is adaptive_lambda_y.
    assert c.adapts_steps and c.adaptive_lambda_y != c.lambda_y
    assert c.foot_location == FootLocationParams(2.0, c.adaptive_lambda_y, 0.001, 0.07, 0.0)
    assert c.adaptive == AdaptiveStepping(c.step_bounds, c.omega, c.capture_margin_m, c.recovery_margin_m,
                                          c.inner_boundary_offset_m, c.sole_side_m, 2.0 * c.foot_y_m)
    # Switched off, or under the literal reading, the paper's lambda_y and no adaptive stepping.
    for off in (WalkConfig(adaptive_stepping=False).validate(), WalkConfig(reading="literal").validate()):
        assert not off.adapts_steps and off.adaptive is None
        assert off.foot_location == FootLocationParams(2.0, 3.0, 0.001, 0.07, 0.0)


def test_new_fields_default_to_the_paper(default_config):
    """Beyond-the-paper fields are off by default: ellipse, the filter, no landing clamp, no full-body extras."""
    c = default_config
    assert (c.swing_profile, c.foot_max_speed_mps, c.foot_max_accel_mps2, c.land_on_circle, c.max_foot_lag_m) == \
        ("ellipse", 0.0, 0.0, False, 0.0)
    fb = c.full_body
    assert not fb.feedforward and not fb.momentum_compensation and not fb.stance_feedback
    assert (fb.contact_touchdown_theta, fb.force_difference_gain_m_per_ns) == (1.0, 0.0)


# ----------------------------------------------------------------------------
# validation: each bad value names its field (the message starts with it)


@pytest.mark.parametrize("fields, field", [
    (dict(poles_x=[1.0, -6.0, -10.0]), "poles_x"),
    (dict(poles_y=[-2.5, -25.0]), "poles_y"),
    (dict(poles_x=[-3.0, -3.0, -10.0]), "poles_x"),
    (dict(lambda_x=1.0), "lambda_x"),
    (dict(lambda_y=0.5), "lambda_y"),
    (dict(r=0.0), "r"),
    (dict(r=1.0), "r"),
    (dict(sole_toe_m=0.0), "sole_toe_m"),
    (dict(sole_side_m=-0.01), "sole_side_m"),
    (dict(swing_height_m=-0.01), "swing_height_m"),
    (dict(a_m2=0.0), "a_m2"),
    (dict(com_height_m=0.0), "com_height_m"),
    (dict(stride_m=-0.1), "stride_m"),
    (dict(stride_m=math.nan), "stride_m"),
    (dict(steps=-1), "steps"),
    (dict(steps=1.5), "steps"),
    (dict(steps=True), "steps"),
    (dict(first_swing_foot="middle"), "first_swing_foot"),
    (dict(reading="sideways"), "reading"),
    (dict(foot_y_m=0.03), "foot_y_m"),
    (dict(initial_com_m=[0.0, 0.0, 0.0]), "initial_com_m"),
    (dict(control_period_s=1e-6), "control_period_s"),
    (dict(observer_bandwidth_radps=-1.0), "observer_bandwidth_radps"),
    (dict(max_foot_lag_m=-0.01), "max_foot_lag_m"),
    (dict(swing_profile="square"), "swing_profile"),
    (dict(foot_max_speed_mps=1.0), "foot_max_speed_mps"),
    (dict(foot_max_speed_mps=-1.0, foot_max_accel_mps2=1.0), "foot_max_speed_mps"),
    (dict(land_on_circle=1), "land_on_circle"),
    (dict(swing_to_landing_point=1), "swing_to_landing_point"),
    (dict(swing_to_landing_point=True), "swing_to_landing_point"),  # without the bounded swing
    (dict(swing_to_landing_point=True, land_on_circle=True, foot_max_speed_mps=0.6, foot_max_accel_mps2=3.0),
     "swing_to_landing_point, land_on_circle"),
    (dict(mighty_urdf="nope.urdf"), "mighty_urdf"),
    (dict(full_body={"kp_nm_per_rad": 1.0}), "full_body"),
    (dict(liftoff_tolerance_m=-0.001), "liftoff_tolerance_m"),
    (dict(liftoff_tolerance_m=0.02), "liftoff_tolerance_m"),  # the soles stand 0.015 m from the midline
    (dict(liftoff_tolerance_m=True), "liftoff_tolerance_m"),
    (dict(toe_off_max_deg=50.0), "toe_off_max_deg"),
    (dict(toe_off_max_deg=-1.0), "toe_off_max_deg"),
    (dict(toe_off_start_m=0.13), "toe_off_start_m, toe_off_full_m"),
    (dict(toe_off_edge_m=0.0), "toe_off_edge_m"),
    (dict(toe_off_unpitch_theta=0.0), "toe_off_unpitch_theta"),
    (dict(touchdown_clearance_m=-0.001), "touchdown_clearance_m"),
    (dict(touchdown_clearance_m=0.01), "touchdown_clearance_m"),  # not below swing_height_m (0.01)
    (dict(touchdown_clearance_m=0.003, walk_anywhere=WalkAnywhereConfig(enabled=True)),
     "touchdown_clearance_m"),
    (dict(touchdown_descent_mps=0.0), "touchdown_descent_mps"),
    (dict(touchdown_descent_mps=2.0), "touchdown_descent_mps"),
    (dict(touchdown_search_depth_m=-0.001), "touchdown_search_depth_m"),
])
def test_bad_field_is_refused_naming_it(fields, field):
    """validate() raises ConfigError whose message starts with the bad field's name."""
    with pytest.raises(ConfigError, match=f"^{field}"):
        WalkConfig(**fields).validate()


def test_range_numbers_are_in_the_message():
    """The message gives the accepted range's numbers (here (0, 1) for r and 0.0001 for the period)."""
    with pytest.raises(ConfigError, match=r"^r: .*\(0, 1\)"):
        WalkConfig(r=1.0).validate()
    with pytest.raises(ConfigError, match=r"^control_period_s: .*0\.0001"):
        WalkConfig(control_period_s=1e-6).validate()
    with pytest.raises(ConfigError, match=r"^foot_y_m: .*0\.035"):
        WalkConfig(foot_y_m=0.03).validate()


@pytest.mark.parametrize("fields, field", [
    (dict(time_step_s=0.0), "full_body.time_step_s"),
    (dict(time_step_s=0.02), "full_body.time_step_s"),
    (dict(kp_nm_per_rad=-1.0), "full_body.kp_nm_per_rad"),
    (dict(contact_touchdown_theta=0.0), "full_body.contact_touchdown_theta"),
    (dict(contact_touchdown_theta=1.5), "full_body.contact_touchdown_theta"),
    (dict(force_difference_gain_m_per_ns=-1e-3), "full_body.force_difference_gain_m_per_ns"),
    (dict(force_difference_leak_s=0.0), "full_body.force_difference_leak_s"),
    (dict(fall_height_fraction=1.0), "full_body.fall_height_fraction"),
    (dict(stance_feedback="yes"), "full_body.stance_feedback"),
    (dict(feedforward_cop_margin_m=0.05), "full_body.feedforward_cop_margin_m"),
    (dict(momentum_compensation=True), "full_body.momentum_compensation"),
])
def test_bad_full_body_field_is_refused_naming_it(fields, field):
    """Out-of-range full_body fields (and momentum compensation without feed-forward) name the field."""
    fb = dataclasses.replace(FullBodyConfig(), **fields)
    with pytest.raises(ConfigError, match=f"^{field.replace('.', '[.]')}"):
        WalkConfig(full_body=fb).validate()


def test_with_overrides_validates_and_refuses_unknown_fields(default_config):
    """with_overrides gives a validated copy; an unknown field is refused naming it."""
    c = default_config.with_overrides(stride_m=0.2, steps=3)
    assert (c.stride_m, c.steps) == (0.2, 3) and default_config.stride_m == 0.3
    with pytest.raises(ConfigError, match="stride_mm"):
        default_config.with_overrides(stride_mm=0.2)
    with pytest.raises(ConfigError, match="^r"):
        default_config.with_overrides(r=2.0)


# ----------------------------------------------------------------------------
# YAML


def test_dump_and_load_round_trip(default_config):
    """dump_config's text loads back to the same configuration (and an empty text to the defaults)."""
    text = dump_config(default_config)
    assert "poles_x" in text and "stride_m" in text and "full_body" in text
    assert load_config_text(text) == default_config
    assert load_config_text("") == default_config
    assert load_config_text("# nothing\n") == default_config


def test_fields_left_out_keep_the_given_defaults():
    """load_config_text with defaults: the text's fields over the defaults' (which are not modified)."""
    preset = WalkConfig(stride_m=0.1, com_height_m=0.26, steps=4).validate()
    cfg = load_config_text("steps: 2\nfull_body:\n  kp_nm_per_rad: 150.0\n", defaults=preset)
    assert (cfg.steps, cfg.stride_m, cfg.com_height_m) == (2, 0.1, 0.26)
    assert cfg.full_body.kp_nm_per_rad == 150.0 and cfg.full_body.kd_nms_per_rad == FullBodyConfig().kd_nms_per_rad
    assert preset.steps == 4 and preset.full_body.kp_nm_per_rad == FullBodyConfig().kp_nm_per_rad
    assert load_config_text(dump_config(preset), defaults=WalkConfig()) == preset


def test_load_config_reads_a_file_over_defaults(tmp_path):
    """load_config(path, defaults=...) reads a file written by dump_config or by hand."""
    path = tmp_path / "c.yaml"
    path.write_text("stride_m: 0.2\n")
    assert load_config(path).stride_m == 0.2
    assert load_config(path, defaults=WalkConfig(steps=3)).steps == 3


@pytest.mark.parametrize("text, token", [
    ("poles_x: [1.0, -6.0, -10.0]\n", "poles_x"),
    ("lambda_x: 1.0\n", "lambda_x"),
    ("r: 0\n", "r"),
    ("steps: abc\n", "steps"),
    ("steps: 1.5\n", "steps"),
    ("first_swing_foot: 3\n", "first_swing_foot"),
    ("reading: sideways\n", "reading"),
    ("initial_com_m: [0, 0, 0]\n", "initial_com_m"),
    ("poles_y: [-2.5, -25]\n", "poles_y"),
    ("control_period_s: 1.0e-6\n", "control_period_s"),
    ("stride_m: .nan\n", "stride_m"),
    ("full_body: 3\n", "full_body"),
])
def test_bad_yaml_value_names_the_field(text, token):
    """A value of the wrong type or out of range raises ConfigError starting with the field's name."""
    with pytest.raises(ConfigError, match=f"^{token}"):
        load_config_text(text)


@pytest.mark.parametrize("text, token", [
    ("foo: 1\n", "'foo'"),
    ("stride_mm: 0.2\n", "'stride_m'"),
    ("full_body:\n  kp_nm_per_radd: 100\n", "'kp_nm_per_rad'"),
    ("full_body:\n  kp_nm_per_radd: 100\n", "full_body.kp_nm_per_radd"),
])
def test_unknown_yaml_key_is_named_with_the_nearest_field(text, token):
    """An unknown key is named, and a mistyped one comes with the accepted name it is nearest to."""
    with pytest.raises(ConfigError, match="^config <string>") as e:
        load_config_text(text)
    assert token in str(e.value)


@pytest.mark.parametrize("text", ["- 1\n- 2\n", "\tsteps: 1\n", "poles_x: [1\n", "steps: 1\nsteps: 2\n"])
def test_malformed_yaml_names_the_source(text):
    """Not a mapping, a tab, an unclosed list, a key given twice: ConfigError naming the source."""
    with pytest.raises(ConfigError, match="^config bad.yaml"):
        load_config_text(text, source="bad.yaml")


def test_malformed_yaml_gives_the_line():
    """A YAML syntax error gives its line and column; a key given twice names the key."""
    with pytest.raises(ConfigError, match=r"line 1, column 1"):
        load_config_text("\tsteps: 1\n", source="tab.yaml")
    with pytest.raises(ConfigError, match="'steps'") as e:
        load_config_text("steps: 1\nsteps: 2\n", source="dup.yaml")
    assert "line 2" in str(e.value)


def test_load_config_file_errors_name_the_file(tmp_path):
    """A missing, directory, device or non-UTF-8 config file is refused naming the path."""
    (tmp_path / "adir").mkdir()
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe\x00steps: 1\n")
    for path in (tmp_path / "nope.yaml", tmp_path / "adir", binary, os.devnull):
        with pytest.raises(ConfigError, match="^config file") as e:
            load_config(path)
        assert str(path) in str(e.value)


def test_did_you_mean():
    """did_you_mean names the nearest choice, or nothing when none is near."""
    assert "'stride_m'" in did_you_mean("stride_mm", ["stride_m", "steps"])
    assert did_you_mean("zzzz", ["stride_m", "steps"]) == ""


# ----------------------------------------------------------------------------
# walk_anywhere (docs/walk_anywhere.md)


def _wa(**fields):
    return WalkConfig(walk_anywhere=WalkAnywhereConfig(**fields))


def test_walk_anywhere_defaults_are_inactive(default_config):
    """walk_anywhere is off by default, with the prototype's constants."""
    w = default_config.walk_anywhere
    assert w == WalkAnywhereConfig()
    assert (w.enabled, w.max_yaw_deg, w.clearance_m, w.target_beyond, w.iota_deadband_m2, w.replan_before_theta) \
        == (False, 30.0, 0.002, 0.05, 1e-6, 0.5)


def test_walk_anywhere_round_trips_through_yaml():
    """dump_config writes walk_anywhere as a mapping; load_config_text reads it back to the same config."""
    cfg = _wa(enabled=True, max_yaw_deg=20.0, clearance_m=0.004, target_beyond=0.1, iota_deadband_m2=2e-6,
              replan_before_theta=0.4).validate()
    text = dump_config(cfg)
    assert "walk_anywhere:" in text and "max_yaw_deg: 20.0" in text
    assert load_config_text(text) == cfg
    assert load_config_text(text).walk_anywhere == cfg.walk_anywhere
    partial = load_config_text("walk_anywhere:\n  enabled: true\n  max_yaw_deg: 25\n")
    assert partial.walk_anywhere == WalkAnywhereConfig(enabled=True, max_yaw_deg=25.0)
    assert load_config_text(dump_config(WalkConfig().validate())).walk_anywhere == WalkAnywhereConfig()


@pytest.mark.parametrize("fields, field", [
    (dict(max_yaw_deg=0.0), "max_yaw_deg"),
    (dict(max_yaw_deg=50.0), "max_yaw_deg"),
    (dict(max_yaw_deg=math.nan), "max_yaw_deg"),
    (dict(target_beyond=-1.0), "target_beyond"),
    (dict(target_beyond=0.6), "target_beyond"),
    (dict(enabled="yes"), "enabled"),
    (dict(enabled=1), "enabled"),
    (dict(clearance_m=-0.001), "clearance_m"),
    (dict(iota_deadband_m2=1.0), "iota_deadband_m2"),
    (dict(replan_before_theta=1.5), "replan_before_theta"),
])
def test_bad_walk_anywhere_field_is_refused_naming_it(fields, field):
    """validate() raises ConfigError whose message starts with walk_anywhere.<field>."""
    with pytest.raises(ConfigError, match=f"^walk_anywhere[.]{field}"):
        _wa(**fields).validate()


def test_walk_anywhere_range_ends():
    """max_yaw_deg in (0, 45] (45 accepted), target_beyond in [0, 0.5] (both ends accepted); the range is named."""
    assert _wa(max_yaw_deg=45.0).validate().walk_anywhere.max_yaw_deg == 45.0
    assert _wa(target_beyond=0.0).validate() and _wa(target_beyond=0.5).validate()
    with pytest.raises(ConfigError, match=r"\(0, 45\]"):
        _wa(max_yaw_deg=0.0).validate()
    with pytest.raises(ConfigError, match="^walk_anywhere: must be a mapping"):
        WalkConfig(walk_anywhere={"enabled": True}).validate()


@pytest.mark.parametrize("text, field", [
    ("walk_anywhere:\n  max_yaw_deg: 0\n", "max_yaw_deg"),
    ("walk_anywhere:\n  max_yaw_deg: 50\n", "max_yaw_deg"),
    ("walk_anywhere:\n  target_beyond: -1\n", "target_beyond"),
    ("walk_anywhere:\n  replan_before_theta: 2\n", "replan_before_theta"),
])
def test_bad_walk_anywhere_yaml_value_names_the_field(text, field):
    """A walk_anywhere value out of range in YAML raises ConfigError starting with walk_anywhere.<field>."""
    with pytest.raises(ConfigError, match=f"^walk_anywhere[.]{field}"):
        load_config_text(text)


def test_walk_anywhere_yaml_wrong_type_is_refused():
    """A wrongly typed walk_anywhere value in YAML is refused, the message starting with walk_anywhere."""
    for text in ('walk_anywhere:\n  enabled: "yes"\n', "walk_anywhere: 3\n"):
        with pytest.raises(ConfigError, match="^walk_anywhere"):
            load_config_text(text)


@pytest.mark.parametrize("text", ["walk_anywhere: 3\n", "walk_anywhere: [1, 2]\n"])
def test_walk_anywhere_yaml_wrong_type_says_a_mapping(text):
    """A walk_anywhere that is not a mapping says 'must be a mapping of [...]' (as full_body does)."""
    with pytest.raises(ConfigError) as e:
        load_config_text(text)
    assert "list of numbers" not in str(e.value)
    assert str(e.value).startswith("walk_anywhere: must be a mapping of")


def test_walk_anywhere_yaml_enabled_yes_names_the_field():
    """YAML walk_anywhere.enabled "yes" (a string) names walk_anywhere.enabled."""
    with pytest.raises(ConfigError, match="^walk_anywhere[.]enabled"):
        load_config_text('walk_anywhere:\n  enabled: "yes"\n')


@pytest.mark.parametrize("text, token", [
    ("walk_anywhere:\n  max_yaw: 20\n", "walk_anywhere.max_yaw"),
    ("walk_anywhere:\n  max_yaw: 20\n", "'max_yaw_deg'"),
    ("walk_anywhere:\n  enable: true\n", "walk_anywhere.enable"),
])
def test_unknown_walk_anywhere_key_is_refused(text, token):
    """An unknown key under walk_anywhere is refused, named with its prefix and the nearest accepted field."""
    with pytest.raises(ConfigError, match="^config <string>: unknown field") as e:
        load_config_text(text)
    assert token in str(e.value)


@pytest.mark.parametrize("max_yaw_deg", [30.0, 20.0, 45.0])
def test_step_limits_follow_the_walk_and_walk_anywhere(max_yaw_deg):
    """step_limits(): StepLimits.for_walk(stride, foot_y) with max_yaw_rad = radians(max_yaw_deg) and the clearance."""
    cfg = WalkConfig(stride_m=0.2, foot_y_m=0.05,
                     walk_anywhere=WalkAnywhereConfig(max_yaw_deg=max_yaw_deg, clearance_m=0.003)).validate()
    limits = cfg.step_limits()
    assert isinstance(limits, StepLimits)
    assert limits.max_yaw_rad == math.radians(max_yaw_deg)
    walk = StepLimits.for_walk(0.2, 0.05)
    for field in ("max_forward_m", "max_backward_m", "max_sideways_m", "max_stride_change_m", "stance_width_m"):
        assert getattr(limits, field) == getattr(walk, field), field
    assert (limits.max_forward_m, limits.max_backward_m, limits.stance_width_m) == (0.2, 0.1, 0.1)
    assert limits.clearance_m == 0.003


# ----------------------------------------------------------------------------
# walk_anywhere: the catch-up, the side step and stride change, the minimum swing, the blend, the capture lift-off


def test_walk_anywhere_new_fields_default_to_off():
    """max_sideways_m, max_stride_change_m 0 (a third of the stride), min_swing_s 0, catch_up on, blend off,
    liftoff_capture_margin_m -1 (off)."""
    w = WalkAnywhereConfig()
    assert (w.max_sideways_m, w.max_stride_change_m, w.min_swing_s, w.catch_up, w.blend_short_steps,
            w.liftoff_capture_margin_m) == (0.0, 0.0, 0.0, True, False, -1.0)


@pytest.mark.parametrize("fields, field", [
    (dict(max_sideways_m=-0.01), "max_sideways_m"),
    (dict(max_sideways_m=0.31), "max_sideways_m"),
    (dict(max_sideways_m=math.nan), "max_sideways_m"),
    (dict(max_stride_change_m=-0.001), "max_stride_change_m"),
    (dict(max_stride_change_m=0.5), "max_stride_change_m"),
    (dict(max_stride_change_m=math.inf), "max_stride_change_m"),
    (dict(min_swing_s=-0.1), "min_swing_s"),
    (dict(min_swing_s=1.01), "min_swing_s"),
    (dict(catch_up="yes"), "catch_up"),
    (dict(catch_up=1), "catch_up"),
    (dict(catch_up=None), "catch_up"),
    (dict(blend_short_steps="no"), "blend_short_steps"),
    (dict(blend_short_steps=0), "blend_short_steps"),
    (dict(liftoff_capture_margin_m=-1.01), "liftoff_capture_margin_m"),
    (dict(liftoff_capture_margin_m=0.11), "liftoff_capture_margin_m"),
    (dict(liftoff_capture_margin_m=math.nan), "liftoff_capture_margin_m"),
])
def test_bad_new_walk_anywhere_field_is_refused_naming_it(fields, field):
    """validate() (of WalkAnywhereConfig and of the WalkConfig holding it) names walk_anywhere.<field>."""
    with pytest.raises(ConfigError, match=f"^walk_anywhere[.]{field}: "):
        WalkAnywhereConfig(**fields).validate()
    with pytest.raises(ConfigError, match=f"^walk_anywhere[.]{field}: "):
        _wa(**fields).validate()


@pytest.mark.parametrize("field, lo, hi", [("max_sideways_m", 0.0, 0.3), ("max_stride_change_m", 0.0, 0.3),
                                           ("min_swing_s", 0.0, 1.0), ("liftoff_capture_margin_m", -1.0, 0.1)])
def test_new_walk_anywhere_range_ends_are_accepted_and_named(field, lo, hi):
    """Both ends of each range are accepted; a value beyond says the range [lo, hi]."""
    for v in (lo, hi, 0.5 * (lo + hi)):
        assert getattr(_wa(**{field: v}).validate().walk_anywhere, field) == v
    with pytest.raises(ConfigError, match=rf"^walk_anywhere[.]{field}: must be in \[{lo:g}, {hi:g}\], got"):
        _wa(**{field: hi + 0.01}).validate()
    with pytest.raises(ConfigError, match=rf"^walk_anywhere[.]{field}: must be in \[{lo:g}, {hi:g}\], got"):
        _wa(**{field: lo - 0.01}).validate()


def test_new_walk_anywhere_bools_say_true_or_false():
    """catch_up and blend_short_steps accept True and False; anything else says 'must be true or false'."""
    for name in ("catch_up", "blend_short_steps"):
        for v in (True, False):
            assert getattr(_wa(**{name: v}).validate().walk_anywhere, name) is v
        with pytest.raises(ConfigError, match=f"^walk_anywhere[.]{name}: must be true or false, got 'on'"):
            _wa(**{name: "on"}).validate()


@pytest.mark.parametrize("text, field", [
    ("walk_anywhere:\n  max_sideways_m: 0.5\n", "max_sideways_m"),
    ("walk_anywhere:\n  max_stride_change_m: -0.1\n", "max_stride_change_m"),
    ("walk_anywhere:\n  min_swing_s: 2\n", "min_swing_s"),
    ("walk_anywhere:\n  liftoff_capture_margin_m: 0.2\n", "liftoff_capture_margin_m"),
    ('walk_anywhere:\n  catch_up: "yes"\n', "catch_up"),
    ('walk_anywhere:\n  blend_short_steps: "no"\n', "blend_short_steps"),
    ('walk_anywhere:\n  min_swing_s: "long"\n', "min_swing_s"),
    ("walk_anywhere:\n  min_swing_s: true\n", "min_swing_s"),
    ("walk_anywhere:\n  max_sideways_m: [0.1]\n", "max_sideways_m"),
])
def test_bad_new_walk_anywhere_yaml_names_the_dotted_field(text, field):
    """Out of range or wrongly typed in YAML: ConfigError starting with walk_anywhere.<field>."""
    with pytest.raises(ConfigError, match=f"^walk_anywhere[.]{field}"):
        load_config_text(text)


def test_new_walk_anywhere_fields_round_trip_through_yaml():
    """dump_config / load_config_text keep the new fields."""
    cfg = _wa(enabled=True, max_sideways_m=0.05, max_stride_change_m=0.04, min_swing_s=0.2, catch_up=False,
              blend_short_steps=True, liftoff_capture_margin_m=0.01).validate()
    assert load_config_text(dump_config(cfg)).walk_anywhere == cfg.walk_anywhere
    partial = load_config_text("walk_anywhere:\n  min_swing_s: 0.2\n  blend_short_steps: true\n")
    assert partial.walk_anywhere == WalkAnywhereConfig(min_swing_s=0.2, blend_short_steps=True)


@pytest.mark.parametrize("sideways, change", [(0.05, 0.04), (0.05, 0.0), (0.0, 0.04), (0.0, 0.0), (0.3, 0.3)])
def test_step_limits_take_max_sideways_and_stride_change_when_positive(sideways, change):
    """step_limits(): max_sideways_m and max_stride_change_m from walk_anywhere when > 0, else a third of the stride."""
    cfg = WalkConfig(stride_m=0.2, foot_y_m=0.05,
                     walk_anywhere=WalkAnywhereConfig(max_sideways_m=sideways, max_stride_change_m=change)).validate()
    limits = cfg.step_limits()
    walk = StepLimits.for_walk(0.2, 0.05)
    assert limits.max_sideways_m == (sideways if sideways > 0.0 else walk.max_sideways_m)
    assert limits.max_stride_change_m == (change if change > 0.0 else walk.max_stride_change_m)
    assert walk.max_sideways_m == walk.max_stride_change_m == pytest.approx(0.2 / 3.0)
    for field in ("max_forward_m", "max_backward_m", "stance_width_m", "max_yaw_rad", "clearance_m"):
        assert getattr(limits, field) == getattr(cfg.step_limits(), field)
    assert (limits.max_forward_m, limits.max_backward_m, limits.stance_width_m) == (0.2, 0.1, 0.1)


@pytest.mark.parametrize("offset", [0.07, 0.08, 0.1])
def test_step_limits_carry_the_walks_inner_boundary_offset(offset):
    """step_limits().inner_boundary_offset_m is the walk's eq. (8) y-bar offset; the planner's least lateral
    distance at yaw 0 is then max(two half widths, offset) + clearance."""
    cfg = WalkConfig(inner_boundary_offset_m=offset).validate()
    limits = cfg.step_limits()
    assert limits.inner_boundary_offset_m == offset
    least, _ = lateral_range(0.0, 0.0, True, limits, cfg.sole)
    assert least == pytest.approx(max(2.0 * cfg.sole_side_m, offset) + cfg.walk_anywhere.clearance_m, abs=1e-15)
    assert WalkConfig().validate().step_limits().inner_boundary_offset_m == WalkConfig().inner_boundary_offset_m


@pytest.mark.parametrize("field, bad", [("max_yaw_rate_radps", -1.0), ("max_yaw_rate_radps", 51.0),
                                        ("max_yaw_accel_radps2", -0.5), ("max_yaw_accel_radps2", 501.0)])
def test_walk_anywhere_yaw_rate_bounds_are_ranged(field, bad):
    """The bounded yaw's rate and acceleration are refused out of range, naming walk_anywhere.<field>."""
    cfg = dataclasses.replace(WalkConfig(), walk_anywhere=dataclasses.replace(WalkAnywhereConfig(), **{field: bad}))
    with pytest.raises(ConfigError, match=f"^walk_anywhere[.]{field}"):
        cfg.validate()


@pytest.mark.parametrize("field", ["com_height_m", "stride_m", "mass_kg"])
def test_a_bool_is_not_a_number(field):
    """A bool given for a number field is refused, naming the field (float(True) would read as 1)."""
    with pytest.raises(ConfigError, match=f"^{field}"):
        dataclasses.replace(WalkConfig(), **{field: True}).validate()


def test_a_bool_is_not_a_number_in_walk_anywhere():
    """walk_anywhere.min_swing_s = True is refused with its dotted name."""
    cfg = dataclasses.replace(WalkConfig(), walk_anywhere=dataclasses.replace(WalkAnywhereConfig(), min_swing_s=True))
    with pytest.raises(ConfigError, match="^walk_anywhere[.]min_swing_s"):
        cfg.validate()
