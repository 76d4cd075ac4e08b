"""Hostile checks of forced vibration (excitation:, the steady state in solve, and frf)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from springnet.cli import app

runner = CliRunner()


def _solve(tmp_path, text):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    result = runner.invoke(app, ["solve", "-f", "json", str(path)])
    return result, json.loads(result.stdout)[0]


def _frf(tmp_path, text, *args):
    path = tmp_path / "s.yaml"
    path.write_text(text)
    result = runner.invoke(app, ["frf", str(path), "-f", "json", *args])
    return result


def _one(k, m, c=None, excitation=""):
    text = f"name: one\nmass: {m!r}\nsprings: [[mass, ground, {k!r}]]\n"
    if c:
        text += f"dampers: [[mass, ground, {c!r}]]\n"
    return text + excitation


def _no_nonfinite(text):
    assert "NaN" not in text and "Infinity" not in text


# --- right behaviour --------------------------------------------------------------------


@pytest.mark.parametrize("zeta, f", [(0.05, 25.0), (0.2, 2.0), (0.01, 3.15), (0.5, 0.3)])
def test_one_mass_matches_closed_form(tmp_path, zeta, f):
    k, m, F = 39226.6, 100.0, 250.0
    c = 2 * zeta * math.sqrt(k * m)
    result, d = _solve(tmp_path, _one(k, m, c, f"excitation: {{force: {{amplitude: {F}}}, frequency: {f}}}\n"))
    assert result.exit_code == 0
    r = 2 * math.pi * f / math.sqrt(k / m)
    den = math.hypot(1 - r * r, 2 * zeta * r)
    s = d["steady_state"]
    assert s["amplitude"]["mass"] == pytest.approx(F / k / den, rel=1e-9)
    assert s["transmissibility"] == pytest.approx(math.hypot(1, 2 * zeta * r) / den, rel=1e-9)
    assert s["phase"]["mass"] == pytest.approx(math.atan2(2 * zeta * r, 1 - r * r), abs=1e-9)


def test_one_mass_base_motion_transmissibility(tmp_path):
    k, m, c = 39226.6, 100.0, 198.06
    text = _one(k, m, c, "excitation: {base: {displacement: 1 mm}, frequency: 25}\n")
    _, d = _solve(tmp_path, text)
    zeta, r = c / (2 * math.sqrt(k * m)), 2 * math.pi * 25 / math.sqrt(k / m)
    T = math.hypot(1, 2 * zeta * r) / math.hypot(1 - r * r, 2 * zeta * r)
    assert d["steady_state"]["transmissibility"]["mass"] == pytest.approx(T, rel=1e-9)


TWO = """name: two
masses: {floor1: 2000, floor2: "1.5 t"}
springs:
  - [ground, floor1, 4.0e6]
  - [floor1, floor2, 2.0e6]
