"""The energy method (kind: energy) against closed forms, the network kinds, and hostile text."""

from __future__ import annotations

import json
import math
import sys
import textwrap
import threading
import time

import mpmath
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from springnet import EnergySystem, Failure, Result, load, solve_text
from springnet import energy as E
from springnet.cli import app
from springnet.pipeline import Options, response, solve_item

G = 9.80665


def one(text: str):  # noqa: ANN201
    (outcome,) = solve_text(textwrap.dedent(text), "e.yaml")
    return outcome


def solved(text: str) -> dict:
    outcome = one(text)
    assert isinstance(outcome, Result), outcome.error
    return outcome.to_dict()


def message(text: str) -> str:
    outcome = one(text)
    assert isinstance(outcome, Failure), outcome
    return str(outcome.error)


def energy(kinetic: str, potential: str, *, coordinate: str = "x", parameters: str = "{}", more: str = "") -> str:
    return (
        f"kind: energy\ncoordinate: {coordinate}\nparameters: {parameters}\n"
        f"kinetic: {json.dumps(kinetic)}\npotential: {json.dumps(potential)}\n{more}"
    )


# The course's systems, against their closed forms.


def test_rolling_disc_has_three_halves_of_its_mass() -> None:
    obj = solved(
        energy("1/2*m*xdot**2 + 1/2*(1/2*m*r**2)*(xdot/r)**2", "1/2*k*x**2", parameters='{m: 2, k: "1 kN/m", r: 0.1}')
    )
    assert obj["kind"] == "energy" and obj["coordinate"] == "x" and obj["stable"] is True
    assert obj["mass"] == pytest.approx(3.0, rel=1e-15) and obj["keq"] == 1000.0 and "inertia" not in obj
    assert obj["omega"] == pytest.approx(math.sqrt(2 * 1000 / (3 * 2)), rel=1e-15)
    assert obj["frequency"] == pytest.approx(obj["omega"] / (2 * math.pi), rel=1e-15)
    assert obj["period"] == pytest.approx(2 * math.pi / obj["omega"], rel=1e-15)
    assert obj["equation"] == "(3·m/2)·ẍ + k·x = 0"
    assert obj["nonlinear_equation"] == "(3·m/2)·ẍ + k·x = 0"
    assert obj["equilibrium"] == 0.0


@pytest.mark.parametrize("g", [None, 9.81, "32.174 ft/s^2"])
def test_pendulum_from_its_energy_swings_at_root_g_over_l(g) -> None:  # noqa: ANN001
    params = "{m: 1.5, l: 0.8" + (f", g: {json.dumps(g)}" if g is not None else "") + "}"
    outcome = one(energy("1/2*m*l**2*thetadot**2", "m*g*l*(1 - cos(theta))", coordinate="theta", parameters=params))
    obj = outcome.to_dict()
    gravity = {None: G, 9.81: 9.81, "32.174 ft/s^2": 32.174 * 0.3048}[g]
    assert obj["omega"] == pytest.approx(math.sqrt(gravity / 0.8), rel=1e-14)
    assert obj["inertia"] == pytest.approx(1.5 * 0.8**2, rel=1e-15) and "mass" not in obj
    assert obj["keq"] == pytest.approx(1.5 * gravity * 0.8, rel=1e-15)
    assert obj["equation"] == "m·l²·θ̈ + g·l·m·θ = 0"
    assert obj["nonlinear_equation"] == "m·l²·θ̈ + g·l·m·sin(θ) = 0"
    standard = [n for n in obj.get("notes", []) if "standard gravity" in n]
    assert len(standard) == (1 if g is None else 0)


def test_pendulum_with_a_spring_at_its_bob() -> None:
    # V = m·g·l·(1 − cos θ) + ½·k·(l·sin θ)²: K = m·g·l + k·l², M = m·l², ω² = g/l + k/m.
    m, length, k = 0.5, 0.4, 20.0
    obj = solved(
        energy(
            "1/2*m*l**2*thetadot**2",
            "m*g*l*(1 - cos(theta)) + 1/2*k*(l*sin(theta))**2",
            coordinate="theta",
            parameters=f"{{m: {m}, l: {length}, k: {k}}}",
        )
    )
    assert obj["omega"] == pytest.approx(math.sqrt(G / length + k / m), rel=1e-14)
    assert obj["keq"] == pytest.approx(m * G * length + k * length * length, rel=1e-14)
    assert obj["equation"] == "m·l²·θ̈ + (k·l² + g·l·m)·θ = 0"
    assert obj["nonlinear_equation"] == "m·l²·θ̈ + g·l·m·sin(θ) + k·l²·cos(θ)·sin(θ) = 0"


