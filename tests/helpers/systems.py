"""Helpers for the unit tests of Drake systems: ports, feedthrough, fixed inputs, one update, two contexts."""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, PortDataType
from pydrake.systems.primitives import ConstantVectorSource, TrajectorySource, VectorLogSink
from pydrake.trajectories import PiecewisePolynomial


def ports(system):
    """([(input name, size)], [(output name, size)]) of a system, in port order."""
    ins = [(system.get_input_port(i).get_name(), system.get_input_port(i).size())
           for i in range(system.num_input_ports())]
    outs = [(system.get_output_port(i).get_name(), system.get_output_port(i).size())
            for i in range(system.num_output_ports())]
    return ins, outs


def feedthrough(system):
    """{(input name, output name): HasDirectFeedthrough} for every pair of ports."""
    return {(system.get_input_port(i).get_name(), system.get_output_port(o).get_name()):
            system.HasDirectFeedthrough(i, o)
            for i in range(system.num_input_ports()) for o in range(system.num_output_ports())}


def fix(system, context, **values):
    """FixValue on each named vector input port of ``system`` in ``context``."""
    for name, v in values.items():
        system.GetInputPort(name).FixValue(context, np.atleast_1d(np.asarray(v, dtype=float)))


def discrete_groups(context):
    """Copies of every discrete state group of a context."""
    d = context.get_discrete_state()
    return [d.get_vector(i).CopyToVector() for i in range(d.num_groups())]


def state_snapshot(context):
    """The context's continuous state and every discrete group, concatenated (a copy)."""
    parts = [context.get_continuous_state_vector().CopyToVector()] + discrete_groups(context)
    return np.concatenate(parts) if parts else np.zeros(0)


def update_once(system, context):
    """Applies one periodic discrete update to ``context``; returns the new first discrete group."""
    new = system.EvalUniquePeriodicDiscreteUpdate(context)
    for i in range(new.num_groups()):
        context.SetDiscreteState(i, new.get_vector(i).CopyToVector())
    return new.get_vector(0).CopyToVector()


def vector_outputs(system, context):
    """{name: copy of the value} of every vector output port of ``system`` in ``context``."""
    out = {}
    for i in range(system.num_output_ports()):
        port = system.get_output_port(i)
        if port.get_data_type() == PortDataType.kVectorValued:
            out[port.get_name()] = np.array(port.Eval(context), dtype=float, copy=True)
    return out


def assert_outputs_equal(a, b, atol=0.0):
    assert a.keys() == b.keys()
    for name in a:
        np.testing.assert_allclose(a[name], b[name], rtol=0.0, atol=atol, err_msg=name)


def check_pure_and_side_by_side(system, make_a, make_b, t_end, steps=10):
    """Two contexts of one system, advanced alternately, end where each ends alone; Eval changes nothing.

    ``make_a`` / ``make_b`` return fresh contexts of ``system`` (inputs fixed, states set) that
    lead to different outputs.  Checks that (1) evaluating every output twice gives the same
    values and leaves the state as it was, (2) evaluating the periodic update does not apply it,
    (3) advancing ``a`` and ``b`` tick by tick, each evaluated between the other's steps, ends
    with exactly the outputs of each run alone, and (4) the two runs differ (so the check means
    something).  Returns the final outputs (a, b).
    """
    ctx = make_a()
    before = state_snapshot(ctx)
    first = vector_outputs(system, ctx)
    assert_outputs_equal(first, vector_outputs(system, ctx))
    np.testing.assert_array_equal(state_snapshot(ctx), before)
    if ctx.num_discrete_state_groups():
        system.EvalUniquePeriodicDiscreteUpdate(ctx)
        np.testing.assert_array_equal(state_snapshot(ctx), before)

    times = [t_end * k / steps for k in range(1, steps + 1)]
    solo = []
    for make in (make_a, make_b):  # the same stops as below (an error-controlled integrator's steps follow them)
        c = make()
        sim = Simulator(system, c)
        for t in times:
            sim.AdvanceTo(t)
        solo.append(vector_outputs(system, c))
    a, b = make_a(), make_b()
    sim_a, sim_b = Simulator(system, a), Simulator(system, b)
    for t in times:
        sim_a.AdvanceTo(t)
        vector_outputs(system, b)
        sim_b.AdvanceTo(t)
        vector_outputs(system, a)
    out_a, out_b = vector_outputs(system, a), vector_outputs(system, b)
    assert_outputs_equal(out_a, solo[0])
    assert_outputs_equal(out_b, solo[1])
    assert any(not np.array_equal(out_a[n], out_b[n]) for n in out_a), "the two contexts should differ"
    return out_a, out_b


def simulate_open_loop(system, inputs: dict, t_end: float, period: float = 1e-3):
    """Simulates ``system`` alone with each named input from a source, logging every vector output.

    ``inputs`` maps an input name to a constant (vector) or to ``(times, values)`` (values (n, size),
    played back as a first-order hold).  Returns {output name: (sample times (m,), data (m, size))}.
    """
    builder = DiagramBuilder()
    sys_ = builder.AddSystem(system)
    for name, value in inputs.items():
        port = sys_.GetInputPort(name)
        if type(value) is tuple:  # (times, values); a named tuple (a Support) is a constant
            times, values = value
            traj = PiecewisePolynomial.FirstOrderHold(np.asarray(times, float), np.asarray(values, float).T)
            source = builder.AddSystem(TrajectorySource(traj))
        else:
            source = builder.AddSystem(ConstantVectorSource(np.atleast_1d(np.asarray(value, float))))
        builder.Connect(source.get_output_port(), port)
    sinks = {}
    for i in range(sys_.num_output_ports()):
        port = sys_.get_output_port(i)
        if port.get_data_type() == PortDataType.kVectorValued:
            sink = builder.AddSystem(VectorLogSink(port.size(), period))
            builder.Connect(port, sink.get_input_port())
            sinks[port.get_name()] = sink
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.AdvanceTo(t_end)
    ctx = simulator.get_context()
    out = {}
    for name, sink in sinks.items():
        log = sink.FindLog(ctx)
        out[name] = (log.sample_times().copy(), log.data().T.copy())
    return out
