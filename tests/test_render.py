"""Rendering: machine formats keep every bit of every number; the table is for people."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from springnet import Spring, System, solve_system
from springnet.render import render

positive = st.floats(min_value=1e-300, max_value=1e300, allow_nan=False, allow_infinity=False)


def result(k1: float, k2: float, mass: float):  # noqa: ANN201
    springs = (Spring("a", "mass", "n", k1), Spring("b", "n", "ground", k2), Spring("c", "mass", "ground", k1))
    return solve_system(System(name="t", mass=mass, springs=springs))


@settings(max_examples=300)
@given(positive, positive, positive)
def test_json_ndjson_and_csv_numbers_read_back_exactly(k1: float, k2: float, mass: float) -> None:
    r = result(k1, k2, mass)
    expected = r.to_dict()
    for fmt in ("json", "ndjson"):
        out = io.StringIO()
        list(render([r], out, fmt))
        text = out.getvalue()
        obj = json.loads(text)[0] if fmt == "json" else json.loads(text.splitlines()[0])
        assert obj == json.loads(json.dumps(expected))  # tuples become lists; floats unchanged
        for key in ("keq", "mass", "omega", "frequency", "period"):
            assert obj[key] == expected[key]
    out = io.StringIO()
    list(render([r], out, "csv"))
    (row,) = csv.DictReader(io.StringIO(out.getvalue()))
    for key in ("keq", "mass", "omega", "frequency", "period"):
        assert float(row[key]) == expected[key]


def test_terminal_table_is_drawn_by_rich_with_colour() -> None:
    out = io.StringIO()
    list(render([result(3.0, 6.0, 2.0)], out, "table", terminal=True))
    text = out.getvalue()
    assert "\x1b[" in text and "─" in text
    assert "springnet" in text and "reduction to keq" in text


def test_plain_table_rounds_to_six_figures() -> None:
    out = io.StringIO()
    list(render([result(3.0, 6.0, 2.0)], out, "table"))
    first, row = out.getvalue().splitlines()[:2]
    assert first.split() == ["name", "keq", "(N/m)", "mass", "(kg)", "ω", "(rad/s)", "f", "(Hz)", "T", "(s)", "source"]
    assert row.split()[:4] == ["t", "5", "2", "1.58114"]


def test_empty_json_array_is_valid() -> None:
    out = io.StringIO()
    list(render([], out, "json"))
    assert json.loads(out.getvalue()) == []


def test_progress_starts_only_once_a_run_is_slow_and_counts_what_is_done() -> None:
    import time

    from springnet.render import ProgressCount

    quick = ProgressCount(after=5.0)
    quick.doing("solving f#1")
    quick.done()
    quick.close()
    assert quick._live is None  # closed before its time: never shown

    slow = ProgressCount(after=0.01, total_bytes=1000)
    slow.read(200)  # before it shows: counted all the same
    slow.doing("solving f#1 (10 springs)")
    deadline = time.monotonic() + 10
    while slow._live is None and time.monotonic() < deadline:
        time.sleep(0.01)
    (task,) = slow._live.tasks
    assert (task.completed, task.total, task.fields["solved"], task.description) == (
        200,
        1000,
        0,
        "solving f#1 (10 springs)",
    )
    slow.read(300)
    slow.done()
    assert (task.completed, task.fields["solved"], task.description) == (500, 1, "")
    assert task.start_time == slow._began
    slow.close()
    assert not slow._live.live.is_started


def test_a_big_object_goes_to_a_utf8_files_bytes_as_it_would_as_text(tmp_path: Path) -> None:
    """Over 1 MB, JSON is written as orjson's bytes to the file's buffer: the same text."""
    from springnet import solve_text
    from springnet.render import write_json, write_ndjson

    chain = "".join(f"  - [n{i}, n{i + 1}, {1 + i % 7}]\n" for i in range(20_000)).replace("n0,", "mass,", 1)
    text = (
        f"name: long\nmass: 1\nsprings:\n{chain}  - [n20000, ground, 3]\n---\nmass: 1\nsprings: [[mass, ground, 4]]\n"
    )
    for writer in (write_json, write_ndjson):
        as_text = io.StringIO()
        list(writer(((o, o.to_dict()) for o in solve_text(text, "f.yaml")), as_text))
        path = tmp_path / "out.json"
        with path.open("w", encoding="utf-8") as out:
            list(writer(((o, o.to_dict()) for o in solve_text(text, "f.yaml")), out))
        assert len(as_text.getvalue()) > 1 << 20
        assert path.read_text(encoding="utf-8") == as_text.getvalue()


def test_the_writers_write_each_record_before_passing_its_item_on() -> None:
    """Each writer is a generator: an item comes back once its record is written (and
    flushed), so that a caller counts what is written; a JSON array is opened before the
    first object and closed after the last."""
    from springnet.render import write_csv, write_json, write_ndjson, write_table

    records = [("a", {"n": 1}), ("b", '{"n":2}')]  # an object, or its JSON text already made
    for writer, after_a, whole in (
        (write_json, '[\n  {"n":1}', '[\n  {"n":1},\n  {"n":2}\n]\n'),
        (write_ndjson, '{"n":1}\n', '{"n":1}\n{"n":2}\n'),
    ):
        out = io.StringIO()
        written = writer(iter(records), out)
        assert out.getvalue() == ""  # nothing before it is asked for the first
        assert next(written) == "a" and out.getvalue() == after_a
        assert list(written) == ["b"] and out.getvalue() == whole
    out = io.StringIO()
    assert list(write_json(iter([]), out)) == [] and out.getvalue() == "[]\n"

    # CSV: an item's rows, none, or its line already made (a quoted line break in it).
    rows = [("a", [(1, "x,y")]), ("fail", ()), ("c", [(2, None), (3, "z")]), ("d", '4,"line\nbreak"')]
    out = io.StringIO()
    written = write_csv(iter(rows), out, ("n", "s"))
    assert next(written) == "a" and out.getvalue() == 'n,s\n1,"x,y"\n'
    assert list(written) == ["fail", "c", "d"]
    assert out.getvalue() == 'n,s\n1,"x,y"\n2,\n3,z\n4,"line\nbreak"\n'
    assert list(csv.reader(io.StringIO(out.getvalue())))[-1] == ["4", "line\nbreak"]

    # A table waits for the last item (its columns fit every row), or draws each as it comes.
    drawn: list[list[str]] = []
    table = write_table(iter("xyz"), io.StringIO(), drawn.append)
    assert next(table) == "x" and drawn == []
    assert list(table) == ["y", "z"] and drawn == [["x", "y", "z"]]
    drawn.clear()
    table = write_table(iter("xy"), io.StringIO(), drawn.append, each=True)
    assert next(table) == "x" and drawn == [["x"]]
    assert list(table) == ["y"] and drawn == [["x"], ["y"]]
    drawn.clear()
    assert list(write_table(iter(()), io.StringIO(), drawn.append)) == [] and drawn == [[]]


def test_a_result_beyond_the_output_units_is_written_as_its_failure_in_every_format() -> None:
    """Converted once for what is written, and checked on that conversion: a finite number
    that overflows in the units asked for fails its system, with the same message
    wherever it is written."""
    from springnet import solve_text
    from springnet.render import rendered, writable
    from springnet.units import OutputUnits

    text = "name: over\nmass: 1e-300\nsprings: [[mass, n, 1e300], [n, ground, 1e300]]\n---\nmass: 2\nsprings: [[mass, ground, 8]]\n"
    units = OutputUnits("si", {"stiffness": "yN/m"})
    over, fine = solve_text(text, "f.yaml")
    problem = units.unrepresentable(over.to_dict(), over.kind)
    assert problem is not None and units.unrepresentable(fine.to_dict(), fine.kind) is None
    expected = f"f.yaml:1: {problem}"
    assert str(writable(over, units).error) == expected and writable(fine, units) is fine
    for fmt in ("json", "ndjson"):
        out = io.StringIO()
        passed = list(render([over, fine], out, fmt, units=units))
        assert [o.ok for o in passed] == [False, True]
        objects = (
            json.loads(out.getvalue()) if fmt == "json" else [json.loads(line) for line in out.getvalue().splitlines()]
        )
        assert objects[0] == {"name": "over", "source": "f.yaml#1", "error": expected}
        assert objects[1]["keq"] == 8 * units.factor("stiffness") and objects[1]["units"]["keq"] == "yN/m"
        assert [rendered(o, fmt, units)[0] for o in (over, fine)] == [
            json.dumps(obj, separators=(",", ":")) for obj in objects
        ]
    out = io.StringIO()
    assert [o.ok for o in render([over, fine], out, "csv", units=units)] == [False, True]
    failed, solved = list(csv.DictReader(io.StringIO(out.getvalue())))
    assert failed["error"] == expected and failed["keq[yN/m; torsional N*m/rad]"] == ""
    assert float(solved["keq[yN/m; torsional N*m/rad]"]) == 8 * units.factor("stiffness")
    assert out.getvalue().splitlines()[1:] == [rendered(o, "csv", units)[0] for o in (over, fine)]
