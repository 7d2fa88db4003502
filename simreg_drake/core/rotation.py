"""Orientation errors as angle-axis vectors (the IK's orientation tasks)."""

import math

import numpy as np


def rotation_error(R_WA: np.ndarray, R_WD: np.ndarray | None = None) -> np.ndarray:
    """Angle-axis vector (rad, world frame) that rotates orientation R_WA onto R_WD.

    ``w`` with ``exp([w]x) R_WA = R_WD``; R_WD defaults to the identity (a
    frame aligned with the world).  |w| is the angle between the two
    orientations, in [0, pi].
    """
    R_err = R_WA.T if R_WD is None else R_WD @ R_WA.T
    skew = 0.5 * np.array([R_err[2, 1] - R_err[1, 2], R_err[0, 2] - R_err[2, 0], R_err[1, 0] - R_err[0, 1]])
    s = float(np.linalg.norm(skew))          # sin(angle)
    c = 0.5 * (float(np.trace(R_err)) - 1.0)  # cos(angle)
    angle = math.atan2(s, c)
    if s < 1e-9:
        if c > 0.0:
            return skew  # angle ~ 0: w = vee(skew) to second order
        # angle ~ pi: the axis is the eigenvector of R_err for eigenvalue 1.
        w, v = np.linalg.eigh(0.5 * (R_err + R_err.T))
        return math.pi * v[:, int(np.argmax(w))]
    return skew * (angle / s)
