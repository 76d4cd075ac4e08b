"""The series-parallel reduction on arrays, for large networks.

The same rules as :mod:`springnet.reduce` (rigid joins, parallel, series, dead ends, parts
that carry no load, nodal analysis of what is left), applied in vectorised rounds over
NumPy arrays instead of a walk over a dict of dicts:

- the network is arrays: integer node ids (every support is node 0, the mass node 1, the
  others in order of first appearance), the two ends, the stiffness and the name of each
  spring (an input's index, or a result's);
- **parallel**: the springs are sorted by their node pair; each group of two or more is one
  step, summed with compensation (two floats' sum is correctly rounded);
- **dead ends**: every spring at a node with one spring is dropped, round by round;
- **series**: an independent set of the inner nodes with two springs (none two of them
  neighbours, chosen by a fixed pseudo-random priority of the node) is eliminated, each
  node's two springs becoming one, in one round;
- **unused parts**: parts that do not reach the mass and the ground (connected components)
  and parts that hang off a single node (outside the biconnected block that joins the
  mass to the ground, found by a depth-first tree and range minima) are dropped;
- what no rule reduces is solved as one sparse system (:func:`springnet.nodal.keq_indexed`).

Steps are recorded as arrays, round by round, and turned into :class:`Step` values at the
end. The rounds follow the input alone (ids, priorities and orders are fixed by it), so
the same input gives the same trace every time. The trace is not the walk's step for
step (the rules meet the springs in another order, and so the results have other names
and another grouping, e.g. a chain is joined as a balanced tree of series steps), but it
is made of the same rules and gives the same ``keq`` to rounding, the same ``unused`` and
the same ``method``.

A network whose rounds stop paying (each removing only a few springs while many are left:
a series-parallel network nested thousands of levels deep) is handed to the walk, which
is linear in the springs whatever their shape.
"""

from __future__ import annotations

import math
from collections import defaultdict
from itertools import chain, count, islice
from operator import itemgetter
from typing import Any

import numpy as np

from .errors import FreeBodyError, UnsolvableError
from .graph import GROUND, Node, join_rigid
from .model import Reduction, Step, System

#: Rounds are abandoned for the walk once they have touched this many times the springs.
WORK_LIMIT = 24
#: Groups of parallel springs up to this size are summed in NumPy (compensated, by
#: position); larger ones by ``math.fsum``, one by one.
VECTOR_GROUP = 32

_PARALLEL, _SERIES, _DEAD = 0, 1, 2
_RULES = ("parallel", "series", "dead-end")


class _Abandon(Exception):
    """The rounds stopped paying: the walk takes the network."""


def _names_block(namer: Any, prefix: str, count: int) -> list[str]:
    """The next ``count`` names of ``prefix`` from a :class:`springnet.reduce._Namer`."""
    taken = namer._taken
    start = namer._count[prefix]
    names = [f"{prefix}{i}" for i in range(start + 1, start + count + 1)]
    if not taken or not any(name in taken for name in names):
        namer._count[prefix] = start + count
        return names
    return [namer.next(prefix) for _ in range(count)]


def _mix(ids: Any) -> Any:
    """A fixed pseudo-random priority of each id (splitmix64)."""
    z = ids.astype(np.uint64) + np.uint64(0x9E3779B97F4A7C15)
    with np.errstate(over="ignore"):
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def _series_k(k1: Any, k2: Any) -> Any:
    """:func:`springnet.reduce.series`, element by element: lo / (1 + lo/hi)."""
    lo = np.minimum(k1, k2)
    hi = np.maximum(k1, k2)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = lo / (1.0 + lo / hi)
    return np.where(lo == 0.0, 0.0, k)


def _group_sums(k: Any, starts: Any, sizes: Any) -> Any:
    """The sum of each group ``k[start : start + size]`` (sizes ≥ 2): correctly rounded for
    two springs and for large groups (``math.fsum``), compensated (Neumaier) for the rest."""
    total = k[starts] + k[starts + 1]
    big = sizes > 2
    if not big.any():
        return total
    many = big & (sizes > VECTOR_GROUP)
    mid = np.flatnonzero(big & ~many)
    if mid.size:
        s0, c0 = starts[mid], sizes[mid]
        acc = k[s0].copy()
        comp = np.zeros(mid.size)
        for j in range(1, int(c0.max())):
            on = c0 > j
            x = np.where(on, k[np.where(on, s0 + j, s0)], 0.0)
            t = acc + x
            comp += np.where(np.abs(acc) >= np.abs(x), (acc - t) + x, (x - t) + acc)
            acc = t
        total[mid] = acc + comp
    for g in np.flatnonzero(many).tolist():
        s, c = int(starts[g]), int(sizes[g])
        try:
            total[g] = math.fsum(k[s : s + c].tolist())
        except OverflowError:
            total[g] = math.inf
    return total


