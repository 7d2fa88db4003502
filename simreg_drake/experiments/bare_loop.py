"""The limit a walking Diagram can approach: the same walk as one plain Python loop (:func:`bare_walk`)."""

import math
import time

import numpy as np

from ..config import WalkConfig
from ..core.foot_location import iota, self_collision_transform, step_target
from ..core.gait import DOUBLE, LEFT, RIGHT, SETTLED, SINGLE, STOPPING, WALKING, GaitState, support_region_edges
from ..core.polygon import inside_edges, project_edges, sole_edges
from ..core.regulator import regulator_gains, zmp_rate
from ..core.swing import landing_radius, swing_height, swing_progress
from ..sim.results import WalkResult
from ..sim.run import FALL_DISTANCE_M, extract_events


def bare_walk(config: WalkConfig, duration_s: float) -> WalkResult:
    """The pendulum walk of :func:`~simreg_drake.models.pendulum.run_walk` as one plain Python loop.

    A re-implementation of the Diagram with the kernels of
    :mod:`simreg_drake.core` and Drake's sampling order: at each 1 kHz
    tick t_k the outputs are computed from the state at t_k and logged, the
    simulated ZMP, the gait state and the foot-target hold are updated from
    them, and the continuous parts are then advanced to t_k+1 with the new
    desired ZMP and foot targets held: the pendulum and the two
    first-order foot filters are integrated exactly (closed-form solution
    of each linear ODE with a constant input).  The IP observer is the
    pendulum's state (with the pendulum plant its correction is zero, so
    its state equals the measured one).  The run stops after the step
    where the COM is farther than :data:`~simreg_drake.sim.run.FALL_DISTANCE_M`
    from the desired ZMP or not finite, like ``run_walk``'s monitor.

    Returns a :class:`~simreg_drake.sim.results.WalkResult` whose
    ``wall_time`` is the loop alone.
    """
    c = config.validate()
    T = c.control_period_s
    n_ticks = int(round(duration_s / T))
    toe, heel, side = c.sole_toe_m, c.sole_heel_m, c.sole_side_m
    omega2 = c.gravity_mps2 / c.com_height_m
    w = math.sqrt(omega2)
    kx = tuple(float(v) for v in regulator_gains(omega2, c.poles_x))
    ky = tuple(float(v) for v in regulator_gains(omega2, c.poles_y))
    # Exact one-tick transition of p'' = w^2 (p - p_Z) with p_Z held.
    ch, sh = math.cosh(w * T), math.sinh(w * T)
    # Exact one-tick transition of the cascade y1' = (u - y1)/tau, y2' = (y1 - y2)/tau, u held.
    e = math.exp(-T / c.filter_tau_s)
    te = (T / c.filter_tau_s) * e
    modified = c.reading == "modified"
    lam_x, lam_y, a, ybar_off, h = c.lambda_x, c.lambda_y, c.a_m2, c.inner_boundary_offset_m, c.swing_height_m
    r_s = c.r * c.stride_m

    # State: COM [x, y, vx, vy], filters (4 + 4), simulated ZMP, gait state, target hold.
    x, y = (float(v) for v in c.initial_com_m)
    vx = vy = 0.0
    feet0 = [0.0, c.foot_y_m, 0.0, -c.foot_y_m]
    f1, f2 = list(feet0), list(feet0)
    zsx, zsy = x, y
    first = LEFT if c.first_swing_foot == "right" else RIGHT
    g = GaitState(DOUBLE, float(first), *feet0, 0.0, 0.0, 0.0, 0.0, WALKING, 0.0, 0.0)
    if c.steps == 0:
        g = g._replace(stage=SETTLED)
    else:
        px, py = g.foot_xy(first)
        g = g._replace(ref_x=px + r_s, ref_y=py)
    hold = list(feet0)

    def desired(zx, zy, gg):
        # Support vector and desired ZMP (the support polygon memoised by value).
        sup = tuple(gg.support())
        return sup, project_edges(support_region_edges(sup, toe, heel, side), zx, zy)

    sup, (zdx, zdy) = desired(zsx, zsy, g)
    log_t, log_ref, log_com, log_zs, log_zd, log_hold, log_feet, log_g, log_sup, log_obs = (
        [] for _ in range(10))
    fell = False
    k = 0
    t_wall = time.perf_counter()
    while True:
        # ---- outputs at t_k
        single = g.is_single
        walking = g.stage == WALKING
        pv = g.pivot_foot
        kk = 1 - pv
        fp = f2
        theta = 0.0
        if single:
            theta = swing_progress((fp[2 * kk], fp[2 * kk + 1]), g.kick0_xy, g.radius)
        ref_x, ref_y = g.ref_x, g.ref_y
        if modified and single and walking:
            ref_y = (1.0 - theta) * g.ref_y + theta * g.kick0_y
        touchdown = single and theta >= 1.0
        targets = [g.left_x, g.left_y, g.right_x, g.right_y]
        feet = [g.left_x, g.left_y, 0.0, g.right_x, g.right_y, 0.0]
        if single:
            # Eq. (6)-(8) for the kicking foot.
            px, py = g.foot_xy(pv)
            kfx, kfy = fp[2 * kk], fp[2 * kk + 1]
            tx = step_target(lam_x, zsx, px, kfx, iota(x, zsx, zdx))
            iota_y = iota(y, zsy, zdy)
            if iota_y < 0.0:
                sign = 1.0 if kk == LEFT else -1.0
                ty = self_collision_transform(step_target(lam_y, zsy, py, kfy, iota_y), py + sign * ybar_off,
                                              a, sign)
            else:
                ty = kfy
            targets[2 * kk], targets[2 * kk + 1] = tx, ty
            # Eq. (9)-(10) for its height.
            feet[3 * kk], feet[3 * kk + 1], feet[3 * kk + 2] = kfx, kfy, swing_height(theta, h)
        log_t.append(k * T)
        log_ref.append((ref_x, ref_y))
        log_com.append((x, y, vx, vy))
        log_zs.append((zsx, zsy))
        log_zd.append((zdx, zdy))
        log_hold.append(hold)
        log_feet.append(feet)
        log_g.append(g)
        log_sup.append(sup)
        log_obs.append((x, y, vx, vy))
        if k == n_ticks:
            break  # like the Simulator, the last sample is at t = duration with no update after it

        # ---- discrete updates at t_k (all from the state at t_k)
        if touchdown:
            nzx, nzy = zdx, zdy
        else:
            nzx = zsx + T * zmp_rate(kx, ref_x, x, vx, zsx)
            nzy = zsy + T * zmp_rate(ky, ref_y, y, vy, zsy)
        ng = g
        if single:
            if touchdown:
                ng = g.with_foot(kk, (fp[2 * kk], fp[2 * kk + 1]))._replace(
                    phase=DOUBLE, pivot=float(kk), steps_done=g.steps_done + 1)
                if ng.steps_done < c.steps:
                    lx, ly = ng.foot_xy(kk)
                    ng = ng._replace(ref_x=lx + r_s, ref_y=ly)
                else:
                    mid_x = 0.5 * (ng.left_x + ng.right_x)
                    if modified:
                        ng = ng._replace(stage=STOPPING, ref_x=mid_x, ref_y=ng.foot_xy(kk)[1])
                    else:
                        ng = ng._replace(stage=SETTLED, ref_x=mid_x, ref_y=0.5 * (ng.left_y + ng.right_y))
        elif walking:
            px, py = g.foot_xy(pv)
            sole = sole_edges(px, py, toe, heel, side)
            if inside_edges(sole, zdx, zdy) and not inside_edges(sole, g.ref_x, g.ref_y):
                kx0, ky0 = g.foot_xy(kk)
                ng = g._replace(phase=SINGLE, kick0_x=kx0, kick0_y=ky0, radius=landing_radius(px, kx0, c.stride_m))
        elif g.stage == STOPPING and math.hypot(vx, vy) < c.settle_speed_mps:
            ng = g._replace(stage=SETTLED, ref_x=0.5 * (g.left_x + g.right_x), ref_y=0.5 * (g.left_y + g.right_y))
        zsx, zsy, g, hold = nzx, nzy, ng, targets
        sup, (zdx, zdy) = desired(zsx, zsy, g)

        # ---- continuous parts over [t_k, t_k+1], inputs held
        qx, qy = x - zdx, y - zdy
        x, vx = zdx + qx * ch + vx * sh / w, qx * w * sh + vx * ch
        y, vy = zdy + qy * ch + vy * sh / w, qy * w * sh + vy * ch
        n1, n2 = [], []
        for i in range(4):
            u = hold[i]
            da, db = f1[i] - u, f2[i] - u
            n1.append(u + da * e)
            n2.append(u + db * e + da * te)
        f1, f2 = n1, n2
        k += 1
        # ---- the monitor, after the step
        if not (math.hypot(x - zdx, y - zdy) <= FALL_DISTANCE_M and math.isfinite(vx + vy)):
            fell = True
            break
    wall = time.perf_counter() - t_wall

    t = np.array(log_t)
    result = WalkResult(
        config=c, t=t, reference_com=np.array(log_ref), com_state=np.array(log_com),
        simulated_zmp=np.array(log_zs), desired_zmp=np.array(log_zd), foot_targets=np.array(log_hold),
        foot_positions=np.array(log_feet), gait_state=np.array(log_g), support=np.array(log_sup),
        sim_time=k * T, wall_time=wall, fell=fell)
    result.events = extract_events(result.t, result.gait_state)
    return result
