"""The reduction against independent oracles: closed forms, textbook cases, a nodal solve."""

from __future__ import annotations

import math

import networkx as nx
import pytest
from conftest import nodal_keq
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import networks, stiffness

from springnet import FreeBodyError, NotSeriesParallelError, Spring, System, parallel, reduce_system, series


def make(springs: list[tuple[str, str, float]], ground: tuple[str, ...] = ("ground",), mass: str = "mass") -> System:
    return System(
        name="t",
        mass=1.0,
        springs=tuple(Spring(f"k{i + 1}", a, b, k) for i, (a, b, k) in enumerate(springs)),
        mass_node=mass,
        ground=ground,
    )


def chain(n: int, k: float) -> list[tuple[str, str, float]]:
    nodes = ["mass", *[f"n{i}" for i in range(1, n)], "ground"]
    return [(nodes[i], nodes[i + 1], k) for i in range(n)]


@pytest.mark.parametrize(
    ("k1", "k2", "expected"),
    [
        (1000.0, 1000.0, 500.0),
        (2.0, 6.0, 1.5),
        (6.0, 2.0, 1.5),
        (1e300, 1e300, 5e299),  # k1·k2 would overflow
        (1e-300, 1e-300, 5e-301),  # 1/k would overflow
        (1e300, 1e-300, 1e-300),
    ],
)
def test_series_rule(k1: float, k2: float, expected: float) -> None:
    assert series(k1, k2) == pytest.approx(expected, rel=1e-15)


@pytest.mark.parametrize(("ks", "expected"), [([1.0], 1.0), ([1.0, 2.0, 3.0], 6.0), ([0.1] * 10, 1.0)])
def test_parallel_rule(ks: list[float], expected: float) -> None:
    assert parallel(ks) == expected  # fsum: exact for these


@pytest.mark.parametrize("n", [1, 2, 3, 7, 100, 1000])
@pytest.mark.parametrize("k", [1.0, 350.0, 2.5e7])
def test_equal_springs_in_series_give_k_over_n(n: int, k: float) -> None:
    assert reduce_system(make(chain(n, k))).keq == pytest.approx(k / n, rel=1e-12)


@pytest.mark.parametrize("n", [1, 2, 3, 7, 100])
@pytest.mark.parametrize("k", [1.0, 350.0, 2.5e7])
def test_equal_springs_in_parallel_give_n_k(n: int, k: float) -> None:
    result = reduce_system(make([("mass", "ground", k)] * n))
    assert result.keq == pytest.approx(n * k, rel=1e-15)
    assert len(result.steps) == (1 if n > 1 else 0)


def test_textbook_network_fig_2_8() -> None:
    # k1, k2 in series, in parallel with k3 above the mass; k4 and k5 below it.
    system = make(
        [
            ("ceiling", "n1", 1000),
            ("n1", "mass", 1000),
            ("ceiling", "mass", 500),
            ("mass", "floor", 300),
            ("mass", "floor", 300),
        ],
        ground=("ceiling", "floor"),
    )
    r = reduce_system(system)
    assert r.keq == 1000 * 1000 / 2000 + 500 + 300 + 300 == 1600
    assert [(s.rule, s.springs, s.result, s.k) for s in r.steps] == [
        ("parallel", ("k3", "k4", "k5"), "P1", 1100.0),
        ("series", ("k1", "k2"), "S1", 500.0),
        ("parallel", ("P1", "S1"), "P2", 1600.0),
    ]
    assert r.method == "series-parallel"
    assert r.unused == ()


def test_series_result_meeting_a_parallel_spring_is_merged() -> None:
    r = reduce_system(make([("mass", "a", 2.0), ("a", "ground", 2.0), ("mass", "ground", 3.0)]))
    assert r.keq == 4.0
    assert [s.rule for s in r.steps] == ["series", "parallel"]


def test_dead_ends_detached_parts_and_self_loops_are_unused() -> None:
    springs = [
        ("mass", "ground", 100.0),  # k1 carries the load
        ("mass", "tip", 5.0),  # k2: dead end
        ("tip", "tip2", 5.0),  # k3: dead end behind it
        ("x", "y", 7.0),  # k4: touches neither terminal
        ("mass", "mass", 9.0),  # k5: self-loop
        ("ceiling", "ground", 9.0),  # k6: support to support, a self-loop of the fixed node
    ]
    r = reduce_system(make(springs, ground=("ground", "ceiling")))
    assert r.keq == 100.0
    assert r.unused == ("k2", "k3", "k4", "k5", "k6")
    assert [s.rule for s in r.steps] == ["dead-end", "dead-end"]


