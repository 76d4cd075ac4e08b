"""Small helpers for speed that more than one stage needs."""

from __future__ import annotations

import gc
from types import TracebackType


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
