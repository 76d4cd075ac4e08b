"""YAML text → plain Python data, safely, with line numbers available on demand.

springnet reads YAML with the YAML 1.2 core schema whatever the parser: ``yes``, ``on`` and
``no`` are text, ``1e3`` is a number. It refuses tags (no Python objects, ever), duplicate
keys, and alias expansion beyond a fixed budget (a "billion laughs" file fails fast).

:func:`parse` returns a :class:`Located`: the documents as plain data, and a way to find
the line of any path in them. Finding lines costs a second, slower pass over the text
with PyYAML's composer, made only when an error needs a line.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from typing import Any

from .errors import YAMLSyntaxError

Path = tuple[str | int, ...]

#: At most this many values may be built from a file, aliases expanded: a bound on the
#: time and memory an alias bomb can take, far above any real network (10 per spring).
MAX_VALUES = 50_000_000
#: Aliases may at most multiply a file's own size by this.
MAX_ALIAS_GROWTH = 10
#: Lists and mappings nest at most this deep; a spring network needs five levels.
MAX_DEPTH = 64

_STANDARD = "tag:yaml.org,2002:"
_PLAIN_TAGS = frozenset(_STANDARD + t for t in ("str", "int", "float", "bool", "null", "timestamp", "value"))
_INT = re.compile(r"[-+]?[0-9]+\Z")
_OCT = re.compile(r"0o[0-7]+\Z")
_HEX = re.compile(r"0x[0-9a-fA-F]+\Z")
_FLOAT = re.compile(r"[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?\Z")
_INF = re.compile(r"[-+]?\.(inf|Inf|INF)\Z")
_NAN = re.compile(r"\.(nan|NaN|NAN)\Z")
_NULL = frozenset(("", "~", "null", "Null", "NULL"))
_TRUE = frozenset(("true", "True", "TRUE"))
_FALSE = frozenset(("false", "False", "FALSE"))


def plain_scalar(text: str) -> Any:
    """The value of an unquoted scalar under the YAML 1.2 core schema."""
    if text in _NULL:
        return None
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    if _INT.match(text):
        # Python refuses to convert very long digit strings to int; as a float it is inf.
        return int(text) if len(text) < 300 else float(text)
    if _FLOAT.match(text):
        return float(text)
    if _OCT.match(text) and len(text) < 300:
        return int(text[2:], 8)
    if _HEX.match(text) and len(text) < 300:
        return int(text[2:], 16)
    if _INF.match(text):
        return float("-inf") if text[0] == "-" else float("inf")
    if _NAN.match(text):
        return float("nan")
    return text


def _loader_class() -> type:
    import yaml

    return getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _syntax_error(exc: Exception, file: str) -> YAMLSyntaxError:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    context = getattr(exc, "context", None)
    message = f"not valid YAML: {problem}" + (f" ({context})" if context else "")
    line = mark.line + 1 if mark is not None else None
    return YAMLSyntaxError(message, file=file, line=line)


def compose_documents(text: str, file: str) -> list[Any]:
    """The YAML node trees of ``text`` (PyYAML's composer; nodes carry their marks)."""
    import yaml

    loader = _loader_class()(text)
    try:
        docs = []
        while loader.check_node():
            docs.append(loader.get_node())
        return docs
    except yaml.YAMLError as exc:
        raise _syntax_error(exc, file) from None
    except (ValueError, UnicodeError) as exc:  # e.g. a NUL or other unprintable character
        raise YAMLSyntaxError(f"not valid YAML: {exc}", file=file) from None
    except RecursionError:
        raise YAMLSyntaxError("not valid YAML: lists and mappings nested too deeply", file=file) from None
    finally:
        loader.dispose()


class _Builder:
    """Plain data from composed nodes, with springnet's checks on the way."""

    def __init__(self, file: str, budget: int) -> None:
        self.file = file
        self.budget = budget

    def error(self, node: Any, message: str) -> YAMLSyntaxError:
        return YAMLSyntaxError(message, file=self.file, line=node.start_mark.line + 1)

    def build(self, node: Any, depth: int = 0) -> Any:
        import yaml

        self.budget -= 1
        if self.budget < 0:
            raise self.error(
                node, "alias expansion is too large: this file expands to too many values (an alias bomb?)"
            )
        if depth > MAX_DEPTH:
            raise self.error(node, f"lists and mappings are nested more than {MAX_DEPTH} deep")
        tag = node.tag
        if isinstance(node, yaml.ScalarNode):
            if tag not in _PLAIN_TAGS:
                raise self.error(node, f"unknown tag {tag.replace(_STANDARD, '!!')!r}: springnet reads plain YAML only")
            if not node.style:  # plain (PyYAML says None, its C parser "")
                return plain_scalar(node.value)
            return node.value
        if not tag.startswith(_STANDARD) or tag[len(_STANDARD) :] not in ("seq", "map", "omap"):
            raise self.error(node, f"unknown tag {tag.replace(_STANDARD, '!!')!r}: springnet reads plain YAML only")
        if isinstance(node, yaml.SequenceNode):
            return [self.build(item, depth + 1) for item in node.value]
        out: dict[str, Any] = {}
        first: dict[str, int] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, yaml.ScalarNode):
                raise self.error(key_node, "a key must be plain text, not a list or mapping")
            key = key_node.value
            if key in first:
                raise YAMLSyntaxError(
                    f"duplicate key (first given at line {first[key]})",
                    file=self.file,
                    line=key_node.start_mark.line + 1,
                    field=key,
                )
            first[key] = key_node.start_mark.line + 1
            out[key] = self.build(value_node, depth + 1)
        return out


