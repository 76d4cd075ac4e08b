"""From a restoring coefficient and an inertia to the free oscillation.

Every single-degree-of-freedom system here obeys ``inertia·x'' + restoring·x = 0``, so
ω = √(restoring / inertia), f = ω / 2π and T = 1 / f; with dampers, ζ, the regime and the
damped motion; a pendulum swings by θ'' = −ω₀² sin θ.

Every figure is computed to a few units in the last place for any finite input, or
refused with an :class:`UnsolvableError` saying which figure is beyond the range of
floating-point numbers: products and quotients of the inputs go through
:func:`_monomial` (mantissa and exponent apart, so that nothing over- or underflows on the
way), 1 − ζ² near ζ = 1 is computed exactly, and the pendulum's energy equation is
solved in a form that does not cancel (see :func:`pendulum_swing`).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, replace
from fractions import Fraction
from functools import lru_cache
from typing import Any, NamedTuple

from .errors import UnsolvableError
from .model import Damping, Motion, Oscillation

_TINY = sys.float_info.min  # the smallest normal float
#: Inputs within this range cannot make a product or quotient of three of them, or its
#: square root, leave the normal floats: the plain formulas serve.
_MODERATE = (2.0**-300, 2.0**300)

# Numbers as (mantissa, exponent), value = mantissa·2^exponent: the products, quotients
# and square roots of the inputs are formed apart from their exponents, so that an
# intermediate never over- or underflows when the result itself is a float.
_Part = tuple[float, int]


def _part(x: float) -> _Part:
    return math.frexp(x)


def _mul(a: _Part, b: _Part) -> _Part:
    m, e = math.frexp(a[0] * b[0])
    return m, e + a[1] + b[1]


def _div(a: _Part, b: _Part) -> _Part:
    m, e = math.frexp(a[0] / b[0])
    return m, e + a[1] - b[1]


def _monomial(coefficient: float, *factors: tuple[float, float]) -> _Part:
    """coefficient · ∏ xᵢ^pᵢ, each xᵢ ≥ 0 and pᵢ one of 1, −1, ½, −½."""
    out = _part(coefficient)
    for x, power in factors:
        xm, xe = math.frexp(x)
        if abs(power) == 0.5:
            if xe % 2:
                xm, xe = 2.0 * xm, xe - 1
            xm, xe = math.sqrt(xm), xe // 2
        out = _mul(out, (xm, xe)) if power > 0 else _div(out, (xm, xe))
    return out


def _common(a: _Part, b: _Part) -> tuple[float, float, int]:
    """a and b scaled by one power of two, the larger of them to about 1: (a', b', exponent)."""
    if a[0] == 0.0 or b[0] == 0.0:
        e = b[1] if a[0] == 0.0 else a[1]
    else:
        e = max(a[1], b[1])
    return math.ldexp(a[0], a[1] - e), math.ldexp(b[0], b[1] - e), e


def _add(a: _Part, b: _Part) -> _Part:
    x, y, e = _common(a, b)
    m, de = math.frexp(x + y)
    return m, e + de


def _hypot(a: _Part, b: _Part) -> _Part:
    x, y, e = _common(a, b)
    m, de = math.frexp(math.hypot(x, y))
    return m, e + de


def _atan2(a: _Part, b: _Part) -> float:
    x, y, _ = _common(a, b)
    return math.atan2(x, y)


def _magnitude(part: _Part) -> str:
    """``2.5e-324`` for a value that may be beyond the range of floats."""
    m, e = part
    if not math.isfinite(m):
        return repr(m)
    exponent10 = math.log10(abs(m)) + e * math.log10(2.0)
    whole = math.floor(exponent10)
    return f"{10.0 ** (exponent10 - whole):.2g}e{whole:+d}"


def _figure(part: _Part, what: str) -> float:
    """``part`` as a float; an :class:`UnsolvableError` naming ``what`` when it is beyond the
    range of floats, or below the normal range, where a float no longer holds its digits."""
    value = _finite(part, what)
    if part[0] != 0.0 and abs(value) < _TINY:
        raise UnsolvableError(
            f"{what} is below the range of floating-point numbers that keep their precision "
            f"({_magnitude(part)}, under 2.2e-308)"
        )
    return value


def _finite(part: _Part, what: str) -> float:
    """``part`` as a float; an :class:`UnsolvableError` naming ``what`` when it overflows (a
    constant of the motion may well be small: it is as small as the initial conditions)."""
    try:
        value = math.ldexp(*part)
    except OverflowError:
        value = math.inf
    if math.isinf(value):
        raise UnsolvableError(f"{what} is beyond the range of floating-point numbers ({_magnitude(part)})")
    return value


def natural(restoring: float, inertia: float) -> Oscillation:
    """The natural angular frequency ω, frequency f and period T of x'' + (k/m)·x = 0.

    Raises :class:`UnsolvableError` when ω, f or T is beyond the float range (a stiffness
    and a mass hundreds of orders of magnitude apart).
    """
    ratio = restoring / inertia
    if _TINY <= ratio < math.inf:
        omega = math.sqrt(ratio)
    else:  # k/m over- or underflows, though √k/√m may not
        omega = math.sqrt(restoring) / math.sqrt(inertia)
    if not _TINY <= omega < math.inf:
        raise UnsolvableError(
            f"ω = √(k/m) is beyond the range of floating-point numbers (k = {restoring!r}, m = {inertia!r})"
        )
    period = 2.0 * math.pi / omega
    frequency = omega / (2.0 * math.pi)
    if not (period < math.inf and frequency >= _TINY):
        raise UnsolvableError(
            f"the period 2π/ω and the frequency ω/2π of ω = {omega!r} rad/s are beyond the range of "
            f"floating-point numbers (k = {restoring!r}, m = {inertia!r})"
        )
    return Oscillation(omega=omega, frequency=frequency, period=period)


#: ζ within this relative distance of 1 is critical damping: a closer call than that is
#: below the precision of the inputs anyway.
CRITICAL_TOLERANCE = 1e-9


@dataclass(frozen=True, slots=True)
class _Damping(Damping):
    """A :class:`Damping` that also keeps √|1 − ζ²|, found from k, m and c without the
    cancellation near ζ = 1 that ζ (rounded) would bring: the overdamped motion needs it."""

    root: float | None = None


def _root(restoring: float, inertia: float, c: float, ratio: float) -> float:
    """√|1 − ζ²| = √|4km − c²| / √(4km), to a few units in the last place for any ζ.

    Near ζ = 1, 1 − ζ² cancels: there it is the exact rational (4km − c²)/4km of the
    three floats, rounded once (the floats themselves are exact).
    """
    if 0.5 < ratio < 2.0:
        four_km = 4 * Fraction(restoring) * Fraction(inertia)
        return math.sqrt(abs(float((four_km - Fraction(c) ** 2) / four_km)))
    if ratio < 1.0:
        return math.sqrt((1.0 - ratio) * (1.0 + ratio))
    return math.sqrt(ratio - 1.0) * math.sqrt(ratio + 1.0)


def damping(restoring: float, inertia: float, c: float) -> Damping:
    """ζ, the regime and the damped oscillation of inertia·x'' + c·x' + restoring·x = 0.

    Raises :class:`UnsolvableError` when one of its figures (ζ, c_c, β, Q, ω_d, …) is
    beyond the range of floats, or below the normal floats, which keep their precision (a
    damping some 300 orders of magnitude from critical, k and m as far from 1).
    """
    k, m = restoring, inertia
    omega0 = math.sqrt(k) / math.sqrt(m)  # in range: natural() has seen to that
    moderate = _MODERATE[0] <= min(k, m, c) and max(k, m, c) <= _MODERATE[1]
    if moderate:  # nothing here can over- or underflow: the plain formulas, four times quicker
        root_km = math.sqrt(k * m)
        ratio, critical, beta, quality = 0.5 * c / root_km, 2.0 * root_km, 0.5 * c / m, root_km / c
    else:
        ratio = _figure(_monomial(0.5, (c, 1), (k, -0.5), (m, -0.5)), "the damping ratio ζ = c/(2√(k·m))")
        critical = _figure(_monomial(2.0, (k, 0.5), (m, 0.5)), "the critical damping 2√(k·m)")
        beta = _figure(_monomial(0.5, (c, 1), (m, -1)), "the decay rate β = c/2m")
        quality = _figure(_monomial(1.0, (k, 0.5), (m, 0.5), (c, -1)), "the quality factor Q = 1/(2ζ)")
    if abs(ratio - 1.0) <= CRITICAL_TOLERANCE:
        return _Damping(c, ratio, critical, "critically damped", beta, quality)
    root = _root(k, m, c, ratio)
    if ratio > 1.0:
        return _Damping(c, ratio, critical, "overdamped", beta, quality, root=root)
    # ω_d = ω₀·√(1 − ζ²), with 1 − ζ² exact near critical damping.
    if moderate:
        omega_d = omega0 * root
        frequency, period = omega_d / (2.0 * math.pi), 2.0 * math.pi / omega_d
    else:
        omega_d = _figure(_mul(_part(omega0), _part(root)), "the damped angular frequency ω_d")
        frequency = _figure(_div(_part(omega_d), _part(2.0 * math.pi)), "the damped frequency ω_d/2π")
        period = _figure(_div(_part(2.0 * math.pi), _part(omega_d)), "the damped period 2π/ω_d")
    return _Damping(
        c,
        ratio,
        critical,
        "underdamped",
        beta,
        quality,
        damped_omega=omega_d,
        damped_frequency=frequency,
        damped_period=period,
        log_decrement=2.0 * math.pi * ratio / root,
        root=root,
    )


def damping_from_ratio(restoring: float, inertia: float, ratio: float) -> Damping:
    """The damping of a given ratio ζ: c = 2ζ√(k·m) = ζ·c_c, then :func:`damping` of it.

    Raises :class:`UnsolvableError` when c is beyond the range of floats, or below the
    normal floats (ζ and √(k·m) some 300 orders of magnitude from 1).
    """
    k, m = restoring, inertia
    if _MODERATE[0] <= min(k, m, ratio) and max(k, m, ratio) <= _MODERATE[1]:
        c = 2.0 * ratio * math.sqrt(k * m)  # as damping() forms √(k·m): ζ comes back to the last place
    else:
        c = _figure(_monomial(2.0, (ratio, 1), (k, 0.5), (m, 0.5)), "the damping coefficient c = 2ζ√(k·m)")
    return replace(damping(k, m, c), ratio=ratio)  # ζ as given, not c/c_c rounded twice


def _held(part: _Part, what: str, beyond: list[str]) -> float | None:
    """``part`` as a float, or ``None`` past the floats, or below the normal floats, where
    it would lose its digits (why added to ``beyond``: ``what is beyond the range …``)."""
    try:
        value = _finite(part, what)
    except UnsolvableError:
        beyond.append(f"{what} is beyond the range of floating-point numbers")
        return None
    if part[0] != 0.0 and abs(value) < _TINY:
        beyond.append(f"{what} is below the range of floating-point numbers that keep their precision")
        return None
    return value


def kinematics(motion: Motion, restoring: float) -> tuple[Motion, tuple[str, ...]]:
    """``motion`` with the course's kinematics (§2.3) of x = A cos(ω₀t − φ): the velocity
    amplitude ω₀A, the acceleration amplitude ω₀²A and the total energy ½·k·A²; and what
    of them is beyond the range of floats, left out (a secondary figure is no reason to
    fail a system that has every other).

    Underdamped, x = A e^(−βt) cos(ω_d t − φ): its velocity and acceleration are
    ω₀A e^(−βt) and ω₀²A e^(−βt) times a cosine (√(β² + ω_d²) = ω₀), so the same three are
    the envelopes' values at t = 0; the energy ½kx² + ½mx'² of the damped motion swings
    between (1 − ζ) and (1 + ζ) times ½kA²e^(−2βt). Critically and overdamped motions have
    no amplitude: ``motion`` as it is.
    """
    if motion.amplitude is None:
        return motion, ()
    w, a = _part(motion.omega), _part(motion.amplitude)
    beyond: list[str] = []
    energy = _monomial(0.5, (restoring, 1), (motion.amplitude, 1), (motion.amplitude, 1))
    found = replace(
        motion,
        velocity_amplitude=_held(_mul(w, a), "the velocity amplitude ω·A", beyond),
        acceleration_amplitude=_held(_mul(_mul(w, w), a), "the acceleration amplitude ω²·A", beyond),
        total_energy=_held(energy, "the total energy ½·k·A²", beyond),
    )
    return found, tuple(beyond)


def pendulum_kinematics(
    motion: Motion, omega0: float, theta0: float, rate0: float, restoring: float | None = None
) -> tuple[Motion, tuple[str, ...]]:
    """``motion`` (the small-angle one) with the kinematics of the pendulum's true swing to
    ±θ₀, by its energy: the largest angular speed, 2ω₀·sin(θ₀/2) (at the bottom), the
    largest angular acceleration, ω₀²·sin θ₀ (at the turning points; ω₀² at θ = ±90° for a
    swing past them), and, given the restoring coefficient m·g·r of a compound pendulum,
    its energy m·g·r·(1 − cos θ₀) = 2·m·g·r·sin²(θ₀/2); and what of them is beyond the
    floats, left out. A simple pendulum's energy needs its mass, which its input does not
    give: none. At small θ₀ these are ω₀θ₀, ω₀²θ₀ and ½·m·g·r·θ₀², the linear system's.
    """
    swing = pendulum_swing(omega0, theta0, rate0)
    k, kc = swing.modulus, swing.complement
    w = _part(omega0)
    sine = 2.0 * k * kc if k < math.sqrt(0.5) else 1.0  # sin θ₀ = 2 sin(θ₀/2) cos(θ₀/2)
    beyond: list[str] = []
    energy = None
    if restoring is not None:
        energy = _held(_monomial(2.0, (restoring, 1), (k, 1), (k, 1)), "the energy m·g·r·(1 − cos θ₀)", beyond)
    found = replace(
        motion,
        velocity_amplitude=_held(_mul(w, _part(2.0 * k)), "the largest angular speed 2ω₀·sin(θ₀/2)", beyond),
        acceleration_amplitude=_held(
            _mul(_mul(w, w), _part(sine)), "the largest angular acceleration ω₀²·sin θ₀", beyond
        ),
        total_energy=energy,
    )
    return found, tuple(beyond)


def free_motion(omega0: float, x0: float, v0: float, damped: Damping | None = None) -> Motion:
    """The constants of the free motion from x(0) = x0, x'(0) = v0 (see :class:`Motion`).

    The phase comes from atan2, so that every quadrant (x0 < 0 included) is right. Raises
    :class:`UnsolvableError` when an amplitude or a constant is beyond the range of floats.
    """
    x, v = _part(x0), _part(v0)
    if damped is None:
        y = _div(v, _part(omega0))  # v0/ω₀, which may be far from x0 in size
        amplitude = _finite(_hypot(x, y), "the amplitude of the motion")
        return Motion(x0, v0, "undamped", omega0, amplitude=amplitude, phase=_atan2(y, x))
    beta = damped.decay_rate
    if damped.regime == "underdamped":
        wd = damped.damped_omega
        assert wd is not None
        # s = (v0 + β·x0)/ω_d = v0/ω_d + x0·ζ/√(1 − ζ²): no sum that can overflow alone.
        s = _add(_div(v, _part(wd)), _mul(x, _div(_part(beta), _part(wd))))
        amplitude = _finite(_hypot(x, s), "the amplitude of the motion")
        return Motion(x0, v0, "underdamped", omega0, beta, wd, amplitude=amplitude, phase=_atan2(s, x))
    if damped.regime == "critically damped":
        c2 = _finite(_add(v, _mul(_part(beta), x)), "the constant C2 = v0 + β·x0 of the motion")
        return Motion(x0, v0, damped.regime, omega0, beta, constants={"C1": x0, "C2": c2, "s": -beta})
    # Overdamped: with g = √(ζ² − 1) and h = g/ζ, s1 = −ω₀/(ζ + g) = −ω₀/(ζ(1 + h)) and
    # s2 = −(β + ω₀g) = −β(1 + h), their product ω₀²; s1 − s2 = 2ω₀g.
    zeta = damped.ratio
    g = getattr(damped, "root", None)
    if g is None:  # a Damping made elsewhere: √(ζ² − 1) from ζ as it is
        g = _root(1.0, 1.0, 2.0 * zeta, zeta)
    h = g / zeta
    s1 = -_figure(
        _div(_part(omega0), _mul(_part(zeta), _part(1.0 + h))), "the slow decay rate s1 = −ω₀/(ζ + √(ζ² − 1))"
    )
    s2 = -_figure(_mul(_part(beta), _part(1.0 + h)), "the fast decay rate s2 = −(β + ω₀√(ζ² − 1))")
    two_gamma = _mul(_part(omega0), (g, 1))  # 2ω₀g
    lead = _div(v, two_gamma)  # v0/(s1 − s2)
    # C1 = (v0 − s2·x0)/(s1 − s2) = v0/2ω₀g + x0·(1 + h)/2h,
    # C2 = (s1·x0 − v0)/(s1 − s2) = −x0/(2h(1 + h)ζ²) − v0/2ω₀g.
    c1 = _finite(_add(lead, _mul(x, _part((1.0 + h) / (2.0 * h)))), "the constant C1 of the motion")
    shrink = _mul(_part(2.0 * h * (1.0 + h)), _mul(_part(zeta), _part(zeta)))
    c2 = _finite(_add(_div((-x[0], x[1]), shrink), (-lead[0], lead[1])), "the constant C2 of the motion")
    return Motion(x0, v0, damped.regime, omega0, beta, constants={"C1": c1, "C2": c2, "s1": s1, "s2": s2})


def _phase_in_range(omega: float, t: Any) -> None:
    """Refuse times whose phase ω·t is beyond the range of floats (its cosine is no number)."""
    import numpy as np

    if t.size and not math.isfinite(omega * float(np.max(np.abs(t)))):
        raise UnsolvableError(
            f"the phase ω·t is beyond the range of floating-point numbers: {float(np.max(np.abs(t)))!r} s "
            f"is too long to follow at ω = {omega!r} rad/s"
        )


def sample(motion: Motion, t: Any) -> tuple[Any, Any, Any]:
    """x, x' and x'' of ``motion`` at the times ``t`` (a NumPy array), from its closed form.

    The products are ordered so that none overflows where x, x' and x'' do not (ω₀ = 10^160
    with x0 = 10^-200, say), and the overdamped motion is written so that its two large,
    nearly opposite terms near critical damping never meet.
    """
    import numpy as np

    w, beta = motion.omega, motion.decay_rate
    if motion.regime in ("undamped", "underdamped"):
        wd = w if motion.regime == "undamped" else motion.damped_omega
        amplitude, phi = motion.amplitude, motion.phase
        assert amplitude is not None and phi is not None and wd is not None
        _phase_in_range(wd, t)
        envelope = amplitude * np.exp(-beta * t)
        angle = wd * t - phi
        cos, sin = np.cos(angle), np.sin(angle)
        eb, ew = envelope * beta, envelope * wd
        x = envelope * cos
        v = -(eb * cos + ew * sin)
        acc = (eb * beta - ew * wd) * cos + 2.0 * (eb * wd) * sin
        return x, v, acc
    c = motion.constants
    assert c is not None
    if motion.regime == "critically damped":
        decay = np.exp(-beta * t)
        p = c["C1"] * decay + c["C2"] * (t * decay)  # not C2·t, which may overflow where e^(−βt) is 0
        q = c["C2"] * decay
        return p, q - beta * p, beta * (beta * p - 2.0 * q)
    # x = C1·e^(s1 t) + C2·e^(s2 t) = e^(s1 t)·(x0 + C2·(e^((s2 − s1) t) − 1)),
    # x' = s1·x + (v0 − s1·x0)·e^(s2 t), x'' = s1·x' + s2·(v0 − s1·x0)·e^(s2 t).
    s1, s2 = c["s1"], c["s2"]
    x = np.exp(s1 * t) * (motion.x0 + c["C2"] * np.expm1((s2 - s1) * t))
    fast = (motion.v0 - s1 * motion.x0) * np.exp(s2 * t)
    v = s1 * x + fast
    return x, v, s1 * v + s2 * fast


# Pendulums: θ'' = −ω₀² sin θ, with ω₀² = g/l (m·g·r/J for a compound one).


class Swing(NamedTuple):
    """A pendulum's swing from θ(0), θ'(0), by its energy.

    ``amplitude`` θ₀ and ``period`` T (s); ``quarter`` = K(m) = ω₀T/4, with m = sin²(θ₀/2);
    ``modulus`` k = sin(θ₀/2) and ``complement`` k' = cos(θ₀/2) = √(1 − m), each to full
    precision at either end; ``top`` = π − θ₀; ``lag``, ω₀ times the time from the turning
    point at +θ₀ down to |θ(0)|, the incomplete integral F(χ | m).
    """

    amplitude: float
    period: float
    quarter: float
    modulus: float
    complement: float
    top: float
    lag: float


_OVER_THE_TOP = (
    "the pendulum goes over the top: with this initial angle and speed it turns round and "
    "round (or balances upside down), and has no period of swing"
)


def _gap(theta: float, rate: float, omega0: float) -> tuple[float, float]:
    """cos(θ/2) − |θ'|/2ω₀ and cos(θ/2) + |θ'|/2ω₀ to 40 digits, rounded: for a swing to
    within a hair of the top, where the difference of the two floats would cancel."""
    import mpmath

    with mpmath.workdps(40):
        c = mpmath.cos(mpmath.mpf(theta) / 2)
        u = abs(mpmath.mpf(rate)) / (2 * mpmath.mpf(omega0))
        return float(c - u), float(c + u)


@lru_cache(maxsize=256)
def pendulum_swing(omega0: float, theta0: float, rate0: float) -> Swing:
    """The swing of a pendulum from θ(0) = ``theta0``, θ'(0) = ``rate0``.

    By its energy, sin²(θ₀/2) = sin²(θ(0)/2) + θ'(0)²/4ω₀² (1 − cos θ = 2 sin²(θ/2)), and
    cos²(θ₀/2) = (cos(θ(0)/2) − |θ'(0)|/2ω₀)·(cos(θ(0)/2) + |θ'(0)|/2ω₀): θ₀ is the angle of
    those two, by atan2, with no acos of a number near 1. Within 1/128 of the speed that
    reaches the top, the difference is taken to 40 digits (mpmath). T = (4/ω₀)·K(m), with
    ``ellipk(m)``, or for m > ½ ``ellipkm1(1 − m)``, so that K keeps its digits as θ₀ → π.

    The floats are taken as exact, but for an angle of ±``math.pi``, the float the loader
    allows as ±π: released there at rest, the pendulum balances upside down. That, and
    speeds that reach or pass the top, raise :class:`UnsolvableError`; so does a θ₀ or a T
    beyond the range of floats.
    """
    from scipy.special import ellipk, ellipkm1, elliprf

    theta = theta0 if abs(theta0) <= math.pi else math.remainder(theta0, 2.0 * math.pi)
    half = abs(theta) / 2.0
    # sin(θ/2) and cos(θ/2); sin x = x to the last place for |x| < 1e-8, even subnormal.
    s = (math.frexp(abs(theta))[0], math.frexp(abs(theta))[1] - 1) if half < 1e-8 else _part(math.sin(half))
    cos_half = 0.0 if abs(theta) == math.pi else math.cos(half)
    u = _monomial(0.5, (abs(rate0), 1), (omega0, -1))  # |θ'(0)|/2ω₀
    if u[0] != 0.0 and u[1] >= 1:  # |θ'(0)|/2ω₀ ≥ 1
        raise UnsolvableError(_OVER_THE_TOP)
    speed = math.ldexp(*u)
    if cos_half == 0.0 or speed > cos_half * (1.0 + 2.0**-7):
        raise UnsolvableError(_OVER_THE_TOP)
    below, above = cos_half - speed, cos_half + speed
    # Within 1/128 of the top's speed the difference loses 7 bits or more (1e-14 in T), or
    # the two are too close to tell apart: then it is taken to 40 digits.
    if below < cos_half * 2.0**-7:
        below, above = _gap(theta, rate0, omega0)
        if below <= 0.0:
            raise UnsolvableError(_OVER_THE_TOP)
    complement = math.sqrt(below) * math.sqrt(above)  # k' = cos(θ₀/2)
    k_part = _hypot(s, u)  # k = sin(θ₀/2)
    modulus = math.ldexp(*k_part)
    if k_part[0] == 0.0:
        amplitude = 0.0
    elif k_part[1] < -500:  # θ₀ = 2·atan2(k, k') = 2k/k' to the last place
        amplitude = _figure(_div(k_part, _part(0.5 * complement)), "the amplitude θ₀ of the swing")
    else:
        amplitude = 2.0 * math.atan2(modulus, complement)
    quarter = float(ellipk(modulus * modulus) if modulus < math.sqrt(0.5) else ellipkm1(complement * complement))
    period = _figure(_mul(_part(4.0 * quarter), _div((1.0, 0), _part(omega0))), "the period of the swing")
    # From the turning point at +θ₀ to |θ(0)|: ω₀t = F(χ | m) with sin χ = (|θ'|/2ω₀)/(k·cos(θ(0)/2))
    # and cos χ = |sin(θ(0)/2)|·k'/(k·cos(θ(0)/2)); F(χ | m) = sin χ·R_F(cos²χ, cos²χ + (1 − m)sin²χ, 1).
    if k_part[0] == 0.0:
        lag = 0.0
    else:
        opposite, adjacent, _ = _common(u, _mul(s, _part(complement)))
        norm = math.hypot(opposite, adjacent)
        sin_chi, cos_chi = opposite / norm, adjacent / norm
        c2 = cos_chi * cos_chi
        lag = float(sin_chi * elliprf(c2, c2 + complement * complement * sin_chi * sin_chi, 1.0))
    top = 2.0 * math.atan2(complement, modulus)
    return Swing(amplitude, period, quarter, modulus, complement, top, lag)


def pendulum_amplitude(omega0: float, theta0: float, rate0: float) -> float:
    """The largest angle θ₀ a pendulum reaches from θ(0), θ'(0), by its energy.

    1 − cos θ₀ = 1 − cos θ(0) + θ'(0)²/(2ω₀²), with ω₀² = g/l (m·g·r/J for a compound one),
    solved without cancellation (see :func:`pendulum_swing`). Raises
    :class:`UnsolvableError` when that energy takes it over the top.
    """
    return pendulum_swing(omega0, theta0, rate0).amplitude


def period_at_amplitude(
    omega0: float, amplitude: float, theta0: float | None = None, rate0: float | None = None
) -> float:
    """The exact period of a pendulum swinging to ±θ₀: T = (4/ω₀)·K(sin²(θ₀/2)).

    K is the complete elliptic integral of the first kind, in the parameter m; at small θ₀
    it tends to π/2 and T to the small-angle 2π/ω₀; near θ₀ = π it is found from 1 − m =
    cos²(θ₀/2) (SciPy's ``ellipkm1``). Given the initial state ``theta0``, ``rate0`` the
    amplitude came from, T is found from that state itself, not from θ₀ rounded.
    """
    if theta0 is not None and rate0 is not None:
        return pendulum_swing(omega0, theta0, rate0).period
    return pendulum_swing(omega0, amplitude, 0.0).period


#: The small-angle (linear) motion is used where it is this close to the true one, as a
#: fraction of the amplitude (see :func:`small_angle_enough`): about as close as the
#: integrated motion is (2e-13 in θ, 1e-12 in its energy), so that the switch from one to
#: the other is invisible in any output, CSV and JSON's full digits included.
SMALL_ANGLE_TOLERANCE = 1e-12
#: The integration's relative tolerance (DOP853 takes no less than 100 ε ≈ 2.2e-14).
RTOL = 3e-14

MOTION_NONLINEAR = "nonlinear: θ'' = −ω₀² sin θ, integrated (DOP853)"
MOTION_SMALL_ANGLE = "linear (small-angle), closed form"
MOTION_UPSIDE_DOWN = "at rest upside down: an unstable equilibrium, θ = ±π"


def small_angle_enough(amplitude: float, omega0: float, duration: float) -> bool:
    """Whether the small-angle motion (θ'' = −ω₀²θ) follows a pendulum swinging to ±θ₀
    over ``duration`` to within :data:`SMALL_ANGLE_TOLERANCE` of θ₀.

    Its frequency is off by θ₀²/16 (T = 2π/ω₀·(1 + θ₀²/16 + …)), a phase error of
    θ₀²/16·ω₀t by time t; its waveform and amplitude by θ₀²/24 and less; its θ'' = −ω₀²θ
    against −ω₀² sin θ by θ₀²/6. So: θ₀²·(ω₀t/16 + ¼) within the tolerance. For the
    default five periods (ω₀t = 10π) that is θ₀ below 6.7e-7 rad (the 6 digits of the
    table alone would allow 2e-4 rad; CSV and JSON write every digit).
    """
    return amplitude * amplitude * (omega0 * duration / 16.0 + 0.25) <= SMALL_ANGLE_TOLERANCE


@lru_cache(maxsize=64)
def _quarter_swing(sin_amp: float, cos_amp: float, quarter: float, scale: float) -> Any:
    """ψ = θ₀ − θ from the turning point (ψ = ψ' = 0) to the bottom (ψ = θ₀), in the time
    s = ω₀t, over [0, K]: ψ'' = sin(θ₀ − ψ) = sin θ₀·cos ψ − cos θ₀·sin ψ, its dense output.

    Taken from the turning point, ψ is small where the pendulum lingers near the top: its
    tolerance, relative to ``scale`` = min(θ₀, π − θ₀), follows the distance to the top
    in its own digits, which θ near ±π could not hold.
    """
    from scipy.integrate import solve_ivp

    def rhs(_s: float, y: Any) -> list[float]:
        psi = float(y[0])
        return [float(y[1]), sin_amp * math.cos(psi) - cos_amp * math.sin(psi)]

    solved = solve_ivp(
        rhs,
        (0.0, quarter),
        [0.0, 0.0],
        method="DOP853",
        rtol=RTOL,
        atol=[RTOL * scale, RTOL * scale],
        dense_output=True,
    )
    if solved.status != 0:  # pragma: no cover - DOP853 on a smooth, bounded right-hand side
        raise UnsolvableError(f"the pendulum's motion could not be integrated: {solved.message}")
    return solved.sol


def pendulum_motion(omega0: float, theta0: float, rate0: float, t: Any) -> tuple[Any, Any, Any]:
    """θ, θ' and θ'' of a pendulum from θ(0) = ``theta0``, θ'(0) = ``rate0`` at the times
    ``t`` (a NumPy array), by θ'' = −ω₀² sin θ.

    One quarter of the swing is integrated (SciPy's DOP853, relative tolerance 3e-14),
    from the turning point to the bottom; the rest of the motion is that quarter mirrored
    and repeated with the exact period T = 4K/ω₀, started at the phase F(χ | m) of the
    initial state (see :class:`Swing`). So the cost does not grow with the duration, and
    no phase error builds up over many swings. Released at ±π at rest, it stays there.
    """
    import numpy as np

    t = np.asarray(t, dtype=float)
    if abs(theta0) == math.pi and rate0 == 0.0:  # balanced upside down
        return np.full_like(t, theta0), np.zeros_like(t), np.zeros_like(t)
    swing = pendulum_swing(omega0, theta0, rate0)
    _phase_in_range(omega0, t)
    amp, k, kc = swing.amplitude, swing.modulus, swing.complement
    if amp == 0.0:  # at rest at the bottom
        return np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
    sin_amp, cos_amp = 2.0 * k * kc, (kc - k) * (kc + k)
    big_k = swing.quarter
    quarter = _quarter_swing(sin_amp, cos_amp, big_k, min(amp, swing.top))
    # The phase of the initial state, from the turning point at +θ₀ (u(0) = θ₀, u' ≤ 0 up to 2K).
    lag = swing.lag
    if rate0 < 0.0 or (rate0 == 0.0 and theta0 >= 0.0):
        start = lag if theta0 >= 0.0 else 2.0 * big_k - lag
    else:
        start = 2.0 * big_k + lag if theta0 <= 0.0 else 4.0 * big_k - lag
    phase = np.mod(omega0 * t + start, 4.0 * big_k)
    which = np.clip(np.floor(phase / big_k), 0, 3).astype(int)
    tau = np.choose(which, [phase, 2.0 * big_k - phase, phase - 2.0 * big_k, 4.0 * big_k - phase])
    tau = np.clip(tau, 0.0, big_k)
    sign_x = np.choose(which, [1.0, -1.0, -1.0, 1.0])
    sign_v = np.choose(which, [1.0, 1.0, -1.0, -1.0])
    psi, dpsi = quarter(tau)
    theta = sign_x * (amp - psi)
    rate = -sign_v * omega0 * dpsi
    accel = -sign_x * omega0 * (omega0 * (sin_amp * np.cos(psi) - cos_amp * np.sin(psi)))
    at_start = t == 0.0  # the initial state itself, not the integration's version of it
    theta[at_start], rate[at_start] = theta0, rate0
    accel[at_start] = -omega0 * (omega0 * math.sin(theta0))
    return theta, rate, accel
