"""Every kind of system against its closed form from the course (Table 2.2 and chapter 3)."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from springnet import Failure, Pendulum, System, load, solve_text
from springnet.dynamics import CRITICAL_TOLERANCE
from springnet.model import note_text
from springnet.pipeline import response

G = 9.80665


def one(text: str):  # noqa: ANN201
    (outcome,) = solve_text(textwrap.dedent(text), "k.yaml")
    return outcome


def message(text: str) -> str:
    outcome = one(text)
    assert isinstance(outcome, Failure), outcome
    return str(outcome.error)


# Torsional: κ = G·Jp/l, J of each shape, ω = √(κ/J).


def test_torsional_disc_on_a_shaft() -> None:
    r = one(
        """\
        kind: torsional
        inertia: {disc: {mass: 2.0, radius: 0.1}}
        springs:
          - {between: [ground, mass], shaft: {G: 80.0e9, d: 0.01, length: 0.5}}
        """,
    )
    kappa = 80.0e9 * math.pi * 0.01**4 / 32 / 0.5
    j = 2.0 * 0.1**2 / 2
    assert r.reduction.keq == pytest.approx(kappa, rel=1e-15)
    assert r.oscillation.omega == pytest.approx(math.sqrt(kappa / j), rel=1e-15)
    obj = r.to_dict()
    assert obj["kind"] == "torsional" and obj["inertia"] == pytest.approx(j) and "mass" not in obj


def test_hollow_shaft_and_shafts_in_series() -> None:
    r = one(
        """\
        kind: torsional
        inertia: {value: 0.5, at: rotor}
        springs:
          - {between: [ground, mid], shaft: {G: 8.0e10, d: 0.02, d_inner: 0.015, length: 1.0}}
          - {between: [mid, rotor], k: 2000}
        """
    )
    hollow = 8.0e10 * math.pi * (0.02**4 - 0.015**4) / 32 / 1.0
    assert r.reduction.keq == pytest.approx(hollow * 2000 / (hollow + 2000), rel=1e-14)


@pytest.mark.parametrize(
    ("shape", "inertia"),
    [
        ("{disc: {mass: 4, radius: 0.5}}", 4 * 0.25 / 2),
        ("{ring: {mass: 4, radius: 0.5}}", 4 * 0.25),
        ("{ring: {mass: 4, radius: 0.5, inner_radius: 0.3}}", 4 * (0.25 + 0.09) / 2),
        ("{rod: {mass: 4, length: 2}}", 4 * 4 / 12),
        ("{rod: {mass: 4, length: 2, about: end}}", 4 * 4 / 3),
        ("{sphere: {mass: 4, radius: 0.5}}", 0.4 * 4 * 0.25),
        ("{sphere: {mass: 4, radius: 0.5, hollow: true}}", 4 * 0.25 * 2 / 3),
        ("0.7", 0.7),
        ("{value: 0.7}", 0.7),
    ],
)
def test_inertia_of_each_shape(shape: str, inertia: float) -> None:
    (system,) = load(f"kind: torsional\ninertia: {shape}\nsprings: [[ground, mass, 10]]\n")
    assert system.mass == pytest.approx(inertia, rel=1e-15)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "kind: torsional\nsprings: [[ground, mass, 10]]\n",
            "k.yaml:1: inertia: missing: give the rotor's moment of inertia in kg·m², e.g. 'inertia: 0.01' or 'inertia: {disc: {mass: 2.0, radius: 0.1}}'",
        ),
        (
            "kind: torsional\ninertia: {disc: {mass: 1, radius: 1}, value: 2}\nsprings: [[ground, mass, 10]]\n",
            "k.yaml:2: inertia: give 'value' or one shape (disc, ring, rod, sphere), not value and disc",
        ),
        (
            "kind: torsional\ninertia: {cube: {mass: 1}}\nsprings: [[ground, mass, 10]]\n",
            "k.yaml:2: inertia.cube: unknown key; expected one of value, at, disc, ring, rod, sphere",
        ),
        (
            "kind: torsional\ninertia: {rod: {mass: 1, length: 1, about: middle}}\nsprings: [[ground, mass, 10]]\n",
            "k.yaml:2: inertia.rod.about: a rod turns about its 'centre' or its 'end', got 'middle'",
        ),
        (
            "kind: torsional\ninertia: 1\nsprings:\n  - {between: [ground, mass], shaft: {G: 8e10, d: 0.01}}\n",
            "k.yaml:4: springs[0].shaft: missing 'length' (shear modulus G in Pa, diameter d and length in m)",
        ),
        (
            "kind: torsional\ninertia: 1\nsprings:\n  - {between: [ground, mass], k: 5, shaft: {G: 8e10, d: 0.01, length: 1}}\n",
            "k.yaml:4: springs[0].shaft: give 'k' or 'shaft', not both",
        ),
        (
            "kind: torsional\ninertia: 1\nsprings:\n  - {between: [ground, mass], shaft: {G: 8e10, d: 0.01, d_inner: 0.02, length: 1}}\n",
            "k.yaml:4: springs[0].shaft.d_inner: the inner diameter must be less than d = 0.01",
        ),
        (
            "kind: torsional\ninertia: 1\nsprings:\n  - {between: [ground, mass]}\n",
            "k.yaml:4: springs[0]: missing 'k' (or 'shaft')",
        ),
        (
            "kind: torsional\ninertia: 1\ngravity: 9.8\nsprings: [[ground, mass, 10]]\n",
            "k.yaml:3: gravity: unknown key; expected one of name, kind, inertia, inertias, ground, springs, dampers, damping, force, initial, excitation, tolerances",
        ),
    ],
)
def test_torsional_input_errors(text: str, expected: str) -> None:
    assert message(text) == expected


# Pendulums: ω = √(g/l); compound ω = √(m·g·r/J); the exact period at amplitude.


def test_simple_pendulum() -> None:
    r = one("kind: pendulum\nlength: 2.0\n")
    assert r.oscillation.omega == pytest.approx(math.sqrt(G / 2.0), rel=1e-15)
    assert r.oscillation.period == pytest.approx(2 * math.pi * math.sqrt(2.0 / G), rel=1e-15)
    obj = r.to_dict()
    assert obj["kind"] == "pendulum" and obj["length"] == 2.0 and obj["gravity"] == G
    assert not {"keq", "mass", "steps", "period_at_amplitude"} & set(obj)


def exact_period(length: float, g: float, amplitude: float) -> float:
    """The period integral itself, by quadrature: T = 4√(l/g) ∫₀^{π/2} dφ / √(1 − m sin²φ)."""
    m = math.sin(amplitude / 2) ** 2
    integral, _ = quad(lambda phi: 1 / math.sqrt(1 - m * math.sin(phi) ** 2), 0, math.pi / 2, epsabs=0, epsrel=1e-13)
    return 4 * math.sqrt(length / g) * integral


@pytest.mark.parametrize("degrees", [1, 10, 45, 90, 135, 170, 179.9])
def test_period_at_amplitude_matches_the_period_integral(degrees: float) -> None:
    theta = math.radians(degrees)
    r = one(f"kind: pendulum\nlength: 0.8\ngravity: 9.81\ninitial: {{x0: {theta!r}, v0: 0}}\n")
    assert r.extra["amplitude_angle"] == pytest.approx(theta, rel=1e-12)
    assert r.extra["period_at_amplitude"] == pytest.approx(exact_period(0.8, 9.81, theta), rel=1e-10)
    assert r.extra["period_at_amplitude"] > r.oscillation.period
    assert "small-angle approximation" in note_text(r.notes[0])


def test_pendulum_amplitude_from_energy() -> None:
    # From the bottom with speed v0: 1 − cos θ₀ = v0²·l/(2g).
    r = one("kind: pendulum\nlength: 1.0\ninitial: {x0: 0, v0: 2.0}\n")
    assert math.cos(r.extra["amplitude_angle"]) == pytest.approx(1 - 4.0 / (2 * G), rel=1e-14)


def test_a_pendulum_over_the_top_has_no_period() -> None:
    assert message("kind: pendulum\nlength: 1.0\ninitial: {x0: 0, v0: 7.0}\n") == (
        "k.yaml:1: initial: the pendulum goes over the top: with this initial angle and speed it turns "
        "round and round (or balances upside down), and has no period of swing"
    )


@pytest.mark.parametrize(
    "inertia",
    [
        "inertia_pivot: 1.0",
        "inertia_cm: 0.25",
        f"radius_of_gyration_pivot: {math.sqrt(1 / 3)!r}",
        f"radius_of_gyration_cm: {math.sqrt(1 / 12)!r}",
        "weight: 29.41995\ninertia_cm: 0.25",
    ],
)
def test_compound_pendulum_four_ways(inertia: str) -> None:
    # A uniform 1 m rod of 3 kg pivoted at its end: J = m·L²/3 = 1 kg·m², r = 0.5 m.
    mass = "" if "weight" in inertia else "mass: 3.0\n"  # a weight of 3 kg·g: m = W/g
    r = one(f"kind: compound\n{mass}pivot_to_cm: 0.5\n{inertia}\n")
    assert r.extra["inertia_pivot"] == pytest.approx(1.0, rel=1e-15)
    assert r.oscillation.omega == pytest.approx(math.sqrt(3.0 * G * 0.5 / 1.0), rel=1e-15)
    assert r.extra["center_of_percussion"] == pytest.approx(2 / 3, rel=1e-15)  # 2L/3 for a rod
    assert r.extra["radius_of_gyration"] == pytest.approx(math.sqrt(1 / 3), rel=1e-15)
    # The centre of percussion is the length of the simple pendulum with the same frequency.
    simple = one(f"kind: pendulum\nlength: {r.extra['center_of_percussion']!r}\n")
    assert simple.oscillation.omega == pytest.approx(r.oscillation.omega, rel=1e-14)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("kind: pendulum\n", "k.yaml:1: length: missing: give the pendulum's length in m, e.g. 'length: 1.0'"),
        ("kind: pendulum\nlength: -1\n", "k.yaml:2: length: length must be a positive finite number, got -1"),
        (
            "kind: compound\nmass: 1\npivot_to_cm: 0.5\n",
            "k.yaml:1: give one of inertia_pivot, inertia_cm, radius_of_gyration_pivot, radius_of_gyration_cm",
        ),
        (
            "kind: compound\nmass: 1\npivot_to_cm: 0.5\nradius_of_gyration: 0.3\n",
            "k.yaml:4: radius_of_gyration: say about which point: 'radius_of_gyration_cm' (about the centre of mass, "
            "as most textbooks give k_G) or 'radius_of_gyration_pivot' (about the pivot)",
        ),
        (
            "kind: compound\nmass: 1\nweight: 9.8\npivot_to_cm: 0.5\ninertia_cm: 1\n",
            "k.yaml:3: weight: give 'mass' or 'weight', not both",
        ),
        (
            "mass: 1\nweight: 9.8\nsprings: [[mass, ground, 5]]\n",
            "k.yaml:2: weight: give 'mass' or 'weight', not both",
        ),
        (
            'weight: "2 kg"\nsprings: [[mass, ground, 5]]\n',
            "k.yaml:1: weight: expected a force, got mass ('2 kg'); a mass? give it as 'mass:', or write the force in lbf or kgf",
        ),
        (
            'mass: 2\nsprings: [[mass, ground, "25 lb/in"]]\n',
            "k.yaml:2: springs[0].k: expected a stiffness (force/length), got mass/length ('25 lb/in'); "
            "did you mean lbf (pound-force, a force) rather than lb (a mass)?",
        ),
        (
            "kind: compound\nmass: 1\npivot_to_cm: 0.5\ninertia_cm: 1\ninertia_pivot: 2\n",
            "k.yaml:4: inertia_cm: give one of inertia_pivot, inertia_cm, radius_of_gyration_pivot, radius_of_gyration_cm, "
            "not inertia_pivot and inertia_cm",
        ),
        (
            "kind: compound\nmass: 2\npivot_to_cm: 0.5\ninertia_pivot: 0.1\n",
            "k.yaml:4: inertia_pivot: the inertia about the pivot, 0.1 kg·m², is less than m·r² = 0.5: no body has that "
            "(J about the pivot = J about the centre of mass + m·r²)",
        ),
        ("kind: pendulum\nlength: 1\ninitial: {x: 1}\n", "k.yaml:3: initial.x: unknown key; did you mean 'x0'?"),
        (
            "kind: pendulum\nlength: 1\ninitial: {x0: .nan}\n",
            "k.yaml:3: initial.x0: x0 must be a finite number, got .nan",
        ),
    ],
)
def test_pendulum_input_errors(text: str, expected: str) -> None:
    assert message(text) == expected


# Gravity on a mass: δ = m·g/k and ω = √(g/δ).


def test_static_deflection() -> None:
    r = one("mass: 3.0\ngravity: 9.81\nsprings: [[ceiling, mass, 600]]\nground: ceiling\n")
    delta = r.to_dict()["static_deflection"]
    assert delta == pytest.approx(3.0 * 9.81 / 600, rel=1e-15)
    assert r.oscillation.omega == pytest.approx(math.sqrt(9.81 / delta), rel=1e-14)


# Damping: γ = c/m, ζ = c/(2√(k·m)), the three regimes.


def damped(c: str, extra: str = "") -> object:
    return one(f"mass: 2.0\nsprings: [[ground, mass, 800]]\ndampers: {c}\n{extra}")


def test_underdamped_figures() -> None:
    r = damped("[[ground, mass, 16]]")
    k, m, c = 800.0, 2.0, 16.0
    zeta = c / (2 * math.sqrt(k * m))
    d = r.to_dict()
    assert d["damping"] == 16.0 and d["regime"] == "underdamped"
    assert d["damping_ratio"] == pytest.approx(zeta, rel=1e-15)
    assert d["critical_damping"] == pytest.approx(2 * math.sqrt(k * m), rel=1e-15)
    assert d["decay_rate"] == pytest.approx(c / m / 2, rel=1e-15)
    assert d["damped_omega"] == pytest.approx(math.sqrt(k / m - (c / m) ** 2 / 4), rel=1e-14)
    assert d["damped_period"] == pytest.approx(2 * math.pi / d["damped_omega"], rel=1e-15)
    assert d["log_decrement"] == pytest.approx(2 * math.pi * zeta / math.sqrt(1 - zeta**2), rel=1e-14)
    assert d["quality_factor"] == pytest.approx(1 / (2 * zeta), rel=1e-15)


@pytest.mark.parametrize(
    ("c", "regime"),
    [
        ("80", "critically damped"),
        (repr(80 * (1 + CRITICAL_TOLERANCE / 2)), "critically damped"),
        (repr(80 * (1 + 10 * CRITICAL_TOLERANCE)), "overdamped"),
        ("200", "overdamped"),
        ("79.9", "underdamped"),
    ],
)
def test_regimes(c: str, regime: str) -> None:
    d = damped(f"[[ground, mass, {c}]]").to_dict()
    assert d["regime"] == regime
    assert ("damped_omega" in d) == (regime == "underdamped")
    assert "quality_factor" in d


def test_no_damping_keys_without_dampers() -> None:
    d = one("mass: 1\nsprings: [[ground, mass, 1]]\n").to_dict()
    assert not {"damping", "damping_ratio", "regime", "quality_factor"} & set(d)


def test_dampers_reduce_by_the_same_rules() -> None:
    # Two dampers in series (10 and 40 → 8), in parallel with 12: c = 20.
    r = damped("[[ground, a, 10], [a, mass, 40], [ground, mass, 12]]")
    assert r.damping.c == pytest.approx(20.0, rel=1e-15)
    assert [s.rule for s in r.damping.steps] == ["series", "parallel"]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "mass: 1\nsprings: [[ground, n1, 100], [n1, mass, 100]]\ndampers: [[n1, ground, 5]]\n",
            "k.yaml:3: dampers[0]: damper c1 and spring k1 meet at node 'n1', which has no mass: a spring and a damper "
            "in series are not a single-degree-of-freedom system",
        ),
        (
            "mass: 1\nsprings: [[ground, mass, 100]]\ndampers: [[mass, x, 5]]\n",
            "k.yaml:1: dampers: the dampers do not join the mass to a support on their own: give each damper's path "
            "from the mass to the ground; node 'x' holds only c1: if it is fixed, list it in 'ground'",
        ),
        (
            "mass: 1\nsprings: [[ground, mass, 100]]\ndampers: [[mass, grund, 5]]\n",
            "k.yaml:1: dampers: the dampers do not join the mass to a support on their own: give each damper's path "
            "from the mass to the ground; node 'grund' is not a support or the mass: did you mean 'ground'?",
        ),
        (
            "mass: 1\nsprings: [[ground, mass, 100]]\ndampers: [[mass, ground, -5]]\n",
            "k.yaml:3: dampers[0].c: damping coefficient must be a positive finite number, got -5",
        ),
        (
            "mass: 1\nsprings: [[ground, mass, 100]]\ndampers: [{between: [mass, ground], k: 5}]\n",
            "k.yaml:3: dampers[0].k: unknown key; expected one of name, between, c",
        ),
    ],
)
def test_damper_errors(text: str, expected: str) -> None:
    assert message(text) == expected


# Free motion: the constants, x(0) = x0 and x'(0) = v0, and the equation of motion.


@pytest.mark.parametrize(("x0", "v0"), [(0.01, 0.0), (-0.02, 0.3), (0.0, -1.0), (-0.5, -0.5), (0.3, 2.0)])
def test_undamped_amplitude_and_phase_in_every_quadrant(x0: float, v0: float) -> None:
    r = one(f"mass: 1\nsprings: [[ground, mass, 25]]\ninitial: {{x0: {x0}, v0: {v0}}}\n")
    a, phi = r.motion.amplitude, r.motion.phase
    assert a == pytest.approx(math.hypot(x0, v0 / 5.0), rel=1e-15)
    assert a * math.cos(-phi) == pytest.approx(x0, abs=1e-15)  # x(0) = A cos(−φ)
    assert -a * 5.0 * math.sin(-phi) == pytest.approx(v0, abs=1e-14)  # x'(0) = −Aω sin(−φ)


REGIMES = {
    "undamped": "",
    "underdamped": "dampers: [[ground, mass, 6]]",
    "critically damped": "dampers: [[ground, mass, 40]]",
    "overdamped": "dampers: [[ground, mass, 120]]",
}


@pytest.mark.parametrize("regime", list(REGIMES))
@pytest.mark.parametrize(("x0", "v0"), [(0.01, 0.0), (-0.02, 0.5), (0.0, -1.0)])
def test_sampled_motion_starts_right_and_obeys_the_equation(regime: str, x0: float, v0: float) -> None:
    r = one(f"mass: 1\nsprings: [[ground, mass, 400]]\n{REGIMES[regime]}\ninitial: {{x0: {x0}, v0: {v0}}}\n")
    assert r.motion.regime == regime
    trajectory = response(r, duration=1.0, points=20001)
    t, x, v, a = trajectory.t, trajectory.x, trajectory.v, trajectory.a
    assert x[0] == pytest.approx(x0, abs=1e-15) and v[0] == pytest.approx(v0, abs=1e-14)
    c = r.damping.c if r.damping else 0.0
    scale = 400 * max(abs(x0), abs(v0) / 20)
    # m·a + c·v + k·x = 0, with a and v from finite differences of the samples.
    dt = t[1] - t[0]
    v_fd = np.gradient(x, dt)[1:-1]
    a_fd = np.gradient(np.gradient(x, dt), dt)[2:-2]
    assert np.max(np.abs(v_fd - v[1:-1])) <= 1e-5 * scale
    assert np.max(np.abs(a_fd + c * v[2:-2] + 400 * x[2:-2])) <= 1e-3 * scale
    # The closed-form a satisfies the equation exactly (to rounding; ζ = 1 within its tolerance).
    assert np.max(np.abs(a + c * v + 400 * x)) <= 1e-9 * scale


def test_overdamped_constants_are_the_roots_of_the_characteristic_equation() -> None:
    r = damped("[[ground, mass, 200]]", "initial: {x0: 0.1, v0: 0}\n")
    c = r.to_dict()["constants"]
    for s in (c["s1"], c["s2"]):  # m s² + c s + k = 0
        assert 2.0 * s * s + 200.0 * s + 800.0 == pytest.approx(0.0, abs=1e-9 * 800)
    assert c["C1"] + c["C2"] == pytest.approx(0.1, rel=1e-15)


def test_critical_constants() -> None:
    r = damped("[[ground, mass, 80]]", "initial: {x0: 0.1, v0: 0.5}\n")
    assert r.to_dict()["constants"] == {"C1": 0.1, "C2": pytest.approx(0.5 + 20 * 0.1), "s": -20.0}


def test_no_initial_conditions_no_motion_keys_and_no_response() -> None:
    r = one("mass: 1\nsprings: [[ground, mass, 1]]\n")
    assert not {"amplitude", "phase", "constants"} & set(r.to_dict())
    with pytest.raises(ValueError, match="no initial conditions"):
        response(r)


@settings(max_examples=200, deadline=None)
@given(
    st.floats(1e-2, 1e4),
    st.floats(1e-2, 1e2),
    st.floats(1e-3, 1e3),
    st.floats(-1, 1),
    st.floats(-10, 10),
)
def test_any_damped_system_starts_from_its_initial_conditions(
    k: float, m: float, c: float, x0: float, v0: float
) -> None:
    system = System(
        name="h",
        mass=m,
        springs=(load(f"mass: 1\nsprings: [[ground, mass, {k!r}]]\n")[0].springs),
        dampers=load(f"mass: 1\nsprings: [[ground, mass, {c!r}]]\n")[0].springs,
        initial=(x0, v0),
    )
    from springnet import solve_system

    r = solve_system(system)
    traj = response(r, duration=0.0, points=2)
    assert traj.x[0] == pytest.approx(x0, abs=1e-12 * (1 + abs(x0)))
    assert traj.v[0] == pytest.approx(v0, abs=1e-9 * (1 + abs(v0) + abs(x0) * math.sqrt(k / m)))


def test_library_types() -> None:
    systems = load("kind: pendulum\nlength: 1\n---\nmass: 1\nsprings: [[ground, mass, 1]]\n")
    assert isinstance(systems[0], Pendulum) and isinstance(systems[1], System)


# Found in review of the kinds and networks.


def test_formula_of_a_long_chain_stays_short_and_quick() -> None:
    import time

    from springnet.pipeline import Options

    n = 200
    nodes = ["ground", *(f"n{i}" for i in range(1, n)), "mass"]
    springs = "".join(f"  - [{a}, {b}, {i + 1}]\n" for i, (a, b) in enumerate(zip(nodes, nodes[1:], strict=False)))
    start = time.perf_counter()
    (r,) = solve_text("mass: 1\nsprings:\n" + springs, options=Options(formula=True))
    assert time.perf_counter() - start < 10
    assert len(r.formula.text) < 20 * n
    assert r.formula.text.startswith("1/(1/k") and r.formula.text.count("/k") == n
    import sympy

    value = float(r.formula.expression.xreplace({sympy.Symbol(f"k{i}", positive=True): i for i in range(1, n + 1)}))
    assert value == pytest.approx(r.reduction.keq, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            "kind: [pendulum]\nlength: 1\n",
            "k.yaml:1: kind: unknown kind a list; springnet solves: translational, torsional, pendulum, compound, energy",
        ),
        (
            "kind: torsional\ninertia: 1\nsprings:\n  - {between: [mass, ground], shaft: {G: 1e300, d: 1e100, length: 1e-300}}\n",
            "k.yaml:4: springs[0].shaft: the shaft's stiffness is beyond the range of floating-point numbers (inf)",
        ),
        (
            "kind: pendulum\nlength: 1\ninitial: {x0: 7.0}\n",
            "k.yaml:3: initial.x0: a pendulum's starting angle is within ±π rad (±180°), got 7.0",
        ),
        (
            "mass: 1\nsprings:\n  - {between: [mass, ground], shaft: {G: 8e10, d: 0.01, length: 1}}\n",
            "k.yaml:3: springs[0].shaft: a shaft is a torsional spring: it needs 'kind: torsional'",
        ),
        (
            "mass: 1\nsprings: [[mass, ground, 400], [mass, tip, 5]]\ndampers:\n  - [mass, ground, 1]\n  - [tip, ground, 3]\n",
            "k.yaml:5: dampers[1]: damper c2 and spring k2 meet at node 'tip', which has no mass: a spring and a damper in "
            "series are not a single-degree-of-freedom system",
        ),
    ],
)
def test_review_messages(text: str, expected: str) -> None:
    assert message(text) == expected


def test_dampers_see_rigid_links() -> None:
    r = one(
        "mass: {value: 2, at: cart}\nsprings: [{name: plate, between: [cart, plate], k: rigid}, [plate, ground, 800]]\n"
        "dampers: [[plate, ground, 4]]\n"
    )
    assert r.damping.ratio == pytest.approx(4 / (2 * math.sqrt(800 * 2)), rel=1e-15)
    r = one(
        "mass: 1\nsprings: [[mass, ground, 400], {name: r, between: [g2, ground], k: rigid}]\ndampers: [[mass, g2, 8]]\n"
    )
    assert r.damping.c == 8.0


def test_stiff_parts_beside_soft_ones_are_solved_exactly() -> None:
    from fractions import Fraction

    from test_reduce import bridge_keq

    ks = (1e10, 1e10, 1e10, 1.0, 3.0)
    r = one(
        "mass: 1\nsprings: [[mass, top, 1e10], [mass, bottom, 1e10], [top, bottom, 1e10], [top, ground, 1], "
        "[bottom, ground, 3]]\n"
    )
    exact = bridge_keq(*(Fraction(k) for k in ks))
    assert r.reduction.method == "nodal"
    assert abs(Fraction(r.reduction.keq) - exact) / exact < 1e-15


def test_a_failed_system_keeps_its_default_name() -> None:
    (failure,) = solve_text("mass: -1\nsprings: [[mass, ground, 1]]\n", "dir/mount.yaml")
    assert failure.name == "mount#1"


def test_a_damper_error_names_the_damper_and_its_line_in_a_systems_list() -> None:
    text = (
        "systems:\n  - {mass: 1, springs: [[mass, ground, 1]]}\n  - mass: 1\n"
        "    springs: [[ground, n1, 100], [n1, mass, 100]]\n    dampers:\n      - [mass, ground, 2]\n"
        "      - [n1, ground, 5]\n"
    )
    first, second = solve_text(text, "k.yaml")
    assert first.ok
    assert str(second.error).startswith("k.yaml:7: dampers[1]: damper c2 and spring k1 meet at node 'n1'")
