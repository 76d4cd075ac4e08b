"""Inputs as textbooks give them (issue #15): damping by its ratio, its logarithmic decrement
or an amplitude ratio; the springs by their static deflection; and the course's kinematics
(§2.3) of the free motion. Oracles: the closed forms written here (mpmath where it counts),
the motion sampled and measured, finite differences, an ODE integrated here."""

from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from springnet import Failure, solve_text
from springnet.cli import app
from springnet.loader import load
from springnet.model import ModalResult, Result, System
from springnet.pipeline import response
from springnet.units import OutputUnits

ROOT = Path(__file__).resolve().parent.parent
G = 9.80665


def solved(text: str) -> Result | ModalResult:
    (outcome,) = solve_text(textwrap.dedent(text), "t.yaml")
    assert not isinstance(outcome, Failure), outcome.error
    return outcome


def messages(text: str) -> list[str]:
    return [str(o.error) for o in solve_text(textwrap.dedent(text), "t.yaml") if isinstance(o, Failure)]


def zeta_of_decrement(delta: float) -> float:
    """ζ = δ/√(4π² + δ²), to 30 digits."""
    with mpmath.workdps(30):
        d = mpmath.mpf(delta)
        return float(d / mpmath.sqrt(4 * mpmath.pi**2 + d * d))


def decrement_of_zeta(zeta: float) -> float:
    """δ = 2πζ/√(1 − ζ²), to 30 digits."""
    with mpmath.workdps(30):
        z = mpmath.mpf(zeta)
        return float(2 * mpmath.pi * z / mpmath.sqrt(1 - z * z))


# --- the conversions, in closed form ---------------------------------------------------


@pytest.mark.parametrize("zeta", [1e-4, 0.01, 0.05, 0.3, 0.7, 0.99])
def test_the_log_decrement_and_the_ratio_are_inverses(zeta: float) -> None:
    delta = decrement_of_zeta(zeta)
    r = solved(f"mass: 3\nsprings: [[mass, ground, 1200]]\ndamping: {{log_decrement: {delta!r}}}\n")
    assert r.damping is not None
    assert r.damping.ratio == pytest.approx(zeta, rel=1e-14)
    assert r.damping.log_decrement == delta  # as given
    back = solved(f"mass: 3\nsprings: [[mass, ground, 1200]]\ndamping: {{ratio: {zeta!r}}}\n")
    assert back.damping is not None
    assert back.damping.log_decrement == pytest.approx(delta, rel=1e-13)


def test_c_is_two_zeta_root_km_after_the_reduction() -> None:
    # Two springs in series and one in parallel: keq = 600·300/900 + 400 = 600 N/m.
    r = solved(
        """\
        mass: 2.5
        springs: [[mass, n, 600], [n, ground, 300], [mass, ground, 400]]
        damping: {ratio: 0.08}
        """
    )
    assert r.reduction is not None and r.damping is not None
    assert r.reduction.keq == pytest.approx(600.0, rel=1e-15)
    assert r.damping.c == pytest.approx(2 * 0.08 * math.sqrt(600.0 * 2.5), rel=1e-15)
    assert r.damping.ratio == 0.08
    out = r.to_dict()
    assert out["damping"] == r.damping.c
    assert out["damping_from"] == {"ratio": 0.08}
    assert out["regime"] == "underdamped"
    assert "ζ = 0.08: c = 2ζ√(keq·m) = 6.19677 N·s/m, underdamped" in out["notes"]


def test_the_amplitude_ratio_over_n_cycles() -> None:
    # The amplitude halves in 3 cycles: x_(n+3)/x_n = 0.5, δ = ln 2 / 3.
    r = solved("mass: 1\nsprings: [[mass, ground, 100]]\ndamping: {amplitude_ratio: 0.5, cycles: 3}\n")
    assert r.damping is not None
    delta = math.log(2.0) / 3.0
    assert r.damping.ratio == pytest.approx(zeta_of_decrement(delta), rel=1e-14)
    assert r.damping.log_decrement == pytest.approx(delta, rel=1e-13)
    assert r.damping.c == pytest.approx(2 * zeta_of_decrement(delta) * math.sqrt(100.0), rel=1e-14)
    assert r.to_dict()["damping_from"] == {"amplitude_ratio": 0.5, "cycles": 3.0}
    (note,) = [n for n in r.to_dict()["notes"] if "cycles" in n]
    assert note.startswith("the amplitude falls to 0.5 of itself in 3 cycles: δ = ln(1/0.5)/3 = 0.231049")


