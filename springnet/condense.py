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
from operator import itemgetter
from typing import Any

from .errors import FieldError, RigidBodyError, UnsolvableError
from .graph import GROUND
from .model import MultiMass, SpringTable, Step
from .reduce import parallel, series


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
    constrained: Any = None  # levers or springs' own mass: springnet.levers.Constrained (M, the nodes shown)


class _Union:
    """Union–find over node names: each rigid link's two nodes become one."""

    def __init__(self) -> None:
        self.parent: dict[Any, Any] = {}

    def find(self, x: Any) -> Any:
        parent = self.parent
        root = x
        while root in parent:
            root = parent[root]
        while x in parent and parent[x] != root:  # path halving keeps later finds short
            parent[x], x = root, parent[x]
        return root

    def join(self, keep: Any, other: Any) -> None:
        a, b = self.find(keep), self.find(other)
        if a != b:
            self.parent[b] = a


#: The support's id among the node ids (mass nodes are 0…n−1, massless nodes n and up).
_G = -1

#: A Schur complement this large (mass nodes × core nodes) is refused, not attempted.
MAX_CORE_PRODUCT = 50_000_000


def _joins(system: MultiMass, masses: set[str], steps: list[Step]) -> dict[str, Any]:
    """Where each node joined by a rigid link goes: a mass node, the support (:data:`GROUND`)
    or one massless node standing for them all."""
    supports = set(system.ground)
    joined = _Union()
    for link in system.springs:
        if link.k != math.inf:
            continue
        a, b = (joined.find(GROUND if x in supports else x) for x in (link.a, link.b))
        ends = [e for e in (a, b) if e is GROUND or e in masses]
        if len(ends) == 2 and a != b:
            both = " and ".join("the support" if e is GROUND else repr(e) for e in ends)
            i = system.springs.index(link)
            raise RigidBodyError(
                f"rigid link {link.name} joins {both}: give them as one mass, or a stiffness",
                field=f"springs[{i}]",
                line=system.locate(("springs", i)) if system.locate is not None else None,
            )
        if ends:
            joined.join(ends[0], b if ends[0] is a else a)
        else:
            joined.join(a, b)
        steps.append(Step("rigid", (link.name,), None, None))
    nodes = {x for link in system.springs if link.k == math.inf for x in (link.a, link.b)}
    return {x: joined.find(GROUND if x in supports else x) for x in nodes}


