"""Units: the same system in SI numbers, SI strings and US units gives the same results."""

from __future__ import annotations

import json
import math

import pytest
from typer.testing import CliRunner

from springnet import Failure, solve_text
from springnet.cli import app
from springnet.units import to_si

SI_NUMBERS = """\
mass: 2.0
gravity: 9.80665
springs:
  - {name: k1, between: [ceiling, n1], k: 1000}
  - {name: k2, between: [n1, mass], k: 1000}
  - {name: k3, between: [ceiling, mass], k: 500}
ground: ceiling
dampers: [[ceiling, mass, 12]]
initial: {x0: 0.01, v0: 0.5}
"""
SI_STRINGS = """\
mass: "2000 g"
gravity: "9.80665 m/s^2"
springs:
  - {name: k1, between: [ceiling, n1], k: "1 kN/m"}
  - {name: k2, between: [n1, mass], k: "1000 N/m"}
  - {name: k3, between: [ceiling, mass], k: "0.5 N/mm"}
ground: ceiling
dampers: [[ceiling, mass, "12 N*s/m"]]
initial: {x0: "10 mm", v0: "50 cm/s"}
"""
US_UNITS = f"""\
mass: "{2.0 / 0.45359237!r} lb"
gravity: "{9.80665 / 0.3048!r} ft/s^2"
springs:
  - {{name: k1, between: [ceiling, n1], k: "{1000 * 0.0254 / 4.4482216152605!r} lbf/in"}}
  - {{name: k2, between: [n1, mass], k: "{1000 * 0.0254 / 4.4482216152605!r} lbf/in"}}
  - {{name: k3, between: [ceiling, mass], k: "{500 * 0.0254 / 4.4482216152605!r} lbf/in"}}
ground: ceiling
dampers: [[ceiling, mass, "{12 * 0.0254 / 4.4482216152605!r} lbf*s/in"]]
initial: {{x0: "{0.01 / 0.0254!r} in", v0: "{0.5 / 0.0254!r} in/s"}}
"""


@pytest.mark.parametrize("text", [SI_STRINGS, US_UNITS], ids=["si-strings", "us-units"])
def test_round_trip_gives_the_same_results(text: str) -> None:
    (expected,) = solve_text(SI_NUMBERS)
    (got,) = solve_text(text)
    a, b = expected.to_dict(), got.to_dict()
    for key in (
        "keq",
        "mass",
        "omega",
        "frequency",
        "period",
        "static_deflection",
        "damping",
        "damping_ratio",
        "amplitude",
        "phase",
        "damped_omega",
    ):
        assert b[key] == pytest.approx(a[key], rel=1e-12), key


