"""Tests of the push-recovery sweeps (issue 5): trials, bisection, Monte Carlo, executors (processes, Dask)."""

import csv
import json
import math
import subprocess
import sys

import pytest

from simreg_drake import cli, sweep, walk
from simreg_drake.config import WalkConfig
from simreg_drake.errors import ConfigError, SimregError
from simreg_drake.push import Push
from simreg_drake.sweep import (InlineExecutor, MonteCarloSettings, TrialSpec, frontier_ratios, monte_carlo_specs,
                                monte_carlo_summary, open_executor, push_sweep, run_trial, run_trials,
                                wilson_interval, write_frontier_csv)

CFG = WalkConfig().validate()
# A tiny sweep: forward, mid single support, bisection on [0, 4] N s to 1 N s (2 rounds).
TINY = dict(directions=1, phases=("mid",), max_impulse_ns=4.0, tolerance_ns=1.0, progress=None)
# Measured: simreg survives 1 N s and falls at 2; the baseline survives the 4 N s bound.
TINY_EXPECTED = {("simreg", 0.0, "mid"): (1.0, False), ("zmp-preview", 0.0, "mid"): (4.0, True)}


def _key(rows):
    return {(r["controller"], r["direction_deg"], r["phase"]): (r["max_impulse_ns"], r["at_bound"]) for r in rows}


def test_cli_choices_match_the_library():
    """The parser's controller and phase lists are the library's."""
    assert cli.CONTROLLERS == walk.CONTROLLERS
    assert cli.SWEEP_PHASES == sweep.PHASES


def test_wilson_interval_known_values():
    """Wilson 95 % interval: 0/10 -> [0, 0.278], 5/10 -> [0.237, 0.763], 0/0 -> [0, 1]."""
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_trial_spec_validation_names_the_field():
    """A bad model, controller, scale or push in a TrialSpec raises ConfigError naming it."""
    with pytest.raises(ConfigError, match="--model: 'mighty' is not available"):
        TrialSpec("mighty", "simreg", CFG).validate()
    with pytest.raises(ConfigError, match="--controller"):
        TrialSpec("pendulum", "lqr", CFG).validate()
    with pytest.raises(ConfigError, match="mass_scale"):
        TrialSpec("pendulum", "simreg", CFG, mass_scale=0.0).validate()
    with pytest.raises(ConfigError, match="DURATION"):
        TrialSpec("pendulum", "simreg", CFG, (Push(1.0, 1.0, 0.0, -1.0),)).validate()
    with pytest.raises(ConfigError, match="--jobs"):
        with open_executor(0):
            pass


def test_trial_outcome_and_model_errors():
    """run_trial: the undisturbed walk survives (6 steps, at rest in the final support); a 30 % lighter
    plant (the controller keeps its mass) runs its own plant; a push beyond the bound falls, no NaN."""
    ok = run_trial(TrialSpec("pendulum", "simreg", CFG, duration_s=6.0))
    assert ok.survived and ok.steps == 6 and ok.final_com_in_support and ok.final_speed_mps < 0.05 and not ok.error
    spec = TrialSpec("pendulum", "simreg", CFG, mass_scale=0.7, com_height_scale=1.1, duration_s=6.0)
    plant_cfg = spec.plant_config()
    assert plant_cfg.mass_kg == pytest.approx(0.7 * CFG.mass_kg) and plant_cfg.com_height_m == pytest.approx(0.297)
    walking = sweep.trial_diagram(spec)
    assert walking.system("plant").mass_kg == pytest.approx(0.7 * CFG.mass_kg)
    assert walking.config.mass_kg == CFG.mass_kg
    assert run_trial(spec).survived
    bad = run_trial(TrialSpec("pendulum", "simreg", CFG, (Push.from_impulse(0.8, 10.0, 0.0, 0.1),), duration_s=6.0))
    assert bad.fell and not bad.survived and not bad.nan and math.isfinite(bad.final_speed_mps)


