"""A rotating cantilever on every engine: centrifugal stiffening against the rotating-beam oracle.

The tree is a hub on a revolute joint about world z and a uniform cantilever (L = 1 m,
EI = 40 N·m², λ = 0.06 kg/m: a golf shaft's) clamped radially to it at hub radius r₀ = 0, along
the hub's x axis, lumped as N = 24 rigid rods joined by ``gimbal_xyz`` spring joints, the first
at the clamp. Each rod (length h = L/N) has its mass λh at its middle, transverse inertia λh³/12
and a tiny axial inertia; each joint's bending springs are EI/h, the clamp's 2EI/h (it carries
the root half-segment's flexibility only: with EI/h there the error falls as 1/N instead of
1/N², measured ω₁,₀ 4.0 % low at N = 24). Gravity is zero.

With the coordinates q = 0 and the hub turning at a held rate Ω (prescribed speed: the hub
coordinate's row and column are left out, as if its inertia were infinite), each engine's bias
forces b(q, q̇) = C(q, q̇)q̇ + k q are differenced with respect to the bending coordinates:
K_eff = ∂b/∂q is the springs plus the centrifugal (geometric) stiffness, and the first
frequency is the smallest √λ of K_eff x = λ M x with M the same block of the mass matrix.

* **Flapwise** (out of the rotation plane, deflection along z): each gimbal's y coordinate.
* **In-plane** (lead–lag, deflection along y): each gimbal's z coordinate.

Flapwise, a bending velocity is parallel to the spin axis, so its Coriolis force 2Ω × v
vanishes; in-plane, that force lies along the beam, which the inextensible rods carry without
bending (to first order). The rods' rotary inertia does couple a flap rate with the torsion
coordinates, through ω × Iω: the flap–torsion entries of ∂b/∂q̇ are Ω(I_t − I_a). That
coupling changes the first frequencies by ≤ 1.1e-10 relative, measured in the full gyroscopic
eigenproblem on MuJoCo (test_the_block_eigenproblem_is_the_whole_motion).

The oracle is the Euler–Bernoulli rotating beam, EI w'''' − (T w')' + λ ẅ = 0 with tension
T(x) = λΩ²(L² − x²)/2, in-plane with −λΩ²v added, solved by a 40-element Hermite-cubic
Galerkin model written here (no engine). It is checked four ways:

* ω₁,₀ = (β₁L)² √(EI/(λL⁴)), with cos β cosh β = −1 solved here and (β₁L)² = 3.5160;
* Southwell's coefficient, the Rayleigh quotient of the tension term in the non-rotating
  mode, is φ = 1.1933 (Wright, Smith, Thresher & Wang 1982, J. Appl. Mech. 49:197; research
  note i13: 1.19334), and (ω₁² − ω₁,₀²)/Ω² tends to φ as Ω → 0;
* Southwell's relation ω₁² = ω₁,₀² + φΩ² (flapwise) and ω₁,₀² + (φ − 1)Ω² (in-plane) is a
  Rayleigh quotient, hence an upper bound on the exact ω₁²: the reference lies below it, by
  the margins of research note i13's table (ω₁²/ω₁,₀² = 2.1802 and 5.613 flapwise against
  2.1933 and 5.773 at Ω = ω₁,₀ and 2ω₁,₀; in-plane 1.1802 and 1.613);
* the in-plane operator is the flapwise one minus λΩ², so ω²_in-plane = ω²_flap − Ω² exactly.

The engines' ω₁ are compared with the reference at Ω = 0, ω₁,₀ and 2ω₁,₀ (where ω₁ rises by
48 % and 137 % flapwise). Their difference is the lumped model's own discretisation error,
which falls as 1/N² (test_the_lumped_error_falls_as_one_over_n_squared): each tolerance is
1.5 × the error measured at N = 24. Without the centrifugal term ω₁ would stay at ω₁,₀, 32 %
and 58 % below the reference flapwise: hundreds of tolerances away.
"""

from __future__ import annotations

import functools
import time

