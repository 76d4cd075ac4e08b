"""Springs given as parts: coils, bars, beams (and their sections), shafts, and springs at an
angle to the motion.

Oracles: the closed forms computed here in exact fractions; for a beam loaded anywhere, an
Euler–Bernoulli finite-element solve written here (Hermite cubic elements with a node at the
load, exact for a point load, in exact fractions); a series pair by hand; the design's
roots inverted by hand.
"""

from __future__ import annotations

import json
import math
import textwrap
from fractions import Fraction
from pathlib import Path

import jsonschema
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from springnet import Failure, load, schema, solve_text
from springnet.cli import app
from springnet.design import design, sweep
from springnet.model import MultiMass

ROOT = Path(__file__).resolve().parent.parent
runner = CliRunner()
PSI = 6894.757293168361  # Pa
INCH = 0.0254  # m


def one(text: str):  # noqa: ANN201
    (outcome,) = solve_text(textwrap.dedent(text), "p.yaml")
    assert not isinstance(outcome, Failure), outcome.error
    return outcome


def spring_k(spring: str, kind: str = "") -> float:
    """The k the loader gives one spring between the mass and the ground."""
    head = "kind: torsional\ninertia: 1\n" if kind == "torsional" else "mass: 1\n"
    (system,) = load(f"{head}springs:\n  - {{between: [mass, ground], {spring}}}\n", "p.yaml")
    (s,) = system.springs
    return s.k


def message(text: str) -> str:
    (outcome,) = solve_text(text, "p.yaml")
    assert isinstance(outcome, Failure), outcome
    return str(outcome.error)


def F(x: float) -> Fraction:
    return Fraction(x)


# Coil: k = G·d⁴ / (8·D³·n).


def test_the_coil_of_the_issue() -> None:
    r = one(
        """\
        mass: 0.25
        springs:
          - {between: [ground, mass], coil: {G: 79.3 GPa, d: 2 mm, D: 16 mm, n: 6}}
        """
    )
    exact = F(79.3e9) * F(0.002) ** 4 / (8 * F(0.016) ** 3 * 6)
    assert r.reduction.keq == pytest.approx(float(exact), rel=1e-15)
    assert round(r.reduction.keq, 2) == 6453.45
    assert r.oscillation.frequency == pytest.approx(math.sqrt(float(exact) / 0.25) / (2 * math.pi), rel=1e-15)
    assert round(r.oscillation.frequency, 2) == 25.57


@settings(max_examples=100, deadline=None)
@given(
    st.floats(1e9, 3e11),
    st.floats(1e-4, 1e-2),
    st.floats(1.5, 20.0),
    st.floats(0.5, 40.0),
)
def test_coils(G: float, d: float, index: float, n: float) -> None:
    D = d * index  # the spring index D/d
    exact = F(G) * F(d) ** 4 / (8 * F(D) ** 3 * F(n))
    k = spring_k(f"coil: {{G: {G!r}, d: {d!r}, D: {D!r}, n: {n!r}}}")
    assert k == pytest.approx(float(exact), rel=1e-14)


def test_a_coil_in_us_units_and_a_whole_or_fractional_n() -> None:
    k = spring_k("coil: {G: 11.5e6 psi, d: 0.08 in, D: 0.5 in, n: '10.5'}")
    exact = F(11.5e6 * PSI) * F(0.08 * INCH) ** 4 / (8 * F(0.5 * INCH) ** 3 * F(10.5))
    assert k == pytest.approx(float(exact), rel=1e-12)


def test_far_ends_of_the_floats_are_computed_without_overflow_on_the_way() -> None:
    # G·d⁴ = 1e700 overflows, the stiffness 1e700/(8·8e300·1e200) = 1.5625e198 does not.
    k = spring_k("coil: {G: 1e300, d: 1e100, D: 2e100, n: 1e200}")
    assert k == pytest.approx(float(F(1e300) * F(1e100) ** 4 / (8 * F(2e100) ** 3 * F(1e200))), rel=1e-14)
    tiny = spring_k("bar: {E: 1e-300, A: 1e-300, length: 1e-300}")  # E·A = 1e-600 underflows
    assert tiny == pytest.approx(1e-300, rel=1e-14)


# Bar: k = E·A / L.


@settings(max_examples=50, deadline=None)
@given(st.floats(1e6, 4e11), st.floats(1e-8, 1e-2), st.floats(1e-3, 10.0))
def test_bars(E: float, A: float, L: float) -> None:
    assert spring_k(f"bar: {{E: {E!r}, A: {A!r}, length: {L!r}}}") == pytest.approx(
        float(F(E) * F(A) / F(L)), rel=1e-15
    )


def test_a_bar_with_units() -> None:
    k = spring_k("bar: {E: 70 GPa, A: 12.5 mm^2, length: 2 m}")
    assert k == pytest.approx(70e9 * 12.5e-6 / 2, rel=1e-14)


# Beams: the closed forms, and a finite-element solve written here.


