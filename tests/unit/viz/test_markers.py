"""simreg_drake.viz.markers: WalkMarkers (Fig. 12's markers) and PushArrow in Meshcat, live and recorded."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from simreg_drake.errors import ConfigError
from simreg_drake.core.gait import SUPPORT_SIZE, Support, support_region
from simreg_drake.core.heading import rotated_sole_polygon
from simreg_drake.core.polygon import convex_hull, point_in_polygon
from simreg_drake.models.mighty_replay import mighty_walk_config
from simreg_drake.viz.markers import (MAX_FAN_TRIANGLES, SUPPORT_Z_M, UNIT_TRIANGLE, PushArrow, WalkMarkers,
                                      affine_matrix, fan_triangles, flat_prism, footprint_transform,
                                      goal_transform, parallelogram_transforms, sole_box_transform,
                                      triangle_transforms)
from simreg_drake.viz.recording import make_meshcat
from tests.helpers.meshcat import animation_clips, scene, static_html_commands
from tests.helpers.systems import ports

CFG = mighty_walk_config()
SOLE = tuple(CFG.sole)


@pytest.fixture(scope="module")
def meshcat():
    return make_meshcat()


def make_markers(meshcat, prefix):
    markers = WalkMarkers(meshcat, CFG.sole, CFG.com_height_m, prefix=prefix)
    return markers, markers.CreateDefaultContext()


def fix(markers, ctx, ref=(0.1, 0.04), zs=(0.02, 0.03), zd=(0.015, 0.025),
        support=(0.0, 0.042, 0.12, -0.042, 1.0, 1.0), com=None, goal=None):
    """Fixes the markers' inputs; ``support`` a :class:`Support` (6 values: the yaws 0, or 8)."""
    markers.GetInputPort("reference_com").FixValue(ctx, np.array(ref, dtype=float))
    markers.GetInputPort("simulated_zmp").FixValue(ctx, np.array(zs, dtype=float))
    markers.GetInputPort("desired_zmp").FixValue(ctx, np.array(zd, dtype=float))
    markers.GetInputPort("support").FixValue(ctx, np.array(Support(*support), dtype=float))
    if com is not None:
        markers.GetInputPort("desired_com").FixValue(ctx, np.array(com, dtype=float))
    if goal is not None:
        markers.GetInputPort("goal_pose").FixValue(ctx, np.array(goal, dtype=float))


def test_ports(meshcat):
    """WalkMarkers reads reference_com, simulated_zmp, desired_zmp (2), support (SUPPORT_SIZE), desired_com
    and goal_pose (3); no output; the port handles are members."""
    markers, _ = make_markers(meshcat, "/test/ports")
    assert SUPPORT_SIZE == 8
    assert ports(markers) == ([("reference_com", 2), ("simulated_zmp", 2), ("desired_zmp", 2),
                               ("support", SUPPORT_SIZE), ("desired_com", 3), ("goal_pose", 3)], [])
    assert markers.goal_pose_input.get_name() == "goal_pose"
    assert markers.support_input.get_name() == "support"
    assert markers.prefix == "/test/ports"


def test_needs_a_meshcat(meshcat):
    """No Meshcat, or a non-positive publish period, is refused."""
    with pytest.raises(ConfigError):
        WalkMarkers(None, CFG.sole, CFG.com_height_m)
    with pytest.raises(ConfigError, match="^publish_period_s"):
        WalkMarkers(meshcat, CFG.sole, CFG.com_height_m, prefix="/test/bad", publish_period_s=0.0)


def test_constructor_creates_every_marker(meshcat):
    """Every marker exists in the scene after construction; delete() removes them all."""
    markers, _ = make_markers(meshcat, "/test/create")
    for name, path in markers.paths.items():
        assert meshcat.HasPath(path), name
    markers.delete()
    assert not meshcat.HasPath(markers.paths["reference_com"])


