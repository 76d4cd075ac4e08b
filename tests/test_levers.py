"""Levers (#15): a rigid bar about a support ties its nodes to one coordinate, x = d·θ.

Oracles: closed forms (k·(d/d_m)², a Lagrange derivation by hand), and a constrained solve
written here: K assembled over every node, the levers applied by a transformation T of our
own (K' = TᵀKT, M' = TᵀMT + J), then a pseudo-inverse or a dense generalized eigensolve.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction

import numpy as np
import pytest
import scipy.linalg as la
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from springnet import load, solve_text
from springnet.cli import app
from springnet.errors import FreeBodyError
from springnet.model import Lever, MultiMass, Spring, System
from springnet.pipeline import Options, solve_several, solve_system
from springnet.reduce import reduce_system


def solve1(text: str, **options: object):  # one system, solved
    (result,) = solve_text(text, "f.yaml", Options(**options))  # type: ignore[arg-type]
    assert result.ok, result.error
    return result


def error(text: str) -> str:
    (result,) = solve_text(text, "f.yaml")
    assert not result.ok
    return str(result.error)


# The oracle: coordinates, T, K' = TᵀKT.


def coordinates(springs, levers, supports, extra=()):
    """The columns of T (levers, then the other free nodes) and T's rows by node."""
    on = {n: (j, d) for j, (_, arms, _) in enumerate(levers) for n, d in arms.items()}
    nodes = [n for n in dict.fromkeys([*extra, *(x for a, b, *_ in springs for x in (a, b))]) if n not in supports]
    columns = [name for name, _, _ in levers] + [n for n in nodes if n not in on]
    row = {}
    for n in nodes + [n for n in on if n not in nodes]:
        t = np.zeros(len(columns))
        if n in on:
            j, d = on[n]
            t[j] = d
        else:
            t[columns.index(n)] = 1.0
        row[n] = t
    return columns, row


def inside(a, b, levers) -> bool:
    """Both ends on one lever: within the rigid bar, it never stretches (left out)."""
    return any(a in arms and b in arms and a != b for _, arms, _ in levers)


def stiffness(springs, levers, supports, columns, row):
    K = np.zeros((len(columns), len(columns)))
    for a, b, k, *_ in springs:
        if inside(a, b, levers):
            continue
        g = (row[a] if a not in supports else 0.0) - (row[b] if b not in supports else 0.0)
        K += k * np.outer(g, g)
    return K


def oracle_keq(springs, levers, mass, supports) -> float | None:
    """keq at ``mass``: x_mass under a unit force there, by the pseudo-inverse of K' on the
    part the mass is joined to (``None`` when that part can move freely)."""
    columns, row = coordinates(springs, levers, supports, [mass])
    K = stiffness(springs, levers, supports, columns, row)
    f = row[mass]
    start = int(np.flatnonzero(f)[0])
    part, stack = {start}, [start]
    while stack:
        i = stack.pop()
        for j in np.flatnonzero(K[i]):
            if j not in part:
                part.add(int(j))
                stack.append(int(j))
    idx = sorted(part)
    Kp = K[np.ix_(idx, idx)]
    w = np.linalg.eigvalsh(Kp)
    if w[0] <= 1e-9 * w[-1]:
        return None
    x = f[idx] @ np.linalg.solve(Kp, f[idx])
    return 1.0 / x


# The issue's checks, and closed forms.

LEVER = """
name: lever
mass: {mass}
ground: [ground, O]
springs:
  - {{name: kA, between: [A, ground], k: {kA}}}
  - {{name: kB, between: [ground, B], k: {kB}}}
levers:
  - {{name: bar, pivot: O, arms: {{A: {dA}, B: {dB}, mass: {dm}}}, inertia: {J}}}
"""


def test_the_issues_check_a_spring_at_03_m_and_the_mass_at_09_m() -> None:
    text = "mass: 2\nground: [ground, O]\nsprings: [[A, ground, 9000]]\nlevers:\n  - {name: bar, pivot: O, arms: {A: 0.3, mass: 0.9}}\n"
    r = solve1(text)
    assert r.reduction.keq == pytest.approx(9000 * (0.3 / 0.9) ** 2, rel=1e-15)
    assert Fraction(r.reduction.keq).limit_denominator(1000) == 1000
    assert r.extra["equivalent_mass"] == 2.0
    assert [(s.rule, s.springs, s.result) for s in r.reduction.steps] == [("lever", ("k1",), "L1")]
    assert r.reduction.method == "lever"
    assert r.oscillation.omega == pytest.approx(math.sqrt(1000 / 2), rel=1e-15)


@pytest.mark.parametrize(
    "kA, kB, dA, dB, dm, mass, J",
    [(9000, 4000, 0.3, -0.2, 0.9, 2, 0.5), (1e5, 3.0, -1.5, 0.01, 0.25, 0.1, 0.0), (50, 50, 2, 2.5, -1, 7, 3)],
)
def test_springs_on_both_sides_against_lagrange(
    kA: float, kB: float, dA: float, dB: float, dm: float, mass: float, J: float
) -> None:
    # By hand: T = ½(m·d_m² + J)·θ'², V = ½(kA·dA² + kB·dB²)·θ², so ω² = (kA·dA² + kB·dB²)/(m·d_m² + J);
    # at the mass x = d_m·θ: keq = (kA·dA² + kB·dB²)/d_m², m_eq = m + J/d_m².
    r = solve1(LEVER.format(kA=kA, kB=kB, dA=dA, dB=dB, dm=dm, mass=mass, J=J))
    assert r.reduction.keq == pytest.approx((kA * dA**2 + kB * dB**2) / dm**2, rel=1e-14)
    assert r.equivalent_mass == pytest.approx(mass + J / dm**2, rel=1e-15)
    assert r.oscillation.omega == pytest.approx(math.sqrt((kA * dA**2 + kB * dB**2) / (mass * dm**2 + J)), rel=1e-14)
    assert [s.rule for s in r.reduction.steps] == ["lever", "lever", "parallel"]


