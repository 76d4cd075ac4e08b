"""Small helpers for speed that more than one stage needs."""

from __future__ import annotations

import gc
from collections.abc import Iterator
from contextlib import contextmanager


@contextmanager
def no_gc() -> Iterator[None]:
    """Pause the cyclic garbage collector while a large structure is built.

    Building many containers and freeing none makes the collector rescan them all again
    and again for nothing: measured 2.8x slower for PyYAML on a 10^5-spring file, and a
    quarter of the reduction's time.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
