"""simreg_drake.experiments.realistic_plant: one effect at a time, the downhill slope, bad names."""

import pytest

from simreg_drake.config import REALISTIC_EFFECTS, FullBodyConfig
from simreg_drake.errors import ConfigError
from simreg_drake.experiments.realistic_plant import EFFECTS, effect_config, main
from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config


@pytest.fixture(scope="module")
def base():
    return mighty_dynamic_walk_config()


def test_each_effect_alone_sets_only_its_fields(base):
    """Each effect's config differs from the model's in exactly that effect's full_body fields, at their level."""
    for name, fields in REALISTIC_EFFECTS.items():
        fb = effect_config(base, name).full_body
        changed = {k for k in vars(FullBodyConfig()) if getattr(fb, k) != getattr(base.full_body, k)}
        assert changed == {k for k, v in fields.items() if getattr(base.full_body, k) != v}, name
        assert all(getattr(fb, k) == v for k, v in fields.items()), name


def test_downhill_is_the_slope_negated(base):
    """slope_down: the documented slope, downhill; sensors: exact sensors; none: the model's own config."""
    assert effect_config(base, "slope_down").full_body.ground_slope_deg == -REALISTIC_EFFECTS["slope"][
        "ground_slope_deg"]
    assert effect_config(base, "none") == base
    assert "slope_down" in EFFECTS and "sensors" in EFFECTS
    fb = effect_config(base, "sensors").full_body
    assert fb.sensors and fb.sensor_latency_s == 0.0 and fb.encoder_noise_rad == 0.0


def test_unknown_effect_is_refused(base, capsys):
    """An unknown effect name: ConfigError naming the accepted ones; the command exits 2 with the message."""
    with pytest.raises(ConfigError, match="slope_down"):
        effect_config(base, "wind")
    assert main(["--effects", "wind", "--no-stand"]) == 2
    assert "--effects" in capsys.readouterr().err


def test_config_file_changes_the_preset_before_the_effects(tmp_path, capsys, monkeypatch):
    """--config FILE: each effect's walk starts from the stride's preset with FILE's fields; a bad file exits 2."""
    import simreg_drake.experiments.realistic_plant as rp
    seen = []
    monkeypatch.setattr(rp, "walk_figures", lambda cfg, duration: seen.append(cfg) or {})
    monkeypatch.setattr(rp, "figures_line", lambda m: "")
    f = tmp_path / "damping.yaml"
    f.write_text("full_body:\n  foot_damping_nms_per_rad: 10.0\n")
    assert main(["--config", str(f), "--stride", "0.1", "--effects", "bumps", "--no-stand"]) == 0
    (cfg,) = seen
    assert cfg.full_body.foot_damping_nms_per_rad == 10.0 and cfg.full_body.ground_bump_height_m == 0.003
    assert cfg.stride_m == 0.1 and cfg.r == mighty_dynamic_walk_config(0.1).r
    f.write_text("full_body:\n  foot_damping_nms_per_rad: -1.0\n")
    assert main(["--config", str(f), "--no-stand"]) == 2
    assert "foot_damping_nms_per_rad" in capsys.readouterr().err