def test_steps_reduce_each_arms_branch_then_refer_it() -> None:
    # Two springs in series at A, two side by side at B: reduced first, then one lever step each.
    text = """
mass: 1
ground: [ground, O]
springs:
  - {name: a1, between: [A, n], k: 300}
  - {name: a2, between: [n, ground], k: 600}
  - {name: b1, between: [B, ground], k: 100}
  - {name: b2, between: [B, ground], k: 300}
levers:
  - {name: bar, pivot: O, arms: {A: 0.3, B: 0.6, mass: 0.9}}
"""
    r = solve1(text)
    rows = [(s.rule, s.springs, s.result, s.k) for s in r.reduction.steps]
    assert rows[0] == ("series", ("a1", "a2"), "S1", pytest.approx(200.0))
    assert rows[1] == ("parallel", ("b1", "b2"), "P1", 400.0)
    assert rows[2][:3] == ("lever", ("S1",), "L1") and rows[2][3] == pytest.approx(200 / 9, rel=1e-15)
    assert rows[3][:3] == ("lever", ("P1",), "L2") and rows[3][3] == pytest.approx(400 * 4 / 9, rel=1e-15)
    assert rows[4][:3] == ("parallel", ("L1", "L2"), "P2")
    assert r.reduction.keq == pytest.approx(200 / 9 + 1600 / 9, rel=1e-15)
    assert r.reduction.method == "series-parallel+lever"


def test_a_mass_hanging_from_a_lever_held_by_a_spring() -> None:
    # mass —k1— A on the lever; k2 at B holds it: at A the lever is k2·(dB/dA)², in series with k1.
    text = "mass: 3\nground: [ground, O]\nsprings:\n  - [mass, A, 1000]\n  - [B, ground, 250]\nlevers:\n  - {pivot: O, arms: {A: 0.2, B: -0.8}}\n"
    r = solve1(text)
    at_a = 250 * (0.8 / 0.2) ** 2
    assert r.reduction.keq == pytest.approx(1000 * at_a / (1000 + at_a), rel=1e-15)
    assert r.equivalent_mass == 3.0
    assert [s.rule for s in r.reduction.steps] == ["lever", "series"]


def test_a_network_the_referral_cannot_reduce_is_solved_exactly() -> None:
    # The mass joined to two arms of one lever: no arm is the only way in. x_m and θ, by hand:
    # V = ½k1(x − a·θ)² + ½k2(x − b·θ)² + ½k3(c·θ)²: keq = k1 + k2 − (k1·a + k2·b)²/(k1·a² + k2·b² + k3·c²).
    k1, k2, k3, a, b, c = 1000.0, 2000.0, 700.0, 0.5, -0.3, 1.2
    text = f"mass: 2\nground: [ground, O]\nsprings:\n  - [mass, A, {k1}]\n  - [mass, B, {k2}]\n  - [C, ground, {k3}]\nlevers:\n  - {{name: bar, pivot: O, arms: {{A: {a}, B: {b}, C: {c}}}}}\n"
    r = solve1(text)
    expected = k1 + k2 - (k1 * a + k2 * b) ** 2 / (k1 * a * a + k2 * b * b + k3 * c * c)
    assert r.reduction.keq == pytest.approx(expected, rel=1e-13)
    assert [(s.rule, s.springs) for s in r.reduction.steps] == [("lever", ("k1", "k2", "k3"))]
    assert r.reduction.method == "lever"
    nodal = solve1(text, method="nodal")
    assert nodal.reduction.keq == pytest.approx(expected, rel=1e-13) and nodal.reduction.method == "nodal+lever"
    (failed,) = solve_text(text, "f.yaml", Options(method="series-parallel"))
    assert str(failed.error) == (
        "f.yaml:1: levers: the levers ('bar') join the network in more than one place each: "
        "the rules and the levers' referral cannot reduce it"
    )


def test_a_stiff_spring_beside_a_soft_one_is_solved_exactly() -> None:
    # The mass joined to both arms, one spring 1e300 times the other: K' in floats would lose the 1s.
    # By hand (x, θ): keq = k1 + k2 − (k1 − k2)²/(k1 + k2 + k3) = (4·k1·k2 + k3·(k1 + k2))/(k1 + k2 + k3).
    k1, k2, k3 = Fraction(10**300), Fraction(1), Fraction(1)
    text = "mass: 1\nground: [ground, O]\nsprings: [[mass, A, 1e300], [mass, B, 1], [C, ground, 1]]\nlevers:\n  - {pivot: O, arms: {A: 1, B: -1, C: 1}}\n"
    expected = (4 * k1 * k2 + k3 * (k1 + k2)) / (k1 + k2 + k3)
    assert solve1(text).reduction.keq == float(expected) == 5.0