class _Rounds:
    """The network as arrays and the steps recorded so far."""

    def __init__(self, system: System) -> None:
        from .reduce import _Namer

        springs = system.springs
        self.system = system
        self.inputs = n = len(springs)
        names = tuple(map(itemgetter(0), springs))
        self.input_names: tuple[str, ...] = names
        self.namer = _Namer(names)
        k = np.fromiter(map(itemgetter(3), springs), dtype=np.float64, count=n)
        self.rigid_steps: list[Step] = []
        self.idle: tuple[str, ...] = ()
        # Node ids: every support 0, the mass 1, the others by first appearance. One pass
        # over both ends, each spring's two names looked up while they are in the cache.
        ids: defaultdict[Node, int] = defaultdict(count(2).__next__)
        ids.update(dict.fromkeys(system.ground, 0))
        ids[system.mass_node] = 1
        fixed = len(ids)
        ends = np.fromiter(map(ids.__getitem__, chain.from_iterable(map(itemgetter(1, 2), springs))), np.int64, 2 * n)
        a, b = ends[0::2], ends[1::2]
        nodes: list[Node] = [GROUND, system.mass_node, *islice(ids, fixed, None)]
        self.nodes = nodes
        name = np.arange(len(springs), dtype=np.int64)
        rigid = np.isinf(k)
        if rigid.any():
            joins = join_rigid(system)
            self.rigid_steps = [Step("rigid", (link,), None, None) for link in joins.links]
            self.idle = joins.idle
            where = np.arange(len(nodes), dtype=np.int64)
            for node, into in joins.where.items():
                where[0 if node is GROUND else ids[node]] = 0 if into is GROUND else ids[into]
            a, b = where[a], where[b]
            keep = ~rigid
            a, b, k, name = a[keep], b[keep], k[keep], name[keep]
        loop = a == b
        self.dropped: list[Any] = [name[loop]]  # name ids of springs that carry no load
        keep = ~loop
        self.a, self.b, self.k, self.name = a[keep], b[keep], k[keep], name[keep]
        self.count = len(nodes)
        self.prio = _mix(np.arange(self.count, dtype=np.int64))
        # Results: name ids from ``inputs`` on; their names; each step chunk.
        self.result_names: list[str] = []
        self.chunks: list[tuple[int, Any, Any, Any, Any]] = []  # rule, results, members, offsets, k
        self.parent_of: list[tuple[Any, Any]] = []  # (member ids, result ids) for unused leaves
        self.work = 0
        self.fresh: Any = None

    # -- the rules ---------------------------------------------------------------------

    def _new(self, prefix: str, count: int) -> Any:
        start = self.inputs + len(self.result_names)
        self.result_names += _names_block(self.namer, prefix, count)
        return np.arange(start, start + count, dtype=np.int64)

    def parallel(self, fresh: Any = None) -> int:
        """Merge every group of springs between the same two nodes; how many springs went.

        With ``fresh`` (the positions of the springs that a series round made), only the
        groups holding one of them: no other group can have changed."""
        a, b = self.a, self.b
        if len(a) < 2:
            return 0
        key = np.minimum(a, b) * self.count + np.maximum(a, b)
        if fresh is None:
            pick = np.arange(len(a))
        else:
            wanted = np.unique(key[fresh])
            at = np.searchsorted(wanted, key)
            pick = np.flatnonzero(wanted[np.minimum(at, len(wanted) - 1)] == key)
            if len(pick) == len(wanted):  # every fresh spring alone between its nodes
                return 0
        sub = key[pick]
        order = pick[np.argsort(sub, kind="stable")]
        sk = key[order]
        first = np.empty(len(sk), dtype=bool)
        first[0] = True
        np.not_equal(sk[1:], sk[:-1], out=first[1:])
        starts = np.flatnonzero(first)
        sizes = np.diff(np.append(starts, len(sk)))
        multi = sizes > 1
        if not multi.any():
            return 0
        gs, gz = starts[multi], sizes[multi]
        # The groups' springs, each group in the order of its springs' names (inputs in
        # input order, then results in the order they were made), and the groups in the
        # order of their first names.
        lead = np.cumsum(gz) - gz
        group = np.repeat(np.arange(len(gs)), gz)
        spots = order[np.repeat(gs, gz) + (np.arange(int(gz.sum())) - np.repeat(lead, gz))]
        spots = spots[np.lexsort((self.name[spots], group))]
        firsts = self.name[spots[lead]]
        by = np.argsort(firsts, kind="stable")
        if not np.all(by[:-1] < by[1:]):
            gz = gz[by]
            spots = spots[np.argsort(np.argsort(by)[group], kind="stable")]
            lead = np.cumsum(gz) - gz
        ks = self.k[spots]
        total = _group_sums(ks, lead, gz)
        if np.isinf(total).any():
            from .reduce import _overflow

            g = int(np.flatnonzero(np.isinf(total))[0])
            raise _overflow(ks[lead[g] : lead[g] + gz[g]].tolist())
        members = self.name[spots]
        results = self._new("P", len(gz))
        offsets = np.append(lead, len(spots))
        self.chunks.append((_PARALLEL, results, members, offsets, total))
        self.parent_of.append((members, np.repeat(results, gz)))
        keep_at = spots[lead]  # each group's first spring becomes the result
        self.k[keep_at] = total
        self.name[keep_at] = results
        keep = np.ones(len(a), dtype=bool)
        keep[spots] = False
        keep[keep_at] = True
        self._keep(keep)
        return int(len(spots) - len(gz))

    def _keep(self, mask: Any) -> None:
        self.a, self.b, self.k, self.name = self.a[mask], self.b[mask], self.k[mask], self.name[mask]

    def _degree(self) -> Any:
        degree = np.bincount(self.a, minlength=self.count) + np.bincount(self.b, minlength=self.count)
        degree[:2] = 0  # the ground and the mass are never reduced
        return degree

    def dead_ends(self, degree: Any) -> int:
        """Drop every spring at an inner node with one spring; how many went."""
        leaf = degree == 1
        out = leaf[self.a] | leaf[self.b]
        if not out.any():
            return 0
        names, ks = self.name[out], self.k[out]
        self.chunks.append((_DEAD, None, names, None, ks))
        self.dropped.append(names)
        self._keep(~out)
        return len(names)

    def series(self, degree: Any) -> int:
        """Eliminate an independent set of inner nodes with two springs; how many went."""
        a, b = self.a, self.b
        cand = degree == 2
        ca, cb = cand[a], cand[b]
        if not (ca.any() or cb.any()):
            return 0
        both = np.flatnonzero(ca & cb)
        if both.size:
            pa, pb = self.prio[a[both]], self.prio[b[both]]
            cand = cand.copy()
            cand[np.where(pa > pb, a[both], b[both])] = False
        at_a, at_b = cand[a], cand[b]
        touched = np.flatnonzero(at_a | at_b)
        node = np.where(at_a[touched], a[touched], b[touched])
        other = np.where(at_a[touched], b[touched], a[touched])
        order = np.argsort(node, kind="stable")
        e1, e2 = touched[order[0::2]], touched[order[1::2]]
        o1, o2 = other[order[0::2]], other[order[1::2]]
        swap = self.name[e1] > self.name[e2]
        e1, e2 = np.where(swap, e2, e1), np.where(swap, e1, e2)
        o1, o2 = np.where(swap, o2, o1), np.where(swap, o1, o2)
        k = _series_k(self.k[e1], self.k[e2])
        n1, n2 = self.name[e1], self.name[e2]
        results = self._new("S", len(e1))
        members = np.empty(2 * len(e1), dtype=np.int64)
        members[0::2], members[1::2] = n1, n2
        self.chunks.append((_SERIES, results, members, None, k))
        self.parent_of.append((members, np.repeat(results, 2)))
        self.a[e1], self.b[e1], self.k[e1], self.name[e1] = o1, o2, k, results
        keep = np.ones(len(a), dtype=bool)
        keep[e2] = False
        self.fresh = np.cumsum(keep)[e1] - 1  # where the results are once the others go
        self._keep(keep)
        return len(e1)

    def detach(self) -> None:
        """Drop the parts that the mass does not reach; :class:`FreeBodyError` if it does not
        reach the ground."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        n = self.count
        graph = coo_matrix((np.ones(len(self.a), dtype=np.int8), (self.a, self.b)), shape=(n, n))
        _, part = connected_components(graph, directed=False)
        if part[0] != part[1]:
            raise self._free_body()
        out = part[self.a] != part[1]
        if out.any():
            self.dropped.append(self.name[out])
            self._keep(~out)

    def _free_body(self) -> FreeBodyError:
        from .reduce import _free_body

        at_mass = bool(np.any((self.a == 1) | (self.b == 1)))
        return _free_body(self.system, {self.system.mass_node: {0: 0} if at_mass else {}})

    def hanging(self) -> bool:
        """Drop every spring outside the block that joins the mass to the ground (each a
        dead end, in the order of the springs); whether any went."""
        held = main_block(self.count, self.a, self.b)
        if held.all():
            return False
        out = ~held
        names, ks = self.name[out], self.k[out]
        self.chunks.append((_DEAD, None, names, None, ks))
        self.dropped.append(names)
        self._keep(held)
        return True

    def reduce(self, method: str) -> None:
        """The rules, round by round, until none applies."""
        start = max(len(self.a), 1)
        self.parallel()
        self.detach()
        if method == "nodal":
            return
        while len(self.a) > 1:
            self.work += len(self.a)
            if self.work > WORK_LIMIT * start:
                raise _Abandon
            degree = self._degree()
            if self.dead_ends(degree):
                continue
            if self.series(degree):
                self.parallel(self.fresh)
                continue
            if not self.hanging():
                return

    # -- the result --------------------------------------------------------------------

    def steps(self) -> list[Step]:
        names = np.array([*self.input_names, *self.result_names], dtype=object)
        new = tuple.__new__
        steps = list(self.rigid_steps)
        for rule, results, members, offsets, ks in self.chunks:
            label = _RULES[rule]
            kk = ks.tolist()
            if rule == _DEAD:
                steps += [new(Step, (label, (n,), None, k)) for n, k in zip(names[members].tolist(), kk, strict=True)]
            elif rule == _SERIES:
                pairs = names[members].reshape(-1, 2).tolist()
                outs = names[results].tolist()
                steps += [new(Step, (label, tuple(p), r, k)) for p, r, k in zip(pairs, outs, kk, strict=True)]
            else:
                flat = names[members].tolist()
                cuts = offsets.tolist()
                outs = names[results].tolist()
                steps += [
                    new(Step, (label, tuple(flat[i:j]), r, k))
                    for i, j, r, k in zip(cuts[:-1], cuts[1:], outs, kk, strict=True)
                ]
        return steps

    def unused(self) -> tuple[str, ...]:
        """The input springs inside the dropped springs, in input order."""
        dropped = np.concatenate(self.dropped) if self.dropped else np.zeros(0, dtype=np.int64)
        idle = set(self.idle)
        if not dropped.size:
            return tuple(n for n in self.input_names if n in idle) if idle else ()
        total = self.inputs + len(self.result_names)
        up = np.arange(total, dtype=np.int64)
        for members, results in self.parent_of:
            up[members] = results
        while True:  # each id's last result, by pointer jumping
            nxt = up[up]
            if np.array_equal(nxt, up):
                break
            up = nxt
        out = np.zeros(total, dtype=bool)
        out[dropped] = True
        leaves = np.flatnonzero(out[up[: self.inputs]])
        if idle:
            leaves = np.union1d(leaves, [i for i, n in enumerate(self.input_names) if n in idle])
        names = self.input_names
        return tuple(names[i] for i in leaves.tolist())


def main_block(n: int, a: Any, b: Any) -> Any:
    """Which edges (a, b) lie in the biconnected block of nodes 0 and 1 with an edge 0–1
    added (a spring carries load only if it lies on a path from the mass to the ground that
    repeats no node). No edge may join a node to itself or repeat another.

    A depth-first tree from node 1: every other edge joins a node to one of its ancestors.
    The edge into a node v and the edge into its parent p are in one block if an edge from
    v's subtree reaches above p (the least preorder number an edge from the subtree
    reaches, by range minima over the subtree's preorder span); every other edge is in the
    block of the edge into its deeper end.
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components, depth_first_order

    m = len(a)
    joined = bool(np.any(((a == 0) & (b == 1)) | ((a == 1) & (b == 0))))
    ga = a if joined else np.append(a, 0)
    gb = b if joined else np.append(b, 1)
    graph = coo_matrix((np.ones(len(ga), dtype=np.int8), (ga, gb)), shape=(n, n)).tocsr()
    order, pred = depth_first_order(graph, 1, directed=False, return_predecessors=True)
    size = len(order)
    pre = np.full(n, -1, dtype=np.int64)
    pre[order] = np.arange(size)
    # Each node's subtree ends where the first of it and its ancestors with a next sibling
    # has that sibling (by pointer jumping up the tree).
    parent = pred[order].astype(np.int64)  # by preorder position; -9999 at the root
    parent_pos = np.where(parent >= 0, pre[np.maximum(parent, 0)], -1)
    # the next sibling: the next position with the same parent, after this subtree
    by_parent = np.lexsort((np.arange(size), parent_pos))
    same = np.zeros(size, dtype=bool)
    same[:-1] = parent_pos[by_parent[1:]] == parent_pos[by_parent[:-1]]
    next_sib = np.full(size, -1, dtype=np.int64)
    next_sib[by_parent[:-1][same[:-1]]] = by_parent[1:][same[:-1]]
    jump = np.where(next_sib >= 0, np.arange(size), parent_pos)
    jump[0] = 0
    while True:
        settled = (next_sib[jump] >= 0) | (jump == 0)
        nxt = np.where(settled, jump, jump[jump])
        if np.array_equal(nxt, jump):
            break
        jump = nxt
    end = np.where(next_sib[jump] >= 0, next_sib[jump], size)
    # The least preorder number each node reaches by one edge (itself included).
    pa, pb = pre[ga], pre[gb]
    local = np.arange(size, dtype=np.int64)
    np.minimum.at(local, pa, pb)
    np.minimum.at(local, pb, pa)
    # Range minima over [pos, end): a sparse table.
    tables = [local]
    span = 1
    while 2 * span <= size:
        prev = tables[-1]
        tables.append(np.minimum(prev[:-span], prev[span:]))
        span *= 2
    pos = np.arange(size)
    length = end - pos
    level = np.frexp(length.astype(np.float64))[1].astype(np.int64) - 1  # floor(log2(length))
    low = np.empty(size, dtype=np.int64)
    for t in np.unique(level).tolist():
        at = np.flatnonzero(level == t)
        table = tables[t]
        low[at] = np.minimum(table[pos[at]], table[end[at] - (1 << t)])
    # Tree edge into position v joins the one into its parent p when p is not the root
    # and the subtree of v reaches above p.
    link = (parent_pos > 0) & (low < np.maximum(parent_pos, 0))
    src = np.flatnonzero(link)
    aux = coo_matrix((np.ones(src.size, dtype=np.int8), (src, parent_pos[src])), shape=(size, size))
    _, block = connected_components(aux, directed=False)
    deeper = np.maximum(pa[:m], pb[:m])
    return block[deeper] == block[pre[0]]


