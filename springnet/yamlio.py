"""YAML text → plain Python data, safely, with line numbers on demand.

One parser of data, and one of places:

- **yaml-rs** (Rust) reads every document's data: about ten times faster than PyYAML's C
  loader on a 10^5-spring file. It reads scalars by the YAML 1.2 core schema (``yes``,
  ``on`` and ``no`` are text, ``1e3`` a number), refuses duplicate keys and bounds alias
  expansion, but has no line numbers and ignores tags.
- **PyYAML's composer** (its C parser, nodes with marks) never gives data: it runs only
  when a message needs a place, lazily — the line of a field the loader refuses, and for
  a document yaml-rs refuses, where and why (a duplicate key, an unclosed bracket, a tab).
  Its scalars are read by yaml-rs's rules (:func:`plain_scalar`) so that a path the loader
  names is found in its tree.

Before yaml-rs runs, a document is refused for a character YAML forbids, a merge key and
any explicit tag (no Python objects, ever), so a "billion laughs" or a ``!!python`` tag
fails at once, with its line.

Documents are split at their ``---`` lines before parsing, so each is parsed on its own:
one bad document leaves the others readable, and the documents stream one at a time.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from .errors import YAMLSyntaxError, bare, clipped
from .perf import no_gc

Path = tuple[str | int, ...]

#: Aliases may at most multiply a document's own size (in nodes) by this, plus a margin.
MAX_ALIAS_GROWTH = 10
ALIAS_MARGIN = 10_000
_ALIAS_BOMB = "alias expansion is too large: this file expands to too many values (an alias bomb?)"
#: Lists and mappings nest at most this deep; a spring network needs five levels.
MAX_DEPTH = 64

_STANDARD = "tag:yaml.org,2002:"
_IMPLICIT = frozenset(_STANDARD + t for t in ("str", "int", "float", "bool", "null", "timestamp", "value", "merge"))
_COLLECTIONS = frozenset(_STANDARD + t for t in ("seq", "map"))

_MARKER = re.compile(r"^(?:---|\.\.\.)(?=[ \t\r\n]|$)", re.M)
# What YAML allows in a stream (its printable set), less the characters YAML 1.1 reads as
# line breaks (NEL, LS, PS) and a byte order mark past the start: parsers disagree on them.
_FORBIDDEN = re.compile("[^\t\n\r\x20-\x7e\xa0-\u2027\u202a-\ud7ff\ue000-\ufefe\uff00-\ufffd\U00010000-\U0010ffff]")
# A '!' where a token can start can only be a tag (or sit in a comment or quoted text,
# which the tokenizer then reads correctly): after a blank, a bracket, a comma, or the
# colon of a flow mapping ({"mass":!!float 2}).
_MAYBE_TAG = re.compile(r"(?:^|[\s\[{,:])!", re.M)
# A line that is a comment and nothing else: a '!' in it is no tag.
_COMMENT_LINE = re.compile(r"[ \t]*#")
# The first line with content: not blank, a comment, a directive or a bare '---'.
_CONTENT = re.compile(r"^(?:---[ \t]+(?=[^\s#])|[ \t]*(?!---(?:\s|$))(?=[^\s#%]))", re.M)
_PREAMBLE = re.compile(r"(?:[ \t]*(?:#.*|%.*)?\r?\n)*[ \t]*(?:#.*|%.*)?\Z")

# yaml-rs allows '_' among the digits (after the sign and any 0x, 0o or 0b).
_INT = re.compile(r"[-+]?[0-9_]*[0-9][0-9_]*\Z")
_HEX = re.compile(r"[-+]?0[xX][0-9a-fA-F_]*[0-9a-fA-F][0-9a-fA-F_]*\Z")
_OCT = re.compile(r"[-+]?0[oO][0-7_]*[0-7][0-7_]*\Z")
_BIN = re.compile(r"[-+]?0[bB][01_]*[01][01_]*\Z")
_FLOAT = re.compile(r"[-+]?(?=[0-9_.]*[0-9])[0-9_]*(?:\.[0-9_]*)?(?:[eE][-+]?[0-9_]*[0-9][0-9_]*)?\Z")
# yaml-rs takes these in any case (.inF, .Nan), not only the three spellings of YAML 1.2.
_INF = re.compile(r"[-+]?\.(?i:inf)\Z")
_NAN = re.compile(r"\.(?i:nan)\Z")
_NULL = frozenset(("", "~", "null", "Null", "NULL"))
_TRUE = frozenset(("true", "True", "TRUE"))
_FALSE = frozenset(("false", "False", "FALSE"))
# Python will not turn digit strings much longer than this into an int.
_LONGEST_INT = 4000


def _based(digits: str, base: int) -> int | float:
    sign = -1 if digits[0] == "-" else 1
    body = digits.lstrip("+-")[2:]
    return sign * int(body, base) if len(body) < _LONGEST_INT else float("inf") * sign


def field_name(path: Path) -> str:
    """``("springs", 3, "k")`` → ``springs[3].k``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def plain_scalar(text: str) -> Any:
    """The value of an unquoted scalar, by the rules yaml-rs applies."""
    if text in _NULL:
        return None
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    if _INF.match(text):
        return float("-inf") if text[0] == "-" else float("inf")
    if _NAN.match(text):
        return float("nan")
    t = text.replace("_", "") if "_" in text else text
    if _INT.match(text):
        return int(t) if len(t) < _LONGEST_INT else float(t)
    if _FLOAT.match(text):
        return float(t)
    if _HEX.match(text):
        return _based(t, 16)
    if _OCT.match(text):
        return _based(t, 8)
    if _BIN.match(text):
        return _based(t, 2)
    return text


