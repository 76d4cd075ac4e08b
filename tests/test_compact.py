"""springnet.compact: a block of compact springs read as columns, against yaml-rs itself.

The columns are a second reader of one form; whatever it takes must be what yaml-rs reads,
value for value and type for type, and whatever it does not take is read the plain way.
The thresholds are lowered here so that small generated blocks go through it.
"""

from __future__ import annotations

import math
import warnings

import pytest
import yaml_rs
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import springnet
from springnet import compact, loader, yamlio
from springnet.engine import first_seen
from springnet.errors import SpringnetError
from springnet.model import SpringTable


@pytest.fixture
def small(monkeypatch: pytest.MonkeyPatch) -> None:
    """Blocks of 3 springs or more are read as columns, and taken as tables."""
    monkeypatch.setattr(compact, "MIN_SPRINGS", 3)
    monkeypatch.setattr(yamlio, "_COLUMNS_MIN_CHARS", 0)
    monkeypatch.setattr(loader, "TABLE_MIN_SPRINGS", 3)


def plain(text: str) -> object:
    return yaml_rs.loads(text, parse_datetime=False)


GOOD_NAMES = st.from_regex(r"[A-Za-z][A-Za-z0-9_.\-]{0,20}", fullmatch=True)
ODD_NAMES = st.sampled_from(
    [
        "mass",
        "ground",
        "null",
        "Null",
        "NULL",
        "true",
        "TRUE",
        "False",
        "yes",
        "no",
        "on",
        "off",
        "y",
        "n",
        "e5",
        "E1",
        "inf",
        "nan",
        ".inf",
        "-a",
        "_1",
        "1a",
        "0x1F",
        "a b",
        "a:b",
        "a: b",
        "a#b",
        "a #b",
        "'a'",
        '"a"',
        "a'",
        "[a]",
        "{a}",
        "a,b",
        "&a",
        "*a",
        "!a",
        "?a",
        "|a",
        ">a",
        "%a",
        "@a",
        "`a",
        "é",
        "a\tb",
        "aaaaaaaaaaaaaaaaaaaaaaaaa",
        "a-",
        "a.",
        "a..b",
        "A_-.9",
        "~",
        "",
    ]
)
GOOD_NUMBERS = st.one_of(
    st.floats(min_value=1e-300, max_value=1e300).map(repr),
    st.integers(1, 10**30).map(str),
    st.from_regex(r"(?:[0-9]{1,5}(?:\.[0-9]{0,5})?|\.[0-9]{1,5})(?:[eE][-+]?[0-9]{1,3})?", fullmatch=True),
)
ODD_NUMBERS = st.sampled_from(
    [
        "0",
        "0.0",
        "-1",
        "+1",
        "+1.5",
        "1_000",
        "1e",
        "1.2.3",
        ".",
        "1e+",
        "--1",
        "1-2",
        ".inf",
        "inf",
        "nan",
        "0x10",
        "0o7",
        "0b1",
        "1e400",
        "1e-400",
        "007",
        "1 000",
        "1.5 ",
        " 1.5",
        "'1'",
        "1,5",
        "1e5e",
        "",
        "~",
        "1E5",
        "5.",
        ".5e-3",
        "+.5",
        "1e+05",
    ]
)
ODD_LINES = st.sampled_from(
    [
        "",
        "# a comment",
        "  # a comment",
        "  - {name: x, between: [a, b], k: 1}",
        "  -[a, b, 1]",
        "  - [a, b]",
        "  - [a, b, 1, 2]",
        "    - [a, b, 1]",
        " - [a, b, 1]",
        "  - [a, b, 1] # c",
        "  - [a, b, 1]\r",
        "\t- [a, b, 1]",
        "  - - [a, b, 1]",
        "  - [a, [b], 1]",
        "  - [a, b, 1]]",
        "  - []",
        "  -  [a,b,1]",
        "  - [ a , b , 1 ]",
        "mass: 2",
        "  - [a, b, 1,]",
        "  - [a, b, 1]  ",
    ]
)
SPACES = st.sampled_from(["", " ", "  "])


