"""Compiled kinematics and dynamics of a tree of rigid bodies: a quaternion floating base, revolute and weld joints.

The IK observer and the inverse-dynamics feed-forward need, every 1 kHz tick,
the poses, the Jacobians, the bias accelerations, the inverse dynamics and the
angular momentum of mighty.  Through pybind each of Drake's ``MultibodyPlant``
calls costs 10 - 70 us; these kernels (numba, compiled once and cached on
disk) compute the same quantities from the model's constants in a few
microseconds.  :func:`~simreg_drake.plants.kinematic_model.kinematic_tree`
reads a :class:`KinematicTree` off a finalized ``MultibodyPlant``; a test
checks every kernel against the plant's own calls.

Conventions are Drake's:

* q and v in the plant's order.  The floating base's q is [qw, qx, qy, qz,
  x, y, z] (the quaternion of the body frame in the world, the position of
  its origin, m); its v is [w (3), v (3)], the angular velocity (rad/s) and
  the velocity of the origin (m/s), both expressed in the world frame.  A
  revolute joint's q is its angle (rad), v its rate (rad/s).
* The joint of body b goes from its inboard frame F (fixed on the parent,
  ``R_PF``/``p_PF``) to its outboard frame M (fixed on b: the body frame is
  ``R_MC``/``p_MC`` in M); a revolute joint turns M about ``axis_F``, the
  same unit vector in F and M.
* Spatial quantities are [rotational (3), translational (3)], measured and
  expressed in the world frame (x forward, y left, z up), SI units.
* Every function takes the poses (``R`` (nb, 3, 3) body orientations,
  ``p`` (nb, 3) body origins, ``h`` (nb, 3) joint axes, ``o`` (nb, 3) joint
  points, world) from :func:`poses`, so one pass of forward kinematics
  serves every quantity of a tick.

Bodies are indexed parents first (``parent[b] < b``, -1 for the world);
frames of interest are (body, ``R_BF``, ``p_BF``) triples.
"""

from typing import NamedTuple

import numpy as np
from numba import njit

FLOATING, REVOLUTE, WELD = 0, 1, 2
"""``KinematicTree.joint`` kinds."""


class KinematicTree(NamedTuple):
    """The constants of a tree of rigid bodies (see the module docstring); arrays, so the kernels take it whole."""

    parent: np.ndarray
    """(nb,) int64: the parent body, -1 for the world; always below the body's own index."""
    joint: np.ndarray
    """(nb,) int64: :data:`FLOATING`, :data:`REVOLUTE` or :data:`WELD`."""
    q_start: np.ndarray
    """(nb,) int64: the joint's first position in q (-1 for a weld)."""
    v_start: np.ndarray
    """(nb,) int64: the joint's first velocity in v (-1 for a weld)."""
    R_PF: np.ndarray
    """(nb, 3, 3): the joint's inboard frame F in the parent's body frame (world for the root)."""
    p_PF: np.ndarray
    """(nb, 3) m."""
    axis_F: np.ndarray
    """(nb, 3): a revolute joint's unit axis in F (= in M); zero for the others."""
    R_MC: np.ndarray
    """(nb, 3, 3): the body frame in the joint's outboard frame M."""
    p_MC: np.ndarray
    """(nb, 3) m."""
    mass: np.ndarray
    """(nb,) kg."""
    com_B: np.ndarray
    """(nb, 3) m: the body's centre of mass in its body frame."""
    I_com_B: np.ndarray
    """(nb, 3, 3) kg m^2: its rotational inertia about its centre of mass, in its body frame."""
    reflected_inertia: np.ndarray
    """(nv,) kg m^2: the actuators' reflected rotor inertia on each velocity (added to M's diagonal)."""
    gravity_W: np.ndarray
    """(3,) m/s^2: the gravity vector in the world."""
    nq: int
    nv: int