import numpy as np
import pytest
from scipy.linalg import eig, eigh
from scipy.optimize import brentq

from interchange.backends import base
from interchange.backends.plant import TreePlant
from interchange.multibody.tree import (
    GIMBAL_XYZ,
    REVOLUTE,
    WORLD,
    Body,
    Inertial,
    Joint,
    MultibodyTree,
)
from interchange.spatial import RigidTransform
from tests.conftest import ENGINE_MODULES as ENGINES
from tests.conftest import engine_params, require_module

#: PyBullet measures its mass matrix by one step per coordinate inside every bias-force call
#: (backends/pybullet_backend.py), so its ~300 calls here take 18–32 s (measured, two shared
#: cores); the other engines take < 0.5 s.
ENGINE_PARAMS = engine_params(fast=("mujoco", "dart", "drake", "opensim"))

LENGTH_M = 1.0
EI_NM2 = 40.0
LAMBDA_KG_M = 0.06
GJ_NM2 = 30.0
SEGMENTS = 24
#: A rod's axial inertia I_a, as a fraction of its transverse I_t = λh³/12 ("tiny":
#: Euler–Bernoulli has none). It lowers each rod's flapwise centrifugal stiffness Ω²(I_t − I_a)
#: by Ω² I_a: 6.4e-6 of Ω² in the first mode (measured as ω²_flap − ω²_in-plane, below).
AXIAL_FRACTION = 1e-2
#: Finite-difference step of the bias forces (rad): K q ≈ 1e-3 N·m against a round-off of
#: ~1e-13 N·m, and the bias is exactly quadratic in q̇ and smooth in q (truncation ~ε²).
STEP_RAD = 1e-6
#: Reference frequency scale √(EI/(λL⁴)) (rad/s).
SCALE_RAD_S = float(np.sqrt(EI_NM2 / (LAMBDA_KG_M * LENGTH_M**4)))
#: The spin rates, in units of the continuum's ω₁,₀.
SPIN_RATIOS = (0, 1, 2)
HUB = 0


# ------------------------------------------------------------------------- the oracle
def first_root_beta() -> float:
    """β₁L, the first root of the clamped-free frequency equation cos β cosh β = −1."""
    return float(brentq(lambda b: 1.0 + np.cos(b) * np.cosh(b), 1.5, 2.5, xtol=1e-15))


def omega_10_rad_s() -> float:
    """The continuum's first non-rotating frequency (β₁L)² √(EI/(λL⁴))."""
    return first_root_beta() ** 2 * SCALE_RAD_S


