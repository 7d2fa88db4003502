"""Build the walking Diagram in Python, add a logger of your own, run it headless.

    python examples/walk_headless.py

Prints the lift-off / touchdown times and the COM at the end.
"""

import numpy as np
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput

from simreg_drake.config import WalkConfig
from simreg_drake.models.controller import add_walking_controller
from simreg_drake.plants.pendulum import InvertedPendulumPlant
from simreg_drake.sim.run import extract_events


def main():
    config = WalkConfig(stride_m=0.2, steps=4).validate()
    builder = DiagramBuilder()
    plant = builder.AddNamedSystem("plant", InvertedPendulumPlant(
        gravity_mps2=config.gravity_mps2, com_height_m=config.com_height_m, mass_kg=config.mass_kg))
    blocks = add_walking_controller(builder, config, plant.com_state_output, plant.zmp_input)
    # Any port can be logged; here the gait state (for the events) and the COM.
    gait_log = LogVectorOutput(blocks["gait_transition"].gait_state_output, builder, config.control_period_s)
    com_log = LogVectorOutput(plant.com_state_output, builder, 0.01)
    diagram = builder.Build()

    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    # The foot filters start at 0; put them at rest on the initial feet.
    (lx, ly), (rx, ry) = config.initial_feet
    feet = [lx, ly, rx, ry]
    blocks["foot_filter"].set_steady_output(blocks["foot_filter"].GetMyMutableContextFromRoot(context), feet)
    blocks["foot_target_hold"].GetMyMutableContextFromRoot(context).SetDiscreteState(feet)
    simulator.get_mutable_integrator().set_maximum_step_size(config.control_period_s)
    simulator.AdvanceTo(6.0)

    log = gait_log.FindLog(context)
    for e in extract_events(log.sample_times(), log.data().T):
        print(f"{e['t']:6.3f} s  {e['event']:9} {e['foot']:5}  x = {e['x']:.3f} m  y = {e['y']:+.3f} m")
    com = com_log.FindLog(context).data()[:, -1]
    print(f"COM at {context.get_time():.1f} s: x = {com[0]:.3f} m, y = {com[1]:+.4f} m, "
          f"speed {np.hypot(com[2], com[3]):.4f} m/s")


if __name__ == "__main__":
    main()
