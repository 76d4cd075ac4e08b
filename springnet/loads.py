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

from .model import Oscillation, Reduction, System
from .reduce import GROUND, Node, node_map, reach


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
    """Deflection, force and energy of every spring under ``system.force`` at the mass."""
    from . import nodal

    where = node_map(system)
    ends = [(where(s.a), where(s.b)) for s in system.springs]
    idle = set(reduction.unused)  # no deflection: solving for them only risks a singular matrix
    adjacency: dict[Node, list[Node]] = {}
    for (a, b), spring in zip(ends, system.springs, strict=True):
        if a != b and math.isfinite(spring.k) and spring.name not in idle:
            adjacency.setdefault(a, []).append(b)
            adjacency.setdefault(b, []).append(a)
    held = reach(adjacency, system.mass_node)
    edges = [
        (a, b, s.k)
        for (a, b), s in zip(ends, system.springs, strict=True)
        if a != b and math.isfinite(s.k) and a in held and s.name not in idle
    ]
    solution = nodal.solve(edges, system.mass_node, GROUND, force=system.force)
    x = {node: solution.displacement(node) for node in held}
    x_mass = solution.mass_displacement
    raw = []
    for (a, b), s in zip(ends, system.springs, strict=True):
        if not math.isfinite(s.k) or a not in held or s.name in idle:
            raw.append((s, 0.0, None if not math.isfinite(s.k) else 0.0, 0.0))
            continue
        deflection = x.get(b, 0.0) - x.get(a, 0.0)
        force = s.k * deflection
        raw.append((s, deflection, force, 0.5 * force * deflection))
    total = math.fsum(energy for *_, energy in raw)
    springs = tuple(SpringLoad(s.name, (s.a, s.b), s.k, d, f, e, e / total if total > 0 else 0.0) for s, d, f, e in raw)
    scale = oscillation.frequency / (2.0 * reduction.keq)
    sensitivity = {s.name: (scale * (s.deflection / x_mass) ** 2 if math.isfinite(s.k) else 0.0) for s in springs}
    return Loads(force=system.force, displacement=x_mass, springs=springs, sensitivity=sensitivity)
