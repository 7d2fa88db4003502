"""Measured COM state of a MultibodyPlant, for the controller's feedback."""

import numpy as np
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import MatrixGain

from ..core.kinematic_tree import com_and_frames
from ..errors import ConfigError
from .kinematic_model import kinematic_tree, tree_frame


class ComMeasurement(LeafSystem):
    """[COM (3, m), COM velocity (3, m/s), soles (3 each, m)] of a plant state, world: one output, one call a tick.

    The compiled kinematics of :func:`~simreg_drake.core.kinematic_tree.com_and_frames`
    on the plant's constants (what ``CalcCenterOfMassPositionInWorld``,
    ``CalcCenterOfMassTranslationalVelocityInWorld`` and the frames'
    ``CalcPoseInWorld`` give).  The part of :class:`ComEstimator` in Python.

    .. pydrake_system::

        name: ComMeasurement
        input_ports:
        - plant_state
        output_ports:
        - measurement
    """

    def __init__(self, plant, model_instances, sole_frames=()):
        super().__init__()
        instances = {int(i) for i in model_instances}
        ctx = plant.CreateDefaultContext()
        world = plant.world_body().index()
        others = []
        for k in range(plant.num_model_instances()):
            if k in instances:
                continue
            others += [plant.get_body(i).name() for i in plant.GetBodyIndices(ModelInstanceIndex(k))
                       if i != world and plant.get_body(i).get_mass(ctx) > 0.0]
        if others:
            raise ConfigError(f"ComEstimator model_instances: must hold every body with mass of the plant; "
                              f"{others[:3]} are outside them")
        tree, index = kinematic_tree(plant)
        frames = [tree_frame(plant, index, f) for f in sole_frames]
        self._kernel_args = (tuple(tree), np.array([f[0] for f in frames], dtype=np.int64),
                             np.array([f[1] for f in frames]).reshape(len(frames), 3, 3),
                             np.array([f[2] for f in frames]).reshape(len(frames), 3))
        self.size = 6 + 3 * len(frames)
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", plant.num_multibody_states())
        self.measurement_output = self.DeclareVectorOutputPort(
            "measurement", self.size, self._calc, prerequisites_of_calc={self.plant_state_input.ticket()})
        # Compile (or load from numba's cache) the kernel now rather than in the first tick.
        com_and_frames(self._kernel_args[0], np.concatenate([plant.GetPositions(ctx), plant.GetVelocities(ctx)]),
                       *self._kernel_args[1:])

    def _calc(self, context, output):
        output.SetFromVector(com_and_frames(self._kernel_args[0], self.plant_state_input.Eval(context),
                                            *self._kernel_args[1:]))


def _selection(rows, size):
    S = np.zeros((len(rows), size))
    S[np.arange(len(rows)), rows] = 1.0
    return S


class ComEstimator(Diagram):
    """COM position and velocity of a model instance from the plant's state.

    Outputs ``com_state`` [x, y, xdot, ydot] (m, m/s, world), the signal the
    simulated regulator and the transitions take, and ``com_position``
    [x, y, z] (m, world); given ``sole_frames`` (left, right) also
    ``sole_positions`` [left x, y, z, right x, y, z] (m, world), the soles'
    frame origins.  Exact (no noise) from the plant state.  One Python
    system (:class:`ComMeasurement`, one compiled call a tick) and Drake's
    C++ ``MatrixGain`` selections for the outputs, so the three outputs cost
    one call into Python a tick.  ``model_instances`` must hold every body
    of the plant that has mass (mighty's plant: mighty).

    .. pydrake_system::

        name: ComEstimator
        input_ports:
        - plant_state
        output_ports:
        - com_state
        - com_position
        - sole_positions (with sole_frames)
    """

    def __init__(self, plant, model_instances, sole_frames=None):
        super().__init__()
        soles = list(sole_frames) if sole_frames is not None else []
        if soles and len(soles) != 2:
            raise ConfigError(f"ComEstimator sole_frames: needs the (left, right) sole frames, got {len(soles)}")
        builder = DiagramBuilder()
        self.measurement = builder.AddNamedSystem("measurement", ComMeasurement(plant, model_instances, soles))
        n = self.measurement.size
        selections = [("com_state", [0, 1, 3, 4]), ("com_position", [0, 1, 2])]
        if soles:
            selections.append(("sole_positions", list(range(6, 12))))
        for name, rows in selections:
            gain = builder.AddNamedSystem(name, MatrixGain(_selection(rows, n)))
            builder.Connect(self.measurement.measurement_output, gain.get_input_port())
            builder.ExportOutput(gain.get_output_port(), name)
        builder.ExportInput(self.measurement.plant_state_input, "plant_state")
        builder.BuildInto(self)
        self.plant_state_input = self.GetInputPort("plant_state")
        self.com_state_output = self.GetOutputPort("com_state")
        self.com_position_output = self.GetOutputPort("com_position")
        self.sole_positions_output = self.GetOutputPort("sole_positions") if soles else None
