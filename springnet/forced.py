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

#: Systems up to this many masses are solved densely a frequency; larger ones as a band matrix
#: (LAPACK's banded LU, partial pivoting) when their nodes, renumbered by reverse Cuthill–McKee,
#: give a bandwidth of at most :data:`BAND_MAX`, else by sparse LU. Measured a frequency: a chain
#: of 1000 masses (bandwidth 1) 0.09 ms banded, 0.6 ms sparse; a 30 × 30 grid of masses
#: (bandwidth 30) 1.1 ms and 2.3 ms; a 60 × 60 grid (60) 17 ms and 9 ms.
DENSE_MAX = 200
BAND_MAX = 40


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
    return _dense(net, omega) if net.size <= DENSE_MAX else _sparse(net, omega)


def _dense(net: Network, omega: float) -> Complex:
    import scipy.sparse as sp

    K = net.stiffness.toarray() if sp.issparse(net.stiffness) else np.asarray(net.stiffness, dtype=float)
    Z = K.astype(complex) - (omega * omega) * np.diag(net.masses)
    if net.damping is not None:
        C = net.damping.toarray() if sp.issparse(net.damping) else np.asarray(net.damping, dtype=float)
        Z = Z + 1j * omega * C
    return np.asarray(Z, dtype=complex)


def _sparse(net: Network, omega: float) -> Any:
    pattern = _pattern(net)
    Z = pattern.template.copy()
    Z.data = pattern.k - (omega * omega) * pattern.m + (1j * omega) * pattern.c
    return Z


_PATTERNS: dict[int, tuple[Network, _Pattern]] = {}


@dataclass(frozen=True, slots=True)
class _Band:
    """K, M and C in LAPACK's band storage (with the ``kl`` rows the LU fills), the nodes
    renumbered by ``order``: Z(ω) in band form is one sum of three arrays."""

    order: Any  # the renumbering: banded row i is node order[i]
    kl: int
    ku: int
    k: Array
    m: Array
    c: Array


_BANDS: dict[int, tuple[Network, _Band | None]] = {}


def _band(net: Network) -> _Band | None:
    """``net``'s matrices as a band (made once a network), or ``None`` when its bandwidth,
    renumbered by reverse Cuthill–McKee, is above :data:`BAND_MAX`."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    kept = _BANDS.get(id(net))
    if kept is not None and kept[0] is net:
        return kept[1]
    n = net.size
    K = sp.csr_matrix(net.stiffness, dtype=float)
    C = sp.csr_matrix(net.damping, dtype=float) if net.damping is not None else sp.csr_matrix((n, n))
    order = np.asarray(reverse_cuthill_mckee((abs(K) + abs(C) + sp.eye(n)).tocsr(), symmetric_mode=True))
    place = np.empty(n, dtype=np.intp)
    place[order] = np.arange(n)  # node i is banded row place[i]

    def entries(matrix: Any) -> tuple[Any, Any, Array]:
        coo = sp.coo_matrix(matrix)
        return place[coo.row], place[coo.col], coo.data

    parts = [entries(K), entries(C)]
    lower = max([int(np.max(r - c, initial=0)) for r, c, _ in parts])
    upper = max([int(np.max(c - r, initial=0)) for r, c, _ in parts])
    band: _Band | None = None
    if max(lower, upper) <= BAND_MAX:
        rows = 2 * lower + upper + 1

        def stored(r: Any, c: Any, data: Array) -> Array:
            ab = np.zeros((rows, n))
            np.add.at(ab, (lower + upper + r - c, c), data)
            return ab

        masses = np.zeros((rows, n))
        masses[lower + upper, :] = net.masses[order]
        band = _Band(order, lower, upper, stored(*parts[0]), masses, stored(*parts[1]))
    _BANDS.clear()  # one network at a time, as for the sparse pattern
    _BANDS[id(net)] = (net, band)
    return band


def method(net: Network) -> str:
    """How the steady state of ``net`` is solved: ``"dense"`` (up to :data:`DENSE_MAX`
    masses), ``"banded"`` (a small bandwidth) or ``"sparse"``."""
    if net.size <= DENSE_MAX:
        return "dense"
    return "banded" if _band(net) is not None else "sparse"


def displacement(net: Network, omega: float, rhs: ArrayLike, how: str | None = None) -> Complex:
    """Z(ω)⁻¹·rhs, solved as :func:`method` says (or as ``how`` says: each way gives the
    same numbers to rounding); :class:`Resonance` where Z is singular."""
    b = np.asarray(rhs, dtype=complex)
    how = how or method(net)
    if how == "banded":
        band = _band(net)
        if band is None:
            raise ValueError("this network's bandwidth is too large to be solved as a band")
        return _solve_band(band, omega, b)
    if how == "dense":
        return _solve(_dense(net, omega), b, omega)
    return _solve(_sparse(net, omega), b, omega)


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


def _solve_band(band: _Band, omega: float, rhs: Complex) -> Complex:
    """Z⁻¹·rhs by LAPACK's banded LU (zgbsv), or :class:`Resonance` when Z is singular."""
    from scipy.linalg import lapack

    tridiagonal = band.kl == band.ku == 1  # a chain: zgtsv, two and a half times quicker than zgbsv
    rows = slice(1, None) if tridiagonal else slice(None)
    ab = np.empty(band.k[rows].shape, dtype=complex, order="C" if tridiagonal else "F")
    ab.real = band.k[rows] - (omega * omega) * band.m[rows]
    ab.imag = omega * band.c[rows]
    if not np.all(np.isfinite(ab)):  # ω²m past the floats: not a resonance
        raise _beyond(omega)
    if tridiagonal:
        *_, x, info = lapack.zgtsv(ab[2, :-1], ab[1], ab[0, 1:], rhs[band.order], 1, 1, 1, 1)
    else:
        _, _, x, info = lapack.zgbsv(band.kl, band.ku, ab, rhs[band.order], overwrite_ab=1, overwrite_b=1)
    if info > 0:  # a zero pivot: singular, as sparse LU says it
        raise _resonance(omega)
    if info < 0:  # pragma: no cover - the arguments are made above
        raise ValueError(f"zgbsv: argument {-info} is wrong")
    if not np.all(np.isfinite(x)):
        raise _beyond(omega)
    out = np.empty(len(x), dtype=complex)
    out[band.order] = x
    return out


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


