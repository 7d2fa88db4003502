"""Eq. (4)-(5): the COM-ZMP model with the ZMP in the state and its rate as input.

One axis at a time (x and y are isomorphic, eq. 1-2): state [x, xdot, x_Z]
(m, m/s, m), input u = d/dt x_Z (m/s).
"""

import math

import numpy as np


def lip_zmp_model(omega2: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, b) of eq. (4): state [x, xdot, x_Z], input u = d/dt x_Z; omega2 = g / z in 1/s^2."""
    A = np.array([[0.0, 1.0, 0.0], [omega2, 0.0, -omega2], [0.0, 0.0, 0.0]])
    b = np.array([[0.0], [0.0], [1.0]])
    return A, b


def regulator_gains(omega2: float, poles) -> np.ndarray:
    """Gain k of eq. (5), u = k^T (ref_x - x), placing eig(A - b k^T) at ``poles`` (1/s).

    Pole placement by python-control (``control.place``).
    """
    import control  # here, not at the top: importing it (scipy.signal) takes ~2 s
    A, b = lip_zmp_model(omega2)
    K = control.place(A, b, list(poles))
    return np.asarray(K, dtype=float).reshape(3)


def zmp_rate(k, ref: float, com: float, comdot: float, zmp_sim: float) -> float:
    """Eq. (5) for one axis with ref_x = [ref, 0, ref]: the simulated ZMP rate (m/s)."""
    return k[0] * (ref - com) - k[1] * comdot + k[2] * (ref - zmp_sim)


def realigned_zmp_rate(gains_x, gains_y, heading_rad: float, com_state, reference_com, zmp_sim) -> tuple:
    """Eq. (5) in the frame realigned with ``heading_rad``: the simulated ZMP's rate (m/s, world x/y).

    The COM's error, its velocity and the ZMP's error are turned into the
    heading frame (u along the heading, w to its left), the x gains act on
    u and the y gains on w, and the rate is turned back.  At heading 0 it
    is eq. (5) per world axis.
    """
    x, y, vx, vy = com_state
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    rx, ry = reference_com
    zx, zy = zmp_sim
    # Each vector's component along the heading (u) and to its left (w).
    ru = zmp_rate(gains_x, c * rx + s * ry, c * x + s * y, c * vx + s * vy, c * zx + s * zy)
    rw = zmp_rate(gains_y, -s * rx + c * ry, -s * x + c * y, -s * vx + c * vy, -s * zx + c * zy)
    return c * ru - s * rw, s * ru + c * rw
