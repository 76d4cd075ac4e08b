"""The energy method (the course's section 2.6): a system given by its energies.

A system of one generalised coordinate q is given by its kinetic energy T(q, q̇), its
potential energy V(q) and, optionally, Rayleigh's dissipation function D(q, q̇). Lagrange's
equation

    d/dt(∂T/∂q̇) − ∂T/∂q + ∂V/∂q + ∂D/∂q̇ = 0

is its equation of motion; about an equilibrium q₀ (where it holds at rest) it is, to first
order, M·q̈ + C·q̇ + K·(q − q₀) = 0 with M = ∂²T/∂q̇², C = ∂²D/∂q̇² and K = ∂²U/∂q², all at
(q₀, q̇ = 0), U = V − T₀ and T₀ the part of T without q̇ (none, unless the frame turns: a bead
on a spinning hoop). With T₀ = 0, as in every system of the course, the equilibrium is where
∂V/∂q = 0 and K = ∂²V/∂q². One degree of freedom, then, like every other kind: ω = √(K/M).

Two stages, so that reading a file never needs SymPy:

- :func:`parse` (plain Python) reads an expression's text with :func:`ast.parse` and keeps it
  only if every node is on a short whitelist (numbers, names, + − * / **, a fixed list of
  functions), into a small tree of tuples; it tracks each name's SI dimension so that the
  loader can say, where the file gives units, that T came out as a force and not an energy.
  No text is ever evaluated as Python.
- :func:`analyse` (SymPy, the ``[formula]`` extra) builds the trees into SymPy expressions,
  differentiates them, within a hard time bound (:data:`SYMPY_SECONDS`) and a bound on their
  size, and evaluates the derivatives numerically by a small evaluator of its own (floats and
  :mod:`math`; no ``lambdify``, no ``sympify``): the equilibrium is found by Newton's method
  from ``equilibrium:`` (a bracketing search if that fails). SymPy never expands, simplifies
  or solves anything: those are what can take unbounded time.
"""

from __future__ import annotations

import ast
import difflib
import keyword
import math
import re
import unicodedata
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, NamedTuple

from .errors import clipped

#: An expression longer than this (characters) is refused unread.
MAX_CHARS = 10_000
#: Nesting deeper than this is refused (a chain such as a + b + c … counts as one level).
MAX_DEPTH = 60
#: A constant exponent of something that is not a number is at most this, in size.
MAX_EXPONENT = 100
#: A number the expression makes of its constants (2**…) has at most this many bits.
MAX_BITS = 10_000
#: An integer written in an expression has at most this many digits.
MAX_DIGITS = 400
#: The time SymPy may take over one system's derivatives (s).
SYMPY_SECONDS = 5.0
#: And then over writing its equations (past it, they are left out, and a note says so).
PRINT_SECONDS = 2.0
#: A derivative larger than this (nodes of its tree) is refused: its next one could be huge.
MAX_NODES = 200_000
#: An equation whose expression is larger than this (nodes) is not written out.
MAX_PRINTED_NODES = 4_000

#: The functions an expression may call, each of one argument.
FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "exp", "log", "sqrt")
#: The constants an expression may name besides its parameters.
CONSTANTS = {"pi": math.pi}
#: A coordinate named so (or so, then digits or _…) is an angle (rad) unless ``unit:`` says.
ANGLE_NAMES = ("theta", "phi", "psi", "alpha", "beta", "gamma", "varphi", "vartheta", "θ", "φ", "ϕ", "ψ", "α", "β", "γ")
#: The units a coordinate may be given in: the SI unit of a length or of an angle (its
#: expressions are evaluated in SI).
COORDINATE_UNITS = {"m": False, "metre": False, "meter": False, "rad": True, "radian": True}

# Dimensions: the powers of SI's base dimensions (as pint names them), angles being plain
# numbers as in SI (½·κ·θ² is an energy with κ in N·m/rad).
BASES = ("[mass]", "[length]", "[time]", "[current]", "[temperature]", "[substance]", "[luminosity]")
_SYMBOLS = ("kg", "m", "s", "A", "K", "mol", "cd")
Dims = tuple[Fraction, ...]


def dims(**powers: int) -> Dims:
    """A dimension by its powers: ``dims(mass=1, length=2, time=-2)`` is an energy's."""
    return tuple(Fraction(powers.get(b.strip("[]"), 0)) for b in BASES)


PLAIN = dims()
LENGTH = dims(length=1)
ENERGY = dims(mass=1, length=2, time=-2)
POWER = dims(mass=1, length=2, time=-3)
ACCELERATION = dims(length=1, time=-2)

