"""Tests of simreg_drake.markers.WalkMarkers (Fig. 12's markers in Meshcat)."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.framework import DiagramBuilder

from simreg_drake.config import mighty_walk_config
from simreg_drake.kernels import point_in_polygon, sole_polygon
from simreg_drake.markers import (PushArrow, WalkMarkers, bridge_parallelogram, parallelogram_transforms,
                                  static_html_commands)
from simreg_drake.zmp_saturator import support_region

CFG = mighty_walk_config()
SOLE = (CFG.sole_toe_m, CFG.sole_heel_m, CFG.sole_side_m)


@pytest.fixture(scope="module")
def meshcat():
    return Meshcat()


def make_markers(meshcat, prefix):
    markers = WalkMarkers(meshcat, CFG, prefix=prefix)
    return markers, markers.CreateDefaultContext()


def fix(markers, ctx, ref=(0.1, 0.04), zs=(0.02, 0.03), zd=(0.015, 0.025),
        support=(0.0, 0.042, 0.12, -0.042, 1.0, 1.0), com=None):
    markers.GetInputPort("reference_com").FixValue(ctx, np.array(ref, dtype=float))
    markers.GetInputPort("simulated_zmp").FixValue(ctx, np.array(zs, dtype=float))
    markers.GetInputPort("desired_zmp").FixValue(ctx, np.array(zd, dtype=float))
    markers.GetInputPort("support").FixValue(ctx, np.array(support, dtype=float))
    if com is not None:
        markers.GetInputPort("desired_com").FixValue(ctx, np.array(com, dtype=float))


def scene(meshcat):
    """Last transform (4x4) and last properties of every path in the Meshcat scene."""
    transforms, properties = {}, {}
    for c in static_html_commands(meshcat.StaticHtml()):
        if c["type"] == "set_transform":
            transforms[c["path"]] = np.array(c["matrix"]).reshape(4, 4).T
        elif c["type"] == "set_property":
            properties[(c["path"], c["property"])] = c["value"]
    return transforms, properties


def test_ports(meshcat):
    markers, _ = make_markers(meshcat, "/test/ports")
    sizes = {markers.get_input_port(i).get_name(): markers.get_input_port(i).size()
             for i in range(markers.num_input_ports())}
    assert sizes == {"reference_com": 2, "simulated_zmp": 2, "desired_zmp": 2, "support": 6, "desired_com": 3}
    assert markers.num_output_ports() == 0


def test_needs_a_meshcat():
    with pytest.raises(ValueError):
        WalkMarkers(None, CFG)


def test_constructor_creates_every_marker(meshcat):
    markers, _ = make_markers(meshcat, "/test/create")
    for name, path in markers.paths.items():
        assert meshcat.HasPath(path), name


def test_publish_moves_the_markers(meshcat):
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
    # Double support: both soles and the bridge are shown.
    for name in ("left_sole", "right_sole", "bridge", "desired_com"):
        assert props[(P[name], "visible")] is True, name

    # Single support on the right foot: the left sole and the bridge go away.
    fix(markers, ctx, support=(0.0, 0.042, 0.12, -0.042, 0.0, 1.0))
    markers.ForcedPublish(ctx)
    X, props = scene(meshcat)
    assert props[(P["left_sole"], "visible")] is False
    assert props[(P["bridge"], "visible")] is False
    assert props[(P["right_sole"], "visible")] is True
    dx = 0.5 * (CFG.sole_toe_m - CFG.sole_heel_m)
    assert np.allclose(X[P["right_sole"]][0:2, 3], [0.12 + dx, -0.042])
    assert props[(P["desired_com"], "visible")] is True


def test_desired_com_hidden_when_unconnected(meshcat):
    markers, ctx = make_markers(meshcat, "/test/nocom")
    fix(markers, ctx)
    markers.ForcedPublish(ctx)
    _, props = scene(meshcat)
    assert props[(markers.paths["desired_com"], "visible")] is False


def test_periodic_publish_goes_into_the_recording():
    meshcat = Meshcat()
    builder = DiagramBuilder()
    markers = builder.AddNamedSystem("markers", WalkMarkers(meshcat, CFG, prefix="/test/rec"))
    diagram = builder.Build()
    from pydrake.systems.analysis import Simulator
    sim = Simulator(diagram)
    ctx = markers.GetMyMutableContextFromRoot(sim.get_mutable_context())
    fix(markers, ctx, ref=(0.0, 0.0))
    meshcat.StartRecording(frames_per_second=64.0)
    sim.AdvanceTo(0.1)
    fix(markers, ctx, ref=(0.2, -0.05), support=(0.0, 0.042, 0.12, -0.042, 1.0, 0.0))
    sim.AdvanceTo(0.2)
    meshcat.StopRecording()
    meshcat.PublishRecording()
    (animation,) = [c for c in static_html_commands(meshcat.StaticHtml()) if c["type"] == "set_animation"]
    clips = {a["path"]: {t["name"]: t["keys"] for t in a["clip"]["tracks"]} for a in animation["animations"]}
    keys = clips[markers.paths["reference_com"]][".position"]
    first, last = keys[0], keys[-1]
    assert first["time"] == 0 and np.allclose(first["value"], [0.0, 0.0, CFG.com_height_m])
    assert np.allclose(last["value"], [0.2, -0.05, CFG.com_height_m])
    assert last["time"] >= 12  # frames at 64 fps: 0.2 s
    visible = clips[markers.paths["right_sole"]][".visible"]
    assert visible[0]["value"] is True and visible[-1]["value"] is False
    assert ".scale" in clips[markers.paths["bridge_scale"]]


@pytest.mark.parametrize("right", [(0.12, -0.042), (-0.12, -0.042), (0.0, -0.042), (0.2, -0.1), (0.05, 0.15)])
def test_bridge_makes_the_exact_hull(right):
    left = np.array([0.0, 0.042])
    right = np.array(right)
    origin, sides = bridge_parallelogram(left, right, *SOLE)
    hull = support_region(np.array([*left, *right, 1.0, 1.0]), *SOLE)
    rects = [sole_polygon(left, *SOLE), sole_polygon(right, *SOLE)]
    inv = np.linalg.pinv(sides)
    rng = np.random.default_rng(0)
    lo, hi = hull.min(axis=0) - 0.01, hull.max(axis=0) + 0.01
    points = rng.uniform(lo, hi, size=(4000, 2))
    mismatches = 0
    for p in points:
        ab = inv @ (p - origin)
        in_bridge = bool(np.all(ab >= -1e-9) and np.all(ab <= 1 + 1e-9)) and np.allclose(sides @ ab, p - origin)
        in_union = in_bridge or any(point_in_polygon(r, p) for r in rects)
        if in_union != point_in_polygon(hull, p):
            mismatches += 1
    assert mismatches == 0


def test_parallelogram_transforms_map_the_unit_square():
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


def test_push_arrow_ports():
    """PushArrow reads a 2-vector force and the plant's body poses, and outputs nothing."""
    arrow = PushArrow(Meshcat(), 1)
    assert [arrow.get_input_port(i).get_name() for i in range(arrow.num_input_ports())] == [
        "push_force", "body_poses"]
    assert arrow.push_force_input.size() == 2 and arrow.num_output_ports() == 0