@njit(cache=True)
def _cross(a, b, out):
    """out = a x b (3-vectors; out may not alias a or b)."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def quaternion_to_rotation(qw, qx, qy, qz, R):
    """R = the rotation matrix of the quaternion (w, x, y, z), normalised as Drake's ``RotationMatrix`` does."""
    s = 2.0 / (qw * qw + qx * qx + qy * qy + qz * qz)
    wx, wy, wz = s * qw * qx, s * qw * qy, s * qw * qz
    xx, xy, xz = s * qx * qx, s * qx * qy, s * qx * qz
    yy, yz, zz = s * qy * qy, s * qy * qz, s * qz * qz
    R[0, 0] = 1.0 - yy - zz
    R[0, 1] = xy - wz
    R[0, 2] = xz + wy
    R[1, 0] = xy + wz
    R[1, 1] = 1.0 - xx - zz
    R[1, 2] = yz - wx
    R[2, 0] = xz - wy
    R[2, 1] = yz + wx
    R[2, 2] = 1.0 - xx - yy


@njit(cache=True)
def _axis_rotation(axis, angle, R):
    """R = rotation by ``angle`` (rad) about the unit ``axis`` (Rodrigues)."""
    c, s = np.cos(angle), np.sin(angle)
    t = 1.0 - c
    x, y, z = axis[0], axis[1], axis[2]
    R[0, 0] = t * x * x + c
    R[0, 1] = t * x * y - s * z
    R[0, 2] = t * x * z + s * y
    R[1, 0] = t * x * y + s * z
    R[1, 1] = t * y * y + c
    R[1, 2] = t * y * z - s * x
    R[2, 0] = t * x * z - s * y
    R[2, 1] = t * y * z + s * x
    R[2, 2] = t * z * z + c


@njit(cache=True)
def poses(tree, q):
    """Forward kinematics at q: (R (nb, 3, 3), p (nb, 3), h (nb, 3), o (nb, 3)), world frame.

    R[b], p[b]: body b's orientation and origin (m); h[b]: its revolute
    joint's axis (zero for the others); o[b]: the joint's point (the origin
    of its frame M; on the axis for a revolute joint).
    """
    nb = tree.parent.shape[0]
    R = np.zeros((nb, 3, 3))
    p = np.zeros((nb, 3))
    h = np.zeros((nb, 3))
    o = np.zeros((nb, 3))
    R_WF = np.empty((3, 3))
    p_WF = np.empty(3)
    R_FM = np.empty((3, 3))
    p_FM = np.zeros(3)
    R_WM = np.empty((3, 3))
    for b in range(nb):
        P = tree.parent[b]
        # The joint's inboard frame F in the world.
        for i in range(3):
            if P < 0:
                for j in range(3):
                    R_WF[i, j] = tree.R_PF[b, i, j]
                p_WF[i] = tree.p_PF[b, i]
            else:
                pi = p[P, i]
                for j in range(3):
                    R_WF[i, j] = (R[P, i, 0] * tree.R_PF[b, 0, j] + R[P, i, 1] * tree.R_PF[b, 1, j]
                                  + R[P, i, 2] * tree.R_PF[b, 2, j])
                    pi += R[P, i, j] * tree.p_PF[b, j]
                p_WF[i] = pi
        kind = tree.joint[b]
        if kind == FLOATING:
            k = tree.q_start[b]
            quaternion_to_rotation(q[k], q[k + 1], q[k + 2], q[k + 3], R_FM)
            p_FM[0], p_FM[1], p_FM[2] = q[k + 4], q[k + 5], q[k + 6]
        elif kind == REVOLUTE:
            _axis_rotation(tree.axis_F[b], q[tree.q_start[b]], R_FM)
            p_FM[0] = p_FM[1] = p_FM[2] = 0.0
        else:
            for i in range(3):
                for j in range(3):
                    R_FM[i, j] = 1.0 if i == j else 0.0
            p_FM[0] = p_FM[1] = p_FM[2] = 0.0
        for i in range(3):
            o[b, i] = p_WF[i] + R_WF[i, 0] * p_FM[0] + R_WF[i, 1] * p_FM[1] + R_WF[i, 2] * p_FM[2]
            h[b, i] = R_WF[i, 0] * tree.axis_F[b, 0] + R_WF[i, 1] * tree.axis_F[b, 1] + R_WF[i, 2] * tree.axis_F[b, 2]
            for j in range(3):
                R_WM[i, j] = R_WF[i, 0] * R_FM[0, j] + R_WF[i, 1] * R_FM[1, j] + R_WF[i, 2] * R_FM[2, j]
        for i in range(3):
            pi = o[b, i]
            for j in range(3):
                R[b, i, j] = R_WM[i, 0] * tree.R_MC[b, 0, j] + R_WM[i, 1] * tree.R_MC[b, 1, j] + R_WM[i, 2] * tree.R_MC[b, 2, j]
                pi += R_WM[i, j] * tree.p_MC[b, j]
            p[b, i] = pi
    return R, p, h, o


