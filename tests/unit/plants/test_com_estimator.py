"""simreg_drake.plants.com_estimator: ComEstimator, the measured COM (and soles) of a MultibodyPlant."""

import numpy as np
import pytest
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from simreg_drake.errors import ConfigError
from simreg_drake.plants import mighty
from simreg_drake.plants.com_estimator import ComEstimator
from tests.helpers.plants import add_box_on_ground
from tests.helpers.systems import feedthrough, ports


def _box_on_ground(mass=2.0, com_offset=(0.01, -0.02)):
    builder = DiagramBuilder()
    plant, body = add_box_on_ground(builder, mass, com_offset)
    estimator = builder.AddSystem(ComEstimator(plant, [plant.GetModelInstanceByName("DefaultModelInstance")]))
    builder.Connect(plant.get_state_output_port(), estimator.plant_state_input)
    sim = Simulator(builder.Build())
    plant.SetFreeBodyPose(plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), body,
                          RigidTransform([0.0, 0.0, 0.012]))
    return plant, estimator, sim


@pytest.fixture(scope="module")
def mighty_estimator():
    """A plant of mighty alone and a ComEstimator on it with the sole frames, in a diagram."""
    builder = DiagramBuilder()
    plant = builder.AddSystem(MultibodyPlant(0.0))
    instance = mighty.add_mighty(plant)
    plant.Finalize()
    frames = [plant.GetFrameByName(mighty.SOLE_FRAMES[side]) for side in ("left", "right")]
    est = builder.AddSystem(ComEstimator(plant, [instance], frames))
    builder.Connect(plant.get_state_output_port(), est.plant_state_input)
    return plant, instance, frames, est, builder.Build()


def test_ports_and_feedthrough(mighty_estimator):
    """plant_state (53) -> com_state (4), com_position (3), sole_positions (6), each fed through."""
    plant, instance, frames, est, _ = mighty_estimator
    assert ports(est) == ([("plant_state", 53)], [("com_state", 4), ("com_position", 3), ("sole_positions", 6)])
    assert all(feedthrough(est).values())
    bare = ComEstimator(plant, [instance])
    assert ports(bare)[1] == [("com_state", 4), ("com_position", 3)] and bare.sole_positions_output is None


def test_com_estimator_matches_the_plant_in_a_short_simulation():
    """A box settling on the ground (simulated 50 ms, still moving): the plant's own COM position and velocity."""
    plant, estimator, sim = _box_on_ground()
    sim.AdvanceTo(0.05)
    ctx = sim.get_context()
    pc, ec = plant.GetMyContextFromRoot(ctx), estimator.GetMyContextFromRoot(ctx)
    p = plant.CalcCenterOfMassPositionInWorld(pc)
    v = plant.CalcCenterOfMassTranslationalVelocityInWorld(pc)
    assert np.linalg.norm(v) > 0.0
    assert np.allclose(estimator.com_position_output.Eval(ec), p)
    assert np.allclose(estimator.com_state_output.Eval(ec), [p[0], p[1], v[0], v[1]])


def test_sole_positions_are_the_sole_frames(mighty_estimator):
    """With sole frames the estimator outputs their world positions, from the same state as the COM."""
    plant, instance, frames, est, diagram = mighty_estimator
    ctx = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    q = plant.GetPositions(pc)
    q[4:7] = [0.1, -0.2, 0.3]
    plant.SetPositions(pc, q)
    out = est.sole_positions_output.Eval(est.GetMyContextFromRoot(ctx))
    expected = np.concatenate([f.CalcPoseInWorld(pc).translation() for f in frames])
    np.testing.assert_allclose(out, expected)
    assert est.com_position_output.Eval(est.GetMyContextFromRoot(ctx)) == pytest.approx(
        plant.CalcCenterOfMassPositionInWorld(pc, [instance]))


def test_fixed_states_give_their_own_com_in_two_contexts(mighty_estimator):
    """Two contexts with fixed states, evaluated alternately, each give their own state's COM."""
    plant, instance, frames, est, _ = mighty_estimator
    ref = plant.CreateDefaultContext()
    contexts, expected = [], []
    for shift in (0.0, 0.25):
        x = plant.GetPositionsAndVelocities(ref).copy()
        x[4] = shift
        x[27 + 3] = 0.5 + shift  # torso x velocity
        ctx = est.CreateDefaultContext()
        est.plant_state_input.FixValue(ctx, x)
        contexts.append(ctx)
        plant.SetPositionsAndVelocities(ref, x)
        p = plant.CalcCenterOfMassPositionInWorld(ref, [instance])
        v = plant.CalcCenterOfMassTranslationalVelocityInWorld(ref, [instance])
        expected.append([p[0], p[1], v[0], v[1]])
    for _ in range(2):
        for ctx, e in zip(contexts, expected):
            np.testing.assert_allclose(est.com_state_output.Eval(ctx), e, atol=1e-12)


def test_needs_both_sole_frames(mighty_estimator):
    """sole_frames must be the (left, right) pair."""
    plant, instance, frames, _, _ = mighty_estimator
    with pytest.raises(ConfigError, match="sole_frames"):
        ComEstimator(plant, [instance], frames[:1])
