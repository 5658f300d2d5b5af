"""Benchmark: the whole ``interchange inertia`` command on a ~1.3 M-face binary STL against
trimesh's own pipeline on the same file, in the same run.

The file is a closed, outward torus written as binary STL (every triangle's corners stored
separately, as CAD exports do). Timed, each in a fresh process (imports included), alternating,
``--repeat`` times, the median reported:

* **interchange**: ``interchange inertia FILE --units mm --density 1000 --format json`` (read,
  merge vertices, check degenerate faces, watertightness, winding and orientation, integrate);
* **trimesh**: ``trimesh.load(FILE)`` (which merges vertices), ``is_watertight``,
  ``is_winding_consistent``, ``is_volume`` and ``mass_properties``: the same checks and the
  integration, as a user of trimesh would write them.

Prints both, the ratio interchange / trimesh, and that the masses agree. Not a test: the figures
in docs/mesh-inertia.md come from this script.

    python benchmarks/bench_inertia_command.py [--faces 1300000] [--repeat 5]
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

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_mesh_inertia import torus  # noqa: E402

TRIMESH_PIPELINE = """
import json, sys, trimesh
mesh = trimesh.load(sys.argv[1])
assert mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume
mesh.density = 1000.0
props = mesh.mass_properties
print(json.dumps({"mass_kg": float(props["mass"]) * 1e-9}))
"""


def write_binary_stl(path: Path, v: np.ndarray, f: np.ndarray) -> None:
    """Binary STL in millimetres: 80-byte header, count, then normal + 3 corners + attribute."""
    tri = v[f] * 1000.0
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    record = np.zeros(len(f), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    record["n"], record["v"] = normal, tri
    with path.open("wb") as out:
        out.write(b"interchange benchmark torus".ljust(80, b" "))
        out.write(np.uint32(len(f)).tobytes())
        out.write(record.tobytes())


def timed(cmd: list[str]) -> tuple[float, str]:
    start = time.perf_counter()
    done = subprocess.run(cmd, check=True, capture_output=True, text=True)
    return time.perf_counter() - start, done.stdout


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--faces", type=int, default=1_300_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    n_minor = 500
    v, f = torus(max(3, args.faces // (2 * n_minor)), n_minor)
    with tempfile.TemporaryDirectory() as tmp:
        stl = Path(tmp) / "torus.stl"
        write_binary_stl(stl, v, f)
        print(f"file: {len(f):,} triangles, {stl.stat().st_size / 2**20:.1f} MiB binary STL")
        ours_cmd = [sys.executable, "-m", "interchange", "inertia", str(stl), "--units", "mm",
                    "--density", "1000", "--format", "json"]
        theirs_cmd = [sys.executable, "-c", TRIMESH_PIPELINE, str(stl)]
        ours, theirs = [], []
        for _ in range(args.repeat):
            t, ours_out = timed(ours_cmd)
            ours.append(t)
            t, theirs_out = timed(theirs_cmd)
            theirs.append(t)
    ours_mass = json.loads(ours_out)["mass_kg"]
    theirs_mass = json.loads(theirs_out)["mass_kg"]
    a, b = statistics.median(ours), statistics.median(theirs)
    print(f"interchange inertia   {a:6.2f} s  (median of {args.repeat}; runs "
          f"{', '.join(f'{x:.2f}' for x in ours)})")
    print(f"trimesh pipeline      {b:6.2f} s  (runs {', '.join(f'{x:.2f}' for x in theirs)})")
    print(f"ratio interchange / trimesh: {a / b:.2f}   "
          f"(masses agree to {abs(ours_mass - theirs_mass) / theirs_mass:.1e})")


if __name__ == "__main__":
    main()