def test_push_arrow_ends_at_the_pushed_point_along_the_force():
    """The arrow's frame has z along the force and its tip (tail + length + head) at X_WB * p_BoBq_B."""
    arrow = PushArrow(Meshcat(), 1, p_BoBq_B=(0.01, 0.0, 0.02), length_per_newton_m=0.02)
    X_WB = RigidTransform(RollPitchYaw(0.0, 0.0, 0.5), [0.3, -0.1, 0.25])
    X_WA, length = arrow.arrow_pose((3.0, -4.0), X_WB)
    assert length == pytest.approx(0.1)  # 5 N x 0.02 m/N
    z = X_WA.rotation().matrix()[:, 2]
    assert np.allclose(z, [0.6, -0.8, 0.0])
    tip = X_WA.translation() + z * (length + arrow._head_m)
    assert np.allclose(tip, X_WB.multiply(np.array([0.01, 0.0, 0.02])))
    assert arrow.arrow_pose((0.0, 0.0), X_WB) is None


def test_push_arrow_is_shown_only_while_pushed():
    """A forced publish shows the arrow for a non-zero force and hides it for none."""
    meshcat = Meshcat()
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


def test_push_arrow_refuses_bad_arguments():
    """No Meshcat, or a non-positive arrow scale, is refused naming the argument."""
    with pytest.raises(ValueError):
        PushArrow(None, 1)
    with pytest.raises(ValueError, match="length_per_newton_m"):
        PushArrow(Meshcat(), 1, length_per_newton_m=0.0)
