"""Finite-element model of a tapered, axially rigid cantilever shaft with a rigid tip body.

The engine-free oracle for the shaft: Euler–Bernoulli bending in two planes (Hermite cubic
elements) and Saint-Venant torsion (linear elements), with EI(s), GJ(s), λ(s) and the polar mass
moment j(s) integrated exactly for piecewise-linear data (Gauss–Legendre on every sub-interval
between data breakpoints), consistent mass matrices, and a rigid tip body (the head) with its
mass, CG offset and full inertia tensor coupled to the tip node through
``v_CG = u̇ + θ̇ × r``. Shear deformation, rotary inertia of the shaft section, axial
stretch and geometric stiffening are neglected (all below 0.5 % for a golf shaft: slenderness
L/r > 100). Method: Przemieniecki, *Theory of Matrix Structural Analysis* (1968), ch. 5 and 11.

Coordinates are the butt frame B (z from butt to tip, x toward the face normal,
y = z × x). Node DOFs, in order: u_x, u_y, θ_x, θ_y, θ_z (small rotations), so that
θ_y = du_x/ds and θ_x = −du_y/ds. The shaft is clamped over ``[0, clamp_m]``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from interchange.errors import ModelError
from interchange.spatial import skew

__all__ = ["TipBody", "BeamModel", "StaticResult", "Mode", "assemble", "static_tip_load",
           "modes", "DOFS_PER_NODE"]

DOFS_PER_NODE = 5
_UX, _UY, _RX, _RY, _RZ = range(5)
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(4)
_GAUSS_X = 0.5 * (_GAUSS_X + 1.0)  # on [0, 1]
_GAUSS_W = 0.5 * _GAUSS_W

Profile = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class TipBody:
    """Rigid body fixed to the shaft tip: mass (kg), CG offset from the tip point and inertia
    about the CG, both in butt-frame coordinates (m, kg·m²)."""

    mass_kg: float
    cg_from_tip_in_butt_m: np.ndarray
    inertia_cg_in_butt_kg_m2: np.ndarray

    def mass_matrix_at_tip(self) -> np.ndarray:
        """6×6 mass matrix of the body for tip DOFs (u, θ) (translation, small rotation)."""
        r = skew(self.cg_from_tip_in_butt_m)
        m = self.mass_kg
        out = np.zeros((6, 6))
        out[:3, :3] = m * np.eye(3)
        out[:3, 3:] = -m * r
        out[3:, :3] = m * r
        out[3:, 3:] = np.asarray(self.inertia_cg_in_butt_kg_m2) - m * (r @ r)
        return out


@dataclass(frozen=True)
class BeamModel:
    """A clamped shaft: profiles as vectorised functions of the station s (m from the butt).

    ``breakpoints_m`` are the stations where any profile has a kink or jump; integration is
    split there so piecewise-linear profiles are integrated exactly.
    """

    length_m: float
    clamp_m: float
    ei_nm2: Profile
    gj_nm2: Profile
    linear_mass_kg_m: Profile
    polar_mass_kg_m: Profile
    tip: TipBody | None = None
    breakpoints_m: tuple[float, ...] = field(default=())

    def __post_init__(self) -> None:
        if not 0.0 <= self.clamp_m < self.length_m:
            raise ModelError(f"clamp length {self.clamp_m} m must be in [0, {self.length_m}) m")


@dataclass(frozen=True)
class StaticResult:
    """Tip displacement (m) and small rotation (rad) in butt-frame coordinates."""

    tip_displacement_m: np.ndarray
    tip_rotation_rad: np.ndarray
    #: Second-order axial shortening of the tip, ½ ∫ (w_x'² + w_y'²) ds (m, ≥ 0): the linear
    #: solution's inextensible-shaft foreshortening, for comparison with large-rotation
    #: equilibria (which move the tip back along the shaft by about this much).
    tip_axial_shortening_m: float = 0.0


@dataclass(frozen=True)
class Mode:
    """One vibration mode: frequency, dominant kind, and strain-energy fractions by kind."""

    frequency_hz: float
    kind: str  # "bending_x" (toward the face normal), "bending_y", or "torsion"
    energy_fractions: dict[str, float]
    shape: np.ndarray  # free-DOF mode shape, mass-normalised


def _sub_intervals(a: float, b: float, breaks: np.ndarray) -> list[tuple[float, float]]:
    inner = breaks[(breaks > a) & (breaks < b)]
    points = np.concatenate([[a], inner, [b]])
    return list(zip(points[:-1], points[1:], strict=True))


def _element_matrices(model: BeamModel, a: float, b: float, breaks: np.ndarray):
    h = b - a
    kb = np.zeros((4, 4))
    mb = np.zeros((4, 4))
    kt = np.zeros((2, 2))
    mt = np.zeros((2, 2))
    for lo, hi in _sub_intervals(a, b, breaks):
        s = lo + (hi - lo) * _GAUSS_X
        w = (hi - lo) * _GAUSS_W
        xi = (s - a) / h
        n = np.stack([1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3),
                      3 * xi**2 - 2 * xi**3, h * (-xi**2 + xi**3)])
        d2 = np.stack([(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h,
                       (6 - 12 * xi) / h**2, (-2 + 6 * xi) / h])
        nl = np.stack([1 - xi, xi])
        dl = np.stack([np.full_like(xi, -1.0 / h), np.full_like(xi, 1.0 / h)])
        ei, gj = model.ei_nm2(s), model.gj_nm2(s)
        lam, jp = model.linear_mass_kg_m(s), model.polar_mass_kg_m(s)
        kb += np.einsum("iq,jq,q->ij", d2, d2, w * ei)
        mb += np.einsum("iq,jq,q->ij", n, n, w * lam)
        kt += np.einsum("iq,jq,q->ij", dl, dl, w * gj)
        mt += np.einsum("iq,jq,q->ij", nl, nl, w * jp)
    return kb, mb, kt, mt


def assemble(model: BeamModel, n_elements: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Global stiffness and mass matrices on the free DOFs, and the node stations (m).

    Nodes are equally spaced on ``[clamp_m, length_m]``; the clamp node's DOFs are removed, so
    row ``5 (i − 1) + k`` is DOF k of node i (i ≥ 1), and the tip node is last.
    """
    if n_elements < 1:
        raise ModelError("n_elements must be ≥ 1")
    nodes = np.linspace(model.clamp_m, model.length_m, n_elements + 1)
    breaks = np.asarray(sorted(set(model.breakpoints_m)), float)
    size = DOFS_PER_NODE * (n_elements + 1)
    k = np.zeros((size, size))
    m = np.zeros((size, size))
    sign = np.array([1.0, -1.0, 1.0, -1.0])  # Hermite slope = θ_y (x–z plane), −θ_x (y–z)
    for e in range(n_elements):
        kb, mb, kt, mt = _element_matrices(model, nodes[e], nodes[e + 1], breaks)
        i0, i1 = DOFS_PER_NODE * e, DOFS_PER_NODE * (e + 1)
        for (u, r, sgn) in ((_UX, _RY, np.ones(4)), (_UY, _RX, sign)):
            idx = np.array([i0 + u, i0 + r, i1 + u, i1 + r])
            k[np.ix_(idx, idx)] += sgn[:, None] * kb * sgn[None, :]
            m[np.ix_(idx, idx)] += sgn[:, None] * mb * sgn[None, :]
        idx = np.array([i0 + _RZ, i1 + _RZ])
        k[np.ix_(idx, idx)] += kt
        m[np.ix_(idx, idx)] += mt
    if model.tip is not None:
        tip6 = model.tip.mass_matrix_at_tip()
        keep = [0, 1, 3, 4, 5]  # u_x, u_y, θ_x, θ_y, θ_z (u_z = 0: axially rigid)
        t0 = DOFS_PER_NODE * n_elements
        m[t0:, t0:] += tip6[np.ix_(keep, keep)]
    free = slice(DOFS_PER_NODE, size)
    return k[free, free], m[free, free], nodes


