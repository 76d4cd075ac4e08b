"""Input read as a stream of lines: the same documents as the whole text, each as it ends."""

from __future__ import annotations

import io
import itertools
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from splitting import is_ndjson, split_documents, split_lines

from springnet import solve_text
from springnet.yamlio import iter_documents, split_stream

SCRIPT = Path(sys.executable).parent / "springnet"

# Lines that matter to the splitter, among ordinary content.
lines = st.lists(
    st.sampled_from(
        [
            "---\n",
            "--- \n",
            "--- # a comment\n",
            "---x\n",
            "...\n",
            "... \n",
            "....\n",
            "# a comment\n",
            "%YAML 1.2\n",
            "\n",
            "  \n",
            "mass: 1\n",
            "  - [a, b, 1]\n",
            "--- {mass: 1}\n",
            " ---\n",
            "text: |\n  ---\n",
        ]
    ),
    max_size=30,
)


def pieces(text: str, cuts: list[int]) -> list[str]:
    """``text`` cut at ``cuts``: blocks as a pipe delivers them, ending anywhere in a line."""
    at = sorted({min(c, len(text)) for c in cuts})
    return [text[i:j] for i, j in zip([0, *at], [*at, len(text)], strict=True)]


@settings(max_examples=600, deadline=None)
@given(lines, st.booleans(), st.lists(st.integers(0, 300), max_size=8))
def test_stream_splits_as_the_whole_text_does(parts: list[str], trailing: bool, cuts: list[int]) -> None:
    text = "".join(parts) + ("mass: 2" if trailing else "")  # the last line may lack its newline
    whole = list(split_documents(text))
    assert list(split_stream(io.StringIO(text))) == whole  # by lines
    assert list(split_stream(pieces(text, cuts))) == whole  # by blocks cut anywhere


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.sampled_from(['{"mass": 1}\n', "\n", "  \r\n", '{"a": "\u2028"}\r\n', "{}"]), max_size=8),
    st.lists(st.integers(0, 100), max_size=5),
)
def test_ndjson_lines_split_as_the_whole_text_does(parts: list[str], cuts: list[int]) -> None:
    from springnet.yamlio import _stream_lines

    text = "".join(parts)
    assert list(_stream_lines(pieces(text, cuts))) == list(split_lines(text))


def test_a_stream_solves_as_the_text_does() -> None:
    text = (
        "\ufeffname: a\nmass: 1\nsprings: [[mass, ground, 4]]\n---\n# between\n---\n"
        "mass: 1\nsprings: [[mass, ground, -4]]\n...\n"
        "systems:\n  - {mass: 1, springs: [[mass, ground, 9]]}\n  - {mass: 4, springs: [[mass, ground, 9]]}\n"
    )
    whole = [o.to_dict() for o in solve_text(text, "f.yaml")]
    streamed = [o.to_dict() for o in solve_text(io.StringIO(text), "f.yaml")]
    assert streamed == whole
    assert [o.get("error") for o in whole] == [
        None,
        "f.yaml:8: springs[0].k: stiffness must be a positive finite number, got -4",
        None,
        None,
    ]


def test_ndjson_streams_are_told_by_their_first_two_lines() -> None:
    ndjson = '{"mass": 1, "springs": [["mass", "ground", 4]]}\n\n{"mass": 1, "springs": [["mass", "ground", 9]]}\n'
    docs = list(iter_documents(io.StringIO(ndjson), "<stdin>"))
    assert [(d.text, d.offset) for d in docs] == [(ndjson.splitlines()[0], 0), (ndjson.splitlines()[2], 2)]
    for cuts in ([1], [5, 30, 49], [48, 49, 50]):  # blocks ending anywhere, even mid-line
        assert [(d.text, d.offset) for d in iter_documents(pieces(ndjson, cuts), "<stdin>")] == [
            (d.text, d.offset) for d in docs
        ]
    # One JSON document written over several lines is YAML: one document.
    pretty = '{\n  "mass": 1,\n  "springs": [["mass", "ground", 4]]\n}\n'
    assert [d.data for d in iter_documents(io.StringIO(pretty), "<stdin>")] == [
        {"mass": 1, "springs": [["mass", "ground", 4]]}
    ]


