"""Orientation errors as angle-axis vectors (the IK's orientation tasks)."""

import math

import numpy as np
from numba import njit


def rotation_error(R_WA: np.ndarray, R_WD: np.ndarray | None = None) -> np.ndarray:
    """Angle-axis vector (rad, world frame) that rotates orientation R_WA onto R_WD.

    ``w`` with ``exp([w]x) R_WA = R_WD``; R_WD defaults to the identity (a
    frame aligned with the world).  |w| is the angle between the two
    orientations, in [0, pi].  (:func:`rotation_error_of` on R_WD R_WA^T.)
    """
    R_WA = np.asarray(R_WA, dtype=float)
    R_err = R_WA.T if R_WD is None else np.asarray(R_WD, dtype=float) @ R_WA.T
    return rotation_error_of(np.ascontiguousarray(R_err))


@njit(cache=True)
def rotation_error_of(R_err):
    """The angle-axis vector (rad) of the rotation matrix ``R_err``: w with exp([w]x) = R_err (compiled).

    The IK's kernel calls it on R^T of each task frame (the target is the identity).
    """
    skew = np.empty(3)
    skew[0] = 0.5 * (R_err[2, 1] - R_err[1, 2])
    skew[1] = 0.5 * (R_err[0, 2] - R_err[2, 0])
    skew[2] = 0.5 * (R_err[1, 0] - R_err[0, 1])
    s = math.sqrt(skew[0] * skew[0] + skew[1] * skew[1] + skew[2] * skew[2])  # sin(angle)
    c = 0.5 * (R_err[0, 0] + R_err[1, 1] + R_err[2, 2] - 1.0)                # cos(angle)
    angle = math.atan2(s, c)
    if s < 1e-9:
        if c > 0.0:
            return skew  # angle ~ 0: w = vee(skew) to second order
        # angle ~ pi: the axis is the eigenvector of R_err for eigenvalue 1.
        w, v = np.linalg.eigh(0.5 * (R_err + R_err.T))
        return math.pi * v[:, np.argmax(w)].copy()
    return skew * (angle / s)
