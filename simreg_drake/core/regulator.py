"""Eq. (4)-(5): the COM-ZMP model with the ZMP in the state and its rate as input.

One axis at a time (x and y are isomorphic, eq. 1-2): state [x, xdot, x_Z]
(m, m/s, m), input u = d/dt x_Z (m/s).
"""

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