def test_inverted_pendulum_is_unstable() -> None:
    text = energy("1/2*m*l**2*thetadot**2", "m*g*l*cos(theta)", coordinate="theta", parameters="{m: 1, l: 2}")
    outcome = one(text)
    obj = outcome.to_dict()
    assert obj["stable"] is False and obj["keq"] == pytest.approx(-G * 2, rel=1e-15)
    assert obj["omega"] is None and obj["frequency"] is None and obj["period"] is None
    assert obj["growth_rate"] == pytest.approx(math.sqrt(G / 2), rel=1e-14)  # θ ∝ e^(t·√(g/l))
    assert obj["equation"] == "m·l²·θ̈ − g·l·m·θ = 0"
    assert outcome.warnings == (
        "the equilibrium at theta = 0 rad is unstable (∂²V/∂theta² = -19.6133 N·m/rad < 0): it does not "
        "oscillate; a small disturbance grows as e^(2.21435·t)",
    )
    (strict,) = solve_text(text, "e.yaml", Options(strict=True))
    assert isinstance(strict, Failure) and str(strict.error).startswith("e.yaml:5: potential: the equilibrium at theta")
    with pytest.raises(
        Exception, match="^e.yaml:1: initial: the equilibrium is unstable: there is no oscillation about it"
    ):
        response(outcome)


def test_an_unstable_equilibrium_with_damping_grows_more_slowly() -> None:
    # M·s² + C·s + K = 0 with K < 0: s = (−C + √(C² − 4MK)) / 2M.
    obj = solved(energy("1/2*3*xdot**2", "-1/2*12*x**2", more="dissipation: 1/2*4*xdot**2\n"))
    assert obj["growth_rate"] == pytest.approx((-4 + math.sqrt(16 + 4 * 3 * 12)) / 6, rel=1e-14)
    assert obj["damping"] == 4.0 and "damping_ratio" not in obj


# Equilibria away from 0.


def test_a_hanging_mass_settles_at_m_g_over_k() -> None:
    obj = solved(energy("1/2*m*xdot**2", "1/2*k*x**2 - m*g*x", parameters="{m: 2, k: 1000, g: 9.81}"))
    assert obj["equilibrium"] == pytest.approx(2 * 9.81 / 1000, rel=1e-15)
    assert obj["keq"] == 1000.0 and obj["omega"] == pytest.approx(math.sqrt(500), rel=1e-15)
    assert obj["equation"] == "m·ẍ + k·(x − 0.01962) = 0"
    assert obj["nonlinear_equation"] == "m·ẍ + k·x − g·m = 0"


def test_a_hardening_spring_under_a_load_by_newton() -> None:
    # V = ½kx² + ¼k3x⁴ − Fx: k·x + k3·x³ = F, one real root; K = k + 3·k3·x0².
    k, k3, F = 1000.0, 4.0e6, 50.0
    obj = solved(
        energy("1/2*m*xdot**2", "1/2*k*x**2 + 1/4*k3*x**4 - F*x", parameters=f"{{m: 2, k: {k}, k3: {k3}, F: {F}}}")
    )
    with mpmath.workdps(40):
        root = mpmath.findroot(lambda x: k * x + k3 * x**3 - F, 0.01)
    assert obj["equilibrium"] == pytest.approx(float(root), rel=1e-14)
    assert obj["keq"] == pytest.approx(float(k + 3 * k3 * root**2), rel=1e-13)


@pytest.mark.parametrize(("start", "expected"), [(0.8, 1.0), (-0.8, -1.0), ("-1.3 m", -1.0), (0, 0.0)])
def test_a_double_well_equilibrium_is_the_one_near_the_start(start, expected) -> None:  # noqa: ANN001
    # V = −½·a·x² + ¼·b·x⁴ with a = b: minima at ±1 (K = 2a), a maximum at 0 (K = −a).
    obj = solved(
        energy("1/2*m*xdot**2", "-1/2*a*x**2 + 1/4*a*x**4", parameters="{m: 1, a: 50}", more=f"equilibrium: {start}\n")
    )
    assert obj["equilibrium"] == pytest.approx(expected, abs=1e-15)
    assert obj["stable"] is (expected != 0.0)
    assert obj["keq"] == pytest.approx(100.0 if expected else -50.0, rel=1e-14)


def test_where_newton_cannot_start_the_nearest_change_of_sign_is_found() -> None:
    # V = x³/3 − x: ∂²V/∂x² = 2x is 0 at the start, x = 0; the equilibria are ±1.
    obj = solved(energy("1/2*xdot**2", "x**3/3 - x"))
    assert obj["equilibrium"] == pytest.approx(1.0, rel=1e-15) and obj["keq"] == pytest.approx(2.0, rel=1e-15)
    obj = solved(energy("1/2*xdot**2", "x**3/3 - x", more="equilibrium: -0.2\n"))
    assert obj["equilibrium"] == pytest.approx(-1.0, rel=1e-15) and obj["stable"] is False


def test_a_pendulum_held_off_by_a_torque() -> None:
    # V = m·g·l·(1 − cos θ) − τ·θ: sin θ0 = τ/(m·g·l), K = m·g·l·cos θ0.
    m, length, tau = 2.0, 0.5, 4.0
    obj = solved(
        energy(
            "1/2*m*l**2*thetadot**2",
            "m*g*l*(1 - cos(theta)) - tau*theta",
            coordinate="theta",
            parameters=f"{{m: {m}, l: {length}, tau: {tau}}}",
            more="equilibrium: 10 deg\n",
        )
    )
    theta0 = math.asin(tau / (m * G * length))
    assert obj["equilibrium"] == pytest.approx(theta0, rel=1e-14)
    assert obj["keq"] == pytest.approx(m * G * length * math.cos(theta0), rel=1e-13)
    assert obj["equation"].startswith("m·l²·θ̈ + ") and "(θ − 0.42" in obj["equation"]


