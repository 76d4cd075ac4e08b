"""Levers, and a spring's own mass: parts that tie nodes to one coordinate, or that move.

Levers. A lever is a rigid bar turning about a support, its pivot: each node on its arms
moves x = d·θ, d its signed distance from the pivot. A spring k between a node on the bar
and a support stores ½k(dθ)², so the springs, dampers and masses at its nodes act on the one
coordinate θ as k·d², c·d² and m·d², with the bar's own inertia J about the pivot. Referred
to the displacement x_m = d_m·θ of one node (the mass), a spring k at arm d counts
k·(d/d_m)², and J counts J/d_m².

One mass (:func:`reduce_levers`). Each lever's arm nodes, the mass and the support are
terminals. The springs between terminals are split into branches (joined through other
nodes); a branch from one terminal to the supports is reduced to one spring by the series
and parallel rules (:func:`springnet.reduce.reduce_system`). A lever whose arms but one (the
mass's node, if the mass is on it; else at most one arm that leads on into the network) hold
only such branches is then one spring at that node: each branch referred to it
(``lever`` steps, k·(d/d_hub)²). Until every lever is gone, or none can be taken so: then
what is left is solved exactly (:func:`_static`: the stiffness matrix over the coordinates,
every node on a lever replaced by d·θ, that is K' = Tᵀ K T, condensed to the mass by a
linear solve), one ``lever`` step. The solve is in rational arithmetic on the floats as given
for small systems (:data:`EXACT_MAX`), so nothing cancels; beyond, in floating point, and a
K' too ill-conditioned for that to be right to 1e-8 is refused (:data:`CONDITION_MAX`). A
spring between two nodes of one lever never stretches (within a rigid bar): it is left out,
with a note.

A spring's own mass m_s, by Rayleigh's method (:func:`equivalent_mass`): the network deflects
in the shape of its static deflection under a force at the mass (u = 1 at the mass), and a
spring whose ends move u_a and u_b has kinetic energy ½·(m_s/3)(u_a² + u_a·u_b + u_b²)·ẋ²:
m_s/3 at the mass for a spring from the mass to a support. Where the exact answer has a
closed form (the mass on one heavy spring to a support, other springs beside it), a note
gives it: the spring as a uniform bar, β·cot β = (m/m_s)·β² − k_p/k (β·tan β = m_s/m with
none beside it), ω = β·√(k/m_s).

Several masses (:func:`condense_constrained`): the massless springs are condensed onto the
terminals (masses, levers' nodes, heavy springs' ends) as :func:`springnet.condense.condense`
does; then each lever is one coordinate, its rotation θ (inertia Σ m·d² + J); each heavy
spring adds its stiffness and its consistent mass m_s/6·[[2, 1], [1, 2]] on its two ends,
which are coordinates of their own (kept, not condensed: exact for the model); coordinates
with no mass (a lever with nothing on it) are condensed statically. The modes of K' and M'
(:func:`constrained_modes`) are reported as displacements at each mass node, each node of a
lever that carries mass, and each node that carries a spring's mass (x = d·θ on a lever).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Any

from .errors import FieldError, FreeBodyError, NotSeriesParallelError, SpringnetError, UnsolvableError
from .graph import GROUND, Node, node_map, root_of
from .model import Lever, MultiMass, Note, Reduction, Spring, Step, System

#: Coordinates solved exactly (rational arithmetic) up to this many, when the factors hold at
#: most EXACT_FILL entries; in floating point beyond.
EXACT_MAX = 12
EXACT_FILL = 80
#: Beyond EXACT_MAX, a K' whose condition number is above this is refused (not solved to 1e-8).
CONDITION_MAX = 1e8
#: Coordinates solved densely up to this many; a sparse LU beyond.
DENSE_MAX = 1500
#: Several masses with levers or springs' own mass: at most this many coordinates (M is dense).
CONSTRAINED_MAX = 3000
#: Two lever ratios closer than this (relative) are one: a part they hold would float.
_SAME = 1e-12


def arm_map(levers: Iterable[Lever]) -> dict[str, tuple[int, float]]:
    """Each node on a lever: (the lever's position, its arm d)."""
    return {node: (j, d) for j, lever in enumerate(levers) for node, d in lever.arms}


def within(springs: Iterable[Spring], levers: Sequence[Lever]) -> list[tuple[Spring, Lever]]:
    """The springs (or dampers) whose two ends are nodes of one lever: they never stretch."""
    arm = arm_map(levers)
    out = []
    for s in springs:
        a, b = arm.get(s.a), arm.get(s.b)
        if a is not None and b is not None and a[0] == b[0] and s.a != s.b:
            out.append((s, levers[a[0]]))
    return out


def within_notes(system: System | MultiMass) -> list[Note | str]:
    """A note for each spring or damper left out because it joins two points of one lever."""
    notes: list[Note | str] = []
    for what, edges in (("spring", system.springs), ("damper", system.dampers)):
        for s, lever in within(edges, system.levers):
            notes.append(
                f"{what} {s.name} joins {s.a!r} and {s.b!r}, two points of lever {lever.name!r}: "
                "within a rigid bar it never stretches, and is left out"
            )
    return notes


class _Names:
    """Names for the springs made here and by the reductions called: P1, S1, N1, L1, …,
    skipping the input's own names."""

    def __init__(self, taken: Iterable[str]) -> None:
        self.taken = set(taken)
        self.count: dict[str, int] = {}
        self.made: dict[str, tuple[str, ...]] = {}  # each made spring's input springs

    def fresh(self, prefix: str, parts: Iterable[str]) -> str:
        count = self.count.get(prefix, 0) + 1
        while f"{prefix}{count}" in self.taken:
            count += 1
        self.count[prefix] = count
        name = f"{prefix}{count}"
        self.taken.add(name)
        self.made[name] = tuple(x for p in parts for x in self.inputs(p))
        return name

    def inputs(self, name: str) -> tuple[str, ...]:
        """The input's springs that ``name`` was made of (itself, if it is one)."""
        return self.made.get(name, (name,))


# The exact solve: node displacements under a unit force at the mass, with the levers'
# constraints.


@dataclass(frozen=True)
class Static:
    """The network under a unit force at the mass: keq, and each node's displacement
    relative to the mass's (``u(node)``: 1 at the mass, 0 at a support and at a node the
    mass does not move)."""

    keq: float
    coordinates: tuple[str, ...]  # a lever's name (its rotation θ) or a node's name
    place: Callable[[str], tuple[int, float] | None]  # node → (coordinate, coefficient)
    shape: Any  # each coordinate's value for x_mass = 1 (numpy array)
    moving: frozenset[int]  # the coordinates the mass moves
    idle: tuple[str, ...]  # springs that carry nothing (not joined to the mass)
    solve: Callable[[Any], Any]  # (K/2**shift)⁻¹·r over the moving coordinates (for the adjoint)
    order: tuple[int, ...]  # the moving coordinates, as ``solve`` takes them
    shift: int = 0

    def u(self, node: str) -> float:
        at = self.place(node)
        if at is None or at[0] not in self.moving:
            return 0.0
        return at[1] * float(self.shape[at[0]])


def _places(
    springs: Sequence[Spring], levers: Sequence[Lever], where: Callable[[str], Node], extra: Iterable[str] = ()
) -> tuple[list[str], Callable[[str], tuple[int, float] | None]]:
    """The coordinates (each lever's rotation, then each other node, in order of appearance)
    and each node's place among them."""
    arm = arm_map(levers)
    names = [lever.name for lever in levers]
    index: dict[Node, int] = {}
    for node in (*extra, *(n for s in springs for n in (s.a, s.b))):
        p = where(node)
        if p is not GROUND and p not in arm and p not in index:
            index[p] = len(names)
            names.append(str(p))

    def place(node: str) -> tuple[int, float] | None:
        p = where(node)
        if p is GROUND:
            return None
        if p in arm:
            j, d = arm[p]
            return j, d
        i = index.get(p)
        return None if i is None else (i, 1.0)

    return names, place


def _static(
    system: System, springs: Sequence[Spring], levers: Sequence[Lever], *, where: Callable[[str], Node] | None = None
) -> Static:
    """``system``'s mass under a unit force on ``springs`` with ``levers``: exact (a linear
    solve of K' = Tᵀ K T); :class:`FreeBodyError` when the mass is free."""
    import numpy as np

    if where is None:
        where = node_map(replace(system, springs=tuple(springs)))
    names, place = _places(springs, levers, where, (system.mass_node,))
    mass = place(system.mass_node)
    assert mass is not None
    edges: list[tuple[tuple[int, float] | None, tuple[int, float] | None, float, str]] = []
    for s in springs:
        if s.k == math.inf:
            continue
        pa, pb = place(s.a), place(s.b)
        if pa == pb or (pa is not None and pb is not None and pa[0] == pb[0]):
            continue  # a loop, or two points of one lever: nothing stretches
        edges.append((pa, pb, s.k, s.name))
    # The coordinates the mass moves: joined to it by springs.
    parent = list(range(len(names)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for pa, pb, _, _ in edges:
        if pa is not None and pb is not None:
            parent[find(pa[0])] = find(pb[0])
    root = find(mass[0])
    moving = [i for i in range(len(names)) if find(i) == root]
    live = [e for e in edges if (e[0] or e[1])[0] in moving]  # type: ignore[index]
    idle = tuple(s.name for s in springs if s.k != math.inf and s.name not in {e[3] for e in live})
    if _floats(live, mass[0]):
        raise _free(system)
    at = {c: i for i, c in enumerate(moving)}
    n = len(moving)
    m = at[mass[0]]
    shape = np.zeros(len(names))
    order = _ordering(n, live, at) if n <= EXACT_MAX else None
    if order is not None:
        # Exactly, in rational arithmetic on the floats as given: no rounding in K' (a spring
        # of 1e300 beside one of 1 keeps the 1), none in the elimination; keq rounded once.
        entries: dict[tuple[int, int], Fraction] = {}
        for pa, pb, k, _ in live:
            kf = Fraction(k)
            ends = [(at[p[0]], Fraction(p[1]) * sign) for p, sign in ((pa, 1), (pb, -1)) if p is not None]
            for i, ci in ends:
                for j, cj in ends:
                    entries[i, j] = entries.get((i, j), Fraction(0)) + kf * ci * cj
        exact = _Exact(n, entries, order)
        q = exact.solve({m: Fraction(mass[1])})
        compliance = Fraction(mass[1]) * q[m]
        if compliance <= 0:
            raise _free(system)
        keq: float = _float(1 / compliance)
        shape[moving] = [_float(x / compliance) for x in q]

        def exactly(r: Any) -> Any:
            found = exact.solve({i: Fraction(float(x)) for i, x in enumerate(r) if x})
            return np.array([_float(x) for x in found])

        solve: Callable[[Any], Any] = exactly
        shift = 0
    else:
        rows: list[int] = []
        cols: list[int] = []
        values: list[float] = []
        top = max(e[2] for e in live)
        shift = math.frexp(top)[1]  # every stiffness over 2**shift: no overflow on the way
        for pa, pb, k, _ in live:
            ks = math.ldexp(k, -shift)
            ends_f = [(at[p[0]], p[1], sign) for p, sign in ((pa, 1.0), (pb, -1.0)) if p is not None]
            for i, ai, si in ends_f:
                for j, aj, sj in ends_f:
                    rows.append(i)
                    cols.append(j)
                    values.append(ks * si * sj * ai * aj)
        if not levers:  # a plain network: nodal analysis, which is exact where a float K is not
            return _nodal(system, live, m, at, names, place, idle, (n, rows, cols, values, shift))
        solve = _factor(n, rows, cols, values, system)
        f = np.zeros(n)
        f[m] = mass[1]
        qf = solve(f)  # per unit force, stiffnesses over 2**shift
        x_mass = mass[1] * float(qf[m])
        if not (x_mass > 0.0 and math.isfinite(x_mass)):
            raise _free(system)
        keq = math.ldexp(1.0 / x_mass, shift) if 1.0 / x_mass < math.inf else math.inf
        shape[moving] = qf / x_mass
    if not 0.0 < keq < math.inf:
        raise UnsolvableError(
            f"keq is beyond the range of floating-point numbers ({keq!r} N/m)",
            file=system.file,
            line=system.line,
            field="springs",
        )
    return Static(keq, tuple(names), place, shape, frozenset(moving), idle, solve, tuple(moving), shift)


def _nodal(
    system: System,
    live: list[Any],
    m: int,
    at: dict[int, int],
    names: list[str],
    place: Callable[[str], tuple[int, float] | None],
    idle: tuple[str, ...],
    matrix: tuple[int, list[int], list[int], list[float], int],
) -> Static:
    """The static shape of a network with no lever by :func:`springnet.nodal.solve` (its
    scaled, refined solve); the float K' is factored only if the adjoint asks for it."""
    import numpy as np

    from . import nodal

    solution = nodal.solve([(at[pa[0]] if pa else -1, at[pb[0]] if pb else -1, k) for pa, pb, k, _ in live], m, -1)
    keq = solution.keq
    my, ey = math.frexp(float(solution.y[solution.index[m]]))
    ey += int(solution.y_exp[solution.index[m]])
    shape = np.zeros(len(names))
    moving = [c for c, i in sorted(at.items(), key=lambda item: item[1])]
    for node, i in solution.index.items():
        mi, ei = math.frexp(float(solution.y[i]))
        shape[moving[int(node)]] = nodal.scaled(mi / my, ei + int(solution.y_exp[i]) - ey)  # type: ignore[call-overload]
    factored: list[Callable[[Any], Any]] = []

    def solve(r: Any) -> Any:
        if not factored:
            factored.append(_factor(*matrix[:4], system))
        return factored[0](r)

    return Static(keq, tuple(names), place, shape, frozenset(moving), idle, solve, tuple(moving), matrix[4])


def _float(x: Fraction) -> float:
    """A rational as the nearest float; ±inf beyond them."""
    try:
        return float(x)
    except OverflowError:
        return math.inf if x > 0 else -math.inf


def _ordering(n: int, edges: list[Any], at: dict[int, int]) -> list[int] | None:
    """An elimination order that keeps the factors sparse (greedy minimum degree), or ``None``
    when even so they would hold more than :data:`EXACT_FILL` entries (too much work exactly)."""
    around: list[set[int]] = [set() for _ in range(n)]
    for pa, pb, _, _ in edges:
        if pa is not None and pb is not None and pa[0] != pb[0]:
            i, j = at[pa[0]], at[pb[0]]
            around[i].add(j)
            around[j].add(i)
    left = set(range(n))
    order = []
    fill = 0
    while left:
        k = min(left, key=lambda x: (len(around[x]), x))
        near = around[k]
        fill += len(near) + 1
        if fill > EXACT_FILL:
            return None
        for i in near:
            around[i] |= near - {i}
            around[i].discard(k)
        left.discard(k)
        order.append(k)
    return order


class _Exact:
    """Gaussian elimination of a symmetric positive definite K in rational arithmetic (sparse
    rows, in ``order``, no pivoting: every pivot is positive), kept to solve for any
    right-hand side."""

    def __init__(self, n: int, entries: dict[tuple[int, int], Fraction], order: list[int]) -> None:
        place = {old: new for new, old in enumerate(order)}  # eliminated in order: renumbered so
        self.place = place
        rows: list[dict[int, Fraction]] = [{} for _ in range(n)]
        for (i, j), v in entries.items():
            if v:
                rows[place[i]][place[j]] = v
        self.n = n
        self.upper: list[dict[int, Fraction]] = []  # row k of U, from its diagonal on
        self.lower: list[list[tuple[int, Fraction]]] = []  # the multipliers of column k
        for k in range(n):
            row = rows[k]
            pivot = row.get(k, Fraction(0))
            if pivot <= 0:
                raise UnsolvableError("the stiffness matrix with the levers is singular")
            upper = {j: v for j, v in row.items() if j >= k}
            below = []
            for i in [j for j in upper if j > k]:
                factor = rows[i].get(k)
                if not factor:
                    continue
                factor = factor / pivot
                below.append((i, factor))
                target = rows[i]
                for j, v in upper.items():
                    if j > k:
                        new = target.get(j, Fraction(0)) - factor * v
                        if new:
                            target[j] = new
                        else:
                            target.pop(j, None)
                target.pop(k, None)
            self.upper.append(upper)
            self.lower.append(below)

    def solve(self, rhs: dict[int, Fraction]) -> list[Fraction]:
        place = self.place
        y = [Fraction(0)] * self.n
        for i, v in rhs.items():
            y[place[i]] = v
        for k in range(self.n):
            if y[k]:
                for i, factor in self.lower[k]:
                    y[i] -= factor * y[k]
        x = [Fraction(0)] * self.n
        for k in reversed(range(self.n)):
            upper = self.upper[k]
            total = y[k] - sum((v * x[j] for j, v in upper.items() if j > k), Fraction(0))
            x[k] = total / upper[k]
        return [x[place[i]] for i in range(self.n)]


def _floats(edges: list[Any], start: int) -> bool:
    """Whether the part the mass is in can move with no spring stretched: each spring asks
    c_a·v_a = c_b·v_b (and 0 at a support); from v = 1 at the mass, do they all agree?"""
    value: dict[int, float] = {start: 1.0}
    around: dict[int, list[Any]] = {}
    for pa, pb, _, _ in edges:
        if pa is None or pb is None:
            return False  # a spring to a support: held
        around.setdefault(pa[0], []).append((pa[1], pb))
        around.setdefault(pb[0], []).append((pb[1], pa))
    stack = [start]
    while stack:
        i = stack.pop()
        for c, (j, cj) in around.get(i, ()):
            x = c * value[i]
            if j not in value:
                value[j] = x / cj
                stack.append(j)
            elif abs(cj * value[j] - x) > _SAME * max(abs(x), abs(cj * value[j])):
                return False
    return True


def _factor(n: int, rows: list[int], cols: list[int], values: list[float], system: System) -> Callable[[Any], Any]:
    """K⁻¹·r for the symmetric positive definite K given by its entries (duplicates add),
    with a round of iterative refinement; :class:`UnsolvableError` when K's condition number
    is above :data:`CONDITION_MAX` (the solve would be right to less than about 1e-8)."""
    import numpy as np
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    K = sp.csr_matrix((values, (rows, cols)), shape=(n, n))
    norm = float(abs(K).sum(axis=0).max())
    if n <= DENSE_MAX:
        import scipy.linalg as la
        from scipy.linalg import lapack

        dense = K.toarray()
        try:
            factors = la.cho_factor(dense, lower=False)
        except la.LinAlgError:
            raise _ill(system, math.inf) from None
        rcond = float(lapack.dpocon(factors[0], norm, uplo="U")[0])

        def base(r: Any) -> Any:
            return la.cho_solve(factors, r)

    else:
        lu = spla.splu(K.tocsc())
        base = lu.solve
        inverse = spla.LinearOperator((n, n), matvec=lu.solve, rmatvec=lu.solve, dtype=float)
        rcond = 1.0 / (norm * spla.onenormest(inverse))
    if not rcond * CONDITION_MAX >= 1.0:
        raise _ill(system, 1.0 / rcond if rcond > 0 else math.inf)
    del np

    def solve(r: Any) -> Any:
        x = base(r)
        return x + base(r - K @ x)

    return solve


def _ill(system: System, condition: float) -> UnsolvableError:
    return UnsolvableError(
        f"the network with its levers is too ill-conditioned to solve to full precision (condition number "
        f"{condition:.2g}; springnet solves it exactly up to {EXACT_MAX} coordinates, and in floating point "
        f"beyond up to a condition of {CONDITION_MAX:.0e})",
        file=system.file,
        line=system.line,
        field="springs",
    )


def _free(system: System) -> FreeBodyError:
    return FreeBodyError(
        "the mass is free: its levers and springs can move with no spring stretched; there is no natural frequency",
        file=system.file,
        line=system.line,
        field="springs",
    )


def static(system: System) -> Static:
    """The whole network of ``system`` (levers and all) under a unit force at the mass."""
    return _static(system, system.springs, system.levers, where=node_map(system))


# One mass: the reduction.


def _components(
    springs: Sequence[Spring], terminals: set[str], supports: set[str]
) -> list[tuple[list[int], set[Node]]]:
    """The springs in branches: those joined through nodes that are not terminals, each with
    the terminals it touches (:data:`GROUND` for a support), in order of first spring."""
    parent: dict[str, str] = {}

    def find(x: str) -> str:
        return str(root_of(parent, x))

    def inner(n: str) -> bool:
        return n not in terminals and n not in supports

    for s in springs:
        if inner(s.a) and inner(s.b):
            ra, rb = find(s.a), find(s.b)
            if ra != rb:
                parent[ra] = rb
    groups: dict[Any, tuple[list[int], set[Node]]] = {}
    for i, s in enumerate(springs):
        key: Any = find(s.a) if inner(s.a) else find(s.b) if inner(s.b) else ("edge", i)
        members, ends = groups.setdefault(key, ([], set()))
        members.append(i)
        for n in (s.a, s.b):
            if not inner(n):
                ends.add(GROUND if n in supports else n)
    return list(groups.values())


def reduce_levers(system: System, method: str = "auto") -> Reduction:
    """keq at the mass of a network with levers, with its steps (see the module's doc).

    ``method`` as :func:`springnet.reduce.reduce_system` takes it: ``nodal`` solves the
    whole network exactly in one ``lever`` step; ``series-parallel`` refuses a network the
    rules and the levers' referral cannot reduce (:class:`NotSeriesParallelError`).
    """
    from .reduce import parallel, reduce_system

    node_map(system)  # a rigid path from the mass to a support is an error here, at its own link
    supports = set(system.ground)
    g0 = system.ground[0]
    mass = system.mass_node
    names = _Names(s.name for s in system.springs)
    steps: list[Step] = []
    unused: list[str] = []
    methods: list[str] = []
    levers = list(system.levers)
    skip = {s.name for s, _ in within(system.springs, levers)}
    springs = [s for s in system.springs if s.name not in skip]
    unused += [s.name for s in system.springs if s.name in skip]

    def adopt(reduction: Reduction) -> str:
        """The steps of a reduction made here, its results renamed to names of their own."""
        renamed: dict[str, str] = {}
        for step in reduction.steps:
            parts = tuple(renamed.get(p, p) for p in step.springs)
            made = step.result
            if made is not None:
                renamed[made] = names.fresh(made[0], parts)
            steps.append(Step(step.rule, parts, renamed[made] if made is not None else None, step.k))
        unused.extend(x for u in reduction.unused for x in names.inputs(renamed.get(u, u)))
        if reduction.method not in methods:
            methods.append(reduction.method)
        return renamed.get(reduction.spring, reduction.spring)

    def sub(net: Sequence[Spring], at: str) -> System:
        return replace(system, springs=tuple(net), mass_node=at, levers=(), dampers=(), spring_masses=(), initial=None)

    if method == "nodal":
        found = _static(system, springs, levers)
        name = names.fresh("L", ())
        unused += list(found.idle)
        used = tuple(s.name for s in springs if s.name not in found.idle)
        steps = [Step("lever", used, name, found.keq)]
        return Reduction(found.keq, tuple(steps), _ordered(system, unused), "nodal+lever", spring=name)
    while True:
        arm = arm_map(levers)
        terminals = {*arm, mass}
        grounded: dict[str, list[Spring]] = {}  # each terminal's branches to the supports, reduced
        linked: set[Node] = set()  # terminals that lead on into the network
        kept: list[Spring] = []
        for members, ends in _components(springs, terminals, supports):
            live = ends - {GROUND}
            if not live or (len(live) == 1 and GROUND not in ends):  # detached, or hanging from one node
                unused.extend(x for i in members for x in names.inputs(springs[i].name))
                continue
            if len(live) > 1:
                linked |= live
                kept += [springs[i] for i in members]
                continue
            (t,) = live
            branch = [springs[i] for i in members]
            if len(branch) == 1 and branch[0].k != math.inf:
                spring = branch[0]
            else:
                reduction = reduce_system(sub(branch, str(t)), method)
                spring = Spring(adopt(reduction), str(t), g0, reduction.keq)
            grounded.setdefault(str(t), []).append(spring)
            kept.append(spring)
        for t, side in grounded.items():
            if len(side) > 1 and t != mass:  # springs side by side at a lever's node: one, to refer
                k = parallel([x.k for x in side])
                name = names.fresh("P", [x.name for x in side])
                steps.append(Step("parallel", tuple(x.name for x in side), name, k))
                kept = [x for x in kept if x not in side]
                grounded[t] = [Spring(name, t, g0, k)]
                kept += grounded[t]
        springs = kept
        chosen = None
        for j, lever in enumerate(levers):
            nodes = [n for n, _ in lever.arms]
            if mass in nodes:
                hub: str | None = mass
                if linked & (set(nodes) - {mass}):
                    continue
            else:
                on = [n for n in nodes if n in linked]
                if len(on) > 1:
                    continue
                hub = on[0] if on else None
            chosen = j, hub
            break
        if chosen is None:
            break
        j, hub = chosen
        lever = levers.pop(j)
        d = dict(lever.arms)
        for node, dn in lever.arms:
            if node == hub or node not in grounded:
                continue
            (spring,) = grounded[node]
            springs.remove(spring)
            if hub is None:  # a lever that holds nothing of the mass
                unused.extend(names.inputs(spring.name))
                continue
            ratio = dn / d[hub]
            k = spring.k * ratio * ratio  # (not **: a float's power raises beyond the floats)
            if not 0.0 < k < math.inf:
                raise UnsolvableError(
                    f"spring {spring.name} at arm {dn!r} m of lever {lever.name!r}, referred to {hub!r} at "
                    f"{d[hub]!r} m, is beyond the range of floating-point numbers ({k!r} N/m)",
                    file=system.file,
                    line=system.line,
                    field="levers",
                )
            name = names.fresh("L", (spring.name,))
            steps.append(Step("lever", (spring.name,), name, k))
            springs.append(Spring(name, hub, g0, k))
    if levers:
        if method == "series-parallel":
            raise NotSeriesParallelError(
                f"the levers ({', '.join(repr(lever.name) for lever in levers)}) join the network in more than one "
                "place each: the rules and the levers' referral cannot reduce it",
                file=system.file,
                line=system.line,
                field="levers",
            )
        found = _static(system, springs, levers)
        unused.extend(x for u in found.idle for x in names.inputs(u))
        used = tuple(s.name for s in springs if s.name not in found.idle)
        name = names.fresh("L", used)
        steps.append(Step("lever", used, name, found.keq))
        return Reduction(found.keq, tuple(steps), _ordered(system, unused), _method(steps, methods), spring=name)
    if not any(mass in (s.a, s.b) for s in springs):
        raise _free(system)
    reduction = reduce_system(sub(springs, mass), method)
    last = adopt(reduction)
    return Reduction(reduction.keq, tuple(steps), _ordered(system, unused), _method(steps, methods), spring=last)


def _method(steps: list[Step], methods: list[str]) -> str:
    """``series-parallel`` where the rules did something, ``nodal`` where a core was
    solved, and ``lever``: ``series-parallel+lever``, ``series-parallel+nodal+lever``, …"""
    parts = ["series-parallel"] if any(s.rule in ("parallel", "series", "dead-end") for s in steps) else []
    parts += [p for m in methods for p in m.split("+") if p == "nodal"]
    return "+".join(dict.fromkeys([*parts, "lever"]))


def _ordered(system: System, unused: list[str]) -> tuple[str, ...]:
    """The unused springs once each, in input order."""
    idle = set(unused)
    return tuple(s.name for s in system.springs if s.name in idle)


# One mass: the equivalent mass, and the exact frequency of a heavy spring.


@dataclass(frozen=True)
class Equivalent:
    """What moves with the mass: the equivalent mass at it (kg), the springs' share of it,
    and the notes that say how they were found."""

    mass: float
    springs: float | None  # the springs' own mass at the mass (Rayleigh), if any spring has mass
    extra: dict[str, float]
    notes: tuple[Note | str, ...]


def equivalent_mass(system: System, keq: float) -> Equivalent:
    """The mass, the lever's inertia J/d_m² (the lever the mass is on) and the springs' own
    mass by Rayleigh's method, at the mass; notes, and the exact frequency where there is one."""
    notes: list[Note | str] = []
    meq = system.mass
    arm = arm_map(system.levers)
    on = arm.get(system.mass_node)
    if on is not None:
        lever = system.levers[on[0]]
        d = on[1]
        referred = lever.inertia / d / d
        meq += referred
        if not meq < math.inf:
            raise UnsolvableError(
                f"lever {lever.name!r}'s inertia referred to the mass at {d!r} m, J/d_m², is beyond the range of "
                "floating-point numbers",
                file=system.file,
                line=system.line,
                field="levers",
            )
        if lever.inertia > 0:
            notes.append(
                Note(
                    f"the mass is on lever {lever.name} at {{0}} from its pivot {lever.pivot!r}: keq and the "
                    "equivalent mass are referred to it (a spring at arm d counts k·(d/d_m)², the bar's inertia "
                    "J/d_m² = {1})",
                    ((abs(d), "length"), (referred, "mass")),
                )
            )
        else:
            notes.append(
                Note(
                    f"the mass is on lever {lever.name} at {{0}} from its pivot {lever.pivot!r}: keq is referred "
                    "to it (a spring at arm d counts k·(d/d_m)²)",
                    ((abs(d), "length"),),
                )
            )
    elif system.levers:
        many = len(system.levers) > 1
        notes.append(
            f"lever{'s' if many else ''} {', '.join(lever.name for lever in system.levers)}: "
            + ("rigid bars about their pivots" if many else "a rigid bar about its pivot")
            + " (x = d·θ), with no inertia: the springs at the arms are referred through them"
        )
    notes += within_notes(system)
    extra: dict[str, float] = {"equivalent_mass": 0.0}  # (first of the keys; its value below)
    added = None
    if system.spring_masses:
        found = static(system)
        by_name = {s.name: s for s in system.springs}
        terms = []
        for name, m_s in system.spring_masses:
            s = by_name[name]
            ua, ub = found.u(s.a), found.u(s.b)
            terms.append(m_s / 3.0 * (ua * ua + ua * ub + ub * ub))
        added = math.fsum(terms)
        meq += added
        extra["spring_mass"] = math.fsum(m for _, m in system.spring_masses)
        extra["added_mass"] = added
        notes.append(
            Note(
                "the springs' own mass by Rayleigh's method (in the shape of the static deflection): {0} "
                "at the mass (a spring from the mass to a support adds m_s/3)",
                ((added, "mass"),),
            )
        )
        exact = exact_frequency(system, keq)
        if exact is not None:
            beta, omega, rest = exact
            extra["exact_omega"] = omega
            extra["exact_frequency"] = omega / (2.0 * math.pi)
            rayleigh = math.sqrt(keq / meq)
            equation = "β·tan β = m_s/m" if rest == 0 else "β·cot β = (m/m_s)·β² − k_p/k (k_p the springs beside it)"
            notes.append(
                Note(
                    f"exact, the spring as a uniform bar (the wave equation): {equation} gives β = {beta:.6g}, "
                    f"ω = β·√(k/m_s) = {{0}} ({{1}}); Rayleigh's is {100.0 * (rayleigh / omega - 1.0):+.2g}%",
                    ((omega, "angular velocity"), (omega / (2.0 * math.pi), "frequency")),
                )
            )
    extra["equivalent_mass"] = meq
    return Equivalent(meq, added, extra, tuple(notes))


def exact_frequency(system: System, keq: float) -> tuple[float, float, float] | None:
    """(β, ω, k_p) of the mass on one heavy spring to a support, with massless springs beside
    it (k_p, their stiffness at the mass): the lowest root of β·cot β = (m/m_s)·β² − k_p/k, a
    uniform bar's wave equation with the mass at its end; ``None`` for any other network."""
    if system.levers or len(system.spring_masses) != 1:
        return None
    ((name, m_s),) = system.spring_masses
    where = node_map(system)
    heavy = next(s for s in system.springs if s.name == name)
    ends = {where(heavy.a), where(heavy.b)}
    if ends != {GROUND, where(system.mass_node)}:
        return None
    k = heavy.k
    rest = max(keq - k, 0.0)
    if rest <= 1e-12 * keq:
        rest = 0.0
    r, p = system.mass / m_s, rest / k
    if not (0.0 < r < 1e300 and p < 1e300):  # a spring that much lighter: Rayleigh's is exact to the last place
        return None
    try:
        beta = first_root(r, p)
    except ValueError:
        return None
    omega = beta * math.sqrt(k) / math.sqrt(m_s)
    return (beta, omega, rest) if math.isfinite(omega) and omega > 0 else None


def first_root(r: float, p: float) -> float:
    """The lowest positive root β of β·cot β = r·β² − p (r = m/m_s > 0, p = k_p/k ≥ 0); it lies
    in (0, π), where the left side falls from 1 to −∞ and the right side rises."""
    from scipy.optimize import brentq

    def h(beta: float) -> float:
        return beta * math.cos(beta) / math.sin(beta) - (r * beta * beta - p)

    lo = 1e-300
    # The small-β expansion (1 − β²/3 = rβ² − p) brackets the root from above.
    hi = min(math.pi * (1.0 - 2.0**-50), math.sqrt((1.0 + p) / (r + 1.0 / 3.0)) * 1.5 + 1e-300)
    if h(hi) > 0:
        hi = math.pi * (1.0 - 2.0**-50)
    return float(brentq(h, lo, hi, xtol=1e-300, rtol=4.0 * 2.0**-52, maxiter=400))


# One mass: dampers, and loads.


def body_map(system: System, where: Callable[[str], Node]) -> Callable[[str], Node]:
    """Each node as the body it moves with: the mass for a node on the mass's lever, a
    lever (by its name, as a tuple) for a node on another, else ``where(node)``."""
    arm = arm_map(system.levers)
    on = arm.get(system.mass_node)
    mass = where(system.mass_node)

    def body(node: str) -> Node:
        at = arm.get(node)
        if at is None:
            return where(node)
        if on is not None and at[0] == on[0]:
            return mass
        return ("lever", system.levers[at[0]].name)

    return body


def static_loads(system: System, reduction: Reduction, oscillation: Any) -> Any:
    """:func:`springnet.loads.static_loads` for a network with levers or springs' own mass:
    each spring's deflection, force and energy under ``system.force`` at the mass (the exact
    constrained solve), and ∂f/∂k, which with springs' own mass also counts how the static
    shape, and so the equivalent mass, changes with k (one more solve, the adjoint)."""
    import numpy as np

    from .loads import Loads, SpringLoad

    found = static(system)
    force = system.force
    x_mass = force / found.keq
    where = node_map(system)
    by_name = {s.name: s for s in system.springs}
    heavy = dict(system.spring_masses)
    # The gradient of the springs' Rayleigh mass R(v) over the coordinates, and w = K_oo⁻¹·∇R.
    w = np.zeros(len(found.coordinates))
    meq = equivalent_mass(system, found.keq).mass
    if heavy:
        grad = np.zeros(len(found.coordinates))
        for name, m_s in heavy.items():
            s = by_name[name]
            ua, ub = found.u(s.a), found.u(s.b)
            for node, mine, other in ((s.a, ua, ub), (s.b, ub, ua)):
                at = found.place(node)
                if at is not None and at[0] in found.moving:
                    grad[at[0]] += m_s / 3.0 * (2.0 * mine + other) * at[1]
        mass_at = found.place(system.mass_node)
        assert mass_at is not None
        order = list(found.order)
        r = grad[order]
        r[order.index(mass_at[0])] = 0.0
        z = found.solve(r) * 2.0**-found.shift  # K⁻¹·r: the solve's stiffnesses are over 2**shift
        q = found.shape[order]  # ∝ K⁻¹ e_m
        z = z - q * (z[order.index(mass_at[0])] / q[order.index(mass_at[0])])
        w[order] = z
    loads = []
    sensitivity: dict[str, float] = {}
    energies = []
    f = oscillation.frequency
    for s in system.springs:
        ua, ub = found.u(s.a), found.u(s.b)
        a, b = where(s.a), where(s.b)
        stretch = 0.0 if (a == b or s.name in reduction.unused) else ub - ua  # per unit displacement of the mass
        deflection = stretch * x_mass + 0.0
        rigid = s.k == math.inf
        load = None if rigid else s.k * deflection + 0.0
        energy = 0.0 if rigid else 0.5 * s.k * deflection * deflection
        energies.append(energy)
        loads.append((s, deflection, load, energy))
        if rigid:
            sensitivity[s.name] = 0.0
            continue
        d_keq = stretch * stretch
        d_mass = 0.0
        if heavy and stretch != 0.0:
            pa, pb = found.place(s.a), found.place(s.b)
            wa = pa[1] * w[pa[0]] if pa is not None else 0.0
            wb = pb[1] * w[pb[0]] if pb is not None else 0.0
            d_mass = -stretch * (wb - wa)
        sensitivity[s.name] = f / 2.0 * (d_keq / found.keq - d_mass / meq) + 0.0
    total = math.fsum(energies)
    springs = tuple(
        SpringLoad(s.name, (s.a, s.b), s.k, d, load, e, e / total if total > 0 else 0.0) for s, d, load, e in loads
    )
    for value in (x_mass, *(x for _, x, _, _ in loads), *sensitivity.values()):
        if not math.isfinite(value):
            raise UnsolvableError(
                "a spring's figure under the static force is beyond the range of floating-point numbers"
            )
    return Loads(force=force, displacement=x_mass, springs=springs, sensitivity=sensitivity)


# Several masses.


@dataclass(frozen=True)
class Constrained:
    """The coordinates of several masses with levers or springs' own mass, beside the
    :class:`springnet.condense.Condensation` they make: ``mass`` is M over them (dense),
    ``shown`` the nodes the mode shapes are given at and ``at`` each one's coordinate and
    coefficient (x = c·q), ``translation`` the inertia forces on the coordinates when
    everything moves 1 m with the supports, ``total`` the mass that moves so."""

    mass: Any
    shown: tuple[str, ...]
    at: tuple[tuple[int, float], ...]
    translation: Any
    total: float
    diagonal: bool
    notes: tuple[str, ...] = ()


def _relocated(system: MultiMass, exc: SpringnetError, index: list[int]) -> SpringnetError:
    """An error of the inner condensation (of the massless springs alone), at the system's own
    spring: ``springs[i]`` of the inner list is ``springs[index[i]]`` of the system's."""
    import re

    if exc.field is not None:
        found = re.fullmatch(r"springs\[(\d+)\]", exc.field)
        if found is not None:
            i = index[int(found.group(1))]
            exc.field = f"springs[{i}]"
            exc.line = system.locate(("springs", i)) if system.locate is not None else exc.line
    return exc


def condense_constrained(system: MultiMass) -> Any:
    """K, M and C over the coordinates of several masses with levers or springs' own mass
    (see the module's doc), as a :class:`springnet.condense.Condensation` whose
    ``constrained`` holds M and how the coordinates are shown."""
    import numpy as np
    import scipy.sparse as sp

    from .condense import Condensation, condense

    supports = set(system.ground)
    heavy = dict(system.spring_masses)
    levers = system.levers
    arm = arm_map(levers)
    point = dict(system.masses)
    skip = {s.name for s, _ in within(system.springs, levers)}
    unused: list[str] = []
    light: list[Spring] = []
    light_index: list[int] = []
    massive: list[Spring] = []
    for i, s in enumerate(system.springs):
        if s.name in skip:
            unused.append(s.name)
        elif s.name in heavy:
            massive.append(s)
        else:
            light.append(s)
            light_index.append(i)
    # The coordinates: a lever that carries mass by its first mass node, a mass node, the
    # other levers, then the heavy springs' ends.
    names: list[str] = []
    lever_at: dict[int, int] = {}
    node_at: dict[str, int] = {}
    carries = {j for j, lever in enumerate(levers) if lever.inertia > 0}
    carries |= {arm[n][0] for n in point if n in arm}
    carries |= {arm[n][0] for s in massive for n in (s.a, s.b) if n in arm}

    def add_lever(j: int) -> None:
        if j not in lever_at:
            lever_at[j] = len(names)
            names.append(levers[j].name)

    for node, _ in system.masses:
        if node in arm:
            add_lever(arm[node][0])
        else:
            node_at[node] = len(names)
            names.append(node)
    for j in sorted(carries):
        add_lever(j)
    for s in massive:
        for n in (s.a, s.b):
            if n not in supports and n not in arm and n not in node_at:
                node_at[n] = len(names)
                names.append(n)
    for j in range(len(levers)):  # levers with no mass: condensed below
        add_lever(j)

    def place(node: str) -> tuple[int, float] | None:
        if node in supports:
            return None
        if node in arm:
            j, d = arm[node]
            return lever_at[j], d
        i = node_at.get(node)
        return None if i is None else (i, 1.0)

    size = len(names)
    if size > CONSTRAINED_MAX:
        raise UnsolvableError(
            f"{size} coordinates (masses, levers and the ends of springs with mass): springnet solves at most "
            f"{CONSTRAINED_MAX} with levers or springs' own mass",
            field="masses",
        )
    K = np.zeros((size, size))
    M = np.zeros((size, size))
    steps: tuple[Step, ...] = ()
    method = "condensation"
    # The terminals the massless springs are condensed onto: those they hold.
    held = {n for s in light if s.a != s.b for n in (s.a, s.b)}
    terminals = [t for t in dict.fromkeys([*(node for node, _ in system.masses), *arm, *node_at]) if t in held]
    if light and terminals:
        inner = MultiMass(
            name=system.name,
            masses=tuple((t, 1.0) for t in terminals),
            springs=tuple(light),
            ground=system.ground,
            kind=system.kind,
            file=system.file,
            line=system.line,
            locate=system.locate,
        )
        try:
            condensed = condense(inner)
        except SpringnetError as exc:
            raise _relocated(system, exc, light_index) from None
        steps, method = condensed.steps, condensed.method
        unused += list(condensed.unused)
        Kt = condensed.stiffness.tocoo()
        for i, j, v in zip(Kt.row.tolist(), Kt.col.tolist(), Kt.data.tolist(), strict=True):
            pi, pj = place(terminals[i]), place(terminals[j])
            assert pi is not None and pj is not None
            K[pi[0], pj[0]] += v * pi[1] * pj[1]
        tree = _ground_edges(terminals, condensed, place)
    else:
        unused += [s.name for s in light]
        tree = []
    b = np.zeros(size)
    total = 0.0
    for node, m in system.masses:
        p = place(node)
        assert p is not None
        M[p[0], p[0]] += m * p[1] * p[1]
        b[p[0]] += m * p[1]
        total += m
    for j, lever in enumerate(levers):
        M[lever_at[j], lever_at[j]] += lever.inertia
    for s in massive:
        m_s = heavy[s.name]
        total += m_s
        ends = [(place(s.a), 1.0), (place(s.b), -1.0)]
        for pa, sa in ends:
            if pa is None:
                continue
            b[pa[0]] += m_s / 2.0 * pa[1]
            for pb, sb in ends:
                if pb is None:
                    continue
                K[pa[0], pb[0]] += s.k * sa * sb * pa[1] * pb[1]
                M[pa[0], pb[0]] += m_s / (3.0 if pb is pa else 6.0) * pa[1] * pb[1]
        tree.append((place(s.a), place(s.b)))
    C = _constrained_damping(system, place, size) if system.dampers else None
    if not (np.isfinite(K).all() and np.isfinite(M).all()):
        raise UnsolvableError("the stiffness or the mass at a coordinate is beyond the largest floating-point number")
    # Coordinates with no mass (a lever with nothing on it) are condensed statically.
    heavy_rows = np.flatnonzero(np.diag(M) > 0)
    light_rows = np.flatnonzero(np.diag(M) <= 0)
    rigid = _floating(tree, size, set(heavy_rows.tolist()))
    if light_rows.size:
        if C is not None and np.any(C[light_rows] != 0):
            j = int(light_rows[np.flatnonzero(np.any(C[light_rows] != 0, axis=1))[0]])
            lever = next(x for x in levers if x.name == names[j])
            nodes = {node for node, _ in lever.arms}
            i = next(i for i, d in enumerate(system.dampers) if {d.a, d.b} & nodes)
            raise FieldError(
                f"damper {system.dampers[i].name} ends on lever {lever.name!r}, which carries no mass: with several "
                "masses, a damper joins masses, levers that carry mass, or a support",
                field=f"dampers[{i}]",
                line=system.locate(("dampers", i)) if system.locate is not None else None,
            )
        Krr = K[np.ix_(heavy_rows, heavy_rows)]
        Krl = K[np.ix_(heavy_rows, light_rows)]
        Kll = K[np.ix_(light_rows, light_rows)]
        through = Krl @ np.linalg.pinv(Kll, hermitian=True) @ Krl.T
        K = Krr - through
        # What cancels to rounding (a dead end through a massless lever) is zero, not ±1e-16 of it.
        K[np.abs(K) <= 64.0 * np.finfo(float).eps * (np.abs(Krr) + np.abs(through))] = 0.0
        K = (K + K.T) / 2.0
        M = M[np.ix_(heavy_rows, heavy_rows)]
        b = b[heavy_rows]
        C = C[np.ix_(heavy_rows, heavy_rows)] if C is not None else None
        keep = {int(old): new for new, old in enumerate(heavy_rows.tolist())}
    else:
        keep = {i: i for i in range(size)}
    coordinates = [names[i] for i in sorted(keep, key=keep.__getitem__)]
    shown: list[str] = []
    at: list[tuple[int, float]] = []
    for node in dict.fromkeys(
        [
            *(node for node, _ in system.masses),
            *(node for j, lever in enumerate(levers) if lever_at[j] in keep for node, _ in lever.arms),
            *(x for x in node_at if node_at[x] in keep),
        ]
    ):
        p = place(node)
        assert p is not None and p[0] in keep
        shown.append(node)
        at.append((keep[p[0]], p[1]))
    diagonal = bool(np.count_nonzero(M - np.diag(np.diag(M))) == 0)
    notes = []
    if levers:
        notes.append(
            "levers "
            + ", ".join(repr(lever.name) for lever in levers)
            + ": one coordinate each, the bar's rotation θ (its nodes move d·θ; inertia Σ m·d² + J)"
        )
    if heavy:
        notes.append(
            "springs with their own mass: each a consistent mass m_s/6·[[2, 1], [1, 2]] on its ends, which "
            "are coordinates of their own"
        )
    notes += [str(x) for x in within_notes(system)]
    return Condensation(
        nodes=tuple(coordinates),
        masses=tuple(np.diag(M).tolist()),
        stiffness=sp.csr_matrix(K),
        damping=sp.csr_matrix(C) if C is not None else None,
        steps=steps,
        unused=_ordered_names(system, unused),
        method=" + ".join(
            [
                *([method] if light and terminals else []),
                *(["lever"] * bool(levers)),
                *(["consistent mass"] * bool(heavy)),
            ]
        ),
        rigid=rigid,
        ground=None,
        constrained=Constrained(
            mass=M,
            shown=tuple(shown),
            at=tuple(at),
            translation=b,
            total=total,
            diagonal=diagonal,
            notes=tuple(notes),
        ),
    )


def _ordered_names(system: MultiMass, unused: list[str]) -> tuple[str, ...]:
    idle = set(unused)
    return tuple(s.name for s in system.springs if s.name in idle)


def _ground_edges(terminals: list[str], condensed: Any, place: Callable[[str], Any]) -> list[Any]:
    """The couplings of the condensed K between terminals, and each terminal's tie to the
    support, as (place, place) pairs (``None`` for the support)."""
    Kt = condensed.stiffness.tocoo()
    out = [
        (place(terminals[i]), place(terminals[j]))
        for i, j, v in zip(Kt.row.tolist(), Kt.col.tolist(), Kt.data.tolist(), strict=True)
        if i < j and v != 0
    ]
    ground = condensed.ground or ()
    out += [(place(t), None) for t, g in zip(terminals, ground, strict=False) if g > 0]
    return out


def _floating(tree: list[Any], n: int, massive: set[int]) -> int:
    """How many parts of the coordinates can move with nothing stretched (rigid-body modes):
    each tie asks c_a·v_a = c_b·v_b (and 0 at a support); a part with mass whose ties all
    agree from v = 1 floats."""
    around: dict[int, list[Any]] = {}
    held: set[int] = set()
    for pa, pb in tree:
        if pa is None and pb is None:
            continue
        if pa is None or pb is None:
            held.add((pa or pb)[0])
            continue
        around.setdefault(pa[0], []).append((pa[1], pb))
        around.setdefault(pb[0], []).append((pb[1], pa))
    seen: set[int] = set()
    count = 0
    for start in range(n):
        if start in seen:
            continue
        value = {start: 1.0}
        stack = [start]
        ok = start not in held
        part = {start}
        while stack:
            i = stack.pop()
            for c, (j, cj) in around.get(i, ()):
                x = c * value[i]
                if j not in value:
                    value[j] = x / cj
                    part.add(j)
                    stack.append(j)
                    ok = ok and j not in held
                elif abs(cj * value[j] - x) > _SAME * max(abs(x), abs(cj * value[j])):
                    ok = False
        seen |= part
        if ok and part & massive:
            count += 1
    return count


def _constrained_damping(system: MultiMass, place: Callable[[str], Any], n: int) -> Any:
    """C over the coordinates: each damper joins masses, levers' nodes, heavy springs' ends
    or a support."""
    import numpy as np

    C = np.zeros((n, n))
    skip = {d.name for d, _ in within(system.dampers, system.levers)}
    supports = set(system.ground)
    for i, d in enumerate(system.dampers):
        if d.name in skip:
            continue
        ends = []
        for node, sign in ((d.a, 1.0), (d.b, -1.0)):
            p = place(node)
            if p is None and node not in supports:
                raise FieldError(
                    f"damper {d.name} ends at massless node {node!r}: with several masses, a damper joins "
                    "mass nodes, levers' nodes or a support",
                    field=f"dampers[{i}]",
                    line=system.locate(("dampers", i)) if system.locate is not None else None,
                )
            if p is not None:
                ends.append((p, sign))
        for pa, sa in ends:
            for pb, sb in ends:
                C[pa[0], pb[0]] += d.k * sa * sb * pa[1] * pb[1]
    if not np.isfinite(C).all():
        raise UnsolvableError("the dampers add up to a damping coefficient beyond the largest floating-point number")
    return C


def constrained_modes(
    condensed: Any,
    *,
    count: int | None = None,
    normalize: str = "max",
    modal_ratio: float | None = None,
    rayleigh: tuple[float, float] | None = None,
) -> Any:
    """The modes of K' and M' (:func:`condense_constrained`), as
    :func:`springnet.modes.natural_modes` gives them, shown at the nodes: the shapes are the
    nodes' displacements (d·θ on a lever), the participation and the effective mass those of
    the supports' translation."""
    import numpy as np
    import scipy.linalg as la

    from .modes import Mode, Modes, natural_modes

    info: Constrained = condensed.constrained
    options = {"count": count, "normalize": "mass", "rigid": condensed.rigid, "nodes": condensed.nodes}
    if info.diagonal:
        masses = np.diag(info.mass).copy()
        found = natural_modes(
            condensed.stiffness, masses, C=condensed.damping, modal_ratio=modal_ratio, rayleigh=rayleigh, **options
        )
        phis = [np.array(m.shape) for m in found.modes]
    else:
        L = la.cholesky(info.mass, lower=True)

        def similar(X: Any) -> Any:
            Y = la.solve_triangular(L, la.solve_triangular(L, X, lower=True).T, lower=True)
            return (Y + Y.T) / 2.0

        A = similar(condensed.stiffness.toarray())
        C = similar(condensed.damping.toarray()) if condensed.damping is not None else None
        found = natural_modes(
            A, np.ones(len(condensed.nodes)), C=C, modal_ratio=modal_ratio, rayleigh=rayleigh, **options
        )
        phis = [la.solve_triangular(L.T, np.array(m.shape), lower=False) for m in found.modes]
    index = np.array([i for i, _ in info.at], dtype=np.int64)
    coefficient = np.array([c for _, c in info.at])
    modes = []
    for mode, phi in zip(found.modes, phis, strict=True):
        shape = coefficient * phi[index]
        big = np.abs(shape)
        top = float(big.max())
        lead = int(np.argmax(big >= (1.0 - 1e-9) * top))
        scale = math.copysign(top if normalize == "max" else 1.0, float(shape[lead]))
        p = float(phi @ info.translation)  # φᵀb, with φᵀMφ = 1
        if not (top > 0 and math.isfinite(p)):
            raise UnsolvableError(f"mode {mode.index} has a figure beyond the range of floating-point numbers")
        modes.append(
            Mode(
                index=mode.index,
                omega=mode.omega,
                shape=tuple((shape / scale).tolist()),
                participation=p * scale,
                effective_mass=p * p,
                effective_mass_share=p * p / info.total,
                rigid=mode.rigid,
                repeated=mode.repeated,
                damping_ratio=mode.damping_ratio,
                damped_omega=mode.damped_omega,
                natural_omega=mode.natural_omega,
            )
        )
    return Modes(
        nodes=info.shown, modes=tuple(modes), damping=found.damping, total_mass=info.total, complete=found.complete
    )
