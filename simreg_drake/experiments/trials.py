"""Push-recovery trials: a model under a controller, pushed, with model errors, and what became of it.

A :class:`TrialSpec` is run by :func:`run_trial` into a :class:`TrialOutcome`.
Each worker process builds a diagram once per (model, controller, config,
model errors) and runs every further trial on a fresh default context of
it (the model's ``simulate`` with the trial's pushes), so a sweep pays the
build once per worker.

**Survived** (:func:`classify`): the run did not fall -- no state became
NaN and the COM never got farther than
:data:`~simreg_drake.sim.run.FALL_DISTANCE_M` from the desired ZMP, the test
every walk uses -- and it went on to its stop: at the end of the run the
COM is at rest (speed < :data:`REST_SPEED_MPS`) inside the final support
polygon.  Models and controllers come from :mod:`simreg_drake.models.registry`.
"""

import dataclasses
import math
import threading
import time
from dataclasses import dataclass

import numpy as np

from ..config import WalkConfig, dump_config, nominal_plant
from ..core.gait import GaitState, support_region
from ..core.polygon import point_in_polygon
from ..core.push import validate_pushes
from ..errors import ConfigError, SimregError
from ..models.registry import CONTROLLERS, SWEEP_MODELS, model_spec
from ..sim.results import WalkResult

REST_SPEED_MPS = 0.05
"""A trial has gone on to its stop when its final COM speed is below this (m/s) inside the final support."""


def sweep_spec(name: str):
    """The :class:`~simreg_drake.models.registry.ModelSpec` of a model the sweeps run (ConfigError otherwise)."""
    spec = model_spec(name)
    if spec.trial_preset is None:
        raise ConfigError(f"--model: {name!r} is not available for the push sweeps and the Monte Carlo "
                          f"(a kinematic replay takes no pushes); accepted: {SWEEP_MODELS}")
    return spec


def check_controller(name: str) -> str:
    if name not in CONTROLLERS:
        raise ConfigError(f"--controller: must be one of {CONTROLLERS}, got {name!r}")
    return name


@dataclass(frozen=True)
class TrialSpec:
    """One trial: a model under a controller, with pushes and model errors.

    ``mass_scale`` and ``com_height_scale`` multiply the *plant's* mass and
    COM height (the controller keeps ``config``).  ``duration_s`` None: the
    model's ``trial_duration_s``.  ``tag``: free bookkeeping (returned in
    the outcome).  ``nominal_events``: the events of the undisturbed simreg
    walk of this model, config and duration (:func:`nominal_events`), the
    baseline's schedule: given, a worker need not run that walk itself.
    """

    model: str
    controller: str
    config: WalkConfig
    pushes: tuple = ()
    mass_scale: float = 1.0
    com_height_scale: float = 1.0
    duration_s: float | None = None
    tag: tuple = ()
    nominal_events: tuple = ()

    def validate(self) -> "TrialSpec":
        spec = sweep_spec(self.model)
        check_controller(self.controller)
        self.config.validate()
        validate_pushes(self.pushes)
        for name in ("mass_scale", "com_height_scale"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"{name}: must be > 0, got {v!r}")
        spec.check_controller(self.controller)
        d = self.run_duration_s(spec)
        if not (math.isfinite(d) and d > 0):
            raise ConfigError(f"duration: must be > 0 s, got {d}")
        return self

    def run_duration_s(self, spec=None) -> float:
        return (spec or model_spec(self.model)).trial_duration_s if self.duration_s is None else self.duration_s

    def plant_config(self) -> WalkConfig | None:
        if self.mass_scale == 1.0 and self.com_height_scale == 1.0:
            return None
        return dataclasses.replace(self.config, mass_kg=self.config.mass_kg * self.mass_scale,
                                   com_height_m=self.config.com_height_m * self.com_height_scale).validate()


@dataclass
class TrialOutcome:
    """What became of a trial (see the module docstring for ``survived``)."""

    survived: bool
    fell: bool
    nan: bool
    final_speed_mps: float
    final_com_in_support: bool
    steps: int
    max_com_zmp_distance_m: float
    sim_time_s: float
    wall_time_s: float
    error: str = ""
    tag: tuple = ()
    recovery_steps: int = 0
    """Adaptive stepping's recovery touchdowns (not counted in ``steps``)."""


