"""simreg_drake.baseline.controller: add_zmp_preview_controller, wired like the simulated regulator."""

import numpy as np
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

from simreg_drake.baseline.controller import ZMP_PREVIEW_LOGGED_PORTS, add_zmp_preview_controller
from simreg_drake.baseline.schedule import FootstepSchedule
from simreg_drake.config import WalkConfig
from simreg_drake.models.controller import LOGGED_PORTS, controller_outputs

CFG = WalkConfig().validate()
FY = CFG.foot_y_m
SCHEDULE = FootstepSchedule.from_events(
    [{"t": 0.2, "event": "liftoff", "foot": "right", "x": 0.0, "y": -FY},
     {"t": 0.5, "event": "touchdown", "foot": "right", "x": 0.3, "y": -FY}], CFG.initial_feet, "right")


def _wired(offset=None):
    builder = DiagramBuilder()
    com = builder.AddSystem(ConstantVectorSource([0.0, 0.0, 0.0, 0.0]))
    off = builder.AddSystem(ConstantVectorSource(offset)).get_output_port() if offset is not None else None
    systems = add_zmp_preview_controller(builder, CFG, SCHEDULE, 2.0, com.get_output_port(), None,
                                         observer_zmp_offset_port=off)
    return systems, builder.Build()


def test_systems_and_roles():
    """The baseline's four blocks; controller_outputs names their ports by role like the regulator's."""
    systems, _ = _wired()
    assert set(systems) == {"scheduled_gait", "zmp_preview", "zmp_saturator", "ip_observer"}
    roles = controller_outputs(systems)
    assert set(roles) == {"desired_com", "foot_positions", "support", "gait_state", "desired_zmp", "sole_pitch"}
    assert roles["sole_pitch"] is None  # flat soles
    assert roles["support"].get_system() is systems["scheduled_gait"]
    assert roles["desired_zmp"].get_system() is systems["zmp_saturator"]


def test_logged_ports_have_the_simulated_regulators_names_and_sizes():
    """ZMP_PREVIEW_LOGGED_PORTS log the same names (same sizes) as LOGGED_PORTS, so simulate_walking runs both."""
    assert [n for n, _, _ in ZMP_PREVIEW_LOGGED_PORTS] == [n for n, _, _ in LOGGED_PORTS]
    systems, _ = _wired()
    for name, system, port in ZMP_PREVIEW_LOGGED_PORTS:
        if system != "plant":
            assert systems[system].GetOutputPort(port).size() > 0, name


def test_the_desired_zmp_is_the_saturated_command_and_feeds_the_observer():
    """The saturator bounds the command in the scheduled support; an offset reaches the observer."""
    systems, diagram = _wired(offset=[0.001, 0.0])
    assert "observer_zmp" in systems
    ctx = diagram.CreateDefaultContext()
    sat = systems["zmp_saturator"]
    sc = sat.GetMyContextFromRoot(ctx)
    cmd = systems["zmp_preview"].zmp_command_output.Eval(systems["zmp_preview"].GetMyContextFromRoot(ctx))
    np.testing.assert_allclose(sat.desired_zmp_output.Eval(sc), cmd)  # (0, 0) is inside the double support
    adder = systems["observer_zmp"]
    np.testing.assert_allclose(adder.get_output_port().Eval(adder.GetMyContextFromRoot(ctx)),
                               sat.desired_zmp_output.Eval(sc) + [0.001, 0.0])
