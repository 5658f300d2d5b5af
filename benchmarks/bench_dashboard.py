"""Benchmark: the regression tools as a user runs them, on histories of 50 to 500 runs.

Makes real small runs (MuJoCo, the ``modes`` and ``driven_torque`` scenarios, each at its own
revision), fills history stores of N runs with their records (each at its own time), then times in
fresh processes, median of ``--repeat``: ``interchange history add`` of one more run,
``interchange history list``, ``interchange dashboard --store``, and ``interchange compare`` of
two runs; each as a ratio to ``interchange archive info`` of one run's archive, run first in the
same script (the baseline: starting the command and reading one archive). Prints the sizes:
the store's index per run and in all, and the site. ``--full-archive RUN.mcap`` (an archive of
``interchange conform --backends all``) adds the same figures for histories of full runs.
Not a test: the tables in docs/dashboards.md come from this script.

    python benchmarks/bench_dashboard.py [--runs 50,200,500] [--repeat 3] [--full-archive F]
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from interchange.conformance.history import add_run
from interchange.conformance.suite import plan_suite, run_planned


def wall_time_s(args: list[str], repeat: int, setup=None) -> float:
    times = []
    for _ in range(repeat):
        if setup is not None:
            setup()
        start = time.perf_counter()
        subprocess.run([sys.executable, "-m", "interchange", *args], check=True,
                       capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _stamp(n: int) -> str:
    return f"2026-{1 + n // (28 * 24) % 12:02d}-{1 + n // 24 % 28:02d}T{n % 24:02d}:00:00Z"


def store_of(folder: Path, archives: list[tuple[Path, Path | None]], runs: int) -> Path:
    """A store of ``runs`` records: each archive added once with ``history add``'s library
    call, then its record repeated at new times and run ids (the records are real; adding 500
    full archives one by one would take an hour of reading the same bytes)."""
    seed = folder / f"seed-{runs}"
    for n, (archive, timings) in enumerate(archives):
        add_run(seed, archive, timings, _stamp(n))
    lines = (seed / "index.jsonl").read_text(encoding="utf-8").splitlines()
    header, records = lines[0], [json.loads(line) for line in lines[1:]]
    store = folder / f"store-{runs}"
    (store / "trajectories").mkdir(parents=True)
    out = [header]
    for n in range(runs):
        record = dict(records[n % len(records)], run_id=f"{n:012x}", time_utc=_stamp(n))
        out.append(json.dumps(record, separators=(",", ":"), sort_keys=True))
    (store / "index.jsonl").write_text("\n".join(out) + "\n", encoding="utf-8")
    (latest,) = (seed / "trajectories").iterdir()
    trajectories = json.loads(latest.read_text(encoding="utf-8"))
    trajectories["run_id"] = f"{runs - 1:012x}"
    (store / "trajectories" / f"{runs - 1:012x}.json").write_text(json.dumps(trajectories),
                                                                   encoding="utf-8")
    shutil.rmtree(seed)
    return store


def measure(label: str, folder: Path, archives, sizes: list[int], repeat: int) -> None:
    base_archive = archives[0][0]
    baseline = wall_time_s(["archive", "info", str(base_archive)], repeat)
    print(f"\n{label}: baseline `interchange archive info RUN.mcap` {baseline:.2f} s "
          f"(archive {base_archive.stat().st_size / 2**20:.1f} MiB)")
    compare = wall_time_s(["compare", str(archives[0][0]), str(archives[-1][0])], repeat)
    print(f"| `compare BASE NEW` (two archives) | {compare:.2f} s | {compare / baseline:.1f} |")
    print("| runs | index | per run | `history add` s (×) | `history list` s (×) | "
          "`dashboard` s (×) | site |")
    print("|---|---|---|---|---|---|---|")
    for runs in sizes:
        store = store_of(folder, archives, runs)
        index = (store / "index.jsonl").stat().st_size
        scratch = folder / "scratch"

        def fresh_copy(store=store, scratch=scratch) -> None:
            shutil.rmtree(scratch, ignore_errors=True)
            shutil.copytree(store, scratch)

        extra, extra_timings = archives[1 % len(archives)]
        add_args = ["history", "add", str(extra), "--store", str(scratch),
                    "--time", "2030-01-01T00:00:00Z"]
        if extra_timings is not None:
            add_args += ["--timings", str(extra_timings)]
        add = wall_time_s(add_args, repeat, setup=fresh_copy)
        listing = wall_time_s(["history", "list", "--store", str(store)], repeat)
        site = folder / f"site-{runs}"
        dash = wall_time_s(["dashboard", "--store", str(store), "-o", str(site)], repeat)
        site_bytes = sum(p.stat().st_size for p in site.rglob("*") if p.is_file())
        print(f"| {runs} | {index / 2**20:.2f} MiB | {index / runs / 1024:.1f} kB | "
              f"{add:.2f} ({add / baseline:.1f}) | {listing:.2f} ({listing / baseline:.1f}) | "
              f"{dash:.2f} ({dash / baseline:.1f}) | {site_bytes / 2**20:.1f} MiB |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", default="50,200,500")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--small-runs", type=int, default=4,
                        help="distinct real runs to fill the stores with (default 4)")
    parser.add_argument("--full-archive", metavar="RUN.mcap", action="append",
                        help="an archive of conform --backends all, for full-size histories "
                             "(twice: two runs, compared with each other)")
    args = parser.parse_args()
    sizes = [int(x) for x in args.runs.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        archives = []
        started = time.perf_counter()
        for i in range(args.small_runs):
            archive, timings = folder / f"run{i}.mcap", folder / f"run{i}.timings.json"
            run_planned(plan_suite(["mujoco"], scenarios=["modes", "driven_torque"]),
                        archive_path=archive, timings_path=timings, revision=f"{i + 1:040x}")
            archives.append((archive, timings))
        print(f"{args.small_runs} real small runs made in {time.perf_counter() - started:.1f} s")
        measure("small runs (MuJoCo; modes, driven_torque: 7 comparisons)", folder, archives,
                sizes, args.repeat)
        if args.full_archive:
            full = folder / "full"
            full.mkdir()
            measure(f"full runs ({', '.join(args.full_archive)})", full,
                    [(Path(a), None) for a in args.full_archive], sizes, args.repeat)


if __name__ == "__main__":
    main()