@pytest.mark.parametrize(("zeta", "regime"), [(1.0, "critically damped"), (2.5, "overdamped"), (0.999, "underdamped")])
def test_ratios_of_one_and_more_are_critically_or_overdamped(zeta: float, regime: str) -> None:
    r = solved(f"mass: 1\nsprings: [[mass, ground, 400]]\ndamping: {{ratio: {zeta}}}\ninitial: {{x0: 0.01}}\n")
    assert r.damping is not None and r.damping.regime == regime
    assert r.damping.c == pytest.approx(2 * zeta * 20.0, rel=1e-15)
    assert r.to_dict()["notes"][-1].endswith(regime)


def test_a_torsional_rotor_takes_its_c_in_n_m_s_per_rad() -> None:
    text = "kind: torsional\ninertia: 0.04\nsprings: [[mass, ground, 1000]]\ndamping: {log_decrement: 0.3}\n"
    r = solved(text)
    assert r.damping is not None
    assert r.damping.c == pytest.approx(2 * zeta_of_decrement(0.3) * math.sqrt(1000 * 0.04), rel=1e-14)
    assert any("c = 2ζ√(keq·J) = " in n and n.endswith("N·m·s/rad, underdamped") for n in r.to_dict()["notes"])
    us = OutputUnits("us").convert(r.to_dict(), "torsional")
    assert us["units"]["damping"] == "lbf*in*s/rad"
    assert us["damping"] == pytest.approx(r.damping.c / (4.4482216152605 * 0.0254), rel=1e-12)


def test_given_damping_is_the_damper_of_that_c() -> None:
    """The same system with the derived c as a damper: every figure the same."""
    text = "mass: 7\nsprings: [[mass, ground, 3.0e4]]\ninitial: {x0: 0.002, v0: -0.1}\n"
    given = solved(text + "damping: {ratio: 0.12}\n")
    assert given.damping is not None
    damper = solved(text + f"dampers: [[mass, ground, {given.damping.c!r}]]\n")
    a, b = given.to_dict(), damper.to_dict()
    for key in ("damping", "critical_damping", "decay_rate", "damped_omega", "amplitude", "phase", "total_energy"):
        assert a[key] == pytest.approx(b[key], rel=1e-14), key
    assert a["regime"] == b["regime"] == "underdamped"
    assert a["damping_ratio"] == pytest.approx(b["damping_ratio"], rel=1e-14)
    assert "damping_from" not in b


@settings(max_examples=150, deadline=None)
@given(
    zeta=st.floats(1e-4, 5.0),
    m=st.floats(1e-3, 1e5),
    k=st.floats(1e-2, 1e8),
)
def test_any_ratio_mass_and_stiffness(zeta: float, m: float, k: float) -> None:
    r = solved(f"mass: {m!r}\nsprings: [[mass, ground, {k!r}]]\ndamping: {{ratio: {zeta!r}}}\n")
    assert r.damping is not None
    assert r.damping.c == pytest.approx(2 * zeta * math.sqrt(k * m), rel=1e-14)
    assert r.damping.critical == pytest.approx(2 * math.sqrt(k * m), rel=1e-14)
    assert r.damping.decay_rate == pytest.approx(zeta * math.sqrt(k / m), rel=1e-14)
    expected = "underdamped" if zeta < 1 - 1e-9 else "overdamped" if zeta > 1 + 1e-9 else "critically damped"
    assert r.damping.regime == expected
    if expected == "underdamped":
        assert r.damping.log_decrement == pytest.approx(decrement_of_zeta(zeta), rel=1e-11)


