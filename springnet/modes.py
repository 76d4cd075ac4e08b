"""Natural frequencies, mode shapes, damping and free response of a system of several masses.

The caller gives ``K``, the n×n stiffness matrix between the mass nodes (symmetric, positive
semi-definite, a numpy array or a scipy.sparse matrix), the n lumped ``masses`` and, if there are
dampers, ``C`` (n×n, N·s/m). Everything here is pure: numpy and scipy, no I/O.

Conventions
-----------
* Modes solve K φ = ω² M φ, M = diag(masses), in ascending ω, numbered from 1.
* Rigid-body modes (a part with no spring path to a support) have ω exactly 0.0.
* ``participation`` Γ = φᵀMr / φᵀMφ with r = ones; it scales as 1/φ, so Γ·φ and the effective mass
  Γ²·φᵀMφ do not depend on how φ is normalised. Over all modes the effective masses sum to the total mass.
* Damping ratios are those of the damped system's eigenvalues λ = −ζω ± iω√(1−ζ²); ``damped_omega``
  is 0.0 for a critically damped or overdamped mode, ``None`` (with ζ) for a rigid-body mode.

Numerics
--------
* K, masses, C and time are rescaled by powers of two (exactly) so that the eigenproblem is of order 1.
* When K is a grounded Laplacian (off-diagonals ≤ 0, row sums ≥ 0: springs between nodes and to
  supports), which every spring network is, the free parts are found from K's graph and their rigid
  modes are exact, and the frequencies are computed to high *relative* accuracy even when stiff and
  soft springs make K very ill-conditioned: dense by a GTH elimination (diagonals formed as sums,
  never differences) and a one-sided Jacobi SVD (LAPACK ``gejsv``), sparse by Lanczos on the
  pseudo-inverse followed by a Rayleigh quotient summed spring by spring. The data limit that
  accuracy: K's diagonal is a rounded sum, so the springs to the supports are known from it only to
  about eps·Kᵢᵢ. Pass ``ground`` (the stiffness from each node to the supports, i.e. K's row sums)
  to give them exactly. A K that is not a grounded Laplacian gets plain ``eigh``/shift-invert, whose
  error is about eps·λ_max in each eigenvalue.
* Errors: a malformed call (shapes, unknown options) raises ``ValueError``; numbers that have no
  finite answer, a K that is not positive semi-definite, or a solver that fails raise
  :class:`~springnet.errors.UnsolvableError`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import lapack
from scipy.sparse import csgraph

from .errors import UnsolvableError

__all__ = ["Mode", "Modes", "free_response", "natural_modes", "rayleigh_coefficients"]

Array = NDArray[np.float64]
Matrix = Any  # a numpy array or a scipy.sparse matrix/array

_EPS = float(np.finfo(np.float64).eps)
#: Frequencies within this relative distance are one repeated frequency.
_REPEATED = 1e-8
#: Below λ_min/λ_max = this, plain ``eigh`` (error ≈ eps·λ_max) loses more than ~1e-10 of the lowest
#: frequencies: a grounded Laplacian is then solved by GTH + Jacobi instead.
_ILL = 1e-6
#: Modes computed by default when the system is too big to compute them all.
SPARSE_DEFAULT_COUNT = 10
# The dense/sparse switch, measured on the project's 2-core machine (busy: best of 3) for the lowest 10
# modes of a chain and of a square grid of equal masses (natural_modes, method forced), in seconds:
#   n                 100     200     400     600     900    1600
#   chain  dense    0.022   0.052   0.034   0.071   6.3*   24*
#   chain  sparse   0.003   0.003   0.003   0.012   0.13   0.13
#   grid   dense    0.016   0.019   0.042   0.095   0.23    1.5
#   grid   sparse   0.004   0.008   0.012   0.015   0.024   0.049
# (* a long chain is ill-conditioned, λ_min/λ_max < 1e-6: dense then runs GTH + Jacobi, 10x eigh.)
# Lanczos wins from n = 100 on, so dense is kept for small systems, where it gives every mode for the
# same milliseconds, and for a count near n, where Lanczos would need a subspace as big as the system.
_DENSE_MAX = 100
#: count=None computes every mode (dense eigh: 1.5 s at n = 1000) up to this size, else the lowest 10.
_DENSE_ALL = 1000
#: GTH + Jacobi costs ~10x eigh (0.5 s at n = 400, 24 s at 1600); above, the ill-conditioned lowest
#: modes of a dense solve are recomputed by the sparse path instead.
_JACOBI_MAX = 400
#: Non-proportional damping needs the 2n-state eigenproblem (dense eig: 2.1 s at n = 400, 7.8 s at 600).
STATE_SPACE_MAX = 400
#: free_response superposes every mode, computed densely (eigh: 7 s at n = 2000).
FREE_RESPONSE_MAX = 2000
#: Above this condition number of the state-space eigenvectors, free_response uses expm instead.
_COND_MAX = 1e6


@dataclass(frozen=True, slots=True)
class Mode:
    """One natural mode: its undamped frequency, its shape and, when damping is given, its damping."""

    index: int  #: 1-based, ascending frequency
    omega: float  #: undamped natural angular frequency, rad/s; exactly 0.0 for a rigid-body mode
    shape: tuple[float, ...]  #: one value per node, in the order of Modes.nodes, normalised as asked
    participation: float  #: Γ = φᵀMr / φᵀMφ, r = ones (scales as 1/φ)
    effective_mass: float  #: (φᵀMr)² / φᵀMφ, independent of the normalisation
    effective_mass_share: float  #: effective_mass / total mass
    rigid: bool  #: a rigid-body mode (a part of the network with no path to a support)
    repeated: bool  #: its frequency equals another mode's: the shape is one M-orthonormal choice
    damping_ratio: float | None = None  #: ζ; None without damping and for rigid-body modes
    damped_omega: float | None = None  #: ω_d = ω_n√(1−ζ²); 0.0 when critically damped or overdamped
    natural_omega: float | None = None  #: ω_n = |λ| of the damped mode (== omega when proportional)

    @property
    def frequency(self) -> float:
        """Undamped natural frequency, Hz."""
        return self.omega / (2.0 * math.pi)


@dataclass(frozen=True, slots=True)
class Modes:
    """The natural modes of a system, lowest first."""

    nodes: tuple[str, ...]
    modes: tuple[Mode, ...]
    #: which method gave the damping figures: "none"; "proportional", "rayleigh", "modal" or several
    #: of them joined by "+" (classical modes); "non-proportional" (complex modes, state space);
    #: "projected" (non-proportional C on a partial sparse solve: ζ from φᵀCφ, coupling ignored).
    damping: str
    total_mass: float
    complete: bool  #: every mode was computed (else only the lowest ones)

    @property
    def omegas(self) -> tuple[float, ...]:
        """The modes' undamped angular frequencies, rad/s."""
        return tuple(m.omega for m in self.modes)


