"""simreg_drake.plants.push: PushForce (the pendulum) and PushSpatialForce (a MultibodyPlant body)."""

import math

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import BodyIndex, SpatialInertia
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from simreg_drake.config import WalkConfig
from simreg_drake.core.push import Push
from simreg_drake.errors import ConfigError
from simreg_drake.plants.pendulum import InvertedPendulumPlant
from simreg_drake.plants.push import PushForce, PushSpatialForce
from tests.helpers.systems import feedthrough, ports, simulate_open_loop, update_once

CFG = WalkConfig().validate()


def test_push_force_ports_and_two_contexts():
    """Optional requested_pushes in, external_force (2): the force of each context's pushes at the last tick, held."""
    sys_ = PushForce((Push(0.5, 3.0, -4.0, 0.2),))
    assert ports(sys_) == ([("requested_pushes", 0)], [("external_force", 2)])
    assert feedthrough(sys_) == {("requested_pushes", "external_force"): False}
    a, b = sys_.CreateDefaultContext(), sys_.CreateDefaultContext()
    for t, f in ((0.4, (0, 0)), (0.5, (3, -4)), (0.699, (3, -4)), (0.7, (0, 0))):
        a.SetTime(t)
        update_once(sys_, a)
        assert sys_.external_force_output.Eval(a).tolist() == pytest.approx(f)
        a.SetTime(t + 0.0005)  # between ticks the output is the tick's force, held
        assert sys_.external_force_output.Eval(a).tolist() == pytest.approx(f)
    sys_.set_pushes(b, [Push(0.0, 1.0, 1.0, 10.0)])
    for ctx in (a, b):
        ctx.SetTime(0.6)
        update_once(sys_, ctx)
    assert sys_.external_force_output.Eval(a).tolist() == pytest.approx([3, -4])
    assert sys_.external_force_output.Eval(b).tolist() == pytest.approx([1, 1])
    assert sys_.pushes(a) == (Push(0.5, 3.0, -4.0, 0.2),)
    assert PushForce().pushes(PushForce().CreateDefaultContext()) == ()


def test_push_force_refuses_bad_pushes():
    """set_pushes and the constructor validate the pushes, naming the bad one."""
    sys_ = PushForce()
    ctx = sys_.CreateDefaultContext()
    with pytest.raises(ConfigError, match=r"^pushes\[0\] DURATION"):
        sys_.set_pushes(ctx, [Push(0.0, 1.0, 1.0, -1.0)])
    with pytest.raises(ConfigError, match=r"^pushes\[0\]"):
        sys_.set_pushes(ctx, [(0.0, 1.0, 1.0, 1.0)])
    with pytest.raises(ConfigError, match=r"^pushes\[0\]"):
        PushForce((Push(-1.0, 1.0, 0.0, 0.1),))


def test_push_force_short_simulation_logs_the_push():
    """Simulated alone, the logged force is the push over its window's five ticks and zero outside."""
    out = simulate_open_loop(PushForce((Push(0.01, 2.0, -1.0, 0.005),)), {}, 0.03)
    t, f = out["external_force"]
    # A logger at t_k reads the state before that tick's update: the force held over (t_k-1, t_k].
    inside = (t > 0.01 + 1e-9) & (t < 0.015 + 1e-9)
    assert inside.sum() == 5
    np.testing.assert_array_equal(f[inside], [[2.0, -1.0]] * 5)
    np.testing.assert_array_equal(f[~inside], 0.0)


