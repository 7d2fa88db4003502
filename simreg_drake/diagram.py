"""The walking Diagram of the paper's Fig. 8 on the inverted-pendulum plant."""

from dataclasses import dataclass

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, VectorLogSink, ZeroOrderHold

from .config import WalkConfig
from .foot_planner import FootPlanner
from .foot_trajectory import BoundedFootTrajectory
from .gait_transition import GaitTransition
from .ip_observer import IpObserver
from .low_pass_filter import FootTargetFilter
from .pendulum_plant import InvertedPendulumPlant
from .push import PushForce
from .simulated_regulator import SimulatedRegulator
from .swing_foot import SwingFootTrajectory
from .zmp_saturator import ZmpSaturator

#: Ports logged every control tick by :func:`build_walking_diagram`, as
#: (log name, system name, output port name).
LOGGED_PORTS = (
    ("reference_com", "gait_transition", "reference_com"),
    ("com_state", "plant", "com_state"),
    ("simulated_zmp", "simulated_regulator", "simulated_zmp"),
    ("desired_zmp", "zmp_saturator", "desired_zmp"),
    ("foot_targets", "foot_target_hold", None),
    ("foot_positions", "swing_foot", "foot_positions"),
    ("gait_state", "gait_transition", "gait_state"),
    ("support", "gait_transition", "support"),
    ("desired_com_state", "ip_observer", "desired_com_state"),
)


@dataclass
class WalkingDiagram:
    """A built walking diagram and handles to its named systems and loggers."""

    diagram: Diagram
    config: WalkConfig
    loggers: dict

    def system(self, name: str):
        """The subsystem called ``name`` (see the README's system list)."""
        return self.diagram.GetSubsystemByName(name)

    def initialize(self, context) -> None:
        """Puts the foot-target hold and filters at rest on the initial feet (their default is 0)."""
        c = self.config
        feet = [0.0, c.foot_y_m, 0.0, -c.foot_y_m]
        f = self.system("foot_filter")
        f.set_steady_output(self.diagram.GetMutableSubsystemContext(f, context), feet)
        hold = self.system("foot_target_hold")
        self.diagram.GetMutableSubsystemContext(hold, context).SetDiscreteState(feet)


def add_walking_controller(builder: DiagramBuilder, config: WalkConfig, com_state_port, zmp_input_port,
                           observer_zmp_offset_port=None):
    """Adds the controller blocks of Fig. 8 and wires them to a plant's ports.

    ``com_state_port`` is an output [x, y, xdot, ydot] of the measured COM;
    ``zmp_input_port`` the plant input that realises the desired ZMP (or
    None).  ``observer_zmp_offset_port`` (beyond the paper, the full-body
    model's momentum compensation; None for the paper): an output (2, m)
    added to the desired ZMP that drives the IP observer only, in a Drake
    ``Adder`` named ``observer_zmp``.  Returns a dict of the added systems
    by name.
    """
    config.validate()
    s = {}
    s["simulated_regulator"] = builder.AddNamedSystem("simulated_regulator", SimulatedRegulator(config))
    s["zmp_saturator"] = builder.AddNamedSystem("zmp_saturator", ZmpSaturator(config))
    s["gait_transition"] = builder.AddNamedSystem("gait_transition", GaitTransition(config))
    s["foot_planner"] = builder.AddNamedSystem("foot_planner", FootPlanner(config))
    # The planner's output is sampled like every other controller signal, so
    # the continuous filters see a piecewise-constant input.
    s["foot_target_hold"] = builder.AddNamedSystem(
        "foot_target_hold", ZeroOrderHold(config.control_period_s, 4))
    if config.foot_max_speed_mps > 0.0:
        # Beyond the paper (config ``foot_max_speed_mps``): a bounded trajectory replaces the filter.
        s["foot_filter"] = builder.AddNamedSystem("foot_filter", BoundedFootTrajectory(
            config.control_period_s, config.foot_max_speed_mps, config.foot_max_accel_mps2, 4))
    else:
        s["foot_filter"] = builder.AddNamedSystem("foot_filter", FootTargetFilter(config.filter_tau_s, 4))
    s["swing_foot"] = builder.AddNamedSystem("swing_foot", SwingFootTrajectory(config))
    s["ip_observer"] = builder.AddNamedSystem("ip_observer", IpObserver(config, config.observer_bandwidth_radps))

    reg, sat, gait = s["simulated_regulator"], s["zmp_saturator"], s["gait_transition"]
    plan, hold, filt, swing, obs = (s[n] for n in ("foot_planner", "foot_target_hold", "foot_filter",
                                                   "swing_foot", "ip_observer"))
    for port in (reg.com_state_input, gait.com_state_input, plan.com_state_input, obs.com_state_input):
        builder.Connect(com_state_port, port)
    builder.Connect(gait.reference_com_output, reg.reference_com_input)
    builder.Connect(gait.touchdown_output, reg.touchdown_input)
    builder.Connect(gait.support_output, sat.support_input)
    builder.Connect(reg.simulated_zmp_output, sat.simulated_zmp_input)
    builder.Connect(reg.simulated_zmp_output, plan.simulated_zmp_input)
    for port in (reg.desired_zmp_input, gait.desired_zmp_input, plan.desired_zmp_input):
        builder.Connect(sat.desired_zmp_output, port)
    connect_desired_zmp(builder, s, sat, obs, zmp_input_port, observer_zmp_offset_port)
    builder.Connect(gait.gait_state_output, plan.gait_state_input)
    builder.Connect(gait.gait_state_output, swing.gait_state_input)
    builder.Connect(plan.foot_targets_output, hold.get_input_port())
    builder.Connect(hold.get_output_port(), filt.foot_targets_input)
    for port in (gait.filtered_foot_positions_input, plan.filtered_foot_positions_input,
                 swing.filtered_foot_positions_input):
        builder.Connect(filt.filtered_foot_positions_output, port)
    return s


