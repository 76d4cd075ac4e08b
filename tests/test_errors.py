"""Every user mistake gets one exact message naming the file, the line and the field."""

from __future__ import annotations

import textwrap

import pytest

from springnet import Failure, FieldError, Result, SpringnetError, YAMLSyntaxError, solve_text

GOOD = "  - [mass, ground, 100]\n"


def messages(text: str, file: str = "fig.yaml") -> list[str]:
    return [str(o.error) for o in solve_text(textwrap.dedent(text), file) if isinstance(o, Failure)]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            """\
            mass: 2.0
            springs:
              - {name: k1, between: [ceiling, n1], k: 1000}
              - {name: k2, between: [n1, mass], k: 1000}
              - [mass, ground, 1]
              - {name: k4, between: [mass, ground], k: -5}
            """,
            "fig.yaml:6: springs[3].k: stiffness must be a positive finite number, got -5",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, 0]\n",
            "fig.yaml:3: springs[0].k: stiffness must be a positive finite number, got 0",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, .nan]\n",
            "fig.yaml:3: springs[0].k: stiffness must be a positive finite number, got .nan",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, -.inf]\n",
            "fig.yaml:3: springs[0].k: stiffness must be a positive finite number, got -.inf",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, 1e999]\n",
            "fig.yaml:3: springs[0].k: stiffness must be a positive finite number, got 1e999",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, stiff]\n",
            "fig.yaml:3: springs[0].k: stiffness must be a positive finite number, got 'stiff' (or 'rigid')",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, rigd]\n",
            "fig.yaml:3: springs[0].k: stiffness must be a positive finite number, got 'rigd'; did you mean 'rigid'?",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, a, 5]\n  - {name: weld, between: [a, mass], k: rigid}\n  - [a, ground, rigid]\n",
            "fig.yaml:5: springs[2]: the mass is joined rigidly to a support (rigid links: weld, k3): it cannot vibrate",
        ),
        (  # only the chain from the mass to the support is named, at the link that closes it
            "mass: 1\nsprings:\n  - [b, c, rigid]\n  - [mass, a, rigid]\n  - [c, ground, rigid]\n"
            "  - [a, b, rigid]\n  - [a, ground, 4]\n",
            "fig.yaml:6: springs[3]: the mass is joined rigidly to a support (rigid links: k2, k4, k1, k3): "
            "it cannot vibrate",
        ),
        (
            "mass: 1\nsprings:\n  - [x, y, rigid]\n  - [mass, ground, rigid]\n",
            "fig.yaml:4: springs[1]: the mass is joined rigidly to a support (rigid links: k2): it cannot vibrate",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, true]\n",
            "fig.yaml:3: springs[0].k: stiffness must be a positive finite number, got true",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, '100']\n",
            "fig.yaml:3: springs[0].k: expected a stiffness (force/length), got a plain number ('100')",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, ]\n",
            "fig.yaml:3: springs[0]: a spring in short form is [end, end, k], got 2 items",
        ),
        (
            "mass: 1\nsprings:\n  - {between: [mass, ground, x], k: 1}\n",
            "fig.yaml:3: springs[0].between: a spring has two ends, got 3",
        ),
        (
            "mass: 1\nsprings:\n  - {between: [mass], k: 1}\n",
            "fig.yaml:3: springs[0].between: a spring has two ends, got 1",
        ),
        (
            "mass: 1\nsprings:\n  - {between: mass, k: 1}\n",
            "fig.yaml:3: springs[0].between: must be a list of the spring's two end nodes, got 'mass'",
        ),
        (
            "mass: 1\nsprings:\n  - {betwen: [mass, ground], k: 1}\n",
            "fig.yaml:3: springs[0].betwen: unknown key; did you mean 'between'?",
        ),
        ("mass: 1\nsprings:\n  - {between: [mass, ground]}\n", "fig.yaml:3: springs[0]: missing 'k'"),
        ("mass: 1\nsprings:\n  - {k: 3}\n", "fig.yaml:3: springs[0]: missing 'between'"),
        (
            "mass: 1\nsprings:\n  - {between: [mass, ground], k: 1, colour: red}\n",
            "fig.yaml:3: springs[0].colour: unknown key; expected one of name, between, k, mass",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ~, 1]\n",
            "fig.yaml:3: springs[0][1]: a node name must be text, got nothing (null)",
        ),
        ("mass: 1\nsprings:\n  - [mass, '', 1]\n", "fig.yaml:3: springs[0][1]: a node name must not be empty"),
        (
            "mass: 1\nsprings:\n  - 42\n",
            "fig.yaml:3: springs[0]: a spring is {between: [a, b], k: ...} or [a, b, k], got 42",
        ),
        ("mass: 1\nsprings: []\n", "fig.yaml:2: springs: the list is empty: the mass needs at least one spring"),
        ("mass: 1\nsprings: {a: 1}\n", "fig.yaml:2: springs: must be a list of springs, got a mapping"),
        ("mass: 1\n", "fig.yaml:1: springs: missing: list the springs, e.g. 'springs: [[mass, ground, 1000]]'"),
        (
            "springs:\n" + GOOD,
            "fig.yaml:1: mass: missing: give the mass in kg, e.g. 'mass: 2.0' (or its weight: 'weight: 19.6 N')",
        ),
        ("mass: -2\nsprings:\n" + GOOD, "fig.yaml:1: mass: mass must be a positive finite number, got -2"),
        ("mass: 0.0\nsprings:\n" + GOOD, "fig.yaml:1: mass: mass must be a positive finite number, got 0.0"),
        (
            "mass: {at: cart}\nsprings:\n" + GOOD,
            "fig.yaml:1: mass: missing 'value': the mass in kg, e.g. {value: 2.0, at: cart}",
        ),
        (
            "mass: {value: 1, on: cart}\nsprings:\n" + GOOD,
            "fig.yaml:1: mass.on: unknown key; expected one of value, at",
        ),
        ("mass: 1\nmas: 2\nsprings:\n" + GOOD, "fig.yaml:2: mas: unknown key; did you mean 'mass'?"),
        ("mass: 1\nspring:\n" + GOOD, "fig.yaml:2: spring: unknown key; did you mean 'springs'?"),
        (
            "mass: 1\nground: mass\nsprings:\n" + GOOD,
            "fig.yaml:2: ground: node 'mass' holds the mass and is also a support: a mass fixed to the ground cannot move",
        ),
        (
            "mass: {value: 1, at: floor}\nground: [ceiling, floor]\nsprings:\n" + GOOD,
            "fig.yaml:1: mass.at: node 'floor' holds the mass and is also a support: a mass fixed to the ground cannot move",
        ),
        ("mass: 1\nground: []\nsprings:\n" + GOOD, "fig.yaml:2: ground: give at least one support node"),
        (
            "mass: 1\nkind: magnetic\nsprings:\n" + GOOD,
            "fig.yaml:2: kind: unknown kind 'magnetic'; springnet solves: translational, torsional, pendulum, compound",
        ),
        (
            "mass: 1\nkind: torsional\nsprings:\n" + GOOD,
            "fig.yaml:1: mass: a torsional system has 'inertia' (kg·m²), not 'mass'",
        ),
        (
            "mass: 1\nsprings:\n  - {name: a, between: [mass, ground], k: 1}\n  - {name: a, between: [mass, ground], k: 1}\n",
            "fig.yaml:4: springs[1].name: spring name 'a' is already used by springs[0]",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, 1]\n  - {name: k1, between: [mass, ground], k: 1}\n",
            "fig.yaml:3: springs[0]: its default name 'k1' is taken by springs[1]; give this spring a name",
        ),
        ("- 1\n- 2\n", "fig.yaml:1: a system is a mapping with mass and springs, got a list"),
        ("systems: 3\n", "fig.yaml:1: systems: must be a list of systems, got 3"),
        (
            "systems: [{mass: 1, springs: [[mass, ground, -1]]}]\n",
            "fig.yaml:1: systems[0].springs[0].k: stiffness must be a positive finite number, got -1",
        ),
        # Solving, not reading: the location is the system's first line.
        (
            "name: lone\nmass: 1\nsprings:\n  - [a, ground, 1]\n",
            "fig.yaml:1: springs: the mass is free: no spring ends at node 'mass' (supports: 'ground'); "
            "there is no natural frequency",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, a, 1]\n  - [b, ground, 1]\n",
            "fig.yaml:1: springs: the mass is free: no path of springs joins node 'mass' to a support "
            "(supports: 'ground'); there is no natural frequency",
        ),
    ],
)
def test_exact_message(text: str, message: str) -> None:
    assert messages(text) == [message]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("mass: 1\nmass: 2\nsprings:\n" + GOOD, "fig.yaml:2: mass: duplicate key (first given at line 1)"),
        (
            "mass: 1\nsprings:\n  - {between: [mass, ground], k: 1, k: 2}\n",
            "fig.yaml:3: springs[0].k: duplicate key (first given at line 3)",
        ),
        (
            "mass: 1\nsprings: [[mass, ground, 1]\n",
            "fig.yaml:2: not valid YAML: a '[' opened here is not closed",
        ),
        ("a: {b: 1\nsprings: []\n", "fig.yaml:1: not valid YAML: a '{' opened here is not closed"),
        (
            "mass: 1\nsprings:\n\t- [mass, ground, 1]\n",
            "fig.yaml:3: a tab (column 1): YAML indents with spaces, never tabs",
        ),
        (
            "base: &b {k: 1}\nmass: 1\nsprings: [{<<: *b, between: [mass, ground]}]\n",
            "fig.yaml:3: merge keys (<<) are not supported: write each key out",
        ),
        (
            '{"mass":!!float 2, "springs": [["mass", "ground", 1]]}\n',
            "fig.yaml:1: tag '!!float' refused: springnet reads plain YAML, without tags",
        ),
        ("mass: 1\n  springs: x\n", "fig.yaml:2: not valid YAML: mapping values are not allowed in this context"),
        (
            '!!python/object/apply:os.system ["echo hi"]\n',
            "fig.yaml:1: tag '!!python/object/apply:os.system' refused: springnet reads plain YAML, without tags",
        ),
        (
            "mass: !mine 1\nsprings:\n" + GOOD,
            "fig.yaml:1: tag '!mine' refused: springnet reads plain YAML, without tags",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, !!binary aGVsbG8=]\n",
            "fig.yaml:3: tag '!!binary' refused: springnet reads plain YAML, without tags",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, !!str 5]\n",
            "fig.yaml:3: tag '!!str' refused: springnet reads plain YAML, without tags",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, 100] # \x00\n  - [mass, ground, 100]\n",
            "fig.yaml:3: not valid YAML: character U+0000 is not allowed (column 27); the rest is not read",
        ),
        (
            "name: a\x85b\nmass: 1\nsprings: [[mass, ground, 1]]\n",
            "fig.yaml:1: not valid YAML: character U+0085 is not allowed (column 8)",
        ),
        (
            "name: a\u2028b\nmass: 1\nsprings: [[mass, ground, 1]]\n",
            "fig.yaml:1: not valid YAML: character U+2028 is not allowed (column 8)",
        ),
        (
            # At the start of a document a byte order mark is allowed (YAML 1.2); inside a line it is not.
            "mass: 1\nsprings: [[mass, ground, 1]]\n---\nmass: 1\ufeff\nsprings: [[mass, ground, 1]]\n",
            "fig.yaml:4: not valid YAML: character U+FEFF is not allowed (column 8)",
        ),
        # What yaml-rs refuses and PyYAML would read is refused, in yaml-rs's words, at its place.
        (
            "mass:\t1\nsprings: [[mass, ground, 1]]\n",
            "fig.yaml:1: not valid YAML: a tab after ':' (column 6): separate a key from its value with a space",
        ),
        (
            "mass: 1\nsprings:\n  - [mass, ground, 1]\nname: [\nx: 1\n  - ]\n",
            "fig.yaml:5: not valid YAML: invalid indentation (column 1)",
        ),
        ("# nothing but a comment\n", "fig.yaml: no system found: the file holds no YAML document"),
        ("", "fig.yaml: no system found: the file holds no YAML document"),
        ("---\n---\n", "fig.yaml: no system found: the file holds only empty documents"),
        ("---\n", "fig.yaml: no system found: the file holds only empty documents"),
        ("---\nsystems: []\n", "fig.yaml: no system found: the file holds only empty documents"),
    ],
)
def test_exact_message_for_unreadable_yaml(text: str, message: str) -> None:
    assert messages(text) == [message]


