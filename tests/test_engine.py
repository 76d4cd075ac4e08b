"""The array engine against the walk: the same keq (to 1e-12), unused and method, or the
same error, over thousands of networks; its trace replayed rule by rule; its main block
against the walk's."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest
from conftest import nodal_keq
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import networks, stiffness

from springnet import Spring, System, engine, reduce_system, series
from springnet import reduce as walk
from springnet.errors import NotSeriesParallelError
from springnet.graph import main_block as walk_main_block
from springnet.model import Reduction

METHODS = ["auto", "nodal", "series-parallel"]


def make(springs: list[tuple[str, str, float]], ground: tuple[str, ...] = ("ground",), mass: str = "mass") -> System:
    return System(
        "t", 1.0, tuple(Spring(f"k{i}", a, b, k) for i, (a, b, k) in enumerate(springs)), mass_node=mass, ground=ground
    )


def outcome(run: object, system: System, method: str) -> Reduction | tuple[type, str]:
    try:
        return run(system, method)  # type: ignore[operator]
    except Exception as exc:  # noqa: BLE001 - compared below
        return (type(exc), str(exc))


def replay(system: System, r: Reduction) -> None:
    """Every step applies its rule to springs that exist at that point, and gives the k
    the rule gives; the last result is the spring left."""
    alive = {s.name: s.k for s in system.springs}
    for step in r.steps:
        assert all(name in alive for name in step.springs), step
        ks = [alive.pop(name) for name in step.springs]
        if step.rule == "rigid":
            assert ks == [math.inf] and step.result is None
        elif step.rule == "dead-end":
            assert len(ks) == 1 and step.k == ks[0] and step.result is None
        elif step.rule == "series":
            assert len(ks) == 2 and step.k == series(*ks)
        elif step.rule == "parallel":
            assert len(ks) >= 2 and step.k == pytest.approx(math.fsum(ks), rel=4e-16)
        else:
            assert step.rule == "nodal" and step is r.steps[-1] and step.k == r.keq
        if step.result is not None:
            assert step.result not in alive
            alive[step.result] = step.k
    assert r.spring in alive and alive[r.spring] == r.keq


def agree(system: System, method: str) -> None:
    ours, theirs = outcome(engine.reduce_arrays, system, method), outcome(walk._reduce, system, method)
    if isinstance(theirs, tuple):
        assert isinstance(ours, tuple), (ours, theirs)
        assert ours[0] is theirs[0]
        if theirs[0] is not NotSeriesParallelError:  # which springs are left is named by the rules' results
            assert ours[1] == theirs[1]
        return
    assert isinstance(ours, Reduction), ours
    assert ours.keq == pytest.approx(theirs.keq, rel=1e-12)
    assert ours.unused == theirs.unused
    assert ours.method == theirs.method
    assert ours.steps == engine.reduce_arrays(system, method).steps  # the trace is fixed by the input
    assert [s for s in ours.steps if s.rule == "rigid"] == [s for s in theirs.steps if s.rule == "rigid"]
    assert {s.rule for s in ours.steps} == {s.rule for s in theirs.steps}
    replay(system, ours)


@st.composite
def shaped_networks(draw: st.DrawFn) -> System:
    """Series-parallel networks with several supports, dead ends and detached parts, with
    random springs added (bridges, cores), some springs rigid, and parts hung off a node."""
    springs, supports, _ = draw(networks())
    nodes = sorted({n for a, b, _ in springs for n in (a, b)})
    for _ in range(draw(st.integers(0, 4))):
        springs.append((draw(st.sampled_from(nodes)), draw(st.sampled_from(nodes)), draw(stiffness)))
    if draw(st.booleans()):  # a bridge hanging off one node: it carries nothing
        at = draw(st.sampled_from(nodes))
        for a, b in (("h1", "h2"), ("h1", "h3"), ("h2", "h3"), ("h2", "h4"), ("h3", "h4"), ("h1", "h4")):
            springs.append((at if a == "h1" else a, b, draw(stiffness)))
    if draw(st.booleans()):  # a bridge beside the rest: a nodal core is left
        g = draw(st.sampled_from(supports))
        for a, b in (("mass", "b1"), ("mass", "b2"), ("b1", "b2"), ("b1", g), ("b2", g)):
            springs.append((a, b, draw(stiffness)))
    springs = [(a, b, math.inf if draw(st.integers(0, 29)) == 0 else k) for a, b, k in springs]
    return System(
        "t",
        1.0,
        tuple(Spring(f"k{i}", a, b, k) for i, (a, b, k) in enumerate(springs)),
        ground=tuple(supports),
    )


@settings(max_examples=2500, deadline=None)
@given(shaped_networks(), st.sampled_from(METHODS))
def test_the_engine_agrees_with_the_walk(system: System, method: str) -> None:
    agree(system, method)


@st.composite
def random_graphs(draw: st.DrawFn) -> System:
    """Random multigraphs on a few nodes: bridges, grids of sorts, cut nodes, loops."""
    n = draw(st.integers(2, 12))
    names = ["mass", "ground", "g2", *[f"n{i}" for i in range(n)]]
    count = draw(st.integers(1, 30))
    springs = [(draw(st.sampled_from(names)), draw(st.sampled_from(names)), draw(stiffness)) for _ in range(count)]
    return make(springs, ground=("ground", "g2"))


@settings(max_examples=1500, deadline=None)
@given(random_graphs(), st.sampled_from(METHODS))
def test_the_engine_agrees_with_the_walk_on_random_graphs(system: System, method: str) -> None:
    agree(system, method)


def grid(rows: int, cols: int, rng: random.Random) -> list[tuple[str, str, float]]:
    def node(i: int, j: int) -> str:
        return "mass" if (i, j) == (0, 0) else "ground" if (i, j) == (rows - 1, cols - 1) else f"n{i}_{j}"

    out = []
    for i in range(rows):
        for j in range(cols):
            if j + 1 < cols:
                out.append((node(i, j), node(i, j + 1), rng.uniform(1, 100)))
            if i + 1 < rows:
                out.append((node(i, j), node(i + 1, j), rng.uniform(1, 100)))
    return out


@pytest.mark.parametrize(("rows", "cols"), [(2, 2), (3, 3), (4, 7), (12, 12), (30, 40)])
def test_grids_agree_and_match_an_independent_solve(rows: int, cols: int) -> None:
    springs = grid(rows, cols, random.Random(rows * cols))
    system = make(springs)
    agree(system, "auto")
    assert engine.reduce_arrays(system, "auto").keq == pytest.approx(nodal_keq(springs, "mass", ["ground"]), rel=1e-10)


def random_sp(count: int, rng: random.Random) -> list[tuple[str, str, float]]:
    """A random series-parallel network: a spring split in two or doubled, ``count`` times."""
    ends = [("mass", "ground")]
    while len(ends) < count:
        i = rng.randrange(len(ends))
        a, b = ends[i]
        if rng.random() < 0.5:
            middle = f"n{len(ends)}"
            ends[i] = (a, middle)
            ends.append((middle, b))
        else:
            ends.append((a, b))
    rng.shuffle(ends)
    return [(a, b, rng.uniform(1.0, 1e3)) for a, b in ends]


@pytest.mark.parametrize("seed", range(6))
def test_large_random_series_parallel_networks_agree(seed: int) -> None:
    rng = random.Random(seed)
    springs = random_sp(20_000, rng)
    # and dead ends, a detached part, and a chain hanging off a node
    springs += [("n5", "d1", 3.0), ("d1", "d2", 4.0), ("x1", "x2", 5.0)]
    agree(make(springs, ground=("ground",)), "auto")


def test_a_network_nested_deep_is_handed_to_the_walk() -> None:
    # k || (k in series with (k || (k in series with …))): one rule a round, 2000 rounds.
    springs = []
    outer = "mass"
    for i in range(2000):
        springs.append((outer, "ground", 1.0 + i % 7))
        springs.append((outer, f"n{i}", 2.0 + i % 5))
        outer = f"n{i}"
    springs.append((outer, "ground", 3.0))
    system = make(springs)
    ours, theirs = engine.reduce_arrays(system, "auto"), walk._reduce(system, "auto")
    assert ours == theirs  # the walk's own result


@st.composite
def simple_graphs(draw: st.DrawFn) -> tuple[int, list[tuple[int, int]]]:
    n = draw(st.integers(2, 14))
    pairs = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=40))
    edges = sorted({(min(a, b), max(a, b)) for a, b in pairs if a != b})
    return n, edges


@settings(max_examples=1500, deadline=None)
@given(simple_graphs())
def test_the_main_block_is_the_walks(graph: tuple[int, list[tuple[int, int]]]) -> None:
    n, edges = graph
    adj: dict[object, dict[object, int]] = {0: {}, 1: {}}
    for i, (a, b) in enumerate(edges):
        adj.setdefault(a, {})[b] = i
        adj.setdefault(b, {})[a] = i
    # only the part that holds the mass and reaches the ground, as the engine calls it
    part, stack = {1}, [1]
    while stack:
        for other in adj[stack.pop()]:
            if other not in part:
                part.add(other)
                stack.append(other)
    if 0 not in part:
        return
    kept = [(i, e) for i, e in enumerate(edges) if e[0] in part]
    a = np.array([e[0] for _, e in kept], dtype=np.int64)
    b = np.array([e[1] for _, e in kept], dtype=np.int64)
    held = engine.main_block(n, a, b)
    expected = walk_main_block(adj, 1, 0)
    assert {i for (i, _), h in zip(kept, held.tolist(), strict=True) if h} == expected


def test_large_networks_go_to_the_engine(monkeypatch: pytest.MonkeyPatch) -> None:
    calls = []
    real = engine.reduce_arrays

    def spy(system: System, method: str) -> Reduction:
        calls.append(len(system.springs))
        return real(system, method)

    engine.reduce_arrays(make([("mass", "ground", 1.0)]), "auto")  # SciPy imported: the lower threshold
    monkeypatch.setattr(engine, "reduce_arrays", spy)
    small = make([("mass", "ground", 1.0)] * 3)
    big = make(random_sp(walk.ARRAY_MIN_SPRINGS + 1, random.Random(1)))
    reduce_system(small)
    assert calls == []
    assert reduce_system(big).keq == pytest.approx(walk._reduce(big, "auto").keq, rel=1e-12)
    assert calls == [len(big.springs)]
