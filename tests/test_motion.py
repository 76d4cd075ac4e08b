"""Every number right, or refused: the dynamics against mpmath, and the pendulum's large swings.

The oracles here are written from the definitions, in mpmath at 50 digits and more (a
float is an exact binary fraction, so each takes the very floats springnet was given):
ω = √(k/m), ζ = c/(2√(k·m)), ω_d = √(k/m − c²/4m²), the roots of m·s² + c·s + k = 0,
the amplitude from the energy equation 1 − cos θ₀ = 1 − cos θ(0) + θ'(0)²/2ω₀² solved
by acos, the period 4K(m)/ω₀ by mpmath.ellipk, the motion from rest by Jacobi's cd.
"""

from __future__ import annotations

import json
import math
import sys
import textwrap
import time
from typing import Any

import mpmath
import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from springnet import Pendulum, Result, UnsolvableError, solve_text
from springnet.cli import app
from springnet.dynamics import (
    CRITICAL_TOLERANCE,
    MOTION_NONLINEAR,
    MOTION_SMALL_ANGLE,
    MOTION_UPSIDE_DOWN,
    damping,
    free_motion,
    natural,
    pendulum_amplitude,
    pendulum_motion,
    pendulum_swing,
    period_at_amplitude,
    sample,
    small_angle_enough,
)
from springnet.model import Failure
from springnet.pipeline import response

TINY, MAX = sys.float_info.min, sys.float_info.max
G = 9.80665
runner = CliRunner()
mpf = mpmath.mpf


def rel(value: float, exact: mpmath.mpf) -> float:
    """|value − exact| / |exact|, in mpmath (0 when both are 0)."""
    if exact == 0:
        return 0.0 if value == 0 else math.inf
    return float(abs(mpf(value) - exact) / abs(exact))


def in_range(x: mpmath.mpf) -> bool:
    """Whether a value is a float that keeps its precision: a normal float, or zero."""
    return x == 0 or TINY <= abs(x) <= MAX


def one(text: str):  # noqa: ANN201
    (outcome,) = solve_text(textwrap.dedent(text), "p.yaml")
    return outcome


def log_uniform(lo: float, hi: float) -> st.SearchStrategy[float]:
    """Floats from lo to hi, uniform in their logarithm."""
    return st.floats(math.log10(lo), math.log10(hi)).map(lambda e: min(max(10.0**e if e < 308 else hi, lo), hi))


# --- ω, f, T over the whole float range -------------------------------------------------


def mp_natural(k: float, m: float) -> tuple[mpmath.mpf, mpmath.mpf, mpmath.mpf]:
    with mpmath.workdps(50):
        w = mpmath.sqrt(mpf(k) / mpf(m))
        return +w, w / (2 * mpmath.pi), 2 * mpmath.pi / w


@settings(max_examples=300, deadline=None)
@given(log_uniform(5e-324, MAX), log_uniform(5e-324, MAX))
@example(1.8e8, 1e-300)
@example(5e-324, 1.0)
@example(1.0, 5e-324)
@example(4e-307, 1.0)  # ω = 6.3e-154: fine; f = ω/2π, T = 2π/ω too
@example(1e-308, 0.1)  # ω = 3e-154
@example(1e-300, 1e300)  # ω = 1e-300: T = 6e300
def test_natural_frequency_is_right_to_the_last_place_or_refused(k: float, m: float) -> None:
    w, f, period = mp_natural(k, m)
    if not all(TINY <= x <= MAX for x in (w, f, period)):
        with pytest.raises(UnsolvableError, match="beyond the range of floating-point numbers"):
            natural(k, m)
        return
    o = natural(k, m)
    assert rel(o.omega, w) <= 4e-16 and rel(o.frequency, f) <= 6e-16 and rel(o.period, period) <= 6e-16


# --- damping: ζ, c_c, β, Q, ω_d, f_d, T_d, δ, and the constants of the motion ------------