def fe_beam(E: float, I: float, L: float, a: float, support: str) -> Fraction:  # noqa: E741
    """P/δ at ``a`` of an Euler–Bernoulli beam, by Hermite elements with nodes at the ends
    and at the load (exact for a point load), in exact fractions."""
    ei = F(E) * F(I)
    nodes = [F(0), F(a), F(L)] if a < L else [F(0), F(L)]
    size = 2 * len(nodes)
    K = [[Fraction(0)] * size for _ in range(size)]
    for e in range(len(nodes) - 1):
        h = nodes[e + 1] - nodes[e]
        ke = [
            [12, 6 * h, -12, 6 * h],
            [6 * h, 4 * h * h, -6 * h, 2 * h * h],
            [-12, -6 * h, 12, -6 * h],
            [6 * h, 2 * h * h, -6 * h, 4 * h * h],
        ]
        for i in range(4):
            for j in range(4):
                K[2 * e + i][2 * e + j] += ei / h**3 * ke[i][j]
    last = 2 * (len(nodes) - 1)  # w and θ at the right end: last, last + 1
    held = {
        "cantilever": {0, 1},
        "simply-supported": {0, last},
        "fixed-fixed": {0, 1, last, last + 1},
        "fixed-pinned": {0, 1, last},
    }[support]
    free = [i for i in range(size) if i not in held]
    at = 2 * nodes.index(F(a))
    A = [[K[i][j] for j in free] + [Fraction(1 if i == at else 0)] for i in free]
    for c in range(len(free)):  # Gauss–Jordan, exact
        p = next(r for r in range(c, len(free)) if A[r][c] != 0)
        A[c], A[p] = A[p], A[c]
        A[c] = [x / A[c][c] for x in A[c]]
        for r in range(len(free)):
            if r != c and A[r][c] != 0:
                A[r] = [x - A[r][c] * y for x, y in zip(A[r], A[c], strict=True)]
    return 1 / A[free.index(at)][-1]


SUPPORTS = ("cantilever", "simply-supported", "fixed-fixed", "fixed-pinned")
#: P/δ at the default place (a cantilever's tip, else mid-span), in units of EI/L³.
CLOSED = {
    "cantilever": Fraction(3),
    "simply-supported": Fraction(48),
    "fixed-fixed": Fraction(192),
    "fixed-pinned": Fraction(768, 7),
}


@pytest.mark.parametrize("support", SUPPORTS)
def test_each_support_at_its_default_place_against_its_closed_form_and_the_elements(support: str) -> None:
    E, I, L = 200e9, 5e-10, 0.35  # noqa: E741
    k = spring_k(f"beam: {{E: {E!r}, I: {I!r}, length: {L!r}, support: {support}}}")
    closed = CLOSED[support] * F(E) * F(I) / F(L) ** 3
    assert k == pytest.approx(float(closed), rel=1e-14)
    at = L if support == "cantilever" else L / 2
    assert fe_beam(E, I, L, at, support) == pytest.approx(closed, rel=1e-15)


def general(E: float, I: float, L: float, a: float, support: str) -> Fraction:  # noqa: E741
    """The issue's closed forms at any a (b = L − a), exactly."""
    ei, L_, a_ = F(E) * F(I), F(L), F(a)
    b = L_ - a_
    return {
        "cantilever": lambda: 3 * ei / a_**3,
        "simply-supported": lambda: 3 * ei * L_ / (a_**2 * b**2),
        "fixed-fixed": lambda: 3 * ei * L_**3 / (a_**3 * b**3),
        "fixed-pinned": lambda: 12 * ei * L_**3 / (a_**3 * b**2 * (3 * L_ + b)),
    }[support]()


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(SUPPORTS), st.floats(0.01, 10.0), st.floats(0.01, 0.99), st.floats(1e7, 4e11))
def test_a_beam_loaded_anywhere_against_the_elements(support: str, L: float, share: float, E: float) -> None:
    a = L * share
    I = 3e-9  # noqa: E741
    k = spring_k(f"beam: {{E: {E!r}, I: {I!r}, length: {L!r}, support: {support}, at: {a!r}}}")
    elements = fe_beam(E, I, L, a, support)
    assert general(E, I, L, a, support) == elements  # the closed form, verified
    assert k == pytest.approx(float(elements), rel=1e-12)


def test_a_cantilever_loaded_at_its_tip_by_at() -> None:
    k = spring_k("beam: {E: 2e11, I: 1e-9, length: 0.5, support: cantilever, at: 0.5}")
    assert k == pytest.approx(float(fe_beam(2e11, 1e-9, 0.5, 0.5, "cantilever")), rel=1e-15)
    assert k == pytest.approx(3 * 2e11 * 1e-9 / 0.5**3, rel=1e-15)


