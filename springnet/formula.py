"""keq as a formula in the springs' names, the way a textbook solution writes it.

A spring given as a part (:mod:`springnet.parts`) gets a formula of its own, in the part's
symbols with the spring's name below them: ``k1 = G_k1*d_k1**4/(8*D_k1**3*n_k1)``.

Built with SymPy (imported only here) from the reduction's steps: a parallel step is a
sum, a series step k1·k2/(k1 + k2). A core the rules could not reduce is solved
symbolically when it is small: by Cramer's rule on the grounded stiffness matrix K,
keq = det K / det K₀ with K₀ the minor without the mass's row and column; both are
polynomials in the springs (sums over spanning forests, by the matrix-tree theorem).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .model import Reduction, System

#: A core of more springs than this gets a note instead of a symbolic solve.
MAX_CORE_SPRINGS = 12
#: Beyond this many springs in all, the formula would fill pages: a note instead.
MAX_SPRINGS = 300


@dataclass(frozen=True)
class Formula:
    """``text`` is the formula (``None`` with a ``note`` saying why there is none);
    ``parts``, the formula of each spring given as a part (or at an angle), as (its name
    as the formula writes it, the formula), and of a beam's I from its section (``I_k2``)."""

    text: str | None
    expression: Any = None  # the SymPy expression
    note: str | None = None
    parts: tuple[tuple[str, str], ...] = ()


def keq_formula(system: System, reduction: Reduction) -> Formula:
    """keq of ``reduction`` as a formula in the names of ``system``'s springs."""
    from .extras import need

    sympy = need("formula")
    if system.levers:
        return Formula(None, note="no formula: keq with levers is referred through their arms (see the steps)")

    used = len(system.springs) - len(reduction.unused)
    if used > MAX_SPRINGS:
        return Formula(
            None, note=f"no formula: {used} springs carry load (springnet writes one for at most {MAX_SPRINGS})"
        )
    symbols = {s.name: sympy.Symbol(s.name, positive=True) for s in system.springs}
    exprs: dict[str, Any] = dict(symbols)
    # Springs in series, flattened: a chain of n is one 1/(1/k1 + … + 1/kn), not n nested
    # k·k/(k + k), which would write each name 2^depth times.
    chains: dict[str, list[Any]] = {}
    for step in reduction.steps:
        if step.result is None:  # rigid links and dead ends add nothing to keq
            continue
        if step.rule == "series":
            members = [m for name in step.springs for m in chains.get(name, [exprs[name]])]
            chains[step.result] = members
            exprs[step.result] = _series(members)
            continue
        parts = [exprs[name] for name in step.springs]
        if step.rule == "parallel":
            exprs[step.result] = sympy.Add(*parts)
        elif step.rule == "nodal":
            if len(reduction.core) > MAX_CORE_SPRINGS:
                return Formula(
                    None,
                    note=f"no formula: the network's core of {len(reduction.core)} springs is not series-parallel "
                    f"(springnet solves cores of at most {MAX_CORE_SPRINGS} springs symbolically)",
                )
            exprs[step.result] = _core(reduction.core, system.mass_node, exprs)
    final = exprs[reduction.spring]
    return Formula(text=to_text(final), expression=final, parts=part_formulas(system.parts))