def under_force(net: Network, omega: float, force: ArrayLike, how: str | None = None) -> Steady:
    """The steady state under the harmonic forces ``force`` (a complex amplitude per node);
    ``how``: as :func:`displacement` solves it."""
    X = displacement(net, omega, force, how)
    transmitted = complex(np.sum((net.ground_stiffness + 1j * omega * net.ground_damping) * X))
    return Steady(omega, X, transmitted)


def under_base_motion(net: Network, omega: float, amplitude: complex = 1.0, how: str | None = None) -> Steady:
    """The steady state when every support moves as ``amplitude``·e^{iωt} (a displacement):
    the masses' absolute motion, and the force the supports exert on the network."""
    drive = (net.ground_stiffness + 1j * omega * net.ground_damping) * amplitude
    X = displacement(net, omega, drive, how)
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


def poles(net: Network) -> Complex:
    """The poles of the steady response in the ω plane, where Z(ω) = K − ω²M + iωC is
    singular: ω = −iλ for each finite eigenvalue λ of the free motion M ẍ + C ẋ + K x = 0
    (in the state space, 2n of them). A mode of natural frequency ωₙ and damping ratio ζ
    gives ±ωₙ√(1 − ζ²) + iζωₙ: its peak is as wide as the pole is far from the real axis."""
    import scipy.linalg as la

    n = net.size
    K, C = _dense_real(net)
    eye, zero = np.eye(n), np.zeros((n, n))
    A = np.block([[zero, eye], [-K, -C]])
    B = np.block([[eye, zero], [zero, np.diag(net.masses)]])
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        lam = la.eigvals(A, B, check_finite=False)
    lam = lam[np.isfinite(lam)]
    return np.asarray(-1j * lam, dtype=complex)


