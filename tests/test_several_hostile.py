"""Several masses under hostile input: what the loader, the condensation, the eigen-solve and
the free response do with odd keys, extreme numbers and awkward networks, against oracles
written here (a dense Laplacian, its Schur complement, eigh, the state space and expm).

Tests marked ``xfail(strict=True)`` state the behaviour that should happen and does not yet.
"""

from __future__ import annotations

import math
import os
import random
import subprocess
import sys
import textwrap
from typing import Any

import mpmath
import numpy as np
import orjson
import pytest
import scipy.linalg as sl

from springnet import Failure, solve_text
from springnet.errors import SpringnetError
from springnet.model import ModalResult
from springnet.pipeline import Options, response

INF = float("inf")


def outcomes(text: str, options: Options | None = None) -> list[Any]:
    return list(solve_text(textwrap.dedent(text), "f.yaml", options))


def one(text: str, options: Options | None = None) -> Any:
    (outcome,) = outcomes(text, options)
    return outcome


def message(text: str, options: Options | None = None) -> str:
    outcome = one(text, options)
    assert isinstance(outcome, Failure), outcome
    return str(outcome.error)


def non_finite(data: Any, path: str = "") -> list[str]:
    """Every float in ``data`` that JSON cannot hold (orjson writes them as null)."""
    if isinstance(data, dict):
        return [p for k, v in data.items() for p in non_finite(v, f"{path}.{k}")]
    if isinstance(data, list):
        return [p for i, v in enumerate(data) for p in non_finite(v, f"{path}[{i}]")]
    return [path] if isinstance(data, float) and not math.isfinite(data) else []


# --- oracles ------------------------------------------------------------------------------


def condensed(
    masses: dict[str, float], springs: list[tuple[str, str, float]], ground: tuple[str, ...] = ("ground",)
) -> np.ndarray:
    """K between the masses: rigid links merged, the full Laplacian assembled, the massless
    nodes eliminated (least squares: a massless part that reaches nothing is singular)."""
    parent: dict[str, str] = {}

    def find(x: str) -> str:
        while x in parent:
            x = parent[x]
        return x

    def where(n: str) -> str:
        return "⏚" if n in ground else n

    for a, b, k in springs:
        if k == INF:
            ra, rb = find(where(a)), find(where(b))
            if ra != rb:
                if rb == "⏚" or rb in masses:
                    ra, rb = rb, ra
                parent[rb] = ra
    edges = [(find(where(a)), find(where(b)), k) for a, b, k in springs if k != INF]
    edges = [(a, b, k) for a, b, k in edges if a != b]
    others = sorted({n for a, b, _ in edges for n in (a, b)} - set(masses) - {"⏚"})
    order = [*masses, *others]
    at = {n: i for i, n in enumerate(order)}
    full = np.zeros((len(order), len(order)))
    for a, b, k in edges:
        for p, q in ((a, b), (b, a)):
            if p in at:
                full[at[p], at[p]] += k
                if q in at:
                    full[at[p], at[q]] -= k
    n = len(masses)
    kmm, kms, kss = full[:n, :n], full[:n, n:], full[n:, n:]
    if not kss.size:
        return kmm
    return kmm - kms @ np.linalg.lstsq(kss, kms.T, rcond=None)[0]


def random_network(rng: random.Random) -> tuple[dict[str, float], list[tuple[str, str, float]], tuple[str, ...]]:
    nn = rng.randint(2, 9)
    nodes = [f"n{i}" for i in range(nn)] + ["ground", "wall"]
    masses = {m: round(rng.uniform(0.1, 10), 3) for m in rng.sample(nodes[:nn], rng.randint(2, min(5, nn)))}
    springs = []
    for _ in range(rng.randint(len(masses), 3 * nn)):
        a, b = rng.choice(nodes), rng.choice(nodes)
        k = INF if rng.random() < 0.08 else float(rng.choice([rng.randint(1, 100), 10 ** rng.uniform(-3, 6)]))
        springs.append((a, b, k))
    ground = ("ground", "wall") if rng.random() < 0.5 else ("ground",)
    return masses, springs, ground


