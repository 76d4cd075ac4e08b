"""Large networks on arrays against tuples: springs read as columns (SpringTable) are the
springs the loader reads one by one and reduce to the same reduction; the engine's steps
kept as arrays (StepArrays) read as the tuple of the same steps, and write the JSON that
orjson writes of that tuple's objects, byte for byte."""

from __future__ import annotations

import io
import json
import math
import pickle
import random
from dataclasses import replace
from typing import Any

import numpy as np
import orjson
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_engine import METHODS, outcome, random_graphs, replay, shaped_networks
from test_several import several

from springnet import Spring, System, engine, loader
from springnet import reduce as walk
from springnet.engine import StepArrays, first_seen
from springnet.model import SpringTable, step_dicts
from springnet.pipeline import solve_text
from springnet.render import render


def tabled(system: System) -> tuple[System, System]:
    """``system`` with its springs named k1, k2, … by position, as tuples and as a table."""
    springs = tuple(Spring(f"k{i}", s.a, s.b, s.k) for i, s in enumerate(system.springs, 1))
    nodes, index = first_seen([x for s in springs for x in (s.a, s.b)])
    import numpy as np

    table = SpringTable(nodes, index, np.array([s.k for s in springs], dtype=np.float64))
    return replace(system, springs=springs), replace(system, springs=table)


@st.composite
def parallel_heavy(draw: st.DrawFn) -> System:
    """A network with groups of 2 to 14 springs between the same two nodes (the JSON of a
    parallel step of up to 8 springs is made by NumPy, of a longer one by Python)."""
    system = draw(shaped_networks())
    springs = list(system.springs)
    for _ in range(draw(st.integers(1, 4))):
        s = draw(st.sampled_from(springs))
        springs += [
            Spring(f"x{len(springs)}_{i}", s.a, s.b, draw(st.floats(0.5, 5e3))) for i in range(draw(st.integers(1, 13)))
        ]
    return replace(system, springs=tuple(springs))


@settings(max_examples=1500, deadline=None)
@given(st.one_of(shaped_networks(), random_graphs(), parallel_heavy()), st.sampled_from(METHODS))
def test_a_table_of_springs_reduces_as_its_tuple_does(system: System, method: str) -> None:
    plain, table = tabled(system)
    assert table.springs == plain.springs and tuple(table.springs) == plain.springs
    assert outcome(engine.reduce_arrays, table, method) == outcome(engine.reduce_arrays, plain, method)


# Names JSON writes with escapes, names past a fixed width, names the results would take.
odd_names = st.sampled_from(['q"uote', "back\\slash", "tab\there", "é", "雪", "x" * 70, "S1", "P2", "N1", "k1", "a,b"])


@settings(max_examples=1500, deadline=None)
@given(st.one_of(shaped_networks(), random_graphs(), parallel_heavy()), st.sampled_from(METHODS), st.data())
def test_steps_as_arrays_read_and_write_as_their_tuple(system: System, method: str, data: st.DataObject) -> None:
    if data.draw(st.booleans()):  # some springs renamed oddly (each name once)
        names = [s.name for s in system.springs]
        odd = data.draw(st.lists(odd_names, max_size=min(4, len(names)), unique=True))
        places = data.draw(st.lists(st.integers(0, len(names) - 1), min_size=len(odd), max_size=len(odd), unique=True))
        for i, name in zip(places, odd, strict=True):
            names[i] = name
        if len(set(names)) == len(names):
            system = replace(
                system, springs=tuple(s._replace(name=n) for s, n in zip(system.springs, names, strict=True))
            )
    r = outcome(engine.reduce_arrays, system, method)
    if isinstance(r, tuple):
        return
    steps = r.steps
    assert isinstance(steps, StepArrays)
    plain = tuple(steps)
    replay(system, r)  # every step a rule applied to springs there at that point
    assert len(steps) == len(plain) and list(steps) == list(plain)
    assert [steps[i] for i in range(len(plain))] == list(plain)
    assert [steps[-i] for i in range(1, len(plain) + 1)] == [plain[-i] for i in range(1, len(plain) + 1)]
    cut = data.draw(st.integers(-3, len(plain) + 3))
    assert steps[cut:] == plain[cut:] and steps[:cut] == plain[:cut] and steps[::2] == plain[::2]
    assert steps == plain and plain == steps and hash(steps) == hash(plain) and steps != plain[:-1] + (None,)
    assert steps + () == plain and pickle.loads(pickle.dumps(steps)) == plain
    assert steps.dicts() == step_dicts(plain) == step_dicts(steps)
    assert steps.json_bytes() == orjson.dumps(step_dicts(plain))


