"""simreg_drake.sim.diagram: WalkingDiagram and add_port_loggers."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Multiplexer, VectorLogSink

from simreg_drake.config import WalkConfig
from simreg_drake.sim.diagram import WalkingDiagram, add_port_loggers


def _diagram():
    builder = DiagramBuilder()
    a = builder.AddNamedSystem("a", ConstantVectorSource([1.0, 2.0]))
    b = builder.AddNamedSystem("b", ConstantVectorSource([3.0]))
    mux = builder.AddNamedSystem("mux", Multiplexer([2, 1]))
    builder.Connect(a.get_output_port(), mux.get_input_port(0))
    builder.Connect(b.get_output_port(), mux.get_input_port(1))
    loggers = add_port_loggers(builder, {"a": a, "mux": mux}, [
        ("by_name", "a", None), ("by_object", b, None), ("by_port_name", "mux", "y0"),
        ("by_port", "a", a.get_output_port())], 0.01)
    return builder.Build(), loggers


def test_add_port_loggers_names_and_sizes():
    """One shared VectorLogSink 'log' behind a Multiplexer 'log_ports'; each entry its port's rows, by object or name."""
    diagram, loggers = _diagram()
    assert list(loggers) == ["by_name", "by_object", "by_port_name", "by_port"]
    sink = diagram.GetSubsystemByName("log")
    assert isinstance(sink, VectorLogSink) and sink.get_input_port().size() == 8
    assert diagram.GetSubsystemByName("log_ports").num_input_ports() == 4
    assert all(logged.sink is sink for logged in loggers.values())
    assert [(logged.start, logged.size) for logged in loggers.values()] == [(0, 2), (2, 1), (3, 3), (6, 2)]


def test_loggers_sample_their_ports_every_period():
    """Simulated 0.1 s, each log holds its port's value every 0.01 s."""
    diagram, loggers = _diagram()
    sim = Simulator(diagram)
    sim.AdvanceTo(0.1)
    log = loggers["by_port_name"].FindLog(sim.get_context())
    np.testing.assert_allclose(log.sample_times(), np.linspace(0.0, 0.1, 11), atol=1e-12)
    np.testing.assert_array_equal(log.data().T, [[1.0, 2.0, 3.0]] * 11)


def test_walking_diagram_handles_its_systems():
    """WalkingDiagram: system(name), has_system(name); the base initialize leaves a context as it is."""
    diagram, loggers = _diagram()
    walking = WalkingDiagram(diagram=diagram, config=WalkConfig(), loggers=loggers)
    assert walking.system("mux").get_name() == "mux" and walking.com_source == "plant"
    assert walking.has_system("a") and not walking.has_system("plant")
    ctx = diagram.CreateDefaultContext()
    walking.initialize(ctx)
    assert ctx.get_time() == 0.0
