"""sweep and design on systems of several masses: the fundamental's frequency and damping,
and isolation at a running speed, against eigen- and complex solves written here."""

from __future__ import annotations

import json
import math
import textwrap

import numpy as np
import pytest
from typer.testing import CliRunner

from springnet.cli import app

runner = CliRunner()

FRAME = textwrap.dedent(
    """\
    name: frame
    masses: {a: 2000, b: "1.5 t"}
    springs:
      - {name: k1, between: [ground, a], k: 4.0e6}
      - {name: k2, between: [a, b], k: 2.0e6}
    dampers: [{name: c1, between: [ground, a], c: 8000}]
    """
)


def matrices(k1: float, k2: float = 2.0e6, ma: float = 2000.0, mb: float = 1500.0, c1: float = 8000.0):
    K = np.array([[k1 + k2, -k2], [-k2, k2]])
    return K, np.diag([ma, mb]), np.array([[c1, 0.0], [0.0, 0.0]])


def fundamental(K: np.ndarray, M: np.ndarray) -> float:
    return math.sqrt(min(np.linalg.eigvals(np.linalg.solve(M, K)).real)) / (2 * math.pi)


def design(text: str, *args: str) -> list[dict]:
    done = runner.invoke(app, ["design", "-", "-f", "json", *args], input=text)
    assert done.exit_code == 0, done.stderr
    return json.loads(done.stdout)


def test_design_finds_the_spring_for_a_fundamental_frequency() -> None:
    (row,) = design(FRAME, "--vary", "k1", "--target", "2 Hz")
    assert fundamental(*matrices(row["value"])[:2]) == pytest.approx(2.0, rel=1e-9)


def test_design_finds_a_mass_by_its_path_with_units() -> None:
    (row,) = design(FRAME, "--vary", "masses.b", "--target", "3 Hz")
    K, M, _ = matrices(4.0e6, mb=row["value"])
    assert fundamental(K, M) == pytest.approx(3.0, rel=1e-9)
    assert row["parameter"] == "masses.b"


def test_design_reaches_an_isolation_target_under_a_force() -> None:
    """T = |Σ (k_g + iωc_g)·X| / F with X = (K − ω²M + iωC)⁻¹F, F at b: 1 − T = 95% at 1500 rpm."""
    text = FRAME + "excitation: {force: {amplitude: 1 kN, at: b}}\n"
    rows = design(text, "--vary", "k1", "--target", "95% isolation at 1500 rpm")
    assert rows
    w = 1500 / 60 * 2 * math.pi
    for row in rows:
        K, M, C = matrices(row["value"])
        X = np.linalg.solve(K - w * w * M + 1j * w * C, np.array([0.0, 1.0]))
        T = abs((row["value"] + 1j * w * 8000.0) * X[0])
        assert 1 - T == pytest.approx(0.95, rel=1e-7)


def test_design_under_base_motion_isolates_the_least_isolated_mass() -> None:
    """Under motion of the supports every mass is held to the target: the largest |X|/|Y|."""
    text = FRAME + "excitation: {base: {displacement: 1 mm}}\n"
    rows = design(text, "--vary", "k1", "--target", "90% isolation at 1500 rpm")
    assert rows
    w = 1500 / 60 * 2 * math.pi
    for row in rows:
        k1 = row["value"]
        K, M, C = matrices(k1)
        X = np.linalg.solve(K - w * w * M + 1j * w * C, np.array([k1 + 1j * w * 8000.0, 0.0]))
        assert 1 - max(abs(X)) == pytest.approx(0.9, rel=1e-7)


def test_sweep_of_several_masses_gives_the_fundamental() -> None:
    done = runner.invoke(app, ["sweep", "-", "--vary", "k1=1e6:4e6:1e6", "-f", "json"], input=FRAME)
    assert done.exit_code == 0, done.stderr
    rows = json.loads(done.stdout)
    assert [r["k1"] for r in rows] == [1e6, 2e6, 3e6, 4e6]
    for r in rows:
        assert r["keq"] is None
        assert r["frequency"] == pytest.approx(fundamental(*matrices(r["k1"])[:2]), rel=1e-9)
        assert 0 < r["damping_ratio"] < 1


def test_several_masses_have_no_one_mass_to_vary() -> None:
    done = runner.invoke(app, ["design", "-", "--vary", "mass", "--target", "2 Hz"], input=FRAME)
    assert done.exit_code == 1
    assert done.stderr == (
        "<stdin>:1: frame: no parameter 'mass' to vary; did you mean 'masses.b'?; it has: masses.a, masses.b, k1, k2, c1 "
        "(or the path of any number in it, such as springs[0].k)\n"
    )
