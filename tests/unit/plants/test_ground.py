"""simreg_drake.plants.ground: the sloped plane and the uneven tiles, in the geometry and in Terrain.height."""

import math

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from simreg_drake.config import FullBodyConfig
from simreg_drake.plants.full_body import add_mighty_dynamic_plant
from simreg_drake.plants.ground import LEVEL_START_M, Terrain


def _ground_distance(fields, points):
    """Signed distance (m) of world points to the full-body plant's ground geometry (the nearest world geometry)."""
    builder = DiagramBuilder()
    plant, scene_graph, _ = add_mighty_dynamic_plant(builder, FullBodyConfig(**fields))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    query = scene_graph.get_query_output_port().Eval(scene_graph.GetMyContextFromRoot(ctx))
    ground = set(plant.GetCollisionGeometriesForBody(plant.world_body()))
    out = []
    for p in points:
        d = [r.distance for r in query.ComputeSignedDistanceToPoint(np.asarray(p, float), 0.1) if r.id_G in ground]
        out.append(min(d))
    return np.array(out)


def test_slope_is_a_tilted_plane_through_the_origin():
    """3 deg uphill: the ground surface is z = tan(3 deg) x; a point 1 cm above it is 1 cm cos(3 deg) away."""
    t = Terrain(slope_deg=3.0)
    assert t.height(1.0, 0.2) == pytest.approx(math.tan(math.radians(3.0)))
    xs = [-0.5, 0.0, 0.7, 2.0]
    d = _ground_distance({"ground_slope_deg": 3.0}, [[x, 0.0, t.height(x, 0.0) + 0.01] for x in xs])
    assert np.allclose(d, 0.01 * math.cos(math.radians(3.0)), atol=1e-9)
    down = _ground_distance({"ground_slope_deg": -3.0}, [[1.0, 0.0, -math.tan(math.radians(3.0)) + 0.01]])
    assert down[0] == pytest.approx(0.01 * math.cos(math.radians(3.0)), abs=1e-9)


def test_bumps_are_seeded_tiles_within_their_height_level_at_the_start():
    """Tile tops within +-3 mm, the start level, the same seed the same field, another seed another."""
    t = Terrain(bump_height_m=0.003, bump_size_m=0.025, seed=1)
    centres, heights = t.tiles()
    assert np.max(np.abs(heights)) <= 0.003 and np.max(np.abs(heights)) > 0.0025
    assert np.all(heights[np.abs(centres[:, 0]) < LEVEL_START_M] == 0.0)
    assert np.array_equal(heights, Terrain(bump_height_m=0.003, seed=1).tiles()[1])
    assert not np.array_equal(heights, Terrain(bump_height_m=0.003, seed=2).tiles()[1])
    # The geometry: a point 5 mm above Terrain.height is 5 mm above the tile there.
    ix = [i for i in range(len(centres)) if abs(centres[i, 1]) < 0.05 and 0.3 < centres[i, 0] < 0.6][:6]
    points = [[centres[i, 0], centres[i, 1], t.height(*centres[i]) + 0.005] for i in ix]
    assert np.allclose(_ground_distance({"ground_bump_height_m": 0.003, "ground_seed": 1}, points), 0.005,
                       atol=1e-9)
    assert {round(t.height(*centres[i]), 6) for i in ix} != {0.0}


def test_flat_ground_by_default():
    """The default terrain is flat: height 0 everywhere, one half space."""
    t = Terrain.from_config(FullBodyConfig())
    assert t.is_flat and t.height(1.3, -0.1) == 0.0
    assert np.allclose(_ground_distance({}, [[0.3, 0.1, 0.02]]), 0.02)