# --------------------------------------------------------------------------------------------------
# Input


@dataclass(slots=True)
class _Problem:
    """The system in exactly rescaled units: K·2^-eK, m·2^-em, time t = T·τ, C·T·2^-em."""

    n: int
    masses: Array  # as given (kg)
    sq: Array  # √(scaled masses)
    K: Any  # scaled stiffness, ndarray or csr; diagonal rebuilt from the row sums when Laplacian
    ground: Array | None  # scaled row sums ≥ 0 when K is a grounded Laplacian, else None
    C: Any  # scaled damping, ndarray or csr, or None
    half: int  # T = 2**half
    free: list[NDArray[np.intp]]  # nodes of each free part (exact rigid-body modes), Laplacian only

    @property
    def T(self) -> float:
        return math.ldexp(1.0, self.half)

    def rigid_vectors(self) -> Array:
        """The exact rigid-body modes of the free parts, orthonormal in y = √m·x (n × parts)."""
        R = np.zeros((self.n, len(self.free)))
        for c, idx in enumerate(self.free):
            R[idx, c] = self.sq[idx] / np.linalg.norm(self.sq[idx])
        return R


def _matrix(name: str, X: Matrix, n: int) -> Any:
    """X as a float ndarray or csr matrix, n×n, finite."""
    if sp.issparse(X):
        M = sp.csr_matrix(X, dtype=np.float64)
        M.sum_duplicates()
        data = M.data
    else:
        try:
            M = np.array(X, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name} must be a matrix of numbers") from exc
        data = M
    if M.shape != (n, n):
        raise ValueError(f"{name} must be {n}×{n} (one row per mass), not {'×'.join(map(str, M.shape))}")
    if not np.all(np.isfinite(data)):
        raise UnsolvableError(f"{name} has an entry that is not a finite number")
    return M


def _max_abs(M: Any) -> float:
    data = M.data if sp.issparse(M) else M
    return float(np.max(np.abs(data))) if data.size else 0.0


def _check_symmetric(name: str, M: Any) -> Any:
    big = _max_abs(M)
    diff = _max_abs(M - M.T)
    if diff > 1e-10 * big:
        raise ValueError(f"{name} must be symmetric (|{name} − {name}ᵀ| = {diff:.3g} against {big:.3g})")
    return (M + M.T) * 0.5 if diff else M


def _exponent(x: float) -> int:
    return math.frexp(x)[1] if x > 0 else 0


def _ldexp(M: Any, e: int) -> Any:
    """M·2**e, exactly (unless it leaves the normal floats), for an ndarray or a sparse matrix."""
    if sp.issparse(M):
        out = M.copy()
        out.data = np.ldexp(out.data, e)
        return out
    return np.ldexp(M, e)


