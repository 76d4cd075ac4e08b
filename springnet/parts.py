"""The stiffness of a spring given as a part: a coil, a bar, a beam or a round shaft.

Pure functions of floats (SI), free of input and messages; the loader checks the fields
and says what is wrong. A result beyond the floats is ``inf`` (or ``0.0`` below them),
never an exception. For coils, bars, beams and sections that happens only when the result
itself is out of range: their factors are multiplied as mantissas and exponents, so d⁴
overflowing on the way does not matter. A tube's and a hollow shaft's d⁴ − d_inner⁴ is
formed from d − d_inner, exact for a thin wall.

- coil (helical, axial load): k = G·d⁴ / (8·D³·n), d the wire, D the mean coil diameter,
  n the active coils.
- bar (axial): k = E·A / L.
- beam (transverse point load at ``a`` from the left support, the mass there too;
  b = L − a): cantilever 3EI/a³; simply supported 3EIL/(a²b²); fixed–fixed 3EIL³/(a³b³);
  fixed at the left and pinned at the right 12EIL³/(a³b²(3L + b)) (768EI/(7L³) at
  mid-span). Sections: rectangle b·h³/12 (h along the motion), circle π·d⁴/64, tube
  π(d⁴ − d_inner⁴)/64.
- shaft (torsion): κ = G·Jp / L, Jp = π(d⁴ − d_inner⁴)/32.
- a spring at an angle θ between its axis and the motion: k·cos²θ along the motion.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: The translational parts and the torsional one.
PARTS = ("coil", "bar", "beam")
TORSION_PARTS = ("shaft",)
#: A beam's supports: the mass is at ``at`` from the left one.
SUPPORTS = ("cantilever", "simply-supported", "fixed-fixed", "fixed-pinned")
SECTIONS = ("rectangle", "circle", "tube")
#: The dimension of each number of a part (and of its section), by its key.
DIMENSIONS: dict[str, str] = {
    "G": "pressure",
    "E": "pressure",
    "d": "length",
    "D": "length",
    "d_inner": "length",
    "length": "length",
    "at": "length",
    "b": "length",
    "h": "length",
    "A": "area",
    "I": "second moment of area",
    "n": "number",
}


#: Each part's k as the tables write it (a beam's by its support; b = L − a is written out).
TEXT = {
    "coil": "G·d⁴/(8·D³·n)",
    "bar": "E·A/L",
    "shaft": "π·G·(d⁴ − d_inner⁴)/(32·L)",
    "cantilever": "3·E·I/a³",
    "simply-supported": "3·E·I·L/(a²·(L − a)²)",
    "fixed-fixed": "3·E·I·L³/(a³·(L − a)³)",
    "fixed-pinned": "12·E·I·L³/(a³·(L − a)²·(4L − a))",
}
#: The symbol a part's field is written with in a formula (the rest by their keys).
SYMBOLS = {"length": "L", "at": "a"}


def _ratio(up: tuple[float, ...], down: tuple[float, ...] = ()) -> float:
    """∏up / ∏down of positive finite numbers, with no overflow or underflow on the way."""
    mantissa, exponent = 1.0, 0
    for x in up:
        m, e = math.frexp(x)
        mantissa, exponent = mantissa * m, exponent + e
    for x in down:
        m, e = math.frexp(x)
        if m == 0.0:  # a factor rounded to 0 (half a length of 5e-324): the quotient is past the floats
            return math.inf
        mantissa, exponent = mantissa / m, exponent - e
    m, e = math.frexp(mantissa)  # a few factors in [0.5, 1): far from the floats' ends
    try:
        return math.ldexp(m, exponent + e)
    except OverflowError:
        return math.inf


def quotient(up: tuple[float, ...], down: tuple[float, ...] = ()) -> float:
    """∏up / ∏down of positive finite numbers, rounded once at the end (``inf`` or ``0.0``
    past the floats): m·g/δ, say, where m·g alone may overflow."""
    return _ratio(up, down)


def coil(G: float, d: float, D: float, n: float) -> float:
    """k = G·d⁴ / (8·D³·n) (N/m)."""
    return _ratio((G, d, d, d, d), (8.0, D, D, D, n))


def bar(E: float, A: float, length: float) -> float:
    """k = E·A / L (N/m)."""
    return _ratio((E, A), (length,))


def default_at(support: str, length: float) -> float:
    """Where the mass is unless told: a cantilever's tip, mid-span otherwise."""
    return length if support == "cantilever" else length / 2.0