def mp_damping(k: float, m: float, c: float) -> dict[str, mpmath.mpf]:
    """The figures of :func:`damping`, from their definitions."""
    with mpmath.workdps(80):
        K, M, C = mpf(k), mpf(m), mpf(c)
        zeta = C / (2 * mpmath.sqrt(K * M))
        out = {
            "ratio": zeta,
            "critical": 2 * mpmath.sqrt(K * M),
            "decay_rate": C / (2 * M),
            "quality_factor": 1 / (2 * zeta),
        }
        if zeta < 1:
            wd = mpmath.sqrt(K / M - C**2 / (4 * M**2))
            out |= {
                "damped_omega": wd,
                "damped_frequency": wd / (2 * mpmath.pi),
                "damped_period": 2 * mpmath.pi / wd,
                "log_decrement": 2 * mpmath.pi * zeta / mpmath.sqrt(1 - zeta**2),
            }
        return out


# ζ over 600 orders of magnitude, and within 10^-9 … 10^-0.3 of critical on either side.
zetas = st.one_of(
    log_uniform(1e-300, 1e300),
    st.tuples(st.sampled_from([-1.0, 1.0]), st.floats(0.3, 8.9)).map(lambda p: 1.0 + p[0] * 10.0 ** -p[1]),
)


@settings(max_examples=400, deadline=None)
@given(log_uniform(1e-150, 1e150), log_uniform(1e-150, 1e150), zetas)
@example(1e300, 1e300, 1e-300)  # c_c = 2e300, ζ ≈ 0: once a ZeroDivisionError
@example(1.0, 1.0, 1e-320)  # ζ subnormal
@example(800.0, 2.0, 1.0 + 1e-8)  # just overdamped
@example(800.0, 2.0, 1.0 - 1e-8)  # just underdamped
def test_damping_figures_are_right_to_the_last_places_or_refused(k: float, m: float, zeta: float) -> None:
    c = zeta * 2.0 * math.sqrt(k) * math.sqrt(m)
    assume(0.0 < c < math.inf)
    exact = mp_damping(k, m, c)
    if abs(float(exact["ratio"]) - 1.0) <= 2 * CRITICAL_TOLERANCE:
        return  # the critical band is a choice, tested in test_kinds
    try:
        d = damping(k, m, c)
    except UnsolvableError as exc:
        assert "floating-point numbers" in str(exc)
        assert not all(in_range(x) for x in exact.values()), exact
        return
    assert all(in_range(x) for x in exact.values())
    for name in ("ratio", "critical", "decay_rate", "quality_factor"):
        assert rel(getattr(d, name), exact[name]) <= 1e-15, name
    if d.regime == "underdamped":
        for name in ("damped_omega", "damped_frequency", "damped_period", "log_decrement"):
            assert rel(getattr(d, name), exact[name]) <= 1e-15, name
    else:
        assert d.regime == "overdamped" and exact["ratio"] > 1


def test_damping_near_critical_keeps_its_digits() -> None:
    # ζ = 1 − 2·10^-9: 1 − ζ² from the rounded ζ would be right to 7 digits at most.
    k, m = 800.0, 2.0
    c = 80.0 * (1 - 2e-9)
    d = damping(k, m, c)
    exact = mp_damping(k, m, c)
    assert d.regime == "underdamped"
    assert rel(d.damped_omega, exact["damped_omega"]) <= 1e-15
    assert rel(d.log_decrement, exact["log_decrement"]) <= 1e-15


def mp_constants(k: float, m: float, c: float | None, x0: float, v0: float) -> dict[str, mpmath.mpf]:
    """The motion's constants from x(0) = x0, x'(0) = v0 and their scale (the sum of the
    magnitudes of the terms that make each, for a tolerance that honours a cancellation).
    Heavily overdamped, −c + √(c² − 4km) cancels 2·log10 ζ digits: that many more."""
    zeta_estimate = 1.0 if c is None else c / (2 * math.sqrt(k) * math.sqrt(m))
    with mpmath.workdps(80 + 2 * max(0, int(math.log10(zeta_estimate)))):
        K, M, X, V = mpf(k), mpf(m), mpf(x0), mpf(v0)
        w0 = mpmath.sqrt(K / M)
        if c is None:
            y = V / w0
            return {"amplitude": mpmath.hypot(X, y), "phase": mpmath.atan2(y, X), "scale": abs(X) + abs(y)}
        C = mpf(c)
        beta = C / (2 * M)
        zeta = C / (2 * mpmath.sqrt(K * M))
        if zeta < 1:
            wd = mpmath.sqrt(K / M - beta**2)
            s = (V + beta * X) / wd
            scale = abs(X) + (abs(V) + abs(beta * X)) / wd
            return {"amplitude": mpmath.hypot(X, s), "phase": mpmath.atan2(s, X), "scale": scale}
        disc = mpmath.sqrt(C**2 - 4 * K * M)
        s1, s2 = (-C + disc) / (2 * M), (-C - disc) / (2 * M)
        return {
            "C1": (V - s2 * X) / (s1 - s2),
            "C2": (s1 * X - V) / (s1 - s2),
            "s1": s1,
            "s2": s2,
            "scale1": (abs(V) + abs(s2 * X)) / (s1 - s2),
            "scale2": (abs(V) + abs(s1 * X)) / (s1 - s2),
        }