@njit(cache=True)
def frame_pose(R, p, body, R_BF, p_BF):
    """(R_WF (3, 3), p_WF (3,) m) of a frame fixed on ``body`` at ``R_BF``, ``p_BF``."""
    R_WF = np.empty((3, 3))
    p_WF = np.empty(3)
    for i in range(3):
        s = p[body, i]
        for j in range(3):
            R_WF[i, j] = R[body, i, 0] * R_BF[0, j] + R[body, i, 1] * R_BF[1, j] + R[body, i, 2] * R_BF[2, j]
            s += R[body, i, j] * p_BF[j]
        p_WF[i] = s
    return R_WF, p_WF


@njit(cache=True)
def body_coms(tree, R, p):
    """(nb, 3) m: each body's centre of mass in the world."""
    nb = tree.parent.shape[0]
    c = np.empty((nb, 3))
    for b in range(nb):
        for i in range(3):
            c[b, i] = p[b, i] + R[b, i, 0] * tree.com_B[b, 0] + R[b, i, 1] * tree.com_B[b, 1] + R[b, i, 2] * tree.com_B[b, 2]
    return c


@njit(cache=True)
def com_position(tree, R, p):
    """(3,) m: the whole tree's centre of mass in the world."""
    c = body_coms(tree, R, p)
    total = 0.0
    com = np.zeros(3)
    for b in range(tree.parent.shape[0]):
        m = tree.mass[b]
        total += m
        for i in range(3):
            com[i] += m * c[b, i]
    return com / total


@njit(cache=True)
def _add_point_columns(tree, h, o, body, x, J, scale):
    """J (6, nv) += scale * the spatial Jacobian of the point x (world) fixed on ``body``, w.r.t. v."""
    b = body
    r = np.empty(3)
    while b >= 0:
        kind = tree.joint[b]
        k = tree.v_start[b]
        if kind == REVOLUTE:
            for i in range(3):
                r[i] = x[i] - o[b, i]
            J[0, k] += scale * h[b, 0]
            J[1, k] += scale * h[b, 1]
            J[2, k] += scale * h[b, 2]
            J[3, k] += scale * (h[b, 1] * r[2] - h[b, 2] * r[1])
            J[4, k] += scale * (h[b, 2] * r[0] - h[b, 0] * r[2])
            J[5, k] += scale * (h[b, 0] * r[1] - h[b, 1] * r[0])
        elif kind == FLOATING:
            for i in range(3):
                r[i] = x[i] - o[b, i]
            for i in range(3):
                J[i, k + i] += scale
                J[3 + i, k + 3 + i] += scale
            # v_x = w x r = -[r]x w
            J[3, k + 1] += scale * r[2]
            J[3, k + 2] -= scale * r[1]
            J[4, k + 0] -= scale * r[2]
            J[4, k + 2] += scale * r[0]
            J[5, k + 0] += scale * r[1]
            J[5, k + 1] -= scale * r[0]
        b = tree.parent[b]


@njit(cache=True)
def frame_jacobian(tree, h, o, body, x):
    """(6, nv): the spatial velocity Jacobian of the point x (world, m) fixed on ``body``, w.r.t. v, in the world."""
    J = np.zeros((6, tree.nv))
    _add_point_columns(tree, h, o, body, x, J, 1.0)
    return J


