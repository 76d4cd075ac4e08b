"""Precision near the ends of the float range: every keq that is a float, found to full
precision by the rules and by nodal analysis alike; every figure that is not a float,
refused with a true message, that system alone, never a traceback.

The oracles are exact: rational arithmetic (``fractions.Fraction``) on the very floats
the input holds, by the closed forms of series and parallel springs, or by a grounded
Laplacian solved here by Gaussian elimination over the rationals. Never springnet's own
output.
"""

from __future__ import annotations

import json
import math
import sys
import warnings
from collections.abc import Iterable
from fractions import Fraction

import pytest
from conftest import grounded
from hypothesis import example, given, settings
from hypothesis import strategies as st
from strategies import embed
from typer.testing import CliRunner

from springnet import Failure, Result, UnsolvableError, nodal, parallel, series, solve_text
from springnet.cli import app
from springnet.pipeline import Options

MAX = sys.float_info.max  # 1.8e308
NORMAL = sys.float_info.min  # 2.2e-308
TINY = math.ulp(0.0)  # 4.9e-324
AUTO, NODAL = Options(), Options(method="nodal")
AUTO_LOADS, NODAL_LOADS = Options(loads=True), Options(method="nodal", loads=True)

Springs = list[tuple[str, str, float]]


# --- the oracles ---------------------------------------------------------------------------


class Exact:
    """The network's exact static response (Fractions): the inverse G of the grounded
    Laplacian of the part joined to the mass, by Gauss–Jordan elimination over the
    rationals; x = G·e_mass are the displacements under a unit force at the mass."""

    def __init__(self, springs: Springs, mass: str = "mass", supports: Iterable[str] = ("ground",)) -> None:
        fixed = set(supports)
        self.springs, reach = grounded([(a, b, Fraction(k)) for a, b, k in springs], mass, fixed)
        free = [mass, *sorted(n for n in reach if n not in ("⏚", mass))]
        self.index = {n: i for i, n in enumerate(free)}
        size = len(free)
        rows = [[Fraction(0)] * size + [Fraction(int(i == j)) for j in range(size)] for i in range(size)]
        for a, b, k in self.springs:
            if a == b or a not in reach:
                continue
            for p, q in ((a, b), (b, a)):
                if p in self.index:
                    rows[self.index[p]][self.index[p]] += k
                    if q in self.index:
                        rows[self.index[p]][self.index[q]] -= k
        for i in range(size):  # symmetric positive definite: no pivoting needed
            pivot = rows[i][i]
            rows[i] = [v / pivot for v in rows[i]]
            for j in range(size):
                if j != i and rows[j][i]:
                    f = rows[j][i]
                    rows[j] = [v - f * w for v, w in zip(rows[j], rows[i], strict=True)]
        self.inverse = [row[size:] for row in rows]
        self.x = {n: self.g(n, mass) for n in free}
        self.x.update({s: Fraction(0) for s in fixed})

    def g(self, p: str, q: str) -> Fraction:
        i, j = self.index.get(p), self.index.get(q)
        return Fraction(0) if i is None or j is None else self.inverse[i][j]

    def stretch(self, e: int) -> Fraction:
        a, b, _ = self.springs[e]
        return self.x.get(b, Fraction(0)) - self.x.get(a, Fraction(0))

    def condition(self, e: int) -> Fraction:
        """Σ_j k_j·|∂f_e/∂k_j|: how far spring e's force (per newton) moves when every
        stiffness moves by one part (∂x/∂k_j = −δ_j·G·b_j, b_j spring j's incidence)."""
        if "_stretches" not in self.__dict__:
            self._stretches = [self.stretch(j) for j in range(len(self.springs))]
        stretches = self._stretches
        a, b, k = self.springs[e]
        total = Fraction(0)
        for j, (c, d, kj) in enumerate(self.springs):
            if not stretches[j] and j != e:
                continue
            cross = self.g(b, d) - self.g(b, c) - self.g(a, d) + self.g(a, c)
            total += kj * abs((stretches[e] if j == e else 0) - k * stretches[j] * cross)
        return total


def exact_displacements(springs: Springs, mass: str = "mass", supports: Iterable[str] = ("ground",)) -> dict:
    """Every node's displacement under a unit force at ``mass``, exactly; 0 at the supports."""
    return Exact(springs, mass, supports).x


def exact_keq(springs: Springs, supports: Iterable[str] = ("ground",)) -> Fraction:
    return 1 / exact_displacements(springs, supports=supports)["mass"]


def as_float(q: Fraction) -> float | None:
    """The float nearest ``q``, or None if it is not a positive float (beyond, or 0)."""
    try:
        value = float(q)
    except OverflowError:
        return None
    return value if 0.0 < value < math.inf else None


