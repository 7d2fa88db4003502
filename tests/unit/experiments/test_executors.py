"""simreg_drake.experiments.executors: InlineExecutor, open_executor and run_trials."""

import concurrent.futures

import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.core.push import Push
from simreg_drake.errors import ConfigError
from simreg_drake.experiments.executors import MAX_JOBS, InlineExecutor, open_executor, run_trials
from simreg_drake.experiments.trials import TrialSpec

CFG = WalkConfig().validate()


def test_inline_executor_runs_at_submit():
    """InlineExecutor runs a call at submit: its result or its exception through the future; Ctrl-C propagates."""
    ex = InlineExecutor()
    assert ex.submit(lambda a, b=0: a + b, 1, b=2).result() == 3
    f = ex.submit(lambda: 1 / 0)
    assert isinstance(f.exception(), ZeroDivisionError)

    def interrupted():
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        ex.submit(interrupted)


def test_open_executor_kinds_and_job_counts():
    """--jobs 1 runs inline, more a process pool; a bad count is refused naming --jobs and its range."""
    with open_executor(1) as ex:
        assert isinstance(ex, InlineExecutor)
    with open_executor(2) as ex:
        assert isinstance(ex, concurrent.futures.ProcessPoolExecutor)
    for bad in (0, MAX_JOBS + 1, 1.5, True):
        with pytest.raises(ConfigError, match=f"^--jobs: .*{MAX_JOBS}"):
            with open_executor(bad):
                pass


def test_run_trials_keeps_order_and_reports_progress():
    """run_trials returns outcomes in the specs' order and calls progress once per finished trial."""
    calls = []
    specs = [TrialSpec("pendulum", "simreg", CFG, (Push.from_impulse(0.8, imp, 0.0, 0.1),), duration_s=3.0)
             for imp in (9.0, 0.0)]
    outs = run_trials(InlineExecutor(), specs, progress=lambda d, n: calls.append((d, n)))
    assert [o.fell for o in outs] == [True, False]
    assert calls == [(1, 2), (2, 2)]


def test_run_trials_validates_every_spec_first():
    """A bad spec anywhere in the list raises before any trial runs."""
    ran = []

    class Recording(InlineExecutor):
        def submit(self, fn, *args, **kwargs):
            ran.append(args)
            return super().submit(fn, *args, **kwargs)
    with pytest.raises(ConfigError, match="^mass_scale"):
        run_trials(Recording(), [TrialSpec("pendulum", "simreg", CFG, duration_s=0.1),
                                 TrialSpec("pendulum", "simreg", CFG, mass_scale=0.0)])
    assert ran == []