def _syntax_error(exc: Exception, file: str, offset: int, text: str = "") -> YAMLSyntaxError:
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    # An unclosed bracket is found where the parser gives up (the next '---', or the end):
    # its line is where it opened.
    opened = str(context or "") in ("while parsing a flow sequence", "while parsing a flow mapping")
    mark = (getattr(exc, "context_mark", None) if opened else None) or getattr(exc, "problem_mark", None)
    mark = mark or getattr(exc, "context_mark", None)
    message = f"not valid YAML: {problem}" + (f" ({context})" if context else "")
    line = mark.line + 1 + offset if mark is not None else None
    if opened:
        message = f"not valid YAML: a '{'[' if 'sequence' in str(context) else '{'}' opened here is not closed"
    if "cannot start any token" in str(problem) and mark is not None:
        lines = text.split("\n", mark.line + 1)
        here = lines[mark.line] if mark.line < len(lines) else ""
        if mark.column < len(here) and here[mark.column] == "\t":
            message = f"a tab (column {mark.column + 1}): YAML indents with spaces, never tabs"
    return YAMLSyntaxError(message, file=file, line=line)


# A merge key ('<<:'): YAML 1.1's, which yaml-rs would apply in silence.
_MERGE = re.compile(r"(?:^|[\s{,])<<[ \t]*:", re.M)


def _merge_key(text: str, file: str, offset: int) -> YAMLSyntaxError | None:
    match = _MERGE.search(text) if "<<" in text else None
    if match is None:
        return None
    line = offset + text.count("\n", 0, match.end()) + 1
    return YAMLSyntaxError("merge keys (<<) are not supported: write each key out", file=file, line=line)


def compose(text: str, file: str, offset: int = 0) -> Any:
    """The node tree of one document (PyYAML's composer; nodes carry their marks)."""
    import yaml

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)(text)
    try:
        with no_gc():
            return loader.get_single_node()
    except yaml.YAMLError as exc:
        raise _syntax_error(exc, file, offset, text) from None
    except (ValueError, UnicodeError) as exc:  # e.g. a NUL or other unprintable character
        raise YAMLSyntaxError(f"not valid YAML: {exc}", file=file, line=offset + 1) from None
    except RecursionError:
        raise YAMLSyntaxError("not valid YAML: lists and mappings nested too deeply", file=file) from None
    finally:
        loader.dispose()