def _odd(good: st.SearchStrategy[str], odd: st.SearchStrategy[str], one_in: int = 60) -> st.SearchStrategy[str]:
    """Mostly ``good``; ``odd`` one time in ``one_in``: about half the documents are
    taken whole, and the others have one odd part or more."""
    return st.integers(1, one_in).flatmap(lambda n: odd if n == 1 else good)


@st.composite
def lines(draw: st.DrawFn) -> str:
    if draw(st.integers(0, 99)) == 0:  # now and then a line of another form
        return draw(ODD_LINES)
    a, b = draw(_odd(GOOD_NAMES, ODD_NAMES)), draw(_odd(GOOD_NAMES, ODD_NAMES))
    k = draw(_odd(GOOD_NUMBERS, ODD_NUMBERS))
    s1, s2, s3, s4 = draw(SPACES), draw(SPACES), draw(SPACES), draw(SPACES)
    return (
        f"{draw(_odd(st.just('  '), st.sampled_from(['', '    '])))}- [{s1}{a}{s2},{s3 or ' '}{b},{s4 or ' '}{k}{s1}]"
    )


@st.composite
def documents(draw: st.DrawFn) -> str:
    body = draw(st.lists(lines(), min_size=3, max_size=12))
    head = draw(
        _odd(
            st.sampled_from(["name: t\nmass: 2\n", "mass: 2\n", ""]),
            st.sampled_from(
                ["springs: 1\n", "x: |\n  springs:\n", "x: [\n", "x: [1,\n", 'x: "a\n', "{name: t,\n", "--- |\n"]
            ),
        )
    )
    key = draw(
        _odd(
            st.sampled_from(["springs:", "springs:  # the list", "springs: "]),
            st.sampled_from(
                [" springs:", "springs: []", "Springs:", "springs:#x", "springs:\t", "springs: &a", "springs: #"]
            ),
        )
    )
    tail = draw(
        _odd(
            st.sampled_from(["", "ground: [ground]\n", "\n# end\nground: [g]\n"]),
            st.sampled_from(["  extra: 1\n", "- x\n", "springs: 2\n", "]\n", "}\n", '"\n', "x: *a\n"]),
        )
    )
    text = head + key + "\n" + "\n".join(body)
    return text + "\n" + tail if tail or draw(st.booleans()) else text  # (the last line may end the file)


def _same(mine: object, theirs: object) -> bool:
    """Equal, and the same types all the way down (1 is not 1.0 here)."""
    if type(mine) is not type(theirs):
        return False
    if isinstance(mine, dict):
        assert isinstance(theirs, dict)
        return mine.keys() == theirs.keys() and all(_same(mine[k], theirs[k]) for k in mine)
    if isinstance(mine, list):
        assert isinstance(theirs, list)
        return len(mine) == len(theirs) and all(_same(x, y) for x, y in zip(mine, theirs, strict=True))
    if isinstance(mine, float) and math.isnan(mine):
        return isinstance(theirs, float) and math.isnan(theirs)
    return mine == theirs


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(documents())
@example("springs:\n  - [a, b, 1]\n  - [b, c, 2.5]\n  - [c, ground, 1e3]\n")
@example("springs:\n  - [a, b, 1]\n  - [b, c, 2.5]\n  - [c, ground, 1e3]")
@example("springs:\n- [a, b, 1]\n- [b, c, +2.5]\n- [c, ground, .5]\nmass: 2\n")
@example("springs:\n  - [a, b, 1]\n  - [a b, c, 2.5]\n  - [c, ground, 1e3]\n")
@example("springs:\n  - [a, b, 1]\n  - [null, c, 2.5]\n  - [c, ground, 1e3]\n")
@example("springs:\n  - [a, b, 1]\n  - [b, c, 2.5]\n\n  - [c, ground, 1e3]\n")
def test_what_the_columns_take_is_what_yaml_rs_reads(small: None, text: str) -> None:
    # (The fixture only lowers thresholds, the same for every example.)
    data = compact.read(text, plain)
    if data is None:
        return  # read the plain way
    theirs = plain(text)
    assert isinstance(data, dict) and isinstance(theirs, dict)
    columns = data["springs"]
    assert isinstance(columns, compact.SpringColumns)
    springs = columns.tolist()
    assert _same(springs, theirs["springs"])
    assert _same({**data, "springs": springs}, theirs)
    # The columns themselves: each end's name, and each k as float() has it.
    ends = columns.ends.tolist()
    assert [[columns.nodes[ends[2 * i]], columns.nodes[ends[2 * i + 1]]] for i in range(len(springs))] == [
        s[:2] for s in springs
    ]
    assert columns.k.tolist() == [float(s[2]) for s in springs]
    assert columns.nodes == list(dict.fromkeys(x for s in springs for x in s[:2]))


