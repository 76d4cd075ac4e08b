"""Series-parallel reduction of a spring network to one spring at the mass.

The two rules are :func:`series` and :func:`parallel`; :func:`reduce_system` walks the
graph with a work list and decides where to apply them, in time linear in the number of
springs. Every step is recorded in an order fixed by the input (nodes by first
appearance), so the same input gives the same trace every time.
"""

from __future__ import annotations

import math
import re
import sys
from collections import deque
from collections.abc import Callable, Iterable, Mapping

from .errors import FreeBodyError, NotSeriesParallelError, UnsolvableError
from .graph import GROUND, Node, join_rigid, main_block, reach
from .graph import node_map as node_map  # where pipeline finds it
from .model import Reduction, Step, System
from .perf import no_gc

#: How many springs and nodes an error message names before it says "and N more".
_LIST_LIMIT = 8


def parallel(ks: Iterable[float]) -> float:
    """Springs side by side share one deflection: their stiffnesses add.

    The sum is correctly rounded (``math.fsum``). A sum beyond the largest float has no
    value to carry on with (``inf`` stands for a rigid link, and a rigid link in series
    with a spring is the spring): :class:`UnsolvableError`, saying what the sum is.
    """
    values = ks if isinstance(ks, (list, tuple)) else list(ks)
    try:
        return math.fsum(values)
    except OverflowError:
        raise _overflow(values) from None


def _overflow(values: list[float] | tuple[float, ...]) -> UnsolvableError:
    from .nodal import LARGEST, magnitude

    shift = 64  # 2**64 is room for more springs than memory holds
    total = magnitude(math.fsum(math.ldexp(k, -shift) for k in values), shift)
    what = (
        " and ".join(magnitude(k) for k in values)
        if len(values) <= 3
        else f"{len(values)} springs (the stiffest {magnitude(max(values))})"
    )
    return UnsolvableError(
        f"{what} in parallel add up to {total}, beyond the largest floating-point number ({magnitude(LARGEST)})",
        field="springs",
    )


def series(k1: float, k2: float) -> float:
    """Springs end to end share one force: 1/k = 1/k1 + 1/k2.

    Written as ``lo / (1 + lo/hi)`` so that neither a product nor a reciprocal can
    overflow or underflow for stiffnesses anywhere in the float range: 2·hi never forms,
    and lo/hi below the floats is lo's rounding error. A rigid link (``inf``) in series
    is the other spring; a result below the smallest float (two 5e-324 springs) is 0.
    """
    lo, hi = (k1, k2) if k1 <= k2 else (k2, k1)
    if hi == math.inf or lo == 0.0:
        return lo
    return lo / (1.0 + lo / hi)


_RESULT_NAME = re.compile("[PSN][0-9]+")


class _Namer:
    """Names for the springs that reductions make: ``P1, …``, ``S1, …`` and ``N1`` (nodal).

    A name the input already uses is skipped, so a result never shadows a spring.
    """

    def __init__(self, taken: Iterable[str]) -> None:
        # Only names of the same shape can clash; most inputs have none, and then the
        # next name needs no look-up.
        self._taken = set(filter(_RESULT_NAME.fullmatch, taken))
        self._count = {"P": 0, "S": 0, "N": 0}

    def next(self, prefix: str) -> str:
        count = self._count[prefix] + 1
        name = f"{prefix}{count}"
        while name in self._taken:
            count += 1
            name = f"{prefix}{count}"
        self._count[prefix] = count
        return name


