"""Running a sweep on Dask distributed: a ``LocalCluster`` of worker processes on this machine by
default, or an existing scheduler for a real cluster: ``tls://host:port`` with certificates, or
plain ``tcp://`` to this machine only unless told otherwise (:mod:`interchange.sweep.security`:
a scheduler runs whatever it is sent).

Each point × engine is one Dask task (:func:`interchange.sweep.evaluate.evaluate_task`) whose
key is its inputs' SHA-256, submitted with retries; a worker that dies has its tasks rerun
elsewhere by the scheduler. Rows found in the resume cache are not submitted; each finished row
is cached as it arrives. The rows come back sorted by point and the spec's engine order, so the
table does not depend on the number of workers or the order tasks finish in.

Code shipping, the way Dask documents it: a LocalCluster's workers run this installation. For
an external scheduler, the project's package is zipped (exactly the modules and data this
process imports it from) and sent with ``Client.upload_file``, which puts it first on every
worker's ``sys.path``, now and for workers that join later; the workers need the engines and
the other dependencies installed (the same environment), as Dask expects.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import logging
import os
import signal
import time
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from interchange.errors import UsageError
from interchange.processes import sigint_blocked, sigint_deferred
from interchange.sweep.cache import ResultCache
from interchange.sweep.evaluate import Task, engine_versions, evaluate_task, task_key
from interchange.sweep.security import (
    SchedulerConnection,
    TlsFiles,
    connection_error,
    scheduler_connection,
)
from interchange.sweep.spec import SweepSpec, point_labels, sweep_points
from interchange.sweep.table import columns_for

__all__ = ["SweepResult", "run_sweep", "package_zip", "build_tasks"]

#: Times the scheduler reruns a task whose worker died before it gives up (Dask's own
#: ``distributed.scheduler.allowed-failures`` counts those; ``retries`` counts exceptions).
TASK_RETRIES = 2


@dataclass
class SweepResult:
    """The rows (each with every column of the table, None where a failed row has no value),
    how many were computed and taken from the cache, and where they ran."""

    rows: list[dict[str, Any]]
    points: int
    computed: int
    cached: int
    wall_time_s: float
    workers: int
    scheduler: str
    versions: dict[str, str] = field(default_factory=dict)

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [r for r in self.rows if r["status"] != "ok"]


def package_zip() -> bytes:
    """The ``interchange`` package as a zip (modules and package data, no caches), from where
    this process imports it, with fixed timestamps (the same code, the same bytes)."""
    import interchange

    files: dict[str, Path] = {}

    def add(package: str, folder: str) -> None:
        root = Path(folder)
        for path in sorted(root.rglob("*")):
            if path.is_file() and "__pycache__" not in path.parts and path.suffix != ".pyc":
                name = "/".join([*package.split("."), *path.relative_to(root).parts])
                files.setdefault(name, path)

    for sub in ("backends", "conformance", "schemas"):  # mapped from top-level folders
        add(f"interchange.{sub}", importlib.import_module(f"interchange.{sub}").__path__[0])
    add("interchange", interchange.__path__[0])
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as archive:
        for name in sorted(files):
            info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            archive.writestr(info, files[name].read_bytes())
    return out.getvalue()


def _connect(connection: SchedulerConnection | None, workers: int | None):
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise UsageError('interchange sweep runs on Dask distributed: pip install '
                         '"interchange-golf[scale]"') from None
    if connection is not None:
        if workers is not None:
            raise UsageError("--workers sizes the local cluster; with --scheduler the cluster "
                             "has the workers it has")
        try:
            client = Client(connection.address, timeout="10s", security=connection.security)
        except (OSError, TimeoutError, ValueError) as exc:
            raise connection_error(connection, exc) from None
        return client, None
    from interchange.conformance.parallel import default_jobs

    # Everything on 127.0.0.1; the scheduler's HTTP server (which it starts even without a
    # dashboard) on a free port, so that two sweeps at once do not contend for :8787. The
    # cluster's event-loop thread and the worker processes it starts inherit a blocked SIGINT:
    # Ctrl-C reaches this process alone, which then stops them (_stop_local).
    with sigint_blocked():
        cluster = LocalCluster(n_workers=workers or default_jobs(), threads_per_worker=1,
                               processes=True, host="127.0.0.1",
                               dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR)
    try:
        return Client(cluster), cluster
    except BaseException:
        cluster.close()
        raise


def _stop_local(client, cluster, interrupted: bool) -> None:
    """Close the client and the local cluster; after an interrupt, at once: the worker
    processes are killed first (their rows in flight are lost anyway; the cached ones stay)."""
    if not interrupted:
        client.close()
        if cluster is not None:
            cluster.close()
        return
    # The scheduler (in this process) logs every connection the kill breaks, with tracebacks:
    # the command says one line instead.
    previous = logging.root.manager.disable
    logging.disable(logging.CRITICAL)
    try:
        with sigint_deferred():
            if cluster is not None:
                for nanny in list(getattr(cluster, "workers", {}).values()):
                    pid = getattr(getattr(nanny, "process", None), "pid", None)
                    if pid:
                        with contextlib.suppress(OSError):
                            os.kill(pid, signal.SIGKILL)
            with contextlib.suppress(Exception):
                client.close(timeout=1)
            if cluster is not None:
                with contextlib.suppress(Exception):
                    cluster.close(timeout=1)
    finally:
        logging.disable(previous)


def _ship(client, folder: Path) -> None:
    path = folder / "interchange_code.zip"
    path.write_bytes(package_zip())
    client.upload_file(str(path))


def build_tasks(spec: SweepSpec, versions: dict[str, str]) -> list[Task]:
    """Every point × engine, in table order, keyed."""
    tasks = []
    for index, point in enumerate(sweep_points(spec)):
        changes = tuple((p.name, p.kind, point[p.name], p.from_butt_mm, p.to_butt_mm)
                        for p in spec.parameters)
        shaft = next((spec.shaft_bytes[point[p.name]] for p in spec.parameters
                      if p.kind == "shaft"), None)
        for engine in spec.engines:
            task = Task(index, engine, changes, point_labels(spec, point), spec.baseline_bytes,
                        spec.player_bytes, shaft, spec.segments, spec.outputs,
                        {"interchange": versions["interchange"], engine: versions[engine]})
            tasks.append(Task(**{**task.__dict__, "key": task_key(task)}))
    return tasks


def _as_row_of(row: dict[str, Any], task: Task) -> dict[str, Any]:
    """A computed or cached row as ``task``'s: its point, engine and parameter values (the
    results depend on the inputs only, not on where the point is in the spec)."""
    return {**row, "point": task.point, "engine": task.engine, **task.labels}


def _lost_row(task: Task, exc: BaseException) -> dict[str, Any]:
    return {"point": task.point, "engine": task.engine, "status": "failed",
            "error": f"the task was lost ({type(exc).__name__}: {exc}); rerun to retry it",
            "input_sha256": task.key, "engine_version": task.versions.get(task.engine, ""),
            **task.labels}


def run_sweep(spec: SweepSpec, *, scheduler: str | SchedulerConnection | None = None,
              workers: int | None = None, cache_dir: str | Path | None = None,
              on_progress: Callable[[int, int, float], None] | None = None,
              work_dir: str | Path | None = None, insecure: bool = False,
              tls: TlsFiles | None = None) -> SweepResult:
    """Run every point × engine of ``spec`` (module docstring). ``on_progress(done, total,
    elapsed_s)`` is called as rows arrive (cached ones first). ``work_dir``: where the code zip
    for an external scheduler is written (default: a temporary folder). ``scheduler`` is an
    address, checked with ``insecure`` and ``tls`` by
    :func:`~interchange.sweep.security.scheduler_connection`, or the connection it returned."""
    import tempfile

    start = time.perf_counter()
    if isinstance(scheduler, SchedulerConnection):
        if insecure or (tls is not None and tls.given()):
            raise UsageError("insecure and tls are checked by scheduler_connection; give them "
                             "with the address, not with its connection")
        connection: SchedulerConnection | None = scheduler
    else:
        connection = scheduler_connection(scheduler, insecure=insecure, tls=tls)
    cache = ResultCache(cache_dir)
    client, cluster = _connect(connection, workers)
    from distributed import as_completed  # importable: _connect checked

    try:
        with tempfile.TemporaryDirectory(dir=work_dir) as tmp:
            if connection is not None:
                _ship(client, Path(tmp))
            versions = client.submit(engine_versions, spec.engines, pure=False).result()
            tasks = build_tasks(spec, versions)
            rows: dict[tuple[int, str], dict[str, Any]] = {}
            todo = []
            for task in tasks:
                hit = cache.get(task.key)
                if hit is not None:
                    rows[(task.point, task.engine)] = _as_row_of(hit, task)
                else:
                    todo.append(task)
            total = len(tasks)
            if on_progress is not None:
                on_progress(len(rows), total, time.perf_counter() - start)
            # Points with the same inputs (a grid's repeated value, a random draw twice) are one
            # task, computed once; its row goes to each of them.
            same: dict[str, list[Task]] = {}
            for task in todo:
                same.setdefault(task.key, []).append(task)
            futures = [client.submit(evaluate_task, group[0], retries=TASK_RETRIES,
                                     key=f"interchange-sweep-{key}")
                       for key, group in same.items()]
            by_key = {future.key: same[key] for future, key in zip(futures, same, strict=True)}
            for future in as_completed(futures):
                group = by_key[future.key]
                try:
                    row = future.result()
                except Exception as exc:  # the task itself was lost (not cached: retried)
                    row = None
                    for task in group:
                        rows[(task.point, task.engine)] = _lost_row(task, exc)
                if row is not None:
                    cache.put(group[0].key, row)  # a row that failed in the model fails again
                    for task in group:
                        rows[(task.point, task.engine)] = _as_row_of(row, task)
                future.release()
                if on_progress is not None:
                    on_progress(len(rows), total, time.perf_counter() - start)
            n_workers = len(client.scheduler_info(n_workers=-1)["workers"])
    except BaseException:
        _stop_local(client, cluster, interrupted=True)
        raise
    _stop_local(client, cluster, interrupted=False)
    order = {name: i for i, name in enumerate(spec.engines)}
    columns = columns_for(((p.name, p.kind) for p in spec.parameters), spec.outputs)
    ordered = [{c.name: rows[k].get(c.name) for c in columns}  # every column, None if no value
               for k in sorted(rows, key=lambda k: (k[0], order[k[1]]))]
    return SweepResult(ordered, len(tasks) // max(1, len(spec.engines)), len(todo), cache.hits,
                       time.perf_counter() - start, n_workers,
                       connection.address if connection is not None else "LocalCluster",
                       versions)