"""
K2 = np.array([[6e6, -2e6], [-2e6, 2e6]])
M2 = np.diag([2000.0, 1500.0])


@pytest.mark.parametrize(
    "extra, C, base",
    [
        ("dampers: [[ground, floor1, 8000], [floor1, floor2, 3000]]\n", [[11000, -3000], [-3000, 3000]], False),
        ("dampers: [[ground, floor1, 8000], [floor1, floor2, 3000]]\n", [[11000, -3000], [-3000, 3000]], True),
        ("damping: {rayleigh: {alpha: 0.5, beta: 0.001}}\n", 0.5 * M2 + 0.001 * K2, False),
    ],
)
def test_two_masses_match_numpy(tmp_path, extra, C, base):
    C = np.asarray(C, dtype=float)
    w = 2 * math.pi * 7.3
    Z = K2 - w * w * M2 + 1j * w * C
    if base:
        exc = "excitation: {base: {displacement: 1 mm}, frequency: 7.3}\n"
        rhs = np.array([4e6 + 1j * w * C.sum(axis=1)[0], 0]) * 1e-3
    else:
        exc = "excitation: {force: {amplitude: 250 N, at: floor2}, frequency: 7.3}\n"
        rhs = np.array([0, 250.0])
    X = np.linalg.solve(Z, rhs)
    result, d = _solve(tmp_path, TWO + extra + exc)
    assert result.exit_code == 0
    got = d["steady_state"]["amplitude"]
    assert [got["floor1"], got["floor2"]] == pytest.approx(np.abs(X).tolist(), rel=1e-9)


@pytest.mark.parametrize("zeta", [0.001, 0.01, 0.02, 0.05])
def test_half_power_damping_within_one_percent(tmp_path, zeta):
    k, m = 1000.0, 1.0
    result = _frf(tmp_path, _one(k, m, 2 * zeta * math.sqrt(k * m)), "--from", "0.5", "--to", "50", "--points", "200")
    assert result.exit_code == 0
    (peak,) = json.loads(result.stdout)[0]["peaks"]["mass"]
    assert peak["damping_ratio"] == pytest.approx(zeta, rel=0.01)
    assert peak["magnitude"] == pytest.approx(1 / (k * 2 * zeta * math.sqrt(1 - zeta * zeta)), rel=1e-6)


def test_undamped_running_at_resonance_is_said(tmp_path):
    text = _one(39.47841760435743, 1.0, excitation="excitation: {force: {amplitude: 1}, frequency: 1}\n")
    result, d = _solve(tmp_path, text)
    assert result.exit_code == 0
    assert d["steady_state"].get("resonance") is True
    _no_nonfinite(result.stdout)


@pytest.mark.parametrize(
    "args",
    [
        ["--points", "2"],
        ["--points", "0"],
        ["--from", "-1"],
        ["--from", "nan"],
        ["--to", "inf"],
        ["--from", "abc"],
        ["--from", "0"],
        ["--spacing", "foo"],
        ["--quantity", "velocity"],
        ["--from", "10", "--to", "1"],
    ],
)
def test_hostile_options_are_usage_errors(tmp_path, args):
    result = _frf(tmp_path, _one(1000.0, 1.0, 1.0), *args)
    assert result.exit_code == 2


def test_at_missing_node_is_an_input_error(tmp_path):
    result = _frf(tmp_path, TWO, "--at", "roof")
    assert result.exit_code == 1
    assert "roof" in result.stdout and "internal error" not in result.stdout


@pytest.mark.parametrize("spacing", ["log", "linear"])
def test_frf_csv_finite_across_extreme_band(tmp_path, spacing):
    path = tmp_path / "s.yaml"
    path.write_text(_one(1000.0, 1.0, 1.0))
    result = runner.invoke(
        app, ["frf", str(path), "--from", "1e-300", "--to", "1e300", "--points", "3", "--spacing", spacing]
    )
    assert result.exit_code == 0
    _no_nonfinite(result.stdout)


# --- bugs -------------------------------------------------------------------------------


def test_base_velocity_at_tiny_frequency(tmp_path):
    text = _one(1.0, 1.0, excitation="excitation: {base: {velocity: 1}, frequency: 1e-200}\n")
    result, d = _solve(tmp_path, text)
    assert "internal error" not in result.stdout
    assert "steady_state" in d


def test_damped_far_above_resonance_is_not_called_resonance(tmp_path):
    text = _one(1.0, 1.0, 0.1, "excitation: {force: {amplitude: 1}, frequency: 1e300}\n")
    path = tmp_path / "f.yaml"
    path.write_text(text)
    result = CliRunner().invoke(app, ["solve", str(path), "-f", "json"])
    # ω²m is past the floats there: said so, for this system, and never called a resonance.
    assert result.exit_code == 1 and "beyond the range of floating-point numbers" in result.stderr
    assert "resonance" not in result.stdout + result.stderr


def test_overflow_off_resonance_is_not_called_resonance(tmp_path):
    text = _one(1e-300, 1.0, excitation="excitation: {force: {amplitude: 1e300}, frequency: 1e-100}\n")
    result, d = _solve(tmp_path, text)
    assert not d.get("steady_state", {}).get("resonance")


def test_undamped_frf_peak_says_resonance(tmp_path):
    result = _frf(tmp_path, _one(39.47841760435743, 1.0), "--from", "0.1", "--to", "10", "--points", "50")
    d = json.loads(result.stdout)[0]
    assert d.get("resonances_skipped")
    for peak in d["peaks"]["mass"]:
        assert peak["damping_ratio"] in (None, 0.0)


def test_damped_high_band_not_all_skipped(tmp_path):
    result = _frf(tmp_path, _one(1000.0, 1.0, 1.0), "--from", "1e299", "--to", "1e300", "--points", "5")
    # A damped mass has no resonance there: what floats cannot hold is said, not skipped as one.
    assert "resonance" not in result.stdout
    assert result.exit_code == 1 and "beyond the range of floating-point numbers" in result.stderr


def test_crowded_modes_give_the_curve_s_own_peaks(tmp_path):
    """A 30-mass chain, 30 modes in 0.01–12 Hz, --points 10, at the free end: the curve
    itself has 16 local maxima, not 30 — above 7 Hz the modes (ζ up to 3%) lie closer
    than their half-power widths and merge. Each of the curve's maxima, as a dense sampling
    finds them (tests/frf_oracle.py), is a peak, and no other."""
    from frf_oracle import dense_maxima, unmatched

    n = 30
    text = "name: chain\nmasses: {" + ", ".join(f"m{i}: 1" for i in range(n)) + "}\nsprings:\n"
    text += "  - [ground, m0, 1000]\n" + "".join(f"  - [m{i - 1}, m{i}, 1000]\n" for i in range(1, n))
    text += "dampers:\n  - [ground, m0, 1]\n" + "".join(f"  - [m{i - 1}, m{i}, 1]\n" for i in range(1, n))
    result = _frf(tmp_path, text, "--from", "0.01", "--to", "12", "--points", "10", "--at", f"m{n - 1}")
    assert result.exit_code == 0
    found = [p["frequency"] for p in json.loads(result.stdout)[0]["peaks"][f"m{n - 1}"]]
    K = 2000 * np.eye(n) - 1000 * np.eye(n, k=1) - 1000 * np.eye(n, k=-1)
    K[-1, -1] = 1000  # the free end
    maxima = dense_maxima(K, np.ones(n), K / 1000, 0.01, 12, n - 1)  # pushed at m0, the first mass
    assert len(maxima) == 16 and all(m.above_rounding for m in maxima)
    assert unmatched(found, maxima) == ([], [])
    assert len(found) == 16