def test_a_bead_on_a_spinning_hoop_takes_its_turning_terms_as_a_potential() -> None:
    # T = ½·m·R²·(θ̇² + Ω²·sin²θ), V = m·g·R·(1 − cos θ). Below Ω² = g/R the bottom is
    # stable, ω² = g/R − Ω²; above it, the bead rides at cos θ0 = g/(R·Ω²), ω² = Ω²·sin²θ0.
    R = 0.2
    kinetic = "1/2*m*R**2*(thetadot**2 + W**2*sin(theta)**2)"
    potential = "m*g*R*(1 - cos(theta))"
    slow = solved(energy(kinetic, potential, coordinate="theta", parameters=f"{{m: 1, R: {R}, W: 5}}"))
    assert slow["equilibrium"] == 0.0 and slow["omega"] == pytest.approx(math.sqrt(G / R - 25), rel=1e-13)
    assert any("turning frame" in n for n in slow["notes"])
    fast = solved(
        energy(kinetic, potential, coordinate="theta", parameters=f"{{m: 1, R: {R}, W: 10}}", more="equilibrium: 1\n")
    )
    theta0 = math.acos(G / (R * 100))
    assert fast["equilibrium"] == pytest.approx(theta0, rel=1e-14)
    assert fast["omega"] == pytest.approx(10 * math.sin(theta0), rel=1e-12)
    bottom = solved(energy(kinetic, potential, coordinate="theta", parameters=f"{{m: 1, R: {R}, W: 10}}"))
    assert bottom["stable"] is False  # the bottom, past Ω² = g/R


# The same systems as the network kinds.


def test_a_mass_on_springs_as_energy_and_as_a_network() -> None:
    network = solved(
        """\
        mass: 2.5
        springs: [[mass, ground, 300], [mass, ground, 500]]
        dampers: [[mass, ground, 9]]
        gravity: 9.81
        """
    )
    obj = solved(
        energy(
            "1/2*m*xdot**2",
            "1/2*k1*x**2 + 1/2*k2*x**2 - m*g*x",
            parameters="{m: 2.5, k1: 300, k2: 500, c: 9, g: 9.81}",
            more="dissipation: 1/2*c*xdot**2\n",
        )
    )
    for key in ("keq", "mass", "omega", "damping_ratio", "critical_damping", "damped_omega", "log_decrement"):
        assert obj[key] == pytest.approx(network[key], rel=1e-14), key
    assert obj["equilibrium"] == pytest.approx(network["static_deflection"], rel=1e-15)
    assert obj["regime"] == network["regime"] == "underdamped"


def test_a_rotor_on_a_shaft_as_energy_and_as_a_network() -> None:
    network = solved(
        """\
        kind: torsional
        inertia: {disc: {mass: 2.0, radius: 0.1}}
        springs: [{between: [ground, mass], shaft: {G: 80.0e9, d: 0.01, length: 0.5}}]
        dampers: [[mass, ground, 0.02]]
        initial: {x0: 0.1, v0: 1}
        """
    )
    obj = solved(
        energy(
            "1/2*(1/2*m*r**2)*phidot**2",
            "1/2*(G*pi*d**4/32/L)*phi**2",
            coordinate="phi",
            parameters='{m: 2 kg, r: 10 cm, G: 80 GPa, d: 1 cm, L: 50 cm, c: "0.02 N*m*s/rad"}',
            more="dissipation: 1/2*c*phidot**2\ninitial: {x0: 0.1, v0: 1}\n",
        )
    )
    for key in ("keq", "inertia", "omega", "damping_ratio", "amplitude", "phase"):
        assert obj[key] == pytest.approx(network[key], rel=1e-13), key


def test_a_compound_pendulum_as_energy_and_as_its_kind() -> None:
    pendulum = solved("kind: compound\nmass: 3\npivot_to_cm: 0.5\ninertia_cm: 0.25\n")
    obj = solved(
        energy(
            "1/2*(Jc + m*r**2)*thetadot**2",
            "m*g*r*(1 - cos(theta))",
            coordinate="theta",
            parameters="{m: 3, r: 0.5, Jc: 0.25}",
        )
    )
    assert obj["omega"] == pytest.approx(pendulum["omega"], rel=1e-14)
    assert obj["inertia"] == pytest.approx(pendulum["inertia_pivot"], rel=1e-15)


def test_the_response_is_the_one_mass_response_about_the_equilibrium() -> None:
    text = energy(
        "1/2*m*xdot**2",
        "1/2*k*x**2 - m*g*x",
        parameters="{m: 2, k: 800, g: 9.81, c: 6}",
        more="dissipation: 1/2*c*xdot**2\ninitial: {x0: 30 mm, v0: 0.2}\n",
    )
    network = (
        "mass: 2\nsprings: [[mass, ground, 800]]\ndampers: [[mass, ground, 6]]\ninitial: {x0: 0.005475, v0: 0.2}\n"
    )
    (ours,), (theirs,) = solve_text(text, "e.yaml"), solve_text(network, "n.yaml")
    q0 = ours.extra["equilibrium"]
    assert q0 == pytest.approx(2 * 9.81 / 800, rel=1e-15)
    a, b = response(ours, duration=1.0, points=50), response(theirs, duration=1.0, points=50)
    assert a.x[0] == pytest.approx(0.03, rel=1e-15)
    assert list(a.x - q0) == pytest.approx(list(b.x), rel=1e-9, abs=1e-15)
    assert list(a.v) == pytest.approx(list(b.v), rel=1e-9, abs=1e-15)
    assert a.motion == "linearised about the equilibrium, closed form (underdamped)" and a.nodes == ("x",)


