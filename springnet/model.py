"""The values that pass between springnet's stages: frozen, plain, and free of I/O."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from .errors import SpringnetError


class Spring(NamedTuple):
    """A linear spring of stiffness ``k`` (N/m) between nodes ``a`` and ``b``.

    Springs and steps are named tuples, not frozen dataclasses: as immutable, and a third
    of the cost to make, which counts at 10^5 of them.
    """

    name: str
    a: str
    b: str
    k: float


@dataclass(frozen=True, slots=True)
class System:
    """One mass on a network of springs, as the input describes it.

    ``ground`` lists the fixed supports; all of them are one fixed node. ``source`` is
    ``file#n`` (the n-th system in the file), ``line`` the line where the system starts;
    where finding that line costs a second parse, ``locate`` finds it on demand instead.
    """

    name: str
    mass: float
    springs: tuple[Spring, ...]
    mass_node: str = "mass"
    ground: tuple[str, ...] = ("ground",)
    source: str = "<input>#1"
    file: str | None = None
    line: int | None = None
    force: float = 1.0  # N: the static force at the mass for --loads
    locate: Callable[[], int | None] | None = field(default=None, compare=False, repr=False)


class Step(NamedTuple):
    """One application of a reduction rule.

    ``rule`` is ``rigid``, ``parallel``, ``series``, ``dead-end`` or ``nodal``; ``springs``
    are the inputs, ``result`` the name of the spring they become (``None`` for a dead end,
    which is dropped, and for a rigid link, which joins its two nodes into one), ``k`` the
    stiffness of the result (of the dropped spring for a dead end; ``None`` when rigid).
    """

    rule: str
    springs: tuple[str, ...]
    result: str | None
    k: float | None

    def to_dict(self) -> dict[str, Any]:
        # ``springs`` stays a tuple: JSON writes it as a list. One C-level call per step.
        return dict(zip(_STEP_KEYS, self, strict=True))


_STEP_KEYS = Step._fields


@dataclass(frozen=True, slots=True)
class Reduction:
    """The network reduced to one spring ``keq`` between the mass and the fixed node.

    ``core`` holds the springs the rules could not reduce, solved by nodal analysis, as
    (name, a, b, k), the fixed node being ``reduce.GROUND``; empty when the rules sufficed.
    """

    keq: float
    steps: tuple[Step, ...]
    unused: tuple[str, ...] = ()
    method: str = "series-parallel"
    core: tuple[tuple[str, Any, Any, float], ...] = ()
    spring: str = ""  # the name of the one spring left: the last step's result, or an input's


@dataclass(frozen=True, slots=True)
class Oscillation:
    """Free undamped oscillation: ω (rad/s), f (Hz) and T (s)."""

    omega: float
    frequency: float
    period: float


@dataclass(frozen=True, slots=True)
class Result:
    """A solved system; ``loads`` and ``formula`` when they were asked for."""

    system: System
    reduction: Reduction
    oscillation: Oscillation
    loads: Any = None  # springnet.loads.Loads
    formula: Any = None  # springnet.formula.Formula
    sensitivity_only: bool = False  # report the sensitivities without each spring's loads
    ok: bool = field(default=True, init=False)

    @property
    def name(self) -> str:
        return self.system.name

    @property
    def source(self) -> str:
        return self.system.source

    def to_dict(self, *, steps: bool = True) -> dict[str, Any]:
        """The result object of the JSON formats (SI units, plain numbers)."""
        out: dict[str, Any] = {
            "name": self.system.name,
            "source": self.system.source,
            "keq": self.reduction.keq,
            "mass": self.system.mass,
            "omega": self.oscillation.omega,
            "frequency": self.oscillation.frequency,
            "period": self.oscillation.period,
            "method": self.reduction.method,
        }
        if steps:
            out["steps"] = [s.to_dict() for s in self.reduction.steps]
        out["unused"] = list(self.reduction.unused)
        if self.loads is not None:
            if not self.sensitivity_only:
                out["force"] = self.loads.force
                out["displacement"] = self.loads.displacement
                out["springs"] = [s.to_dict() for s in self.loads.springs]
            out["sensitivity"] = dict(self.loads.sensitivity)
        if self.formula is not None:
            out["formula"] = self.formula.text
            if self.formula.note:
                out["formula_note"] = self.formula.note
        return out


@dataclass(frozen=True, slots=True)
class Failure:
    """A system (or a whole file) that could not be solved, and why."""

    name: str | None
    source: str
    error: SpringnetError
    ok: bool = field(default=False, init=False)

    def to_dict(self, *, steps: bool = True) -> dict[str, Any]:
        return {"name": self.name, "source": self.source, "error": str(self.error)}


Outcome = Result | Failure