def test_a_large_ill_conditioned_network_with_a_lever_is_refused() -> None:
    # A 5×5 grid between the mass and two arms (27 coordinates: solved in floating point), its
    # springs from 1e-12 to 1e12 N/m: no float solve is right to 1e-8 here, so it says so.
    rows = []
    for i in range(5):
        for j in range(5):
            if i < 4:
                rows.append(f"  - [g{i}{j}, g{i + 1}{j}, {10.0 ** (6 * ((i + j) % 5 - 2))}]")
            if j < 4:
                rows.append(f"  - [g{i}{j}, g{i}{j + 1}, {10.0 ** (-6 * ((i * j) % 5 - 2))}]")
    text = (
        "mass: 1\nground: [ground, O]\nsprings:\n"
        + "\n".join(rows)
        + "\n  - [mass, g00, 1]\n  - [A, g44, 1]\n  - [B, g04, 1]\n  - [g40, ground, 1]\n  - [mass, A, 1]\nlevers:\n  - {pivot: O, arms: {A: 0.3, B: -0.7}}\n"
    )
    message = error(text)
    assert message.startswith(
        "f.yaml:1: springs: the network with its levers is too ill-conditioned to solve to full precision (condition number "
    )
    assert message.endswith(
        "springnet solves it exactly up to 12 coordinates, and in floating point beyond up to a condition of 1e+08)"
    )


def test_levers_in_a_chain_refer_one_into_the_other() -> None:
    text = """
mass: 2
ground: [ground, O, P]
springs:
  - [A, n, 1000]
  - [n, B, 1000]
  - [C, ground, 500]
  - [mass, ground, 10]
levers:
  - {name: one, pivot: O, arms: {mass: 1, A: 0.5}}
  - {name: two, pivot: P, arms: {B: 0.4, C: -0.8}}
"""
    r = solve1(text)
    at_b = 500 * (0.8 / 0.4) ** 2
    at_a = 1 / (1 / 1000 + 1 / 1000 + 1 / at_b)
    assert r.reduction.keq == pytest.approx(10 + at_a * 0.5**2, rel=1e-14)
    assert [s.rule for s in r.reduction.steps] == ["lever", "series", "series", "lever", "parallel"]


def test_a_spring_within_a_lever_is_left_out_with_a_note() -> None:
    text = "mass: 2\nground: [ground, O]\nsprings:\n  - [A, ground, 1000]\n  - [A, mass, 5000]\nlevers:\n  - {name: bar, pivot: O, arms: {A: 0.5, mass: 1}}\n"
    r = solve1(text)
    assert r.reduction.keq == pytest.approx(250.0)
    assert r.reduction.unused == ("k2",)
    assert (
        "spring k2 joins 'A' and 'mass', two points of lever 'bar': within a rigid bar it never stretches, "
        "and is left out" in r.to_dict()["notes"]
    )
    assert r.warnings == ("spring k2 carries no load and is left out",)


def test_a_lever_that_holds_nothing_of_the_mass_carries_no_load() -> None:
    text = "mass: 2\nground: [ground, O]\nsprings:\n  - [mass, ground, 1000]\n  - [A, ground, 300]\nlevers:\n  - {name: bar, pivot: O, arms: {A: 0.5, B: 1}}\n"
    r = solve1(text)
    assert r.reduction.keq == 1000.0 and r.reduction.unused == ("k2",)


def test_a_free_mass_on_a_lever() -> None:
    text = "mass: 2\nground: [ground, O]\nsprings: [[A, B, 5]]\nlevers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}}\n"
    assert error(text) == (
        "f.yaml:1: springs: the mass is free: its levers and springs can move with no spring stretched; "
        "there is no natural frequency"
    )
    # Two arms equally far from the pivot hold nothing: a node between them floats with the bar.
    text = "mass: 2\nground: [ground, O]\nsprings: [[mass, A, 5], [mass, B, 5]]\nlevers:\n  - {pivot: O, arms: {A: 0.3, B: 0.3}}\n"
    assert "the mass is free" in error(text)


def test_dampers_at_the_arms_are_referred_as_c_d_squared() -> None:
    text = """
mass: 2
ground: [ground, O]
springs: [[A, ground, 9000]]
dampers: [[B, ground, 40]]
levers:
  - {name: bar, pivot: O, arms: {A: 0.3, B: 0.6, mass: 0.9}, inertia: 0.3}
"""
    r = solve1(text)
    keq, meq, c = 1000.0, 2 + 0.3 / 0.81, 40 * (0.6 / 0.9) ** 2
    assert r.damping.c == pytest.approx(c, rel=1e-15)
    assert r.damping.ratio == pytest.approx(c / (2 * math.sqrt(keq * meq)), rel=1e-14)
    # A spring and a damper meeting on a massless lever are in series: not one degree of freedom.
    text = "mass: 2\nground: [ground, O]\nsprings: [[mass, A, 900], [C, ground, 500]]\ndampers: [[mass, ground, 1], [B, ground, 4]]\nlevers:\n  - {name: bar, pivot: O, arms: {A: 0.3, B: 0.6, C: 0.5}}\n"
    assert error(text) == (
        "f.yaml:4: dampers[1]: damper c2 and spring k1 meet at lever 'bar', which has no mass: "
        "a spring and a damper in series are not a single-degree-of-freedom system"
    )


