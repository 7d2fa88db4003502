"""The inverse-dynamics feed-forward's tick as one compiled kernel (beyond the paper, ``full_body.feedforward``).

:func:`feedforward_update` is the whole discrete update of
:class:`~simreg_drake.extensions.feedforward.InverseDynamicsFeedForward`
(see its docstring for the method): the desired motion's velocity and
acceleration resolved through the task Jacobian, its inverse dynamics, the
ground wrenches of the grounded soles with their centres of pressure kept
within what the soles and the ankle motors hold, the joint torques, and the
angular momentum's ZMP offset.  Kinematics and dynamics come from
:mod:`~simreg_drake.core.kinematic_tree`.

The update's memory x (the system's discrete state but its outputs):
[task (9: desired COM, left sole, right sole; m), task rate (9, m/s), L (3,
kg m^2/s, about the COM), dL/dt (3, filtered), ticks seen (1)]; the update
returns [the next memory (25), actuation (nu, N m), ZMP offset (2, m)].
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .gait import Support
from .linear_solve import lu_solve, lu_solve_vector
from .kinematic_tree import (KinematicTree, _point_acceleration, accelerations, angular_momentum, body_coms, com_jacobian,
                             com_position, frame_jacobian, frame_pose, inverse_dynamics, poses, velocities)

TASK_SIZE = 9
"""Desired COM (3) and sole positions (6)."""
MEMORY_SIZE = 25
"""The update's memory: task, task rate, L, dL/dt, ticks seen."""
_LEFT_DOWN, _RIGHT_DOWN = Support._fields.index("left_down"), Support._fields.index("right_down")
_LEFT_YAW, _RIGHT_YAW = Support._fields.index("left_yaw"), Support._fields.index("right_yaw")


class FeedForwardModel(NamedTuple):
    """The feed-forward's constants (arrays and numbers, for the kernel); SI units."""

    frame_body: np.ndarray
    """(3,) int64: the tree bodies of the left sole, right sole and torso frames."""
    frame_R: np.ndarray
    """(3, 3, 3): each frame's orientation in its body."""
    frame_p: np.ndarray
    """(3, 3) m: each frame's origin in its body."""
    cols: np.ndarray
    """(18,) int64: the task Jacobian's columns in v (the floating base's 6, the 12 leg joints')."""
    base: np.ndarray
    """(6,) int64: the floating base's velocities in v."""
    actuated: np.ndarray
    """(nu,) int64: each actuator's velocity in v (the actuation matrix's rows)."""
    effort_limits: np.ndarray
    """(nu,) N m."""
    sole: np.ndarray
    """(3,) m: the real sole's reach from its frame: toe, heel, side."""
    cop_box: np.ndarray
    """(3,) m: the same, ``cop_margin_m`` inside."""
    ankle_limits: np.ndarray
    """(2, 2) N m: per foot, the usable ankle pitch and roll torques."""
    wrench_weights: np.ndarray
    """(12,): the double-support least squares' weights (moments over ``moment_length_m``)."""
    period_s: float
    momentum_filter: float
    """The first-order filter's gain on dL/dt per tick (period / time constant, at most 1)."""
    ik_tolerance_m: float
    weight_n: float
    """m g (N)."""


@njit(cache=True)
def _task_jacobians(tree, model, R, p, h, o):
    """(J (18, 18) on the task columns, J_left (6, nv), J_right (6, nv), left sole (3,), right sole (3,) m)."""
    nc = model.cols.shape[0]
    J = np.empty((18, nc))
    J_com = com_jacobian(tree, R, p, h, o)
    _, p_L = frame_pose(R, p, model.frame_body[0], model.frame_R[0], model.frame_p[0])
    _, p_R = frame_pose(R, p, model.frame_body[1], model.frame_R[1], model.frame_p[1])
    _, p_B = frame_pose(R, p, model.frame_body[2], model.frame_R[2], model.frame_p[2])
    J_L = frame_jacobian(tree, h, o, model.frame_body[0], p_L)
    J_R = frame_jacobian(tree, h, o, model.frame_body[1], p_R)
    J_B = frame_jacobian(tree, h, o, model.frame_body[2], p_B)
    for c in range(nc):
        col = model.cols[c]
        for i in range(3):
            J[i, c] = J_com[i, col]
            J[15 + i, c] = J_B[i, col]
        for i in range(6):
            J[3 + i, c] = J_L[i, col]
            J[9 + i, c] = J_R[i, col]
    return J, J_L, J_R, p_L, p_R