@settings(max_examples=500, deadline=None)
@given(st.lists(st.text(st.sampled_from("ab1é_-x"), min_size=1, max_size=20), min_size=1, max_size=60), st.data())
def test_first_seen_names_each_name_once_in_order(pool: list[str], data: st.DataObject) -> None:
    names = data.draw(st.lists(st.sampled_from(pool), min_size=1, max_size=80))
    nodes, index = first_seen(names)
    assert nodes == list(dict.fromkeys(names))
    assert [nodes[i] for i in index.tolist()] == names


# The items of a springs list: mostly [a, b, k] with plain values, at times anything else.
short_items = st.tuples(
    st.sampled_from(["mass", "ground", "n1", "n2", "é3", "long-name-of-a-node-" * 2]),
    st.sampled_from(["ground", "n1", "n2", "n3", "雪"]),
    st.one_of(st.floats(0.5, 5e3), st.integers(1, 10**6), st.sampled_from([1.7976931348623157e308, 5e-324])),
).map(list)
odd_items = st.sampled_from(
    [["mass", "ground"], ["", "ground", 1.0], ["mass", "n1", True], ["mass", "n1", -1.0], ["mass", "n1", 10**400],
     ["mass", "n1", 2**1024 - 2**970], ["mass", 7, 1.0], {"between": ["mass", "n1"], "k": 3.0}, ["mass", "n1", "rigid"],
     ["mass", "n1", math.nan], ["mass", "n1", math.inf]]
)  # fmt: skip


@settings(max_examples=800, deadline=None)
@given(st.lists(short_items, min_size=1, max_size=40), st.lists(odd_items, max_size=2), st.randoms())
def test_a_table_holds_the_springs_the_loader_reads_one_by_one(
    items: list[Any], odd: list[Any], rng: random.Random
) -> None:
    items = items + odd
    rng.shuffle(items)
    text = "mass: 1\nsprings:\n" + "".join(f"  - {json.dumps(item, ensure_ascii=False)}\n" for item in items)

    def springs(minimum: int) -> Any:
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(loader, "TABLE_MIN_SPRINGS", minimum)
            try:
                return loader.load(text, "t.yaml")[0].springs
            except Exception as exc:  # noqa: BLE001 - the same refusal either way
                return str(exc)

    table, one_by_one = springs(1), springs(10**9)
    assert table == one_by_one
    assert isinstance(table, SpringTable) == (not odd and not isinstance(table, str))


def test_a_table_reads_as_a_tuple_of_springs() -> None:
    plain, tabled_system = tabled(
        System("t", 1.0, tuple(Spring(f"s{i}", f"n{i}", f"n{i + 1}", i + 1.0) for i in range(5000)))
    )
    table, springs = tabled_system.springs, plain.springs
    assert isinstance(table, SpringTable) and len(table) == 5000 and table.names[:2] == ["k1", "k2"]
    assert table[0] == springs[0] == Spring("k1", "n0", "n1", 1.0) and table[-1] == springs[-1]
    assert table[4095:4100] == springs[4095:4100] and table[::-7] == springs[::-7] and table[10:3] == ()
    assert list(table) == list(springs) and table == springs and springs == table and hash(table) == hash(springs)
    assert table + () == springs and () + table == springs and Spring("k3", "n2", "n3", 3.0) in table
    assert pickle.loads(pickle.dumps(table)) == springs and repr(table) == "<5000 springs>"
    with pytest.raises(IndexError):
        table[5000]


def random_sp(n: int, seed: int) -> str:
    """A random series-parallel network of ``n`` springs [a, b, k] (as benchmarks/bench.py writes one)."""
    rng = random.Random(seed)
    ends, nodes = [("mass", "ground")], 0
    while len(ends) < n:
        i = rng.randrange(len(ends))
        a, b = ends[i]
        if rng.random() < 0.5:
            nodes += 1
            ends[i] = (a, f"n{nodes}")
            ends.append((f"n{nodes}", b))
        else:
            ends.append((a, b))
    rng.shuffle(ends)
    return "name: sp\nmass: 10.0\nsprings:\n" + "".join(
        f"  - [{a}, {b}, {100.0 + rng.randrange(10000) / 8}]\n" for a, b in ends
    )


