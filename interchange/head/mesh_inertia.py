"""Exact mass properties of a closed triangle mesh (divergence theorem, float64, vectorised).

Each triangle (a, b, c), taken with a local origin o, spans the tetrahedron (o, a, b, c) with
signed volume det/6, det = a · (b × c) (departure D2: the article's 1/3 is wrong). Summing over the
faces of a closed, outward-wound mesh gives exact polyhedral integrals (Mirtich 1996; Eberly,
"Polyhedral Mass Properties", 2002; Tonon, J. Math. Stat. 1 (2004) 8–11):

    V        = Σ det / 6
    ∫ x dV   = Σ det (a + b + c) / 24                 (departure D3: CG = that / V, not 1/(4V))
    ∫ x xᵀ dV = Σ det [a aᵀ + b bᵀ + c cᵀ + s sᵀ] / 120,   s = a + b + c

Vertices are first translated to a local origin (their mean) so that a mesh far from the world
origin loses no precision; results are reported back in the mesh's own coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from interchange.errors import ModelError

__all__ = ["MassProperties", "mesh_mass_properties", "inertia_about_point"]


@dataclass(frozen=True, eq=False)
class MassProperties:
    """Mass properties in the mesh's coordinates and length unit (SI when the mesh is in m).

    ``inertia_cg_kg_m2`` is the tensor about the CG, axes parallel to the mesh axes, with
    off-diagonal elements −∫xy dm.
    """

    volume_m3: float
    mass_kg: float
    cg_m: np.ndarray
    inertia_cg_kg_m2: np.ndarray


def inertia_about_point(mass_kg: float, inertia_cg: ArrayLike, cg: ArrayLike,
                        point: ArrayLike) -> np.ndarray:
    """Parallel-axis shift: inertia about ``point`` from the inertia about the CG."""
    d = np.asarray(cg, float) - np.asarray(point, float)
    return np.asarray(inertia_cg, float) + mass_kg * (float(d @ d) * np.eye(3) - np.outer(d, d))


#: Faces integrated per block: bounds the temporaries to a few MB whatever the mesh size.
CHUNK_FACES = 1 << 16


def mesh_mass_properties(vertices: ArrayLike, faces: ArrayLike,
                         density_kg_m3: float = 1.0) -> MassProperties:
    """Exact volume, mass, CG and inertia about the CG of a closed triangle mesh.

    ``vertices`` (n, 3) float, ``faces`` (m, 3) int, counter-clockwise seen from outside
    (outward normals). Inward winding gives a negative volume, returned as such so that the
    caller can refuse it or flip it; a cavity is a separate inward-facing mesh or a part with
    negative density. Faces are integrated in blocks of :data:`CHUNK_FACES`, so memory beyond
    the input arrays stays bounded; the result is deterministic for given inputs.
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.intp)
    if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3:
        raise ModelError(f"vertices must be (n, 3) and faces (m, 3); got {v.shape}, {f.shape}")
    if len(f) == 0 or len(v) == 0:
        raise ModelError("an empty mesh has no mass properties")
    origin = v.mean(axis=0)
    six_volume = 0.0
    first = np.zeros(3)    # 24 ∫ x dV
    second = np.zeros((3, 3))  # 120 ∫ x xᵀ dV
    for start in range(0, len(f), CHUNK_FACES):
        block = f[start:start + CHUNK_FACES]
        a = v[block[:, 0]] - origin
        b = v[block[:, 1]] - origin
        c = v[block[:, 2]] - origin
        det = np.einsum("ij,ij->i", a, np.cross(b, c))
        s = a + b + c
        six_volume += float(det.sum())
        first += det @ s
        for p in (a, b, c, s):
            second += (p * det[:, None]).T @ p
    volume = six_volume / 6.0
    if volume == 0.0:
        raise ModelError("the mesh encloses no volume")
    cg_local = first / 24.0 / volume
    covariance_cg = second / 120.0 - volume * np.outer(cg_local, cg_local)  # ∫(x−cg)(x−cg)ᵀ dV
    inertia_cg = density_kg_m3 * (np.trace(covariance_cg) * np.eye(3) - covariance_cg)
    return MassProperties(volume_m3=volume, mass_kg=density_kg_m3 * volume,
                          cg_m=origin + cg_local,
                          inertia_cg_kg_m2=0.5 * (inertia_cg + inertia_cg.T))
