"""simreg_drake.experiments.push_sweep: the push phases, the frontier's bisection, its CSV and ratios."""

import csv
import math

import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.errors import ConfigError, SimregError
from simreg_drake.experiments.executors import InlineExecutor
from simreg_drake.experiments.push_sweep import (FRONTIER_COLUMNS, PHASES, SWEEP_STEP, frontier_ratios,
                                                 push_phase_times, push_sweep, write_frontier_csv)

CFG = WalkConfig().validate()
EVENTS = [{"t": 0.162, "event": "liftoff"}, {"t": 0.496, "event": "touchdown"},
          {"t": 0.731, "event": "liftoff"}, {"t": 0.902, "event": "touchdown"}]


def test_push_phase_times_of_the_second_step():
    """double: mid double support before step 2; early/mid/late: 20/50/80 % of its swing, on ticks."""
    assert PHASES == ("double", "early", "mid", "late") and SWEEP_STEP == 2
    times = push_phase_times(EVENTS, CFG)
    assert times["double"] == pytest.approx(round(0.5 * (0.496 + 0.731), 3))
    assert times["early"] == pytest.approx(0.731 + round(0.2 * 0.171, 3), abs=1e-3)
    assert times["mid"] == pytest.approx(0.731 + 0.5 * 0.171, abs=1e-3)
    assert times["late"] == pytest.approx(0.731 + 0.8 * 0.171, abs=1e-3)
    for t in times.values():
        assert t / CFG.control_period_s == pytest.approx(round(t / CFG.control_period_s), abs=1e-9)
    assert push_phase_times(EVENTS, CFG, step=1)["double"] == pytest.approx(0.081)


def test_push_phase_times_needs_the_step():
    """A walk with fewer steps than the sweep's is refused (SimregError naming the push sweep)."""
    with pytest.raises(SimregError, match="^push sweep"):
        push_phase_times(EVENTS[:2], CFG)


def test_frontier_ratios_pair_the_controllers():
    """Per direction and phase: simreg's impulse over the baseline's (inf when the baseline's is 0)."""
    rows = [{"controller": "simreg", "direction_deg": 0.0, "phase": "mid", "max_impulse_ns": 1.0},
            {"controller": "zmp-preview", "direction_deg": 0.0, "phase": "mid", "max_impulse_ns": 4.0},
            {"controller": "simreg", "direction_deg": 90.0, "phase": "mid", "max_impulse_ns": 2.0},
            {"controller": "zmp-preview", "direction_deg": 90.0, "phase": "mid", "max_impulse_ns": 0.0},
            {"controller": "simreg", "direction_deg": 180.0, "phase": "mid", "max_impulse_ns": 2.0}]
    assert frontier_ratios(rows) == [
        {"direction_deg": 0.0, "phase": "mid", "simreg_ns": 1.0, "zmp_preview_ns": 4.0, "ratio": 0.25},
        {"direction_deg": 90.0, "phase": "mid", "simreg_ns": 2.0, "zmp_preview_ns": 0.0, "ratio": math.inf}]


def test_frontier_csv_columns(tmp_path):
    """frontier.csv has its columns, a row per cell."""
    rows = [{"controller": "simreg", "direction_deg": 45.0, "phase": "mid", "t_s": 0.816, "max_impulse_ns": 1.0,
             "max_delta_v_mps": 0.18, "at_bound": False, "trials": 9}]
    write_frontier_csv(rows, tmp_path / "frontier.csv")
    with open(tmp_path / "frontier.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert tuple(table[0]) == FRONTIER_COLUMNS
    assert table[0]["controller"] == "simreg" and float(table[0]["max_impulse_ns"]) == 1.0
    assert table[0]["at_bound"] == "0" and table[0]["trials"] == "9" and table[0]["direction_deg"] == "45"


@pytest.mark.parametrize("kwargs, option", [
    (dict(directions=0), "--directions"), (dict(directions=361), "--directions"),
    (dict(max_impulse_ns=0.0), "--max-impulse"), (dict(tolerance_ns=-1.0), "--tolerance"),
    (dict(phases=("mid", "swing")), "--phases")])
def test_push_sweep_arguments_name_the_option(kwargs, option):
    """Bad directions, bounds, tolerances or phases are refused naming the option (before any trial)."""
    with pytest.raises(ConfigError, match=f"^{option}"):
        push_sweep("pendulum", ["simreg"], InlineExecutor(), progress=None, **kwargs)


def test_push_sweep_refuses_models_and_controllers_it_cannot_run():
    """The replay is no sweep model; an unknown controller is refused naming --controller."""
    with pytest.raises(ConfigError, match="^--model"):
        push_sweep("mighty", ["simreg"], InlineExecutor(), progress=None)
    with pytest.raises(ConfigError, match="^--controller"):
        push_sweep("pendulum", ["lqr"], InlineExecutor(), progress=None)


def test_sweep_refuses_a_walk_that_does_not_survive_undisturbed():
    """push_sweep raises SimregError when a controller's undisturbed walk does not itself survive."""
    with pytest.raises(SimregError, match="^push sweep") as e:
        push_sweep("pendulum", ["simreg"], InlineExecutor(), directions=1, phases=("mid",), max_impulse_ns=4.0,
                   tolerance_ns=1.0, progress=None, duration_s=1.0)  # still walking at 1 s: not at rest
    assert "simreg" in str(e.value)