def test_dead_end_that_is_itself_a_reduced_branch_reports_its_springs() -> None:
    springs = [("mass", "ground", 1.0), ("mass", "a", 1.0), ("a", "b", 1.0), ("a", "b", 1.0), ("b", "c", 1.0)]
    r = reduce_system(make(springs))
    assert r.keq == 1.0
    assert r.unused == ("k2", "k3", "k4", "k5")


def test_generated_names_never_shadow_input_names() -> None:
    system = System(
        name="t",
        mass=1.0,
        springs=(
            Spring("P1", "mass", "ground", 1.0),
            Spring("S1", "mass", "ground", 1.0),
            Spring("x", "mass", "a", 1.0),
            Spring("y", "a", "ground", 1.0),
        ),
    )
    r = reduce_system(system)
    assert {s.result for s in r.steps}.isdisjoint({"P1", "S1"})
    assert r.keq == 2.5


def test_free_mass() -> None:
    with pytest.raises(FreeBodyError, match="no path of springs joins node 'mass' to a support"):
        reduce_system(make([("mass", "a", 1.0), ("b", "ground", 1.0)]))
    with pytest.raises(FreeBodyError, match="no spring ends at node 'cart'"):
        reduce_system(make([("mass", "ground", 1.0)], mass="cart"))


def bridge_keq(k1: float, k2: float, k3: float, k4: float, k5: float) -> float:
    """Closed form of the bridge a-b (k1), a-c (k2), b-c (k3), b-d (k4), c-d (k5), from a to d."""
    top = k1 * k2 * (k4 + k5) + (k1 + k2) * k4 * k5 + k3 * (k1 + k2) * (k4 + k5)
    return top / ((k1 + k4) * (k2 + k5) + k3 * (k1 + k2 + k4 + k5))


@pytest.mark.parametrize("ks", [(1.0, 1.0, 1.0, 1.0, 1.0), (1.0, 2.0, 3.0, 4.0, 5.0), (1e3, 2e5, 7.0, 3e4, 0.5)])
def test_bridge_by_nodal_analysis_matches_its_closed_form(ks: tuple[float, ...]) -> None:
    names = [("a", "b"), ("a", "c"), ("b", "c"), ("b", "d"), ("c", "d")]
    bridge = [(a, b, k) for (a, b), k in zip(names, ks, strict=True)]
    r = reduce_system(make(bridge, ground=("d",), mass="a"))
    assert r.keq == pytest.approx(bridge_keq(*ks), rel=1e-12)
    assert r.method == "nodal"
    assert r.steps[-1].rule == "nodal" and r.steps[-1].springs == ("k1", "k2", "k3", "k4", "k5")


def test_bridge_is_not_series_parallel_when_asked_for_rules_only() -> None:
    bridge = [("a", "b", 1.0), ("a", "c", 2.0), ("b", "c", 3.0), ("b", "d", 4.0), ("c", "d", 5.0)]
    with pytest.raises(NotSeriesParallelError) as info:
        reduce_system(make(bridge, ground=("d",), mass="a"), method="series-parallel")
    assert "leave 5 springs (k1, k2, k3, k4, k5) between nodes ground (d), a, b, c" in str(info.value)


def test_bridge_inside_series_parallel_parts() -> None:
    # A bridge behind a series spring, with a parallel pair on one arm and a dead end.
    springs = [
        ("mass", "a", 10.0),
        ("a", "b", 1.0),
        ("a", "b", 1.0),
        ("a", "c", 2.0),
        ("b", "c", 3.0),
        ("b", "d", 4.0),
        ("c", "d", 5.0),
        ("c", "tip", 9.0),
    ]
    r = reduce_system(make(springs, ground=("d",)))
    assert r.keq == pytest.approx(series(10.0, bridge_keq(2.0, 2.0, 3.0, 4.0, 5.0)), rel=1e-12)
    assert r.method == "series-parallel+nodal"
    # 'a' meets three springs, so the spring from the mass joins the core with the bridge.
    assert [(s.rule, s.springs, s.result) for s in r.steps] == [
        ("parallel", ("k2", "k3"), "P1"),
        ("dead-end", ("k8",), None),
        ("nodal", ("k1", "P1", "k4", "k5", "k6", "k7"), "N1"),
    ]
    assert r.unused == ("k8",)


@pytest.mark.parametrize(("rows", "cols"), [(2, 2), (3, 4), (6, 6), (10, 7)])
def test_grid_matches_an_independent_dense_solve(rows: int, cols: int) -> None:
    springs = []
    for i in range(rows):
        for j in range(cols):
            if j + 1 < cols:
                springs.append((f"n{i}_{j}", f"n{i}_{j + 1}", 100.0 + i + 3 * j))
            if i + 1 < rows:
                springs.append((f"n{i}_{j}", f"n{i + 1}_{j}", 50.0 + 2 * i + j))
    springs = [(a.replace("n0_0", "mass"), b.replace(f"n{rows - 1}_{cols - 1}", "ground"), k) for a, b, k in springs]
    r = reduce_system(make(springs))
    assert r.keq == pytest.approx(nodal_keq(springs, "mass", ["ground"]), rel=1e-12)


