"""From a restoring coefficient and an inertia to the free oscillation.

Every single-degree-of-freedom system here obeys ``inertia·x'' + restoring·x = 0``, so
ω = √(restoring / inertia), f = ω / 2π and T = 1 / f.
"""

from __future__ import annotations

import math

from .model import Oscillation


def natural(restoring: float, inertia: float) -> Oscillation:
    """The natural angular frequency ω, frequency f and period T of x'' + (k/m)·x = 0."""
    omega = math.sqrt(restoring / inertia)
    return Oscillation(omega=omega, frequency=omega / (2.0 * math.pi), period=2.0 * math.pi / omega)