@pytest.mark.parametrize("seed", range(6))
def test_a_large_network_read_as_a_table_writes_what_tuples_write(seed: int, monkeypatch: pytest.MonkeyPatch) -> None:
    """End to end, as the command line writes it: the table and the array steps' JSON
    against the springs read one by one and the steps' objects made by step_dicts."""
    text = random_sp(3000, seed)
    if seed % 2:  # a bridge: a core left for nodal analysis, a nodal step after the arrays
        text += "  - [mass, n1, 7.5]\n  - [n1, n2, 3.25]\n  - [n2, ground, 9.0]\n  - [mass, n2, 1.5]\n"
    monkeypatch.setattr(walk, "ARRAY_MIN_SPRINGS", 100)
    monkeypatch.setattr(walk, "ARRAY_MIN_COLD", 100)

    def written(fmt: str) -> str:
        out = io.StringIO()
        for _ in render(solve_text(text, "sp.yaml"), out, fmt):
            pass
        return out.getvalue()

    monkeypatch.setattr(loader, "TABLE_MIN_SPRINGS", 100)
    (system,) = loader.load(text, "sp.yaml")
    assert isinstance(system.springs, SpringTable)
    arrays = written("json"), written("ndjson")
    (result,) = solve_text(text, "sp.yaml")
    assert isinstance(result.reduction.steps, StepArrays)
    monkeypatch.setattr(loader, "TABLE_MIN_SPRINGS", 10**9)
    assert not isinstance(loader.load(text, "sp.yaml")[0].springs, SpringTable)
    # The steps as a tuple: their objects made by step_dicts, one by one.
    tupled = replace(result, reduction=replace(result.reduction, steps=tuple(result.reduction.steps)))
    expected = orjson.dumps(tupled.to_dict()).decode()
    assert arrays == (f"[\n  {expected}\n]\n", f"{expected}\n")


@st.composite
def several_masses(draw: st.DrawFn) -> str:
    """Several masses on a network with massless nodes (series joins and dead ends among
    them), springs side by side, a part with no mass, loops, a support or two, now and then
    dampers (to a massless node: refused), as a file writes them."""
    springs, masses = draw(several())
    nodes = sorted({x for a, b, _ in springs for x in (a, b)} - {"ground"})
    for _ in range(draw(st.integers(0, 3))):  # dead ends and chains off the network
        root = draw(st.sampled_from(nodes))
        springs += [(root, f"d{len(springs)}", draw(st.floats(0.1, 1e3)))]
    if draw(st.booleans()):
        springs += [("x1", "x2", 3.0), ("x2", "x3", 4.0), ("x3", "x1", 5.0)]  # no mass, no support
    if draw(st.booleans()):
        springs += [(draw(st.sampled_from(nodes)),) * 2 + (7.0,)]  # a loop: it never stretches
    if draw(st.booleans()):
        a, b, _ = draw(st.sampled_from(springs))
        springs += [(a, b, draw(st.floats(0.1, 1e3))) for _ in range(draw(st.integers(1, 3)))]
    springs = draw(st.permutations(springs))
    ground = draw(st.sampled_from(["", "ground: [ground, g2]\n"]))
    if ground:
        springs = [(a, "g2" if b == "ground" and i % 2 else b, k) for i, (a, b, k) in enumerate(springs)]
    lines = ["masses: {" + ", ".join(f"{m}: {draw(st.floats(0.1, 10.0))!r}" for m in masses) + "}", "springs:"]
    lines += [f"  - [{a}, {b}, {k!r}]" for a, b, k in springs]
    if draw(st.integers(0, 3)) == 0:
        end = draw(st.sampled_from([*masses, "ground", *nodes]))
        lines.append(f"dampers: [[{masses[0]}, {end}, 2.5]]")
    return ground + "\n".join(lines) + "\n"


@settings(max_examples=400, deadline=None)
@given(several_masses(), st.sampled_from(["json", "ndjson", "csv"]))
def test_several_masses_read_as_columns_condense_and_write_as_tuples_do(text: str, fmt: str) -> None:
    from springnet import condense as module
    from springnet import render as render_module
    from springnet.pipeline import Options, solve_text

    def run(minimum: int) -> Any:
        with pytest.MonkeyPatch.context() as patch:
            patch.setattr(loader, "TABLE_MIN_SPRINGS", minimum)
            patch.setattr(render_module, "SHAPE_JSON_MIN", minimum)  # shapes from one dict, or dicts
            try:
                (system,) = loader.load(text, "m.yaml")
            except Exception as exc:  # noqa: BLE001 - the same refusal either way
                return str(exc)
            try:
                c = module.condense(system)
                condensed: Any = (c.nodes, c.masses, c.stiffness.toarray().tobytes(), c.steps, c.unused, c.method)
                condensed += (c.rigid, c.ground, None if c.damping is None else c.damping.toarray().tobytes())
            except Exception as exc:  # noqa: BLE001
                condensed = (type(exc), str(exc))
            out = io.StringIO()
            for _ in render_module.render_modes(solve_text(text, "m.yaml", Options(count=3)), out, fmt):
                pass
            return type(system.springs), system.masses, tuple(system.springs), condensed, out.getvalue()

    table, tuples = run(1), run(10**9)
    if isinstance(tuples, str):
        assert table == tuples
        return
    assert table[0] is SpringTable and tuples[0] is tuple
    assert table[1:] == tuples[1:]


