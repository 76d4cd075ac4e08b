"""The quick path of a batch (springnet.batch) against the plain one: the same bytes out.

The oracle is the plain pipeline with no shape remembered (``PLAN_MAX_SPRINGS = 0``: every
network reduced by the rules themselves, none replayed), rendered as the command line
renders it; the quick path must write the same JSON, NDJSON and CSV, byte for byte, on
batches that mix systems it takes with systems it must leave to the plain way.
"""

from __future__ import annotations

import io
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import embed, networks, trees

from springnet import batch, reduce
from springnet.pipeline import Options, solve_text
from springnet.render import render

SCRIPT = Path(sys.executable).parent / "springnet"

# Stiffnesses and masses: mostly ordinary, at times across the floats (overflow in a
# parallel sum, underflow in a series one, ω beyond the floats) or integers.
numbers = st.one_of(
    st.floats(min_value=0.5, max_value=5e3),
    st.integers(1, 10**6),
    st.sampled_from(["ordinary"] * 12 + ["wide", 5e-324, 1e-308, 1.7976931348623157e308, 1e308, 10**400]).flatmap(
        lambda x: (
            st.floats(min_value=0.5, max_value=5e3)
            if x == "ordinary"
            else st.floats(min_value=5e-324, max_value=1.7976931348623157e308)
            if x == "wide"
            else st.just(x)
        )
    ),
)
#: Values the loader refuses (a document has one now and then).
refused = st.sampled_from([0, -1.0, "soft", "true", "null", "[1]"])


@st.composite
def shapes(draw: st.DrawFn) -> tuple[list[tuple[str, str]], list[str]]:
    """A network's shape: its springs' ends and its supports. Mostly series-parallel and
    every spring loaded; at times with dead ends and detached parts (springs with no load)
    or a bridge (a nodal core)."""
    if draw(st.integers(0, 3)):
        springs: list[tuple[str, str, float]] = []
        embed(draw(trees), "mass", "ground", springs, [0])
        supports = ["ground"] + [f"g{i}" for i in range(draw(st.integers(0, 1)))]
        springs = [(a, supports[-1] if b == "ground" and draw(st.booleans()) else b, k) for a, b, k in springs]
        springs = draw(st.permutations(springs))
    else:
        springs, supports, _ = draw(networks())
    edges = [(a, b) for a, b, _ in springs]
    if draw(st.integers(0, 5)) == 0:
        nodes = sorted({n for e in edges for n in e})
        edges.append((draw(st.sampled_from(nodes)), draw(st.sampled_from(nodes))))
    return edges, supports


def _scalar(value: Any) -> str:
    return repr(value) if isinstance(value, float) else str(value)


@st.composite
def documents(draw: st.DrawFn, shape: tuple[list[tuple[str, str]], list[str]], number: int) -> str:
    """One system of ``shape`` with values of its own, in one of the forms a file may use."""
    edges, supports = shape
    lines = []
    name = draw(st.sampled_from(["plain"] * 6 + ["none"] * 3 + ["int", "empty", "escaped"]))
    if name == "plain":
        lines.append(f"name: sys{number}")
    elif name == "int":
        lines.append(f"name: {number}")
    elif name == "empty":
        lines.append('name: ""')
    elif name == "escaped":
        lines.append('name: "a\\tb"')
    # Now and then the mass or a spring's k is refused.
    bad = draw(st.sampled_from([None] * 12 + ["mass", *range(len(edges))]))
    lines.append(f"mass: {_scalar(draw(refused if bad == 'mass' else numbers))}")
    if len(supports) > 1 or draw(st.booleans()):
        odd = draw(st.sampled_from([None] * 12 + ["[x]", "1", "{a: 1}", '""', "mass"]))  # refused, or a number
        lines.append(f"ground: [{', '.join(supports if odd is None else [*supports, odd])}]")
    extra = draw(st.sampled_from([""] * 6 + ["gravity: 9.81", "kind: translational", "force: 2.0", "dampers: []"]))
    if extra:
        lines.append(extra)
    form = draw(st.sampled_from(["short"] * 6 + ["named", "named", "mixed", "rigid"]))
    lines.append("springs:")
    for i, (a, b) in enumerate(edges):
        k = _scalar(draw(refused if bad == i else numbers))
        if form == "rigid" and i == 0:
            k = "rigid"
        if form == "named" or (form == "mixed" and i % 2):
            lines.append(f"  - {{name: s{i}, between: [{a}, {b}], k: {k}}}")
        else:
            lines.append(f"  - [{a}, {b}, {k}]")
    return "\n".join(lines) + "\n"


@st.composite
def batches(draw: st.DrawFn) -> str:
    """Documents of a few shapes, interleaved: most shapes met more than once."""
    kinds = draw(st.lists(shapes(), min_size=1, max_size=3))
    order = draw(st.lists(st.integers(0, len(kinds) - 1), min_size=1, max_size=16))
    docs = [draw(documents(kinds[i], n + 1)) for n, i in enumerate(order)]
    if draw(st.integers(0, 5)) == 0:
        docs.insert(draw(st.integers(0, len(docs))), "systems: [{mass: 1, springs: [[mass, ground, 5]]}]\n")
    return "---\n".join(docs)


def written(outcomes: Any, fmt: str) -> str:
    out = io.StringIO()
    for _ in render(outcomes, out, fmt):
        pass
    return out.getvalue()