def close(got: float, exact: Fraction, rel: float = 1e-14) -> bool:
    """``got`` within ``rel`` of ``exact``, or within two ulps where ``exact`` is subnormal."""
    error = abs(Fraction(got) - exact)
    return error <= Fraction(rel) * abs(exact) or (abs(exact) < NORMAL and error <= 2 * Fraction(TINY))


# --- inputs ----------------------------------------------------------------------------------


def text(springs: Springs, *, name: str = "t", force: float | None = None, mass: float = 1.0, kind: str = "") -> str:
    lines = [f"name: {name}", *([f"kind: {kind}", f"inertia: {mass!r}"] if kind else [f"mass: {mass!r}"])]
    if force is not None:
        lines.append(f"force: {force!r}")
    lines += ["springs:", *(f"  - [{a}, {b}, {k!r}]" for a, b, k in springs)]
    return "\n".join(lines) + "\n"


def outcome(springs: Springs, options: Options, **fields: object) -> Result | Failure:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no NumPy warning reaches a user's terminal either
        (out,) = solve_text(text(springs, **fields), "x.yaml", options)  # type: ignore[arg-type]
    if isinstance(out, Result):  # the input is the float we mean: the oracle sees the same
        assert [s.k for s in out.system.springs] == [k for *_, k in springs]
    return out


def bridge(k: float) -> Springs:
    """The Wheatstone bridge: mass–a, mass–b, a–b, a–ground, b–ground (not series-parallel)."""
    return [("mass", "a", k), ("mass", "b", k), ("a", "b", k), ("a", "ground", k), ("b", "ground", k)]


def grid(side: int, k: Iterable[float]) -> Springs:
    """A side × side grid, mass at one corner, ground at the opposite one."""
    ks = iter(k)

    def node(i: int, j: int) -> str:
        return "mass" if (i, j) == (0, 0) else "ground" if (i, j) == (side - 1, side - 1) else f"n{i}_{j}"

    return [
        (node(i, j), node(i + di, j + dj), next(ks))
        for i in range(side)
        for j in range(side)
        for di, dj in ((0, 1), (1, 0))
        if i + di < side and j + dj < side
    ]


# --- the rules themselves ----------------------------------------------------------------------

positive = st.floats(min_value=TINY, max_value=MAX, allow_nan=False, allow_infinity=False)  # subnormals too


@settings(max_examples=300, deadline=None)
@given(positive, positive)
def test_series_is_right_to_two_ulps_anywhere_in_the_float_range(k1: float, k2: float) -> None:
    exact = Fraction(k1) * Fraction(k2) / (Fraction(k1) + Fraction(k2))
    got = series(k1, k2)
    assert abs(Fraction(got) - exact) <= 2 * Fraction(math.ulp(float(exact)))
    assert series(k2, k1) == got


@pytest.mark.parametrize(
    ("k1", "k2", "expected"),
    [
        (MAX, MAX, MAX / 2),  # 2·hi never forms
        (TINY, MAX, TINY),  # lo/hi below the floats is lo's own rounding error
        (TINY, TINY, 0.0),  # 2.47e-324 is no float: it rounds (to even) to 0
        (2 * TINY, 2 * TINY, TINY),
        (1e-310, 1e-310, 5e-311),  # subnormal, exactly
        (math.inf, 3.0, 3.0),  # a rigid link in series is the other spring
        (math.inf, math.inf, math.inf),
        (0.0, 0.0, 0.0),  # two results below the floats, in series
    ],
)
def test_series_at_the_ends(k1: float, k2: float, expected: float) -> None:
    assert series(k1, k2) == expected


@settings(max_examples=300, deadline=None)
@given(st.lists(positive, min_size=1, max_size=5))
def test_parallel_is_the_correctly_rounded_sum_or_refused_with_it(ks: list[float]) -> None:
    exact = sum(map(Fraction, ks))
    expected = as_float(exact)
    if expected is not None:
        assert parallel(ks) == expected
        assert parallel(iter(ks)) == expected
    else:
        with pytest.raises(UnsolvableError, match=r"in parallel add up to .*e\+308, beyond the largest floating-point"):
            parallel(ks)


def test_parallel_overflow_says_what_the_sum_is() -> None:
    with pytest.raises(UnsolvableError) as info:
        parallel([1e308, 1e308])
    assert info.value.message == (
        "1e+308 and 1e+308 in parallel add up to 2e+308, beyond the largest floating-point number (1.8e+308)"
    )
    with pytest.raises(UnsolvableError) as info:
        parallel([1.7e308] * 5)
    assert info.value.message.startswith("5 springs (the stiffest 1.7e+308) in parallel add up to 8.5e+308, beyond")
    assert parallel([math.inf, 1.0]) == math.inf  # a rigid link beside a spring is rigid


