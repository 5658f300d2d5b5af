"""The conformance runs (scenario × backend) in parallel worker processes, results in plan order.

:class:`RunPool` is what :func:`interchange.conformance.runner.run_suite` takes its runs from.
With one job it runs each one in this process when asked for it; with more it submits every run
of the plan at once to a :class:`concurrent.futures.ProcessPoolExecutor` and hands the results
back in the order they are asked for, which is the plan's order (scenario by scenario, backend
by backend), never the order they finish in. So the verdicts, the errors and the archive's bytes
do not depend on the number of jobs; only the wall time does.

The workers are started with ``spawn``: a fresh interpreter each, with no engine state inherited
from this one (forking a process that holds Drake's or OpenSim's threads is unsafe). A planted
defect travels by name and is looked up again in the worker (its functions are not picklable).
A worker that dies (a crash inside an engine) breaks the pool: it is restarted for the runs not
yet taken back, and the run being awaited is run again in a pool of its own, where it fails
(with that reason) only if it is the one that crashed. Ctrl-C cancels whatever has not started.

**BLAS runs on one thread** in every run, in this process and in the workers, whatever ``jobs``:
OpenBLAS's threaded kernels sum in an order that depends on its thread count, which changed the
archive's bytes (measured: a run with ``OPENBLAS_NUM_THREADS=1`` and one with the default two
threads differed). With one BLAS thread the bytes depend neither on ``jobs`` nor on how many
cores the machine has, and two workers do not oversubscribe two cores with four BLAS threads.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import AbstractContextManager

from threadpoolctl import threadpool_limits

from interchange.conformance.defects import Defect, get_defect
from interchange.conformance.scenario import Scenario

__all__ = ["RunPool", "default_jobs", "one_blas_thread"]

_WORKER_LIMITS: list[object] = []  # keeps a worker's BLAS limit alive for its lifetime


def one_blas_thread() -> AbstractContextManager:
    """A context in which the BLAS libraries loaded (OpenBLAS, MKL) use one thread."""
    return threadpool_limits(limits=1, user_api="blas")


def _start_worker() -> None:
    _WORKER_LIMITS.append(one_blas_thread())


def default_jobs() -> int:
    """The number of cores this process may run on (its CPU affinity where the OS says)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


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


class RunPool:
    """Runs of one plan: :meth:`submit` them all in plan order, then :meth:`result` each one."""

    def __init__(self, jobs: int, segment_poses: bool) -> None:
        if jobs < 1:
            raise ValueError(f"jobs must be at least 1 (got {jobs})")
        self.jobs, self.segment_poses = jobs, segment_poses
        self._pending: dict[tuple[int, str], tuple[Scenario, str, Defect | None]] = {}
        self._futures: dict[tuple[int, str], Future] = {}
        self._executor: ProcessPoolExecutor | None = None

    def submit(self, index: int, scenario: Scenario, backend: str,
               defect: Defect | None) -> None:
        """Plan the run of scenario number ``index`` on ``backend`` (started at once when
        parallel)."""
        key = (index, backend)
        self._pending[key] = (scenario, backend, defect)
        if self.jobs > 1:
            self._start(key)

    def _start(self, key: tuple[int, str]) -> None:
        if self._executor is None:
            self._executor = ProcessPoolExecutor(max_workers=self.jobs,
                                                 mp_context=multiprocessing.get_context("spawn"),
                                                 initializer=_start_worker)
        scenario, backend, defect = self._pending[key]
        self._futures[key] = self._executor.submit(_run_in_worker, scenario, backend,
                                                   self.segment_poses, _defect_ref(defect))

    def _restart_pool(self, but: tuple[int, str]) -> None:
        """After a worker died: a fresh pool, and every run not yet taken back (``but`` this
        one) submitted again."""
        broken, self._executor = self._executor, None
        if broken is not None:
            broken.shutdown(wait=False, cancel_futures=True)
        for key in list(self._futures):
            if key != but:
                self._start(key)

    def _alone(self, key: tuple[int, str]):
        """The run in a pool of its own: whether it is the one that kills its worker."""
        from interchange.conformance.runner import Verdict

        scenario, backend, defect = self._pending[key]
        with ProcessPoolExecutor(max_workers=1, mp_context=multiprocessing.get_context("spawn"),
                                 initializer=_start_worker) as alone:
            future = alone.submit(_run_in_worker, scenario, backend, self.segment_poses,
                                  _defect_ref(defect))
            try:
                return future.result()
            except BrokenProcessPool as exc:
                return Verdict.failed_run(scenario.name, backend,
                                          f"the worker process running it died ({exc}); rerun "
                                          "with --jobs 1 to see the engine's own error")

    def result(self, index: int, backend: str):
        """The run's :class:`~interchange.conformance.runner.RunOutput`, or its failed
        ``(run)`` verdict. When a worker dies, the pool breaks and every run it had not
        finished fails with it: the pool is restarted for the others, and this run is run
        again alone, where it fails only if it is the one that crashed."""
        from interchange.conformance.runner import Verdict, describe_failure, run_safely

        key = (index, backend)
        scenario, name, defect = self._pending[key]
        if self.jobs == 1:
            del self._pending[key]
            return run_safely(scenario, name, self.segment_poses, defect)
        try:
            out = self._futures[key].result()
        except BrokenProcessPool:
            self._restart_pool(but=key)
            out = self._alone(key)
        except Exception as exc:  # a result that could not be sent back, say
            out = Verdict.failed_run(scenario.name, backend, describe_failure(exc))
        del self._futures[key], self._pending[key]
        return out

    def close(self, cancel: bool = False) -> None:
        """Stop the workers (``cancel``: drop the runs not yet started, as after Ctrl-C)."""
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=cancel)
            self._executor = None

    def __enter__(self) -> RunPool:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(cancel=exc_type is not None)
