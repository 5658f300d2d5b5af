"""Benchmark: the parallel commands against themselves on one process, whole commands, same run.

1. ``interchange conform --backends mujoco,dart --archive …`` with ``--jobs 1`` and ``--jobs 2``
   (two engines of similar cost): the wall-time ratio, and that the verdict JSON (less the
   archive's file name) and the archive bytes are identical.
2. ``interchange sweep SPEC --no-cache -o rows.parquet`` on a LocalCluster of ``--workers 1``
   and ``--workers 2``: the wall-time ratio (the speed-up's inverse), and that the Parquet bytes
   are identical. The spec is a grid of 8 points (head mass × hosel loft) in MuJoCo.

Each command runs in a fresh process (imports, cluster start-up and all), alternating,
``--repeat`` times; the medians are reported. Not a test: the figures in docs/sweep.md and
docs/conformance.md come from this script.

    python benchmarks/bench_parallel.py [--repeat 3] [--only conform|sweep]
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SPEC = """\
sweep_version = "interchange/sweep-spec/v1"
baseline = "example:fitting-document.json"
engines = ["mujoco"]
outputs = ["delivery", "counterfactual", "launch", "carry"]

[sampling]
method = "grid"

[[parameter]]
kind = "head_mass_delta_g"
values = [-4.0, 0.0, 4.0, 8.0]

[[parameter]]
kind = "hosel_setting"
settings = [
  {setting_id = "STD", loft_delta_deg = 0.0, lie_delta_deg = 0.0, face_angle_delta_deg = 0.0},
  {setting_id = "+1", loft_delta_deg = 1.0, lie_delta_deg = 0.0, face_angle_delta_deg = 0.0},
]
"""


def timed(cmd: list[str]) -> tuple[float, bytes]:
    start = time.perf_counter()
    done = subprocess.run(cmd, capture_output=True)
    if done.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)} failed: {done.stderr.decode()[-2000:]}")
    return time.perf_counter() - start, done.stdout


def pair(name: str, a: list[str], b: list[str], repeat: int, same) -> None:
    ta, tb = [], []
    for _ in range(repeat):
        t, out_a = timed(a)
        ta.append(t)
        t, out_b = timed(b)
        tb.append(t)
    ma, mb = statistics.median(ta), statistics.median(tb)
    print(f"{name}: 1 -> {ma:6.2f} s, 2 -> {mb:6.2f} s (runs {', '.join(f'{x:.1f}' for x in ta)}"
          f" | {', '.join(f'{x:.1f}' for x in tb)}); ratio 2/1 = {mb / ma:.2f}; "
          f"identical output: {same(out_a, out_b)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", choices=("conform", "sweep"))
    args = parser.parse_args()
    exe = [sys.executable, "-m", "interchange"]
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        if args.only in (None, "conform"):
            def conform(jobs: int) -> list[str]:
                return [*exe, "conform", "--backends", "mujoco,dart", "--jobs", str(jobs),
                        "--archive", str(d / f"j{jobs}.mcap"), "--format", "json"]

            def same_conform(a: bytes, b: bytes) -> bool:
                ja, jb = json.loads(a), json.loads(b)
                ja.pop("archive"), jb.pop("archive")
                return ja == jb and (d / "j1.mcap").read_bytes() == (d / "j2.mcap").read_bytes()

            pair("conform --jobs", conform(1), conform(2), args.repeat, same_conform)
        if args.only in (None, "sweep"):
            spec = d / "spec.toml"
            spec.write_text(SPEC, encoding="utf-8")

            def sweep(workers: int) -> list[str]:
                return [*exe, "sweep", str(spec), "--workers", str(workers), "--no-cache",
                        "-o", str(d / f"w{workers}.parquet")]

            def same_sweep(_a: bytes, _b: bytes) -> bool:
                return (d / "w1.parquet").read_bytes() == (d / "w2.parquet").read_bytes()

            pair("sweep --workers", sweep(1), sweep(2), args.repeat, same_sweep)


if __name__ == "__main__":
    main()