@settings(max_examples=100, deadline=None)
@given(delta=st.floats(1e-6, 50.0), ratio=st.floats(1e-6, 0.999), cycles=st.floats(0.5, 40.0))
def test_any_decrement_and_amplitude_ratio(delta: float, ratio: float, cycles: float) -> None:
    r = solved(f"mass: 2\nsprings: [[mass, ground, 50]]\ndamping: {{log_decrement: {delta!r}}}\n")
    assert r.damping is not None
    assert r.damping.ratio == pytest.approx(zeta_of_decrement(delta), rel=1e-14)
    r = solved(f"mass: 2\nsprings: [[mass, ground, 50]]\ndamping: {{amplitude_ratio: {ratio!r}, cycles: {cycles!r}}}\n")
    assert r.damping is not None
    with mpmath.workdps(30):
        d = -mpmath.log(mpmath.mpf(ratio)) / mpmath.mpf(cycles)
    assert r.damping.ratio == pytest.approx(zeta_of_decrement(float(d)), rel=1e-13)


# --- the motion decays by the decrement it was given ------------------------------------


def peaks(t: np.ndarray, x: np.ndarray) -> list[tuple[float, float]]:
    """The local maxima of a sampled x(t), each refined by the parabola through its three samples."""
    out = []
    for i in range(1, len(x) - 1):
        if x[i] > x[i - 1] and x[i] >= x[i + 1]:
            y0, y1, y2 = x[i - 1], x[i], x[i + 1]
            h = t[1] - t[0]
            shift = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
            out.append((t[i] + shift * h, y1 - 0.25 * (y0 - y2) * shift))
    return out


@pytest.mark.parametrize(
    "damping", ["{log_decrement: 0.3}", "{amplitude_ratio: 0.5, cycles: 3}", "{ratio: 0.02}", "{log_decrement: 2.0}"]
)
def test_the_free_response_decays_by_the_given_decrement(damping: str) -> None:
    m, k = 4.0, 2500.0
    r = solved(f"mass: {m}\nsprings: [[mass, ground, {k}]]\ndamping: {damping}\ninitial: {{x0: 0.01, v0: 0.3}}\n")
    assert isinstance(r, Result) and r.damping is not None
    if "log_decrement" in damping:
        delta = float(damping.split(":")[1].strip(" }"))
    elif "amplitude_ratio" in damping:
        delta = math.log(2.0) / 3.0
    else:
        delta = decrement_of_zeta(0.02)
    zeta = zeta_of_decrement(delta)
    period = 2 * math.pi / (math.sqrt(k / m) * math.sqrt(1 - zeta * zeta))  # T_d, in closed form
    motion = response(r, duration=3.2 * period, points=64001)
    found = peaks(motion.t, motion.x)
    assert len(found) >= 3
    for (t1, x1), (t2, x2) in zip(found, found[1:], strict=False):
        assert math.log(x1 / x2) == pytest.approx(delta, rel=2e-6)
        assert t2 - t1 == pytest.approx(period, rel=1e-6)


# --- static deflection -----------------------------------------------------------------


def test_static_deflection_stands_for_the_springs() -> None:
    r = solved("mass: 100\nstatic_deflection: 25 mm\n")
    assert r.reduction is not None
    assert r.reduction.keq == pytest.approx(100 * G / 0.025, rel=1e-15)
    assert r.oscillation.frequency == pytest.approx(math.sqrt(G / 0.025) / (2 * math.pi), rel=1e-14)
    out = r.to_dict()
    assert out["static_deflection"] == pytest.approx(0.025, rel=1e-15)
    assert out["notes"][0] == "k = m·g/δ = 39226.6 N/m from the static deflection δ = 0.025 m (g = 9.80665 m/s²)"
    (system,) = load("mass: 100\nstatic_deflection: 25 mm\n")
    assert isinstance(system, System) and system.static_deflection == 0.025 and system.gravity == G
    assert system.springs[0][:3] == ("k1", "mass", "ground")


def test_static_deflection_with_a_weight_another_gravity_and_a_node() -> None:
    # On the Moon: W = 162 N, g = 1.62 m/s², so m = 100 kg; k = W/δ.
    r = solved("weight: 162 N\ngravity: 1.62\nstatic_deflection: 0.1\n")
    assert r.reduction is not None
    assert r.system.mass == pytest.approx(100.0, rel=1e-15)
    assert r.reduction.keq == pytest.approx(1620.0, rel=1e-15)
    assert r.oscillation.omega == pytest.approx(math.sqrt(1.62 / 0.1), rel=1e-15)
    r = solved("mass: {value: 2, at: cart}\nground: [wall, floor]\nstatic_deflection: 1 in\n")
    assert r.system.springs[0][:3] == ("k1", "cart", "wall")
    assert r.reduction is not None and r.reduction.keq == pytest.approx(2 * G / 0.0254, rel=1e-15)


