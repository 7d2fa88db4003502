"""Tests of simreg_drake.stance_feedback and the sole positions of ComEstimator (beyond the paper)."""

import numpy as np
import pytest
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import DiagramBuilder

from simreg_drake import mighty
from simreg_drake.com_estimator import ComEstimator
from simreg_drake.stance_feedback import StanceFootFeedback, stance_from_measurement

PLANNED = [0.07, 0.042, 0.01, 0.0, -0.042, 0.0]
MEASURED = [0.2, 0.3, 0.4, -0.003, -0.041, 0.0005]  # the right (stance) sole 3 mm behind, 1 mm in


def test_single_support_moves_the_swing_target_by_minus_the_stance_offset():
    """Right foot grounded 3 mm behind its footprint: the left (swing) target moves 3 mm forward, 1 mm out."""
    out = stance_from_measurement(PLANNED, MEASURED, [0.0, 0.042, 0.0, -0.042, 0.0, 1.0])
    np.testing.assert_allclose(out, [0.073, 0.041, 0.01, 0.0, -0.042, 0.0])


def test_double_support_and_the_air_leave_the_targets_alone():
    """With both feet (or neither) grounded the targets are the controller's."""
    for down in ((1.0, 1.0), (0.0, 0.0)):
        out = stance_from_measurement(PLANNED, MEASURED, [0.0, 0.042, 0.0, -0.042, *down])
        np.testing.assert_allclose(out, PLANNED)


def test_system_ports_and_eval():
    """StanceFootFeedback: three inputs, one 6-vector output equal to the kernel's, fed through."""
    s = StanceFootFeedback()
    ctx = s.CreateDefaultContext()
    support = [0.0, 0.042, 0.0, -0.042, 1.0, 0.0]
    s.foot_positions_input.FixValue(ctx, PLANNED)
    s.sole_positions_input.FixValue(ctx, [0.071, 0.043, 0.0, 0.5, 0.5, 0.5])
    s.support_input.FixValue(ctx, support)
    assert [s.get_input_port(i).get_name() for i in range(3)] == ["foot_positions", "sole_positions", "support"]
    np.testing.assert_allclose(s.foot_positions_output.Eval(ctx),
                               [0.07, 0.042, 0.01, -0.001, -0.043, 0.0])
    assert all(s.HasDirectFeedthrough(i, 0) for i in range(3))


def test_com_estimator_sole_positions_are_the_sole_frames():
    """ComEstimator with sole frames outputs their world positions, from the same state as the COM."""
    builder = DiagramBuilder()
    plant = builder.AddSystem(MultibodyPlant(0.0))
    instance = mighty.add_mighty(plant)
    plant.Finalize()
    frames = [plant.GetFrameByName(mighty.SOLE_FRAMES[side]) for side in ("left", "right")]
    est = builder.AddSystem(ComEstimator(plant, [instance], frames))
    builder.Connect(plant.get_state_output_port(), est.plant_state_input)
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    q = plant.GetPositions(pc)
    q[4:7] = [0.1, -0.2, 0.3]
    plant.SetPositions(pc, q)
    out = est.sole_positions_output.Eval(est.GetMyContextFromRoot(ctx))
    expected = np.concatenate([f.CalcPoseInWorld(pc).translation() for f in frames])
    np.testing.assert_allclose(out, expected)
    assert ComEstimator(plant, [instance]).sole_positions_output is None
    with pytest.raises(ValueError, match="sole_frames"):
        ComEstimator(plant, [instance], frames[:1])
