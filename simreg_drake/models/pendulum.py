"""The paper's simulation (section IV): the controller of Fig. 8 driving the inverted pendulum.

:func:`build_walking_diagram` builds it for the simulated regulator,
:func:`build_zmp_preview_diagram` for the time-slaved baseline;
:func:`run_walk` builds and runs either.
"""

from dataclasses import dataclass

from pydrake.systems.framework import DiagramBuilder

from ..baseline.controller import ZMP_PREVIEW_LOGGED_PORTS, add_zmp_preview_controller
from ..baseline.schedule import FootstepSchedule
from ..baseline.zmp_preview import DEFAULT_COMDD_WEIGHT, DEFAULT_ZMP_WEIGHT
from ..config import WalkConfig
from ..errors import ConfigError
from ..plants.pendulum import InvertedPendulumPlant
from ..plants.push import PushForce
from ..sim.diagram import WalkingDiagram, add_port_loggers
from ..sim.results import WalkResult
from ..sim.run import check_duration, simulate_walking
from .controller import (add_goal_marker, add_live_panel, add_panel_pushes, add_walking_controller, command_source,
                         commanded_config, connect_walk_command, goal_of, initialize_feet, logged_ports)

CONTROLLERS = ("simreg", "zmp-preview")
"""``simreg``: the simulated regulator (the paper); ``zmp-preview``: the time-slaved baseline."""


@dataclass
class PendulumWalkingDiagram(WalkingDiagram):
    """The pendulum walk (:func:`build_walking_diagram`)."""

    def initialize(self, context) -> None:
        """Puts the foot-target hold and filters at rest on the initial feet (their default is 0)."""
        initialize_feet(self, context)


@dataclass
class ZmpPreviewDiagram(WalkingDiagram):
    """The baseline's pendulum walk (:func:`build_zmp_preview_diagram`)."""

    def initialize(self, context) -> None:
        """Nothing to set: the schedule starts at rest on the initial feet (the default state)."""


def _add_pendulum(builder: DiagramBuilder, config: WalkConfig, plant_config: WalkConfig | None):
    p = config if plant_config is None else plant_config.validate()
    plant = builder.AddNamedSystem("plant", InvertedPendulumPlant(
        gravity_mps2=p.gravity_mps2, com_height_m=p.com_height_m, mass_kg=p.mass_kg,
        initial_com_m=p.initial_com_m, optional_external_force=False))
    push = builder.AddNamedSystem("push_force", PushForce(period_s=config.control_period_s))
    builder.Connect(push.external_force_output, plant.external_force_input)
    return plant, push


def build_walking_diagram(config: WalkConfig, meshcat=None, log_period_s: float | None = None,
                          with_loggers: bool = True, plant_config: WalkConfig | None = None,
                          walk_command=None, interactive: bool = False) -> PendulumWalkingDiagram:
    """The paper's controller (Fig. 8) driving the inverted pendulum of section IV.

    Systems are named ``plant``, ``simulated_regulator``, ``zmp_saturator``,
    ``gait_transition``, ``foot_planner``, ``foot_target_hold``,
    ``foot_filter``, ``swing_foot``, ``ip_observer`` and ``push_force``; each port of
    :data:`~simreg_drake.models.controller.LOGGED_PORTS` is logged every
    ``log_period_s`` (default: the control period) into ``loggers[name]``
    (:class:`~simreg_drake.sim.diagram.LoggedPort`, rows of one shared Drake
    ``VectorLogSink``), unless ``with_loggers`` is False (the
    diagram pictures leave them out).  ``meshcat`` is accepted for a common
    factory signature; the pendulum diagram draws nothing.

    ``push_force`` (:class:`~simreg_drake.plants.push.PushForce`) drives the
    plant's ``external_force``; set the pushes per context
    (``simulate_walking(..., pushes=...)``).  ``plant_config`` (default
    ``config``) gives the plant its own mass and COM height, for model
    errors: the controller keeps ``config``.

    Walk-anywhere: ``walk_command`` (a goal or velocity
    :class:`~simreg_drake.core.command.WalkCommand`, a ``--command``
    schedule, or a source system; :func:`~simreg_drake.models.controller.command_source`)
    drives the commanded controller; with ``walk_anywhere.enabled`` and no
    ``walk_command`` the Diagram has an input port ``walk_command`` (8).
    ``interactive`` (needs ``meshcat``): the live panel
    (:func:`~simreg_drake.models.controller.add_live_panel`) is the source.
    With a ``meshcat`` the walk's markers are drawn
    (:class:`~simreg_drake.viz.markers.WalkMarkers`, ``markers``).
    """
    config = commanded_config(config.validate(), walk_command, interactive)
    builder = DiagramBuilder()
    plant, push = _add_pendulum(builder, config, plant_config)
    systems = add_walking_controller(builder, config, plant.com_state_output, plant.zmp_input)
    systems.update(plant=plant, push_force=push)
    if interactive:
        add_live_panel(builder, systems, meshcat, push)
    else:
        connect_walk_command(builder, systems, command_source(walk_command))
    if meshcat is not None:
        from ..viz.markers import WalkMarkers, connect_walk_markers
        markers = systems["markers"] = builder.AddNamedSystem("markers", WalkMarkers(
            meshcat, config.sole, config.com_height_m))
        connect_walk_markers(builder, markers, systems)
        add_goal_marker(builder, markers, walk_command)
    period = config.control_period_s if log_period_s is None else log_period_s
    loggers = add_port_loggers(builder, systems, logged_ports(config) if with_loggers else (), period)
    diagram = builder.Build()
    diagram.set_name("simreg_walk_pendulum")
    return PendulumWalkingDiagram(diagram=diagram, config=config, loggers=loggers)