def test_publish_moves_the_markers(meshcat):
    """A forced publish moves the balls and footprints to the inputs and shows the grounded soles' region."""
    markers, ctx = make_markers(meshcat, "/test/publish")
    fix(markers, ctx, ref=(0.123, 0.045), zs=(0.02, 0.03), zd=(0.015, 0.025), com=(0.01, 0.02, 0.27))
    markers.ForcedPublish(ctx)
    X, props = scene(meshcat)
    P = markers.paths
    assert np.allclose(X[P["reference_com"]][0:3, 3], [0.123, 0.045, CFG.com_height_m])
    assert np.allclose(X[P["simulated_zmp"]][0:3, 3], [0.02, 0.03, 0.0])
    assert np.allclose(X[P["desired_zmp"]][0:3, 3], [0.015, 0.025, 0.0])
    assert np.allclose(X[P["desired_com"]][0:3, 3], [0.01, 0.02, 0.27])
    assert np.allclose(X[P["left_footprint"]][0:2, 3], [0.0, 0.042])
    assert np.allclose(X[P["right_footprint"]][0:2, 3], [0.12, -0.042])
    # Double support: both soles and the fan (a 6-vertex hull: 4 triangles) are shown.
    for name in ("left_sole", "right_sole", "bridge", "fan_0", "fan_3", "desired_com"):
        assert props[(P[name], "visible")] is True, name
    assert props[(P["fan_4"], "visible")] is False

    # Single support on the right foot: the left sole and the fan go away.
    fix(markers, ctx, support=(0.0, 0.042, 0.12, -0.042, 0.0, 1.0))
    markers.ForcedPublish(ctx)
    X, props = scene(meshcat)
    assert props[(P["left_sole"], "visible")] is False
    assert props[(P["bridge"], "visible")] is False
    for i in range(MAX_FAN_TRIANGLES):
        assert props[(P[f"fan_{i}"], "visible")] is False
    assert props[(P["right_sole"], "visible")] is True
    dx = 0.5 * (CFG.sole_toe_m - CFG.sole_heel_m)
    assert np.allclose(X[P["right_sole"]][0:2, 3], [0.12 + dx, -0.042])
    np.testing.assert_array_equal(X[P["right_sole"]][0:3, 0:3], np.eye(3))  # yaw 0: not turned at all
    assert props[(P["desired_com"], "visible")] is True


def test_desired_com_hidden_when_unconnected(meshcat):
    """Without a desired_com input its ball is hidden."""
    markers, ctx = make_markers(meshcat, "/test/nocom")
    fix(markers, ctx)
    markers.ForcedPublish(ctx)
    _, props = scene(meshcat)
    assert props[(markers.paths["desired_com"], "visible")] is False


def test_periodic_publish_goes_into_the_recording():
    """A short simulation's periodic publishes land in the Meshcat recording: positions, visibility, scale."""
    meshcat = make_meshcat()
    builder = DiagramBuilder()
    markers = builder.AddNamedSystem("markers", WalkMarkers(meshcat, CFG.sole, CFG.com_height_m, prefix="/test/rec"))
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = markers.GetMyMutableContextFromRoot(sim.get_mutable_context())
    fix(markers, ctx, ref=(0.0, 0.0))
    meshcat.StartRecording(frames_per_second=64.0)
    sim.AdvanceTo(0.1)
    fix(markers, ctx, ref=(0.2, -0.05), support=(0.0, 0.042, 0.12, -0.042, 1.0, 0.0))
    sim.AdvanceTo(0.2)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    assert len([c for c in static_html_commands(meshcat.StaticHtml()) if c["type"] == "set_animation"]) == 1
    clips = animation_clips(meshcat.StaticHtml())
    keys = clips[markers.paths["reference_com"]][".position"]
    first, last = keys[0], keys[-1]
    assert first["time"] == 0 and np.allclose(first["value"], [0.0, 0.0, CFG.com_height_m])
    assert np.allclose(last["value"], [0.2, -0.05, CFG.com_height_m])
    assert last["time"] >= 12  # frames at 64 fps: 0.2 s
    visible = clips[markers.paths["right_sole"]][".visible"]
    assert visible[0]["value"] is True and visible[-1]["value"] is False
    assert ".scale" in clips[markers.paths["fan_0_scale"]]
    assert markers.paths["fan_0"].startswith(markers.paths["bridge"] + "/")
    assert ".visible" in clips[markers.paths["bridge"]]
    fan_visible = clips[markers.paths["fan_0"]][".visible"]
    assert fan_visible[0]["value"] is True and fan_visible[-1]["value"] is False
    # No goal connected: the goal is only ever hidden, never moved.
    goal = clips[markers.paths["goal"]]
    assert {k["value"] for k in goal[".visible"]} == {False}
    assert ".position" not in goal


