"""Nodal analysis: the exact stiffness of any network, by a linear solve.

The grounded stiffness matrix K (the Laplacian of the network with the fixed node's row
and column removed) relates node displacements to node forces, K·x = F. A unit force at
the mass gives keq = 1 / x_mass. NumPy and SciPy are imported here only, and this module
only when a network needs it, so that series-parallel files start quickly.

Scaling. Every stiffness is divided by one power of two, 2**E, near the geometric middle
of the smallest and the largest (exact: only the exponents change), and the scaled system
is solved for a unit force: y = x·2**E / F. Then keq = 2**E / y_mass, found from the
exponents, and nothing over- or underflows on the way for any network whose keq is a
float: a bridge of 1e308 springs, whose K would hold 3e308, or of 1e-308 springs, whose
displacements would be 1e308 per newton.

Two solvers. A network of up to :data:`ELIMINATION_NODES` free nodes is solved by
eliminating its nodes one by one (the star-mesh transform, Grassmann–Taksar–Heyman's
form of Gaussian elimination): the new springs k_uv·k_vw / d_v and the new springs to the
ground are sums and products of positive numbers, and a node's total d_v is the sum of
its springs, never a difference of diagonal terms. So nothing cancels, and keq comes out
to a few units in the last place even for a 1e300 spring in series with a 1e-300 one,
where K itself holds 1e300 + 1e-300 = 1e300 and is singular in floating point. The
springs' stretches are found the same way, each from the stretches of the springs the
elimination put beside it, and kept as mantissa and exponent apart: a stiff spring's
stretch of 1e-600 still gives its force of 1e-300.

Larger networks go to a sparse factorisation of K, with iterative refinement on the
springs' own residuals until the displacements settle and the forces balance at every node:
CHOLMOD's supernodal Cholesky (cvxopt's) where it is installed, else SciPy's SuperLU.
Measured (2 cores, a 10^6-spring grid: 0.5·10^6 free nodes): CHOLMOD's minimum-degree
ordering and factors 1.0 s (0.3 s + 0.65 s), a solve 0.08 s; SuperLU's, with the
minimum-degree ordering of Kᵀ+K, 2.9 s (its default column ordering: 4.7 s; a nested
dissection by METIS, passed as NATURAL, 1.7 s but 2.3 s to find); keq in 1.6 s in all,
4.3 s with SuperLU. Parts held together by springs far stiffer than those that join them
to the rest (a near-rigid link of 1e20 N/m in a grid of 1e3), which the factors cannot
hold, are eliminated as above first. Where refinement still cannot reach full precision,
the network is eliminated whole if it has at most :data:`FALLBACK_NODES` free nodes, and
refused, saying why, if not.
"""

from __future__ import annotations

import heapq
import math
import sys
from collections.abc import Callable, Hashable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

from .errors import UnsolvableError

#: Iterative refinement. The factors alone leave relative errors of cond(K)·1e-16 (1e-11 on
#: a chain of stiffnesses 10^4 apart, 1e-6 on stiff parts beside soft ones); each round, with
#: a residual taken spring by spring in long double, multiplies the error by about as much.
#: Rounds go on until the forces balance at every node to :data:`CONVERGED` of the forces
#: through it (:func:`_balanced`) and the displacements have settled: the last correction,
#: or the error it leaves (ρ/(1 − ρ) of it, ρ its ratio to the one before), is at most
#: :data:`SETTLED` of the largest displacement (the mass's: a unit force at the mass, the
#: ground at 0). :class:`_Inexact` after :data:`MAX_REFINEMENTS` rounds, or as soon as the
#: corrections stop shrinking. A balance after three rounds, as before, was not enough: a
#: grid of springs from 1e-8 to 1e8 N/m came out 3e-4 off that way (each round took off
#: only 0.13 of the error), and one of 1e-9 to 1e5 N/m 1.2e-14 off.
MAX_REFINEMENTS = 30
CONVERGED = 2.0**-50
SETTLED = 2.0**-56

#: Networks with at most this many free nodes are solved by elimination, in Python:
#: keq of a 10 × 10 grid in 0.7 ms (SuperLU: 0.4 ms), its loads in 6 ms.
ELIMINATION_NODES = 100
#: The largest network eliminated for keq when SuperLU cannot reach full precision:
#: 2500 free nodes (a 50 × 50 grid) take 0.1 s.
FALLBACK_NODES = 2500
#: The largest network eliminated for its loads when SuperLU's are not precise enough:
#: 900 free nodes take 0.2 s. SuperLU's stretches are right to 1e-15 of the mass's
#: displacement (measured against exact rational solves), so a spring STIFF_RATIO times
#: stiffer than keq has its force right to about STIFF_RATIO·1e-16 of the load; past
#: that ratio the network is eliminated, whose forces are right to their last digits.
FALLBACK_LOADS_NODES = 900
STIFF_RATIO = 2.0**8

#: Eliminations for the stretches, at most: see :func:`_eliminated`.
PASSES = 4
#: A part held together by springs more than 1 / STIFF_SPRING times stiffer than all
#: that join it to the rest is eliminated, but for one node, before SuperLU: see
#: :func:`_rigid_parts`. At most STIFF_NODES nodes (in Python) in all.
STIFF_SPRING = 2.0**-20
STIFF_NODES = 2500

