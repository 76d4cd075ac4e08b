"""Hostile and broken input: never a crash, always a clean error, in bounded time."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from springnet import Failure, Result, SpringnetError, solve_text
from springnet.cli import app

scalars = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(["mass", "ground", "rigid", "2 kN/m", "5 kg", "torsional", "pendulum", "-1"]),
)
keys = st.sampled_from(
    [
        "name",
        "kind",
        "mass",
        "ground",
        "springs",
        "dampers",
        "initial",
        "inertia",
        "length",
        "gravity",
        "between",
        "k",
        "c",
        "x0",
        "v0",
        "value",
        "at",
        "shaft",
        "G",
        "d",
        "disc",
        "systems",
        "force",
        "pivot_to_cm",
        "inertia_cm",
    ]
) | st.text(max_size=6)
documents = st.recursive(
    scalars, lambda inner: st.lists(inner, max_size=5) | st.dictionaries(keys, inner, max_size=6), max_leaves=30
)


def check_all(text: str) -> None:
    for outcome in solve_text(text, "h.yaml"):
        assert isinstance(outcome, (Result, Failure))
        if isinstance(outcome, Failure):
            assert isinstance(outcome.error, SpringnetError)
            assert str(outcome.error)


@settings(max_examples=400, deadline=None)
@given(documents)
def test_arbitrary_documents_never_crash_the_loader(data: object) -> None:
    check_all(json.dumps(data, allow_nan=True).replace("NaN", ".nan").replace("Infinity", ".inf"))


@settings(max_examples=300, deadline=None)
@given(st.text(max_size=200))
def test_arbitrary_text_never_crashes_the_loader(text: str) -> None:
    check_all(text)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(
        st.sampled_from(
            [
                "mass: 1",
                "springs:",
                "  - [mass, ground, 1]",
                "  - {between: [a, b], k: 2}",
                "---",
                "...",
                "- x",
                "  k: &a 1",
                "  - *a",
                "name: [",
                "'",
                "kind: pendulum",
                "length: 2",
                "%YAML 1.2",
                "# c",
                "dampers: [[mass, ground, 1]]",
                "\t",
                "systems:",
                "  - mass: 2",
            ]
        ),
        max_size=12,
    ),
)
def test_arbitrary_yaml_lines_never_crash_the_loader(lines: list[str]) -> None:
    check_all("\n".join(lines) + "\n")


@pytest.mark.parametrize(
    "text",
    [
        "name: " + "x" * 10**6 + "\nmass: 1\nsprings: [[mass, ground, 1]]\n",
        "mass: 1\nsprings: [[mass, ground, '" + "9" * 10**6 + " N/m']]\n",
        "mass: 1\nsprings: " + "[" * 10**5 + "]" * 10**5 + "\n",
        "a: &a ["
        + ", ".join(["1"] * 50)
        + "]\n"
        + "".join(f"b{i}: &b{i} [" + ", ".join([f"*{'a' if i == 0 else f'b{i - 1}'}"] * 50) + "]\n" for i in range(6)),
        "\x00\x01\x02\xff" * 1000,
        "--- !!python/object/apply:os.system ['echo hi']\n",
    ],
    ids=["long-name", "long-number", "deep", "alias-bomb", "binary", "python-tag"],
)
def test_hostile_text_is_refused_quickly(text: str) -> None:
    start = time.perf_counter()
    check_all(text)
    assert time.perf_counter() - start < 3


def test_hostile_files(tmp_path: Path) -> None:
    runner = CliRunner()
    (tmp_path / "empty.yaml").write_text("")
    (tmp_path / "comments.yaml").write_text("# only a comment\n# and another\n")
    (tmp_path / "garbage.yaml").write_bytes(bytes(range(256)) * 10)
    result = runner.invoke(
        app, ["solve", str(tmp_path), *(str(tmp_path / n) for n in ("empty.yaml", "comments.yaml", "garbage.yaml"))]
    )
    assert result.exit_code == 1
    assert result.stderr.splitlines() == [
        f"{tmp_path}: cannot read: it is a directory",
        f"{tmp_path / 'empty.yaml'}: no system found: the file holds no YAML document",
        f"{tmp_path / 'comments.yaml'}: no system found: the file holds no YAML document",
        f"{tmp_path / 'garbage.yaml'}:1: not valid YAML: character U+0000 is not allowed (column 1); the rest is not read",
    ]


def test_ndjson_and_json_input(tmp_path: Path) -> None:
    lines = [
        {"name": "a", "mass": 1, "springs": [["mass", "ground", 4]]},
        {"name": "b", "mass": 1, "springs": [["mass", "ground", -4]]},
        {"name": "c", "kind": "pendulum", "length": 1},
    ]
    ndjson = tmp_path / "many.ndjson"
    ndjson.write_text("\n".join(json.dumps(x) for x in lines) + "\n")
    result = CliRunner().invoke(app, ["solve", str(ndjson), "-f", "ndjson"])
    assert [json.loads(x).get("keq") for x in result.stdout.splitlines()] == [4.0, None, None]
    assert result.stderr == f"{ndjson}:2: springs[0].k: stiffness must be a positive finite number, got -4\n"
    # The same read from a pipe is recognised by its look; one JSON object is a YAML document.
    piped = CliRunner().invoke(app, ["solve", "-", "-f", "csv"], input=ndjson.read_text())
    assert piped.stdout.count("\n") == 4
    single = tmp_path / "one.json"
    single.write_text(json.dumps(lines[0], indent=2))
    assert json.loads(CliRunner().invoke(app, ["solve", str(single), "-f", "json"]).stdout)[0]["keq"] == 4.0
    duplicate = tmp_path / "dup.json"
    duplicate.write_text('{"mass": 1, "mass": 2, "springs": [["mass", "ground", 1]]}')
    assert "duplicate key" in CliRunner().invoke(app, ["solve", str(duplicate)]).stderr


def test_output_is_written_atomically_and_never_over_an_input(tmp_path: Path) -> None:
    source = tmp_path / "in.yaml"
    source.write_text("mass: 1\nsprings: [[mass, ground, 1]]\n")
    target = tmp_path / "out.json"
    target.write_text("old")
    result = CliRunner().invoke(app, ["solve", str(source), "-f", "json", "-o", str(target)])
    assert result.exit_code == 0 and result.stdout == ""
    assert json.loads(target.read_text())[0]["keq"] == 1.0
    refused = CliRunner().invoke(app, ["solve", str(source), "-o", str(source)])
    assert refused.exit_code == 2 and "is one of the inputs" in refused.stderr
    assert source.read_text() == "mass: 1\nsprings: [[mass, ground, 1]]\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.yaml", "out.json"]  # no temporary left behind


def test_stiffnesses_far_apart_are_solved_exactly_without_warnings() -> None:
    import warnings
    from fractions import Fraction

    from springnet.pipeline import Options

    springs = [
        ("mass", "a", 1e300),
        ("a", "ground", 1e-300),
        ("mass", "b", 1.0),
        ("b", "a", 1e300),
        ("b", "ground", 1.0),
    ]
    text = "mass: 1\nsprings: [" + ", ".join(f"[{a}, {b}, {k!r}]" for a, b, k in springs) + "]\n"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (result,) = solve_text(text, "f.yaml", Options(loads=True))
    # The oracle: the grounded Laplacian in exact fractions, a unit force at the mass.
    nodes = ["mass", "a", "b"]
    k = [[Fraction(0)] * 3 for _ in nodes]
    for a, b, value in springs:
        for u, v in ((a, b), (b, a)):
            if u != "ground":
                k[nodes.index(u)][nodes.index(u)] += Fraction(value)
                if v != "ground":
                    k[nodes.index(u)][nodes.index(v)] -= Fraction(value)
    rhs = [Fraction(1), Fraction(0), Fraction(0)]
    for i in range(3):  # Gaussian elimination, exact
        for j in range(i + 1, 3):
            f = k[j][i] / k[i][i]
            k[j] = [x - f * y for x, y in zip(k[j], k[i], strict=True)]
            rhs[j] -= f * rhs[i]
    x = [Fraction(0)] * 3
    for i in reversed(range(3)):
        x[i] = (rhs[i] - sum(k[i][j] * x[j] for j in range(i + 1, 3))) / k[i][i]
    assert result.ok and result.reduction.keq == pytest.approx(float(1 / x[0]), rel=1e-15)
    # A dead end of 1 beside a tiny load-carrying spring: its loads are still found.
    (result,) = solve_text("mass: 1\nsprings: [[mass, ground, 1e-300], [mass, a, 1.0]]\n", options=Options(loads=True))
    assert result.ok and result.loads.displacement == pytest.approx(1e300)