@njit(cache=True)
def _task_bias(tree, model, R, p, w, alpha, ao, p_L, p_R):
    """(18,) J-dot v of the task rows (COM, left sole rotational and translational, right sole, torso rotational)."""
    b = np.zeros(18)
    c = body_coms(tree, R, p)
    a = np.empty(3)
    total = 0.0
    for i in range(tree.parent.shape[0]):
        m = tree.mass[i]
        if m > 0.0:
            total += m
            _point_acceleration(alpha, ao, w, p, i, c[i], a)
            for j in range(3):
                b[j] += m * a[j]
    for j in range(3):
        b[j] /= total
    left, right, torso = model.frame_body[0], model.frame_body[1], model.frame_body[2]
    for j in range(3):
        b[3 + j] = alpha[left, j]
        b[9 + j] = alpha[right, j]
        b[15 + j] = alpha[torso, j]
    _point_acceleration(alpha, ao, w, p, left, p_L, a)
    for j in range(3):
        b[6 + j] = a[j]
    _point_acceleration(alpha, ao, w, p, right, p_R, a)
    for j in range(3):
        b[12 + j] = a[j]
    return b


@njit(cache=True)
def _task_vector(x9):
    """The 18 task rows of 9 task positions (or rates): the orientation rows zero."""
    t = np.zeros(18)
    t[0:3] = x9[0:3]
    t[6:9] = x9[3:6]
    t[12:15] = x9[6:9]
    return t


@njit(cache=True)
def _clamp(x, lo, hi):
    return min(max(x, lo), hi)


@njit(cache=True)
def cop_limits(model, k, normal_force_n):
    """(toe, heel, side) reach (m) of foot k's centre of pressure: the sole's margin box, the ankle's torque."""
    toe, heel, side = model.cop_box[0], model.cop_box[1], model.cop_box[2]
    if normal_force_n > 1e-6:
        pitch, roll = model.ankle_limits[k, 0], model.ankle_limits[k, 1]
        toe = min(toe, pitch / normal_force_n)
        heel = min(heel, pitch / normal_force_n)
        side = min(side, roll / normal_force_n)
    return toe, heel, side


@njit(cache=True)
def _moment(dx, dy, dz, F):
    """(dx, dy, dz) x F."""
    m = np.empty(3)
    m[0] = dy * F[2] - dz * F[1]
    m[1] = dz * F[0] - dx * F[2]
    m[2] = dx * F[1] - dy * F[0]
    return m


@njit(cache=True)
def clamp_in_sole(cx, cy, px, py, yaw, toe, heel, side):
    """(cx, cy) moved into the sole rectangle around (px, py) turned by ``yaw`` (rad): [-heel, toe] along the
    sole, [-side, side] across it (m, world).  At yaw 0 the world-axis clamp (bit for bit)."""
    if yaw == 0.0:
        return _clamp(cx, px - heel, px + toe), _clamp(cy, py - side, py + side)
    c, s = math.cos(yaw), math.sin(yaw)
    dx, dy = cx - px, cy - py
    u = _clamp(c * dx + s * dy, -heel, toe)
    w = _clamp(-s * dx + c * dy, -side, side)
    return px + c * u - s * w, py + s * u + c * w


@njit(cache=True)
def clip_cop(model, k, sole_W, wrench, yaw=0.0):
    """The single-support sole wrench [moment (3), force (3)] with its centre of pressure within :func:`cop_limits`
    (the sole turned by ``yaw``, rad)."""
    M, F = wrench[0:3], wrench[3:6]
    if F[2] <= 1e-6:
        return wrench
    px, py, pz = sole_W[0], sole_W[1], sole_W[2]
    cx = px + (-M[1] - pz * F[0]) / F[2]
    cy = py + (M[0] - pz * F[1]) / F[2]
    toe, heel, side = cop_limits(model, k, F[2])
    kx, ky = clamp_in_sole(cx, cy, px, py, yaw, toe, heel, side)
    if kx == cx and ky == cy:
        return wrench
    out = np.empty(6)
    out[0:3] = _moment(kx - px, ky - py, -pz, F)
    out[2] = M[2]
    out[3:6] = F
    return out