def test_initial_x0_defaults_to_the_equilibrium() -> None:
    outcome = one(energy("1/2*m*xdot**2", "1/2*k*x**2 - 10*x", parameters="{m: 1, k: 100}", more="initial: {v0: 1}\n"))
    assert outcome.motion.x0 == 0.0 and response(outcome, points=3).x[0] == pytest.approx(0.1, rel=1e-15)


# Random quadratic energies against the closed form.


@settings(max_examples=60, deadline=None)
@given(
    a=st.floats(1e-3, 1e3),
    b=st.floats(1e-3, 1e4),
    c=st.floats(-1e2, 1e2),
    d=st.floats(-1e2, 1e2),
    damping=st.one_of(st.just(0.0), st.floats(1e-6, 10.0)),
    angular=st.booleans(),
)
def test_random_quadratic_energies(a: float, b: float, c: float, d: float, damping: float, angular: bool) -> None:
    q = "theta" if angular else "x"
    text = energy(
        f"a*{q}dot**2/2",
        f"b/2*{q}**2 + c*{q} + d",
        coordinate=q,
        parameters=f"{{a: {a!r}, b: {b!r}, c: {c!r}, d: {d!r}, z: {damping!r}}}",
        more=f"dissipation: z*{q}dot**2/2\n",
    )
    obj = solved(text)
    assert obj["equilibrium"] == pytest.approx(-c / b, rel=1e-12, abs=1e-300)
    assert obj["keq"] == pytest.approx(b, rel=1e-14) and obj["inertia" if angular else "mass"] == pytest.approx(a)
    assert obj["omega"] == pytest.approx(math.sqrt(b / a), rel=1e-14)
    if damping:
        assert obj["damping_ratio"] == pytest.approx(damping / (2 * math.sqrt(a * b)), rel=1e-13)
    else:
        assert "damping_ratio" not in obj and obj["damping"] == 0.0


@settings(max_examples=30, deadline=None)
@given(m=st.floats(0.01, 100), k1=st.floats(1, 1e5), k2=st.floats(1, 1e5), x=st.sampled_from(["x", "y", "u2", "q_1"]))
def test_random_springs_in_parallel_and_series(m: float, k1: float, k2: float, x: str) -> None:
    # Two springs in series hold the mass: their stretch is shared as keq = k1·k2/(k1 + k2).
    obj = solved(
        energy(
            f"m*{x}dot**2/2",
            f"k1*k2/(k1 + k2)*{x}**2/2 + k1*{x}**2/2",
            coordinate=x,
            parameters=f"{{m: {m!r}, k1: {k1!r}, k2: {k2!r}}}",
        )
    )
    keq = k1 * k2 / (k1 + k2) + k1
    assert obj["keq"] == pytest.approx(keq, rel=1e-13) and obj["omega"] == pytest.approx(math.sqrt(keq / m), rel=1e-13)


# Input: units, coordinates, parameters.


def test_parameters_with_units_are_converted_and_the_equilibrium_too() -> None:
    obj = solved(
        energy(
            "1/2*m*xdot**2",
            "1/2*k*(x - L)**2",
            parameters='{m: "500 g", k: "2 kN/m", L: "25 mm"}',
            more="equilibrium: 20 mm\n",
        )
    )
    assert obj["mass"] == 0.5 and obj["keq"] == 2000.0 and obj["equilibrium"] == pytest.approx(0.025, rel=1e-15)
    result = CliRunner().invoke(
        app,
        ["solve", "-", "-f", "json", "--length-unit", "mm", "--stiffness-unit", "kN/m"],
        input=energy("1/2*m*xdot**2", "1/2*k*(x - L)**2", parameters='{m: "500 g", k: "2 kN/m", L: "25 mm"}'),
    )
    (converted,) = json.loads(result.stdout)
    assert converted["equilibrium"] == pytest.approx(25.0, rel=1e-14) and converted["keq"] == pytest.approx(2.0)
    assert converted["units"]["equilibrium"] == "mm"


def test_an_angle_coordinate_by_name_or_unit() -> None:
    for coordinate, angular in (("theta", True), ("phi2", True), ("psi_a", True), ("x", False), ("thetas", False)):
        (system,) = load(energy(f"1/2*{coordinate}dot**2", f"1/2*{coordinate}**2", coordinate=coordinate), "e.yaml")
        assert isinstance(system, EnergySystem) and system.angular is angular, coordinate
    (system,) = load(energy("1/2*udot**2", "1/2*u**2", coordinate="{name: u, unit: rad}"), "e.yaml")
    assert system.angular and system.family == "torsional"
    (system,) = load(energy("1/2*thetadot**2", "1/2*theta**2", coordinate="{name: theta, unit: m}"), "e.yaml")
    assert not system.angular