def test_gravity_with_a_lever_says_what_it_weighs() -> None:
    text = "mass: 2\ngravity: 9.81\nground: [ground, O]\nsprings: [[A, ground, 9000]]\nlevers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}, inertia: 0.81}\n"
    r = solve1(text)
    assert r.extra["static_deflection"] == pytest.approx(2 * 9.81 / 1000)
    assert r.equivalent_mass == 3.0
    assert any("(its own weight alone)" in n for n in r.to_dict()["notes"])


def test_units_and_the_json_and_table() -> None:
    text = LEVER.format(kA="9 kN/m", kB="4 N/mm", dA="300 mm", dB="-20 cm", dm="0.9 m", mass="2 kg", J='"5000 kg*cm^2"')
    runner = CliRunner()
    result = runner.invoke(app, ["solve", "-", "--format", "json"], input=text)
    (obj,) = json.loads(result.stdout)
    assert obj["keq"] == pytest.approx((9000 * 0.09 + 4000 * 0.04) / 0.81, rel=1e-14)
    assert obj["equivalent_mass"] == pytest.approx(2 + 0.5 / 0.81, rel=1e-14)
    assert obj["mass"] == 2.0 and obj["method"] == "series-parallel+lever"
    table = runner.invoke(app, ["solve", "-", "--mass-unit", "g"], input=text).stdout
    assert "m eq (g)" in table and "2617.28" in table
    us = json.loads(runner.invoke(app, ["solve", "-", "-f", "json", "--mass-unit", "g"], input=text).stdout)[0]
    assert (
        us["equivalent_mass"] == pytest.approx(1000 * obj["equivalent_mass"]) and us["units"]["equivalent_mass"] == "g"
    )


def test_loads_with_a_lever_against_the_oracle_and_a_finite_difference() -> None:
    text = """
mass: 2
force: 10
ground: [ground, O]
springs:
  - {name: kA, between: [A, n], k: 3000}
  - {name: kn, between: [n, ground], k: 6000}
  - {name: kB, between: [ground, B], k: 4000}
  - {name: km, between: [mass, ground], k: 100}
levers:
  - {name: bar, pivot: O, arms: {A: 0.3, B: -0.2, mass: 0.9}, inertia: 0.5}
"""
    r = solve1(text, loads=True)
    theta = 10 / r.reduction.keq / 0.9  # the bar's rotation under 10 N at the mass
    by = {s.name: s for s in r.loads.springs}
    # kA and kn in series at A (x_A = 0.3θ): the node n moves x_A·kA/(kA + kn).
    x_a, x_b = 0.3 * theta, -0.2 * theta
    x_n = x_a * 3000 / 9000
    assert by["kA"].deflection == pytest.approx(x_n - x_a, rel=1e-12)
    assert by["kB"].deflection == pytest.approx(x_b, rel=1e-12)
    assert by["km"].force == pytest.approx(-100 * 0.9 * theta, rel=1e-12)
    assert math.fsum(s.energy for s in r.loads.springs) == pytest.approx(0.5 * 10 * 0.9 * theta, rel=1e-12)
    base = r.oscillation.frequency
    for name in ("kA", "kB", "km"):
        h = 1e-6 * by[name].k
        up = solve1(
            text.replace(f"name: {name}, between", f"name: {name}, between").replace(
                f"k: {int(by[name].k)}}}", f"k: {by[name].k + h}}}"
            )
        )
        assert r.loads.sensitivity[name] == pytest.approx((up.oscillation.frequency - base) / h, rel=1e-4)


# Errors, located.


BASE = "mass: 2\nground: [ground, O]\nsprings:\n  - [A, ground, 1000]\n  - [B, ground, 500]\n"