def _prepare(K: Matrix, masses: ArrayLike, C: Matrix | None, ground: ArrayLike | None) -> _Problem:
    try:
        m = np.array(masses, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError("masses must be a 1-D array of numbers") from exc
    if m.ndim != 1 or m.size == 0:
        raise ValueError("masses must be a non-empty 1-D array")
    if not np.all(np.isfinite(m)) or not np.all(m > 0):
        raise UnsolvableError("every mass must be a positive finite number")
    n = m.size
    Km = _check_symmetric("K", _matrix("K", K, n))
    Cm = None if C is None else _check_symmetric("C", _matrix("C", C, n))
    g = None
    if ground is not None:
        g = np.array(ground, dtype=np.float64)
        if g.shape != (n,):
            raise ValueError(f"ground must have one value per mass ({n})")
        if not np.all(np.isfinite(g)) or np.any(g < 0):
            raise ValueError("ground must be finite and ≥ 0")

    eK = _exponent(max(_max_abs(Km), float(np.max(g)) if g is not None else 0.0))
    em = _exponent(float(np.max(m)))
    if (em - eK) % 2:
        eK += 1
    half = (em - eK) // 2
    Ks = _ldexp(Km, -eK)
    ms = np.ldexp(m, -em)
    sq = np.sqrt(ms)
    Cs = None if Cm is None else _ldexp(Cm, half - em)
    gs = None if g is None else np.ldexp(g, -eK)
    if not np.all(sq > 0) or (Cs is not None and not np.all(np.isfinite(Cs.data if sp.issparse(Cs) else Cs))):
        raise UnsolvableError("the masses, stiffnesses and dampers span more than floating-point numbers can hold")
    p = _Problem(n=n, masses=m, sq=sq, K=Ks, ground=None, C=Cs, half=half, free=[])
    _laplacian(p, gs)
    return p


def _laplacian(p: _Problem, ground: Array | None) -> None:
    """If K is a grounded Laplacian, rebuild its diagonal from its row sums and find its free parts."""
    K = p.K
    diag = K.diagonal().copy()
    if sp.issparse(K):
        off = (K - sp.diags(diag)).tocoo()
        rows, cols, values = off.row, off.col, off.data
    else:
        off = K.copy()
        np.fill_diagonal(off, 0.0)
        rows, cols = np.nonzero(off)
        values = off[rows, cols]
    # A positive coupling within roundoff of zero (left by a static condensation, say) is taken as zero.
    noise = 64.0 * _EPS * np.sqrt(np.abs(diag[rows] * diag[cols]))
    positive = bool(np.any(values > noise))
    keep = values < 0
    off = sp.csr_matrix((values[keep], (rows[keep], cols[keep])), shape=K.shape)
    offsum = -np.asarray(off.sum(axis=1)).ravel()
    nnz = np.diff(off.indptr)
    if positive:
        if ground is not None:
            raise ValueError("ground is for a K of springs (off-diagonal entries ≤ 0)")
        return
    if ground is None:
        g = diag - offsum  # the same-signed off-diagonals are summed first: one rounding in the difference
        tol = 8.0 * _EPS * (nnz + 1) * np.abs(diag)
        if np.any(g < -tol):
            return  # not diagonally dominant: a general positive semi-definite K
        g[np.abs(g) <= tol] = 0.0
    else:
        g = ground
        if np.any(np.abs(diag - (g + offsum)) > 1e-8 * np.maximum(np.abs(diag), offsum + g)):
            raise ValueError("ground does not match K: each diagonal entry must be ground + the springs to other nodes")
    newdiag = g + offsum
    rebuilt = (off + sp.diags(newdiag)).tocsr()
    p.K = rebuilt if sp.issparse(K) else rebuilt.toarray()
    p.ground = g
    parts, labels = csgraph.connected_components(off, directed=False)
    grounded = np.bincount(labels, weights=(g > 0).astype(float), minlength=parts)
    order = np.argsort(labels, kind="stable")
    starts = np.searchsorted(labels[order], np.arange(parts + 1))
    p.free = [order[starts[c] : starts[c + 1]] for c in range(parts) if grounded[c] == 0]


def _dense_A(p: _Problem) -> Array:
    K = p.K.toarray() if sp.issparse(p.K) else p.K
    d = 1.0 / p.sq
    return np.asarray(d[:, None] * K * d[None, :])


def _sparse_A(p: _Problem) -> sp.csr_matrix:
    D = sp.diags(1.0 / p.sq)
    return sp.csr_matrix(D @ sp.csr_matrix(p.K) @ D)


def _dense_B(p: _Problem) -> Array | None:
    if p.C is None:
        return None
    C = p.C.toarray() if sp.issparse(p.C) else p.C
    d = 1.0 / p.sq
    return np.asarray(d[:, None] * C * d[None, :])


def _sparse_B(p: _Problem) -> sp.csr_matrix | None:
    if p.C is None:
        return None
    D = sp.diags(1.0 / p.sq)
    return sp.csr_matrix(D @ sp.csr_matrix(p.C) @ D)


# --------------------------------------------------------------------------------------------------
# Undamped eigenproblem: λ = ω² (scaled) ascending and orthonormal y-shapes (y = √m·x)


def _gth(p: _Problem) -> Array:
    """X (n × rank) with K = X Xᵀ, by GTH elimination of the grounded Laplacian K.

    Each pivot and row sum is formed from same-signed terms (Grassmann–Taksar–Heyman), so X is
    accurate entry by entry whatever the stiffness ratios. Largest pivot first; stops at the zero
    pivots of the free parts.
    """
    assert p.ground is not None
    K = p.K.toarray() if sp.issparse(p.K) else p.K
    n = p.n
    W = np.array(K, dtype=np.float64)
    np.fill_diagonal(W, 0.0)
    rowsum = p.ground.copy()
    diag = rowsum - W.sum(axis=1)
    perm = np.arange(n)
    d = np.zeros(n)
    rank = n
    for k in range(n):
        q = k + int(np.argmax(diag[k:]))
        pivot = diag[q]
        if not pivot > 0:
            rank = k
            break
        if q != k:
            W[[k, q]] = W[[q, k]]
            W[:, [k, q]] = W[:, [q, k]]
            for v in (rowsum, diag, perm):
                v[[k, q]] = v[[q, k]]
        d[k] = pivot
        col = W[k + 1 :, k].copy()
        ell = col / pivot
        W[k + 1 :, k] = ell
        T = W[k + 1 :, k + 1 :]
        T -= np.multiply.outer(col, ell)
        np.einsum("ii->i", T)[:] = 0.0
        rowsum[k + 1 :] -= col * (rowsum[k] / pivot)
        diag[k + 1 :] = rowsum[k + 1 :] - T.sum(axis=1)
    L = np.tril(W[:, :rank], -1)
    L[np.arange(rank), np.arange(rank)] = 1.0
    X = np.empty_like(L)
    X[perm] = L * np.sqrt(d[:rank])
    return X


def _jacobi(p: _Problem) -> tuple[Array, Array] | None:
    """Every eigenpair of a grounded Laplacian to high relative accuracy (GTH + Jacobi SVD), or None."""
    X = _gth(p)
    rank = X.shape[1]
    R = p.rigid_vectors()
    if rank + R.shape[1] != p.n:
        return None
    lam = np.zeros(p.n)
    V = np.zeros((p.n, p.n))
    V[:, : R.shape[1]] = R
    if rank:
        Y = X / p.sq[:, None]
        with np.errstate(all="ignore"):
            sva, U, _, work, _, info = lapack.dgejsv(Y, joba=3, jobu=0, jobv=3, jobr=1)
        if info != 0 or not (np.all(np.isfinite(sva)) and np.all(np.isfinite(U))):
            return None
        sigma = sva * (work[1] / work[0])
        order = np.argsort(sigma)
        lam[R.shape[1] :] = sigma[order] ** 2
        V[:, R.shape[1] :] = U[:, order]
    return lam, V


def _dense_modes(p: _Problem, k: int, rigid: int) -> tuple[Array, Array, float]:
    """The lowest k eigenpairs by dense eigh (GTH + Jacobi when ill-conditioned)."""
    n = p.n
    A = _dense_A(p)
    try:
        if k >= n:
            lam, V = la.eigh(A)
            top = float(lam[-1])
        else:
            lam, V = la.eigh(A, subset_by_index=[0, k - 1])
            top = float(np.max(np.abs(A).sum(axis=1)))  # ≥ λ_max
    except (la.LinAlgError, ValueError) as exc:
        raise UnsolvableError(f"the eigenvalue solver failed: {exc}") from None
    r = len(p.free)
    first = max(r, rigid)
    if p.ground is not None and first < k and lam[first] < _ILL * top and n > 1:
        if n <= _JACOBI_MAX:
            accurate = _jacobi(p)
            if accurate is not None:
                return accurate[0][:k], accurate[1][:, :k], top
        else:
            low = min(int(np.count_nonzero(lam < _ILL * top)) + 1, k)
            if low <= n - 2:
                # The ill-conditioned lowest modes again, by Lanczos and spring-by-spring Rayleigh quotients.
                lam[:low], V[:, :low], _ = _sparse_modes(p, low, rigid)
                E = V[:, low:]
                E -= V[:, :low] @ (V[:, :low].T @ E)
                E /= np.linalg.norm(E, axis=0)
                return lam, V, top
    if r and r <= k:
        # The free parts' rigid-body modes are known exactly: put them in and keep the rest orthogonal.
        R = p.rigid_vectors()
        lam[:r] = 0.0
        V[:, :r] = R
        E = V[:, r:]
        E -= R @ (R.T @ E)
        E /= np.linalg.norm(E, axis=0)
    return lam, V, top


def _edge_ritz(p: _Problem, V: Array) -> tuple[Array, Array]:
    """Rayleigh–Ritz of K in the span of V's orthonormal columns, to high relative accuracy.

    The energies xᵢᵀKxⱼ (x = y/√m) are summed spring by spring, so each is accurate to a few ulps of
    √(EᵢEⱼ); the small graded matrix they form is then solved by pivoted Cholesky and Jacobi SVD.
    """
    assert p.ground is not None
    upper = sp.triu(sp.csr_matrix(p.K), k=1).tocoo()
    X = V / p.sq[:, None]
    D = X[upper.row] - X[upper.col]
    H = D.T @ ((-upper.data)[:, None] * D) + X.T @ (p.ground[:, None] * X)
    H = (H + H.T) * 0.5
    k = H.shape[0]
    c, piv, rank, info = lapack.dpstrf(H, lower=1, tol=1e-300)
    if info >= 0 and rank == k:
        L = np.zeros((k, k))
        L[piv - 1] = np.tril(c)
        with np.errstate(all="ignore"):
            sva, U, _, work, _, info = lapack.dgejsv(L, joba=3, jobu=0, jobv=3, jobr=1)
        if info == 0 and np.all(np.isfinite(sva)) and np.all(np.isfinite(U)):
            lam = (sva * (work[1] / work[0])) ** 2
            order = np.argsort(lam)
            return lam[order], V @ U[:, order]
    lam = np.diagonal(H) / np.sum(V * V, axis=0)  # each vector's own Rayleigh quotient
    order = np.argsort(lam)
    return lam[order], V[:, order]


def _splu(A: sp.csc_matrix) -> Any:
    try:
        lu = sla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0, options={"SymmetricMode": True})
    except RuntimeError:
        return None
    return lu


