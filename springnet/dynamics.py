"""From a restoring coefficient and an inertia to the free oscillation.

Every single-degree-of-freedom system here obeys ``inertia·x'' + restoring·x = 0``, so
ω = √(restoring / inertia), f = ω / 2π and T = 1 / f.
"""

from __future__ import annotations

import math
import sys
from typing import Any

from .errors import UnsolvableError
from .model import Damping, Motion, Oscillation

_TINY = sys.float_info.min  # the smallest normal float


def natural(restoring: float, inertia: float) -> Oscillation:
    """The natural angular frequency ω, frequency f and period T of x'' + (k/m)·x = 0.

    Raises :class:`UnsolvableError` when ω or T is beyond the float range (a stiffness
    and a mass hundreds of orders of magnitude apart).
    """
    ratio = restoring / inertia
    if _TINY <= ratio < math.inf:
        omega = math.sqrt(ratio)
    else:  # k/m over- or underflows, though √k/√m may not
        omega = math.sqrt(restoring) / math.sqrt(inertia)
    period = 2.0 * math.pi / omega if omega > 0.0 else math.inf
    if not (0.0 < omega < math.inf and period < math.inf):
        raise UnsolvableError(
            f"ω = √(k/m) is beyond the range of floating-point numbers (k = {restoring!r}, m = {inertia!r})"
        )
    return Oscillation(omega=omega, frequency=omega / (2.0 * math.pi), period=period)


#: ζ within this relative distance of 1 is critical damping: a closer call than that is
#: below the precision of the inputs anyway.
CRITICAL_TOLERANCE = 1e-9


def damping(restoring: float, inertia: float, c: float) -> Damping:
    """ζ, the regime and the damped oscillation of inertia·x'' + c·x' + restoring·x = 0."""
    omega0 = math.sqrt(restoring) / math.sqrt(inertia)
    critical = 2.0 * math.sqrt(restoring) * math.sqrt(inertia)
    ratio = c / critical
    beta = c / (2.0 * inertia)
    quality = 1.0 / (2.0 * ratio)
    if abs(ratio - 1.0) <= CRITICAL_TOLERANCE:
        return Damping(c, ratio, critical, "critically damped", beta, quality)
    if ratio > 1.0:
        return Damping(c, ratio, critical, "overdamped", beta, quality)
    # ω_d = √(ω₀² − β²), factored so that a light damping loses no digits.
    omega_d = math.sqrt((omega0 - beta) * (omega0 + beta))
    return Damping(
        c,
        ratio,
        critical,
        "underdamped",
        beta,
        quality,
        damped_omega=omega_d,
        damped_frequency=omega_d / (2.0 * math.pi),
        damped_period=2.0 * math.pi / omega_d,
        log_decrement=2.0 * math.pi * ratio / math.sqrt((1.0 - ratio) * (1.0 + ratio)),
    )


def free_motion(omega0: float, x0: float, v0: float, damped: Damping | None = None) -> Motion:
    """The constants of the free motion from x(0) = x0, x'(0) = v0 (see :class:`Motion`).

    The phase comes from atan2, so that every quadrant (x0 < 0 included) is right.
    """
    if damped is None:
        return Motion(
            x0, v0, "undamped", omega0, amplitude=math.hypot(x0, v0 / omega0), phase=math.atan2(v0 / omega0, x0)
        )
    beta = damped.decay_rate
    if damped.regime == "underdamped":
        wd = damped.damped_omega
        assert wd is not None
        s = (v0 + beta * x0) / wd
        return Motion(x0, v0, "underdamped", omega0, beta, wd, amplitude=math.hypot(x0, s), phase=math.atan2(s, x0))
    if damped.regime == "critically damped":
        return Motion(x0, v0, damped.regime, omega0, beta, constants={"C1": x0, "C2": v0 + beta * x0, "s": -beta})
    root = math.sqrt((beta - omega0) * (beta + omega0))
    s2 = -(beta + root)
    s1 = omega0 * omega0 / s2  # = −β + root, without the cancellation (s1·s2 = ω₀²)
    c1 = (v0 - s2 * x0) / (s1 - s2)
    c2 = (s1 * x0 - v0) / (s1 - s2)
    return Motion(x0, v0, damped.regime, omega0, beta, constants={"C1": c1, "C2": c2, "s1": s1, "s2": s2})


def sample(motion: Motion, t: Any) -> tuple[Any, Any, Any]:
    """x, x' and x'' of ``motion`` at the times ``t`` (a NumPy array), from its closed form."""
    import numpy as np

    w, beta = motion.omega, motion.decay_rate
    if motion.regime in ("undamped", "underdamped"):
        wd = w if motion.regime == "undamped" else motion.damped_omega
        a, phi = motion.amplitude, motion.phase
        assert a is not None and phi is not None and wd is not None
        envelope = a * np.exp(-beta * t)
        angle = wd * t - phi
        cos, sin = np.cos(angle), np.sin(angle)
        x = envelope * cos
        v = envelope * (-beta * cos - wd * sin)
        acc = envelope * ((beta * beta - wd * wd) * cos + 2.0 * beta * wd * sin)
        return x, v, acc
    c = motion.constants
    assert c is not None
    if motion.regime == "critically damped":
        decay = np.exp(-beta * t)
        x = (c["C1"] + c["C2"] * t) * decay
        v = (c["C2"] - beta * (c["C1"] + c["C2"] * t)) * decay
        acc = (beta * beta * (c["C1"] + c["C2"] * t) - 2.0 * beta * c["C2"]) * decay
        return x, v, acc
    e1, e2 = np.exp(c["s1"] * t), np.exp(c["s2"] * t)
    x = c["C1"] * e1 + c["C2"] * e2
    v = c["C1"] * c["s1"] * e1 + c["C2"] * c["s2"] * e2
    acc = c["C1"] * c["s1"] ** 2 * e1 + c["C2"] * c["s2"] ** 2 * e2
    return x, v, acc


def pendulum_amplitude(omega0: float, theta0: float, rate0: float) -> float:
    """The largest angle θ₀ a pendulum reaches from θ(0), θ'(0), by its energy.

    1 − cos θ₀ = 1 − cos θ(0) + θ'(0)²/(2ω₀²), with ω₀² = g/l (m·g·r/J for a compound one).
    Raises :class:`UnsolvableError` when that energy takes it over the top.
    """
    cos_max = math.cos(theta0) - rate0 * rate0 / (2.0 * omega0 * omega0)
    if cos_max <= -1.0:
        raise UnsolvableError(
            "the pendulum goes over the top: with this initial angle and speed it turns round and "
            "round (or balances upside down), and has no period of swing"
        )
    return math.acos(cos_max)


def period_at_amplitude(omega0: float, amplitude: float) -> float:
    """The exact period of a pendulum swinging to ±θ₀: T = (4/ω₀)·K(sin²(θ₀/2)).

    K is the complete elliptic integral of the first kind, in the parameter m (SciPy's
    ``ellipk``); at small θ₀ it tends to π/2 and T to the small-angle 2π/ω₀.
    """
    from scipy.special import ellipk

    return float(4.0 / omega0 * ellipk(math.sin(amplitude / 2.0) ** 2))