def static_tip_load(model: BeamModel, n_elements: int, force_in_butt_n=(0.0, 0.0, 0.0),
                    torque_in_butt_nm=(0.0, 0.0, 0.0)) -> StaticResult:
    """Small-deflection response to a force and torque applied at the shaft tip point.

    The axial force component is carried by the (rigid) shaft and produces no displacement.
    """
    k, _, _ = assemble(model, n_elements)
    f = np.zeros(k.shape[0])
    t0 = k.shape[0] - DOFS_PER_NODE
    fx, fy, _fz = force_in_butt_n
    tx, ty, tz = torque_in_butt_nm
    f[t0 + _UX], f[t0 + _UY] = fx, fy
    f[t0 + _RX], f[t0 + _RY], f[t0 + _RZ] = tx, ty, tz
    q = np.linalg.solve(k, f)
    tip = q[t0:]
    return StaticResult(tip_displacement_m=np.array([tip[_UX], tip[_UY], 0.0]),
                        tip_rotation_rad=np.array([tip[_RX], tip[_RY], tip[_RZ]]),
                        tip_axial_shortening_m=_axial_shortening(model, n_elements, q))


def _axial_shortening(model: BeamModel, n_elements: int, q_free: np.ndarray) -> float:
    """½ ∫ |w'|² ds of the Hermite solution (4-point Gauss: exact for the quartic integrand)."""
    nodes = np.linspace(model.clamp_m, model.length_m, n_elements + 1)
    q = np.concatenate([np.zeros(DOFS_PER_NODE), q_free]).reshape(-1, DOFS_PER_NODE)
    xi = _GAUSS_X
    d1, d2 = -6 * xi + 6 * xi**2, 1 - 4 * xi + 3 * xi**2
    d3, d4 = 6 * xi - 6 * xi**2, -2 * xi + 3 * xi**2
    total = 0.0
    for e in range(n_elements):
        h = nodes[e + 1] - nodes[e]
        a, b = q[e], q[e + 1]
        for u, slope0, slope1 in ((_UX, a[_RY], b[_RY]), (_UY, -a[_RX], -b[_RX])):
            w1 = (d1 * a[u] + d2 * h * slope0 + d3 * b[u] + d4 * h * slope1) / h
            total += 0.5 * h * float(_GAUSS_W @ (w1 * w1))
    return total