def test_a_bad_system_fails_alone() -> None:
    text = "mass: 1\nsprings: [[mass, ground, 1]]\n---\nmass: -1\nsprings: [[mass, ground, 1]]\n---\nname: c\nmass: 4\nsprings: [[mass, ground, 16]]\n"
    outcomes = list(solve_text(text, "b.yaml"))
    assert [o.ok for o in outcomes] == [True, False, True]
    assert [o.source for o in outcomes] == ["b.yaml#1", "b.yaml#2", "b.yaml#3"]
    assert str(outcomes[1].error) == "b.yaml:4: mass: mass must be a positive finite number, got -1"
    assert outcomes[2].oscillation.omega == 2.0


def test_documents_around_a_syntax_error_are_kept() -> None:
    text = "mass: 1\nsprings: [[mass, ground, 1]]\n---\nmass: [\n---\nmass: 1\nsprings: [[mass, ground, 9]]\n"
    outcomes = list(solve_text(text, "s.yaml"))
    assert [o.ok for o in outcomes] == [True, False, True]
    assert isinstance(outcomes[1].error, YAMLSyntaxError)
    assert outcomes[1].source == "s.yaml#2"
    assert (
        str(outcomes[1].error)
        == "s.yaml:5: not valid YAML: did not find expected node content (while parsing a flow node)"
    )
    assert outcomes[2].reduction.keq == 9.0


