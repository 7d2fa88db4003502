"""simreg_drake.extensions.stance_feedback: the swing target moved by the stance sole's offset (beyond the paper)."""

import numpy as np

from simreg_drake.core.gait import SUPPORT_SIZE, Support
from simreg_drake.extensions.stance_feedback import StanceFootFeedback, stance_from_measurement
from tests.helpers.systems import feedthrough, fix, ports, simulate_open_loop

PLANNED = [0.07, 0.042, 0.01, 0.0, -0.042, 0.0]
MEASURED = [0.2, 0.3, 0.4, -0.003, -0.041, 0.0005]  # the right (stance) sole 3 mm behind, 1 mm in


def test_single_support_moves_the_swing_target_by_minus_the_stance_offset():
    """Right foot grounded 3 mm behind its footprint: the left (swing) target moves 3 mm forward, 1 mm out."""
    out = stance_from_measurement(PLANNED, MEASURED, [0.0, 0.042, 0.0, -0.042, 0.0, 1.0])
    np.testing.assert_allclose(out, [0.073, 0.041, 0.01, 0.0, -0.042, 0.0])


def test_double_support_and_the_air_leave_the_targets_alone():
    """With both feet (or neither) grounded the targets are the controller's."""
    for down in ((1.0, 1.0), (0.0, 0.0)):
        np.testing.assert_allclose(stance_from_measurement(PLANNED, MEASURED, [0.0, 0.042, 0.0, -0.042, *down]),
                                   PLANNED)


def test_system_ports_feedthrough_and_eval():
    """StanceFootFeedback: three inputs, one 6-vector output equal to the kernel's, fed through from each."""
    s = StanceFootFeedback()
    assert ports(s) == ([("foot_positions", 6), ("sole_positions", 6), ("support", SUPPORT_SIZE)],
                        [("foot_positions", 6)])
    assert all(feedthrough(s).values())
    ctx = s.CreateDefaultContext()
    fix(s, ctx, foot_positions=PLANNED, sole_positions=[0.071, 0.043, 0.0, 0.5, 0.5, 0.5],
        support=list(Support(0.0, 0.042, 0.0, -0.042, 1.0, 0.0)))
    np.testing.assert_allclose(s.foot_positions_output.Eval(ctx), [0.07, 0.042, 0.01, -0.001, -0.043, 0.0])


def test_short_simulation_tracks_a_drifting_stance_sole():
    """The stance (left) sole drifting 2 mm back over 0.1 s moves the swing target 2 mm forward, tick by tick."""
    out = simulate_open_loop(StanceFootFeedback(), {
        "foot_positions": PLANNED, "support": list(Support(0.07, 0.042, 0.0, -0.042, 1.0, 0.0)),
        "sole_positions": ([0.0, 0.1], [[0.07, 0.042, 0.0, 0.0, -0.042, 0.01],
                                        [0.068, 0.042, 0.0, 0.0, -0.042, 0.01]])}, 0.1)
    t, feet = out["foot_positions"]
    np.testing.assert_allclose(feet[:, 3], 0.0 + 0.02 * t, atol=1e-12)
    np.testing.assert_allclose(feet[:, 0:3], [PLANNED[0:3]] * len(t))