def condense(system: MultiMass) -> Condensation:
    """K (and C) between the mass nodes of ``system``, by the rules and static condensation
    (with levers or springs' own mass, over their coordinates: :mod:`springnet.levers`)."""
    import numpy as np
    import scipy.sparse as sp

    if system.levers or system.spring_masses:
        from .levers import condense_constrained

        return condense_constrained(system)

    names = [name for name, _ in system.masses]
    n = len(names)
    steps: list[Step] = []
    unused: list[str] = []
    table = system.springs if isinstance(system.springs, SpringTable) and math.inf not in system.springs.k else None
    ids: dict[Any, int] = {name: i for i, name in enumerate(names)} if table is None or system.dampers else {}
    ids[GROUND] = _G
    for g in system.ground:
        ids[g] = _G
    rigid = table is None and any(s.k == math.inf for s in system.springs)
    joins = _joins(system, set(names), steps) if rigid else {}
    for node, to in joins.items():
        if to is not node and to in ids:
            ids[node] = ids[to]
    massless = [n]

    def id_of(node: str) -> int:
        found = ids.get(node)
        if found is None:
            to = joins.get(node, node)
            found = ids.get(to)
            if found is None:
                found = ids[to] = massless[0]
                massless[0] += 1
            ids[node] = found
        return found

    elastic: Any
    if table is not None:  # the loader's columns: the same ids, from arrays
        a, b, massless[0] = _table_ids(table, names, system.ground)
        k = table.k
        elastic = _Named(len(table))
        born: Any = _Born(len(table))
    else:
        elastic = [s for s in system.springs if s.k != math.inf] if rigid else list(system.springs)
        a = np.fromiter((id_of(s.a) for s in elastic), dtype=np.int64, count=len(elastic))
        b = np.fromiter((id_of(s.b) for s in elastic), dtype=np.int64, count=len(elastic))
        k = np.fromiter((s.k for s in elastic), dtype=float, count=len(elastic))
        born = {s.name: i for i, s in enumerate(system.springs)}
    loop = a == b
    if loop.any():  # both ends on one node: it never stretches
        unused += [elastic[i].name for i in np.flatnonzero(loop)]
    keep = np.flatnonzero(~loop)
    lo, hi = np.minimum(a[keep], b[keep]), np.maximum(a[keep], b[keep])
    # One edge for each pair of nodes: springs side by side add.
    pair_key = (lo + 1) * (massless[0] + 1) + hi
    _, first, inverse, counts = np.unique(pair_key, return_index=True, return_inverse=True, return_counts=True)
    order = np.argsort(first, kind="stable")  # the edges in input order of their first spring
    namer = _Namer(born)
    edge_lo, edge_hi, edge_k = lo[first[order]], hi[first[order]], k[keep[first[order]]]  # (copies)
    edge_name: Any = _Names(keep[first[order]]) if table is not None else [elastic[keep[i]].name for i in first[order]]
    if (counts > 1).any():
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        groups: dict[int, list[int]] = defaultdict(list)
        for position, group in enumerate(inverse.ravel().tolist()):
            if counts[group] > 1:
                groups[int(rank[group])].append(int(keep[position]))
        for e in sorted(groups):
            members = groups[e]
            name = namer.fresh(tuple(elastic[i].name for i in members))
            total = parallel([float(k[i]) for i in members])
            edge_k[e] = total
            steps.append(Step("parallel", tuple(elastic[i].name for i in members), name, total))
            edge_name[e] = name
    held = np.zeros(n, dtype=bool)
    held[lo[(lo >= 0) & (lo < n)]] = True
    held[hi[hi < n]] = True
    if not held.all():  # its springs all begin and end on it
        node = names[int(np.flatnonzero(~held)[0])]
        raise FieldError(
            f"no spring holds mass node {node!r}: its springs begin and end on it",
            field=f"masses.{node}",
            line=system.locate(("masses", node)) if system.locate is not None else None,
        )
    if massless[0] > n:  # the rules at the massless nodes, on lists
        lo_l, hi_l, k_l, name_l = edge_lo.tolist(), edge_hi.tolist(), edge_k.tolist(), list(edge_name)
        alive = [True] * len(lo_l)
        _rules(n, lo_l, hi_l, name_l, k_l, alive, born, namer, steps, unused)
        live = np.array(alive, dtype=bool)
        lo_a = np.array(lo_l, dtype=np.int64)[live]
        hi_a = np.array(hi_l, dtype=np.int64)[live]
        k_a = np.array(k_l, dtype=float)[live]
        live_names = [x for x, on in zip(name_l, alive, strict=True) if on]
    else:
        lo_a, hi_a, k_a, live_names = edge_lo, edge_hi, edge_k, edge_name
    floating, detached = _parts(n, massless[0], lo_a, hi_a)
    if detached.any():
        unused += [x for i in np.flatnonzero(detached) for x in namer.inputs(live_names[i])]
        lo_a, hi_a, k_a = lo_a[~detached], hi_a[~detached], k_a[~detached]
        live_names = [x for x, off in zip(live_names, detached.tolist(), strict=True) if not off]
    core_ids = np.unique(np.concatenate([lo_a[lo_a >= n], hi_a[hi_a >= n]]))
    size = n + len(core_ids)
    renumber = np.full(massless[0] + 1, -1, dtype=np.int64)  # the support (−1) stays −1 at the end
    renumber[:n] = np.arange(n)
    renumber[core_ids] = np.arange(n, size)
    i, j = renumber[lo_a], renumber[hi_a]
    both = i >= 0
    rows = np.concatenate([i[both], j[both], i[both], j[both], j[~both]])
    cols = np.concatenate([i[both], j[both], j[both], i[both], j[~both]])
    values = np.concatenate([k_a[both], k_a[both], -k_a[both], -k_a[both], k_a[~both]])
    full = sp.csr_matrix((values, (rows, cols)), shape=(size, size))
    if not np.isfinite(full.data).all():
        where = int(np.flatnonzero(~np.isfinite(full.diagonal()))[0]) if size else 0
        node = names[where] if where < n else "a massless node"
        raise UnsolvableError(
            f"the springs at {node!r} add up to a stiffness beyond the largest floating-point number (1.8e+308)"
            if where < n
            else "the springs at a massless node add up to a stiffness beyond the largest floating-point number",
            field="springs",
        )
    method = "series-parallel"
    grounded = lo_a == _G
    to_ground = np.bincount(j[grounded], weights=k_a[grounded], minlength=size)  # each node's springs to it
    if len(core_ids):
        if n * len(core_ids) > MAX_CORE_PRODUCT:
            raise UnsolvableError(
                f"{n} masses around a core of {len(core_ids)} massless nodes the rules cannot reduce: "
                "condensing it would take too much memory; give the core's nodes masses"
            )
        kmm, kms, kss = full[:n, :n], full[:n, n:], full[n:, n:]
        stiffness = sp.csr_matrix(kmm - kms @ _solve(kss, kms.T.tocsc()))
        # Each mass's stiffness to the support through the core, as a sum of terms ≥ 0
        # (−K_ms ≥ 0, K_ss⁻¹ ≥ 0 entrywise): no difference of large numbers to cancel.
        through = -(kms @ _solve(kss, sp.csc_matrix(to_ground[n:].reshape(-1, 1))).toarray().ravel())
        ground = tuple(np.maximum(to_ground[:n] + through, 0.0).tolist())
        inner = (lo_a >= n) | (hi_a >= n)
        steps.append(Step("nodal", tuple(live_names[x] for x in np.flatnonzero(inner)), "K", None))
        method = "series-parallel + condensation" if len(steps) > 1 else "condensation"
    else:
        stiffness = full
        ground = tuple(to_ground.tolist())
    if table is not None:  # (a damper must end at masses or a support: any other end is refused)

        def id_of(node: str) -> int:
            return ids.get(node, n)

    damping = _damping(system, id_of, n) if system.dampers else None
    return Condensation(
        nodes=tuple(names),
        masses=tuple(map(itemgetter(1), system.masses)),
        stiffness=stiffness,
        damping=damping,
        steps=tuple(steps),
        unused=tuple(unused),
        method=method,
        rigid=floating,
        ground=ground,
    )