def test_the_isolator_of_issue_14() -> None:
    """25 mm of static deflection: f_n = √(g/δ)/2π = 3.15 Hz; at 1500 rpm with ζ = 0.05,
    T = √(1 + (2ζr)²)/√((1 − r²)² + (2ζr)²) = 0.0206, 97.9% isolation."""
    (r,) = solve_text((ROOT / "examples" / "isolator-deflection.yaml").read_text(), "isolator-deflection.yaml")
    assert isinstance(r, Result) and r.damping is not None
    fn = math.sqrt(G / 0.025) / (2 * math.pi)
    assert r.oscillation.frequency == pytest.approx(fn, rel=1e-14)
    assert round(r.oscillation.frequency, 2) == 3.15
    assert r.damping.ratio == 0.05
    state = r.extra["steady_state"]
    ratio = 25.0 / fn
    two_zeta_r = 2 * 0.05 * ratio
    T = math.sqrt(1 + two_zeta_r**2) / math.sqrt((1 - ratio**2) ** 2 + two_zeta_r**2)
    assert state["transmissibility"] == pytest.approx(T, rel=1e-12)
    assert round(state["transmissibility"], 4) == 0.0206
    assert round(100 * state["isolation"], 1) == 97.9
    assert state["transmitted_force"] == pytest.approx(250 * T, rel=1e-12)


# --- kinematics (§2.3) -------------------------------------------------------------------