@njit(cache=True)
def double_support_wrench(model, J_left, J_right, soles, base_force, zmp, yaws=np.zeros(2)):
    """Both sole wrenches (12) balancing the base, nearest to a split after the desired ZMP (x, y, m).

    Each foot's share falls with the desired ZMP's distance from its sole
    (the nearest point of the sole's rectangle); each centre of pressure
    follows the ZMP's offset from the feet's weighted midpoint, within
    :func:`cop_limits`; the weighted least-squares correction then balances
    ``base_force`` exactly.
    """
    nb = model.base.shape[0]
    A = np.empty((6, 12))
    for i in range(6):
        for j in range(nb):
            A[j, i] = J_left[i, model.base[j]]
            A[j, 6 + i] = J_right[i, model.base[j]]
    F = lu_solve_vector(A[:, 0:6].copy(), base_force)[0][3:6]  # the total force (the same on either foot)
    toe, heel, side = model.sole[0], model.sole[1], model.sole[2]
    d = np.empty(2)
    for k in range(2):
        nx, ny = clamp_in_sole(zmp[0], zmp[1], soles[k, 0], soles[k, 1], yaws[k], toe, heel, side)
        d[k] = math.hypot(zmp[0] - nx, zmp[1] - ny)
    total = d[0] + d[1]
    s0, s1 = (0.5, 0.5) if total <= 1e-12 else (d[1] / total, d[0] / total)
    ox = zmp[0] - (s0 * soles[0, 0] + s1 * soles[1, 0])
    oy = zmp[1] - (s0 * soles[0, 1] + s1 * soles[1, 1])
    preferred = np.empty(12)
    for k in range(2):
        Fk = (s0 if k == 0 else s1) * F
        t, hh, sd = cop_limits(model, k, Fk[2])
        cx, cy = clamp_in_sole(soles[k, 0] + ox, soles[k, 1] + oy, soles[k, 0], soles[k, 1], yaws[k], t, hh, sd)
        preferred[6 * k:6 * k + 3] = _moment(cx - soles[k, 0], cy - soles[k, 1], -soles[k, 2], Fk)
        preferred[6 * k + 3:6 * k + 6] = Fk
    W = model.wrench_weights
    G = np.zeros((6, 6))
    r = base_force.copy()
    for i in range(6):
        for j in range(12):
            r[i] -= A[i, j] * preferred[j]
            for k in range(i + 1):
                G[i, k] += A[i, j] * W[j] * A[k, j]
    for i in range(6):
        for k in range(i):
            G[k, i] = G[i, k]
    correction = lu_solve_vector(G, r)[0]
    out = preferred.copy()
    for j in range(12):
        s = 0.0
        for i in range(6):
            s += A[i, j] * correction[i]
        out[j] += W[j] * s
    return out


@njit(cache=True)
def feedforward_update(tree_fields, model_fields, x, desired_com, foot_positions, q, support, zmp, ik_error):
    """[the next memory, actuation, ZMP offset] (see the module docstring): the update of one tick.

    From the memory ``x`` and the system's inputs as they come: ``desired_com``
    (3, m) and ``foot_positions`` (6, m; the task), the IK's pose ``q``,
    ``support`` (a :class:`~simreg_drake.core.gait.Support` vector: its
    grounded flags), the desired ``zmp`` (2, m) and ``ik_error`` (the IK's
    COM and sole residuals, m).  ``tree_fields`` and ``model_fields``: the
    :class:`~simreg_drake.core.kinematic_tree.KinematicTree` and the
    :class:`FeedForwardModel` as plain tuples (``tuple(tree)``): numba reads a
    plain tuple's types in C, a NamedTuple's in Python (5 against 12 us a call).
    """
    task = np.empty(9)
    task[0:3] = desired_com
    task[3:9] = foot_positions
    yaws = np.zeros(2)
    if len(support) > _RIGHT_YAW:  # the soles' yaws (walk-anywhere); 0 in the paper's walk
        yaws[0], yaws[1] = support[_LEFT_YAW], support[_RIGHT_YAW]
    return _feedforward_update(KinematicTree(*tree_fields), FeedForwardModel(*model_fields), x, task, q,
                               support[_LEFT_DOWN] > 0.5, support[_RIGHT_DOWN] > 0.5, zmp, ik_error.max(), yaws)


