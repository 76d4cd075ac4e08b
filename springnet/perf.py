"""Small helpers for speed that more than one stage needs."""

from __future__ import annotations

import gc
from types import TracebackType
from typing import Any


class no_gc:  # noqa: N801 - used like a function: ``with no_gc():``
    """Pause the cyclic garbage collector while a large structure is built.

    Building many containers and freeing none makes the collector rescan them all again
    and again for nothing: measured 2.8x slower for PyYAML on a 10^5-spring file, and a
    quarter of the reduction's time. A class, not ``@contextmanager``: it is entered a few
    times per system, 10^5 times in a large batch.
    """

    __slots__ = ("_enabled",)

    def __enter__(self) -> None:
        self._enabled = gc.isenabled()
        gc.disable()

    def __exit__(
        self, kind: type[BaseException] | None, value: BaseException | None, traceback: TracebackType | None
    ) -> None:
        if self._enabled:
            gc.enable()


#: Outcomes between two collections when the command line runs the collector by hand.
COLLECT_EVERY = 4096
_since = 0


def collect_by_hand() -> None:
    """Run the cyclic collector only when :func:`collected` says, for the whole process.

    For the command line, which owns its process: with the collector on, building a
    10^6-spring network makes it rescan every object several times over (measured: 1.4 s
    of 7.5 on the compact 10^6 file, 2.8 s of 10 on the verbose one). springnet's values
    hold no cycles, so almost everything is freed by reference counting; the few cycles
    (an exception's traceback, a parser's state) are swept every :data:`COLLECT_EVERY`
    outcomes, so a batch's memory stays bounded however many systems it holds. What is
    alive now (the modules, their functions and classes) is frozen, out of the sweeps'
    sight: a sweep then looks at what the run made alone (3 ms a sweep saved, 0.1 s in a
    batch of 10^5 systems).
    """
    gc.disable()
    gc.freeze()


def collect_automatically() -> None:
    """Let the cyclic collector run by itself again (for commands that keep what they make)."""
    gc.enable()


def collected(outcomes: int = 1) -> None:
    """Count ``outcomes`` done; sweep the cycles when enough have passed since the last sweep.

    Harmless when the collector runs by itself: a sweep every 4096 outcomes of the few
    objects then alive.
    """
    global _since
    _since += outcomes
    if _since >= COLLECT_EVERY:
        _since = 0
        gc.collect()


def windows(raw: bytes, starts: Any, stops: Any) -> Any:
    """The bytes ``raw[starts[i]:stops[i]]`` of each i as one fixed-width NumPy array
    (``S`` of the longest, NUL-padded): each a copy of a window of ``raw`` (a view of
    ``raw`` as overlapping fields, one starting at each byte), the bytes past its end
    zeroed. 10^6 fields of a few bytes: 0.05 s, with no Python object made for each."""
    import numpy as np

    lengths = stops - starts
    if not len(lengths):
        return np.zeros(0, dtype="S1")
    width = max(int(lengths.max()), 1)
    out = fields(raw + bytes(width), width)[starts]
    out.view(np.uint8).reshape(len(starts), width)[np.arange(width)[None, :] >= lengths[:, None]] = 0
    return out


def fields(buffer: Any, width: int) -> Any:
    """``buffer`` (bytes, a bytearray or a uint8 array) seen as fixed-width NumPy bytes
    (``S`` of ``width``), one field starting at each byte: a view, no copy."""
    import numpy as np

    return np.ndarray(shape=(len(buffer) - width + 1,), dtype=f"S{width}", buffer=buffer, strides=(1,))
