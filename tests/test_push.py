"""Tests of the pushes (issue 5): parsing, the PushForce systems, the impulse they give the pendulum."""

import math
import subprocess
import sys

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import SpatialInertia
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from simreg_drake.config import WalkConfig
from simreg_drake.diagram import build_walking_diagram
from simreg_drake.errors import ConfigError
from simreg_drake.pendulum_plant import InvertedPendulumPlant
from simreg_drake.push import Push, PushForce, PushSpatialForce, parse_push, push_force_at
from simreg_drake.walk import run_walk, simulate_walking, write_events_csv

CFG = WalkConfig().validate()


def test_parse_push_reads_t_fx_fy_duration():
    """"T,FX,FY,DURATION" becomes a Push in s, N, N, s; impulse and direction follow."""
    p = parse_push(" 1.5, 30, -40 ,0.1")
    assert p == Push(1.5, 30.0, -40.0, 0.1)
    assert p.impulse_ns == pytest.approx(5.0)
    assert p.direction_deg == pytest.approx(360.0 - math.degrees(math.atan2(40, 30)))
    q = Push.from_impulse(0.2, 2.0, 90.0, 0.1)
    assert (q.fx_n, q.fy_n) == pytest.approx((0.0, 20.0), abs=1e-12)


@pytest.mark.parametrize("text, words", [
    ("1,2,3", ["--push", "T,FX,FY,DURATION"]),
    ("1,2,3,0.1,5", ["--push", "4 numbers"]),
    ("a,2,3,0.1", ["--push T", "number"]),
    ("1,2,x,0.1", ["--push FY", "number"]),
    ("-1,2,3,0.1", ["--push T", ">= 0"]),
    ("1,2,3,0", ["--push DURATION", "> 0"]),
    ("1,2,3,-0.1", ["--push DURATION", "> 0"]),
    ("1,2,3,100", ["--push DURATION", "at most"]),
    ("1,nan,3,0.1", ["--push FX", "finite"]),
    ("1,1e5,0,0.1", ["--push FX,FY", "at most"]),
])
def test_parse_push_errors_name_the_field(text, words):
    """A malformed or out-of-range --push raises ConfigError naming the field and its range."""
    with pytest.raises(ConfigError) as e:
        parse_push(text)
    for w in words:
        assert w in str(e.value)


def test_push_force_at_sums_active_pushes_half_open():
    """push_force_at sums the pushes with t_s <= t < t_s + duration."""
    pushes = (Push(1.0, 10.0, 0.0, 0.5), Push(1.2, 1.0, 2.0, 0.1))
    assert push_force_at(pushes, 0.999) == (0.0, 0.0)
    assert push_force_at(pushes, 1.0) == (10.0, 0.0)
    assert push_force_at(pushes, 1.25) == (11.0, 2.0)
    assert push_force_at(pushes, 1.3) == (10.0, 0.0)
    assert push_force_at(pushes, 1.5) == (0.0, 0.0)


def test_push_force_ports_and_two_contexts():
    """PushForce: no input, output external_force (2); its value is a function of time and of each
    context's own pushes (set_pushes changes one context, not the other)."""
    sys_ = PushForce((Push(0.5, 3.0, -4.0, 0.2),))
    assert sys_.num_input_ports() == 0
    assert [(sys_.get_output_port(i).get_name(), sys_.get_output_port(i).size())
            for i in range(sys_.num_output_ports())] == [("external_force", 2)]
    a, b = sys_.CreateDefaultContext(), sys_.CreateDefaultContext()
    for t, f in ((0.4, (0, 0)), (0.5, (3, -4)), (0.69, (3, -4)), (0.7, (0, 0))):
        a.SetTime(t)
        assert sys_.external_force_output.Eval(a).tolist() == pytest.approx(f)
    sys_.set_pushes(b, [Push(0.0, 1.0, 1.0, 10.0)])
    a.SetTime(0.6)
    b.SetTime(0.6)
    assert sys_.external_force_output.Eval(a).tolist() == pytest.approx([3, -4])
    assert sys_.external_force_output.Eval(b).tolist() == pytest.approx([1, 1])
    assert sys_.pushes(a) == (Push(0.5, 3.0, -4.0, 0.2),)
    with pytest.raises(ConfigError, match="pushes\\[0\\] DURATION"):
        sys_.set_pushes(b, [Push(0.0, 1.0, 1.0, -1.0)])
    with pytest.raises(ConfigError, match="must be a Push"):
        sys_.set_pushes(b, [(0.0, 1.0, 1.0, 1.0)])


def test_push_spatial_force_accelerates_a_free_body_by_impulse_over_mass():
    """PushSpatialForce's spatial_forces (a std::vector<ExternallyAppliedSpatialForce>) pushes one
    MultibodyPlant body: a free 2 kg body without gravity gains impulse / mass of speed."""
    builder = DiagramBuilder()
    plant = builder.AddSystem(MultibodyPlant(0.0))
    body = plant.AddRigidBody("torso", SpatialInertia.SolidSphereWithMass(2.0, 0.05))
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    push = builder.AddSystem(PushSpatialForce(body.index(), (0.0, 0.0, 0.0), (Push(0.01, 6.0, -8.0, 0.05),)))
    builder.Connect(push.spatial_forces_output, plant.get_applied_spatial_force_input_port())
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    ctx.SetTime(0.02)
    push_ctx = push.GetMyContextFromRoot(ctx)
    forces = push.spatial_forces_output.Eval(push_ctx)
    assert len(forces) == 1 and forces[0].body_index == body.index()
    assert forces[0].F_Bq_W.translational().tolist() == pytest.approx([6.0, -8.0, 0.0])
    assert push.external_force_output.Eval(push_ctx).tolist() == pytest.approx([6.0, -8.0])
    sim = Simulator(diagram)
    ApplySimulatorConfig(SimulatorConfig(integration_scheme="runge_kutta3", use_error_control=False,
                                         max_step_size=1e-3), sim)
    sim.AdvanceTo(0.2)
    v = plant.EvalBodySpatialVelocityInWorld(plant.GetMyContextFromRoot(sim.get_context()), body).translational()
    assert v.tolist() == pytest.approx([6.0 * 0.05 / 2.0, -8.0 * 0.05 / 2.0, 0.0], abs=2e-3)


