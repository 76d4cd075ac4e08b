"""A large list of springs in the compact form, read straight into columns.

A 10^6-spring network is mostly one block of lines ``  - [a, b, k]`` under ``springs:``.
yaml-rs reads it in about 2 s, making 10^6 lists of three values that the loader then
turns into arrays (:class:`springnet.model.SpringTable`); this reads the block's text
straight into those arrays, in about a third of the time, and yaml-rs reads the rest.

It is a second reader of one form only, so it is narrow and checks itself:

- the key ``springs:`` alone on a line at the left margin (a comment after a space
  allowed), then consecutive lines each
  ``- [a, b, k]`` at one indentation, with ``a`` and ``b`` names yaml-rs reads as text
  (a letter, then letters, digits, ``_``, ``.``, ``-``; not ``null``, ``true`` or
  ``false`` in any of YAML's spellings) and ``k`` a decimal number, as NumPy reads it (a
  negative one the loader refuses, by the plain reading); after the
  block, only blank or comment lines before the end or a line at the left margin (the
  next key);
- the document read by yaml-rs with the block cut to its first and last lines, and a
  line ``- [MARK, MARK, 1]`` between them (:data:`_MARK`, a name found nowhere else in
  the cut document), must be a mapping whose ``springs`` is those three springs, as the
  columns have them: so the block is the value of the top-level key, whatever is around
  it (a flow collection or a quoted text that the key's line would be inside makes it
  something else; the first and last springs alone could be written again, under a key
  ``springs`` after that text, and the mark cannot).

Anything else, and any block of fewer than :data:`MIN_SPRINGS` lines, is not taken: the
document is read the plain way, as if this module did not exist. The loader takes the
columns as a table when every spring is valid, and otherwise reads the springs from
:meth:`SpringColumns.tolist` (exactly yaml-rs's data), so every message is the plain
path's. tests/test_compact.py checks both against yaml-rs over generated blocks.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

#: Blocks shorter than this are read the plain way (the loader's table threshold).
MIN_SPRINGS = 100_000

_KEY = re.compile(r"^springs:(?: +(?:#[^\n]*)?)?\n", re.M)
_FIRST = re.compile(r"( *)- ")
_ENDS: dict[str, re.Pattern[str]] = {}
_AFTER = re.compile(r"(?:[ \t]*(?:#[^\n]*)?\n)*")
#: What yaml-rs reads as null, true or false, not as text.
_WORDS = frozenset(("null", "Null", "NULL", "true", "True", "TRUE", "false", "False", "FALSE"))
#: The longest name or number (bytes) the columns take; a longer one, the plain reading.
_WIDEST = 64
#: The name of the spring put between the block's first and last lines in the cut document:
#: found in yaml-rs's ``springs`` only if that is the block (a document holding it is read
#: the plain way).
_MARK = "springnet.compact.mark"

_LETTERS = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
_DIGITS = b"0123456789"
#: The bytes of a name (after its first, a letter) and of a number; a name's or a
#: number's bytes are "word" bytes, which a space must not part.
_NAME_BYTES = _LETTERS + _DIGITS + b"_.-"
_NUMBER_BYTES = _DIGITS + b".eE+-"
_WORD_BYTES = _NAME_BYTES + b"+"


#: Each word byte as "w", a space as itself, each other byte as "|" (bytes.translate's table).
_SHAPES = bytes(ord("w") if i in _WORD_BYTES else 32 if i == 32 else ord("|") for i in range(256))


def _table(allowed: bytes) -> Any:
    import numpy as np

    table = np.zeros(256, dtype=bool)
    table[np.frombuffer(allowed, dtype=np.uint8)] = True
    table[0] = True  # the padding of a fixed-width field
    return table


class SpringColumns:
    """A block of compact springs as columns: ``nodes`` (each end's name once, in order of
    first appearance, a spring's a before its b), ``ends`` (indices into ``nodes``: a, b,
    a, b, …) and ``k`` (float64), as :class:`springnet.model.SpringTable` holds them; and
    each k as written (fixed-width bytes), for :meth:`tolist`."""

    __slots__ = ("ends", "k", "k_text", "nodes")

    def __init__(self, nodes: list[str], ends: Any, k: Any, k_text: Any) -> None:
        self.nodes = nodes
        self.ends = ends
        self.k = k
        self.k_text = k_text

    def __len__(self) -> int:
        return len(self.k)

    def tolist(self) -> list[list[Any]]:
        """The springs as yaml-rs reads them: ``[a, b, k]`` lists, k an int or a float."""
        from .yamlio import plain_scalar

        nodes, ends = self.nodes, self.ends.tolist()
        return [
            [nodes[a], nodes[b], plain_scalar(k.decode())]
            for a, b, k in zip(ends[0::2], ends[1::2], self.k_text.tolist(), strict=True)
        ]


def _columns(block: str) -> SpringColumns | None:
    """The springs of ``block`` (lines each ``- [a, b, k]`` at one indentation, the first
    two characters past it ``- ``) as columns, or ``None`` unless every line is a spring
    of the form the module says, checked over the bytes with NumPy."""
    import numpy as np

    from .engine import first_seen_bytes
    from .perf import windows

    try:
        text = block.encode("ascii")
    except UnicodeEncodeError:
        return None
    if not text.endswith(b"\n"):
        text += b"\n"
    raw = text.translate(None, b" ")  # each line now "-[a,b,k]"
    if raw.translate(None, _WORD_BYTES + b"[],\n"):
        return None  # a byte no spring of the form holds
    tight = np.frombuffer(raw, dtype=np.uint8)
    # A space between two word bytes (in a name, "a b", which YAML reads as one name) would
    # join them: with each word byte written "w", each other byte but a space "|" and each
    # run of spaces one space, "w w" must not be found.
    shape = text.translate(_SHAPES)
    while b"   " in shape:
        shape = shape.replace(b"   ", b" ")
    if b"w w" in shape or b"w  w" in shape:
        return None
    del shape, text
    stops = np.flatnonzero(tight == 10)
    n = len(stops)
    starts = np.empty(n, dtype=np.int64)
    starts[0], starts[1:] = 0, stops[:-1] + 1
    commas = np.flatnonzero(tight == 44)
    if len(commas) != 2 * n or n == 0:
        return None
    first, second = commas[0::2], commas[1::2]
    close = stops - 1
    # Pair i of the commas in line i, the three fields not empty: two commas a line.
    if not (
        np.all(tight[starts] == 45)  # -
        and np.all(tight[starts + 1] == 91)  # [
        and np.all(tight[close] == 93)  # ]
        and np.all(first > starts + 2)
        and np.all(second > first + 1)
        and np.all(close > second + 1)
    ):
        return None
    # Fields as wide as the widest: one long name would make every row that wide.
    if max(int(np.max(first - starts)), int(np.max(second - first)), int(np.max(close - second))) > _WIDEST:
        return None
    a, b, k = windows(raw, starts + 2, first), windows(raw, first + 1, second), windows(raw, second + 1, close)
    del raw, tight, starts, stops, commas, first, second, close
    name, letter, number = _table(_NAME_BYTES), _table(_LETTERS), _table(_NUMBER_BYTES)
    for names in (a, b):
        codes = names.view(np.uint8).reshape(n, -1)
        if not (np.all(name[codes]) and np.all(letter[codes[:, 0]]) and np.all(codes[:, 0])):
            return None
    if not np.all(number[k.view(np.uint8)]):
        return None
    try:
        # (A long number past the floats, 1234567890123456789012345.e310, is inf with a
        # RuntimeWarning of NumPy's, which the plain reading never gives.)
        with np.errstate(over="ignore"):
            ks = k.astype(np.float64)  # refuses what is not a number (1e, 1.2.3, +-1)
    except ValueError:
        return None
    width = max(a.dtype.itemsize, b.dtype.itemsize)
    ends = np.empty(2 * n, dtype=f"S{width}")
    ends[0::2], ends[1::2] = a, b
    del a, b
    nodes, index = first_seen_bytes(ends)
    if not _WORDS.isdisjoint(nodes):
        return None
    return SpringColumns(nodes, index, ks, k)


def _end(indent: str) -> re.Pattern[str]:
    """The first line break not followed by a spring's ``- `` at ``indent``."""
    pattern = _ENDS.get(indent)
    if pattern is None:
        pattern = _ENDS[indent] = re.compile(rf"\n(?!{indent}- )")
    return pattern