def test_a_chain_of_masses_read_as_columns_writes_what_tuples_write(monkeypatch: pytest.MonkeyPatch) -> None:
    from springnet import render as render_module
    from springnet.pipeline import Options, solve_text

    n = 3000
    text = "masses: {" + ", ".join(f"m{i}: {1.0 + i % 5 * 0.25}" for i in range(1, n + 1)) + "}\nsprings:\n"
    text += "".join(f"  - [{'ground' if i == 1 else f'm{i - 1}'}, m{i}, {1000.0 + i % 89}]\n" for i in range(1, n + 1))

    def written() -> str:
        out = io.StringIO()
        for _ in render_module.render_modes(solve_text(text, "c.yaml", Options(count=4)), out, "json"):
            pass
        return out.getvalue()

    monkeypatch.setattr(loader, "TABLE_MIN_SPRINGS", 1000)
    (system,) = loader.load(text, "c.yaml")
    assert isinstance(system.springs, SpringTable) and len(system.masses) == n
    arrays = written()  # (shapes over 1000 nodes or more: from one dict)
    monkeypatch.setattr(loader, "TABLE_MIN_SPRINGS", 10**9)
    monkeypatch.setattr(render_module, "SHAPE_JSON_MIN", 10**9)
    assert arrays == written()
    (result,) = solve_text(text, "c.yaml", Options(count=4))
    assert arrays == "[\n  " + orjson.dumps(result.to_dict()).decode() + "\n]\n"


@st.composite
def glue_parts(draw: st.DrawFn) -> tuple[int, list[Any]]:
    """A first part (bytes), then bytes and fixed-width fields in any order, over n rows."""
    n = draw(st.integers(1, 30))
    text = st.binary(min_size=0, max_size=40).map(lambda b: b.replace(b"\0", b"x"))
    parts: list[Any] = [draw(st.binary(min_size=1, max_size=35).map(lambda b: b.replace(b"\0", b"y")))]
    for _ in range(draw(st.integers(0, 6))):
        if draw(st.booleans()):
            parts.append(draw(text))
        else:
            parts.append(np.array(draw(st.lists(text, min_size=n, max_size=n)), dtype="S"))
    field = np.array(draw(st.lists(text, min_size=n, max_size=n)), dtype="S")  # (one at least)
    parts.insert(draw(st.integers(1, len(parts))), field)
    return n, parts


@settings(max_examples=500, deadline=None)
@given(glue_parts(), st.booleans())
def test_rows_glued_are_their_parts_joined(drawn: tuple[int, list[Any]], lengths: bool) -> None:
    """engine._glued against the rows put together one at a time (fields whose padding
    runs past the next row's first part take the plain way: both are checked here)."""
    n, parts = drawn
    rows = [b"".join(p if isinstance(p, bytes) else p[i].tobytes().rstrip(b"\0") for p in parts) for i in range(n)]
    got = engine._glued(*parts, lengths=lengths)
    if lengths:
        got, sizes = got
        assert sizes.tolist() == [len(r) for r in rows]
    assert got == b",".join(rows)


@given(st.integers(1, 10**7), st.integers(0, 3000), st.sampled_from(["k", "P", "S", "N", ""]))
def test_numbered_names_are_the_numbers_written_out(first: int, count: int, prefix: str) -> None:
    assert engine._numbered(prefix, first, count).tolist() == [
        f"{prefix}{i}".encode() for i in range(first, first + count)
    ]


@settings(max_examples=300, deadline=None)
@given(
    st.integers(1, 60).flatmap(
        lambda n: st.tuples(st.just(n), st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=90))
    )
)
def test_components_are_scipys(graph: tuple[int, list[tuple[int, int]]]) -> None:
    """engine.components against SciPy's connected_components: the same parts, each
    labelled by its least node."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    n, edges = graph
    a = np.array([x for x, _ in edges], dtype=np.int64)
    b = np.array([y for _, y in edges], dtype=np.int64)
    label = engine.components(n, a, b)
    _, part = connected_components(coo_matrix((np.ones(len(a)), (a, b)), shape=(n, n)), directed=False)
    for i in range(n):
        assert label[i] == min(j for j in range(n) if part[j] == part[i])


def test_components_of_a_long_chain_in_any_order() -> None:
    """A path of 10^5 nodes numbered at random: one part (the rounds stay few)."""
    rng = np.random.default_rng(3)
    order = rng.permutation(100_000)
    label = engine.components(100_000, order[:-1], order[1:])
    assert np.all(label == 0)


def test_one_long_name_does_not_widen_every_name() -> None:
    """10^5 names and one of 10^6 characters: before, NumPy was asked for 10^5 fields of
    10^6 bytes (93 GB) and springnet stopped with an internal error."""
    names = [f"n{i % 7}" for i in range(100_000)] + ["x" * 1_000_000]
    nodes, index = first_seen(names)
    assert nodes == [*(f"n{i}" for i in range(7)), "x" * 1_000_000]
    assert index.tolist() == [i % 7 for i in range(100_000)] + [7]
