"""Several masses: the massless nodes eliminated, leaving the stiffness between the masses.

The reduction's rules apply with every mass node and the support as terminals: springs
side by side add (``parallel``), a massless node between two springs and nothing else
joins them (``series``), and a spring that leads to a massless end carries nothing
(``dead-end``). What the rules leave among massless nodes is condensed exactly: the
Schur complement of the massless nodes (static condensation, ``nodal``). The result is
the stiffness matrix K between the mass nodes (the support fixed), with the steps that
reached it; dampers, which must join masses or a support, give the damping matrix C.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass
from typing import Any

from .errors import FieldError, InputError, RigidBodyError
from .model import MultiMass, Step
from .reduce import parallel, series

#: The one fixed node: every support merged into it.
GROUND = object()


@dataclass(frozen=True, slots=True)
class Condensation:
    """The network seen from its masses.

    ``nodes`` are the mass nodes, in input order; ``stiffness`` (and ``damping``, or
    ``None``) are symmetric ``scipy.sparse`` matrices over them (SI). ``rigid`` counts the
    parts that move with no spring to a support (each a rigid-body mode). ``unused`` are
    the springs that carry no load.
    """

    nodes: tuple[str, ...]
    masses: tuple[float, ...]
    stiffness: Any
    damping: Any
    steps: tuple[Step, ...]
    unused: tuple[str, ...]
    method: str
    rigid: int
    ground: tuple[float, ...] | None = None  # each mass node's springs to the support, when K is assembled whole


class _Union:
    def __init__(self) -> None:
        self.parent: dict[Any, Any] = {}

    def find(self, x: Any) -> Any:
        parent = self.parent
        root = x
        while root in parent:
            root = parent[root]
        while x in parent and parent[x] is not root:  # path halving keeps later finds short
            parent[x], x = root, parent[x]
        return root

    def join(self, keep: Any, other: Any) -> None:
        a, b = self.find(keep), self.find(other)
        if a is not b and a != b:
            self.parent[b] = a


def condense(system: MultiMass) -> Condensation:
    """K (and C) between the mass nodes of ``system``, by the rules and static condensation."""
    import numpy as np
    import scipy.sparse as sp

    names = [n for n, _ in system.masses]
    index = {n: i for i, n in enumerate(names)}
    supports = set(system.ground)
    steps: list[Step] = []
    unused: list[str] = []

    def where(node: str) -> Any:
        return GROUND if node in supports else node

    # Rigid links join their nodes: a massless node into a mass or the support.
    rigid = [s for s in system.springs if s.k == float("inf")]
    joined = _Union()
    for link in rigid:
        a, b = joined.find(where(link.a)), joined.find(where(link.b))
        ends = [e for e in (a, b) if e is GROUND or e in index]
        if len(ends) == 2 and a != b:
            both = " and ".join("the support" if e is GROUND else repr(e) for e in ends)
            raise RigidBodyError(
                f"rigid link {link.name} joins {both}: give them as one mass, or a stiffness", field="springs"
            )
        if ends:
            joined.join(ends[0], b if ends[0] is a else a)
        else:
            joined.join(a, b)
        steps.append(Step("rigid", (link.name,), None, None))

    def node_of(node: str) -> Any:
        return joined.find(where(node)) if rigid else where(node)

    # Parallel springs first: one edge for each pair of nodes.
    edges: dict[tuple[Any, Any], list[tuple[str, float]]] = defaultdict(list)
    for s in system.springs:
        if s.k == float("inf"):
            continue
        a, b = node_of(s.a), node_of(s.b)
        if a is b or a == b:
            unused.append(s.name)  # both ends on one node: it never stretches
            continue
        key = (a, b) if _order(a) <= _order(b) else (b, a)
        edges[key].append((s.name, s.k))
    counter = [0]

    born = {s.name: i for i, s in enumerate(system.springs)}

    def fresh() -> str:
        counter[0] += 1
        name = f"S{counter[0]}"
        while name in born:  # a spring of the input's own is called that
            counter[0] += 1
            name = f"S{counter[0]}"
        born[name] = len(born)
        return name

    graph: dict[tuple[Any, Any], tuple[str, float]] = {}
    for key, group in edges.items():
        if len(group) == 1:
            graph[key] = group[0]
        else:
            name = fresh()
            k = parallel([k for _, k in group])
            steps.append(Step("parallel", tuple(n for n, _ in group), name, k))
            graph[key] = (name, k)
    del edges

    terminal = set(index) | {GROUND}
    adjacent: dict[Any, set[Any]] = defaultdict(set)
    for a, b in graph:
        adjacent[a].add(b)
        adjacent[b].add(a)
    for node in names:
        if node not in adjacent and node_of(node) == node:
            raise InputError(f"no spring holds mass node {node!r}")

    def pair(a: Any, b: Any) -> tuple[Any, Any]:
        return (a, b) if _order(a) <= _order(b) else (b, a)

    # Dead ends and series joins at massless nodes, until none is left.
    queue = [n for n in adjacent if n not in terminal and len(adjacent[n]) <= 2]
    while queue:
        n = queue.pop()
        if n in terminal or n not in adjacent:
            continue
        around = adjacent[n]
        if len(around) == 1:
            (m,) = around
            name, k = graph.pop(pair(n, m))
            steps.append(Step("dead-end", (name,), None, k))
            unused.append(name)
            del adjacent[n]
            adjacent[m].discard(n)
            if m not in terminal and len(adjacent[m]) <= 2:
                queue.append(m)
        elif len(around) == 2:
            # The older spring first (input order, then as made): not the set's order, which
            # changes from run to run.
            m1, m2 = sorted(around, key=lambda m: born[graph[pair(n, m)][0]])
            n1, k1 = graph.pop(pair(n, m1))
            n2, k2 = graph.pop(pair(n, m2))
            del adjacent[n]
            adjacent[m1].discard(n)
            adjacent[m2].discard(n)
            name = fresh()
            k = series(k1, k2)
            steps.append(Step("series", (n1, n2), name, k))
            key = pair(m1, m2)
            if key in graph:
                other, k_other = graph[key]
                merged = fresh()
                k = parallel([k_other, k])
                steps.append(Step("parallel", (other, name), merged, k))
                name = merged
            graph[key] = (name, k)
            adjacent[m1].add(m2)
            adjacent[m2].add(m1)
            for m in (m1, m2):
                if m not in terminal and len(adjacent[m]) <= 2:
                    queue.append(m)

    # Parts of the network: a part with no mass carries nothing; one with masses but no
    # support moves as a rigid body.
    parts = _Union()
    for a, b in graph:
        parts.join(a, b)
    with_mass = {parts.find(n) for n in names}
    grounded = parts.find(GROUND) if GROUND in adjacent else None
    for key in [key for key in graph if parts.find(key[0]) not in with_mass]:
        unused.append(graph.pop(key)[0])
    floating = len(with_mass - {grounded})
    core = sorted({n for key in graph for n in key if n not in terminal}, key=_order)
    order = {n: i for i, n in enumerate(core, start=len(names))}
    order.update(index)

    size = len(names) + len(core)
    rows, cols, values = [], [], []
    for (a, b), (_, k) in graph.items():
        i, j = order.get(a), order.get(b)  # the support has no row
        for p, q in ((i, j), (j, i)):
            if p is not None:
                rows.append(p)
                cols.append(p)
                values.append(k)
                if q is not None:
                    rows.append(p)
                    cols.append(q)
                    values.append(-k)
    full = sp.csr_matrix((np.array(values, dtype=float), (rows, cols)), shape=(size, size))
    n = len(names)
    method = "series-parallel"
    if core:
        kmm, kms, kss = full[:n, :n], full[:n, n:], full[n:, n:]
        stiffness = sp.csr_matrix(kmm - kms @ _solve(kss, kms.T.tocsc()))
        inner = set(core)
        steps.append(
            Step("nodal", tuple(name for (a, b), (name, _) in graph.items() if a in inner or b in inner), "K", None)
        )
        method = "series-parallel + condensation" if len(steps) > 1 else "condensation"
        ground = None
    else:
        stiffness = full
        to_ground: list[list[float]] = [[] for _ in names]
        for (a, b), (_, k) in graph.items():
            if a is GROUND:
                to_ground[index[b]].append(k)
        ground = tuple(math.fsum(ks) for ks in to_ground)
    damping = _damping(system, node_of, index) if system.dampers else None
    return Condensation(
        nodes=tuple(names),
        masses=tuple(m for _, m in system.masses),
        stiffness=stiffness,
        damping=damping,
        steps=tuple(steps),
        unused=tuple(unused),
        method=method,
        rigid=floating,
        ground=ground,
    )


def _order(node: Any) -> tuple[int, str]:
    return (0, "") if node is GROUND else (1, str(node))


def _solve(kss: Any, rhs: Any) -> Any:
    """Kss⁻¹ · rhs: Kss is symmetric positive definite (every massless part of the core
    reaches a mass or the support)."""
    import numpy as np
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    if kss.shape[0] <= 400:
        return sp.csr_matrix(np.linalg.solve(kss.toarray(), rhs.toarray()))
    return sp.csr_matrix(spla.splu(kss.tocsc()).solve(rhs.toarray()))


def _damping(system: MultiMass, node_of: Any, index: dict[str, int]) -> Any:
    """C between the mass nodes: dampers join masses or the support."""
    import numpy as np
    import scipy.sparse as sp

    rows, cols, values = [], [], []
    for i, d in enumerate(system.dampers):
        a, b = node_of(d.a), node_of(d.b)
        for end in (a, b):
            if end is not GROUND and end not in index:
                raise FieldError(
                    f"damper {d.name} ends at massless node {end!r}: with several masses, a damper joins "
                    "mass nodes or a support",
                    field=f"dampers[{i}]",
                    line=system.locate(("dampers", i)) if system.locate is not None else None,
                )
        p, q = index.get(a), index.get(b)
        for x, y in ((p, q), (q, p)):
            if x is not None:
                rows.append(x)
                cols.append(x)
                values.append(d.k)
                if y is not None:
                    rows.append(x)
                    cols.append(y)
                    values.append(-d.k)
    n = len(index)
    return sp.csr_matrix((np.array(values, dtype=float), (rows, cols)), shape=(n, n))
