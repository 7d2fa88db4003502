"""The one list of models and controllers: ``--model`` name -> preset, builder, runner, durations.

Everything that offers a choice of model (the command line, the sweeps, the
Diagram pictures) reads :data:`MODELS`; everything that offers a choice of
controller reads :data:`CONTROLLERS`.
"""

from dataclasses import dataclass
from typing import Callable

from ..config import WalkConfig
from ..errors import ConfigError
from . import mighty_dynamic, mighty_replay, pendulum

CONTROLLERS = ("simreg", "zmp-preview")
"""``simreg``: the simulated regulator (the paper); ``zmp-preview``: the time-slaved baseline."""


@dataclass(frozen=True)
class ModelSpec:
    """What the library knows of a model.

    * ``preset()``: its default :class:`~simreg_drake.config.WalkConfig`;
      ``stride_preset(stride_m)``, when the model has one, its preset for
      that stride (``walk --stride`` starts from it; None: ``preset()``);
      ``validate(config)``: the model's own checks on top of the config's
      (mighty's reach), returning the config;
    * ``build(config, *, controller, schedule, horizon_s, plant_config,
      meshcat, with_loggers)``: its :class:`~simreg_drake.sim.diagram.WalkingDiagram`
      (``schedule`` and ``horizon_s`` for the baseline, ``plant_config`` the
      plant's own configuration for model errors);
    * ``run(config, duration_s, *, meshcat, progress, realtime_rate, pushes,
      controller, walk_command)``: build and simulate, into its result
      (``walk_command``: walk-anywhere's goal, command schedule or source, or None);
    * ``simulate(walking, duration_s, *, setup, pushes)``: run a built diagram
      again from a fresh context (the sweeps' trials);
    * ``default_duration_s``: ``walk``'s default; ``controllers``: the
      controllers it takes; ``takes_pushes``; ``takes_commands`` (walk-anywhere's ``walk_command``); ``draws`` (a Meshcat view and
      ``recording.html``); ``model_errors`` (plant mass / COM height errors);
    * sweeps: ``trial_preset()`` (the trial's configuration),
      ``trial_duration_s``, ``sweep_directions``; ``pushed_mass_kg(config)``
      (delta v = impulse / mass); ``bound_sole(config)``: (toe, heel, left,
      right) reach of the centre of pressure around the foot point (m) for
      the capture bound (:mod:`~simreg_drake.core.capture`): the real sole,
      which may be larger than the one the controller knows.
    """

    name: str
    summary: str
    preset: Callable[[], WalkConfig]
    validate: Callable[[WalkConfig], WalkConfig]
    build: Callable
    run: Callable
    simulate: Callable
    default_duration_s: float
    controllers: tuple = CONTROLLERS
    takes_pushes: bool = True
    takes_commands: bool = True
    draws: bool = False
    model_errors: bool = False
    trial_preset: Callable[[], WalkConfig] | None = None
    trial_duration_s: float = 8.0
    sweep_directions: int = 8
    pushed_mass_kg: Callable[[WalkConfig], float] = lambda c: c.mass_kg
    bound_sole: Callable[[WalkConfig], tuple] = lambda c: (c.sole_toe_m, c.sole_heel_m, c.sole_side_m,
                                                           c.sole_side_m)
    stride_preset: Callable[[float], WalkConfig] | None = None

    def check_controller(self, controller: str) -> str:
        if controller not in self.controllers:
            raise ConfigError(f"--controller: must be one of {self.controllers} for --model {self.name}, "
                              f"got {controller!r}")
        return controller


# ----------------------------------------------------------------------------
# The pendulum


def _pendulum_preset() -> WalkConfig:
    """Section IV's parameters (:class:`~simreg_drake.config.WalkConfig`'s defaults)."""
    return WalkConfig().validate()


def _build_pendulum(config, *, controller="simreg", schedule=None, horizon_s=None, plant_config=None,
                    meshcat=None, with_loggers=True):
    if controller == "simreg":
        return pendulum.build_walking_diagram(config, with_loggers=with_loggers, plant_config=plant_config)
    if schedule is None or horizon_s is None:
        raise ConfigError("controller zmp-preview: needs a footstep schedule and its horizon_s")
    return pendulum.build_zmp_preview_diagram(config, schedule, horizon_s, plant_config=plant_config,
                                              with_loggers=with_loggers)


def _simulate_pendulum(walking, duration_s, *, setup=None, pushes=None):
    from ..sim.run import simulate_walking
    return simulate_walking(walking, duration_s, setup=setup, pushes=pushes)[0]


def _run_pendulum(config, duration_s, *, meshcat=None, progress=None, realtime_rate=None, pushes=(),
                  controller="simreg", walk_command=None, interactive=False):
    return pendulum.run_walk(config, duration_s, progress, pushes=pushes, controller=controller, meshcat=meshcat,
                             realtime_rate=realtime_rate, walk_command=walk_command, interactive=interactive)


# ----------------------------------------------------------------------------
# mighty, replayed and in full dynamics


