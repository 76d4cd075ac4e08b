"""The network's primitives, one home for them: the supports merged to one fixed node,
each node's place in the network, reach, rigid joins and the loaded block; and the network
as a networkx graph, for analysis and drawing beyond the reduction.

All are plain functions on a :class:`~springnet.model.System` or on an adjacency map (node
→ its neighbours), or small frozen values. None assumes one mass node where it costs
nothing not to: :func:`reach` starts from a set of nodes.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Hashable, Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .errors import RigidBodyError
from .model import Spring, System

if TYPE_CHECKING:
    import networkx as nx


class _Ground:
    """The one fixed node that every support is merged into."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "ground"

    def __reduce__(self) -> str:
        return "GROUND"  # pickled and copied as the one instance, so ``is GROUND`` holds


GROUND = _Ground()

#: A node of the network: a node's name, or :data:`GROUND`.
Node = Hashable


def ground_map(system: System, fixed: Node = GROUND) -> Callable[[str], Node]:
    """Each node with the supports merged: ``fixed`` for a support, else the node itself."""
    supports = frozenset(system.ground)

    def at(node: str) -> Node:
        return fixed if node in supports else node

    return at


def fixed_name(system: System) -> str:
    """The name the merged supports go by in a graph: ``ground``, or the first support's
    name if a spring's end that is no support is already called ``ground``."""
    if "ground" not in system.ground and any("ground" in (s.a, s.b) for s in system.springs):
        return system.ground[0]
    return "ground"


@dataclass(frozen=True, slots=True)
class Joins:
    """What the rigid links make of a network.

    ``where`` maps each node a rigid link joined to the node it became (a node not in it is
    itself); ``links`` are the rigid links that join two nodes or repeat a join (each one a
    ``rigid`` step), and ``idle`` those from a node to itself, which carry nothing; both in
    input order.
    """

    where: Mapping[Node, Node]
    links: tuple[str, ...] = ()
    idle: tuple[str, ...] = ()


def root_of(parent: dict[Any, Any], n: Any) -> Any:
    """The root of ``n`` in a disjoint-set forest held as ``parent`` (absent: its own
    root), the path to it compressed on the way."""
    root = n
    while parent.get(root, root) != root:
        root = parent[root]
    while parent.get(n, n) != root:
        parent[n], n = root, parent[n]
    return root


def join_rigid(system: System) -> Joins:
    """Join the nodes of each rigid link (``k`` = inf) into one, supports merged into
    :data:`GROUND`.

    The joined node is :data:`GROUND` if a support is among them, else the mass's node if
    it is, else one of them. A rigid link from the mass to a support leaves nothing to
    vibrate: :class:`RigidBodyError`, naming the chain of links.
    """
    rigid = [s for s in system.springs if s.k == math.inf]
    if not rigid:
        return Joins({})
    at = ground_map(system)
    mass = system.mass_node
    parent: dict[Node, Node] = {}
    links: list[str] = []
    idle: list[str] = []

    def find(n: Node) -> Node:
        return root_of(parent, n)

    def rank(n: Node) -> int:
        return 0 if n is GROUND else 1 if n == mass else 2

    for i, spring in enumerate(rigid):
        ends = at(spring.a), at(spring.b)
        a, b = find(ends[0]), find(ends[1])
        if a == b:  # already one node: a self-loop carries nothing, else it is redundant
            (idle if ends[0] == ends[1] else links).append(spring.name)
            continue
        if rank(b) < rank(a):
            a, b = b, a
        parent[b] = a
        links.append(spring.name)
        if find(mass) is GROUND:
            raise _rigid_body(system, rigid[: i + 1])
    return Joins({n: find(n) for n in list(parent)}, tuple(links), tuple(idle))


def _rigid_body(system: System, links: list[Spring]) -> RigidBodyError:
    """The error for rigid ``links`` (the last closing the chain) that fix the mass to a
    support: it names the chain of links from the mass to the support, and the last one's line."""
    at = ground_map(system)
    ends: dict[Node, list[tuple[Node, str]]] = {}
    for link in links:
        a, b = at(link.a), at(link.b)
        ends.setdefault(a, []).append((b, link.name))
        ends.setdefault(b, []).append((a, link.name))
    came: dict[Node, tuple[Node, str] | None] = {system.mass_node: None}
    queue: deque[Node] = deque([system.mass_node])
    while queue and GROUND not in came:  # the shortest chain, breadth first
        node = queue.popleft()
        for other, name in ends.get(node, ()):
            if other not in came:
                came[other] = (node, name)
                queue.append(other)
    chain: list[str] = []
    step = came.get(GROUND)
    while step is not None:
        chain.append(step[1])
        step = came[step[0]]
    last = links[-1]
    index = next(i for i, s in enumerate(system.springs) if s is last)
    line = system.locate(("springs", index)) if system.locate is not None else None
    return RigidBodyError(
        f"the mass is joined rigidly to a support (rigid links: {', '.join(reversed(chain))}): it cannot vibrate",
        file=system.file,
        line=line if line is not None else system.line,
        field=f"springs[{index}]",
    )


