"""simreg_drake.viz.markers: WalkMarkers (Fig. 12's markers) and PushArrow in Meshcat, live and recorded."""

from __future__ import annotations

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from simreg_drake.errors import ConfigError
from simreg_drake.core.gait import support_region
from simreg_drake.core.polygon import point_in_polygon, sole_polygon
from simreg_drake.models.mighty_replay import mighty_walk_config
from simreg_drake.viz.markers import PushArrow, WalkMarkers, bridge_parallelogram, parallelogram_transforms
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
        support=(0.0, 0.042, 0.12, -0.042, 1.0, 1.0), com=None):
    markers.GetInputPort("reference_com").FixValue(ctx, np.array(ref, dtype=float))
    markers.GetInputPort("simulated_zmp").FixValue(ctx, np.array(zs, dtype=float))
    markers.GetInputPort("desired_zmp").FixValue(ctx, np.array(zd, dtype=float))
    markers.GetInputPort("support").FixValue(ctx, np.array(support, dtype=float))
    if com is not None:
        markers.GetInputPort("desired_com").FixValue(ctx, np.array(com, dtype=float))


def test_ports(meshcat):
    """WalkMarkers reads reference_com, simulated_zmp, desired_zmp (2), support (6), desired_com (3); no output."""
    markers, _ = make_markers(meshcat, "/test/ports")
    assert ports(markers) == ([("reference_com", 2), ("simulated_zmp", 2), ("desired_zmp", 2), ("support", 6),
                               ("desired_com", 3)], [])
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
    assert ".scale" in clips[markers.paths["bridge_scale"]]


@pytest.mark.parametrize("right", [(0.12, -0.042), (-0.12, -0.042), (0.0, -0.042), (0.2, -0.1), (0.05, 0.15)])
def test_bridge_makes_the_exact_hull(right):
    """Both soles plus the bridge parallelogram cover exactly the soles' convex hull (4000 random points)."""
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