class _Builder:
    """Plain data from composed nodes, with springnet's checks on the way."""

    def __init__(self, file: str, offset: int, budget: int) -> None:
        self.file = file
        self.offset = offset
        self.budget = budget

    def error(self, node: Any, message: str, field: str | None = None) -> YAMLSyntaxError:
        return YAMLSyntaxError(message, file=self.file, line=node.start_mark.line + 1 + self.offset, field=field)

    def build(self, node: Any, path: tuple[str | int, ...] = ()) -> Any:
        import yaml

        depth = len(path)
        self.budget -= 1
        if self.budget < 0:
            raise self.error(node, _ALIAS_BOMB)
        if depth > MAX_DEPTH:
            raise self.error(node, f"lists and mappings are nested more than {MAX_DEPTH} deep")
        tag = node.tag
        if isinstance(node, yaml.ScalarNode):
            if tag not in _IMPLICIT:
                raise self.error(node, f"unknown tag {tag.replace(_STANDARD, '!!')!r}: springnet reads plain YAML only")
            return plain_scalar(node.value) if not node.style else node.value  # style None or "": plain
        if tag not in _COLLECTIONS:
            raise self.error(node, f"unknown tag {tag.replace(_STANDARD, '!!')!r}: springnet reads plain YAML only")
        if isinstance(node, yaml.SequenceNode):
            return [self.build(item, (*path, i)) for i, item in enumerate(node.value)]
        out: dict[Any, Any] = {}
        first: dict[Any, int] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise self.error(key_node, "a key must be plain text, not a list or mapping")
            key = self.build(key_node, (*path, "?"))
            line = key_node.start_mark.line + 1 + self.offset
            if key in first:
                where = field_name((*path, key_node.value))
                raise self.error(key_node, f"duplicate key (first given at line {first[key]})", field=where)
            first[key] = line
            out[key] = self.build(value_node, (*path, key_node.value))
        return out


def _count(root: Any) -> int:
    """How many nodes a tree is written with: each alias counts once, not expanded."""
    import yaml

    seen: set[int] = set()
    stack = [root]
    written = 0
    while stack:
        n = stack.pop()
        written += 1
        if id(n) in seen:
            continue
        seen.add(id(n))
        if isinstance(n, yaml.SequenceNode):
            stack.extend(n.value)
        elif isinstance(n, yaml.MappingNode):
            for k, v in n.value:
                stack.append(k)
                stack.append(v)
    return written


def exact_load(text: str, file: str, offset: int = 0) -> tuple[Any, Any]:
    """(data, node tree) of one document by the exact path."""
    root = compose(text, file, offset)
    if root is None:
        return None, None
    builder = _Builder(file, offset, MAX_ALIAS_GROWTH * _count(root) + ALIAS_MARGIN)
    with no_gc():
        return builder.build(root), root


_ALLOWED_ASCII = bytes([9, 10, 13, *range(32, 127)])


def _wide(text: str) -> bool:
    """Whether ``text`` (decoded as UTF-8) looks like UTF-16 or UTF-32: a byte order mark
    of those, or a NUL beside most ASCII characters."""
    head = text[:64]
    if head.startswith(("\udcff\udcfe", "\udcfe\udcff")):
        return True
    nuls = head.count("\x00")
    return len(head) >= 8 and len(head) / 5 <= nuls <= len(head) * 4 / 5  # ASCII between the zeros


def _forbidden_character(text: str, file: str, offset: int) -> YAMLSyntaxError | None:
    # Most files are ASCII: deleting the allowed bytes and finding nothing left is five
    # times quicker than the regex.
    if text.isascii() and not text.encode("ascii").translate(None, _ALLOWED_ASCII):
        return None
    match = _FORBIDDEN.search(text)
    if match is None:
        return None
    line_start = text.rfind("\n", 0, match.start()) + 1
    code = ord(match.group())
    # A byte that is not UTF-8, kept by a stream decoded with errors="surrogateescape".
    problem = (
        f"not UTF-8 text: byte 0x{code - 0xDC00:02X}"
        if 0xDC80 <= code <= 0xDCFF
        else f"not valid YAML: character U+{code:04X} is not allowed"
    )

    wide = " — the file looks like UTF-16 or UTF-32 text: save it as UTF-8" if _wide(text) else ""
    return YAMLSyntaxError(
        f"{problem} (column {match.start() - line_start + 1}){wide}",
        file=file,
        line=offset + text.count("\n", 0, match.start()) + 1,
    )