signed = st.tuples(st.sampled_from([-1.0, 1.0]), log_uniform(1e-300, 1e300)).map(lambda p: p[0] * p[1])
initial = st.one_of(st.just(0.0), signed)


@settings(max_examples=300, deadline=None)
@given(log_uniform(1e-50, 1e50), log_uniform(1e-50, 1e50), st.one_of(st.none(), zetas), initial, initial)
@example(800.0, 2.0, 1.0 + 1e-8, 0.01, 0.0)  # C1, C2 ≈ ±1.4·10^3 nearly cancel
@example(1.0, 1.0, None, 0.0, 0.0)
@example(1e100, 1e-100, None, 1e-100, 0.0)  # ω₀ = 10^100
@example(1.0, 1.0, 1e6, 1e100, -1e100)  # heavily overdamped: s2·x0 = 2e106
def test_constants_of_the_motion(k: float, m: float, zeta: float | None, x0: float, v0: float) -> None:
    c = None if zeta is None else zeta * 2.0 * math.sqrt(k) * math.sqrt(m)
    assume(c is None or 0.0 < c < math.inf)
    omega0 = natural(k, m).omega
    if c is not None:
        assume(abs(float(mp_damping(k, m, c)["ratio"]) - 1.0) > 2 * CRITICAL_TOLERANCE)
    try:
        motion = free_motion(omega0, x0, v0, None if c is None else damping(k, m, c))
    except UnsolvableError as exc:
        assert "floating-point numbers" in str(exc)
        exact = mp_constants(k, m, c, x0, v0)
        rates = [exact[s] for s in ("s1", "s2") if s in exact]
        assert (
            any(abs(x) > MAX for x in exact.values())
            or not all(in_range(x) for x in rates)
            or (c is not None and not all(in_range(x) for x in mp_damping(k, m, c).values()))
        )
        return
    exact = mp_constants(k, m, c, x0, v0)
    if "amplitude" in exact:
        err = 1e-14 * exact["scale"] + 5e-324  # (a subnormal amplitude rounds to its own grid)
        assert abs(mpf(motion.amplitude) - exact["amplitude"]) <= err
        if exact["amplitude"] > 0:  # the phase to within its own share of that
            assert abs(mpf(motion.phase) - exact["phase"]) <= err / exact["amplitude"] + 1e-15
    else:
        for name, scale in (("C1", "scale1"), ("C2", "scale2")):
            # (plus a unit in the last place of a subnormal: C2 ≈ x0/4ζ² may be 10^-313)
            assert abs(mpf(motion.constants[name]) - exact[name]) <= 1e-13 * exact[scale] + 5e-324, name
        for name in ("s1", "s2"):
            assert rel(motion.constants[name], exact[name]) <= 1e-14, name


