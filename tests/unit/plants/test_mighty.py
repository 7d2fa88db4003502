"""simreg_drake.plants.mighty: models/mighty.urdf, its loader, the standing pose, the task Jacobians."""

from __future__ import annotations

import logging
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from pydrake.geometry import Box, Role
from pydrake.multibody.parsing import PackageMap, Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import JointIndex
from pydrake.systems.framework import DiagramBuilder

from simreg_drake.errors import ConfigError, SimregError, StandingPoseError
from simreg_drake.plants import mighty
from tests.helpers.cli import ROOT as REPO_ROOT
from tests.helpers.cli import subprocess_env

DATA_DIR = Path(os.environ.get("SIMREG_MIGHTY_DATA", "/nonexistent"))
"""The authors' model data of mighty (mighty.ztk), which the repository does not ship (tools/make_mighty_urdf.py)."""

# Joint limits [deg] and motors of mighty.ztk (RoKi), per joint.
ZTK_JOINTS = {
    "left_shoulder_flexion": (-90, 90, "RE-max21-belt"),
    "left_shoulder_abduction": (0, 90, "RE-max21-belt"),
    "left_elbow_rotation": (-90, 90, "RE-max17"),
    "left_elbow_flexion": (0, 90, "RE-max21-belt"),
    "left_hip_flexion": (-30, 90, "RE-max24-belt"),
    "left_hip_abduction": (-30, 90, "RE-max24-belt"),
    "left_knee_rotation": (-90, 90, "RE-max21"),
    "left_knee_flexion": (0, 100, "RE-max24-belt"),
    "left_ankle_flexion": (-20, 90, "RE-max21"),
    "left_ankle_abduction": (-90, 20, "RE-max24-belt"),
    "right_shoulder_flexion": (-90, 90, "RE-max21-belt"),
    "right_shoulder_abduction": (0, 90, "RE-max21-belt"),
    "right_elbow_rotation": (-90, 90, "RE-max17"),
    "right_elbow_flexion": (0, 90, "RE-max21-belt"),
    "right_hip_flexion": (-30, 90, "RE-max24-belt"),
    "right_hip_abduction": (-30, 90, "RE-max24-belt"),
    "right_knee_rotation": (-90, 90, "RE-max21"),
    "right_knee_flexion": (0, 100, "RE-max24-belt"),
    "right_ankle_flexion": (-20, 90, "RE-max24-belt"),  # the ztk's; the left one is RE-max21
    "right_ankle_abduction": (-90, 20, "RE-max24-belt"),
}
# (motor constant [N m/A], admittance [1/ohm], max voltage [V], gear ratio)
ZTK_MOTORS = {
    "RE-max17": (2.17e-2, 0.025189, 24.0, 100.0),
    "RE-max21": (2.53e-2, 0.045872, 24.0, 100.0),
    "RE-max21-belt": (2.53e-2, 0.045872, 24.0, 120.0),
    "RE-max24-belt": (3.01e-2, 0.076336, 24.0, 120.0),
}


def stall_torque(motor: str) -> float:
    k, admittance, volts, gear = ZTK_MOTORS[motor]
    return k * volts * admittance * gear


@pytest.fixture(scope="module")
def robot():
    """A finalized plant with mighty and a SceneGraph, and a default context."""
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.001)
    instance = mighty.add_mighty(plant)
    plant.Finalize()
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    return plant, scene_graph, instance, diagram, context


def test_parses_without_warnings(caplog):
    """Drake parses the URDF in strict mode and logs no warning."""
    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    parser.SetStrictParsing()
    mighty.add_mighty_package(parser.package_map())
    with caplog.at_level(logging.WARNING, logger="drake"):
        parser.AddModels(str(mighty.MODELS_DIR / "mighty.urdf"))
        plant.Finalize()
    assert [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING] == []


