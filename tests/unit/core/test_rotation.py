"""simreg_drake.core.rotation: angle-axis orientation errors."""

import math

import numpy as np
import pytest
from pydrake.common.eigen_geometry import AngleAxis
from pydrake.math import RollPitchYaw, RotationMatrix

from simreg_drake.core.rotation import rotation_error


def test_rotation_error_rotates_onto_the_identity():
    """exp([w]x) R = I for w = rotation_error(R); the identity has no error."""
    R = RollPitchYaw(0.1, -0.2, 0.3).ToRotationMatrix()
    w = rotation_error(R.matrix())
    angle = np.linalg.norm(w)
    back = RotationMatrix(AngleAxis(angle, w / angle)) @ R
    assert np.allclose(back.matrix(), np.eye(3), atol=1e-12)
    assert np.allclose(rotation_error(np.eye(3)), 0.0)


def test_rotation_error_onto_another_orientation():
    """With a desired orientation R_WD the error rotates R_WA onto it."""
    R_WA = RollPitchYaw(0.2, 0.1, -0.4).ToRotationMatrix()
    R_WD = RollPitchYaw(-0.1, 0.3, 0.2).ToRotationMatrix()
    w = rotation_error(R_WA.matrix(), R_WD.matrix())
    angle = np.linalg.norm(w)
    assert np.allclose((RotationMatrix(AngleAxis(angle, w / angle)) @ R_WA).matrix(), R_WD.matrix(), atol=1e-12)


def test_rotation_error_half_turn_and_small_angles():
    """Half a turn gives an angle of pi about the turn's axis; a tiny rotation its own small vector."""
    w = rotation_error(np.diag([1.0, -1.0, -1.0]))
    assert np.linalg.norm(w) == pytest.approx(math.pi)
    assert abs(w[0]) == pytest.approx(math.pi)
    tiny = RotationMatrix(AngleAxis(1e-10, [0.0, 0.0, 1.0]))
    assert rotation_error(tiny.matrix()) == pytest.approx([0.0, 0.0, -1e-10], abs=1e-16)
