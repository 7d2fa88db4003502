"""simreg_drake.experiments.monte_carlo: each trial's realistic plant drawn (plant_draws), paired across controllers."""

import types

import numpy as np
import pytest

from simreg_drake.config import realistic
from simreg_drake.experiments import monte_carlo
from simreg_drake.experiments.monte_carlo import MonteCarloSettings, draw_plant, monte_carlo_specs, trial_rows
from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config


def test_draw_plant_stays_within_the_configured_effects():
    """Mass within +-10 %, slope within +-3 deg (both signs), new seeds each draw; the effects' sizes kept."""
    c = realistic(mighty_dynamic_walk_config())
    rng = np.random.default_rng(0)
    draws = [draw_plant(c, rng).full_body for _ in range(200)]
    mass = np.array([d.mass_scale for d in draws])
    slope = np.array([d.ground_slope_deg for d in draws])
    assert mass.min() >= 0.9 and mass.max() <= 1.1 and mass.min() < 0.92 and mass.max() > 1.08
    assert slope.min() >= -3.0 and slope.max() <= 3.0 and slope.min() < -2.5 and slope.max() > 2.5
    assert len({d.sensor_seed for d in draws}) == 200 and len({d.ground_seed for d in draws}) == 200
    assert all(d.ground_bump_height_m == 0.003 and d.link_com_shift_m == 0.005 and d.sensor_latency_s == 0.002
               for d in draws)
    again = [draw_plant(c, np.random.default_rng(0)).full_body for _ in range(1)]
    assert again[0] == draws[0]


def test_specs_pair_the_controllers_on_the_same_plant(monkeypatch):
    """Both controllers of a trial get the same drawn plant and push; the CSV rows report the draws."""
    nominal = types.SimpleNamespace(events=[{"t": 0.3, "event": "liftoff", "foot": "right", "x": 0.0, "y": -0.042},
                                            {"t": 2.0, "event": "touchdown", "foot": "right", "x": 0.07, "y": -0.042}])
    monkeypatch.setattr(monte_carlo, "nominal_result", lambda model, config, duration: nominal)
    c = realistic(mighty_dynamic_walk_config())
    specs = monte_carlo_specs("mighty-dynamic", ["simreg", "zmp-preview"],
                              MonteCarloSettings(trials=5, seed=2, max_impulse_ns=0.0, plant_draws=True), c, 3.0)
    assert len(specs) == 10
    for a, b in zip(specs[0::2], specs[1::2]):
        assert a.controller == "simreg" and b.controller == "zmp-preview"
        assert a.config == b.config and a.pushes == b.pushes
    assert len({s.config.full_body.sensor_seed for s in specs}) == 5
    rows = list(trial_rows(specs, [types.SimpleNamespace(survived=True, fell=False, nan=False, final_speed_mps=0.0,
                                                          final_com_in_support=True, steps=20,
                                                          max_com_zmp_distance_m=0.0, error="", wall_time_s=1.0,
                                                          recovery_steps=0)] * 10))
    assert rows[0]["slope_deg"] == specs[0].config.full_body.ground_slope_deg
    assert rows[0]["plant_mass_kg"] == pytest.approx(c.mass_kg * specs[0].config.full_body.mass_scale)
    # Without plant_draws every trial keeps the configured plant.
    plain = monte_carlo_specs("mighty-dynamic", ["simreg"], MonteCarloSettings(trials=3, seed=2, max_impulse_ns=0.0),
                              c, 3.0)
    assert all(s.config == c for s in plain)