#: K is factored by CHOLMOD's sparse Cholesky (cvxopt's) where cvxopt is installed, SuperLU
#: where it is not or where the Cholesky's refinement does not converge: see :func:`_refined`.
CHOLESKY = True

LARGEST = sys.float_info.max
SMALLEST = math.ulp(0.0)  # 4.94e-324, the smallest positive (subnormal) float
_NORMAL = sys.float_info.min  # 2.2e-308, the smallest normal float

Pair = tuple[float, int]  # m·2**e: a number beyond the floats' exponents


def magnitude(mantissa: float, exponent: int = 0) -> str:
    """``mantissa·2**exponent`` in decimal, to three digits, whether or not it is a float."""
    from decimal import Decimal

    if not math.isfinite(mantissa) or mantissa == 0.0:
        return repr(mantissa)
    text = format(+(Decimal(mantissa) * Decimal(2) ** exponent), ".3g")
    head, _, tail = text.partition("e")
    if "." in head:
        head = head.rstrip("0").rstrip(".")
    return f"{head}e{tail}" if tail else head


def beyond(what: str, mantissa: float, exponent: int, unit: str) -> str:
    """The message for ``what`` = ``mantissa·2**exponent`` (in ``unit``) outside the floats."""
    unit = f" {unit}" if unit else ""
    value = f"{what} = {magnitude(mantissa, exponent)}{unit}"
    if mantissa != 0.0 and math.frexp(mantissa)[1] + exponent > 0:
        return f"{value} is beyond the largest floating-point number ({magnitude(LARGEST)}{unit})"
    return f"{value} is below the smallest positive floating-point number ({magnitude(SMALLEST)}{unit})"


def scaled(mantissa: float, exponent: int) -> float:
    """``mantissa·2**exponent`` as a float, or ``inf`` (with the sign) if it is beyond them."""
    try:
        return math.ldexp(mantissa, exponent)
    except OverflowError:
        return math.copysign(math.inf, mantissa)


@dataclass(frozen=True)
class NodalSolution:
    """Node displacements under a static force at the mass, kept scaled.

    The displacements under a unit force with every stiffness divided by ``2**exponent``
    are ``y·2**y_exp`` (so x = force·y·2**(y_exp − exponent)), and each edge's y(b) − y(a),
    in the order the edges were given, is ``stretch·2**stretch_exp``, found without
    cancellation where the solver can. Mantissas and exponents apart, so that the figures
    of a network too stiff or too soft for its displacements to be floats can be formed.
    """

    nodes: tuple[Hashable, ...]  # the free nodes, in the order of ``y``
    y: Any  # numpy array of mantissas
    y_exp: Any  # numpy array of exponents (int64)
    stretch: Any  # numpy array of mantissas, one per edge
    stretch_exp: Any  # numpy array of exponents (int64)
    exponent: int
    force: float = 1.0
    mass_index: int = 0
    unit: str = "N/m"

    def _y(self, i: int) -> tuple[float, int]:
        m, e = math.frexp(float(self.y[i]))
        return m, e + int(self.y_exp[i])

    @property
    def keq(self) -> float:
        """force / x_mass; :class:`UnsolvableError` if it is not a float."""
        m, e = self._y(self.mass_index)
        return _keq_from_compliance(m, e - self.exponent, self.unit)

    @property
    def mass_displacement(self) -> float:
        """x_mass (``inf`` if it is beyond the floats)."""
        return self._x(self.mass_index)

    def _x(self, i: int) -> float:
        m, e = self._y(i)
        mf, ef = math.frexp(self.force)
        return scaled(mf * m, ef + e - self.exponent)

    def displacement(self, node: Hashable) -> float:
        """A node's displacement; 0 for the fixed node or a node the solve did not include."""
        i = self.index.get(node)
        return 0.0 if i is None else self._x(i)

    @property
    def x(self) -> Any:
        """Every free node's displacement (m), ``inf`` where one is beyond the floats."""
        import numpy as np

        m, e = math.frexp(self.force)
        shift = np.clip(e + self.y_exp - self.exponent, -(2**14), 2**14).astype(np.int32)  # ldexp's own type
        with np.errstate(over="ignore", under="ignore"):
            return np.ldexp(m * self.y, shift)

    @property
    def index(self) -> dict[Hashable, int]:
        cached = self.__dict__.get("_index")
        if cached is None:
            cached = {n: i for i, n in enumerate(self.nodes)}
            object.__setattr__(self, "_index", cached)
        return cached


class _Inexact(Exception):
    """SuperLU could not solve the scaled system to full precision."""


@dataclass
class _Net:
    """The edges by node index: the mass is 0, the fixed node -1."""

    nodes: list[Hashable]
    iu: list[int]
    iv: list[int]
    ks: list[float]
    unit: str

    @classmethod
    def build(
        cls, edges: Sequence[tuple[Hashable, Hashable, float]], mass: Hashable, ground: Hashable, unit: str
    ) -> _Net:
        index: dict[Hashable, int] = {mass: 0}
        iu: list[int] = []
        iv: list[int] = []
        for a, b, _ in edges:
            iu.append(-1 if a == ground else index.setdefault(a, len(index)))
            iv.append(-1 if b == ground else index.setdefault(b, len(index)))
        return cls(list(index), iu, iv, [e[2] for e in edges], unit)

    def span(self) -> str:
        """The range of the stiffnesses, for a message."""
        loaded = [k for k in self.ks if k > 0.0]
        lo, hi = (min(loaded), max(loaded)) if loaded else (0.0, 0.0)
        return f"from {lo!r} to {hi!r} {self.unit}"


