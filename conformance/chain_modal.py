"""Modes of a lumped club from an engine's mass matrix and spring stiffness at rest.

The backends report their own generalized mass matrix M (spring coordinates: three angles per
node about x, y, z) and the stiffness K they hold; the linear modes solve K φ = ω² M φ. Each mode
is classified by where its strain energy is: springs about y bend the shaft toward the face
normal (``bending_x``), springs about x in the toe plane (``bending_y``), springs about z twist
it (``torsion``) — the same kinds as the FE oracle.
"""

from __future__ import annotations

import numpy as np

from interchange.errors import ModelError
from interchange.oracles.club_answers import ModalAnswer

__all__ = ["chain_modes"]

_KIND_OF_AXIS = {0: "bending_y", 1: "bending_x", 2: "torsion"}


def chain_modes(mass: np.ndarray, stiffness: np.ndarray, source: str,
                per_kind: int = 2) -> ModalAnswer:
    """Lowest ``per_kind`` frequencies of each bending kind and the first torsion (Hz)."""
    # Flexibility form with the diagonal K: B = K^-1/2 M K^-1/2 has eigenvalues 1/ω², the wanted
    # (lowest) modes at the top of its spectrum, where a symmetric solver is most accurate.
    k = np.diag(stiffness)
    if (k <= 0).any() or np.abs(stiffness - np.diag(k)).max() > 0:
        raise ModelError("chain_modes needs a diagonal, positive spring stiffness")
    scale = 1.0 / np.sqrt(k)
    b = scale[:, None] * mass * scale[None, :]
    mu, vectors = np.linalg.eigh(0.5 * (b + b.T))
    mu, vectors = mu[::-1], vectors[:, ::-1]
    eigenvalues = 1.0 / np.maximum(mu, np.finfo(float).tiny)
    shapes = scale[:, None] * vectors
    found: dict[str, list[float]] = {"bending_x": [], "bending_y": [], "torsion": []}
    axis = np.arange(len(eigenvalues)) % 3
    for j, lam in enumerate(eigenvalues):
        phi = shapes[:, j]
        energy = np.diag(stiffness) * phi * phi
        by_kind = {kind: float(energy[axis == a].sum()) for a, kind in _KIND_OF_AXIS.items()}
        kind = max(by_kind, key=by_kind.get)
        limit = 1 if kind == "torsion" else per_kind
        if len(found[kind]) < limit:
            found[kind].append(float(np.sqrt(max(lam, 0.0)) / (2.0 * np.pi)))
        if all(len(v) >= (1 if k == "torsion" else per_kind) for k, v in found.items()):
            break
    return ModalAnswer(tuple(found["bending_x"]), tuple(found["bending_y"]),
                       tuple(found["torsion"]), source)