def _tag_possible(text: str) -> bool:
    """Whether ``text`` may hold a tag: a '!' where a token can start, on a line that is
    not a comment alone (so a '!' in a comment costs no tokenizing of the document)."""
    for match in _MAYBE_TAG.finditer(text):
        start = text.rfind("\n", 0, match.start()) + 1
        if not _COMMENT_LINE.match(text, start):
            return True
    return False


def _first_tag(text: str, file: str, offset: int) -> tuple[YAMLSyntaxError | None, bool]:
    """(an error for the first explicit tag (``!!str``, ``!foo``, ``!!python/…``) or
    ``None``, whether the tokenizer read the whole document)."""
    import yaml

    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)(text)
    try:
        while loader.check_token():
            token = loader.get_token()
            if isinstance(token, yaml.TagToken):
                handle, suffix = token.value
                tag = f"{handle or ''}{suffix}" if handle else f"!<{suffix}>"
                return (
                    YAMLSyntaxError(
                        f"tag {tag!r} refused: springnet reads plain YAML, without tags",
                        file=file,
                        line=token.start_mark.line + 1 + offset,
                    ),
                    True,
                )
    except yaml.YAMLError:
        return None, False  # not well-formed: the exact parse that follows says where
    finally:
        loader.dispose()
    return None, True


#: Events yaml-rs may replay for aliases in one document.
MAX_REPLAYED = 1_000_000

_LOADS: list[Callable[[str], Any]] = []


def data_loader() -> Callable[[str], Any]:
    """yaml-rs's ``loads`` with springnet's settings: the one parser of data."""
    if not _LOADS:
        import yaml_rs

        limits = yaml_rs.AliasLimits(max_total_replayed_events=MAX_REPLAYED)

        def load(text: str) -> Any:
            return yaml_rs.loads(text, parse_datetime=False, alias_limits=limits)

        _LOADS.append(load)
    return _LOADS[0]


# Where yaml-rs says it stopped: "YAML parse error at line 3, column 2".
_RS_PLACE = re.compile(r"at line (\d+), column (\d+)")


def _refusal(exc: Exception, document: str, file: str, offset: int, start: int) -> YAMLSyntaxError:
    """A message for what yaml-rs refuses and PyYAML would read: yaml-rs's own reason
    (its last line: the first ones quote the text) and place."""
    text = str(exc)
    if "alias replay limit" in text:
        return YAMLSyntaxError(_ALIAS_BOMB, file=file, line=start)
    place = _RS_PLACE.search(text)
    reason = text.strip().rsplit("\n", 1)[-1].strip()
    if place is not None:
        line, column = int(place[1]), int(place[2])
        here = document.split("\n", line)[line - 1] if line <= document.count("\n") + 1 else ""
        tab = here.rfind(":\t", 0, column) + 2  # yaml-rs points past the tab
        if "must be followed by" in reason and tab > 1:
            reason = f"a tab after ':' (column {tab}): separate a key from its value with a space"
        else:
            reason = f"{reason} (column {column})"
    return YAMLSyntaxError(
        f"not valid YAML: {clipped(reason, 120)}", file=file, line=offset + int(place[1]) if place else start
    )


#: Documents shorter than this cannot hold a block of compact springs long enough for
#: :mod:`springnet.compact` (its MIN_SPRINGS lines of at least 10 characters: ``- [a,b,1]``).
_COLUMNS_MIN_CHARS = 1_000_000


