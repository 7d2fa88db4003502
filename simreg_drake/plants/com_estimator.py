"""Measured COM state of a MultibodyPlant, for the controller's feedback."""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from ..errors import ConfigError


class ComEstimator(LeafSystem):
    """COM position and velocity of a model instance from the plant's state.

    Outputs ``com_state`` [x, y, xdot, ydot] (m, m/s, world), the signal the
    simulated regulator and the transitions take, and ``com_position``
    [x, y, z] (m, world); given ``sole_frames`` (left, right) also
    ``sole_positions`` [left x, y, z, right x, y, z] (m, world), the soles'
    frame origins.  Exact (no noise) from the plant state.  A scratch
    plant context, fully overwritten before each use, holds the kinematics.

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
        self._plant = plant
        self._instances = list(model_instances)
        self._scratch = plant.CreateDefaultContext()
        self._soles = list(sole_frames) if sole_frames is not None else []
        if self._soles and len(self._soles) != 2:
            raise ConfigError(f"sole_frames: needs the (left, right) sole frames, got {len(self._soles)}")
        n = plant.num_multibody_states()
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", n)
        # The outputs are read every tick: one pass over the kinematics, [p (3), v (3), soles (6)].
        size = 6 + 3 * len(self._soles)
        self.com_cache = self.DeclareCacheEntry(
            "com", ValueProducer(allocate=lambda: AbstractValue.Make(np.zeros(size)), calc=self._calc_com),
            prerequisites_of_calc={self.plant_state_input.ticket()})
        ticket = {self.com_cache.ticket()}
        self.com_state_output = self.DeclareVectorOutputPort("com_state", 4, self._calc_com_state,
                                                             prerequisites_of_calc=ticket)
        self.com_position_output = self.DeclareVectorOutputPort("com_position", 3, self._calc_com_position,
                                                                prerequisites_of_calc=ticket)
        self.sole_positions_output = None
        if self._soles:
            self.sole_positions_output = self.DeclareVectorOutputPort(
                "sole_positions", 6, self._calc_sole_positions, prerequisites_of_calc=ticket)

    def _calc_com(self, context, value):
        ctx = self._scratch
        self._plant.SetPositionsAndVelocities(ctx, self.plant_state_input.Eval(context))
        p = self._plant.CalcCenterOfMassPositionInWorld(ctx, self._instances)
        v = self._plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, self._instances)
        soles = [f.CalcPoseInWorld(ctx).translation() for f in self._soles]
        value.set_value(np.concatenate([p, v, *soles]))

    def _calc_sole_positions(self, context, output):
        output.SetFromVector(self.com_cache.Eval(context)[6:12])

    def _calc_com_state(self, context, output):
        c = self.com_cache.Eval(context)
        output.SetFromVector([c[0], c[1], c[3], c[4]])

    def _calc_com_position(self, context, output):
        output.SetFromVector(self.com_cache.Eval(context)[0:3])
