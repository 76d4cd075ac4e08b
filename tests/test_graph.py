"""The network primitives (springnet.graph) on their own, against networkx as the oracle."""

from __future__ import annotations

import copy
import math
import pickle

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from springnet import RigidBodyError, Spring, System
from springnet.graph import (
    GROUND,
    Joins,
    adjacency,
    fixed_name,
    ground_map,
    join_rigid,
    main_block,
    node_map,
    reach,
    to_networkx,
)

NAMES = ["mass", "ground", "floor", "a", "b", "c", "d", "e"]


@st.composite
def systems(draw: st.DrawFn, rigid: bool = False) -> System:
    """A system on a few nodes: any springs between them (self-loops too), one to five
    supports (``ground`` among them or not), some links rigid when ``rigid``."""
    supports = draw(st.lists(st.sampled_from([n for n in NAMES if n != "mass"]), min_size=1, max_size=5, unique=True))
    ends = draw(st.lists(st.tuples(st.sampled_from(NAMES), st.sampled_from(NAMES)), max_size=14))
    ks = draw(
        st.lists(st.sampled_from([1.0, 2.5, math.inf] if rigid else [1.0, 2.5]), min_size=len(ends), max_size=len(ends))
    )
    springs = tuple(Spring(f"k{i + 1}", a, b, k) for i, ((a, b), k) in enumerate(zip(ends, ks, strict=True)))
    return System(name="t", mass=1.0, springs=springs, ground=tuple(supports))


def merged_graph(system: System, springs: tuple[Spring, ...]) -> nx.MultiGraph:
    """``springs`` with every support one node "⏚", written here independently."""
    graph = nx.MultiGraph()
    graph.add_nodes_from(["⏚", system.mass_node])
    for s in springs:
        graph.add_edge(*("⏚" if n in system.ground else n for n in (s.a, s.b)), key=s.name)
    return graph


def test_ground_is_one_node_that_pickles_and_copies_as_itself() -> None:
    assert repr(GROUND) == str(GROUND) == "ground"
    assert GROUND != "ground"  # never confused with a node of that name
    assert pickle.loads(pickle.dumps(GROUND)) is GROUND
    assert copy.deepcopy(GROUND) is GROUND
    assert copy.deepcopy({"core": (("k1", "a", GROUND, 1.0),)})["core"][0][2] is GROUND


@given(systems())
def test_ground_map_merges_every_support_and_only_them(system: System) -> None:
    at, named = ground_map(system), ground_map(system, "fixed")
    for node in NAMES:
        if node in system.ground:
            assert at(node) is GROUND and named(node) == "fixed"
        else:
            assert at(node) == named(node) == node


@given(systems())
def test_fixed_name_is_ground_unless_a_node_that_is_no_support_has_that_name(system: System) -> None:
    taken = any("ground" in (s.a, s.b) for s in system.springs) and "ground" not in system.ground
    assert fixed_name(system) == (system.ground[0] if taken else "ground")


@given(systems())
def test_to_networkx_merged_is_the_springs_with_the_supports_as_one_node(system: System) -> None:
    graph = to_networkx(system)
    fixed = fixed_name(system)
    oracle = nx.relabel_nodes(merged_graph(system, system.springs), {"⏚": fixed})
    assert set(graph) == set(oracle)
    assert {key: frozenset((u, v)) for u, v, key in graph.edges(keys=True)} == {
        key: frozenset((u, v)) for u, v, key in oracle.edges(keys=True)
    }
    assert graph.nodes[fixed]["role"] == "support" and graph.nodes[system.mass_node]["role"] == "mass"
    assert all(graph.nodes[n]["role"] == "node" for n in graph if n not in (fixed, system.mass_node))
    assert {key: k for *_, key, k in graph.edges(keys=True, data="k")} == {s.name: s.k for s in system.springs}


@given(systems())
def test_to_networkx_apart_keeps_every_support(system: System) -> None:
    graph = to_networkx(system, merge_supports=False)
    assert set(graph) == {system.mass_node, *system.ground, *(n for s in system.springs for n in (s.a, s.b))}
    assert all(graph.nodes[g]["role"] == "support" for g in system.ground)
    assert sorted(key for *_, key in graph.edges(keys=True)) == sorted(s.name for s in system.springs)


@settings(max_examples=200)
@given(
    st.lists(st.tuples(st.integers(0, 12), st.integers(0, 12)), max_size=25),
    st.sets(st.integers(0, 14), min_size=1, max_size=3),
)
def test_reach_from_a_set_of_nodes_is_their_connected_components(edges: list, starts: set) -> None:
    graph = nx.Graph()
    graph.add_nodes_from(starts)
    graph.add_edges_from(edges)
    expected = set().union(*(nx.node_connected_component(graph, s) for s in starts))
    adj = adjacency(edges)
    assert reach(adj, starts) == expected
    assert reach({n: set(v) for n, v in adj.items()}, iter(starts)) == expected  # any iterables
    assert reach(adj, []) == set()


