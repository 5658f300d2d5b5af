"""Benchmark: wall time of the counterfactual commands against one swing, per engine.

Runs the commands a user runs, each ``--repeat`` times in fresh processes on the example club
(a candidate 10 g heavier at the head's CG for ``counterfactual``), and prints the median wall
time and its ratio to ``interchange swing`` on the same engine, run first in the same script
(the baseline). Not a test: the table in docs/counterfactual.md comes from this script.

    python benchmarks/bench_counterfactual.py [--backends mujoco] [--repeat 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import resources
from pathlib import Path


def wall_time_s(args: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "interchange", *args, "--format", "json"],
                   check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backends", default="mujoco")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    document = str(resources.files("interchange.wire.examples").joinpath("fitting-document.json"))
    with tempfile.TemporaryDirectory() as folder:
        data = json.loads(Path(document).read_text("utf-8"))
        data["head"]["mass_grams"] += 10.0
        candidate = Path(folder) / "heavy.json"
        candidate.write_text(json.dumps(data), "utf-8")
        commands = {
            "swing": ["swing", document],
            "counterfactual": ["counterfactual", "--baseline", document, "--candidate",
                               str(candidate)],
            "ztcf stitched": ["ztcf", document, "--construction", "stitched"],
            "ztcf forward": ["ztcf", document, "--construction", "forward"],
            "zvcf": ["zvcf", document],
            "dcr": ["dcr", document],
        }
        print(f"example club, default player, N = 10, median of {args.repeat} fresh processes")
        for backend in args.backends.split(","):
            times = {name: statistics.median(wall_time_s([*cmd, "--backend", backend])
                                             for _ in range(args.repeat))
                     for name, cmd in commands.items()}
            for name, seconds in times.items():
                print(f"| {backend} | `{name}` | {seconds:.2f} | {seconds / times['swing']:.2f} |")


if __name__ == "__main__":
    main()