def _sparse_modes(p: _Problem, k: int, rigid: int) -> tuple[Array, Array, float]:
    """The lowest k eigenpairs by Lanczos (ARPACK) on A's (pseudo-)inverse, k < n − rigid parts."""
    n = p.n
    A = _sparse_A(p)
    top = float(np.max(np.abs(A).sum(axis=1)))  # ≥ λ_max
    R = p.rigid_vectors() if p.free else np.zeros((n, 0))
    r = R.shape[1]
    v0 = np.random.default_rng(0x5EED).standard_normal(n)
    shift = 0.0
    if p.ground is not None:
        # Pseudo-inverse: ground one node of each free part, solve, project out the rigid modes.
        Ag = A.tolil() if r else A
        diagonal = A.diagonal()
        for idx in p.free:
            i = int(idx[int(np.argmax(diagonal[idx]))])
            Ag[i, i] = diagonal[i] + (diagonal[i] if diagonal[i] > 0 else 1.0)
        lu = _splu(sp.csc_matrix(Ag))
        labels = np.full(n, -1)
        for c, idx in enumerate(p.free):
            labels[idx] = c
        inside = labels >= 0
        weight = p.sq[inside] ** 2
        mass = np.bincount(labels[inside], weights=weight, minlength=r)

        def project(b: Array) -> Array:
            if not r:
                return b
            c = np.bincount(labels[inside], weights=p.sq[inside] * b[inside], minlength=r) / mass
            out = b.copy()
            out[inside] -= p.sq[inside] * c[labels[inside]]
            return out

        wanted = k - r
    else:
        if rigid:
            shift = 1e-10 * float(np.max(A.diagonal()))
        lu = _splu(sp.csc_matrix(A + shift * sp.identity(n)))
        if lu is None and not shift:
            shift = 1e-10 * float(np.max(A.diagonal()))
            lu = _splu(sp.csc_matrix(A + shift * sp.identity(n)))

        def project(b: Array) -> Array:
            return b

        wanted = k
    if lu is None:
        raise UnsolvableError("the stiffness matrix is singular: a part is free that is not counted as rigid")
    if wanted <= 0:
        return np.zeros(k), R[:, :k], top
    op = sla.LinearOperator((n, n), matvec=lambda b: project(lu.solve(project(np.ravel(b)))), dtype=np.float64)
    ncv = min(n - 1, max(2 * wanted + 1, 24))
    for attempt in range(2):
        try:
            nu, V = sla.eigsh(op, k=wanted, which="LA", v0=project(v0), ncv=ncv, tol=1e-12, maxiter=50 * n)
            break
        except (sla.ArpackNoConvergence, sla.ArpackError) as exc:
            if attempt:
                raise UnsolvableError(f"the sparse eigenvalue solver did not converge: {exc}") from None
            ncv = min(n - 1, 2 * ncv)
    if not np.all(np.isfinite(nu)) or np.any(nu <= 0):
        raise UnsolvableError("the sparse eigenvalue solver gave no finite frequency")
    if p.ground is not None:
        lam, V = _edge_ritz(p, V)
    else:
        lam = 1.0 / nu - shift
        order = np.argsort(lam)
        lam, V = lam[order], V[:, order]
    return np.concatenate([np.zeros(r), lam]), np.hstack([R, V]), top


def _solve(p: _Problem, count: int, rigid: int, dense: bool) -> tuple[Array, Array, int]:
    """λ (ascending, ≥ 0, rigid ones exactly 0), y-shapes and the number of rigid-body modes."""
    n = p.n
    r = max(rigid, len(p.free))
    k = min(count + 1, n)  # one more, to tell whether the last one is repeated
    if not dense and k <= n - 2:
        lam, V, top = _sparse_modes(p, k, rigid)
    else:
        lam, V, top = _dense_modes(p, k, rigid)
    if not (np.all(np.isfinite(lam)) and np.all(np.isfinite(V))):
        raise UnsolvableError("the eigenvalue solver gave a number that is not finite")
    if np.any(lam < -1e-9 * top):
        worst = float(np.min(lam))
        raise UnsolvableError(f"the stiffness matrix is not positive semi-definite (an eigenvalue {worst:.3g} < 0)")
    lam = np.maximum(lam, 0.0)
    lam[: min(r, lam.size)] = 0.0
    return lam, V, r


def _clusters(omega: Array) -> list[list[int]]:
    """Runs of equal frequencies (within _REPEATED relative)."""
    groups: list[list[int]] = []
    for i, w in enumerate(omega):
        if groups and w - omega[groups[-1][-1]] <= _REPEATED * w:
            groups[-1].append(i)
        else:
            groups.append([i])
    return groups