@given(st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), max_size=15))
def test_adjacency_lists_each_edge_from_both_ends(edges: list) -> None:
    adj = adjacency(edges)
    for node, others in adj.items():
        assert sorted(others) == sorted([b for a, b in edges if a == node] + [a for a, b in edges if b == node])
    assert set(adj) == {n for e in edges for n in e}


@settings(max_examples=300)
@given(systems(rigid=True))
def test_join_rigid_joins_exactly_the_rigid_components(system: System) -> None:
    rigid = tuple(s for s in system.springs if s.k == math.inf)
    components = {n: frozenset(c) for c in nx.connected_components(merged_graph(system, rigid)) for n in c}
    if "⏚" in components[system.mass_node]:
        with pytest.raises(RigidBodyError, match="the mass is joined rigidly to a support"):
            join_rigid(system)
        with pytest.raises(RigidBodyError):
            node_map(system)
        return
    joins = join_rigid(system)
    assert isinstance(joins, Joins)
    # Each node's place: the fixed node if a support is in its rigid part, else the mass if
    # it is, else one node of the part; two nodes share a place just when they share a part.
    at, where = ground_map(system), node_map(system)

    def part(n: str) -> frozenset:
        key = "⏚" if n in system.ground else n
        return components.get(key, frozenset([key]))

    for n in NAMES:
        assert where(n) == joins.where.get(at(n), at(n))
        if "⏚" in part(n):
            assert where(n) is GROUND
        elif system.mass_node in part(n):
            assert where(n) == system.mass_node
        else:
            assert where(n) in part(n)
        assert {m for m in NAMES if where(m) == where(n)} == {m for m in NAMES if part(m) == part(n)}
    # Every rigid link is a rigid step, or idle (a self-loop once the supports are one node).
    loops = [s.name for s in rigid if ("⏚" if s.a in system.ground else s.a) == ("⏚" if s.b in system.ground else s.b)]
    assert joins.idle == tuple(loops)
    assert joins.links == tuple(s.name for s in rigid if s.name not in loops)


def test_join_rigid_without_rigid_links_joins_nothing() -> None:
    system = System(name="t", mass=1.0, springs=(Spring("k", "mass", "ground", 1.0),))
    assert join_rigid(system) == Joins({})
    assert node_map(system)("ground") is GROUND and node_map(system)("mass") == "mass"


def test_a_rigid_mass_names_the_shortest_chain_of_links() -> None:
    inf = math.inf
    springs = (
        Spring("r1", "mass", "a", inf),
        Spring("r2", "a", "b", inf),
        Spring("r3", "b", "floor", inf),
        Spring("k", "mass", "ground", 1.0),
        Spring("r4", "a", "ground", inf),
    )
    system = System(name="t", mass=1.0, springs=springs, ground=("ground", "floor"), line=3)
    with pytest.raises(RigidBodyError) as info:
        join_rigid(system)
    assert "(rigid links: r1, r2, r3)" in str(info.value)
    assert info.value.field == "springs[2]" and info.value.line == 3


@st.composite
def simple_graphs(draw: st.DrawFn) -> list[tuple[int, int]]:
    """Distinct edges between distinct nodes 0..7 (0 the mass, 1 the ground)."""
    pairs = [(u, v) for u in range(8) for v in range(u + 1, 8)]
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=16))
    return [(v, u) if draw(st.booleans()) else (u, v) for u, v in chosen]


@settings(max_examples=300)
@given(simple_graphs())
def test_main_block_is_networkx_biconnected_block_of_mass_and_ground(edges: list[tuple[int, int]]) -> None:
    mass, ground = 0, 1
    adj: dict = {mass: {}, ground: {}}
    for i, (u, v) in enumerate(edges):
        adj.setdefault(u, {})[v] = i
        adj.setdefault(v, {})[u] = i
    before = copy.deepcopy(adj)
    graph = nx.Graph()
    graph.add_edges_from((u, v, {"id": i}) for i, (u, v) in enumerate(edges))
    graph.add_edge(mass, ground, id=graph.edges[mass, ground]["id"] if graph.has_edge(mass, ground) else -1)
    block = next(c for c in nx.biconnected_component_edges(graph) if {mass, ground} in [set(e) for e in c])
    expected = {graph.edges[e]["id"] for e in block} - {-1}
    assert main_block(adj, mass, ground) == expected
    assert adj == before  # the virtual spring is taken away again


def test_the_reduction_still_offers_what_others_import_from_it() -> None:
    from springnet import reduce

    assert reduce.GROUND is GROUND and reduce.node_map is node_map and reduce.main_block is main_block