@njit(cache=True)
def com_jacobian(tree, R, p, h, o):
    """(3, nv): the Jacobian of the whole tree's centre of mass w.r.t. v, in the world.

    A joint moves its subtree's mass: its column is h x (S - m o) / M with m
    the subtree's mass and S its mass-weighted COM (one pass from the leaves).
    """
    nb = tree.parent.shape[0]
    c = body_coms(tree, R, p)
    m_sub = np.zeros(nb)
    S = np.zeros((nb, 3))
    for b in range(nb - 1, -1, -1):
        m_sub[b] += tree.mass[b]
        for i in range(3):
            S[b, i] += tree.mass[b] * c[b, i]
        P = tree.parent[b]
        if P >= 0:
            m_sub[P] += m_sub[b]
            for i in range(3):
                S[P, i] += S[b, i]
    total = tree.mass.sum()
    J = np.zeros((3, tree.nv))
    r = np.empty(3)
    for b in range(nb):
        kind = tree.joint[b]
        k = tree.v_start[b]
        if kind == REVOLUTE:
            for i in range(3):
                r[i] = (S[b, i] - m_sub[b] * o[b, i]) / total
            J[0, k] = h[b, 1] * r[2] - h[b, 2] * r[1]
            J[1, k] = h[b, 2] * r[0] - h[b, 0] * r[2]
            J[2, k] = h[b, 0] * r[1] - h[b, 1] * r[0]
        elif kind == FLOATING:
            f = m_sub[b] / total
            for i in range(3):
                r[i] = (S[b, i] - m_sub[b] * o[b, i]) / total
                J[i, k + 3 + i] = f
            # v_com = w x r = -[r]x w
            J[0, k + 1] = r[2]
            J[0, k + 2] = -r[1]
            J[1, k + 0] = -r[2]
            J[1, k + 2] = r[0]
            J[2, k + 0] = r[1]
            J[2, k + 1] = -r[0]
    return J


@njit(cache=True)
def velocities(tree, R, p, h, o, v):
    """(w (nb, 3) rad/s, vo (nb, 3) m/s): each body's angular velocity and the velocity of its origin, world."""
    nb = tree.parent.shape[0]
    w = np.zeros((nb, 3))
    vo = np.zeros((nb, 3))
    r = np.empty(3)
    t = np.empty(3)
    vj = np.empty(3)
    for b in range(nb):
        P = tree.parent[b]
        kind = tree.joint[b]
        if kind == FLOATING:
            k = tree.v_start[b]
            for i in range(3):
                w[b, i] = v[k + i]
                r[i] = p[b, i] - o[b, i]
            _cross(w[b], r, t)
            for i in range(3):
                vo[b, i] = v[k + 3 + i] + t[i]
            continue
        # The joint point o, moving with the parent (the world when P < 0).
        rate = v[tree.v_start[b]] if kind == REVOLUTE else 0.0
        vj[0] = vj[1] = vj[2] = 0.0
        if P >= 0:
            for i in range(3):
                r[i] = o[b, i] - p[P, i]
            _cross(w[P], r, t)
            for i in range(3):
                vj[i] = vo[P, i] + t[i]
                w[b, i] = w[P, i]
        for i in range(3):
            w[b, i] += h[b, i] * rate
            r[i] = p[b, i] - o[b, i]
        _cross(w[b], r, t)
        for i in range(3):
            vo[b, i] = vj[i] + t[i]
    return w, vo


@njit(cache=True)
def com_velocity(tree, R, p, w, vo):
    """(3,) m/s: the velocity of the whole tree's centre of mass, world (``w``, ``vo`` from :func:`velocities`)."""
    c = body_coms(tree, R, p)
    total = 0.0
    v = np.zeros(3)
    for b in range(tree.parent.shape[0]):
        m = tree.mass[b]
        if m == 0.0:
            continue
        total += m
        r0, r1, r2 = c[b, 0] - p[b, 0], c[b, 1] - p[b, 1], c[b, 2] - p[b, 2]
        w0, w1, w2 = w[b, 0], w[b, 1], w[b, 2]
        v[0] += m * (vo[b, 0] + (w1 * r2 - w2 * r1))
        v[1] += m * (vo[b, 1] + (w2 * r0 - w0 * r2))
        v[2] += m * (vo[b, 2] + (w0 * r1 - w1 * r0))
    return v / total