class Document:
    """One YAML document: its data, where it is, and the lines of paths in it on demand.

    ``data`` is the document as plain data (``None`` when empty); ``error`` is set instead
    when the document cannot be read.
    """

    __slots__ = ("_nodes", "data", "error", "file", "hidden", "odd_ints", "offset", "text")

    def __init__(self, text: str, file: str, offset: int) -> None:
        self.text = text
        self.file = file
        self.offset = offset  # lines in the file before this document
        self.data: Any = None
        self.error: YAMLSyntaxError | None = None
        self.odd_ints: bool | None = None  # the loader's note: integers whose text str() would not give
        self.hidden: bool | None = None  # the loader's note: a backslash or control that a name could hold
        self._nodes: Any = None

    def _load(self, columns: bool = False) -> None:
        """Read the document: ``data``, or ``error`` saying where and why it cannot be read.

        With ``columns``, a large block of compact springs comes as
        :class:`springnet.compact.SpringColumns` (for the loader alone: what reads data to
        change it, a sweep's or a study's, reads it without)."""
        text = self.text
        self.error = _forbidden_character(text, self.file, self.offset) or _merge_key(text, self.file, self.offset)
        # str's own search first: it is ten times quicker than the regex over a big file.
        if self.error is None and "!" in text and _tag_possible(text):
            self.error, readable = _first_tag(text, self.file, self.offset)
            if self.error is None and not readable:
                # The tokenizer stopped before the end: a tag may sit past where it stopped,
                # and yaml-rs ignores tags. What stopped it is the error.
                self.error = self._located()
        if self.error is not None:
            return
        if columns and len(text) >= _COLUMNS_MIN_CHARS and (text.startswith("springs:") or "\nsprings:" in text):
            from . import compact

            with no_gc():
                self.data = compact.read(text, data_loader())
            if self.data is not None:
                return
        try:
            with no_gc():
                self.data = data_loader()(text)
        except Exception as exc:  # noqa: BLE001 - any refusal becomes a located message
            self.error = self._located() or _refusal(exc, text, self.file, self.offset, self.start)

    def _located(self) -> YAMLSyntaxError | None:
        """PyYAML's composer's error for the document, with its line, or ``None`` if it
        reads it (its data is never used: only yaml-rs's is)."""
        try:
            _, self._nodes = exact_load(self.text, self.file, self.offset)
        except YAMLSyntaxError as exc:
            return bare(exc)
        return None

    @property
    def start(self) -> int:
        """The 1-based line where the document's content starts."""
        match = _CONTENT.search(self.text)
        return self.offset + 1 + (self.text.count("\n", 0, match.start()) if match else 0)

    def node(self, path: Path, *, key: bool = False) -> Any:
        """The node at ``path``, or the nearest enclosing one that exists."""
        import yaml

        if self._nodes is None:
            try:
                self._nodes = compose(self.text, self.file, self.offset)
            except YAMLSyntaxError:
                return None
        node = self._nodes
        for i, part in enumerate(path):
            last = i == len(path) - 1
            if isinstance(node, yaml.SequenceNode) and isinstance(part, int) and part < len(node.value):
                node = node.value[part]
            elif isinstance(node, yaml.MappingNode):
                for k, v in node.value:
                    if k.value == part or (not isinstance(part, str) and plain_scalar(k.value) == part):
                        node = k if (key and last) else v
                        break
                else:
                    return node
            else:
                return node
        return node

    def line(self, path: Path, *, key: bool = False) -> int | None:
        """The 1-based line in the file of ``path`` (of its key, if ``key``)."""
        if not path:
            return self.start
        node = self.node(path, key=key)
        return node.start_mark.line + 1 + self.offset if node is not None else None

    def scalar_text(self, path: Path, *, key: bool = False) -> str | None:
        """The text of the scalar at ``path`` (of its key, if ``key``) exactly as written."""
        import yaml

        node = self.node(path, key=key)
        return node.value if isinstance(node, yaml.ScalarNode) else None


#: The largest document springnet reads (characters): an input that runs on past it with no
#: document end (``/dev/zero``, an endless line) is stopped there, in bounded memory.
MAX_DOCUMENT = 1 << 30


class StreamError(Exception):
    """The stream cannot be read on: a NUL (not text), or a document past MAX_DOCUMENT."""

    def __init__(self, message: str, line: int) -> None:
        super().__init__(message)
        self.line = line