def build_zmp_preview_diagram(config: WalkConfig, schedule: FootstepSchedule, horizon_s: float, *,
                              plant_config: WalkConfig | None = None, log_period_s: float | None = None,
                              with_loggers: bool = True, zmp_weight: float = DEFAULT_ZMP_WEIGHT,
                              comdd_weight: float = DEFAULT_COMDD_WEIGHT) -> ZmpPreviewDiagram:
    """The baseline driving the inverted pendulum: ``plant``, ``push_force`` and the blocks of
    :func:`~simreg_drake.baseline.controller.add_zmp_preview_controller`, logged as
    :data:`~simreg_drake.baseline.controller.ZMP_PREVIEW_LOGGED_PORTS` (the names of the simulated
    regulator's logs, so :func:`~simreg_drake.sim.run.simulate_walking` runs it)."""
    config.validate()
    builder = DiagramBuilder()
    plant, push = _add_pendulum(builder, config, plant_config)
    systems = add_zmp_preview_controller(builder, config, schedule, horizon_s, plant.com_state_output,
                                         plant.zmp_input, zmp_weight=zmp_weight, comdd_weight=comdd_weight)
    systems.update(plant=plant, push_force=push)
    period = config.control_period_s if log_period_s is None else log_period_s
    loggers = add_port_loggers(builder, systems, ZMP_PREVIEW_LOGGED_PORTS if with_loggers else (), period)
    diagram = builder.Build()
    diagram.set_name("zmp_preview_walk_pendulum")
    return ZmpPreviewDiagram(diagram=diagram, config=config, loggers=loggers)


def nominal_schedule(config: WalkConfig, duration_s: float) -> FootstepSchedule:
    """The footsteps and step times of the undisturbed simreg walk of ``config`` over ``duration_s``."""
    nominal = simulate_walking(build_walking_diagram(config), duration_s)[0]
    return FootstepSchedule.from_events(nominal.events, config.initial_feet, config.first_swing_foot)


def run_walk(config: WalkConfig, duration_s: float, progress=None, pushes=(), controller: str = "simreg",
             meshcat=None, realtime_rate: float | None = None, walk_command=None,
             interactive: bool = False) -> WalkResult:
    """Simulates the pendulum walk for ``duration_s`` seconds and returns its logs.

    ``pushes`` (:class:`~simreg_drake.core.push.Push` es) push the
    pendulum's mass; they are listed in ``events`` (event ``push``).
    ``controller``: ``simreg`` (the paper, default) or ``zmp-preview``, the
    time-slaved baseline on the footsteps and step times of the undisturbed
    simreg walk of the same configuration and duration.  ``meshcat`` and
    ``realtime_rate`` are accepted for a common runner signature (the
    pendulum draws nothing).

    ``progress(t_sim)`` is called about every 0.1 s of simulated time.  The
    run ends early (``fell``) when a state is not finite or the COM is more
    than :data:`~simreg_drake.sim.run.FALL_DISTANCE_M` from the desired
    ZMP.  See :func:`~simreg_drake.sim.run.simulate_walking`.
    """
    config.validate()
    check_duration(duration_s)
    if (walk_command is not None or interactive) and controller != "simreg":
        raise ConfigError(f"walk_command: only the simreg controller walks on command, not {controller!r}")
    if controller == "simreg":
        walking = build_walking_diagram(config, meshcat if interactive else None, walk_command=walk_command,
                                        interactive=interactive)
    elif controller == "zmp-preview":
        walking = build_zmp_preview_diagram(config, nominal_schedule(config, duration_s), duration_s)
    else:
        raise ConfigError(f"controller: must be one of {CONTROLLERS}, got {controller!r}")
    result, context, _ = simulate_walking(walking, duration_s, progress, realtime_rate, pushes=pushes)
    result.controller = controller
    if interactive:
        add_panel_pushes(walking, context, result)
    result.goal = goal_of(walk_command)
    return result
