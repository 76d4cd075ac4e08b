"""Several masses: loading, condensation to the mass nodes, and modes, against oracles
worked out here (a dense Laplacian and its Schur complement, closed forms)."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from springnet import Failure, solve_text
from springnet.condense import condense
from springnet.loader import load
from springnet.model import ModalResult, MultiMass, System

TWO_STOREY = """\
name: two-storey
masses: {floor1: 2000, floor2: "1.5 t"}
springs:
  - [ground, floor1, 4.0e6]
  - [floor1, floor2, 2.0e6]
dampers: [[ground, floor1, 8000]]
initial: {floor2: {x0: 0.01}}
"""


def messages(text: str) -> list[str]:
    return [str(o.error) for o in solve_text(textwrap.dedent(text), "m.yaml") if isinstance(o, Failure)]


def test_two_storey_loads_as_written() -> None:
    (system,) = load(TWO_STOREY, "t.yaml")
    assert isinstance(system, MultiMass)
    assert system.masses == (("floor1", 2000.0), ("floor2", 1500.0))
    assert system.initial == (("floor2", 0.01, 0.0),)
    assert system.mass == 3500.0


def test_one_entry_of_masses_is_the_one_mass_system() -> None:
    one = "masses: {cart: 2}\nsprings: [[cart, ground, 100]]\ninitial: {cart: {x0: 0.1}}\n"
    same = "mass: {value: 2, at: cart}\nsprings: [[cart, ground, 100]]\ninitial: {x0: 0.1}\n"
    (a,), (b,) = load(one, "f.yaml"), load(same, "f.yaml")
    assert isinstance(a, System) and a == b
    (flat,) = load("masses: {cart: 2}\nsprings: [[cart, ground, 100]]\ninitial: {x0: 0.1}\n", "f.yaml")
    assert flat == b


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "masses: {a: 1, ground: 2}\nsprings: [[a, ground, 1]]\n",
            "m.yaml:1: masses.ground: node 'ground' holds a mass and is also a support: "
            "a mass fixed to the ground cannot move",
        ),
        (
            "masses: {a: 1, b: 2}\nsprings: [[a, ground, 1]]\n",
            "m.yaml:1: masses.b: no spring touches node 'b': a mass must sit on the network",
        ),
        (
            "masses:\n  a: 1\n  b: -2\nsprings: [[a, ground, 1], [a, b, 1]]\n",
            "m.yaml:3: masses.b: mass must be a positive finite number, got -2",
        ),
        (
            "masses:\n  a: 1\n  b: 0\nsprings: [[a, ground, 1], [a, b, 1]]\n",
            "m.yaml:3: masses.b: mass must be a positive finite number, got 0",
        ),
        (
            "mass: 1\nmasses: {a: 1, b: 2}\nsprings: [[a, ground, 1], [a, b, 1]]\n",
            "m.yaml:1: mass: give 'mass' or 'masses', not both",
        ),
        (
            "masses: {a: 1, b: 2}\nsprings: [[a, ground, 1], [a, b, 1]]\ninitial:\n  c: {x0: 1}\n",
            "m.yaml:4: initial.c: node 'c' holds no mass: initial conditions are given for mass nodes (a, b)",
        ),
        (
            "masses: {a: 1, b: 2}\nsprings: [[a, ground, 1], [a, b, 1]]\ninitial: {x0: 1}\n",
            "m.yaml:3: initial: give initial conditions for each mass node, e.g. {b: {x0: 0.01}}",
        ),
        (
            "masses: []\nsprings: [[a, ground, 1]]\n",
            "m.yaml:1: masses: masses maps each mass node to its mass, e.g. {floor1: 2000, floor2: 1.5 t}, got a list",
        ),
        (
            "masses: {a: 1, b: 2}\nsprings: [[a, ground, 1], [a, b, 1]]\ndamping: {modal: -0.1}\n",
            "m.yaml:3: damping.modal: a damping ratio must not be negative, got -0.1",
        ),
        (
            "masses: {a: 1, b: 2}\nsprings: [[a, ground, 1], [a, b, 1]]\ndamping: {viscous: 1}\n",
            "m.yaml:3: damping.viscous: unknown key; expected one of modal, rayleigh",
        ),
        (
            "masses: {a: 1, b: 2}\nsprings: [[a, ground, 1], [a, x, 1], [x, b, 1]]\ndampers: [[x, ground, 1]]\n",
            "m.yaml:3: dampers[0]: damper c1 ends at massless node 'x': with several masses, a damper joins "
            "mass nodes or a support",
        ),
        (
            "mass: 1\nsprings: [[mass, ground, 1]]\ndamping: {rayleigh: {alpha: 0.1}}\n",
            "m.yaml:3: damping.rayleigh: Rayleigh damping (C = αM + βK) is for several masses ('masses:'); "
            "one mass takes {ratio: 0.05}, {log_decrement: 0.3} or {amplitude_ratio: 0.5, cycles: 3}, or 'dampers'",
        ),
    ],
)
def test_exact_message(text: str, message: str) -> None:
    assert messages(text) == [message]


def test_a_bad_system_fails_alone_and_the_others_keep_their_numbers() -> None:
    text = TWO_STOREY + "---\nmasses: {a: 1, b: -1}\nsprings: [[a, ground, 1], [a, b, 1]]\n---\n" + TWO_STOREY
    outcomes = list(solve_text(text, "b.yaml"))
    assert [o.source for o in outcomes] == ["b.yaml#1", "b.yaml#2", "b.yaml#3"]
    assert [o.ok for o in outcomes] == [True, False, True]


# --- condensation, against a Schur complement written here ------------------------------


def dense_condensed(
    springs: list[tuple[str, str, float]], masses: list[str], ground: str = "ground"
) -> tuple[np.ndarray, list[str]]:
    """K between the masses: the full Laplacian, the support's row and column struck out,
    the massless nodes that reach a mass eliminated by a dense solve."""
    nodes = sorted({n for a, b, _ in springs for n in (a, b)} - {ground})
    # Massless parts that touch no mass carry nothing: keep the nodes connected to a mass.
    reach = set(masses)
    changed = True
    while changed:
        changed = False
        for a, b, _ in springs:
            for p, q in ((a, b), (b, a)):
                if p in reach and q != ground and q not in reach:
                    reach.add(q)
                    changed = True
    nodes = [n for n in nodes if n in reach]
    order = masses + [n for n in nodes if n not in masses]
    at = {n: i for i, n in enumerate(order)}
    full = np.zeros((len(order), len(order)))
    for a, b, k in springs:
        i, j = at.get(a), at.get(b)
        if a not in at and a != ground or b not in at and b != ground:
            continue
        for p, q in ((i, j), (j, i)):
            if p is not None:
                full[p, p] += k
                if q is not None:
                    full[p, q] -= k
    n = len(masses)
    kmm, kms, kss = full[:n, :n], full[:n, n:], full[n:, n:]
    if kss.size:
        return kmm - kms @ np.linalg.solve(kss, kms.T), order
    return kmm, order


@st.composite
def several(draw: st.DrawFn) -> tuple[list[tuple[str, str, float]], list[str]]:
    n_mass = draw(st.integers(2, 8))
    n_free = draw(st.integers(0, 6))
    masses = [f"m{i}" for i in range(n_mass)]
    nodes = masses + [f"n{i}" for i in range(n_free)] + ["ground"]
    springs = []
    # A path through every node keeps each mass on the network, and grounded.
    for a, b in zip(nodes, nodes[1:], strict=False):
        springs.append((a, b, draw(st.floats(0.1, 1e3))))
    extra = draw(st.lists(st.tuples(st.sampled_from(nodes), st.sampled_from(nodes), st.floats(0.1, 1e3)), max_size=12))
    springs += [(a, b, k) for a, b, k in extra if a != b]
    return springs, masses


def yaml_of(springs: list[tuple[str, str, float]], masses: dict[str, float]) -> str:
    lines = ["masses: {" + ", ".join(f"{n}: {m!r}" for n, m in masses.items()) + "}", "springs:"]
    lines += [f"  - [{a}, {b}, {k!r}]" for a, b, k in springs]
    return "\n".join(lines) + "\n"


@settings(max_examples=150, deadline=None)
@given(several())
def test_condensed_stiffness_is_the_schur_complement(net: tuple[list[tuple[str, str, float]], list[str]]) -> None:
    springs, masses = net
    (system,) = load(yaml_of(springs, dict.fromkeys(masses, 1.0)), "r.yaml")
    assert isinstance(system, MultiMass)
    got = condense(system).stiffness.toarray()
    expected, _ = dense_condensed(springs, masses)
    assert np.allclose(got, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


def test_rules_leave_steps_and_a_star_is_condensed() -> None:
    text = textwrap.dedent(
        """\
        masses: {floor1: 2000, floor2: 1500}
        springs:
          - [ground, floor1, 4.0e6]
          - [floor1, floor2, 2.0e6]
          - [floor2, a, 1e6]
          - [a, ground, 1e6]
          - [a, b, 5]
          - [floor1, c, 1]
          - [c, floor2, 1]
          - [c, ground, 1]
        """
    )
    (system,) = load(text, "s.yaml")
    assert isinstance(system, MultiMass)
    c = condense(system)
    assert [(s.rule, s.springs) for s in c.steps] == [
        ("dead-end", ("k5",)),
        ("series", ("k3", "k4")),
        ("nodal", ("k6", "k7", "k8")),
    ]
    assert c.unused == ("k5",)
    third = 1.0 / 3.0  # the star of three unit springs is a triangle of 1/3 each
    expected = [[4e6 + 2e6 + 2 * third, -2e6 - third], [-2e6 - third, 2e6 + 5e5 + 2 * third]]
    assert np.allclose(c.stiffness.toarray(), expected, rtol=1e-12)


# --- modes, end to end from YAML ---------------------------------------------------------


def chain_text(n: int, k: float, m: float) -> str:
    names = [f"m{i}" for i in range(1, n + 1)]
    springs = [("ground", names[0], k)] + [(a, b, k) for a, b in zip(names, names[1:], strict=False)]
    return yaml_of(springs, dict.fromkeys(names, m))


@pytest.mark.parametrize("n", [2, 3, 7, 40])
def test_fixed_free_chain_has_the_closed_form_frequencies(n: int) -> None:
    k, m = 1234.5, 0.75
    (result,) = solve_text(chain_text(n, k, m), "c.yaml")
    assert isinstance(result, ModalResult)
    got = [mode.omega for mode in result.modes.modes]
    expected = [2 * math.sqrt(k / m) * math.sin((2 * r - 1) * math.pi / (2 * (2 * n + 1))) for r in range(1, n + 1)]
    assert got == pytest.approx(expected, rel=1e-9)
    assert result.to_dict()["omega"] == pytest.approx(expected[0], rel=1e-12)
    # Grounded: the effective masses add up to the whole mass.
    assert math.fsum(mode.effective_mass for mode in result.modes.modes) == pytest.approx(n * m, rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(several(), st.lists(st.floats(0.1, 100.0), min_size=8, max_size=8))
def test_frequencies_match_a_dense_eigensolve_written_here(
    net: tuple[list[tuple[str, str, float]], list[str]], weights: list[float]
) -> None:
    springs, masses = net
    mass = dict(zip(masses, weights, strict=False))
    (result,) = solve_text(yaml_of(springs, mass), "r.yaml")
    assert isinstance(result, ModalResult), result
    K, _ = dense_condensed(springs, masses)
    root = np.diag(1.0 / np.sqrt([mass[n] for n in masses]))
    expected = np.sqrt(np.clip(np.linalg.eigvalsh(root @ K @ root), 0.0, None))
    got = np.array([mode.omega for mode in result.modes.modes])
    assert np.allclose(got, expected, rtol=1e-9, atol=1e-9 * expected.max())


def test_a_free_free_pair_has_a_rigid_body_mode_carrying_all_the_mass() -> None:
    (result,) = solve_text("masses: {a: 1, b: 3}\nground: [g]\nsprings: [[a, b, 12]]\n", "f.yaml")
    assert isinstance(result, ModalResult)
    rigid, elastic = result.modes.modes
    assert rigid.omega == 0.0 and rigid.rigid and rigid.effective_mass == pytest.approx(4.0)
    assert elastic.omega == pytest.approx(math.sqrt(12 * (1 / 1 + 1 / 3)), rel=1e-12)
    data = result.to_dict()
    assert data["omega"] == pytest.approx(elastic.omega) and data["modes"][0]["period"] is None
    assert "rigid-body" in data["notes"][0]


def test_non_proportional_damping_gives_the_complex_modes() -> None:
    """M = I, K = [[2, −1], [−1, 6]], C = [[0.3, −0.02], [−0.02, 0.1]] (the issue's check):
    springs 1 to ground at a, 1 between, 5 to ground at b; dampers likewise."""
    text = textwrap.dedent(
        """\
        masses: {a: 1, b: 1}
        springs: [[a, ground, 1], [a, b, 1], [b, ground, 5]]
        dampers: [[a, ground, 0.28], [a, b, 0.02], [b, ground, 0.08]]
        """
    )
    (result,) = solve_text(text, "d.yaml")
    assert isinstance(result, ModalResult)
    assert result.modes.damping == "non-proportional"
    first, second = result.modes.modes
    assert (first.natural_omega, second.natural_omega) == pytest.approx((1.328707, 2.49613), abs=1e-5)
    assert (first.damping_ratio, second.damping_ratio) == pytest.approx((0.105665, 0.023878), abs=1e-6)


def test_the_free_motion_satisfies_the_equations_of_motion() -> None:
    from springnet.pipeline import response

    text = TWO_STOREY.replace("initial: {floor2: {x0: 0.01}}", "initial: {floor2: {x0: 0.01}, floor1: {v0: -0.2}}")
    (result,) = solve_text(text, "t.yaml")
    assert isinstance(result, ModalResult)
    motion = response(result, duration=0.5, points=400)
    assert motion.nodes == ("floor1", "floor2")
    K = np.array([[6e6, -2e6], [-2e6, 2e6]])
    C = np.array([[8000.0, 0.0], [0.0, 0.0]])
    M = np.diag([2000.0, 1500.0])
    residual = motion.a @ M + motion.v @ C + motion.x @ K
    assert np.abs(residual).max() <= 1e-8 * np.abs(motion.x @ K).max()
    assert motion.x[0].tolist() == pytest.approx([0.0, 0.01], abs=1e-15)
    assert motion.v[0].tolist() == pytest.approx([-0.2, 0.0], abs=1e-12)
    # The velocity is the derivative of the displacement (central differences).
    dt = motion.t[1] - motion.t[0]
    assert np.allclose((motion.x[2:] - motion.x[:-2]) / (2 * dt), motion.v[1:-1], rtol=1e-3, atol=1e-3 * 0.2)


def test_modal_and_rayleigh_damping_models() -> None:
    base = "masses: {a: 1, b: 2}\nsprings: [[a, ground, 100], [a, b, 50]]\n"
    (modal,) = solve_text(base + "damping: {modal: 0.02}\n", "m.yaml")
    assert isinstance(modal, ModalResult)
    assert [m.damping_ratio for m in modal.modes.modes] == pytest.approx([0.02, 0.02], rel=1e-12)
    (band,) = solve_text(base + "damping: {rayleigh: {ratio: 0.05, between: [1 Hz, 2 Hz]}}\n", "r.yaml")
    assert isinstance(band, ModalResult)
    alpha, beta = 2 * 0.05 * (2 * math.pi) * (4 * math.pi) / (6 * math.pi), 2 * 0.05 / (6 * math.pi)
    for mode in band.modes.modes:
        assert mode.damping_ratio == pytest.approx(alpha / (2 * mode.omega) + beta * mode.omega / 2, rel=1e-9)