def test_the_unit_check_needs_every_name_to_have_a_unit() -> None:
    # A plain number has no known dimension: T = ½·m·ẋ² with m = 2 is not checked (it is
    # an energy if m is a mass); with m = "2 m" it is, and refused.
    assert solved(energy("1/2*m*xdot**2", "1/2*k*x**2", parameters="{m: 2, k: 10}"))["omega"] == pytest.approx(
        math.sqrt(5)
    )
    assert message(energy("1/2*m*xdot**2", "1/2*k*x**2", parameters='{m: "2 m", k: 10}')) == (
        "e.yaml:4: kinetic: the kinetic energy must be an energy (J = kg·m²/s²); it comes out as m³/s²"
    )
    # A number in a sum is in the unit of the other terms: (x − 0.1) is x less 0.1 m.
    assert solved(energy("1/2*m*xdot**2", "1/2*k*(x - 0.1)**2", parameters="{m: 2 kg, k: 1 kN/m}"))[
        "equilibrium"
    ] == pytest.approx(0.1, rel=1e-15)


def test_the_table_shows_the_equations() -> None:
    result = CliRunner().invoke(
        app,
        ["solve", "-"],
        input=energy("1/2*m*l**2*thetadot**2", "m*g*l*(1-cos(theta))", coordinate="theta", parameters="{m: 1, l: 1}"),
    )
    assert result.exit_code == 0
    assert "q₀ (rad)" in result.stdout and "J_eq (kg·m²)" in result.stdout and "keq (N·m/rad)" in result.stdout
    assert "  linearised: m·l²·θ̈ + g·l·m·θ = 0\n" in result.stdout
    assert "  nonlinear: m·l²·θ̈ + g·l·m·sin(θ) = 0\n" in result.stdout
    csv = CliRunner().invoke(app, ["solve", "-", "-f", "csv"], input=energy("1/2*2*xdot**2", "1/2*8*x**2"))
    assert csv.stdout.splitlines()[1] == "<stdin>#1,<stdin>#1,8.0,2.0,2.0,0.3183098861837907,3.141592653589793,"


def test_check_and_modes() -> None:
    text = energy("1/2*2*xdot**2", "1/2*8*x**2")
    assert CliRunner().invoke(app, ["check", "-"], input=text).stdout == "ok <stdin>#1 <stdin>#1: energy method in x\n"
    modes = CliRunner().invoke(app, ["modes", "-", "-f", "json"], input=text)
    ((mode,),) = [o["modes"] for o in json.loads(modes.stdout)]
    assert mode["omega"] == 2.0 and mode["shape"] == {"x": 1.0} and mode["effective_mass"] == 2.0


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("2*pi*x", "2·π·x"),
        ("k1*x**2 + kappa*x**3", "k1·x² + κ·x³"),
        ("sqrt(x)/Omega", "sqrt(x)/Ω"),
        ("x**(1/3)", "x^(1/3)"),
        ("0.5*x - 2*x**-2", "x/2 − 2/x²"),  # 0.5 is exactly ½
        ("9.81*x + 0.1", "0.1 + 9.81·x"),  # other decimals as written, never evaluated by SymPy
    ],
)
def test_how_expressions_are_written(text: str, expected: str) -> None:
    import sympy

    symbols = {n: sympy.Symbol(n) for n in ("x", "k1", "kappa", "Omega")}
    tree = E.parse(text, {n: None for n in symbols}).tree
    assert E._text(E.to_sympy(tree, symbols), E._printer({})) == expected


# Bad input: each an exact message at its field and line.

