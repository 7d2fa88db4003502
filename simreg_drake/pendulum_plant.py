"""The paper's simulation model: a linear inverted pendulum with its mass at the tip."""

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from .config import WalkConfig


class InvertedPendulumPlant(LeafSystem):
    """Point-mass pendulum of constant height: eq. (1)-(2) driven by the ZMP.

    Continuous state [x, y, xdot, ydot] (m, m/s) of the COM in the world
    frame, integrated by Drake's integrator:

        xddot = omega^2 (x - x_Z) + F_x / m,   omega^2 = g / z   (eq. 3)

    The ZMP input acts as the real ZMP (the paper's section IV assumes the
    desired ZMP is realised exactly).  ``external_force`` (N, horizontal, at
    the COM) may be left unconnected: it then reads as zero.

    .. pydrake_system::

        name: InvertedPendulumPlant
        input_ports:
        - zmp
        - external_force
        output_ports:
        - com_state
    """

    def __init__(self, config: WalkConfig):
        super().__init__()
        config.validate()
        self._omega2 = config.gravity_mps2 / config.com_height_m
        self._mass = config.mass_kg
        x0, y0 = config.initial_com_m
        self._state_index = self.DeclareContinuousState(BasicVector([x0, y0, 0.0, 0.0]), 2, 2, 0)
        self.zmp_input = self.DeclareVectorInputPort("zmp", 2)
        self.external_force_input = self.DeclareVectorInputPort("external_force", 2)
        self.com_state_output = self.DeclareStateOutputPort("com_state", self._state_index)

    @property
    def mass_kg(self) -> float:
        return self._mass

    def DoCalcTimeDerivatives(self, context, derivatives):
        s = context.get_continuous_state_vector().CopyToVector()
        zmp = self.zmp_input.Eval(context)
        if self.external_force_input.HasValue(context):
            force = self.external_force_input.Eval(context)
        else:
            force = np.zeros(2)
        acc = self._omega2 * (s[0:2] - zmp) + force / self._mass
        derivatives.get_mutable_vector().SetFromVector(np.concatenate([s[2:4], acc]))
