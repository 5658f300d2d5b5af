"""Closed test meshes with known mass properties: box, regular prism, icosphere, tetrahedron."""

from __future__ import annotations

import numpy as np


def box(lx: float, ly: float, lz: float, inward: bool = False):
    """Axis-aligned box centred at the origin, 12 outward-wound triangles."""
    x, y, z = lx / 2, ly / 2, lz / 2
    v = np.array([[-x, -y, -z], [x, -y, -z], [x, y, -z], [-x, y, -z],
                  [-x, -y, z], [x, -y, z], [x, y, z], [-x, y, z]])
    f = np.array([[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4],
                  [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]])
    return v, (f[:, ::-1] if inward else f)


def box_inertia(m, lx, ly, lz):
    return m / 12.0 * np.diag([ly**2 + lz**2, lx**2 + lz**2, lx**2 + ly**2])


def prism(n: int, radius: float, height: float):
    """Regular n-gon prism (circumradius ``radius``) along z, centred at the origin, outward."""
    phi = 2 * np.pi * np.arange(n) / n
    ring = np.stack([radius * np.cos(phi), radius * np.sin(phi), np.zeros(n)], axis=1)
    v = np.vstack([ring - [0, 0, height / 2], ring + [0, 0, height / 2],
                   [[0, 0, -height / 2], [0, 0, height / 2]]])
    j, k = np.arange(n), (np.arange(n) + 1) % n
    bottom_c, top_c = 2 * n, 2 * n + 1
    f = np.vstack([np.stack([j, k, n + k], 1), np.stack([j, n + k, n + j], 1),
                   np.stack([np.full(n, bottom_c), k, j], 1),
                   np.stack([np.full(n, top_c), n + j, n + k], 1)])
    return v, f


def prism_inertia(m: float, n: int, radius: float, height: float) -> np.ndarray:
    """Exact: polar moment of a regular n-gon is m R²/6 (1 + 2 cos²(π/n)), split equally."""
    polar = m * radius**2 / 6.0 * (1.0 + 2.0 * np.cos(np.pi / n) ** 2)
    lateral = polar / 2.0 + m * height**2 / 12.0
    return np.diag([lateral, lateral, polar])


def icosphere(level: int, radius: float = 1.0):
    """Icosahedron subdivided ``level`` times, vertices projected onto the sphere, outward."""
    t = (1.0 + 5**0.5) / 2.0
    v = [[-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t],
         [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1]]
    f = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    verts = [np.array(p, float) / np.linalg.norm(p) for p in v]
    faces = f
    for _ in range(level):
        def mid(a: int, b: int, cache: dict[tuple[int, int], int]) -> int:
            key = (min(a, b), max(a, b))
            if key not in cache:
                p = verts[a] + verts[b]
                verts.append(p / np.linalg.norm(p))
                cache[key] = len(verts) - 1
            return cache[key]

        new, cache = [], {}
        for a, b, c in faces:
            ab, bc, ca = mid(a, b, cache), mid(b, c, cache), mid(c, a, cache)
            new += [[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]
        faces = new
    return np.array(verts) * radius, np.array(faces)


def tetrahedron():
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return v, f