def beam(E: float, I: float, length: float, support: str, at: float | None = None) -> float:  # noqa: E741
    """The stiffness P/δ at ``at`` (from the left support; :func:`default_at` by default)
    of a beam loaded there (N/m); 0 < at ≤ L for a cantilever, 0 < at < L otherwise."""
    a = default_at(support, length) if at is None else at
    b = length - a
    L = length
    if support == "cantilever":
        return _ratio((3.0, E, I), (a, a, a))
    if support == "simply-supported":
        return _ratio((3.0, E, I, L), (a, a, b, b))
    if support == "fixed-fixed":
        return _ratio((3.0, E, I, L, L, L), (a, a, a, b, b, b))
    if support == "fixed-pinned":
        return _ratio((12.0, E, I, L, L, L), (a, a, a, b, b, 3.0 * L + b))
    raise ValueError(f"unknown support {support!r}")


def rectangle(b: float, h: float) -> float:
    """I = b·h³/12 (m⁴), h along the motion."""
    return _ratio((b, h, h, h), (12.0,))


def circle(d: float) -> float:
    """I = π·d⁴/64 (m⁴)."""
    return _ratio((math.pi, d, d, d, d), (64.0,))


def _annulus(d: float, d_inner: float) -> tuple[float, ...]:
    """The factors of d⁴ − d_inner⁴ = (d − d_inner)·d·(1 + q)·d²·(1 + q²), q = d_inner/d:
    d − d_inner is exact for a thin wall, where 1 − q⁴ would cancel its digits away."""
    q = d_inner / d
    return (d - d_inner, d, 1.0 + q, d, d, 1.0 + q * q)


def tube(d: float, d_inner: float) -> float:
    """I = π(d⁴ − d_inner⁴)/64 (m⁴), d_inner < d."""
    return _ratio((math.pi, *_annulus(d, d_inner)), (64.0,))


def shaft(G: float, d: float, length: float, d_inner: float = 0.0) -> float:
    """κ = G·Jp / L with Jp = π(d⁴ − d_inner⁴)/32 (N·m/rad)."""
    return _ratio((G, math.pi, *_annulus(d, d_inner)), (32.0, length))


def along(k: float, angle: float, cosine: float | None = None) -> float:
    """k·cos²θ: a spring at θ to the motion, as a spring along it (``cosine``: cos θ, where
    known better than from θ in rad)."""
    c = math.cos(angle) if cosine is None else cosine
    return k * c * c


@dataclass(frozen=True, slots=True)
class Part:
    """Where a spring's stiffness came from: a part (``coil``, ``bar``, ``beam``, ``shaft``)
    with its ``fields`` in SI (a beam's support and section by name), giving ``k`` along its
    own axis; or a plain k (``part`` is ``None``) at an ``angle`` to the motion (rad). The
    network has ``k_along_motion`` = k·cos²θ (k itself without an angle)."""

    spring: str
    part: str | None
    fields: tuple[tuple[str, float | str], ...]
    k: float
    angle: float | None = None
    k_along_motion: float = math.nan

    def to_dict(self) -> dict[str, object]:
        out: dict[str, object] = {"spring": self.spring, "part": self.part, **dict(self.fields), "k": self.k}
        if self.angle is not None:
            out["angle"] = self.angle
            out["k_along_motion"] = self.k_along_motion
        return out