@njit(cache=True)
def com_and_frames(tree_fields, x, frame_body, frame_R, frame_p):
    """[COM (3, m), COM velocity (3, m/s), the origins of the frames (3 each, m)] at the state x = [q, v], world.

    ``tree_fields``: a :class:`KinematicTree` as a plain tuple (``tuple(tree)``,
    the cheaper argument); ``frame_body`` (k,), ``frame_R`` (k, 3, 3),
    ``frame_p`` (k, 3): the frames (k may be 0).  The measurement of
    :class:`~simreg_drake.plants.com_estimator.ComEstimator`, one call a tick.
    """
    tree = KinematicTree(*tree_fields)
    q = x[:tree.nq]
    v = x[tree.nq:tree.nq + tree.nv]
    R, p, h, o = poses(tree, q)
    w, vo = velocities(tree, R, p, h, o, v)
    k = frame_body.shape[0]
    out = np.empty(6 + 3 * k)
    out[0:3] = com_position(tree, R, p)
    out[3:6] = com_velocity(tree, R, p, w, vo)
    for f in range(k):
        _, p_WF = frame_pose(R, p, frame_body[f], frame_R[f], frame_p[f])
        out[6 + 3 * f:9 + 3 * f] = p_WF
    return out


@njit(cache=True)
def accelerations(tree, p, h, o, w, v, vdot):
    """(alpha (nb, 3) rad/s^2, ao (nb, 3) m/s^2): angular accelerations and origin accelerations, world.

    ``w`` from :func:`velocities` at the same v.  With ``vdot`` = 0 these
    are the bias terms (J-dot v).
    """
    nb = tree.parent.shape[0]
    alpha = np.zeros((nb, 3))
    ao = np.zeros((nb, 3))
    aj = np.empty(3)
    r = np.empty(3)
    t = np.empty(3)
    u = np.empty(3)
    s = np.empty(3)
    for b in range(nb):
        P = tree.parent[b]
        kind = tree.joint[b]
        if kind == FLOATING:
            # Velocities expressed in the (inertial) world: no bias across the joint.
            k = tree.v_start[b]
            for i in range(3):
                alpha[b, i] = vdot[k + i]
                aj[i] = vdot[k + 3 + i]
        else:
            # The joint point, fixed on the parent and on the body alike, accelerates with the parent.
            for i in range(3):
                aj[i] = 0.0
            if P >= 0:
                for i in range(3):
                    r[i] = o[b, i] - p[P, i]
                _cross(alpha[P], r, t)
                _cross(w[P], r, u)
                _cross(w[P], u, s)
                for i in range(3):
                    aj[i] = ao[P, i] + t[i] + s[i]
                    alpha[b, i] = alpha[P, i]
            if kind == REVOLUTE:
                # w_b = w_P + h qdot, h turning with the parent: alpha_b = alpha_P + w_P x h qdot + h qddot.
                k = tree.v_start[b]
                if P >= 0:
                    _cross(w[P], h[b], t)
                    for i in range(3):
                        alpha[b, i] += t[i] * v[k]
                for i in range(3):
                    alpha[b, i] += h[b, i] * vdot[k]
        for i in range(3):
            r[i] = p[b, i] - o[b, i]
        _cross(alpha[b], r, t)
        _cross(w[b], r, u)
        _cross(w[b], u, s)
        for i in range(3):
            ao[b, i] = aj[i] + t[i] + s[i]
    return alpha, ao