def _table_ids(table: SpringTable, names: list[str], ground: tuple[str, ...]) -> tuple[Any, Any, int]:
    """Each spring's two end ids, as ``id_of`` numbers them (the mass nodes 0…n−1 in the
    order of ``names``, every support −1, the massless nodes n, n+1, … in order of first
    appearance among the springs' a ends, then their b ends), and the count of ids; from
    the columns (the names matched by :func:`springnet.engine.first_seen`, no dict)."""
    import numpy as np

    from .engine import first_seen

    n, nodes = len(names), table.nodes
    supports = list(dict.fromkeys(ground))
    s = len(supports)
    _, index = first_seen([*supports, *names, *nodes])
    # What each distinct name is: a support (first, so that a support named as a mass is
    # one, as in ids), a mass node, or massless (-2).
    what = np.full(int(index.max()) + 1, -2, dtype=np.int64)
    what[index[s : s + n]] = np.arange(n)
    what[:s] = _G
    code = what[index[s + n :]]
    ea, eb = table.ends[0::2], table.ends[1::2]
    m = len(ea)
    place = np.arange(m, dtype=np.int64)
    first_a = np.full(len(nodes), 2 * m + 1, dtype=np.int64)
    np.minimum.at(first_a, ea, place)  # each node's first place among the a ends
    first_b = np.full(len(nodes), 2 * m + 1, dtype=np.int64)
    np.minimum.at(first_b, eb, place)
    seen = np.where(first_a < m, first_a, m + first_b)
    massless = np.flatnonzero(code == -2)
    code[massless[np.argsort(seen[massless], kind="stable")]] = n + np.arange(len(massless))
    return code[ea], code[eb], n + len(massless)


