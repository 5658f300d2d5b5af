"""Handler of ``interchange sweep``: parse, call the library (:mod:`interchange.sweep`), format.

Exit 0 when every row is ok, 1 when a point failed (its row says why; the others are written)
or the spec cannot be read, 2 on a usage error."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from interchange.cli.options import check_output_path
from interchange.errors import UsageError
from interchange.wire import canonical_json

__all__ = ["cmd_sweep"]


class _Bar:
    """A self-overwriting progress bar on a terminal's stderr: rows done, total and the rate."""

    WIDTH = 30

    def __init__(self) -> None:
        self.enabled = sys.stderr.isatty()

    def show(self, done: int, total: int, elapsed_s: float) -> None:
        if not self.enabled or total == 0:
            return
        filled = int(self.WIDTH * done / total)
        rate = done / elapsed_s if elapsed_s > 0 else 0.0
        sys.stderr.write(f"\r\033[K  [{'#' * filled}{'.' * (self.WIDTH - filled)}] "
                         f"{done}/{total} rows  {rate:.2f} rows/s  {elapsed_s:.0f} s")
        sys.stderr.flush()

    def clear(self) -> None:
        if self.enabled:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def _text(rows, columns) -> str:
    shown = [c for c in columns if c.name not in ("input_sha256", "engine_version", "error")]
    cells = [[c.name for c in shown]]
    for row in rows:
        cells.append(["-" if row.get(c.name) is None else f"{row[c.name]:.4g}"
                      if isinstance(row.get(c.name), float) else str(row[c.name])
                      for c in shown])
    widths = [max(len(r[i]) for r in cells) for i in range(len(shown))]
    lines = ["  ".join(v.rjust(w) for v, w in zip(r, widths, strict=True)) for r in cells]
    for row in rows:
        if row["status"] != "ok":
            lines.append(f"point {row['point']} on {row['engine']} failed: {row['error']}")
    return "\n".join(lines) + "\n"


def cmd_sweep(args: argparse.Namespace) -> int:
    from interchange.sweep.archive import write_sweep_archive
    from interchange.sweep.run import run_sweep
    from interchange.sweep.security import TlsFiles, scheduler_connection
    from interchange.sweep.spec import load_sweep_spec
    from interchange.sweep.table import TABLE_SUFFIXES, columns_for, table_json, write_table

    if args.output:
        check_output_path(args.output, "-o")
        if Path(args.output).suffix.lower() not in TABLE_SUFFIXES:
            raise UsageError(f"{args.output}: -o writes {' or '.join(TABLE_SUFFIXES)}")
    if args.archive:
        check_output_path(args.archive, "--archive")
    if args.no_cache and args.cache:
        raise UsageError("--cache and --no-cache contradict each other")
    connection = scheduler_connection(args.scheduler, insecure=args.insecure,
                                      tls=TlsFiles(args.tls_ca_file, args.tls_cert, args.tls_key))
    if connection is not None and connection.warning:
        print(f"interchange: warning: {connection.warning}", file=sys.stderr)
    spec = load_sweep_spec(args.spec)
    cache = (None if args.no_cache else args.cache
             or (f"{args.output}.cache" if args.output else None))
    bar = _Bar()
    try:
        result = run_sweep(spec, scheduler=connection, workers=args.workers,
                           cache_dir=cache, on_progress=bar.show)
    finally:
        bar.clear()
    columns = columns_for(((p.name, p.kind) for p in spec.parameters), spec.outputs)
    metadata = {"spec": spec.source, "rows": str(len(result.rows)),
                "versions": canonical_json.dumps(result.versions).strip(),
                "inputs_sha256": canonical_json.dumps(spec.inputs_sha256()).strip()}
    if args.output:
        write_table(args.output, result.rows, columns, metadata)
    if args.archive:
        write_sweep_archive(args.archive, spec, result.rows, columns, metadata)
    if args.format == "json":
        sys.stdout.write(canonical_json.dumps(table_json(result.rows, columns)))
    elif not args.output:
        sys.stdout.write(_text(result.rows, columns))
    failed = result.failed
    print(f"interchange: {len(result.rows)} row(s) ({result.points} point(s) x "
          f"{len(spec.engines)} engine(s)) on {result.scheduler} with {result.workers} "
          f"worker(s): {result.computed} computed, {result.cached} from the cache, "
          f"{len(failed)} failed, {result.wall_time_s:.1f} s"
          + (f"; wrote {args.output}" if args.output else ""), file=sys.stderr)
    return 1 if failed else 0