def test_errors_carry_structured_fields_and_builtin_bases() -> None:
    (failure,) = [o for o in solve_text("mass: 1\nsprings:\n  - [mass, ground, -3]\n", "x.yaml") if not o.ok]
    error = failure.error
    assert isinstance(error, FieldError) and isinstance(error, ValueError) and isinstance(error, SpringnetError)
    assert (error.file, error.line, error.field) == ("x.yaml", 3, "springs[0].k")
    assert error.message == "stiffness must be a positive finite number, got -3"


def test_errors_pickle_with_their_fields() -> None:
    import pickle

    error = FieldError("bad", file="f.yaml", line=3, field="mass")
    again = pickle.loads(pickle.dumps(error))
    assert type(again) is FieldError and str(again) == "f.yaml:3: mass: bad"


def test_alias_bomb_is_refused_quickly() -> None:
    import time

    lines = ["a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for prev, name in zip("abcdefgh", "bcdefghi", strict=True):
        lines.append(f"{name}: &{name} [" + ", ".join([f"*{prev}"] * 9) + "]")
    start = time.perf_counter()
    assert messages("\n".join(lines) + "\n") == [
        "fig.yaml:1: alias expansion is too large: this file expands to too many values (an alias bomb?)"
    ]
    assert time.perf_counter() - start < 5


def test_modest_aliases_are_fine() -> None:
    text = "mass: 1\nsprings:\n  - [mass, ground, &k 250]\n  - [mass, ground, *k]\n"
    (result,) = list(solve_text(text))
    assert result.reduction.keq == 500.0


@pytest.mark.parametrize(
    ("depth", "message"),
    [
        (300, "fig.yaml:2: lists and mappings are nested more than 64 deep"),
        (10**5, "fig.yaml:2: not valid YAML: exceeded maximum nesting depth (while increasing flow level)"),
    ],
)
def test_deep_nesting_is_refused(depth: int, message: str) -> None:
    text = "mass: 1\nsprings: " + "[" * depth + "]" * depth + "\n"
    assert messages(text) == [message]


# Found in review: each of these once gave a traceback, a wrong answer or a wrong place.


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "name: [a, b]\nmass: 1\nsprings: [[mass, ground, 1]]\n",
            "fig.yaml:1: name: a system's name must be text, got a list",
        ),
        ("name: ''\nmass: 1\nsprings: [[mass, ground, 1]]\n", "fig.yaml:1: name: a system's name must not be empty"),
        (
            "mass: 1\nsprings:\n  - {name: '', between: [mass, ground], k: 1}\n",
            "fig.yaml:3: springs[0].name: a spring's name must not be empty",
        ),
        ("mass: 1\n~: 2\nsprings: [[mass, ground, 1]]\n", "fig.yaml:1: a key must be text, got nothing (null)"),
        (
            "mass: 1\nsprings: [[mass, ground, 1.7e308], [mass, ground, 1.7e308]]\n",
            "fig.yaml:1: springs: 1.7e+308 and 1.7e+308 in parallel add up to 3.4e+308, beyond the largest floating-point number (1.8e+308)",
        ),
        (
            "mass: 1\nsprings: [[mass, a, 5e-324], [a, ground, 5e-324]]\n",
            "fig.yaml:1: springs: keq is too small for floating-point numbers: springs in series combine to less than the smallest positive one (4.94e-324 N/m)",
        ),
        (
            "mass: 1\nsprings: [[mass, mass, 1], [a, ground, 1]]\n",
            "fig.yaml:1: springs: the mass is free: no spring joins node 'mass' to another node (supports: 'ground'); there is no natural frequency",
        ),
        (
            f"mass: 1\nsprings: [[mass, ground, 1{'0' * 5000}]]\n",
            "fig.yaml:2: springs[0].k: stiffness must be a positive finite number, got 100000000000000000000000000000000000000…",
        ),
        (
            f"mass: 1\nsprings: [[mass, {'7' * 5000}, 1], [{'7' * 5000}, ground, 1], [mass, x, 1]]\nground: [x, '']\n",
            "fig.yaml:3: ground[1]: a node name must not be empty",
        ),
    ],
)
def test_exact_message_found_in_review(text: str, message: str) -> None:
    assert messages(text) == [message]