def part_formulas(parts: Any) -> tuple[tuple[str, str], ...]:
    """Each part's k as a formula in its own symbols, subscripted by its spring's name:
    (name, formula), and (``I_name``, the formula of I) for a beam given a section."""
    import sympy

    from .parts import SYMBOLS

    out = []
    for p in parts:
        fields = dict(p.fields)

        def sym(key: str, name: str = p.spring) -> Any:
            return sympy.Symbol(f"{SYMBOLS.get(key, key)}_{name}", positive=True)

        extra = None
        if p.part is None:
            k = sym("k")
        elif p.part == "coil":
            k = sym("G") * sym("d") ** 4 / (8 * sym("D") ** 3 * sym("n"))
        elif p.part == "bar":
            k = sym("E") * sym("A") / sym("length")
        elif p.part == "shaft":
            inner = sym("d_inner") ** 4 if "d_inner" in fields else 0
            k = sympy.pi * sym("G") * (sym("d") ** 4 - inner) / (32 * sym("length"))
        else:
            k = _beam(sym("E") * sym("I"), sym("length"), sym("at"), str(fields["support"]), fields)
            section = fields.get("section")
            if section == "rectangle":
                extra = sym("b") * sym("h") ** 3 / 12
            elif section is not None:
                inner = sym("d_inner") ** 4 if section == "tube" else 0
                extra = sympy.pi * (sym("d") ** 4 - inner) / 64
        if p.angle is not None:
            k = k * sympy.cos(sym("theta")) ** 2
        out.append((to_text(sympy.Symbol(p.spring)), to_text(k)))
        if extra is not None:
            out.append((to_text(sympy.Symbol(f"I_{p.spring}")), to_text(extra)))
    return tuple(out)


def _beam(EI: Any, L: Any, a: Any, support: str, fields: dict[str, Any]) -> Any:
    """A beam's P/δ in a and L; its closed form in L where the mass is where it is unless
    told (a cantilever's tip, else mid-span)."""
    import sympy

    from .parts import default_at

    if fields["at"] == default_at(support, fields["length"]):
        factor = {"cantilever": 3, "simply-supported": 48, "fixed-fixed": 192, "fixed-pinned": sympy.Rational(768, 7)}
        return factor[support] * EI / L**3
    if support == "cantilever":
        return 3 * EI / a**3
    if support == "simply-supported":
        return 3 * EI * L / (a**2 * (L - a) ** 2)
    if support == "fixed-fixed":
        return 3 * EI * L**3 / (a**3 * (L - a) ** 3)
    return 12 * EI * L**3 / (a**3 * (L - a) ** 2 * (4 * L - a))


def _series(members: list[Any]) -> Any:
    """k1·k2/(k1 + k2) for two springs, as textbooks write it; 1/(1/k1 + … + 1/kn) beyond."""
    import sympy

    if len(members) == 2 and all(m.is_Symbol for m in members):
        a, b = members
        return a * b / (a + b)
    return 1 / sympy.Add(*(1 / m for m in members))


def _core(core: tuple[tuple[str, Any, Any, float], ...], mass: Any, exprs: dict[str, Any]) -> Any:
    import sympy

    from .graph import GROUND

    nodes = [mass] + sorted({n for _, a, b, _ in core for n in (a, b) if n is not GROUND and n != mass}, key=str)
    index = {n: i for i, n in enumerate(nodes)}
    # Placeholders keep the determinants small; the springs' own formulas go in after.
    place = {name: sympy.Symbol(f"_c{i}", positive=True) for i, (name, *_) in enumerate(core)}
    K = sympy.zeros(len(nodes), len(nodes))
    for name, a, b, _ in core:
        k = place[name]
        ia, ib = index.get(a), index.get(b)
        for i in (ia, ib):
            if i is not None:
                K[i, i] += k
        if ia is not None and ib is not None:
            K[ia, ib] -= k
            K[ib, ia] -= k
    whole = K.det(method="berkowitz")
    minor = K[1:, 1:].det(method="berkowitz") if len(nodes) > 1 else sympy.Integer(1)
    ratio = sympy.cancel(sympy.expand(whole) / sympy.expand(minor))
    return ratio.xreplace({place[name]: exprs[name] for name, *_ in core})


def to_text(expression: Any) -> str:
    """The formula as text: names that are not identifiers are written in brackets."""
    from sympy.printing.str import StrPrinter

    class _Printer(StrPrinter):
        def _print_Symbol(self, expr: Any) -> str:
            name = str(expr.name)
            return name if name.isidentifier() else f"[{name}]"

    return str(_Printer().doprint(expression))
