"""Running a sweep's runs on an executor: a local process pool or a Dask cluster.

The runs go to a :mod:`concurrent.futures` executor: a process pool of ``--workers``
(capped at the runs and the cores, and said so), or, with ``--scheduler``, a Dask
cluster's (``dask.distributed``: ``local`` starts a ``LocalCluster``, else the
scheduler's address, which must answer within :data:`SCHEDULER_TIMEOUT`). A run that
fails — an exception in the run, a run ended early, or its worker process dying
(``BrokenProcessPool``, Dask's ``KilledWorker``) — is recorded as failed with its
reason, and every run that finished is kept. Progress is a :mod:`tqdm` bar on a
terminal, silent elsewhere or with ``--quiet``.
"""

from __future__ import annotations

import importlib
import multiprocessing
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

from missions.scenario.errors import ScenarioError
from missions.sweep.planning import PlannedRun, check_positive

if TYPE_CHECKING:
    import xarray as xr

#: What a worker returns for one run (:func:`run_one`): dataset or None, complete, reason.
RunResult = tuple["xr.Dataset | None", bool, "str | None"]

#: Seconds a ``--scheduler`` address has to answer, and then to show a worker.
SCHEDULER_TIMEOUT = 10.0
#: The reason of a run that never ran because the sweep was interrupted.
NOT_RUN = "not run: the sweep was interrupted"

#: The local pool's stop event (a multiprocessing.Event shared with its workers, set on
#: Ctrl-C so that the runs already queued to a worker do not start); None elsewhere.
_stop: Any = None


def run_one(scene_ref: str, overrides: Sequence[str]) -> RunResult:
    """Run the scene with ``overrides`` in a worker: ``(dataset or None, complete, reason)``.

    Any exception is caught and returned as the reason, so one failed run never
    stops the sweep (a run ended early returns its partial dataset)."""
    import numba

    from missions.api import load_scene, record_scene

    numba.set_num_threads(1)   # one thread a worker, as for BLAS: the per-edge loops run serial
    if _stop is not None and _stop.is_set():
        return None, False, NOT_RUN
    try:
        scene = load_scene(scene_ref, overrides)
        run = record_scene(scene, quiet=True)
        return run.dataset(scene), run.complete, run.reason
    except Exception as error:
        return None, False, f"{type(error).__name__}: {error}"


def cores() -> int:
    """The cores this process may run on."""
    affinity = getattr(os, "sched_getaffinity", None)
    return len(affinity(0)) if affinity else os.cpu_count() or 1


def worker_count(requested: int | None, runs: int, scheduler: str | None,
                 say: Callable[[str], None]) -> int | None:
    """The local workers to start: ``requested`` (default one per core), capped at the
    number of runs and of cores, with a line through ``say`` when the cap bites; None
    for a remote scheduler, whose cluster has its own workers."""
    check_positive("--workers", requested, "a number of worker processes")
    if scheduler is not None and scheduler != "local":
        if requested is not None:
            raise ScenarioError("--workers", (), "applies to the local pool and --scheduler "
                                "local; a remote --scheduler's cluster has its own workers")
        return None
    limit = min(runs, cores())
    if requested is not None and requested > limit:
        say(f"--workers {requested} capped at {limit} ({runs} run(s), {cores()} core(s))")
    return min(requested or limit, limit)


def _single_threaded_worker(stop: Any) -> None:
    """Process-pool initializer: one BLAS/OpenMP thread per worker, so that N workers
    use N cores instead of oversubscribing them (Dask's nanny sets the same through
    OMP_NUM_THREADS and friends before its workers start); the signal handlers of the
    forked parent undone; ``stop`` is the pool's stop event."""
    import signal

    global _stop
    _stop = stop
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
    # an idle worker ignores Ctrl-C (a run stops on it between steps, progress.interruptible)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


