"""Several masses over arrays of samples: a study's condensation and modes, batched.

A system of several masses is condensed once, at its nominal values, by
:func:`springnet.condense.condense`; its steps (springs side by side summed, springs end to
end joined at a massless node, dead ends dropped) depend on the network's shape alone, so
they are recorded once (:class:`Plan`) and replayed over arrays of samples with the same
formulas (a parallel sum correctly rounded as ``math.fsum`` rounds it). What the rules leave
among massless nodes (a core) is condensed as ``condense`` condenses it, K_mm −
K_ms·K_ss⁻¹·K_sm, by a batched solve. Each sample's K (and C) is then scaled, and its
diagonal rebuilt from the springs to the support, as :mod:`springnet.modes` does it, in the
same operations and order: the matrix M^-1/2 K M^-1/2 of each sample is the one ``solve``
builds, bit for bit, and so are its eigenvalues and eigenvectors, computed by the LAPACK
routine ``scipy.linalg.eigh`` calls (``syevr``, with its arguments), a sample at a time;
everything else is over whole arrays.

So each sample's figures are those ``solve`` gives the system built with its values, bit
for bit (tested sample by sample): the frequencies of every mode, and the fundamental's ζ,
classical (proportional dampers, ``modal``, ``rayleigh``: ζ = φᵀCφ/(2ω) with the models'
terms) or not (the 2n-state eigenproblem in modal coordinates, by ``geev`` as
``scipy.linalg.eig`` calls it, and the damped mode of smallest ω_n).

Solved alone, by ``solve`` itself, are the samples where ``modes`` takes another path or
where this could part from it: λ₁ < 10⁻⁶·λₙ (its accurate GTH–Jacobi path), values beyond
2^±300 (where the scaling could leave the normal floats), repeated or nearly repeated
frequencies (within 10⁻⁶) with dampers (it turns their shapes), a damping whose
proportionality is in doubt (a residual within a factor of 100 of its tolerance), and,
where the dampers are not proportional, an overdamped mode (real eigenvalues, which it
pairs up).

Not batched (each sample solved alone): more than :data:`MAX_MASSES` masses, a core of more
than :data:`MAX_CORE` massless nodes, a massless node of the core with more than 8 springs or
a mass with more than 8 dampers (scipy would sum them in another order), levers or springs'
own mass, rigid links, and a network with a part that no spring holds to a support
(rigid-body modes).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

#: Masses at most for the batched path (the work grows as n³ a sample, the memory as n²).
MAX_MASSES = 50
#: Massless nodes the rules leave (a core condensed by a batched Schur complement), at most.
MAX_CORE = 100
#: Entries a row of K or C may have: scipy sums the entries of a sparse row in their order
#: where it sorts them by insertion (16 at most), and so does this.
_ROW = 16
#: modes' threshold for its accurate (GTH–Jacobi) path: λ₁ below this·‖A‖.
_ILL = 1e-6
#: Floats in a block's largest array of matrices (16 MB): the samples are taken that many at once.
BLOCK = 1 << 21
#: Within this relative distance, two frequencies (or two damped |λ|) might be ordered or
#: grouped otherwise by ``modes``: with dampers, such a sample is solved alone.
_NEAR = 1e-6
_LOW, _HIGH = 2.0**-300, 2.0**300
_EPS = 2.220446049250313e-16
_G = -1


@dataclass(frozen=True)
class Plan:
    """How a system of several masses gives its K and C at each sample: the
    condensation's steps to replay (``("parallel" | "series", inputs, result)``), the edges
    they leave (name, i, j: ids in the matrix, masses first, then the core's massless
    nodes; ``-1`` the support), each damper's index and ends, and the damping models' terms
    (modal ζ, Rayleigh α and β)."""

    springs: tuple[str, ...]
    masses: int
    core: int
    ops: tuple[tuple[str, tuple[str, ...], str], ...]
    edges: tuple[tuple[str, int, int], ...]
    dampers: tuple[tuple[int, int, int], ...]
    modes: int
    z: float
    alpha: float
    beta: float
    damped: bool
    pattern: tuple[tuple[int, int], ...] = ()  # K's couplings (i ≠ j, < 0), row by row

    @property
    def size(self) -> int:
        return self.masses + self.core

    def values(self, ks: Sequence[Any]) -> dict[str, Any]:
        """Each edge's stiffness: the condensation's steps replayed over ``ks`` (each
        spring's value, a float or an array of samples, in the springs' order), with
        ``condense``'s formulas (a sum as ``math.fsum``, a series join as ``series``)."""
        from .study import _series, fsum

        values: dict[str, Any] = dict(zip(self.springs, ks, strict=True))
        for rule, inputs, result in self.ops:
            if rule == "parallel":
                values[result] = fsum([values[x] for x in inputs])
            else:
                values[result] = _series(values[inputs[0]], values[inputs[1]])
        return {name: values[name] for name, _, _ in self.edges}

    def stiffness(self, values: dict[str, Any], s: int) -> tuple[Any, Any, Any]:
        """(K between the masses, (s, n, n); each mass's springs to the support, (s, n);
        the samples to solve alone) for ``s`` samples of the edges' ``values``, in the
        operations and order of ``condense``: each node's springs summed as its sparse
        matrix sums them (as the lower end of an edge, as the upper end, then to the
        support); a core condensed as K_mm − K_ms·(K_ss⁻¹·K_sm), each product's terms summed
        in order, and to the support the springs there plus −K_ms·(K_ss⁻¹·g_s), a sum of
        terms ≥ 0."""
        import numpy as np

        n, size = self.masses, self.size
        full = np.zeros((s, size, size))
        to_ground = np.zeros((s, size))
        hard = np.zeros(s, dtype=bool)
        ks = [_broadcast(values[name], s) for name, _, _ in self.edges]
        for k in ks:
            hard |= ~((k >= _LOW) & (k <= _HIGH))
        between = [(k, i, j) for k, (_, i, j) in zip(ks, self.edges, strict=True) if i != _G]
        for k, i, _ in between:
            full[:, i, i] += k
        for k, i, j in between:
            full[:, j, j] += k
            full[:, i, j] = -k
            full[:, j, i] = -k
        for k, (_, i, j) in zip(ks, self.edges, strict=True):
            if i == _G:
                full[:, j, j] += k
                to_ground[:, j] = k
        if not self.core:
            return full, to_ground, hard
        full[hard] = np.eye(size)  # (each solved alone: nothing singular or out of range here)
        kmm, kms, kss = full[:, :n, :n], full[:, :n, n:], full[:, n:, n:]
        with np.errstate(all="ignore"):
            x, singular = _solved(kss, np.swapaxes(kms, 1, 2).copy())
            y, alone = _solved(kss, to_ground[:, n:, None].copy())
            product = np.zeros((s, n, n))
            through = np.zeros((s, n))
            for line in range(self.core):  # as a sparse product sums its terms
                product += kms[:, :, line, None] * x[:, None, line, :]
                through += kms[:, :, line] * y[:, line, 0, None]
            stiffness = kmm - product
            ground = np.maximum(to_ground[:, :n] + -through, 0.0)
        hard |= singular | alone | ~np.isfinite(stiffness).all(axis=(1, 2)) | ~np.isfinite(ground).all(axis=1)
        return stiffness, ground, hard

    def damping(self, cs: Sequence[Any], s: int) -> tuple[Any, Any]:
        """C between the masses (s, n, n), as ``condense`` assembles it, and the samples to
        solve alone."""
        import numpy as np

        n = self.masses
        out = np.zeros((s, n, n))
        hard = np.zeros(s, dtype=bool)
        for index, p, q in self.dampers:
            c = _broadcast(cs[index], s)
            hard |= ~((c >= _LOW) & (c <= _HIGH))
            for x, y in ((p, q), (q, p)):
                if x != _G:
                    out[:, x, x] += c
                    if y != _G:
                        out[:, x, y] -= c
        return out, hard

    def block(self) -> int:
        """Samples a block: its largest array of matrices within :data:`BLOCK` floats."""
        biggest = max(self.size**2, (2 * self.masses) ** 2 if self.damped else 0, 1)
        return max(1, BLOCK // biggest)

    def figures(
        self, ks: Sequence[Any], cs: Sequence[Any], ms: Sequence[Any], s: int, hard: Any
    ) -> tuple[Any, Any | None]:
        """Each sample's ω of the lowest :attr:`modes` modes (rad/s, (s, modes)) and the
        fundamental's ζ (or ``None`` without damping), from each spring's, damper's and
        mass's value (a float or an array of ``s`` samples); ``hard`` (a bool array) is set
        where a sample must be solved alone."""
        import numpy as np

        omega = np.full((s, self.modes), np.nan)
        zeta = np.full(s, np.nan) if self.damped else None
        step = self.block()
        for start in range(0, s, step):
            stop = min(s, start + step)
            part = slice(start, stop)

            def cut(xs: Sequence[Any], part: slice = part) -> list[Any]:
                return [x[part] if isinstance(x, np.ndarray) and x.ndim else x for x in xs]

            with np.errstate(all="ignore"):
                w, ratio, alone = self._block(cut(ks), cut(cs), cut(ms), stop - start)
            omega[part] = w
            if zeta is not None:
                zeta[part] = ratio
            hard[part] |= alone
        return omega, zeta

    def _block(self, ks: list[Any], cs: list[Any], ms: list[Any], s: int) -> tuple[Any, Any, Any]:
        import numpy as np

        n = self.masses
        K, ground, hard = self.stiffness(self.values(ks), s)
        m = np.stack([_broadcast(x, s) for x in ms], axis=1)
        hard |= ~((m >= _LOW) & (m <= _HIGH)).all(axis=1)
        m[hard] = 1.0
        ground[hard] = 1.0
        K[hard] = np.eye(n)
        if self.core:  # condensed, K may be symmetric only to roundoff: modes takes (K + Kᵀ)/2
            Kt = np.swapaxes(K, 1, 2)
            uneven = (K != Kt).any(axis=(1, 2))
            K[uneven] = (K[uneven] + Kt[uneven]) * 0.5
        # As modes._prepare: scaled by powers of two (exactly), the couplings ≤ 0 kept (a
        # positive one beyond roundoff is not a network of springs: solved alone), and the
        # diagonal rebuilt from the springs to the support and the couplings, each row's
        # summed as scipy sums a sparse row (numpy's reduceat over its entries in order).
        e_k = _exponent(np.maximum(np.abs(K).max(axis=(1, 2)), ground.max(axis=1)))
        e_m = _exponent(m.max(axis=1))
        e_k = e_k + (e_m - e_k) % 2
        half = (e_m - e_k) // 2
        Ks = np.ldexp(K, -e_k[:, None, None])
        gs = np.ldexp(ground, -e_k[:, None])
        eye = np.arange(n)
        diagonal = np.einsum("sii->si", Ks)
        off = Ks.copy()
        off[:, eye, eye] = 0.0
        noise = 64.0 * _EPS * np.sqrt(np.abs(diagonal[:, :, None] * diagonal[:, None, :]))
        hard |= (off > noise).any(axis=(1, 2))
        off = np.where(off < 0.0, off, 0.0)
        offsum = np.zeros((s, n))
        if self.pattern:
            rows, cols = np.array(self.pattern).T
            starts = np.flatnonzero(np.r_[True, rows[1:] != rows[:-1]])
            offsum[:, rows[starts]] = -np.add.reduceat(off[:, rows, cols], starts, axis=1)
        rebuilt = gs + offsum
        hard |= (np.abs(diagonal - rebuilt) > 1e-8 * np.maximum(np.abs(diagonal), rebuilt)).any(axis=1)
        off[:, eye, eye] = rebuilt
        sq = np.sqrt(np.ldexp(m, -e_m[:, None]))
        d = 1.0 / sq
        A = d[:, :, None] * off * d[:, None, :]
        hard |= ~np.isfinite(A).all(axis=(1, 2))
        lam, V, alone = _eigh(A, hard)
        hard |= alone
        w = np.sqrt(lam)
        zeta = None
        if self.damped:
            zeta = self._ratio(cs, s, w, lam, V, d, e_m, half, hard)
        omega = np.ldexp(w[:, : self.modes], -half[:, None])
        hard |= ~np.isfinite(omega).all(axis=1) | ~(omega[:, 0] > 0.0)
        return omega, zeta, hard

    def _ratio(self, cs: list[Any], s: int, w: Any, lam: Any, V: Any, d: Any, e_m: Any, half: Any, hard: Any) -> Any:
        """The fundamental's ζ, as :func:`springnet.modes.natural_modes` finds it; ``hard``
        set where the sample must be solved alone."""
        import numpy as np

        n = self.masses
        alpha_s = np.ldexp(self.alpha, half)  # α·T, β/T: T = 2^half
        beta_s = np.ldexp(self.beta, -half)
        c = np.zeros((s, n))
        classical = np.ones(s, dtype=bool)
        Bd = None
        if self.dampers:
            C, alone = self.damping(cs, s)
            hard |= alone
            C[hard] = 0.0
            Bd = d[:, :, None] * np.ldexp(C, (half - e_m)[:, None, None]) * d[:, None, :]
            # Frequencies (nearly) repeated: modes turns their shapes by the dampers.
            hard |= (w[:, 1:] - w[:, :-1] <= _NEAR * w[:, 1:]).any(axis=1)
            BV = Bd @ V
            c = np.einsum("sij,sij->sj", V, BV)
            residual = np.linalg.norm(BV - V * c[:, None, :], axis=1)
            normB = np.abs(Bd).sum(axis=2).max(axis=1)
            noise = 100.0 * math.sqrt(n) * _EPS * normB
            hard |= (c < -noise[:, None]).any(axis=1)
            tol = 1e-8 * np.linalg.norm(BV, axis=1) + noise[:, None]
            classical = (residual <= tol).all(axis=1)
            hard |= ((residual > tol / 100.0) & (residual < tol * 100.0)).any(axis=1)
            c = np.maximum(c, 0.0)
        c = c + 2.0 * self.z * w + alpha_s[:, None] + beta_s[:, None] * lam
        zeta = c[:, 0] / (2.0 * w[:, 0])
        other = np.flatnonzero(~classical & ~hard)
        if Bd is not None and len(other):
            zeta[other], alone = self._state_space(w[other], V[other], Bd[other], alpha_s[other], beta_s[other])
            hard[other] |= alone
        return zeta

    def _state_space(self, omega: Any, V: Any, Bd: Any, alpha_s: Any, beta_s: Any) -> tuple[Any, Any]:
        """The fundamental's ζ where the dampers are not proportional, and the samples to
        solve alone: the 2n-state eigenproblem in modal coordinates as modes._state_space
        writes it (each product the one it computes, bit for bit) and solves it
        (``scipy.linalg.eig``'s own LAPACK call, ``geev`` with right eigenvectors, a sample
        at a time), and the damped mode of smallest (ω_n, ζ, ω_d), as it sorts them. A
        sample with an overdamped or critically damped mode (real eigenvalues, which modes
        pairs up) is solved alone."""
        import numpy as np

        s, n = omega.shape
        eye = np.arange(n)
        Chat = np.swapaxes(V, 1, 2) @ Bd @ V
        added = np.zeros((s, n, n))
        added[:, eye, eye] = 2.0 * self.z * omega + alpha_s[:, None] + beta_s[:, None] * omega**2
        Chat = (Chat + np.swapaxes(Chat, 1, 2)) * 0.5 + added
        squares = np.zeros((s, n, n))
        squares[:, eye, eye] = omega**2
        S = np.zeros((s, 2 * n, 2 * n))
        S[:, eye, n + eye] = 1.0
        S[:, n:, :n] = -squares
        S[:, n:, n:] = -Chat
        hard: Any = ~np.isfinite(S).all(axis=(1, 2))
        real = np.zeros((s, 2 * n))
        imaginary = np.zeros((s, 2 * n))
        imaginary[:, ::2], imaginary[:, 1::2] = 1.0, -1.0
        geev, lwork = _geev(n)
        for i in np.flatnonzero(~hard).tolist():
            wr, wi, _, _, info = geev(S[i], lwork=lwork, compute_vl=0, compute_vr=1)
            if info != 0:
                hard[i] = True
                continue
            real[i], imaginary[i] = wr, wi
        hard |= (imaginary == 0.0).any(axis=1) | ((imaginary > 0.0).sum(axis=1) != n)
        upper = imaginary > 0.0
        wn = np.where(upper, np.hypot(real, imaginary), np.inf)
        ratio = np.where(upper, -real / wn, np.inf)
        damped = np.where(upper, imaginary, np.inf)
        first = np.lexsort((damped, ratio, wn), axis=1)[:, 0]
        return ratio[np.arange(s), first], hard


def _eigh(A: Any, hard: Any) -> tuple[Any, Any, Any]:
    """Every eigenvalue (s, n) and eigenvector (s, n, n) of each sample's ``A``, as
    modes._dense_modes finds them: ``scipy.linalg.eigh``'s own LAPACK call (``syevr``, its
    workspace, the lower triangle), sample by sample, so that they are its numbers bit for
    bit; and the samples to solve alone (besides those ``hard`` already): where λ₁ <
    10⁻⁶·λₙ (modes' accurate path) or λ < 0 (not positive semi-definite: modes says so)."""
    import numpy as np

    s, n, _ = A.shape
    lam = np.ones((s, n))
    # Each sample's V in Fortran order, as LAPACK gives it to modes: the products with it
    # are then the same BLAS calls.
    V = np.swapaxes(np.zeros((s, n, n)), 1, 2)
    V[:] = np.eye(n)
    alone = np.zeros(s, dtype=bool)
    syevr, lwork, liwork = _syevr(n)
    for i in np.flatnonzero(~hard).tolist():
        values, vectors, _, _, info = syevr(a=A[i], compute_v=1, lower=True, lwork=lwork, liwork=liwork)
        if info != 0:
            alone[i] = True
            continue
        lam[i] = values
        V[i] = vectors
    top = lam[:, -1]
    alone |= ~np.isfinite(lam).all(axis=1) | ~np.isfinite(V).all(axis=(1, 2))
    if n > 1:
        alone |= ~(lam[:, 0] >= _ILL * top)
    alone |= (lam < -1e-9 * top[:, None]).any(axis=1)
    alone &= ~hard
    out = hard | alone
    lam[out] = 1.0
    V[out] = np.eye(n)
    return np.maximum(lam, 0.0), V, alone


@lru_cache(maxsize=64)
def _syevr(n: int) -> tuple[Any, int, int]:
    """LAPACK's syevr and the workspace scipy.linalg.eigh gives it for an n×n matrix."""
    import numpy as np
    from scipy.linalg import get_lapack_funcs
    from scipy.linalg.lapack import _compute_lwork

    syevr, query = get_lapack_funcs(("syevr", "syevr_lwork"), (np.zeros((n, n)),))
    lwork, liwork = _compute_lwork(query, n=n, lower=True)
    return syevr, lwork, liwork


@lru_cache(maxsize=64)
def _geev(n: int) -> tuple[Any, int]:
    """LAPACK's geev and the workspace scipy.linalg.eig gives it for the 2n-state matrix
    (right eigenvectors computed, as modes asks for them)."""
    import numpy as np
    from scipy.linalg import get_lapack_funcs
    from scipy.linalg.lapack import _compute_lwork

    geev, query = get_lapack_funcs(("geev", "geev_lwork"), (np.zeros((2 * n, 2 * n)),))
    return geev, _compute_lwork(query, 2 * n, compute_vl=0, compute_vr=1)


def _broadcast(x: Any, s: int) -> Any:
    import numpy as np

    return np.broadcast_to(np.asarray(x, dtype=float), (s,))


def _exponent(x: Any) -> Any:
    """``modes._exponent`` over an array: frexp's exponent of x > 0, else 0."""
    import numpy as np

    _, e = np.frexp(x)
    return np.where(x > 0, e, 0).astype(np.int64)


def _solved(a: Any, b: Any) -> tuple[Any, Any]:
    """a⁻¹·b for each sample, and which samples' a is singular (solved alone)."""
    import numpy as np

    try:
        return np.linalg.solve(a, b), np.zeros(len(a), dtype=bool)
    except np.linalg.LinAlgError:
        x = np.zeros(b.shape)
        singular = np.zeros(len(a), dtype=bool)
        for i in range(len(a)):
            try:
                x[i] = np.linalg.solve(a[i], b[i])
            except np.linalg.LinAlgError:
                singular[i] = True
        return x, singular


def plan_of(system: Any, nominal: Any, modes: int) -> Plan | None:
    """The plan of ``system`` (a :class:`~springnet.model.MultiMass`), read from its
    condensation at the nominal values (``nominal``, its
    :class:`~springnet.model.ModalResult`), or ``None`` where it has no batched path.
    Checked: the plan's K and springs to the support at the nominal values are the
    condensation's, bit for bit (else ``None``: each sample is then solved alone)."""
    import numpy as np

    from .graph import GROUND
    from .pipeline import _damping_model

    condensed = nominal.condensation
    n = len(system.masses)
    if (
        condensed.constrained is not None
        or not 1 <= n <= MAX_MASSES
        or condensed.rigid
        or any(mode.rigid for mode in nominal.modes.modes)
        or condensed.ground is None
        or any(s.k == math.inf for s in system.springs)
    ):
        return None
    ids: dict[Any, int] = {name: i for i, (name, _) in enumerate(system.masses)}
    ids[GROUND] = _G
    for g in system.ground:
        ids[g] = _G
    count = [n]

    def id_of(node: Any) -> int:  # numbered as condense numbers them: every a, then every b
        if node not in ids:
            ids[node] = count[0]
            count[0] += 1
        return ids[node]

    a = [id_of(s.a) for s in system.springs]
    b = [id_of(s.b) for s in system.springs]
    ends: dict[str, tuple[int, int]] = {}
    origin: dict[str, str] = {}  # each edge's first input spring
    # Where condense keeps each edge in its lists: the springs between one pair of nodes
    # at the first one's place, the edges the rules make after them, as made.
    place: dict[str, tuple[int, int]] = {}
    for index, (spring, p, q) in enumerate(zip(system.springs, a, b, strict=True)):
        if p != q:
            ends[spring.name] = (min(p, q), max(p, q))
            origin[spring.name] = spring.name
            place[spring.name] = (0, index)
    used: set[str] = set()
    ops: list[tuple[str, tuple[str, ...], str]] = []
    ruled = False  # the rules have begun (the springs side by side are summed before them)
    for step in condensed.steps:
        inputs = tuple(step.springs)
        if step.rule == "nodal":
            continue
        if not inputs or any(x not in ends or x in used for x in inputs):
            return None
        if step.rule == "parallel" and step.result is not None:
            if len({ends[x] for x in inputs}) != 1:
                return None
            ends[step.result] = ends[inputs[0]]
        elif step.rule == "series" and step.result is not None and len(inputs) == 2:
            (p1, q1), (p2, q2) = ends[inputs[0]], ends[inputs[1]]
            shared = {p1, q1} & {p2, q2}
            if len(shared) != 1 or min(shared) < n:
                return None
            (x,) = shared
            m1, m2 = p1 if q1 == x else q1, p2 if q2 == x else q2
            ends[step.result] = (min(m1, m2), max(m1, m2))
        elif step.rule != "dead-end":
            return None
        ruled = ruled or step.rule != "parallel"
        if step.result is not None:
            origin[step.result] = origin[inputs[0]]
            place[step.result] = (1, len(ops)) if ruled else place[inputs[0]]
            ops.append((step.rule, inputs, step.result))
        used.update(inputs)
    unused = set(condensed.unused)  # (a part with no mass: its springs carry nothing)
    live = sorted((name for name in ends if name not in used and origin[name] not in unused), key=place.__getitem__)
    grounded = [ends[name][1] for name in live if ends[name][0] == _G]
    if len(set(grounded)) != len(grounded):
        return None
    core = sorted({x for name in live for x in ends[name] if x >= n})
    if len(core) > MAX_CORE:
        return None
    renumber = {x: i for i, x in enumerate(core, start=n)}
    edges = tuple((name, renumber.get(p, p), renumber.get(q, q)) for name in live for p, q in (ends[name],))
    dampers = []
    for index, damper in enumerate(system.dampers):
        p, q = ids.get(damper.a, n), ids.get(damper.b, n)  # (n: a massless node, or none)
        if p >= n or q >= n:
            return None
        dampers.append((index, p, q))
    model = _damping_model(system)
    alpha, beta = model.get("rayleigh", (0.0, 0.0))
    plan = Plan(
        springs=tuple(s.name for s in system.springs),
        masses=n,
        core=len(core),
        ops=tuple(ops),
        edges=edges,
        dampers=tuple(dampers),
        modes=modes,
        z=float(model.get("modal_ratio", 0.0)),
        alpha=float(alpha),
        beta=float(beta),
        damped=bool(system.dampers) or bool(model),
    )
    want = condensed.stiffness.toarray()
    pattern = tuple((i, j) for i in range(n) for j in range(n) if i != j and want[i, j] < 0.0)
    # Each row of K (and C) summed in condense's order: at most _ROW entries a row of its
    # sparse matrices, which scipy then sorts by insertion, keeping equal ones in order.
    entries = [0] * plan.size
    for _, i, j in edges:
        for x in (i, j) if i != _G else (j,):
            entries[x] += 2 if i != _G else 1
    damped = [0] * n
    for _, i, j in plan.dampers:
        for x, y in ((i, j), (j, i)):
            if x != _G:
                damped[x] += 2 if y != _G else 1
    if max(entries[n:], default=0) > _ROW or max(damped, default=0) > _ROW:  # (a mass's own: its exponent only)
        return None
    plan = replace(plan, pattern=pattern)
    K, ground, hard = plan.stiffness(plan.values([np.array([s.k]) for s in system.springs]), 1)
    off = ~np.eye(n, dtype=bool)  # (the diagonal is rebuilt from these: modes takes it so)
    if hard[0] or not np.array_equal(K[0][off], want[off]) or not np.array_equal(ground[0], condensed.ground):
        return None
    return plan
