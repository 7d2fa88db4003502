"""The time-slaved baseline controller (``--controller zmp-preview``) wired like the simulated regulator.

:func:`add_zmp_preview_controller` is the counterpart of
:func:`simreg_drake.diagram.add_walking_controller`: the same inputs (a
measured COM state, a plant's ZMP input) and the same downstream blocks
(the project's ZmpSaturator and IP observer), so a plant that takes the
simulated regulator takes the baseline too.  :func:`controller_outputs`
gives either controller's ports by role, for plants (the full body) that
wire an IK to them.
"""

from dataclasses import dataclass

from pydrake.systems.framework import DiagramBuilder

from .config import WalkConfig
from .diagram import WalkingDiagram, add_port_loggers, connect_desired_zmp
from .footstep_schedule import FootstepSchedule, ScheduledGait
from .ip_observer import IpObserver
from .pendulum_plant import InvertedPendulumPlant
from .push import PushForce
from .zmp_preview import DEFAULT_COMDD_WEIGHT, DEFAULT_ZMP_WEIGHT, ZmpPreviewController
from .zmp_saturator import ZmpSaturator

#: The logs of :data:`simreg_drake.diagram.LOGGED_PORTS` (same names, same sizes) from the baseline's
#: blocks: ``reference_com`` is the plan's nominal COM and ``simulated_zmp`` the unbounded ZMP command.
ZMP_PREVIEW_LOGGED_PORTS = (
    ("reference_com", "zmp_preview", "nominal_com"),
    ("com_state", "plant", "com_state"),
    ("simulated_zmp", "zmp_preview", "zmp_command"),
    ("desired_zmp", "zmp_saturator", "desired_zmp"),
    ("foot_targets", "scheduled_gait", "foot_targets"),
    ("foot_positions", "scheduled_gait", "foot_positions"),
    ("gait_state", "scheduled_gait", "gait_state"),
    ("support", "scheduled_gait", "support"),
    ("desired_com_state", "ip_observer", "desired_com_state"),
)


def add_zmp_preview_controller(builder: DiagramBuilder, config: WalkConfig, schedule: FootstepSchedule,
                               horizon_s: float, com_state_port, zmp_input_port, observer_zmp_offset_port=None,
                               zmp_weight: float = DEFAULT_ZMP_WEIGHT,
                               comdd_weight: float = DEFAULT_COMDD_WEIGHT) -> dict:
    """Adds the baseline's blocks and wires them to a plant's ports (as ``add_walking_controller`` does).

    Systems: ``scheduled_gait`` (:class:`~simreg_drake.footstep_schedule.ScheduledGait`),
    ``zmp_preview`` (:class:`~simreg_drake.zmp_preview.ZmpPreviewController`,
    planned over ``horizon_s`` s), ``zmp_saturator`` (the command moved into
    the scheduled support) and ``ip_observer`` (driven by the desired ZMP,
    plus ``observer_zmp_offset_port`` through an Adder ``observer_zmp`` if
    given).  Returns them by name.
    """
    config.validate()
    s = {}
    gait = s["scheduled_gait"] = builder.AddNamedSystem("scheduled_gait", ScheduledGait(config, schedule))
    preview = s["zmp_preview"] = builder.AddNamedSystem("zmp_preview", ZmpPreviewController(
        config, schedule, horizon_s, zmp_weight, comdd_weight))
    sat = s["zmp_saturator"] = builder.AddNamedSystem("zmp_saturator", ZmpSaturator(config))
    obs = s["ip_observer"] = builder.AddNamedSystem("ip_observer", IpObserver(config, config.observer_bandwidth_radps))
    builder.Connect(com_state_port, preview.com_state_input)
    builder.Connect(com_state_port, obs.com_state_input)
    builder.Connect(preview.zmp_command_output, sat.simulated_zmp_input)
    builder.Connect(gait.support_output, sat.support_input)
    connect_desired_zmp(builder, s, sat, obs, zmp_input_port, observer_zmp_offset_port)
    return s


def controller_outputs(systems: dict) -> dict:
    """Either controller's output ports by role: ``desired_com`` (3, m, for the IK), ``foot_positions``
    (6, m), ``support`` (6), ``gait_state``, ``desired_zmp`` (2, m)."""
    if "scheduled_gait" in systems:
        gait = feet = systems["scheduled_gait"]
    else:
        gait, feet = systems["gait_transition"], systems["swing_foot"]
    return {"desired_com": systems["ip_observer"].desired_com_output,
            "foot_positions": feet.foot_positions_output,
            "support": gait.support_output,
            "gait_state": gait.gait_state_output,
            "desired_zmp": systems["zmp_saturator"].desired_zmp_output}


@dataclass
class ZmpPreviewDiagram(WalkingDiagram):
    """A built baseline walking diagram (:func:`build_zmp_preview_diagram`)."""

    def initialize(self, context) -> None:
        """Nothing to set: the schedule starts at rest on the initial feet (the default state)."""


def build_zmp_preview_diagram(config: WalkConfig, schedule: FootstepSchedule, horizon_s: float, *,
                              pushes=(), plant_config: WalkConfig | None = None,
                              log_period_s: float | None = None, with_loggers: bool = True,
                              zmp_weight: float = DEFAULT_ZMP_WEIGHT,
                              comdd_weight: float = DEFAULT_COMDD_WEIGHT) -> ZmpPreviewDiagram:
    """The baseline driving the inverted pendulum: ``plant``, ``push_force`` and the blocks of
    :func:`add_zmp_preview_controller`, logged as :data:`ZMP_PREVIEW_LOGGED_PORTS` (the names of
    the simulated regulator's logs, so :func:`simreg_drake.walk.simulate_walking` runs it)."""
    config.validate()
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", InvertedPendulumPlant(
        config if plant_config is None else plant_config.validate()))
    systems = add_zmp_preview_controller(builder, config, schedule, horizon_s, plant.com_state_output,
                                         plant.zmp_input, zmp_weight=zmp_weight, comdd_weight=comdd_weight)
    systems["plant"] = plant
    systems["push_force"] = builder.AddNamedSystem("push_force", PushForce(pushes))
    builder.Connect(systems["push_force"].external_force_output, plant.external_force_input)
    period = config.control_period_s if log_period_s is None else log_period_s
    loggers = add_port_loggers(builder, systems, ZMP_PREVIEW_LOGGED_PORTS if with_loggers else (), period)
    diagram = builder.Build()
    diagram.set_name("zmp_preview_walk_pendulum")
    return ZmpPreviewDiagram(diagram=diagram, config=config, loggers=loggers)
