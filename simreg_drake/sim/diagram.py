"""The handle every model factory returns: a built Diagram, its configuration and its loggers."""

from dataclasses import dataclass

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import VectorLogSink

from ..config import WalkConfig


@dataclass
class WalkingDiagram:
    """A built walking Diagram and handles to its named systems and loggers.

    ``loggers`` maps a log name to a Drake ``VectorLogSink``.  ``com_source``
    names the system whose ``com_state_output`` the fall test reads.
    Subclasses (the model factories') override :meth:`initialize`.
    """

    diagram: Diagram
    config: WalkConfig
    loggers: dict
    com_source: str = "plant"

    def system(self, name: str):
        """The subsystem called ``name``."""
        return self.diagram.GetSubsystemByName(name)

    def has_system(self, name: str) -> bool:
        return self.diagram.HasSubsystemNamed(name)

    def initialize(self, context) -> None:
        """Sets what a fresh default context needs before the first tick (nothing here)."""


def add_port_loggers(builder: DiagramBuilder, systems: dict, ports, period_s: float) -> dict:
    """A ``VectorLogSink`` named ``log_<name>`` on each (name, system or system name, port) of ``ports``.

    The system is a system object or a name in ``systems``; the port an
    output port, a port name, or None for the system's only output port.
    Returns the sinks by log name.
    """
    loggers = {}
    for log_name, sys_, port in ports:
        system = systems[sys_] if isinstance(sys_, str) else sys_
        if port is None:
            port = system.get_output_port()
        elif isinstance(port, str):
            port = system.GetOutputPort(port)
        sink = builder.AddNamedSystem(f"log_{log_name}", VectorLogSink(port.size(), period_s))
        builder.Connect(port, sink.get_input_port())
        loggers[log_name] = sink
    return loggers