def _normal_breaks(pieces: Iterable[str]) -> Iterator[str]:
    """``pieces`` with YAML 1.2's line breaks made "\n": a lone CR (an old Mac's line end)
    is one, CR LF stays as it is; and a byte order mark that starts a later document (two
    files joined) is dropped, as YAML 1.2 allows one there."""
    held = ""  # a CR that ends a piece: a line end, or the first half of CR LF
    line_start = False  # the last piece ended a line
    for piece in pieces:
        if held:
            piece, held = held + piece, ""
        if piece.endswith("\r"):
            piece, held = piece[:-1], "\r"
        if "\r" in piece:
            piece = _LONE_CR.sub("\n", piece)
        if "\ufeff" in piece:
            piece = piece.replace("\n\ufeff", "\n")
            if line_start and piece.startswith("\ufeff"):
                piece = piece[1:]
        if piece:
            line_start = piece.endswith("\n")
            yield piece
    if held:
        yield "\n"


_LONE_CR = re.compile(r"\r(?!\n)")


def _guarded(pieces: Iterable[str]) -> Iterator[str]:
    """``pieces``, stopped with a :class:`StreamError` as soon as one holds a NUL (a
    binary file, ``/dev/zero``) or a line runs past MAX_DOCUMENT."""
    line, since_break = 1, 0
    for piece in pieces:
        nul = piece.find("\x00")
        if nul >= 0:  # what came before its line is read; the rest cannot be
            before = piece.rfind("\n", 0, nul) + 1
            if before:
                yield piece[:before]
            column = nul - before + 1 + (0 if before else since_break)
            wide = " — the file looks like UTF-16 or UTF-32 text: save it as UTF-8" if _wide(piece) else ""
            raise StreamError(
                f"not valid YAML: character U+0000 is not allowed (column {column}){wide}; the rest is not read",
                line + piece.count("\n", 0, nul),
            )
        breaks = piece.count("\n")
        since_break = len(piece) - piece.rfind("\n") - 1 if breaks else since_break + len(piece)
        if since_break > MAX_DOCUMENT:
            raise StreamError(f"a line of more than {MAX_DOCUMENT:,} characters: stopped reading", line + breaks)
        line += breaks
        yield piece


def split_stream(pieces: Iterable[str]) -> Iterator[tuple[str, int]]:
    """(text, lines before it) of each document of a text read in pieces as it comes, split
    at ``---`` and ``...`` lines.

    A ``---`` at the start of a line always starts a document and a ``...`` ends one: YAML
    forbids either inside a quoted scalar, and block scalars are indented. Comments and
    directives before a ``---`` belong to the document it starts.

    The pieces may be lines or blocks of any size. Each document is yielded as soon as the
    marker after it (or the end) is read, so a pipe's systems are solved while the writer
    is still writing, and only one document is held at a time. Markers are found by the
    same regex, over each run of whole lines: no Python loop over the lines.
    """
    pending: list[str] = []  # the document being read
    held = 0  # its length so far
    line = 0
    yielded = False
    carry: list[str] = []  # the pieces of a line not yet ended: joined once, when it ends
    for piece in itertools.chain(pieces, (None,)):
        if piece is None:  # the end: the last line, ended or not
            data, carry = "".join(carry), []
        else:
            cut = piece.rfind("\n") + 1
            if not cut:
                carry.append(piece)
                continue
            data = "".join((*carry, piece[:cut])) if carry else piece[:cut]
            carry = [piece[cut:]] if cut < len(piece) else []
        if not data:
            continue
        if "---" not in data and "..." not in data:  # str's search: ten times the regex's speed
            pending.append(data)
            held += len(data)
            if held > MAX_DOCUMENT:
                raise StreamError(f"a document of more than {MAX_DOCUMENT:,} characters: stopped reading", line + 1)
            continue
        start = 0
        for match in _MARKER.finditer(data):
            if match.group() == "---":
                stop = match.start()
                chunk = "".join(pending) + data[start:stop]
                if _PREAMBLE.match(chunk):
                    continue  # only comments, directives or blank lines: they lead into this document
            else:  # '...': this line ends the document
                stop = data.find("\n", match.end())
                stop = len(data) if stop < 0 else stop + 1
                chunk = "".join(pending) + data[start:stop]
            pending, held = [], 0
            yield chunk, line
            yielded = True
            line += chunk.count("\n")
            start = stop
        pending.append(data[start:] if start else data)
        held += len(pending[-1])
    chunk = "".join(pending)
    pending = []  # not held while the last document is solved
    if chunk or not yielded:
        yield chunk, line


