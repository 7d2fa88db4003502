"""Speed- and acceleration-bounded foot trajectories (beyond the paper, for the full-body model).

The paper smooths the jumping foot targets of eq. (6) with 1/(0.02 s + 1)^2:
a jump of a stride starts with an acceleration of stride / tau^2 (250 m/s^2
for 0.1 m) and peaks near 2 m/s, which a real leg cannot follow (on mighty
it asks the hips for ten times their stall torque, and the swinging leg's
reaction moves the ZMP by decimetres).  :class:`BoundedFootTrajectory`
drives each foot toward its target along a straight line with the speed
and the acceleration bounded, coming to rest on the target: the shortest
motion a leg with bounded torque can make.
"""

import math

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from ..errors import ConfigError


def bounded_step(position, velocity, target, max_speed: float, max_accel: float, period: float):
    """One control tick of the bounded trajectory for one 2-D point: (new position, new velocity).

    The desired velocity points at the target with the largest speed that
    can still stop on it at ``max_accel`` (min(max_speed, sqrt(2 a d)));
    the velocity moves toward it by at most ``max_accel * period``.  When
    the step would pass the target the point stops on it.  Plain floats in
    and out (tuples), SI units.
    """
    px, py = position
    vx, vy = velocity
    ex, ey = target[0] - px, target[1] - py
    d = math.hypot(ex, ey)
    if d > 0.0:
        s = min(max_speed, math.sqrt(2.0 * max_accel * d))
        wx, wy = ex / d * s, ey / d * s
    else:
        wx = wy = 0.0
    ax, ay = (wx - vx) / period, (wy - vy) / period
    a = math.hypot(ax, ay)
    if a > max_accel:
        ax, ay = ax * max_accel / a, ay * max_accel / a
    vx, vy = vx + ax * period, vy + ay * period
    nx, ny = px + vx * period, py + vy * period
    # Arrived (the step reaches or passes the target): stop exactly on it.
    if d <= max(math.hypot(vx, vy) * period, 1e-12) or (target[0] - nx) * ex + (target[1] - ny) * ey < 0.0:
        return (float(target[0]), float(target[1])), (0.0, 0.0)
    return (nx, ny), (vx, vy)


class BoundedFootTrajectory(LeafSystem):
    """Foot positions following the foot targets with bounded speed and acceleration.

    Replaces :class:`~simreg_drake.blocks.low_pass_filter.FootTargetFilter` (same
    ports) when ``foot_max_speed_mps`` and ``foot_max_accel_mps2`` are set.
    ``size`` channels in (x, y) pairs, one pair per foot (m, world).
    Discrete state: the positions (the output, a state output port) and
    the velocities, updated every ``period_s``.

    .. pydrake_system::

        name: BoundedFootTrajectory
        input_ports:
        - foot_targets
        output_ports:
        - filtered_foot_positions
    """

    def __init__(self, period_s: float, max_speed_mps: float, max_accel_mps2: float, size: int = 4):
        super().__init__()
        for name, v in (("period_s", period_s), ("max_speed_mps", max_speed_mps),
                        ("max_accel_mps2", max_accel_mps2)):
            if not (math.isfinite(v) and v > 0):
                raise ConfigError(f"BoundedFootTrajectory {name}: must be > 0, got {v}")
        if size % 2:
            raise ConfigError(f"BoundedFootTrajectory size: must be even (x, y pairs), got {size}")
        self._period, self._vmax, self._amax, self._n = period_s, max_speed_mps, max_accel_mps2, size
        self.foot_targets_input = self.DeclareVectorInputPort("foot_targets", size)
        self._position_index = self.DeclareDiscreteState(BasicVector(np.zeros(size)))
        self._velocity_index = self.DeclareDiscreteState(BasicVector(np.zeros(size)))
        self.filtered_foot_positions_output = self.DeclareStateOutputPort("filtered_foot_positions",
                                                                          self._position_index)
        self.DeclarePeriodicDiscreteUpdateEvent(period_s, 0.0, self._update)

    def set_steady_output(self, context, value) -> None:
        """Puts every foot at rest on ``value`` in this system's (sub)context."""
        context.get_mutable_discrete_state(self._position_index).SetFromVector(np.asarray(value, dtype=float))
        context.get_mutable_discrete_state(self._velocity_index).SetFromVector(np.zeros(self._n))

    def _update(self, context, discrete_state):
        p = context.get_discrete_state(self._position_index).get_value().tolist()
        v = context.get_discrete_state(self._velocity_index).get_value().tolist()
        t = self.foot_targets_input.Eval(context).tolist()
        p_new, v_new = p[:], v[:]
        for k in range(0, self._n, 2):
            (p_new[k], p_new[k + 1]), (v_new[k], v_new[k + 1]) = bounded_step(
                (p[k], p[k + 1]), (v[k], v[k + 1]), (t[k], t[k + 1]), self._vmax, self._amax, self._period)
        # A foot at rest on its target (most ticks for the standing foot, all of them standing) writes nothing.
        if p_new != p:
            discrete_state.get_mutable_vector(self._position_index).SetFromVector(p_new)
        if v_new != v:
            discrete_state.get_mutable_vector(self._velocity_index).SetFromVector(v_new)
