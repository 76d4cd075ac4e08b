"""The input format: every form the README documents, read as the README says."""

from __future__ import annotations

import math
from collections.abc import Callable

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from strategies import networks

from springnet import FieldError, Spring, System, iter_systems, load


@pytest.fixture
def one() -> Callable[..., System]:
    """Read the one system in a text, on each parser's path in turn."""

    def read(text: str, file: str = "t.yaml") -> System:
        (system,) = load(text, file)
        return system

    return read


def test_textbook_example(fig28_text: str, one: Callable[..., System]) -> None:
    s = one(fig28_text, "examples/fig-2-8.yaml")
    assert s.name == "fig-2-8"
    assert s.mass == 2.0 and s.mass_node == "mass"
    assert s.ground == ("ceiling", "floor")
    assert s.source == "examples/fig-2-8.yaml#1"
    assert s.springs == (
        Spring("k1", "ceiling", "n1", 1000.0),
        Spring("k2", "n1", "mass", 1000.0),
        Spring("k3", "ceiling", "mass", 500.0),
        Spring("k4", "mass", "floor", 300.0),
        Spring("k5", "mass", "floor", 300.0),
    )


def test_mass_at_a_named_node_and_a_single_support(one: Callable[..., System]) -> None:
    s = one("mass: {value: 3, at: cart}\nground: wall\nsprings: [[wall, cart, 10]]\n")
    assert (s.mass, s.mass_node, s.ground) == (3.0, "cart", ("wall",))


def test_defaults(one: Callable[..., System]) -> None:
    s = one("mass: 1\nsprings: [[mass, ground, 10]]\n", "dir/mount.yaml")
    assert s.ground == ("ground",)
    assert s.name == "mount#1"


def test_unnamed_springs_are_named_by_position(one: Callable[..., System]) -> None:
    s = one(
        "mass: 1\nsprings:\n  - {name: top, between: [mass, ground], k: 1}\n  - [mass, ground, 2]\n  - {between: [mass, ground], k: 3}\n"
    )
    assert [sp.name for sp in s.springs] == ["top", "k2", "k3"]


@pytest.mark.parametrize(
    ("written", "node"),
    [
        ("1", "1"),
        ("1.50", "1.50"),
        ("0x1F", "0x1F"),
        ("yes", "yes"),
        ("on", "on"),
        ("no", "no"),
        ("'007'", "007"),
        ("true", "true"),
    ],
)
def test_node_names_are_taken_as_written(written: str, node: str, one: Callable[..., System]) -> None:
    s = one(f"mass: {{value: 1, at: {written}}}\nsprings: [[{written}, ground, 5]]\n")
    assert s.mass_node == node
    assert s.springs[0].a == node


@pytest.mark.parametrize(
    ("written", "value"),
    [
        ("1000", 1000.0),
        ("1e3", 1000.0),
        ("1.5E+3", 1500.0),
        ("+2.5", 2.5),
        (".5", 0.5),
        ("0x10", 16.0),
        ("0o17", 15.0),
        ("1_000", 1000.0),
        ("0b101", 5.0),
        ("1.", 1.0),
    ],
)
def test_numbers_follow_yaml_1_2(written: str, value: float, one: Callable[..., System]) -> None:
    assert one(f"mass: 1\nsprings: [[mass, ground, {written}]]\n").springs[0].k == value


def test_several_documents_and_a_systems_list_are_numbered_in_order() -> None:
    text = (
        "name: a\nmass: 1\nsprings: [[mass, ground, 1]]\n"
        "---\n"
        "systems:\n  - {name: b, mass: 1, springs: [[mass, ground, 1]]}\n  - {name: c, mass: 1, springs: [[mass, ground, 1]]}\n"
        "---\n"
        "name: d\nmass: 1\nsprings: [[mass, ground, 1]]\n"
        "---\n"
    )
    systems = load(text, "many.yaml")
    assert [(s.name, s.source) for s in systems] == [
        ("a", "many.yaml#1"),
        ("b", "many.yaml#2"),
        ("c", "many.yaml#3"),
        ("d", "many.yaml#4"),
    ]


