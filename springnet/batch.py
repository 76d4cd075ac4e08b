"""A batch of small systems of one shape, solved straight from their data to their JSON.

The command line's JSON, NDJSON and CSV outputs (in SI) take each system written in the
common form (a mass on springs: the keys ``name``, ``mass``, ``ground`` and ``springs``,
each spring plain) whose network has the shape of one reduced before in the same run
from its YAML data to its result's JSON object: the loader's checks of that form, the
shape's steps (:class:`springnet.reduce._Plan`) replayed by a function made once for the
shape, then ω, f and T, with no System, Reduction, Step or Result made. A system that is
not in that form, or that would fail or warn (an error, a spring that carries no load, a
value beyond the floats), and the first of each shape, go the plain way
(:func:`springnet.pipeline.solve_item`), so the output is the same, byte for byte, as
``solve_text`` and ``render`` give (tests/test_batch.py checks this on generated batches).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from typing import Any

from .errors import SpringnetError
from .loader import _LARGEST, _Document, _ground, _may_hide_controls, _springs, _stem, iter_systems
from .model import Outcome
from .pipeline import Options, solve_item
from .reduce import _PAIR, _PARALLEL, _PLANS, _PLANS_KEPT, _SERIES, PLAN_MAX_SPRINGS, _Plan
from .yamlio import Document

#: The keys of a system in the common form.
_KEYS = frozenset(("name", "mass", "ground", "springs"))
_GROUND = ["ground"]  # the supports when none are named
_TINY = 2.2250738585072014e-308  # the smallest normal float, as springnet.dynamics has it
_TWO_PI = 2.0 * math.pi
_INF = math.inf


class Solved:
    """A system solved by the quick path: its name, source and JSON object, the one
    :meth:`springnet.model.Result.to_dict` gives (a result with no warnings or notes)."""

    __slots__ = ("name", "record", "source")
    ok = True
    warnings: tuple[str, ...] = ()
    notes: tuple[str, ...] = ()

    def __init__(self, name: str, source: str, record: dict[str, Any]) -> None:
        self.name = name
        self.source = source
        self.record = record

    def to_dict(self, *, steps: bool = True) -> dict[str, Any]:
        if steps:
            return self.record
        return {key: value for key, value in self.record.items() if key != "steps"}


def quick_options(options: Options | None) -> bool:
    """Whether the quick path serves ``options``: nothing asked beyond keq, ω, f and T."""
    return options is None or not (options.loads or options.sensitivity or options.formula)


def solve_quickly(text: str | Iterable[str], file: str = "<input>", options: Options | None = None) -> Iterator[Any]:
    """What :func:`springnet.pipeline.solve_text` gives, with :class:`Solved` in place of each
    result the quick path made (its :meth:`~Solved.to_dict` the same object)."""
    method = options.method if options is not None else "auto"
    quick = _Quick(method)
    for item in iter_systems(text, file, quick=quick):
        outcome: Outcome | Solved = item if type(item) is Solved else solve_item(item, options)
        del item  # neither is held while the next system is read
        yield outcome
        del outcome


class _Shape:
    """A reduction's steps as a function of the springs' stiffnesses, made once a shape."""

    __slots__ = ("method", "replay", "steps")

    def __init__(self, plan: _Plan) -> None:
        reduction = plan.reduction
        self.method = reduction.method
        self.steps = [(step.rule, step.springs, step.result) for step in reduction.steps]
        self.replay = _compiled(plan)


def _compiled(plan: _Plan) -> Any:
    """``replay(ks)``: (keq, each step's k) from the springs' stiffnesses ``ks``, worked out
    as :func:`springnet.reduce._replay` works them out (the same expressions, so the same
    floats), or ``None`` where that would fail (a parallel sum beyond the floats)."""
    n = len(plan.reduction.steps)
    size = plan.size - n  # the springs; then a value a step
    lines = ["def replay(v):", " try:", "  pass"]

    def value(i: int) -> str:
        return f"v[{i}]" if i < size else f"r{i}"

    for op, ins, out in plan.ops:
        if op == _SERIES:
            a, b = value(ins[0]), value(ins[1])
            lines.append(f"  a = {a}; b = {b}")
            lines.append(f"  r{out} = a / (1.0 + a / b) if a < b else b / (1.0 + b / a) if a else 0.0")
        elif op == _PAIR:
            lines.append(f"  r{out} = {value(ins[0])} + {value(ins[1])}")
            lines.append(f"  if r{out} == inf: return None")
        else:  # _PARALLEL: fsum raises OverflowError beyond the floats
            lines.append(f"  r{out} = fsum(({', '.join(value(i) for i in ins)},))")
    lines.append(" except OverflowError:")
    lines.append("  return None")
    results = ", ".join(f"r{out}" for _, _, out in plan.ops)
    lines.append(f" return {value(plan.spring)}, ({results}{',' if n == 1 else ''})")
    scope: dict[str, Any] = {"inf": _INF, "fsum": math.fsum}
    exec("\n".join(lines), scope)  # noqa: S102 - code made from the plan's positions alone
    return scope["replay"]


def _quickable(plan: _Plan) -> bool:
    """Whether the quick path replays ``plan``: the series and parallel rules alone, every
    spring used (no warning), no core left for nodal analysis."""
    reduction = plan.reduction
    return (
        not reduction.unused
        and not reduction.core
        and all(op in (_SERIES, _PAIR, _PARALLEL) for op, _, _ in plan.ops)
        and len(plan.ops) == len(reduction.steps)
    )


class _Quick:
    """The quick path of one run: ``quick(document, number)`` is a :class:`Solved`, or
    ``None`` for a system to load and solve the plain way."""

    def __init__(self, method: str) -> None:
        self.method = method
        self.shapes: dict[tuple[Any, ...], _Shape | None] = {}
        self.grounds: dict[tuple[Any, ...], tuple[str, ...]] = {}  # ground: lists of names, as read

    def _ground(self, sub: _Document, data: dict[str, Any]) -> tuple[str, ...] | None:
        """The supports as the loader reads them (``None`` where it refuses them); a list
        of names read once a run."""
        given = data.get("ground", _GROUND)
        key = None
        if type(given) is list and len(given) <= 8:
            try:
                key = tuple(given)
                ground = self.grounds.get(key)
            except TypeError:  # a list or mapping in the list: the loader says what is wrong
                key = ground = None
            if ground is not None:
                return ground
        try:
            ground = _ground(sub, data)
        except SpringnetError:
            return None
        if key is not None and all(type(g) is str for g in key):
            # (only a list equal to this one finds it again: the same names, as a name equals no number)
            if len(self.grounds) >= _PLANS_KEPT:
                self.grounds.clear()
            self.grounds[key] = ground
        return ground

    def __call__(self, document: Document, number: int) -> Solved | None:
        data = document.data
        if type(data) is not dict or not data.keys() <= _KEYS:
            return None
        sub = _Document(document)
        if _may_hide_controls(sub):  # names to check as printable: the plain way
            return None
        name = data.get("name")
        if name is None:
            name = f"{_stem(document.file)}#{number}"
        elif type(name) is not str or not name:
            return None
        m = data.get("mass")
        if not ((type(m) is float or type(m) is int) and 0 < m <= _LARGEST):
            return None
        mass = float(m)
        items = data.get("springs")
        if type(items) is not list or not 0 < len(items) <= PLAN_MAX_SPRINGS:
            return None
        ground = self._ground(sub, data)
        if ground is None or "mass" in ground:
            return None
        # The short form [a, b, k] throughout, checked here as the loader checks it; any
        # other by the loader's own reading of springs.
        ks: list[float] = []
        key: list[Any] = [self.method, ground]
        for item in items:
            if type(item) is not list or len(item) != 3:
                key = []
                break
            a, b, k = item
            if not (type(a) is str and type(b) is str and a and b and (type(k) is float or type(k) is int)):
                key = []
                break
            if not 0 < k <= _LARGEST:
                return None
            ks.append(k if type(k) is float else float(k))
            key += (a, b)
        springs = None
        if not key:
            parts: list[Any] = []
            massive: list[int] = []
            try:
                springs = _springs(sub, data, parts=parts, massive=massive)
            except SpringnetError:
                return None
            if parts or massive:
                return None
            ks = [s.k for s in springs]
            key = [self.method, ground, *[(s.name, s.a, s.b, s.k == _INF) for s in springs]]
        shape_key = tuple(key)
        shapes = self.shapes
        shape = shapes.get(shape_key)
        if shape is None and shape_key not in shapes:
            if springs is None:
                springs = _springs(sub, data)
            plan = _PLANS.get(
                (self.method, "translational", "mass", ground, *[(s.name, s.a, s.b, s.k == _INF) for s in springs])
            )
            if plan is None:  # a new shape: the plain way reduces it and keeps its plan
                return None
            shape = _Shape(plan) if _quickable(plan) else None
            if len(shapes) >= _PLANS_KEPT:
                shapes.clear()
            shapes[shape_key] = shape
        if shape is None:
            return None
        done = shape.replay(ks)
        if done is None:
            return None
        keq, values = done
        if not 0.0 < keq < _INF:
            return None
        # ω, f and T as springnet.dynamics.natural works them out, where it would not refuse.
        ratio = keq / mass
        if not _TINY <= ratio < _INF:
            return None
        omega = math.sqrt(ratio)
        if not _TINY <= omega < _INF:
            return None
        period = _TWO_PI / omega
        frequency = omega / _TWO_PI
        if not (period < _INF and frequency >= _TINY):
            return None
        source = f"{document.file}#{number}"
        return Solved(
            name,
            source,
            {
                "name": name,
                "source": source,
                "keq": keq,
                "mass": mass,
                "omega": omega,
                "frequency": frequency,
                "period": period,
                "method": shape.method,
                "steps": [
                    {"rule": r, "springs": s, "result": n, "k": k}
                    for (r, s, n), k in zip(shape.steps, values, strict=True)
                ],
                "unused": [],
            },
        )
