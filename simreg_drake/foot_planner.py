"""Foot location from the simulated ZMP (section II-B, eq. 6-8)."""

import math

import numpy as np
from pydrake.systems.framework import LeafSystem

from . import gait_state as gs
from .config import WalkConfig
from .kernels import iota, self_collision_transform, step_target


def plan_kicking_foot(config: WalkConfig, com, zmp_sim, zmp_des, pivot_xy, foot_xy, kicking_left: bool):
    """Desired horizontal position (x, y) of the kicking foot, eq. (6)-(8).

    Per axis, when iota (eq. 7) < 0 the target is lambda * x~_Z +
    (1 - lambda) * x_S (eq. 6), otherwise the foot's current position.  The
    lateral target is then kept on the kicking foot's side of the inner
    boundary y-bar = y_S +- inner_boundary_offset_m by eq. (8) (+ for the
    left leg, - for the right).  Eq. (8) acts only when a lateral step is
    commanded: applied to a held foot it would push it outward every tick.
    With ``max_foot_lag_m`` > 0 (not in the paper; mighty's legs need it)
    the x target is never more than that behind the COM.
    """
    return np.array(_plan_xy(config, float(com[0]), float(com[1]), float(zmp_sim[0]), float(zmp_sim[1]),
                             float(zmp_des[0]), float(zmp_des[1]), float(pivot_xy[0]), float(pivot_xy[1]),
                             float(foot_xy[0]), float(foot_xy[1]), kicking_left))


def _plan_xy(config, cx, cy, sx, sy, dx, dy, px, py, fx, fy, kicking_left):
    """:func:`plan_kicking_foot` on plain floats (com, simulated ZMP, desired ZMP, pivot, foot)."""
    x = step_target(config.lambda_x, sx, px, fx, iota(cx, sx, dx))
    if config.max_foot_lag_m > 0.0:
        # Beyond the paper: a leg reaches only so far behind the hip, so a
        # held kicking foot is drawn along once the COM leaves it that far behind.
        x = max(x, cx - config.max_foot_lag_m)
    iota_y = iota(cy, sy, dy)
    if iota_y < 0.0:
        sign = 1.0 if kicking_left else -1.0
        y_prime = step_target(config.lambda_y, sy, py, fy, iota_y)
        y_bar = py + sign * config.inner_boundary_offset_m
        y = self_collision_transform(y_prime, y_bar, config.a_m2, sign)
    else:
        y = fy
    return x, y


class FootPlanner(LeafSystem):
    """Unfiltered desired foot positions d p_L, d p_R (m, world x/y), eq. (6)-(8).

    Feet on the ground keep their standing position; the kicking foot in
    single support goes where :func:`plan_kicking_foot` says.

    .. pydrake_system::

        name: FootPlanner
        input_ports:
        - com_state
        - simulated_zmp
        - desired_zmp
        - gait_state
        - filtered_foot_positions
        output_ports:
        - foot_targets
    """

    def __init__(self, config: WalkConfig):
        super().__init__()
        self._cfg = config.validate()
        self.com_state_input = self.DeclareVectorInputPort("com_state", 4)
        self.simulated_zmp_input = self.DeclareVectorInputPort("simulated_zmp", 2)
        self.desired_zmp_input = self.DeclareVectorInputPort("desired_zmp", 2)
        self.gait_state_input = self.DeclareVectorInputPort("gait_state", gs.SIZE)
        self.filtered_foot_positions_input = self.DeclareVectorInputPort("filtered_foot_positions", 4)
        self.foot_targets_output = self.DeclareVectorOutputPort(
            "foot_targets", 4, self._calc_foot_targets,
            prerequisites_of_calc={p.ticket() for p in (
                self.com_state_input, self.simulated_zmp_input, self.desired_zmp_input,
                self.gait_state_input, self.filtered_foot_positions_input)})

    def _calc_foot_targets(self, context, output):
        g = self.gait_state_input.Eval(context).tolist()
        targets = g[gs.LEFT_X:gs.RIGHT_Y + 1]
        if gs.is_single(g):
            k = gs.kicking(g)
            p = 1 - k
            feet = self.filtered_foot_positions_input.Eval(context).tolist()
            com = self.com_state_input.Eval(context).tolist()
            sx, sy = self.simulated_zmp_input.Eval(context).tolist()
            dx, dy = self.desired_zmp_input.Eval(context).tolist()
            targets[2 * k:2 * k + 2] = _plan_xy(
                self._cfg, com[0], com[1], sx, sy, dx, dy, g[gs.LEFT_X + 2 * p], g[gs.LEFT_Y + 2 * p],
                feet[2 * k], feet[2 * k + 1], k == gs.LEFT)
            if self._cfg.land_on_circle:
                targets[2 * k:2 * k + 2] = within_landing_circle(
                    targets[2 * k], targets[2 * k + 1], g[gs.KICK0_X], g[gs.KICK0_Y], g[gs.RADIUS])
        output.SetFromVector(targets)


def within_landing_circle(x: float, y: float, x0: float, y0: float, radius: float) -> list:
    """Beyond the paper (``land_on_circle``): (x, y) moved onto the landing circle of eq. (10) if outside it.

    The circle is centred on p_K0 = (x0, y0) with the landing radius; the
    point is put a hair (1e-9 relative) outside it so that a foot resting on
    it has theta = 1 despite rounding.  Plain floats, m.
    """
    dx, dy = x - x0, y - y0
    d = math.hypot(dx, dy)
    reach = radius * (1.0 + 1e-9)
    if d <= reach or d == 0.0:
        return [x, y]
    return [x0 + dx * reach / d, y0 + dy * reach / d]
