"""The 1/(tau s + 1)^2 filter on the desired foot positions (section II-B)."""

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import FirstOrderLowPassFilter


class FootTargetFilter(Diagram):
    """Two of Drake's ``FirstOrderLowPassFilter`` in cascade: 1 / (tau s + 1)^2.

    Smooths the jumps of the unfiltered foot targets (eq. 6 "does not
    guarantee the time continuity of d p_K") into continuous positions;
    ``size`` channels (m), time constant ``tau_s`` (s).  Continuous-time,
    integrated by the simulator.

    .. pydrake_system::

        name: FootTargetFilter
        input_ports:
        - foot_targets
        output_ports:
        - filtered_foot_positions
    """

    def __init__(self, tau_s: float, size: int = 4):
        super().__init__()
        builder = DiagramBuilder()
        self.first = builder.AddNamedSystem("first_order_1", FirstOrderLowPassFilter(tau_s, size))
        self.second = builder.AddNamedSystem("first_order_2", FirstOrderLowPassFilter(tau_s, size))
        builder.Connect(self.first.get_output_port(), self.second.get_input_port())
        builder.ExportInput(self.first.get_input_port(), "foot_targets")
        builder.ExportOutput(self.second.get_output_port(), "filtered_foot_positions")
        builder.BuildInto(self)
        self.foot_targets_input = self.GetInputPort("foot_targets")
        self.filtered_foot_positions_output = self.GetOutputPort("filtered_foot_positions")

    def set_steady_output(self, context, value) -> None:
        """Puts both stages at rest on ``value`` in this filter's (sub)context."""
        value = np.asarray(value, dtype=float)
        for f in (self.first, self.second):
            f.set_initial_output_value(self.GetMutableSubsystemContext(f, context), value)
