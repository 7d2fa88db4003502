"""simreg_drake.models.registry: MODELS, CONTROLLERS, SWEEP_MODELS and model_spec."""

import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.errors import ConfigError
from simreg_drake.models import mighty_dynamic, mighty_replay, pendulum
from simreg_drake.models.registry import CONTROLLERS, MODELS, SWEEP_MODELS, model_spec


def test_the_models_and_controllers():
    """Three models by --model name; two controllers; the sweeps run the models that take pushes in dynamics."""
    assert list(MODELS) == ["pendulum", "mighty", "mighty-dynamic"]
    assert CONTROLLERS == ("simreg", "zmp-preview") == pendulum.CONTROLLERS
    assert SWEEP_MODELS == ("pendulum", "mighty-dynamic")
    for name, spec in MODELS.items():
        assert spec.name == name and spec.summary and spec.default_duration_s > 0


def test_what_each_model_offers():
    """Pushes, drawing, model errors, controllers and default durations of each model."""
    p, m, d = MODELS["pendulum"], MODELS["mighty"], MODELS["mighty-dynamic"]
    assert (p.takes_pushes, p.draws, p.model_errors, p.controllers) == (True, False, True, CONTROLLERS)
    assert (m.takes_pushes, m.draws, m.controllers, m.trial_preset) == (False, True, ("simreg",), None)
    assert (d.takes_pushes, d.draws, d.model_errors, d.controllers) == (True, True, False, CONTROLLERS)
    assert (p.default_duration_s, m.default_duration_s, d.default_duration_s) == (5.0, 8.0, 15.0)


def test_presets_are_the_models_configs():
    """Each preset is its model's validated configuration; the full body's trial walks four steps."""
    assert MODELS["pendulum"].preset() == WalkConfig().validate()
    assert MODELS["mighty"].preset() == mighty_replay.mighty_walk_config()
    assert MODELS["mighty-dynamic"].preset() == mighty_dynamic.mighty_dynamic_walk_config()
    assert MODELS["mighty-dynamic"].trial_preset().steps == 4
    assert MODELS["pendulum"].trial_preset() == WalkConfig().validate()
    assert MODELS["pendulum"].pushed_mass_kg(WalkConfig()) == 5.53
    assert MODELS["mighty"].validate(mighty_replay.mighty_walk_config()) == mighty_replay.mighty_walk_config()


def test_model_spec_names_the_accepted_models():
    """model_spec of an unknown name is refused naming --model, with the nearest name."""
    assert model_spec("mighty") is MODELS["mighty"]
    with pytest.raises(ConfigError, match="^--model") as e:
        model_spec("mighty-dynamik")
    assert "'mighty-dynamic'" in str(e.value)


def test_check_controller_refuses_what_a_model_does_not_take():
    """check_controller returns a controller the model takes and names --controller otherwise."""
    assert MODELS["pendulum"].check_controller("zmp-preview") == "zmp-preview"
    with pytest.raises(ConfigError, match="^--controller"):
        MODELS["mighty"].check_controller("zmp-preview")


def test_builders_refuse_what_their_model_cannot_do():
    """The replay builds no baseline; the full body takes no model errors; the baseline needs its schedule."""
    with pytest.raises(ConfigError, match="^--controller"):
        MODELS["mighty"].build(mighty_replay.mighty_walk_config(), controller="zmp-preview")
    with pytest.raises(ConfigError, match="^--mass-error"):
        MODELS["mighty-dynamic"].build(mighty_dynamic.mighty_dynamic_walk_config(), plant_config=WalkConfig())
    with pytest.raises(ConfigError, match="^controller zmp-preview"):
        MODELS["pendulum"].build(WalkConfig().validate(), controller="zmp-preview")


def test_pendulum_build_and_simulate():
    """The pendulum spec builds its Diagram (with or without loggers) and simulates it into a WalkResult."""
    spec = MODELS["pendulum"]
    walking = spec.build(spec.preset())
    r = spec.simulate(walking, 0.2)
    assert len(r.t) == 201 and not r.fell
    assert spec.build(spec.preset(), with_loggers=False).loggers == {}
    assert spec.run(spec.preset(), 0.2).controller == "simreg"