def network_yaml(masses: dict[str, float], springs: list[tuple[str, str, float]], ground: tuple[str, ...]) -> str:
    lines = ["masses: {" + ", ".join(f"{n}: {m!r}" for n, m in masses.items()) + "}"]
    lines += [f"ground: [{', '.join(ground)}]", "springs:"]
    lines += [f"  - [{a}, {b}, {'rigid' if k == INF else repr(k)}]" for a, b, k in springs]
    return "\n".join(lines) + "\n"


def two_mass_omegas(K: Any, m: tuple[Any, Any]) -> list[float]:
    """The two ω of K φ = ω² M φ, M = diag(m), to 50 digits (mpmath)."""
    mpmath.mp.dps = 50
    a, b, c = K[0][0] / m[0], K[0][1] / mpmath.sqrt(m[0] * m[1]), K[1][1] / m[1]
    root = mpmath.sqrt((a - c) ** 2 + 4 * b * b)
    big = (a + c + root) / 2
    return [float(mpmath.sqrt((a * c - b * b) / big)), float(mpmath.sqrt(big))]


# --- what already holds ---------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_random_networks_match_a_dense_schur_complement_and_eigh(seed: int) -> None:
    rng = random.Random(seed)
    for _ in range(40):
        masses, springs, ground = random_network(rng)
        outcome = one(network_yaml(masses, springs, ground))
        if isinstance(outcome, Failure):
            text = str(outcome.error)
            assert text.startswith("f.yaml:") and "internal error" not in text
            continue
        K = condensed(masses, springs, ground)
        kmax = max([k for *_, k in springs if k != INF] or [1.0])
        assert np.allclose(outcome.condensation.stiffness.toarray(), K, rtol=1e-7, atol=1e-9 * kmax)
        lam = np.clip(sl.eigh(K, np.diag(list(masses.values())), eigvals_only=True), 0, None)
        got = np.array(outcome.modes.omegas) ** 2
        assert np.allclose(got, lam, rtol=1e-6, atol=1e-9 * kmax / min(masses.values()))