BASE = "kind: energy\ncoordinate: x\nparameters: {m: 2 kg, k: 1 kN/m}\nkinetic: 1/2*m*xdot**2\n"


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            BASE + "potential: 1/2*kk*x**2\n",
            "e.yaml:5: potential: unknown name 'kk' at character 5; did you mean 'k'? (the names are m, k, x, xdot, "
            "g and pi; give any other in 'parameters')",
        ),
        (BASE + "potential: 1/2*k*x ^ 2\n", "e.yaml:5: potential: '^' at character 9 is not a power here: write x**2"),
        (
            BASE + "potential: 1/2*k*x**2 + m*x\n",
            "e.yaml:5: potential: the term at character 14 ('m*x') is kg·m, but '1/2*k*x**2' is kg·m²/s² (an "
            "energy): a sum adds like to like",
        ),
        (
            BASE + "potential: 1/2*k*x\n",
            "e.yaml:5: potential: the potential energy must be an energy (J = kg·m²/s²); it comes out as kg·m/s² "
            "(a force)",
        ),
        (
            BASE + "potential: k*x**2*sin(x)\n",
            "e.yaml:5: potential: sin takes a plain number (an angle is one): its argument at character 12 ('x') is "
            "m (a length)",
        ),
        (
            BASE + "potential: __import__('os').system('ls')\n",
            "e.yaml:5: potential: only the functions sin, cos, tan, asin, acos, atan, sinh, cosh, tanh, exp, log, "
            "sqrt can be called, at character 1 (\"__import__('os').system('ls')\")",
        ),
        (
            BASE + "potential: k.real\n",
            "e.yaml:5: potential: an attribute (a dot after a name) is not part of an expression (an expression has "
            "numbers, names, + - * / ** and the functions sin, cos, tan, asin, acos, atan, sinh, cosh, tanh, exp, "
            "log, sqrt), at character 1 ('k.real')",
        ),
        (
            BASE + "potential: '[k for k in ()]'\n",
            "e.yaml:5: potential: a comprehension is not part of an expression (an expression has numbers, names, + "
            "- * / ** and the functions sin, cos, tan, asin, acos, atan, sinh, cosh, tanh, exp, log, sqrt), at "
            "character 1 ('[k for k in ()]')",
        ),
        (BASE + "potential: '1/2*k*x**2 +'\n", "e.yaml:5: potential: cannot read it: invalid syntax, at the end"),
        (
            BASE + "potential: 1/2*k*(x**2\n",
            "e.yaml:5: potential: cannot read it: '(' was never closed, at character 7",
        ),
        (
            BASE + "potential: 1/2*k*x**2*sinn(1)\n",
            "e.yaml:5: potential: 'sinn' at character 12 is not a function of an expression; did you mean 'sin'? "
            "(sin, cos, tan, asin, acos, atan, sinh, cosh, tanh, exp, log, sqrt)",
        ),
        (
            BASE + "potential: k*x**2*sin(1, 2)\n",
            "e.yaml:5: potential: sin takes one argument, at character 8 ('sin(1, 2)')",
        ),
        (BASE + "potential: k*x**2/0\n", "e.yaml:5: potential: division by zero, at character 8 ('0')"),
        (
            BASE + "potential: k*x**2*2**2**2**2**2\n",
            "e.yaml:5: potential: a number beyond 2^10000, at character 8 ('2**2**2**2**2')",
        ),
        (
            BASE + "potential: k*x**2*x**1000\n",
            "e.yaml:5: potential: an exponent beyond ±100, at character 11 ('1000')",
        ),
        (
            BASE + "potential: k*x**2*(1e308*10)\n",
            "e.yaml:5: potential: a number beyond the range of floating-point numbers, at character 15 ('10')",
        ),
        (
            BASE + "potential: k*x**2 + 1j\n",
            "e.yaml:5: potential: an imaginary number is not part of an expression (the energies are real), at character 10 ('1j')",
        ),
        (
            BASE + "potential: True\n",
            "e.yaml:5: potential: the potential energy is an expression as text, e.g. '1/2*k*x**2', got true",
        ),
        (BASE + "potential: ''\n", "e.yaml:5: potential: the expression is empty"),
        (BASE, "e.yaml:1: potential: missing: the potential energy in x and xdot, e.g. 'potential: 1/2*k*x**2'"),
        (
            BASE + "potential: 1/2*k*x**2\ndissipation: 1/2*c*xdot**2\n",
            "e.yaml:6: dissipation: unknown name 'c' at character 5 (the names are m, k, x, xdot, g and pi; give any "
            "other in 'parameters')",
        ),
        (
            BASE + "potential: 1/2*k*x**2\ndissipation: 1/2*m*xdot**2\n",
            "e.yaml:6: dissipation: Rayleigh's dissipation function must be a power (W = kg·m²/s³: ½·c·q̇²); it comes out "
            "as kg·m²/s² (an energy)",
        ),
        (
            BASE.replace("xdot**2", "x**2") + "potential: 1/2*k*x**2\n",
            "e.yaml:4: kinetic: the kinetic energy must depend on the rate xdot (e.g. 1/2*m*xdot**2)",
        ),
        (
            BASE + "potential: 1/2*k*x**2 + 1/2*m*xdot**2\n",
            "e.yaml:5: potential: the potential energy depends on the position alone: it has the rate xdot",
        ),
        (
            BASE + "potential: 1/2*k*x**2\nspring: 5\n",
            "e.yaml:6: spring: unknown key; expected one of name, kind, coordinate, parameters, kinetic, potential, "
            "dissipation, equilibrium, initial",
        ),
        (
            BASE + "potential: 1/2*k*x**2\nequilibrium: 3 s\n",
            "e.yaml:6: equilibrium: expected a length, got time ('3 s')",
        ),
        (
            "kind: energy\nkinetic: 1/2*xdot**2\npotential: 1/2*x**2\n",
            "e.yaml:1: coordinate: missing: name the generalised coordinate, e.g. 'coordinate: x' (its rate is then "
            "xdot) or 'coordinate: {name: theta, unit: rad}'",
        ),
        (
            "kind: energy\ncoordinate: sin\nkinetic: 1\npotential: 1\n",
            "e.yaml:2: coordinate: 'sin' cannot be the coordinate's name: it is the name of a function",
        ),
        (
            "kind: energy\ncoordinate: {name: x, unit: mm}\nkinetic: 1\npotential: 1\n",
            "e.yaml:2: coordinate.unit: the coordinate is in m (a length) or rad (an angle), got 'mm': its "
            "expressions are evaluated in SI",
        ),
        (
            "kind: energy\ncoordinate: x\nparameters: {x: 1}\nkinetic: 1\npotential: 1\n",
            "e.yaml:3: parameters.x: 'x' cannot be a parameter's name: it is the coordinate",
        ),
        (
            "kind: energy\ncoordinate: x\nparameters: {xdot: 1}\nkinetic: 1\npotential: 1\n",
            "e.yaml:3: parameters.xdot: 'xdot' cannot be a parameter's name: it is the coordinate's rate",
        ),
        (
            "kind: energy\ncoordinate: x\nparameters: {pi: 3}\nkinetic: 1\npotential: 1\n",
            "e.yaml:3: parameters.pi: 'pi' cannot be a parameter's name: it is the constant π",
        ),
        (
            "kind: energy\ncoordinate: x\nparameters: {lambda: 3}\nkinetic: 1\npotential: 1\n",
            "e.yaml:3: parameters.lambda: 'lambda' cannot be a parameter's name: it is a reserved word",
        ),
        (
            "kind: energy\ncoordinate: x\nparameters: {k-1: 3}\nkinetic: 1\npotential: 1\n",
            "e.yaml:3: parameters.k-1: 'k-1' cannot be a parameter's name: a name is a letter or _, then letters, "
            "digits or _",
        ),
        (
            "kind: energy\ncoordinate: x\nparameters: {w: 5 Hz}\nkinetic: 1\npotential: 1\n",
            "e.yaml:3: parameters.w: cannot read '5 Hz' as a parameter: Hz counts cycles, which an expression could "
            "take as 1/s or as 2π rad/s; write an angular speed in rad/s or rpm, or a rate in 1/s",
        ),
        (
            "kind: energy\ncoordinate: x\nparameters: {w: [1]}\nkinetic: 1\npotential: 1\n",
            "e.yaml:3: parameters.w: a parameter is a number (SI) or a number and a unit, e.g. '2 kN/m', got a list",
        ),
        (
            "kind: energy\ncoordinate: x\nparameters: {w: .inf}\nkinetic: 1\npotential: 1\n",
            "e.yaml:3: parameters.w: parameter w must be a finite number, got .inf",
        ),
    ],
)
def test_exact_messages(text: str, expected: str) -> None:
    assert message(text) == expected