def _count(node: Any, seen: set[int]) -> int:
    """How many distinct nodes a tree has (an alias is the node it names)."""
    import yaml

    stack = [node]
    total = 0
    while stack:
        n = stack.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        total += 1
        if isinstance(n, yaml.SequenceNode):
            stack.extend(n.value)
        elif isinstance(n, yaml.MappingNode):
            for k, v in n.value:
                stack.append(k)
                stack.append(v)
    return total


class Located:
    """Parsed documents as plain data, and the lines of paths in them on demand."""

    def __init__(self, text: str, file: str, documents: list[Any], nodes: list[Any] | None = None) -> None:
        self.text = text
        self.file = file
        self.documents = documents
        self._nodes = nodes

    def _node(self, doc: int, path: Path, *, key: bool = False) -> Any:
        import yaml

        if self._nodes is None:
            try:
                self._nodes = compose_documents(self.text, self.file)
            except YAMLSyntaxError:
                self._nodes = []
        if doc >= len(self._nodes):
            return None
        node = self._nodes[doc]
        for i, part in enumerate(path):
            last = i == len(path) - 1
            if isinstance(node, yaml.SequenceNode) and isinstance(part, int) and part < len(node.value):
                node = node.value[part]
            elif isinstance(node, yaml.MappingNode):
                for k, v in node.value:
                    if k.value == part:
                        node = k if (key and last) else v
                        break
                else:
                    return node  # the nearest enclosing node that exists
            else:
                return node
        return node

    def line(self, doc: int, path: Path, *, key: bool = False) -> int | None:
        """The 1-based line of ``path`` in document ``doc`` (of its key, if ``key``)."""
        node = self._node(doc, path, key=key)
        return node.start_mark.line + 1 if node is not None else None

    def scalar_text(self, doc: int, path: Path) -> str | None:
        """The text of the scalar at ``path`` exactly as written, if it is one."""
        import yaml

        node = self._node(doc, path)
        return node.value if isinstance(node, yaml.ScalarNode) else None


def parse(text: str, file: str) -> Located:
    """Every document of ``text`` as plain data (empty documents are ``None``)."""
    nodes = compose_documents(text, file)
    seen: set[int] = set()
    distinct = sum(_count(n, seen) for n in nodes)
    builder = _Builder(file, min(MAX_VALUES, MAX_ALIAS_GROWTH * distinct + 10_000))
    documents = [builder.build(n) for n in nodes]
    return Located(text, file, documents, nodes)


def iter_parse(text: str, file: str) -> Iterator[Any]:
    """The documents of ``text`` one at a time (see :func:`parse`)."""
    yield from parse(text, file).documents