def test_push_spatial_force_accelerates_a_free_body_by_impulse_over_mass():
    """spatial_forces push a free 2 kg body without gravity to impulse / mass of speed."""
    builder = DiagramBuilder()
    plant = builder.AddSystem(MultibodyPlant(0.0))
    body = plant.AddRigidBody("torso", SpatialInertia.SolidSphereWithMass(2.0, 0.05))
    plant.mutable_gravity_field().set_gravity_vector([0.0, 0.0, 0.0])
    plant.Finalize()
    push = builder.AddSystem(PushSpatialForce(body.index(), (0.0, 0.0, 0.0), (Push(0.01, 6.0, -8.0, 0.05),)))
    assert ports(push) == ([("requested_pushes", 0)], [("external_force", 2), ("spatial_forces", 0)])
    builder.Connect(push.spatial_forces_output, plant.get_applied_spatial_force_input_port())
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    ctx.SetTime(0.02)
    push_ctx = push.GetMyContextFromRoot(ctx)
    forces = push.spatial_forces_output.Eval(push_ctx)
    assert len(forces) == 1 and forces[0].body_index == body.index()
    assert forces[0].F_Bq_W.translational().tolist() == pytest.approx([6.0, -8.0, 0.0])
    assert forces[0].F_Bq_W.rotational().tolist() == pytest.approx([0.0, 0.0, 0.0])
    assert push.external_force_output.Eval(push_ctx).tolist() == pytest.approx([6.0, -8.0])
    sim = Simulator(diagram)
    ApplySimulatorConfig(SimulatorConfig(integration_scheme="runge_kutta3", use_error_control=False,
                                         max_step_size=1e-3), sim)
    sim.AdvanceTo(0.2)
    v = plant.EvalBodySpatialVelocityInWorld(plant.GetMyContextFromRoot(sim.get_context()), body).translational()
    assert v.tolist() == pytest.approx([6.0 * 0.05 / 2.0, -8.0 * 0.05 / 2.0, 0.0], abs=2e-3)


def test_push_spatial_force_applies_at_the_given_point():
    """The force is applied at p_BoBq_B of the body (its point of application in the body frame)."""
    push = PushSpatialForce(BodyIndex(3), (0.01, -0.02, 0.03), (Push(0.0, 1.0, 0.0, 1.0),))
    ctx = push.CreateDefaultContext()
    (f,) = push.spatial_forces_output.Eval(ctx)
    assert int(f.body_index) == 3 and f.p_BoBq_B.tolist() == pytest.approx([0.01, -0.02, 0.03])
    ctx.SetTime(2.0)
    assert push.spatial_forces_output.Eval(ctx) == []  # no push: no applied force at all


def _pendulum_with_push(push, zmp):
    builder = DiagramBuilder()
    plant = builder.AddSystem(InvertedPendulumPlant(gravity_mps2=CFG.gravity_mps2, com_height_m=CFG.com_height_m,
                                                    mass_kg=CFG.mass_kg))
    source = builder.AddSystem(PushForce((push,)))
    z = builder.AddSystem(ConstantVectorSource(zmp))
    builder.Connect(source.external_force_output, plant.external_force_input)
    builder.Connect(z.get_output_port(), plant.zmp_input)
    return builder.Build(), plant


def test_push_gives_the_pendulum_impulse_over_mass():
    """A 10 ms push gives impulse / mass; a 0.1 s one the exact (a / omega) sinh(omega T), to 1e-4."""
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
        assert v == pytest.approx(a / w * math.sinh(w * duration), rel=1e-4)
        if duration == 0.01:
            assert v == pytest.approx(np.array(force) * duration / CFG.mass_kg, rel=1e-3)


def test_requested_pushes_add_to_the_parameter_pushes():
    """Pushes on the optional requested_pushes input add to the Context's own pushes, in both systems."""
    own, requested = Push(0.5, 10.0, 0.0, 0.1), Push(0.55, 0.0, -4.0, 0.1)
    for system in (PushForce(pushes=(own,)), PushSpatialForce(body_index=None, pushes=(own,))):
        ctx = system.CreateDefaultContext()
        assert system.active_pushes(ctx) == (own,)
        system.requested_pushes_input.FixValue(ctx, AbstractValue.Make((requested,)))
        assert system.active_pushes(ctx) == (own, requested)
        ctx.SetTime(0.56)
        if isinstance(system, PushForce):
            update_once(system, ctx)
        assert system.external_force_output.Eval(ctx).tolist() == pytest.approx([10.0, -4.0])
