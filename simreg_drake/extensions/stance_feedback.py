"""Beyond the paper: the swinging sole's target corrected by the stance sole's measured offset.

So foot placement errors do not add up.

The IK observer places the whole body so that its grounded soles are at
their footprints and the swinging sole on its path, all in the world
frame.  The servos track only the joints, so a real stance sole a few
millimetres off its footprint carries the whole robot, and with it the
next landing, by the same amount: the offsets add up step after step
(about 0.65 mm a step on mighty, the feet landing short).  Moving the
swinging sole's target by minus the stance sole's measured offset makes
its world target the one reached.
"""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem

from ..core.gait import SUPPORT_SIZE, Support


def stance_from_measurement(foot_positions, sole_positions, support) -> list:
    """The 6 foot targets (m, world; left xyz, right xyz), the swinging foot's moved by the stance's offset.

    In single support (``support``, a :class:`~simreg_drake.core.gait.Support`:
    one foot grounded) the swinging foot's x, y target is moved by minus the
    grounded sole's measured offset from its footprint, so that it lands
    where the controller places it relative to the world rather than
    relative to where the real stance sole stands; the grounded feet and
    every height are left as they are (moving the grounded sole's own
    target onto its measurement feeds a rolling foot back into the whole
    body's pose).
    """
    out = foot_positions.tolist() if hasattr(foot_positions, "tolist") else [float(v) for v in foot_positions]
    down = Support(*(support.tolist() if hasattr(support, "tolist") else support)).grounded()
    if down[0] != down[1]:
        s = 0 if down[0] else 1
        w = 1 - s
        out[3 * w] -= float(sole_positions[3 * s]) - out[3 * s]
        out[3 * w + 1] -= float(sole_positions[3 * s + 1]) - out[3 * s + 1]
    return out


class StanceFootFeedback(LeafSystem):
    """Foot targets for the IK: the controller's, the swinging foot's corrected by the stance sole's offset (x, y).

    Pure function of its inputs (:func:`stance_from_measurement`), no state.

    .. pydrake_system::

        name: StanceFootFeedback
        input_ports:
        - foot_positions
        - sole_positions
        - support
        output_ports:
        - foot_positions
    """

    def __init__(self):
        super().__init__()
        self.foot_positions_input = self.DeclareVectorInputPort("foot_positions", 6)
        self.sole_positions_input = self.DeclareVectorInputPort("sole_positions", 6)
        self.support_input = self.DeclareVectorInputPort("support", SUPPORT_SIZE)
        # Inputs only (the default would add time: recomputed, and the IK after it, whenever time moves).
        self.foot_positions_output = self.DeclareVectorOutputPort(
            "foot_positions", 6, self._calc, prerequisites_of_calc={self.all_input_ports_ticket()})

    def _calc(self, context, output):
        output.SetFromVector(stance_from_measurement(self.foot_positions_input.Eval(context),
                                                     self.sole_positions_input.Eval(context),
                                                     self.support_input.Eval(context)))
