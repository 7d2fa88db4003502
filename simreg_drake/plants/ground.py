"""The ground of the full-body model: flat, a slope, or uneven tiles (Drake collision geometry).

:class:`Terrain` describes it (``full_body.ground_slope_deg``,
``ground_bump_height_m``, ``ground_bump_size_m``, ``ground_seed``) and
gives its height anywhere; :func:`register_ground` puts it in a
MultibodyPlant as collision geometry of the world body.

* Flat (the default): Drake's ``HalfSpace`` at z = 0.
* A slope of angle a: the same half space tilted about the y axis, its
  surface the plane z = tan(a) x through the origin (uphill for a > 0).
* Uneven: a field of square boxes (tiles) of side ``bump_size_m`` whose top
  faces lie at the plane's height plus a seeded uniform draw in
  [-``bump_height_m``, ``bump_height_m``], 0.05 m deep, over the region the
  walk covers (:data:`FIELD_X_M`, :data:`FIELD_Y_M`); the tiles under the
  initial stance (|x| < :data:`LEVEL_START_M`) are level, so the robot
  starts on flat ground.  Tiles are tilted with the slope.
"""

import math
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Box, HalfSpace
from pydrake.math import RigidTransform, RotationMatrix

FIELD_X_M = (-0.3, 2.6)
"""x range (m) covered by the uneven ground's tiles."""
FIELD_Y_M = (-0.15, 0.15)
"""y range (m) covered by the uneven ground's tiles."""
LEVEL_START_M = 0.08
"""Tiles whose centre lies within this x distance (m) of the origin are level: the initial stance."""
TILE_DEPTH_M = 0.05


@dataclass(frozen=True)
class Terrain:
    """The ground: a plane through the origin rising at ``slope_deg`` along +x, plus optional tiles."""

    slope_deg: float = 0.0
    bump_height_m: float = 0.0
    bump_size_m: float = 0.025
    seed: int = 0

    @classmethod
    def from_config(cls, full_body) -> "Terrain":
        """The terrain of a :class:`~simreg_drake.config.FullBodyConfig`."""
        return cls(full_body.ground_slope_deg, full_body.ground_bump_height_m, full_body.ground_bump_size_m,
                   full_body.ground_seed)

    @property
    def slope_rad(self) -> float:
        return math.radians(self.slope_deg)

    @property
    def is_flat(self) -> bool:
        return self.slope_deg == 0.0 and self.bump_height_m == 0.0

    def plane_height(self, x):
        """Height (m) of the plane (no tiles) at x (m; a float or an array)."""
        return math.tan(self.slope_rad) * x

    def tiles(self):
        """(centres (n, 2) in the plane's x, y coordinates along the surface, bump heights (n,)) of the tiles."""
        if self.bump_height_m == 0.0:
            return np.zeros((0, 2)), np.zeros(0)
        a, s = self.bump_size_m, self.slope_rad
        # Tile centres along the plane's surface (arc length u along x), so tilted tiles abut.
        u0, u1 = FIELD_X_M[0] / math.cos(s), FIELD_X_M[1] / math.cos(s)
        us = np.arange(u0 + a / 2, u1, a)
        ys = np.arange(FIELD_Y_M[0] + a / 2, FIELD_Y_M[1], a)
        U, Y = np.meshgrid(us, ys, indexing="ij")
        centres = np.column_stack([U.ravel(), Y.ravel()])
        rng = np.random.default_rng(self.seed)
        heights = rng.uniform(-self.bump_height_m, self.bump_height_m, len(centres))
        heights[np.abs(centres[:, 0]) * math.cos(s) < LEVEL_START_M] = 0.0
        return centres, heights

    def height(self, x: float, y: float) -> float:
        """Height (m) of the ground surface at world (x, y) (the tile there, else the plane)."""
        h = self.plane_height(x)
        if self.bump_height_m == 0.0:
            return h
        centres, heights = self._tiles_cached()
        a, s = self.bump_size_m, self.slope_rad
        u = x / math.cos(s)
        i = np.flatnonzero((np.abs(centres[:, 0] - u) <= a / 2) & (np.abs(centres[:, 1] - y) <= a / 2))
        return h + (float(heights[i[0]]) / math.cos(s) if len(i) else 0.0)

    def _tiles_cached(self):
        cache = self.__dict__.get("_tile_cache")
        if cache is None:
            cache = self.tiles()
            object.__setattr__(self, "_tile_cache", cache)
        return cache


def register_ground(plant, terrain: Terrain, friction) -> list:
    """Registers the ground of ``terrain`` on the world body (Coulomb ``friction``); returns its geometry ids.

    Call before ``plant.Finalize()``.
    """
    R = RotationMatrix.MakeYRotation(-terrain.slope_rad)  # the surface normal tilts back: uphill along +x
    if terrain.bump_height_m == 0.0:
        return [plant.RegisterCollisionGeometry(plant.world_body(), RigidTransform(R, [0.0, 0.0, 0.0]),
                                                HalfSpace(), "ground", friction)]
    ids = []
    a = terrain.bump_size_m
    centres, heights = terrain._tiles_cached()
    for k, ((u, y), h) in enumerate(zip(centres.tolist(), heights.tolist())):
        # In the plane's frame (x along the surface, z its normal): the tile's top at h, TILE_DEPTH_M deep.
        p_P = np.array([u, y, h - TILE_DEPTH_M / 2])
        ids.append(plant.RegisterCollisionGeometry(
            plant.world_body(), RigidTransform(R, R.matrix() @ p_P), Box(a, a, TILE_DEPTH_M),
            f"ground_tile_{k}", friction))
    return ids