class _Named:
    """The springs of a table, by index, as far as condense reads them: their names (k1, …)."""

    def __init__(self, size: int) -> None:
        self.size = size

    def __getitem__(self, i: Any) -> Any:
        return _Name(f"k{int(i) + 1}")


class _Names:
    """The names of the edges of a table's springs (each spring ``indices[e]``: k1, …),
    written out when read; a name given an edge (a parallel result) is kept."""

    def __init__(self, indices: Any) -> None:
        self.indices = indices
        self.given: dict[int, str] = {}

    def __len__(self) -> int:
        return len(self.indices)

    def __getitem__(self, e: int) -> str:
        name = self.given.get(e)
        return name if name is not None else f"k{int(self.indices[e]) + 1}"

    def __setitem__(self, e: int, name: str) -> None:
        self.given[e] = name

    def __iter__(self) -> Any:
        given = self.given
        for e, i in enumerate(self.indices.tolist()):
            yield given.get(e) or f"k{i + 1}"


class _Name:
    __slots__ = ("name",)

    def __init__(self, name: str) -> None:
        self.name = name


class _Born(dict[str, int]):
    """Each spring's place, input springs first (k1, k2, … of a table, not held as keys)."""

    def __init__(self, inputs: int) -> None:
        super().__init__()
        self.inputs = inputs

    def _place(self, name: str) -> int | None:
        digits = name[1:]
        if name[:1] == "k" and digits.isdigit() and digits.isascii() and digits[0] != "0":
            i = int(digits)
            if i <= self.inputs:
                return i - 1
        return None

    def __contains__(self, name: object) -> bool:
        return super().__contains__(name) or (isinstance(name, str) and self._place(name) is not None)

    def __missing__(self, name: str) -> int:
        place = self._place(name)
        if place is None:
            raise KeyError(name)
        return place

    def __len__(self) -> int:
        return self.inputs + super().__len__()


class _Namer:
    """Names for the springs the rules make: S1, S2, … skipping the input's own names."""

    def __init__(self, born: dict[str, int]) -> None:
        self.born = born
        self.count = 0
        self.made: dict[str, tuple[str, ...]] = {}  # each made spring's parts

    def fresh(self, parts: tuple[str, ...]) -> str:
        self.count += 1
        name = f"S{self.count}"
        while name in self.born:  # a spring of the input's own is called that
            self.count += 1
            name = f"S{self.count}"
        self.born[name] = len(self.born)
        self.made[name] = parts
        return name

    def inputs(self, name: str) -> list[str]:
        """The input's springs that ``name`` was made of (itself, if it is one)."""
        out, stack = [], [name]
        while stack:
            x = stack.pop()
            if x in self.made:
                stack.extend(reversed(self.made[x]))
            else:
                out.append(x)
        return out


