"""A spring's own mass (#15): Rayleigh's method for one mass, the consistent mass for several.

Oracles: closed forms of the static shape (m_s/3, springs in series, a spring on a lever's
arm), the exact frequency of a uniform bar with an end mass solved by mpmath, the continuous
bar's modes for a chain of elements, a dense eigensolve written here, and finite
differences for the sensitivities.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction

import mpmath
import numpy as np
import pytest
import scipy.linalg as la
from typer.testing import CliRunner

from springnet import solve_text
from springnet.cli import app
from springnet.model import MultiMass, Spring
from springnet.pipeline import Options, solve_several


def solve1(text: str, **options: object):
    (result,) = solve_text(text, "f.yaml", Options(**options))  # type: ignore[arg-type]
    assert result.ok, result.error
    return result


def error(text: str) -> str:
    (result,) = solve_text(text, "f.yaml")
    assert not result.ok
    return str(result.error)


def test_a_spring_from_the_mass_to_a_support_adds_a_third_of_its_mass() -> None:
    r = solve1("mass: 2\nsprings:\n  - {between: [mass, ground], k: 1000, mass: 0.3}\n")
    assert r.extra["added_mass"] == pytest.approx(0.1, rel=1e-15)
    assert r.extra["spring_mass"] == 0.3
    assert r.equivalent_mass == pytest.approx(2.1, rel=1e-15)
    assert r.oscillation.omega == pytest.approx(math.sqrt(1000 / 2.1), rel=1e-15)
    assert r.reduction.keq == 1000.0  # the stiffness is the spring's, as before


def test_heavy_springs_in_series_by_the_static_shape() -> None:
    # ground —k1— n —k2— mass: under a force at the mass, n moves u = k2/(k1 + k2) of the mass.
    k1, k2, m1, m2 = 300.0, 600.0, 0.5, 0.25
    text = f"mass: 1\nsprings:\n  - {{between: [ground, n], k: {k1}, mass: {m1}}}\n  - {{between: [n, mass], k: {k2}, mass: {m2}}}\n"
    r = solve1(text)
    u = k2 / (k1 + k2)
    added = m1 / 3 * u * u + m2 / 3 * (u * u + u + 1)
    assert r.extra["added_mass"] == pytest.approx(added, rel=1e-14)
    assert r.oscillation.omega == pytest.approx(math.sqrt(k1 * k2 / (k1 + k2) / (1 + added)), rel=1e-14)
    assert "exact_omega" not in r.extra  # no closed form for two heavy springs


def test_a_heavy_spring_hanging_from_the_mass_moves_whole() -> None:
    r = solve1("mass: 1\nsprings:\n  - [mass, ground, 100]\n  - {between: [mass, tip], k: 50, mass: 0.2}\n")
    assert r.extra["added_mass"] == pytest.approx(0.2, rel=1e-15)
    assert r.reduction.unused == ("k2",)


def test_a_heavy_spring_on_a_levers_arm() -> None:
    # At arm A (0.3 m) with the mass at 0.9 m, the spring's end moves a third of the mass: m_s/3·(1/3)².
    text = "mass: 2\nground: [ground, O]\nsprings:\n  - {between: [A, ground], k: 9000, mass: 0.9}\nlevers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}, inertia: 0.081}\n"
    r = solve1(text)
    assert r.extra["added_mass"] == pytest.approx(0.9 / 3 / 9, rel=1e-14)
    assert r.equivalent_mass == pytest.approx(2 + 0.1 + 0.1 / 3, rel=1e-14)  # J/d_m² = 0.081/0.81
    assert r.oscillation.omega == pytest.approx(math.sqrt(1000 / (2 + 0.4 / 3)), rel=1e-14)


def exact_beta(r: float, p: float = 0.0) -> mpmath.mpf:
    """The lowest root of β·cot β = r·β² − p (β·tan β = 1/r when p = 0), by mpmath at 40 digits."""
    with mpmath.workdps(40):
        guess = mpmath.sqrt((1 + p) / (r + mpmath.mpf(1) / 3))
        return mpmath.findroot(lambda b: b * mpmath.cos(b) - (r * b * b - p) * mpmath.sin(b), guess)


@pytest.mark.parametrize("mass, m_s, k", [(2.0, 0.3, 1000.0), (1.0, 1.0, 1.0), (0.01, 5.0, 3e4), (1e3, 1e-3, 7.0)])
def test_the_exact_frequency_of_a_spring_with_an_end_mass(mass: float, m_s: float, k: float) -> None:
    r = solve1(f"mass: {mass}\nsprings:\n  - {{between: [mass, ground], k: {k}, mass: {m_s}}}\n")
    beta = exact_beta(mass / m_s)
    assert float(beta * mpmath.tan(beta)) == pytest.approx(m_s / mass, rel=1e-30 + 1e-14)
    omega = float(beta * mpmath.sqrt(mpmath.mpf(k) / m_s))
    assert r.extra["exact_omega"] == pytest.approx(omega, rel=1e-13)
    assert r.extra["exact_frequency"] == pytest.approx(omega / (2 * math.pi), rel=1e-13)
    assert r.oscillation.omega >= omega * (1 - 1e-15)  # Rayleigh's quotient is an upper bound
    (note,) = [n for n in r.to_dict()["notes"] if n.startswith("exact")]
    assert note.startswith("exact, the spring as a uniform bar (the wave equation): β·tan β = m_s/m gives β = ")


def test_the_exact_frequency_with_light_springs_beside_the_heavy_one() -> None:
    r = solve1(
        "mass: 2\nsprings:\n  - {between: [mass, ground], k: 1000, mass: 0.6}\n  - [mass, ground, 400]\n  - [mass, n, 500]\n  - [n, ground, 500]\n"
    )
    p = (400 + 250) / 1000
    beta = exact_beta(2 / 0.6, p)
    assert r.extra["exact_omega"] == pytest.approx(float(beta * mpmath.sqrt(1000 / mpmath.mpf(0.6))), rel=1e-13)
    assert any("β·cot β = (m/m_s)·β² − k_p/k" in n for n in r.to_dict()["notes"])


def test_rayleigh_approaches_the_exact_frequency_as_the_spring_gets_light() -> None:
    errors = []
    for mu in (0.3, 0.1, 0.03, 0.01, 0.003):
        r = solve1(f"mass: 1\nsprings:\n  - {{between: [mass, ground], k: 1, mass: {mu}}}\n")
        exact = float(exact_beta(1 / mu) / mpmath.sqrt(mu))
        errors.append(r.oscillation.omega / exact - 1)
    assert all(e > 0 for e in errors)
    # The error falls as (m_s/m)²: 100 times for a spring 10 times lighter.
    for bigger, smaller in zip(errors, errors[2:], strict=False):
        assert 80 < bigger / smaller < 120


def chain(n: int, m_tip: float, k: float, m_s: float) -> MultiMass:
    """A uniform bar (stiffness k, mass m_s) from the ground to a tip mass, in n elements."""
    nodes = ["ground", *(f"n{i}" for i in range(1, n)), "tip"]
    springs = tuple(Spring(f"e{i}", nodes[i], nodes[i + 1], n * k) for i in range(n))
    return MultiMass(
        name="bar", masses=(("tip", m_tip),), springs=springs, spring_masses=tuple((s.name, m_s / n) for s in springs)
    )


def test_a_consistent_mass_chain_converges_to_the_continuous_bar() -> None:
    # A bar with an end mass: ω_j = β_j·√(k/m_s), β_j the roots of β·tan β = m_s/m in ((j−1)π, (j−½)π).
    m_tip, k, m_s = 1.0, 1000.0, 2.0
    with mpmath.workdps(30):
        betas = [
            mpmath.findroot(lambda b: b * mpmath.tan(b) - m_s / m_tip, ((j - 1) * mpmath.pi + 0.1 if j > 1 else 0.5))
            for j in (1, 2, 3)
        ]
    exact = np.array([float(b) * math.sqrt(k / m_s) for b in betas])
    previous = None
    for n in (4, 8, 16, 32):
        found = solve_several(chain(n, m_tip, k, m_s))
        got = np.array([m.omega for m in found.modes.modes[:3]])
        error = got / exact - 1
        assert np.all(error > 0)  # the consistent mass gives upper bounds
        if previous is not None:
            assert np.all(error < previous / 3.5)  # and converges as 1/n²
        previous = error
    assert previous[0] < 3e-5
    assert found.modes.nodes[0] == "tip" and len(found.modes.nodes) == 32


def test_a_chain_against_a_dense_eigensolve() -> None:
    # Two masses on heavy springs, K and M assembled here (consistent: m_s/6·[[2, 1], [1, 2]]).
    text = """
