"""Series-parallel reduction of a spring network to one spring at the mass.

The two rules are :func:`series` and :func:`parallel`; :func:`reduce_system` walks the
graph with a work list and decides where to apply them, in time linear in the number of
springs. Every step is recorded in an order fixed by the input (nodes by first
appearance), so the same input gives the same trace every time.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from typing import Any

import networkx as nx

from .errors import FreeBodyError, NotSeriesParallelError
from .model import Reduction, Spring, Step, System

#: How many springs and nodes an error message names before it says "and N more".
_LIST_LIMIT = 8


def parallel(ks: Iterable[float]) -> float:
    """Springs side by side share one deflection: their stiffnesses add."""
    return math.fsum(ks)


def series(k1: float, k2: float) -> float:
    """Springs end to end share one force: 1/k = 1/k1 + 1/k2.

    Written as ``lo / (1 + lo/hi)`` so that neither a product nor a reciprocal can
    overflow or underflow for stiffnesses anywhere in the float range.
    """
    lo, hi = (k1, k2) if k1 <= k2 else (k2, k1)
    return lo / (1.0 + lo / hi)


class _Ground:
    """The one fixed node that every support is merged into."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "ground"

    def __lt__(self, other: object) -> bool:  # sorts before every named node
        return True


GROUND = _Ground()


def build_graph(system: System) -> tuple[nx.Graph, list[Step], list[str]]:
    """The system's springs as a graph with every support merged into :data:`GROUND`.

    Springs joining the same two nodes are merged into one edge as they are added (the
    parallel rule); self-loops, which carry no load, are left out. Returns the graph (each
    edge's ``"name"`` and ``"k"`` attributes are the spring it stands for), the parallel
    steps, and the names of the self-loops.
    """
    supports = set(system.ground)
    graph = nx.Graph()
    graph.add_node(system.mass_node)
    graph.add_node(GROUND)
    groups: dict[tuple[object, object], list[Spring]] = {}
    loops: list[str] = []
    for spring in system.springs:
        a: object = GROUND if spring.a in supports else spring.a
        b: object = GROUND if spring.b in supports else spring.b
        if a == b:
            loops.append(spring.name)
            continue
        groups.setdefault((a, b) if (b, a) not in groups else (b, a), []).append(spring)
    names = _Namer(s.name for s in system.springs)
    steps: list[Step] = []
    for (a, b), members in groups.items():
        if len(members) == 1:
            graph.add_edge(a, b, name=members[0].name, k=members[0].k)
            continue
        k = parallel(s.k for s in members)
        name = names.parallel()
        steps.append(Step("parallel", tuple(s.name for s in members), name, k))
        graph.add_edge(a, b, name=name, k=k)
    graph.graph["namer"] = names
    return graph, steps, loops


class _Namer:
    """Names for the springs that reductions make: ``P1, P2, …`` and ``S1, S2, …``.

    A name the input already uses is skipped, so a result never shadows a spring.
    """

    def __init__(self, taken: Iterable[str]) -> None:
        self._taken = set(taken)
        self._count = {"P": 0, "S": 0}

    def _next(self, prefix: str) -> str:
        while True:
            self._count[prefix] += 1
            name = f"{prefix}{self._count[prefix]}"
            if name not in self._taken:
                return name

    def parallel(self) -> str:
        return self._next("P")

    def series(self) -> str:
        return self._next("S")


def reduce_system(system: System) -> Reduction:
    """Reduce ``system``'s network to the stiffness ``keq`` felt by its mass.

    Raises :class:`FreeBodyError` when no spring path joins the mass to a support and
    :class:`NotSeriesParallelError` when the rules leave more than one spring.
    """
    graph, steps, unused = build_graph(system)
    mass = system.mass_node
    names: _Namer = graph.graph["namer"]
    inputs = {s.result: s.springs for s in steps}

    part = nx.node_connected_component(graph, mass)
    if GROUND not in part:
        raise _free_body(system, graph)
    outside = [n for n in graph if n not in part]
    for _, _, name in graph.edges(outside, data="name"):
        unused.append(name)
    graph.remove_nodes_from(outside)

    adj = graph.adj
    # Dead ends go first, so that a dangling branch is dropped whole, not reduced first.
    ends: deque[object] = deque()
    work: deque[object] = deque()
    for node in graph:
        _enqueue(node, adj, mass, ends, work)
    while ends or work:
        node = ends.popleft() if ends else work.popleft()
        if node not in adj:
            continue
        degree = len(adj[node])
        if degree == 1:
            ((other, edge),) = adj[node].items()
            steps.append(Step("dead-end", (edge["name"],), None, edge["k"]))
            unused.append(edge["name"])
            graph.remove_node(node)
            _enqueue(other, adj, mass, ends, work)
        elif degree == 2:
            (a, ea), (b, eb) = adj[node].items()
            k = series(ea["k"], eb["k"])
            name = names.series()
            steps.append(Step("series", (ea["name"], eb["name"]), name, k))
            inputs[name] = (ea["name"], eb["name"])
            graph.remove_node(node)
            if b in adj[a]:
                old = adj[a][b]
                k = parallel((old["k"], k))
                merged = names.parallel()
                steps.append(Step("parallel", (old["name"], name), merged, k))
                inputs[merged] = (old["name"], name)
                name = merged
                graph.add_edge(a, b, name=name, k=k)
                _enqueue(a, adj, mass, ends, work)
                _enqueue(b, adj, mass, ends, work)
            else:
                graph.add_edge(a, b, name=name, k=k)
        elif degree == 0:
            graph.remove_node(node)

    if graph.number_of_edges() != 1:
        raise _not_series_parallel(system, graph)
    (keq,) = (k for _, _, k in graph.edges(data="k"))
    return Reduction(keq=keq, steps=tuple(steps), unused=_leaves_in_order(system, unused, inputs))


def _enqueue(node: object, adj: Any, mass: str, ends: deque[object], work: deque[object]) -> None:
    """Queue an internal node that a rule may now apply to."""
    if node is GROUND or node == mass:
        return
    degree = len(adj[node])
    if degree <= 1:
        ends.append(node)
    elif degree == 2:
        work.append(node)


def _leaves_in_order(system: System, dropped: list[str], inputs: dict[str | None, tuple[str, ...]]) -> tuple[str, ...]:
    """The input springs inside the dropped springs, in input order."""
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


def _free_body(system: System, graph: nx.Graph) -> FreeBodyError:
    if len(graph.adj[system.mass_node]) == 0:
        why = f"no spring ends at node {system.mass_node!r}"
    else:
        why = f"no path of springs joins node {system.mass_node!r} to a support"
    supports = ", ".join(repr(g) for g in system.ground)
    return FreeBodyError(
        f"the mass is free: {why} (supports: {supports}); there is no natural frequency",
        file=system.file,
        line=system.line,
        field="springs",
    )


def _not_series_parallel(system: System, graph: nx.Graph) -> NotSeriesParallelError:
    nodes = sorted(graph.nodes, key=lambda n: (n is not GROUND, str(n)))
    springs = sorted(name for _, _, name in graph.edges(data="name"))
    return NotSeriesParallelError(
        "the network is not series-parallel: series and parallel rules leave "
        f"{len(springs)} springs ({_names(springs)}) between nodes "
        f"{_names([str(n) for n in nodes])}",
        file=system.file,
        line=system.line,
        field="springs",
    )
