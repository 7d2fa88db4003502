"""The handle every model factory returns: a built Diagram, its configuration and its loggers."""

from dataclasses import dataclass

from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Multiplexer, VectorLogSink

from ..config import WalkConfig


@dataclass
class WalkingDiagram:
    """A built walking Diagram and handles to its named systems and loggers.

    ``loggers`` maps a log name to its :class:`LoggedPort` (``FindLog(context)``).  ``com_source``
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


class LoggedPort:
    """One port's rows of a Diagram's shared log: ``FindLog(context)`` as on a ``VectorLogSink``.

    :func:`add_port_loggers` logs every port into one sink (a ``Multiplexer``
    of the ports, one ``VectorLogSink``): one publish event a tick instead of
    one per port (5 us each).  ``sink`` is that shared sink, ``start`` and
    ``size`` this port's rows.
    """

    def __init__(self, sink, start: int, size: int):
        self.sink, self.start, self.size = sink, start, size

    def FindLog(self, context) -> "PortLog":
        return PortLog(self.sink.FindLog(context), self.start, self.size)


class PortLog:
    """A ``VectorLog``'s rows ``start : start + size``: ``num_samples()``, ``sample_times()``, ``data()`` (size, n)."""

    def __init__(self, log, start: int, size: int):
        self._log, self._start, self._size = log, start, size

    def num_samples(self) -> int:
        return self._log.num_samples()

    def sample_times(self):
        return self._log.sample_times()

    def data(self):
        return self._log.data()[self._start:self._start + self._size]


def add_port_loggers(builder: DiagramBuilder, systems: dict, ports, period_s: float) -> dict:
    """Logs each (name, system or system name, port) of ``ports`` every ``period_s``; returns them by log name.

    The system is a system object or a name in ``systems``; the port an
    output port, a port name, or None for the system's only output port.
    All ports share one ``VectorLogSink`` named ``log`` behind a
    ``Multiplexer`` named ``log_ports``; each value of the returned dict is a
    :class:`LoggedPort` (``FindLog(context)`` gives its rows).
    """
    resolved = []
    for log_name, sys_, port in ports:
        system = systems[sys_] if isinstance(sys_, str) else sys_
        if port is None:
            port = system.get_output_port()
        elif isinstance(port, str):
            port = system.GetOutputPort(port)
        resolved.append((log_name, port))
    if not resolved:
        return {}
    mux = builder.AddNamedSystem("log_ports", Multiplexer([p.size() for _, p in resolved]))
    total = sum(p.size() for _, p in resolved)
    sink = builder.AddNamedSystem("log", VectorLogSink(total, period_s))
    builder.Connect(mux.get_output_port(), sink.get_input_port())
    loggers, start = {}, 0
    for i, (log_name, port) in enumerate(resolved):
        builder.Connect(port, mux.get_input_port(i))
        loggers[log_name] = LoggedPort(sink, start, port.size())
        start += port.size()
    return loggers