def test_sections() -> None:
    base = "E: 200 GPa, length: 150 mm, support: cantilever"
    ei_l3 = 3 * F(200e9) / F(0.15) ** 3
    cases = {
        "{rectangle: {b: 20 mm, h: 3 mm}}": F(0.02) * F(0.003) ** 3 / 12,
        "{circle: {d: 6 mm}}": F(math.pi) * F(0.006) ** 4 / 64,
        "{tube: {d: 6 mm, d_inner: 4 mm}}": F(math.pi) * (F(0.006) ** 4 - F(0.004) ** 4) / 64,
    }
    for section, inertia in cases.items():
        assert spring_k(f"beam: {{{base}, section: {section}}}") == pytest.approx(float(ei_l3 * inertia), rel=1e-14)
    # h along the motion: the same bar on its side is (h/b)² as stiff.
    flat = spring_k(f"beam: {{{base}, section: {{rectangle: {{b: 20 mm, h: 3 mm}}}}}}")
    edge = spring_k(f"beam: {{{base}, section: {{rectangle: {{b: 3 mm, h: 20 mm}}}}}}")
    assert edge / flat == pytest.approx((20 / 3) ** 2, rel=1e-14)
    given_i = spring_k(f"beam: {{{base}, I: 45000 mm⁴}}")  # b·h³/12 = 20·27/12 = 45 mm⁴… ×1000
    assert given_i == pytest.approx(float(ei_l3 * F(45000e-12)), rel=1e-12)


def test_a_cantilever_and_a_coil_in_series() -> None:
    r = one(
        """\
        mass: 2.0
        springs:
          - {name: arm, between: [ground, tip], beam: {E: 200 GPa, I: 800 mm^4, length: 0.4 m, support: cantilever}}
          - {name: coil, between: [tip, mass], coil: {G: 79.3 GPa, d: 3 mm, D: 24 mm, n: 8}}
        """
    )
    arm = 3 * 200e9 * 800e-12 / 0.4**3
    coil = 79.3e9 * 0.003**4 / (8 * 0.024**3 * 8)
    keq = 1 / (1 / arm + 1 / coil)
    assert r.reduction.keq == pytest.approx(keq, rel=1e-13)
    assert r.oscillation.omega == pytest.approx(math.sqrt(keq / 2.0), rel=1e-13)


def test_a_shaft_is_a_part_too() -> None:
    r = one(
        """\
        kind: torsional
        inertia: 0.01
        springs:
          - {name: s, between: [ground, mass], shaft: {G: 80 GPa, d: 10 mm, d_inner: 6 mm, length: 0.5 m}}
        """
    )
    kappa = 80e9 * math.pi * (0.01**4 - 0.006**4) / 32 / 0.5
    assert r.reduction.keq == pytest.approx(kappa, rel=1e-14)
    (part,) = r.to_dict()["parts"]
    assert part == {
        "spring": "s",
        "part": "shaft",
        "G": 80e9,
        "d": 0.01,
        "d_inner": 0.006,
        "length": 0.5,
        "k": r.reduction.keq,
    }


# The angle: k·cos²θ.


@settings(max_examples=100, deadline=None)
@given(st.floats(-1.57, 1.57), st.floats(1.0, 1e6))
def test_an_angle_in_radians(theta: float, k: float) -> None:
    assert spring_k(f"k: {k!r}, angle: {theta!r}") == pytest.approx(k * math.cos(theta) ** 2, rel=1e-14)


@pytest.mark.parametrize(
    ("angle", "factor"), [("30 deg", 0.75), ("-30 deg", 0.75), ("60°", 0.25), ("45 deg", 0.5), ("0.25 turn", None)]
)
def test_an_angle_with_a_unit(angle: str, factor: float | None) -> None:
    if factor is None:  # a quarter turn is 90°: refused
        assert "less than 90°" in message(f"mass: 1\nsprings:\n  - {{between: [mass, ground], k: 8, angle: {angle}}}\n")
        return
    assert spring_k(f"k: 1000, angle: {angle}") == pytest.approx(1000 * factor, rel=1e-14)


def test_a_part_at_an_angle() -> None:
    r = one(
        """\
        mass: 1
        springs:
          - {between: [ground, mass], bar: {E: 3 GPa, A: 1 mm^2, length: 1 m}, angle: 30 deg}
          - {between: [ground, mass], bar: {E: 3 GPa, A: 1 mm^2, length: 1 m}, angle: -30 deg}
        """
    )
    assert r.reduction.keq == pytest.approx(2 * 3000 * 0.75, rel=1e-14)
    first, second = r.to_dict()["parts"]
    assert first["k"] == pytest.approx(3000, rel=1e-15) and first["angle"] == pytest.approx(math.pi / 6, rel=1e-15)
    assert first["k_along_motion"] == pytest.approx(2250, rel=1e-14)
    assert second["angle"] == pytest.approx(-math.pi / 6, rel=1e-15)


# What the output shows.


COIL_AND_BEAM = str(ROOT / "examples" / "coil-and-beam.yaml")