#: Names of dimensions, for messages.
_DIMENSION_NAMES = {
    ENERGY: "an energy",
    POWER: "a power",
    dims(mass=1): "a mass",
    LENGTH: "a length",
    dims(time=1): "a time",
    dims(time=-1): "1/time (a rate, or an angular speed)",
    dims(length=1, time=-1): "a velocity",
    ACCELERATION: "an acceleration",
    dims(mass=1, length=1, time=-2): "a force",
    dims(mass=1, time=-2): "force/length (a stiffness)",
    dims(mass=1, length=2): "mass·length² (a moment of inertia)",
    dims(mass=1, time=-1): "force·time/length (a damping coefficient)",
    dims(mass=1, length=2, time=-1): "torque·time (a torsional damping coefficient, or an angular momentum)",
    dims(mass=1, length=1, time=-1): "a momentum",
    dims(mass=1, length=-1, time=-2): "a pressure",
    PLAIN: "a plain number",
}
_SUPERSCRIPTS = str.maketrans("0123456789-", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻")


def unit_text(d: Dims) -> str:
    """A dimension as SI writes its unit: ``kg·m²/s²``, ``1/s``, ``m^(1/2)``."""

    def power(symbol: str, p: Fraction) -> str:
        if p == 1:
            return symbol
        if p.denominator == 1:
            return symbol + str(p.numerator).translate(_SUPERSCRIPTS)
        return f"{symbol}^({p})"

    up = [power(s, p) for s, p in zip(_SYMBOLS, d, strict=True) if p > 0]
    down = [power(s, -p) for s, p in zip(_SYMBOLS, d, strict=True) if p < 0]
    text = "·".join(up) or ("1" if down else "")
    return f"{text}/{'·'.join(down)}" if down else text


def described(d: Dims) -> str:
    """``kg·m/s² (a force)``; ``a plain number``."""
    name = _DIMENSION_NAMES.get(d)
    if d == PLAIN:
        return "a plain number"
    return f"{unit_text(d)} ({name})" if name else unit_text(d)


def dims_of(powers: Mapping[str, Any]) -> Dims:
    """A dimension from pint's dimensionality (``{'[mass]': 1, '[time]': -2}``)."""
    return tuple(Fraction(powers.get(b, 0)).limit_denominator(1000) for b in BASES)


def dims_product(a: Dims, b: Dims) -> Dims:
    """The dimension of a product."""
    return tuple(x + y for x, y in zip(a, b, strict=True))


def dims_power(a: Dims, p: Fraction) -> Dims:
    """The dimension of a power."""
    return tuple(x * p for x in a)


# Parsing -----------------------------------------------------------------------------

#: A node of a parsed expression: ("num", int | float), ("const", "pi"), ("name", str), ("add", ((±1, node), …)),
#: ("mul", ((±1, node), …)) (−1: divided by), ("pow", base, exponent), ("neg", node) or
#: ("call", function, node).
Node = tuple[Any, ...]


class ExpressionError(ValueError):
    """An expression that cannot be read; the loader says in which field."""


@dataclass(frozen=True)
class Expression:
    """An expression read: its text, its tree, the names it uses and its SI dimension
    (``None`` where a name in it has none: a parameter given as a plain number)."""

    text: str
    tree: Node
    names: frozenset[str]
    dimension: Dims | None


_OPERATORS = {ast.Add: "+", ast.Sub: "-", ast.Mult: "*", ast.Div: "/", ast.Pow: "**"}
_REFUSED_OPERATORS = {
    ast.BitXor: ("^", "'^' {at} is not a power here: write x**2"),
    ast.Mod: ("%", "'%' {at} is not an operator of an expression (+ - * / ** are)"),
    ast.FloorDiv: ("//", "'//' {at} is not an operator of an expression: write /"),
    ast.MatMult: ("@", "'@' {at} is not an operator of an expression (+ - * / ** are)"),
    ast.LShift: ("<<", "'<<' {at} is not an operator of an expression (+ - * / ** are)"),
    ast.RShift: (">>", "'>>' {at} is not an operator of an expression (+ - * / ** are)"),
    ast.BitOr: ("|", "'|' {at} is not an operator of an expression (+ - * / ** are)"),
    ast.BitAnd: ("&", "'&' {at} is not an operator of an expression (+ - * / ** are)"),
}
_REFUSED_NODES = {
    ast.Compare: "a comparison",
    ast.BoolOp: "'and' or 'or'",
    ast.Subscript: "indexing with [ ]",
    ast.Attribute: "an attribute (a dot after a name)",
    ast.List: "a list",
    ast.Tuple: "a tuple (a comma)",
    ast.Dict: "a mapping",
    ast.Set: "a set",
    ast.Lambda: "lambda",
    ast.IfExp: "'if … else'",
    ast.NamedExpr: "':='",
    ast.JoinedStr: "a text",
    ast.Starred: "'*' before a value",
    ast.ListComp: "a comprehension",
    ast.SetComp: "a comprehension",
    ast.DictComp: "a comprehension",
    ast.GeneratorExp: "a comprehension",
    ast.Await: "await",
    ast.Yield: "yield",
    ast.YieldFrom: "yield",
    ast.Slice: "a slice",
}
GRAMMAR = "an expression has numbers, names, + - * / ** and the functions " + ", ".join(FUNCTIONS)


class _Where:
    """Positions in the expression's text, as a person counts them (characters from 1)."""

    def __init__(self, text: str, shift: int) -> None:
        self.text = text
        self.shift = shift  # leading blanks taken off before parsing
        self.ascii = text.isascii()

    def column(self, offset: int) -> int:
        """The character (from 0) at ``offset``, a count of UTF-8 bytes as ast gives it."""
        return offset if self.ascii else len(self.text.encode()[:offset].decode("utf-8", "ignore"))

    def segment(self, node: ast.AST) -> str:
        return clipped(ast.get_source_segment(self.text, node) or "", 30)

    def at(self, node: ast.AST, symbol: str | None = None, quote: bool = True) -> str:
        """``at character 12 ('k*x')``: where ``node`` starts (or the operator ``symbol``
        after its left operand), and its text unless not ``quote``."""
        col = self.column(getattr(node, "col_offset", 0))
        if symbol is not None and isinstance(node, ast.BinOp):
            after = self.column(getattr(node.left, "end_col_offset", 0) or 0)
            found = self.text.find(symbol, after)
            if found >= 0:
                return f"at character {found + 1 + self.shift}"
        shown = f" ({self.segment(node)!r})" if quote else ""
        return f"at character {col + 1 + self.shift}{shown}"


def _syntax(exc: SyntaxError, text: str, shift: int) -> str:
    message = exc.msg
    if "Exceeds the limit" in message:
        return f"an integer of more than {MAX_DIGITS} digits"
    message = re.sub(r" \(detected at line \d+\)", "", message)
    message = re.sub(r" \(<unknown>, line \d+\)", "", message)
    offset = exc.offset or 0
    if offset <= 0 or offset > len(text):
        return f"cannot read it: {message}, at the end"
    return f"cannot read it: {message}, at character {offset + shift}"


def normal_name(name: str) -> str:
    """A name as Python's parser reads it (NFKC: ``ｘ`` is ``x``)."""
    return unicodedata.normalize("NFKC", name)


def name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a name in an expression, or ``None``."""
    if not name.isidentifier():
        return "a name is a letter or _, then letters, digits or _"
    if keyword.iskeyword(name):
        return "it is a reserved word"
    if name in FUNCTIONS:
        return "it is the name of a function"
    if name in CONSTANTS:
        return "it is the constant π"
    return None


def parse(text: str, dimensions: Mapping[str, Dims | None], unitless: frozenset[str] = frozenset()) -> Expression:
    """``text`` read on the whitelist into an :class:`Expression`; every name must be a key
    of ``dimensions`` (its dimension, or ``None`` where it is not known). Raises
    :class:`ExpressionError` saying what is wrong and where.

    Its units are checked (a sum of like terms, a function of a plain number) only where it
    names one of ``dimensions`` with a dimension that is not in ``unitless`` (the
    coordinate, its rate, a default g): where the file gave no unit, springnet has nothing
    to check against. An integer is a plain number; a decimal (9.81) may be a quantity in
    SI, of a dimension not known.
    """
    if len(text) > MAX_CHARS:
        raise ExpressionError(f"the expression is {len(text):,} characters long: at most {MAX_CHARS:,}")
    flat = text.replace("\r", " ").replace("\n", " ").replace("\t", " ")  # a YAML block of lines reads as one
    body = flat.lstrip()
    shift = len(flat) - len(body)
    if not body.strip():
        raise ExpressionError("the expression is empty")
    try:
        tree = ast.parse(body, mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(_syntax(exc, body, shift)) from None
    except (RecursionError, MemoryError):
        raise ExpressionError(f"the expression is nested too deeply (at most {MAX_DEPTH} levels)") from None
    except ValueError as exc:  # a NUL character
        raise ExpressionError(f"cannot read it: {exc}") from None
    where = _Where(body, shift)
    _check_depth(tree.body, where)
    reader = _Reader(where, dimensions)
    node, dimension, _ = reader.read(tree.body)
    united = any(dimensions[n] is not None for n in reader.used if n not in unitless)
    if united and reader.problem is not None:
        raise reader.problem
    return Expression(text=text, tree=node, names=frozenset(reader.used), dimension=dimension if united else None)


def _check_depth(root: ast.AST, where: _Where) -> None:
    """Refuse nesting beyond :data:`MAX_DEPTH`, without recursion (ast's trees of long
    chains run thousands deep). A chain of + and − (or * and /) is one level."""
    stack: list[tuple[ast.AST, int]] = [(root, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > MAX_DEPTH:
            raise ExpressionError(f"the expression is nested too deeply (at most {MAX_DEPTH} levels), {where.at(node)}")
        if isinstance(node, ast.BinOp):
            kind = _chain(node.op)
            left_depth = depth if kind is not None and _chain_of(node.left) == kind else depth + 1
            stack.append((node.left, left_depth))
            stack.append((node.right, depth + 1))
        else:
            stack.extend((child, depth + 1) for child in ast.iter_child_nodes(node))


def _chain(op: ast.operator) -> str | None:
    if isinstance(op, (ast.Add, ast.Sub)):
        return "add"
    if isinstance(op, (ast.Mult, ast.Div)):
        return "mul"
    return None


def _chain_of(node: ast.AST) -> str | None:
    return _chain(node.op) if isinstance(node, ast.BinOp) else None


#: A constant's exact value where it has one (Fraction), else its float, else None.
Constant = Fraction | float | None


class _Reader:
    """The whitelist walk: ast nodes → tree nodes, with each one's dimension and value if constant."""

    def __init__(self, where: _Where, dimensions: Mapping[str, Dims | None]) -> None:
        self.where = where
        self.dimensions = dimensions
        self.used: set[str] = set()
        self.problem: ExpressionError | None = None  # the first mismatch of units: an error if units are checked

    def mismatch(self, message: str, node: ast.AST) -> None:
        if self.problem is None:
            self.problem = self.fail(message, node)

    def fail(self, message: str, node: ast.AST, symbol: str | None = None) -> ExpressionError:
        """``message`` with where ``node`` is: in place of ``{at}``, else after it."""
        at = self.where.at(node, symbol, quote=repr(self.where.segment(node)) not in message)
        return ExpressionError(message.replace("{at}", at) if "{at}" in message else f"{message}, {at}")

    def read(self, node: ast.AST) -> tuple[Node, Dims | None, Constant]:
        if isinstance(node, ast.Constant):
            return self._constant(node)
        if isinstance(node, ast.Name):
            return self._name(node)
        if isinstance(node, ast.BinOp):
            op = type(node.op)
            if op in _REFUSED_OPERATORS:
                symbol, message = _REFUSED_OPERATORS[op]
                raise self.fail(message, node, symbol)
            if op not in _OPERATORS:  # pragma: no cover - every operator of Python is listed
                raise self.fail(f"the operator {op.__name__} is not allowed", node)
            kind = _chain(node.op)
            if kind is not None:
                return self._chain(node, kind)
            return self._pow(node)
        if isinstance(node, ast.UnaryOp):
            if isinstance(node.op, ast.Not):
                raise self.fail("'not' is not part of an expression", node)
            if isinstance(node.op, ast.Invert):
                raise self.fail("'~' is not part of an expression", node)
            tree, d, value = self.read(node.operand)
            if isinstance(node.op, ast.UAdd):
                return tree, d, value
            return ("neg", tree), d, (-value if value is not None else None)
        if isinstance(node, ast.Call):
            return self._call(node)
        what = _REFUSED_NODES.get(type(node), type(node).__name__)
        raise self.fail(f"{what} is not part of an expression ({GRAMMAR})", node)

    def _constant(self, node: ast.Constant) -> tuple[Node, Dims | None, Constant]:
        value = node.value
        if isinstance(value, bool) or value is None or value is Ellipsis:
            raise self.fail(f"{value!r} is not a number", node)
        if isinstance(value, str):
            raise self.fail("text in quotes is not part of an expression", node)
        if isinstance(value, bytes):
            raise self.fail("bytes are not part of an expression", node)
        if isinstance(value, complex):
            raise self.fail("an imaginary number is not part of an expression (the energies are real)", node)
        if isinstance(value, int):
            if value.bit_length() > MAX_DIGITS * 3.33:
                raise self.fail(f"an integer of more than {MAX_DIGITS} digits", node)
            return ("num", value), PLAIN, Fraction(value)
        if not math.isfinite(value):
            raise self.fail("a number beyond the range of floating-point numbers", node)
        return ("num", float(value)), None, float(value)  # a decimal may be a quantity (9.81 m/s²)

    def _name(self, node: ast.Name) -> tuple[Node, Dims | None, Constant]:
        name = node.id
        if name in FUNCTIONS:
            raise self.fail(f"{name} is a function: write {name}(...)", node)
        if name in CONSTANTS:
            return ("const", name), PLAIN, CONSTANTS[name]
        if name not in self.dimensions:
            known = [n for n in self.dimensions if n not in CONSTANTS]
            close = difflib.get_close_matches(name, known, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            listed = ", ".join(clipped(n, 20) for n in known[:12]) + (", …" if len(known) > 12 else "")
            raise self.fail(
                f"unknown name {clipped(name)!r} {{at}}{hint} (the names are {listed} and pi; "
                "give any other in 'parameters')",
                node,
            )
        self.used.add(name)
        return ("name", name), self.dimensions[name], None

    def _chain(self, node: ast.BinOp, kind: str) -> tuple[Node, Dims | None, Constant]:
        """A chain of + and − (or * and /), read as one n-ary node, left to right."""
        operands: list[tuple[int, ast.AST]] = []
        at: ast.AST = node
        while isinstance(at, ast.BinOp) and _chain(at.op) == kind:
            operands.append((-1 if isinstance(at.op, (ast.Sub, ast.Div)) else 1, at.right))
            at = at.left
        operands.append((1, at))
        operands.reverse()
        terms: list[tuple[int, Node]] = []
        dimension: Dims | None = None
        known = True  # every operand's dimension known (a product's then is)
        value: Constant = Fraction(0) if kind == "add" else Fraction(1)
        first_dims: tuple[Dims, ast.AST] | None = None
        unlike = False
        for sign, operand in operands:
            tree, d, v = self.read(operand)
            terms.append((sign, tree))
            if kind == "add":
                if d is not None and v is None:  # (a number in a sum is in the SI unit of its other terms)
                    if first_dims is not None and d != first_dims[0]:
                        self.mismatch(
                            f"the term {{at}} is {described(d)}, but {self.where.segment(first_dims[1])!r} is "
                            f"{described(first_dims[0])}: a sum adds like to like",
                            operand,
                        )
                        unlike = True
                    if first_dims is None:
                        first_dims = (d, operand)
                    dimension = d
                value = self._bounded(_folded(value, v, _plus if sign > 0 else _minus), operand)
            else:
                if d is None:
                    known = False
                elif known:
                    dimension = dims_product(dimension or PLAIN, d if sign > 0 else dims_power(d, Fraction(-1)))
                if sign < 0 and v is not None and v == 0:
                    raise self.fail("division by zero", operand)
                value = _folded(value, v, _times if sign > 0 else _over)
                value = self._bounded(value, operand)
        if kind == "mul" and not known:
            dimension = None
        if kind == "add" and first_dims is None and value is not None:
            dimension = PLAIN  # numbers alone
        if unlike:
            dimension = None
        return (kind, tuple(terms)), dimension, value

    def _bounded(self, value: Constant, node: ast.AST) -> Constant:
        if isinstance(value, Fraction) and max(value.numerator.bit_length(), value.denominator.bit_length()) > MAX_BITS:
            raise self.fail(f"a number beyond 2^{MAX_BITS}", node)
        if isinstance(value, float) and not math.isfinite(value):
            raise self.fail("a number beyond the range of floating-point numbers", node)
        return value

    def _pow(self, node: ast.BinOp) -> tuple[Node, Dims | None, Constant]:
        base, base_dims, b = self.read(node.left)
        exponent, exponent_dims, e = self.read(node.right)
        if e is None:  # a power that varies: base and power plain numbers
            for d, part, what in ((base_dims, node.left, "the base"), (exponent_dims, node.right, "the exponent")):
                if d is not None and d != PLAIN:
                    self.mismatch(
                        f"{what} of a power whose exponent is not a constant must be a plain number, "
                        f"not {described(d)}",
                        part,
                    )
            return ("pow", base, exponent), PLAIN, None
        if b is None and abs(float(e)) > MAX_EXPONENT:
            raise self.fail(f"an exponent beyond ±{MAX_EXPONENT}", node.right)
        power = Fraction(e).limit_denominator(1_000_000) if isinstance(e, float) else e
        value: Constant = None
        if b is not None:
            value = self._power(b, e, node)
        dimension = dims_power(base_dims, power) if base_dims is not None else None
        return ("pow", base, exponent), dimension, value

    def _power(self, b: Fraction | float, e: Fraction | float, node: ast.BinOp) -> Constant:
        """b**e of two constants, refused beyond :data:`MAX_BITS` bits before it is formed."""
        if b == 0 and e < 0:
            raise self.fail("division by zero (0 to a negative power)", node)
        if isinstance(b, Fraction) and isinstance(e, Fraction) and e.denominator == 1:
            n = int(e)
            if b in (0, 1, -1):
                return b**n
            if max(b.numerator.bit_length(), b.denominator.bit_length()) * abs(n) > MAX_BITS:
                raise self.fail(f"a number beyond 2^{MAX_BITS}", node)
            return b**n
        try:
            base, power = float(b), float(e)
            if base != 0 and abs(math.log2(abs(base))) * abs(power) > MAX_BITS:
                raise OverflowError
            value = base**power
        except (OverflowError, ZeroDivisionError):
            raise self.fail("a number beyond the range of floating-point numbers", node) from None
        if isinstance(value, complex):
            return None  # a negative number to a fractional power: the solve says it is not real
        return self._bounded(value, node)

    def _call(self, node: ast.Call) -> tuple[Node, Dims | None, Constant]:
        func = node.func
        if not isinstance(func, ast.Name):
            raise self.fail(f"only the functions {', '.join(FUNCTIONS)} can be called", node)
        name = func.id
        if name not in FUNCTIONS:
            close = difflib.get_close_matches(name, FUNCTIONS, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise self.fail(
                f"{clipped(name)!r} {{at}} is not a function of an expression{hint} ({', '.join(FUNCTIONS)})", func
            )
        if node.keywords or len(node.args) != 1 or isinstance(node.args[0], ast.Starred):
            raise self.fail(f"{name} takes one argument", node)
        tree, d, _ = self.read(node.args[0])
        if name == "sqrt":
            return ("call", name, tree), (dims_power(d, Fraction(1, 2)) if d is not None else None), None
        if d is not None and d != PLAIN:
            self.mismatch(
                f"{name} takes a plain number (an angle is one): its argument {{at}} is {described(d)}", node.args[0]
            )
        return ("call", name, tree), PLAIN, None


def _plus(a: Any, b: Any) -> Any:
    return a + b


def _minus(a: Any, b: Any) -> Any:
    return a - b


def _times(a: Any, b: Any) -> Any:
    return a * b


def _over(a: Any, b: Any) -> Any:
    return a / b


def _folded(a: Constant, b: Constant, op: Callable[[Any, Any], Any]) -> Constant:
    """``op(a, b)`` of two constants (exact while both are), ``None`` when either is not one."""
    if a is None or b is None:
        return None
    try:
        if isinstance(a, Fraction) and isinstance(b, Fraction):
            return Fraction(op(a, b))
        return float(op(float(a), float(b)))
    except (ZeroDivisionError, OverflowError):
        return math.inf


# Symbols and numbers: from trees to SymPy, and back to floats ----------------------------


class _Timeout(BaseException):
    """SymPy ran past its time (a BaseException: no ``except Exception`` inside SymPy keeps it)."""


class TooLong(Exception):
    """The symbolic work took longer than :data:`SYMPY_SECONDS`."""


@contextmanager
def time_bound(seconds: float) -> Iterator[None]:
    """Raise :class:`TooLong` in the block once it has run ``seconds``.

    In the main thread, an interval timer's signal interrupts SymPy wherever it is (and
    again every 50 ms, should a bare ``except:`` in it swallow the first); elsewhere, or
    where a timer is already set, a trace function checks the clock at every Python call.
    """
    import signal
    import threading
    import time

    usable = (
        hasattr(signal, "setitimer")
        and threading.current_thread() is threading.main_thread()
        and signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    )
    if usable:
        armed = [True]

        def alarm(_number: int, _frame: Any) -> None:
            if armed[0]:
                raise _Timeout

        previous = signal.signal(signal.SIGALRM, alarm)
        signal.setitimer(signal.ITIMER_REAL, seconds, 0.05)
        try:
            yield
        except _Timeout:
            raise TooLong from None
        finally:
            while True:  # a signal in here finds the timer disarmed once this has run
                try:
                    armed[0] = False
                    signal.setitimer(signal.ITIMER_REAL, 0.0)
                    signal.signal(signal.SIGALRM, previous)
                    break
                except _Timeout:  # pragma: no cover - a signal between two bytecodes
                    continue
        return
    import sys

    end = time.monotonic() + seconds
    previous_trace = sys.gettrace()

    def trace(_frame: Any, event: str, _arg: Any) -> None:
        if event == "call" and time.monotonic() > end:
            raise _Timeout
        return None

    sys.settrace(trace)
    try:
        yield
    except _Timeout:
        raise TooLong from None
    finally:
        sys.settrace(previous_trace)


def size(expr: Any, limit: int) -> int:
    """The number of nodes of ``expr``'s tree, counted up to ``limit`` (then ``limit + 1``)."""
    count = 0
    stack = [expr]
    while stack:
        node = stack.pop()
        count += 1
        if count > limit:
            return count
        stack.extend(node.args)
    return count


def to_sympy(tree: Node, symbols: Mapping[str, Any], literals: dict[Any, float] | None = None) -> Any:
    """A parsed tree as a SymPy expression (names → ``symbols``).

    A decimal (9.81) becomes a symbol of that name, its value put in ``literals``: SymPy
    evaluates a function of a float at once, by mpmath, at any size (tanh(exp(1e308))
    overflows inside it), and never one of a symbol. A whole number is an integer.
    """
    import sympy

    kind = tree[0]
    if kind == "num":
        value = tree[1]
        if isinstance(value, int) or (value.is_integer() and abs(value) < 2.0**53):
            return sympy.Integer(int(value))
        exact = Fraction(value)
        if exact.denominator <= 1024 and abs(exact.numerator) < 2**53:  # 0.5, 0.25, 1.125: exact
            return sympy.Rational(exact.numerator, exact.denominator)
        symbol = sympy.Symbol(repr(value))
        if literals is not None:
            literals[symbol] = value
        return symbol
    if kind == "const":
        return sympy.pi
    if kind == "name":
        return symbols[tree[1]]
    if kind == "neg":
        return -to_sympy(tree[1], symbols, literals)
    if kind == "add":
        terms = (to_sympy(t, symbols, literals) for _, t in tree[1])
        return sympy.Add(*(t if s > 0 else -t for (s, _), t in zip(tree[1], terms, strict=True)))
    if kind == "mul":
        factors = (to_sympy(t, symbols, literals) for _, t in tree[1])
        return sympy.Mul(*(f if s > 0 else 1 / f for (s, _), f in zip(tree[1], factors, strict=True)))
    if kind == "pow":
        return sympy.Pow(to_sympy(tree[1], symbols, literals), to_sympy(tree[2], symbols, literals))
    return getattr(sympy, tree[1])(to_sympy(tree[2], symbols, literals))


class EvaluationError(ArithmeticError):
    """An expression with no real, finite value at a point; the message says why."""


_MATH = {
    "sin": math.sin,
    "cos": math.cos,
    "tan": math.tan,
    "asin": math.asin,
    "acos": math.acos,
    "atan": math.atan,
    "sinh": math.sinh,
    "cosh": math.cosh,
    "tanh": math.tanh,
    "exp": math.exp,
    "log": math.log,
}


class Program:
    """A SymPy expression compiled for floats: its nodes in postfix order, evaluated on a
    stack (no Python text is generated or run)."""

    def __init__(self, expr: Any, variables: tuple[Any, ...]) -> None:
        import sympy

        index = {v: i for i, v in enumerate(variables)}
        ops: list[tuple[int, Any]] = []
        stack: list[tuple[Any, bool]] = [(expr, False)]
        while stack:
            node, done = stack.pop()
            if done:
                if node.is_Add:
                    ops.append((_ADD, len(node.args)))
                elif node.is_Mul:
                    ops.append((_MUL, len(node.args)))
                elif node.is_Pow:
                    ops.append((_POW, None))
                else:
                    ops.append((_CALL, _MATH[type(node).__name__]))
                continue
            if node.is_Symbol:
                if node not in index:
                    raise EvaluationError(f"{node} has no value")
                ops.append((_VAR, index[node]))
            elif node.is_Number or node.is_NumberSymbol or node is sympy.I:
                ops.append((_CONST, _number(node)))
            elif node.is_Add or node.is_Mul or node.is_Pow or (node.is_Function and type(node).__name__ in _MATH):
                stack.append((node, True))
                stack.extend((a, False) for a in reversed(node.args))
            else:
                raise EvaluationError(f"{type(node).__name__} cannot be evaluated")
        self.ops = ops

    def __call__(self, *values: float) -> float:
        stack: list[float] = []
        push, pop = stack.append, stack.pop
        try:
            for code, arg in self.ops:
                if code == _CONST:
                    push(arg)
                elif code == _VAR:
                    push(values[arg])
                elif code == _ADD:
                    try:
                        total = math.fsum(stack[-arg:])
                    except ValueError:  # inf − inf
                        total = math.nan
                    del stack[-arg:]
                    push(total)
                elif code == _MUL:
                    product = 1.0
                    for x in stack[-arg:]:
                        product *= x
                    del stack[-arg:]
                    push(product)
                elif code == _POW:
                    e = pop()
                    b = pop()
                    push(_pow(b, e))
                else:
                    push(arg(pop()))
        except ValueError:
            raise EvaluationError(
                "outside the domain of a function (the square root or log of a negative number, …)"
            ) from None
        except OverflowError:
            raise EvaluationError("beyond the range of floating-point numbers") from None
        except ZeroDivisionError:
            raise EvaluationError("a division by zero") from None
        (result,) = stack
        if not math.isfinite(result):
            raise EvaluationError("beyond the range of floating-point numbers (or undefined)")
        return result


_CONST, _VAR, _ADD, _MUL, _POW, _CALL = range(6)


def _pow(b: float, e: float) -> float:
    if b == 0.0 and e < 0:
        raise ZeroDivisionError
    return math.pow(b, e)  # ValueError for a negative base to a fractional power


def _number(node: Any) -> float:
    import sympy

    if node is sympy.I or node.is_Number and not node.is_real:
        raise EvaluationError("not a real number (the square root or log of a negative number?)")
    if node.is_infinite or node is sympy.nan or node is sympy.zoo:
        raise EvaluationError("infinite or undefined (a division by zero?)")
    if node.is_Integer:
        try:
            return float(int(node))
        except OverflowError:
            raise EvaluationError("a number beyond the range of floating-point numbers") from None
    if node.is_Rational:
        try:
            return float(Fraction(int(node.p), int(node.q)))
        except OverflowError:
            raise EvaluationError("a number beyond the range of floating-point numbers") from None
    value = float(node)
    if not math.isfinite(value):
        raise EvaluationError("a number beyond the range of floating-point numbers")
    return value


# Printing -----------------------------------------------------------------------------

_GREEK = dict(
    zip(
        "alpha beta gamma delta epsilon zeta eta theta iota kappa mu nu xi rho sigma tau phi chi psi omega".split(),
        "αβγδεζηθικμνξρστφχψω",
        strict=True,
    )
)
_GREEK.update({name.capitalize(): letter.upper() for name, letter in _GREEK.items()})


def shown_name(name: str) -> str:
    """A name as an equation writes it: ``theta`` → ``θ``, ``kappa`` → ``κ``."""
    return _GREEK.get(name, name)


def _printer(rates: Mapping[Any, str]) -> Any:
    from sympy.printing.str import StrPrinter

    class Printer(StrPrinter):
        def _print_Symbol(self, expr: Any) -> str:
            return rates.get(expr) or shown_name(str(expr.name))

        def _print_Float(self, expr: Any) -> str:
            return repr(float(expr))

        def _print_Pi(self, expr: Any) -> str:
            return "π"

    return Printer({"order": "none"})


def _text(expr: Any, printer: Any) -> str:
    """``expr`` as the course writes it: ``m·g·l·sin(θ)``, ``x²``, ``√`` as sqrt."""
    text = printer.doprint(expr)
    text = re.sub(r"\*\*(\d+)(?![\d.])", lambda m: m.group(1).translate(_SUPERSCRIPTS), text)
    return text.replace("**", "^").replace("*", "·").replace("-", "−")


def _coefficient(expr: Any, printer: Any) -> str:
    """A coefficient as it stands before what it multiplies: bracketed unless it is a
    plain product (``m·g·l``; ``(3·m/2)``, ``(k1 + k2)``)."""
    text = _text(expr, printer)
    return f"({text})" if re.search(r"[ /+]|.−", text) else text


def linear_equation(terms: list[tuple[Any, str]], printer: Any) -> str:
    """``M·q̈ + C·q̇ + K·q = 0`` from the coefficients and what each multiplies (a
    coefficient that is 0 is left out, a negative one subtracted)."""
    parts: list[str] = []
    for coefficient, what in terms:
        if coefficient == 0:
            continue
        negative = bool(coefficient.could_extract_minus_sign())
        text = _coefficient(-coefficient if negative else coefficient, printer)
        product = what if text == "1" else f"{text}·{what}"
        if not parts:
            parts.append(f"−{product}" if negative else product)
        else:
            parts.append(f"{'−' if negative else '+'} {product}")
    return (" ".join(parts) or "0") + " = 0"


# The analysis -------------------------------------------------------------------------


class Linearised(NamedTuple):
    """What the energies give about the equilibrium: q₀, M, K, C (``None`` without a
    dissipation function), the equations, and notes."""

    equilibrium: float
    inertia: float
    stiffness: float
    damping: float | None
    equation: str | None
    nonlinear_equation: str | None
    notes: tuple[str, ...]


class AnalysisError(Exception):
    """An energy system that cannot be solved: ``field`` says which of its inputs."""

    def __init__(self, message: str, field: str) -> None:
        super().__init__(message)
        self.message = message
        self.field = field


def analyse(system: Any) -> Linearised:
    """The equilibrium and the linearised equation of an :class:`~springnet.model.EnergySystem`.

    Raises :class:`AnalysisError` (with the field to blame) when the energies have no
    equilibrium near ``equilibrium:``, are not defined there, take SymPy too long, or give
    no inertia.
    """
    stage = {"field": "kinetic"}  # what SymPy is working on, for a message if it takes too long
    try:
        with time_bound(SYMPY_SECONDS):
            found, parts = _analyse(system, stage)
    except (TooLong, _Timeout):
        field = stage["field"]
        raise AnalysisError(
            f"{_WHAT[field]} could not be differentiated within {SYMPY_SECONDS:g} s: write it more simply", field
        ) from None
    except RecursionError:
        field = stage["field"]
        raise AnalysisError(
            f"{_WHAT[field]} is nested too deeply to differentiate: write it more simply", field
        ) from None
    try:
        with time_bound(PRINT_SECONDS):
            equation, nonlinear = _equations(system, *parts)
    except (TooLong, _Timeout, RecursionError):
        return found._replace(notes=(*found.notes, "the equations of motion are too long to write out"))
    return found._replace(equation=equation, nonlinear_equation=nonlinear)


_WHAT = {
    "kinetic": "the kinetic energy",
    "potential": "the potential energy",
    "dissipation": "the dissipation function",
}


def _analyse(system: Any, stage: dict[str, str]) -> tuple[Linearised, tuple[Any, ...]]:
    """The numbers of :func:`analyse`, and what :func:`_equations` writes the equations from."""
    import sympy

    q_name = system.coordinate
    rate_name = q_name + "dot"
    names = {name for name, _ in system.parameters} | {q_name, rate_name}
    symbols = {name: sympy.Symbol(name) for name in names}
    q, v = symbols[q_name], symbols[rate_name]
    qdd = sympy.Symbol(q_name + "ddot")
    values = dict(system.parameters)
    literals: dict[Any, float] = {}

    def built(field: str, tree: Node) -> Any:
        stage["field"] = field
        expr = to_sympy(tree, symbols, literals)
        if expr.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
            raise AnalysisError("the expression is infinite or undefined (a division by zero?)", field)
        return expr

    T = built("kinetic", system.kinetic)
    V = built("potential", system.potential)
    D = built("dissipation", system.dissipation) if system.dissipation is not None else None
    variables = (q, v, *(symbols[n] for n in values), *literals)
    numbers = (*values.values(), *literals.values())

    def diff(expr: Any, by: Any, field: str) -> Any:
        stage["field"] = field
        out = sympy.diff(expr, by)
        if size(out, MAX_NODES) > MAX_NODES:
            raise AnalysisError(
                f"its derivative has more than {MAX_NODES:,} terms and factors: write the energy more simply", field
            )
        return out

    T_v = diff(T, v, "kinetic")
    T_vv = diff(T_v, v, "kinetic")
    T0 = T.subs(v, 0)
    if T0.has(sympy.zoo, sympy.nan, sympy.oo, -sympy.oo):
        raise AnalysisError(f"the kinetic energy is not defined at {rate_name} = 0", "kinetic")
    notes: list[str] = []
    if T0 != 0:
        notes.append(
            f"T has terms without {rate_name} (as in a turning frame): they act as a potential −T₀, "
            f"so the equilibrium and the stiffness are those of V − T₀"
        )
    V_q = diff(V, q, "potential")
    U_q = V_q - diff(T0, q, "kinetic") if T0 != 0 else V_q
    U_qq = diff(U_q, q, "potential")
    D_v = diff(D, v, "dissipation") if D is not None else None
    D_vv = diff(D_v, v, "dissipation") if D_v is not None else None

    def program(expr: Any, field: str) -> Program:
        try:
            return Program(expr, variables)
        except EvaluationError as exc:
            raise AnalysisError(f"the expression is {exc}", field) from None

    slope, curvature = program(U_q, "potential"), program(U_qq, "potential")
    q0 = _equilibrium(
        lambda x: slope(x, 0.0, *numbers), lambda x: curvature(x, 0.0, *numbers), system.equilibrium, q_name
    )

    def at(prog: Program, field: str, what: str) -> float:
        try:
            return prog(q0, 0.0, *numbers)
        except EvaluationError as exc:
            raise AnalysisError(f"{what} at the equilibrium {q_name} = {q0:.6g} is {exc}", field) from None

    K = at(curvature, "potential", f"∂²V/∂{q_name}²")
    M = at(program(T_vv, "kinetic"), "kinetic", f"∂²T/∂{rate_name}²")
    if M <= 0.0:
        why = "0: the kinetic energy must grow with" if M == 0.0 else f"{M:.6g} < 0: a kinetic energy never falls with"
        raise AnalysisError(
            f"∂²T/∂{rate_name}² at the equilibrium is {why} {rate_name}² (T = ½·M·{rate_name}²)", "kinetic"
        )
    C = None
    if D_vv is not None:
        C = at(program(D_vv, "dissipation"), "dissipation", f"∂²D/∂{rate_name}²")
        if C < 0.0:
            raise AnalysisError(
                f"∂²D/∂{rate_name}² at the equilibrium is {C:.6g} < 0: Rayleigh's dissipation function "
                f"½·c·{rate_name}² takes energy out, c ≥ 0",
                "dissipation",
            )
    if K == 0.0:
        raise AnalysisError(
            f"∂²V/∂{q_name}² is 0 at the equilibrium {q_name} = {q0:.6g}: no restoring stiffness to first "
            "order (a neutral equilibrium): the small motions about it are not an oscillation",
            "potential",
        )
    parts = ((q, v, qdd), q0, (M, C or 0.0, K), T, T_v, T_vv, V_q, U_qq, D_v, D_vv)
    return Linearised(q0, M, K, C, None, None, tuple(notes)), parts


def _equations(
    system: Any,
    variables: tuple[Any, Any, Any],
    q0: float,
    figures: tuple[float, float, float],
    T: Any,
    T_v: Any,
    T_vv: Any,
    V_q: Any,
    U_qq: Any,
    D_v: Any,
    D_vv: Any,
) -> tuple[str | None, str | None]:
    """The linearised equation, and Lagrange's own: ∂²T/∂q̇²·q̈ + ∂²T/∂q̇∂q·q̇² − ∂T/∂q +
    ∂V/∂q + ∂D/∂q̇ = 0 (its first two terms are d/dt ∂T/∂q̇). A coefficient of the linear one
    is in the parameters' names, or, where it varies with q and q₀ is not 0, its value there
    (``figures``: M, C, K). ``None`` for one too long to write out."""
    import sympy

    q, v, qdd = variables
    shown = shown_name(system.coordinate)
    if len(shown) == 1:
        rates = {v: shown + "\u0307", qdd: shown + "\u0308"}  # θ̇, θ̈
    else:
        rates = {v: f"{system.coordinate}dot", qdd: f"{system.coordinate}ddot"}
    printer = _printer(rates)
    point = sympy.Integer(0) if q0 == 0.0 else sympy.Symbol(f"{q0:.6g}")  # a symbol: not evaluated, as above
    zero = sympy.Integer(0)
    coefficients = [T_vv.subs(v, 0), D_vv.subs(v, 0) if D_vv is not None else zero, U_qq]
    coefficients = [
        (sympy.Symbol(f"{abs(value):.6g}") * (1 if value >= 0 else -1) if c.has(q) and q0 != 0.0 else c.subs(q, 0))
        for c, value in zip(coefficients, figures, strict=True)
    ]
    linear: str | None = None
    if sum(size(c, MAX_PRINTED_NODES) for c in coefficients) <= MAX_PRINTED_NODES:
        where = shown if q0 == 0.0 else f"({shown} − {_text(point, printer)})"
        linear = linear_equation(list(zip(coefficients, (rates[qdd], rates[v], where), strict=True)), printer)
    rest = sympy.diff(T_v, q) * v - sympy.diff(T, q) + V_q + (D_v if D_v is not None else zero)
    nonlinear: str | None = None
    if size(T_vv, MAX_PRINTED_NODES) + size(rest, MAX_PRINTED_NODES) <= MAX_PRINTED_NODES:
        lead = linear_equation([(T_vv, rates[qdd])], printer)[: -len(" = 0")]
        if rest == 0:
            nonlinear = f"{lead} = 0"
        else:
            tail = _text(rest, printer)
            nonlinear = f"{lead} − {tail[1:]} = 0" if tail.startswith("−") else f"{lead} + {tail} = 0"
    # ẋ and ẍ as single characters where Unicode has them (θ̇ has none: θ and a combining dot).
    return tuple(unicodedata.normalize("NFC", e) if e is not None else None for e in (linear, nonlinear))  # type: ignore[return-value]


def _equilibrium(
    slope: Callable[[float], float], curvature: Callable[[float], float], guess: float, name: str
) -> float:
    """A root of ∂U/∂q near ``guess``: Newton's method (each step halved until |∂U/∂q|
    falls), else the nearest change of sign found outward from it, refined by brentq."""

    def f(x: float) -> float | None:
        try:
            return slope(x)
        except EvaluationError:
            return None

    first = f(guess)
    if first is None:
        try:
            slope(guess)
        except EvaluationError as exc:
            raise AnalysisError(
                f"∂V/∂{name} at {name} = {guess:.6g}, where the search starts, is {exc}", "potential"
            ) from None
    assert first is not None
    if first == 0.0:
        return guess
    found = _newton(f, curvature, guess, first)
    if found is not None:
        return found
    found = _bracketed(f, guess, first)
    if found is not None:
        return found
    raise AnalysisError(
        f"no equilibrium (∂V/∂{name} = 0) found near {name} = {guess:.6g}: give 'equilibrium:' "
        "closer to one (∂V/∂q there is "
        f"{first:.6g})",
        "potential",
    )


def _newton(
    f: Callable[[float], float | None], curvature: Callable[[float], float], x: float, fx: float
) -> float | None:
    """Newton's method from ``x``, each step halved until |f| falls; ``None`` if it is lost.
    Converged when a step is below a few units in the last place of x, or 1e-15 of the
    first step (the problem's own scale of length: how far the root was)."""
    first: float | None = None
    for _ in range(100):
        try:
            d = curvature(x)
        except EvaluationError:
            return None
        if d == 0.0 or not math.isfinite(d):
            return None
        step = fx / d
        if first is None:
            first = abs(step)
        t = 1.0
        while True:
            trial = x - t * step
            ft = f(trial)
            if ft is not None and abs(ft) < abs(fx):
                break
            t *= 0.5
            if t < 1e-6:
                # No decrease: x is a root to the floats' resolution, or Newton is lost.
                return x if abs(step) <= 1e-9 * max(first, abs(x)) else None
        moved = abs(trial - x)
        x, fx = trial, ft
        if fx == 0.0 or moved <= 4.0 * 2.0**-52 * abs(x) or moved <= 1e-15 * first:
            return x
    return None


def _bracketed(f: Callable[[float], float | None], guess: float, first: float) -> float | None:
    """The nearest change of sign of ``f`` outward from ``guess`` (steps doubling from a
    millionth of it), refined by brentq; ``None`` if there is none within 10^12 of it."""
    from scipy.optimize import brentq

    def defined(x: float) -> float:
        value = f(x)
        if value is None:
            raise ValueError("not defined")
        return value

    h = max(abs(guess) * 1e-6, 1e-9)
    previous = {1.0: guess, -1.0: guess}
    while h <= 1e12 * max(1.0, abs(guess)):
        for side in (1.0, -1.0):
            x = guess + side * h
            fx = f(x)
            if fx is None:
                continue
            if fx == 0.0:
                return x
            if (fx > 0) != (first > 0):
                a, b = sorted((previous[side], x))
                try:
                    return float(brentq(defined, a, b, xtol=1e-300, rtol=4 * 2.0**-52, maxiter=400))
                except (ValueError, RuntimeError):
                    return None
            previous[side] = x
        h *= 2.0
    return None