def _rotate(V: Array, groups: list[list[int]], B: Any) -> None:
    """Within each repeated frequency, turn the basis so that it also diagonalises B (in place)."""
    for g in groups:
        if len(g) > 1:
            Vg = V[:, g]
            G = Vg.T @ (B @ Vg)
            _, Q = la.eigh((G + G.T) * 0.5)
            V[:, g] = Vg @ Q


def _classical(V: Array, B: Any) -> tuple[Array, bool]:
    """φᵀBφ of each mode, and whether B maps each mode onto itself (classical damping for these modes)."""
    BV = np.asarray(B @ V)
    c = np.einsum("ij,ij->j", V, BV)
    residual = np.linalg.norm(BV - V * c, axis=0)
    normB = float(np.max(np.abs(B).sum(axis=1))) if V.shape[0] else 0.0
    noise = 100.0 * math.sqrt(V.shape[0]) * _EPS * normB
    if np.any(c < -noise):
        raise UnsolvableError("the damping matrix is not positive semi-definite: a mode would gain energy")
    tol = 1e-8 * np.linalg.norm(BV, axis=0) + noise
    return np.maximum(c, 0.0), bool(np.all(residual <= tol))


# --------------------------------------------------------------------------------------------------
# Damped modes


def _ratio_of(c: float, w: float) -> tuple[float, float]:
    """ζ and ω_d for q̈ + c q̇ + w² q = 0, w > 0."""
    zeta = c / (2.0 * w)
    wd = w * math.sqrt((1.0 - zeta) * (1.0 + zeta)) if zeta < 1.0 else 0.0
    return zeta, wd


def _state_space(omega: Array, Chat: Array, r: int) -> list[tuple[float, float, float]]:
    """(ω_n, ζ, ω_d) of each elastic mode, ascending, from the damped eigenvalues.

    Modal coordinates q = Φᵀy; the rigid modes' displacements never enter the forces, so the state is
    (q_E, q̇_E, q̇_R). Of its eigenvalues, the ``r`` real ones whose motion lies most in q̇_R belong to
    the rigid modes; complex pairs are underdamped modes and the other real ones pair up (by the
    likeness of their shapes) into overdamped modes, ω_n = √(λ₁λ₂), ζ = −(λ₁+λ₂)/(2ω_n).
    """
    n = omega.size
    e = n - r
    E = slice(r, n)
    S = np.zeros((2 * e + r, 2 * e + r))
    S[:e, e : 2 * e] = np.eye(e)
    S[e : 2 * e, :e] = -np.diag(omega[E] ** 2)
    S[e : 2 * e, e : 2 * e] = -Chat[E, E]
    S[e : 2 * e, 2 * e :] = -Chat[E, :r]
    S[2 * e :, e : 2 * e] = -Chat[:r, E]
    S[2 * e :, 2 * e :] = -Chat[:r, :r]
    try:
        vals, vecs = la.eig(S)
    except (la.LinAlgError, ValueError) as exc:
        raise UnsolvableError(f"the damped eigenvalue solver failed: {exc}") from None
    if not np.all(np.isfinite(vals)):
        raise UnsolvableError("the damped eigenvalue solver gave a number that is not finite")
    real = np.flatnonzero(vals.imag == 0)
    used = np.zeros(vals.size, bool)
    if r:
        vel = np.sum(np.abs(vecs[e:]) ** 2, axis=0)
        share = np.sum(np.abs(vecs[2 * e :]) ** 2, axis=0) / np.where(vel > 0, vel, 1.0)
        partners = real[np.argsort(-share[real], kind="stable")][:r]
        if partners.size < r:
            raise UnsolvableError("cannot tell the rigid-body motion from the damped modes")
        used[partners] = True
    units: list[tuple[float, float, float]] = []
    for j in np.flatnonzero(vals.imag > 0):
        lam = complex(vals[j])
        wn = abs(lam)
        units.append((wn, -lam.real / wn, lam.imag))
    rest = [int(j) for j in real if not used[j]]
    if len(rest) % 2:
        raise UnsolvableError("cannot pair the overdamped modes' real eigenvalues")
    shapes = np.real(vecs[:e, rest]) if e else np.zeros((0, len(rest)))
    norms = np.linalg.norm(shapes, axis=0)
    shapes = shapes / np.where(norms > 0, norms, 1.0)
    alike = np.abs(shapes.T @ shapes)
    np.fill_diagonal(alike, -1.0)
    left = set(range(len(rest)))
    while left:
        idx = sorted(left)
        sub = alike[np.ix_(idx, idx)]
        first, second = (int(x) for x in np.unravel_index(int(np.argmax(sub)), sub.shape))
        one, two = idx[first], idx[second]
        left -= {one, two}
        la1, la2 = -float(vals[rest[one]].real), -float(vals[rest[two]].real)
        wn = math.sqrt(max(la1, 0.0)) * math.sqrt(max(la2, 0.0))
        if wn == 0.0:
            raise UnsolvableError("an elastic mode has a zero damped eigenvalue")
        units.append((wn, (la1 + la2) / (2.0 * wn), 0.0))
    if len(units) != e:
        raise UnsolvableError("cannot match the damped modes to the undamped ones")
    units.sort()
    return units


# --------------------------------------------------------------------------------------------------
# Public functions


def _options(modal_ratio: float | None, rayleigh: tuple[float, float] | None) -> tuple[float, float, float]:
    z = 0.0
    if modal_ratio is not None:
        z = float(modal_ratio)
        if not (math.isfinite(z) and z >= 0):
            raise ValueError("modal_ratio must be a finite number ≥ 0")
    alpha = beta = 0.0
    if rayleigh is not None:
        try:
            alpha, beta = (float(x) for x in rayleigh)
        except (TypeError, ValueError) as exc:
            raise ValueError("rayleigh must be a pair (alpha, beta)") from exc
        if not (math.isfinite(alpha) and math.isfinite(beta) and alpha >= 0 and beta >= 0):
            raise ValueError("rayleigh's alpha and beta must be finite numbers ≥ 0")
    return z, alpha, beta


def _rigid_count(rigid: int, n: int) -> int:
    if isinstance(rigid, bool) or not isinstance(rigid, (int, np.integer)) or not 0 <= rigid <= n:
        raise ValueError(f"rigid must be a whole number from 0 to {n}")
    return int(rigid)