def split(text: str) -> tuple[str, SpringColumns] | None:
    """(the document with its block of compact springs cut to the block's first and last
    lines, the mark's line between them, the block as columns), or ``None`` when the
    document does not have such a block, as the module says."""
    key = _KEY.search(text)
    if key is None:
        return None
    start = key.end()
    first = _FIRST.match(text, start)
    if first is None:
        return None
    stop = _end(first.group(1)).search(text, start)
    end = len(text) if stop is None else stop.end()
    if text.count("\n", start, end) + (stop is None) < MIN_SPRINGS:
        return None
    after = _AFTER.match(text, end).end()  # type: ignore[union-attr] # (it matches the empty text)
    if after < len(text) and text[after] in " \t-":
        return None  # the list goes on after a blank line or a comment, or is not over
    columns = _columns(text[start:end])
    if columns is None:
        return None
    second = text.index("\n", start) + 1  # the block's second line starts here, …
    ended = text.endswith("\n", start, end)
    last = text.rindex("\n", start, end - 1 if ended else end) + 1  # … and its last here
    if text.find(_MARK, 0, second) >= 0 or text.find(_MARK, last) >= 0:
        return None  # the mark must be found in the cut document only where it is put
    mark = f"{first.group(1)}- [{_MARK}, {_MARK}, 1]\n"
    return text[:second] + mark + text[last:end] + ("" if ended else "\n") + text[end:], columns


def read(text: str, load: Callable[[str], Any]) -> Any:
    """The document's data with its block of compact springs as :class:`SpringColumns`
    (under ``springs``), the rest read by ``load``; ``None`` when the block is not there
    or the document does not read as the module says (the caller then reads it all)."""
    cut = split(text)
    if cut is None:
        return None
    short, columns = cut
    del cut
    try:
        data = load(short)
    except Exception:  # noqa: BLE001 - the plain reading says what is wrong, and where
        return None
    if not (isinstance(data, dict) and _same(data.get("springs"), _ends_of(columns))):
        return None
    data["springs"] = columns
    return data


def _ends_of(columns: SpringColumns) -> list[list[Any]]:
    """The first and the last spring of ``columns`` as yaml-rs reads them (with k's type),
    the mark's between them."""
    from .yamlio import plain_scalar

    nodes, ends, k = columns.nodes, columns.ends, columns.k_text
    first, last = ([nodes[ends[2 * i]], nodes[ends[2 * i + 1]], plain_scalar(k[i].decode())] for i in (0, len(k) - 1))
    return [first, [_MARK, _MARK, 1], last]


def _same(got: Any, want: list[list[Any]]) -> bool:
    """Whether yaml-rs's springs are ``want``, value for value and type for type."""
    return (
        type(got) is list
        and len(got) == len(want)
        and all(type(g) is list and len(g) == 3 for g in got)
        and all(
            type(x) is type(y) and x == y for g, w in zip(got, want, strict=True) for x, y in zip(g, w, strict=True)
        )
    )
