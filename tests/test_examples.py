"""Every file in examples/ runs through the CLI, and its numbers match an independent solve."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from conftest import nodal_keq
from typer.testing import CliRunner

from springnet import EnergySystem, Pendulum, load
from springnet.cli import app
from springnet.model import MultiMass

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").glob("*.yaml"))


def test_there_are_examples() -> None:
    assert len(EXAMPLES) >= 4


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_solves_and_matches_a_nodal_solve(path: Path) -> None:
    result = CliRunner().invoke(app, ["solve", str(path), "--format", "json"])
    assert result.exit_code == 0, result.stderr
    objects = json.loads(result.stdout)
    systems = load(path.read_text(), str(path))
    assert [o["name"] for o in objects] == [s.name for s in systems]
    for obj, system in zip(objects, systems, strict=True):
        if getattr(system, "levers", ()) or getattr(system, "spring_masses", ()):
            continue  # their oracles (a constrained solve, Rayleigh's shape): tests/test_levers.py, test_spring_mass.py
        if isinstance(system, MultiMass):  # K and M assembled here, and a dense eigensolve
            nodes = [n for n, _ in system.masses]
            at = {n: i for i, n in enumerate(nodes)}
            K = np.zeros((len(nodes), len(nodes)))
            for s in system.springs:
                i, j = at.get(s.a), at.get(s.b)
                for p, q in ((i, j), (j, i)):
                    if p is not None:
                        K[p, p] += s.k
                        if q is not None:
                            K[p, q] -= s.k
            root = np.diag([1 / math.sqrt(m) for _, m in system.masses])
            omegas = np.sqrt(np.linalg.eigvalsh(root @ K @ root))
            assert obj["keq"] is None and [m["omega"] for m in obj["modes"]] == pytest.approx(list(omegas), rel=1e-12)
            continue
        if isinstance(system, EnergySystem):  # the energies read by SymPy's own parser, differentiated by mpmath
            assert_energy_oracle(system, obj)
            continue
        if isinstance(system, Pendulum):  # Table 2.2: ω = √(g/l), or √(m·g·r/J) about the pivot
            if system.kind == "pendulum":
                assert obj["omega"] == pytest.approx(math.sqrt(system.gravity / system.length), rel=1e-15)
            else:
                restoring = system.mass * system.gravity * system.pivot_to_cm
                assert obj["omega"] == pytest.approx(math.sqrt(restoring / system.inertia_pivot), rel=1e-15)
            continue
        # A rigid link is, to the oracle, a spring 10^8 times stiffer than the stiffest.
        stiffest = max(s.k for s in system.springs if math.isfinite(s.k))
        springs = [(s.a, s.b, s.k if math.isfinite(s.k) else 1e8 * stiffest) for s in system.springs]
        rigid = len(springs) != sum(math.isfinite(s.k) for s in system.springs)
        expected = nodal_keq(springs, system.mass_node, system.ground)
        assert obj["keq"] == pytest.approx(expected, rel=1e-7 if rigid else 1e-12)
        assert obj["omega"] == pytest.approx(math.sqrt(expected / system.mass), rel=1e-7 if rigid else 1e-12)


def assert_energy_oracle(system: EnergySystem, obj: dict) -> None:
    """K and M at the equilibrium by mpmath's numeric derivatives of T and V as SymPy's
    parse_expr reads the file's texts (trusted text here): not springnet's parser, nor its
    derivatives, nor its root-finding."""
    import mpmath
    import sympy
    from sympy.parsing.sympy_parser import parse_expr

    q, v = sympy.symbols(f"{system.coordinate} {system.coordinate}dot")
    names = {n: sympy.Float(value, 30) for n, value in system.parameters}
    texts = dict(system.texts)
    T, V = (
        sympy.lambdify((q, v), parse_expr(texts[k], local_dict={**names, q.name: q, v.name: v}), "mpmath")
        for k in ("kinetic", "potential")
    )
    with mpmath.workdps(30):
        q0 = mpmath.mpf(obj["equilibrium"])
        K = mpmath.diff(lambda x: V(x, 0), q0, 2)
        M = mpmath.diff(lambda w: T(q0, w), 0, 2)
        assert abs(mpmath.diff(lambda x: V(x, 0), q0)) <= 1e-12 * abs(K) * max(abs(q0), 1e-3)
    assert obj["keq"] == pytest.approx(float(K), rel=1e-12)
    assert obj["inertia" if system.angular else "mass"] == pytest.approx(float(M), rel=1e-12)
    if K > 0:
        assert obj["omega"] == pytest.approx(math.sqrt(float(K / M)), rel=1e-12)
    else:
        assert obj["stable"] is False and obj["omega"] is None


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.name)
def test_example_table_and_check(path: Path) -> None:
    runner = CliRunner()
    assert runner.invoke(app, ["solve", str(path)]).exit_code == 0
    assert runner.invoke(app, ["check", str(path)]).exit_code == 0


def test_textbook_answers() -> None:
    by_name = {}
    for path in EXAMPLES:
        for system_json in json.loads(CliRunner().invoke(app, ["solve", str(path), "-f", "json"]).stdout):
            by_name[system_json["name"]] = system_json
    assert by_name["fig-2-8"]["keq"] == 1600.0  # k1·k2/(k1+k2) + k3 + k4 + k5
    assert by_name["compressor-on-mounts"]["keq"] == 4 * 4.0e5 / 2  # four mounts of two pads in series
    assert by_name["two-in-series"]["keq"] == 100.0 and by_name["two-in-parallel"]["keq"] == 400.0
    assert by_name["with-dead-end"]["unused"] == ["dangling"]
    assert by_name["with-detached-pair"]["unused"] == ["left", "right"]
    # 2 kN/m + 25 lbf/in, and 500 g: the units are converted before anything is solved.
    assert by_name["foot-on-mounts"]["keq"] == pytest.approx(2000 + 25 * 4.4482216152605 / 0.0254, rel=1e-12)
    assert by_name["foot-on-mounts"]["mass"] == 0.5
