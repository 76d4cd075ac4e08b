"""Forced vibration: the steady response to a harmonic force or to harmonic motion of the supports.

Pure functions over the matrices a network gives (K, the masses, C, and each node's spring and
damper to the support): the steady state of M ẍ + C ẋ + K x = F e^{iωt} is X = Z(ω)⁻¹ F with
the dynamic stiffness Z(ω) = K − ω²M + iωC. For one mass this is the textbook's closed form,
X = (F/k) / √((1 − r²)² + (2ζr)²), and the transmissibility
T = √(1 + (2ζr)²) / √((1 − r²)² + (2ζr)²) (r = ω/ωₙ) — of the force to the supports under a
force, of the motion under motion of the supports.

An undamped system driven at a natural frequency has no steady state: its amplitude grows
without bound. That is said (:class:`Resonance`), never written as a huge number or NaN.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import UnsolvableError

Array = NDArray[np.float64]
Complex = NDArray[np.complex128]

#: Systems up to this many masses are solved densely a frequency; larger ones by sparse LU.
DENSE_MAX = 200


class Resonance(UnsolvableError):
    """An undamped system driven at one of its natural frequencies: no steady state."""


@dataclass(frozen=True, slots=True)
class _Pattern:
    """K, M and C on one sparsity pattern (CSC), so that Z(ω) is one sum of three arrays."""

    template: Any
    k: Array
    m: Array
    c: Array


@dataclass(frozen=True, slots=True)
class Network:
    """What the steady state needs of a network: K (n×n, dense or scipy.sparse), the n
    masses, C (or ``None``), and each node's stiffness and damping to the supports (the
    springs and dampers that join it to them; they carry the supports' motion and the force
    transmitted to them)."""

    stiffness: Any
    masses: Array
    damping: Any
    ground_stiffness: Array
    ground_damping: Array

    @property
    def size(self) -> int:
        return int(self.masses.size)


def network(
    stiffness: Any,
    masses: ArrayLike,
    damping: Any = None,
    ground_stiffness: ArrayLike | None = None,
    ground_damping: ArrayLike | None = None,
) -> Network:
    """A :class:`Network` from its matrices; the ground terms default to K's (and C's) row sums."""
    m = np.asarray(masses, dtype=float)
    n = m.size

    def row_sums(matrix: Any) -> Array:
        return np.asarray(matrix.sum(axis=1), dtype=float).ravel() if matrix is not None else np.zeros(n)

    kg = np.asarray(ground_stiffness, dtype=float) if ground_stiffness is not None else row_sums(stiffness)
    cg = np.asarray(ground_damping, dtype=float) if ground_damping is not None else row_sums(damping)
    return Network(stiffness, m, damping, np.maximum(kg, 0.0), np.maximum(cg, 0.0))


def dynamic_stiffness(net: Network, omega: float) -> Any:
    """Z(ω) = K − ω²M + iωC: dense below :data:`DENSE_MAX` masses, else sparse (CSC)."""
    import scipy.sparse as sp

    n = net.size
    if n <= DENSE_MAX:
        K = net.stiffness.toarray() if sp.issparse(net.stiffness) else np.asarray(net.stiffness, dtype=float)
        Z = K.astype(complex) - (omega * omega) * np.diag(net.masses)
        if net.damping is not None:
            C = net.damping.toarray() if sp.issparse(net.damping) else np.asarray(net.damping, dtype=float)
            Z = Z + 1j * omega * C
        return Z
    pattern = _pattern(net)
    Z = pattern.template.copy()
    Z.data = pattern.k - (omega * omega) * pattern.m + (1j * omega) * pattern.c
    return Z


_PATTERNS: dict[int, tuple[Network, _Pattern]] = {}


def _pattern(net: Network) -> _Pattern:
    """K, M and C of ``net`` on their common pattern, made once a network."""
    import scipy.sparse as sp

    kept = _PATTERNS.get(id(net))
    if kept is not None and kept[0] is net:
        return kept[1]
    n = net.size
    K = sp.csc_matrix(net.stiffness, dtype=float)
    M = sp.diags(net.masses.astype(float), format="csc")
    C = sp.csc_matrix(net.damping, dtype=float) if net.damping is not None else sp.csc_matrix((n, n))
    ones = (abs(K) + M + abs(C)).tocsc()
    ones.sort_indices()
    ones.data[:] = 1.0

    rows = ones.indices
    cols = np.repeat(np.arange(n), np.diff(ones.indptr))

    def on(matrix: Any) -> Array:
        """The matrix's values at the pattern's entries, in its order (zero where it has none)."""
        return np.asarray(sp.csr_matrix(matrix)[rows, cols], dtype=float).ravel()

    pattern = _Pattern(ones.astype(complex), on(K), on(M), on(C))
    _PATTERNS.clear()  # one network at a time: a band is swept over one
    _PATTERNS[id(net)] = (net, pattern)
    return pattern


def _solve(Z: Any, rhs: Complex, omega: float) -> Complex:
    """Z⁻¹·rhs, or :class:`Resonance` when Z is singular (undamped, at a natural frequency)."""
    import scipy.linalg as la
    import scipy.sparse as sp
    import scipy.sparse.linalg as sla

    if not np.all(np.isfinite(Z.data if sp.issparse(Z) else Z)):  # ω²m past the floats: not a resonance
        raise _beyond(omega)
    try:
        if sp.issparse(Z):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # a singular Z is said below, as a resonance
                x = sla.splu(Z).solve(rhs)
        else:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                lu = la.lu_factor(Z, check_finite=False)
            pivots = np.abs(np.diag(lu[0]))
            if pivots.min() <= np.finfo(float).eps * max(pivots.max(), 1e-300) * Z.shape[0]:
                raise la.LinAlgError("singular")
            x = la.lu_solve(lu, rhs, check_finite=False)
    except (la.LinAlgError, RuntimeError, ValueError):
        raise _resonance(omega) from None
    except OverflowError:  # pragma: no cover - numpy raises none; kept for other backends
        raise _beyond(omega) from None
    if not np.all(np.isfinite(x)):  # not a resonance: numbers past the floats
        raise _beyond(omega)
    return np.asarray(x, dtype=complex)


def _beyond(omega: float) -> UnsolvableError:
    return UnsolvableError(
        f"at {omega / (2 * math.pi):.6g} Hz the response is beyond the range of floating-point numbers"
    )


def _resonance(omega: float) -> Resonance:
    return Resonance(
        f"at {omega / (2 * math.pi):.6g} Hz the undamped system is at resonance: the amplitude grows "
        "without bound (no steady state); add damping, or choose another frequency"
    )


@dataclass(frozen=True, slots=True)
class Steady:
    """The steady state at ω: each node's complex amplitude X (x = Re(X e^{iωt})), and the
    complex force on the supports (what the mounts pass on)."""

    omega: float
    displacement: Complex
    transmitted: complex


def under_force(net: Network, omega: float, force: ArrayLike) -> Steady:
    """The steady state under the harmonic forces ``force`` (a complex amplitude per node)."""
    F = np.asarray(force, dtype=complex)
    X = _solve(dynamic_stiffness(net, omega), F, omega)
    transmitted = complex(np.sum((net.ground_stiffness + 1j * omega * net.ground_damping) * X))
    return Steady(omega, X, transmitted)


def under_base_motion(net: Network, omega: float, amplitude: complex = 1.0) -> Steady:
    """The steady state when every support moves as ``amplitude``·e^{iωt} (a displacement):
    the masses' absolute motion, and the force the supports exert on the network."""
    drive = (net.ground_stiffness + 1j * omega * net.ground_damping) * amplitude
    X = _solve(dynamic_stiffness(net, omega), drive.astype(complex), omega)
    transmitted = complex(np.sum((net.ground_stiffness + 1j * omega * net.ground_damping) * (X - amplitude)))
    return Steady(omega, X, transmitted)


