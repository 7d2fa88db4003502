"""The IK observer's solve (the paper's "motion rate resolver") as one compiled kernel.

:func:`ik_solve` is the whole algorithm of
:class:`~simreg_drake.blocks.ik_observer.IkObserver` (see its docstring):
damped, weighted least-squares Newton steps on the task Jacobian of the COM,
the two soles and the torso orientation, an active set on the leg joints'
limits, a trust region, quaternion integration.  The kinematics are those of
:mod:`~simreg_drake.core.kinematic_tree`; everything runs in one call, so a
control tick crosses from Python into compiled code once.

Task rows (all in metres, orientations scaled by ``orientation_length_m``):
COM 0:3, left sole orientation 3:6 and position 6:9, right sole 9:12 and
12:15, torso orientation 15:18.  The target of each orientation is a yaw
about world z, Rz(yaw) (level, facing the yaw; :func:`target_yaws` gives the
soles' own yaws and the torso their mean), times, beyond the paper, a pitch
about the frame's own y axis, Rz(yaw) Ry(pitch) (a sole on a slope: toe
down for a positive pitch; the torso's pitch is 0); the paper's walk has yaw
and pitch 0, the identity (upright, facing +x), for which the arithmetic is
exactly that of an identity target (cos 0 = 1 and sin 0 = 0 exactly, and a
zero angle skips its rotation).
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from .linear_solve import cholesky_solve, lu_solve_vector
from .kinematic_tree import KinematicTree, com_jacobian, com_position, frame_jacobian, frame_pose, poses, velocity_to_qdot
from .rotation import rotation_error_of

LEFT_SOLE, RIGHT_SOLE, TORSO = 0, 1, 2
"""Rows of :attr:`IkTasks.frame_body`."""


class IkTasks(NamedTuple):
    """The IK's task frames, free velocities, joint limits and tuning (arrays and numbers, for the kernel)."""

    frame_body: np.ndarray
    """(3,) int64: the tree bodies of the left sole, right sole and torso frames."""
    frame_R: np.ndarray
    """(3, 3, 3): each frame's orientation in its body."""
    frame_p: np.ndarray
    """(3, 3) m: each frame's origin in its body."""
    cols: np.ndarray
    """(18,) int64: the free velocities (the floating base's 6, then the 12 leg joints') in v."""
    quat_start: int
    """Index of the floating base's quaternion in q."""
    leg_q: np.ndarray
    """(12,) int64: the leg joints' positions in q (the order of ``cols[6:]``)."""
    leg_lower: np.ndarray
    """(12,) rad."""
    leg_upper: np.ndarray
    """(12,) rad."""
    joint_q: np.ndarray
    """(20,) int64: every revolute joint's position in q (the warm start keeps them all within their limits)."""
    joint_lower: np.ndarray
    """(20,) rad."""
    joint_upper: np.ndarray
    """(20,) rad."""
    tolerance_m: float
    max_iterations: int
    damping2: float
    """The damping's square (m^2)."""
    swing_weight: float
    orientation_length_m: float
    max_step_rad: float


@njit(cache=True)
def wrap_yaw(a):
    """``a`` (rad) wrapped into [-pi, pi) (compiled :func:`~simreg_drake.core.heading.wrap_angle`)."""
    if -math.pi <= a < math.pi:
        return a
    return (a + math.pi) % (2.0 * math.pi) - math.pi


@njit(cache=True)
def target_yaws(foot_yaws):
    """The orientation targets' yaws (3, rad, rows of :attr:`IkTasks.frame_body`) for the soles' ``foot_yaws``.

    ``foot_yaws`` (2, rad: left, right, about world z from +x toward +y):
    each sole its own, the torso their circular mean
    ``left + 0.5 wrap(right - left)`` (wrapped; halfway along the shorter
    arc).  (0, 0) gives exactly (0, 0, 0).
    """
    out = np.empty(3)
    out[LEFT_SOLE] = foot_yaws[0]
    out[RIGHT_SOLE] = foot_yaws[1]
    out[TORSO] = wrap_yaw(foot_yaws[0] + 0.5 * wrap_yaw(foot_yaws[1] - foot_yaws[0]))
    return out


