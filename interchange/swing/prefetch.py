"""Swings computed ahead, in parallel worker processes, into the swing cache.

A fitting report swings one club after another — each calibration step's Jacobian, each club's
counterfactual, each gradient's six changed clubs — and every one of those swings is
independent of the others once its inputs are known. :class:`SwingPrefetcher` takes a batch of
them (:class:`SwingRequest`: backend, player, club model, loft, options, settings), computes the
ones the cache does not hold in worker processes, and stores them in the cache; the sequential
code that asks for them next finds them there. The answers are the cache's, so they are the
same, to the bit, as computed in order in one process (each swing is deterministic, and BLAS
runs on one thread in every worker); only the wall time changes. A swing that fails in a
worker is simply not stored: the sequential code computes it again and reports its error.

The workers are started with ``spawn`` and with SIGINT blocked (:mod:`interchange.processes`):
Ctrl-C reaches the command alone, which kills them at once. With one job, or for a single
missing swing, nothing is started: the swings are computed here, in order.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from interchange.processes import (
    PoolOwner,
    one_blas_thread,
    sigint_blocked,
    worker_hygiene,
)
from interchange.swing.cache import SwingCache, swing_key

__all__ = ["SwingRequest", "SwingPrefetcher"]

_WORKER_STATE: list[Any] = []


@dataclass(frozen=True)
class SwingRequest:
    """One swing from the top of the backswing with the player's own torques."""

    backend: str
    player: Any
    model: Any
    loft_rad: float
    options: Any
    settings: Any

    def key(self) -> str:
        from interchange.backends.base import get_backend

        return swing_key(self.backend, get_backend(self.backend).version(), self.player,
                         self.model, self.loft_rad, self.options, self.settings)

    def compute(self, cache: SwingCache) -> None:
        from interchange.backends.base import get_backend
        from interchange.swing.simulate import run_swing

        run_swing(get_backend(self.backend), self.player, self.model, self.loft_rad,
                  self.options, self.settings, cache=cache)


def _start_worker() -> None:
    worker_hygiene()
    _WORKER_STATE.append(one_blas_thread())


def _compute(request: SwingRequest, directory: str) -> None:
    request.compute(SwingCache(directory))


class SwingPrefetcher(PoolOwner):
    """Computes batches of swings into ``cache`` on ``jobs`` worker processes (started on
    first use, kept for the next batch; :meth:`close` stops them)."""

    def __init__(self, cache: SwingCache, jobs: int) -> None:
        self.cache, self.jobs = cache, max(1, int(jobs))
        self._executor: ProcessPoolExecutor | None = None

    def prefetch(self, requests: list[SwingRequest]) -> int:
        """Compute the swings of ``requests`` that the cache does not hold; returns how many
        were computed."""
        missing, seen = [], set()
        for request in requests:
            key = request.key()
            if key not in seen and not self.cache.has(key):
                seen.add(key)
                missing.append(request)
        if self.jobs == 1 or len(missing) < 2:
            for request in missing:
                request.compute(self.cache)
            return len(missing)
        if self._executor is None:
            with sigint_blocked():
                self._executor = ProcessPoolExecutor(
                    max_workers=self.jobs, mp_context=multiprocessing.get_context("spawn"),
                    initializer=_start_worker)
        with sigint_blocked():
            futures = [self._executor.submit(_compute, r, str(Path(self.cache.directory)))
                       for r in missing]
        try:
            for future in futures:
                try:
                    future.result()
                except Exception:  # noqa: S110 - computed again here, with its own error
                    pass
        except BaseException:  # Ctrl-C: the workers are killed, not waited for
            self.close(cancel=True)
            raise
        return len(missing)