def one_mass(k: float, m: float, c: float, omega: float) -> tuple[float, float, float]:
    """(|X|·k/F, the phase lag of X behind F (rad, 0…π), the transmissibility T) of one mass,
    in the closed forms (r = ω/ωₙ, ζ = c/2√(km))."""
    r = omega / math.sqrt(k / m)
    zeta = c / (2.0 * math.sqrt(k * m))
    # 1 − r² = (k − mω²)/k, the difference exact: near r = 1, 1 − r·r from a rounded r
    # would lose the digits that the amplification 1/(1 − r²) magnifies.
    from fractions import Fraction

    try:
        detuning = float((Fraction(k) - Fraction(m) * Fraction(omega) ** 2) / Fraction(k))
    except OverflowError:  # (k − mω²)/k beyond the floats: far above resonance
        detuning = 1.0 - r * r
    denominator = math.hypot(detuning, 2.0 * zeta * r)
    if denominator == 0.0:
        raise _resonance(omega)
    return 1.0 / denominator, math.atan2(2.0 * zeta * r, detuning), math.hypot(1.0, 2.0 * zeta * r) / denominator


@dataclass(frozen=True, slots=True)
class Peak:
    """A resonance peak of a response's magnitude: where, how high, and the damping the
    half-power points give (ζ ≈ (ω₂ − ω₁)/2ωₚ, Q = 1/2ζ); ``None`` where a half-power
    point lies outside the band searched."""

    frequency: float  # Hz
    magnitude: float
    damping_ratio: float | None
    quality_factor: float | None