def test_same_input_gives_the_same_trace() -> None:
    springs = [("mass", f"n{i}", float(i + 1)) for i in range(20)] + [(f"n{i}", "ground", 2.0) for i in range(20)]
    traces = {tuple(reduce_system(make(springs)).steps) for _ in range(5)}
    assert len(traces) == 1


@settings(max_examples=300, deadline=None)
@given(networks())
def test_random_series_parallel_networks_match_nodal_solve(net: tuple) -> None:
    springs, supports, closed_form = net
    r = reduce_system(make(springs, ground=tuple(supports)))
    assert r.keq == pytest.approx(nodal_keq(springs, "mass", supports), rel=1e-9)
    assert r.keq == pytest.approx(closed_form, rel=1e-12)
    assert set(r.unused) == {f"k{i + 1}" for i in range(len(springs))} - loaded_springs(springs, supports)
    assert len(set(r.unused)) == len(r.unused)


def loaded_springs(springs: list[tuple[str, str, float]], supports: list[str]) -> set[str]:
    """Independent oracle (networkx): a spring carries load iff it shares a biconnected
    component with a virtual spring from the mass to the ground."""
    merged = [("⏚" if a in supports else a, "⏚" if b in supports else b) for a, b, _ in springs]
    graph = nx.Graph([e for e in merged if e[0] != e[1]])
    graph.add_edge("mass", "⏚")
    for component in nx.biconnected_component_edges(graph):
        edges = {frozenset(e) for e in component}
        if frozenset(("mass", "⏚")) in edges:
            break
    return {f"k{i + 1}" for i, e in enumerate(merged) if e[0] != e[1] and frozenset(e) in edges}


def test_long_chain_is_exact_and_linear() -> None:
    n = 20_000
    r = reduce_system(make(chain(n, 3.0)))
    assert r.keq == pytest.approx(3.0 / n, rel=1e-10)
    assert len(r.steps) == n - 1
    assert math.isfinite(r.keq)


def test_to_networkx_has_one_edge_per_spring_and_merged_supports() -> None:
    from springnet.graph import to_networkx

    system = make([("ceiling", "n1", 1.0), ("n1", "mass", 2.0), ("mass", "floor", 3.0)], ground=("ceiling", "floor"))
    graph = to_networkx(system)
    assert {(frozenset((u, v)), key, k) for u, v, key, k in graph.edges(keys=True, data="k")} == {
        (frozenset(("ground", "n1")), "k1", 1.0),
        (frozenset(("n1", "mass")), "k2", 2.0),
        (frozenset(("mass", "ground")), "k3", 3.0),
    }
    assert graph.nodes["mass"]["role"] == "mass" and graph.nodes["ground"]["role"] == "support"
    separate = to_networkx(system, merge_supports=False)
    assert {"ceiling", "floor"} <= set(separate) and "ground" not in separate


@settings(max_examples=200, deadline=None)
@given(networks())
def test_nodal_route_agrees_with_the_rules_on_series_parallel_networks(net: tuple) -> None:
    springs, supports, _ = net
    system = make(springs, ground=tuple(supports))
    by_rules, by_nodes = reduce_system(system), reduce_system(system, method="nodal")
    assert by_nodes.keq == pytest.approx(by_rules.keq, rel=1e-12)
    assert by_nodes.method == "nodal"


@st.composite
def random_graphs(draw: st.DrawFn) -> list[tuple[str, str, float]]:
    """Connected random networks, most of them not series-parallel."""
    n = draw(st.integers(3, 12))
    nodes = ["mass", "ground", *(f"n{i}" for i in range(n - 2))]
    # A random spanning tree keeps every node connected, then extra edges make cycles.
    springs = []
    for i in range(1, n):
        springs.append((nodes[draw(st.integers(0, i - 1))], nodes[i], draw(stiffness)))
    for _ in range(draw(st.integers(0, 2 * n))):
        a, b = draw(st.sampled_from(nodes)), draw(st.sampled_from(nodes))
        if a != b:
            springs.append((a, b, draw(stiffness)))
    return springs


@settings(max_examples=300, deadline=None)
@given(random_graphs())
def test_any_network_matches_an_independent_dense_solve(springs: list[tuple[str, str, float]]) -> None:
    r = reduce_system(make(springs))
    assert r.keq == pytest.approx(nodal_keq(springs, "mass", ["ground"]), rel=1e-10)
    assert r.method in ("series-parallel", "nodal", "series-parallel+nodal")