@pytest.mark.parametrize(
    "text, message",
    [
        (
            BASE + "levers:\n  - {pivot: P, arms: {A: 0.3, mass: 0.9}}\n",
            "f.yaml:7: levers[0].pivot: pivot 'P' is not a support: a lever turns about a fixed point; list 'P' in 'ground'",
        ),
        (
            BASE + "levers:\n  - {pivot: O, arms: {ground: 0.3, mass: 0.9}}\n",
            "f.yaml:7: levers[0].arms.ground: node 'ground' is a support: it does not move, so it cannot be on a lever",
        ),
        (
            BASE + "levers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}}\n  - {pivot: O, arms: {A: 0.2, B: 0.9}}\n",
            "f.yaml:8: levers[1].arms.A: node 'A' is already on lever 'lever1' (levers[0]): a node is on one lever",
        ),
        (
            BASE + "levers:\n  - {pivot: O, arms: {A: 0, mass: 0.9}}\n",
            "f.yaml:7: levers[0].arms.A: an arm of 0 puts node 'A' at the pivot, where it cannot move: join it to 'O'",
        ),
        (
            BASE + "levers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}, inertia: -1}\n",
            "f.yaml:7: levers[0].inertia: a lever's inertia must not be negative, got -1.0",
        ),
        (
            BASE + "levers:\n  - {pivot: O, arms: {A: 0.3, B: 0.9}, inertia: 1}\n",
            "f.yaml:7: levers[0].inertia: lever 'lever1' does not carry the mass ('mass'): with an inertia it would be "
            "a second degree of freedom; put the mass on it, or give several masses ('masses:')",
        ),
        (
            BASE + "levers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}, inerta: 1}\n",
            "f.yaml:7: levers[0].inerta: unknown key; did you mean 'inertia'?",
        ),
        (
            BASE + "levers:\n  - {name: A, pivot: O, arms: {A: 0.3, mass: 0.9}}\n",
            "f.yaml:7: levers[0].name: the lever's name 'A' is also a node's: give the lever a name of its own",
        ),
        (
            BASE + "levers:\n  - {name: bar, pivot: O, arms: {A: 0.3}}\n  - {name: bar, pivot: O, arms: {B: 0.3}}\n",
            "f.yaml:8: levers[1].name: lever name 'bar' is already used by levers[0]",
        ),
        (
            BASE + "levers:\n  - {pivot: O, arms: {A: 2 kg, mass: 0.9}}\n",
            "f.yaml:7: levers[0].arms.A: expected a length, got mass ('2 kg')",
        ),
        (
            BASE + "levers:\n  - {pivot: O}\n",
            "f.yaml:7: levers[0]: missing 'arms': a lever is {name: bar, pivot: O, arms: {A: 0.3, B: -200 mm}, inertia: 0.5 kg*m^2}",
        ),
        (
            BASE + "levers: []\n",
            "f.yaml:6: levers: give a list of levers, e.g. [{name: bar, pivot: O, arms: {A: 0.3, B: -200 mm}, inertia: 0.5 kg*m^2}], got an empty list",
        ),
        (
            BASE + "levers:\n  - {pivot: O, arms: []}\n",
            "f.yaml:7: levers[0].arms: give each node on the lever and its signed distance from the pivot, e.g. {A: 0.3, B: -200 mm}, got a list",
        ),
        (
            BASE + "levers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}}\nexcitation: {force: {amplitude: 1}}\n",
            "f.yaml:8: excitation: forced vibration is not solved with levers: the support forces are not those of one spring at the mass; solve its free vibration",
        ),
        (
            "mass: 2\nground: [ground, O]\nsprings:\n  - [A, ground, 1000]\n  - [A, n, rigid]\n  - [n, ground, 3]\nlevers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}}\n",
            "f.yaml:5: springs[1]: rigid link k2 ends at node 'A' of lever 'lever1': a lever's nodes take springs; put the arm at the node the link joins instead",
        ),
        (
            "kind: torsional\ninertia: 1\nsprings: [[mass, ground, 1]]\nlevers: [{pivot: ground, arms: {mass: 1}}]\n",
            "f.yaml:4: levers: unknown key; expected one of name, kind, inertia, inertias, ground, springs, dampers, damping, force, initial, excitation, tolerances",
        ),
        (
            "masses: {A: 1, m2: 2}\nground: [ground, O]\nsprings:\n  - [B, ground, 1]\n  - [A, m2, 1]\ndampers: [[C, ground, 1]]\nlevers:\n  - {pivot: O, arms: {A: 0.3, D: 0.2}}\n  - {pivot: O, arms: {B: 0.3, C: 0.2}}\n",
            "f.yaml:6: dampers[0]: damper c1 ends on lever 'lever2', which carries no mass: with several masses, a damper joins masses, levers that carry mass, or a support",
        ),
        (
            "masses: {A: 1, m2: 2}\nground: [ground, O]\nsprings: [[A, m2, 1], [m2, ground, 1]]\ninitial: {m2: {x0: 0.1}}\nlevers:\n  - {pivot: O, arms: {A: 0.3}}\n",
            "f.yaml:4: initial: the free motion of several masses is not sampled with levers: ask for the modes",
        ),
    ],
)
def test_exact_messages(text: str, message: str) -> None:
    assert error(text) == message


def test_a_levers_name_must_be_printable() -> None:
    text = 'mass: 2\nground: [ground, O]\nsprings: [[A, ground, 1]]\nlevers:\n  - {name: "\\e[31mbar", pivot: O, arms: {A: 0.3, mass: 0.9}}\n'
    assert error(text) == "f.yaml:5: levers[0]: a name must be printable text, got '\\x1b[31mbar'"


def test_a_mass_on_a_lever_needs_no_spring_of_its_own() -> None:
    text = "masses: {A: 1, m2: 2}\nground: [ground, O]\nsprings: [[B, m2, 100], [m2, ground, 50]]\nlevers:\n  - {pivot: O, arms: {A: 0.3, B: 0.6}}\n"
    assert solve1(text).ok
    text = text.replace("A: 0.3, ", "")
    assert error(text) == "f.yaml:1: masses.A: no spring touches node 'A': a mass must sit on the network"


def test_forced_vibration_is_refused_with_levers() -> None:
    text = "mass: 2\nground: [ground, O]\nsprings: [[A, ground, 9000]]\nlevers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}}\n"
    done = CliRunner().invoke(app, ["frf", "-", "--from", "1", "--to", "10"], input=text)
    assert done.exit_code == 1
    assert "forced vibration is not solved with levers or springs' own mass" in done.stderr


def test_an_isolation_target_is_refused_with_levers() -> None:
    text = "mass: 2\nground: [ground, O]\nsprings: [[A, ground, 9000]]\ndampers: [[A, ground, 9]]\nlevers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}}\n"
    done = CliRunner().invoke(
        app, ["design", "-", "--vary", "mass", "--target", "90% isolation at 1500 rpm"], input=text
    )
    assert done.exit_code != 0
    assert "isolation is not solved with levers or springs' own mass" in done.stderr


def test_the_formula_says_why_there_is_none() -> None:
    pytest.importorskip("sympy")
    text = "mass: 2\nground: [ground, O]\nsprings: [[A, ground, 9000]]\nlevers:\n  - {pivot: O, arms: {A: 0.3, mass: 0.9}}\n"
    r = solve1(text, formula=True)
    assert r.formula.text is None and "levers" in r.formula.note


