"""Benchmark: exact mesh integration at ~10⁶ triangles against trimesh, same mesh, same run.

Prints the best-of-N wall time of ``interchange.head.mesh_inertia.mesh_mass_properties`` and of
trimesh's ``Trimesh(...).mass_properties`` (from the same vertex and face arrays), their ratio,
and each one's peak traced memory (tracemalloc, which sees numpy's allocations) as a multiple of
the mesh arrays' own size. Not a test: timings depend on the machine; the figures recorded in
docs/mesh-inertia.md come from this script.

    python benchmarks/bench_mesh_inertia.py [--faces 1000000] [--repeat 5]
"""

from __future__ import annotations

import argparse
import time
import tracemalloc

import numpy as np

from interchange.head.mesh_inertia import mesh_mass_properties


def torus(n_major: int, n_minor: int, major_m: float = 0.05, minor_m: float = 0.02):
    """Closed outward torus of 2·n_major·n_minor triangles, tilted and moved off the origin."""
    u = 2 * np.pi * np.arange(n_major) / n_major
    w = 2 * np.pi * np.arange(n_minor) / n_minor
    uu, ww = np.meshgrid(u, w, indexing="ij")
    ring = major_m + minor_m * np.cos(ww)
    v = np.stack([ring * np.cos(uu), ring * np.sin(uu), minor_m * np.sin(ww)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    a = i * n_minor + j
    b = ((i + 1) % n_major) * n_minor + j
    c = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor
    d = i * n_minor + (j + 1) % n_minor
    f = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                        np.stack([a, c, d], -1).reshape(-1, 3)])
    return v @ np.array([[1, 0, 0], [0, 0.8, -0.6], [0, 0.6, 0.8]]).T + [1.0, 2.0, 3.0], f


def _measure(fn, repeat: int) -> tuple[float, int, object]:
    result = fn()  # warm-up
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - start)
    tracemalloc.start()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return best, peak, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--faces", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    n_minor = 500
    v, f = torus(max(3, args.faces // (2 * n_minor)), n_minor)
    mesh_bytes = v.nbytes + f.nbytes
    print(f"mesh: {len(f):,} triangles, {len(v):,} vertices, arrays {mesh_bytes / 2**20:.1f} MiB")

    ours_t, ours_peak, ours = _measure(lambda: mesh_mass_properties(v, f, 1000.0), args.repeat)
    import trimesh

    def theirs_fn():
        mesh = trimesh.Trimesh(v, f, process=False)
        mesh.density = 1000.0
        return mesh.mass_properties

    theirs_t, theirs_peak, theirs = _measure(theirs_fn, args.repeat)
    rel = abs(ours.mass_kg - theirs.mass) / theirs.mass
    print(f"interchange  {ours_t * 1e3:8.1f} ms   peak {ours_peak / 2**20:7.1f} MiB "
          f"({ours_peak / mesh_bytes:.2f}× mesh arrays)")
    print(f"trimesh      {theirs_t * 1e3:8.1f} ms   peak {theirs_peak / 2**20:7.1f} MiB "
          f"({theirs_peak / mesh_bytes:.2f}× mesh arrays)")
    print(f"ratio trimesh/interchange time: {theirs_t / ours_t:.2f}  (mass agrees to {rel:.1e})")


if __name__ == "__main__":
    main()