def test_an_overflowing_system_fails_alone() -> None:
    text = "mass: 1\nsprings: [[mass, ground, 1.7e308], [mass, ground, 1.7e308]]\n---\nmass: 4\nsprings: [[mass, ground, 16]]\n"
    outcomes = list(solve_text(text, "o.yaml"))
    assert [o.ok for o in outcomes] == [False, True]


def test_huge_integer_node_names_are_taken_as_written() -> None:
    name = "7" * 5000
    (result,) = solve_text(f"mass: 1\nsprings: [[mass, {name}, 2], [{name}, ground, 2]]\n")
    assert result.system.springs[0].b == name and result.reduction.keq == 1.0


def test_a_directive_after_an_end_marker_starts_the_next_document() -> None:
    text = "mass: 1\nsprings: [[mass, ground, 1]]\n...\n%YAML 1.2\n---\nmass: 1\nsprings: [[mass, ground, 4]]\n"
    assert [o.reduction.keq for o in solve_text(text)] == [1.0, 4.0]


def test_a_bare_document_after_an_end_marker() -> None:
    text = "mass: 1\nsprings: [[mass, ground, 1]]\n...\nmass: 1\nsprings: [[mass, ground, 4]]\n"
    assert [o.reduction.keq for o in solve_text(text)] == [1.0, 4.0]