def test_a_sweep_and_a_design_of_an_arm() -> None:
    text = LEVER.format(kA=9000, kB=4000, dA=0.3, dB=-0.2, dm=0.9, mass=2, J=0.5)
    runner = CliRunner()
    done = runner.invoke(app, ["sweep", "-", "--vary", "levers[0].arms.A=0.1:0.5:0.2", "--format", "csv"], input=text)
    rows = [line.split(",") for line in done.stdout.splitlines()[1:]]
    for row in rows:
        d = float(row[1])
        assert float(row[2]) == pytest.approx((9000 * d * d + 4000 * 0.04) / 0.81, rel=1e-13)
    done = runner.invoke(
        app, ["design", "-", "--vary", "levers[0].arms.A", "--target", "4 Hz", "-f", "json"], input=text
    )
    (found,) = json.loads(done.stdout)
    d = found["value"]
    omega = math.sqrt((9000 * d * d + 4000 * 0.04) / (2 * 0.81 + 0.5))
    assert omega / (2 * math.pi) == pytest.approx(4.0, rel=1e-10)


# Hypothesis: random networks with levers against the constrained solve written here.

NODES = ["mass", "A", "B", "C", "D", "n1", "n2", "ground"]


@st.composite
def lever_networks(draw):
    arms_pool = ["mass", "A", "B", "C", "D"]
    count = draw(st.integers(1, 2))
    chosen = draw(st.lists(st.sampled_from(arms_pool), min_size=count, max_size=5, unique=True))
    cut = draw(st.integers(1, len(chosen))) if count == 2 and len(chosen) > 1 else len(chosen)
    groups = [chosen[:cut], chosen[cut:]] if count == 2 and chosen[cut:] else [chosen]
    arm = st.floats(0.05, 2.0).flatmap(lambda x: st.sampled_from([x, -x]))
    levers = [(f"L{j}", {n: draw(arm) for n in group}, "ground") for j, group in enumerate(groups)]
    # Two distinct ends drawn as a unique list, not by a filter: hypothesis favours repeats, and
    # the filter gave up on up to one draw in ten, each a discarded network.
    pair = st.lists(st.sampled_from(NODES), min_size=2, max_size=2, unique=True).map(tuple)
    springs = [(a, b, draw(st.floats(1.0, 1e4))) for a, b in draw(st.lists(pair, min_size=1, max_size=9))]
    return springs, levers


def system_of(springs, levers, masses=None, heavy=None) -> System | MultiMass:
    springs_ = tuple(Spring(f"k{i + 1}", a, b, k) for i, (a, b, k) in enumerate(springs))
    levers_ = tuple(Lever(name, pivot, tuple(arms.items()), J) for name, arms, J, pivot in levers)
    heavy_ = tuple((f"k{i + 1}", m) for i, m in (heavy or {}).items())
    if masses is None:
        return System(name="h", mass=1.0, springs=springs_, levers=levers_, spring_masses=heavy_)
    return MultiMass(name="h", masses=tuple(masses.items()), springs=springs_, levers=levers_, spring_masses=heavy_)


@settings(max_examples=300, deadline=None)
@given(lever_networks(), st.booleans())
def test_keq_with_levers_matches_the_constrained_solve(network, exactly: bool) -> None:
    import springnet.levers

    springnet.levers.EXACT_MAX, saved = (12 if exactly else 0), springnet.levers.EXACT_MAX
    try:
        check_keq(network)
    finally:
        springnet.levers.EXACT_MAX = saved


def check_keq(network) -> None:
    springs, levers = network
    system = system_of(springs, [(name, arms, 0.0, pivot) for name, arms, pivot in levers])
    expected = oracle_keq(springs, [(n, a, 0.0) for n, a, _ in levers], "mass", {"ground"})
    for method in ("auto", "nodal"):
        if expected is None or not math.isfinite(expected) or expected > 1e12:
            with pytest.raises(FreeBodyError):
                reduce_system(system, method)
            continue
        reduction = reduce_system(system, method)
        assert reduction.keq == pytest.approx(expected, rel=1e-8)
        # The trace holds together: each step takes springs there are, and makes a name of its own.
        alive = {s.name for s in system.springs}
        for step in reduction.steps:
            assert set(step.springs) <= alive, (step, reduction.steps)
            if step.result is not None:
                assert step.result not in alive
                alive = (alive - set(step.springs)) | {step.result}
        assert reduction.spring in alive and set(reduction.unused) <= {s.name for s in system.springs}


# Several masses: the lever as one coordinate, against a dense eigensolve written here.