def classify(result: WalkResult, duration_s: float, tag: tuple = (), wall_time_s: float = 0.0) -> TrialOutcome:
    """The :class:`TrialOutcome` of a finished run (module docstring: fell, went on to its stop)."""
    c = result.config
    nan = not (np.all(np.isfinite(result.com_state)) and np.all(np.isfinite(result.desired_zmp)))
    if len(result.t) == 0:
        return TrialOutcome(False, True, nan, math.nan, False, 0, math.nan, 0.0, wall_time_s, "no samples", tag)
    x, y, vx, vy = result.com_state[-1]
    speed = float(math.hypot(vx, vy))
    inside = False
    if not nan:
        poly = support_region(result.support[-1], c.sole_toe_m, c.sole_heel_m, c.sole_side_m)
        inside = bool(point_in_polygon(poly, (x, y), tol=1e-9))
    dist = np.hypot(result.com_state[:, 0] - result.desired_zmp[:, 0],
                    result.com_state[:, 1] - result.desired_zmp[:, 1])
    max_dist = float(np.nanmax(dist)) if np.any(np.isfinite(dist)) else math.nan
    fell = bool(result.fell or nan)
    ended = result.sim_time >= duration_s - 1e-9
    survived = bool(not fell and ended and speed < REST_SPEED_MPS and inside)
    g = GaitState(*result.gait_state[-1].tolist())
    return TrialOutcome(survived, fell, bool(nan), speed, inside, int(round(g.steps_done)), max_dist,
                        float(result.sim_time), wall_time_s, "", tag, int(round(g.recovery_steps)))


_WORKER = threading.local()  # per worker thread: built diagrams and nominal runs


def _cache(name):
    d = getattr(_WORKER, name, None)
    if d is None:
        d = {}
        setattr(_WORKER, name, d)
    return d


def nominal_result(model: str, config: WalkConfig, duration_s: float) -> WalkResult:
    """The undisturbed simreg run of a model (cached per worker): the baseline's schedule, the sweep's phases."""
    key = (model, dump_config(config), float(duration_s))
    cache = _cache("nominal")
    if key not in cache:
        spec = model_spec(model)
        cache[key] = spec.simulate(spec.build(config), duration_s)
    return cache[key]


def nominal_events(result: WalkResult) -> tuple:
    """A run's lift-off and touchdown events as (t, event, foot, x, y) tuples: what a :class:`TrialSpec` carries."""
    return tuple((e["t"], e["event"], e["foot"], e["x"], e["y"]) for e in result.events
                 if e["event"] in ("liftoff", "touchdown"))


def _events_of(rows) -> list[dict]:
    return [{"t": t, "event": event, "foot": foot, "x": x, "y": y} for t, event, foot, x, y in rows]


def trial_diagram(spec: TrialSpec):
    """The built diagram of a trial's (model, controller, config, model errors), cached per worker."""
    duration = spec.run_duration_s()
    key = (spec.model, spec.controller, dump_config(spec.config), spec.mass_scale, spec.com_height_scale, duration)
    cache = _cache("diagrams")
    if key not in cache:
        model = model_spec(spec.model)
        schedule = None
        if spec.controller == "zmp-preview":
            from ..baseline.schedule import FootstepSchedule
            # The undisturbed walk's footsteps: on the nominal plant (a realistic trial's draws are the plant's).
            events = (_events_of(spec.nominal_events) if spec.nominal_events
                      else nominal_result(spec.model, nominal_plant(spec.config), duration).events)
            schedule = FootstepSchedule.from_events(events, spec.config.initial_feet, spec.config.first_swing_foot)
        if len(cache) >= 64:  # model errors make every key new: keep the memory bounded
            cache.clear()
        cache[key] = model.build(spec.config, controller=spec.controller, schedule=schedule, horizon_s=duration,
                                 plant_config=spec.plant_config())
    return cache[key]


def run_trial(spec: TrialSpec) -> TrialOutcome:
    """Runs one trial in this process (the function the executors call).

    An exception inside the simulation is returned as the outcome's
    ``error`` (counted as not survived) so that one bad trial does not
    stop a sweep; a bad spec raises.
    """
    spec.validate()
    t0 = time.perf_counter()
    duration = spec.run_duration_s()
    try:
        walking = trial_diagram(spec)
        result = model_spec(spec.model).simulate(walking, duration, pushes=spec.pushes)
        if result.partial:  # Ctrl-C stopped the run: that is the user's, not an outcome of the trial
            raise KeyboardInterrupt
    except SimregError:
        raise
    except Exception as e:  # noqa: BLE001 -- reported in the outcome, see the docstring
        return TrialOutcome(False, True, False, math.nan, False, 0, math.nan, 0.0, time.perf_counter() - t0,
                            f"{type(e).__name__}: {e}", spec.tag)
    return classify(result, duration, spec.tag, time.perf_counter() - t0)
