"""The paper's simulation model: a linear inverted pendulum with its mass at the tip."""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder, LeafSystem
from pydrake.systems.primitives import LinearSystem, Multiplexer



class OptionalVectorInput(LeafSystem):
    """Passes its vector input through, or zeros when the input has no value.

    Lets a Diagram offer an input that may be left unconnected (Drake's
    primitives refuse to evaluate an unconnected port).  The output depends
    only on the input, so with nothing connected it is computed once and
    cached for the whole simulation.

    .. pydrake_system::

        name: OptionalVectorInput
        input_ports:
        - u
        output_ports:
        - y
    """

    def __init__(self, size: int):
        super().__init__()
        self._zeros = np.zeros(size)
        self.u_input = self.DeclareVectorInputPort("u", size)
        self.y_output = self.DeclareVectorOutputPort("y", size, self._calc,
                                                     prerequisites_of_calc={self.u_input.ticket()})

    def _calc(self, context, output):
        if self.u_input.HasValue(context):
            output.SetFromVector(self.u_input.Eval(context))
        else:
            output.SetFromVector(self._zeros)


class InvertedPendulumPlant(Diagram):
    """Point-mass pendulum of constant height: eq. (1)-(2) driven by the ZMP.

    Continuous state [x, y, xdot, ydot] (m, m/s) of the COM in the world
    frame, integrated by Drake's integrator:

        xddot = omega^2 (x - x_Z) + F_x / m,   omega^2 = g / z   (eq. 3)

    ``gravity_mps2`` g, ``com_height_m`` z (m), ``mass_kg`` m, starting at
    rest at ``initial_com_m`` (x, y).  The ZMP input acts as the real ZMP
    (the paper's section IV assumes the desired ZMP is realised exactly).
    ``external_force`` (N, horizontal, at the COM) may be left unconnected:
    it then reads as zero.  With ``optional_external_force`` False it goes
    straight into the C++ dynamics and must be connected (the walking
    Diagrams, whose push system drives it: no Python pass-through to call
    at every integration stage).

    .. pydrake_system::

        name: InvertedPendulumPlant
        input_ports:
        - zmp
        - external_force
        output_ports:
        - com_state
    """

    def __init__(self, *, gravity_mps2: float, com_height_m: float, mass_kg: float, initial_com_m=(0.0, 0.0),
                 optional_external_force: bool = True):
        super().__init__()
        self._omega2 = w2 = gravity_mps2 / com_height_m
        self._mass = mass_kg
        x0, y0 = (float(v) for v in initial_com_m)
        # The dynamics are linear: d/dt [p, v] = A [p, v] + B [p_Z, F], integrated
        # by Drake's C++ LinearSystem (state [x, y, xdot, ydot], output = state).
        A = np.zeros((4, 4))
        A[0, 2] = A[1, 3] = 1.0
        A[2, 0] = A[3, 1] = w2
        B = np.zeros((4, 4))
        B[2, 0] = B[3, 1] = -w2
        B[2, 2] = B[3, 3] = 1.0 / self._mass
        builder = DiagramBuilder()
        self.dynamics = builder.AddNamedSystem("dynamics", LinearSystem(A, B, np.eye(4), np.zeros((4, 4))))
        self.dynamics.configure_default_state([x0, y0, 0.0, 0.0])
        inputs = builder.AddNamedSystem("inputs", Multiplexer([2, 2]))
        builder.Connect(inputs.get_output_port(), self.dynamics.get_input_port())
        builder.ExportInput(inputs.get_input_port(0), "zmp")
        if optional_external_force:
            force = builder.AddNamedSystem("external_force_or_zero", OptionalVectorInput(2))
            builder.Connect(force.y_output, inputs.get_input_port(1))
            builder.ExportInput(force.u_input, "external_force")
        else:
            builder.ExportInput(inputs.get_input_port(1), "external_force")
        builder.ExportOutput(self.dynamics.get_output_port(), "com_state")
        builder.BuildInto(self)
        self.zmp_input = self.GetInputPort("zmp")
        self.external_force_input = self.GetInputPort("external_force")
        self.com_state_output = self.GetOutputPort("com_state")

    @property
    def mass_kg(self) -> float:
        return self._mass
