"""Push sweeps end to end: the same frontier in process, on worker processes and on a local Dask cluster."""

import pytest

from simreg_drake.experiments.executors import InlineExecutor, open_executor
from simreg_drake.experiments.push_sweep import frontier_ratios, push_sweep

# A tiny sweep: forward, mid single support, bisection on [0, 10] N s to 2 N s (3 rounds).
TINY = dict(directions=1, phases=("mid",), max_impulse_ns=10.0, tolerance_ns=2.0, progress=None)
# Measured: simreg survives 7.5 N s and falls at 8.75; the baseline survives 5 and falls at 6.25.
TINY_EXPECTED = {("simreg", 0.0, "mid"): (7.5, False), ("zmp-preview", 0.0, "mid"): (5.0, False)}


def _key(rows):
    return {(r["controller"], r["direction_deg"], r["phase"]): (r["max_impulse_ns"], r["at_bound"]) for r in rows}


@pytest.fixture(scope="module")
def inline_rows():
    with open_executor(1) as inline:
        assert isinstance(inline, InlineExecutor)
        return push_sweep("pendulum", ["simreg", "zmp-preview"], inline, **TINY)


@pytest.mark.slow  # the inline_rows fixture runs the sweep (about a dozen 8 s walks)
def test_tiny_sweep_in_process_gives_the_measured_frontier(inline_rows, default_config):
    """In process, the tiny sweep finds the measured frontier; delta v is the impulse over the pendulum's mass."""
    assert _key(inline_rows) == TINY_EXPECTED
    for r in inline_rows:
        assert r["max_delta_v_mps"] == pytest.approx(r["max_impulse_ns"] / default_config.mass_kg)
        assert r["trials"] == (1 if r["at_bound"] else 4) and r["t_s"] > 0.7  # the bound, then 3 rounds
        assert r["bound_fraction"] == pytest.approx(r["max_impulse_ns"] / r["bound_inf_ns"])
    (ratio,) = frontier_ratios(inline_rows)
    assert (ratio["direction_deg"], ratio["phase"], ratio["simreg_ns"], ratio["zmp_preview_ns"]) == (0.0, "mid", 7.5, 5.0)
    assert ratio["ratio"] == pytest.approx(1.5)


@pytest.mark.slow
def test_tiny_sweep_in_processes_matches_in_process(inline_rows):
    """The same sweep on 2 spawned worker processes gives the in-process frontier."""
    with open_executor(2) as pool:
        assert _key(push_sweep("pendulum", ["simreg", "zmp-preview"], pool, **TINY)) == _key(inline_rows)


def test_dask_extra_is_installed():
    """Dask distributed is installed with the test extra (the Dask test must not skip in CI)."""
    import distributed  # noqa: F401


@pytest.mark.slow
def test_tiny_sweep_on_a_local_dask_cluster(inline_rows):
    """The same tiny sweep through a local Dask distributed cluster (one worker process) gives the same frontier."""
    distributed = pytest.importorskip("distributed", reason="the dask extra is part of the test extra: "
                                      "pip install -e '.[test]'")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        with open_executor(dask_address=c.scheduler_address) as executor:
            rows = push_sweep("pendulum", ["simreg", "zmp-preview"], executor, **TINY)
    assert _key(rows) == _key(inline_rows) == TINY_EXPECTED