def test_the_first_result_comes_before_stdin_ends() -> None:
    """A pipe's writer still writing: the first system's result is on stdout already."""
    proc = subprocess.Popen(
        [str(SCRIPT), "solve", "-", "-f", "ndjson"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    assert proc.stdin is not None and proc.stdout is not None
    try:
        proc.stdin.write("name: first\nmass: 1\nsprings: [[mass, ground, 4]]\n---\n")
        proc.stdin.flush()
        start = time.monotonic()
        first = json.loads(proc.stdout.readline())  # blocks until the first result is written
        assert first["name"] == "first" and first["omega"] == 2.0
        assert proc.poll() is None  # still running: stdin is open
        proc.stdin.write("name: second\nmass: 1\nsprings: [[mass, ground, 9]]\n")
        proc.stdin.close()
        second = json.loads(proc.stdout.readline())
        assert second["name"] == "second" and second["omega"] == 3.0
        assert proc.wait(timeout=30) == 0
        assert time.monotonic() - start < 30
    finally:
        proc.kill()
        proc.wait()


def test_a_byte_that_is_not_utf8_fails_only_its_document() -> None:
    data = (
        b"mass: 1\nsprings: [[mass, ground, 4]]\n---\n"
        b"mass: 1\nsprings: [[mass, gr\xffound, 4]]\n---\n"
        b"mass: 4\nsprings: [[mass, ground, 4]]\n"
    )
    done = subprocess.run([str(SCRIPT), "solve", "-", "-f", "ndjson"], input=data, capture_output=True, timeout=60)
    assert done.returncode == 1
    rows = [json.loads(line) for line in done.stdout.splitlines()]
    assert [r.get("omega") for r in rows] == [2.0, None, 1.0]
    assert done.stderr.decode() == "<stdin>:5: not UTF-8 text: byte 0xFF (column 20)\n"


# A document ending in a list, with every kind of line that could fool a cut among its items.
ITEM = "  - [a, b, 1]\n"
ODD_ITEMS = [
    "  - {name: k, between: [a, b], k: 3}\n",
    "    - [c, d, 4]\n",
    "  - name: n\n    between:\n    - x\n",
    "  - &anchor [e, f, 5]\n",
    "  - *anchor\n",
    '  - "quoted\n  text"\n',
    '  - "quoted\n',
    "  - {open: 1,\n",
    "     b: 1}\n",
    "  # a comment\n",
    "\n",
    "  - |\n",
    "    - in a block scalar\n",
    "\tbad: tab\n",
    '  - [a, "x]\n',
    "  - [g, h, 1] # c\n",
    "  - [a, b, 7]\n    : v\n",
    "- [a, b, 1]\n",
    "springs:\n",
    "  - [a, b, *x]\n",
    "  - {k: 1, k: 2}\n",
    "  -\n",
]
documents = st.builds(
    lambda head, key, items, tail: "".join(head) + key + "".join(items) + tail,
    st.lists(st.sampled_from(["name: a\n", "notes: |\n  - x\n", "other: []\n", "# c\n", "&x k: 1\n"]), max_size=3),
    st.sampled_from(["springs:\n"] * 4 + ["- x:\n", "'springs':\n"]),
    st.lists(st.sampled_from([ITEM] * 3 * len(ODD_ITEMS) + ODD_ITEMS), min_size=1, max_size=12),  # mostly plain
    st.sampled_from(["", "dampers: []\n", "springs: []\n", "initial:\n  x0: 1\n", "extra: |\n  - [a, b, 1]\n"]),
)


@settings(max_examples=500, deadline=None)
@given(
    st.lists(
        st.sampled_from(['{"mass": 1}\n', "\n", "# exported by a tool\n", "{\n", "mass: 1\n", "}\n", "{}\f\n", "[]\n"]),
        max_size=6,
    ),
    st.lists(st.integers(0, 60), max_size=4),
)
def test_a_stream_and_a_text_agree_on_ndjson(parts: list[str], cuts: list[int]) -> None:
    from springnet.yamlio import _ndjson_stream

    text = "".join(parts)
    ndjson, rest = _ndjson_stream(iter(pieces(text, cuts)), "<stdin>")
    assert ndjson == is_ndjson(text, "<stdin>")
    assert "".join(rest) == text  # nothing read to decide is lost


def test_ndjson_may_have_a_comment_among_its_lines() -> None:
    text = (
        '{"mass": 1, "springs": [["mass", "ground", 4]]}\n# exported by a tool\n'
        '{"mass": 4, "springs": [["mass", "ground", 4]]}\n'
    )
    for source in (text, io.StringIO(text)):
        assert [o.oscillation.omega for o in solve_text(source, "<stdin>")] == [2.0, 1.0]


def test_a_line_longer_than_many_blocks_is_read_whole() -> None:
    text = "mass: 1\nsprings: [" + ", ".join(f"[n{i}, n{i + 1}, 1]" for i in range(20_000)) + "]\n---\nmass: 2\n"
    blocks = [text[i : i + 1024] for i in range(0, len(text), 1024)]
    assert list(split_stream(blocks)) == list(split_documents(text))


def test_kept_errors_hold_no_frames() -> None:
    """A kept traceback is a cycle only the collector frees; the CLI runs it now and then."""
    docs = list(iter_documents("mass: 1\nsprings: [[mass, ground, !!str 4]]\n---\nmass: [1\n", "f.yaml"))
    assert all(d.error is not None and d.error.__traceback__ is None for d in docs)
    (failure,) = solve_text("mass: 1\nsprings: [[mass, ground, -4]]\n", "f.yaml")
    assert not failure.ok and failure.error.__traceback__ is None and failure.error.__context__ is None


def test_endless_input_is_stopped_in_bounded_memory(monkeypatch: pytest.MonkeyPatch) -> None:
    import springnet.yamlio as yamlio
    from springnet import solve_text

    monkeypatch.setattr(yamlio, "MAX_DOCUMENT", 10_000)
    # No line break, ever: stopped at the limit (it would otherwise grow without end).
    endless = (("x" * 1000) for _ in range(10**9))
    (stopped,) = solve_text(endless, "long.yaml")
    assert str(stopped.error) == "long.yaml:1: a line of more than 10,000 characters: stopped reading"
    # Lines, but no document end: stopped too; what came before was solved.
    lines = itertools.chain(["mass: 1\nsprings: [[mass, ground, 1]]\n---\n"], ("# more\n" for _ in range(10**9)))
    first, stopped = solve_text(lines, "many.yaml")
    assert (
        first.ok
        and str(stopped.error).startswith("many.yaml:")
        and "a document of more than 10,000" in str(stopped.error)
    )


def test_a_nul_stops_the_stream_at_once_and_keeps_what_came_before() -> None:
    from springnet import solve_text

    zeros = itertools.chain(["mass: 1\nsprings: [[mass, ground, 1]]\n---\n"], ("\x00" * 4096 for _ in range(10**9)))
    first, stopped = solve_text(zeros, "zero")
    assert first.ok
    assert (
        str(stopped.error) == "zero:4: not valid YAML: character U+0000 is not allowed (column 1); the rest is not read"
    )


@settings(max_examples=100, deadline=None)
@given(lines, st.sampled_from(["\r", "\r\n"]), st.lists(st.integers(0, 300), max_size=8))
def test_lone_cr_and_crlf_break_lines_as_lf_does(parts: list[str], newline: str, cuts: list[int]) -> None:
    """YAML 1.2's line breaks: a lone CR (an old Mac file) splits documents and counts lines
    as LF does, however the text is cut into blocks."""
    text = "".join(parts)

    def said(source: object) -> list[tuple[str, str]]:
        return [(o.source, str(o.error) if not o.ok else repr(o.oscillation.omega)) for o in solve_text(source, "c")]

    assert said(pieces(text.replace("\n", newline), cuts)) == said(text)


def test_a_byte_order_mark_may_start_every_document() -> None:
    text = "\ufeffmass: 1\nsprings: [[mass, ground, 4]]\n\ufeff---\nmass: 4\nsprings: [[mass, ground, 4]]\n"
    assert [o.oscillation.omega for o in solve_text(text)] == [2.0, 1.0]
    assert [o.oscillation.omega for o in solve_text(io.StringIO(text))] == [2.0, 1.0]