def _lines_of(pieces: Iterable[str]) -> Iterator[str]:
    """The lines of a text read in pieces, without their "\n"; each long line joined once."""
    carry: list[str] = []
    for piece in pieces:
        if "\n" not in piece:
            carry.append(piece)
            continue
        lines = piece.split("\n")
        if carry:
            lines[0] = "".join((*carry, lines[0]))
        carry = [lines.pop()]
        yield from lines
    yield "".join(carry)


def _stream_lines(pieces: Iterable[str]) -> Iterator[tuple[str, int]]:
    """(line, lines before it) of each non-blank line of a text read in pieces: the
    documents of NDJSON. Lines end at "\n" alone (a "\r" before it is dropped), as JSON
    has it; not at every character ``str.splitlines`` takes (U+2028 may sit in a string)."""
    for number, text in enumerate(_lines_of(pieces)):
        if text.strip():
            yield text.rstrip("\r"), number


def _looks_ndjson(lines: Iterable[str]) -> bool:
    """Whether the first two lines with content (not blank, not a comment) are JSON
    objects a line each: the one rule for a text and a stream."""
    content = []
    for text in lines:
        text = text.strip()
        if text and text[0] != "#":
            content.append(text)
            if len(content) == 2:
                break
    return len(content) == 2 and content[0][0] == "{" and content[0][-1] == "}" and content[1][0] == "{"


def _ndjson_stream(pieces: Iterator[str], file: str) -> tuple[bool, Iterator[str]]:
    """Whether a stream is NDJSON (:func:`is_ndjson`); the stream, as if unread."""
    if file.endswith((".ndjson", ".jsonl")):
        return True, pieces
    seen: list[str] = []

    def watched() -> Iterator[str]:
        for piece in pieces:
            seen.append(piece)
            yield piece

    ndjson = _looks_ndjson(_lines_of(watched()))  # reads only as far as it needs
    return ndjson, itertools.chain(seen, pieces)


def _without_bom(pieces: Iterator[str]) -> Iterator[str]:
    for first in pieces:
        if first:
            yield first[1:] if first.startswith("\ufeff") else first
            break
    yield from pieces


def documents(text: str | Iterable[str], file: str) -> Iterator[tuple[str, int]]:
    """(text, lines before it) of each document of ``text`` (a whole text, or a stream of
    pieces): NDJSON lines, or YAML documents split at ``---``/``...``; a byte order mark at
    the start dropped (yaml-rs would keep it in the first key). Raises :class:`StreamError`
    where the stream cannot be read on (a NUL, a document past MAX_DOCUMENT)."""
    pieces = iter((text,) if isinstance(text, str) else text)
    ndjson, guarded = _ndjson_stream(_guarded(_normal_breaks(_without_bom(pieces))), file)
    yield from _stream_lines(guarded) if ndjson else split_stream(guarded)


def iter_documents(text: str | Iterable[str], file: str) -> Iterator[Document]:
    """Each document of ``text``, read, one at a time.

    ``text`` is the whole text, or the text in pieces as it is read (an open text file
    gives its lines; any blocks will do): then each document is read as soon as it ends,
    and only one is held at a time.
    JSON is YAML, and is read as such (duplicate keys are errors there too); NDJSON is
    read a line at a time, each line a document.
    """
    # A whole text is a stream of one piece: one splitter, one line splitter, for every path.
    chunks = documents(text, file)
    try:
        for chunk, offset in chunks:
            doc = Document(chunk, file, offset)
            del chunk
            doc._load(columns=True)
            yield doc
            del doc  # not held while the next document is read
    except StreamError as exc:  # the rest cannot be read: this is the last document
        stopped = Document("", file, 0)
        stopped.error = YAMLSyntaxError(str(exc), file=file, line=exc.line)
        yield stopped