# --- named cases at the ends ---------------------------------------------------------------------

REPRESENTABLE = {
    "two 1e308 in series": [("mass", "a", 1e308), ("a", "ground", 1e308)],
    "two 1.7e308 in series": [("mass", "a", 1.7e308), ("a", "ground", 1.7e308)],
    "bridge of 1e308": bridge(1e308),
    "bridge of 1.7e308": bridge(1.7e308),  # K would hold 3.4e308
    "bridge of 1e-308": bridge(1e-308),  # x would be 1e308 per newton
    "bridge of 5e-324": bridge(5e-324),
    "grid of 1.7e308": grid(3, [1.7e308] * 12),
    "grid of 1e-300 and 1e300": grid(3, [1e-300, 1e300] * 6),
    "one spring of 5e-324": [("mass", "ground", 5e-324)],
    "5e-324 beside 1.7e308": [("mass", "ground", 5e-324), ("mass", "ground", 1.7e308)],
    "1e-300 beside 1e300": [("mass", "ground", 1e-300), ("mass", "ground", 1e300)],
    "1e-300, then 1e300": [("mass", "a", 1e-300), ("a", "ground", 1e300)],
    "1e300, then 1e-300": [("mass", "a", 1e300), ("a", "ground", 1e-300)],
    "1e300, then 1e-300 beside 1": [("mass", "a", 1e300), ("a", "ground", 1e-300), ("a", "ground", 1.0)],
    "bridge of 1e300, 1 and 1e-300": [
        ("mass", "a", 1e300),
        ("a", "ground", 1e-300),
        ("mass", "b", 1.0),
        ("b", "a", 1e300),
        ("b", "ground", 1.0),
    ],
    "bridge of 1e300 beside 1e-300": [
        ("mass", "a", 1e300),
        ("mass", "b", 1.0),
        ("a", "b", 1e-300),
        ("a", "ground", 1e-300),
        ("b", "ground", 1.0),
    ],
    "subnormal series": [("mass", "a", 1e-310), ("a", "ground", 3e-310)],
}


@pytest.mark.parametrize("options", [AUTO, NODAL], ids=["rules", "nodal"])
@pytest.mark.parametrize("springs", REPRESENTABLE.values(), ids=REPRESENTABLE.keys())
def test_every_float_keq_is_found_to_full_precision(springs: Springs, options: Options) -> None:
    exact = exact_keq(springs)
    assert as_float(exact) is not None
    out = outcome(springs, options)
    assert isinstance(out, Result), out.error
    assert close(out.reduction.keq, exact, rel=4e-16), (out.reduction.keq, float(exact))


@pytest.mark.parametrize("springs", REPRESENTABLE.values(), ids=REPRESENTABLE.keys())
def test_the_rules_and_nodal_analysis_agree(springs: Springs) -> None:
    by_rules, by_nodes = outcome(springs, AUTO), outcome(springs, NODAL)
    assert isinstance(by_rules, Result) and isinstance(by_nodes, Result)
    assert close(by_rules.reduction.keq, Fraction(by_nodes.reduction.keq), rel=1e-15)


REFUSED = {
    # springs, options, message (after "x.yaml:N: springs: ")
    "two 1e308 in parallel": (
        [("mass", "ground", 1e308), ("mass", "ground", 1e308)],
        AUTO,
        "1e+308 and 1e+308 in parallel add up to 2e+308, beyond the largest floating-point number (1.8e+308)",
    ),
    "three 1.7e308, series beside one": (
        [("mass", "a", 1.7e308), ("a", "ground", 1.7e308), ("mass", "ground", 1.7e308)],
        AUTO,
        "1.7e+308 and 8.5e+307 in parallel add up to 2.55e+308, beyond the largest floating-point number (1.8e+308)",
    ),
    "three 1.7e308, nodally": (
        [("mass", "a", 1.7e308), ("a", "ground", 1.7e308), ("mass", "ground", 1.7e308)],
        NODAL,
        "keq = 2.55e+308 N/m is beyond the largest floating-point number (1.8e+308 N/m)",
    ),
    "a bridge of 1.7e308 beside one": (
        [*bridge(1.7e308), ("mass", "ground", 1.7e308)],
        NODAL,
        "keq = 3.4e+308 N/m is beyond the largest floating-point number (1.8e+308 N/m)",
    ),
    "two 5e-324 in series": (
        [("mass", "a", 5e-324), ("a", "ground", 5e-324)],
        AUTO,
        "keq is too small for floating-point numbers: springs in series combine to less than the smallest "
        "positive one (4.94e-324 N/m)",
    ),
    "two 5e-324 in series, nodally": (
        [("mass", "a", 5e-324), ("a", "ground", 5e-324)],
        NODAL,
        "keq = 2.47e-324 N/m is below the smallest positive floating-point number (4.94e-324 N/m)",
    ),
    # Two results below the floats met in series: a ZeroDivisionError once.
    "a diamond of 5e-324 chains": (
        [
            (a, b, 5e-324)
            for a, m, b in (("mass", "x", "b"), ("mass", "y", "b"), ("b", "u", "ground"), ("b", "v", "ground"))
            for a, b in ((a, m), (m, b))
        ],
        AUTO,
        "keq is too small for floating-point numbers: springs in series combine to less than the smallest "
        "positive one (4.94e-324 N/m)",
    ),
}