masses: {m1: 1.0, m2: 0.5}
springs:
  - {between: [ground, m1], k: 1000, mass: 0.5}
  - {between: [m1, n], k: 2000, mass: 0.2}
  - [n, m2, 2000]
  - [m2, ground, 150]
"""
    (r,) = solve_text(text, "f.yaml", Options())
    order = ["m1", "m2", "n"]
    K = np.array([[3000.0, 0, -2000], [0, 2150, -2000], [-2000, -2000, 4000]])
    M = np.diag([1.0, 0.5, 0.0])
    for (a, b), m_s in (((None, "m1"), 0.5), (("m1", "n"), 0.2)):
        idx = [order.index(x) if x else None for x in (a, b)]
        for i, wi in zip(idx, (2, 2), strict=True):
            if i is not None:
                M[i, i] += m_s / 6 * wi
        if None not in idx:
            M[idx[0], idx[1]] += m_s / 6
            M[idx[1], idx[0]] += m_s / 6
    w, V = la.eigh(K, M)
    assert [m.omega for m in r.modes.modes] == pytest.approx(np.sqrt(w), rel=1e-12)
    assert np.allclose(r.to_dict(matrices=True)["matrices"]["mass"], M, rtol=1e-15, atol=0)
    b = np.array([1.0 + 0.5 / 2 + 0.2 / 2, 0.5, 0.2 / 2])  # each coordinate's inertia under a unit translation
    for mode, v in zip(r.modes.modes, V.T, strict=True):
        phi = v / math.sqrt(v @ M @ v)
        assert mode.effective_mass == pytest.approx((phi @ b) ** 2, rel=1e-9)
        shown = np.array([phi[order.index(n)] for n in r.modes.nodes])
        assert np.array(mode.shape) == pytest.approx(shown / shown[np.argmax(np.abs(shown))], rel=1e-9)
    assert r.to_dict()["method"] == "series-parallel + consistent mass"


def test_the_sensitivity_counts_how_the_equivalent_mass_moves() -> None:
    text = """