def band(low: float, high: float, points: int, spacing: str = "log") -> Array:
    """``points`` frequencies from ``low`` to ``high`` (rad/s, or any unit), log or linear."""
    if spacing == "log":
        return np.geomspace(low, high, points)
    return np.linspace(low, high, points)


def refined(grid: Array, natural: Sequence[float], ratios: Sequence[float | None], budget: int | None = None) -> Array:
    """``grid`` with points added about each natural frequency inside it, so that no
    resonance peak falls between two points: at ωₙ itself (not where an undamped system
    has no steady state), then at ωₙ(1 ± kζ) for k = ½, 1, 2, the lowest modes first, at
    most ``budget`` points in all (default: as many as the grid has)."""
    low, high = grid[0], grid[-1]
    budget = len(grid) if budget is None else budget
    inside = [(w, z) for w, z in zip(natural, ratios, strict=True) if low <= w <= high]
    # Every mode its own points, whatever the budget: at ωₙ (just below it when undamped) and
    # at ωₙ(1 ± 2ζ) on either side, so that each peak is a local maximum of the samples.
    extra: list[float] = []
    for w, z in inside:
        if z is not None and z > 0:
            width = 2 * z if z < 0.25 else 0.5
            extra += [w, w * (1 - width), w * (1 + width)]
        else:
            extra += [w * (1 - 1e-6), w * (1 - 1e-3), w * (1 + 1e-3)]
    budget += len(extra)
    for k in (1.0, 0.5):
        for w, z in inside:
            if len(extra) + 2 > budget:
                break
            zeta = z if z is not None and z > 0 else 1e-3
            extra += [w * (1 - k * zeta), w * (1 + k * zeta)]
    if not extra:
        return grid
    both = np.concatenate([grid, np.clip(np.array(extra), low, high)])
    return np.unique(both)


def peaks(omegas: Array, magnitude: Any, evaluate: Any = None) -> list[Peak]:
    """The peaks of ``magnitude`` sampled at ``omegas`` (rad/s, ascending): each interior
    local maximum, sharpened by golden-section search on ``evaluate`` (ω → |H|) when given,
    with its half-power band found by bisection on ``evaluate``."""
    mags = np.asarray(magnitude, dtype=float)
    found: list[Peak] = []
    for i in range(1, len(mags) - 1):
        if not (mags[i] > mags[i - 1] and mags[i] >= mags[i + 1]):
            continue
        j = i + 1
        while j < len(mags) and mags[j] == mags[i]:  # a plateau (two frequencies an ulp apart) ...
            j += 1
        if j < len(mags) and mags[j] > mags[i]:  # ... that rises again is no peak
            continue
        w, top = float(omegas[i]), float(mags[i])
        if evaluate is not None:
            sharp = _golden(evaluate, float(omegas[i - 1]), float(omegas[min(j, len(mags) - 1)]))
            if sharp[1] >= top:  # (a peak narrower than the search's tolerance: the sample stands)
                w, top = sharp
        half = top / math.sqrt(2.0)
        lo = _crossing(evaluate, omegas, mags, i, half, -1) if evaluate is not None else None
        hi = _crossing(evaluate, omegas, mags, i, half, +1) if evaluate is not None else None
        zeta = (hi - lo) / (2.0 * w) if lo is not None and hi is not None else None
        if zeta is not None and zeta < RESOLVED_RATIO:  # a width the floats about ω cannot measure
            zeta = None
        found.append(Peak(w / (2 * math.pi), top, zeta, 1.0 / (2.0 * zeta) if zeta else None))
    return found


#: The least ζ the half-power points measure: narrower, |H| near the peak is the difference
#: k − ω²m of two floats that agree to their last digits (a ζ of 1e-13 came out 1.03e-13,
#: 1e-16 as 4.8e-14); such a peak has no ζ or Q, as an undamped one has none.
RESOLVED_RATIO = 1e-10


def _golden(f: Any, a: float, b: float) -> tuple[float, float]:
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(80):
        if fc > fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
        if b - a <= 1e-13 * b:
            break
    w = (a + b) / 2.0
    return w, float(f(w))


def _crossing(f: Any, omegas: Array, mags: Array, i: int, level: float, way: int) -> float | None:
    """Where |H| falls to ``level`` on the ``way`` side (−1 below, +1 above) of peak ``i``."""
    j = i
    while 0 <= j + way < len(mags) and mags[j + way] > level:
        j += way
    if not 0 <= j + way < len(mags):
        return None
    a, b = float(omegas[j]), float(omegas[j + way])
    for _ in range(100):
        mid = (a + b) / 2.0
        if f(mid) > level:
            a = mid
        else:
            b = mid
        if abs(b - a) <= 1e-14 * abs(b):
            break
    return (a + b) / 2.0
