"""The speed work: the held pushes, the shared log, the sensors, the sweeps' scheduling and the bench's JSON."""

import json
import math
import random
import threading
import time
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Integrator

from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import GAIT_STATE_SIZE
from simreg_drake.core.push import Push
from simreg_drake.experiments import bench, push_sweep as sweep_module
from simreg_drake.experiments.executors import InlineExecutor
from simreg_drake.experiments.trials import TrialOutcome, TrialSpec, nominal_events
from simreg_drake.plants.push import PushForce


def _rk3(simulator, step=0.001):
    ApplySimulatorConfig(SimulatorConfig(integration_scheme="runge_kutta3", use_error_control=False,
                                         max_step_size=step), simulator)


def test_held_push_gives_its_exact_impulse():
    """A push starting on a tick, integrated by RK3 steps of one tick: its impulse exactly, nothing before it."""
    builder = DiagramBuilder()
    push = builder.AddSystem(PushForce(period_s=0.001))
    integral = builder.AddSystem(Integrator(2))
    builder.Connect(push.external_force_output, integral.get_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    _rk3(simulator)
    context = simulator.get_mutable_context()
    push.set_pushes(push.GetMyMutableContextFromRoot(context), (Push(0.5, 3.0, -2.0, 0.1),))
    simulator.Initialize()
    ic = integral.GetMyContextFromRoot(context)
    simulator.AdvanceTo(0.5)
    np.testing.assert_array_equal(integral.get_output_port().Eval(ic), [0.0, 0.0])
    simulator.AdvanceTo(1.0)
    np.testing.assert_allclose(integral.get_output_port().Eval(ic), [0.3, -0.2], rtol=1e-12)


def test_shared_log_rows_are_the_ports():
    """The walk's loggers (rows of one sink) hold what a logger of the port itself holds."""
    from simreg_drake.models.pendulum import build_walking_diagram
    walking = build_walking_diagram(WalkConfig().validate())
    assert walking.has_system("log") and not walking.has_system("log_gait_state")
    simulator = Simulator(walking.diagram)
    _rk3(simulator)
    context = simulator.get_mutable_context()
    walking.initialize(context)
    simulator.AdvanceTo(0.6)
    gait = walking.loggers["gait_state"].FindLog(context)
    com = walking.loggers["com_state"].FindLog(context)
    assert gait.data().shape == (GAIT_STATE_SIZE, gait.num_samples()) and com.data().shape == (4, com.num_samples())
    np.testing.assert_array_equal(gait.sample_times(), com.sample_times())
    # The last sample is the state at 0.6 s.
    g = walking.system("gait_transition")
    np.testing.assert_array_equal(gait.data()[:, -1], g.gait_state_output.Eval(g.GetMyContextFromRoot(context)))


@pytest.mark.slow
def test_full_body_sensors_match_drake():
    """ComEstimator and ContactZmpSensor (one Python call each) against Drake's own calls, mid-walk."""
    from simreg_drake.models.mighty_dynamic import build_mighty_dynamic_diagram, mighty_dynamic_walk_config
    from simreg_drake.plants.contact_zmp import center_of_pressure
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        walking = build_mighty_dynamic_diagram(mighty_dynamic_walk_config(), with_loggers=False)
    simulator = Simulator(walking.diagram)
    _rk3(simulator)
    context = simulator.get_mutable_context()
    walking.initialize(context)
    simulator.AdvanceTo(0.4)
    plant, pc = walking.plant, walking.plant.GetMyContextFromRoot(context)
    est = walking.system("com_estimator")
    ec = est.GetMyContextFromRoot(context)
    p, v = plant.CalcCenterOfMassPositionInWorld(pc), plant.CalcCenterOfMassTranslationalVelocityInWorld(pc)
    np.testing.assert_allclose(est.com_state_output.Eval(ec), [p[0], p[1], v[0], v[1]], atol=1e-14)
    np.testing.assert_allclose(est.com_position_output.Eval(ec), p, atol=1e-14)
    soles = [plant.GetFrameByName(n).CalcPoseInWorld(pc).translation() for n in ("left_sole", "right_sole")]
    np.testing.assert_allclose(est.sole_positions_output.Eval(ec), np.concatenate(soles), atol=1e-14)
    sensor = walking.system("contact_zmp")
    sc = sensor.GetMyContextFromRoot(context)
    points, forces, feet = sensor.contact_forces(sensor.contact_results_input.Eval(sc))
    zmp, total = center_of_pressure(points, forces)
    assert total > 40.0
    np.testing.assert_allclose(sensor.measured_zmp_output.Eval(sc), zmp, atol=1e-15)
    loads = [forces[feet == k, 2].sum() for k in (0, 1)]
    np.testing.assert_allclose(sensor.foot_normal_forces_output.Eval(sc), loads, atol=1e-12)
    np.testing.assert_array_equal(sensor.foot_contact_output.Eval(sc), [float(f > 2.0) for f in loads])


class _Shuffled(ThreadPoolExecutor):
    """Trials finishing in a random order."""

    def submit(self, fn, *args, **kwargs):
        def late():
            time.sleep(random.random() * 0.01)
            return fn(*args, **kwargs)
        return super().submit(late)


def test_sweep_cells_bisect_on_their_own(monkeypatch):
    """Each cell's bisection is the rounds' one: the same frontier and trial counts in any finishing order."""
    threshold = {0.0: 1.23, 180.0: 0.41}
    lock = threading.Lock()
    seen = []

    def fake_trial(spec):
        with lock:
            seen.append(spec)
        if not spec.pushes:
            return TrialOutcome(True, False, False, 0.0, True, 6, 0.0, 3.0, 0.0)
        p = spec.pushes[0]
        ok = p.impulse_ns <= threshold[p.direction_deg]
        return TrialOutcome(ok, not ok, False, 0.0, ok, 6, 0.0, 3.0, 0.0)

    monkeypatch.setattr(sweep_module, "run_trial", fake_trial)
    rows = {}
    for name, executor in (("inline", InlineExecutor()), ("shuffled", _Shuffled(4))):
        stats = {}
        rows[name] = sweep_module.push_sweep("pendulum", ["simreg", "zmp-preview"], executor, directions=2,
                                             phases=["mid"], max_impulse_ns=2.0, tolerance_ns=0.1, duration_s=5.0,
                                             progress=None, stats=stats)
        assert stats["trials"] == sum(r["trials"] for r in rows[name]) + 1  # + the baseline's undisturbed walk
    assert rows["inline"] == rows["shuffled"]
    for r in rows["inline"]:
        t = threshold[r["direction_deg"]]
        assert r["max_impulse_ns"] <= t < r["max_impulse_ns"] + 0.1 and r["trials"] == 6
    # Every trial carries the undisturbed simreg walk's events (the baseline's schedule).
    assert seen and all(s.nominal_events and s.nominal_events[0][1] == "liftoff" for s in seen)


def test_trial_diagram_uses_the_shipped_schedule(monkeypatch):
    """A worker given the nominal events builds the baseline without running the nominal walk itself."""
    from simreg_drake.experiments import trials
    from simreg_drake.models.registry import model_spec
    config = WalkConfig().validate()
    spec = model_spec("pendulum")
    nominal = spec.simulate(spec.build(config), 3.0)

    def refuse(*args, **kwargs):
        raise AssertionError("the nominal walk ran again")

    monkeypatch.setattr(trials, "nominal_result", refuse)
    t = TrialSpec("pendulum", "zmp-preview", config, (), duration_s=3.0, nominal_events=nominal_events(nominal))
    assert trials.trial_diagram(t).diagram.HasSubsystemNamed("zmp_preview")


def test_bench_json_document(tmp_path):
    """bench_json: the commit, the machine (CPUs, load, versions) and each figure's values and statistics."""
    rows = [bench.BenchRow("walk 10 s", [1.0, 3.0, 2.0], "s"), bench.BenchRow("tick", [1e-4, 2e-4], "us", 1e6,
                                                                                 "<= 150 us")]
    doc = bench.bench_json(rows, 3, bench._machine(), bench._machine())
    path = tmp_path / "bench.json"
    path.write_text(json.dumps(doc))
    back = json.loads(path.read_text())
    assert back["repeats"] == 3 and set(back["commit"]) == {"revision", "dirty"}
    m = back["machine"]
    assert m["cpus"] >= 1 and m["python"] and m["drake"] and len(m["loadavg_before"]) == 3
    walk, tick = back["figures"]
    assert (walk["median"], walk["min"], walk["max"], walk["unit"]) == (2.0, 1.0, 3.0, "s")
    assert tick["values"] == pytest.approx([100.0, 200.0]) and tick["target"] == "<= 150 us"
    assert not math.isnan(tick["median"])