def test_rigid_links_join_their_nodes() -> None:
    inf = math.inf
    # mass -k1- n1 =rigid= n2, and n1, n2 each to ground: k1 in series with (k3 + k4).
    springs = [("mass", "n1", 30.0), ("n1", "n2", inf), ("n1", "ground", 10.0), ("n2", "ground", 20.0)]
    r = reduce_system(make(springs))
    assert r.keq == pytest.approx(series(30.0, 30.0), rel=1e-15)
    assert r.steps[0] == ("rigid", ("k2",), None, None)
    # The same with the rigid link replaced by a very stiff spring, solved independently.
    stiff = [(a, b, 1e13 if k == inf else k) for a, b, k in springs]
    assert r.keq == pytest.approx(nodal_keq(stiff, "mass", ["ground"]), rel=1e-9)


def test_rigid_link_to_a_support_makes_a_node_part_of_the_ground() -> None:
    springs = [("mass", "a", 5.0), ("a", "ground", math.inf), ("mass", "ground", 7.0)]
    assert reduce_system(make(springs)).keq == 12.0


def test_rigid_link_from_mass_to_ground_is_a_clear_error() -> None:
    from springnet import RigidBodyError

    with pytest.raises(RigidBodyError, match=r"joined rigidly to a support \(rigid links: k2\)"):
        reduce_system(make([("mass", "ground", 5.0), ("mass", "ground", math.inf)]))


def test_parts_hanging_off_one_node_carry_no_load() -> None:
    # A complete graph K4 on the mass and another on the ground: neither is series-parallel,
    # and neither lies on a path from the mass to the ground.
    springs = [("mass", "ground", 100.0)]
    for hub, (a, b, c) in (("mass", ("a", "b", "c")), ("ground", ("x", "y", "z"))):
        springs += [(hub, a, 1.0), (hub, b, 1.0), (hub, c, 1.0), (a, b, 1.0), (b, c, 1.0), (a, c, 1.0)]
    springs += [("mass", "p", 2.0), ("p", "ground", 2.0)]
    r = reduce_system(make(springs))
    assert r.keq == 101.0 and r.method == "series-parallel"
    assert set(r.unused) == {f"k{i}" for i in range(2, 14)}
    assert reduce_system(make(springs), method="series-parallel").keq == 101.0


def test_main_block_is_the_springs_on_paths_from_mass_to_ground() -> None:
    from springnet.reduce import main_block

    edges = [("mass", "a"), ("a", "b"), ("b", "mass"), ("a", "ground"), ("b", "c"), ("c", "d"), ("d", "b")]
    adj: dict = {}
    for i, (u, v) in enumerate(edges):
        adj.setdefault(u, {})[v] = i
        adj.setdefault(v, {})[u] = i
    assert main_block(adj, "mass", "ground") == {0, 1, 2, 3}
    assert "ground" not in adj["mass"]  # the virtual spring is taken away again


@st.composite
def shaped(draw: st.DrawFn) -> tuple[list[tuple[str, str]], list[str], list[bool]]:
    """A network's shape: its edges (series-parallel, with bridges and grids added so that
    a nodal core is left at times), its supports, and which edges are rigid links."""
    springs, supports, _ = draw(networks())
    edges = [(a, b) for a, b, _ in springs]
    nodes = sorted({n for e in edges for n in e})
    for _ in range(draw(st.integers(0, 4))):
        a, b = draw(st.sampled_from(nodes)), draw(st.sampled_from(nodes))
        edges.append((a, b))
    rigid = [draw(st.integers(0, 9)) == 0 for _ in edges]
    return edges, supports, rigid


@settings(max_examples=300, deadline=None)
@given(shaped(), st.data())
def test_a_network_of_a_known_shape_replays_to_what_the_rules_give(shape: tuple, data: st.DataObject) -> None:
    """The second network of a shape replays the first one's steps with its own values:
    the result must be the plain reduction's, bit for bit, or the same error."""
    from springnet import reduce as module

    edges, supports, rigid = shape
    method = data.draw(st.sampled_from(["auto", "nodal", "series-parallel"]))

    def system() -> System:
        ks = [math.inf if r else data.draw(stiffness) for r in rigid]
        return System(
            "s",
            1.0,
            tuple(Spring(f"k{i}", a, b, k) for i, ((a, b), k) in enumerate(zip(edges, ks, strict=True))),
            ground=tuple(supports),
        )

    def outcome(run: object, s: System) -> object:
        try:
            return run(s, method)  # type: ignore[operator]
        except Exception as exc:  # noqa: BLE001 - the same error either way
            return (type(exc), str(exc))

    module._PLANS.clear()
    first, second = system(), system()
    assert outcome(reduce_system, first) == outcome(module._reduce, first)
    assert outcome(reduce_system, second) == outcome(module._reduce, second)