def _exponent(lo: float, hi: float, count: int) -> tuple[int, bool]:
    """E to divide stiffnesses from ``lo`` to ``hi`` by 2**E, and whether the smallest then
    lose precision (scaled below the normal floats).

    E is the middle of the two exponents, so that the scaled stiffnesses and the scaled
    displacements (between 2**E / (count·hi) and count·2**E / lo) stay within the floats;
    but never so low that ``count`` springs of the largest could add up beyond them.
    """
    e_lo, e_hi = math.frexp(lo)[1], math.frexp(hi)[1]
    exponent = max((e_lo + e_hi) // 2, e_hi + count.bit_length() + 2 - sys.float_info.max_exp)
    return exponent, math.ldexp(lo, -exponent) < _NORMAL


def _keq_from_conductance(g: float, exponent: int, unit: str) -> float:
    """keq = g·2**exponent, or the reason it is not a float."""
    keq = scaled(g, exponent)
    if not 0.0 < keq < math.inf:
        raise UnsolvableError(beyond("keq", g, exponent, unit))
    return keq


def _keq_from_compliance(y: float, exponent: int, unit: str) -> float:
    """keq = 1 / (y·2**exponent), or the reason it is not a float."""
    if not 0.0 < y < math.inf:
        raise UnsolvableError(f"the nodal solve found no displacement of the mass (y = {y!r})")
    m, e = math.frexp(y)
    return _keq_from_conductance(1.0 / m, -exponent - e, unit)


def keq(
    edges: Sequence[tuple[Hashable, Hashable, float]], mass: Hashable, ground: Hashable, *, unit: str = "N/m"
) -> float:
    """The stiffness felt at ``mass``: force / displacement under a unit force.

    Raises :class:`UnsolvableError` if keq is not a float (beyond 1.8e308, below 4.9e-324),
    saying which, or if the solve cannot find it to full precision, saying why.
    """
    net = _Net.build(edges, mass, ground, unit)
    if len(net.nodes) <= ELIMINATION_NODES:
        return _eliminated(net, back=False)[0]
    try:
        y, y_exp, _, _, exponent = _sparse(net, stretch=False)
    except _Inexact:
        if len(net.nodes) > FALLBACK_NODES:
            raise _imprecise(net) from None
        return _eliminated(net, back=False)[0]
    return _keq_from_compliance(float(y[0]), int(y_exp[0]) - exponent, unit)


def keq_indexed(nodes: int, iu: Any, iv: Any, ks: Any, *, unit: str = "N/m") -> float:
    """:func:`keq` of edges given by node index (NumPy arrays): the mass is node 0, the
    fixed node -1, the others 1 … ``nodes`` − 1. No dict pass over the edges: for the
    array engine (:mod:`springnet.engine`) and its 10^6-spring cores."""
    import numpy as np

    small = nodes <= FALLBACK_NODES
    # Lists where the elimination may iterate them; else the arrays (_sparse takes either).
    iu, iv, ks = (iu, iv, ks) if not small else (np.asarray(c).tolist() for c in (iu, iv, ks))
    net = _Net(list(range(nodes)), iu, iv, ks, unit)
    if nodes <= ELIMINATION_NODES:
        return _eliminated(net, back=False)[0]
    try:
        y, y_exp, _, _, exponent = _sparse(net, stretch=False)
    except _Inexact:
        if not small:
            raise _imprecise(net) from None
        return _eliminated(net, back=False)[0]
    return _keq_from_compliance(float(y[0]), int(y_exp[0]) - exponent, unit)


def solve(
    edges: Sequence[tuple[Hashable, Hashable, float]],
    mass: Hashable,
    ground: Hashable,
    force: float = 1.0,
    *,
    unit: str = "N/m",
) -> NodalSolution:
    """Displacements of every node of ``edges`` under ``force`` at ``mass``.

    ``edges`` are (a, b, k) springs between nodes, ``ground`` the fixed node. Every node must
    be joined to ``ground`` through the springs (else K is singular): the caller keeps to
    the part of the network that holds the mass. Raises :class:`UnsolvableError` as
    :func:`keq` does.
    """
    import numpy as np

    net = _Net.build(edges, mass, ground, unit)
    if len(net.nodes) > ELIMINATION_NODES:
        try:
            y, y_exp, stretch, stretch_exp, exponent = _sparse(net, stretch=True)
        except _Inexact:
            if len(net.nodes) > FALLBACK_LOADS_NODES:
                raise _imprecise(net) from None
        else:
            keq = _keq_from_compliance(float(y[0]), int(y_exp[0]) - exponent, unit)
            if len(net.nodes) > FALLBACK_LOADS_NODES or max(net.ks) <= STIFF_RATIO * keq:
                return NodalSolution(tuple(net.nodes), y, y_exp, stretch, stretch_exp, exponent, force, 0, unit)
    _, y_pairs, stretch_pairs, exponent = _eliminated(net, back=True)
    return NodalSolution(
        nodes=tuple(net.nodes),
        y=np.array([m for m, _ in y_pairs], dtype=np.float64),
        y_exp=np.array([e for _, e in y_pairs], dtype=np.int64),
        stretch=np.array([m for m, _ in stretch_pairs], dtype=np.float64),
        stretch_exp=np.array([e for _, e in stretch_pairs], dtype=np.int64),
        exponent=exponent,
        force=force,
        unit=unit,
    )


def _vanished(net: _Net) -> UnsolvableError:
    return UnsolvableError(
        "keq is too small for floating-point numbers: springs in series combine to less than the "
        f"smallest positive one ({magnitude(SMALLEST)} {net.unit})"
    )


def _imprecise(net: _Net) -> UnsolvableError:
    loaded = [k for k in net.ks if k > 0.0]
    if loaded and _exponent(min(loaded), max(loaded), len(net.ks))[1]:
        return _too_far_apart(net)
    return UnsolvableError(
        f"the nodal solve cannot reach full precision: a network of {len(net.ks)} springs, {net.span()}, "
        "is too ill-conditioned for the sparse floating-point solve and too large to eliminate node by node"
    )


def _too_far_apart(net: _Net) -> UnsolvableError:
    return UnsolvableError(
        f"the stiffnesses, {net.span()}, are too far apart to solve in floating point: "
        "scaled to keep the largest in range, the smallest fall below the floats"
    )


Record = tuple[int, list[tuple[int, float, float]], float, float, float]  # v, shares, g_v, its share, d_v


def _eliminated(net: _Net, *, back: bool) -> tuple[float, list[Pair], list[Pair], int]:
    """keq by eliminating every node but the mass; and with ``back``, the scaled
    displacements and each edge's stretch (:func:`_substitute`). Returns (keq, y, stretch,
    exponent).

    For the stretches the elimination runs again. A stretch is found from the balance of
    forces at whichever end goes first, to the precision of the forces there (with those
    that the nodes gone before it left on it): a stiff spring that carries 1e-281 N between
    a node that carries 1e-281 N and one that carries the whole 1 N is right to 1e-297 N
    from the first and to 1e-16 N from the second. So each run after the first takes the
    nodes in order of the forces through them as the run before found them, the quietest
    first, by minimum degree among nodes within a factor of 16, until the order holds
    (two or three runs; at most :data:`PASSES`).
    """
    n = len(net.nodes)
    loaded = [k for k in net.ks if k > 0.0]
    if not loaded:
        raise _vanished(net)
    exponent, lossy = _exponent(min(loaded), max(loaded), len(net.ks))
    adj: list[dict[int, float]] = [{} for _ in range(n)]
    g = [0.0] * n  # each node's spring to the fixed node
    weights = [math.ldexp(k, -exponent) for k in net.ks]
    for a, b, c in zip(net.iu, net.iv, weights, strict=True):
        if a == b:
            continue
        if a < 0:
            g[b] += c
        elif b < 0:
            g[a] += c
        else:
            row = adj[a]
            row[b] = adj[b][a] = row.get(b, 0.0) + c
    reduced = [dict(row) for row in adj] if back else adj
    grounded = list(g) if back else g
    everyone = range(1, n)
    records = _eliminate(reduced, grounded, everyone)
    conductance = grounded[0]
    # An absolute error δ in any spring moves keq by δ at most (∂keq/∂k = (δ_k/x_mass)² ≤ 1):
    # springs scaled below the normal floats cost nothing unless keq is near them.
    if lossy and conductance < 2.0**-969 * len(net.ks):
        raise _too_far_apart(net)
    if conductance == 0.0:  # springs of 0 N/m (results below the floats) cut the mass off
        raise _vanished(net)
    keq = _keq_from_conductance(conductance, exponent, net.unit)
    if not back:
        return keq, [], [], exponent
    order: list[int] | None = None
    for run in range(1, PASSES + 1):
        m, e = math.frexp(conductance)
        mass: Pair = (1.0 / m, -e)  # y_mass = 1 / (keq / 2**E)
        y, up = _substitute(records, {0: mass}.__getitem__, _never)
        y[0] = mass
        stretch = _stretches(net.iu, net.iv, y.__getitem__, up)
        if run == PASSES:
            break
        loudness = [-(2**31)] * n  # log2 of the largest force through each node, roughly
        for a, b, c, (m, e) in zip(net.iu, net.iv, weights, stretch, strict=True):
            if m and c:
                level = math.frexp(c)[1] + e
                for node in (a, b):
                    if node >= 0 and level > loudness[node]:
                        loudness[node] = level
        rank = [level // 4 for level in loudness]
        if rank == order:  # the order these stretches came from: they are final
            break
        order = rank
        reduced, grounded = [dict(row) for row in adj], list(g)
        records = _eliminate(reduced, grounded, everyone, rank)
        conductance = grounded[0]
    return keq, [y[v] for v in range(n)], stretch, exponent


def _never(a: int, b: int) -> Pair:
    raise AssertionError("every node but the mass was eliminated")


def _eliminate(adj: Any, g: Any, candidates: Iterable[int], rank: Sequence[int] | None = None) -> list[Record]:
    """Eliminate the ``candidates`` (never the mass, 0) from ``adj`` (node → {node: k})
    and ``g`` (node → k to the fixed node), lists or dicts, changed in place: the lowest
    ``rank`` first, and among equals the least degree (the least fill). Returns the
    records for back substitution."""
    level = rank if rank is not None else None
    heap = [(level[v] if level else 0, len(adj[v]), v) for v in candidates]
    heapq.heapify(heap)
    waiting = {v for _, _, v in heap}
    records: list[Record] = []
    while heap:
        _, degree, v = heapq.heappop(heap)
        row = adj[v]
        if v not in waiting or len(row) != degree:  # a stale entry: a newer one is in the heap
            continue
        waiting.discard(v)
        items = list(row.items())
        gv = g[v]
        total = math.fsum([gv, *row.values()])
        # Each spring's share c / d_v, or 0 where the share is below the normal floats
        # and c·x / d_v must be formed by exponents (_part): a 1e300 spring beside a
        # 1e-300 one keeps the 1e-300 that goes on through it.
        shares = [(u, c, _share(c, total)) for u, c in items]
        to_ground = _share(gv, total)
        # Star to mesh: k_uw += k_uv·k_vw / d_v, and k_u,ground += k_uv·k_v,ground / d_v.
        for i, (u, cu) in enumerate(items):
            ru = adj[u]
            del ru[v]
            if gv:
                g[u] += cu * to_ground if to_ground else _part(cu, gv, total)
            for w, cw, pw in shares[i + 1 :]:
                ru[w] = adj[w][u] = ru.get(w, 0.0) + (cu * pw if pw else _part(cu, cw, total))
        for u, _ in items:
            if u in waiting:
                heapq.heappush(heap, (level[u] if level else 0, len(adj[u]), u))
        adj[v] = {}
        records.append((v, shares, gv, to_ground, total))
    return records


def _ratio(c: float, total: float) -> Pair:
    mc, ec = math.frexp(c)
    mt, et = math.frexp(total)
    return (mc / mt, ec - et) if total > 0.0 else (0.0, 0)


def _sum(terms: list[Pair]) -> Pair:
    """The sum, correctly rounded, normalized to a mantissa in [0.5, 1)."""
    top = max((e for m, e in terms if m), default=None)
    if top is None:
        return (0.0, 0)
    m, e = math.frexp(math.fsum([math.ldexp(m, e - top) for m, e in terms]))
    return (m, e + top) if m else (0.0, 0)


def _substitute(
    records: list[Record], known: Callable[[int], Pair], known_up: Callable[[int, int], Pair]
) -> tuple[dict[int, Pair], Callable[[int, int], Pair]]:
    """Back substitution through ``records``: the eliminated nodes' scaled displacements,
    and ``up(a, b)`` = y(a) − y(b) for any two nodes the elimination joined, as (mantissa,
    exponent) pairs: a displacement or a stretch below the floats (1e-600 where a 1e300
    spring carries 1e-300) still gives its spring's force. ``known`` gives the nodes left
    standing, and ``known_up`` the difference of two of them."""
    position = {v: i for i, (v, *_) in enumerate(records)}
    y: dict[int, Pair] = {}
    rise: dict[int, dict[int, Pair]] = {}  # rise[v][w] = y(w) − y(v), w eliminated after v

    def value(u: int) -> Pair:
        return y[u] if u in position else known(u)

    def up(a: int, b: int) -> Pair:
        pa, pb = position.get(a), position.get(b)
        if pa is None and pb is None:
            return known_up(a, b)
        if pb is not None and (pa is None or pb < pa):
            return rise[b][a]
        m, e = rise[a][b]
        return (-m, e)

    for v, shares, gv, _, total in reversed(records):
        parts = [(u, _ratio(c, total)) for u, c, _ in shares if c]
        y[v] = _sum([(value(u)[0] * r, value(u)[1] + er) for u, (r, er) in parts])
        ground = _ratio(gv, total)
        # y(u) − y(v) = Σ_w p_w·(y(u) − y(w)) + p_ground·y(u): from the stretches of the
        # springs beside it, not as the difference of two nearly equal displacements.
        row: dict[int, Pair] = {}
        for u, _, _ in shares:
            yu = value(u)
            terms = [(yu[0] * ground[0], yu[1] + ground[1])]
            for w, (r, er) in parts:
                if w != u:
                    d, ed = up(u, w)
                    terms.append((d * r, ed + er))
            row[u] = _sum(terms)
        rise[v] = row
    return y, up


def _stretches(
    iu: Sequence[int], iv: Sequence[int], value: Callable[[int], Pair], up: Callable[[int, int], Pair]
) -> list[Pair]:
    """Each edge's y(b) − y(a)."""
    out: list[Pair] = []
    for a, b in zip(iu, iv, strict=True):
        if a == b:
            out.append((0.0, 0))
        elif a < 0:
            out.append(value(b))
        elif b < 0:
            m, e = value(a)
            out.append((-m, e))
        else:
            out.append(up(b, a))
    return out


def _share(c: float, total: float) -> float:
    """c / total, if that is a normal float; else 0 (and :func:`_part` does the work)."""
    if total <= 0.0:
        return 0.0
    p = c / total
    return p if p >= _NORMAL else 0.0


def _part(x: float, c: float, total: float) -> float:
    """x·c / total for 0 ≤ c ≤ total, by exponents: c / total may be below the floats
    when x·c / total is not. 0 when ``total`` is (a node whose springs all vanished)."""
    if total <= 0.0:
        return 0.0
    mx, ex = math.frexp(x)
    mc, ec = math.frexp(c)
    mt, et = math.frexp(total)
    return math.ldexp(mx * mc / mt, ex + ec - et)


def _sparse(net: _Net, *, stretch: bool) -> tuple[Any, Any, Any, Any, int]:
    """The scaled displacements by SuperLU with refinement, and with ``stretch`` each
    edge's stretch, as mantissa and exponent arrays: (y, y_exp, stretch, stretch_exp,
    exponent). :class:`_Inexact` if refinement does not converge.

    Nodes held together by springs far stiffer than those that join them to the rest (a
    near-rigid link of 1e20 N/m in a grid of 1e3: 1e20 + 1e3 − 1e20 is 0 in floats)
    would cancel in the factors: all but one of each such part are eliminated first, by
    the star-mesh transform (:func:`_eliminate`, :func:`_rigid_parts`), and SuperLU
    solves what they leave.
    """
    import numpy as np

    n = len(net.nodes)
    iu = np.array(net.iu, dtype=np.int64)
    iv = np.array(net.iv, dtype=np.int64)
    k = np.array(net.ks, dtype=np.float64)
    loaded = k[k > 0.0]
    if not loaded.size:
        raise _Inexact
    exponent, lossy = _exponent(float(loaded.min()), float(loaded.max()), len(k))
    if lossy:
        raise _Inexact
    w = np.ldexp(k, -exponent)
    fu, fv = iu >= 0, iv >= 0
    ua, va = np.maximum(iu, 0), np.maximum(iv, 0)
    # The parts held rigid, level by level (a 1e157 link to a part held by 1e164 springs,
    # all joined to the rest by springs of 1), eliminated in Python: only the springs
    # that touch them are taken out of the arrays, and the star-mesh springs put in.
    ru, rv, rw = iu, iv, w
    gone = np.zeros(n, dtype=bool)
    records: list[Record] = []
    spread = float(loaded.max()) > float(loaded.min()) / STIFF_SPRING
    while spread:
        ends = _rigid_parts(n, ru, rv, rw)
        if not ends.size:
            break
        gone[ends] = True
        if int(gone.sum()) > STIFF_NODES:
            raise _Inexact
        touching = gone[np.maximum(ru, 0)] & (ru >= 0) | gone[np.maximum(rv, 0)] & (rv >= 0)
        fill: list[tuple[int, int, float]] = []
        records += _eliminate_parts(ends, ru[touching], rv[touching], rw[touching], fill)
        extra = np.array(fill, dtype=np.float64).reshape(-1, 3)
        ru = np.concatenate([ru[~touching], extra[:, 0].astype(np.int64)])
        rv = np.concatenate([rv[~touching], extra[:, 1].astype(np.int64)])
        rw = np.concatenate([rw[~touching], extra[:, 2]])
    if not records:
        y, shift = _refined(n, iu, iv, w)
        y_exp = np.full(n, -shift, dtype=np.int64)
        if not stretch:
            return y.astype(np.float64), y_exp, None, None, exponent
        with np.errstate(all="ignore"):
            rise = (np.where(fv, y[va], 0) - np.where(fu, y[ua], 0)).astype(np.float64)
        return y.astype(np.float64), y_exp, rise, np.full(len(k), -shift, dtype=np.int64), exponent
    stays = ~gone
    new = np.cumsum(stays) - 1  # new[node]: its place among those left
    left, shift = _refined(
        int(stays.sum()),
        np.where(ru >= 0, new[np.maximum(ru, 0)], -1),
        np.where(rv >= 0, new[np.maximum(rv, 0)], -1),
        rw,
    )
    full = np.zeros(n, dtype=np.longdouble)  # y·2**shift of the nodes left; 0 for the others
    full[stays] = left

    def pair(value: Any) -> Pair:
        m, e = math.frexp(float(value))
        return m, e - shift

    y_pairs, up = _substitute(records, lambda v: pair(full[v]), lambda a, b: pair(full[a] - full[b]))
    y_m, y_e = np.frexp(full.astype(np.float64))
    y_e = y_e.astype(np.int64) - shift
    for v, (m, e) in y_pairs.items():
        y_m[v], y_e[v] = m, e
    if not stretch:
        return y_m, y_e, None, None, exponent
    with np.errstate(all="ignore"):
        rise = (np.where(fv, full[va], 0) - np.where(fu, full[ua], 0)).astype(np.float64)
    rise_m, rise_e = np.frexp(rise)
    rise_e = rise_e.astype(np.int64) - shift
    at_gone = np.flatnonzero(gone[ua] & fu | gone[va] & fv)  # the input springs at an eliminated node
    ends_of = _stretches(iu[at_gone].tolist(), iv[at_gone].tolist(), lambda v: y_pairs.get(v) or pair(full[v]), up)
    for e, (m, x) in zip(at_gone.tolist(), ends_of, strict=True):
        rise_m[e], rise_e[e] = m, x
    return y_m, y_e, rise_m, rise_e, exponent


def _eliminate_parts(ends: Any, iu: Any, iv: Any, w: Any, fill: list[tuple[int, int, float]]) -> list[Record]:
    """Eliminate the nodes ``ends`` from the springs (iu, iv, w) that touch them, by the
    star-mesh transform; the springs it leaves between the other nodes (and to the fixed
    node, -1) go to ``fill``. Returns the records for back substitution."""
    gone = set(ends.tolist())
    adj: dict[int, dict[int, float]] = {v: {} for v in gone}
    g: dict[int, float] = dict.fromkeys(gone, 0.0)
    for a, b, c in zip(iu.tolist(), iv.tolist(), w.tolist(), strict=True):
        if a == b:
            continue
        if a < 0 or b < 0:
            node = b if a < 0 else a
            g[node] += c
            continue
        for p in (a, b):
            if p not in adj:
                adj[p], g[p] = {}, 0.0
        row = adj[a]
        row[b] = adj[b][a] = row.get(b, 0.0) + c
    records = _eliminate(adj, g, sorted(gone))
    fill += [(a, b, c) for a, row in adj.items() if a not in gone for b, c in row.items() if a < b]
    fill += [(a, -1, c) for a, c in g.items() if a not in gone and c > 0.0]
    return records


def _rigid_parts(n: int, iu: Any, iv: Any, w: Any) -> Any:
    """The nodes to eliminate before SuperLU: all but one (the mass, if it is one of them)
    of each part held together by springs more than 1 / STIFF_SPRING times stiffer than
    all the springs that join the part to the rest and to the fixed node together.

    A spring is loose if it is STIFF_SPRING of the stiffest spring at either of its ends;
    the parts are what the other springs join. O(n), in NumPy.
    """
    import numpy as np
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    fu, fv = iu >= 0, iv >= 0
    ua, va = np.maximum(iu, 0), np.maximum(iv, 0)
    stiffest = np.zeros(n)
    np.maximum.at(stiffest, iu[fu], w[fu])
    np.maximum.at(stiffest, iv[fv], w[fv])
    inner = fu & fv & (iu != iv)
    tight = inner & (w >= STIFF_SPRING * stiffest[ua]) & (w >= STIFF_SPRING * stiffest[va])
    graph = coo_matrix((np.ones(int(tight.sum())), (iu[tight], iv[tight])), shape=(n, n))
    count, part = connected_components(graph, directed=False)
    pu, pv = part[ua], part[va]
    # What joins each part to the rest (and to the fixed node), and the weakest spring within.
    crossing = (fu & fv & (pu != pv)) | (fu != fv)
    outside = np.bincount(pu[crossing & fu], w[crossing & fu], count) + np.bincount(
        pv[crossing & fv], w[crossing & fv], count
    )
    weakest = np.full(count, np.inf)
    np.minimum.at(weakest, pu[tight], w[tight])
    rigid = weakest * STIFF_SPRING > outside  # (a single node's part has no spring within: inf)
    rigid &= np.bincount(part, minlength=count) > 1
    if not rigid.any():
        return np.zeros(0, dtype=np.int64)
    nodes = np.flatnonzero(rigid[part])
    # One node of each part stays: the mass where it is in one, else the part's first.
    first = np.full(count, -1)
    first[part[nodes[::-1]]] = nodes[::-1]
    first[part[0]] = 0
    return nodes[first[part[nodes]] != nodes]


def _refined(n: int, iu: Any, iv: Any, w: Any) -> tuple[Any, int]:
    """The displacements (long double) under a force of 2**m at node 0, and m, by a sparse
    factorisation of K and iterative refinement; :class:`_Inexact` if refinement does not
    converge.

    K is factored by CHOLMOD's sparse Cholesky where cvxopt is installed (K is symmetric
    positive definite; its supernodes make the 10^6-spring grid's factors 3 times quicker to
    find than SuperLU's), else, or if that fails or its refinement does not converge, by
    SuperLU, as before. Either factorisation only starts the refinement: the answer is what
    the springs' own residuals in long double converge to.

    The force is as large as the displacements allow (the largest near 2**1000): the
    residuals are forces, and a force below the floats (a 1e-300 spring's share of a 1 N
    load) would vanish from them, and the stretch it gives with it.
    """
    cholesky = _cholesky(n, iu, iv, w) if CHOLESKY else None
    if cholesky is not None:
        try:
            return _refine(n, iu, iv, w, cholesky)
        except _Inexact:
            pass  # SuperLU's pivots may hold what the Cholesky factors could not
    return _refine(n, iu, iv, w, _superlu(n, iu, iv, w))


def _cholesky(n: int, iu: Any, iv: Any, w: Any) -> Callable[[Any], Any] | None:
    """K⁻¹·b by CHOLMOD's supernodal Cholesky factors (cvxopt's), with its minimum-degree
    ordering; None if cvxopt is not installed or the factorisation fails (K not positive
    definite in floats: some k vanish beside others)."""
    import numpy as np

    try:
        import cvxopt
        from cvxopt import cholmod
    except ImportError:
        return None
    apart = iu != iv  # a spring from a node to itself adds nothing to K
    fu, fv = (iu >= 0) & apart, (iv >= 0) & apart
    inner = fu & fv
    diagonal = np.bincount(iu[fu], w[fu], n) + np.bincount(iv[fv], w[fv], n)
    rows = np.concatenate([np.arange(n), np.maximum(iu[inner], iv[inner])])
    cols = np.concatenate([np.arange(n), np.minimum(iu[inner], iv[inner])])
    try:
        # The lower triangle, duplicates summed; CHOLMOD's own options (cvxopt's defaults).
        stiffness = cvxopt.spmatrix(np.concatenate([diagonal, -w[inner]]), rows, cols, (n, n))
        factors = cholmod.symbolic(stiffness)
        cholmod.numeric(stiffness, factors)
    except Exception:  # ArithmeticError where K is not positive definite; any other: SuperLU's turn
        return None

    def solve(b: Any) -> Any:
        x = cvxopt.matrix(np.asarray(b, dtype=np.float64))
        cholmod.solve(factors, x)
        return np.asarray(x).reshape(-1)

    return solve


def _superlu(n: int, iu: Any, iv: Any, w: Any) -> Callable[[Any], Any]:
    """K⁻¹·b by SuperLU, with the minimum-degree ordering of Kᵀ + K; :class:`_Inexact` if K
    is singular in floats."""
    import numpy as np
    from scipy.sparse import coo_matrix
    from scipy.sparse.linalg import splu

    fu, fv = iu >= 0, iv >= 0
    both = fu & fv
    rows = np.concatenate([iu[fu], iv[fv], iu[both], iv[both]])
    cols = np.concatenate([iu[fu], iv[fv], iv[both], iu[both]])
    data = np.concatenate([w[fu], w[fv], -w[both], -w[both]])
    # Duplicates (the diagonal's terms) are summed as the matrix is built.
    stiffness = coo_matrix((data, (rows, cols)), shape=(n, n)).tocsc()
    try:
        lu = splu(stiffness, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
    except RuntimeError:  # "Factor is exactly singular": some k vanish beside others in floats
        raise _Inexact from None
    solve: Callable[[Any], Any] = lu.solve
    return solve


def _refine(n: int, iu: Any, iv: Any, w: Any, solve: Callable[[Any], Any]) -> tuple[Any, int]:
    """:func:`_refined` with the factors of K given, as ``solve(b)`` = K⁻¹·b."""
    import numpy as np

    fu, fv = iu >= 0, iv >= 0
    ua, va = np.maximum(iu, 0), np.maximum(iv, 0)
    unit = np.zeros(n)
    unit[0] = 1.0
    with np.errstate(all="ignore"):  # non-finite results are caught below
        first = solve(unit)
        if not 0.0 < float(first[0]) < math.inf:
            raise _Inexact
        shift = min(960, 1000 - math.frexp(float(np.max(np.abs(first))))[1])
        y = np.ldexp(first, shift).astype(np.longdouble)
        rhs = np.zeros(n, dtype=np.longdouble)
        rhs[0] = math.ldexp(1.0, shift)
        # The residual spring by spring, k·(y_a − y_b): the difference of two nearly equal
        # displacements is exact, where K·y would cancel large terms and lose what matters.
        wl = w.astype(np.longdouble)
        held = np.bincount(iu[fu], w[fu], n) + np.bincount(iv[fv], w[fv], n)  # Σ k at each node
        floor = 16.0 * float(np.finfo(np.longdouble).eps)  # the rounding of y, relative
        # The last correction's size, relative to the largest y, and its ratio to the one before.
        settled, last, ratio = False, math.nan, math.nan
        for round_ in range(MAX_REFINEMENTS + 1):
            flow = wl * (np.where(fu, y[ua], 0) - np.where(fv, y[va], 0))
            residual = rhs.copy()
            np.subtract.at(residual, iu[fu], flow[fu])
            np.add.at(residual, iv[fv], flow[fv])
            if settled:
                if _balanced(n, iu, iv, flow, residual, rhs, y, held, floor):
                    break
                if ratio > 0.5:  # corrections too small to matter that leave the forces unbalanced
                    raise _Inexact  # and do not shrink: K's factors cannot hold a stiff part
            if round_ == MAX_REFINEMENTS:
                raise _Inexact
            step = solve(residual.astype(np.float64))
            size = float(np.max(np.abs(step))) / float(np.max(np.abs(y)))
            ratio = size / last if last > 0.0 else math.nan
            if round_ >= 3 and ratio >= 1.0 and size > SETTLED:
                raise _Inexact  # the corrections have stopped shrinking short of full precision
            settled = size <= SETTLED or (ratio <= 0.5 and size * ratio / (1.0 - ratio) <= SETTLED)
            last = size
            y += step
            if not 0.0 < float(y[0]) < math.inf:
                raise _Inexact
        if not np.all(np.isfinite(y.astype(np.float64))):
            raise _Inexact
    return y, shift


def _balanced(n: int, iu: Any, iv: Any, flow: Any, residual: Any, rhs: Any, y: Any, held: Any, floor: float) -> bool:
    """Whether the forces balance at every node to CONVERGED of the forces there (what a
    change of CONVERGED in each spring would leave), give or take the rounding of y.

    A small correction is not enough: where the factors of K cannot hold a stiff part (a
    1e157 spring whose ends are joined to the rest by springs of 1), the corrections stay
    tiny while the answer stays wrong, every force through the part unbalanced.
    """
    import numpy as np

    fu, fv = iu >= 0, iv >= 0
    size = np.abs(flow).astype(np.float64)
    through = np.bincount(iu[fu], size[fu], n) + np.bincount(iv[fv], size[fv], n) + np.abs(rhs).astype(np.float64)
    left = np.abs(residual).astype(np.float64) - CONVERGED * through
    # left ≤ floor·Σk·|y|, divided through by |y| (their product may be beyond the floats).
    return bool(np.all((left <= 0.0) | (left / np.abs(y).astype(np.float64) <= floor * held)))
