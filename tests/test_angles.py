"""Angles and frequencies: rad/s and Hz are converted into each other through 2π, wherever a
unit is read or written. Expected values are closed forms (ω = 2πf, 1 rpm = 1/60 rev/s)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from springnet import solve_text
from springnet.cli import app
from springnet.units import OutputUnits, UnitError, to_si

ROOT = Path(__file__).resolve().parent.parent
FIG = str(ROOT / "examples" / "fig-2-8.yaml")
TAU = 2 * math.pi
runner = CliRunner()

#: Each unit as (frequency in Hz, angular speed in rad/s) of one of it, by hand.
ONE = {
    "Hz": (1.0, TAU),
    "kHz": (1000.0, 1000 * TAU),
    "rpm": (1 / 60, TAU / 60),
    "rev/min": (1 / 60, TAU / 60),
    "rev/s": (1.0, TAU),
    "rps": (1.0, TAU),
    "cps": (1.0, TAU),
    "cpm": (1 / 60, TAU / 60),
    "cycle/s": (1.0, TAU),
    "turn/s": (1.0, TAU),
    "rad/s": (1 / TAU, 1.0),
    "deg/s": (1 / 360, math.pi / 180),
    "1/s": (1.0, 1.0),  # a frequency in Hz, an angular speed in rad/s: SI leaves the rad out
}


@pytest.mark.parametrize("unit", sorted(ONE))
def test_each_rate_unit_as_a_frequency_and_as_an_angular_speed(unit: str) -> None:
    hz, rad_s = ONE[unit]
    assert to_si(f"1 {unit}", "frequency") == pytest.approx(hz, rel=1e-15)
    assert to_si(f"1 {unit}", "angular velocity") == pytest.approx(rad_s, rel=1e-15)


@settings(max_examples=200, deadline=None)
@given(st.floats(1e-300, 1e300), st.sampled_from(sorted(ONE)))
def test_rates_scale_linearly(value: float, unit: str) -> None:
    hz, rad_s = ONE[unit]
    assert to_si(f"{value!r} {unit}", "frequency") == pytest.approx(value * hz, rel=1e-14)
    assert to_si(f"{value!r} {unit}", "angular velocity") == pytest.approx(value * rad_s, rel=1e-14)


@pytest.mark.parametrize(
    ("text", "dimension", "si"),
    [
        ("30 deg", "angle", math.pi / 6),
        ("0.25 rev", "angle", math.pi / 2),
        ("1 turn", "angle", TAU),
        ("0.5", "angle", 0.5),  # a plain number is rad
        ("50 N*m", "torsional stiffness", 50.0),  # rad implied, as textbooks write it
        ("1 N*m/deg", "torsional stiffness", 180 / math.pi),
        ("1 N*m/rev", "torsional stiffness", 1 / TAU),
        ("2 N*m*s/deg", "torsional damping coefficient", 360 / math.pi),
    ],
)
def test_angles_in_other_fields(text: str, dimension: str, si: float) -> None:
    assert to_si(text, dimension) == pytest.approx(si, rel=1e-15)


@pytest.mark.parametrize(
    ("text", "dimension", "message"),
    [
        (
            "5 N/m*rad",
            "stiffness",
            "expected a stiffness (force/length), got force/length (a stiffness) × angle ('5 N/m*rad')",
        ),
        ("2 rad", "length", "expected a length, got angle ('2 rad')"),
        ("3 Hz", "time", "expected a time, got a frequency or an angular speed ('3 Hz')"),
        ("1 rad^2/s", "frequency", "expected a frequency (cycles/time), got 1/time × angle^2 ('1 rad^2/s')"),
    ],
)
def test_a_unit_that_does_not_fit_is_refused_naming_both(text: str, dimension: str, message: str) -> None:
    with pytest.raises(UnitError) as caught:
        to_si(text, dimension)
    assert str(caught.value) == message


def test_output_units_convert_through_two_pi() -> None:
    rows = json.loads(
        runner.invoke(app, ["solve", FIG, "-f", "json", "--frequency-unit", "rad/s", "--omega-unit", "Hz"]).stdout
    )
    (row,) = rows
    omega = math.sqrt(1600 / 2)  # keq = 1600 N/m, m = 2 kg
    assert row["frequency"] == pytest.approx(omega, rel=1e-15)  # f written in rad/s is ω
    assert row["omega"] == pytest.approx(omega / TAU, rel=1e-15)  # ω written in Hz is f
    assert row["units"]["frequency"] == "rad/s" and row["units"]["omega"] == "Hz"
    table = runner.invoke(app, ["solve", FIG, "--omega-unit", "rpm", "--frequency-unit", "rpm"]).stdout
    rpm = omega / TAU * 60
    assert table.count(f"{rpm:.6g}") == 2  # ω and f in rpm are the same number of turns a minute


@pytest.mark.parametrize(
    "target", ["5 Hz", "31.41592653589793 rad/s", "1800 deg/s", "300 rpm", "5 rev/s", "300 cpm", "0.2 s", "200 ms"]
)
def test_design_reads_every_rate_and_period(target: str) -> None:
    done = runner.invoke(app, ["design", FIG, "--vary", "k3", "--target", target, "-f", "json"])
    assert done.exit_code == 0, done.stderr
    (row,) = json.loads(done.stdout)
    assert row["value"] == pytest.approx(2.0 * (TAU * 5.0) ** 2 - 1100.0, rel=1e-11)  # keq = m(2πf)² = 1100 + k3


def test_an_angular_speed_given_in_hz_is_two_pi_rad_per_second() -> None:
    text = 'kind: torsional\ninertia: 2.0\nsprings: [[mass, ground, 8.0]]\ninitial: {x0: 0, v0: "1 Hz"}\n'
    (r,) = solve_text(text)
    assert r.motion.v0 == pytest.approx(TAU, rel=1e-15)
    assert r.motion.amplitude == pytest.approx(TAU / 2.0, rel=1e-15)  # A = v0/ω, ω = √(8/2) = 2
    (deg,) = solve_text(text.replace('"1 Hz"', '"360 deg/s"'))
    assert deg.motion.v0 == pytest.approx(TAU, rel=1e-15)


@pytest.mark.parametrize(
    ("option", "unit", "message"),
    [
        (
            "--stiffness-unit",
            "2 N/m",
            "Invalid value for '--stiffness-unit': give a unit alone (such as 'N/m'), not a quantity: got '2 N/m'",
        ),
        (
            "--stiffness-unit",
            "0 N/m",
            "Invalid value for '--stiffness-unit': give a unit alone (such as 'N/m'), not a quantity: got '0 N/m'",
        ),
        (
            "--frequency-unit",
            "kg",
            "Invalid value for '--frequency-unit': expected a frequency (cycles/time), got mass ('kg')",
        ),
        ("--length-unit", "", "Invalid value for '--length-unit': cannot read an empty text as a unit of length"),
    ],
)
def test_a_unit_option_with_a_magnitude_or_the_wrong_dimension_is_a_usage_error(
    option: str, unit: str, message: str
) -> None:
    done = runner.invoke(app, ["solve", FIG, option, unit], env={"COLUMNS": "200"})
    lines = done.stderr.splitlines()
    assert done.exit_code == 2 and done.stdout == ""
    assert lines[0].startswith("Usage: springnet solve") and lines[2].startswith("╭─ Error ─")
    assert " ".join(line.strip("│ ") for line in lines[3:-1]) == message


@pytest.mark.parametrize(
    ("dimension", "unit", "one_si_is"),
    [
        ("frequency", "rad/s", TAU),  # 1 Hz is 2π rad/s
        ("frequency", "rpm", 60.0),
        ("angular velocity", "Hz", 1 / TAU),
        ("angular velocity", "deg/s", 180 / math.pi),
        ("angle", "deg", 180 / math.pi),
        ("torsional stiffness", "N*m/deg", math.pi / 180),  # 1 N·m/rad is π/180 N·m/deg
        ("stiffness", "lbf/in", 0.0254 / 4.4482216152605),
        ("energy", "lbf*in", 1 / (4.4482216152605 * 0.0254)),
        ("moment of inertia", "lb*in**2", 1 / (0.45359237 * 0.0254**2)),
    ],
)
def test_each_unit_option_writes_one_si_unit_as_worked_out_by_hand(dimension: str, unit: str, one_si_is: float) -> None:
    assert OutputUnits("si", {dimension: unit}).factor(dimension) == pytest.approx(one_si_is, rel=1e-13)