def test_the_json_lists_each_part_and_its_k() -> None:
    out = runner.invoke(app, ["solve", COIL_AND_BEAM, "-f", "json", "--loads"])
    assert out.exit_code == 0, out.stderr
    (obj,) = json.loads(out.stdout)
    arm, coil, stay = obj["parts"]
    assert coil == {
        "spring": "hanger",
        "part": "coil",
        "G": 79.3e9,
        "d": 0.002,
        "D": 0.016,
        "n": 6.0,
        "k": pytest.approx(79.3e9 * 0.002**4 / (8 * 0.016**3 * 6), rel=1e-15),
    }
    assert arm["part"] == "beam" and arm["support"] == "cantilever" and arm["section"] == "rectangle"
    assert (arm["b"], arm["h"], arm["length"], arm["at"]) == (0.02, 0.003, 0.15, 0.15)
    assert arm["I"] == pytest.approx(0.02 * 0.003**3 / 12, rel=1e-15)
    assert arm["k"] == pytest.approx(3 * 200e9 * arm["I"] / 0.15**3, rel=1e-14)
    assert stay["part"] == "bar" and stay["k_along_motion"] == pytest.approx(stay["k"] * 0.75, rel=1e-14)
    # The network has each spring's k along the motion, as --loads shows it.
    along = {p["spring"]: p.get("k_along_motion", p["k"]) for p in obj["parts"]}
    assert {s["name"]: s["k"] for s in obj["springs"]} == along


def test_the_tables_say_where_each_k_came_from() -> None:
    out = runner.invoke(app, ["solve", COIL_AND_BEAM, "--loads"])
    assert out.exit_code == 0, out.stderr
    text = out.stdout
    assert (
        "  hanger = 6453.45 N/m: a coil, G·d⁴/(8·D³·n) with G = 7.93e+10 Pa, d = 0.002 m, D = 0.016 m, n = 6\n" in text
    )
    assert (
        "  arm = 8000 N/m: a cantilever beam, 3·E·I/a³ with E = 2e+11 Pa, I = 4.5e-11 m⁴ "
        "(a rectangle, b = 0.02 m, h = 0.003 m), L = 0.15 m, a = 0.15 m\n"
    ) in text
    assert "; at 30° to the motion, 2250 N/m along it\n" in text
    assert "hanger (coil)" in text and "arm (beam)" in text and "stay (bar)" in text
    mm = runner.invoke(app, ["solve", COIL_AND_BEAM, "--length-unit", "mm"]).stdout
    assert "d = 2 mm, D = 16 mm, n = 6" in mm


def test_output_units_convert_the_parts() -> None:
    out = runner.invoke(app, ["solve", COIL_AND_BEAM, "-f", "json", "--length-unit", "mm", "--units", "us"])
    (obj,) = json.loads(out.stdout)
    coil = obj["parts"][1]
    assert coil["d"] == pytest.approx(2.0, rel=1e-12) and obj["units"]["parts.d"] == "mm"  # (over us's inches)
    assert coil["k"] == pytest.approx(6453.450520833333 * INCH / 4.4482216152605, rel=1e-12)
    assert obj["units"]["parts.k"] == "lbf/in" and coil["n"] == 6.0


def test_the_formula_keeps_each_parts_symbols() -> None:
    import sympy

    out = runner.invoke(app, ["solve", COIL_AND_BEAM, "-f", "json", "--formula"])
    (obj,) = json.loads(out.stdout)
    assert obj["formula"] == "arm*hanger/(arm + hanger) + stay"
    formulas = obj["formula_parts"]
    assert formulas == {
        "hanger": "G_hanger*d_hanger**4/(8*D_hanger**3*n_hanger)",
        "arm": "3*E_arm*I_arm/L_arm**3",
        "I_arm": "b_arm*h_arm**3/12",
        "stay": "A_stay*E_stay*cos(theta_stay)**2/L_stay",
    }
    # Each formula, evaluated at the part's fields, gives the k the network has.
    for p in obj["parts"]:
        name = p["spring"]
        values = {f"{'L' if k == 'length' else k}_{name}": v for k, v in p.items() if isinstance(v, float)}
        values[f"theta_{name}"] = p.get("angle", 0.0)
        values[f"I_{name}"] = p.get("I", 0.0)
        got = float(sympy.sympify(formulas[name]).subs(values))
        assert got == pytest.approx(p.get("k_along_motion", p["k"]), rel=1e-13)
    table = runner.invoke(app, ["solve", COIL_AND_BEAM, "--formula"]).stdout
    assert (
        "  keq = arm*hanger/(arm + hanger) + stay\n  arm = 3*E_arm*I_arm/L_arm**3\n  I_arm = b_arm*h_arm**3/12\n"
        in table
    )


