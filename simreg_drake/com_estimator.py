"""Measured COM state of a MultibodyPlant, for the controller's feedback."""

import numpy as np
from pydrake.systems.framework import LeafSystem


class ComEstimator(LeafSystem):
    """COM position and velocity of a model instance from the plant's state.

    Outputs ``com_state`` [x, y, xdot, ydot] (m, m/s, world), the signal the
    simulated regulator and the transitions take, and ``com_position``
    [x, y, z] (m, world).  Exact (no noise) from the plant state.  A scratch
    plant context, fully overwritten before each use, holds the kinematics.

    .. pydrake_system::

        name: ComEstimator
        input_ports:
        - plant_state
        output_ports:
        - com_state
        - com_position
    """

    def __init__(self, plant, model_instances):
        super().__init__()
        self._plant = plant
        self._instances = list(model_instances)
        self._scratch = plant.CreateDefaultContext()
        n = plant.num_multibody_states()
        self.plant_state_input = self.DeclareVectorInputPort("plant_state", n)
        ticket = {self.plant_state_input.ticket()}
        self.com_state_output = self.DeclareVectorOutputPort("com_state", 4, self._calc_com_state,
                                                             prerequisites_of_calc=ticket)
        self.com_position_output = self.DeclareVectorOutputPort("com_position", 3, self._calc_com_position,
                                                                prerequisites_of_calc=ticket)

    def _load(self, context):
        self._plant.SetPositionsAndVelocities(self._scratch, self.plant_state_input.Eval(context))
        return self._scratch

    def _calc_com_state(self, context, output):
        ctx = self._load(context)
        p = self._plant.CalcCenterOfMassPositionInWorld(ctx, self._instances)
        v = self._plant.CalcCenterOfMassTranslationalVelocityInWorld(ctx, self._instances)
        output.SetFromVector(np.array([p[0], p[1], v[0], v[1]]))

    def _calc_com_position(self, context, output):
        ctx = self._load(context)
        output.SetFromVector(self._plant.CalcCenterOfMassPositionInWorld(ctx, self._instances))
