"""The whole-text splitters springnet once had beside its stream splitters, kept here as the
tests' reference: a plain reading of the rules, held against the one splitter the package
has (``split_stream``, used by every path), on texts cut into blocks anywhere."""

from __future__ import annotations

from collections.abc import Iterator

from springnet.yamlio import _MARKER, _PREAMBLE, _looks_ndjson


def split_documents(text: str) -> Iterator[tuple[str, int]]:
    """(text, lines before it) of each document, split at ``---`` and ``...`` lines.

    A ``---`` at the start of a line always starts a document and a ``...`` ends one: YAML
    forbids either inside a quoted scalar, and block scalars are indented. Comments and
    directives before a ``---`` belong to the document it starts.
    """
    if "---" not in text and "..." not in text:  # one document: no need for the regex
        yield text, 0
        return
    start, line = 0, 0
    for match in _MARKER.finditer(text):
        if match.group() == "---":
            chunk = text[start : match.start()]
            if _PREAMBLE.match(chunk):
                continue  # only comments, directives or blank lines: they lead into this document
            stop = match.start()
        else:  # '...': this line ends the document
            stop = text.find("\n", match.end())
            stop = len(text) if stop < 0 else stop + 1
            chunk = text[start:stop]
        yield chunk, line
        line += chunk.count("\n")
        start = stop
    if start < len(text) or start == 0:
        yield text[start:], line


def is_ndjson(text: str, file: str) -> bool:
    """Whether ``text`` is NDJSON (one JSON object a line): by its name, or by its look,
    its first two lines with content each a JSON object (pretty JSON has "{" alone)."""
    if file.endswith((".ndjson", ".jsonl")):
        return True

    def lines() -> Iterator[str]:
        start = 0
        while start <= len(text):
            end = text.find("\n", start)
            end = len(text) if end < 0 else end
            yield text[start:end]
            start = end + 1

    return _looks_ndjson(lines())


def split_lines(text: str) -> Iterator[tuple[str, int]]:
    """(line, lines before it) of each non-blank line: the documents of NDJSON.

    Lines end at "\n" alone (a "\r" before it is dropped), as JSON and a stream have it;
    not at every character ``str.splitlines`` takes for a line end (U+2028 may sit in a
    JSON string).
    """
    for number, line in enumerate(text.split("\n")):
        if line.strip():
            yield line.rstrip("\r"), number