def test_closed_forms_do_not_overflow_on_the_way() -> None:
    # ω₀ = 10^160 with x0 = 10^-200: ω₀² overflows, ω₀²·x0 = 10^120 does not.
    k, m = 1e300, 1e-20
    omega0 = natural(k, m).omega
    motion = free_motion(omega0, 1e-200, 0.0)
    t = np.array([0.0, 0.25 * 2 * math.pi / omega0])
    x, v, a = sample(motion, t)
    assert np.all(np.isfinite([x, v, a]))
    assert a[0] == pytest.approx(-1e120, rel=1e-14) and v[1] == pytest.approx(-1e-40, rel=1e-14)
    # Critically damped at β = 10^160: β² overflows.
    d = damping(k, m, 2 * math.sqrt(k * m))
    x, v, a = sample(free_motion(omega0, 1e-200, 0.0, d), np.array([0.0]))
    assert d.regime == "critically damped" and a[0] == pytest.approx(-1e120, rel=1e-12)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "mass: 1e300\nsprings: [[ground, mass, 1e300]]\ndampers: [[ground, mass, 1e-300]]\n",
            "the damping ratio ζ = c/(2√(k·m)) is below the range of floating-point numbers that keep their precision",
        ),
        (
            "mass: 1\nsprings: [[ground, mass, 1]]\ndampers: [[ground, mass, 1e-320]]\n",
            "the damping ratio ζ = c/(2√(k·m)) is below the range of floating-point numbers",
        ),
        (
            "mass: 1e-300\nsprings: [[ground, mass, 1e-300]]\ndampers: [[ground, mass, 1e300]]\n",
            "the damping ratio ζ = c/(2√(k·m)) is beyond the range of floating-point numbers (5e+599)",
        ),
        (
            "mass: 1\nsprings: [[ground, mass, 1]]\ninitial: {x0: 0, v0: 1e308}\ndampers: [[ground, mass, 1e-6]]\n",
            None,
        ),
        ("mass: 1e-300\nsprings: [[ground, mass, 1e-300]]\ninitial: {x0: 1e308, v0: 1e308}\n", None),
    ],
)
def test_out_of_range_is_refused_with_a_true_message(text: str, message: str | None) -> None:
    outcome = one(text)
    if message is None:
        assert outcome.ok  # in range after all: v0/ω = 1e308, no sum overflows on the way
        return
    assert isinstance(outcome, Failure)
    assert message in str(outcome.error)


def test_an_amplitude_beyond_the_floats_is_refused() -> None:
    outcome = one("mass: 1\nsprings: [[ground, mass, 1e-10]]\ninitial: {x0: 0, v0: 1e305}\n")
    assert isinstance(outcome, Failure)
    assert "the amplitude of the motion is beyond the range of floating-point numbers (1e+310)" in str(outcome.error)


# --- the pendulum's amplitude and period ---------------------------------------------------


def mp_swing(omega0: float, theta: float, rate: float) -> tuple[mpmath.mpf, mpmath.mpf] | None:
    """(θ₀, T) from the energy equation by acos, and T = 4K(m)/ω₀, mpmath.ellipk; ``None``
    over the top. Enough digits that acos near ±1 and the tiniest angles keep 50."""
    small = min([abs(x) for x in (theta, rate / omega0) if x != 0] or [1.0])
    digits = 130 + 2 * max(0, -int(math.log10(small)))
    with mpmath.workdps(digits):
        w, th, v = mpf(omega0), mpf(theta), mpf(rate)
        cos_amp = mpmath.cos(th) - v**2 / (2 * w**2)
        if cos_amp <= -1:
            return None
        amp = mpmath.acos(cos_amp)
        return +amp, 4 / w * mpmath.ellipk(mpmath.sin(amp / 2) ** 2)


@pytest.mark.parametrize("theta", [1e-8, 1e-6, 1e-3, 1e-150, 3e-300, 0.5, 2.0, math.pi - 1e-10, 3.1415926535897927])
def test_amplitude_from_rest_is_the_release_angle(theta: float) -> None:
    # Once acos(cos θ): θ = 1e-8 gave 0, 1e-6 was 4e-5 off.
    amp, period = mp_swing(1.0, theta, 0.0)
    assert pendulum_amplitude(1.0, theta, 0.0) == theta == pytest.approx(float(amp), rel=1e-16)
    assert rel(period_at_amplitude(1.0, theta, theta, 0.0), period) <= 1e-14
    assert rel(period_at_amplitude(1.0, theta), period) <= 1e-14


def test_the_brief_examples_through_the_cli() -> None:
    r = one("kind: pendulum\nlength: 1\ninitial: {x0: 1e-8, v0: 0}\n")
    assert r.extra["amplitude_angle"] == 1e-8
    r = one("kind: pendulum\nlength: 1\ninitial: {x0: 1e-6, v0: 0}\n")
    assert r.extra["amplitude_angle"] == 1e-6


angles = st.one_of(
    st.floats(-math.pi, math.pi),
    st.tuples(st.sampled_from([-1.0, 1.0]), log_uniform(1e-300, 1.0)).map(lambda p: p[0] * p[1]),
    log_uniform(1e-17, 1e-2).map(lambda d: math.pi - d),
)