@njit(cache=True)
def task_residual(tree, tasks, q, com_d, feet_d, cos_yaw, sin_yaw, cos_pitch, sin_pitch, cos_roll, sin_roll):
    """Task errors at q: (rows (18), com error (m), foot error (m), orientation error (rad), poses of q).

    ``cos_yaw``, ``sin_yaw``, ``cos_pitch``, ``sin_pitch``, ``cos_roll``,
    ``sin_roll`` (3): of each frame's target yaw, pitch and roll; the
    orientation error is the angle-axis vector (world) of R_d R_WF^T with
    R_d = Rz(yaw) Ry(pitch) Rx(roll).
    """
    R, p, h, o = poses(tree, q)
    com = com_position(tree, R, p)
    e = np.empty(18)
    L = tasks.orientation_length_m
    ori = 0.0
    foot = 0.0
    com_err2 = 0.0
    for i in range(3):
        e[i] = com_d[i] - com[i]
        com_err2 += e[i] * e[i]
    for k in range(3):
        R_WF, p_WF = frame_pose(R, p, tasks.frame_body[k], tasks.frame_R[k], tasks.frame_p[k])
        R_err = R_WF.T.copy()
        c, s = cos_roll[k], sin_roll[k]
        if s != 0.0 or c != 1.0:  # Rx(roll) R_WF^T first; roll 0: untouched
            for j in range(3):
                a, b = R_err[1, j], R_err[2, j]
                R_err[1, j] = c * a - s * b
                R_err[2, j] = s * a + c * b
        c, s = cos_pitch[k], sin_pitch[k]
        if s != 0.0 or c != 1.0:  # then Ry(pitch); pitch 0: untouched
            for j in range(3):
                a, b = R_err[0, j], R_err[2, j]
                R_err[0, j] = c * a + s * b
                R_err[2, j] = -s * a + c * b
        c, s = cos_yaw[k], sin_yaw[k]
        if s != 0.0 or c != 1.0:  # R_d R_WF^T with R_d = Rz(yaw); yaw 0: the identity target, untouched
            for j in range(3):
                a, b = R_err[0, j], R_err[1, j]
                R_err[0, j] = c * a - s * b
                R_err[1, j] = s * a + c * b
        w = rotation_error_of(R_err)
        row = 3 + 6 * k
        n2 = 0.0
        for i in range(3):
            e[row + i] = L * w[i]
            n2 += w[i] * w[i]
        ori = max(ori, math.sqrt(n2))
        if k < 2:
            d2 = 0.0
            for i in range(3):
                d = feet_d[3 * k + i] - p_WF[i]
                e[row + 3 + i] = d
                d2 += d * d
            foot = max(foot, math.sqrt(d2))
    return e, math.sqrt(com_err2), foot, ori, R, p, h, o


@njit(cache=True)
def task_jacobian(tree, tasks, R, p, h, o):
    """The 18 x 18 task Jacobian (rows as :func:`task_residual`'s, columns ``tasks.cols``) at the poses."""
    L = tasks.orientation_length_m
    J = np.empty((18, tasks.cols.shape[0]))
    J_com = com_jacobian(tree, R, p, h, o)
    for c in range(tasks.cols.shape[0]):
        for i in range(3):
            J[i, c] = J_com[i, tasks.cols[c]]
    for k in range(3):
        R_WF, p_WF = frame_pose(R, p, tasks.frame_body[k], tasks.frame_R[k], tasks.frame_p[k])
        Jf = frame_jacobian(tree, h, o, tasks.frame_body[k], p_WF)
        row = 3 + 6 * k
        for c in range(tasks.cols.shape[0]):
            col = tasks.cols[c]
            for i in range(3):
                J[row + i, c] = L * Jf[i, col]
            if k < 2:
                for i in range(3):
                    J[row + 3 + i, c] = Jf[3 + i, col]
    return J


