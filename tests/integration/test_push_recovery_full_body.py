"""Push recovery of the full body (mighty-dynamic): a push past the time-slaved baseline's frontier, recovered."""

import pytest

from simreg_drake.core.push import Push
from simreg_drake.experiments.push_sweep import push_phase_times
from simreg_drake.experiments.trials import TrialSpec, nominal_events, nominal_result, run_trial
from simreg_drake.models.registry import model_spec

pytestmark = pytest.mark.slow

FORWARD_DOUBLE_SUPPORT_NS = 1.4
"""A forward push in the double support before the 2nd step (N s, 0.1 s): above the baseline's frontier
there (1.0 N s) and below simreg's (1.6 N s) in docs/push_recovery.md."""


def test_full_body_recovers_a_forward_push_that_fells_the_baseline():
    """The full body's trial walk survives a forward push in double support that fells the baseline on the same walk."""
    spec = model_spec("mighty-dynamic")
    config = spec.trial_preset()
    nominal = nominal_result("mighty-dynamic", config, spec.trial_duration_s)
    t = push_phase_times(nominal.events, config)["double"]
    push = (Push.from_impulse(t, FORWARD_DOUBLE_SUPPORT_NS, 0.0, 0.1),)
    events = nominal_events(nominal)
    simreg = run_trial(TrialSpec("mighty-dynamic", "simreg", config, push, nominal_events=events))
    baseline = run_trial(TrialSpec("mighty-dynamic", "zmp-preview", config, push, nominal_events=events))
    assert simreg.error == "" and baseline.error == ""
    assert simreg.survived and not simreg.fell, simreg
    assert not baseline.survived, baseline