class _Network:
    """The springs as an adjacency map, every support merged into :data:`GROUND`.

    ``adj[u][v]`` is the index of the one spring between ``u`` and ``v`` in ``names`` and
    ``ks``: springs joining the same two nodes are merged as they are added (the parallel
    rule). A plain dict of dicts, as networkx keeps a graph, but without the views that
    cost networkx ten times the work of the rules themselves on this walk.
    """

    def __init__(self, system: System) -> None:
        springs = system.springs
        # Edge i is spring i to begin with; a reduction renames it in place.
        self.names: list[str] = [s.name for s in springs]
        self.ks: list[float] = [s.k for s in springs]
        self.steps: list[Step] = []
        self.unused: list[str] = []  # springs that carry no load (composites included)
        self.namer = _Namer(self.names)
        supports = set(system.ground)
        # The list's own search (in C) first: most networks have no rigid link.
        merged: Mapping[Node, Node] = {}
        if math.inf in self.ks:
            joins = join_rigid(system)
            merged = joins.where
            self.steps += [Step("rigid", (name,), None, None) for name in joins.links]
            self.unused += joins.idle
        adj: dict[Node, dict[Node, int]] = {system.mass_node: {}, GROUND: {}}
        names, ks = self.names, self.ks
        more: dict[int, list[int]] = {}  # the springs beside an edge's first one
        a: Node
        b: Node
        for edge, (name, a, b, k) in enumerate(springs):
            # graph.ground_map, written out: two calls a spring saved
            if a in supports:
                a = GROUND
            if b in supports:
                b = GROUND
            if merged:
                if k == math.inf:
                    continue
                a, b = merged.get(a, a), merged.get(b, b)
            if a == b:
                self.unused.append(name)
                continue
            row = adj.get(a)
            if row is None:
                adj[a] = {b: edge}
            elif b in row:
                more.setdefault(row[b], []).append(edge)
                continue
            else:
                row[b] = edge
            other = adj.get(b)
            if other is None:
                adj[b] = {a: edge}
            else:
                other[a] = edge
        for edge, members in sorted(more.items()):  # in the order the pairs first appear
            k = parallel([ks[edge], *(ks[m] for m in members)])
            name = self.namer.next("P")
            self.steps.append(tuple.__new__(Step, ("parallel", (names[edge], *(names[m] for m in members)), name, k)))
            names[edge], ks[edge] = name, k
        self.adj = adj


METHODS = ("auto", "series-parallel", "nodal")


def reduce_system(system: System, method: str = "auto") -> Reduction:
    """Reduce ``system``'s network to the stiffness ``keq`` felt by its mass.

    ``method="auto"`` applies the series and parallel rules, then solves what they leave
    (the irreducible core: a bridge, a grid) by nodal analysis; ``"series-parallel"`` uses
    the rules alone and raises :class:`NotSeriesParallelError` if they leave more than one
    spring; ``"nodal"`` solves the whole network nodally, with no rule (a check on the
    rules). Raises :class:`FreeBodyError` when no spring path joins the mass to a support.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, not {method!r}")
    if system.levers:
        from .levers import reduce_levers

        return reduce_levers(system, method)
    springs = system.springs
    if len(springs) > PLAN_MAX_SPRINGS:
        with no_gc():
            if len(springs) < (ARRAY_MIN_SPRINGS if "scipy.sparse.csgraph" in sys.modules else ARRAY_MIN_COLD):
                return _reduce(system, method)
            from .engine import reduce_arrays

            return reduce_arrays(system, method)
    # The rules see only the network's shape: a network of a shape reduced before (a batch
    # of one network with other values) replays those steps with its own stiffnesses.
    shape = (
        method,
        system.kind,
        system.mass_node,
        system.ground,
        *[(s.name, s.a, s.b, s.k == math.inf) for s in springs],
    )
    plan = _PLANS.get(shape)
    if plan is not None:
        return _replay(plan, system)
    with no_gc():
        reduction = _reduce(system, method)
    if len(_PLANS) >= _PLANS_KEPT:
        _PLANS.clear()
    _PLANS[shape] = _Plan.of(reduction, system)
    return reduction


#: Networks of at most this many springs are remembered by their shape.
PLAN_MAX_SPRINGS = 64
#: Networks of this many springs or more go to the array engine (:mod:`springnet.engine`);
#: below it the walk is as quick. Measured (``benchmarks/bench.py --crossover``): at 5000
#: springs the two take the same time, at 10^5 the engine half the walk's. Until NumPy and
#: SciPy's graph routines are imported (0.3 s), the walk keeps networks below
#: ARRAY_MIN_COLD: up to there it is done before the imports would be.
ARRAY_MIN_SPRINGS = 5000
ARRAY_MIN_COLD = 100_000
_PLANS_KEPT = 512

_SERIES, _PARALLEL, _PAIR, _COPY, _KEEP, _NODAL = range(6)


class _Plan:
    """A reduction's steps as operations on a list of values: the input's stiffnesses in
    spring order, then each step's result (by position, not by name: no look-up a step)."""

    __slots__ = ("ops", "reduction", "size", "spring")

    def __init__(self, reduction: Reduction, ops: list[tuple[int, tuple[int, ...], int]], size: int, spring: int):
        self.reduction = reduction
        self.ops = ops
        self.size = size
        self.spring = spring

    @classmethod
    def of(cls, reduction: Reduction, system: System) -> _Plan:
        at = {s.name: i for i, s in enumerate(system.springs)}
        ops = []
        for step in reduction.steps:
            rule, springs, result = step.rule, step.springs, step.result
            ins = tuple(at[x] for x in springs)
            out = len(at)
            if result is not None:
                at[result] = out
            if rule == "series":
                ops.append((_SERIES, ins, out))
            elif rule == "parallel":
                ops.append((_PAIR if len(ins) == 2 else _PARALLEL, ins, out))
            elif rule == "dead-end":
                ops.append((_COPY, ins, -1))
            elif rule == "rigid":
                ops.append((_KEEP, ins, -1))
            else:
                ops.append((_NODAL, ins, out))
        return cls(reduction, ops, len(at), at[reduction.spring])


