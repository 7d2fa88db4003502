"""Experiments over the models: push-recovery trials, sweeps, Monte Carlo, and the benchmark.

* :mod:`~simreg_drake.experiments.trials`: :class:`TrialSpec`, :func:`run_trial` and what survival means;
* :mod:`~simreg_drake.experiments.executors`: in this process, worker processes or a Dask cluster;
* :mod:`~simreg_drake.experiments.push_sweep`: the push-recovery frontier by bisection;
* :mod:`~simreg_drake.experiments.monte_carlo`: random pushes and model errors, fall rates with Wilson intervals;
* :mod:`~simreg_drake.experiments.bench` and :mod:`~simreg_drake.experiments.bare_loop`: the timings and
  the bare Python loop they compare with.
"""