@settings(max_examples=400, deadline=None)
@given(
    log_uniform(1e-100, 1e100),
    angles,
    st.one_of(
        st.just(0.0),
        log_uniform(1e-300, 4.0),
        st.floats(0.0, 17.0).map(lambda e: -(10.0**-e)),  # within 10^-e of the top's speed
    ),
    st.sampled_from([-1.0, 1.0]),
)
@example(1.0, 0.0, -1e-15, 1.0)  # from the bottom at a hair under the top's speed
@example(1.0, 3.0, -1e-17, -1.0)
@example(1e-300, 1.0, 0.0, 1.0)  # T = 4K/ω₀ beyond the floats
def test_amplitude_and_period_are_right_or_refused(omega0: float, theta: float, u: float, sign: float) -> None:
    # u > 0: |θ'|/2ω₀ = u; u ≤ 0: |θ'|/2ω₀ = cos(θ/2)·(1 + u), that close to going over the top.
    speed = u if u > 0 else math.cos(theta / 2) * (1.0 + u)
    rate = sign * 2.0 * omega0 * speed
    assume(math.isfinite(rate))
    # ±math.pi is ±π itself (the loader's bound): from there any speed goes over the top.
    exact = None if abs(theta) == math.pi else mp_swing(omega0, theta, rate)
    if exact is None or not (in_range(exact[0]) and in_range(exact[1])):
        with pytest.raises(UnsolvableError) as raised:
            pendulum_swing(omega0, theta, rate)
        assert "over the top" in str(raised.value) if exact is None else "floating-point numbers" in str(raised.value)
        return
    swing = pendulum_swing(omega0, theta, rate)
    assert rel(swing.amplitude, exact[0]) <= 1e-14
    assert rel(swing.period, exact[1]) <= 1e-13


def test_over_the_top_and_upside_down_are_refused() -> None:
    w = math.sqrt(G)
    for theta, rate in [(0.0, 2 * w), (0.0, 7.0), (math.pi, 0.0), (-math.pi, 0.0), (math.pi, -1e-300), (2.0, 1e300)]:
        with pytest.raises(UnsolvableError, match="the pendulum goes over the top"):
            pendulum_swing(w, theta, rate)
    failure = one("kind: pendulum\nlength: 1\ninitial: {x0: 3.141592653589793, v0: 0}\n")
    assert str(failure.error).endswith("balances upside down), and has no period of swing")
    # 4.4e-16 rad short of the float π, it swings, its period long but finite.
    r = one("kind: pendulum\nlength: 1\ninitial: {x0: 3.1415926535897927, v0: 0}\n")
    assert r.extra["period_at_amplitude"] == pytest.approx(float(mp_swing(w, 3.1415926535897927, 0.0)[1]), rel=1e-14)


# --- the nonlinear motion --------------------------------------------------------------------


def mp_from_rest(omega0: float, amp: Any, t: Any) -> tuple[mpmath.mpf, mpmath.mpf]:
    """θ and θ' released from rest at θ₀: sin(θ/2) = sin(θ₀/2)·cd(ω₀t | m), m = sin²(θ₀/2)."""
    with mpmath.workdps(50):
        k = mpmath.sin(mpf(amp) / 2)

        def theta(time: mpmath.mpf) -> mpmath.mpf:
            return 2 * mpmath.asin(k * mpmath.ellipfun("cd", mpf(omega0) * time, m=k**2))

        return theta(mpf(t)), mpmath.diff(theta, mpf(t))


def mp_through(omega0: float, theta0: float, rate0: float, guess: Any) -> Any:
    """The motion through the state (θ(0), θ'(0)) as given (floats, exact): the swing from
    rest at its θ₀ (by the energy), at the time τ₀ near ``guess`` where it passes that
    state (by θ where it moves fast, by θ' near a turning point)."""
    amp = mp_swing(omega0, theta0, rate0)[0]
    with mpmath.workdps(50):
        fast = abs(rate0) > omega0 * mpmath.sin(amp / 2)

        def miss(tau: mpmath.mpf) -> mpmath.mpf:
            th, v = mp_from_rest(omega0, amp, tau)
            return th - theta0 if fast else v - rate0

        tau0 = mpmath.findroot(miss, mpf(guess))
    return lambda t: mp_from_rest(omega0, amp, tau0 + mpf(t))


