"""Tolerance studies. Oracles: ``math.fsum`` for the vectorised sum; every sample solved alone,
as ``solve`` and ``sweep`` build and solve it (the system built again from its input with the
sample's values), for the vectorised evaluation, bit for bit; closed forms for the
statistics (a lognormal f from lognormal k and m; a linear keq = k1 + k2 + k3 whose variance
shares are known exactly); the seed's streams drawn here from ``SeedSequence.spawn``."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from statistics import NormalDist

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from springnet import load, parts
from springnet.cli import app
from springnet.design import Variation, frequency_of, ratio_of, solve_any
from springnet.errors import InputError, SpringnetError
from springnet.parts import SUPPORTS, Part
from springnet.study import (
    PARTITION,
    PARTITION_ALONE,
    StudyError,
    _Derived,
    _ratio,
    draws,
    fsum,
    partition,
    prepared,
    read_distribution,
    read_limit,
    run,
    spec_of,
)

ROOT = Path(__file__).resolve().parent.parent
FIG = (ROOT / "examples" / "fig-2-8.yaml").read_text()
BRIDGE = (ROOT / "examples" / "bridge.yaml").read_text()
runner = CliRunner()
TAU = 2 * math.pi


# --- the vectorised sum ------------------------------------------------------------------

finite = st.floats(min_value=-1e300, max_value=1e300, allow_nan=False, allow_infinity=False)
wide = st.one_of(
    finite, st.floats(min_value=-1e-300, max_value=1e-300), st.sampled_from([0.0, 1.0, 1e16, -1e16, 1e-16])
)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.lists(wide, min_size=1, max_size=6), min_size=1, max_size=8), st.data())
def test_fsum_over_arrays_is_math_fsum_of_each_sample(rows: list[list[float]], data: st.DataObject) -> None:
    terms = max(len(r) for r in rows)
    rows = [r + [0.0] * (terms - len(r)) for r in rows]
    table = np.array(rows)  # samples × terms
    scalar = data.draw(st.lists(st.booleans(), min_size=terms, max_size=terms))
    scalar[data.draw(st.integers(0, terms - 1))] = False  # one array at least
    given_terms = [float(table[0, j]) if scalar[j] else table[:, j].copy() for j in range(terms)]
    expected = [
        math.fsum(float(table[0, j]) if scalar[j] else float(table[i, j]) for j in range(terms))
        for i in range(len(rows))
    ]
    got = np.broadcast_to(fsum(given_terms), len(rows))
    assert [x.hex() for x in got.tolist()] == [x.hex() for x in expected]


def test_fsum_rounds_half_even_across_partials() -> None:
    # The case math.fsum's correction is for: 1e-16 tips 1e16 + 1 up to ...02.
    assert fsum([np.array([1e-16]), 1.0, 1e16])[0] == math.fsum([1e-16, 1.0, 1e16]) == 1.0000000000000002e16


# --- each sample is what solve gives -------------------------------------------------------


def solved_alone(system, values: dict[str, float]) -> dict[str, float]:  # type: ignore[no-untyped-def]
    """The system built again from its input with ``values`` (as a sweep builds it) and
    solved; without its initial conditions, which a study does not report."""
    variations = [Variation(system, name) for name in values]
    data = variations[0].data()
    for variation, value in zip(variations, values.values(), strict=True):
        variation.edit(data, value)
    data.pop("initial", None)
    r = solve_any(variations[0].origin.build(data))
    out = {"frequency": frequency_of(r), "damping_ratio": ratio_of(r)}
    if hasattr(r, "oscillation"):
        out.update(omega=r.oscillation.omega, period=r.oscillation.period)
        if r.reduction is not None:
            out["keq"] = r.reduction.keq
    else:
        out.update(omega=r.fundamental.omega, period=TAU / r.fundamental.omega)
        for i, mode in enumerate(r.modes.modes[:10]):
            out[f"mode{i + 1}_frequency"] = mode.omega / TAU
    return out


def check_every_sample(
    text: str, vary: dict[str, str], samples: int = 120, system: str | None = None, seed: int = 3
) -> int:
    """Every sample's figures are solve's, bit for bit; how many were solved alone."""
    spec = spec_of(text, vary, samples=samples, seed=seed, system=system, partition_size=50)
    model = prepared(spec)
    alone = 0
    for index in range(spec.partitions):
        part = partition(spec, index)
        assert part.failed == 0 and not part.invalid
        alone += part.alone
        for i in range(spec.size_of(index)):
            expected = solved_alone(model.system, {name: float(part.samples[name][i]) for name in part.samples})
            for q in model.quantities:
                assert part.values[q][i].hex() == float(expected[q]).hex(), (q, i)
    return alone


def test_a_series_parallel_network_is_evaluated_over_arrays_bit_for_bit() -> None:
    spec = spec_of(FIG, {"k1": "normal(1000, 5%)", "mass": "uniform(1.9, 2.1)"}, samples=10)
    assert prepared(spec).evaluation == "vectorised"
    check_every_sample(FIG, {"k1": "normal(1000, 5%)", "k4": "lognormal(300, 10%)", "mass": "uniform(1.9, 2.1)"})


def test_three_varied_springs_side_by_side_are_summed_as_fsum_sums_them() -> None:
    check_every_sample(FIG, {"k3": "normal(500, 20%)", "k4": "normal(300, 20%)", "k5": "uniform(1e-3, 1e9)"})


def test_a_bridge_is_eliminated_over_arrays_bit_for_bit() -> None:
    vary = {f"k{i}": f"lognormal({1000 * i}, 30%)" for i in range(1, 6)}
    check_every_sample(BRIDGE, vary)


def grid(side: int) -> str:
    lines = ["name: grid", "mass: 2", "springs:"]
    for i in range(side):
        for j in range(side):
            for di, dj in ((0, 1), (1, 0)):
                if i + di < side and j + dj < side:
                    a = "mass" if (i, j) == (0, 0) else f"n{i}{j}"
                    b = "ground" if (i + di, j + dj) == (side - 1, side - 1) else f"n{i + di}{j + dj}"
                    lines.append(f"  - {{name: s{i}{j}{di}, between: [{a}, {b}], k: {100 + 37 * i + 11 * j}}}")
    return "\n".join(lines) + "\n"


def test_a_grid_core_with_a_series_branch_is_eliminated_bit_for_bit() -> None:
    text = grid(3) + "  - {name: tail, between: [n11, x], k: 50}\n  - {name: tail2, between: [x, ground], k: 70}\n"
    check_every_sample(text, {"s000": "lognormal(100, 50%)", "s111": "uniform(1, 1e4)", "tail": "normal(50, 5%)"})


def test_dampers_weight_gravity_and_a_rotor_are_evaluated_bit_for_bit() -> None:
    damped = (ROOT / "examples" / "damped.yaml").read_text()
    check_every_sample(damped, {"c1": "normal(8, 20%)", "k1": "uniform(300, 500)"}, system="underdamped")
    check_every_sample(damped, {"c1": "normal(60, 20%)", "c2": "triangular(10, 40, 90)"}, system="overdamped")
    weighed = "weight: 100 lbf\ngravity: 9.7\nsprings: [[ground, mass, 1000]]\n"
    check_every_sample(weighed, {"weight": "normal(100 lbf, 3%)", "gravity": "uniform(9.7, 9.9)"})
    check_every_sample(weighed, {"gravity": "uniform(9.7, 9.9)"})
    check_every_sample("mass: 10\nsprings: [[ground, mass, 1000]]\n", {"weight": "normal(98, 3%)"})
    check_every_sample("mass: 10\ngravity: 9.7\nsprings: [[ground, mass, 1000]]\n", {"weight": "normal(98, 3%)"})
    rotor = (
        "kind: torsional\ninertia: {disc: {mass: 2, radius: 0.1}}\nsprings: [[ground, mass, 50], [mass, ground, 30]]\n"
    )
    check_every_sample(rotor, {"inertia": "normal(0.01, 2%)", "k2": "normal(30, 5%)"})
    pendulum = "kind: pendulum\nlength: 1\n"
    check_every_sample(pendulum, {"length": "normal(1, 1%)", "gravity": "normal(9.81, 0.1%)"})


def test_samples_far_apart_are_solved_alone_as_solve_solves_them() -> None:
    # σ(ln k) = 100: samples from 1e-130 to 1e130, where the plain formulas do not serve.
    wide = {"k1": "lognormal(1000, 10000%)", "k3": "lognormal(1000, 5000%)", "mass": "lognormal(1, 3000%)"}
    check_every_sample(BRIDGE, wide, samples=200)
    check_every_sample(FIG, wide, samples=200)
    damped = (ROOT / "examples" / "damped.yaml").read_text()
    check_every_sample(
        damped, {"c1": "lognormal(8, 10000%)", "k1": "lognormal(400, 10000%)"}, system="underdamped", samples=200
    )


def test_what_has_no_vectorised_path_is_built_again_a_sample_at_a_time() -> None:
    rod = "kind: compound\nmass: 3\npivot_to_cm: 0.5\ninertia_cm: 0.25\n"
    spec = spec_of(rod, {"pivot_to_cm": "uniform(0.3, 0.6)"}, samples=10)
    assert prepared(spec).evaluation == "rebuilt per sample"
    check_every_sample(rod, {"pivot_to_cm": "uniform(0.3, 0.6)", "mass": "normal(3, 2%)"}, samples=40)
    disc = "kind: torsional\ninertia: {disc: {mass: 2, radius: 0.1}}\nsprings: [[ground, mass, 50]]\n"
    assert prepared(spec_of(disc, {"inertia.disc.radius": "5%"}, samples=10)).evaluation == "rebuilt per sample"
    check_every_sample(disc, {"inertia.disc.radius": "5%", "k1": "5%"}, samples=40)


# --- parts: k worked out from their fields over arrays ------------------------------------------

positive = st.floats(min_value=1e-300, max_value=1e300)


@settings(max_examples=300, deadline=None)
@given(st.lists(positive, min_size=6, max_size=6), st.sampled_from(SUPPORTS), st.floats(0.01, 0.99))
def test_the_parts_formulas_over_arrays_are_the_loaders_bit_for_bit(xs: list[float], support: str, t: float) -> None:
    a, b, c, d, e, f = (np.array([x, x * 1.5, x / 3]) for x in xs)
    exact = _ratio((a, b, b, b, b), (8.0, c, c, c, d))  # a coil
    assert [x.hex() for x in exact] == [parts.coil(*map(float, z)).hex() for z in zip(a, b, c, d, strict=True)]
    derived = _Derived(
        Part("k", "beam", (("support", support), ("E", xs[0]), ("I", xs[1]), ("length", 1.0)), 1.0), True
    )
    hard = np.zeros(3, dtype=bool)
    k = derived.along({"E": a, "I": b, "length": c, "at": c * t}, 3, hard)
    expected = [parts.beam(*map(float, z), support, float(z[2]) * t) for z in zip(a, b, c, strict=True)]
    assert [x.hex() for x in k] == [x.hex() for x in expected]
    tube = _Derived(
        Part(
            "k",
            "beam",
            (
                ("support", "cantilever"),
                ("E", 1.0),
                ("section", "tube"),
                ("d", 1.0),
                ("d_inner", 0.5),
                ("length", 1.0),
                ("at", 1.0),
            ),
            1.0,
        ),
        False,
    )
    k = tube.along({"d": e, "d_inner": e * t, "length": f}, 3, hard)
    expected = [
        parts.beam(1.0, parts.tube(float(x), float(x) * t), float(y), "cantilever") for x, y in zip(e, f, strict=True)
    ]
    assert [x.hex() for x in k] == [x.hex() for x in expected]
    shaft = _Derived(Part("k", "shaft", (("G", 1.0), ("d", 1.0), ("d_inner", 0.5), ("length", 1.0)), 1.0), False)
    k = shaft.along({"G": a, "d": e, "d_inner": e * t, "length": f}, 3, hard)
    expected = [parts.shaft(float(x), float(y), float(z), float(y) * t) for x, y, z in zip(a, e, f, strict=True)]
    assert [x.hex() for x in k] == [x.hex() for x in expected]


def test_a_factor_below_the_floats_gives_inf_as_the_parts_formulas_do() -> None:
    # Half of 5e-324 is 0: the load point of a beam that short, and its k past the floats.
    beam = _Derived(
        Part("k", "beam", (("support", "simply-supported"), ("E", 1.0), ("I", 1.0), ("length", 1.0)), 1.0), False
    )
    hard = np.zeros(2, dtype=bool)
    k = beam.along({"length": np.array([5e-324, 1.0])}, 2, hard)
    assert k[0] == parts.beam(1.0, 1.0, 5e-324, "simply-supported") == math.inf and k[1] == parts.beam(
        1.0, 1.0, 1.0, "simply-supported"
    )
    assert hard.tolist() == [True, False]  # (the loader refuses it: built alone, it says why)


COIL = """name: sprung
mass: 2
springs:
  - {name: c, between: [ground, mass], coil: {G: 79.3 GPa, d: 2 mm, D: 16 mm, n: 8}, angle: 20 deg}
  - {name: b, between: [ground, mass], bar: {E: 200 GPa, A: 1 mm^2, length: 2 m}}
  - {name: r, between: [ground, mass], beam: {E: 200 GPa, section: {rectangle: {b: 20 mm, h: 3 mm}}, length: 300 mm,
     support: fixed-pinned}}
  - {name: t, between: [ground, mass], beam: {E: 70 GPa, section: {tube: {d: 10 mm, d_inner: 8 mm}}, length: 1 m,
     support: simply-supported, at: 400 mm}}
  - {name: p, between: [ground, mass], k: 3000, angle: 0.3}
  - {name: w, between: [ground, mass], k: 5e9, angle: 89.99999 deg}