@pytest.mark.parametrize(("springs", "options", "message"), REFUSED.values(), ids=REFUSED.keys())
def test_a_keq_that_is_no_float_is_refused_with_a_true_message(
    springs: Springs, options: Options, message: str
) -> None:
    assert as_float(exact_keq(springs)) is None or options is AUTO  # (the rules may refuse a part)
    out = outcome(springs, options)
    assert isinstance(out, Failure) and isinstance(out.error, UnsolvableError)
    assert str(out.error) == f"x.yaml:1: springs: {message}"
    assert "too far apart" not in str(out.error)


def test_a_parallel_pair_beyond_the_floats_inside_a_float_keq() -> None:
    # (1e308 ∥ 1e308) in series with 1e308 is 6.7e307, a float, but the rules would have
    # to carry 2e308 on: they refuse, saying so, where they once gave 1e308.
    springs = [("mass", "a", 1e308), ("mass", "a", 1e308), ("a", "ground", 1e308)]
    refused = outcome(springs, AUTO)
    assert isinstance(refused, Failure)
    assert "1e+308 and 1e+308 in parallel add up to 2e+308" in str(refused.error)
    # Side by side through distinct nodes, nodal analysis adds nothing up beforehand.
    apart = [("mass", "a", 1e308), ("mass", "c", 1e308), ("c", "a", 1e308), ("a", "ground", 1e308)]
    out = outcome(apart, NODAL)
    assert isinstance(out, Result) and close(out.reduction.keq, exact_keq(apart), rel=4e-16)


def test_torsional_messages_use_torsional_units() -> None:
    springs = [("mass", "a", 1.7e308), ("a", "ground", 1.7e308), ("mass", "ground", 1.7e308)]
    out = outcome(springs, NODAL, kind="torsional")
    assert isinstance(out, Failure)
    assert str(out.error).endswith(
        "keq = 2.55e+308 N·m/rad is beyond the largest floating-point number (1.8e+308 N·m/rad)"
    )


# --- loads at the ends -----------------------------------------------------------------------------


#: A figure is held to REL of itself plus CONDITIONED ulps of its condition: floating point
#: can give a spring's force only to the precision with which one part in 2**53 of each
#: stiffness fixes it (the middle of a nearly balanced bridge is a small difference of
#: large forces, however it is solved).
REL, CONDITIONED = 1e-13, 16


def check_loads(springs: Springs, out: Result, force: float, *, rel: float = REL) -> None:
    """Every spring's deflection, force, energy share and ∂f/∂k against the exact solve."""
    exact = Exact(springs)
    x = exact.x
    loads = out.loads
    exact_rel = Fraction(rel)
    assert close(loads.displacement, Fraction(force) * x["mass"], rel)
    keq = Fraction(out.reduction.keq)
    scale = Fraction(out.oscillation.frequency) / (2 * keq)
    total = sum(Fraction(k) * (x[b] - x[a]) ** 2 for a, b, k in springs)
    for e, (s, (a, b, k)) in enumerate(zip(loads.springs, springs, strict=True)):
        stretch = x[b] - x[a]  # per newton
        slack = abs(Fraction(force)) * CONDITIONED * Fraction(2) ** -53 * exact.condition(e)  # N
        deflection, spring_force = Fraction(force) * stretch, Fraction(force) * Fraction(k) * stretch
        assert abs(Fraction(s.force) - spring_force) <= slack + exact_rel * abs(spring_force) or close(
            s.force, spring_force, rel
        ), (s.name, s.force, float(spring_force))
        assert abs(Fraction(s.deflection) - deflection) <= (slack + exact_rel * abs(spring_force)) / Fraction(
            k
        ) or close(s.deflection, deflection, rel), (s.name, s.deflection, float(deflection))
        assert abs(Fraction(s.energy_share) - Fraction(k) * stretch**2 / total) <= exact_rel
        ratio, spread = stretch / x["mass"], slack / Fraction(k) / abs(Fraction(force) * x["mass"])
        sensitivity = scale * ratio**2
        error = abs(Fraction(loads.sensitivity[s.name]) - sensitivity)
        assert error <= scale * ((abs(ratio) + spread) ** 2 - ratio**2) + exact_rel * sensitivity or close(
            loads.sensitivity[s.name], sensitivity, rel
        ), (s.name, loads.sensitivity[s.name], float(sensitivity))