@pytest.mark.parametrize(
    ("text", "dimension", "si"),
    [
        ("2 kN/m", "stiffness", 2000.0),
        ("25 lbf/in", "stiffness", 25 * 4.4482216152605 / 0.0254),
        ("500 g", "mass", 0.5),
        ("3 lb", "mass", 3 * 0.45359237),
        ("10 mm", "length", 0.01),
        ("2 in", "length", 0.0508),
        ("80 GPa", "pressure", 80e9),
        ("12 N*s/m", "damping coefficient", 12.0),
        ("12 N·s/m", "damping coefficient", 12.0),
        ("32.174 ft/s^2", "acceleration", 32.174 * 0.3048),
        ("3000 rpm", "angular velocity", 100 * math.pi),
        ("30 deg", "angle", math.pi / 6),
        ("0.01 kg*m^2", "moment of inertia", 0.01),
        ("0.01 kg·m²", "moment of inertia", 0.01),
        ("50 N*m/rad", "torsional stiffness", 50.0),
        ("5 lbf", "force", 5 * 4.4482216152605),
        ("2 N*m", "torque", 2.0),
        ("1 N*m*s/rad", "torsional damping coefficient", 1.0),
        ("2 m/s", "velocity", 2.0),
        ("600 rpm", "frequency", 10.0),
        ("12 Hz", "frequency", 12.0),
    ],
)
def test_every_documented_unit_parses(text: str, dimension: str, si: float) -> None:
    assert to_si(text, dimension) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            'mass: 1\nsprings: [[mass, ground, "5 kg"]]\n',
            "u.yaml:2: springs[0].k: expected a stiffness (force/length), got mass ('5 kg')",
        ),
        (
            'mass: "2 N"\nsprings: [[mass, ground, 5]]\n',
            "u.yaml:1: mass: expected a mass, got force ('2 N'); a weight? give it as 'weight:' instead of 'mass:' (m = W/g)",
        ),
        (
            'mass: 1\nsprings: [[mass, ground, "2 bananas"]]\n',
            "u.yaml:2: springs[0].k: cannot read '2 bananas' as a stiffness: 'bananas' is not defined in the unit registry",
        ),
        (
            'mass: 1\nsprings: [[mass, ground, "-5 N/m"]]\n',
            "u.yaml:2: springs[0].k: stiffness must be a positive finite number, got '-5 N/m'",
        ),
        (
            'kind: torsional\ninertia: 1\nsprings: [[mass, ground, "50 N/m"]]\n',
            "u.yaml:3: springs[0].k: expected a torsional stiffness (torque/angle), got force/length (a stiffness) ('50 N/m')",
        ),
        ('kind: pendulum\nlength: "1 s"\n', "u.yaml:2: length: expected a length, got time ('1 s')"),
        (
            'mass: 1\nsprings: [[mass, ground, 5]]\ninitial: {x0: "1 rad"}\n',
            "u.yaml:3: initial.x0: expected a length, got angle ('1 rad')",
        ),
    ],
)
def test_wrong_dimension_gives_the_exact_message(text: str, message: str) -> None:
    (failure,) = solve_text(text, "u.yaml")
    assert isinstance(failure, Failure)
    assert str(failure.error) == message


def test_plain_files_do_not_import_pint() -> None:
    import subprocess
    import sys

    code = "import sys, springnet; list(springnet.solve_text('mass: 1\\nsprings: [[mass, ground, 1]]\\n')); print('pint' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "False"


FIG = "examples/fig-2-8.yaml"


def test_output_units_in_json_and_csv(monkeypatch: pytest.MonkeyPatch) -> None:
    from pathlib import Path

    monkeypatch.chdir(Path(__file__).resolve().parent.parent)
    runner = CliRunner()
    plain = json.loads(runner.invoke(app, ["solve", FIG, "-f", "json"]).stdout)[0]
    assert "units" not in plain
    us = json.loads(runner.invoke(app, ["solve", FIG, "-f", "json", "--units", "us"]).stdout)[0]
    assert us["units"]["keq"] == "lbf/in" and us["units"]["mass"] == "lb"
    assert us["keq"] == pytest.approx(1600 * 0.0254 / 4.4482216152605, rel=1e-12)
    assert us["mass"] == pytest.approx(2 / 0.45359237, rel=1e-12)
    assert us["steps"][-1]["k"] == pytest.approx(us["keq"], rel=1e-15)
    rpm = runner.invoke(app, ["solve", FIG, "-f", "csv", "--frequency-unit", "rpm", "--stiffness-unit", "kN/m"]).stdout
    header, row = rpm.splitlines()
    assert header == "name,source,keq[kN/m; torsional N*m/rad],mass[kg],omega[rad/s],frequency[rpm],period[s],error"
    assert float(row.split(",")[2]) == pytest.approx(1.6) and float(row.split(",")[5]) == pytest.approx(
        plain["frequency"] * 60
    )
    table = runner.invoke(app, ["solve", FIG, "--units", "us"]).stdout
    assert "keq (lbf/in)" in table and "k (lbf/in)" in table
    bad = runner.invoke(app, ["solve", FIG, "--stiffness-unit", "kg"], env={"COLUMNS": "200"})
    assert bad.exit_code == 2
    assert "Invalid value for '--stiffness-unit': expected a stiffness (force/length), got mass" in bad.stderr
    rotor = json.loads(
        runner.invoke(
            app, ["solve", "examples/torsional.yaml", "-f", "json", "--torsional-stiffness-unit", "N*m/deg"]
        ).stdout
    )[0]
    assert rotor["units"]["keq"] == "N*m/deg" and rotor["keq"] == pytest.approx(157.07963267948966 * math.pi / 180)
    us = runner.invoke(app, ["solve", "examples/torsional.yaml", "-f", "csv", "--units", "us"]).stdout
    assert us.splitlines()[0].startswith("name,source,keq[lbf/in; torsional lbf*in/rad],")


