"""simreg_drake.experiments.push_sweep: the push phases, the frontier's bisection, its CSV and ratios."""

import csv
import math

import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.core.gait import DOUBLE, RIGHT, SINGLE, WALKING, GaitState
from simreg_drake.errors import ConfigError, SimregError
from simreg_drake.experiments.executors import InlineExecutor
from simreg_drake.experiments.push_sweep import (FRONTIER_COLUMNS, PHASES, SWEEP_STEP, capture_offset,
                                                 first_landing_s, frontier_ratios, frontier_summary,
                                                 push_phase_times, push_sweep, support_extents,
                                                 write_frontier_csv)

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


BOUND_INF = {0.0: 8.0, 90.0: 5.0, 180.0: 10.0}  # a direction's infinite-step capture bound (N s), made up
WALKING_BOUND_INF = {0.0: 4.0, 90.0: 5.0, 180.0: 16.0}  # the same from the walk's state at the push, made up


def cell(controller, direction, impulse, phase="mid"):
    """A sweep row's fields the ratios read: its impulse, its direction's bounds and its fractions of them."""
    b, w = BOUND_INF[direction], WALKING_BOUND_INF[direction]
    return {"controller": controller, "direction_deg": direction, "phase": phase, "max_impulse_ns": impulse,
            "bound_inf_ns": b, "bound_fraction": impulse / b, "walking_bound_inf_ns": w,
            "walking_bound_fraction": impulse / w}


RATIO_ROWS = [cell("simreg", 0.0, 1.0), cell("zmp-preview", 0.0, 4.0), cell("simreg", 90.0, 2.0),
              cell("zmp-preview", 90.0, 0.0), cell("simreg", 180.0, 2.0)]


def test_frontier_ratios_pair_the_controllers():
    """Per direction and phase: simreg's impulse over the baseline's (inf when 0), the bound and each one's fraction."""
    assert frontier_ratios(RATIO_ROWS) == [
        {"direction_deg": 0.0, "phase": "mid", "simreg_ns": 1.0, "zmp_preview_ns": 4.0, "ratio": 0.25,
         "bound_inf_ns": 8.0, "simreg_bound_fraction": 1.0 / 8.0, "zmp_preview_bound_fraction": 4.0 / 8.0,
         "walking_bound_inf_ns": 4.0, "simreg_walking_bound_fraction": 1.0 / 4.0,
         "zmp_preview_walking_bound_fraction": 1.0},
        {"direction_deg": 90.0, "phase": "mid", "simreg_ns": 2.0, "zmp_preview_ns": 0.0, "ratio": math.inf,
         "bound_inf_ns": 5.0, "simreg_bound_fraction": 2.0 / 5.0, "zmp_preview_bound_fraction": 0.0,
         "walking_bound_inf_ns": 5.0, "simreg_walking_bound_fraction": 2.0 / 5.0,
         "zmp_preview_walking_bound_fraction": 0.0}]


def test_frontier_summary_medians_and_counts():
    """Per controller the median fraction of the bound; the paired cells, simreg at or above, the median ratio."""
    assert frontier_summary(RATIO_ROWS) == {
        "simreg_median_bound_fraction": pytest.approx(0.2),  # median of 1/8, 2/5, 2/10
        "zmp-preview_median_bound_fraction": pytest.approx(0.25),  # median of 4/8, 0
        "simreg_median_walking_bound_fraction": pytest.approx(0.25),  # median of 1/4, 2/5, 2/16
        "zmp-preview_median_walking_bound_fraction": pytest.approx(0.5),  # median of 4/4, 0
        "cells": 2, "simreg_at_or_above": 1, "median_ratio": math.inf}  # median of 0.25 and inf


class _Walk:
    """The fields of a WalkResult that capture_offset reads: t, com_state and gait(i)."""

    def __init__(self, t, com_state, gaits):
        self.t, self.com_state, self._gaits = t, com_state, gaits

    def gait(self, i):
        return self._gaits[i]


