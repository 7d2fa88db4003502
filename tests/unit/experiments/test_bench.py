"""simreg_drake.experiments.bench: the benchmark's measurements and its table (no wall-clock time asserted)."""

import io

import pytest

from simreg_drake.config import WalkConfig
from simreg_drake.errors import ConfigError
from simreg_drake.experiments.bench import (BenchRow, controller_tick_cost, framework_floor, python_leaf_systems,
                                            run_bench, time_build)
from simreg_drake.models.pendulum import build_walking_diagram


def test_controller_tick_cost_measures_every_phase():
    """The tick cost is measured at mid-walk states of every support phase (non-negative figures)."""
    r = controller_tick_cost(WalkConfig().validate(), sample_times=[0.1, 0.3, 0.75], iterations=5)
    assert len(r["per_stop"]) == 3 and all(v >= 0.0 for v in r["per_stop"])
    assert r["times"] == [0.1, 0.3, 0.75] and set(r["phases"]) == {"double", "left", "right"}


def test_python_leaf_systems_are_the_fig8_blocks():
    """The floor counts the Python blocks of the walking Diagram, C++ systems (loggers, hold) left out."""
    names = {s.get_name() for s in python_leaf_systems(build_walking_diagram(WalkConfig().validate()).diagram)}
    assert {"simulated_regulator", "zmp_saturator", "gait_transition", "foot_planner", "swing_foot",
            "push_force"} <= names
    assert not any(n.startswith("log_") or n == "foot_target_hold" for n in names)


def test_framework_floor_runs_its_empty_blocks():
    """The floor simulates a chain of empty blocks (a positive wall time) and refuses a bad block count."""
    assert framework_floor(3, 0.05) > 0.0
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ConfigError, match="^framework_floor n_blocks"):
            framework_floor(bad, 0.05)


def test_time_build_gives_one_figure_per_repeat():
    """time_build: a build and a set-up time per repetition."""
    r = time_build(WalkConfig().validate(), 2)
    assert len(r["build"]) == len(r["setup"]) == 2 and all(v > 0.0 for v in r["build"] + r["setup"])


def test_bench_row_cells():
    """A row shows its figure, the median and the min - max spread in its unit's scale, and its target."""
    row = BenchRow("tick", [1e-4, 3e-4, 2e-4], "us", 1e6, "<= 150 us")
    assert row.cells() == ["tick", "200", "100 - 300", "us", "<= 150 us"]
    assert BenchRow("x", [0.5], "s").cells()[1:3] == ["0.500", "0.500 - 0.500"]


def test_run_bench_prints_every_row():
    """A tiny bench returns its rows, each with values, and prints each of them in the table."""
    out = io.StringIO()
    rows = run_bench(repeats=1, walk_duration_s=0.3, scaling=(0.2, 0.4), tick_iterations=3, out=out,
                     full_body=(0.2, 0.2))
    text = out.getvalue()
    assert len(rows) >= 20 and all(len(r.values) >= 1 for r in rows)
    for r in rows:
        assert r.figure in text, r.figure
        assert r.cells()[2] in text  # its min - max
    units = {r.unit for r in rows}
    assert {"s", "x", "us", "ms", "%"} <= units

