"""Where trials run: in this process, on worker processes, or on a Dask cluster.

:func:`open_executor` gives a ``concurrent.futures.Executor``: in-process
for one job, a ``ProcessPoolExecutor`` of ``jobs`` spawned workers (Drake
and ``fork`` do not mix), or a Dask distributed cluster
(``distributed.Client(address).get_executor()``, the optional ``dask``
extra).  :func:`run_trials` runs :class:`~simreg_drake.experiments.trials.TrialSpec` s on it.
"""

import multiprocessing
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager

from ..errors import ConfigError, SimregError
from .trials import TrialOutcome, run_trial


class InlineExecutor(Executor):
    """A ``concurrent.futures.Executor`` that runs each call at submit, in this process (``--jobs 1``)."""

    def submit(self, fn, /, *args, **kwargs):
        f = Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except BaseException as e:  # noqa: BLE001 -- delivered through the future
            if isinstance(e, KeyboardInterrupt):
                raise
            f.set_exception(e)
        return f


MAX_JOBS = 256


@contextmanager
def open_executor(jobs: int = 1, dask_address: str | None = None):
    """The executor of ``--jobs`` / ``--dask`` (a context manager that shuts it down).

    ``dask_address`` (e.g. ``tcp://host:8786``): the Dask distributed
    scheduler's, whose ``Client.get_executor()`` is used; else ``jobs``
    worker processes (spawned), or this process for ``jobs`` = 1.
    """
    if dask_address:
        try:
            from distributed import Client
        except ImportError:
            raise SimregError("--dask: needs the optional Dask extra: pip install 'simreg_drake[dask]'") from None
        try:
            client = Client(dask_address, timeout="20s")
        except (OSError, TimeoutError) as e:
            raise SimregError(f"--dask: cannot reach the Dask scheduler at {dask_address}: {e}") from None
        try:
            yield client.get_executor()
        finally:
            client.close()
        return
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= MAX_JOBS:
        raise ConfigError(f"--jobs: must be an integer from 1 to {MAX_JOBS}, got {jobs!r}")
    if jobs == 1:
        yield InlineExecutor()
        return
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"))
    try:
        yield pool
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def run_trials(executor, specs, progress=None) -> list[TrialOutcome]:
    """Outcomes of ``specs`` (in their order), run on ``executor``; ``progress(done, total)`` as they finish."""
    specs = [s.validate() for s in specs]
    futures = {executor.submit(run_trial, s): i for i, s in enumerate(specs)}
    out = [None] * len(specs)
    for done, f in enumerate(as_completed(futures), 1):
        out[futures[f]] = f.result()
        if progress is not None:
            progress(done, len(specs))
    return out