def test_tiny_sweep_in_processes_matches_in_process():
    """A tiny push sweep on 2 spawned worker processes gives the in-process result, the measured frontier."""
    with open_executor(1) as inline:
        assert isinstance(inline, InlineExecutor)
        rows = push_sweep("pendulum", ["simreg", "zmp-preview"], inline, **TINY)
    assert _key(rows) == TINY_EXPECTED
    for r in rows:
        assert r["max_delta_v_mps"] == pytest.approx(r["max_impulse_ns"] / CFG.mass_kg)
    with open_executor(2) as pool:
        assert _key(push_sweep("pendulum", ["simreg", "zmp-preview"], pool, **TINY)) == TINY_EXPECTED
    ratios = frontier_ratios(rows)
    assert ratios == [{"direction_deg": 0.0, "phase": "mid", "simreg_ns": 1.0, "zmp_preview_ns": 4.0, "ratio": 0.25}]


def test_tiny_sweep_on_a_local_dask_cluster():
    """The same tiny sweep through a local Dask distributed cluster (one worker process) gives the same frontier."""
    distributed = pytest.importorskip("distributed", reason="the dask extra is part of the test extra: "
                                      "pip install -e '.[test]'")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with open_executor(dask_address=c.scheduler_address) as executor:
            rows = push_sweep("pendulum", ["simreg", "zmp-preview"], executor, **TINY)
    assert _key(rows) == TINY_EXPECTED


def test_dask_extra_is_installed():
    """Dask distributed is installed with the test extra (the Dask test must not skip in CI)."""
    import distributed  # noqa: F401


def test_monte_carlo_specs_are_seeded_and_paired():
    """Monte Carlo draws are reproducible from the seed, the same for both controllers, pushes within
    the walk's stepping and the asked ranges, model errors within +-F."""
    s = MonteCarloSettings(trials=50, seed=3, max_impulse_ns=2.0, mass_error=0.2, com_height_error=0.1)
    a = monte_carlo_specs("pendulum", ["simreg", "zmp-preview"], s, CFG)
    assert a == monte_carlo_specs("pendulum", ["simreg", "zmp-preview"], s, CFG)
    assert a != monte_carlo_specs("pendulum", ["simreg", "zmp-preview"], MonteCarloSettings(50, 4, 2.0, 0.2, 0.1), CFG)
    assert len(a) == 100
    for x, y in zip(a[0::2], a[1::2]):
        assert (x.controller, y.controller) == ("simreg", "zmp-preview")
        assert (x.pushes, x.mass_scale, x.com_height_scale, x.tag) == (y.pushes, y.mass_scale, y.com_height_scale,
                                                                        y.tag)
        p = x.pushes[0]
        assert 0.16 <= p.t_s <= 2.46 and 0 <= p.impulse_ns <= 2.0 and p.duration_s == 0.1
        assert 0.8 <= x.mass_scale <= 1.2 and 0.9 <= x.com_height_scale <= 1.1
    with pytest.raises(ConfigError, match="--mass-error"):
        MonteCarloSettings(mass_error=1.5).validate()
    with pytest.raises(ConfigError, match="--trials"):
        MonteCarloSettings(trials=0).validate()


def test_monte_carlo_summary_counts_and_frontier_csv(tmp_path):
    """monte_carlo_summary counts not-survived trials per controller with the Wilson interval;
    frontier.csv has the issue's columns."""
    specs = [TrialSpec("pendulum", c, CFG, tag=(i,)) for i in range(2) for c in ("simreg", "zmp-preview")]
    outs = [sweep.TrialOutcome(s, not s, False, 0.0, s, 6, 0.1, 8.0, 1.0) for s in (True, False, False, False)]
    summary = monte_carlo_summary(specs, outs)
    assert summary["simreg"]["not_survived"] == 1 and summary["zmp-preview"]["not_survived"] == 2
    assert summary["simreg"]["fall_rate_wilson95"] == pytest.approx(list(wilson_interval(1, 2)))
    rows = [{"controller": "simreg", "direction_deg": 45.0, "phase": "mid", "t_s": 0.816, "max_impulse_ns": 1.0,
             "max_delta_v_mps": 0.18, "at_bound": False, "trials": 9}]
    write_frontier_csv(rows, tmp_path / "frontier.csv")
    with open(tmp_path / "frontier.csv", newline="") as f:
        header = next(csv.reader(f))
    assert header[:5] == ["controller", "direction_deg", "phase", "max_impulse_ns", "max_delta_v_mps"]


