"""Spring loads and sensitivities: statics and finite differences as the oracles."""

from __future__ import annotations

import math
from collections import defaultdict

import pytest
from hypothesis import given, settings
from strategies import networks
from test_reduce import make, random_graphs

from springnet import Spring, System, solve_system
from springnet.pipeline import Options

LOADS = Options(loads=True)


def check_statics(system: System) -> None:
    r = solve_system(system, LOADS)
    loads = r.loads
    supports = set(system.ground)
    # The mass moves F / keq.
    assert loads.displacement == pytest.approx(system.force / r.reduction.keq, rel=1e-9)
    # Forces balance at every node but the mass (where F acts) and the supports.
    net: dict[str, float] = defaultdict(float)
    scale = abs(system.force)
    for s in loads.springs:
        if s.force is None:
            continue
        a, b = s.between
        net[a] += s.force  # a spring in tension pulls its ends towards each other
        net[b] -= s.force
    for node, total in net.items():
        if node in supports:
            continue
        expected = -system.force if node == system.mass_node else 0.0
        assert total == pytest.approx(expected, abs=1e-9 * scale), node
    # Energies add up to the work of the force, and the shares to one.
    energy = math.fsum(s.energy for s in loads.springs)
    assert energy == pytest.approx(0.5 * system.force * loads.displacement, rel=1e-9)
    assert math.fsum(s.energy_share for s in loads.springs) == pytest.approx(1.0, rel=1e-12)
    for s in loads.springs:
        assert s.force is None or s.force == pytest.approx(s.k * s.deflection, rel=1e-12, abs=1e-300)


@settings(max_examples=150, deadline=None)
@given(networks())
def test_statics_on_series_parallel_networks(net: tuple) -> None:
    springs, supports, _ = net
    check_statics(make(springs, ground=tuple(supports)))


@settings(max_examples=150, deadline=None)
@given(random_graphs())
def test_statics_on_any_network(springs: list) -> None:
    check_statics(make(springs))


def frequency(system: System, name: str, k: float) -> float:
    springs = tuple(s._replace(k=k) if s.name == name else s for s in system.springs)
    return solve_system(System(name="t", mass=system.mass, springs=springs, ground=system.ground)).oscillation.frequency


@settings(max_examples=60, deadline=None)
@given(random_graphs())
def test_sensitivity_matches_a_central_difference(springs: list) -> None:
    system = make(springs)
    r = solve_system(system, Options(sensitivity=True))
    f = r.oscillation.frequency
    for s in system.springs:
        h = 1e-5 * s.k
        numeric = (frequency(system, s.name, s.k + h) - frequency(system, s.name, s.k - h)) / (2 * h)
        rounding = 50 * 2.2e-16 * f / h  # what the difference quotient can resolve at all
        assert r.loads.sensitivity[s.name] == pytest.approx(numeric, rel=1e-6, abs=rounding)


def test_fig_2_8_loads_by_hand(fig28_text: str) -> None:
    from springnet import load

    (system,) = load(fig28_text)
    r = solve_system(system, LOADS)
    by = {s.name: s for s in r.loads.springs}
    x = 1 / 1600  # the mass moves F/keq under 1 N
    assert r.loads.displacement == pytest.approx(x, rel=1e-15)
    # k1 and k2 share the upper path's stretch equally; k3 stretches by x; k4, k5 shorten by x.
    assert by["k1"].deflection == pytest.approx(x / 2, rel=1e-12)
    assert by["k3"].deflection == pytest.approx(x, rel=1e-12) and by["k3"].force == pytest.approx(500 * x)
    assert by["k4"].deflection == pytest.approx(-x, rel=1e-12)
    # Stiffening k3, k4 or k5 raises f four times as much as k1 or k2 (their deflection is half).
    assert r.loads.sensitivity["k3"] == pytest.approx(4 * r.loads.sensitivity["k1"], rel=1e-12)
    assert [name for name, _ in r.loads.ranked()][:3] == ["k3", "k4", "k5"]


def test_unused_and_rigid_springs() -> None:
    springs = (
        Spring("main", "mass", "a", 100.0),
        Spring("weld", "a", "b", math.inf),
        Spring("leg", "b", "ground", 100.0),
        Spring("tip", "mass", "t", 7.0),
        Spring("far", "x", "y", 7.0),
    )
    r = solve_system(System(name="t", mass=1.0, springs=springs), LOADS)
    by = {s.name: s for s in r.loads.springs}
    assert by["weld"].force is None and by["weld"].deflection == 0.0
    assert by["tip"].deflection == 0.0 and by["far"].energy == 0.0
    assert r.loads.sensitivity["tip"] == r.loads.sensitivity["far"] == r.loads.sensitivity["weld"] == 0.0
    assert by["main"].energy_share == pytest.approx(0.5)


def test_a_negative_force_reverses_every_sign() -> None:
    springs = (Spring("k1", "mass", "n", 3.0), Spring("k2", "n", "ground", 6.0))
    up = solve_system(System(name="t", mass=1.0, springs=springs, force=2.0), LOADS).loads
    down = solve_system(System(name="t", mass=1.0, springs=springs, force=-2.0), LOADS).loads
    assert [s.force for s in down.springs] == [-s.force for s in up.springs]
    assert [s.energy for s in down.springs] == [s.energy for s in up.springs]