@njit(cache=True)
def dls_step(tasks, q, J, e, weights):
    """Weighted damped least-squares step (free velocities) that keeps the legs within their limits.

    Active set: a leg joint whose step would cross its limit is put on the
    limit and held there while the others are solved again; then the whole
    step is scaled to at most ``max_step_rad`` (rad per leg joint and of
    the base's rotation, the base's translation over
    ``orientation_length_m``).
    """
    m, n = J.shape
    nb = 6
    Jw = np.empty((m, n))
    ew = np.empty(m)
    for i in range(m):
        ew[i] = e[i] * weights[i]
        for j in range(n):
            Jw[i, j] = J[i, j] * weights[i]
    nl = n - nb
    q_leg = np.empty(nl)
    for i in range(nl):
        q_leg[i] = q[tasks.leg_q[i]]
    free = np.ones(n, dtype=np.bool_)
    dv = np.zeros(n)
    for _ in range(nl + 1):
        idx = np.flatnonzero(free)
        nf = idx.shape[0]
        r = ew.copy()
        for j in range(n):
            if not free[j]:
                for i in range(m):
                    r[i] -= Jw[i, j] * dv[j]
        H = np.empty((nf, nf))
        g = np.empty(nf)
        for a in range(nf):
            ja = idx[a]
            s = 0.0
            for i in range(m):
                s += Jw[i, ja] * r[i]
            g[a] = s
            for b in range(a, nf):
                jb = idx[b]
                s = 0.0
                for i in range(m):
                    s += Jw[i, ja] * Jw[i, jb]
                H[a, b] = s
                H[b, a] = s
            H[a, a] += tasks.damping2
        x, ok = cholesky_solve(H, g)
        if not ok:  # not positive definite to working precision (never with the damping): pivot instead
            x, ok = lu_solve_vector(H, g)
        for a in range(nf):
            dv[idx[a]] = x[a]
        crossed = False
        for i in range(nl):
            if free[nb + i]:
                new = q_leg[i] + dv[nb + i]
                if new > tasks.leg_upper[i] or new < tasks.leg_lower[i]:
                    crossed = True
        if not crossed:
            break
        # Put each joint that would cross a limit on it and hold it there.
        for i in range(nl):
            if free[nb + i]:
                new = q_leg[i] + dv[nb + i]
                if new > tasks.leg_upper[i] or new < tasks.leg_lower[i]:
                    dv[nb + i] = min(max(new, tasks.leg_lower[i]), tasks.leg_upper[i]) - q_leg[i]
                    free[nb + i] = False
    # Scale the whole step (toward q, so still within the limits) to a trust region.
    biggest_leg = 0.0
    for i in range(nl):
        biggest_leg = max(biggest_leg, abs(dv[nb + i]))
    biggest_rotation = max(abs(dv[0]), abs(dv[1]), abs(dv[2]))
    biggest_translation = max(abs(dv[3]), abs(dv[4]), abs(dv[5])) / tasks.orientation_length_m
    biggest = max(biggest_leg, biggest_rotation, biggest_translation)
    if biggest > tasks.max_step_rad:
        dv *= tasks.max_step_rad / biggest
    return dv


@njit(cache=True)
def integrate(tree, tasks, q, dv_free):
    """q advanced by the velocity step (the quaternion by its rate, renormalised; the legs within their limits)."""
    dv = np.zeros(tree.nv)
    for c in range(tasks.cols.shape[0]):
        dv[tasks.cols[c]] = dv_free[c]
    q_new = q + velocity_to_qdot(tree, q, dv)
    k = tasks.quat_start
    n = math.sqrt(q_new[k] ** 2 + q_new[k + 1] ** 2 + q_new[k + 2] ** 2 + q_new[k + 3] ** 2)
    for i in range(4):
        q_new[k + i] /= n
    for i in range(tasks.leg_q.shape[0]):
        j = tasks.leg_q[i]
        q_new[j] = min(max(q_new[j], tasks.leg_lower[i]), tasks.leg_upper[i])
    return q_new