def mp_period(omega0: float, amp: float) -> mpmath.mpf:
    with mpmath.workdps(60):
        return 4 / mpf(omega0) * mpmath.ellipk(mpmath.sin(mpf(amp) / 2) ** 2)


@pytest.mark.parametrize("degrees", [0.5, 10, 45, 90, 135, 170, 179.9])
def test_motion_from_rest_against_jacobis_cd(degrees: float) -> None:
    w, amp = math.sqrt(G / 0.8), math.radians(degrees)
    period = float(mp_period(w, amp))
    ts = np.linspace(0.0, 3 * period, 13) + 0.0123 * period
    theta, rate, accel = pendulum_motion(w, amp, 0.0, ts)
    for i, t in enumerate(ts):
        th, v = mp_from_rest(w, amp, float(t))
        assert abs(theta[i] - th) <= 1e-12 * amp
        assert abs(rate[i] - v) <= 1e-12 * 2 * w * math.sin(amp / 2)
    assert np.allclose(accel, -w * w * np.sin(theta), rtol=0, atol=1e-15 * w * w)


@pytest.mark.parametrize("short", [1e-6, 1e-10, 4.440892098500626e-16 + 1.2246467991473532e-16])
def test_motion_that_lingers_at_the_top(short: float) -> None:
    # Released within a hair of the top, it stays there for long, then swings through.
    w = 2.0
    amp = math.pi - short if short > 1e-15 else 3.1415926535897927
    period = float(mp_period(w, amp))
    ts = np.array([0.1, 0.2, 0.24, 0.25, 0.26, 0.3, 0.5, 0.7, 0.75, 1.0]) * period
    theta, rate, _ = pendulum_motion(w, amp, 0.0, ts)
    for i, t in enumerate(ts):
        th, v = mp_from_rest(w, amp, float(t))
        assert abs(theta[i] - th) <= 1e-12 * amp, (i, theta[i], th)
        assert abs(rate[i] - v) <= 1e-12 * 2 * w


@settings(max_examples=60, deadline=None)
@given(st.floats(0.01, math.pi - 1e-3), st.floats(0.0, 1.0), st.floats(0.3, 30.0))
def test_from_any_state_on_a_swing(amp: float, start: float, w: float) -> None:
    # A state on a swing at time τ₀, rounded to floats: springnet must follow the swing
    # through that state, found by the oracle from the energy and Jacobi's cd.
    period = mp_period(w, amp)
    th0, v0 = (float(x) for x in mp_from_rest(w, amp, start * period))
    exact = mp_through(w, th0, v0, start * period)
    ts = np.linspace(0.0, 2 * float(period), 7)
    theta, rate, _ = pendulum_motion(w, th0, v0, ts)
    for i, t in enumerate(ts):
        th, v = exact(float(t))
        assert abs(theta[i] - th) <= 1e-12 * amp
        assert abs(rate[i] - v) <= 1e-12 * 2 * w


@settings(max_examples=80, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-1.0, 1.0), log_uniform(1e-3, 1e3))
def test_energy_is_conserved_over_the_whole_run(theta0: float, share: float, w: float) -> None:
    # θ'(0) up to the speed that would just reach the top from θ(0).
    rate0 = share * 2 * w * math.cos(theta0 / 2) * (1 - 1e-9)
    assume(abs(theta0) < math.pi)
    try:
        swing = pendulum_swing(w, theta0, rate0)
    except UnsolvableError as exc:  # a swing of less than 2.2e-308 rad
        assert "below the range of floating-point numbers" in str(exc)
        return
    ts = np.linspace(0.0, 5 * swing.period, 20001)
    theta, rate, accel = pendulum_motion(w, theta0, rate0, ts)
    energy = rate**2 / 2 - w * w * np.cos(theta)  # E = θ'²/2 − ω₀² cos θ
    e0 = rate0**2 / 2 - w * w * math.cos(theta0)
    assert np.max(np.abs(energy - e0)) <= 1e-9 * w * w  # E runs over [−ω₀², ω₀²]
    # The energy above the bottom, 2ω₀²·sin²(θ₀/2), relatively: strict for small swings too.
    above = rate**2 / 2 + 2 * w * w * np.sin(theta / 2) ** 2
    if swing.modulus > 1e-150:  # (its square, and the test's, underflow below that)
        assert np.max(np.abs(above / (2 * w * w * swing.modulus**2) - 1)) <= 1e-9
    assert theta[0] == theta0 and rate[0] == rate0
    assert np.max(np.abs(theta)) <= swing.amplitude * (1 + 1e-12)