@pytest.mark.parametrize(
    ("beam", "formula"),
    [
        ("support: cantilever", "3*E_k1*I_k1/L_k1**3"),
        ("support: cantilever, at: 0.1", "3*E_k1*I_k1/a_k1**3"),
        ("support: simply-supported", "48*E_k1*I_k1/L_k1**3"),
        ("support: simply-supported, at: 0.1", "3*E_k1*I_k1*L_k1/(a_k1**2*(L_k1 - a_k1)**2)"),
        ("support: fixed-fixed", "192*E_k1*I_k1/L_k1**3"),
        ("support: fixed-fixed, at: 0.1", "3*E_k1*I_k1*L_k1**3/(a_k1**3*(L_k1 - a_k1)**3)"),
        ("support: fixed-pinned", "768*E_k1*I_k1/(7*L_k1**3)"),
        ("support: fixed-pinned, at: 0.1", "12*E_k1*I_k1*L_k1**3/(a_k1**3*(L_k1 - a_k1)**2*(4*L_k1 - a_k1))"),
    ],
)
def test_each_beams_formula(beam: str, formula: str) -> None:
    import sympy

    text = f"mass: 1\nsprings:\n  - {{between: [mass, ground], beam: {{E: 2e11, I: 1e-10, length: 0.3, {beam}}}}}\n"
    out = runner.invoke(app, ["solve", "-", "-f", "json", "--formula"], input=text)
    (obj,) = json.loads(out.stdout)
    assert obj["formula_parts"] == {"k1": formula}
    values = {"E_k1": 2e11, "I_k1": 1e-10, "L_k1": 0.3, "a_k1": 0.1}
    assert float(sympy.sympify(formula).subs(values)) == pytest.approx(obj["keq"], rel=1e-13)


def test_several_masses_on_parts() -> None:
    import numpy as np

    (system,) = load(
        textwrap.dedent(
            """\
            masses: {m1: 1.0, m2: 0.5}
            springs:
              - {between: [ground, m1], coil: {G: 79.3 GPa, d: 2 mm, D: 16 mm, n: 6}}
              - {between: [m1, m2], beam: {E: 200 GPa, I: 100 mm^4, length: 0.2 m, support: simply-supported}}
            """
        ),
        "p.yaml",
    )
    assert isinstance(system, MultiMass) and [p.part for p in system.parts] == ["coil", "beam"]
    k1, k2 = 79.3e9 * 0.002**4 / (8 * 0.016**3 * 6), 48 * 200e9 * 100e-12 / 0.2**3
    K = np.array([[k1 + k2, -k2], [-k2, k2]])
    M = np.diag([1.0, 0.5])
    expected = np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real))
    out = runner.invoke(app, ["solve", "-", "-f", "json"], input=system.origin.doc.doc.text)
    (obj,) = json.loads(out.stdout)
    assert [m["omega"] for m in obj["modes"]] == pytest.approx(list(expected), rel=1e-12)
    assert [p["k"] for p in obj["parts"]] == pytest.approx([k1, k2], rel=1e-14)
    table = runner.invoke(app, ["solve", "-"], input=system.origin.doc.doc.text).stdout
    assert "  k1 = 6453.45 N/m: a coil" in table and "  k2 = 120000 N/m: a simply-supported beam" in table


# Sweeps and designs vary a part's fields.

CHAIN = """\
mass: 0.25
springs:
  - {name: k1, between: [ground, mass], coil: {G: 79.3 GPa, d: 2 mm, D: 16 mm, n: 6}, angle: 20 deg}
  - {name: k2, between: [ground, mass], beam: {E: 200 GPa, section: {rectangle: {b: 20 mm, h: 1 mm}},
       length: 150 mm, support: simply-supported, at: 75 mm}}
"""


def test_designs_of_a_coils_fields_and_of_a_section() -> None:
    (system,) = load(CHAIN, "p.yaml")
    m, omega = 0.25, 2 * math.pi * 40.0
    cos2 = math.cos(math.radians(20)) ** 2
    beam = 48 * 200e9 * (0.02 * 0.001**3 / 12) / 0.15**3
    coil_needed = (m * omega**2 - beam) / cos2  # the coil's k for 40 Hz
    (d,) = design(system, "k1.coil.d", 40.0)
    assert d.value == pytest.approx((8 * 0.016**3 * 6 * coil_needed / 79.3e9) ** 0.25, rel=1e-10)
    (n,) = design(system, "k1.coil.n", 40.0)
    assert n.value == pytest.approx(79.3e9 * 0.002**4 / (8 * 0.016**3 * coil_needed), rel=1e-10)
    (k1,) = design(system, "k1", 40.0)  # the coil replaced by its k; the angle stays
    assert k1.value == pytest.approx(coil_needed, rel=1e-10)
    coil = 79.3e9 * 0.002**4 / (8 * 0.016**3 * 6) * cos2
    beam_needed = m * (2 * math.pi * 60.0) ** 2 - coil
    (h,) = design(system, "k2.beam.section.rectangle.h", 60.0)
    assert h.value == pytest.approx((beam_needed * 0.15**3 / (48 * 200e9) * 12 / 0.02) ** (1 / 3), rel=1e-10)


def test_a_beams_load_moving_across_its_span_meets_a_target_twice() -> None:
    (system,) = load(CHAIN, "p.yaml")
    coil = 79.3e9 * 0.002**4 / (8 * 0.016**3 * 6) * math.cos(math.radians(20)) ** 2
    ei, L = 200e9 * (0.02 * 0.001**3 / 12), 0.15
    target = math.sqrt((coil + 1.2 * 48 * ei / L**3) / 0.25) / (2 * math.pi)
    found = design(system, "k2.beam.at", target)
    assert len(found) == 2
    for d in found:  # 3EIL/(a²b²) = 1.2·48EI/L³ on either side of the middle
        a = d.value
        assert 3 * ei * L / (a * a * (L - a) ** 2) == pytest.approx(1.2 * 48 * ei / L**3, rel=1e-9)
    assert found[0].value + found[1].value == pytest.approx(L, rel=1e-9)