@functools.cache
def beam_matrices(elements: int = 40) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hermite-cubic Galerkin matrices of the clamped-free beam in units L = EI = λ = 1:
    bending K, mass M, and the geometric stiffness G of the tension T(x) = (1 − x²)/2 per unit
    Ω² (∫ T w'² dx; the 4-point Gauss rule is exact for its degree-6 integrand)."""
    h = 1.0 / elements
    k = np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                  [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]]) / h**3
    m = h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                            [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    nodes, weights = np.polynomial.legendre.leggauss(4)
    size = 2 * (elements + 1)
    stiffness, mass, geometric = (np.zeros((size, size)) for _ in range(3))
    for e in range(elements):
        g = np.zeros((4, 4))
        for xi, w in zip(nodes, weights):
            s = 0.5 * (xi + 1.0)
            x = (e + s) * h
            slope = np.array([6 * (s * s - s) / h, 1 - 4 * s + 3 * s * s, 6 * (s - s * s) / h,
                              3 * s * s - 2 * s])
            g += 0.5 * h * w * 0.5 * (1.0 - x * x) * np.outer(slope, slope)
        block = slice(2 * e, 2 * e + 4)
        stiffness[block, block] += k
        mass[block, block] += m
        geometric[block, block] += g
    free = slice(2, size)  # the clamped node's deflection and slope are zero
    return stiffness[free, free], mass[free, free], geometric[free, free]


def continuum_omega_1(spin_rad_s: float, in_plane: bool, elements: int = 40) -> float:
    """The rotating beam's first frequency (rad/s) at hub rate ``spin_rad_s``."""
    stiffness, mass, geometric = beam_matrices(elements)
    spin2 = (spin_rad_s / SCALE_RAD_S) ** 2
    operator = stiffness + spin2 * geometric - (spin2 * mass if in_plane else 0.0)
    return float(np.sqrt(eigh(operator, mass, eigvals_only=True)[0])) * SCALE_RAD_S


def continuum_southwell_coefficient(elements: int = 40) -> float:
    """φ = ∫ T w'² dx / (Ω² ∫ λ w² dx) in the non-rotating first mode."""
    stiffness, mass, geometric = beam_matrices(elements)
    mode = eigh(stiffness, mass)[1][:, 0]
    return float(mode @ geometric @ mode / (mode @ mass @ mode))


# ------------------------------------------------------------------------- the lumped tree
def cantilever_tree(segments: int = SEGMENTS) -> MultibodyTree:
    h = LENGTH_M / segments
    mass = LAMBDA_KG_M * h
    transverse = mass * h * h / 12.0
    rod = Inertial(mass, [0.5 * h, 0.0, 0.0],
                   np.diag([AXIAL_FRACTION * transverse, transverse, transverse]))
    bodies = [Body("hub", Inertial(1.0, np.zeros(3), 1e-2 * np.eye(3)))]
    joints = [Joint("spin", REVOLUTE, WORLD, "hub", axis=np.array([0.0, 0.0, 1.0]))]
    for i in range(segments):
        bending = (2.0 if i == 0 else 1.0) * EI_NM2 / h
        bodies.append(Body(f"segment_{i}", rod))
        joints.append(Joint(f"bend_{i}", GIMBAL_XYZ, "hub" if i == 0 else f"segment_{i - 1}",
                            f"segment_{i}",
                            RigidTransform(np.eye(3), np.array([0.0 if i == 0 else h, 0.0, 0.0])),
                            stiffness_nm_rad=[GJ_NM2 / h, bending, bending]))
    return MultibodyTree(tuple(bodies), tuple(joints), name="rotating_cantilever")


def bending_coordinates(tree: MultibodyTree, axis: str) -> list[int]:
    """The gimbals' ``axis`` coordinates: y is flapwise (a rod along x turned about y moves
    along z, the hub axis), z in-plane, x torsion."""
    return [i for i, c in enumerate(tree.coordinates()) if c.name.endswith(f"_{axis}")
            and c.joint.startswith("bend_")]


def effective_stiffness(plant: TreePlant, rows: list[int], columns: list[int],
                        rates: np.ndarray) -> np.ndarray:
    """∂b/∂q by central differences at q = 0 and the held ``rates``."""
    n = plant.tree.coordinate_count
    out = np.zeros((len(rows), len(columns)))
    for c, j in enumerate(columns):
        dq = np.zeros(n)
        dq[j] = STEP_RAD
        plant.set_state(dq, rates)
        plus = plant.bias_forces()
        plant.set_state(-dq, rates)
        minus = plant.bias_forces()
        out[:, c] = (plus - minus)[rows] / (2.0 * STEP_RAD)
    return out


def _mujoco_plant(tree: MultibodyTree) -> TreePlant:
    require_module("mujoco")
    backend = base.get_backend("mujoco")
    plant = TreePlant(backend.build(tree, base.declared_settings(backend, tree)))
    plant.reset()
    return plant


def first_frequency(stiffness: np.ndarray, mass: np.ndarray) -> float:
    return float(np.sqrt(eigh(stiffness, mass, eigvals_only=True)[0]))


@functools.cache
def lumped_blocks(name: str, segments: int = SEGMENTS) -> dict:
    """Per spin ratio and direction ("flap", "lag"): the symmetrised K_eff, its asymmetry
    (relative) and the mass block; and the engine's wall time."""
    require_module(ENGINES[name])
    backend = base.get_backend(name)
    tree = cantilever_tree(segments)
    start = time.perf_counter()
    plant = TreePlant(backend.build(tree, base.declared_settings(backend, tree)))
    plant.reset()
    n = tree.coordinate_count
    out: dict = {}
    for ratio in SPIN_RATIOS:
        rates = np.zeros(n)
        rates[HUB] = ratio * omega_10_rad_s()
        plant.set_state(np.zeros(n), rates)
        mass = plant.mass_matrix()
        out["bias_at_rest", ratio] = float(np.abs(plant.bias_forces()).max())
        for direction, axis in (("flap", "y"), ("lag", "z")):
            index = bending_coordinates(tree, axis)
            stiffness = effective_stiffness(plant, index, index, rates)
            asymmetry = np.abs(stiffness - stiffness.T).max() / np.abs(stiffness).max()
            out[direction, ratio] = (0.5 * (stiffness + stiffness.T), asymmetry,
                                     mass[np.ix_(index, index)])
    plant.close()
    out["seconds"] = time.perf_counter() - start
    return out


def lumped_omega_1(name: str, direction: str, ratio: int, segments: int = SEGMENTS) -> float:
    stiffness, _asymmetry, mass = lumped_blocks(name, segments)[direction, ratio]
    return first_frequency(stiffness, mass)


def reference_omega_1(direction: str, ratio: int) -> float:
    return continuum_omega_1(ratio * omega_10_rad_s(), in_plane=direction == "lag")


# ------------------------------------------------------------------------- the oracle's checks
def test_the_continuum_reference_is_the_rotating_beam():
    omega_10 = omega_10_rad_s()
    assert first_root_beta() ** 2 == pytest.approx(3.5160, abs=5e-5)  # the textbook constant
    # 40 Hermite elements: ω₁ converges as h⁴ (measured 6e-10 from the closed form)
    assert continuum_omega_1(0.0, in_plane=False) == pytest.approx(omega_10, rel=1e-8)
    assert continuum_omega_1(2 * omega_10, False) == pytest.approx(
        continuum_omega_1(2 * omega_10, False, elements=20), rel=1e-6)
    phi = continuum_southwell_coefficient()
    assert phi == pytest.approx(1.1933, abs=1e-4)  # Wright et al. 1982; note i13: 1.19334
    slow = 0.05 * omega_10  # first order in Ω²: the Ω⁴ term is −3e-5 of the rise here
    for in_plane, coefficient in ((False, phi), (True, phi - 1.0)):
        rise = (continuum_omega_1(slow, in_plane) ** 2 - omega_10**2) / slow**2
        assert rise == pytest.approx(coefficient, abs=1e-4)
    # Southwell's relation is a Rayleigh quotient: an upper bound, by note i13's margins
    table = {(False, 1): 2.1802, (False, 2): 5.613, (True, 1): 1.1802, (True, 2): 1.613}
    for (in_plane, ratio), exact in table.items():
        spin = ratio * omega_10
        ratio2 = (continuum_omega_1(spin, in_plane) / omega_10) ** 2
        southwell = 1.0 + (phi - float(in_plane)) * ratio**2
        assert ratio2 < southwell
        assert ratio2 == pytest.approx(exact, abs=6e-4)
        # the in-plane operator is the flapwise one minus λΩ² (to the eigensolver's round-off
        # on the 40-element pencil: measured 3.3e-9)
        if in_plane:
            assert continuum_omega_1(spin, True) ** 2 == pytest.approx(
                continuum_omega_1(spin, False) ** 2 - spin**2, rel=1e-8)


# ------------------------------------------------------------------------- the engines
#: |ω₁(N = 24) − ω₁(continuum)| / ω₁(continuum), measured (identical in all five engines to
#: ≤ 4e-12): the lumped model's discretisation error, which falls as 1/N² (the next test). Each
#: tolerance is 1.5 × its measured error.
MEASURED_ERROR = {("flap", 0): 7.96e-4, ("flap", 1): 7.53e-4, ("flap", 2): 9.78e-4,
                  ("lag", 0): 7.96e-4, ("lag", 1): 1.39e-3, ("lag", 2): 3.40e-3}
TOLERANCE = {key: 1.5 * error for key, error in MEASURED_ERROR.items()}
#: The club model's own shaft (below): its 1 g head on a 60 g shaft.
CLUB_TIP_RATIO = 1e-3 / (LAMBDA_KG_M * LENGTH_M)
#: Measured (MuJoCo, N = 24) against the tip-mass reference: +1.17e-3, +1.1e-4, −6.4e-4 at
#: Ω = 0, ω₀, 2ω₀ (the club model's tributary lumping, the chain's size); 1.5× the worst. Without
#: the centrifugal term ω₁ would stay at ω₁,₀, 32 % and 58 % low.
CLUB_TOLERANCE = 1.8e-3


@pytest.mark.parametrize("name", ENGINE_PARAMS)
def test_every_engine_stiffens_the_flapwise_mode_like_the_rotating_beam(name):
    blocks = lumped_blocks(name)
    omega_10 = omega_10_rad_s()
    for ratio in SPIN_RATIOS:
        assert blocks["bias_at_rest", ratio] < 1e-9  # the straight beam is an equilibrium
        assert blocks["flap", ratio][1] < 1e-9  # a Lagrangian K_eff is symmetric (measured 2e-11)
        got, expected = lumped_omega_1(name, "flap", ratio), reference_omega_1("flap", ratio)
        assert abs(got - expected) <= TOLERANCE["flap", ratio] * expected, (ratio, got, expected)
    # without the centrifugal term ω₁ would stay at ω₁,₀: 32 % and 58 % below the reference
    for ratio in (1, 2):
        assert reference_omega_1("flap", ratio) - omega_10 > 100 * TOLERANCE["flap", ratio] * (
            reference_omega_1("flap", ratio))
    # the centrifugal term itself: (ω₁² − ω₁,₀²)/Ω², zero without it, is the reference's
    # (1.1802 and 1.1532 at Ω = ω₁,₀ and 2ω₁,₀) within 1.5 × the lumped model's difference
    # (measured 1.4e-3 and 2.0e-3)
    for ratio in (1, 2):
        spin2 = (ratio * omega_10) ** 2
        rise = (lumped_omega_1(name, "flap", ratio) ** 2 - lumped_omega_1(name, "flap", 0) ** 2)
        expected = reference_omega_1("flap", ratio) ** 2 - omega_10**2
        assert rise / spin2 == pytest.approx(expected / spin2, rel=3e-3)
    # K_eff is the springs plus Ω² times the centrifugal stiffness G: exactly quadratic in Ω
    # (a prescribed rotation's centrifugal potential is −½Ω² I_zz(q)), and G's Rayleigh quotient
    # in the non-rotating mode is the lumped Southwell coefficient, φ = 1.1933 to O(1/N²)
    # (measured 1.19194, 1.2e-3 low: the tolerance is 1.5 × that)
    springs = blocks["flap", 0][0]
    np.testing.assert_allclose(np.diag(springs), cantilever_tree().stiffness_nm_rad()[2::3],
                               rtol=1e-9)
    centrifugal = (blocks["flap", 1][0] - springs) / omega_10**2
    np.testing.assert_allclose((blocks["flap", 2][0] - springs) / (2 * omega_10) ** 2,
                               centrifugal, rtol=0, atol=1e-6 * np.abs(centrifugal).max())
    mass = blocks["flap", 0][2]
    mode = eigh(springs, mass)[1][:, 0]
    phi = mode @ centrifugal @ mode / (mode @ mass @ mode)
    assert phi == pytest.approx(continuum_southwell_coefficient(), rel=1.8e-3)


@pytest.mark.parametrize("name", ENGINE_PARAMS)
def test_every_engine_gives_the_in_plane_mode_the_centrifugal_softening(name):
    """In-plane ω² = ω₀² + (φ − 1)Ω² to first order: the same tension stiffening as flapwise,
    less λΩ², because a lead–lag displacement v moves a mass away from the spin axis and the
    centrifugal force gains a component λΩ²v along it (a flapwise one, along the axis, does
    not)."""
    blocks = lumped_blocks(name)
    omega_10 = omega_10_rad_s()
    for ratio in SPIN_RATIOS:
        assert blocks["lag", ratio][1] < 1e-9
        got, expected = lumped_omega_1(name, "lag", ratio), reference_omega_1("lag", ratio)
        assert abs(got - expected) <= TOLERANCE["lag", ratio] * expected, (ratio, got, expected)
        if ratio:  # without the centrifugal terms: 8 % and 21 % below the reference
            assert expected - omega_10 > 30 * TOLERANCE["lag", ratio] * expected
    for ratio in (1, 2):
        spin2 = (ratio * omega_10) ** 2
        # ω²_in-plane = ω²_flap − Ω²: exact in the continuum (the operators differ by λΩ²); in
        # the chain the flapwise side loses the rods' Ω² I_a, 6.4e-6 of Ω² (1.5 × that here)
        flap2, lag2 = (lumped_omega_1(name, d, ratio) ** 2 for d in ("flap", "lag"))
        assert (flap2 - lag2) / spin2 == pytest.approx(1.0, abs=1e-5)
        # the rise (φ − 1 = 0.1933 to first order) against the reference's, within 1.5 × the
        # lumped model's difference (measured 9.4e-3 and 1.5e-2: a small number's error)
        rise = (lag2 - lumped_omega_1(name, "lag", 0) ** 2) / spin2
        expected = (reference_omega_1("lag", ratio) ** 2 - omega_10**2) / spin2
        assert rise == pytest.approx(expected, rel=2.3e-2)
    # the chain's Southwell coefficient in-plane is its flapwise one less 1
    springs, _asymmetry, mass = blocks["lag", 0]
    centrifugal = (blocks["lag", 1][0] - springs) / omega_10**2
    mode = eigh(springs, mass)[1][:, 0]
    flap_springs, _asymmetry, flap_mass = blocks["flap", 0]
    flap_centrifugal = (blocks["flap", 1][0] - flap_springs) / omega_10**2
    flap_mode = eigh(flap_springs, flap_mass)[1][:, 0]
    assert mode @ centrifugal @ mode / (mode @ mass @ mode) == pytest.approx(
        flap_mode @ flap_centrifugal @ flap_mode / (flap_mode @ flap_mass @ flap_mode) - 1.0,
        abs=1e-5)


@pytest.mark.parametrize("name", [p for p, n in zip(ENGINE_PARAMS, ENGINES) if n != "mujoco"])
def test_every_engine_gives_mujocos_rotating_frequencies(name):
    """The five engines build the same lumped model: their ω₁ differ by round-off and the
    finite differences' (measured ≤ 3.6e-12 relative, PyBullet's one-step bias included)."""
    for ratio in SPIN_RATIOS:
        for direction in ("flap", "lag"):
            assert lumped_omega_1(name, direction, ratio) == pytest.approx(
                lumped_omega_1("mujoco", direction, ratio), rel=1e-9)


def test_the_lumped_error_falls_as_one_over_n_squared():
    """The tolerances are the N = 24 chain's discretisation error: halving h quarters it (the
    clamp spring 2EI/h keeps the scheme second order: measured ratios 3.90 to 3.99), and
    Richardson's (4ω₂₄ − ω₁₂)/3 removes it down to the next order (measured ≤ 9.5e-5 relative,
    at 2ω₁,₀ in-plane; ≤ 1.5e-4 asserted). Each tolerance stays within 1.2–2 × the error."""
    for direction in ("flap", "lag"):
        for ratio in SPIN_RATIOS:
            expected = reference_omega_1(direction, ratio)
            coarse = lumped_omega_1("mujoco", direction, ratio, segments=12)
            fine = lumped_omega_1("mujoco", direction, ratio)
            error_12, error_24 = (expected - coarse) / expected, (expected - fine) / expected
            assert 3.5 < error_12 / error_24 < 4.5, (direction, ratio, error_12, error_24)
            assert 1.2 * abs(error_24) <= TOLERANCE[direction, ratio] <= 2.0 * abs(error_24)
            richardson = (4.0 * fine - coarse) / 3.0
            assert richardson == pytest.approx(expected, rel=1.5e-4)


def test_the_block_eigenproblem_is_the_whole_motion():
    """Linearised about q = 0 at the held rate, the whole chain obeys M δq̈ + D δq̇ + K δq = 0,
    D = ∂b/∂q̇ (Coriolis and gyroscopic). Only the rods' ω × Iω couples (flap rate with torsion,
    Ω(I_t − I_a) per rod), so the flapwise and in-plane blocks' first frequencies are those of
    the full quadratic eigenproblem (measured 1e-10 relative at 2ω₁,₀)."""
    tree = cantilever_tree()
    plant = _mujoco_plant(tree)
    n = tree.coordinate_count
    bending = list(range(1, n))
    rates = np.zeros(n)
    rates[HUB] = 2 * omega_10_rad_s()
    plant.set_state(np.zeros(n), rates)
    mass = plant.mass_matrix()[np.ix_(bending, bending)]
    stiffness = effective_stiffness(plant, bending, bending, rates)
    gyroscopic = np.zeros_like(stiffness)
    for c, j in enumerate(bending):
        dv = np.zeros(n)
        dv[j] = STEP_RAD
        plant.set_state(np.zeros(n), rates + dv)
        plus = plant.bias_forces()
        plant.set_state(np.zeros(n), rates - dv)
        minus = plant.bias_forces()
        gyroscopic[:, c] = (plus - minus)[bending] / (2.0 * STEP_RAD)
    plant.close()
    flap, lag = ([i - 1 for i in bending_coordinates(tree, axis)] for axis in "yz")
    assert not gyroscopic[np.ix_(flap, flap)].any() and not gyroscopic[np.ix_(lag, lag)].any()
    torsion = [i - 1 for i in bending_coordinates(tree, "x")]
    assert not gyroscopic[np.ix_(lag, torsion)].any()
    stiffness = 0.5 * (stiffness + stiffness.T)
    size = len(bending)
    state = np.block([[np.zeros((size, size)), np.eye(size)],
                      [-np.linalg.solve(mass, stiffness), -np.linalg.solve(mass, gyroscopic)]])
    eigenvalues = eig(state, right=False)
    assert np.abs(eigenvalues.real).max() < 1e-6 * np.abs(eigenvalues).max()  # undamped
    whole = np.sort(eigenvalues.imag[eigenvalues.imag > 0])
    for index in (flap, lag):
        block = first_frequency(stiffness[np.ix_(index, index)], mass[np.ix_(index, index)])
        assert np.abs(whole - block).min() <= 1e-8 * block


# ------------------------------------------------------------------------- the club model spun
def _spun_club_tree(segments: int = SEGMENTS) -> MultibodyTree:
    """The project's own lumped club (interchange.club) of a uniform shaft — EI, λ and L of the
    chain above, a 1 g head (the least a document allows: 1.7 % of the shaft), a 1 mm grip —
    grafted onto the hub with its first spring node on the spin axis and the shaft along the
    hub's x (butt frame z → hub x, x_B → −hub z)."""
    from interchange import wire
    from interchange.club.model import build_club_model
    from interchange.club.tree import club_part
    from interchange.spatial import rot_y
    from tests.conftest import crafted_club

    doc = wire.from_json(crafted_club(length_mm=LENGTH_M * 1e3,
                                      lam_g_m=(LAMBDA_KG_M * 1e3, LAMBDA_KG_M * 1e3),
                                      ei_nm2=EI_NM2, gj_nm2=GJ_NM2, head_mass_g=1.0,
                                      grip_g=1e-6, grip_mm=1.0))
    model = build_club_model(doc, segments, root_m=doc.grip.length_m)
    hub = MultibodyTree((Body("hub", Inertial(1.0, np.zeros(3), 1e-2 * np.eye(3))),),
                        (Joint("spin", REVOLUTE, WORLD, "hub", axis=np.array([0.0, 0.0, 1.0])),),
                        name="hub")
    mount = RigidTransform(rot_y(np.pi / 2), np.array([-model.root_m, 0.0, 0.0]))
    return hub.graft(club_part(model, "fixed"), "hub", mount)


@functools.cache
def _unit_tension_matrix(elements: int = 40) -> np.ndarray:
    """∫ w'² dx (tension 1) on the same Hermite elements: a tip mass μ λL at x = L adds the
    tension μ Ω² L all along the beam."""
    h = 1.0 / elements
    nodes, weights = np.polynomial.legendre.leggauss(4)
    size = 2 * (elements + 1)
    out = np.zeros((size, size))
    for e in range(elements):
        g = np.zeros((4, 4))
        for xi, w in zip(nodes, weights, strict=True):
            s = 0.5 * (xi + 1.0)
            slope = np.array([6 * (s * s - s) / h, 1 - 4 * s + 3 * s * s, 6 * (s - s * s) / h,
                              3 * s * s - 2 * s])
            g += 0.5 * h * w * np.outer(slope, slope)
        out[2 * e:2 * e + 4, 2 * e:2 * e + 4] += g
    return out[2:, 2:]


def tip_mass_omega_1(spin_rad_s: float, tip_ratio: float, elements: int = 40) -> float:
    """The flapwise first frequency of the rotating beam with a point mass μ λL at its tip."""
    stiffness, mass, geometric = beam_matrices(elements)
    mass = mass.copy()
    mass[-2, -2] += tip_ratio  # the tip node's deflection
    spin2 = (spin_rad_s / SCALE_RAD_S) ** 2
    operator = stiffness + spin2 * (geometric + tip_ratio * _unit_tension_matrix(elements))
    return float(np.sqrt(eigh(operator, mass, eigvals_only=True)[0])) * SCALE_RAD_S


def test_the_tip_mass_reference_reduces_to_the_bare_beam_and_to_the_closed_form():
    # μ = 0 is the bare beam; a tip mass lowers ω₀ as the clamped beam with a tip mass does:
    # Rayleigh with the static tip-load shape, ω² ≈ 3EI / ((μ + 33/140) λ L⁴), for large μ.
    assert tip_mass_omega_1(0.0, 0.0) == pytest.approx(continuum_omega_1(0.0, False), rel=1e-12)
    heavy = tip_mass_omega_1(0.0, 5.0) / SCALE_RAD_S
    assert heavy ** 2 == pytest.approx(3.0 / (5.0 + 33.0 / 140.0), rel=2e-3)


def test_the_club_models_own_shaft_stiffens_like_the_rotating_beam():
    """The same oracle on the club the swing uses (interchange.club.model → club_part): its
    flapwise coordinates are the nodes' y rotations (x_B is along the spin axis)."""
    tree = _spun_club_tree()
    plant = _mujoco_plant(tree)
    n = tree.coordinate_count
    flap = [i for i, c in enumerate(tree.coordinates()) if c.name.endswith("_y")]
    errors = {}
    for ratio in SPIN_RATIOS:
        rates = np.zeros(n)
        rates[HUB] = ratio * omega_10_rad_s()
        plant.set_state(np.zeros(n), rates)
        mass = plant.mass_matrix()[np.ix_(flap, flap)]
        stiffness = effective_stiffness(plant, flap, flap, rates)
        omega = first_frequency(0.5 * (stiffness + stiffness.T), mass)
        reference = tip_mass_omega_1(ratio * omega_10_rad_s(), CLUB_TIP_RATIO)
        errors[ratio] = omega / reference - 1.0
    plant.close()
    for ratio, error in errors.items():
        assert abs(error) < CLUB_TOLERANCE, (ratio, error)