@njit(cache=True)
def _point_acceleration(alpha, ao, w, p, body, x, out):
    """out = the acceleration (m/s^2) of the point x (world) fixed on ``body``."""
    r0, r1, r2 = x[0] - p[body, 0], x[1] - p[body, 1], x[2] - p[body, 2]
    w0, w1, w2 = w[body, 0], w[body, 1], w[body, 2]
    a0, a1, a2 = alpha[body, 0], alpha[body, 1], alpha[body, 2]
    u0, u1, u2 = w1 * r2 - w2 * r1, w2 * r0 - w0 * r2, w0 * r1 - w1 * r0  # w x r
    out[0] = ao[body, 0] + (a1 * r2 - a2 * r1) + (w1 * u2 - w2 * u1)
    out[1] = ao[body, 1] + (a2 * r0 - a0 * r2) + (w2 * u0 - w0 * u2)
    out[2] = ao[body, 2] + (a0 * r1 - a1 * r0) + (w0 * u1 - w1 * u0)


@njit(cache=True)
def point_acceleration(alpha, ao, w, p, body, x):
    """(3,) m/s^2: the acceleration of the point x (world) fixed on ``body``."""
    out = np.empty(3)
    _point_acceleration(alpha, ao, w, p, body, x, out)
    return out


@njit(cache=True)
def com_acceleration(tree, R, p, w, alpha, ao):
    """(3,) m/s^2: the acceleration of the whole tree's centre of mass (the bias with zero vdot)."""
    c = body_coms(tree, R, p)
    total = 0.0
    a = np.zeros(3)
    t = np.empty(3)
    for b in range(tree.parent.shape[0]):
        m = tree.mass[b]
        if m > 0.0:
            total += m
            _point_acceleration(alpha, ao, w, p, b, c[b], t)
            for i in range(3):
                a[i] += m * t[i]
    return a / total


@njit(cache=True)
def _inertia_world(tree, R, b, I):
    """I = body b's rotational inertia about its centre of mass, in the world (kg m^2): R I_B R^T."""
    for i in range(3):
        for j in range(3):
            s = 0.0
            for k in range(3):
                for l in range(3):
                    s += R[b, i, k] * tree.I_com_B[b, k, l] * R[b, j, l]
            I[i, j] = s


@njit(cache=True)
def inverse_dynamics(tree, R, p, h, o, w, alpha, ao, vdot):
    """(nv,) generalized forces M(q) vdot + C(q, v) v - tau_g(q) (N m, N): Drake's ``CalcInverseDynamics``
    with gravity as the only applied force.

    ``w``, ``alpha``, ``ao`` from :func:`velocities` and :func:`accelerations`
    at the same v and ``vdot``; the reflected rotor inertias are included.
    Newton-Euler: each body's inertial force minus its weight, summed from
    the leaves in, as a force and a moment about the world origin.
    """
    nb = tree.parent.shape[0]
    c = body_coms(tree, R, p)
    F = np.zeros((nb, 3))
    N = np.zeros((nb, 3))
    g = tree.gravity_W
    I = np.empty((3, 3))
    a_c = np.empty(3)
    Iw = np.empty(3)
    for b in range(nb):
        m = tree.mass[b]
        if m == 0.0:
            continue
        _point_acceleration(alpha, ao, w, p, b, c[b], a_c)
        _inertia_world(tree, R, b, I)
        for i in range(3):
            F[b, i] = m * (a_c[i] - g[i])
            Iw[i] = I[i, 0] * w[b, 0] + I[i, 1] * w[b, 1] + I[i, 2] * w[b, 2]
        w0, w1, w2 = w[b, 0], w[b, 1], w[b, 2]
        n0 = I[0, 0] * alpha[b, 0] + I[0, 1] * alpha[b, 1] + I[0, 2] * alpha[b, 2] + (w1 * Iw[2] - w2 * Iw[1])
        n1 = I[1, 0] * alpha[b, 0] + I[1, 1] * alpha[b, 1] + I[1, 2] * alpha[b, 2] + (w2 * Iw[0] - w0 * Iw[2])
        n2 = I[2, 0] * alpha[b, 0] + I[2, 1] * alpha[b, 1] + I[2, 2] * alpha[b, 2] + (w0 * Iw[1] - w1 * Iw[0])
        # The moment about the world origin: n + c x f.
        N[b, 0] = n0 + (c[b, 1] * F[b, 2] - c[b, 2] * F[b, 1])
        N[b, 1] = n1 + (c[b, 2] * F[b, 0] - c[b, 0] * F[b, 2])
        N[b, 2] = n2 + (c[b, 0] * F[b, 1] - c[b, 1] * F[b, 0])
    tau = np.zeros(tree.nv)
    for b in range(nb - 1, -1, -1):
        P = tree.parent[b]
        kind = tree.joint[b]
        if kind != WELD:
            # The moment about the joint point: N - o x F.
            m0 = N[b, 0] - (o[b, 1] * F[b, 2] - o[b, 2] * F[b, 1])
            m1 = N[b, 1] - (o[b, 2] * F[b, 0] - o[b, 0] * F[b, 2])
            m2 = N[b, 2] - (o[b, 0] * F[b, 1] - o[b, 1] * F[b, 0])
            k = tree.v_start[b]
            if kind == REVOLUTE:
                tau[k] = h[b, 0] * m0 + h[b, 1] * m1 + h[b, 2] * m2
            else:
                tau[k], tau[k + 1], tau[k + 2] = m0, m1, m2
                for i in range(3):
                    tau[k + 3 + i] = F[b, i]
        if P >= 0:
            for i in range(3):
                F[P, i] += F[b, i]
                N[P, i] += N[b, i]
    for k in range(tree.nv):
        tau[k] += tree.reflected_inertia[k] * vdot[k]
    return tau