_PLANS: dict[tuple[object, ...], _Plan] = {}


def _replay(plan: _Plan, system: System) -> Reduction:
    """``plan``'s steps (a reduction of a network of the same shape) with ``system``'s
    stiffnesses: the same rules in the same order, each k worked out as :func:`_reduce`
    works it out, so the result is the one it would give, bit for bit."""
    values = [s.k for s in system.springs]
    values += [0.0] * (plan.size - len(values))
    new = tuple.__new__
    old = plan.reduction
    steps = []
    core = old.core
    for (op, ins, out), step in zip(plan.ops, old.steps, strict=True):
        if op == _SERIES:
            k1, k2 = values[ins[0]], values[ins[1]]
            value = k1 / (1.0 + k1 / k2) if k1 < k2 else k2 / (1.0 + k2 / k1) if k1 else 0.0
        elif op == _PAIR:  # two floats' sum is correctly rounded, as fsum's is
            value = values[ins[0]] + values[ins[1]]
            if value == math.inf:  # beyond the floats: parallel() says so
                value = parallel([values[ins[0]], values[ins[1]]])
        elif op == _PARALLEL:
            value = parallel([values[i] for i in ins])
        elif op == _COPY:
            value = values[ins[0]]
        elif op == _KEEP:
            steps.append(step)
            continue
        else:  # nodal: the core the rules left, solved with these values
            at = {s.name: s.k for s in system.springs}
            for (_, _, result, _), (o, _, place) in zip(old.steps, plan.ops, strict=True):
                if result is not None and place >= 0 and o != _KEEP:
                    at[result] = values[place]
            core = tuple((name, a, b, at[name]) for name, a, b, _ in old.core)
            value = _core_keq(system, core)
        if out >= 0:
            values[out] = value
        steps.append(new(Step, (step.rule, step.springs, step.result, value)))
    return Reduction(
        keq=values[plan.spring],
        steps=tuple(steps),
        unused=old.unused,
        method=old.method,
        core=core,
        spring=old.spring,
    )


