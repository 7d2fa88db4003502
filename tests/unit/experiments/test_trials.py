"""simreg_drake.experiments.trials: TrialSpec, run_trial, classify, and the per-worker caches."""

import math

import numpy as np
import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.core.push import Push
from simreg_drake.errors import ConfigError
from simreg_drake.experiments import trials
from simreg_drake.experiments.trials import (REST_SPEED_MPS, TrialOutcome, TrialSpec, classify, nominal_result,
                                             run_trial, sweep_spec, trial_diagram)
from simreg_drake.models.registry import MODELS

CFG = WalkConfig().validate()


def test_trial_spec_validation_names_the_field():
    """A bad model, controller, scale, push or duration in a TrialSpec raises ConfigError naming it."""
    with pytest.raises(ConfigError, match="^--model") as e:
        TrialSpec("mighty", "simreg", CFG).validate()
    assert "'mighty'" in str(e.value)
    with pytest.raises(ConfigError, match="^--controller"):
        TrialSpec("pendulum", "lqr", CFG).validate()
    with pytest.raises(ConfigError, match="^mass_scale"):
        TrialSpec("pendulum", "simreg", CFG, mass_scale=0.0).validate()
    with pytest.raises(ConfigError, match="^com_height_scale"):
        TrialSpec("pendulum", "simreg", CFG, com_height_scale=math.nan).validate()
    with pytest.raises(ConfigError, match=r"^pushes\[0\] DURATION"):
        TrialSpec("pendulum", "simreg", CFG, (Push(1.0, 1.0, 0.0, -1.0),)).validate()
    with pytest.raises(ConfigError, match="^duration"):
        TrialSpec("pendulum", "simreg", CFG, duration_s=-1.0).validate()
    assert sweep_spec("mighty-dynamic") is MODELS["mighty-dynamic"]


def test_duration_and_plant_config():
    """The duration defaults to the model's trial duration; model errors scale the plant's mass and COM height."""
    spec = TrialSpec("pendulum", "simreg", CFG, mass_scale=0.7, com_height_scale=1.1)
    assert spec.run_duration_s() == MODELS["pendulum"].trial_duration_s == 8.0
    plant = spec.plant_config()
    assert plant.mass_kg == pytest.approx(0.7 * CFG.mass_kg) and plant.com_height_m == pytest.approx(0.297)
    assert TrialSpec("pendulum", "simreg", CFG).plant_config() is None


def _result(final_com, final_speed, fell=False, sim_time=6.0):
    from simreg_drake.models.pendulum import run_walk
    r = run_walk(CFG, 0.05)
    r.com_state = r.com_state.copy()
    r.com_state[-1] = [*final_com, final_speed, 0.0]
    r.fell, r.sim_time = fell, sim_time
    return r


def test_classify_needs_the_run_at_rest_inside_its_support():
    """Survived: no fall, the whole duration, the COM slower than REST_SPEED_MPS inside the final support."""
    assert classify(_result((0.0, 0.0), 0.0), 6.0).survived
    assert not classify(_result((0.0, 0.0), 2 * REST_SPEED_MPS), 6.0).survived
    outside = classify(_result((0.5, 0.0), 0.0), 6.0)
    assert not outside.survived and not outside.final_com_in_support
    assert not classify(_result((0.0, 0.0), 0.0, sim_time=3.0), 6.0).survived  # ended early
    fell = classify(_result((0.0, 0.0), 0.0, fell=True), 6.0, tag=(7,), wall_time_s=1.5)
    assert fell.fell and not fell.survived and fell.tag == (7,) and fell.wall_time_s == 1.5
    nan = classify(_result((np.nan, 0.0), 0.0), 6.0)
    assert nan.nan and nan.fell and not nan.survived


def test_trial_outcome_and_model_errors():
    """Undisturbed trial survives; a lighter plant runs its own plant; a push beyond the bound falls."""
    ok = run_trial(TrialSpec("pendulum", "simreg", CFG, duration_s=6.0))
    assert ok.survived and ok.steps == 6 and ok.final_com_in_support and ok.final_speed_mps < 0.05 and not ok.error
    spec = TrialSpec("pendulum", "simreg", CFG, mass_scale=0.7, com_height_scale=1.1, duration_s=6.0)
    walking = trial_diagram(spec)
    assert walking.system("plant").mass_kg == pytest.approx(0.7 * CFG.mass_kg)
    assert walking.config.mass_kg == CFG.mass_kg
    assert trial_diagram(spec) is walking  # built once per worker
    assert run_trial(spec).survived
    bad = run_trial(TrialSpec("pendulum", "simreg", CFG, (Push.from_impulse(0.8, 10.0, 0.0, 0.1),), duration_s=6.0))
    assert bad.fell and not bad.survived and not bad.nan and math.isfinite(bad.final_speed_mps)


def test_nominal_result_is_cached(nominal_pendulum):
    """nominal_result is run once per (model, config, duration) in a worker."""
    assert nominal_result("pendulum", CFG, 8.0) is nominal_pendulum
    assert len([e for e in nominal_pendulum.events if e["event"] == "touchdown"]) == 6


def test_an_exception_in_the_simulation_is_the_outcomes_error(monkeypatch):
    """A failure inside the simulation is reported in the outcome (not survived), not raised."""
    spec = MODELS["pendulum"]

    def broken(walking, duration_s, **kwargs):
        raise RuntimeError("solver blew up")
    monkeypatch.setitem(MODELS, "pendulum", type(spec)(**{**spec.__dict__, "simulate": broken}))
    out = run_trial(TrialSpec("pendulum", "simreg", CFG, duration_s=1.0, tag=(3,)))
    assert isinstance(out, TrialOutcome) and not out.survived and out.fell and out.tag == (3,)
    assert out.error.startswith("RuntimeError")


def test_a_bad_spec_raises():
    """run_trial validates its spec first: a bad one raises ConfigError."""
    with pytest.raises(ConfigError):
        run_trial(TrialSpec("pendulum", "simreg", CFG, mass_scale=-1.0))
    assert trials.check_controller("simreg") == "simreg"