def derivative(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.gradient(y, t, edge_order=2)


@pytest.mark.parametrize(("x0", "v0"), [(0.01, 0.0), (0.0, -0.4), (-0.003, 0.25)])
def test_kinematics_of_the_undamped_motion_against_finite_differences(x0: float, v0: float) -> None:
    m, k = 2.0, 800.0
    r = solved(f"mass: {m}\nsprings: [[mass, ground, {k}]]\ninitial: {{x0: {x0}, v0: {v0}}}\n")
    assert isinstance(r, Result) and r.motion is not None
    w = math.sqrt(k / m)
    A = math.hypot(x0, v0 / w)
    out = r.to_dict()
    assert out["velocity_amplitude"] == pytest.approx(w * A, rel=1e-15)
    assert out["acceleration_amplitude"] == pytest.approx(w * w * A, rel=1e-15)
    assert out["total_energy"] == pytest.approx(0.5 * k * x0 * x0 + 0.5 * m * v0 * v0, rel=1e-14)
    motion = response(r, duration=2 * 2 * math.pi / w, points=40001)
    v = derivative(motion.t, motion.x)
    a = derivative(motion.t, v)
    assert np.max(np.abs(v)) == pytest.approx(out["velocity_amplitude"], rel=1e-6)
    assert np.max(np.abs(a)) == pytest.approx(out["acceleration_amplitude"], rel=1e-5)
    energy = 0.5 * k * motion.x**2 + 0.5 * m * v**2
    assert np.allclose(energy[2:-2], out["total_energy"], rtol=1e-6)


@pytest.mark.parametrize("zeta", [0.02, 0.2, 0.6])
def test_kinematics_of_a_damped_motion_are_its_envelopes_at_t0(zeta: float) -> None:
    m, k, x0, v0 = 1.5, 600.0, 0.02, 0.5
    r = solved(
        f"mass: {m}\nsprings: [[mass, ground, {k}]]\ndamping: {{ratio: {zeta}}}\ninitial: {{x0: {x0}, v0: {v0}}}\n"
    )
    assert isinstance(r, Result) and r.motion is not None
    w0 = math.sqrt(k / m)
    beta, wd = zeta * w0, w0 * math.sqrt(1 - zeta * zeta)
    A = math.hypot(x0, (v0 + beta * x0) / wd)  # x = A e^(−βt) cos(ω_d t − φ)
    out = r.to_dict()
    assert out["amplitude"] == pytest.approx(A, rel=1e-14)
    assert out["velocity_amplitude"] == pytest.approx(w0 * A, rel=1e-14)
    assert out["acceleration_amplitude"] == pytest.approx(w0 * w0 * A, rel=1e-14)
    assert out["total_energy"] == pytest.approx(0.5 * k * A * A, rel=1e-14)
    # Measured: the motion's v and a with their decay e^(−βt) taken out swing to ω₀A and ω₀²A,
    # and its energy ½kx² + ½mv² so restored swings between (1 ∓ ζ)·½kA².
    period = 2 * math.pi / wd
    motion = response(r, duration=2 * period, points=80001)
    grow = np.exp(beta * motion.t)
    v = derivative(motion.t, motion.x)
    a = derivative(motion.t, v)
    assert np.max(np.abs(v * grow)) == pytest.approx(out["velocity_amplitude"], rel=1e-6)
    assert np.max(np.abs(a * grow)) == pytest.approx(out["acceleration_amplitude"], rel=1e-5)
    energy = (0.5 * k * motion.x**2 + 0.5 * m * v**2) * grow**2
    inner = energy[5:-5]
    assert inner.max() == pytest.approx((1 + zeta) * out["total_energy"], rel=1e-6)
    assert inner.min() == pytest.approx((1 - zeta) * out["total_energy"], rel=1e-6)


def test_a_figure_beyond_the_floats_is_left_out_and_said() -> None:
    # ω = √(k/m) = 1e200 rad/s and A = 1 m: ωA and ½kA² fit in floats, ω²A = 1e400 does not.
    out = solved("mass: 1e-300\nsprings: [[mass, ground, 1e100]]\ninitial: {x0: 1}\n").to_dict()
    assert out["velocity_amplitude"] == pytest.approx(1e200, rel=1e-15)
    assert out["total_energy"] == pytest.approx(0.5e100, rel=1e-15)
    assert "acceleration_amplitude" not in out
    assert out["notes"] == ["the acceleration amplitude ω²·A is beyond the range of floating-point numbers: left out"]


def test_no_kinematics_without_an_amplitude() -> None:
    out = solved("mass: 1\nsprings: [[mass, ground, 400]]\ndamping: {ratio: 2}\ninitial: {x0: 0.01}\n").to_dict()
    assert "constants" in out
    assert not {"velocity_amplitude", "acceleration_amplitude", "total_energy"} & set(out)
    assert not {"velocity_amplitude", "amplitude"} & set(solved("mass: 1\nsprings: [[mass, ground, 4]]\n").to_dict())


def test_kinematics_of_a_rotor() -> None:
    J, kappa, theta0, rate0 = 0.01, 157.08, 0.05, 2.0
    r = solved(
        f"kind: torsional\ninertia: {J}\nsprings: [[mass, ground, {kappa}]]\ninitial: {{x0: {theta0}, v0: {rate0}}}\n"
    )
    w = math.sqrt(kappa / J)
    A = math.hypot(theta0, rate0 / w)
    out = r.to_dict()
    assert out["velocity_amplitude"] == pytest.approx(w * A, rel=1e-15)  # rad/s
    assert out["acceleration_amplitude"] == pytest.approx(w * w * A, rel=1e-15)  # rad/s²
    assert out["total_energy"] == pytest.approx(0.5 * kappa * theta0**2 + 0.5 * J * rate0**2, rel=1e-14)  # J
    converted = OutputUnits("si", {"angle": "deg", "time": "ms", "energy": "mJ"}).convert(out, "torsional")
    assert converted["units"]["velocity_amplitude"] == "deg/ms"
    assert converted["units"]["acceleration_amplitude"] == "deg/ms**2"
    assert converted["velocity_amplitude"] == pytest.approx(math.degrees(w * A) / 1e3, rel=1e-14)
    assert converted["acceleration_amplitude"] == pytest.approx(math.degrees(w * w * A) / 1e6, rel=1e-14)
    assert converted["total_energy"] == pytest.approx(out["total_energy"] * 1e3, rel=1e-14)


def integrated_swing(w0: float, theta0: float, rate0: float) -> tuple[float, float]:
    """The largest |θ'| and |θ''| of θ'' = −ω₀² sin θ over a few swings, integrated here."""
    from scipy.integrate import solve_ivp

    t = np.linspace(0.0, 4 * 2 * math.pi / w0, 200001)
    sol = solve_ivp(
        lambda _t, y: [y[1], -w0 * w0 * math.sin(y[0])],
        (0.0, t[-1]),
        [theta0, rate0],
        t_eval=t,
        rtol=1e-12,
        atol=1e-14,
        method="DOP853",
    )
    theta, rate = sol.y
    return float(np.max(np.abs(rate))), float(np.max(np.abs(w0 * w0 * np.sin(theta))))


@pytest.mark.parametrize(("theta0", "rate0"), [(0.1, 0.0), (1.0472, 0.0), (0.5, 3.0), (2.5, 0.0)])
def test_a_pendulums_kinematics_are_of_its_true_swing(theta0: float, rate0: float) -> None:
    m, r_cm, j = 3.0, 0.5, 1.0
    text = (
        f"kind: compound\nmass: {m}\npivot_to_cm: {r_cm}\ninertia_pivot: {j}\ninitial: {{x0: {theta0}, v0: {rate0}}}\n"
    )
    out = solved(text).to_dict()
    w0 = math.sqrt(m * G * r_cm / j)
    top = out["amplitude_angle"]
    assert out["velocity_amplitude"] == pytest.approx(2 * w0 * math.sin(top / 2), rel=1e-13)
    assert out["acceleration_amplitude"] == pytest.approx(w0 * w0 * math.sin(min(top, math.pi / 2)), rel=1e-13)
    # Its energy: m·g·r·(1 − cos θ₀) = ½Jθ'(0)² + m·g·r·(1 − cos θ(0)).
    start = 0.5 * j * rate0**2 + m * G * r_cm * (1 - math.cos(theta0))
    assert out["total_energy"] == pytest.approx(start, rel=1e-12)
    speed, accel = integrated_swing(w0, theta0, rate0)
    assert out["velocity_amplitude"] == pytest.approx(speed, rel=1e-7)
    assert out["acceleration_amplitude"] == pytest.approx(accel, rel=1e-6)


def test_a_simple_pendulum_has_no_energy_without_a_mass() -> None:
    out = solved("kind: pendulum\nlength: 1\ninitial: {x0: 0.2}\n").to_dict()
    w0 = math.sqrt(G)
    assert out["velocity_amplitude"] == pytest.approx(2 * w0 * math.sin(0.1), rel=1e-14)
    assert out["acceleration_amplitude"] == pytest.approx(w0 * w0 * math.sin(0.2), rel=1e-14)
    assert "total_energy" not in out


def test_kinematics_in_the_table_and_in_units() -> None:
    path = str(ROOT / "examples" / "isolator-deflection.yaml")
    done = CliRunner().invoke(app, ["solve", path, "--format", "json", "--length-unit", "mm", "--energy-unit", "mJ"])
    assert done.exit_code == 0, done.output
    (out,) = json.loads(done.stdout)
    plain = solved((ROOT / "examples" / "isolator-deflection.yaml").read_text()).to_dict()
    assert out["units"]["velocity_amplitude"] == "mm/s"
    assert out["units"]["acceleration_amplitude"] == "mm/s**2"
    assert out["units"]["total_energy"] == "mJ"
    assert out["velocity_amplitude"] == pytest.approx(plain["velocity_amplitude"] * 1e3, rel=1e-14)
    assert out["acceleration_amplitude"] == pytest.approx(plain["acceleration_amplitude"] * 1e3, rel=1e-14)
    assert out["total_energy"] == pytest.approx(plain["total_energy"] * 1e3, rel=1e-14)
    table = CliRunner().invoke(app, ["solve", path, "--format", "table", "--length-unit", "mm"]).stdout
    header = next(line for line in table.splitlines() if "v amp" in line)
    assert "v amp (mm/s)" in header and "a amp (mm/s²)" in header and "E (J)" in header
    row = table.splitlines()[table.splitlines().index(header) + 1]
    assert f"{plain['velocity_amplitude'] * 1e3:.6g}" in row.split()


# --- several masses: one damping key, one design --------------------------------------------

TWO = "masses: {a: 1, b: 2}\nsprings: [[ground, a, 100], [a, b, 50]]\n"


def test_several_masses_take_a_ratio_as_modal() -> None:
    modal = solved(TWO + "damping: {modal: 0.03}\n")
    ratio = solved(TWO + "damping: {ratio: 0.03}\n")
    assert isinstance(modal, ModalResult) and isinstance(ratio, ModalResult)
    assert modal.to_dict() == {**ratio.to_dict(), "source": modal.source}
    decrement = solved(TWO + "damping: {log_decrement: 0.4}\n")
    assert isinstance(decrement, ModalResult)
    assert [m.damping_ratio for m in decrement.modes.modes] == pytest.approx([zeta_of_decrement(0.4)] * 2, rel=1e-14)
    assert solved(TWO + "damping: {ratio: 0}\n").to_dict()["modes"][0]["damping_ratio"] == 0.0


# --- errors, each at its place -------------------------------------------------------------------

ONE = "mass: 1\nsprings: [[mass, ground, 100]]\n"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            ONE + "dampers: [[mass, ground, 1]]\ndamping: {ratio: 0.1}\n",
            "t.yaml:4: damping: give 'dampers' or 'damping', not both: 'damping' gives the whole c = 2ζ√(keq·m)",
        ),
        (
            "kind: torsional\ninertia: 1\nsprings: [[mass, ground, 1]]\ndamping: {ratio: 0.1}\ndampers: []\n",
            "t.yaml:4: damping: give 'dampers' or 'damping', not both: 'damping' gives the whole c = 2ζ√(keq·J)",
        ),
        (
            ONE + "damping: {ratio: 0}\n",
            "t.yaml:3: damping.ratio: a damping ratio of 0 is no damping: leave 'damping' out, or give ζ > 0",
        ),
        (ONE + "damping: {ratio: -0.1}\n", "t.yaml:3: damping.ratio: a damping ratio must not be negative, got -0.1"),
        (
            ONE + "damping: {ratio: .inf}\n",
            "t.yaml:3: damping.ratio: a damping ratio must be a finite number, got .inf",
        ),
        (
            ONE + "damping: {log_decrement: 0}\n",
            "t.yaml:3: damping.log_decrement: a logarithmic decrement δ = ln(x_n/x_(n+1)) of a decaying motion "
            "is positive, got 0.0",
        ),
        (
            ONE + "damping: {log_decrement: high}\n",
            "t.yaml:3: damping.log_decrement: a logarithmic decrement must be a finite number, got 'high'",
        ),
        (
            ONE + "damping: {amplitude_ratio: 2, cycles: 3}\n",
            "t.yaml:3: damping.amplitude_ratio: amplitude_ratio is x_(n+N)/x_n, the later amplitude over the "
            "earlier: a decay is between 0 and 1, got 2.0 (did you mean 0.5, the later over the earlier?)",
        ),
        (
            ONE + "damping: {amplitude_ratio: 0, cycles: 3}\n",
            "t.yaml:3: damping.amplitude_ratio: amplitude_ratio is x_(n+N)/x_n, the later amplitude over the "
            "earlier: a decay is between 0 and 1, got 0.0",
        ),
        (
            ONE + "damping: {amplitude_ratio: 0.5}\n",
            "t.yaml:3: damping: give the cycles the amplitude falls over, e.g. {amplitude_ratio: 0.5, cycles: 3}",
        ),
        (
            ONE + "damping: {amplitude_ratio: 0.5, cycles: 0}\n",
            "t.yaml:3: damping.cycles: cycles must be a positive finite number, got 0",
        ),
        (
            ONE + "damping: {amplitude_ratio: 0.5, cycles: 5e-324}\n",
            "t.yaml:3: damping.cycles: the logarithmic decrement ln(1/amplitude_ratio)/cycles is beyond the floats",
        ),
        (
            ONE + "damping: {cycles: 3}\n",
            "t.yaml:3: damping.cycles: cycles goes with amplitude_ratio: {ratio: 0.05}, {log_decrement: 0.3} or "
            "{amplitude_ratio: 0.5, cycles: 3}",
        ),
        (
            ONE + "damping: {ratio: 0.1, cycles: 3}\n",
            "t.yaml:3: damping.cycles: cycles goes with amplitude_ratio, not ratio",
        ),
        (
            ONE + "damping: {ratio: 0.1, log_decrement: 0.3}\n",
            "t.yaml:3: damping.log_decrement: give one form of damping, not both 'ratio' and 'log_decrement'",
        ),
        (
            ONE + "damping: {zeta: 0.1}\n",
            "t.yaml:3: damping.zeta: unknown key; expected one of ratio, modal, log_decrement, amplitude_ratio, cycles",
        ),
        (
            ONE + "damping: 0.05\n",
            "t.yaml:3: damping: give the damping as {ratio: 0.05}, {log_decrement: 0.3} or "
            "{amplitude_ratio: 0.5, cycles: 3}, or 'dampers'; got 0.05",
        ),
        (
            TWO + "damping: {log_decrement: -1}\n",
            "t.yaml:3: damping.log_decrement: a logarithmic decrement δ = ln(x_n/x_(n+1)) of a decaying motion "
            "is positive, got -1.0",
        ),
        (
            TWO + "damping: {modal: 0.1, ratio: 0.1}\n",
            "t.yaml:3: damping.modal: give one form of damping, not both 'ratio' and 'modal'",
        ),
        (
            ONE + "damping: {ratio: 1e307}\n",
            "t.yaml:3: damping: the damping coefficient c = 2ζ√(k·m) is beyond the range of floating-point numbers "
            "(2e+308)",
        ),
        (
            "mass: 1\nsprings: [[mass, ground, 1]]\nstatic_deflection: 1 mm\n",
            "t.yaml:3: static_deflection: give 'springs' or 'static_deflection', not both: k = m·g/δ stands for "
            "the springs",
        ),
        (
            "mass: 1\nstatic_deflection: -1 mm\n",
            "t.yaml:2: static_deflection: the static deflection must be a positive finite number, got '-1 mm'",
        ),
        (
            "mass: 1\nstatic_deflection: 1 kg\n",
            "t.yaml:2: static_deflection: expected a length, got mass ('1 kg')",
        ),
        (
            "mass: 1e300\nstatic_deflection: 1e-300\n",
            "t.yaml:2: static_deflection: the stiffness m·g/δ is beyond the range of floating-point numbers (inf)",
        ),
        (
            "masses: {a: 1}\nstatic_deflection: 1 mm\n",
            "t.yaml:2: static_deflection: static_deflection (k = m·g/δ) stands for the springs of one mass "
            "('mass:'): several masses need their springs",
        ),
        (
            "kind: torsional\ninertia: 1\nstatic_deflection: 1 mm\n",
            "t.yaml:3: static_deflection: static_deflection (k = m·g/δ) is for a mass on springs under gravity, "
            "not a torsional system",
        ),
    ],
)
def test_exact_message(text: str, message: str) -> None:
    assert messages(text) == [message]