def _reduce(system: System, method: str) -> Reduction:
    net = _Network(system)
    adj = net.adj
    mass = system.mass_node

    part = reach(adj, [mass])
    if GROUND not in part:
        raise _free_body(system, adj)
    detached = (
        {edge for node in [n for n in adj if n not in part] for edge in adj.pop(node).values()}
        if len(part) < len(adj)
        else set()
    )
    if detached:  # parts that reach neither terminal
        net.unused.extend(net.names[edge] for edge in sorted(detached))

    # Dead ends go first, so that a dangling branch is dropped whole, not reduced first.
    ends: deque[Node] = deque()
    work: deque[Node] = deque()

    def enqueue(node: Node) -> None:
        if node is GROUND or node == mass:
            return
        degree = len(adj[node])
        if degree <= 1:
            ends.append(node)
        elif degree == 2:
            work.append(node)

    if method != "nodal":  # enqueue() over every node, written out: 10^6 calls saved
        for node, row in adj.items():
            degree = len(row)
            if degree <= 2 and node is not GROUND and node != mass:
                (ends if degree <= 1 else work).append(node)
    _apply_rules(net, mass, ends, work, enqueue)
    remaining = {edge for row in adj.values() for edge in row.values()}
    if len(remaining) > 1 and method != "nodal":
        # A part hanging off a single node (a bridge standing on the floor, say) carries
        # no load, like a dead end, but the rules cannot see it: drop what lies outside the
        # block that joins the mass to the ground, then let the rules try again.
        held = main_block(adj, mass, GROUND)
        if len(held) < len(remaining):
            _drop_hanging(net, mass, held, enqueue)
            _apply_rules(net, mass, ends, work, enqueue)
            remaining = {edge for row in adj.values() for edge in row.values()}
    left = sorted(remaining)
    unused = _leaves_in_order(system, net.unused, net.steps)
    if len(left) == 1 and method != "nodal":
        return Reduction(keq=net.ks[left[0]], steps=tuple(net.steps), unused=unused, spring=net.names[left[0]])
    if method == "series-parallel":
        raise _not_series_parallel(system, adj, net.names)
    return _nodal_core(system, net, left, unused, forced=method == "nodal")


def _apply_rules(
    net: _Network, mass: Node, ends: deque[Node], work: deque[Node], enqueue: Callable[[Node], None]
) -> None:
    """The series and dead-end rules (and parallel, where a series result meets a spring)
    at every queued node, dead ends first, until no rule applies."""
    adj = net.adj
    names, ks, steps, namer = net.names, net.ks, net.steps, net.namer
    new = tuple.__new__
    while ends or work:
        node = ends.popleft() if ends else work.popleft()
        row = adj.get(node)
        if row is None:
            continue
        if len(row) == 2:
            # The hot loop, written out. From ``node``'s first neighbour ``a``, on along the
            # chain while the far end is an inner node with two springs: each joins the
            # series in turn, and the ends' adjacency is touched once per chain. (No dead
            # end waits: the walk starts only when there is none.)
            (a, ea), _ = row.items()
            name, k = names[ea], ks[ea]
            prev, b = a, node
            while b is not GROUND and b != mass:
                row = adj[b]
                if len(row) != 2:
                    break
                (x, ex), (y, ey) = row.items()
                onward, edge = (y, ey) if x == prev else (x, ex)
                if onward == a:  # the chain closes on itself: the parallel rule takes it
                    break
                del adj[b]
                k1, k2 = k, ks[edge]
                # series(), inline; two results below the floats (0) in series are 0 too
                k = k1 / (1.0 + k1 / k2) if k1 < k2 else k2 / (1.0 + k2 / k1) if k1 else 0.0
                joined = namer.next("S")
                # tuple.__new__, not Step(...): the named tuple's __new__ is Python code.
                steps.append(new(Step, ("series", (name, names[edge]), joined, k)))
                name, prev, b = joined, b, onward
            row_a, row_b = adj[a], adj[b]
            del row_a[node], row_b[prev]
            old = row_a.get(b)
            if old is None:
                names[ea], ks[ea] = name, k
                row_a[b] = row_b[a] = ea
            else:
                k = parallel((ks[old], k))
                merged = namer.next("P")
                steps.append(new(Step, ("parallel", (names[old], name), merged, k)))
                names[old], ks[old] = merged, k
                enqueue(a)
                enqueue(b)
        elif len(row) == 1:
            ((other, edge),) = row.items()
            steps.append(Step("dead-end", (names[edge],), None, ks[edge]))
            net.unused.append(names[edge])
            del adj[node], adj[other][node]
            enqueue(other)
        elif not row:
            del adj[node]