def test_numeric_system_name_is_text(one: Callable[..., System]) -> None:
    assert one("name: 2024\nmass: 1\nsprings: [[mass, ground, 1]]\n").name == "2024"


def test_load_raises_the_first_error_and_iter_systems_reports_each() -> None:
    text = "mass: -1\nsprings: [[mass, ground, 1]]\n---\nmass: 1\nsprings: [[mass, ground, 1]]\n"
    with pytest.raises(FieldError):
        load(text)
    assert [item.__class__.__name__ for item in iter_systems(text)] == ["Failure", "System"]


def test_byte_order_mark_and_crlf_are_fine(one: Callable[..., System]) -> None:
    s = one("\ufeffmass: 1\r\nsprings:\r\n  - [mass, ground, 7]\r\n")
    assert s.springs[0].k == 7.0


def test_numbered_nodes_in_a_large_file_keep_their_names(one: Callable[..., System]) -> None:
    lines = [f"  - [{i}, {i + 1}, 100]" for i in range(1, 200)]
    s = one("mass: {value: 1, at: 1}\nground: 200\nsprings:\n" + "\n".join(lines) + "\n")
    assert s.springs[10].a == "11" and s.ground == ("200",)


def test_a_dashed_line_inside_a_block_scalar_is_not_a_document_marker(one: Callable[..., System]) -> None:
    s = one("name: |\n  top\n  ---\n  bottom\nmass: 1\nsprings: [[mass, ground, 2]]\n")
    assert s.name == "top\n---\nbottom\n"


def test_comments_and_directives_lead_into_their_document() -> None:
    text = "# a batch\n%YAML 1.2\n---\nmass: 1\nsprings: [[mass, ground, 2]]\n# between\n---\nmass: 1\nsprings: [[mass, ground, 3]]\n"
    systems = load(text, "d.yaml")
    assert [(s.source, s.line, s.springs[0].k) for s in systems] == [("d.yaml#1", 4, 2.0), ("d.yaml#2", 8, 3.0)]


scalar_tokens = st.text(alphabet="0123456789_+-.eExXoObBafinINF~", min_size=1, max_size=8)


@settings(max_examples=2000, deadline=None)
@given(scalar_tokens)
@example(".Nan")  # found by this test: yaml-rs reads .inf and .nan in any case
@example("-.inF")
def test_exact_path_resolves_scalars_as_yaml_rs_does(token: str) -> None:
    import yaml_rs

    from springnet.yamlio import plain_scalar

    try:
        expected = yaml_rs.loads(f"a: {token}\n", parse_datetime=False)["a"]
    except (yaml_rs.YAMLDecodeError, TypeError):
        return  # not a plain scalar there (e.g. '- 1'); nothing to compare
    got = plain_scalar(token)
    if isinstance(expected, float) and math.isnan(expected):
        assert isinstance(got, float) and math.isnan(got)
    else:
        assert (type(got), got) == (type(expected), expected), token


@settings(max_examples=200, deadline=None)
@given(networks(), st.sampled_from(["flow", "block", "compact"]))
def test_the_tree_that_locates_fields_holds_the_data_yaml_rs_reads(net: tuple, style: str) -> None:
    """The loader names a field by the path yaml-rs's data gives; PyYAML's tree must hold
    the same data at the same paths, or a message would point at the wrong line."""
    from springnet.yamlio import data_loader, exact_load

    springs, supports, _ = net
    lines = [f"mass: 2.5\nground: [{', '.join(supports)}]\nsprings:"]
    for i, (a, b, k) in enumerate(springs):
        if style == "flow":
            lines.append(f"  - {{name: s{i}, between: [{a}, {b}], k: {k!r}}}")
        elif style == "block":
            lines.append(f"  - name: s{i}\n    between:\n      - {a}\n      - {b}\n    k: {k!r}")
        else:
            lines.append(f"  - [{a}, {b}, {k!r}]")
    text = "\n".join(lines) + "\n"
    assert exact_load(text, "f.yaml")[0] == data_loader()(text)
