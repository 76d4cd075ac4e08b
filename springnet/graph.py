"""A system's springs as a networkx graph, for analysis and drawing beyond the reduction."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .model import System

if TYPE_CHECKING:
    import networkx as nx


def to_networkx(system: System, *, merge_supports: bool = True) -> nx.MultiGraph:
    """The network as a ``networkx.MultiGraph``: one edge per spring, keyed by its name.

    Each edge has ``k`` (N/m); each node has ``role``: ``mass``, ``support`` or ``node``.
    With ``merge_supports`` every support is the single node ``ground`` (named after the
    first support if a node is already called ``ground``), as the reduction sees it.
    """
    import networkx as nx

    supports = set(system.ground)
    fixed = "ground" if merge_supports else None
    if merge_supports and any("ground" in (s.a, s.b) for s in system.springs) and "ground" not in supports:
        fixed = system.ground[0]
    graph = nx.MultiGraph(name=system.name)
    graph.add_node(system.mass_node, role="mass")
    for g in [fixed] if fixed is not None else system.ground:
        graph.add_node(g, role="support")
    for spring in system.springs:
        a = fixed if fixed is not None and spring.a in supports else spring.a
        b = fixed if fixed is not None and spring.b in supports else spring.b
        for n in (a, b):
            if n not in graph:
                graph.add_node(n, role="node")
        graph.add_edge(a, b, key=spring.name, k=spring.k)
    return graph
