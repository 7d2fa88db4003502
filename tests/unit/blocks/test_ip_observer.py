"""simreg_drake.blocks.ip_observer: IpObserver, the desired COM of the desired ZMP (ref. [18])."""

import math

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource

from simreg_drake.blocks.ip_observer import IpObserver, connect_desired_zmp
from simreg_drake.config import WalkConfig
from tests.helpers.systems import check_pure_and_side_by_side, feedthrough, fix, ports

CFG = WalkConfig().validate()
OMEGA2 = CFG.omega2


def make_observer(bandwidth=20.0, initial_com_m=(0.0, 0.0)):
    return IpObserver(gravity_mps2=CFG.gravity_mps2, com_height_m=CFG.com_height_m,
                      observer_bandwidth_radps=bandwidth, initial_com_m=initial_com_m)


def test_ip_observer_ports_and_feedthrough():
    """IpObserver: desired_zmp(2), com_state(4) -> desired_com_state(4), desired_com(3); no feedthrough."""
    obs = make_observer()
    assert ports(obs) == ([("desired_zmp", 2), ("com_state", 4)], [("desired_com_state", 4), ("desired_com", 3)])
    assert not any(feedthrough(obs).values())
    assert obs.observer_bandwidth_radps == 20.0


def test_ip_observer_default_state():
    """The observer starts at rest on initial_com_m, at the pendulum height."""
    obs = make_observer(initial_com_m=(0.01, -0.02))
    ctx = obs.CreateDefaultContext()
    np.testing.assert_array_equal(obs.desired_com_state_output.Eval(ctx), [0.01, -0.02, 0.0, 0.0])
    np.testing.assert_allclose(obs.desired_com_output.Eval(ctx), [0.01, -0.02, CFG.com_height_m])


def test_ip_observer_derivatives_analytic():
    """Derivatives: omega^2 (p_d - p_Z) + L_p (p_m - p_d) + L_v (v_m - v_d), L_p = omega^2 + w^2, L_v = 2 w."""
    w = 20.0
    obs = make_observer(w)
    ctx = obs.CreateDefaultContext()
    s = np.array([0.02, -0.01, 0.1, 0.05])
    m = np.array([0.025, -0.012, 0.08, 0.06])
    zmp = np.array([0.05, 0.01])
    ctx.SetContinuousState(s)
    fix(obs, ctx, desired_zmp=zmp, com_state=m)
    d = obs.EvalTimeDerivatives(ctx).CopyToVector()
    acc = OMEGA2 * (s[0:2] - zmp) + (OMEGA2 + w * w) * (m[0:2] - s[0:2]) + 2 * w * (m[2:4] - s[2:4])
    np.testing.assert_allclose(d, np.concatenate([s[2:4], acc]), rtol=1e-12, atol=1e-15)
    np.testing.assert_array_equal(obs.desired_com_state_output.Eval(ctx), s)
    np.testing.assert_allclose(obs.desired_com_output.Eval(ctx), [s[0], s[1], CFG.com_height_m])
    # With the measured state equal to the observer's, the correction vanishes (pure pendulum).
    fix(obs, ctx, com_state=s)
    d = obs.EvalTimeDerivatives(ctx).CopyToVector()
    np.testing.assert_allclose(d[2:4], OMEGA2 * (s[0:2] - zmp), rtol=1e-12)


def test_ip_observer_simulation_critically_damped():
    """Measured COM at rest on the ZMP: the observer error decays as e0 (1 + w t) exp(-w t)."""
    w = 20.0
    obs = make_observer(w)
    sim = Simulator(obs)
    ctx = sim.get_mutable_context()
    ctx.SetContinuousState([0.01, -0.02, 0.0, 0.0])
    fix(obs, ctx, desired_zmp=[0.0, 0.0], com_state=[0.0, 0.0, 0.0, 0.0])
    sim.get_mutable_integrator().set_target_accuracy(1e-10)
    sim.get_mutable_integrator().set_maximum_step_size(1e-3)
    for t in (0.05, 0.1, 0.2):
        sim.AdvanceTo(t)
        s = ctx.get_continuous_state_vector().CopyToVector()
        np.testing.assert_allclose(s[0:2], np.array([0.01, -0.02]) * (1 + w * t) * math.exp(-w * t),
                                   rtol=1e-6, atol=1e-10)


def test_ip_observer_two_contexts_side_by_side():
    """Two contexts (different measured COM) advanced alternately end as each does alone."""
    obs = make_observer(3.0)

    def make(measured):
        def f():
            ctx = obs.CreateDefaultContext()
            fix(obs, ctx, desired_zmp=[0.01, 0.0], com_state=measured)
            return ctx
        return f
    check_pure_and_side_by_side(obs, make([0.0, 0.0, 0.0, 0.0]), make([0.02, -0.01, 0.1, 0.0]), 0.1)


def test_connect_desired_zmp_adds_the_offset_through_an_adder():
    """Without an offset the observer reads the desired ZMP; with one, desired ZMP + offset through 'observer_zmp'."""
    for offset in (None, [0.003, -0.002]):
        builder = DiagramBuilder()
        obs = builder.AddSystem(make_observer())
        zmp = builder.AddSystem(ConstantVectorSource([0.05, 0.01]))
        off = builder.AddSystem(ConstantVectorSource(offset)) if offset is not None else None
        adder = connect_desired_zmp(builder, obs, zmp.get_output_port(), off.get_output_port() if off else None)
        diagram = builder.Build()
        ctx = diagram.CreateDefaultContext()
        oc = obs.GetMyMutableContextFromRoot(ctx)
        obs.com_state_input.FixValue(oc, [0.0, 0.0, 0.0, 0.0])
        acc = obs.EvalTimeDerivatives(oc).CopyToVector()[2:4]
        seen = np.array([0.05, 0.01]) + (offset if offset is not None else 0.0)
        np.testing.assert_allclose(acc, -OMEGA2 * seen, rtol=1e-12)
        if offset is None:
            assert adder is None
        else:
            assert isinstance(adder, Adder) and adder.get_name() == "observer_zmp"