def test_parse_in_subprocess_prints_no_warning():
    """Parsing in a fresh interpreter prints nothing on stderr (no warning of any kind)."""
    code = (
        "from pydrake.multibody.plant import MultibodyPlant\n"
        "from simreg_drake.plants.mighty import add_mighty\n"
        "p = MultibodyPlant(0.0); add_mighty(p); p.Finalize()\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                          env=subprocess_env())
    assert done.returncode == 0, done.stderr
    assert done.stderr.strip() == "", done.stderr


def test_degrees_of_freedom(robot):
    """20 revolute joints with the model's names plus a quaternion floating base: 27 q, 26 v."""
    plant, _, instance, _, _ = robot
    assert plant.num_positions() == 27
    assert plant.num_velocities() == 26
    joints = [plant.get_joint(JointIndex(i)) for i in range(plant.num_joints())]
    revolute = [j.name() for j in joints if j.type_name() == "revolute"]
    assert revolute == list(mighty.JOINT_NAMES)
    torso = plant.GetBodyByName(mighty.TORSO_BODY, instance)
    assert torso.is_floating_base_body()
    assert torso.has_quaternion_dofs()
    assert list(ZTK_JOINTS) == list(mighty.JOINT_NAMES)
    for side in ("left", "right"):
        assert all(name.startswith(side) for name in mighty.LEG_JOINTS[side] + mighty.ARM_JOINTS[side])


def test_total_mass(robot):
    """Total mass is 5.53 +- 0.05 kg."""
    plant, _, instance, _, context = robot
    plant_context = plant.GetMyContextFromRoot(context)
    assert plant.CalcTotalMass(plant_context, [instance]) == pytest.approx(5.53, abs=0.05)


def test_inertias_physically_valid(robot):
    """Every body's spatial inertia is physically valid; only the welded hand/sole frames are massless."""
    plant, _, instance, _, _ = robot
    massless = set()
    for index in plant.GetBodyIndices(instance):
        body = plant.get_body(index)
        M = body.default_spatial_inertia()
        assert M.IsPhysicallyValid(), body.name()
        assert M.CalcRotationalInertia().CouldBePhysicallyValid(), body.name()
        if body.default_mass() > 0:
            assert np.all(np.linalg.eigvalsh(M.CalcRotationalInertia().CopyToFullMatrix3()) > 0)
        else:
            massless.add(body.name())
    assert massless == {"left_hand", "right_hand", "left_sole", "right_sole"}


def test_joint_limits_match_ztk(robot):
    """Each joint's position limits are the ztk min/max in radians."""
    plant, _, instance, _, _ = robot
    for name, (lo_deg, hi_deg, _) in ZTK_JOINTS.items():
        joint = plant.GetJointByName(name, instance)
        assert joint.position_lower_limits()[0] == pytest.approx(math.radians(lo_deg), abs=1e-7)
        assert joint.position_upper_limits()[0] == pytest.approx(math.radians(hi_deg), abs=1e-7)


def test_effort_limits_are_stall_torques(robot):
    """Every joint has one actuator whose effort limit is its motor's stall torque k V a G."""
    plant, _, instance, _, _ = robot
    assert plant.num_actuators() == 20
    actuators = {}
    for index in plant.GetJointActuatorIndices(instance):
        actuator = plant.get_joint_actuator(index)
        actuators[actuator.joint().name()] = actuator
    assert set(actuators) == set(mighty.JOINT_NAMES)
    for name, (_, _, motor) in ZTK_JOINTS.items():
        effort = actuators[name].effort_limit()
        assert effort > 0
        assert effort == pytest.approx(stall_torque(motor), rel=1e-6), name
        k, _, volts, gear = ZTK_MOTORS[motor]
        velocity = plant.GetJointByName(name, instance).velocity_upper_limits()[0]
        assert velocity == pytest.approx(volts / (k * gear), rel=1e-6), name
        assert actuators[name].default_gear_ratio() == gear
    # The README's rounded figures.
    assert stall_torque("RE-max24-belt") == pytest.approx(6.6, abs=0.05)
    assert stall_torque("RE-max21") == pytest.approx(2.8, abs=0.05)
    assert stall_torque("RE-max17") == pytest.approx(1.3, abs=0.05)


def test_sole_collision_boxes(robot):
    """The only collision geometry: a 0.099 x 0.072 x 0.0092 m box per sole, toe 0.0564 and heel 0.0426 m."""
    plant, scene_graph, instance, diagram, context = robot
    inspector = scene_graph.model_inspector()
    assert inspector.NumGeometriesWithRole(Role.kProximity) == 2
    plant_context = plant.GetMyContextFromRoot(context)
    for side in ("left", "right"):
        sole = plant.GetFrameByName(mighty.SOLE_FRAMES[side], instance)
        (geometry,) = plant.GetCollisionGeometriesForBody(sole.body())
        shape = inspector.GetShape(geometry)
        assert isinstance(shape, Box)
        assert (shape.width(), shape.depth(), shape.height()) == pytest.approx((0.099, 0.072, 0.0092))
        # Box pose in the sole frame.
        X_BG = inspector.GetPoseInFrame(geometry)
        X_SG = sole.GetFixedPoseInBodyFrame().inverse() @ X_BG
        center = X_SG.translation()
        assert np.allclose(X_SG.rotation().matrix(), np.eye(3))
        assert center[0] + shape.width() / 2 == pytest.approx(mighty.SOLE_TOE_M, abs=1e-9)
        assert center[0] - shape.width() / 2 == pytest.approx(-mighty.SOLE_HEEL_M, abs=1e-9)
        assert center[1] == pytest.approx(0.0, abs=1e-9)
        assert shape.depth() / 2 == pytest.approx(mighty.SOLE_HALF_WIDTH_M)
        assert center[2] - shape.height() / 2 == pytest.approx(0.0, abs=1e-9)
        assert shape.height() == pytest.approx(mighty.SOLE_THICKNESS_M)
        # At the zero pose the sole frame is level, directly below the
        # ankle-pitch axis, 0.0577 m down, and 0.3667 m below the torso frame.
        X_WS = sole.CalcPoseInWorld(plant_context)
        ankle = plant.GetJointByName(f"{side}_ankle_flexion", instance)
        p_WA = ankle.frame_on_child().CalcPoseInWorld(plant_context).translation()
        assert np.allclose(X_WS.rotation().matrix(), np.eye(3))
        assert X_WS.translation()[0] == pytest.approx(p_WA[0], abs=1e-9)
        assert p_WA[2] - X_WS.translation()[2] == pytest.approx(mighty.ANKLE_HEIGHT_M, abs=1e-9)
        assert X_WS.translation()[2] == pytest.approx(-mighty.ZERO_POSE_TORSO_HEIGHT_M, abs=1e-9)
        assert X_WS.translation()[1] == pytest.approx(0.042 if side == "left" else -0.042, abs=1e-9)


def test_standing_pose_com_height(robot):
    """standing_pose(0.27 m) puts the COM 0.27 +- 1e-3 m above level soles on z = 0, torso upright."""
    plant, _, instance, _, context = robot
    q = mighty.standing_pose(plant, context, com_height_m=0.27, foot_y_m=0.045)
    assert q.shape == (plant.num_positions(),)
    check = plant.CreateDefaultContext()
    plant.SetPositions(check, q)
    p_WC = plant.CalcCenterOfMassPositionInWorld(check, [instance])
    assert p_WC[2] == pytest.approx(0.27, abs=1e-3)
    assert p_WC[:2] == pytest.approx([0.0, 0.0], abs=1e-3)
    for side, y in (("left", 0.045), ("right", -0.045)):
        X_WS = plant.GetFrameByName(mighty.SOLE_FRAMES[side], instance).CalcPoseInWorld(check)
        assert X_WS.translation() == pytest.approx([0.0, y, 0.0], abs=1e-5)
        assert np.allclose(X_WS.rotation().matrix(), np.eye(3), atol=1e-5)
    X_WT = plant.GetBodyByName(mighty.TORSO_BODY, instance).EvalPoseInWorld(check)
    assert np.allclose(X_WT.rotation().matrix(), np.eye(3), atol=1e-9)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    assert np.all(q >= lower - 1e-6) and np.all(q <= upper + 1e-6)
    for name, angle in mighty.ARM_NEUTRAL_ANGLES.items():
        assert plant.GetJointByName(name, instance).get_angle(check) == pytest.approx(angle)
    # The caller's context is left alone.
    assert np.array_equal(plant.GetPositions(plant.GetMyContextFromRoot(context)),
                          plant.GetDefaultPositions())


@pytest.mark.parametrize(
    "kwargs, error",
    [
        ({"com_height_m": float("nan"), "foot_y_m": 0.045}, ConfigError),
        ({"com_height_m": -0.1, "foot_y_m": 0.045}, ConfigError),
        ({"com_height_m": 0.27, "foot_y_m": 0.02}, ConfigError),
        ({"com_height_m": 0.27, "foot_y_m": float("inf")}, ConfigError),
        ({"com_height_m": 0.35, "foot_y_m": 0.045}, StandingPoseError),
        ({"com_height_m": 0.27, "foot_y_m": 0.045, "arm_angles": {"left_knee_flexion": 0.1}},
         ConfigError),
        ({"com_height_m": 0.27, "foot_y_m": 0.045, "arm_angles": {"left_elbow_flexion": -0.1}},
         ConfigError),
    ],
)
def test_standing_pose_rejects_bad_input(robot, kwargs, error):
    """standing_pose raises a SimregError subclass for bad or unreachable requests."""
    plant, _, _, _, context = robot
    with pytest.raises(error) as caught:
        mighty.standing_pose(plant, context, **kwargs)
    assert isinstance(caught.value, SimregError)


def test_loads_from_package_url():
    """The package URL resolves to models/mighty.urdf and loads the 'mighty' instance."""
    package_map = PackageMap.MakeEmpty()
    mighty.add_mighty_package(package_map)
    mighty.add_mighty_package(package_map)  # idempotent
    resolved = Path(package_map.ResolveUrl(mighty.MIGHTY_URDF_URL))
    assert resolved.resolve() == (mighty.MODELS_DIR / "mighty.urdf").resolve()
    plant = MultibodyPlant(0.0)
    parser = Parser(plant)
    mighty.add_mighty_package(parser.package_map())
    (instance,) = parser.AddModelsFromUrl(mighty.MIGHTY_URDF_URL)
    assert plant.GetModelInstanceName(instance) == mighty.MODEL_NAME
    second = mighty.add_mighty(plant, model_name_prefix="second")
    assert plant.GetModelInstanceName(second) == "second::mighty"
    plant.Finalize()
    assert plant.num_positions() == 54
    with pytest.raises(ConfigError):
        mighty.add_mighty(plant)


@pytest.mark.skipif(not (DATA_DIR / "mighty.ztk").is_file(),
                    reason="the authors' model data of mighty is not in the repository; set SIMREG_MIGHTY_DATA "
                           "to its folder to check models/mighty.urdf against it")
def test_committed_urdf_is_what_the_tool_writes():
    """tools/make_mighty_urdf.py --check finds models/mighty.urdf up to date with the ztk."""
    done = subprocess.run(
        [sys.executable, str(REPO_ROOT / "tools" / "make_mighty_urdf.py"), "--data", str(DATA_DIR), "--check"],
        capture_output=True, text=True, timeout=60,
    )
    assert done.returncode == 0, done.stderr


def test_make_mighty_plant_and_torso_height_index():
    """make_mighty_plant: a finalized continuous plant of mighty alone; torso_z_index is the base's z."""
    plant = mighty.make_mighty_plant()
    assert plant.is_finalized() and plant.time_step() == 0.0
    assert (plant.num_positions(), plant.num_velocities(), plant.num_model_instances()) == (27, 26, 3)
    ctx = plant.CreateDefaultContext()
    q = plant.GetPositions(ctx)
    q[mighty.torso_z_index(plant)] = 0.123
    plant.SetPositions(ctx, q)
    torso = plant.GetBodyByName(mighty.TORSO_BODY)
    assert torso.EvalPoseInWorld(ctx).translation()[2] == pytest.approx(0.123)


def test_task_jacobians_match_finite_differences(robot):
    """task_jacobians' COM and sole rows map a velocity to the rates of those points (finite differences)."""
    plant = mighty.make_mighty_plant()
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(2)
    q0 = plant.GetPositions(ctx)
    q0[7:] = rng.uniform(-0.2, 0.2, 20)
    plant.SetPositions(ctx, q0)
    soles = [plant.GetFrameByName(mighty.SOLE_FRAMES[s]) for s in ("left", "right")]
    torso = plant.GetBodyByName(mighty.TORSO_BODY).body_frame()
    J_com, J_l, J_r, J_b = mighty.task_jacobians(plant, ctx, soles, torso)
    assert J_com.shape == (3, 26) and J_l.shape == J_r.shape == J_b.shape == (6, 26)
    v = rng.normal(0.0, 1.0, 26)
    h = 1e-7

    def points(q):
        plant.SetPositions(ctx, q)
        return (plant.CalcCenterOfMassPositionInWorld(ctx), soles[0].CalcPoseInWorld(ctx).translation(),
                soles[1].CalcPoseInWorld(ctx).translation())
    plant.SetPositions(ctx, q0)
    qdot = plant.MapVelocityToQDot(ctx, v)
    before, after = points(q0), points(q0 + h * qdot)
    for J, a, b in zip((J_com, J_l[3:6], J_r[3:6]), before, after):
        np.testing.assert_allclose((b - a) / h, J @ v, rtol=1e-4, atol=1e-5)


URDFS = {
    "broken.urdf": '<robot name="mighty"><link name="a"/>\n',
    "other.urdf": '<robot name="other"><link name="a"/></robot>\n',
    "nojoints.urdf": '<robot name="mighty"><link name="body"/></robot>\n',
}


@pytest.mark.parametrize("name, token", [("missing.urdf", "missing.urdf"), ("broken.urdf", "broken.urdf"),
                                         ("other.urdf", "'other'"), ("nojoints.urdf", "'left_shoulder_flexion'")])
def test_add_mighty_refuses_a_urdf_that_is_not_mighty(tmp_path, name, token):
    """urdf_path that does not exist, does not parse or is not mighty: ConfigError naming mighty_urdf."""
    for n, text in URDFS.items():
        (tmp_path / n).write_text(text)
    with pytest.raises(ConfigError, match="^mighty_urdf") as e:
        mighty.add_mighty(MultibodyPlant(0.0), urdf_path=str(tmp_path / name))
    assert token in str(e.value)


def test_add_mighty_loads_a_copy_of_the_bundled_urdf(tmp_path):
    """A copy of models/mighty.urdf loads as the same robot (its meshes resolve to the bundled ones)."""
    import shutil
    copy = tmp_path / "mighty_copy.urdf"
    shutil.copy(mighty.MODELS_DIR / "mighty.urdf", copy)
    plant = mighty.make_mighty_plant(str(copy))
    bundled = mighty.make_mighty_plant()
    assert plant.num_positions() == bundled.num_positions()
    assert plant.CalcTotalMass(plant.CreateDefaultContext()) == pytest.approx(
        bundled.CalcTotalMass(bundled.CreateDefaultContext()))
