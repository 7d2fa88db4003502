"""simreg_drake.plants.full_body: mighty's MultibodyPlant with sole-corner contact and PD servos."""

import dataclasses

import numpy as np
import pytest
from pydrake.geometry import HalfSpace, Role, Sphere
from pydrake.multibody.tree import JointActuatorIndex
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from simreg_drake.config import FullBodyConfig
from simreg_drake.plants import mighty
from simreg_drake.plants.full_body import add_mighty_dynamic_plant

FB = dataclasses.replace(FullBodyConfig(), kp_nm_per_rad=150.0, kd_nms_per_rad=1.5, friction=0.8)


@pytest.fixture(scope="module")
def dynamic_plant():
    builder = DiagramBuilder()
    plant, scene_graph, instance = add_mighty_dynamic_plant(builder, FB)
    return plant, scene_graph, instance, builder.Build()


def test_plant_is_discrete_and_servoed(dynamic_plant):
    """A finalized discrete plant (full_body.time_step_s) of mighty; 20 actuators with the configured PD gains."""
    plant, _, instance, _ = dynamic_plant
    assert plant.is_finalized() and plant.time_step() == FB.time_step_s
    assert plant.GetModelInstanceName(instance) == mighty.MODEL_NAME
    assert plant.num_actuators() == 20
    for i in range(plant.num_actuators()):
        gains = plant.get_joint_actuator(JointActuatorIndex(i)).get_controller_gains()
        assert (gains.p, gains.d) == (FB.kp_nm_per_rad, FB.kd_nms_per_rad)


def test_soles_touch_the_ground_at_their_corners(dynamic_plant):
    """The ground and 4 corner spheres per sole, flush with it; the sole boxes kept off the ground."""
    plant, scene_graph, _, _ = dynamic_plant
    inspector = scene_graph.model_inspector()
    ground = plant.GetCollisionGeometriesForBody(plant.world_body())
    assert [type(inspector.GetShape(g)) for g in ground] == [HalfSpace]
    r = FB.contact_sphere_radius_m
    for side in ("left", "right"):
        frame = plant.GetFrameByName(mighty.SOLE_FRAMES[side])
        geometries = plant.GetCollisionGeometriesForBody(frame.body())
        spheres = [g for g in geometries if isinstance(inspector.GetShape(g), Sphere)]
        assert len(spheres) == 4
        X_SB = frame.GetFixedPoseInBodyFrame().inverse()
        corners = []
        for g in spheres:
            corners.append(np.round(X_SB @ inspector.GetPoseInFrame(g).translation(), 9))
            assert inspector.GetShape(g).radius() == r
        corners = np.array(corners)
        assert np.allclose(sorted(set(corners[:, 0])), [-mighty.SOLE_HEEL_M + r, mighty.SOLE_TOE_M - r])
        assert np.allclose(sorted(set(corners[:, 1])), [-(mighty.SOLE_HALF_WIDTH_M - r), mighty.SOLE_HALF_WIDTH_M - r])
        assert np.allclose(corners[:, 2], r)  # bottoms flush with the sole frame
        boxes = [g for g in geometries if not isinstance(inspector.GetShape(g), Sphere)]
        assert boxes and all(inspector.CollisionFiltered(b, ground[0]) for b in boxes)
        assert not any(inspector.CollisionFiltered(s, ground[0]) for s in spheres)
    assert inspector.NumGeometriesWithRole(Role.kProximity) == 1 + 2 * (4 + 1)


def test_dropped_on_the_ground_it_comes_to_rest_on_its_soles(dynamic_plant):
    """The standing pose held by the servos (desired state fixed) stays up for 0.3 s: no fall through the ground."""
    plant, _, instance, diagram = dynamic_plant
    sim = Simulator(diagram)
    pc = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    q0 = mighty.standing_pose(plant, pc, 0.26, mighty.ANKLE_Y_M)
    plant.SetPositions(pc, q0)
    joints = [plant.get_joint_actuator(JointActuatorIndex(i)).joint() for i in range(plant.num_actuators())]
    desired = np.concatenate([[q0[j.position_start()] for j in joints], np.zeros(len(joints))])
    plant.get_desired_state_input_port(instance).FixValue(pc, desired)
    plant.get_actuation_input_port(instance).FixValue(pc, np.zeros(20))
    sim.AdvanceTo(0.3)
    z = plant.GetPositions(pc)[mighty.torso_z_index(plant)]
    assert z == pytest.approx(q0[mighty.torso_z_index(plant)], abs=0.01)