def test_a_sweep_of_an_angle() -> None:
    (system,) = load(CHAIN, "p.yaml")
    coil = 79.3e9 * 0.002**4 / (8 * 0.016**3 * 6)
    beam = 48 * 200e9 * (0.02 * 0.001**3 / 12) / 0.15**3
    angles = [0.0, 0.3, 0.6, 1.2, math.pi / 2]
    points = list(sweep(system, "k1.angle", angles))
    for theta, point in zip(angles[:-1], points, strict=False):
        assert point.result.reduction.keq == pytest.approx(coil * math.cos(theta) ** 2 + beam, rel=1e-13)
    assert points[-1].result is None and "less than 90°" in points[-1].error
    out = runner.invoke(app, ["sweep", "-", "--vary", "k1.coil.n=4:8:2"], input=CHAIN)
    assert out.exit_code == 0, out.stderr
    assert out.stdout.splitlines()[0].split() == ["name", "k1.coil.n", "keq", "(N/m)", "frequency", "(Hz)"]


def test_only_numbers_of_a_part_are_varied() -> None:
    (system,) = load(CHAIN, "p.yaml")
    with pytest.raises(Exception, match="no parameter 'k2.beam.support' to vary"):
        design(system, "k2.beam.support", 40.0)


# The schema.

VALIDATOR = jsonschema.Draft202012Validator(schema.build())


def documents(text: str) -> list:
    from springnet.yamlio import iter_documents

    return [d.data for d in iter_documents(text, "t.yaml") if d.data is not None]


def test_the_schema_takes_parts() -> None:
    for data in documents(CHAIN) + documents((ROOT / "examples" / "coil-and-beam.yaml").read_text()):
        VALIDATOR.validate(data)


@pytest.mark.parametrize(
    "spring",
    [
        "k: 5, coil: {G: 1, d: 1, D: 2, n: 1}",
        "coil: {G: 1, d: 1, D: 2}",
        "coil: {G: 1, d: 1, D: 2, n: 1}, bar: {E: 1, A: 1, length: 1}",
        "bar: {E: 1, A: 1}",
        "beam: {E: 1, I: 1, length: 1}",
        "beam: {E: 1, I: 1, length: 1, support: clamped}",
        "beam: {E: 1, I: 1, section: {circle: {d: 1}}, length: 1, support: cantilever}",
        "beam: {E: 1, section: {circle: {d: 1}, tube: {d: 1, d_inner: 0.5}}, length: 1, support: cantilever}",
        "k: 5, angle: '30'",
        "shaft: {G: 1, d: 1, length: 1}",
    ],
)
def test_the_schema_catches_mistakes_in_parts(spring: str) -> None:
    (data,) = documents(f"mass: 1\nsprings:\n  - {{between: [mass, ground], {spring}}}\n")
    assert list(VALIDATOR.iter_errors(data)), spring


@pytest.mark.parametrize("spring", ["coil: {G: 1, d: 1, D: 2, n: 1}", "k: 5, angle: 0.1"])
def test_the_schema_keeps_parts_off_rotors(spring: str) -> None:
    (data,) = documents(f"kind: torsional\ninertia: 1\nsprings:\n  - {{between: [mass, ground], {spring}}}\n")
    assert list(VALIDATOR.iter_errors(data)), spring


# Errors, each at its field.

C = "{G: 79.3 GPa, d: 2 mm, D: 16 mm, n: 6}"