TURNED_SUPPORTS = [
    (0.0, 0.042, 0.12, -0.042, 1.0, 1.0, 0.0, 0.0),  # the paper's straight walk: a 6-vertex hull
    (0.0, 0.042, 0.12, -0.042, 1.0, 1.0, 0.4, -0.2),
    (0.0, 0.042, 0.05, -0.06, 1.0, 1.0, 0.0, 0.7),
    (0.1, 0.1, 0.0, 0.0, 1.0, 1.0, 1.2, -1.0),
    (0.0, 0.042, -0.1, -0.042, 1.0, 1.0, 3.0, -3.0),
    (0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.5),  # one sole turned over the other: an octagon
]


def polygon_area(P) -> float:
    """Signed area (m^2) of a polygon (positive counter-clockwise), the shoelace formula."""
    P = np.asarray(P, dtype=float)
    x, y = P[:, 0], P[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def mapped_unit_triangle(M) -> np.ndarray:
    """The unit triangle's vertices (3, 3) under a 4 x 4 affine matrix."""
    return np.array([(M @ np.array([u, v, 0.0, 1.0]))[0:3] for u, v in UNIT_TRIANGLE])


@pytest.mark.parametrize("support", TURNED_SUPPORTS)
def test_fan_covers_the_hull(support):
    """The fan's triangles (at most 6) are counter-clockwise, their areas add up to the hull's, and a point is
    in the hull exactly when it is in one of them (2000 random points)."""
    hull = support_region(support, *SOLE)
    triangles = fan_triangles(hull)
    assert len(triangles) == len(hull) - 2 <= MAX_FAN_TRIANGLES
    areas = [polygon_area(t) for t in triangles]
    assert min(areas) > 0.0
    assert sum(areas) == pytest.approx(polygon_area(hull), rel=1e-12)
    rng = np.random.default_rng(1)
    lo, hi = hull.min(axis=0) - 0.01, hull.max(axis=0) + 0.01
    for p in rng.uniform(lo, hi, size=(2000, 2)):
        in_fan = any(point_in_polygon(t, p, tol=1e-12) for t in triangles)
        assert in_fan == point_in_polygon(hull, p, tol=1e-12)


def test_fan_of_an_octagon_and_of_nothing():
    """Two soles crossed (the same foot point, 0.5 rad apart) make an 8-vertex hull: all 6 triangles; fewer
    than 3 points, none."""
    hull = support_region(TURNED_SUPPORTS[-1], *SOLE)
    assert len(hull) == 8 and len(fan_triangles(hull)) == MAX_FAN_TRIANGLES
    assert fan_triangles(np.zeros((2, 2))).shape == (0, 3, 2)
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    np.testing.assert_array_equal(fan_triangles(square), [square[[0, 1, 2]], square[[0, 2, 3]]])


@pytest.mark.parametrize("a, b, c", [
    ((0.3, -0.1), (0.35, -0.17), (0.42, -0.016)),  # counter-clockwise
    ((0.3, -0.1), (0.42, -0.016), (0.35, -0.17)),  # clockwise: a reflection of the unit triangle
    ((0.0, 0.0), (0.1, 0.0), (0.0, 0.072)),  # the unit triangle scaled
    ((0.0, 0.0), (0.2, 0.001), (0.1, 0.0006)),  # a sliver
    ((-1.0, 2.0), (-1.5, 1.0), (-0.2, 2.5)),
])
def test_triangle_transforms_map_the_unit_triangle(a, b, c):
    """outer * scale * inner maps the unit triangle's vertices onto a, b, c (counter-clockwise: in that order;
    clockwise: a, c, b), on the ground, with rotations about z and a positive scale (no reflection)."""
    X_outer, scale, X_inner = triangle_transforms(a, b, c)
    assert scale[0] > 0.0 and scale[1] > 0.0 and scale[2] == 1.0
    for X in (X_outer, X_inner):
        R = X.rotation().matrix()
        assert np.allclose(R[:, 2], [0.0, 0.0, 1.0]) and np.linalg.det(R) == pytest.approx(1.0)
        assert X.translation()[2] == 0.0
    M = affine_matrix(X_outer, scale, X_inner)
    assert np.linalg.det(M[0:2, 0:2]) > 0.0
    mapped = mapped_unit_triangle(M)
    np.testing.assert_allclose(mapped[:, 2], 0.0, atol=1e-15)
    ccw = polygon_area(np.array([a, b, c])) > 0.0
    expected = np.array([a, b, c] if ccw else [a, c, b])
    np.testing.assert_allclose(mapped[:, 0:2], expected, atol=1e-12)


def test_flat_prism_is_a_closed_outward_solid():
    """The fan's unit triangle mesh: top at z = 0, bottom at -t, every face facing out (divergence volume)."""
    t = 0.001
    vertices, faces = flat_prism(UNIT_TRIANGLE, t)
    assert vertices.shape == (3, 6) and faces.shape == (3, 8) and faces.dtype == np.int32
    assert set(vertices[2]) == {0.0, -t}
    V = vertices.T
    volume = sum(np.dot(V[i], np.cross(V[j], V[k])) for i, j, k in faces.T) / 6.0
    assert volume == pytest.approx(0.5 * t)


def test_published_fan_is_the_hull(meshcat):
    """Published in double support, the shown triangles (their three nested frames read back from the scene)
    are the hull's fan at the support's height; the rest are hidden.  One markers system published in turn:
    the octagon's 6 triangles, then 4 (turned), then 4 (straight), then single support, so triangles in use
    before are switched off."""
    markers, ctx = make_markers(meshcat, "/test/fan")
    P = markers.paths
    single = (*TURNED_SUPPORTS[1][0:4], 0.0, 1.0, *TURNED_SUPPORTS[1][6:8])
    for support in (TURNED_SUPPORTS[-1], TURNED_SUPPORTS[1], TURNED_SUPPORTS[0], single):
        fix(markers, ctx, support=support)
        markers.ForcedPublish(ctx)
        X, props = scene(meshcat)
        double = Support(*support).grounded() == (True, True)
        hull = support_region(support, *SOLE)
        n = len(hull) - 2 if double else 0
        area = 0.0
        for i in range(MAX_FAN_TRIANGLES):
            assert props[(P[f"fan_{i}"], "visible")] is (i < n), (support, i)
            if i >= n:
                continue
            scale = props[(P[f"fan_{i}_scale"], "scale")]
            M = X[P[f"fan_{i}"]] @ np.diag([*scale, 1.0]) @ X[P[f"fan_{i}_rotation"]]
            mapped = mapped_unit_triangle(M)
            np.testing.assert_allclose(mapped[:, 2], SUPPORT_Z_M, atol=1e-15)
            np.testing.assert_allclose(mapped[:, 0:2], fan_triangles(hull)[i], atol=1e-12)
            area += polygon_area(mapped[:, 0:2])
        if double:
            assert area == pytest.approx(polygon_area(hull), rel=1e-12)


def test_straight_walk_region_is_the_papers_hull():
    """At yaw 0 the soles plus the fan cover the paper's region (the two axis-aligned rectangles' hull)."""
    support = TURNED_SUPPORTS[0]
    hull = support_region(support, *SOLE)
    s = Support(*support)
    paper = convex_hull(np.vstack([rotated_sole_polygon((s.left_x, s.left_y, 0.0), SOLE),
                                   rotated_sole_polygon((s.right_x, s.right_y, 0.0), SOLE)]))
    np.testing.assert_array_equal(hull, paper)
    covered = np.vstack(fan_triangles(hull))
    assert {tuple(p) for p in covered} == {tuple(p) for p in paper}


def test_turned_soles_and_footprints(meshcat):
    """The sole boxes and the footprints are turned by the support's yaws: the box's corners are the turned
    sole's, the footprint's frame is at the foot point with the yaw."""
    markers, ctx = make_markers(meshcat, "/test/turned")
    support = Support(0.02, 0.05, 0.13, -0.03, 1.0, 1.0, 0.35, -0.6)
    fix(markers, ctx, support=support)
    markers.ForcedPublish(ctx)
    X, props = scene(meshcat)
    P = markers.paths
    toe, heel, side = SOLE
    box_corners = [(0.5 * (toe + heel) * a, side * b) for a, b in ((1, -1), (1, 1), (-1, 1), (-1, -1))]
    for foot, name in ((0, "left"), (1, "right")):
        pose = support.foot_pose(foot)
        R = RotationMatrix.MakeZRotation(pose.yaw).matrix()
        np.testing.assert_allclose(X[P[f"{name}_sole"]][0:3, 0:3], R, atol=1e-15)
        np.testing.assert_allclose(X[P[f"{name}_footprint"]][0:3, 0:3], R, atol=1e-15)
        np.testing.assert_allclose(X[P[f"{name}_footprint"]][0:2, 3], [pose.x, pose.y])
        corners = [(X[P[f"{name}_sole"]] @ np.array([u, v, 0.0, 1.0]))[0:2] for u, v in box_corners]
        np.testing.assert_allclose(corners, rotated_sole_polygon(pose, SOLE), atol=1e-12)
        assert props[(P[f"{name}_sole"], "visible")] is True


def test_pose_helpers_at_yaw_zero_are_the_straight_walks():
    """At yaw 0 the sole box is translated (toe - heel) / 2 ahead of the foot point, exactly, and not turned."""
    toe, heel, _ = SOLE
    X = sole_box_transform((0.12, -0.042, 0.0), SOLE)
    np.testing.assert_array_equal(X.rotation().matrix(), np.eye(3))
    assert tuple(X.translation()[0:2]) == (0.12 + 0.5 * (toe - heel), -0.042)
    np.testing.assert_array_equal(footprint_transform((0.1, 0.2, 0.0)).rotation().matrix(), np.eye(3))


def test_goal_marker(meshcat):
    """Unconnected, the goal adds nothing (hidden, never moved); connected, a shown arrow at the goal along
    its yaw."""
    markers, ctx = make_markers(meshcat, "/test/goal")
    fix(markers, ctx)
    markers.ForcedPublish(ctx)
    X, props = scene(meshcat)
    P = markers.paths
    assert props[(P["goal"], "visible")] is False
    assert P["goal"] not in X
    fix(markers, ctx, goal=(0.8, -0.3, math.radians(120.0)))
    markers.ForcedPublish(ctx)
    X, props = scene(meshcat)
    assert props[(P["goal"], "visible")] is True
    assert np.allclose(X[P["goal"]][0:2, 3], [0.8, -0.3])
    np.testing.assert_allclose(X[P["goal"]][0:3, 0], [math.cos(math.radians(120.0)),
                                                       math.sin(math.radians(120.0)), 0.0], atol=1e-15)
    np.testing.assert_allclose(X[P["goal"]], goal_transform((0.8, -0.3, math.radians(120.0))).GetAsMatrix4())


def test_parallelogram_transforms_map_the_unit_square():
    """outer * scale * inner maps the unit square onto the parallelogram, corners onto corners, on the ground."""
    origin = np.array([0.3, -0.1])
    sides = np.array([[0.05, 0.12], [-0.07, 0.084]])
    X_outer, scale, X_inner = parallelogram_transforms(origin, sides)
    for a, b in [(0, 0), (1, 0), (0, 1), (1, 1), (0.3, 0.7)]:
        p = X_inner.multiply(np.array([a, b, 0.0]))
        p = np.array(scale) * p
        p = X_outer.multiply(p)
        # Inside the parallelogram (its sides may come out swapped), on the ground plane.
        ab = np.linalg.solve(sides, p[0:2] - origin)
        assert np.all(ab > -1e-9) and np.all(ab < 1 + 1e-9)
        assert abs(p[2]) < 1e-12
    # Corners map onto corners.
    corners = {tuple(np.round(origin + sides @ c, 9)) for c in [(0, 0), (1, 0), (0, 1), (1, 1)]}
    mapped = set()
    for c in [(0, 0), (1, 0), (0, 1), (1, 1)]:
        p = X_outer.multiply(np.array(scale) * X_inner.multiply(np.array([*c, 0.0])))
        mapped.add(tuple(np.round(p[0:2], 9)))
    assert mapped == corners


# ----------------------------------------------------------------------------
# PushArrow


def test_push_arrow_ports(meshcat):
    """PushArrow reads a 2-vector force and the plant's body poses (abstract), and outputs nothing."""
    arrow = PushArrow(meshcat, 1, path="/test/arrow_ports")
    assert ports(arrow) == ([("push_force", 2), ("body_poses", 0)], [])


def test_push_arrow_ends_at_the_pushed_point_along_the_force(meshcat):
    """The arrow's frame has z along the force and its tip (tail + length + head) at X_WB * p_BoBq_B."""
    arrow = PushArrow(meshcat, 1, path="/test/arrow_pose", p_BoBq_B=(0.01, 0.0, 0.02), length_per_newton_m=0.02)
    X_WB = RigidTransform(RollPitchYaw(0.0, 0.0, 0.5), [0.3, -0.1, 0.25])
    X_WA, length = arrow.arrow_pose((3.0, -4.0), X_WB)
    assert length == pytest.approx(0.1)  # 5 N x 0.02 m/N
    z = X_WA.rotation().matrix()[:, 2]
    assert np.allclose(z, [0.6, -0.8, 0.0])
    tip = X_WA.translation() + z * (length + arrow._head_m)
    assert np.allclose(tip, X_WB.multiply(np.array([0.01, 0.0, 0.02])))
    assert arrow.arrow_pose((0.0, 0.0), X_WB) is None


def test_push_arrow_is_shown_only_while_pushed(meshcat):
    """A forced publish shows the arrow for a non-zero force and hides it for none."""
    arrow = PushArrow(meshcat, 1, path="/test/push")
    ctx = arrow.CreateDefaultContext()
    arrow.body_poses_input.FixValue(ctx, [RigidTransform(), RigidTransform([0.0, 0.0, 0.3])])
    arrow.push_force_input.FixValue(ctx, np.array([2.0, 0.0]))
    arrow.ForcedPublish(ctx)
    X, props = scene(meshcat)
    assert props[("/test/push", "visible")] is True
    assert props[("/test/push/shaft_scale", "scale")] == pytest.approx([1.0, 1.0, 0.04])
    assert np.allclose(X["/test/push"][0:3, 2], [1.0, 0.0, 0.0])  # z axis along +x
    arrow.push_force_input.FixValue(ctx, np.array([0.0, 0.0]))
    arrow.ForcedPublish(ctx)
    _, props = scene(meshcat)
    assert props[("/test/push", "visible")] is False


def test_push_arrow_refuses_bad_arguments(meshcat):
    """No Meshcat, or a non-positive arrow scale or publish period, is refused naming the argument."""
    with pytest.raises(ConfigError):
        PushArrow(None, 1)
    with pytest.raises(ConfigError, match="^length_per_newton_m"):
        PushArrow(meshcat, 1, path="/test/bad_arrow", length_per_newton_m=0.0)
    with pytest.raises(ConfigError, match="^publish_period_s"):
        PushArrow(meshcat, 1, path="/test/bad_arrow", publish_period_s=-1.0)


def test_footprints_are_the_sole_outlines(meshcat):
    """Each footprint is a closed line around its sole rectangle (the scene's typed arrays decoded)."""
    markers, _ = make_markers(meshcat, "/test/footprints")
    (obj,) = [c for c in static_html_commands(meshcat.StaticHtml())
              if c["type"] == "set_object" and c["path"] == markers.paths["left_footprint"]]
    positions = obj["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]
    assert isinstance(positions, np.ndarray) and positions.dtype == np.float32
    points = positions.reshape(-1, 3)
    toe, heel, side = SOLE
    np.testing.assert_allclose(points[:, 0:2], [[toe, side], [toe, -side], [-heel, -side], [-heel, side],
                                                [toe, side]], atol=1e-7)
    np.testing.assert_array_equal(points[:, 2], 0.0)


def test_push_arrow_in_a_short_simulation_shows_only_during_the_push():
    """Simulated and recorded with a 0.1 s push from 0.1 s, the arrow is visible during the push only."""
    from pydrake.systems.primitives import ConstantValueSource
    from pydrake.common.value import AbstractValue
    from simreg_drake.core.push import Push
    from simreg_drake.plants.push import PushForce
    meshcat = make_meshcat()
    builder = DiagramBuilder()
    push = builder.AddSystem(PushForce((Push(0.1, 3.0, 0.0, 0.1),)))
    arrow = builder.AddSystem(PushArrow(meshcat, 1, path="/test/sim_arrow"))
    poses = builder.AddSystem(ConstantValueSource(AbstractValue.Make([RigidTransform(), RigidTransform()])))
    builder.Connect(push.external_force_output, arrow.push_force_input)
    builder.Connect(poses.get_output_port(), arrow.body_poses_input)
    sim = Simulator(builder.Build())
    meshcat.StartRecording(frames_per_second=64.0)
    sim.AdvanceTo(0.3)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    keys = animation_clips(meshcat.StaticHtml())["/test/sim_arrow"][".visible"]
    shown = [k["time"] / 64.0 for k in keys if k["value"] is True]
    assert shown and min(shown) >= 0.1 - 1 / 64 and max(shown) < 0.2 + 1 / 64
    assert keys[-1]["value"] is False