def test_capture_offset_from_the_pivot_foot():
    """xi = COM + velocity / omega at the sample nearest t, minus the pivot foot's position."""
    g = GaitState(phase=SINGLE, pivot=RIGHT, left_x=0.3, left_y=0.045, right_x=0.6, right_y=-0.045, kick0_x=0.0,
                  kick0_y=0.0, radius=0.3, steps_done=1.0, stage=WALKING, ref_x=0.0, ref_y=0.0)
    walk = _Walk([0.0, 0.5, 1.0], [[0, 0, 0, 0], [0.62, -0.01, 0.4, 0.2], [9, 9, 9, 9]], [None, g, None])
    omega = 6.0
    assert capture_offset(walk, 0.52, omega) == pytest.approx((0.62 + 0.4 / omega - 0.6, -0.01 + 0.2 / omega + 0.045))


def test_support_extents_of_a_double_support():
    """Double support: both soles' bounding box around the pivot foot; single support: None."""
    g = GaitState(phase=DOUBLE, pivot=RIGHT, left_x=0.3, left_y=0.045, right_x=0.6, right_y=-0.045, kick0_x=0.0,
                  kick0_y=0.0, radius=0.0, steps_done=1.0, stage=WALKING, ref_x=0.0, ref_y=0.0)
    walk = _Walk([0.0, 0.5], [[0, 0, 0, 0]] * 2, [g, g._replace(phase=SINGLE)])
    sole = (0.055, 0.04, 0.035, 0.035)
    assert support_extents(walk, 0.0, sole) == pytest.approx((0.055, 0.34, 0.125, 0.035))
    assert support_extents(walk, 0.5, sole) is None


def test_first_landing_after_a_push():
    """In single support the swing lands min_swing_s after its lift-off at the soonest; in double support later."""
    events = [{"t": 0.162, "event": "liftoff"}, {"t": 0.496, "event": "touchdown"}, {"t": 0.731, "event": "liftoff"}]
    assert first_landing_s(events, 0.2, 0.15) == pytest.approx(0.112)
    assert first_landing_s(events, 0.4, 0.15) == 0.0
    assert first_landing_s(events, 0.6, 0.15) == 0.15  # double support: a step has to start first
    assert first_landing_s(events, 0.1, 0.15) == 0.15


def test_frontier_csv_columns(tmp_path):
    """frontier.csv has its columns (the cell's, the direction's capture bounds, the fraction), a row per cell."""
    assert FRONTIER_COLUMNS == ("controller", "direction_deg", "phase", "max_impulse_ns", "max_delta_v_mps", "t_s",
                                "at_bound", "trials", "bound_0_ns", "bound_1_ns", "bound_2_ns", "bound_inf_ns",
                                "bound_fraction", "walking_bound_inf_ns", "walking_bound_fraction")
    rows = [{"controller": "simreg", "direction_deg": 45.0, "phase": "mid", "t_s": 0.816, "max_impulse_ns": 1.0,
             "max_delta_v_mps": 0.18, "at_bound": False, "trials": 9, "bound_0_ns": 0.5, "bound_1_ns": 1.25,
             "bound_2_ns": 1.5, "bound_inf_ns": 2.0, "bound_fraction": 1.0 / 2.0, "walking_bound_inf_ns": 4.0,
             "walking_bound_fraction": 0.25}]
    write_frontier_csv(rows, tmp_path / "frontier.csv")
    with open(tmp_path / "frontier.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert len(table) == 1 and tuple(table[0]) == FRONTIER_COLUMNS
    assert table[0]["controller"] == "simreg" and float(table[0]["max_impulse_ns"]) == 1.0
    assert table[0]["at_bound"] == "0" and table[0]["trials"] == "9" and table[0]["direction_deg"] == "45"
    assert [float(table[0][k]) for k in ("bound_0_ns", "bound_1_ns", "bound_2_ns", "bound_inf_ns")] == \
        [0.5, 1.25, 1.5, 2.0]
    assert float(table[0]["bound_fraction"]) == 0.5
    assert float(table[0]["walking_bound_inf_ns"]) == 4.0 and float(table[0]["walking_bound_fraction"]) == 0.25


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