def reduce_arrays(system: System, method: str) -> Reduction:
    """:func:`springnet.reduce.reduce_system` on arrays; the same errors, the same
    ``keq`` (to rounding), ``unused`` and ``method``, and a trace of the same rules."""
    from .reduce import _not_series_parallel, _reduce

    net = _Rounds(system)
    try:
        net.reduce(method)
    except _Abandon:
        return _reduce(system, method)
    steps = net.steps()
    unused = net.unused()
    if len(net.a) == 1 and method != "nodal":
        name = [*net.input_names, *net.result_names][int(net.name[0])]
        return Reduction(keq=float(net.k[0]), steps=tuple(steps), unused=unused, spring=name)
    names = [*net.input_names, *net.result_names]
    left = [names[i] for i in net.name.tolist()]
    nodes = net.nodes
    if method == "series-parallel":
        adj: dict[Node, dict[Node, int]] = {}
        for e, (x, y) in enumerate(zip(net.a.tolist(), net.b.tolist(), strict=True)):
            adj.setdefault(nodes[x], {})[nodes[y]] = e
            adj.setdefault(nodes[y], {})[nodes[x]] = e
        raise _not_series_parallel(system, adj, left)
    keq = _core_keq(system, net)
    core = tuple(
        zip(
            left,
            map(nodes.__getitem__, net.a.tolist()),
            map(nodes.__getitem__, net.b.tolist()),
            net.k.tolist(),
            strict=True,
        )
    )
    applied = method != "nodal" and any(s.rule != "rigid" for s in steps)
    name = net.namer.next("N")
    steps.append(Step("nodal", tuple(left), name, keq))
    return Reduction(
        keq=keq,
        steps=tuple(steps),
        unused=unused,
        method="series-parallel+nodal" if applied else "nodal",
        core=core,
        spring=name,
    )


def _core_keq(system: System, net: _Rounds) -> float:
    """keq of the springs left by nodal analysis: the mass node 0, the ground -1."""
    from . import nodal
    from .units import si_label, stiffness_of

    used = np.zeros(net.count, dtype=bool)
    used[net.a] = used[net.b] = True
    used[1] = True
    used[0] = False
    index = np.full(net.count, -1, dtype=np.int64)
    inner = np.flatnonzero(used)  # the mass (1) first, then the others in id order
    index[inner] = np.arange(inner.size)
    unit = si_label(stiffness_of(system.kind))
    try:
        return nodal.keq_indexed(int(inner.size), index[net.a], index[net.b], net.k, unit=unit)
    except UnsolvableError as exc:
        raise UnsolvableError(exc.message, file=system.file, line=system.line, field="springs") from None