LOADED = {name: REPRESENTABLE[name] for name in REPRESENTABLE if "5e-324" not in name and "subnormal" not in name}


@pytest.mark.parametrize("options", [AUTO_LOADS, NODAL_LOADS], ids=["rules", "nodal"])
@pytest.mark.parametrize("force", [1.0, -1.5])
@pytest.mark.parametrize("springs", LOADED.values(), ids=LOADED.keys())
def test_loads_at_the_ends_are_right(springs: Springs, force: float, options: Options) -> None:
    out = outcome(springs, options, force=force)
    assert isinstance(out, Result), out.error
    check_loads(springs, out, force)


def test_a_stiff_spring_carrying_a_tiny_force_has_it_right() -> None:
    # k1 (1e300) carries 3e-300 N on to a, and stretches by 3e-600 m, below the floats:
    # its force is formed by exponents, not as 1e300 × 0.
    springs = REPRESENTABLE["bridge of 1e300 beside 1e-300"]
    x = exact_displacements(springs)
    out = outcome(springs, NODAL_LOADS)
    assert isinstance(out, Result)
    k1 = out.loads.springs[0]
    assert k1.deflection == 0.0 and as_float(x["mass"] - x["a"]) is None
    assert close(k1.force, Fraction(1e300) * (x["a"] - x["mass"]), 1e-15)
    assert -3.1e-300 < k1.force < -2.9e-300


@pytest.mark.parametrize(
    ("springs", "fields", "message"),
    [
        (
            [("mass", "ground", 5e-324)],
            {},
            "the mass's displacement under 1.0 N = 2.02e+323 m is beyond the largest floating-point number (1.8e+308 m)",
        ),
        (
            bridge(1e-300),
            {"force": 1e300},
            "the mass's displacement under 1e+300 N = 1e+600 m is beyond the largest floating-point number (1.8e+308 m)",
        ),
        (
            [("mass", "ground", 1e-100)],
            {"force": 1e150},
            "spring k1's stored energy under 1e+150 N = 5e+399 J is beyond the largest floating-point number (1.8e+308 J)",
        ),
    ],
)
def test_loads_beyond_the_floats_are_refused_with_the_figure(springs: Springs, fields: dict, message: str) -> None:
    out = outcome(springs, NODAL_LOADS, **fields)
    assert isinstance(out, Failure) and isinstance(out.error, UnsolvableError)
    assert str(out.error) == f"x.yaml:1: {message}"
    assert isinstance(outcome(springs, NODAL, **fields), Result)  # keq alone is a float


def test_loads_of_one_5e_324_spring_under_a_small_force() -> None:
    springs = [("mass", "ground", 5e-324)]
    out = outcome(springs, NODAL_LOADS, force=1e-300)
    assert isinstance(out, Result)
    check_loads(springs, out, 1e-300)


# --- random networks over 600 orders of magnitude ------------------------------------------------

wide = st.floats(min_value=-300.0, max_value=300.0).map(lambda e: 10.0**e)  # log-uniform, 1e-300..1e300


@st.composite
def wide_graphs(draw: st.DrawFn) -> Springs:
    """Any small network joined to the ground: a random tree over the nodes, then more springs."""
    nodes = ["mass", *[f"n{i}" for i in range(draw(st.integers(1, 5)))], "ground"]
    springs = [(nodes[draw(st.integers(0, i - 1))], nodes[i], draw(wide)) for i in range(1, len(nodes))]
    for _ in range(draw(st.integers(0, 6))):
        a, b = draw(st.lists(st.sampled_from(nodes), min_size=2, max_size=2, unique=True))
        springs.append((a, b, draw(wide)))
    return draw(st.permutations(springs))


# A composition tree: ("k", value) | ("s", left, right) | ("p", left, right).
def trees(leaf: st.SearchStrategy[float]) -> st.SearchStrategy[tuple]:
    return st.recursive(
        leaf.map(lambda k: ("k", k)),
        lambda children: st.tuples(st.sampled_from(["s", "p"]), children, children),
        max_leaves=12,
    )


