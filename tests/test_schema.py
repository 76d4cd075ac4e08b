"""The JSON Schema: shipped as generated, every example valid, typical mistakes caught."""

from __future__ import annotations

from pathlib import Path

import jsonschema
import pytest
from typer.testing import CliRunner

from springnet import schema
from springnet.cli import app
from springnet.yamlio import iter_documents

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.yaml"))
VALIDATOR = jsonschema.Draft202012Validator(schema.build())


def documents(text: str) -> list:
    return [d.data for d in iter_documents(text, "t.yaml") if d.data is not None]


def test_the_schema_is_a_valid_schema_and_the_shipped_file_is_current() -> None:
    jsonschema.Draft202012Validator.check_schema(schema.build())
    assert (ROOT / "springnet" / "schema.json").read_text() == schema.text()
    assert CliRunner().invoke(app, ["schema"]).stdout == schema.text()


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_every_example_points_at_the_schema_and_is_valid(path: Path) -> None:
    text = path.read_text()
    assert text.startswith("# yaml-language-server: $schema=../springnet/schema.json\n")
    for data in documents(text):
        VALIDATOR.validate(data)


@pytest.mark.parametrize(
    "text",
    [
        "mass: 1\n",  # no springs
        "springs: [[mass, ground, 1]]\n",  # no mass
        "mass: 1\nsprings: [[mass, ground, -5]]\n",
        "mass: 1\nsprings: [[mass, ground, stiff]]\n",
        "mass: 1\nsprings: [{betwen: [mass, ground], k: 1}]\n",
        "mass: 1\nsprings: [[mass, ground]]\n",
        "mass: 1\nspring: [[mass, ground, 1]]\n",
        "kind: torsional\nmass: 1\nsprings: [[mass, ground, 1]]\n",
        "kind: pendulum\n",
        "kind: compound\nmass: 1\npivot_to_cm: 0.5\n",
        "kind: magnetic\nmass: 1\nsprings: [[mass, ground, 1]]\n",
        "mass: 1\nsprings: [[mass, ground, 1]]\ninitial: {x: 1}\n",
        "mass: 1\nsprings: [[A, ground, 1]]\nlevers: [{pivot: ground}]\n",
        "mass: 1\nsprings: [[A, ground, 1]]\nlevers: [{pivot: ground, arms: {A: 0.3}, inertia: -1}]\n",
        "mass: 1\nsprings: [{between: [mass, ground], k: 1, mass: -2}]\n",
        "kind: torsional\ninertia: 1\nsprings: [{between: [mass, ground], k: 1, mass: 2}]\n",
    ],
)
def test_typical_mistakes_are_rejected(text: str) -> None:
    (data,) = documents(text)
    assert list(VALIDATOR.iter_errors(data)), text


@pytest.mark.parametrize(
    "text",
    [
        'mass: "2 kg"\nsprings: [[mass, ground, "2 kN/m"], {between: [mass, ground], k: rigid}]\n',
        "systems:\n  - {mass: 1, springs: [[mass, ground, 1]]}\n  - {kind: pendulum, length: 1}\n",
        "kind: compound\nmass: 1\npivot_to_cm: 0.5\nradius_of_gyration_pivot: 0.6\n",
        "mass: 1\nground: [ground, O]\nsprings: [{between: [A, ground], k: 1, mass: 50 g}]\n"
        "levers: [{name: bar, pivot: O, arms: {A: 300 mm, mass: -0.9}, inertia: 0.5 kg*m^2}]\n",
    ],
)
def test_valid_files_pass(text: str) -> None:
    for data in documents(text):
        VALIDATOR.validate(data)