@pytest.mark.parametrize(
    ("potential", "kinetic", "expected"),
    [
        (
            "m*g*x",
            "1/2*m*xdot**2",
            "e.yaml:5: potential: no equilibrium (∂V/∂x = 0) found near x = 0: give 'equilibrium:' closer to one (∂V/∂q there is 19.6133)",
        ),
        (
            "k*x**4",
            "1/2*m*xdot**2",
            "e.yaml:5: potential: ∂²V/∂x² is 0 at the equilibrium x = 0: no restoring stiffness to first order (a neutral equilibrium): the small motions about it are not an oscillation",
        ),
        (
            "k*log(x)",
            "1/2*m*xdot**2",
            "e.yaml:5: potential: ∂V/∂x at x = 0, where the search starts, is a division by zero",
        ),
        (
            "k*sqrt(x - 1)",
            "1/2*m*xdot**2",
            "e.yaml:5: potential: ∂V/∂x at x = 0, where the search starts, is outside the domain of a function (the square root or log of a negative number, …)",
        ),
        (
            "1/2*k*x**2",
            "1/2*m*xdot**4",
            "e.yaml:4: kinetic: ∂²T/∂xdot² at the equilibrium is 0: the kinetic energy must grow with xdot² (T = ½·M·xdot²)",
        ),
        (
            "1/2*k*x**2",
            "-1/2*m*xdot**2",
            "e.yaml:4: kinetic: ∂²T/∂xdot² at the equilibrium is -2 < 0: a kinetic energy never falls with xdot² (T = ½·M·xdot²)",
        ),
        ("1/2*k*x**2", "1/2*m*xdot**2 + m/xdot", "e.yaml:4: kinetic: the kinetic energy is not defined at xdot = 0"),
    ],
)
def test_exact_messages_of_the_solve(potential: str, kinetic: str, expected: str) -> None:
    text = energy(kinetic, potential, parameters="{m: 2, k: 1000}", more="")
    assert message(text.replace("1000}", "1000, g: 9.80665}")) == expected


def test_dimensions_in_messages() -> None:
    assert E.described(E.ENERGY) == "kg·m²/s² (an energy)"
    assert E.unit_text(E.dims(length=1) + ()) == "m" and E.unit_text(E.dims(time=-1)) == "1/s"
    assert E.described(E.dims_power(E.LENGTH, E.Fraction(1, 2))) == "m^(1/2)"


# Hostile text: bounded in time and memory, never evaluated.


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("+".join(["k*x**2"] * 2000), "the expression is 13,999 characters long: at most 10,000"),
        ("-" * 5000 + "x", "the expression is nested too deeply (at most 60 levels)"),
        ("x**" * 2000 + "2", "the expression is nested too deeply (at most 60 levels)"),
        ("(" * 250 + "x" + ")" * 250, "cannot read it: too many nested parentheses, at character 201"),
        (
            "sin(" * 70 + "x" + ")" * 70,
            "the expression is nested too deeply (at most 60 levels), at character 241 ('sin(sin(sin(sin(sin(sin(sin(s…')",
        ),
        ("9" * 5000, "an integer of more than 400 digits"),
        ("x\0", "cannot read it: source code string cannot contain null bytes"),
    ],
)
def test_hostile_expressions_are_refused(text: str, expected: str) -> None:
    if len(text) > E.MAX_CHARS:
        expected = f"the expression is {len(text):,} characters long: at most 10,000"
    with pytest.raises(E.ExpressionError) as caught:
        E.parse(text, {"x": None, "k": None})
    assert str(caught.value).startswith(expected), str(caught.value)