def tree_exact(tree: tuple) -> Fraction:
    """The closed forms, exactly: k1·k2/(k1 + k2) and k1 + k2."""
    if tree[0] == "k":
        return Fraction(tree[1])
    a, b = tree_exact(tree[1]), tree_exact(tree[2])
    return a * b / (a + b) if tree[0] == "s" else a + b


def laid_out(tree: tuple) -> Springs:
    springs: Springs = []
    embed(tree, "mass", "ground", springs, [0])
    return springs


@settings(max_examples=120, deadline=None)
@given(wide_graphs())
def test_any_network_over_600_decades_matches_the_exact_solve(springs: Springs) -> None:
    exact = exact_keq(springs)  # between 1e-301 and 1e302: always a float here
    by_rules, by_nodes = outcome(springs, AUTO_LOADS), outcome(springs, NODAL_LOADS)
    assert isinstance(by_rules, Result) and isinstance(by_nodes, Result)
    assert close(by_rules.reduction.keq, exact, rel=1e-14), (by_rules.reduction.keq, float(exact))
    assert close(by_nodes.reduction.keq, exact, rel=1e-14), (by_nodes.reduction.keq, float(exact))
    check_loads(springs, by_nodes, 1.0)


@settings(max_examples=120, deadline=None)
@given(trees(wide))
def test_series_parallel_networks_over_600_decades(tree: tuple) -> None:
    springs, exact = laid_out(tree), tree_exact(tree)
    by_rules, by_nodes = outcome(springs, AUTO), outcome(springs, NODAL)
    assert isinstance(by_rules, Result) and isinstance(by_nodes, Result)
    assert close(by_rules.reduction.keq, exact, rel=1e-14), (by_rules.reduction.keq, float(exact))
    assert close(by_nodes.reduction.keq, exact, rel=1e-14), (by_nodes.reduction.keq, float(exact))


def overflows(tree: tuple, *, rules: bool) -> bool:
    """Whether a sum the solve must form exceeds the floats: for the rules, any parallel
    part; for nodal analysis, only the springs joining the same two nodes (merged as read)."""
    if tree[0] == "k":
        return False
    if tree[0] == "p":
        members = _members(tree)
        same_nodes = sum(Fraction(t[1]) for t in members if t[0] == "k")
        if as_float(tree_exact(tree) if rules else same_nodes) is None and (rules or same_nodes):
            return True
    return overflows(tree[1], rules=rules) or overflows(tree[2], rules=rules)


def _members(tree: tuple) -> list[tuple]:
    """The members of a parallel group, nested parallel parts flattened."""
    return [*_members(tree[1]), *_members(tree[2])] if tree[0] == "p" else [tree]


near_max = st.floats(min_value=300.0, max_value=308.25).map(lambda e: 10.0**e)


@settings(max_examples=150, deadline=None)
@given(trees(near_max))
def test_near_the_largest_float_a_keq_is_refused_exactly_when_it_is_no_float(tree: tuple) -> None:
    springs, exact = laid_out(tree), tree_exact(tree)
    for options, rules in ((AUTO, True), (NODAL, False)):
        out = outcome(springs, options)
        if as_float(exact) is None or overflows(tree, rules=rules):
            assert isinstance(out, Failure), (options.method, out.reduction.keq)
            assert isinstance(out.error, UnsolvableError)
            assert "beyond the largest floating-point number (1.8e+308" in str(out.error)
        else:
            assert isinstance(out, Result), (options.method, str(out.error))
            assert close(out.reduction.keq, exact, rel=1e-14)


near_min = st.floats(min_value=-323.3, max_value=-305.0).map(lambda e: 10.0**e)


@settings(max_examples=150, deadline=None)
@given(trees(near_min))
def test_near_the_smallest_float_a_keq_is_found_or_refused_as_too_small(tree: tuple) -> None:
    # Subnormal stiffnesses hold few digits: a keq there is right to a few units of 4.9e-324.
    springs, exact = laid_out(tree), tree_exact(tree)
    for options in (AUTO, NODAL):
        out = outcome(springs, options)
        if isinstance(out, Failure):
            assert isinstance(out.error, UnsolvableError)
            assert exact < 4 * Fraction(TINY), (options.method, float(exact), str(out.error))
            assert "too small for floating-point numbers" in str(out.error) or "below the smallest positive" in str(
                out.error
            )
        else:
            error = abs(Fraction(out.reduction.keq) - exact)
            assert error <= 1e-14 * exact or error <= 16 * Fraction(TINY), (
                options.method,
                out.reduction.keq,
                float(exact),
            )


# --- the sparse solver (SciPy's SuperLU) at the ends -----------------------------------------------