def test_the_example_is_valid_for_the_schema() -> None:
    import jsonschema

    from springnet import schema

    validator = jsonschema.Draft202012Validator(schema.build())
    for good in (
        {"mass": 1, "static_deflection": "25 mm", "damping": {"amplitude_ratio": 0.5, "cycles": 3}},
        {"mass": 1, "springs": [["mass", "ground", 1]], "damping": {"log_decrement": 0.3}},
        {"masses": {"a": 1}, "springs": [["a", "ground", 1]], "damping": {"ratio": 0.02}},
    ):
        validator.validate(good)
    for bad in (
        {"mass": 1, "static_deflection": "25 mm", "springs": [["mass", "ground", 1]]},
        {"mass": 1, "springs": [["mass", "ground", 1]], "damping": {"ratio": 0.1}, "dampers": []},
        {"mass": 1, "springs": [["mass", "ground", 1]], "damping": {"amplitude_ratio": 2, "cycles": 1}},
        {"mass": 1, "springs": [["mass", "ground", 1]], "damping": {"amplitude_ratio": 0.5}},
        {"masses": {"a": 1}, "static_deflection": 0.01},
    ):
        assert list(validator.iter_errors(bad)), bad


def test_design_varies_the_static_deflection_not_its_spring() -> None:
    """f = √(g/δ)/2π: 3 Hz wants δ = g/(2π·3)²."""
    path = str(ROOT / "examples" / "isolator-deflection.yaml")
    done = CliRunner().invoke(app, ["design", path, "--vary", "static_deflection", "--target", "3 Hz", "-f", "json"])
    assert done.exit_code == 0, done.output
    (row,) = json.loads(done.stdout)
    assert row["value"] == pytest.approx(G / (2 * math.pi * 3.0) ** 2, rel=1e-9)
    refused = CliRunner().invoke(app, ["design", path, "--vary", "k1", "--target", "3 Hz"])
    assert refused.exit_code != 0
    assert "no parameter 'k1' to vary; it has: mass, gravity, static_deflection" in refused.output