def test_every_unit_in_the_readme_list_parses() -> None:
    import re
    from pathlib import Path

    from springnet.units import DIMENSIONS, UnitError

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = readme[readme.index("Accepted units include") : readme.index("and any other unit")]
    listed = re.findall(r"`([^`]+)`", section)
    assert len(listed) >= 25
    for unit in listed:
        fits = []
        for name in DIMENSIONS:
            try:
                to_si(f"1 {unit}", name)
                fits.append(name)
            except UnitError:
                pass
        assert fits, unit


def test_every_number_shown_follows_the_unit_options(monkeypatch: pytest.MonkeyPatch) -> None:
    from pathlib import Path

    monkeypatch.chdir(Path(__file__).resolve().parent.parent)
    runner = CliRunner()
    text = "name: g\nmass: 2\ngravity: 9.80665\nsprings: [[mass, ground, 1000]]\ninitial: {x0: 0.01, v0: 0}\n"
    delta_in = 2 * 9.80665 / 1000 / 0.0254  # m·g/k, in inches
    table = runner.invoke(app, ["solve", "-", "--units", "us"], input=text).stdout
    assert f"under gravity the mass settles {delta_in:.6g} in lower" in table
    assert f"x = {0.01 / 0.0254:.6g} in·cos(" in table
    (obj,) = json.loads(runner.invoke(app, ["solve", "-", "--length-unit", "mm", "-f", "json"], input=text).stdout)
    assert obj["notes"] == [f"under gravity the mass settles {2 * 9.80665:.6g} mm lower; ω = √(g/δ)"]
    assert obj["amplitude"] == pytest.approx(10.0, rel=1e-12) and obj["units"]["amplitude"] == "mm"
    loads = runner.invoke(app, ["solve", "examples/fig-2-8.yaml", "--loads", "--units", "us"]).stdout
    assert "deflection (in)" in loads and "force (lbf)" in loads and "energy (lbf·in)" in loads
    assert "∂f/∂k (Hz per lbf/in)" in loads
    # 1 N at the mass moves it F/keq = 1/1600 m: in inches in the title.
    assert f"{1 / 4.4482216152605:.6g} lbf at the mass; it moves {1 / 1600 / 0.0254:.6g} in" in loads
    (sens,) = json.loads(
        runner.invoke(app, ["solve", "examples/fig-2-8.yaml", "--sensitivity", "-f", "json", "--units", "us"]).stdout
    )
    # k3 sits in parallel with the rest at the mass: ∂keq/∂k3 = 1, so ∂f/∂k3 = f/(2·keq) Hz per N/m,
    # with keq = 1600 N/m, m = 2 kg; per lbf/in, times the N/m in one lbf/in.
    lbf_in = 4.4482216152605 / 0.0254
    f = math.sqrt(1600 / 2) / (2 * math.pi)
    assert sens["sensitivity"]["k3"] == pytest.approx(f / (2 * 1600) * lbf_in, rel=1e-12)
    assert sens["units"]["sensitivity"] == "Hz/(lbf/in)"


def test_response_samples_follow_the_unit_options() -> None:
    text = "mass: 1\nsprings: [[mass, ground, 100]]\ninitial: {x0: 0.0254, v0: 0}\n"
    done = CliRunner().invoke(app, ["response", "-", "--points", "3", "--duration", "0.1", "--units", "us"], input=text)
    rows = done.stdout.splitlines()
    assert rows[0] == "name,node,t[s],x[in; rotational rad],v[in/s; rotational rad/s],a[in/s²; rotational rad/s²]"
    t, x, v, a = (float(c) for c in rows[2].split(",")[2:])
    # x = x0·cos(ωt), ω = 10 rad/s: in inches, x0 = 1 in.
    assert (t, x) == (0.05, pytest.approx(math.cos(0.5), rel=1e-14))
    assert v == pytest.approx(-10 * math.sin(0.5), rel=1e-14) and a == pytest.approx(-100 * math.cos(0.5), rel=1e-14)