def zeros(
    net: Network, drive: ArrayLike, output: ArrayLike, drive_rate: ArrayLike = 0.0, output_rate: ArrayLike = 0.0
) -> Complex:
    """The zeros of the response c(ω)ᵀ Z(ω)⁻¹ b(ω) in the ω plane, b = ``drive`` + iω
    ``drive_rate`` and c = ``output`` + iω ``output_rate`` (vectors over the nodes): where
    the bordered matrix [[Z(ω), b(ω)], [c(ω)ᵀ, 0]] is singular, the finite eigenvalues of
    its quadratic pencil. Near one close to the real axis the curve dips (an antiresonance)."""
    import scipy.linalg as la

    n = net.size
    K, C = _dense_real(net)
    vector = [np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in (drive, drive_rate, output, output_rate)]
    P0 = np.zeros((n + 1, n + 1), dtype=complex)
    P1 = np.zeros((n + 1, n + 1), dtype=complex)
    P0[:n, :n], P0[:n, n], P0[n, :n] = K, vector[0], vector[2]
    P1[:n, :n], P1[:n, n], P1[n, :n] = 1j * C, 1j * vector[1], 1j * vector[3]
    P2 = np.zeros((n + 1, n + 1))
    P2[:n, :n] = -np.diag(net.masses)
    eye, zero = np.eye(n + 1), np.zeros((n + 1, n + 1))
    A = np.block([[zero, eye], [-P0, -P1]])
    B = np.block([[eye, zero], [zero, P2]])
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore")
        try:
            found = la.eigvals(A, B, check_finite=False)
        except (la.LinAlgError, ValueError):  # pragma: no cover - QZ does not fail on finite input
            return np.zeros(0, dtype=complex)
    return np.asarray(found[np.isfinite(found)], dtype=complex)


def _dense_real(net: Network) -> tuple[Array, Array]:
    """K and C (zeros when undamped) as dense arrays."""
    import scipy.sparse as sp

    n = net.size
    K = net.stiffness.toarray() if sp.issparse(net.stiffness) else np.asarray(net.stiffness, dtype=float)
    if net.damping is None:
        return K, np.zeros((n, n))
    C = net.damping.toarray() if sp.issparse(net.damping) else np.asarray(net.damping, dtype=float)
    return K, C


#: A search for peaks samples |H| no further apart than this share of the distance to the
#: nearest pole or zero of the curve (or to ω = 0): the curve cannot turn twice within such a
#: step. Checked on random damped networks against a dense sampling (tests/frf_oracle.py): a
#: quarter finds every local maximum.
RESOLUTION = 0.25


def resolved(low: float, high: float, singular: ArrayLike, resolution: float = RESOLUTION) -> Array:
    """Frequencies from ``low`` to ``high`` (rad/s) where each step is at most ``resolution``
    times the distance to the nearest of the ``singular`` points (complex ω: the curve's
    poles and zeros) and to 0. About each x + iy: x ± y·u for u = 0, ±r, ±2r … ±1, then
    growing by 1 + r a step out to ±x (beyond, nearer 0 or past 2x, the steps by 1 + r/2
    from ``low`` are short enough); one closer to the axis than 10⁻⁹x (undamped) is sampled
    from there, not at x itself. And 10⁻⁹ inside each end, so that a peak between an end and
    the next sample is seen rising from it."""
    r = resolution
    points = [np.geomspace(low, high, max(2, math.ceil(math.log(high / low) / math.log1p(r / 2)) + 1))]
    points.append(np.array([low * (1 + 1e-9), high * (1 - 1e-9)]))
    near = np.arange(0.0, 1.0 + r / 2, r)
    for p in np.asarray(singular, dtype=complex):
        x, y = float(p.real), abs(float(p.imag))
        if not (x > 0 and math.isfinite(x) and math.isfinite(y)) or x < low / 2 or x > 2 * high:
            continue  # on the imaginary axis (overdamped), or far outside: 0's steps sample it
        floor = 1e-9 * x
        u = near if y >= floor else near[1:]
        y = max(y, floor)
        far: Any = np.geomspace(1.0, x / y, max(2, math.ceil(math.log(x / y) / math.log1p(r)) + 1)) if x > y else []
        u = np.concatenate([u, far])
        points += [x - y * u, x + y * u]
    grid = np.concatenate(points)
    return np.unique(grid[(grid >= low) & (grid <= high)])


