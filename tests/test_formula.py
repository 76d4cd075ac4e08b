"""keq as a formula: the textbook's form, and the numbers substituted give keq back."""

from __future__ import annotations

import sympy
from hypothesis import given, settings
from strategies import networks
from test_reduce import bridge_keq, make, random_graphs

from springnet import Spring, System, load, solve_system
from springnet.formula import MAX_CORE_SPRINGS
from springnet.pipeline import Options

FORMULA = Options(formula=True)


def substituted(system: System) -> tuple[float, float]:
    r = solve_system(system, FORMULA)
    values = {sympy.Symbol(s.name, positive=True): s.k for s in system.springs}
    return float(r.formula.expression.xreplace(values)), r.reduction.keq


def test_textbook_formula(fig28_text: str) -> None:
    (system,) = load(fig28_text)
    r = solve_system(system, FORMULA)
    assert r.formula.text == "k1*k2/(k1 + k2) + k3 + k4 + k5"
    assert r.to_dict()["formula"] == "k1*k2/(k1 + k2) + k3 + k4 + k5"


def test_the_text_reads_back_as_the_same_expression(fig28_text: str) -> None:
    (system,) = load(fig28_text)
    formula = solve_system(system, FORMULA).formula
    assert (
        sympy.simplify(
            sympy.sympify(formula.text)
            - formula.expression.subs(
                {sympy.Symbol(n, positive=True): sympy.Symbol(n) for n in ("k1", "k2", "k3", "k4", "k5")}
            )
        )
        == 0
    )


@settings(max_examples=100, deadline=None)
@given(networks())
def test_series_parallel_formula_gives_keq(net: tuple) -> None:
    springs, supports, _ = net
    value, keq = substituted(make(springs, ground=tuple(supports)))
    assert abs(value - keq) <= 1e-10 * keq


@settings(max_examples=60, deadline=None)
@given(random_graphs())
def test_any_small_network_formula_gives_keq(springs: list) -> None:
    system = make(springs)
    r = solve_system(system, FORMULA)
    if r.formula.text is None:
        assert len(r.reduction.core) > MAX_CORE_SPRINGS
        return
    value, keq = substituted(system)
    assert abs(value - keq) <= 1e-9 * keq


def test_bridge_formula_is_the_closed_form() -> None:
    names = [("a", "b"), ("a", "c"), ("b", "c"), ("b", "d"), ("c", "d")]
    system = make([(a, b, 1.0) for a, b in names], ground=("d",), mass="a")
    expression = solve_system(system, FORMULA).formula.expression
    k = sympy.symbols("k1:6", positive=True)
    assert sympy.simplify(expression - bridge_keq(*k)) == 0


def test_a_large_core_gets_a_note() -> None:
    n = 4  # a 4x4 grid: 24 springs, none in series or parallel
    springs = [(f"{i},{j}", f"{i},{j + 1}", 1.0) for i in range(n) for j in range(n - 1)]
    springs += [(f"{i},{j}", f"{i + 1},{j}", 1.0) for i in range(n - 1) for j in range(n)]
    springs = [
        tuple(x.replace("0,0", "mass").replace(f"{n - 1},{n - 1}", "ground") for x in s[:2]) + (1.0,) for s in springs
    ]
    r = solve_system(make(springs), FORMULA)
    assert r.formula.text is None
    assert r.to_dict()["formula"] is None
    assert r.to_dict()["formula_note"] == (
        "no formula: the network's core of 22 springs is not series-parallel "
        "(springnet solves cores of at most 12 springs symbolically)"
    )


def test_names_that_are_not_identifiers_are_bracketed() -> None:
    system = System(
        name="t", mass=1.0, springs=(Spring("pad-top", "mass", "n", 2.0), Spring("pad bottom", "n", "ground", 2.0))
    )
    assert solve_system(system, FORMULA).formula.text == "[pad bottom]*[pad-top]/([pad bottom] + [pad-top])"