@pytest.mark.parametrize(
    ("spring", "said"),
    [
        ("coil: {G: 79.3 GPa, d: 2 mm, D: 16 mm}", "springs[0].coil: missing 'n' (the number of active coils)"),
        (
            "coil: {G: 79.3 GPa, d: 2 mm, D: 16 mm, n: 6, N: 6}",
            "springs[0].coil.N: unknown key; expected one of G, d, D, n",
        ),
        (
            "coil: {G: 79.3 GPa, d: -2 mm, D: 16 mm, n: 6}",
            "springs[0].coil.d: the wire diameter must be a positive finite number, got '-2 mm'",
        ),
        (
            "coil: {G: 79.3 GPa, d: 2 mm, D: 16 mm, n: 0}",
            "springs[0].coil.n: the number of active coils must be a positive finite number, got 0",
        ),
        (
            "coil: {G: 79.3 GPa, d: 2 mm, D: 16 mm, n: '6 deg'}",
            "springs[0].coil.n: expected a number (a plain number), got angle ('6 deg')",
        ),
        (
            "coil: {G: 79.3 GPa, d: 16 mm, D: 16 mm, n: 6}",
            "springs[0].coil.d: the wire diameter must be less than the mean coil diameter D = 0.016",
        ),
        (
            "coil: {G: 79.3 N, d: 2 mm, D: 16 mm, n: 6}",
            "springs[0].coil.G: expected a pressure (force/area), got force ('79.3 N')",
        ),
        ("coil: 6453", "springs[0].coil: a coil is {G: ..., d: ..., D: ..., n: ...}, got 6453"),
        (
            "coil: {G: 1e300, d: 1e200, D: 1e201, n: 1e-10}",
            "springs[0].coil: the coil's stiffness is beyond the range of floating-point numbers (inf)",
        ),
        (
            "coil: {G: 1e-300, d: 1e-200, D: 1e-199, n: 1e10}",
            "springs[0].coil: the coil's stiffness is beyond the range of floating-point numbers (0.0)",
        ),
        (f"k: 5, coil: {C}", "springs[0].coil: give 'k' or 'coil', not both"),
        (f"k: rigid, beam: {C}", "springs[0].beam: give 'k' or 'beam', not both"),
        (f"coil: {C}, bar: {{E: 1, A: 1, length: 1}}", "springs[0].bar: give one part, not coil and bar"),
        ("{}", "springs[0]: missing 'k' (or a part: 'coil', 'bar' or 'beam')"),
        (
            "bar: {E: 200 GPa, A: 5 mm, length: 1 m}",
            "springs[0].bar.A: expected an area (length²), got length ('5 mm')",
        ),
        (
            "bar: {E: 200 GPa, length: 1 m}",
            "springs[0].bar: missing 'A' (the cross-section's area, in m² or e.g. '50 mm^2')",
        ),
        (
            "bar: {E: 0, A: 1 mm^2, length: 1 m}",
            "springs[0].bar.E: Young's modulus must be a positive finite number, got 0",
        ),
        (
            "beam: {E: 200 GPa, I: 500 mm^4, length: 150 mm}",
            "springs[0].beam: missing 'support' (how it is held: cantilever, simply-supported, fixed-fixed, "
            "fixed-pinned)",
        ),
        (
            "beam: {E: 200 GPa, I: 500 mm^4, length: 150 mm, support: cantilevered}",
            "springs[0].beam.support: unknown support 'cantilevered'; did you mean 'cantilever'?",
        ),
        (
            "beam: {E: 200 GPa, I: 500 mm^4, length: 150 mm, support: clamped}",
            "springs[0].beam.support: unknown support 'clamped'; expected one of cantilever, simply-supported, "
            "fixed-fixed, fixed-pinned",
        ),
        (
            "beam: {E: 200 GPa, I: 500 mm^4, length: 150 mm, support: cantilever, at: 151 mm}",
            "springs[0].beam.at: at must be on the beam: 0 < at ≤ length = 0.15",
        ),
        (
            "beam: {E: 200 GPa, I: 500 mm^4, length: 150 mm, support: simply-supported, at: 150 mm}",
            "springs[0].beam.at: at must be between the supports: 0 < at < length = 0.15",
        ),
        (
            "beam: {E: 200 GPa, I: 500 mm^4, length: 150 mm, support: fixed-fixed, at: 0}",
            "springs[0].beam.at: at (the load's distance from the left support) must be a positive finite number, "
            "got 0",
        ),
        (
            "beam: {E: 200 GPa, length: 150 mm, support: cantilever}",
            "springs[0].beam: missing 'I' (the second moment of area, in m⁴ or e.g. '500 mm^4') or 'section'",
        ),
        (
            "beam: {E: 200 GPa, I: 500 mm^4, section: {circle: {d: 5 mm}}, length: 150 mm, support: cantilever}",
            "springs[0].beam.section: give 'I' or 'section', not both",
        ),
        (
            "beam: {E: 200 GPa, I: 500 mm^2, length: 150 mm, support: cantilever}",
            "springs[0].beam.I: expected a second moment of area (length⁴), got area ('500 mm^2')",
        ),
        (
            "beam: {E: 200 GPa, section: {tube: {d: 5 mm, d_inner: 5 mm}}, length: 150 mm, support: cantilever}",
            "springs[0].beam.section.tube.d_inner: the inner diameter must be less than d = 0.005",
        ),
        (
            "beam: {E: 200 GPa, section: {tube: {d: 5 mm}}, length: 150 mm, support: cantilever}",
            "springs[0].beam.section.tube: missing 'd_inner' (the inner diameter, in m or e.g. '8 mm')",
        ),
        (
            "beam: {E: 200 GPa, section: {square: {b: 5 mm}}, length: 150 mm, support: cantilever}",
            "springs[0].beam.section.square: unknown key; expected one of rectangle, circle, tube",
        ),
        (
            "beam: {E: 2e11, section: {circle: {d: 5 mm}, rectangle: {b: 1, h: 1}}, length: 1, support: cantilever}",
            "springs[0].beam.section: give one section: {rectangle: {b, h}}, {circle: {d}} or {tube: {d, d_inner}}",
        ),
        (
            "beam: {E: 200 GPa, section: {rectangle: {b: 5 mm, h: 0}}, length: 150 mm, support: cantilever}",
            "springs[0].beam.section.rectangle.h: the depth must be a positive finite number, got 0",
        ),
        (
            "beam: {E: 200 GPa, section: {rectangle: {b: 1e200, h: 1e100}}, length: 150 mm, support: cantilever}",
            "springs[0].beam.section.rectangle: the rectangle's second moment of area is beyond the range of "
            "floating-point numbers (inf)",
        ),
        (
            "beam: {E: 1e300, I: 1e10, length: 1e-10, support: fixed-fixed}",
            "springs[0].beam: the beam's stiffness is beyond the range of floating-point numbers (inf)",
        ),
        (
            "k: 1000, angle: 90 deg",
            "springs[0].angle: the angle to the motion must be less than 90° (π/2 rad) either way (at 90° the "
            "spring does not resist the motion), got '90 deg'",
        ),
        (
            "k: 1000, angle: 30",
            "springs[0].angle: the angle to the motion must be less than 90° (π/2 rad) either way (at 90° the "
            "spring does not resist the motion), got 30 rad; a plain number is in radians: for degrees write "
            "'30 deg'",
        ),
        ("k: 1000, angle: 30 m", "springs[0].angle: expected an angle, got length ('30 m')"),
        ("k: 1000, angle: .nan", "springs[0].angle: the angle must be a finite number, got .nan"),
        ("k: rigid, angle: 0.1", "springs[0].angle: a rigid link stays rigid at any angle: leave out 'angle'"),
        (
            "k: 1e-320, angle: 1.57",
            "springs[0].angle: the stiffness along the motion, k·cos²θ is beyond the range of floating-point "
            "numbers (0.0)",
        ),
        (
            "shaft: {G: 1, d: 1, length: 1}",
            "springs[0].shaft: a shaft is a torsional spring: it needs 'kind: torsional'",
        ),
    ],
)
def test_exact_messages(spring: str, said: str) -> None:
    body = spring[1:-1] if spring == "{}" else spring
    text = f"mass: 1\nsprings:\n  - {{between: [mass, ground]{', ' if body else ''}{body}}}\n"
    assert message(text) == f"p.yaml:3: {said}"