def _rules(
    n: int,
    edge_lo: list[int],
    edge_hi: list[int],
    edge_name: list[str],
    edge_k: list[float],
    alive: list[bool],
    born: dict[str, int],
    namer: _Namer,
    steps: list[Step],
    unused: list[str],
) -> None:
    """Dead ends and series joins at the massless nodes (ids ≥ n), until none is left;
    the edge lists are changed in place (a new edge is appended, an old one dies)."""
    between: dict[tuple[int, int], int] = {}
    adjacent: dict[int, dict[int, int]] = defaultdict(dict)  # massless node → neighbour → edge
    for e, (p, q) in enumerate(zip(edge_lo, edge_hi, strict=True)):
        between[p, q] = e
        if q >= n:
            adjacent[q][p] = e
            if p >= n:
                adjacent[p][q] = e

    def link(p: int, q: int, e: int) -> None:
        between[p, q] = e
        for x, y in ((p, q), (q, p)):
            if x >= n:
                adjacent[x][y] = e

    def cut(e: int) -> None:
        alive[e] = False
        p, q = edge_lo[e], edge_hi[e]
        del between[p, q]
        for x, y in ((p, q), (q, p)):
            if x >= n:
                del adjacent[x][y]

    queue = [x for x in adjacent if len(adjacent[x]) <= 2]
    while queue:
        x = queue.pop()
        around = adjacent.get(x)
        if not around or len(around) > 2:
            continue
        if len(around) == 1:
            ((m, e),) = around.items()
            cut(e)
            steps.append(Step("dead-end", (edge_name[e],), None, edge_k[e]))
            unused.extend(namer.inputs(edge_name[e]))
            if m >= n and len(adjacent[m]) <= 2:
                queue.append(m)
            continue
        # The older spring first (input order, then as made).
        (m1, e1), (m2, e2) = sorted(around.items(), key=lambda item: born[edge_name[item[1]]])
        cut(e1)
        cut(e2)
        name = namer.fresh((edge_name[e1], edge_name[e2]))
        k = series(edge_k[e1], edge_k[e2])
        steps.append(Step("series", (edge_name[e1], edge_name[e2]), name, k))
        p, q = (m1, m2) if m1 < m2 else (m2, m1)
        old = between.get((p, q))
        if old is not None:
            cut(old)
            merged = namer.fresh((edge_name[old], name))
            k = parallel([edge_k[old], k])
            steps.append(Step("parallel", (edge_name[old], name), merged, k))
            name = merged
        edge_lo.append(p)
        edge_hi.append(q)
        edge_name.append(name)
        edge_k.append(k)
        alive.append(True)
        link(p, q, len(alive) - 1)
        for m in (m1, m2):
            if m >= n and len(adjacent[m]) <= 2:
                queue.append(m)


def _parts(n: int, count: int, lo: Any, hi: Any) -> tuple[int, Any]:
    """(how many parts with masses reach no support — each a rigid-body mode —, which
    edges lie in parts with no mass: they carry nothing)."""
    import numpy as np
    import scipy.sparse as sp
    from scipy.sparse import csgraph

    at = np.where(lo == _G, count, lo)  # the support as the last node
    graph = sp.coo_matrix((np.ones(len(lo)), (at, hi)), shape=(count + 1, count + 1))
    _, label = csgraph.connected_components(graph, directed=False)
    with_mass = np.zeros(label.max() + 1, dtype=bool)
    with_mass[label[:n]] = True
    floating = len(set(label[:n].tolist()) - {int(label[count])}) if len(lo) else n
    return floating, ~with_mass[label[hi]]


def _solve(kss: Any, rhs: Any) -> Any:
    """Kss⁻¹ · rhs: Kss is symmetric positive definite (every massless part of the core
    reaches a mass or the support)."""
    import numpy as np
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    if kss.shape[0] <= 400:
        return sp.csr_matrix(np.linalg.solve(kss.toarray(), rhs.toarray()))
    return sp.csr_matrix(spla.splu(kss.tocsc()).solve(rhs.toarray()))


def _damping(system: MultiMass, id_of: Any, n: int) -> Any:
    """C between the mass nodes: dampers join masses or the support."""
    import numpy as np
    import scipy.sparse as sp

    rows, cols, values = [], [], []
    for i, d in enumerate(system.dampers):
        p, q = id_of(d.a), id_of(d.b)
        for end, x in ((d.a, p), (d.b, q)):
            if x >= n:
                raise FieldError(
                    f"damper {d.name} ends at massless node {end!r}: with several masses, a damper joins "
                    "mass nodes or a support",
                    field=f"dampers[{i}]",
                    line=system.locate(("dampers", i)) if system.locate is not None else None,
                )
        for x, y in ((p, q), (q, p)):
            if x != _G:
                rows.append(x)
                cols.append(x)
                values.append(d.k)
                if y != _G:
                    rows.append(x)
                    cols.append(y)
                    values.append(-d.k)
    damping = sp.csr_matrix((np.array(values, dtype=float), (rows, cols)), shape=(n, n))
    if not np.isfinite(damping.data).all():
        raise UnsolvableError(
            "the dampers at a mass add up to a damping coefficient beyond the largest floating-point number",
            field="dampers",
        )
    return damping