def crossings(ts: np.ndarray, theta: np.ndarray, rate: np.ndarray, accel: np.ndarray, level: float = 0.0) -> Any:
    """The times θ falls through ``level``, each found from the sample before by Taylor's
    θ + θ'·δ + θ''·δ²/2 = level (to δ³, 10^-14 of a period here)."""
    i = np.nonzero((theta[:-1] > level) & (theta[1:] <= level))[0]
    delta = -(theta[i] - level) / rate[i]
    for _ in range(3):
        delta = -(theta[i] - level + accel[i] * delta**2 / 2) / rate[i]
    return ts[i] + delta


@pytest.mark.parametrize("degrees", [1, 30, 90, 150, 179, 179.999])
def test_zero_crossings_and_returns_keep_the_exact_period(degrees: float) -> None:
    w, amp = math.sqrt(G), math.radians(degrees)
    period = mp_period(w, amp)
    ts = np.linspace(0.0, 5 * float(period), 400001)
    theta, rate, accel = pendulum_motion(w, amp, 0.0, ts)
    falls = crossings(ts, theta, rate, accel)
    assert len(falls) == 5
    for a, b in zip(falls, falls[1:], strict=False):
        assert rel(float(b - a), period) <= 1e-10
    assert rel(float(falls[0]), period / 4) <= 1e-10  # a quarter swing to the bottom
    # The speed there, from the energy: √(2ω₀²(1 − cos θ₀)).
    _, bottom, _ = pendulum_motion(w, amp, 0.0, falls)
    with mpmath.workdps(50):
        speed = mpmath.sqrt(2 * mpf(w) ** 2 * (1 - mpmath.cos(mpf(amp))))
    assert all(rel(-s, speed) <= 1e-12 for s in bottom)


def test_return_times_from_a_general_state() -> None:
    w, theta0, rate0 = 3.0, 0.4, -4.0
    amp, period = mp_swing(w, theta0, rate0)
    ts = np.linspace(0.0, 6.5 * float(period), 300001)
    theta, rate, accel = pendulum_motion(w, theta0, rate0, ts)
    back = crossings(ts, theta, rate, accel, theta0)  # falling through θ(0) again, as at t = 0
    assert len(back) == 6
    for i, t in enumerate(back, 1):
        assert rel(float(t), i * period) <= 1e-10
    assert rel(float(np.max(theta)), amp) <= 1e-9


def test_small_angle_limit_is_the_closed_form() -> None:
    w, amp = 5.0, 1e-5
    ts = np.linspace(0.0, 10 * 2 * math.pi / w, 2001)
    theta, rate, accel = pendulum_motion(w, amp, 0.0, ts)
    x, v, a = sample(free_motion(w, amp, 0.0), ts)
    # They part by θ₀·θ₀²/16·ω₀t at most: 4e-10·θ₀ here.
    assert np.max(np.abs(theta - x)) <= 1e-9 * amp
    assert np.max(np.abs(rate - v)) <= 1e-9 * amp * w
    assert np.max(np.abs(accel - a)) <= 1e-9 * amp * w * w
    assert small_angle_enough(6e-7, w, 10 * math.pi / w) and not small_angle_enough(1e-6, w, 10 * math.pi / w)


def test_the_upside_down_equilibrium_stays_put() -> None:
    theta, rate, accel = pendulum_motion(2.0, -math.pi, 0.0, np.linspace(0.0, 100.0, 5))
    assert np.all(theta == -math.pi) and np.all(rate == 0) and np.all(accel == 0)
    system = Pendulum(name="top", kind="pendulum", gravity=G, length=1.0, initial=(math.pi, 0.0))
    oscillation = natural(G, 1.0)
    result = Result(system, None, oscillation, motion=free_motion(oscillation.omega, math.pi, 0.0))
    track = response(result, points=3)
    assert track.motion == MOTION_UPSIDE_DOWN and list(track.x) == [math.pi] * 3