@pytest.fixture
def sparse(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every network to SuperLU, however small."""
    monkeypatch.setattr(nodal, "ELIMINATION_NODES", 0)


@pytest.mark.parametrize("name", ["bridge of 1e308", "bridge of 1.7e308", "bridge of 1e-308", "grid of 1.7e308"])
def test_the_sparse_solve_is_scaled(sparse: None, name: str) -> None:
    springs = REPRESENTABLE[name]
    out = outcome(springs, NODAL_LOADS)
    assert isinstance(out, Result), out.error
    assert close(out.reduction.keq, exact_keq(springs), rel=4e-16)
    check_loads(springs, out, 1.0)


def test_what_the_sparse_solve_cannot_hold_is_eliminated(sparse: None) -> None:
    springs = REPRESENTABLE["bridge of 1e300, 1 and 1e-300"]  # K is singular in floating point
    out = outcome(springs, NODAL_LOADS)
    assert isinstance(out, Result), out.error
    assert close(out.reduction.keq, exact_keq(springs), rel=4e-16)
    check_loads(springs, out, 1.0)


def test_what_neither_solver_can_do_is_refused_saying_why(sparse: None, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(nodal, "FALLBACK_NODES", 0)
    monkeypatch.setattr(nodal, "FALLBACK_LOADS_NODES", 0)
    monkeypatch.setattr(nodal, "STIFF_NODES", 0)
    out = outcome(REPRESENTABLE["bridge of 1e300, 1 and 1e-300"], NODAL)
    assert isinstance(out, Failure)
    assert str(out.error) == (
        "x.yaml:1: springs: the nodal solve cannot reach full precision: a network of 5 springs, from 1e-300 to "
        "1e+300 N/m, is too ill-conditioned for the sparse floating-point solve and too large to eliminate node by node"
    )


@pytest.fixture
def superlu_only(sparse: None, monkeypatch: pytest.MonkeyPatch) -> None:
    """SuperLU and nothing else: no elimination of a whole network to fall back on."""
    monkeypatch.setattr(nodal, "FALLBACK_NODES", 0)
    monkeypatch.setattr(nodal, "FALLBACK_LOADS_NODES", 0)


def plain(i: int) -> float:
    return 1000.0 + 37.0 * (i % 11)


STIFF_LINKS = {
    # Once 276.7 N/m for a 10^5-spring grid whose keq is 148.9: 1e20 + 1e3 − 1e20 is 0.
    "a grid with a 1e20 link": grid(5, (1e20 if i == 13 else plain(i) for i in range(40))),
    "a grid with 1e300 links and a 1e-300 spring": grid(
        4, (1e300 if i in (3, 4, 17) else 1e-300 if i == 12 else plain(i) for i in range(24))
    ),
    "a chain of 1e300 links": [
        ("mass", "a", 1e300),
        ("a", "b", 1e300),
        ("b", "c", 1e300),
        ("c", "ground", 7.0),
        ("b", "ground", 5.0),
        ("mass", "ground", 3.0),
    ],
    "1e300, then 1e-300 beside 1": REPRESENTABLE["1e300, then 1e-300 beside 1"],
}


@pytest.mark.parametrize("springs", STIFF_LINKS.values(), ids=STIFF_LINKS.keys())
def test_near_rigid_links_are_eliminated_before_superlu(superlu_only: None, springs: Springs) -> None:
    out = outcome(springs, NODAL_LOADS)
    assert isinstance(out, Result), out.error
    assert close(out.reduction.keq, exact_keq(springs), rel=1e-14), (out.reduction.keq, float(exact_keq(springs)))
    check_loads(springs, out, 1.0)


@settings(max_examples=100, deadline=None)
@given(wide_graphs())
# Found by hypothesis: a dead end of 1e-299 beside 1e299 (a spread of 1e598, products of the
# two underflow): its stretch, exactly 0, comes out 2.2e-314, 2.2e-15 of the mass's 1e-299.
@example([("mass", "n0", 1e-299), ("mass", "ground", 1e299)])
def test_superlu_alone_is_right_or_refused_saying_so(springs: Springs) -> None:
    exact = exact_keq(springs)
    with pytest.MonkeyPatch.context() as patch:
        for name in ("ELIMINATION_NODES", "FALLBACK_NODES", "FALLBACK_LOADS_NODES"):
            patch.setattr(nodal, name, 0)
        for options in (NODAL, NODAL_LOADS):
            out = outcome(springs, options)
            if isinstance(out, Failure):
                assert "the nodal solve cannot reach full precision" in str(out.error)
                continue
            assert close(out.reduction.keq, exact, rel=1e-14), (out.reduction.keq, float(exact))
            if options.loads:
                check_loads_normwise(springs, out, rel=1e-14)


def check_loads_normwise(springs: Springs, out: Result, rel: float = 1e-15) -> None:
    """SuperLU's loads (under 1 N): each stretch right to ``rel`` of the mass's displacement,
    and so each force to ``rel``·k/keq of the load, as a backward-stable solve gives them."""
    x = Exact(springs).x
    loads, keq = out.loads, 1 / x["mass"]
    scale = Fraction(out.oscillation.frequency) / (2 * Fraction(out.reduction.keq))
    tolerance = Fraction(rel) * x["mass"]
    total = sum(Fraction(k) * (x[b] - x[a]) ** 2 for a, b, k in springs)
    for s, (a, b, k) in zip(loads.springs, springs, strict=True):
        stretch = x[b] - x[a]
        assert abs(Fraction(s.deflection) - stretch) <= tolerance, (s.name, s.deflection, float(stretch))
        assert abs(Fraction(s.force) - Fraction(k) * stretch) <= Fraction(rel) * (1 + Fraction(k) / keq), s.name
        assert abs(Fraction(s.energy_share) - Fraction(k) * stretch**2 / total) <= Fraction(rel) * 1000 * (
            1 + Fraction(k) / keq
        )
        ratio = abs(stretch) / x["mass"]
        error = abs(Fraction(loads.sensitivity[s.name]) - scale * ratio**2)
        assert error <= scale * ((ratio + Fraction(rel)) ** 2 - ratio**2) + Fraction(1e-13) * scale * ratio**2, s.name


def test_a_stiff_grid_by_superlu_matches_a_power_of_two_times_a_plain_one() -> None:
    # 144 nodes: SuperLU's. Scaling every spring by 2**1000 scales keq by exactly that.
    from conftest import nodal_keq

    plain = grid(12, (1.0 + (i % 7) / 8 for i in range(264)))
    expected = nodal_keq(plain, "mass", ["ground"])
    for shift in (1000, -1000):
        scaled = [(a, b, math.ldexp(k, shift)) for a, b, k in plain]
        out = outcome(scaled, NODAL)
        assert isinstance(out, Result), out.error
        assert math.ldexp(out.reduction.keq, -shift) == pytest.approx(expected, rel=1e-13)


# --- the command line: a hostile system fails alone -------------------------------------------------

BATCH = "---\n".join(
    [
        text([("mass", "ground", 100.0)], name="good-1"),
        text([("mass", "ground", 1e308), ("mass", "ground", 1e308)], name="parallel-overflow"),
        text(bridge(1e308), name="stiff-bridge"),
        text(REFUSED["a diamond of 5e-324 chains"][0], name="underflow"),
        text([("mass", "ground", 5e-324)], name="soft"),
        text([("mass", "ground", 400.0)], mass=4.0, name="good-2"),
    ]
)


@pytest.mark.parametrize("args", [["--loads"], ["--loads", "--method", "nodal"], ["--jobs", "2"]])
def test_a_batch_with_hostile_systems_reports_every_one_in_order(args: list[str]) -> None:
    result = CliRunner().invoke(app, ["solve", "-", "-f", "json", *args], input=BATCH)
    assert result.exit_code == 1, result.output
    assert "Traceback" not in result.stderr
    objs = json.loads(result.stdout)  # the array is closed
    assert [o["name"] for o in objs] == ["good-1", "parallel-overflow", "stiff-bridge", "underflow", "soft", "good-2"]
    assert objs[0]["keq"] == 100.0 and objs[5]["omega"] == 10.0
    assert objs[2]["keq"] == 1e308
    assert "in parallel add up to 2e+308" in objs[1]["error"]
    assert "too small for floating-point numbers" in objs[3]["error"] or (
        "keq = 2.47e-324 N/m is below the smallest positive floating-point number" in objs[3]["error"]
    )
    loads = "--loads" in args
    assert ("displacement under 1.0 N = 2.02e+323 m" in objs[4]["error"]) if loads else objs[4]["keq"] == 5e-324
    if loads:
        forces = [s["force"] for s in objs[2]["springs"]]
        assert forces == pytest.approx([-0.5, -0.5, 0.0, -0.5, -0.5], abs=1e-15)
    first_line = {
        name: BATCH.splitlines().index(f"name: {name}") + 1 for name in ("parallel-overflow", "underflow", "soft")
    }
    assert [line.split(": ", 1)[0] for line in result.stderr.splitlines()] == [
        f"<stdin>:{first_line['parallel-overflow']}",
        f"<stdin>:{first_line['underflow']}",
        *([f"<stdin>:{first_line['soft']}"] if loads else []),
    ]