def natural_modes(
    K: Matrix,
    masses: ArrayLike,
    *,
    nodes: Sequence[str],
    C: Matrix | None = None,
    count: int | None = None,
    normalize: str = "max",
    rigid: int = 0,
    modal_ratio: float | None = None,
    rayleigh: tuple[float, float] | None = None,
    ground: ArrayLike | None = None,
    method: str = "auto",
) -> Modes:
    """The natural modes of M ẍ + C ẋ + K x = 0, lowest first.

    ``count``: how many modes (at most n). None: all of them when the system is small enough to be
    solved densely (n ≤ 1000), else the lowest SPARSE_DEFAULT_COUNT (10). ``rigid``: the number of
    rigid-body modes the caller knows of (free parts); more are found when K is a grounded Laplacian.
    ``normalize``: "max" (max |φ| = 1) or "mass" (φᵀMφ = 1), the largest component positive.
    Damping: ``C`` (dampers), ``modal_ratio`` (ζ added to every mode), ``rayleigh`` = (α, β) adds
    αM + βK. Non-proportional C is solved in the state space when n ≤ STATE_SPACE_MAX; beyond, on a
    partial sparse solve, ζ comes from φᵀCφ alone (``damping == "projected"``). ``ground``: the
    stiffness from each node to the supports (K's row sums), for accuracy (see the module's doc).
    ``method``: "dense", "sparse" or "auto" (by n and count).
    """
    p = _prepare(K, masses, C, ground)
    n = p.n
    names = tuple(nodes)
    if len(names) != n or not all(isinstance(x, str) for x in names):
        raise ValueError(f"nodes must be {n} names, one per mass")
    if normalize not in ("max", "mass"):
        raise ValueError('normalize must be "max" or "mass"')
    if method not in ("auto", "dense", "sparse"):
        raise ValueError('method must be "auto", "dense" or "sparse"')
    rigid = _rigid_count(rigid, n)
    z, alpha, beta = _options(modal_ratio, rayleigh)
    if count is None:
        dense = method == "dense" or (method == "auto" and n <= _DENSE_ALL)
        count = n if dense else min(SPARSE_DEFAULT_COUNT, n)
    else:
        if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1:
            raise ValueError("count must be a whole number ≥ 1")
        count = min(int(count), n)
        assert isinstance(count, int)
        dense = method == "dense" or (method == "auto" and (n <= _DENSE_MAX or 4 * count >= n))

    lam, V, r = _solve(p, count, rigid, dense)
    omega = np.sqrt(lam)
    groups = _clusters(omega)
    B = None if p.C is None else (_sparse_B(p) if sp.issparse(p.C) and n > _DENSE_MAX else _dense_B(p))
    damping = "none"
    zeta: list[float | None] = [None] * lam.size
    wd: list[float | None] = [None] * lam.size
    wn: list[float | None] = [None] * lam.size
    alpha_s, beta_s = alpha * p.T, beta / p.T
    if B is not None or modal_ratio is not None or rayleigh is not None:
        c = np.zeros(lam.size)
        classical = True
        if B is not None:
            _rotate(V, groups, B)
            c, classical = _classical(V, B)
        c = c + 2.0 * z * omega + alpha_s + beta_s * lam
        if classical:
            parts = [name for name, on in (("proportional", B is not None), ("rayleigh", rayleigh is not None)) if on]
            damping = "+".join([*parts, "modal"] if modal_ratio is not None else parts)
        elif n <= STATE_SPACE_MAX or method == "dense":
            damping = "non-proportional"
            if lam.size < n:  # the state space needs every mode
                lam, V, r = _solve(p, n, rigid, True)
                omega = np.sqrt(lam)
                groups = _clusters(omega)
                zeta, wd, wn = [None] * n, [None] * n, [None] * n
            Bd = _dense_B(p)
            assert Bd is not None
            _rotate(V, groups, Bd)
            Chat = V.T @ Bd @ V
            Chat = (Chat + Chat.T) * 0.5 + np.diag(2.0 * z * omega + alpha_s + beta_s * omega**2)
            for i, (w_n, ratio, w_d) in enumerate(_state_space(omega, Chat, r)):
                zeta[r + i], wd[r + i], wn[r + i] = ratio, w_d / p.T, w_n / p.T
        else:
            damping = "projected"
        if damping != "non-proportional":
            for i in range(lam.size):
                if i >= r and omega[i] > 0:
                    zeta[i], w_d = _ratio_of(float(c[i]), float(omega[i]))
                    wd[i], wn[i] = w_d / p.T, float(omega[i]) / p.T
    return _assemble(p, names, lam, V, r, groups, count, damping, normalize, zeta, wd, wn)


def _assemble(
    p: _Problem,
    names: tuple[str, ...],
    lam: Array,
    V: Array,
    r: int,
    groups: list[list[int]],
    count: int,
    damping: str,
    normalize: str,
    zeta: list[float | None],
    wd: list[float | None],
    wn: list[float | None],
) -> Modes:
    n = p.n
    total = math.fsum(p.masses.tolist())
    sqrt_m = np.sqrt(p.masses)
    repeated = np.zeros(lam.size, bool)
    for g in groups:
        if len(g) > 1:
            repeated[g] = True
    modes = []
    for i in range(count):
        phi = V[:, i] / sqrt_m  # φᵀMφ = 1
        gamma = float(sqrt_m @ V[:, i]) / float(V[:, i] @ V[:, i])
        big = np.abs(phi)
        top = float(big.max())
        lead = int(np.argmax(big >= (1.0 - 1e-9) * top))  # of (nearly) equal largest ones, the first
        scale = math.copysign(top if normalize == "max" else 1.0, float(phi[lead]))
        shape = phi / scale
        if i < len(p.free) and np.array_equal(np.flatnonzero(V[:, i]), p.free[i]):
            # A free part's rigid-body mode (not turned by a damper): its shape and mass, exactly.
            part = math.fsum(p.masses[p.free[i]].tolist())
            shape = np.zeros(n)
            shape[p.free[i]] = 1.0 if normalize == "max" else 1.0 / math.sqrt(part)
            scale = 1.0 / math.sqrt(part) if normalize == "max" else 1.0
            gamma = math.sqrt(part)
        omega = 0.0 if i < r else math.ldexp(math.sqrt(float(lam[i])), -p.half)
        if not (math.isfinite(omega) and np.all(np.isfinite(shape)) and math.isfinite(gamma * scale)):
            raise UnsolvableError(f"mode {i + 1} has a figure beyond the range of floating-point numbers")
        modes.append(
            Mode(
                index=i + 1,
                omega=omega,
                shape=tuple(shape.tolist()),
                participation=gamma * scale,
                effective_mass=gamma * gamma,
                effective_mass_share=gamma * gamma / total,
                rigid=i < r,
                repeated=bool(repeated[i]),
                damping_ratio=zeta[i],
                damped_omega=wd[i],
                natural_omega=wn[i],
            )
        )
    return Modes(nodes=names, modes=tuple(modes), damping=damping, total_mass=total, complete=count == n)


