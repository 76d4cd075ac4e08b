"""From a restoring coefficient and an inertia to the free oscillation.

Every single-degree-of-freedom system here obeys ``inertia·x'' + restoring·x = 0``, so
ω = √(restoring / inertia), f = ω / 2π and T = 1 / f.
"""

from __future__ import annotations

import math
import sys

from .errors import UnsolvableError
from .model import Oscillation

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