mass: 1.5
springs:
  - {{name: a, between: [ground, n], k: {a}, mass: 0.4}}
  - {{name: b, between: [n, mass], k: {b}, mass: 0.3}}
  - {{name: c, between: [mass, ground], k: {c}}}
  - {{name: d, between: [n, ground], k: {d}, mass: 0.1}}
"""
    values = {"a": 300.0, "b": 600.0, "c": 80.0, "d": 150.0}
    r = solve1(text.format(**values), sensitivity=True)
    for name, k in values.items():
        h = 1e-5 * k
        up = solve1(text.format(**{**values, name: k + h})).oscillation.frequency
        down = solve1(text.format(**{**values, name: k - h})).oscillation.frequency
        assert r.loads.sensitivity[name] == pytest.approx((up - down) / (2 * h), rel=1e-6)
    loads = solve1(text.format(**values), loads=True).loads
    assert math.fsum(s.energy for s in loads.springs) == pytest.approx(
        0.5 * loads.force * loads.displacement, rel=1e-12
    )


def test_units_in_and_out() -> None:
    text = "mass: 2 kg\nsprings:\n  - {between: [mass, ground], k: 1 kN/m, mass: 300 g}\n"
    runner = CliRunner()
    (obj,) = json.loads(runner.invoke(app, ["solve", "-", "-f", "json"], input=text).stdout)
    assert obj["added_mass"] == pytest.approx(0.1) and obj["equivalent_mass"] == pytest.approx(2.1)
    (obj,) = json.loads(
        runner.invoke(
            app, ["solve", "-", "-f", "json", "--mass-unit", "g", "--frequency-unit", "rpm"], input=text
        ).stdout
    )
    assert obj["added_mass"] == pytest.approx(100.0) and obj["spring_mass"] == pytest.approx(300.0)
    assert obj["units"]["equivalent_mass"] == "g" and obj["units"]["exact_frequency"] == "rpm"
    table = runner.invoke(app, ["solve", "-"], input=text).stdout
    assert "m eq (kg)" in table and "2.1" in table and "Rayleigh" in table


def test_a_sweep_of_a_springs_mass_from_zero_keeps_the_spring() -> None:
    text = "mass: 2\nsprings:\n  - {name: s, between: [mass, ground], k: 1000, mass: 0.3}\n"
    done = CliRunner().invoke(app, ["sweep", "-", "--vary", "s.mass=0:0.6:0.3", "-f", "csv"], input=text)
    rows = [line.split(",") for line in done.stdout.splitlines()[1:]]
    assert [float(row[3]) for row in rows] == pytest.approx(
        [math.sqrt(1000 / (2 + m / 3)) / (2 * math.pi) for m in (0, 0.3, 0.6)], rel=1e-14
    )


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "mass: 2\nsprings:\n  - {between: [mass, ground], k: 1, mass: -1}\n",
            "f.yaml:3: springs[0].mass: a spring's mass must not be negative, got -1.0",
        ),
        (
            "mass: 2\nsprings:\n  - {between: [mass, ground], k: rigid, mass: 1}\n",
            "f.yaml:3: springs[0].mass: a rigid link has no stiffness to spread a mass over: put the mass on a node",
        ),
        (
            "mass: 2\nsprings:\n  - {between: [mass, ground], k: 1, mass: 2 m}\n",
            "f.yaml:3: springs[0].mass: expected a mass, got length ('2 m')",
        ),
        (
            "mass: 2\nsprings:\n  - {between: [mass, ground], k: 1, mass: heavy}\n",
            "f.yaml:3: springs[0].mass: a spring's mass must be a finite number, got 'heavy'",
        ),
        (
            "kind: torsional\ninertia: 2\nsprings:\n  - {between: [mass, ground], k: 1, mass: 1}\n",
            "f.yaml:4: springs[0].mass: a torsional spring's own inertia is not modelled: add its share to the rotors' inertias (a third of a shaft's J to a rotor at its free end)",
        ),
        (
            "mass: 2\nsprings: [[mass, ground, 1]]\ndampers:\n  - {between: [mass, ground], c: 1, mass: 1}\n",
            "f.yaml:4: dampers[0].mass: unknown key; expected one of name, between, c",
        ),
        (
            "mass: 2\nsprings:\n  - {between: [mass, ground], k: 1, mass: 1}\nexcitation: {force: {amplitude: 1}}\n",
            "f.yaml:4: excitation: forced vibration is not solved with springs' own mass: the support forces are not those of one spring at the mass; solve its free vibration",
        ),
        (
            "masses: {m1: 1, m2: 2}\nsprings:\n  - {between: [m1, ground], k: 1, mass: 1}\n  - [m1, m2, 1]\ninitial: {m1: {x0: 1}}\n",
            "f.yaml:5: initial: the free motion of several masses is not sampled with springs' own mass: ask for the modes",
        ),
        (
            "masses: {m1: 1, m2: 2}\nsprings:\n  - {between: [m1, n], k: 1, mass: 1}\n  - [n, x, rigid]\n  - [x, m2, 1]\n  - [m1, ground, 1]\n",
            "f.yaml:4: springs[1]: rigid link k2 ends at node 'n', the end of a spring with its own mass: with several masses, give the link a stiffness or join the spring to the other node",
        ),
    ],
)
def test_exact_messages(text: str, message: str) -> None:
    assert error(text) == message


def test_a_mass_of_zero_is_no_mass() -> None:
    r = solve1("mass: 2\nsprings:\n  - {between: [mass, ground], k: 1000, mass: 0}\n")
    assert r.system.spring_masses == () and "equivalent_mass" not in r.extra


def test_a_long_chain_of_stiff_and_soft_heavy_springs_by_its_closed_form() -> None:
    # 20 heavy springs in series, 1e9 and 10 N/m by turns (beyond the exact solve's size: nodal
    # analysis gives the shape): node i moves the compliance up to it over the whole, exactly.
    ks = [10.0 if i % 2 == 0 else 1e9 for i in range(20)]
    nodes = ["ground", *(f"n{i}" for i in range(1, 20)), "mass"]
    rows = "\n".join(f"  - {{between: [{nodes[i]}, {nodes[i + 1]}], k: {k}, mass: 0.05}}" for i, k in enumerate(ks))
    r = solve1("mass: 1\nsprings:\n" + rows + "\n")
    total = sum(Fraction(1) / Fraction(k) for k in ks)
    u = [sum((Fraction(1) / Fraction(k) for k in ks[:i]), Fraction(0)) / total for i in range(21)]
    added = sum(Fraction(0.05) / 3 * (u[i] ** 2 + u[i] * u[i + 1] + u[i + 1] ** 2) for i in range(20))
    assert r.extra["added_mass"] == pytest.approx(float(added), rel=1e-14)
    assert r.reduction.keq == pytest.approx(float(1 / total), rel=1e-15)
