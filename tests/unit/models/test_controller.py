"""simreg_drake.models.controller: the Fig. 8 controller added to a Diagram and wired to a plant's ports."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, ZeroOrderHold

from simreg_drake.blocks.low_pass_filter import FootTargetFilter
from simreg_drake.config import WalkConfig
from simreg_drake.extensions.bounded_swing import BoundedFootTrajectory
from simreg_drake.models.controller import LOGGED_PORTS, add_walking_controller, controller_outputs, initialize_feet
from simreg_drake.models.mighty_dynamic import mighty_dynamic_walk_config
from simreg_drake.sim.diagram import WalkingDiagram

CFG = WalkConfig().validate()
BLOCKS = {"simulated_regulator", "zmp_saturator", "gait_transition", "foot_planner", "foot_target_hold",
          "foot_filter", "swing_foot", "ip_observer"}


def _controller(config=CFG, offset=None):
    builder = DiagramBuilder()
    com = builder.AddNamedSystem("com", ConstantVectorSource([0.0, 0.0, 0.0, 0.0]))
    off = builder.AddSystem(ConstantVectorSource(offset)).get_output_port() if offset is not None else None
    systems = add_walking_controller(builder, config, com.get_output_port(), None, observer_zmp_offset_port=off)
    return systems, builder.Build()


def test_systems_are_named_and_wired():
    """The eight blocks of Fig. 8 under their names; every input but foot_contact is connected (it builds)."""
    systems, diagram = _controller()
    assert set(systems) == BLOCKS
    for name in BLOCKS:
        assert diagram.GetSubsystemByName(name) is systems[name]
    assert isinstance(systems["foot_target_hold"], ZeroOrderHold)
    ctx = diagram.CreateDefaultContext()
    gait = systems["gait_transition"]
    assert not gait.foot_contact_input.HasValue(gait.GetMyContextFromRoot(ctx))


def test_blocks_get_the_configs_fields():
    """The blocks are built from the config: the regulator's gains, the sole, the filter's time constant."""
    systems, diagram = _controller(CFG.with_overrides(filter_tau_s=0.03, sole_toe_m=0.06))
    ctx = diagram.CreateDefaultContext()
    sat = systems["zmp_saturator"]
    sat_ctx = sat.GetMyContextFromRoot(ctx)
    assert sat.region([0.0, 0.045, 0.0, -0.045, 1.0, 1.0])[:, 0].max() == 0.06
    filt = systems["foot_filter"]
    assert isinstance(filt, FootTargetFilter) and filt.first.get_time_constant() == 0.03
    np.testing.assert_allclose(sat.desired_zmp_output.Eval(sat_ctx), CFG.initial_com_m)


def test_foot_filter_is_the_papers_unless_bounded():
    """The paper's 1/(tau s + 1)^2 filter by default; the bounded trajectory with foot speed bounds."""
    assert isinstance(_controller()[0]["foot_filter"], FootTargetFilter)
    assert isinstance(_controller(mighty_dynamic_walk_config())[0]["foot_filter"], BoundedFootTrajectory)


def test_observer_offset_goes_through_an_adder():
    """An observer ZMP offset adds an Adder 'observer_zmp' between the saturator and the IP observer."""
    systems, diagram = _controller(offset=[0.002, 0.0])
    assert set(systems) == BLOCKS | {"observer_zmp"}
    ctx = diagram.CreateDefaultContext()
    adder = systems["observer_zmp"]
    sat = systems["zmp_saturator"]
    np.testing.assert_allclose(adder.get_output_port().Eval(adder.GetMyContextFromRoot(ctx)),
                               sat.desired_zmp_output.Eval(sat.GetMyContextFromRoot(ctx)) + [0.002, 0.0])


def test_controller_outputs_by_role():
    """controller_outputs names the ports the IK and feed-forward read."""
    systems, _ = _controller()
    roles = controller_outputs(systems)
    assert roles["desired_com"].get_name() == "desired_com" and roles["desired_com"].size() == 3
    assert roles["foot_positions"].get_system() is systems["swing_foot"]
    assert roles["support"].get_system() is roles["gait_state"].get_system() is systems["gait_transition"]
    assert roles["desired_zmp"].get_system() is systems["zmp_saturator"]


def test_logged_ports_exist():
    """Each LOGGED_PORTS entry names an output of a controller block (or the plant's com_state)."""
    systems, _ = _controller()
    for name, system, port in LOGGED_PORTS:
        if system == "plant":
            assert port == "com_state"
            continue
        s = systems[system]
        assert (s.get_output_port() if port is None else s.GetOutputPort(port)).size() > 0, name


def test_initialize_feet_puts_hold_and_filter_on_the_initial_feet():
    """initialize_feet sets the foot-target hold and the filter at rest on the initial stance."""
    systems, diagram = _controller()
    walking = WalkingDiagram(diagram=diagram, config=CFG, loggers={})
    ctx = diagram.CreateDefaultContext()
    initialize_feet(walking, ctx)
    feet = [0.0, CFG.foot_y_m, 0.0, -CFG.foot_y_m]
    hold, filt = systems["foot_target_hold"], systems["foot_filter"]
    np.testing.assert_allclose(hold.get_output_port().Eval(hold.GetMyContextFromRoot(ctx)), feet)
    np.testing.assert_allclose(filt.filtered_foot_positions_output.Eval(filt.GetMyContextFromRoot(ctx)), feet)
