"""What each spring does under a static force at the mass, and how it moves the frequency.

Under a force F at the mass the network deflects to the displacements x of nodal analysis
(:mod:`springnet.nodal`, on the whole network, so the figures are independent of how the
rules reduced it). Each spring then has a deflection δ = x(b) − x(a) (``between[1]`` minus
``between[0]``: positive is tension), a force k·δ and a stored energy ½kδ², and the
energies add up to ½F·x_mass.

Sensitivity: keq = F² / Σ kᵢδᵢ² at equilibrium, and by the stationarity of the energy,
∂keq/∂kᵢ = (δᵢ / x_mass)²: the square of the spring's deflection per unit displacement of
the mass. With f = √(keq/m) / 2π, ∂f/∂kᵢ = f / (2·keq) · (δᵢ / x_mass)².
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .errors import UnsolvableError
from .graph import GROUND, Node, adjacency, node_map, reach
from .model import Oscillation, Reduction, System


@dataclass(frozen=True, slots=True)
class SpringLoad:
    """One spring under the static force: ``force`` is ``None`` for a rigid link."""

    name: str
    between: tuple[str, str]
    k: float
    deflection: float
    force: float | None
    energy: float
    energy_share: float

    def to_dict(self) -> dict[str, object]:
        return {
            "name": self.name,
            "between": list(self.between),
            "k": self.k if math.isfinite(self.k) else "rigid",
            "deflection": self.deflection,
            "force": self.force,
            "energy": self.energy,
            "energy_share": self.energy_share,
        }


@dataclass(frozen=True, slots=True)
class Loads:
    """The static response to ``force`` (N) at the mass, and the frequency's sensitivities."""

    force: float
    displacement: float  # of the mass, m
    springs: tuple[SpringLoad, ...]
    sensitivity: dict[str, float]  # ∂f/∂k, Hz per N/m, for every spring

    def ranked(self) -> list[tuple[str, float]]:
        """Springs by influence on the frequency: the one to stiffen first comes first."""
        return sorted(self.sensitivity.items(), key=lambda item: -item[1])