def rayleigh_coefficients(ratio: float, omega1: float, omega2: float) -> tuple[float, float]:
    """(α, β) of C = αM + βK whose ζ(ω) = α/(2ω) + βω/2 equals ``ratio`` at ω1 and at ω2 (rad/s)."""
    z, w1, w2 = float(ratio), float(omega1), float(omega2)
    if not (math.isfinite(z) and z >= 0):
        raise ValueError("the damping ratio must be a finite number ≥ 0")
    if not (math.isfinite(w1) and math.isfinite(w2) and w1 > 0 and w2 > 0):
        raise ValueError("the two frequencies must be finite and > 0")
    total = w1 + w2
    alpha = 2.0 * z * w1 * (w2 / total)
    beta = 2.0 * z / total
    if not (math.isfinite(alpha) and math.isfinite(beta)):
        raise UnsolvableError("the Rayleigh coefficients are beyond the range of floating-point numbers")
    return alpha, beta


def _sdof(q0: Array, p0: Array, c: Array, w: Array, tau: Array) -> tuple[Array, Array, Array]:
    """q, q̇ and q̈ of q̈ + c q̇ + w² q = 0 at times tau (rows), one column per mode; exact closed forms."""
    with np.errstate(over="ignore", invalid="ignore"):  # the caller checks that the result is finite
        return _sdof_closed(q0, p0, 0.5 * c, w, tau[:, None])


def _sdof_closed(q0: Array, p0: Array, a: Array, w: Array, t: Array) -> tuple[Array, Array, Array]:
    eC = np.empty((t.size, w.size))
    eS = np.empty_like(eC)
    fast = np.zeros_like(eC)  # overdamped: (q̇0 − s1·q0)·e^(s2 t), so that q̈ = s1·q̇ + s2·fast
    s2_of = np.zeros(w.size)
    s1_of = np.zeros(w.size)
    under = a <= w  # includes critical damping (ω_d = 0: cos → 1, sin(ω_d t)/ω_d → t)
    if np.any(under):
        u = np.flatnonzero(under)
        wd = np.sqrt((w[u] - a[u]) * (w[u] + a[u]))
        decay = np.exp(-a[u] * t)
        eC[:, u] = decay * np.cos(wd * t)
        sinc = np.where(wd > 0, np.sin(wd * t) / np.where(wd > 0, wd, 1.0), t)
        eS[:, u] = decay * sinc
    if not np.all(under):
        o = np.flatnonzero(~under)
        rr = np.sqrt((a[o] - w[o]) * (a[o] + w[o]))
        s1 = -(w[o] ** 2) / (a[o] + rr)  # r − a without cancellation
        s2 = -(a[o] + rr)
        small = np.abs(rr * t) < 1.0
        decay = np.exp(-a[o] * t)
        e1, e2 = np.exp(s1 * t), np.exp(s2 * t)
        eC[:, o] = np.where(small, decay * np.cosh(rr * t), 0.5 * (e1 + e2))
        eS[:, o] = np.where(small, decay * np.sinh(rr * t) / rr, (e1 - e2) / (2.0 * rr))
        fast[:, o] = (p0[o] - s1 * q0[o]) * e2
        s1_of[o], s2_of[o] = s1, s2
    q = q0 * eC + (p0 + a * q0) * eS
    qd = p0 * eC - (a * p0 + w * w * q0) * eS
    # q̈ = −2a·q̇ − w²·q cancels all its digits away when a ≫ w (a heavily damped mode's
    # slow creep); overdamped, q̈ = s1·q̇ + s2·(q̇0 − s1·q0)·e^(s2 t) has no such difference.
    qdd = np.where(a > w, s1_of * qd + s2_of * fast, -2.0 * a * qd - w * w * q)
    return q, qd, qdd


class NotClassical(Exception):
    """A drive asked of a system whose damping couples its modes (see :func:`free_response`)."""


def _driven_modes(F: Array, W: float, d: Array, w: Array, tau: Array) -> tuple[Array, Array, Array]:
    """q, q' and q'' from rest of each q'' + d q' + w² q = Re(F e^{iWτ}), one column per mode.

    Far from resonance, or heavily damped, a mode is its steady state Re(P e^{iWτ}) (P = F/(w² − W²
    + i·d·W)) and the free motion that starts from what that leaves at τ = 0. Near resonance and lightly
    damped the two are huge and nearly opposite (an undamped mode 1e-16 from W, a ζ of 1e-20), so
    there the motion is Duhamel's integral in closed form, λ = −d/2 ± i·ω_d:
    q = Re(F·(E₁ − E₂)/(λ₁ − λ₂)), E(λ) = (e^{iWτ} − e^{λτ})/(iW − λ) = e^{λτ}·τ·φ₁((iW − λ)τ),
    φ₁(z) = (e^z − 1)/z: at W = ω_d exactly it is τ·e^{iWτ}, the secular t·sin ωt."""
    t = tau[:, None]
    e = np.exp(1j * W * t)
    a = 0.5 * d
    near = (a < w) & (np.abs(w - W) < 0.5 * W)
    q = np.zeros((tau.size, w.size))
    qd, qdd = np.zeros_like(q), np.zeros_like(q)
    far = np.flatnonzero(~near)
    if far.size:
        P = F[far] / ((w[far] - W) * (w[far] + W) + 1j * d[far] * W)
        steady = P * e
        start, rate = np.asarray(-P.real, dtype=np.float64), np.asarray(-(1j * W * P).real, dtype=np.float64)
        fq, fqd, fqdd = _sdof_closed(start, rate, a[far], w[far], t)
        q[:, far] = steady.real + fq
        qd[:, far] = (1j * W * steady).real + fqd
        qdd[:, far] = (-W * W * steady).real + fqdd
    close = np.flatnonzero(near)
    if close.size:
        beta, wn = a[close], w[close]
        wd = np.sqrt((wn - beta) * (wn + beta))
        l1, l2 = -beta + 1j * wd, -beta - 1j * wd
        z1, z2 = 1j * W - l1, 1j * W - l2  # z1 = β + i(W − ω_d): small at resonance
        zt = z1 * t
        small = np.abs(zt) < 1.0
        phi = np.where(zt == 0, 1.0, np.expm1(zt) / np.where(zt == 0, 1.0, zt))
        E1 = np.where(small, np.exp(l1 * t) * t * phi, (e - np.exp(l1 * t)) / z1)
        E2 = (e - np.exp(l2 * t)) / z2
        span = 2j * wd  # λ₁ − λ₂
        Fc = F[close]
        q[:, close] = (Fc * (E1 - E2) / span).real
        qd[:, close] = (Fc * (l1 * E1 - l2 * E2) / span).real
        qdd[:, close] = (Fc * (e + (l1 * l1 * E1 - l2 * l2 * E2) / span)).real
    return q, qd, qdd


