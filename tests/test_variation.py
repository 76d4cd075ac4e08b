"""Sweeps and designs build each value's system anew from the input, so every derived
quantity follows the value; designs find every root. Oracles: closed forms of the physics
(ω² = m·g·r / (J_cm + m·r²), κ = G·π·d⁴/32/L, J = m·r²/2), worked out here, and the
quadratic whose roots are a compound pendulum's r for a given f."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from springnet import load, solve_system
from springnet.cli import app
from springnet.design import Range, design, sweep, vary
from springnet.errors import InputError, UnsolvableError

G = 9.80665
TAU = 2 * math.pi
runner = CliRunner()

ROD = "name: rod\nkind: compound\nmass: 3.0\npivot_to_cm: 0.5\ninertia_cm: 0.25\n"  # k_G² = 1/12 m²


def compound_f(m: float, r: float, j_cm: float, g: float = G) -> float:
    return math.sqrt(m * g * r / (j_cm + m * r * r)) / TAU


def test_sweeping_r_keeps_the_inertia_about_the_centre_and_moves_the_pivot_inertia() -> None:
    (rod,) = load(ROD)
    for point in sweep(rod, "pivot_to_cm", [0.1, 0.2, 0.3, 0.4]):
        assert point.result is not None
        assert point.result.oscillation.frequency == pytest.approx(compound_f(3.0, point.value, 0.25), rel=1e-14)
        assert point.result.extra["inertia_pivot"] == pytest.approx(0.25 + 3.0 * point.value**2, rel=1e-15)
    for point in sweep(rod, "mass", [1.0, 2.0, 6.0]):
        assert point.result.oscillation.frequency == pytest.approx(compound_f(point.value, 0.5, 0.25), rel=1e-14)


def test_a_value_the_loader_refuses_is_an_error_row_as_solve_would_give() -> None:
    (rod,) = load("kind: compound\nmass: 2\npivot_to_cm: 0.5\ninertia_pivot: 1.0\n")
    points = list(sweep(rod, "pivot_to_cm", [0.5, 1.0]))
    assert points[0].result is not None
    assert points[1].result is None and "is less than m·r² = 2:" in (points[1].error or "")


def test_design_reports_both_roots_of_a_compound_pendulum() -> None:
    (rod,) = load(ROD)
    found = design(rod, "pivot_to_cm", 0.6)
    # ω²(k_G² + r²) = g·r: ω²r² − g·r + ω²k_G² = 0.
    w2, kg2 = (TAU * 0.6) ** 2, 0.25 / 3.0
    disc = math.sqrt(G * G - 4 * w2 * w2 * kg2)
    assert [d.value for d in found] == pytest.approx([(G - disc) / (2 * w2), (G + disc) / (2 * w2)], rel=1e-12)
    assert all(d.achieved == pytest.approx(0.6, rel=1e-12) for d in found)


def test_a_target_above_the_maximum_says_where_the_maximum_is() -> None:
    (rod,) = load(ROD)
    with pytest.raises(UnsolvableError) as caught:
        design(rod, "pivot_to_cm", 0.7)
    kg = math.sqrt(0.25 / 3.0)  # f is greatest at r = k_G: f = √(g / 2k_G) / 2π
    assert caught.value.message == (
        f"the target 0.7 Hz cannot be reached by varying pivot_to_cm: f is at most "
        f"{math.sqrt(G / (2 * kg)) / TAU:.6g} Hz, at pivot_to_cm = {kg:.6g} m"
    )


@settings(max_examples=40, deadline=None)
@given(
    st.floats(0.1, 100.0),  # m
    st.floats(0.01, 2.0),  # k_G
    st.floats(0.05, 0.95),  # where the target lies between 0 and the greatest f
)
def test_compound_designs_against_the_quadratic(m: float, kg: float, share: float) -> None:
    (p,) = load(f"kind: compound\nmass: {m!r}\npivot_to_cm: {kg!r}\nradius_of_gyration_cm: {kg!r}\n")
    top = math.sqrt(G / (2 * kg)) / TAU
    target = share * top
    w2 = (TAU * target) ** 2
    disc = math.sqrt(G * G - 4 * w2 * w2 * kg * kg)
    roots = [(G - disc) / (2 * w2), (G + disc) / (2 * w2)]
    found = [d.value for d in design(p, "pivot_to_cm", target)]
    assert found == pytest.approx(roots, rel=1e-9)


def test_derived_quantities_follow_shafts_shapes_and_weights() -> None:
    shaft = (
        "kind: torsional\ninertia: {disc: {mass: 2.0, radius: 0.1}}\n"
        "springs:\n  - {name: s, between: [ground, mass], shaft: {G: 80.0e9, d: 0.01, length: 0.5}}\n"
    )
    (rotor,) = load(shaft)
    for d in (0.01, 0.02):
        r = solve_system(vary(rotor, "s.shaft.d", d))
        kappa = 80.0e9 * math.pi * d**4 / 32 / 0.5
        assert r.reduction.keq == pytest.approx(kappa, rel=1e-14)
    for radius in (0.1, 0.3):
        r = solve_system(vary(rotor, "inertia.disc.radius", radius))
        assert r.system.mass == pytest.approx(2.0 * radius**2 / 2, rel=1e-15)
    # A weight: m = W/g with the system's gravity, which varying g moves too.
    (w,) = load("weight: 98.0665\ngravity: 9.80665\nsprings: [[mass, ground, 1000]]\n")
    assert solve_system(vary(w, "gravity", 4.903325)).system.mass == pytest.approx(20.0, rel=1e-15)
    assert solve_system(vary(w, "weight", 196.133)).system.mass == pytest.approx(20.0, rel=1e-15)
    assert solve_system(vary(w, "mass", 3.0)).system.mass == 3.0


def test_a_damper_swept_from_zero_and_springs_by_position() -> None:
    text = "mass: 1\nsprings: [[mass, ground, 400]]\ndampers: [[mass, ground, 10], [mass, ground, 5]]\n"
    (s,) = load(text)
    rows = [p.row("c1") for p in sweep(s, "c1", [0.0, 10.0])]
    assert [r["damping_ratio"] for r in rows] == pytest.approx([5 / 40, 15 / 40])  # ζ = c/(2√(km)), c1 ∥ c2
    (alone,) = load("mass: 1\nsprings: [[mass, ground, 400]]\ndampers: [[mass, ground, 10]]\n")
    assert next(iter(sweep(alone, "c1", [0.0]))).row("c1")["damping_ratio"] == 0.0  # no damping left
    # Removing the first spring keeps the names of the others (k2 is still k2).
    (two,) = load("mass: 1\nsprings: [[mass, ground, 100], [mass, ground, 300]]\n")
    assert solve_system(vary(two, "k1", 0.0)).reduction.keq == 300.0


def test_unknown_and_rigid_parameters() -> None:
    (s,) = load("mass: 1\nsprings: [[mass, n, rigid], [n, ground, 5]]\n")
    with pytest.raises(InputError, match="k1 is a rigid link"):
        vary(s, "k1", 3.0)
    with pytest.raises(InputError, match=r"no parameter 'k9' to vary; it has: mass, gravity, k2"):
        vary(s, "k9", 3.0)


def test_ranges_are_decimal_and_bounded() -> None:
    assert Range.parse("0.1:0.7:0.1").values() == [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]
    assert Range.parse("100:300:100 N/mm").values("stiffness") == [1e5, 2e5, 3e5]
    for bad in ("1:2", "a:b:c", "2:1:1", "1:2:0", "nan:1:1", "1:1e9:1e-3"):
        with pytest.raises(InputError):
            Range.parse(bad)


FIG = str(Path(__file__).resolve().parent.parent / "examples" / "fig-2-8.yaml")


def test_sweep_and_design_write_in_the_output_units() -> None:
    lbf_in = 4.4482216152605 / 0.0254  # N/m in one lbf/in
    done = runner.invoke(app, ["sweep", FIG, "--vary", "k3=100:300:100 N/m", "--units", "us", "-f", "csv"])
    assert done.exit_code == 0, done.stderr
    rows = list(csv.reader(io.StringIO(done.stdout)))
    assert rows[0] == ["name", "k3[lbf/in]", "keq[lbf/in]", "frequency[Hz]", "damping_ratio", "error"]
    assert float(rows[1][1]) == pytest.approx(100 / lbf_in, rel=1e-14)
    assert float(rows[1][2]) == pytest.approx(1200 / lbf_in, rel=1e-14)
    found = runner.invoke(
        app, ["design", FIG, "--vary", "k3", "--target", "5 Hz", "--stiffness-unit", "kN/m", "-f", "json"]
    )
    (row,) = json.loads(found.stdout)
    assert row["value"] == pytest.approx((2.0 * (TAU * 5.0) ** 2 - 1100.0) / 1000, rel=1e-12)
    assert row["units"] == {"value": "kN/m", "target": "Hz", "achieved": "Hz"}


def said(done) -> str:  # noqa: ANN001
    """The message of a usage error as click tells it: after the command's usage, the text
    in its error panel (its lines joined, should it wrap)."""
    lines = done.stderr.splitlines()
    assert done.exit_code == 2 and done.stdout == ""
    assert lines[0].startswith("Usage: springnet ") and lines[1].startswith("Try 'springnet ")
    assert lines[2].startswith("╭─ Error ─") and lines[-1].startswith("╰─")
    return " ".join(line.strip("│ ") for line in lines[3:-1])


def design_with(*args: str):  # noqa: ANN201
    return runner.invoke(app, ["design", FIG, *args], env={"COLUMNS": "200"})


NOT_A_TARGET = "Invalid value for '--target': must be a positive finite frequency, period or damping ratio, got "


@pytest.mark.parametrize(
    ("target", "message"),
    [
        *((t, f"{NOT_A_TARGET}{t!r}") for t in ("nan", "0", "-5", "0 Hz", "-1 s", "zeta=0", "zeta=nan")),
        ("5 kg", "Invalid value for '--target': expected a frequency or a period, got mass ('5 kg')"),
        ("fast", "Invalid value for '--target': cannot read 'fast' as a frequency: not a number followed by a unit"),
        ("zeta=abc", "Invalid value for '--target': cannot read 'zeta=abc' as a number"),
    ],
)
def test_bad_targets_are_usage_errors(target: str, message: str) -> None:
    assert said(design_with("--vary", "k3", "--target", target)) == message


def test_what_design_and_sweep_must_be_given_are_usage_errors() -> None:
    assert (
        said(design_with("--target", "5 Hz")) == "--vary PARAMETER is required: the spring, damper or quantity to find"
    )
    either = "give --target (a frequency, a period or 'zeta=…') or --target-ratio (a damping ratio)"
    assert said(design_with("--vary", "k3")) == either
    assert said(design_with("--vary", "k3", "--target", "5 Hz", "--target-ratio", "0.5")) == either
    for ratio in ("-1", "nan", "inf"):
        assert said(design_with("--vary", "c", "--target-ratio", ratio)) == (
            f"Invalid value for '--target-ratio': must be a positive finite number, got {float(ratio)}"
        )
    assert said(design_with("--vary", "k3", "--target", "5 Hz", "--system", "nope")) == (
        "Invalid value for '--system': nope: no system of that name (there are: fig-2-8)"
    )

    def sweep_with(*args: str) -> str:
        return said(runner.invoke(app, ["sweep", FIG, *args], env={"COLUMNS": "200"}))

    assert sweep_with() == "--vary PARAMETER=start:stop:step is required, e.g. --vary k3=100:2000:50"
    assert sweep_with("--vary", "k3=5:1") == (
        "Invalid value for '--vary': a range is start:stop:step, e.g. 100:2000:50 (or '100:2000:50 N/m'), got '5:1'"
    )
    assert sweep_with("--vary", "k3=1:2:1 kg") == (
        "Invalid value for '--vary': the range's unit: expected a stiffness (force/length), got mass ('kg')"
    )
    assert sweep_with("--vary", "k3=1:2:1", "--system", "nope") == (
        "Invalid value for '--system': nope: no system of that name (there are: fig-2-8)"
    )


def test_a_usage_error_wraps_in_a_narrow_terminal_and_says_the_same() -> None:
    narrow = runner.invoke(app, ["sweep", FIG, "--vary", "k3=5:1"], env={"COLUMNS": "50"})
    assert len(narrow.stderr.splitlines()) > 5 and max(map(len, narrow.stderr.splitlines())) <= 50
    assert said(narrow) == (
        "Invalid value for '--vary': a range is start:stop:step, e.g. 100:2000:50 (or '100:2000:50 N/m'), got '5:1'"
    )


def test_design_for_a_period_and_a_damping_ratio() -> None:
    damped = str(Path(FIG).with_name("damped.yaml"))
    out = runner.invoke(
        app, ["design", damped, "--system", "underdamped", "--vary", "c1", "--target", "zeta=0.5", "-f", "json"]
    )
    (row,) = json.loads(out.stdout)
    assert (
        row["value"] == pytest.approx(0.5 * 2 * math.sqrt(400 * 1.0), rel=1e-12) and row["quantity"] == "damping_ratio"
    )
    out = runner.invoke(app, ["design", FIG, "--vary", "mass", "--target", "0.5 s", "-f", "json"])
    (row,) = json.loads(out.stdout)
    assert row["value"] == pytest.approx(1600 * (0.5 / TAU) ** 2, rel=1e-12)  # T = 2π√(m/k)
    assert row["quantity"] == "period" and row["achieved"] == pytest.approx(0.5, rel=1e-12)


def test_a_range_with_a_unit_is_decimal_too() -> None:
    rod = Path(__file__).resolve().parent.parent / "examples" / "pendulum.yaml"
    done = runner.invoke(
        app,
        ["sweep", str(rod), "--system", "rod-pivoted-at-its-end", "--vary", "pivot_to_cm=1.1:1.3:0.1 mm", "-f", "csv"],
    )
    assert [row.split(",")[1] for row in done.stdout.splitlines()[1:]] == ["0.0011", "0.0012", "0.0013"]
    done = runner.invoke(
        app,
        [
            "sweep",
            str(rod),
            "--system",
            "rod-pivoted-at-its-end",
            "--vary",
            "pivot_to_cm=7:9:1 cm",
            "--length-unit",
            "cm",
            "-f",
            "csv",
        ],
    )
    assert [row.split(",")[1] for row in done.stdout.splitlines()[1:]] == ["7.0", "8.0", "9.0"]


@pytest.mark.parametrize(
    "command",
    [
        ["sweep", "--vary", "k1=500:1000:500"],
        ["design", "--vary", "k1", "--target", "5 Hz"],
        ["response", "--points", "2"],
    ],
)
def test_every_command_that_solves_warns_and_strict_fails(command: list[str], tmp_path: Path) -> None:
    path = tmp_path / "w.yaml"
    path.write_text(
        "name: t\nmass: 2\nsprings:\n  - [ground, mass, 1000]\n  - [mass, grond, 500]\ninitial: {x0: 0.01}\n"
    )
    warned = runner.invoke(app, [command[0], str(path), *command[1:]])
    assert warned.exit_code == 0 and f"{path}:1: warning: t: spring k2 carries no load" in warned.stderr
    strict = runner.invoke(app, [command[0], str(path), *command[1:], "--strict"])
    assert strict.exit_code == 1 and f"{path}:5: springs[1]: spring k2 carries no load" in strict.stderr


def test_a_parameter_f_does_not_depend_on_is_said_so() -> None:
    # With k_G given, J = m·(k_G² + r²) and m·g·r both scale with m: f = √(g·r/(k_G² + r²))/2π.
    (rod,) = load("kind: compound\nweight: 10\npivot_to_cm: 0.5\nradius_of_gyration_cm: 0.3\n")
    with pytest.raises(UnsolvableError) as caught:
        design(rod, "weight", 2.0)
    f = math.sqrt(G * 0.5 / (0.3**2 + 0.5**2)) / TAU
    assert caught.value.message == (
        f"the target 2 Hz cannot be reached by varying weight: f does not depend on weight ({f:.6g} Hz)"
    )