def oracle_modes(springs, levers, masses, supports, heavy):
    """ω of K'q = ω²M'q over T's columns, massless columns condensed statically; and the
    nodes' displacements of each mode (T·q), by scipy's eigh."""
    columns, row = coordinates(springs, levers, supports, list(masses))
    K = stiffness(springs, levers, supports, columns, row)
    M = np.zeros_like(K)
    for node, m in masses.items():
        M += m * np.outer(row[node], row[node])
    for j, (_, _, J) in enumerate(levers):
        M[j, j] += J
    for i, m_s in heavy.items():
        a, b, _ = springs[i]
        ta = row[a] if a not in supports else np.zeros(len(columns))
        tb = row[b] if b not in supports else np.zeros(len(columns))
        M += m_s / 6 * (2 * np.outer(ta, ta) + np.outer(ta, tb) + np.outer(tb, ta) + 2 * np.outer(tb, tb))
    heavy_cols = np.flatnonzero(np.diag(M) > 0)
    light = np.flatnonzero(np.diag(M) <= 0)
    Kr = K[np.ix_(heavy_cols, heavy_cols)]
    if light.size:
        Krl = K[np.ix_(heavy_cols, light)]
        Kr = Kr - Krl @ np.linalg.pinv(K[np.ix_(light, light)]) @ Krl.T
    Mr = M[np.ix_(heavy_cols, heavy_cols)]
    w, V = la.eigh((Kr + Kr.T) / 2, Mr)
    return np.sqrt(np.maximum(w, 0)), V, heavy_cols, row


@st.composite
def lever_systems(draw):
    springs, levers = draw(lever_networks())
    nodes = sorted({n for a, b, _ in springs for n in (a, b)} - {"ground"} | {n for _, arms, _ in levers for n in arms})
    masses = (
        {
            n: draw(st.floats(0.1, 10.0))
            for n in draw(st.lists(st.sampled_from(nodes), min_size=2, max_size=4, unique=True))
        }
        if len(nodes) >= 2
        else {}
    )
    J = [draw(st.sampled_from([0.0, draw(st.floats(0.01, 1.0))])) for _ in levers]
    heavy = {i: draw(st.floats(0.01, 2.0)) for i in range(len(springs)) if draw(st.booleans()) and draw(st.booleans())}
    return springs, [(n, a, j, p) for (n, a, p), j in zip(levers, J, strict=True)], masses, heavy


@settings(max_examples=200, deadline=None)
@given(lever_systems())
def test_modes_with_levers_and_heavy_springs_match_a_dense_eigensolve(case) -> None:
    springs, levers, masses, heavy = case
    assume(
        len(masses) >= 2
        and not any(inside(a, b, [(n, arms, j) for n, arms, j, _ in levers]) for a, b, _ in (springs[i] for i in heavy))
    )  # (counted as discarded, not as passed)
    system = system_of(springs, levers, masses, heavy)
    omega, V, cols, row = oracle_modes(springs, [(n, a, j) for n, a, j, _ in levers], masses, {"ground"}, heavy)
    found = solve_several(system)
    got = np.array([m.omega for m in found.modes.modes])
    top = math.sqrt(max(k for _, _, k in springs) / min([*masses.values(), *heavy.values()]))  # the scale of ω
    assert len(got) == len(omega)
    assert got == pytest.approx(omega, rel=1e-7, abs=1e-6 * top)
    # Shapes: the nodes' displacements T·q of each mode that is not repeated, up to its scale.
    shown = found.modes.nodes
    for i, mode in enumerate(found.modes.modes):
        if mode.repeated or mode.rigid or (i and abs(omega[i] - omega[i - 1]) < 1e-6 * top):
            continue
        if i + 1 < len(omega) and abs(omega[i + 1] - omega[i]) < 1e-6 * top:
            continue
        q = np.zeros(len(next(iter(row.values()))))
        q[cols] = V[:, i]
        x = np.array([row[n] @ q for n in shown])
        s = np.array(mode.shape)
        scale = s @ x / (x @ x)
        assert s == pytest.approx(scale * x, abs=1e-6 * float(np.abs(s).max()))


def test_two_masses_on_one_lever_are_one_coordinate() -> None:
    # A and B on one lever, C on a spring from B: coordinates θ and x_C, by hand.
    text = """
name: two-on-lever
masses: {A: 1.0, B: 0.5, C: 2.0}
ground: [ground, O]
springs:
  - [A, ground, 1000]
  - [B, C, 500]
  - [C, ground, 300]
levers:
  - {name: bar, pivot: O, arms: {A: 0.3, B: -0.6}, inertia: 0.1}
"""
    (r,) = solve_text(text, "f.yaml", Options())
    J = 1.0 * 0.09 + 0.5 * 0.36 + 0.1
    K = np.array([[1000 * 0.09 + 500 * 0.36, 500 * 0.6], [500 * 0.6, 800.0]])
    M = np.diag([J, 2.0])
    w, V = la.eigh(K, M)
    assert [m.omega for m in r.modes.modes] == pytest.approx(np.sqrt(w), rel=1e-12)
    assert r.modes.nodes == ("A", "B", "C")
    for mode, v in zip(r.modes.modes, V.T, strict=True):
        x = np.array([0.3 * v[0], -0.6 * v[0], v[1]])
        assert np.array(mode.shape) == pytest.approx(x / x[np.argmax(np.abs(x))], rel=1e-10)
        # Participation by its definition: b = the inertia forces when all moves 1 m with the supports.
        b = np.array([1.0 * 0.3 + 0.5 * -0.6, 2.0])
        phi = v / math.sqrt(v @ M @ v)
        assert mode.effective_mass == pytest.approx((phi @ b) ** 2, rel=1e-10)
        assert mode.effective_mass_share == pytest.approx((phi @ b) ** 2 / 3.5, rel=1e-10)
    obj = r.to_dict(matrices=True)
    assert obj["matrices"]["nodes"] == ["bar", "C"]
    assert obj["matrices"]["stiffness"] == [[270.0, 300.0], [300.0, 800.0]]
    assert obj["matrices"]["mass"] == [pytest.approx(J), 2.0]
    assert obj["mass"] == 3.5
    assert r.notes[0].startswith("levers 'bar': one coordinate each, the bar's rotation θ")


