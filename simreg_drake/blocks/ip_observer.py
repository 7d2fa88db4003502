"""IP observer: the desired COM equivalent to the desired ZMP (the paper's ref. [18])."""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import Adder, AffineSystem, Demultiplexer, Multiplexer



class IpObserver(Diagram):
    """Desired COM d p_G whose pendulum dynamics realise the desired ZMP.

    Continuous state [x, y, xdot, ydot] (m, m/s, world) integrating

        d^2/dt^2 p_d = omega^2 (p_d - d p_Z) + L_p (p_m - p_d) + L_v (v_m - v_d)

    i.e. the inverted pendulum of eq. (1)-(2) driven by the desired ZMP, plus
    an observer correction toward the measured COM state [p_m, v_m].  L_p =
    omega^2 + w_o^2, L_v = 2 w_o make the error dynamics critically damped
    at w_o = ``observer_bandwidth_radps``; with the pendulum plant (where
    the desired ZMP is the real one) the correction is identically zero.
    omega^2 = ``gravity_mps2`` / ``com_height_m``; it starts at rest at
    ``initial_com_m``.  ``desired_com`` adds the constant COM height z (m)
    for the IK.

    .. pydrake_system::

        name: IpObserver
        input_ports:
        - desired_zmp
        - com_state
        output_ports:
        - desired_com_state
        - desired_com
    """

    def __init__(self, *, gravity_mps2: float, com_height_m: float, observer_bandwidth_radps: float = 20.0,
                 initial_com_m=(0.0, 0.0)):
        super().__init__()
        self._omega2 = w2 = gravity_mps2 / com_height_m
        self._lp = lp = self._omega2 + observer_bandwidth_radps ** 2
        self._lv = lv = 2.0 * observer_bandwidth_radps
        self._bandwidth = float(observer_bandwidth_radps)
        self._z = com_height_m
        x0, y0 = (float(v) for v in initial_com_m)
        # Linear in the state s = [p_d, v_d] and the input u = [d p_Z, p_m, v_m]:
        # a C++ AffineSystem with outputs [s, p_d x, p_d y, z], split by a Demultiplexer.
        A = np.zeros((4, 4))
        A[0, 2] = A[1, 3] = 1.0
        A[2, 0] = A[3, 1] = w2 - lp
        A[2, 2] = A[3, 3] = -lv
        B = np.zeros((4, 6))
        B[2, 0] = B[3, 1] = -w2
        B[2, 2] = B[3, 3] = lp
        B[2, 4] = B[3, 5] = lv
        C = np.zeros((7, 4))
        C[0:4, 0:4] = np.eye(4)
        C[4, 0] = C[5, 1] = 1.0
        y0_out = np.zeros(7)
        y0_out[6] = self._z
        builder = DiagramBuilder()
        self.dynamics = builder.AddNamedSystem(
            "dynamics", AffineSystem(A, B, np.zeros(4), C, np.zeros((7, 6)), y0_out))
        self.dynamics.configure_default_state([x0, y0, 0.0, 0.0])
        inputs = builder.AddNamedSystem("inputs", Multiplexer([2, 4]))
        outputs = builder.AddNamedSystem("outputs", Demultiplexer([4, 3]))
        builder.Connect(inputs.get_output_port(), self.dynamics.get_input_port())
        builder.Connect(self.dynamics.get_output_port(), outputs.get_input_port())
        builder.ExportInput(inputs.get_input_port(0), "desired_zmp")
        builder.ExportInput(inputs.get_input_port(1), "com_state")
        builder.ExportOutput(outputs.get_output_port(0), "desired_com_state")
        builder.ExportOutput(outputs.get_output_port(1), "desired_com")
        builder.BuildInto(self)
        self.desired_zmp_input = self.GetInputPort("desired_zmp")
        self.com_state_input = self.GetInputPort("com_state")
        self.desired_com_state_output = self.GetOutputPort("desired_com_state")
        self.desired_com_output = self.GetOutputPort("desired_com")

    @property
    def observer_bandwidth_radps(self) -> float:
        """w_o (rad/s): the observer error decays as (1 + w_o t) exp(-w_o t)."""
        return self._bandwidth


def connect_desired_zmp(builder: DiagramBuilder, observer: IpObserver, desired_zmp_port, zmp_offset_port=None):
    """Drives ``observer`` by the desired ZMP; returns the Drake ``Adder`` ``observer_zmp`` if one was added.

    With ``zmp_offset_port`` (an output (2, m); beyond the paper, the full
    body's momentum compensation) the observer sees desired ZMP + offset
    through an ``Adder`` named ``observer_zmp``; without, the desired ZMP
    itself (returns None).  Shared by both controllers.
    """
    if zmp_offset_port is None:
        builder.Connect(desired_zmp_port, observer.desired_zmp_input)
        return None
    add = builder.AddNamedSystem("observer_zmp", Adder(2, 2))
    builder.Connect(desired_zmp_port, add.get_input_port(0))
    builder.Connect(zmp_offset_port, add.get_input_port(1))
    builder.Connect(add.get_output_port(), observer.desired_zmp_input)
    return add