def modes(model: BeamModel, n_elements: int, count: int = 6) -> list[Mode]:
    """Lowest ``count`` modes of K φ = ω² M φ, mass-normalised (φᵀ M φ = 1)."""
    k, m, _ = assemble(model, n_elements)
    # Flexibility form: with K = R Rᵀ (K is positive definite once clamped), the lowest modes
    # are the *largest* eigenvalues μ = 1/ω² of B = R⁻¹ M R⁻ᵀ, which a symmetric eigensolver
    # gets to full relative accuracy. (Reducing to L⁻¹ K L⁻ᵀ instead puts the wanted modes at
    # the bottom of a spectrum ~1e9 wide, where near-equal bending pairs lose ~1e-4.)
    r = np.linalg.cholesky(k)
    b = np.linalg.solve(r, np.linalg.solve(r, m).T).T
    b = 0.5 * (b + b.T)
    mu, vectors = np.linalg.eigh(b)
    mu, vectors = mu[::-1], vectors[:, ::-1]
    if mu[-1] < -1e-12 * mu[0]:
        raise ModelError("mass matrix is not positive definite (is the tip body's inertia "
                         "physical?)")
    eigenvalues = 1.0 / np.maximum(mu, np.finfo(float).tiny)
    shapes = np.linalg.solve(r.T, vectors) / np.sqrt(np.maximum(mu, np.finfo(float).tiny))
    n_nodes = k.shape[0] // DOFS_PER_NODE
    groups = {"bending_x": (_UX, _RY), "bending_y": (_UY, _RX), "torsion": (_RZ,)}
    out: list[Mode] = []
    for j in range(min(count, len(eigenvalues))):
        phi = shapes[:, j]
        energies = {}
        for name, dofs in groups.items():
            idx = np.array([DOFS_PER_NODE * i + d for i in range(n_nodes) for d in dofs])
            energies[name] = float(phi[idx] @ k[np.ix_(idx, idx)] @ phi[idx])
        total = sum(energies.values())
        fractions = {name: e / total for name, e in energies.items()}
        kind = max(fractions, key=fractions.get)
        sign = 1.0 if phi[np.argmax(np.abs(phi))] >= 0 else -1.0
        out.append(Mode(frequency_hz=float(np.sqrt(max(eigenvalues[j], 0.0)) / (2 * np.pi)),
                        kind=kind, energy_fractions=fractions, shape=sign * phi))
    return out
