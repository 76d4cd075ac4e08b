"""Shared oracles: a nodal (Laplacian) solve, written here independently of springnet."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
import pytest


def grounded(springs: Iterable[tuple[str, str, Any]], mass: str, ground: Iterable[str]) -> tuple[list[Any], set[str]]:
    """The springs with every support as one node "⏚", and the nodes joined to the mass
    (which must reach "⏚"): what the oracles assemble their Laplacian from."""
    supports = set(ground)
    edges = [("⏚" if a in supports else a, "⏚" if b in supports else b, k) for a, b, k in springs]
    adjacency: dict[str, set[str]] = {}
    for a, b, _ in edges:
        adjacency.setdefault(a, set()).add(b)
        adjacency.setdefault(b, set()).add(a)
    reach, stack = {mass}, [mass]
    while stack:
        for n in adjacency.get(stack.pop(), ()):
            if n not in reach:
                reach.add(n)
                stack.append(n)
    assert "⏚" in reach, "oracle: the mass is not connected to ground"
    return edges, reach


def nodal_keq(springs: Iterable[tuple[str, str, float]], mass: str, ground: Iterable[str]) -> float:
    """keq at ``mass`` by nodal analysis: a unit force at the mass, keq = 1 / x_mass.

    Only the part of the network connected to the mass is assembled, so springs elsewhere
    cannot make the stiffness matrix singular.
    """
    edges, reach = grounded(springs, mass, ground)
    free = sorted(n for n in reach if n != "⏚")
    index = {n: i for i, n in enumerate(free)}
    K = np.zeros((len(free), len(free)))
    for a, b, k in edges:
        if a == b or a not in reach:
            continue
        for p, q in ((a, b), (b, a)):
            if p in index:
                K[index[p], index[p]] += k
                if q in index:
                    K[index[p], index[q]] -= k
    F = np.zeros(len(free))
    F[index[mass]] = 1.0
    x = np.linalg.solve(K, F)
    return 1.0 / x[index[mass]]


@pytest.fixture
def fig28_text() -> str:
    from pathlib import Path

    return (Path(__file__).parent.parent / "examples" / "fig-2-8.yaml").read_text()