def _pendulum_with_push(push, zmp):
    builder = DiagramBuilder()
    plant = builder.AddSystem(InvertedPendulumPlant(CFG))
    source = builder.AddSystem(PushForce((push,)))
    z = builder.AddSystem(ConstantVectorSource(zmp))
    builder.Connect(source.external_force_output, plant.external_force_input)
    builder.Connect(z.get_output_port(), plant.zmp_input)
    return builder.Build(), plant


def test_push_gives_the_pendulum_impulse_over_mass():
    """A 10 ms push at the pendulum's COM (ZMP under the COM) changes its velocity by impulse / mass,
    and a 0.1 s push by the exact pendulum response (a / omega) sinh(omega T), within 1e-4 relative."""
    w = CFG.omega
    for duration, force in ((0.01, (200.0, -100.0)), (0.1, (20.0, 30.0))):
        push = Push(0.2, *force, duration)
        diagram, plant = _pendulum_with_push(push, [0.0, 0.0])
        sim = Simulator(diagram)
        # Fixed steps (as simulate_walking's): an error-controlled step would jump over a push.
        ApplySimulatorConfig(SimulatorConfig(integration_scheme="runge_kutta3", use_error_control=False,
                                             max_step_size=1e-4), sim)
        sim.AdvanceTo(push.t_end_s)
        v = plant.com_state_output.Eval(plant.GetMyContextFromRoot(sim.get_context()))[2:4]
        a = np.array(force) / CFG.mass_kg
        exact = a / w * math.sinh(w * duration)
        assert v == pytest.approx(exact, rel=1e-4)
        if duration == 0.01:
            assert v == pytest.approx(np.array(force) * duration / CFG.mass_kg, rel=1e-3)


def test_walking_diagram_push_changes_com_velocity_by_impulse_over_mass():
    """In the walking diagram (fixed-step RK3 of simulate_walking), a 5 ms push mid-step adds
    impulse / mass to the COM velocity of the undisturbed walk, within 2 %."""
    push = Push(0.8, 300.0, 200.0, 0.005)
    walking = build_walking_diagram(CFG)
    base = simulate_walking(walking, push.t_end_s)[0]
    ps = walking.system("push_force")
    pushed = simulate_walking(walking, push.t_end_s,
                              setup=lambda c: ps.set_pushes(ps.GetMyMutableContextFromRoot(c), (push,)))[0]
    dv = pushed.com_state[-1, 2:4] - base.com_state[-1, 2:4]
    assert dv == pytest.approx(np.array([300.0, 200.0]) * 0.005 / CFG.mass_kg, rel=0.02)


def test_push_events_and_csv(tmp_path):
    """run_walk lists each push in events (event push, the COM there, force and duration) and
    events.csv writes them with fx, fy, duration; foot events keep those columns empty."""
    push = Push(0.3, 5.0, 0.0, 0.1)
    r = run_walk(CFG, 0.6, pushes=(push,))
    rows = [e for e in r.events if e["event"] == "push"]
    assert len(rows) == 1 and rows[0]["t"] == 0.3 and rows[0]["fx"] == 5.0 and rows[0]["duration"] == 0.1
    assert r.pushes == (push,) and r.summary()["pushes"] == [[0.3, 5.0, 0.0, 0.1]]
    assert [e["t"] for e in r.events] == sorted(e["t"] for e in r.events)
    write_events_csv(r, tmp_path / "events.csv")
    lines = (tmp_path / "events.csv").read_text().splitlines()
    assert lines[0] == "t,event,foot,x,y,fx,fy,duration"
    push_line = next(line for line in lines if ",push," in line)
    assert push_line.startswith("0.3000,push,,") and push_line.endswith(",5.000000,0.000000,0.100000")
    assert next(line for line in lines if ",liftoff," in line).endswith(",,,")


def _cli(args, cwd):
    return subprocess.run([sys.executable, "-m", "simreg_drake", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300)


def test_cli_walk_with_push_writes_push_row_and_arrow(tmp_path):
    """`walk --push` runs, writes the push in events.csv and draws the figures; a bad --push exits 2
    with the field named and no traceback; --push on the kinematic replay exits 2."""
    ok = _cli(["walk", "--duration", "1.2", "--push", "0.8,-15,0,0.1", "--out", "o"], tmp_path)
    assert ok.returncode == 0, ok.stderr
    assert ",push," in (tmp_path / "o" / "events.csv").read_text()
    assert (tmp_path / "o" / "fig10.png").stat().st_size > 10000
    bad = _cli(["walk", "--push", "1,2,3,-1", "--out", "b"], tmp_path)
    assert bad.returncode == 2 and "--push DURATION" in bad.stderr and "Traceback" not in bad.stderr
    other = _cli(["walk", "--model", "mighty", "--push", "1,2,3,0.1", "--out", "m"], tmp_path)
    assert other.returncode == 2 and "--push: not with --model mighty" in other.stderr
    assert not (tmp_path / "b").exists() and not (tmp_path / "m").exists()