def test_response_picks_the_motion_and_runs_five_true_periods() -> None:
    r = one("kind: pendulum\nlength: 1\ninitial: {x0: 1.5707963267948966, v0: 0}\n")
    track = response(r)
    assert track.motion == MOTION_NONLINEAR
    assert track.t[-1] == pytest.approx(5 * r.extra["period_at_amplitude"], rel=1e-15)
    assert track.t[-1] == pytest.approx(5 * float(mp_period(math.sqrt(G), math.pi / 2)), rel=1e-14)
    tiny = one("kind: compound\nmass: 3\npivot_to_cm: 0.5\ninertia_pivot: 1\ninitial: {x0: 1e-7, v0: 0}\n")
    track = response(tiny)
    assert track.motion == MOTION_SMALL_ANGLE
    springs = one("mass: 1\nsprings: [[ground, mass, 4]]\ninitial: {x0: 1, v0: 0}\n")
    assert response(springs).motion == "linear, closed form (undamped)"


def test_integration_is_quick() -> None:
    w, amp = math.sqrt(G), 1.234567  # an amplitude no other test integrates
    pendulum_motion(w, 0.5, 0.0, np.zeros(2))  # SciPy imported
    ts = np.linspace(0.0, 5 * pendulum_swing(w, amp, 0.0).period, 100_000)
    start = time.perf_counter()
    pendulum_motion(w, amp, 0.0, ts)
    assert time.perf_counter() - start < 0.5


# --- through the command line ------------------------------------------------------------------


def test_cli_response_of_a_pendulum_released_at_ninety_degrees(tmp_path) -> None:  # noqa: ANN001
    path = tmp_path / "ninety.yaml"
    path.write_text("name: ninety\nkind: pendulum\nlength: 1.0\ninitial: {x0: 1.5707963267948966, v0: 0}\n")
    result = runner.invoke(app, ["response", str(path), "--points", "100001", "-f", "json"])
    assert result.exit_code == 0, result.stderr
    (obj,) = json.loads(result.stdout)
    assert obj["motion"] == MOTION_NONLINEAR and obj["motion"].startswith("nonlinear")
    speed = max(abs(v) for v in obj["v"])
    assert speed == pytest.approx(math.sqrt(2 * G), rel=1e-7)  # 4.42869 rad/s, not ω₀θ₀ = 4.919
    assert abs(speed - math.sqrt(G) * math.pi / 2) > 0.49
    csv_out = runner.invoke(app, ["response", str(path), "--points", "3"]).stdout
    assert csv_out.splitlines()[0] == "name,node,t,x,v,a"
    table = runner.invoke(app, ["response", str(path), "--points", "3", "-f", "table"]).stdout
    assert f"ninety: free motion ({path}#1), {MOTION_NONLINEAR}" in table
    ndjson = runner.invoke(app, ["response", str(path), "--points", "3", "-f", "ndjson"]).stdout
    assert json.loads(ndjson)["motion"] == MOTION_NONLINEAR


def test_plot_says_which_motion(tmp_path, monkeypatch) -> None:  # noqa: ANN001
    import matplotlib.axes

    labels: list[str] = []
    original = matplotlib.axes.Axes.legend

    def legend(self, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
        labels.extend(self.get_legend_handles_labels()[1])
        return original(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.axes.Axes, "legend", legend)
    path = tmp_path / "p.yaml"
    path.write_text("name: big\nkind: pendulum\nlength: 1.0\ninitial: {x0: 2.5, v0: 0}\n")
    result = runner.invoke(app, ["plot", str(path), "-o", str(tmp_path / "p.png")])
    assert result.exit_code == 0, result.stderr
    assert labels == [f"big (rad): {MOTION_NONLINEAR}"]


def test_cli_refuses_a_phase_beyond_the_floats(tmp_path) -> None:  # noqa: ANN001
    path = tmp_path / "fast.yaml"
    path.write_text("mass: 1e-20\nsprings: [[ground, mass, 1e300]]\ninitial: {x0: 1e-200, v0: 0}\n")
    result = runner.invoke(app, ["response", str(path), "--duration", "1e200", "--points", "3"])
    assert result.exit_code == 1
    assert "the phase ω·t is beyond the range of floating-point numbers: 1e+200 s is too long" in result.stderr
    fine = runner.invoke(app, ["response", str(path), "--points", "3", "-f", "json"])
    (obj,) = json.loads(fine.stdout)
    assert obj["a"][0] == pytest.approx(-1e120, rel=1e-14)  # ω₀²·x0, though ω₀² overflows