def test_many_aliases_of_one_spring_are_not_a_bomb() -> None:
    text = "mass: 1\nsprings:\n  - &s [mass, ground, 1]\n" + "  - *s\n" * 3000
    (result,) = solve_text(text)
    assert result.reduction.keq == 3001.0
    (again,) = solve_text("# a comment with a ! in it\n" + text)
    assert again.reduction.keq == 3001.0


def test_integer_node_names_in_a_long_systems_list_stay_linear() -> None:
    import time

    items = "".join(f"  - {{name: s{i}, mass: 1, springs: [[mass, 1, 1], [1, ground, 2]]}}\n" for i in range(3000))
    start = time.perf_counter()
    outcomes = list(solve_text("systems:\n" + items))
    assert len(outcomes) == 3000 and all(o.ok for o in outcomes)
    assert time.perf_counter() - start < 10  # was minutes: a regex over the whole file per system


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            'name: "a\\e[31mred"\nmass: 1\nsprings: [[mass, ground, 1]]\n',
            "n.yaml:1: name: a name must be printable text, got 'a\\x1b[31mred' (with U+001B)",
        ),
        (
            'mass: 1\nsprings: [{name: "k\\nx", between: [mass, ground], k: 1}]\n',
            "n.yaml:2: springs[0].name: a name must be printable text, got 'k\\nx' (with U+000A)",
        ),
        (
            'mass: 1\nsprings: [[mass, "g\\x07", 1]]\n',
            "n.yaml:2: springs[0].between[1]: a name must be printable text, got 'g\\x07' (with U+0007)",
        ),
        (
            'mass: {value: 1, at: "m\\u202e"}\nsprings: [[m, ground, 1]]\n',
            "n.yaml:1: mass.at: a name must be printable text, got 'm\\u202e' (with U+202E)",
        ),
    ],
)
def test_names_with_control_characters_are_refused_at_load(text: str, message: str) -> None:
    (failure,) = solve_text(text, "n.yaml")
    assert str(failure.error) == message
    assert failure.name.isprintable()


def test_yaml_rs_alone_reads_the_data(monkeypatch: pytest.MonkeyPatch, fig28_text: str) -> None:
    """PyYAML's composer runs only for a message's place: a good file never reaches it,
    and a refused one is never solved from its tree."""
    from springnet import yamlio

    def composer(*args: object, **kwargs: object) -> None:
        raise AssertionError("PyYAML's composer ran for a readable document")

    monkeypatch.setattr(yamlio, "compose", composer)
    (result,) = solve_text(fig28_text, "fig-2-8.yaml")
    assert isinstance(result, Result) and result.reduction.keq == pytest.approx(1600.0)
    monkeypatch.undo()
    assert messages("mass:\t1\nsprings: [[mass, ground, 1]]\n") != []