def _state_response(omega: Array, Chat: Array, q0: Array, p0: Array, tau: Array) -> tuple[Array, Array]:
    """q and q̇ of q̈ + Ĉq̇ + Ω²q = 0: by eigenvectors of the state matrix, or expm when nearly defective."""
    n = omega.size
    S = np.zeros((2 * n, 2 * n))
    S[:n, n:] = np.eye(n)
    S[n:, :n] = -np.diag(omega**2)
    S[n:, n:] = -Chat
    z0 = np.concatenate([q0, p0])
    Z: Array | None = None
    try:
        vals, vecs = la.eig(S)
        if np.linalg.cond(vecs) <= _COND_MAX:
            coef = la.solve(vecs, z0.astype(complex))
            with np.errstate(over="ignore", invalid="ignore"):
                Z = np.real((np.exp(np.multiply.outer(tau, vals)) * coef) @ vecs.T)
    except (la.LinAlgError, ValueError):
        Z = None
    if Z is None:
        steps = np.diff(tau)
        Z = np.empty((tau.size, 2 * n))
        if tau.size > 2 and np.all(np.abs(steps - steps[0]) <= 1e-12 * np.max(np.abs(tau))):
            step = la.expm(S * steps[0])
            Z[0] = la.expm(S * tau[0]) @ z0
            for i in range(1, tau.size):
                Z[i] = step @ Z[i - 1]
        else:
            for i, ti in enumerate(tau):
                Z[i] = la.expm(S * ti) @ z0
    return Z[:, :n], Z[:, n:]


def free_response(
    K: Matrix,
    masses: ArrayLike,
    C: Matrix | None,
    x0: ArrayLike,
    v0: ArrayLike,
    t: ArrayLike,
    *,
    rigid: int = 0,
    modal_ratio: float | None = None,
    rayleigh: tuple[float, float] | None = None,
    ground: ArrayLike | None = None,
    drive: tuple[ArrayLike, float] | None = None,
) -> tuple[Array, Array, Array]:
    """Displacements, velocities and accelerations, each (len(t), n), of M ẍ + C ẋ + K x = 0 from x0, v0.

    Classical damping (none, proportional C, ``modal_ratio``, ``rayleigh``): each mode's exact closed
    form (underdamped, critical, overdamped, rigid-body). Otherwise the state-space eigenvectors, or the
    matrix exponential when they are nearly defective. Accelerations are −M⁻¹(C v + K x), formed mode by
    mode. Every mode is computed densely: n ≤ FREE_RESPONSE_MAX.

    ``drive`` = (F, ω): the motion under the force Re(F e^{iωt}) besides (F complex, a value per
    mass), each mode's forced part from rest in a closed form that holds at resonance too (see
    :func:`_driven_modes`); classical damping only, else :class:`NotClassical`.
    """
    p = _prepare(K, masses, C, ground)
    n = p.n
    if n > FREE_RESPONSE_MAX:
        raise UnsolvableError(f"the free response is computed from every mode: at most {FREE_RESPONSE_MAX} masses")
    rigid = _rigid_count(rigid, n)
    z, alpha, beta = _options(modal_ratio, rayleigh)
    vectors = []
    for name, value in (("x0", x0), ("v0", v0)):
        arr = np.array(value, dtype=np.float64)
        if arr.shape != (n,):
            raise ValueError(f"{name} must have one value per mass ({n})")
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"{name} must be finite")
        vectors.append(arr)
    times = np.array(t, dtype=np.float64)
    if times.ndim != 1 or not np.all(np.isfinite(times)):
        raise ValueError("t must be a 1-D array of finite times")
    lam, V, r = _solve(p, n, rigid, True)
    omega = np.sqrt(lam)
    T = p.T
    tau = times / T
    B = _dense_B(p)
    extra = 2.0 * z * omega + alpha * T + (beta / T) * lam
    classical = True
    c = np.zeros(n)
    if B is not None:
        _rotate(V, _clusters(omega), B)
        c, classical = _classical(V, B)
    q0, p0 = V.T @ (p.sq * vectors[0]), V.T @ (p.sq * vectors[1] * T)
    with np.errstate(over="ignore", invalid="ignore"):  # a response beyond the floats is refused below
        if classical:
            damp = c + extra
            q, qd, qdd = _sdof(q0, p0, damp, omega, tau)
            if drive is not None:
                force = np.asarray(drive[0], dtype=complex)
                if force.shape != (n,):
                    raise ValueError(f"the drive must have one value per mass ({n})")
                # M ẍ + C ẋ + K x = f in the scaled units: q'' + d q' + λ q = T²·Vᵀ(f·√m_s/m).
                modal = (V.T @ (force * (p.sq / p.masses))) * (T * T)
                parts = _driven_modes(modal, float(drive[1]) * T, damp, omega, tau)
                q, qd, qdd = q + parts[0], qd + parts[1], qdd + parts[2]
        else:
            if drive is not None:
                raise NotClassical("the damping is not classical: the modes do not decouple")
            assert B is not None
            if n > STATE_SPACE_MAX:  # a dense eig of the 2n state matrix: 2 s at 600 masses, 55 s at 2000
                raise UnsolvableError(
                    f"the free motion of {n} masses with dampers that are not proportional is solved in the "
                    f"state space, for at most {STATE_SPACE_MAX} masses: use a damping model "
                    "(damping: {modal: …} or {rayleigh: …}) or fewer masses"
                )
            Chat = V.T @ B @ V
            Chat = (Chat + Chat.T) * 0.5 + np.diag(extra)
            q, qd = _state_response(omega, Chat, q0, p0, tau)
            qdd = -(qd @ Chat.T) - lam * q
        x = (q @ V.T) / p.sq
        v = (qd @ V.T) / (p.sq * T)
        a = (qdd @ V.T) / (p.sq * (T * T))
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(v)) and np.all(np.isfinite(a))):
        raise UnsolvableError("the free response grows beyond the range of floating-point numbers")
    return x, v, a