def static_loads(system: System, reduction: Reduction, oscillation: Oscillation) -> Loads:
    """Deflection, force and energy of every spring under ``system.force`` at the mass.

    The nodal solve keeps the displacements scaled (per unit force, stiffnesses divided
    by 2**E), and every figure is formed from them by its exponents: the force as a
    fraction of F, the energy share and the sensitivity as ratios, free of the scale, and
    the deflection and the energy with it. So nothing underflows to zero for a very stiff
    network or overflows for a very soft one on the way; a figure that is itself beyond
    the largest float makes :class:`UnsolvableError`, saying which.
    """
    import numpy as np

    from . import nodal

    if system.levers or system.spring_masses:
        from .levers import static_loads as constrained_loads

        return constrained_loads(system, reduction, oscillation)
    where = node_map(system)
    ends = [(where(s.a), where(s.b)) for s in system.springs]
    idle = set(reduction.unused)  # no deflection: solving for them only risks a singular matrix
    loaded = [
        i
        for i, ((a, b), s) in enumerate(zip(ends, system.springs, strict=True))
        if a != b and math.isfinite(s.k) and s.name not in idle
    ]
    held = reach(adjacency(ends[i] for i in loaded), [system.mass_node])
    edges: list[tuple[Node, Node, float]] = []
    slot = [-1] * len(ends)  # each spring's edge in ``edges``, or -1: it carries nothing
    for i in loaded:
        a, b = ends[i]
        if a in held:
            slot[i] = len(edges)
            edges.append((a, b, system.springs[i].k))
    units = _UNITS[system.kind == "torsional"]
    force = system.force
    solution = nodal.solve(edges, system.mass_node, GROUND, force=force, unit=units[2])
    shift = solution.exponent  # every stiffness was divided by 2**shift
    m_y, e_y = math.frexp(float(solution.y[0]))
    e_y += int(solution.y_exp[0])  # y_mass = m_y·2**e_y, the scaled compliance
    m_force, e_force = math.frexp(force)
    under = f"under {force!r} {units[0]}"
    displacement = nodal.scaled(m_force * m_y, e_force + e_y - shift)
    if not math.isfinite(displacement):
        raise UnsolvableError(
            nodal.beyond(f"the mass's displacement {under}", m_force * m_y, e_force + e_y - shift, units[1])
        )
    index = np.array(slot, dtype=np.int64)
    on = index >= 0
    at = np.maximum(index, 0)
    k = np.array([s.k for s in system.springs], dtype=np.float64)
    m_r, e_r = np.frexp(np.where(on, solution.stretch[at], 0.0))  # Δy = y(b) − y(a) = m_r·2**e_r
    e_r = e_r + np.where(on, solution.stretch_exp[at], 0)
    m_k, e_k = np.frexp(np.where(on, k, 1.0))
    m_f, e_f = math.frexp(oscillation.frequency)
    m_q, e_q = math.frexp(reduction.keq)
    # Each figure as mantissa·2**exponent, then as a float: δ = F·Δy / 2**shift, the force
    # k·δ = F·(k / 2**shift)·Δy, the energy ½kδ², ∂f/∂k = f / (2·keq) · (Δy / y_mass)².
    figures = {
        "deflection": (m_force * m_r, e_force + e_r - shift, units[1]),
        "force": (m_force * m_k * m_r, e_force + e_k + e_r - shift, units[0]),
        "stored energy": (0.5 * m_force * m_force * m_k * m_r * m_r, 2 * e_force + e_k + 2 * e_r - 2 * shift, "J"),
        "∂f/∂k": ((m_f / (2.0 * m_q)) * (m_r / m_y) ** 2, e_f - e_q + 2 * (e_r - e_y), f"Hz per {units[2]}"),
    }
    values = {}
    with np.errstate(all="ignore"):  # what leaves the floats is refused below
        for what, (mantissa, exponent, unit) in figures.items():
            value = _ldexp(mantissa, exponent) + 0.0  # (+ 0.0: no -0.0 for a negative force)
            bad = np.flatnonzero(~np.isfinite(value))
            if bad.size:
                i = int(bad[0])
                name = system.springs[i].name
                label = f"{what} of spring {name}" if what == "∂f/∂k" else f"spring {name}'s {what} {under}"
                raise UnsolvableError(nodal.beyond(label, float(mantissa[i]), int(exponent[i]), unit))
            values[what] = value
        # Energy shares: k·Δy² relative to y_mass (their sum, by the work of the force).
        work = _ldexp(m_k * m_r * m_r, e_k + 2 * e_r - shift - e_y)
        total = math.fsum(work.tolist())
        shares = work / total if total > 0.0 else np.zeros_like(work)
    deflections, forces, energies, sensitivity = values.values()
    rigid = ~np.isfinite(k)
    springs = tuple(
        SpringLoad(s.name, (s.a, s.b), s.k, d, None if r else f, e, share)
        for s, d, f, e, share, r in zip(
            system.springs,
            deflections.tolist(),
            forces.tolist(),
            energies.tolist(),
            shares.tolist(),
            rigid.tolist(),
            strict=True,
        )
    )
    sensitivity_of = dict(zip((s.name for s in system.springs), sensitivity.tolist(), strict=True))
    return Loads(force=force, displacement=displacement, springs=springs, sensitivity=sensitivity_of)


def _ldexp(mantissa: Any, exponent: Any) -> Any:
    """mantissa·2**exponent, elementwise: ``inf`` beyond the floats, 0 below them."""
    import numpy as np

    # Exponents far past the floats' (±1100) say no more; int32 is ldexp's own type everywhere.
    return np.ldexp(mantissa, np.clip(exponent, -(2**14), 2**14).astype(np.int32))


#: (force, displacement, stiffness) units: translational, torsional.
_UNITS = (("N", "m", "N/m"), ("N·m", "rad", "N·m/rad"))
