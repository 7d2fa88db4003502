"""simreg_drake.experiments.monte_carlo: seeded, paired random pushes and model errors, and their summary."""

import csv

import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.errors import ConfigError
from simreg_drake.experiments.monte_carlo import (TRIAL_COLUMNS, MonteCarloSettings, monte_carlo_specs,
                                                  monte_carlo_summary, wilson_interval, write_trials_csv)
from simreg_drake.experiments.trials import TrialOutcome, TrialSpec

CFG = WalkConfig().validate()


def test_wilson_interval_known_values():
    """Wilson 95 % interval: 0/10 -> [0, 0.278], 5/10 -> [0.237, 0.763], 0/0 -> [0, 1]."""
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson_interval(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)


@pytest.mark.parametrize("fields, option", [
    (dict(trials=0), "--trials"), (dict(trials=1.5), "--trials"), (dict(seed=-1), "--seed"),
    (dict(max_impulse_ns=-1.0), "--max-impulse"), (dict(mass_error=1.5), "--mass-error"),
    (dict(com_height_error=-0.1), "--height-error")])
def test_settings_validation_names_the_option(fields, option):
    """Out-of-range settings are refused naming the command-line option."""
    with pytest.raises(ConfigError, match=f"^{option}"):
        MonteCarloSettings(**fields).validate()


def test_monte_carlo_specs_are_seeded_and_paired(nominal_pendulum):
    """Draws are seeded, paired across controllers, within the stepping and the asked ranges."""
    s = MonteCarloSettings(trials=50, seed=3, max_impulse_ns=2.0, mass_error=0.2, com_height_error=0.1)
    a = monte_carlo_specs("pendulum", ["simreg", "zmp-preview"], s, CFG)
    assert a == monte_carlo_specs("pendulum", ["simreg", "zmp-preview"], s, CFG)
    assert a != monte_carlo_specs("pendulum", ["simreg", "zmp-preview"], MonteCarloSettings(50, 4, 2.0, 0.2, 0.1), CFG)
    assert len(a) == 100
    t0 = next(e["t"] for e in nominal_pendulum.events if e["event"] == "liftoff")
    t1 = [e["t"] for e in nominal_pendulum.events if e["event"] == "touchdown"][-1]
    for i, (x, y) in enumerate(zip(a[0::2], a[1::2])):
        assert (x.controller, y.controller) == ("simreg", "zmp-preview")
        assert (x.pushes, x.mass_scale, x.com_height_scale, x.tag) == (y.pushes, y.mass_scale, y.com_height_scale,
                                                                        y.tag) and x.tag == (i,)
        p = x.pushes[0]
        assert t0 <= p.t_s <= t1 and 0 <= p.impulse_ns <= 2.0 and p.duration_s == 0.1
        assert 0.8 <= x.mass_scale <= 1.2 and 0.9 <= x.com_height_scale <= 1.1
    assert (t0, t1) == pytest.approx((0.162, 2.46), abs=0.01)


def test_monte_carlo_summary_counts_per_controller():
    """Not-survived trials per controller, toppled, NaN, errors, the fall rate and its Wilson interval."""
    specs = [TrialSpec("pendulum", c, CFG, tag=(i,)) for i in range(2) for c in ("simreg", "zmp-preview")]
    outs = [TrialOutcome(s, not s, False, 0.0, s, 6, 0.1, 8.0, 1.0) for s in (True, False, False, False)]
    outs[3].error = "RuntimeError: x"
    summary = monte_carlo_summary(specs, outs)
    assert summary["simreg"] == {"trials": 2, "not_survived": 1, "fell": 1, "nan": 0, "errors": 0, "fall_rate": 0.5,
                                 "fall_rate_wilson95": pytest.approx(list(wilson_interval(1, 2)))}
    assert summary["zmp-preview"]["not_survived"] == 2 and summary["zmp-preview"]["errors"] == 1


def test_trials_csv_has_a_row_per_trial_and_controller(tmp_path):
    """trials.csv: its columns, the push's and the plant's values, 1/0 flags."""
    from simreg_drake.core.push import Push
    specs = [TrialSpec("pendulum", c, CFG, (Push.from_impulse(0.5, 1.0, 90.0, 0.1),), 0.9, 1.1, tag=(0,))
             for c in ("simreg", "zmp-preview")]
    outs = [TrialOutcome(True, False, False, 0.01, True, 6, 0.1, 8.0, 1.0),
            TrialOutcome(False, True, False, 0.5, False, 3, 0.4, 2.0, 1.0)]
    write_trials_csv(specs, outs, tmp_path / "trials.csv")
    with open(tmp_path / "trials.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == TRIAL_COLUMNS and len(rows) == 2
    assert [r["controller"] for r in rows] == ["simreg", "zmp-preview"]
    assert float(rows[0]["impulse_ns"]) == pytest.approx(1.0) and float(rows[0]["direction_deg"]) == pytest.approx(90)
    assert float(rows[0]["plant_mass_kg"]) == pytest.approx(0.9 * CFG.mass_kg)
    assert (rows[0]["survived"], rows[1]["survived"], rows[1]["fell"]) == ("1", "0", "1")
