"""Shared oracles: a nodal (Laplacian) solve, written here independently of springnet."""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import Any

import numpy as np
import pytest
from hypothesis import settings

# The suite is reproducible: the same commit draws the same examples (each test's seed is a
# hash of the test), so a run that passes passes again. New examples are drawn, many more of
# them, under HYPOTHESIS_PROFILE=explore: that is how the property tests go looking for bugs
# (and what a session runs before it hands in).
# No deadline: a loaded machine (CI, the suites of others beside it) can take 10x the
# usual time for one example, and a slow example is not a wrong one.
settings.register_profile("repeatable", derandomize=True, print_blob=True, deadline=None)
settings.register_profile("explore", max_examples=1000, print_blob=True, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "repeatable"))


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
