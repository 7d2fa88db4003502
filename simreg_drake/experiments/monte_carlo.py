"""Monte Carlo of push recovery: random pushes and model errors, the same draws for every controller.

With ``plant_draws`` (``monte-carlo --realistic``, the full body) each trial
also draws its own realistic plant (:func:`draw_plant`): the plant's mass
within the configured error, the links' COM shifts, the sensors' noise and
the bumps (new seeds), and the slope uniform within the configured one,
uphill or downhill.
"""

import csv
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..config import WalkConfig, nominal_plant
from ..core.push import Push
from ..errors import ConfigError
from ..sim.outputs import atomic_write
from .push_sweep import PUSH_DURATION_S
from .trials import TrialSpec, check_controller, nominal_events, nominal_result, sweep_spec


@dataclass(frozen=True)
class MonteCarloSettings:
    """Random pushes and model errors of :func:`monte_carlo` (uniform distributions)."""

    trials: int = 1000
    seed: int = 0
    max_impulse_ns: float = 3.0
    """Push impulse uniform in [0, this] (N s), direction uniform in [0, 360) deg, a PUSH_DURATION_S push."""
    mass_error: float = 0.0
    """Plant mass scaled by a factor uniform in [1 - this, 1 + this] (the controller keeps its mass)."""
    com_height_error: float = 0.0
    """Plant COM height scaled by a factor uniform in [1 - this, 1 + this]."""
    plant_draws: bool = False
    """Each trial draws its own realistic plant from the configuration's effects (:func:`draw_plant`)."""

    def validate(self) -> "MonteCarloSettings":
        if isinstance(self.trials, bool) or not isinstance(self.trials, int) or not 1 <= self.trials <= 10 ** 6:
            raise ConfigError(f"--trials: must be an integer from 1 to 1000000, got {self.trials!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ConfigError(f"--seed: must be an integer >= 0, got {self.seed!r}")
        if not (math.isfinite(self.max_impulse_ns) and self.max_impulse_ns >= 0):
            raise ConfigError(f"--max-impulse: must be >= 0 N s, got {self.max_impulse_ns}")
        for name, v in (("--mass-error", self.mass_error), ("--height-error", self.com_height_error)):
            if not (math.isfinite(v) and 0 <= v < 1):
                raise ConfigError(f"{name}: must be in [0, 1) (a fraction), got {v}")
        return self


def monte_carlo_specs(model: str, controllers, settings: MonteCarloSettings, config: WalkConfig | None = None,
                      duration_s: float | None = None) -> list[TrialSpec]:
    """The trials of a Monte Carlo run: the same random draws for every controller (paired), seeded.

    Push start uniform over the undisturbed walk's stepping, from its first
    lift-off to its last touchdown.  ``tag`` = (trial index,).
    """
    spec = sweep_spec(model)
    settings.validate()
    config = (config or spec.trial_preset()).validate()
    controllers = [spec.check_controller(check_controller(c)) for c in controllers]
    duration = spec.trial_duration_s if duration_s is None else duration_s
    nominal = nominal_result(model, nominal_plant(config) if settings.plant_draws else config, duration)
    ev = nominal.events
    events = nominal_events(nominal)
    t0 = next(e["t"] for e in ev if e["event"] == "liftoff")
    t1 = [e["t"] for e in ev if e["event"] == "touchdown"][-1]
    rng = np.random.default_rng(settings.seed)
    n = settings.trials
    impulse = rng.uniform(0.0, settings.max_impulse_ns, n)
    direction = rng.uniform(0.0, 360.0, n)
    t_push = rng.uniform(t0, t1, n)
    mass = 1.0 + settings.mass_error * rng.uniform(-1.0, 1.0, n)
    height = 1.0 + settings.com_height_error * rng.uniform(-1.0, 1.0, n)
    # Drawn after the pushes, so a run with plant_draws has the same pushes as one without.
    plants = [draw_plant(config, rng) for _ in range(n)] if settings.plant_draws else [config] * n
    specs = []
    for i in range(n):
        push = Push.from_impulse(float(t_push[i]), float(impulse[i]), float(direction[i]), PUSH_DURATION_S)
        for c in controllers:
            specs.append(TrialSpec(model, c, plants[i], (push,), float(mass[i]), float(height[i]), duration, (i,),
                                   nominal_events=events))
    return specs


def draw_plant(config: WalkConfig, rng) -> WalkConfig:
    """One trial's realistic plant from the effects ``config`` has on (its ``full_body``), drawn with ``rng``.

    The plant's mass scale uniform in [1 - e, 1 + e] with e = |mass_scale - 1|;
    the slope uniform in [-|a|, |a|] (deg, a = ground_slope_deg: uphill or
    downhill); new seeds for the links' COM shifts, the sensors' noise and the
    bumps (each effect keeps its configured size).
    """
    fb = config.full_body
    e, a = abs(fb.mass_scale - 1.0), abs(fb.ground_slope_deg)
    seeds = rng.integers(0, 2 ** 31, 3)
    drawn = dataclasses.replace(
        fb, mass_scale=float(1.0 + e * rng.uniform(-1.0, 1.0)), ground_slope_deg=float(a * rng.uniform(-1.0, 1.0)),
        model_error_seed=int(seeds[0]), sensor_seed=int(seeds[1]), ground_seed=int(seeds[2]))
    return dataclasses.replace(config, full_body=drawn).validate()


def wilson_interval(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score interval of a proportion k / n (95 % by default)."""
    if n <= 0:
        return (0.0, 1.0)
    p = k / n
    d = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / d
    return (max(0.0, centre - half), min(1.0, centre + half))


TRIAL_COLUMNS = ("trial", "controller", "t_s", "impulse_ns", "direction_deg", "fx_n", "fy_n", "duration_s",
                 "plant_mass_kg", "plant_com_height_m", "survived", "fell", "nan", "final_speed_mps",
                 "final_com_in_support", "steps", "max_com_zmp_distance_m", "error", "wall_time_s",
                 "recovery_steps", "slope_deg", "model_error_seed", "sensor_seed", "ground_seed")


def trial_rows(specs, outcomes):
    for s, o in zip(specs, outcomes):
        p = s.pushes[0] if s.pushes else None
        yield {"trial": s.tag[0] if s.tag else "", "controller": s.controller,
               "t_s": p.t_s if p else "", "impulse_ns": p.impulse_ns if p else 0.0,
               "direction_deg": p.direction_deg if p else "", "fx_n": p.fx_n if p else 0.0,
               "fy_n": p.fy_n if p else 0.0, "duration_s": p.duration_s if p else "",
               "plant_mass_kg": s.config.mass_kg * s.mass_scale * s.config.full_body.mass_scale,
               "plant_com_height_m": s.config.com_height_m * s.com_height_scale,
               "survived": int(o.survived), "fell": int(o.fell), "nan": int(o.nan),
               "final_speed_mps": o.final_speed_mps, "final_com_in_support": int(o.final_com_in_support),
               "steps": o.steps, "max_com_zmp_distance_m": o.max_com_zmp_distance_m, "error": o.error,
               "wall_time_s": o.wall_time_s, "recovery_steps": o.recovery_steps,
               "slope_deg": s.config.full_body.ground_slope_deg,
               "model_error_seed": s.config.full_body.model_error_seed,
               "sensor_seed": s.config.full_body.sensor_seed, "ground_seed": s.config.full_body.ground_seed}


def write_trials_csv(specs, outcomes, path: Path) -> None:
    def fmt(v):
        return f"{v:.6g}" if isinstance(v, float) else v

    def write(f):
        w = csv.writer(f)
        w.writerow(TRIAL_COLUMNS)
        for row in trial_rows(specs, outcomes):
            w.writerow([fmt(row[c]) for c in TRIAL_COLUMNS])
    atomic_write(Path(path), write)


def monte_carlo_summary(specs, outcomes) -> dict:
    """Per controller: trials, not survived (the fall rate's count), toppled, NaN, errors, fall rate and
    its Wilson 95 % interval."""
    out = {}
    for c in dict.fromkeys(s.controller for s in specs):
        sel = [o for s, o in zip(specs, outcomes) if s.controller == c]
        n, k = len(sel), sum(not o.survived for o in sel)
        lo, hi = wilson_interval(k, n)
        out[c] = {"trials": n, "not_survived": k, "fell": sum(o.fell for o in sel), "nan": sum(o.nan for o in sel),
                  "errors": sum(bool(o.error) for o in sel), "fall_rate": k / n if n else math.nan,
                  "fall_rate_wilson95": [lo, hi]}
    return out