@njit(cache=True)
def _feedforward_update(tree, model, x, task, q, left_grounded, right_grounded, zmp, ik_error_m, yaws):
    T = model.period_s
    nu = model.actuated.shape[0]
    u0 = MEMORY_SIZE
    seen = x[24]
    rate = (task - x[0:9]) / T if seen >= 1 else np.zeros(9)
    accel = (rate - x[9:18]) / T if seen >= 2 else np.zeros(9)
    R, p, h, o = poses(tree, q)
    J, J_left, J_right, p_L, p_R = _task_jacobians(tree, model, R, p, h, o)
    soles = np.empty((2, 3))
    for i in range(3):
        soles[0, i], soles[1, i] = p_L[i], p_R[i]
    nv = tree.nv
    v = np.zeros(nv)
    a = np.zeros(nv)
    nc = model.cols.shape[0]
    J_inv, ok = lu_solve(J, np.eye(nc))
    if ok:  # else (singular): gravity only
        t = _task_vector(rate)
        for c in range(nc):
            s = 0.0
            for j in range(nc):
                s += J_inv[c, j] * t[j]
            v[model.cols[c]] = s
        w, vo = velocities(tree, R, p, h, o, v)
        alpha, ao = accelerations(tree, p, h, o, w, v, np.zeros(nv))
        t = _task_vector(accel) - _task_bias(tree, model, R, p, w, alpha, ao, p_L, p_R)
        for c in range(nc):
            s = 0.0
            for j in range(nc):
                s += J_inv[c, j] * t[j]
            a[model.cols[c]] = s
    # Where the IK falls short of its targets (a leg at its reach), its pose does not follow the task
    # signals and their derivatives do not apply: gravity only.
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(a))) or ik_error_m > model.ik_tolerance_m:
        v[:] = 0.0
        a[:] = 0.0
    w, vo = velocities(tree, R, p, h, o, v)
    alpha, ao = accelerations(tree, p, h, o, w, v, a)
    tau = inverse_dynamics(tree, R, p, h, o, w, alpha, ao, a)
    base_force = np.empty(model.base.shape[0])
    for j in range(model.base.shape[0]):
        base_force[j] = tau[model.base[j]]
    contact = tau.copy()  # tau - J_c^T wrench
    if left_grounded and right_grounded:
        wrench = double_support_wrench(model, J_left, J_right, soles, base_force, zmp, yaws)
        for k in range(2):
            Jk = J_left if k == 0 else J_right
            for i in range(nv):
                s = 0.0
                for r in range(6):
                    s += Jk[r, i] * wrench[6 * k + r]
                contact[i] -= s
    else:
        k = 0 if left_grounded else 1
        Jk = J_left if k == 0 else J_right
        A = np.empty((6, 6))
        for r in range(6):
            for j in range(6):
                A[j, r] = Jk[r, model.base[j]]
        wrench = clip_cop(model, k, p_L if k == 0 else p_R, lu_solve_vector(A, base_force)[0], yaws[k])
        for i in range(nv):
            s = 0.0
            for r in range(6):
                s += Jk[r, i] * wrench[r]
            contact[i] -= s
    u = np.empty(nu)
    for i in range(nu):
        u[i] = contact[model.actuated[i]]
    if np.all(np.isfinite(u)):
        for i in range(nu):
            u[i] = _clamp(u[i], -model.effort_limits[i], model.effort_limits[i])
    else:
        u[:] = 0.0
    com = com_position(tree, R, p)
    L = angular_momentum(tree, R, p, w, vo, com)
    if seen >= 2:
        Ldot = x[21:24] + model.momentum_filter * ((L - x[18:21]) / T - x[21:24])
    else:
        Ldot = np.zeros(3)
    ox, oy = Ldot[1] / model.weight_n, -Ldot[0] / model.weight_n
    if not (math.isfinite(ox) and math.isfinite(oy)):
        ox = oy = 0.0
    out = np.empty(MEMORY_SIZE + nu + 2)
    out[0:9] = task
    out[9:18] = rate
    out[18:21] = L
    out[21:24] = Ldot
    out[u0:u0 + nu] = u
    out[u0 + nu] = ox
    out[u0 + nu + 1] = oy
    out[24] = min(seen + 1.0, 3.0)
    return out
