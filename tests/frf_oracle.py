"""The local maxima of a frequency response's magnitude, found by brute force: |H| solved at
some 10⁵ frequencies (numpy, one dense complex solve each), with the free motion's poles
(the state space's eigenvalues, found here) sampled a hundredth of their half-width apart."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import scipy.linalg as la


class Maximum(NamedTuple):
    frequency: float  # Hz, the best sample
    low: float  # Hz, the samples either side: the true maximum lies between them
    high: float
    magnitude: float
    above_rounding: bool  # more than 10⁻⁹ of the largest motion there (else rounding may make it)


def dense_maxima(
    K: np.ndarray,
    masses: np.ndarray,
    C: np.ndarray,
    low: float,
    high: float,
    output: int | None,
    drive: int | None = 0,
    quantity: str = "receptance",
) -> list[Maximum]:
    """The interior local maxima of |H| from ``low`` to ``high`` Hz: H the response at node
    ``output`` (``None``: the force on the supports) to 1 N at node ``drive`` (``None``: a unit
    motion of the supports), as ``quantity`` (receptance, mobility, accelerance, or
    transmissibility: the displacement, or the supports' force)."""
    n = len(masses)
    M = np.diag(masses)
    poles = _poles(K, masses, C)
    u = np.concatenate([np.linspace(-8, 8, 1601), np.geomspace(8, 1e5, 300), -np.geomspace(8, 1e5, 300)])
    w_low, w_high = 2 * math.pi * low, 2 * math.pi * high
    parts = [np.geomspace(w_low, w_high, 40_000), w_low * (1 + np.geomspace(1e-9, 1e-3, 300))]
    parts += [w_high * (1 - np.geomspace(1e-9, 1e-3, 300))] + [p.real + abs(p.imag) * u for p in poles]
    w = np.unique(np.concatenate(parts))
    w = w[(w >= w_low) & (w <= w_high)]
    kg, cg = K.sum(axis=1), C.sum(axis=1)
    h, scale = np.empty(len(w)), np.empty(len(w))
    for s in range(0, len(w), 8192):
        ww = w[s : s + 8192]
        Z = K[None] - ww[:, None, None] ** 2 * M[None] + 1j * ww[:, None, None] * C[None]
        supports = kg[None] + 1j * ww[:, None] * cg[None]
        if drive is None:
            rhs = supports
        else:
            rhs = np.zeros((len(ww), n), dtype=complex)
            rhs[:, drive] = 1.0
        X = np.linalg.solve(Z, rhs[..., None])[..., 0]
        if output is None:
            y, size = np.sum(supports * X, axis=1), np.sum(np.abs(supports * X), axis=1)
        else:
            factor = {"mobility": 1j * ww, "accelerance": -ww * ww}.get(quantity, np.ones(len(ww)))
            y, size = factor * X[:, output], np.abs(factor) * np.abs(X).max(axis=1)
        h[s : s + 8192], scale[s : s + 8192] = np.abs(y), size
    i = np.flatnonzero((h[1:-1] > h[:-2]) & (h[1:-1] >= h[2:])) + 1
    hz = w / (2 * math.pi)
    return [Maximum(hz[k], hz[k - 1], hz[k + 1], h[k], bool(h[k] > 1e-9 * scale[k])) for k in i]


def _poles(K: np.ndarray, masses: np.ndarray, C: np.ndarray) -> np.ndarray:
    """The free motion's poles in the ω plane (ω = −iλ, λ the state space's eigenvalues),
    those right of the imaginary axis."""
    n = len(masses)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
    B = np.block([[np.eye(n), np.zeros((n, n))], [np.zeros((n, n)), np.diag(masses)]])
    poles = -1j * la.eigvals(A, B)
    return poles[np.isfinite(poles) & (poles.real > 0)]


def least_damping(K: np.ndarray, masses: np.ndarray, C: np.ndarray, low: float, high: float) -> float:
    """The least damping ratio of the modes from ``low`` to ``high`` Hz (those of none: 1). A
    mode of ζ ≈ 10⁻¹⁴ is undamped but for rounding: its peak is a spike as narrow as the
    floats near its frequency, past what a sampling can find."""
    p = _poles(K, masses, C)
    p = p[(p.real >= 2 * math.pi * low) & (p.real <= 2 * math.pi * high)]
    return float(np.min(p.imag / np.abs(p))) if p.size else 1.0


def unmatched(found: list[float], maxima: list[Maximum]) -> tuple[list[Maximum], list[float]]:
    """(the maxima above the rounding with no peak of ``found`` (Hz) by them, the peaks of
    ``found`` by no maximum): by, within the maximum's samples either side, widened by as
    much again (and by 10⁻⁹ of the frequency)."""

    def by(f: float, m: Maximum) -> bool:
        slack = (m.high - m.low) + 1e-9 * f
        return m.low - slack <= f <= m.high + slack

    missed = [m for m in maxima if m.above_rounding and not any(by(f, m) for f in found)]
    spurious = [f for f in found if not any(by(f, m) for m in maxima)]
    return missed, spurious