@njit(cache=True)
def ik_solve(tree, tasks, q_start, com_d, feet_d, left_grounded, right_grounded, yaws, pitches, rolls):
    """The IK from ``q_start``: [q (nq), com error (m), foot error (m), orientation error (rad)].

    ``com_d`` (3, m) and ``feet_d`` (6, m: left x, y, z, right x, y, z) the
    targets, ``yaws`` (3, rad: left sole, right sole, torso, as
    :func:`target_yaws` gives them), ``pitches`` and ``rolls`` (3, rad, the same rows)
    the orientation targets Rz(yaw) Ry(pitch) Rx(roll) (zeros: the paper's identity); a sole that is not grounded while the other is weighs
    ``swing_weight``.  At most ``max_iterations`` steps, stopping when every
    position error is below ``tolerance_m`` and every orientation error
    below ``tolerance_m / orientation_length_m``, or when a step gains less
    than 1 % (a stalled, unreachable target).  Non-finite targets or start:
    q_start with infinite errors.
    """
    nq = q_start.shape[0]
    out = np.empty(nq + 3)
    q = q_start.copy()
    if not (np.all(np.isfinite(com_d)) and np.all(np.isfinite(feet_d)) and np.all(np.isfinite(yaws))
            and np.all(np.isfinite(pitches)) and np.all(np.isfinite(rolls)) and np.all(np.isfinite(q))):
        out[:nq] = q
        out[nq:] = np.inf
        return out
    w = np.ones(18)
    if right_grounded and not left_grounded:
        w[6:9] = tasks.swing_weight    # the left sole swings
    elif left_grounded and not right_grounded:
        w[12:15] = tasks.swing_weight  # the right sole swings
    cos_yaw = np.empty(3)
    sin_yaw = np.empty(3)
    cos_pitch = np.empty(3)
    sin_pitch = np.empty(3)
    cos_roll = np.empty(3)
    sin_roll = np.empty(3)
    for k in range(3):
        cos_yaw[k] = math.cos(yaws[k])
        sin_yaw[k] = math.sin(yaws[k])
        cos_pitch[k] = math.cos(pitches[k])
        sin_pitch[k] = math.sin(pitches[k])
        cos_roll[k] = math.cos(rolls[k])
        sin_roll[k] = math.sin(rolls[k])
    tol = tasks.tolerance_m
    tol_ori = tol / tasks.orientation_length_m
    previous = np.inf
    com_err = foot_err = ori_err = np.inf
    for it in range(tasks.max_iterations + 1):
        e, com_err, foot_err, ori_err, R, p, h, o = task_residual(tree, tasks, q, com_d, feet_d, cos_yaw, sin_yaw,
                                                                 cos_pitch, sin_pitch, cos_roll, sin_roll)
        if (com_err < tol and foot_err < tol and ori_err < tol_ori) or it == tasks.max_iterations:
            break
        # Stalled on an unreachable target: more iterations this tick gain nothing.
        cost = 0.0
        for i in range(18):
            cost += (e[i] * w[i]) ** 2
        cost = math.sqrt(cost)
        if cost > 0.99 * previous:
            break
        previous = cost
        J = task_jacobian(tree, tasks, R, p, h, o)
        dv = dls_step(tasks, q, J, e, w)
        q_new = integrate(tree, tasks, q, dv)
        if not np.all(np.isfinite(q_new)):  # cannot happen with finite data; never publish NaN
            break
        q = q_new
    out[:nq] = q
    out[nq] = com_err
    out[nq + 1] = foot_err
    out[nq + 2] = ori_err
    return out


@njit(cache=True)
def warm_start(tasks, q, q_prev):
    """The tick's first guess: q + (q - q_prev), the last two solutions extrapolated (within the limits)."""
    start = 2.0 * q - q_prev
    k = tasks.quat_start
    n = math.sqrt(start[k] ** 2 + start[k + 1] ** 2 + start[k + 2] ** 2 + start[k + 3] ** 2)
    for i in range(4):
        start[k + i] /= n
    for i in range(tasks.joint_q.shape[0]):
        j = tasks.joint_q[i]
        start[j] = min(max(start[j], tasks.joint_lower[i]), tasks.joint_upper[i])
    return start


@njit(cache=True)
def ik_tick(tree_fields, tasks_fields, q_and_prev, com_d, feet_d, left_grounded, right_grounded, foot_yaws,
            foot_pitches, foot_rolls):
    """:func:`ik_solve` from the :func:`warm_start` of the last two solutions ``q_and_prev`` = [q, q_prev]:
    the IK's one call a control tick.

    ``foot_yaws`` (2, rad: left, right sole): the targets' yaws are their
    :func:`target_yaws` (zeros: the paper's identity targets); ``foot_pitches``
    and ``foot_rolls`` (2, rad: left, right sole) their pitches and rolls (the torso's 0).

    ``tree_fields`` and ``tasks_fields``: the :class:`~simreg_drake.core.kinematic_tree.KinematicTree`
    and the :class:`IkTasks` as plain tuples (``tuple(tree)``): numba reads a
    plain tuple's types in C, a NamedTuple's in Python (5 against 12 us a call).
    """
    tree = KinematicTree(*tree_fields)
    tasks = IkTasks(*tasks_fields)
    nq = tree.nq
    start = warm_start(tasks, q_and_prev[:nq], q_and_prev[nq:])
    pitches = np.zeros(3)
    pitches[LEFT_SOLE] = foot_pitches[0]
    pitches[RIGHT_SOLE] = foot_pitches[1]
    rolls = np.zeros(3)
    rolls[LEFT_SOLE] = foot_rolls[0]
    rolls[RIGHT_SOLE] = foot_rolls[1]
    return ik_solve(tree, tasks, start, com_d, feet_d, left_grounded, right_grounded, target_yaws(foot_yaws), pitches,
                    rolls)
