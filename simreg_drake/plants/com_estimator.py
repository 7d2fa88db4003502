"""Measured COM state of a MultibodyPlant, for the controller's feedback."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import LeafSystem, ValueProducer

from ..core.kinematic_tree import com_and_frames
from ..errors import ConfigError
from .kinematic_model import kinematic_tree, tree_frame


class ComEstimator(LeafSystem):
    """COM position and velocity of a model instance from the plant's state.

    Outputs ``com_state`` [x, y, xdot, ydot] (m, m/s, world), the signal the
    simulated regulator and the transitions take, and ``com_position``
    [x, y, z] (m, world); given ``sole_frames`` (left, right) also
    ``sole_positions`` [left x, y, z, right x, y, z] (m, world), the soles'
    frame origins.  Exact (no noise) from the plant state: the compiled
    kinematics of :func:`~simreg_drake.core.kinematic_tree.com_and_frames`
    on the plant's constants (what ``CalcCenterOfMassPositionInWorld``,
    ``CalcCenterOfMassTranslationalVelocityInWorld`` and the frames'
    ``CalcPoseInWorld`` give), one call a tick.  ``model_instances`` must
    hold every body of the plant that has mass (mighty's plant: mighty).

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
        instances = {int(i) for i in model_instances}
        ctx = plant.CreateDefaultContext()
        world = plant.world_body().index()
        others = []
        for k in range(plant.num_model_instances()):
            instance = ModelInstanceIndex(k)
            if k in instances:
                continue
            others += [plant.get_body(i).name() for i in plant.GetBodyIndices(instance)
                       if i != world and plant.get_body(i).get_mass(ctx) > 0.0]
        if others:
            raise ConfigError(f"ComEstimator model_instances: must hold every body with mass of the plant; "
                              f"{others[:3]} are outside them")
        soles = list(sole_frames) if sole_frames is not None else []
        if soles and len(soles) != 2:
            raise ConfigError(f"ComEstimator sole_frames: needs the (left, right) sole frames, got {len(soles)}")
        tree, index = kinematic_tree(plant)
        frames = [tree_frame(plant, index, f) for f in soles]
        self._kernel_args = (tuple(tree), np.array([f[0] for f in frames], dtype=np.int64),
                             np.array([f[1] for f in frames]).reshape(len(frames), 3, 3),
                             np.array([f[2] for f in frames]).reshape(len(frames), 3))
        self._soles = soles
        n = plant.num_multibody_states()
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", n)
        # The outputs are read every tick: one pass over the kinematics, [p (3), v (3), soles (6)].
        size = 6 + 3 * len(soles)
        self.com_cache = self.DeclareCacheEntry(
            "com", ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(size)), calc=self._calc_com),
            prerequisites_of_calc={self.plant_state_input.ticket()})
        ticket = {self.com_cache.ticket()}
        self.com_state_output = self.DeclareVectorOutputPort("com_state", 4, self._calc_com_state,
                                                             prerequisites_of_calc=ticket)
        self.com_position_output = self.DeclareVectorOutputPort("com_position", 3, self._calc_com_position,
                                                                prerequisites_of_calc=ticket)
        self.sole_positions_output = None
        if soles:
            self.sole_positions_output = self.DeclareVectorOutputPort(
                "sole_positions", 6, self._calc_sole_positions, prerequisites_of_calc=ticket)
        # Compile (or load from numba's cache) the kernel now rather than in the first tick.
        com_and_frames(self._kernel_args[0], np.concatenate([plant.GetPositions(ctx), plant.GetVelocities(ctx)]),
                       *self._kernel_args[1:])

    def _calc_com(self, context, value):
        value.set_value(com_and_frames(self._kernel_args[0], self.plant_state_input.Eval(context),
                                       *self._kernel_args[1:]))

    def _calc_sole_positions(self, context, output):
        output.SetFromVector(self.com_cache.Eval(context)[6:12])

    def _calc_com_state(self, context, output):
        c = self.com_cache.Eval(context)
        output.SetFromVector(c[[0, 1, 3, 4]])

    def _calc_com_position(self, context, output):
        output.SetFromVector(self.com_cache.Eval(context)[0:3])
