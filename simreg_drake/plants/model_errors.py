"""Model errors of the full-body plant that the controller does not know: mass and links' COM.

``full_body.mass_scale`` scales every link's mass and rotational inertia
(the total mass is that times mighty's 5.53 kg); ``full_body.link_com_shift_m``
moves each link's COM by a seeded random vector (uniform direction, length
uniform in [0, shift]), the link's central inertia kept.  Only the plant's
Context parameters change (``RigidBody.SetSpatialInertiaInBodyFrame``); the
controller's own plants (IK, feed-forward, estimator) keep the nominal
model.  Massless bodies (the sole and hand frames) are left alone.
"""

import numpy as np
from pydrake.multibody.tree import SpatialInertia

from ..errors import ConfigError


def com_shifts(n: int, max_shift_m: float, seed: int) -> np.ndarray:
    """(n, 3) seeded random vectors (m): uniform directions, lengths uniform in [0, max_shift_m]."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return d * rng.uniform(0.0, max_shift_m, (n, 1))


def perturbed_inertias(plant, model_instance, mass_scale: float, com_shift_m: float, seed: int) -> dict:
    """Body index -> the :class:`SpatialInertia` (about the body origin, body frame) of each massive body of
    ``model_instance`` with the model errors applied; empty when there are none."""
    if not (np.isfinite(mass_scale) and mass_scale > 0):
        raise ConfigError(f"mass_scale: must be > 0, got {mass_scale}")
    if not (np.isfinite(com_shift_m) and com_shift_m >= 0):
        raise ConfigError(f"link_com_shift_m: must be >= 0 m, got {com_shift_m}")
    if mass_scale == 1.0 and com_shift_m == 0.0:
        return {}
    bodies = [plant.get_body(i) for i in plant.GetBodyIndices(model_instance)]
    bodies = [b for b in bodies if b.default_mass() > 0.0]
    shifts = com_shifts(len(bodies), com_shift_m, seed)
    out = {}
    for body, shift in zip(bodies, shifts):
        M = body.default_spatial_inertia()
        m, p = M.get_mass(), M.get_com()
        I_central = M.Shift(p).CalcRotationalInertia()  # about the COM, body frame
        out[body.index()] = SpatialInertia.MakeFromCentralInertia(
            m * mass_scale, p + shift, I_central * mass_scale)
    return out


def apply_inertias(plant, plant_context, inertias: dict) -> None:
    """Sets each body's spatial inertia of ``inertias`` (:func:`perturbed_inertias`) in the plant's Context."""
    for index, M in inertias.items():
        plant.get_body(index).SetSpatialInertiaInBodyFrame(plant_context, M)
