"""The input format: every form the README documents, read as the README says."""

from __future__ import annotations

import pytest

from springnet import FieldError, Spring, iter_systems, load


def one(text: str, file: str = "t.yaml"):  # noqa: ANN201
    (system,) = load(text, file)
    return system


def test_textbook_example(fig28_text: str) -> None:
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


def test_mass_at_a_named_node_and_a_single_support() -> None:
    s = one("mass: {value: 3, at: cart}\nground: wall\nsprings: [[wall, cart, 10]]\n")
    assert (s.mass, s.mass_node, s.ground) == (3.0, "cart", ("wall",))


def test_defaults() -> None:
    s = one("mass: 1\nsprings: [[mass, ground, 10]]\n", "dir/mount.yaml")
    assert s.ground == ("ground",)
    assert s.name == "mount#1"


def test_unnamed_springs_are_named_by_position() -> None:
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
def test_node_names_are_taken_as_written(written: str, node: str) -> None:
    s = one(f"mass: {{value: 1, at: {written}}}\nsprings: [[{written}, ground, 5]]\n")
    assert s.mass_node == node
    assert s.springs[0].a == node


@pytest.mark.parametrize(
    ("written", "value"),
    [("1000", 1000.0), ("1e3", 1000.0), ("1.5E+3", 1500.0), ("+2.5", 2.5), (".5", 0.5), ("0x10", 16.0), ("0o17", 15.0)],
)
def test_numbers_follow_yaml_1_2(written: str, value: float) -> None:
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


def test_numeric_system_name_is_text() -> None:
    assert one("name: 2024\nmass: 1\nsprings: [[mass, ground, 1]]\n").name == "2024"


def test_load_raises_the_first_error_and_iter_systems_reports_each() -> None:
    text = "mass: -1\nsprings: [[mass, ground, 1]]\n---\nmass: 1\nsprings: [[mass, ground, 1]]\n"
    with pytest.raises(FieldError):
        load(text)
    assert [item.__class__.__name__ for item in iter_systems(text)] == ["Failure", "System"]


def test_byte_order_mark_and_crlf_are_fine() -> None:
    s = one("\ufeffmass: 1\r\nsprings:\r\n  - [mass, ground, 7]\r\n")
    assert s.springs[0].k == 7.0