def test_a_lever_with_nothing_on_it_is_condensed() -> None:
    # m1 on a spring to A; the lever, massless, holds A by k·(dB/dA)² at B: one mode, ω² = keq/m1.
    text = "masses: {m1: 2, m2: 1}\nground: [ground, O]\nsprings:\n  - [m1, A, 1000]\n  - [B, ground, 250]\n  - [m2, ground, 40]\nlevers:\n  - {pivot: O, arms: {A: 0.2, B: -0.8}}\n"
    (r,) = solve_text(text, "f.yaml", Options())
    at_a = 250 * 16
    assert sorted(m.omega for m in r.modes.modes) == pytest.approx(
        sorted([math.sqrt(1000 * at_a / (1000 + at_a) / 2), math.sqrt(40.0)]), rel=1e-12
    )
    assert r.modes.nodes == ("m1", "m2")


def test_a_free_lever_has_a_rigid_body_mode() -> None:
    text = "masses: {A: 1, B: 2}\nground: [ground, O]\nsprings: [[B, C, 100]]\nlevers:\n  - {name: bar, pivot: O, arms: {A: 0.5, C: 1.0}}\n"
    (r,) = solve_text(text, "f.yaml", Options())
    assert r.modes.modes[0].rigid and r.modes.modes[0].omega == 0.0
    assert not r.modes.modes[1].rigid and r.modes.modes[1].omega > 0
    assert r.notes[-1].startswith("a part of the network can move with no spring to a support")


def test_the_lever_example_against_the_oracles() -> None:
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "examples" / "lever.yaml"
    crank, heavy, several = load(path.read_text(), str(path))
    r = solve_system(crank)
    springs = [(s.a, s.b, s.k) for s in crank.springs]
    levers = [(lv.name, dict(lv.arms), lv.inertia) for lv in crank.levers]
    assert r.reduction.keq == pytest.approx(oracle_keq(springs, levers, "mass", set(crank.ground)), rel=1e-14)
    assert r.reduction.keq == pytest.approx(1000 + 4000 * (0.2 / 0.9) ** 2, rel=1e-14)
    assert r.equivalent_mass == pytest.approx(2 + 0.5 / 0.81, rel=1e-15)
    assert r.damping.c == pytest.approx(4.0, rel=1e-14)
    assert solve_system(heavy).equivalent_mass == pytest.approx(2.1, rel=1e-15)
    found = solve_several(several)
    springs = [(s.a, s.b, s.k) for s in several.springs]
    levers = [(lv.name, dict(lv.arms), lv.inertia) for lv in several.levers]
    omega, *_ = oracle_modes(springs, levers, dict(several.masses), set(several.ground), {})
    assert [m.omega for m in found.modes.modes] == pytest.approx(omega, rel=1e-12)
    table = CliRunner().invoke(app, ["solve", str(path)]).stdout
    assert "m eq (kg)" in table and "2.61728" in table and "lever     kA       L1" in table


def test_a_drawing_shows_the_bars(tmp_path) -> None:
    pytest.importorskip("matplotlib")
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "examples" / "lever.yaml"
    out = tmp_path / "levers.svg"
    done = CliRunner().invoke(app, ["draw", str(path), "-o", str(out)])
    assert done.exit_code == 0, done.stderr
    assert "d=0.9 m" in out.read_text() or "d=0.9" in out.read_text()


def test_the_response_of_several_masses_with_a_lever_is_refused() -> None:
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "examples" / "lever.yaml"
    done = CliRunner().invoke(app, ["response", str(path), "--points", "3"])
    assert "the free motion of several masses is not sampled with levers or springs' own mass" in done.stderr


@pytest.mark.parametrize("damping", ["", "damping: {rayleigh: {alpha: 0.5, beta: 0.002}}\n"])
def test_dampers_on_a_lever_with_several_masses_against_the_state_space(damping: str) -> None:
    # θ (A on the bar, J) and the block: C' = TᵀCT has c·d_B² on θ; ζ and ω_d from the eigenvalues
    # of the first-order system, assembled here.
    text = (
        "masses: {A: 1.0, block: 2.0}\nground: [ground, O]\nsprings: [[A, ground, 1000], [B, block, 500], [block, ground, 300]]\n"
        "dampers: [[B, ground, 3.0], [block, ground, 1.5]]\nlevers:\n  - {name: bar, pivot: O, arms: {A: 0.3, B: -0.6}, inertia: 0.1}\n"
        + damping
    )
    (r,) = solve_text(text, "f.yaml", Options())
    assert r.ok, r.error
    K = np.array([[1000 * 0.09 + 500 * 0.36, 500 * 0.6], [500 * 0.6, 800.0]])
    M = np.diag([0.09 + 0.1, 2.0])
    C = np.diag([3.0 * 0.36, 1.5])
    if damping:
        C = C + 0.5 * M + 0.002 * K
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = sorted((x for x in np.linalg.eigvals(A) if x.imag > 0), key=abs)
    assert [m.damping_ratio for m in r.modes.modes] == pytest.approx([-x.real / abs(x) for x in lam], rel=1e-9)
    assert [m.damped_omega for m in r.modes.modes] == pytest.approx([x.imag for x in lam], rel=1e-9)