def test_run_trials_keeps_order_and_reports_progress():
    """run_trials returns outcomes in the specs' order and calls progress once per finished trial."""
    calls = []
    specs = [TrialSpec("pendulum", "simreg", CFG, (Push.from_impulse(0.8, imp, 0.0, 0.1),), duration_s=3.0)
             for imp in (9.0, 0.0)]
    outs = run_trials(InlineExecutor(), specs, progress=lambda d, n: calls.append((d, n)))
    assert [o.fell for o in outs] == [True, False]
    assert calls == [(1, 2), (2, 2)]


def _cli(args, cwd):
    return subprocess.run([sys.executable, "-m", "simreg_drake", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


def test_cli_monte_carlo_and_sweep_errors(tmp_path):
    """`monte-carlo --trials 2` writes trials.csv (a row per trial and controller) and summary.json;
    bad sweep options exit 2 naming the option, without a traceback."""
    r = _cli(["monte-carlo", "--trials", "2", "--seed", "5", "--duration", "5", "--out", "mc"], tmp_path)
    assert r.returncode == 0, r.stderr
    with open(tmp_path / "mc" / "trials.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 4 and {row["controller"] for row in rows} == {"simreg", "zmp-preview"}
    summary = json.loads((tmp_path / "mc" / "summary.json").read_text())
    assert set(summary["controllers"]) == {"simreg", "zmp-preview"}
    assert summary["controllers"]["simreg"]["trials"] == 2
    for args, words in ((["push-sweep", "--model", "mighty"], "--model"),
                        (["push-sweep", "--jobs", "0"], "--jobs"),
                        (["push-sweep", "--phases", "mid,late,swing"], "--phases"),
                        (["push-sweep", "--tolerance", "0"], "--tolerance"),
                        (["monte-carlo", "--trials", "0"], "--trials"),
                        (["monte-carlo", "--mass-error", "2"], "--mass-error"),
                        (["monte-carlo", "--dask", "tcp://127.0.0.1:9", "--jobs", "2"], "--jobs")):
        bad = _cli([*args, "--out", "bad"], tmp_path)
        assert bad.returncode == 2, (args, bad.stderr)
        assert words in bad.stderr and "Traceback" not in bad.stderr, bad.stderr
    assert not (tmp_path / "bad").exists()


def test_save_frontier_draws_both_controllers(tmp_path):
    """save_frontier writes a polar PNG of the frontier."""
    from simreg_drake.figures import save_frontier
    rows = [{"controller": c, "direction_deg": d, "phase": p, "max_delta_v_mps": 0.1 + 0.001 * d}
            for c in ("simreg", "zmp-preview") for d in (0.0, 90.0, 180.0, 270.0) for p in ("double", "mid")]
    save_frontier(rows, tmp_path / "frontier.png", no_step_limit_mps=0.33)
    assert (tmp_path / "frontier.png").read_bytes()[:4] == b"\x89PNG"


def test_sweep_refuses_a_walk_that_does_not_survive_undisturbed():
    """push_sweep raises SimregError when a controller's undisturbed walk does not itself survive."""
    short = dict(TINY, duration_s=1.0)  # still walking at 1 s: not at rest
    with pytest.raises(SimregError, match="undisturbed simreg walk does not survive"):
        push_sweep("pendulum", ["simreg"], InlineExecutor(), **short)