@pytest.mark.parametrize(
    ("spring", "said"),
    [
        (
            f"coil: {C}",
            "springs[0].coil: a coil is a translational spring (k = G·d⁴/(8·D³·n), along its axis); wound up "
            "about its axis, a coil spring has another stiffness (E·d⁴/(64·D·n)): give that as its 'k' (N·m/rad)",
        ),
        (
            "bar: {E: 1, A: 1, length: 1}",
            "springs[0].bar: a bar is a translational spring (k = E·A/L, along its axis): a torsional spring is "
            "'k' (N·m/rad) or a round 'shaft'",
        ),
        (
            "beam: {E: 1, I: 1, length: 1, support: cantilever}",
            "springs[0].beam: a beam is a translational spring (a point load across it): a torsional spring is "
            "'k' (N·m/rad) or a round 'shaft'",
        ),
        (
            "k: 5, angle: 0.1",
            "springs[0].angle: an angle to the motion is for a translational spring (k·cos²θ): a torsional spring "
            "turns with the rotor",
        ),
        ("", "springs[0]: missing 'k' (or 'shaft')"),
    ],
)
def test_exact_messages_on_a_rotor(spring: str, said: str) -> None:
    text = f"kind: torsional\ninertia: 1\nsprings:\n  - {{between: [mass, ground]{', ' if spring else ''}{spring}}}\n"
    assert message(text) == f"p.yaml:4: {said}"


def test_a_part_in_a_list_of_systems_and_a_sweep_out_of_range_are_located() -> None:
    text = f"systems:\n  - mass: 1\n    springs:\n      - {{between: [mass, ground], coil: {C}}}\n"
    text += "  - mass: 1\n    springs:\n      - {between: [mass, ground], coil: {G: 1, d: 2, D: 1, n: 1}}\n"
    ok, bad = solve_text(text, "p.yaml")
    assert not isinstance(ok, Failure)
    assert str(bad.error) == (
        "p.yaml:7: systems[1].springs[0].coil.d: the wire diameter must be less than the mean coil diameter D = 1.0"
    )
    (system,) = load(CHAIN, "p.yaml")
    (point,) = sweep(system, "k1.coil.d", [0.02])
    assert point.error == "the wire diameter must be less than the mean coil diameter D = 0.016"


def test_the_readme_example_is_the_example_file() -> None:
    import re

    readme = (ROOT / "README.md").read_text()
    (block,) = [b for b in re.findall(r"```yaml\n(.*?)```", readme, flags=re.S) if "coil:" in b]
    (shown,) = solve_text(block, "README.md")
    (example,) = solve_text((ROOT / "examples" / "coil-and-beam.yaml").read_text(), "coil-and-beam.yaml")
    assert shown.reduction.keq == example.reduction.keq
    assert [p.to_dict() for p in shown.system.parts] == [p.to_dict() for p in example.system.parts]