def _drop_hanging(net: _Network, mass: Node, held: set[int], enqueue: Callable[[Node], None]) -> None:
    """Drop every spring outside ``held``: each is a dead end, recorded as one."""
    adj = net.adj
    dropped = set()
    for row in adj.values():
        for other, edge in list(row.items()):
            if edge not in held:
                del row[other]
                dropped.add(edge)
    for edge in sorted(dropped):  # in the order the springs (or their results) were made
        net.steps.append(Step("dead-end", (net.names[edge],), None, net.ks[edge]))
        net.unused.append(net.names[edge])
    for node in [n for n, row in adj.items() if not row and n is not GROUND and n != mass]:
        del adj[node]
    for node in list(adj):
        enqueue(node)


def _nodal_core(
    system: System, net: _Network, left: list[int], unused: tuple[str, ...], *, forced: bool = False
) -> Reduction:
    """Solve the springs the rules leave by nodal analysis: one ``nodal`` step."""
    ends: dict[int, tuple[Node, Node]] = {}
    for u, row in net.adj.items():
        for v, edge in row.items():
            ends.setdefault(edge, (u, v))
    core = tuple((net.names[e], *ends[e], net.ks[e]) for e in left)
    keq = _core_keq(system, core)
    applied = not forced and any(s.rule != "rigid" for s in net.steps)
    name = net.namer.next("N")
    steps = (*net.steps, Step("nodal", tuple(c[0] for c in core), name, keq))
    method = "series-parallel+nodal" if applied else "nodal"
    return Reduction(keq=keq, steps=steps, unused=unused, method=method, core=core, spring=name)


def _core_keq(system: System, core: tuple[tuple[str, Node, Node, float], ...]) -> float:
    """keq of the core's springs (name, a, b, k) by nodal analysis."""
    from . import nodal
    from .units import si_label, stiffness_of

    unit = si_label(stiffness_of(system.kind))
    try:
        return nodal.keq([(a, b, k) for _, a, b, k in core], system.mass_node, GROUND, unit=unit)
    except UnsolvableError as exc:
        raise UnsolvableError(exc.message, file=system.file, line=system.line, field="springs") from None


def _key(node: Node) -> tuple[bool, str]:
    return (node is not GROUND, str(node))


def _leaves_in_order(system: System, dropped: list[str], steps: list[Step]) -> tuple[str, ...]:
    """The input springs inside the dropped springs, in input order."""
    if not dropped:
        return ()
    inputs = {s.result: s.springs for s in steps if s.result is not None}
    leaves: set[str] = set()
    stack = list(dropped)
    while stack:
        name = stack.pop()
        if name in inputs:
            stack.extend(inputs[name])
        else:
            leaves.add(name)
    return tuple(s.name for s in system.springs if s.name in leaves)


def _names(items: list[str], limit: int = _LIST_LIMIT) -> str:
    shown = ", ".join(items[:limit])
    return shown if len(items) <= limit else f"{shown} and {len(items) - limit} more"


def _free_body(system: System, adj: dict[Node, dict[Node, int]]) -> FreeBodyError:
    mass = system.mass_node
    if not any(mass in (s.a, s.b) for s in system.springs):
        why = f"no spring ends at node {mass!r}"
    elif not adj[mass]:
        why = f"no spring joins node {mass!r} to another node"
    else:
        why = f"no path of springs joins node {system.mass_node!r} to a support"
    supports = ", ".join(repr(g) for g in system.ground)
    return FreeBodyError(
        f"the mass is free: {why} (supports: {supports}); there is no natural frequency",
        file=system.file,
        line=system.line,
        field="springs",
    )


def _not_series_parallel(system: System, adj: dict[Node, dict[Node, int]], names: list[str]) -> NotSeriesParallelError:
    nodes = sorted(adj, key=_key)
    fixed = "ground" if system.ground == ("ground",) else f"ground ({', '.join(system.ground)})"
    springs = sorted({names[edge] for row in adj.values() for edge in row.values()})
    return NotSeriesParallelError(
        "the network is not series-parallel: series and parallel rules leave "
        f"{len(springs)} springs ({_names(springs)}) between nodes "
        f"{_names([fixed if n is GROUND else str(n) for n in nodes])}",
        file=system.file,
        line=system.line,
        field="springs",
    )
