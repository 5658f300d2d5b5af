"""The conformance runs (scenario × backend) in parallel worker processes.

:class:`RunPool` is what :func:`interchange.conformance.runner.run_suite` takes its runs from.
With one job it runs each one in this process, in the plan's order; with more it submits every
run of the plan at once to a :class:`concurrent.futures.ProcessPoolExecutor` and hands each
result back as soon as it finishes, so that the archive's journal holds it at once. The suite
puts the results back in the plan's order (scenario by scenario, backend by backend) for its
verdicts and writes the archive in that order, so the verdicts, the errors and the archive's
bytes do not depend on the number of jobs; only the wall time does.

The workers are started with ``spawn``: a fresh interpreter each, with no engine state inherited
from this one (forking a process that holds Drake's or OpenSim's threads is unsafe). A planted
defect travels by name and is looked up again in the worker (its functions are not picklable).
A worker that dies (a crash inside an engine) breaks the pool: it is restarted for the runs not
yet taken back, and the first of the broken runs is run again in a pool of its own, where it
fails (with that reason) only if it is the one that crashed. Ctrl-C reaches this process only
(the workers start with SIGINT blocked, :mod:`interchange.processes`): it kills the workers at
once, and the runs that had finished are kept (:meth:`RunPool.finished_now`).

**BLAS runs on one thread** in every run, in this process and in the workers, whatever ``jobs``:
OpenBLAS's threaded kernels sum in an order that depends on its thread count, which changed the
archive's bytes (measured: a run with ``OPENBLAS_NUM_THREADS=1`` and one with the default two
threads differed). With one BLAS thread the bytes depend neither on ``jobs`` nor on how many
cores the machine has, and two workers do not oversubscribe two cores with four BLAS threads.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from interchange.conformance.defects import Defect, get_defect
from interchange.conformance.scenario import Scenario
from interchange.processes import (
    PoolOwner,
    default_jobs,
    one_blas_thread,
    sigint_blocked,
    terminate_pool,
    worker_hygiene,
)

__all__ = ["RunPool", "default_jobs", "one_blas_thread"]

_WORKER_LIMITS: list[object] = []  # keeps a worker's BLAS limit alive for its lifetime


def _start_worker() -> None:
    worker_hygiene()
    _WORKER_LIMITS.append(one_blas_thread())


def _defect_ref(defect: Defect | None) -> Defect | str | None:
    """A registered defect by name (its callables do not pickle); another one as it is."""
    if defect is None:
        return None
    try:
        return defect.name if get_defect(defect.name) is defect else defect
    except Exception:  # not registered: send the object itself
        return defect


def _run_in_worker(scenario: Scenario, backend: str, segment_poses: bool,
                   defect: Defect | str | None):
    from interchange.conformance.runner import run_safely

    planted = get_defect(defect) if isinstance(defect, str) else defect
    return run_safely(scenario, backend, segment_poses, planted)


RunKey = tuple[int, str]


class RunPool(PoolOwner):
    """Runs of one plan: :meth:`submit` them all, then take them back with :meth:`finished` as
    they finish (with one job: one by one in submission order, each run in this process when
    it is asked for)."""

    def __init__(self, jobs: int, segment_poses: bool) -> None:
        if jobs < 1:
            raise ValueError(f"jobs must be at least 1 (got {jobs})")
        self.jobs, self.segment_poses = jobs, segment_poses
        self._pending: dict[RunKey, tuple[Scenario, str, Defect | None]] = {}
        self._futures: dict[RunKey, Future] = {}
        self._executor: ProcessPoolExecutor | None = None

    def submit(self, index: int, scenario: Scenario, backend: str,
               defect: Defect | None) -> None:
        """Plan the run of scenario number ``index`` on ``backend`` (started at once when
        parallel)."""
        key = (index, backend)
        self._pending[key] = (scenario, backend, defect)
        if self.jobs > 1:
            self._start(key)

    def _new_executor(self, workers: int) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=workers,
                                   mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_start_worker)

    def _start(self, key: RunKey) -> None:
        # Workers are spawned by submit(): with SIGINT blocked, so that Ctrl-C reaches this
        # process only (interchange.processes).
        with sigint_blocked():
            if self._executor is None:
                self._executor = self._new_executor(self.jobs)
            scenario, backend, defect = self._pending[key]
            self._futures[key] = self._executor.submit(_run_in_worker, scenario, backend,
                                                       self.segment_poses, _defect_ref(defect))

    def _restart_pool(self, keys: list[RunKey]) -> None:
        """After a worker died: a fresh pool, and ``keys`` submitted to it again."""
        broken, self._executor = self._executor, None
        if broken is not None:
            broken.shutdown(wait=False, cancel_futures=True)
        for key in keys:
            self._start(key)

    def _alone(self, key: RunKey):
        """The run in a pool of its own: whether it is the one that kills its worker."""
        from interchange.conformance.runner import Verdict

        scenario, backend, defect = self._pending[key]
        with sigint_blocked():
            alone = self._new_executor(1)
            future = alone.submit(_run_in_worker, scenario, backend, self.segment_poses,
                                  _defect_ref(defect))
        try:
            return future.result()
        except BrokenProcessPool as exc:
            return Verdict.failed_run(scenario.name, backend,
                                      f"the worker process running it died ({exc}); rerun "
                                      "with --jobs 1 to see the engine's own error")
        finally:
            if future.done():
                alone.shutdown(wait=True)
            else:  # interrupted while it ran
                terminate_pool(alone)

    def _taken(self, key: RunKey, future: Future):
        """A finished future's output (a run's result, or its failed verdict)."""
        from interchange.conformance.runner import Verdict, describe_failure

        scenario, backend, _defect = self._pending[key]
        try:
            return future.result()
        except Exception as exc:  # a result that could not be sent back, say
            return Verdict.failed_run(scenario.name, backend, describe_failure(exc))

    def finished(self) -> Iterator[tuple[RunKey, Any]]:
        """Each run's key and its :class:`~interchange.conformance.runner.RunOutput` (or failed
        ``(run)`` verdict), as the runs finish. When a worker dies the pool breaks and every run
        it had not finished fails with it: the first of them is rerun alone, where it fails only
        if it is the one that crashed, and the others in a fresh pool."""
        from interchange.conformance.runner import run_safely

        if self.jobs == 1:
            while self._pending:
                key = next(iter(self._pending))
                scenario, name, defect = self._pending[key]
                out = run_safely(scenario, name, self.segment_poses, defect)
                del self._pending[key]
                yield key, out
            return
        while self._futures:
            done, _ = wait(list(self._futures.values()), return_when=FIRST_COMPLETED)
            order = [k for k, f in self._futures.items() if f in done]
            broken = [k for k in order if isinstance(self._futures[k].exception(),
                                                     BrokenProcessPool)]
            for key in order:
                if key in broken:
                    continue
                out = self._taken(key, self._futures.pop(key))
                del self._pending[key]
                yield key, out
            if broken:
                # Every run the dead pool still held is broken; wait for all of them to say so.
                unfinished = [k for k in self._futures if k not in broken]
                suspect = broken[0]
                del self._futures[suspect]
                self._restart_pool([k for k in broken[1:]] + unfinished)
                out = self._alone(suspect)
                del self._pending[suspect]
                yield suspect, out

    def finished_now(self) -> list[tuple[RunKey, Any]]:
        """The runs that have finished and not been taken yet (after an interrupt: kept, not
        lost), in submission order."""
        out = []
        for key, future in list(self._futures.items()):
            if future.done() and not future.cancelled() and not isinstance(
                    future.exception(), BrokenProcessPool):
                out.append((key, self._taken(key, self._futures.pop(key))))
                del self._pending[key]
        return out