def _run_replay(config, duration_s, *, meshcat=None, progress=None, realtime_rate=None, pushes=(),
                controller="simreg", walk_command=None, interactive=False):
    return mighty_replay.run_mighty_walk(config, duration_s, meshcat, progress, realtime_rate=realtime_rate,
                                         pushes=pushes, controller=controller, walk_command=walk_command,
                                         interactive=interactive)


def _build_replay(config, *, controller="simreg", schedule=None, horizon_s=None, plant_config=None,
                  meshcat=None, with_loggers=True):
    if controller != "simreg":
        raise ConfigError(f"--controller: {controller} is not available for --model mighty (only simreg)")
    return mighty_replay.build_mighty_replay_diagram(config, meshcat, with_loggers=with_loggers)


def _simulate_replay(walking, duration_s, *, setup=None, pushes=None):
    from ..sim.run import simulate_walking
    return simulate_walking(walking, duration_s, setup=setup, pushes=pushes)[0]


def _build_dynamic(config, *, controller="simreg", schedule=None, horizon_s=None, plant_config=None,
                   meshcat=None, with_loggers=True):
    if plant_config is not None:
        raise ConfigError("--mass-error / --height-error: model errors are not available for --model "
                          "mighty-dynamic (its plant is mighty's URDF)")
    return mighty_dynamic.build_mighty_dynamic_diagram(config, meshcat, controller=controller, schedule=schedule,
                                                       horizon_s=horizon_s, with_loggers=with_loggers)


def _simulate_dynamic(walking, duration_s, *, setup=None, pushes=None):
    return mighty_dynamic.simulate_mighty_dynamic(walking, duration_s, setup=setup, pushes=pushes)


def _run_dynamic(config, duration_s, *, meshcat=None, progress=None, realtime_rate=None, pushes=(),
                 controller="simreg", walk_command=None, interactive=False):
    return mighty_dynamic.run_mighty_dynamic_walk(config, duration_s, meshcat, progress, realtime_rate=realtime_rate,
                                                  pushes=pushes, controller=controller, walk_command=walk_command,
                                                  interactive=interactive)


def _mighty_sole(config: WalkConfig) -> tuple:
    """mighty's real sole (the contact's), larger than the one the full-body controller knows."""
    from ..plants import mighty
    return (mighty.SOLE_TOE_M, mighty.SOLE_HEEL_M, mighty.SOLE_HALF_WIDTH_M, mighty.SOLE_HALF_WIDTH_M)


def _dynamic_trial_config() -> WalkConfig:
    """The full-body walk of four steps with its stop: the sweeps' trial."""
    return mighty_dynamic.mighty_dynamic_walk_config().with_overrides(steps=4)


MODELS: dict[str, ModelSpec] = {
    "pendulum": ModelSpec(
        "pendulum", "the paper's inverted pendulum (section IV)", _pendulum_preset,
        WalkConfig.validate, _build_pendulum, _run_pendulum, _simulate_pendulum, default_duration_s=5.0,
        model_errors=True, trial_preset=_pendulum_preset, trial_duration_s=8.0, sweep_directions=8),
    "mighty": ModelSpec(
        "mighty", "the same walk replayed on the robot mighty by inverse kinematics (writes recording.html)",
        mighty_replay.mighty_walk_config, mighty_replay.validate_mighty_config, _build_replay, _run_replay,
        _simulate_replay, default_duration_s=8.0, controllers=("simreg",), takes_pushes=False, draws=True),
    "mighty-dynamic": ModelSpec(
        "mighty-dynamic", "mighty in Drake's full dynamics with contact, the controller closing its loop on "
        "the plant (writes recording.html with contact forces)", mighty_dynamic.mighty_dynamic_walk_config,
        mighty_replay.validate_mighty_config, _build_dynamic, _run_dynamic, _simulate_dynamic,
        default_duration_s=15.0, draws=True, trial_preset=_dynamic_trial_config, trial_duration_s=6.0,
        sweep_directions=4, bound_sole=_mighty_sole, stride_preset=mighty_dynamic.mighty_dynamic_walk_config),
}
"""Every model, by ``--model`` name."""

SWEEP_MODELS = tuple(name for name, spec in MODELS.items() if spec.trial_preset is not None)
"""The models the push sweeps and the Monte Carlo run (those that take pushes in dynamics)."""


def model_spec(name: str) -> ModelSpec:
    """The :class:`ModelSpec` of ``name`` (ConfigError naming the accepted ones)."""
    try:
        return MODELS[name]
    except KeyError:
        from ..config import did_you_mean
        raise ConfigError(f"--model: must be one of {tuple(MODELS)}, got {name!r}{did_you_mean(name, MODELS)}") \
            from None


def picture_diagrams() -> dict:
    """Name -> built Diagram of every model in its default configuration, without loggers (``diagrams/``)."""
    return {name: spec.build(spec.preset(), with_loggers=False).diagram for name, spec in MODELS.items()}