def plain(text: str, fmt: str, monkeypatch: pytest.MonkeyPatch, options: Options | None = None) -> str:
    with monkeypatch.context() as patch:
        patch.setattr(reduce, "PLAN_MAX_SPRINGS", 0)  # no shape remembered: every network walked
        reduce._PLANS.clear()
        return written(solve_text(text, "batch.yaml", options), fmt)


@settings(max_examples=400, deadline=None)
@given(batches(), st.sampled_from(["ndjson", "json", "csv"]), st.sampled_from(["auto", "series-parallel"]))
def test_the_quick_path_writes_what_the_plain_one_does(text: str, fmt: str, method: str) -> None:
    options = Options(method=method)
    with pytest.MonkeyPatch.context() as monkeypatch:
        expected = plain(text, fmt, monkeypatch, options)
    reduce._PLANS.clear()
    assert written(batch.solve_quickly(text, "batch.yaml", options), fmt) == expected


def same_shape(n: int, offset: int = 0) -> str:
    docs = []
    for s in range(offset, offset + n):
        k = 100.0 + s % 50
        docs.append(
            f"name: sys{s}\nmass: {1.0 + s % 7}\nground: [top, bottom]\nsprings:\n"
            f"  - [top, a, {k}]\n  - [a, mass, {k}]\n  - [top, mass, {2 * k}]\n  - [a, b, 50]\n"
            f"  - [b, mass, 50]\n  - [mass, bottom, {k}]\n  - [mass, c, 30]\n  - [c, bottom, 30]\n"
        )
    return "---\n".join(docs)


def test_a_batch_of_one_shape_takes_the_quick_path_after_its_first_system(monkeypatch: pytest.MonkeyPatch) -> None:
    text = same_shape(50)
    reduce._PLANS.clear()
    outcomes = list(batch.solve_quickly(text, "batch.yaml"))
    assert [type(o) is batch.Solved for o in outcomes] == [False] + [True] * 49
    assert written(iter(outcomes), "ndjson") == plain(text, "ndjson", monkeypatch)
    # The named form of springs, and a system with no name, the same way.
    named = text.replace("name: sys3\n", "").replace("  - [mass, c, 30]", "  - {name: k7, between: [mass, c], k: 30}")
    outcomes = list(batch.solve_quickly(named, "batch.yaml"))
    assert all(type(o) is batch.Solved for o in outcomes[1:])
    assert outcomes[3].name == "batch#4"
    assert written(iter(outcomes), "json") == plain(named, "json", monkeypatch)


def test_what_the_quick_path_leaves_to_the_plain_way(monkeypatch: pytest.MonkeyPatch) -> None:
    """A warning (a spring with no load), an error, a value beyond the floats and an
    option beyond keq, ω, f and T each go the plain way, with the plain way's output."""
    base = same_shape(2)
    cases = {
        "unused": base
        + "  - [c, d, 5]\n---\n"
        + same_shape(1).replace("[c, bottom, 30]", "[c, bottom, 30]\n  - [c, d, 7]"),
        "error": base + "---\n" + same_shape(1).replace("[top, a, 100.0]", "[top, a, -1]"),
        "overflow": base
        + "---\n"
        + same_shape(1)
        .replace("[top, mass, 200.0]", "[top, mass, 1.7e308]")
        .replace("[mass, bottom, 100.0]", "[mass, bottom, 1.7e308]"),
        "mass at a support": base + "---\n" + same_shape(1).replace("ground: [top, bottom]", "ground: [top, mass]"),
    }
    for label, text in cases.items():
        reduce._PLANS.clear()
        outcomes = list(batch.solve_quickly(text, "batch.yaml"))
        assert type(outcomes[-1]) is not batch.Solved, label
        assert written(iter(outcomes), "ndjson") == plain(text, "ndjson", monkeypatch), label
    assert not batch.quick_options(Options(loads=True))
    assert not batch.quick_options(Options(formula=True))
    assert batch.quick_options(Options(strict=True, method="series-parallel"))


def test_the_command_line_writes_the_plain_way_s_bytes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The installed command (quick path) against the library's plain path, NDJSON and CSV."""
    path = tmp_path / "batch.yaml"
    text = same_shape(300) + "---\n" + same_shape(1).replace("[top, a, 100.0]", "[top, a, soft]")
    path.write_text(text)
    for fmt in ("ndjson", "csv"):
        done = subprocess.run([str(SCRIPT), "solve", str(path), "-f", fmt], capture_output=True, text=True, check=False)
        assert done.returncode == 1  # the one bad system
        expected = plain(text, fmt, monkeypatch)
        assert done.stdout == expected.replace("batch.yaml", str(path))
        assert "stiffness must be a positive finite number, got 'soft'" in done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 302  # the header, then a row a system
    # On two processes, each taking the quick path in its chunks of documents.
    text = same_shape(700) + "---\n" + same_shape(3).replace("[top, a, 100.0]", "[top, a, 0]")
    path.write_text(text)
    for fmt in ("ndjson", "json"):
        done = subprocess.run(
            [str(SCRIPT), "solve", str(path), "-f", fmt, "-j", "2"], capture_output=True, text=True, check=False
        )
        assert done.returncode == 1 and done.stdout == plain(text, fmt, monkeypatch).replace("batch.yaml", str(path))
    assert json.loads(plain(same_shape(1), "json", monkeypatch))[0]["keq"] == pytest.approx(370.5555555555)