"""


def test_a_parts_fields_are_varied_over_arrays_bit_for_bit() -> None:
    vary = {
        "c.coil.G": "normal(79.3 GPa, 3%)",
        "c.coil.d": "normal(2 mm, 2%)",
        "c.coil.D": "uniform(15.5 mm, 16.5 mm)",
        "c.coil.n": "triangular(7.8, 8, 8.2)",
        "b.bar.E": "5%",
        "b.bar.A": "2%",
        "b.bar.length": "1%",
        "r.beam.E": "5%",
        "r.beam.section.rectangle.h": "normal(3 mm, 5%)",
        "r.beam.section.rectangle.b": "1%",
        "r.beam.length": "1%",
        "t.beam.section.tube.d_inner": "uniform(7 mm, 9 mm)",
        "t.beam.at": "normal(400 mm, 2%)",
        "p": "10%",  # a k at an angle
        "w": "5%",  # at an angle in deg near 90°: cos θ from its complement, as the loader takes it
    }
    assert prepared(spec_of(COIL, vary, samples=10)).evaluation == "vectorised"
    assert check_every_sample(COIL, vary, samples=100) == 0
    assert check_every_sample(COIL, {"c.angle": "normal(0, 30 deg)", "p.angle": "uniform(-1, 1)"}, samples=60) == 0
    shaft = (
        "kind: torsional\ninertia: 0.01\nsprings:\n"
        "  - {name: s, between: [ground, mass], shaft: {G: 80e9, d: 0.01, d_inner: 4 mm, length: 0.5}}\n"
    )
    vary = {"s.shaft.d": "normal(10 mm, 1%)", "s.shaft.G": "2%", "s.shaft.length": "1%", "inertia": "normal(0.01, 1%)"}
    assert prepared(spec_of(shaft, vary, samples=10)).evaluation == "vectorised"
    assert check_every_sample(shaft, {**vary, "s.shaft.d_inner": "uniform(3 mm, 5 mm)"}, samples=60) == 0
    # Several masses: a coil between two of them.
    two = TWO.replace(
        "[floor1, floor2, 2.0e6]", "{between: [floor1, floor2], coil: {G: 79.3e9, d: 0.04, D: 0.1, n: 4}}"
    )
    assert check_every_sample(two, {"k2.coil.d": "normal(0.04, 2%)", "k2.coil.n": "uniform(3.5, 4.5)"}, samples=60) == 0


def test_a_sample_the_loader_refuses_is_built_alone_and_says_why() -> None:
    # A wire as thick as its coil, a load beyond the beam's span: the loader's own messages.
    thick = spec_of(COIL, {"c.coil.d": "uniform(2 mm, 20 mm)"}, samples=200, seed=1)
    with pytest.raises(
        StudyError, match=r"of 200 samples cannot be solved; the first \(sample \d+\): the wire diameter"
    ):
        run(thick)
    far = spec_of(COIL, {"t.beam.at": "uniform(0.5 m, 1.5 m)"}, samples=200, seed=1)
    with pytest.raises(StudyError, match=r"at must be between the supports"):
        run(far)
    assert 0 < partition(far, 0).failed < 200 and partition(far, 0).alone == partition(far, 0).failed


def test_two_fields_of_one_part_vary_together_but_not_with_its_k() -> None:
    spec = spec_of(COIL, {"c.coil.d": "2%", "c.coil.D": "2%", "c.angle": "5%"}, samples=10)
    assert prepared(spec).evaluation == "vectorised"
    with pytest.raises(InputError, match="c.coil.d and c are the same part of the system: vary one of them"):
        spec_of(COIL, {"c": "5%", "c.coil.d": "2%"}, samples=10)
    assert check_every_sample(COIL, {"c": "5%", "c.angle": "normal(20 deg, 5 deg)"}, samples=40) == 0


# --- several masses over arrays ---------------------------------------------------------------

TWO = (ROOT / "examples" / "two-storey.yaml").read_text()


def chain(n: int, more: str = "") -> str:
    """n masses in a chain from the support, masses and springs unequal."""
    masses = ", ".join(f"m{i}: {1 + i % 3}" for i in range(n))
    springs = "".join(
        f"  - {{name: k{i}, between: [{'ground' if i == 0 else f'm{i - 1}'}, m{i}], k: {1000 * (1 + i % 4)}}}\n"
        for i in range(n)
    )
    return f"name: chain\nmasses: {{{masses}}}\nsprings:\n{springs}{more}"


def test_several_masses_are_evaluated_over_arrays_bit_for_bit() -> None:
    # Two storeys, a damper that is not proportional: the state space, as solve solves it.
    spec = spec_of(TWO, {"masses.floor2": "normal(1.5 t, 5%)"}, samples=10)
    assert prepared(spec).evaluation == "vectorised" and spec.partition_size == PARTITION
    assert "mode2_frequency" in prepared(spec).quantities and "damping_ratio" in prepared(spec).quantities
    vary = {"masses.floor2": "normal(1.5 t, 10%)", "masses.floor1": "3%", "k1": "5%", "k2": "lognormal(2e6, 10%)"}
    assert check_every_sample(TWO, {**vary, "c1": "uniform(1000, 50000)"}, samples=300) == 0
    # Twelve masses (more modes than are reported); one of them, a node in the middle.
    assert check_every_sample(chain(12), {"k0": "10%", "masses.m2": "10%", "k3": "lognormal(4000, 50%)"}) == 0


@pytest.mark.parametrize(
    "damping",
    [
        "damping: {modal: 0.02}\n",
        "damping: {rayleigh: {alpha: 0.1, beta: 0.001}}\n",
        "damping: {rayleigh: {ratio: 0.02, between: [2 Hz, 20 Hz]}}\n",
        "dampers: [[ground, m0, 5], [m3, m4, 2], [m3, m4, 1], [m4, m5, 0.5]]\n",
        "dampers: [[ground, m0, 5]]\ndamping: {modal: 0.01}\n",
    ],
)
def test_each_damping_of_several_masses_gives_solves_ratio_bit_for_bit(damping: str) -> None:
    text = chain(8, damping)
    vary = {"k0": "10%", "masses.m5": "5%", **({"c1": "20%"} if "dampers" in damping else {})}
    assert prepared(spec_of(text, vary, samples=10)).evaluation == "vectorised"
    assert check_every_sample(text, vary, samples=100) == 0


def test_proportional_dampers_stay_proportional_when_the_masses_vary() -> None:
    # c = 0.002·k beside each spring: C = 0.002·K, classical for any masses; not when a k varies.
    text = chain(10, "dampers:\n") + "".join(
        f"  - [{'ground' if i == 0 else f'm{i - 1}'}, m{i}, {2 * (1 + i % 4)}]\n" for i in range(10)
    )
    assert check_every_sample(text, {"masses.m0": "10%", "masses.m4": "10%", "masses.m9": "20%"}) == 0
    assert check_every_sample(text, {"k3": "10%", "masses.m4": "10%"}) <= 5  # near proportion: alone


def test_massless_nodes_are_condensed_over_arrays_as_condense_condenses_them() -> None:
    # Series joins and a parallel merge at massless nodes, a dead end, a part with no mass.
    series = (
        "masses: {a: 1, b: 2}\nsprings: [[ground, x, 1000], [x, a, 500], [a, y, 300], [y, b, 700], [a, b, 100],"
        " [b, z, 5], [z, w, 3], [p, q, 7]]\n"
    )
    assert check_every_sample(series, {"k1": "20%", "k3": "10%", "k5": "10%", "k8": "5%"}) == 0
    # A core the rules leave: a Schur complement, with each of its sums in condense's order.
    core = (
        "masses: {a: 1, b: 2, c: 1.5}\nsprings: [[ground, x, 1000], [x, a, 500], [x, b, 700], [x, y, 300],"
        " [y, c, 900], [y, a, 400], [b, c, 200], [y, ground, 100], [x, c, 50], [y, b, 60]]\n"
        "dampers: [[ground, a, 3], [b, c, 2]]\n"
    )
    vary = {"k1": "20%", "k4": "lognormal(300, 50%)", "masses.c": "5%", "c2": "10%"}
    assert prepared(spec_of(core, vary, samples=10)).batched.core == 2
    assert check_every_sample(core, vary) == 0


def test_a_massless_node_with_springs_to_eight_masses_is_condensed_bit_for_bit() -> None:
    # 16 entries in its row of the matrix: scipy still sums them in order.
    hub = "masses: {" + ", ".join(f"m{i}: {1 + i}" for i in range(8)) + "}\nsprings:\n"
    hub += "".join(f"  - [x, m{i}, {200 + 7 * i}]\n  - [m{i}, ground, {50 + i}]\n" for i in range(8))
    vary = {f"k{2 * i + 1}": "lognormal(200, 40%)" for i in range(8)}
    assert prepared(spec_of(hub, vary, samples=10)).evaluation == "vectorised"
    assert check_every_sample(hub, vary, samples=60) == 0


@st.composite
def several(draw: st.DrawFn) -> tuple[str, dict[str, str]]:
    """A network of 2 to 6 masses and up to 3 massless nodes, each mass held to the support
    by a chain; springs a decade or two apart, dampers and a modal ratio now and then; a
    few of its springs, dampers and masses varied."""
    n = draw(st.integers(2, 6))
    free = draw(st.integers(0, 3))
    nodes = [f"m{i}" for i in range(n)] + [f"x{i}" for i in range(free)] + ["ground"]
    stiffness = st.floats(1.0, 1e5)
    edges = [("ground" if i == 0 else f"m{i - 1}", f"m{i}", draw(stiffness)) for i in range(n)]
    for i in range(free):
        for _ in range(draw(st.integers(2, 4))):
            edges.append((f"x{i}", draw(st.sampled_from(nodes)), draw(stiffness)))
    for _ in range(draw(st.integers(0, 4))):
        edges.append((draw(st.sampled_from(nodes)), draw(st.sampled_from(nodes)), draw(stiffness)))
    masses = ", ".join(f"m{i}: {draw(st.floats(0.1, 100.0))!r}" for i in range(n))
    text = f"masses: {{{masses}}}\nsprings:\n" + "".join(f"  - [{a}, {b}, {k!r}]\n" for a, b, k in edges)
    ends = [f"m{i}" for i in range(n)] + ["ground"]
    dampers = [(draw(st.sampled_from(ends)), f"m{draw(st.integers(0, n - 1))}") for _ in range(draw(st.integers(0, 3)))]
    if dampers:
        text += "dampers:\n" + "".join(f"  - [{a}, {b}, {draw(st.floats(0.01, 50.0))!r}]\n" for a, b in dampers)
    if draw(st.booleans()):
        text += f"damping: {{modal: {draw(st.floats(0.0, 0.2))!r}}}\n"
    names = [f"k{i + 1}" for i in range(len(edges))] + [f"c{i + 1}" for i in range(len(dampers))]
    names += [f"masses.m{i}" for i in range(n)]
    chosen = draw(st.lists(st.sampled_from(names), min_size=1, max_size=4, unique=True))
    return text, {
        name: f"lognormal({1 if name.startswith('m') else 1000}, {draw(st.integers(1, 60))}%)" for name in chosen
    }


@settings(max_examples=40, deadline=None)
@given(several(), st.integers(0, 2**32))
def test_random_networks_of_several_masses_are_solves_bit_for_bit(case: tuple[str, dict[str, str]], seed: int) -> None:
    text, vary = case
    try:
        solve_any(load(text)[0])
    except SpringnetError:  # (a mass held by nothing but itself, a damper at a massless node)
        return
    check_every_sample(text, vary, samples=20, seed=seed)


def test_samples_where_modes_takes_another_path_are_solved_alone() -> None:
    # Stiff and soft: λ₁/λₙ below 10⁻⁶ in some samples (modes' GTH–Jacobi path), values
    # beyond 2^±300 in others; an overdamped mode (real eigenvalues, paired up by modes).
    wide = {"k0": "lognormal(1000, 600%)", "k2": "lognormal(1000, 600%)", "masses.m3": "lognormal(3, 10000%)"}
    assert check_every_sample(chain(4), wide, samples=200) > 10
    overdamped = "masses: {a: 1, b: 1}\nsprings: [[ground, a, 100], [a, b, 100]]\ndampers: [[ground, a, 30]]\n"
    assert 20 < check_every_sample(overdamped, {"c1": "uniform(10, 40)"}) < 100


def test_what_several_masses_cannot_batch_is_solved_a_sample_at_a_time() -> None:
    free = "masses: {a: 1, b: 2}\nsprings: [[a, b, 1000]]\n"  # a rigid-body mode
    rigid = "masses: {a: 1, b: 2}\nsprings: [[ground, x, 1000], [x, a, rigid], [a, b, 500]]\n"
    # A massless node with springs to nine masses (more than scipy sorts in order in a row).
    hub = "masses: {" + ", ".join(f"m{i}: {1 + i}" for i in range(9)) + "}\nsprings:\n  - [x, ground, 100]\n"
    hub += "".join(f"  - [x, m{i}, {200 + i}]\n  - [m{i}, ground, {50 + i}]\n" for i in range(9))
    for text, vary in ((free, {"k1": "5%"}), (rigid, {"k3": "5%"}), (hub, {"k1": "5%"}), (chain(51), {"k0": "5%"})):
        model = prepared(spec_of(text, vary, samples=10))
        assert model.evaluation == "per sample", text
    for text, vary in ((free, {"k1": "5%"}), (rigid, {"k3": "5%"}), (hub, {"k1": "5%"})):
        assert check_every_sample(text, vary, samples=20) == 20


# --- the checks -----------------------------------------------------------------


def test_lognormal_k_and_m_give_a_lognormal_f_whose_percentiles_are_the_closed_form() -> None:
    n = 200_000
    text = "name: one\nmass: 2\nsprings: [{name: k, between: [ground, mass], k: 1000}]\n"
    summary = run(
        spec_of(text, {"k": "lognormal(1000, 5%)", "mass": "lognormal(2, 5%)"}, samples=n, seed=11),
        percentiles=(5, 50, 95),
    )
    sigma = 0.5 * math.hypot(0.05, 0.05)  # ln f = ½ ln k − ½ ln m − ln 2π
    median = math.sqrt(1000 / 2) / TAU
    (f,) = [x for x in summary.figures if x.quantity == "frequency"]
    for p, got in f.percentiles:
        z = NormalDist().inv_cdf(p / 100)
        expected = median * math.exp(sigma * z)
        # The standard error of a sample quantile: √(p(1 − p)/n) / density there.
        density = NormalDist().pdf(z) / (expected * sigma)
        error = math.sqrt(p / 100 * (1 - p / 100) / n) / density
        assert abs(got - expected) < 4 * error, (p, got, expected, error)
    # and the shares: ln f is ½ ln k − ½ ln m, equal parts
    shares = dict(f.shares)
    assert shares["k"] == pytest.approx(0.5, abs=0.01) and shares["mass"] == pytest.approx(0.5, abs=0.01)


def test_variance_shares_of_a_linear_model_are_its_exact_shares() -> None:
    # keq = k1 + k2 + k3 (three springs side by side): linear, so each share is its variance over the sum.
    text = (
        "mass: 1\ngravity: 9.81\nsprings:\n  - [ground, mass, 1000]\n  - [ground, mass, 500]\n  - [ground, mass, 300]\n"
    )
    vary = {
        "k1": "normal(1000, 100)",
        "k2": "uniform(300, 700)",
        "k3": "triangular(100, 200, 500)",
        "gravity": "normal(9.81, 1%)",
    }
    n = 200_000
    summary = run(spec_of(text, vary, samples=n, seed=5))
    variances = {
        "k1": 100.0**2,
        "k2": 400.0**2 / 12,
        "k3": (100**2 + 200**2 + 500**2 - 100 * 200 - 100 * 500 - 200 * 500) / 18,
    }
    total = sum(variances.values())
    (keq,) = [x for x in summary.figures if x.quantity == "keq"]
    shares = dict(keq.shares)
    for name, variance in variances.items():
        assert shares[name] == pytest.approx(variance / total, abs=4 / math.sqrt(n)), name
    assert shares["gravity"] == pytest.approx(0.0, abs=4 / n)  # g moves no figure of a mass given in kg
    assert keq.std == pytest.approx(math.sqrt(total), rel=0.01)
    assert keq.mean == pytest.approx(1000 + 500 + 800 / 3, rel=1e-3)


def test_a_study_of_one_fixed_value_is_solve_exactly() -> None:
    (solved,) = json.loads(runner.invoke(app, ["solve", "examples/fig-2-8.yaml", "-f", "json"]).stdout)
    for vary in ({"k1": "normal(1000, 0)"}, {"k1": "uniform(1000, 1000)", "mass": "triangular(2, 2, 2)"}, {"k1": "0%"}):
        summary = run(spec_of(FIG, vary, samples=1000, seed=1), percentiles=(0, 50, 100))
        for f in summary.figures:
            assert f.std == 0.0 and f.mean == f.minimum == f.maximum == solved[f.quantity]
            assert all(v == solved[f.quantity] for _, v in f.percentiles)
            assert all(share is None for _, share in f.shares)
    two = (ROOT / "examples" / "two-storey.yaml").read_text()
    (several,) = json.loads(runner.invoke(app, ["solve", "examples/two-storey.yaml", "-f", "json"]).stdout)
    summary = run(spec_of(two, {"masses.floor1": "normal(2000, 0%)"}, samples=20, seed=1))
    got = {f.quantity: f.mean for f in summary.figures}
    assert got["frequency"] == several["frequency"] and got["damping_ratio"] == several["damping_ratio"]
    assert [got[f"mode{i}_frequency"] for i in (1, 2)] == [m["frequency"] for m in several["modes"]]


# --- reproducible ------------------------------------------------------------------------


def test_each_partition_draws_from_the_seed_spawned_by_its_index() -> None:
    spec = spec_of(
        FIG, {"k1": "normal(1000, 5%)", "mass": "uniform(1.9, 2.1)"}, samples=5 * 100 + 7, seed=42, partition_size=100
    )
    assert spec.partitions == 6 and spec.size_of(5) == 7
    children = np.random.SeedSequence(42).spawn(6)
    for index, child in enumerate(children):
        k1_stream, mass_stream = child.spawn(2)
        n = spec.size_of(index)
        k1 = 1000 + 50 * np.random.Generator(np.random.PCG64(k1_stream)).standard_normal(n)
        mass = 1.9 + (2.1 - 1.9) * np.random.Generator(np.random.PCG64(mass_stream)).random(n)
        got = draws(spec, index)
        assert np.array_equal(got["k1"], k1) and np.array_equal(got["mass"], mass)


def test_the_order_partitions_come_back_in_changes_no_bit() -> None:
    spec = spec_of(
        FIG, {"k1": "normal(1000, 5%)", "mass": "uniform(1.9, 2.1)"}, samples=2000, seed=9, partition_size=128
    )
    ahead = run(spec, limits=[read_limit("frequency>=4.5 Hz")])

    def backwards(spec, indices):  # type: ignore[no-untyped-def]
        return [partition(spec, i) for i in reversed(indices)]

    behind = run(spec, mapper=backwards, limits=[read_limit("frequency>=4.5 Hz")])
    assert ahead == behind
    assert all(np.array_equal(ahead.values[q], behind.values[q]) for q in ahead.values)


def test_the_partition_size_is_fixed_by_the_system_and_its_parameters() -> None:
    assert (PARTITION, PARTITION_ALONE) == (16384, 256)
    spec = spec_of(FIG, {"k1": "normal(1000, 5%)"}, samples=40_000, seed=1)
    assert spec.partition_size == PARTITION and spec.partitions == 3 and spec.size_of(2) == 40_000 - 2 * 16384
    rod = "kind: compound\nmass: 3\npivot_to_cm: 0.5\ninertia_cm: 0.25\n"
    assert spec_of(rod, {"pivot_to_cm": "5%"}, samples=1000).partition_size == PARTITION_ALONE
    assert spec_of(chain(10), {"k0": "5%"}, samples=1000).partition_size == PARTITION
    assert spec_of(chain(11), {"k0": "5%"}, samples=1000).partition_size == PARTITION_ALONE


# --- limits --------------------------------------------------------------------------------


def test_the_share_outside_each_limit_is_counted_sample_by_sample() -> None:
    spec = spec_of(
        FIG, {"k1": "normal(1000, 5%)", "mass": "uniform(1.9, 2.1)"}, samples=5000, seed=2, partition_size=512
    )
    limits = [read_limit(t) for t in ("frequency>=4.45 Hz", "frequency < 270 rpm", "keq>1.59 kN/m", "period<=0.2225 s")]
    summary = run(spec, limits=limits)
    f, keq, period = (summary.values[q] for q in ("frequency", "keq", "period"))
    ok = [f >= 4.45, f < 4.5, keq > 1590, period <= 0.2225]
    assert [share for _, share in summary.limits] == [np.count_nonzero(~x) / 5000 for x in ok]
    (freq,) = [x for x in summary.figures if x.quantity == "frequency"]
    assert freq.outside == np.count_nonzero(~(ok[0] & ok[1])) / 5000
    assert summary.outside == np.count_nonzero(~(ok[0] & ok[1] & ok[2] & ok[3])) / 5000
    assert [x.outside for x in summary.figures if x.quantity == "omega"] == [None]


# --- distributions and their messages ---------------------------------------------------------


def test_distributions_read_with_units_and_percentages() -> None:
    assert read_distribution("normal(1000, 5%)").si("stiffness").args == (1000.0, 50.0)
    assert read_distribution("normal(1 kN/m, 50 N/m)").si("stiffness").args == (1000.0, 50.0)
    assert read_distribution("uniform(1.9, 2.1) kg").si("mass").args == (1.9, 2.1)
    assert read_distribution("uniform(1900 g, 2.1)").si("mass").args == pytest.approx((1.9, 2.1), rel=1e-15)
    assert read_distribution("lognormal(1000, 5%)").si("stiffness").args == (1000.0, 0.05)
    assert read_distribution("triangular(1, 2, 4) kN/m").si("stiffness").args == (1000.0, 2000.0, 4000.0)
    assert read_distribution("±10%").si("mass", 2.0).args == (2.0, 0.2)
    assert read_distribution(" 5% ").si("stiffness", 300.0).args == (300.0, 15.0)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "gauss(1, 2)",
            "unknown distribution 'gauss'; a distribution is normal(mean, sd or %), lognormal(median, %), "
            "uniform(low, high) or triangular(low, mode, high) (a unit with each number, or one after the brackets), "
            "or a bare % such as 5%; got 'gauss(1, 2)'",
        ),
        ("normal(1000)", "normal(mean, sd) takes 2 arguments, got 1: 'normal(1000)'"),
        ("normal(1000, x)", "normal(1000, x): the sd must be a number (with a unit, or %), got 'x'"),
        ("normal(1000, -5%)", "normal(1000, -5%): the standard deviation must be at least 0"),
        ("uniform(2, 1)", "uniform(2, 1): the low end must not be above the high end"),
        ("triangular(1, 5, 4)", "triangular(1, 5, 4): low ≤ mode ≤ high"),
        (
            "lognormal(1000, 50)",
            "lognormal(1000, 50): a lognormal's spread is a percentage, the standard deviation of the logarithm: lognormal(1000, 5%) has σ(ln k) = 0.05",
        ),
        ("uniform(1%, 2)", "uniform(1%, 2): the low cannot be a percentage"),
        ("normal(1 kg, 5%)", "normal(1 kg, 5%): expected a stiffness (force/length), got mass ('1 kg')"),
        ("normal(2.5 kg, 5%)", "normal(2.5 kg, 5%): expected a stiffness (force/length), got mass ('2.5 kg')"),
    ],
)
def test_a_distribution_that_cannot_be_read_says_why(text: str, message: str) -> None:
    with pytest.raises(InputError) as caught:
        read_distribution(text).si("stiffness")
    assert caught.value.message == message


def test_a_spread_reaching_below_zero_fails_the_study_saying_how_often() -> None:
    spec = spec_of(FIG, {"k1": "normal(1000, 40%)"}, samples=20_000, seed=4)
    with pytest.raises(StudyError) as caught:
        run(spec)
    negative = sum(int(np.count_nonzero(draws(spec, i)["k1"] <= 0)) for i in range(spec.partitions))
    assert negative > 0
    assert caught.value.message == (
        f"k1: {negative:,} of 20,000 samples of normal(1000, 40%) are not positive finite numbers, as k1 must be: "
        "a lognormal, or a narrower spread, keeps every sample positive"
    )


def test_samples_a_rebuild_refuses_fail_the_study_with_the_first_message() -> None:
    hollow = "kind: torsional\ninertia: 0.01\nsprings:\n  - {name: s, between: [ground, mass], shaft: {G: 80e9, d: 0.01, d_inner: 0.008, length: 0.5}}\n"
    spec = spec_of(hollow, {"s.shaft.d_inner": "uniform(0.008, 0.0101)"}, samples=200, seed=1, partition_size=64)
    with pytest.raises(StudyError) as caught:
        run(spec)
    bad = [
        (i * 64 + j)
        for i in range(spec.partitions)
        for j, d in enumerate(draws(spec, i)["s.shaft.d_inner"])
        if d >= 0.01
    ]
    assert caught.value.message == (
        f"{len(bad)} of 200 samples cannot be solved; the first (sample {bad[0]}): the inner diameter must be less than d = 0.01"
    )


def test_one_part_varied_twice_is_refused() -> None:
    shaft = "kind: torsional\ninertia: 0.01\nsprings:\n  - {name: k1, between: [ground, mass], shaft: {G: 80e9, d: 0.01, length: 0.5}}\n"
    with pytest.raises(InputError) as caught:
        prepared(spec_of(shaft, {"k1": "5%", "k1.shaft.d": "1%"}, samples=10))
    assert caught.value.message == "k1.shaft.d and k1 are the same part of the system: vary one of them"
    weighed = "weight: 100\nsprings: [[ground, mass, 1000]]\n"
    with pytest.raises(InputError) as caught:
        prepared(spec_of(weighed, {"mass": "5%", "weight": "1%"}, samples=10))
    assert caught.value.message == "mass and weight say the same thing: vary one of them"


# --- the command ---------------------------------------------------------------------------


def study(*args: str) -> object:
    return runner.invoke(app, ["study", *args])


def test_the_command_writes_json_csv_and_a_table() -> None:
    common = [
        "examples/fig-2-8.yaml",
        "--vary",
        "k1=normal(1000, 5%)",
        "--vary",
        "mass=uniform(1.9, 2.1)",
        "-n",
        "20000",
        "--seed",
        "7",
    ]
    done = study(*common, "-f", "json", "--limit", "frequency>=4.4 Hz", "--percentiles", "1,50,99")
    assert done.exit_code == 0, done.stderr
    (obj,) = json.loads(done.stdout)
    assert obj["samples"] == 20000 and obj["seed"] == 7 and obj["evaluation"] == "vectorised"
    assert set(obj["quantities"]) == {"keq", "omega", "frequency", "period"}
    f = obj["quantities"]["frequency"]
    assert set(f) == {"mean", "std", "min", "max", "percentiles", "outside", "variance_share"}
    assert list(f["percentiles"]) == ["1", "50", "99"] and set(f["variance_share"]) == {"k1", "mass"}
    assert obj["limits"] == [
        {"limit": "frequency>=4.4 Hz", "quantity": "frequency", "operator": ">=", "value": 4.4, "outside": f["outside"]}
    ]
    assert obj["outside"] == f["outside"] and 0 < f["outside"] < 0.1
    assert (
        obj["parameters"]["k1"]["distribution"] == "normal(1000, 5%)" and obj["parameters"]["k1"]["nominal"] == 1000.0
    )
    rows = list(csv.DictReader(io.StringIO(study(*common, "-f", "csv").stdout)))
    assert [r["quantity"] for r in rows] == ["keq", "omega", "frequency", "period"]
    assert list(rows[0]) == [
        "name",
        "quantity",
        "unit",
        "mean",
        "std",
        "min",
        "p5",
        "p50",
        "p95",
        "max",
        "outside",
        "share_k1",
        "share_mass",
    ]
    assert float(rows[2]["mean"]) == f["mean"] and rows[2]["unit"] == "Hz"
    table = study(*common)
    assert table.exit_code == 0 and "frequency" in table.stdout and "share_mass" in table.stdout


def test_a_fresh_seed_is_said_where_the_output_does_not_say_it() -> None:
    common = ["examples/fig-2-8.yaml", "--vary", "k1=5%", "-n", "100"]
    for fmt in ("table", "csv"):
        done = study(*common, "-f", fmt)
        seed = done.stderr.split()[3]
        assert done.exit_code == 0
        assert done.stderr == f"springnet: note: seed {seed} (--seed {seed} draws these samples again)\n"
        again = study(*common, "-f", fmt, "--seed", seed)
        assert again.stdout == done.stdout and again.stderr == ""
    done = study(*common, "-f", "json")
    assert done.stderr == "" and json.loads(done.stdout)[0]["seed"] >= 0


def test_a_torsional_studys_json_says_its_kind_and_percentiles_keep_their_digits() -> None:
    done = study(
        "examples/torsional.yaml",
        "--vary",
        "shaft.shaft.d=1%",
        "--system",
        "disc-on-shaft",
        "-n",
        "500",
        "--seed",
        "1",
        "-f",
        "json",
        "--percentiles",
        "2.5,50,99.99,12.3456789",
    )
    (obj,) = json.loads(done.stdout)
    assert obj["kind"] == "torsional" and obj["evaluation"] == "vectorised"
    assert list(obj["quantities"]["keq"]["percentiles"]) == ["2.5", "50", "99.99", "12.3456789"]
    (fig,) = json.loads(study("examples/fig-2-8.yaml", "--vary", "k1=5%", "-n", "10", "-f", "json").stdout)
    assert "kind" not in fig  # (translational, as solve's JSON leaves it out)
    rows = list(
        csv.DictReader(
            io.StringIO(
                study(
                    "examples/fig-2-8.yaml",
                    "--vary",
                    "k1=5%",
                    "-n",
                    "10",
                    "--seed",
                    "1",
                    "-f",
                    "csv",
                    "--percentiles",
                    "12.3456789",
                ).stdout
            )
        )
    )
    assert "p12.3456789" in rows[0]


def test_output_units_apply_to_the_figures_and_the_limits() -> None:
    common = ["examples/fig-2-8.yaml", "--vary", "k1=normal(1000, 5%)", "-n", "5000", "--seed", "7", "-f", "json"]
    (si,) = json.loads(study(*common, "--limit", "frequency>=270 rpm").stdout)
    (rpm,) = json.loads(
        study(*common, "--limit", "frequency>=270 rpm", "--frequency-unit", "rpm", "--stiffness-unit", "kN/m").stdout
    )
    assert rpm["units"]["frequency"] == "rpm" and rpm["units"]["keq"] == "kN/m" and rpm["units"]["k1"] == "kN/m"
    assert rpm["quantities"]["frequency"]["mean"] == pytest.approx(
        si["quantities"]["frequency"]["mean"] * 60, rel=1e-14
    )
    assert rpm["limits"][0]["value"] == pytest.approx(270) and si["limits"][0]["value"] == pytest.approx(4.5)
    assert rpm["parameters"]["k1"]["nominal"] == pytest.approx(1.0)
    assert rpm["quantities"]["frequency"]["outside"] == si["quantities"]["frequency"]["outside"]


def test_the_same_seed_gives_the_same_bytes_and_another_seed_others() -> None:
    common = ["examples/fig-2-8.yaml", "--vary", "k1=normal(1000, 5%)", "-n", "40000", "-f", "json"]
    assert study(*common, "--seed", "3").stdout == study(*common, "--seed", "3").stdout
    assert study(*common, "--seed", "3").stdout != study(*common, "--seed", "4").stdout
    (unseeded,) = json.loads(study(*common).stdout)  # a fresh seed, and said
    (again,) = json.loads(study(*common, "--seed", str(unseeded["seed"])).stdout)
    assert again == unseeded


def test_tolerances_in_the_file(tmp_path: Path) -> None:
    done = study("examples/tolerances.yaml", "-n", "20000", "--seed", "1", "-f", "json", "--limit", "frequency>=12 Hz")
    assert done.exit_code == 0, done.stderr
    (obj,) = json.loads(done.stdout)
    params = obj["parameters"]
    assert params["front-left"]["distribution"] == "10%" and params["front-left"]["nominal"] == 150_000.0
    assert params["mass"]["distribution"] == "uniform(95 kg, 105 kg)"
    assert params["front-left"]["std"] == pytest.approx(15_000, rel=0.03)
    assert "damping_ratio" in obj["quantities"] and 0.05 < obj["outside"] < 0.6
    # --vary takes a tolerance's place, and adds to them
    (swapped,) = json.loads(
        study(
            "examples/tolerances.yaml",
            "-n",
            "2000",
            "--seed",
            "1",
            "-f",
            "json",
            "--vary",
            "mass=normal(100 kg, 0%)",
            "--vary",
            "c1=5%",
        ).stdout
    )
    assert swapped["parameters"]["mass"]["std"] == 0.0 and list(swapped["parameters"])[-1] == "c1"


def test_bad_tolerances_are_errors_at_their_line(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text("mass: 1\nsprings: [[ground, mass, 100]]\ntolerances:\n  k1: 5%\n  mass: gauss(1, 2)\n")
    done = runner.invoke(app, ["solve", str(path)])
    assert done.exit_code == 1
    assert done.stderr.startswith(f"{path}:5: tolerances.mass: unknown distribution 'gauss'")
    path.write_text("mass: 1\nsprings: [[ground, mass, 100]]\ntolerances:\n  k1: 5%\n  k9: 5%\n")
    assert runner.invoke(app, ["solve", str(path)]).exit_code == 0  # a name is the study's to resolve
    done = study(str(path), "-n", "10")
    assert done.exit_code == 1
    assert (
        done.stderr
        == f"{path}:5: {path.name.removesuffix('.yaml')}#1: tolerances.k9: no parameter 'k9' to vary; it has: mass, gravity, k1 (or the path of any number in it, such as springs[0].k)\n"
    )
    path.write_text("mass: 1\nsprings: [[ground, mass, 100]]\ntolerances:\n  k1: normal(1 kg, 5%)\n")
    assert (
        study(str(path), "-n", "10").stderr
        == f"{path}:4: t#1: tolerances.k1: normal(1 kg, 5%): expected a stiffness (force/length), got mass ('1 kg')\n"
    )
    path.write_text("mass: 1\nsprings: [[ground, mass, 100]]\ntolerances: 5%\n")
    assert (
        runner.invoke(app, ["solve", str(path)]).stderr
        == f"{path}:3: tolerances: tolerances are a mapping of parameters to spreads, got '5%'\n"
    )


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--vary", "k1"], "--vary PARAMETER=DISTRIBUTION, e.g. --vary 'k1=normal(1000, 5%)', got 'k1'"),
        (["--vary", "k1=normal(1, 2, 3)"], "normal(mean, sd) takes 2 arguments, got 3"),
        (["--vary", "k1=5%", "--limit", "frequency=12"], "a limit is QUANTITY>=VALUE"),
        (["--vary", "k1=5%", "--percentiles", "5,150"], "a percentile is from 0 to 100, got 150"),
        (["--vary", "k1=5%", "-n", "0"], "0 is not in the range"),
        (["--vary", "k1=5%", "--vary", "k1=10%"], "Invalid value for '--vary': k1 is given twice: vary it once"),
    ],
)
def test_usage_errors(args: list[str], message: str) -> None:
    done = study("examples/fig-2-8.yaml", *args)
    assert done.exit_code == 2
    assert message in " ".join(done.stderr.replace("│", " ").split())


def test_a_limit_on_a_figure_the_system_lacks_and_a_missing_parameter_fail_that_system() -> None:
    done = study("examples/fig-2-8.yaml", "--vary", "k1=5%", "--limit", "damping_ratio>0.1", "-n", "100")
    assert done.exit_code == 1
    assert (
        done.stderr
        == "examples/fig-2-8.yaml:4: fig-2-8: --limit damping_ratio>0.1: there is no damping_ratio; a study gives keq, omega, frequency, period\n"
    )
    done = study("examples/fig-2-8.yaml", "--vary", "k1=5%", "--limit", "freq>=12 Hz", "-n", "100")
    assert (
        done.stderr
        == "examples/fig-2-8.yaml:4: fig-2-8: --limit freq>=12 Hz: there is no freq; a study gives keq, omega, frequency, period\n"
    )
    done = study("examples/fig-2-8.yaml", "--vary", "k1=5%", "--limit", "frequency>=12 kg", "-n", "100")
    assert done.exit_code == 1
    assert (
        done.stderr
        == "examples/fig-2-8.yaml:4: fig-2-8: --limit frequency>=12 kg: expected a frequency (cycles/time), got mass ('12 kg')\n"
    )
    done = study("examples/fig-2-8.yaml", "--vary", "k1=lognormal(1000, 50)", "-n", "100")
    assert done.exit_code == 1
    assert done.stderr == (
        "examples/fig-2-8.yaml:4: fig-2-8: --vary k1: lognormal(1000, 50): a lognormal's spread "
        "is a percentage, the standard deviation of the logarithm: lognormal(1000, 5%) has σ(ln k) = 0.05\n"
    )
    done = study("examples/fig-2-8.yaml", "--vary", "mass=normal(2 N/m, 5%)", "-n", "100")
    assert done.stderr == (
        "examples/fig-2-8.yaml:4: fig-2-8: --vary mass: normal(2 N/m, 5%): expected a mass, "
        "got force/length (a stiffness) ('2 N/m')\n"
    )
    done = study("examples/fig-2-8.yaml", "-n", "100")
    assert done.exit_code == 1
    assert (
        done.stderr
        == "examples/fig-2-8.yaml:4: fig-2-8: nothing to vary: give --vary PARAMETER=DISTRIBUTION, or tolerances: in the file\n"
    )


def test_the_histogram_is_drawn(tmp_path: Path) -> None:
    picture = tmp_path / "h.png"
    done = study(
        "examples/tolerances.yaml",
        "-n",
        "3000",
        "--seed",
        "1",
        "--limit",
        "frequency>=12 Hz",
        "--limit",
        "damping_ratio>0.03",
        "-o",
        str(picture),
    )
    assert done.exit_code == 0, done.stderr
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"wrote {picture}" in done.stderr


def test_an_unreachable_scheduler_is_one_line_and_exit_1() -> None:
    pytest.importorskip("distributed")
    import socket

    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    done = study("examples/fig-2-8.yaml", "--vary", "k1=5%", "-n", "100", "--scheduler", f"tcp://127.0.0.1:{port}")
    assert done.exit_code == 1
    assert done.stderr == f"springnet: cannot reach the Dask scheduler at tcp://127.0.0.1:{port}: Connection refused\n"
    done = study("examples/fig-2-8.yaml", "--vary", "k1=5%", "-n", "100", "--scheduler", "nowhere")
    assert done.exit_code == 1
    assert (
        done.stderr
        == "springnet: --scheduler nowhere: not local, processes, an address (tcp://host:8786) or a scheduler file that exists\n"
    )


def test_a_study_without_dask_says_which_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    import springnet.extras

    real = springnet.extras.importlib.import_module

    def missing(name: str):  # type: ignore[no-untyped-def]
        if name == "distributed":
            raise ImportError(name)
        return real(name)

    monkeypatch.setattr(springnet.extras.importlib, "import_module", missing)
    done = study("examples/fig-2-8.yaml", "--vary", "k1=5%", "-n", "100", "--scheduler", "processes")
    assert done.exit_code == 1
    assert (
        done.stderr
        == "springnet: --scheduler needs dask's distributed, which is not installed: pip install 'springnet[dask]'\n"
    )


def test_load_keeps_tolerances_out_of_the_system() -> None:
    (system,) = load((ROOT / "examples" / "tolerances.yaml").read_text())
    assert system.name == "mounted-machine" and len(system.springs) == 4


def test_solve_on_an_unreachable_scheduler_is_one_line_and_exit_1() -> None:
    pytest.importorskip("distributed")
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    done = runner.invoke(
        app, ["solve", "examples/batch.yaml", "-f", "ndjson", "--scheduler", f"tcp://127.0.0.1:{port}"]
    )
    assert done.exit_code == 1 and done.stdout == ""
    assert done.stderr == f"springnet: cannot reach the Dask scheduler at tcp://127.0.0.1:{port}: Connection refused\n"
