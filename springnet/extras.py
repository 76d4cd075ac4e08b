"""The optional parts of springnet: matplotlib for pictures, SymPy for ``--formula``, Dask
for ``--scheduler``.

Each is an extra of the package (``pip install 'springnet[plot]'``, ``[formula]``,
``[dask]``, or ``[all]``); without it, what needs it says which to install instead of failing on import.
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import MissingExtraError

#: What each extra brings, and what it is for.
EXTRAS = {
    "plot": ("matplotlib", "pictures need"),
    "formula": ("sympy", "--formula needs"),
    "dask": ("distributed", "--scheduler needs dask's"),
}


def need(extra: str, purpose: str | None = None) -> ModuleType:
    """The module of ``extra``, imported; a :class:`MissingExtraError` saying how to
    install it when it is not there (and what needs it: ``purpose``, else the extra's own)."""
    module, default = EXTRAS[extra]
    purpose = purpose or default
    try:
        return importlib.import_module(module)
    except ImportError:
        raise MissingExtraError(
            f"{purpose} {module}, which is not installed: pip install 'springnet[{extra}]'"
        ) from None