def test_a_plain_block_is_taken(small: None) -> None:
    text = "name: t\nmass: 2\nsprings:\n  - [mass, a, 100]\n  - [a, ground, 2.5e2]\n  - [mass, ground, 50.0]\n"
    data = compact.read(text, plain)
    assert isinstance(data, dict) and isinstance(data["springs"], compact.SpringColumns)
    assert data["name"] == "t" and data["mass"] == 2


@pytest.mark.parametrize(
    "block",
    [
        "  - [a, b, 1]\r\n  - [b, c, 2]\r\n  - [c, d, 3]\r\n",  # CR LF: the plain way
        "  - [a, b, 1]\n  - [b, c, 2] # two\n  - [c, d, 3]\n",  # a comment
        "  - [a, b, 1]\n\n  - [b, c, 2]\n  - [c, d, 3]\n",  # a blank line, then more
        "  - [a, b, 1]\n  - [b, c, 2]\n  - [c, d, 0x3]\n",  # not a decimal
        "  - [a, b, 1]\n  - [b, c, 2]\n  - [c, True, 3]\n",  # a boolean
        "  - [a, b, 1]\n  - [b, c, 2]\n  - [c, 'd', 3]\n",  # quoted
        "  - [a, b, 1]\n  - [b, c, 2]\n  - [c, d, 3]\n  - [d]\n",  # not three
        "  - [a, b, 1]\n  - [b, c, 2]\n",  # too short
        "  - [a, b, 1]\n  - [b, c, 2]\n  - [c, " + "d" * 65 + ", 3]\n",  # a name too long for columns
    ],
)
def test_other_blocks_are_read_the_plain_way(small: None, block: str) -> None:
    assert compact.read("mass: 2\nsprings:\n" + block, plain) is None


def test_the_document_must_read_as_a_mapping_with_the_block_under_the_key(small: None) -> None:
    block = "  - [a, b, 1]\n  - [b, c, 2]\n  - [c, d, 3]\n"
    assert compact.read("springs:\n" + block + "springs: 2\n", plain) is None  # a duplicate key
    assert compact.read("springs:\n" + block + "mass: [\n", plain) is None  # not YAML after it
    assert compact.read("springs:\n" + block, lambda text: 1 / 0) is None
    # The key's line inside a flow mapping, a flow sequence, a quoted text: not the key.
    assert compact.read("{name: t,\nsprings:\n" + block + "}\n", plain) is None
    assert compact.read("x: [1,\nsprings:\n" + block + "]\n", plain) is None
    assert compact.read('x: "a\nsprings:\n' + block + '"\n', plain) is None
    assert compact.read("springs:#x\n" + block, plain) is None  # a text, not a key