def connect_desired_zmp(builder: DiagramBuilder, systems: dict, saturator, observer, zmp_input_port,
                        observer_zmp_offset_port=None) -> None:
    """The saturator's desired ZMP into the IP observer and the plant's ZMP input (if not None).

    With ``observer_zmp_offset_port`` the observer sees desired ZMP + offset
    through a Drake ``Adder`` added to ``systems`` as ``observer_zmp``.
    Shared by both controllers.
    """
    if observer_zmp_offset_port is None:
        builder.Connect(saturator.desired_zmp_output, observer.desired_zmp_input)
    else:
        add = systems["observer_zmp"] = builder.AddNamedSystem("observer_zmp", Adder(2, 2))
        builder.Connect(saturator.desired_zmp_output, add.get_input_port(0))
        builder.Connect(observer_zmp_offset_port, add.get_input_port(1))
        builder.Connect(add.get_output_port(), observer.desired_zmp_input)
    if zmp_input_port is not None:
        builder.Connect(saturator.desired_zmp_output, zmp_input_port)


def add_port_loggers(builder: DiagramBuilder, systems: dict, ports, period_s: float) -> dict:
    """A ``VectorLogSink`` named ``log_<name>`` on each (name, system name, port name) of ``ports``.

    A port name of None means the system's only output port.  Returns the
    sinks by log name.
    """
    loggers = {}
    for log_name, sys_name, port_name in ports:
        system = systems[sys_name]
        port = system.get_output_port() if port_name is None else system.GetOutputPort(port_name)
        sink = builder.AddNamedSystem(f"log_{log_name}", VectorLogSink(port.size(), period_s))
        builder.Connect(port, sink.get_input_port())
        loggers[log_name] = sink
    return loggers


def build_walking_diagram(config: WalkConfig, meshcat=None, log_period_s: float | None = None,
                          with_loggers: bool = True, pushes=(), plant_config: WalkConfig | None = None
                          ) -> WalkingDiagram:
    """The paper's controller (Fig. 8) driving the inverted pendulum of section IV.

    Systems are named ``plant``, ``simulated_regulator``, ``zmp_saturator``,
    ``gait_transition``, ``foot_planner``, ``foot_target_hold``,
    ``foot_filter``, ``swing_foot``, ``ip_observer`` and ``push_force``; each port of
    :data:`LOGGED_PORTS` is logged every ``log_period_s`` (default: the
    control period) into ``loggers[name]`` (Drake ``VectorLogSink``), unless
    ``with_loggers`` is False (the diagram pictures leave them out).
    ``meshcat`` is accepted for a common factory signature; the pendulum
    diagram draws nothing.

    ``push_force`` (:class:`~simreg_drake.push.PushForce`) drives the
    plant's ``external_force`` with ``pushes`` (default none; change them
    per context with ``push_force.set_pushes``).  ``plant_config`` (default
    ``config``) gives the plant its own mass and COM height, for model
    errors: the controller keeps ``config``.
    """
    config.validate()
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", InvertedPendulumPlant(
        config if plant_config is None else plant_config.validate()))
    systems = add_walking_controller(builder, config, plant.com_state_output, plant.zmp_input)
    systems["plant"] = plant
    systems["push_force"] = builder.AddNamedSystem("push_force", PushForce(pushes))
    builder.Connect(systems["push_force"].external_force_output, plant.external_force_input)
    period = config.control_period_s if log_period_s is None else log_period_s
    loggers = add_port_loggers(builder, systems, LOGGED_PORTS if with_loggers else (), period)
    diagram = builder.Build()
    diagram.set_name("simreg_walk_pendulum")
    return WalkingDiagram(diagram=diagram, config=config, loggers=loggers)