def sweep(net: Network, omegas: ArrayLike, force: ArrayLike | None = None) -> tuple[Complex, Complex, Any]:
    """(X at each of ``omegas``, a row each; the force on the supports at each; which were
    solved) under the harmonic forces ``force``, or under a unit motion of the supports when
    ``force`` is ``None``: what :func:`under_force` and :func:`under_base_motion` give a
    frequency, many frequencies in one solve when the system is small. A frequency with no
    steady state (or one past the floats) is left unsolved (zeros)."""
    w = np.asarray(omegas, dtype=float)
    n, m = net.size, len(w)
    drive = (net.ground_stiffness[None, :] + 1j * w[:, None] * net.ground_damping[None, :]).astype(complex)
    rhs = drive if force is None else np.broadcast_to(np.asarray(force, dtype=complex), (m, n))
    X = np.zeros((m, n), dtype=complex)
    ok = np.zeros(m, dtype=bool)
    if n <= DENSE_MAX:
        K, C = _dense_real(net)
        chunk = max(1, (1 << 20) // (n * n))
        for s in range(0, m, chunk):
            part = w[s : s + chunk, None, None]
            Z = K[None] - part**2 * np.diag(net.masses)[None] + 1j * part * C[None]
            try:
                with np.errstate(all="ignore"):
                    x = np.linalg.solve(Z, rhs[s : s + chunk, :, None])[:, :, 0]
            except np.linalg.LinAlgError:  # one of them singular: each alone, below
                continue
            good = np.all(np.isfinite(x), axis=1) & np.all(np.isfinite(Z.reshape(len(x), -1)), axis=1)
            X[s : s + chunk][good] = x[good]
            ok[s : s + chunk] = good
    for i in np.flatnonzero(~ok):
        try:
            X[i] = displacement(net, float(w[i]), rhs[i])
            ok[i] = True
        except UnsolvableError:  # a resonance, or past the floats
            pass
    transmitted = np.sum(drive * X, axis=1)
    if force is None:  # the springs and dampers to the supports stretch by X − 1
        transmitted = transmitted - np.sum(drive, axis=1)
    return X, np.where(ok, transmitted, 0), ok


def peaks(omegas: Array, magnitude: Any, evaluate: Any = None, rounding: Any = None) -> list[Peak]:
    """The peaks of ``magnitude`` sampled at ``omegas`` (rad/s, ascending): each interior
    local maximum, sharpened by golden-section search on ``evaluate`` (ω → |H|) when given,
    with its half-power band found by bisection on ``evaluate`` (``None`` where the curve
    rises to another peak, or leaves the band, before it falls to half the power). A top
    no higher than ``rounding`` (ω → the rounding of |H| there), when given, is no peak."""
    mags = np.asarray(magnitude, dtype=float)
    found: list[Peak] = []
    # A run of equal samples is one: a top when the samples either side of it are lower.
    first = np.flatnonzero(np.concatenate([[True], mags[1:] != mags[:-1]]))
    runs = mags[first]
    tops = np.flatnonzero((runs[1:-1] > runs[:-2]) & (runs[1:-1] > runs[2:])) + 1
    for k in tops.tolist():
        i, after = int(first[k]), int(first[k + 1])
        w, top = float(omegas[i]), float(mags[i])
        if evaluate is not None:
            sharp, height = _golden(evaluate, float(omegas[i - 1]), float(omegas[after]))
            if height >= top:
                w, top = sharp, height
            w, top = _best_float(evaluate, w, top)
        if rounding is not None and top <= rounding(w):  # a wobble of the last digits, far down a tail
            continue
        if evaluate is None:
            found.append(Peak(w / (2 * math.pi), top, None, None))
            continue
        half = top / math.sqrt(2.0)
        lo = _crossing(evaluate, omegas, mags, i, half, -1)
        hi = _crossing(evaluate, omegas, mags, i, half, +1)
        zeta = (hi - lo) / (2.0 * w) if lo is not None and hi is not None else None
        if zeta is not None and zeta < RESOLVED_RATIO:  # a width the floats about ω cannot measure
            zeta = None
        found.append(Peak(w / (2 * math.pi), top, zeta, 1.0 / (2.0 * zeta) if zeta else None))
    return found


#: The least ζ the half-power points measure: narrower, |H| near the peak is the difference
#: k − ω²m of two floats that agree to their last digits (a ζ of 1e-13 came out 1.03e-13,
#: 1e-16 as 4.8e-14); such a peak has no ζ or Q, as an undamped one has none.
RESOLVED_RATIO = 1e-10


def _best_float(f: Any, w: float, top: float) -> tuple[float, float]:
    """The highest |H| among the floats within 16 ulps of ``w``: a peak narrower than the
    search's tolerance (ζ near 1e-13 and below) is as high as the float nearest its top.
    A wider peak (|H| at 1e-12 of ω away still within 0.1% of the top) is left as found."""
    if float(f(w * (1 + 1e-12))) > 0.999 * top:
        return w, top
    for way in (-math.inf, math.inf):
        x = w
        for _ in range(16):
            x = math.nextafter(x, way)
            height = float(f(x))
            if height > top:
                w, top = x, height
    return w, top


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
        if mags[j + way] > mags[j]:  # rising again: another peak before the half power
            return None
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