def _network(springs: int, bad: str | None = None) -> str:
    """A chain of ``springs`` springs between the mass and the ground, in the short form."""
    lines = ["name: chain", "mass: 2", "springs:"]
    for i in range(springs):
        a = "mass" if i == 0 else f"n{i}"
        b = "ground" if i == springs - 1 else f"n{i + 1}"
        lines.append(f"  - [{a}, {b}, {100 + i % 7}]")
    if bad is not None:
        lines[3 + springs // 2] = bad
    return "\n".join(lines) + "\n"


def _solved(text: str) -> object:
    outcomes = springnet.solve_text(text, "net.yaml")
    return [o.to_dict() if hasattr(o, "to_dict") else str(o) for o in outcomes]


@pytest.mark.parametrize(
    "bad",
    [
        None,
        "  - [n5, n6, 0]",  # k = 0
        "  - [n5, n6, 1e400]",  # past the floats
        "  - [n5, n6, -3]",  # negative
        "  - [n5, mass, 3]",  # a second path to the mass: still a network
        "  - [n5, n6, 3]  # commented",  # the plain way
        "  - [n5, n6, '3 kN/m']",
    ],
)
def test_a_network_solves_and_fails_as_the_plain_reading_does(
    small: None, monkeypatch: pytest.MonkeyPatch, bad: str | None
) -> None:
    text = _network(12, bad)
    fast = _solved(text)
    with monkeypatch.context() as patch:
        patch.setattr(compact, "MIN_SPRINGS", 10**9)
        assert _solved(text) == fast


def test_a_refused_spring_is_named_by_its_line(small: None) -> None:
    text = _network(12, "  - [n5, n6, 0]")
    with pytest.raises(SpringnetError) as caught:
        springnet.load(text, "net.yaml")
    assert str(caught.value) == "net.yaml:10: springs[6].k: stiffness must be a positive finite number, got 0"


def test_the_columns_are_taken_on_the_way_to_the_engine(small: None) -> None:
    text = _network(12)
    (document,) = yamlio.iter_documents(text, "net.yaml")
    assert isinstance(document.data["springs"], compact.SpringColumns)
    (system,) = springnet.load(text, "net.yaml")
    assert isinstance(system.springs, SpringTable)
    assert system.springs == tuple(
        springnet.Spring(
            f"k{i + 1}", "mass" if i == 0 else f"n{i}", "ground" if i == 11 else f"n{i + 1}", 100.0 + i % 7
        )
        for i in range(12)
    )


def test_a_full_size_block_gives_the_plain_table(monkeypatch: pytest.MonkeyPatch) -> None:
    """At the real thresholds: 10^5 springs of a random network, named as a generator
    names them, read both ways."""
    import random

    rng = random.Random(5)
    lines = ["mass: 3", "springs:"]
    for _ in range(compact.MIN_SPRINGS):
        a, b = (
            rng.choice(["mass", "ground", f"n{rng.randrange(40_000)}", f"node_{rng.randrange(9)}.x-y"]) for _ in "ab"
        )
        k = rng.choice(
            [f"{rng.uniform(1, 1e4)!r}", str(rng.randrange(1, 10**6)), f"{rng.randrange(1, 99)}e{rng.randrange(-5, 5)}"]
        )
        lines.append(f"  - [{a}, {b}, {k}]")
    text = "\n".join(lines) + "\nground: [ground]\n"
    (fast,) = springnet.load(text, "big.yaml")
    monkeypatch.setattr(compact, "MIN_SPRINGS", 10**9)
    (slow,) = springnet.load(text, "big.yaml")
    assert isinstance(fast.springs, SpringTable) and isinstance(slow.springs, SpringTable)
    assert fast.springs.nodes == slow.springs.nodes
    assert fast.springs.ends.tolist() == slow.springs.ends.tolist()
    assert fast.springs.k.tolist() == slow.springs.k.tolist()


# --- found by a hostile-input pass -------------------------------------------------------------

BLOCK = "  - [a, b, 1]\n  - [b, c, 2]\n  - [c, d, 3]\n"


@pytest.mark.parametrize("quote", ['"', "'"])
def test_a_block_in_quoted_text_is_not_the_springs_written_after_it(small: None, quote: str) -> None:
    """The key's line and the block inside a quoted text of a flow mapping, then the block's
    first and last springs under ``springs``: yaml-rs's springs are those two, and the
    text holds the block (the cut document alone would have agreed with the columns)."""
    text = f"{{x: {quote}\nsprings:\n{BLOCK}{quote}, springs: [[a, b, 1], [c, d, 3]]}}\n"
    assert plain(text)["springs"] == [["a", "b", 1], ["c", "d", 3]]
    assert compact.read(text, plain) is None
    (document,) = yamlio.iter_documents(text, "f.yaml")
    assert _same(document.data, plain(text))


def test_a_document_holding_the_mark_is_read_the_plain_way(small: None) -> None:
    assert compact.read(f"name: {compact._MARK}\nsprings:\n{BLOCK}", plain) is None
    assert compact.read(f"springs:\n{BLOCK}name: {compact._MARK}\n", plain) is None
    # Among the springs that are not kept in the cut document, it is a name like any other.
    data = compact.read(f"springs:\n  - [a, b, 1]\n  - [{compact._MARK}, c, 2]\n  - [c, d, 3]\n", plain)
    assert isinstance(data, dict) and compact._MARK in data["springs"].nodes


def test_a_number_past_the_floats_raises_no_warning(small: None) -> None:
    """NumPy reads a long number past the floats as inf with a RuntimeWarning (not the
    plain reading's, and an exception where warnings are errors)."""
    big = "5171588179618917974677661.e310"
    text = f"mass: 2\nsprings:\n  - [mass, a, 1]\n  - [a, ground, {big}]\n  - [mass, ground, 3]\n"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        data = compact.read(text, plain)
        assert isinstance(data, dict) and data["springs"].k.tolist()[1] == math.inf
        with pytest.raises(SpringnetError) as caught:
            springnet.load(text, "f.yaml")
    assert str(caught.value) == f"f.yaml:4: springs[1].k: stiffness must be a positive finite number, got {big}"


def test_a_name_ending_in_nul_is_not_the_name_without_it(small: None) -> None:
    """NumPy's bytes drop trailing NULs: "a\\0" (a quoted escape) was taken for "a", and a
    table of springs then solved a network the file does not give, instead of refusing the
    name as the spring-by-spring reading does."""
    nodes, index = first_seen(["mass", "a", "a\x00", "a", "\x00", "b\x00c"])
    assert nodes == ["mass", "a", "a\x00", "\x00", "b\x00c"] and index.tolist() == [0, 1, 2, 1, 3, 4]
    text = 'mass: 2\nsprings:\n  - [mass, a, 1]\n  - ["a\\0", ground, 2]\n  - [a, ground, 3]\n'
    with pytest.raises(SpringnetError) as caught:
        springnet.load(text, "f.yaml")
    assert (
        str(caught.value)
        == "f.yaml:4: springs[1].between[0]: a name must be printable text, got 'a\\x00' (with U+0000)"
    )


def test_a_block_at_the_start_of_the_document_is_taken(small: None) -> None:
    (document,) = yamlio.iter_documents(f"springs:\n{BLOCK}mass: 2\n", "f.yaml")
    assert isinstance(document.data["springs"], compact.SpringColumns)


def test_the_shortest_lines_are_taken_at_the_real_thresholds() -> None:
    """``- [a,b,1]`` is ten characters: a block of MIN_SPRINGS of them is 1.0 MB."""
    text = "mass: 3\nsprings:\n" + "- [mass,ground,1]\n" * 3 + "- [a,b,1]\n" * (compact.MIN_SPRINGS - 3)
    (document,) = yamlio.iter_documents(text, "f.yaml")
    assert isinstance(document.data["springs"], compact.SpringColumns)