@njit(cache=True)
def angular_momentum(tree, R, p, w, vo, point):
    """(3,) kg m^2/s: the tree's angular momentum about ``point`` (world), rotor inertias excluded (Drake's
    ``CalcSpatialMomentumInWorldAboutPoint``)."""
    c = body_coms(tree, R, p)
    L = np.zeros(3)
    I = np.empty((3, 3))
    for b in range(tree.parent.shape[0]):
        m = tree.mass[b]
        if m == 0.0:
            continue
        _inertia_world(tree, R, b, I)
        r0, r1, r2 = c[b, 0] - p[b, 0], c[b, 1] - p[b, 1], c[b, 2] - p[b, 2]
        w0, w1, w2 = w[b, 0], w[b, 1], w[b, 2]
        v0 = vo[b, 0] + (w1 * r2 - w2 * r1)
        v1 = vo[b, 1] + (w2 * r0 - w0 * r2)
        v2 = vo[b, 2] + (w0 * r1 - w1 * r0)
        d0, d1, d2 = c[b, 0] - point[0], c[b, 1] - point[1], c[b, 2] - point[2]
        L[0] += I[0, 0] * w0 + I[0, 1] * w1 + I[0, 2] * w2 + m * (d1 * v2 - d2 * v1)
        L[1] += I[1, 0] * w0 + I[1, 1] * w1 + I[1, 2] * w2 + m * (d2 * v0 - d0 * v2)
        L[2] += I[2, 0] * w0 + I[2, 1] * w1 + I[2, 2] * w2 + m * (d0 * v1 - d1 * v0)
    return L


@njit(cache=True)
def velocity_to_qdot(tree, q, v):
    """(nq,) qdot of v: Drake's ``MapVelocityToQDot`` (the quaternion's rate 0.5 [0, w] (x) q, w in the world)."""
    qdot = np.zeros(tree.nq)
    for b in range(tree.parent.shape[0]):
        kind = tree.joint[b]
        if kind == REVOLUTE:
            qdot[tree.q_start[b]] = v[tree.v_start[b]]
        elif kind == FLOATING:
            i, k = tree.q_start[b], tree.v_start[b]
            qw, qx, qy, qz = q[i], q[i + 1], q[i + 2], q[i + 3]
            wx, wy, wz = v[k], v[k + 1], v[k + 2]
            qdot[i] = 0.5 * (-wx * qx - wy * qy - wz * qz)
            qdot[i + 1] = 0.5 * (wx * qw + wy * qz - wz * qy)
            qdot[i + 2] = 0.5 * (-wx * qz + wy * qw + wz * qx)
            qdot[i + 3] = 0.5 * (wx * qy - wy * qx + wz * qw)
            for j in range(3):
                qdot[i + 4 + j] = v[k + 3 + j]
    return qdot