def test_free_motion_and_damping_ratios_match_the_state_space() -> None:
    text = """\
    masses: {a: 1, b: 2, c: 0.5}
    springs: [[ground, a, 100], [a, b, 150], [b, c, 40], [a, x, 5], [x, c, 8]]
    dampers: [[ground, a, 5], [b, c, 0.5]]
    damping: {rayleigh: {ratio: 0.05, between: [0.5 Hz, 5 Hz]}}
    initial: {a: {x0: 0.3}, c: {v0: -1}}
    """
    outcome = one(text)
    assert isinstance(outcome, ModalResult)
    K = condensed(
        {"a": 1, "b": 2, "c": 0.5},
        [("ground", "a", 100), ("a", "b", 150), ("b", "c", 40), ("a", "x", 5), ("x", "c", 8)],
    )
    M = np.diag([1.0, 2.0, 0.5])
    w1, w2 = 2 * math.pi * 0.5, 2 * math.pi * 5.0
    C = np.array([[5.0, 0, 0], [0, 0.5, -0.5], [0, -0.5, 0.5]])
    C = C + 2 * 0.05 * w1 * w2 / (w1 + w2) * M + 2 * 0.05 / (w1 + w2) * K
    A = np.block([[np.zeros((3, 3)), np.eye(3)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    ev = np.linalg.eigvals(A)
    zeta = sorted(-e.real / abs(e) for e in ev if e.imag > 0)
    assert np.allclose(sorted(m.damping_ratio for m in outcome.modes.modes), zeta, rtol=1e-8)
    track = response(outcome, duration=2.0, points=9)
    z0 = np.array([0.3, 0, 0, 0, 0, -1.0])
    exact = np.array([sl.expm(A * t) @ z0 for t in track.t])
    assert np.allclose(track.x, exact[:, :3], atol=1e-10)
    assert np.allclose(track.v, exact[:, 3:], atol=1e-9)


@pytest.mark.parametrize(
    ("keys", "expected"),
    [
        ("{true: 2, b: 3}", "f.yaml:1: masses: a mass node's name must be text, got true"),
        ("{null: 2, b: 3}", "f.yaml:1: masses: a mass node's name must be text, got nothing (null)"),
        ("{[x]: 2, b: 3}", "f.yaml:1: masses: a mass node's name must be text, got a list"),
        ("{a: 1, b: .nan}", "f.yaml:1: masses.b: mass must be a positive finite number, got .nan"),
        ("{a: 1, ground: 2}", "f.yaml:1: masses.ground: node 'ground' holds a mass and is also a support"),
    ],
)
def test_odd_mass_keys_and_values_are_refused_at_their_field(keys: str, expected: str) -> None:
    assert message(f"masses: {keys}\nsprings: [[ground, a, 1], [a, b, 1]]\n").startswith(expected)


@pytest.mark.parametrize(
    ("damping", "expected"),
    [
        ("{modal: -0.1}", "f.yaml:3: damping.modal: a damping ratio must not be negative, got -0.1"),
        ("{modal: .nan}", "f.yaml:3: damping.modal: a damping ratio must be a finite number, got .nan"),
        ("{rayleigh: {ratio: 0.02, between: [2 Hz, 2 Hz]}}", "f.yaml:3: damping.rayleigh.between: the two"),
        ("{rayleigh: {ratio: 0.02, between: [0 Hz, 2 Hz]}}", "f.yaml:3: damping.rayleigh.between[0]: a frequency"),
        ("{rayleigh: {alpha: -1}}", "f.yaml:3: damping.rayleigh.alpha: alpha must not be negative"),
    ],
)
def test_bad_damping_models_are_refused_at_their_field(damping: str, expected: str) -> None:
    text = f"masses: {{a: 1, b: 2}}\nsprings: [[ground, a, 1e3], [a, b, 1e3]]\ndamping: {damping}\n"
    assert message(text).startswith(expected)


def test_rigid_links_join_massless_nodes_and_refuse_to_fix_a_mass() -> None:
    base = "masses: {a: 1, b: 2}\nsprings: [[ground, a, 1e3], [a, x, rigid], [x, b, 1e3]]\n"
    linked = one(base)
    plain = one("masses: {a: 1, b: 2}\nsprings: [[ground, a, 1e3], [a, b, 1e3]]\n")
    assert linked.modes.omegas == pytest.approx(plain.modes.omegas, rel=1e-12)
    for springs in ("[[ground, a, 1e3], [a, b, rigid]]", "[[ground, a, rigid], [a, b, 1e3]]"):
        text = message(f"masses: {{a: 1, b: 2}}\nsprings: {springs}\n")
        assert "rigid link" in text and "internal error" not in text


def test_initial_conditions_take_units_and_a_rigid_system_needs_a_duration() -> None:
    outcome = one("masses: {a: 1, b: 2}\nsprings: [[ground, a, 1e3], [a, b, 1e3]]\ninitial: {a: {x0: 1 mm}}\n")
    assert outcome.system.initial == (("a", pytest.approx(1e-3), 0.0),)
    free = one("masses: {a: 1, b: 2}\nsprings: [[a, x, 1], [b, y, 1]]\ninitial: {a: {v0: 1}}\n")
    assert [m.rigid for m in free.modes.modes] == [True, True]
    with pytest.raises(SpringnetError, match="every mode is rigid-body"):
        response(free)
    track = response(free, duration=2.0, points=3)
    assert track.x[:, 0].tolist() == pytest.approx([0.0, 1.0, 2.0])


def test_a_systems_list_mixes_one_mass_several_masses_and_failures() -> None:
    text = """\
    systems:
      - {name: one, mass: 2, springs: [[ground, mass, 100]]}
      - {name: two, masses: {a: 1, b: 2}, springs: [[ground, a, 1e3], [a, b, 1e3]]}
      - {name: bad, masses: {a: 1, b: 2}, springs: [[ground, a, 1e3], [a, b, rigid]]}
      - {name: single, masses: {a: 1}, springs: [[ground, a, 1e3]], damping: {modal: 0.1}}
    """
    got = outcomes(text)
    assert [o.source for o in got] == [f"f.yaml#{i}" for i in range(1, 5)]
    assert [type(o).__name__ for o in got] == ["Result", "ModalResult", "Failure", "ModalResult"]
    assert got[3].modes.modes[0].damping_ratio == pytest.approx(0.1)


def test_torsional_inertias_from_shapes() -> None:
    text = """\
    kind: torsional
    inertias: {r1: 0.02, r2: {disc: {mass: 2, radius: 0.1}}}
    springs:
      - [ground, r1, 100]
      - {between: [r1, r2], shaft: {G: 80 GPa, d: 10 mm, length: 1 m}}
    initial: {r2: {x0: 10 deg}}
    """
    outcome = one(text)
    k = 80e9 * math.pi * 0.01**4 / 32
    K = [[mpmath.mpf(100) + k, -k], [-k, mpmath.mpf(k)]]
    assert outcome.modes.omegas == pytest.approx(two_mass_omegas(K, (0.02, 0.01)), rel=1e-12)
    assert outcome.system.initial[0][1] == pytest.approx(math.radians(10))


def test_output_is_the_same_under_any_hash_seed() -> None:
    script = textwrap.dedent(
        """
        import hashlib, random, orjson, springnet
        from springnet.pipeline import response
        rng = random.Random(5)
        h = hashlib.sha256()
        for _ in range(60):
            nodes = [f"n{i}" for i in range(8)] + ["ground", "wall"]
            masses = rng.sample(nodes[:8], 3)
            springs = [(rng.choice(nodes), rng.choice(nodes), rng.choice([1, 2, "rigid"])) for _ in range(12)]
            text = "masses: {" + ", ".join(f"{m}: 1" for m in masses) + "}\\nground: [ground, wall]\\nsprings:\\n"
            text += "".join(f"  - [{a}, {b}, {k}]\\n" for a, b, k in springs)
            text += "initial: {" + masses[0] + ": {x0: 1}}\\ndamping: {modal: 0.05}\\n"
            for o in springnet.solve_text(text, "f.yaml"):
                if not o.ok:
                    h.update(str(o.error).encode())
                    continue
                h.update(orjson.dumps(o.to_dict(matrices=True)))
                h.update(response(o, duration=1.0, points=5).x.tobytes())
        print(h.hexdigest())
        """
    )
    digests = set()
    for seed in ("1", "2"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        run = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
        digests.add(run.stdout)
    assert len(digests) == 1


def test_large_chain_lowest_modes_match_the_closed_form() -> None:
    n = 3000
    masses = ", ".join(f"m{i}: 1" for i in range(n))
    springs = "".join(f"  - [{'ground' if i == 0 else f'm{i - 1}'}, m{i}, 100]\n" for i in range(n))
    outcome = one(f"masses: {{{masses}}}\nsprings:\n{springs}")
    k = np.arange(1, 4)
    exact = 2 * 10 * np.sin((2 * k - 1) * np.pi / (2 * (2 * n + 1)))
    assert len(outcome.modes.modes) == 10
    assert outcome.modes.omegas[:3] == pytest.approx(exact, rel=1e-9)


# --- what should happen, and does not yet -----------------------------------------------------


def test_a_soft_mount_under_a_stiff_hub_is_not_a_rigid_body_mode() -> None:
    # Two masses joined stiffly to a massless hub, the hub on a soft mount: grounded.
    text = "masses: {a: 100, b: 200}\nsprings: [[x, a, 1e9], [x, b, 1e9], [x, ground, 1e-7]]\n"
    outcome = one(text)
    mpmath.mp.dps = 50
    k, g = mpmath.mpf(10) ** 9, mpmath.mpf("1e-7")
    K = [[k - k * k / (2 * k + g), -k * k / (2 * k + g)], [-k * k / (2 * k + g), k - k * k / (2 * k + g)]]
    exact = two_mass_omegas(K, (100, 200))
    assert not any(m.rigid for m in outcome.modes.modes)
    assert outcome.modes.omegas == pytest.approx(exact, rel=1e-6)
    assert outcome.to_dict()["omega"] == pytest.approx(exact[0], rel=1e-6)


def test_a_massless_hub_whose_stiffness_overflows_is_refused_or_right() -> None:
    outcome = one("masses: {a: 1, b: 2}\nsprings: [[ground, x, 1e308], [x, a, 1e308], [x, b, 1e308], [a, b, 1]]\n")
    if isinstance(outcome, Failure):
        assert "internal error" not in str(outcome.error)
        return
    k = mpmath.mpf("1e308")
    K = [[k - k / 3 + 1, -k / 3 - 1], [-k / 3 - 1, k - k / 3 + 1]]
    assert outcome.modes.omegas == pytest.approx(two_mass_omegas(K, (1, 2)), rel=1e-6)


@pytest.mark.parametrize(
    ("springs", "names"),
    [
        ("[[ground, a, 1], [a, b, 1], [x, y, 3], [y, z, 4], [z, x, 5]]", {"k3", "k4", "k5"}),
        ("[[ground, a, 1], [a, b, 1], [ground, x, 3], [x, ground, 4]]", {"k3", "k4"}),
    ],
)
def test_springs_that_carry_no_load_are_named_as_the_input_names_them(springs: str, names: set[str]) -> None:
    outcome = one(f"masses: {{a: 1, b: 2}}\nsprings: {springs}\n")
    assert set(outcome.condensation.unused) == names
    assert all("S1" not in w and "S2" not in w for w in outcome.warnings)


def test_strict_points_at_the_idle_spring_line() -> None:
    text = "masses: {a: 1, b: 2}\nsprings:\n  - [ground, a, 1]\n  - [a, b, 1]\n  - [x, y, 3]\n  - [y, z, 4]\n  - [z, x, 5]\n"
    assert message(text, Options(strict=True)).startswith("f.yaml:5: springs[2]: ")


def test_a_rigid_link_error_points_at_the_link() -> None:
    text = "masses: {a: 1, b: 2}\nsprings:\n  - [ground, a, 1e3]\n  - [a, b, rigid]\n"
    assert message(text).startswith("f.yaml:4: springs[1]: rigid link k2 joins 'a' and 'b'")


def test_a_mass_held_only_by_a_self_loop_is_refused_at_its_field() -> None:
    text = message("masses:\n  a: 1\n  b: 2\nsprings: [[ground, b, 1e3], [a, a, 5]]\n")
    assert text.startswith("f.yaml:2: masses.a: ")


def test_a_rayleigh_band_beyond_the_floats_is_a_field_error() -> None:
    text = "masses: {a: 1, b: 2}\nsprings: [[ground, a, 1], [a, b, 1]]\n"
    text += "damping: {rayleigh: {ratio: 0.1, between: [1e308, 2]}}\n"
    got = message(text)
    assert "internal error" not in got
    assert got.startswith("f.yaml:3: damping.rayleigh.between")


@pytest.mark.parametrize("damping", ["{modal: 1e308}", "{rayleigh: {beta: 1e308}}"])
def test_to_dict_holds_no_infinite_damping_ratio(damping: str) -> None:
    outcome = one(f"masses: {{a: 1, b: 2}}\nsprings: [[ground, a, 1], [a, b, 1]]\ndamping: {damping}\n")
    if isinstance(outcome, Failure):
        assert "internal error" not in str(outcome.error)
        return
    data = outcome.to_dict(matrices=True)
    assert non_finite(data) == []
    orjson.dumps(data)


def test_an_integer_node_written_alike_is_one_node() -> None:
    outcome = one("masses: {007: 1, b: 2}\nsprings: [[ground, 007, 1e3], [007, b, 1e3]]\ninitial: {007: {x0: 1}}\n")
    assert isinstance(outcome, ModalResult)
    assert outcome.condensation.nodes == ("007", "b")


@pytest.mark.parametrize(
    ("text", "leak"),
    [
        ("masses: {a: 1, b: 2}\nsprings: [[ground, a, 1e308], [b, a, 1e308]]\n", "K has an entry"),
        (
            "masses: {a: 1, b: 2}\nsprings: [[ground, a, 1], [a, b, 1]]\ndampers: [[a, ground, 1e308], [a, ground, 1e308]]\n",
            "C has an entry",
        ),
        ("masses: {a: 1e-320, b: 2}\nsprings: [[ground, a, 1], [a, b, 1]]\n", "infs or NaNs"),
    ],
)
def test_overflow_is_told_in_the_inputs_terms(text: str, leak: str) -> None:
    got = message(text)
    assert leak not in got
    assert any(f in got for f in ("springs", "dampers", "masses"))


def test_one_mass_with_a_damping_model_and_a_force_is_not_called_several() -> None:
    text = "masses: {a: 1}\nsprings: [[ground, a, 1e3]]\ndamping: {modal: 0.05}\nforce: 10\n"
    assert "several masses" not in message(text)


def test_a_response_error_says_where_the_system_is() -> None:
    outcome = one("masses: {a: 1, b: 2}\nsprings: [[ground, a, 1], [a, b, 1]]\ninitial: {a: {x0: 1e308}}\n")
    with pytest.raises(SpringnetError) as caught:
        response(outcome)
    assert str(caught.value).startswith("f.yaml:")


def test_a_bad_count_option_is_not_an_internal_error() -> None:
    text = "masses: {a: 1, b: 2}\nsprings: [[ground, a, 1], [a, b, 1]]\n"
    outcome = one(text, Options(count=0))
    assert not isinstance(outcome, Failure) or "internal error" not in str(outcome.error)


def test_damping_beyond_the_state_space_limit_is_exact_or_says_it_is_not() -> None:
    n = 401
    masses = ", ".join(f"m{i}: 1" for i in range(n))
    springs = "".join(f"  - [{'ground' if i == 0 else f'm{i - 1}'}, m{i}, 1e4]\n" for i in range(n))
    outcome = one(f"masses: {{{masses}}}\nsprings:\n{springs}dampers: [[m{n - 1}, ground, 50]]\n")
    if outcome.notes or outcome.warnings:
        return  # an approximation the user is told of
    K, C = outcome.condensation.stiffness.toarray(), outcome.condensation.damping.toarray()
    ev = np.linalg.eigvals(np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]]))
    ev = ev[ev.imag > 0][np.argsort(np.abs(ev[ev.imag > 0]))]
    got = [m.damping_ratio for m in outcome.modes.modes[:5]]
    assert got == pytest.approx(list(-ev.real[:5] / np.abs(ev[:5])), rel=1e-6)


@pytest.mark.xfail(strict=True, reason="a stiff damper's locked mode gets a negative ζ from the state space")
def test_a_passive_damper_never_gives_a_negative_damping_ratio() -> None:
    outcome = one("masses: {a: 1, b: 2}\nsprings: [[ground, a, 1], [a, b, 1]]\ndampers: [[a, b, 1e10]]\n")
    assert all(m.damping_ratio is None or m.damping_ratio >= 0 for m in outcome.modes.modes)