def test_a_long_sum_is_not_deep() -> None:
    parsed = E.parse("+".join(f"k{i}*x**2" for i in range(900)), {**{f"k{i}": None for i in range(900)}, "x": None})
    assert parsed.tree[0] == "add" and len(parsed.tree[1]) == 900


def test_differentiation_that_takes_too_long_is_stopped(monkeypatch: pytest.MonkeyPatch) -> None:
    # 50 factors: the second derivative has 2,500 terms of 50 factors each.
    monkeypatch.setattr(E, "SYMPY_SECONDS", 0.5)
    potential = "k*" + "*".join(f"sin(a*theta + {i})" for i in range(50))
    text = energy("1/2*m*thetadot**2", potential, coordinate="theta", parameters="{m: 2, k: 1000, a: 1}")
    start = time.perf_counter()
    assert (
        message(text)
        == "e.yaml:5: potential: the potential energy could not be differentiated within 0.5 s: write it more simply"
    )
    assert time.perf_counter() - start < 3.0
    import signal

    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)  # the timer is off again

    found: list[str] = []  # off the main thread, a trace function keeps the time instead
    thread = threading.Thread(target=lambda: found.append(message(text)))
    thread.start()
    thread.join(10)
    assert found == [
        "e.yaml:5: potential: the potential energy could not be differentiated within 0.5 s: write it more simply"
    ]


def test_the_time_bound_restores_what_was_there() -> None:
    import signal

    def mine(*_: object) -> None:
        pass

    previous = signal.signal(signal.SIGALRM, mine)
    try:
        with E.time_bound(5):
            pass
        assert signal.getsignal(signal.SIGALRM) is mine and signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
        with pytest.raises(E.TooLong), E.time_bound(0.05):
            while True:
                time.sleep(0.001)
    finally:
        signal.signal(signal.SIGALRM, previous)


def test_without_sympy_energy_says_which_extra(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "sympy", None)  # import sympy raises ImportError
    (system,) = load(energy("1/2*m*xdot**2", "1/2*k*x**2", parameters="{m: 1, k: 1}"), "e.yaml")  # reading needs none
    outcome = solve_item(system)
    assert str(outcome.error) == (
        "e.yaml:1: kind: energy needs sympy, which is not installed: pip install 'springnet[formula]'"
    )


def test_sympy_never_evaluates_a_decimal() -> None:
    # As a float, 1e308 would make SymPy evaluate tanh(exp(1e308)) by mpmath at once, and
    # overflow inside it; as a symbol it is a constant that differentiates away.
    obj = solved(
        energy("1/2*m*thetadot**2", "k*theta**2 + tanh(exp(1e308))", coordinate="theta", parameters="{m: 2, k: 100}")
    )
    assert obj["omega"] == pytest.approx(10.0, rel=1e-15)


ATOMS = st.sampled_from(
    ["theta", "thetadot", "k", "m", "1", "2", "0.5", "pi", "g", "0", "1e308", "-1", "1e-300", "7.5"]
)
EXPRESSIONS = st.recursive(
    ATOMS,
    lambda inner: st.one_of(
        st.tuples(st.sampled_from(E.FUNCTIONS), inner).map(lambda t: f"{t[0]}({t[1]})"),
        st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "**"]), inner).map(lambda t: f"({t[0]}){t[1]}({t[2]})"),
        inner.map(lambda t: f"-({t})"),
    ),
    max_leaves=12,
)


@settings(max_examples=150, deadline=None)
@given(kinetic=EXPRESSIONS, potential=EXPRESSIONS, start=st.sampled_from(["0", "1", "-2", "1e10"]))
def test_any_expression_solves_or_fails_cleanly(kinetic: str, potential: str, start: str) -> None:
    text = energy(
        f"1/2*m*thetadot**2 + {kinetic}",
        f"k*theta**2 + {potential}",
        coordinate="theta",
        parameters="{m: 2, k: 100}",
        more=f"equilibrium: {start}\ninitial: {{x0: 0.1}}\n",
    )
    outcome = one(text)
    if isinstance(outcome, Failure):
        assert "internal error" not in str(outcome.error)
        assert outcome.error.field in ("kinetic", "potential"), outcome.error
        return
    obj = outcome.to_dict()
    assert obj["keq"] != 0.0 and obj["inertia"] > 0.0
    assert obj["equation"] is None or obj["equation"].endswith(" = 0")


def test_the_evaluator_refuses_what_is_not_real() -> None:
    import sympy

    x = sympy.Symbol("x")
    with pytest.raises(E.EvaluationError, match="not a real number"):
        E.Program(sympy.sqrt(-1) * x, (x,))(1.0)
    with pytest.raises(E.EvaluationError, match="beyond the range"):
        E.Program(sympy.exp(x), (x,))(1e6)
    assert E.Program(sympy.sin(x) ** 2 + sympy.cos(x) ** 2, (x,))(0.7) == pytest.approx(1.0, rel=1e-15)
