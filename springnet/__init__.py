"""springnet: spring networks reduced to one stiffness, and the vibrations they give.

Library use::

    import springnet
    for outcome in springnet.solve_text(open("fig-2-8.yaml").read(), "fig-2-8.yaml"):
        print(outcome.name, outcome.to_dict())
"""

from __future__ import annotations

from .dynamics import natural
from .errors import (
    FieldError,
    FreeBodyError,
    InputError,
    NotSeriesParallelError,
    RigidBodyError,
    SourceError,
    SpringnetError,
    UnsolvableError,
    YAMLSyntaxError,
)
from .loader import iter_systems, load
from .model import (
    Damping,
    EnergySystem,
    Failure,
    Motion,
    Oscillation,
    Outcome,
    Pendulum,
    Reduction,
    Result,
    Spring,
    Step,
    System,
)
from .pipeline import solve_system, solve_text
from .reduce import parallel, reduce_system, series

__version__ = "0.1.0"

__all__ = [
    "Damping",
    "EnergySystem",
    "FieldError",
    "Failure",
    "FreeBodyError",
    "InputError",
    "NotSeriesParallelError",
    "Motion",
    "Oscillation",
    "Outcome",
    "Pendulum",
    "Reduction",
    "Result",
    "RigidBodyError",
    "SourceError",
    "Spring",
    "SpringnetError",
    "Step",
    "System",
    "UnsolvableError",
    "YAMLSyntaxError",
    "__version__",
    "iter_systems",
    "load",
    "natural",
    "parallel",
    "reduce_system",
    "series",
    "solve_system",
    "solve_text",
]