def node_map(system: System) -> Callable[[str], Node]:
    """Each node's place in the reduced network: :data:`GROUND` for a support, the node a
    rigid link joined it to, or itself. (:class:`RigidBodyError` as :func:`join_rigid`.)"""
    at = ground_map(system)
    merged = join_rigid(system).where

    def where(node: str) -> Node:
        n = at(node)
        return merged.get(n, n)

    return where


def adjacency(pairs: Iterable[tuple[Node, Node]]) -> dict[Node, list[Node]]:
    """The adjacency map of the edges ``pairs`` (their two ends): each node's neighbours."""
    adj: dict[Node, list[Node]] = {}
    for a, b in pairs:
        adj.setdefault(a, []).append(b)
        adj.setdefault(b, []).append(a)
    return adj


def reach(adj: Mapping[Node, Iterable[Node]], starts: Iterable[Node]) -> set[Node]:
    """The nodes joined to any of ``starts`` in an adjacency map (node → its neighbours),
    ``starts`` among them."""
    seen = set(starts)
    stack = list(seen)
    while stack:
        for other in adj.get(stack.pop(), ()):
            if other not in seen:
                seen.add(other)
                stack.append(other)
    return seen


def main_block(adj: dict[Node, dict[Node, int]], mass: Node, ground: Node) -> set[int]:
    """The springs (edge ids) of the biconnected block holding a virtual spring mass–ground.

    ``adj[u][v]`` is the id of the one spring between ``u`` and ``v`` (ids ≥ 0); both
    ``mass`` and ``ground`` are in it. A spring carries load only if it lies on a path from
    the mass to the ground that repeats no node: exactly the springs of that block. Tarjan's
    depth-first search with a stack of edges, iterative (no recursion limit), linear in the
    springs: 1.6 s for 10^6. The virtual spring is added to ``adj`` for the search and taken
    away again.
    """
    virtual = adj[mass].get(ground)
    added = virtual is None
    if added:
        virtual = -1
        adj[mass][ground] = adj[ground][mass] = -1
    try:
        disc = {mass: 0}  # discovery order
        low = [0]  # by discovery order: the earliest node reachable by one back edge
        edges: list[int] = []
        stack = [(mass, -2, iter(adj[mass].items()))]
        while stack:
            node, via, neighbours = stack[-1]
            d = disc[node]
            for other, edge in neighbours:
                if edge == via:
                    continue
                seen = disc.get(other)
                if seen is None:
                    disc[other] = len(low)
                    low.append(len(low))
                    edges.append(edge)
                    stack.append((other, edge, iter(adj[other].items())))
                    break
                if seen < d:  # a back edge
                    edges.append(edge)
                    low[d] = min(low[d], seen)
            else:
                stack.pop()
                if stack:
                    parent = disc[stack[-1][0]]
                    low[parent] = min(low[parent], low[d])
                    if low[d] >= parent:  # ``node``'s subtree and its edge to the parent: a block
                        cut = len(edges) - 1
                        while edges[cut] != via:
                            cut -= 1
                        block = edges[cut:]
                        del edges[cut:]
                        if virtual in block:
                            return {e for e in block if e != -1}
        return set()
    finally:
        if added:
            del adj[mass][ground], adj[ground][mass]


def to_networkx(system: System, *, merge_supports: bool = True) -> nx.MultiGraph:
    """The network as a ``networkx.MultiGraph``: one edge per spring, keyed by its name.

    Each edge has ``k`` (N/m); each node has ``role``: ``mass``, ``support`` or ``node``.
    With ``merge_supports`` every support is the single node :func:`fixed_name` (``ground``,
    or the first support's name if a node is already called ``ground``), as the reduction
    sees it.
    """
    import networkx as nx

    fixed = fixed_name(system)
    at: Callable[[str], Node] = ground_map(system, fixed) if merge_supports else str
    graph = nx.MultiGraph(name=system.name)
    graph.add_node(system.mass_node, role="mass")
    for g in [fixed] if merge_supports else system.ground:
        graph.add_node(g, role="support")
    for spring in system.springs:
        a, b = at(spring.a), at(spring.b)
        for n in (a, b):
            if n not in graph:
                graph.add_node(n, role="node")
        graph.add_edge(a, b, key=spring.name, k=spring.k)
    return graph