@contextmanager
def executor(workers: int | None = None, scheduler: str | None = None) -> Iterator[Executor]:
    """The executor of the runs: a process pool of ``workers``, or a Dask cluster's."""
    global _stop
    if scheduler is None:
        _stop = multiprocessing.Event()
        try:
            with ProcessPoolExecutor(max_workers=workers or cores(), initializer=_single_threaded_worker,
                                     initargs=(_stop,)) as pool:
                yield pool
        finally:
            _stop = None
        return
    try:     # dask.distributed carries no annotations: held as Any
        distributed: Any = importlib.import_module("distributed")
    except ImportError:
        raise ScenarioError("--scheduler", (), "needs dask.distributed: "
                            "pip install 'cellular-inflatables[dask]'") from None
    Client, LocalCluster = distributed.Client, distributed.LocalCluster
    if scheduler == "local":
        with LocalCluster(n_workers=workers or cores(), threads_per_worker=1,
                          processes=True, dashboard_address=None) as cluster, \
                Client(cluster) as client:
            yield client.get_executor()
        return
    expected = "expected the address of a running Dask scheduler (tcp://host:8786) or local"
    try:
        client = Client(scheduler, timeout=SCHEDULER_TIMEOUT)
    except (ValueError, TypeError):
        raise ScenarioError("--scheduler", (), f"{expected}; found {scheduler!r}, not an "
                            "address") from None
    except OSError as error:
        raise ScenarioError("--scheduler", (), f"{expected}; none answered at {scheduler!r} "
                            f"within {SCHEDULER_TIMEOUT:g} s ({type(error).__name__})") from None
    with client:
        try:
            client.wait_for_workers(1, timeout=SCHEDULER_TIMEOUT)
        except (OSError, TimeoutError):
            raise ScenarioError("--scheduler", (), f"the scheduler at {scheduler!r} has no "
                                f"worker after {SCHEDULER_TIMEOUT:g} s") from None
        yield client.get_executor()


def progress(total: int, quiet: bool, label: str) -> Callable[[bool], None]:
    """A tqdm bar of ``total`` runs on stderr (off when ``quiet`` or not a terminal);
    returns the function to call once per finished run with whether it completed."""
    from tqdm import tqdm

    bar = tqdm(total=total, desc=label, unit="run", file=sys.stderr,
               disable=quiet or not sys.stderr.isatty())
    failed = 0

    def step(complete: bool) -> None:
        nonlocal failed
        failed += not complete
        if failed:
            bar.set_postfix(failed=failed, refresh=False)
        bar.update()
        if bar.n == total:
            bar.close()
    return step


class SweepInterrupted(Exception):
    """Ctrl-C (SIGINT) or SIGTERM stopped the sweep: ``results`` holds every run that
    finished (the running ones stop between two steps and return their partial
    datasets, :mod:`missions.simulate.progress`); the others failed as :data:`NOT_RUN`."""

    def __init__(self, results: list[RunResult]) -> None:
        super().__init__("interrupted")
        self.results = results


def run_sweep(scene_ref: str | os.PathLike[str], runs: Sequence[PlannedRun], pool: Executor,
              on_done: Callable[[int, RunResult], None] | None = None) -> list[RunResult]:
    """Submit every run to ``pool``; returns ``[(dataset or None, complete, reason)]``
    in the order of ``runs``. A run whose worker failed (it died, or Dask lost it) is
    failed with that reason; the others are kept. On Ctrl-C or SIGTERM (inside
    :func:`missions.simulate.progress.interruptible`) the runs not started are cancelled,
    the running ones waited for (a second signal stops the wait), and
    :class:`SweepInterrupted` carries the results."""
    from missions.simulate.progress import Interrupted

    futures: dict[Future[RunResult], int] = {
        pool.submit(run_one, str(scene_ref), run.overrides): k for k, run in enumerate(runs)}
    results: list[RunResult] = [(None, False, NOT_RUN)] * len(runs)
    collected: set[Future[RunResult]] = set()

    def collect(future: Future[RunResult]) -> None:
        k = futures[future]
        try:
            results[k] = future.result()
        except Exception as error:      # the worker, not the run: run_one catches the run's
            results[k] = (None, False, f"its worker process failed ({type(error).__name__}: "
                          f"{str(error) or 'the process died, e.g. killed or out of memory'})")
        collected.add(future)
        if on_done:
            on_done(k, results[k])

    try:
        for future in as_completed(futures):
            collect(future)
    except (KeyboardInterrupt, Interrupted):
        if _stop is not None:
            _stop.set()
        running = [f for f in futures if not f.done() and not f.cancel()]
        try:
            for future in [*(f for f in futures if f.done() and not f.cancelled()),
                           *as_completed(running)]:
                if future not in collected:
                    collect(future)
        except (KeyboardInterrupt, Interrupted):
            pass
        raise SweepInterrupted(results) from None
    return results
