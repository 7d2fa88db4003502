"""Beyond the paper: the controller's targets on a sloped ground (``full_body.ground_slope_deg``).

The paper walks on flat ground.  On a plane z = tan(a) x the linear
inverted pendulum keeps its form when the COM moves parallel to the plane,
z_c = h + tan(a) x_c: the horizontal dynamics are x'' = (g / h)(x - p_x)
with h the height above the ground, whatever a (Kajita's constraint
plane).  So the regulator, the planner and the transitions work in x, y as
on flat ground, and :class:`SlopeTargets` only lifts the IK's targets onto
the plane: the desired COM to h + tan(a) x, each sole's height by
tan(a) x, and the soles pitched to the plane (-a about y: uphill, the toe
up).  The controller knows the slope, as a robot knows its terrain map.
"""

import math

from pydrake.systems.framework import LeafSystem

from ..errors import ConfigError


def com_on_slope(desired_com, k: float) -> list:
    """The COM (3, m, world) lifted onto the plane of slope ``k`` = tan(a): z + k x."""
    x, y, z = (float(v) for v in desired_com)
    return [x, y, z + k * x]


def feet_on_slope(foot_positions, k: float) -> list:
    """The soles (6: left x, y, z, right x, y, z; m, world) lifted onto the plane of slope ``k`` = tan(a)."""
    f = [float(v) for v in foot_positions]
    f[2] += k * f[0]
    f[5] += k * f[3]
    return f


def on_slope(desired_com, foot_positions, slope_rad: float):
    """(COM (3), feet (6)) lifted onto the plane z = tan(slope) x (m, world)."""
    k = math.tan(slope_rad)
    return com_on_slope(desired_com, k), feet_on_slope(foot_positions, k)


class SlopeTargets(LeafSystem):
    """The IK's COM, sole positions and sole pitches for a ground sloped by ``slope_rad`` along +x (module docstring).

    Pure function of its inputs (:func:`on_slope`); ``sole_pitch`` is
    (-slope, -slope) (rad about the world y axis, the IK's sign: positive
    toe down) plus the optional ``sole_pitch`` input (the soles' pitch
    relative to the ground, e.g. a toe-off's).

    .. pydrake_system::

        name: SlopeTargets
        input_ports:
        - desired_com
        - foot_positions
        - sole_pitch (optional)
        output_ports:
        - desired_com
        - foot_positions
        - sole_pitch
    """

    def __init__(self, slope_rad: float):
        super().__init__()
        if not (math.isfinite(slope_rad) and abs(slope_rad) < 0.5):
            raise ConfigError(f"SlopeTargets slope_rad: must be finite and below 0.5 rad, got {slope_rad}")
        self._slope = float(slope_rad)
        self._k = math.tan(self._slope)
        self.desired_com_input = self.DeclareVectorInputPort("desired_com", 3)
        self.foot_positions_input = self.DeclareVectorInputPort("foot_positions", 6)
        self.sole_pitch_input = self.DeclareVectorInputPort("sole_pitch", 2)
        self.desired_com_output = self.DeclareVectorOutputPort(
            "desired_com", 3, self._calc_com, prerequisites_of_calc={self.desired_com_input.ticket()})
        self.foot_positions_output = self.DeclareVectorOutputPort(
            "foot_positions", 6, self._calc_feet, prerequisites_of_calc={self.foot_positions_input.ticket()})
        self.sole_pitch_output = self.DeclareVectorOutputPort(
            "sole_pitch", 2, self._calc_pitch, prerequisites_of_calc={self.sole_pitch_input.ticket()})

    def _calc_pitch(self, context, output):
        extra = self.sole_pitch_input.Eval(context) if self.sole_pitch_input.HasValue(context) else (0.0, 0.0)
        output.SetFromVector([extra[0] - self._slope, extra[1] - self._slope])

    def _calc_com(self, context, output):
        output.SetFromVector(com_on_slope(self.desired_com_input.Eval(context).tolist(), self._k))

    def _calc_feet(self, context, output):
        output.SetFromVector(feet_on_slope(self.foot_positions_input.Eval(context).tolist(), self._k))
