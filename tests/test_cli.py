"""The command line: typer's CliRunner for the logic, real subprocesses for the plumbing."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

import springnet
from springnet.cli import app

ROOT = Path(__file__).resolve().parent.parent
FIG = str(ROOT / "examples" / "fig-2-8.yaml")
BATCH = str(ROOT / "examples" / "batch.yaml")
runner = CliRunner()

BAD_BATCH = """\
name: good-1
mass: 1
springs: [[mass, ground, 100]]
---
name: bad
mass: 1
springs: [[mass, ground, -5]]
---
name: good-2
mass: 4
springs: [[mass, ground, 100]]
"""


def run(*args: str, stdin: str | None = None):  # noqa: ANN201
    return runner.invoke(app, list(args), input=stdin)


def test_solve_json_is_full_precision_and_complete() -> None:
    result = run("solve", FIG, "--format", "json")
    assert result.exit_code == 0, result.stderr
    (obj,) = json.loads(result.stdout)
    assert obj["keq"] == 1600.0 and obj["mass"] == 2.0
    assert obj["omega"] == (1600.0 / 2.0) ** 0.5
    assert obj["frequency"] == obj["omega"] / (2 * 3.141592653589793)
    assert obj["period"] == 2 * 3.141592653589793 / obj["omega"]
    assert obj["source"].endswith("fig-2-8.yaml#1")
    assert obj["method"] == "series-parallel"
    assert obj["steps"][0] == {"rule": "parallel", "springs": ["k3", "k4", "k5"], "result": "P1", "k": 1100.0}
    assert obj["unused"] == []
    assert result.stderr == ""


def test_ndjson_one_object_a_line() -> None:
    result = run("solve", BATCH, "-f", "ndjson")
    lines = result.stdout.splitlines()
    assert [json.loads(line)["name"] for line in lines] == ["single-spring", "two-in-series", "two-in-parallel"]


def test_csv_columns_and_full_precision() -> None:
    result = run("solve", BATCH, "-f", "csv")
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert list(rows[0]) == ["name", "source", "keq", "mass", "omega", "frequency", "period", "error"]
    assert float(rows[1]["keq"]) == 100.0
    assert float(rows[1]["omega"]) == (100.0 / 0.5) ** 0.5
    assert rows[1]["error"] == ""


def test_a_bad_system_fails_alone_with_exit_code_1() -> None:
    result = run("solve", "-", "-f", "json", stdin=BAD_BATCH)
    assert result.exit_code == 1
    good1, bad, good2 = json.loads(result.stdout)
    assert good1["keq"] == 100.0 and good2["omega"] == 5.0
    assert bad == {
        "name": "bad",
        "source": "<stdin>#2",
        "error": "<stdin>:7: springs[0].k: stiffness must be a positive finite number, got -5",
    }
    assert result.stderr == "<stdin>:7: springs[0].k: stiffness must be a positive finite number, got -5\n"


def test_csv_failure_row_has_only_name_source_and_error() -> None:
    result = run("solve", "-", "-f", "csv", stdin=BAD_BATCH)
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert rows[1] == {
        "name": "bad",
        "source": "<stdin>#2",
        "keq": "",
        "mass": "",
        "omega": "",
        "frequency": "",
        "period": "",
        "error": "<stdin>:7: springs[0].k: stiffness must be a positive finite number, got -5",
    }


def test_missing_file_fails_but_others_are_solved(tmp_path: Path) -> None:
    missing = str(tmp_path / "nope.yaml")
    result = run("solve", missing, FIG, "-f", "ndjson")
    assert result.exit_code == 1
    first, second = (json.loads(line) for line in result.stdout.splitlines())
    assert first == {"name": None, "source": missing, "error": f"{missing}: cannot read: no such file"}
    assert second["keq"] == 1600.0
    assert result.stderr == f"{missing}: cannot read: no such file\n"


def test_directory_and_non_utf8_files(tmp_path: Path) -> None:
    binary = tmp_path / "bin.yaml"
    binary.write_bytes(b"mass: 1\n\xff\xfe\n")
    result = run("solve", str(tmp_path), str(binary))
    assert result.exit_code == 1
    assert result.stderr.splitlines() == [
        f"{tmp_path}: cannot read: it is a directory",
        f"{binary}:2: not UTF-8 text: byte 0xFF (column 1)",
    ]


def test_table_shows_systems_and_steps_plainly_when_not_a_terminal() -> None:
    result = run("solve", FIG)
    assert result.exit_code == 0
    out = result.stdout
    assert "\x1b[" not in out  # no colour
    assert "─" not in out and "┃" not in out  # no box drawing
    for text in ("fig-2-8", "1600", "28.2843", "4.50158", "0.222144", "parallel", "k3, k4, k5", "S1", "P2"):
        assert text in out


def test_table_summarises_long_traces_unless_all_steps(tmp_path: Path) -> None:
    nodes = ["mass", *(f"n{i}" for i in range(1, 60)), "ground"]
    chain = "mass: 1\nsprings:\n" + "".join(f"  - [{a}, {b}, 10]\n" for a, b in zip(nodes, nodes[1:], strict=False))
    path = tmp_path / "chain.yaml"
    path.write_text(chain)
    short = run("solve", str(path)).stdout
    assert "… 19 more steps" in short
    full = run("solve", str(path), "--all-steps").stdout
    assert "more steps" not in full
    assert any(line.startswith("59  series") for line in full.splitlines())


def test_check_validates_without_solving() -> None:
    result = run("check", FIG, BATCH)
    assert result.exit_code == 0
    assert result.stdout.splitlines()[0].endswith("fig-2-8.yaml#1 fig-2-8: 5 springs")
    bad = run("check", "-", stdin=BAD_BATCH)
    assert bad.exit_code == 1
    assert bad.stderr == "<stdin>:7: springs[0].k: stiffness must be a positive finite number, got -5\n"
    # check reaches solve's verdict: a free mass, or one rigidly fixed, fails there too.
    for text in (
        "mass: 1\nsprings: [[a, ground, 1]]\n",
        "mass: 1\nsprings: [[mass, ground, rigid], [mass, ground, 2]]\n",
    ):
        checked, solved = run("check", "-", stdin=text), run("solve", "-", stdin=text)
        assert checked.exit_code == solved.exit_code == 1
        assert checked.stdout == "failed <stdin>#1 <stdin>#1\n"
        assert checked.stderr == solved.stderr


def test_dropped_springs_are_warned_of_and_strict_fails_them() -> None:
    text = "name: t\nmass: 2\nsprings:\n  - [ground, mass, 1000]\n  - [mass, grond, 500]\n  - [floor, mass, 300]\n"
    warning = (
        "<stdin>:1: warning: t: 2 springs carry no load and are left out: k2, k3; "
        "node 'grond' is not a support or the mass: did you mean 'ground'?; "
        "node 'floor' holds only k3: if it is fixed, list it in 'ground'\n"
    )
    solved = run("solve", "-", "-f", "json", stdin=text)
    assert solved.exit_code == 0 and solved.stderr == warning
    (obj,) = json.loads(solved.stdout)
    assert obj["keq"] == 1000.0 and obj["warnings"] == [warning.split("t: ", 1)[1].strip()]
    assert run("check", "-", stdin=text).stderr == warning
    strict = run("solve", "-", "--strict", "-f", "json", stdin=text)
    assert strict.exit_code == 1 and "error" in json.loads(strict.stdout)[0]
    assert strict.stderr.startswith("<stdin>:5: springs[1]: 2 springs carry no load") and strict.stderr.endswith(
        "(--strict)\n"
    )
    assert run("check", "-", "--strict", stdin=text).exit_code == 1
    assert run(
        "solve", "-", "-j", "2", "-f", "ndjson", stdin=text + "---\n" + text
    ).stderr == warning + warning.replace(":1:", ":8:")
    clean = run("solve", FIG, "-f", "json")
    assert clean.stderr == "" and "warnings" not in json.loads(clean.stdout)[0]


def test_usage_errors_exit_2() -> None:
    assert run("solve", FIG, "--format", "xml").exit_code == 2
    assert run("solve", FIG, "--no-such-option").exit_code == 2
    assert run("frobnicate").exit_code == 2


def test_version_and_help() -> None:
    assert run("--version").stdout == f"springnet {springnet.__version__}\n"
    for command in ([], *([c] for c in ("solve", "check", "response", "draw", "plot", "sweep", "design", "schema"))):
        result = run(*command, "--help")
        assert result.exit_code == 0
        assert "Example: springnet" in result.stdout


# Real processes: the installed script, pipes and exit codes as a shell sees them.

SCRIPT = Path(sys.executable).parent / "springnet"


def shell(*args: str, stdin: str = "") -> subprocess.CompletedProcess[str]:
    return subprocess.run(args, input=stdin, capture_output=True, text=True, timeout=60, cwd=ROOT)


@pytest.mark.slow
def test_installed_script_reads_stdin_and_writes_json() -> None:
    done = shell(str(SCRIPT), "solve", "--format", "json", stdin=Path(FIG).read_text())
    assert done.returncode == 0 and done.stderr == ""
    assert json.loads(done.stdout)[0]["keq"] == 1600.0


@pytest.mark.slow
def test_installed_script_exit_codes_and_stderr() -> None:
    done = shell(str(SCRIPT), "solve", "-", "-f", "ndjson", stdin=BAD_BATCH)
    assert done.returncode == 1
    assert [json.loads(line)["name"] for line in done.stdout.splitlines()] == ["good-1", "bad", "good-2"]
    assert done.stderr == "<stdin>:7: springs[0].k: stiffness must be a positive finite number, got -5\n"
    assert shell(str(SCRIPT), "solve", "--format", "nope", FIG).returncode == 2
    assert "Traceback" not in done.stderr


@pytest.mark.slow
def test_python_dash_m_works_like_the_script() -> None:
    a = shell(sys.executable, "-m", "springnet", "solve", FIG, "-f", "csv")
    b = shell(str(SCRIPT), "solve", FIG, "-f", "csv")
    assert a.returncode == b.returncode == 0
    assert a.stdout == b.stdout


@pytest.mark.slow
def test_no_input_on_a_terminal_is_a_usage_error() -> None:
    # With stdin closed (not a pipe with data, not a terminal) springnet reads it as empty.
    done = subprocess.run([str(SCRIPT), "solve"], stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=60)
    assert done.returncode == 1
    assert done.stderr == "<stdin>: no system found: the file holds no YAML document\n"


BRIDGE = str(ROOT / "examples" / "bridge.yaml")


def test_loads_sensitivity_and_formula_in_json() -> None:
    result = run("solve", BRIDGE, "--loads", "--formula", "-f", "json")
    assert result.exit_code == 0, result.stderr
    (obj,) = json.loads(result.stdout)
    assert obj["method"] == "nodal" and obj["steps"][-1]["rule"] == "nodal"
    assert obj["force"] == 10.0 and obj["displacement"] == 10.0 / obj["keq"]
    assert [s["name"] for s in obj["springs"]] == ["k1", "k2", "k3", "k4", "k5"]
    assert set(obj["springs"][0]) == {"name", "between", "k", "deflection", "force", "energy", "energy_share"}
    assert obj["springs"][0]["between"] == ["mass", "top"]
    assert set(obj["sensitivity"]) == {"k1", "k2", "k3", "k4", "k5"}
    assert obj["formula"].startswith("(k1*k2*k4 + ")


def test_sensitivity_alone_and_no_extras_by_default() -> None:
    (obj,) = json.loads(run("solve", BRIDGE, "--sensitivity", "-f", "json").stdout)
    assert "sensitivity" in obj and "springs" not in obj and "formula" not in obj
    (plain,) = json.loads(run("solve", BRIDGE, "-f", "json").stdout)
    assert not {"sensitivity", "springs", "formula", "force"} & set(plain)


def test_method_option() -> None:
    rules_only = run("solve", BRIDGE, "--method", "series-parallel", "-f", "json")
    assert rules_only.exit_code == 1
    assert "the network is not series-parallel" in json.loads(rules_only.stdout)[0]["error"]
    (nodal,) = json.loads(run("solve", FIG, "--method", "nodal", "-f", "json").stdout)
    assert nodal["method"] == "nodal" and abs(nodal["keq"] - 1600.0) < 1e-9


def test_tables_for_loads_and_influence() -> None:
    out = run("solve", BRIDGE, "--loads", "--formula").stdout
    for text in ("static loads (10 N at the mass", "springs by influence on f", "keq = (k1*k2*k4", "mass → top"):
        assert text in out


@pytest.mark.slow
def test_a_closed_pipe_ends_quietly(tmp_path: Path) -> None:
    many = tmp_path / "many.yaml"
    many.write_text("".join(f"---\nmass: 1\nsprings: [[mass, ground, {i}]]\n" for i in range(1, 5001)))
    done = subprocess.run(
        ["bash", "-c", f"'{SCRIPT}' solve '{many}' -f ndjson | head -1; echo \"${{PIPESTATUS[0]}}\""],
        capture_output=True,
        text=True,
        timeout=60,
    )
    first, code = done.stdout.splitlines()
    assert json.loads(first)["keq"] == 1.0
    assert code == "141" and done.stderr == ""


DAMPED = str(ROOT / "examples" / "damped.yaml")


def test_response_csv_json_and_exit_codes() -> None:
    result = run("response", DAMPED, "--duration", "1", "--points", "11")
    assert result.exit_code == 0, result.stderr
    rows = list(csv.DictReader(io.StringIO(result.stdout)))
    assert list(rows[0]) == ["name", "node", "t", "x", "v", "a"]
    assert len(rows) == 33 and rows[0]["name"] == "underdamped" and float(rows[10]["t"]) == 1.0
    assert float(rows[0]["x"]) == 0.01 and float(rows[0]["v"]) == 0.0
    (first, *_) = json.loads(run("response", DAMPED, "--points", "5", "-f", "json").stdout)
    assert set(first) == {"name", "source", "motion", "t", "x", "v", "a"} and len(first["x"]) == 5
    assert first["t"][-1] == pytest.approx(5 * 2 * 3.141592653589793 / 20)  # five natural periods
    lines = run("response", DAMPED, "--points", "3", "-f", "ndjson").stdout.splitlines()
    assert [json.loads(line)["name"] for line in lines] == ["underdamped", "critically-damped", "overdamped"]
    table = run("response", DAMPED, "--points", "3", "-f", "table").stdout
    assert "underdamped: free motion" in table and "x (m)" in table


def test_response_without_initial_conditions_fails_that_system() -> None:
    result = run("response", FIG, DAMPED, "--points", "2")
    assert result.exit_code == 1
    assert result.stderr.endswith(
        "fig-2-8.yaml:4: initial: no initial conditions to start the motion from: give 'initial: {x0: ..., v0: ...}'\n"
    )
    assert len(result.stdout.splitlines()) == 1 + 3 * 2
    assert run("response", DAMPED, "--points", "1").exit_code == 2  # a usage error


def test_kinds_in_the_json_and_the_table() -> None:
    objects = json.loads(
        run(
            "solve", str(ROOT / "examples" / "pendulum.yaml"), str(ROOT / "examples" / "torsional.yaml"), "-f", "json"
        ).stdout
    )
    assert [o["kind"] for o in objects] == ["pendulum", "compound", "torsional", "torsional"]
    assert {"period_at_amplitude", "amplitude", "phase", "length", "gravity"} <= set(objects[0])
    assert {"inertia_pivot", "center_of_percussion", "radius_of_gyration"} <= set(objects[1])
    assert objects[3]["regime"] == "underdamped" and "inertia" in objects[3]
    table = run("solve", DAMPED).stdout
    for text in ("damping", "critically damped", "overdamped", "free motion from x0, v0", "δ static (m)"):
        assert text in table


def test_response_duration_must_be_finite() -> None:
    for command in ("response", "plot"):
        for bad in ("nan", "inf"):
            result = runner.invoke(app, [command, DAMPED, "--duration", bad], env={"COLUMNS": "200"})
            assert result.exit_code == 2 and result.stdout == ""
            usage, helped, top, message, bottom = result.stderr.splitlines()
            assert usage == f"Usage: springnet {command} [OPTIONS] [FILE...]"
            assert helped == f"Try 'springnet {command} --help' for help."
            assert top.startswith("╭─ Error ─") and bottom.startswith("╰─")
            assert (
                message.strip("│ ") == f"Invalid value for '--duration': must be a finite number of seconds, got {bad}"
            )


def test_check_names_the_kind_of_pendulum() -> None:
    out = run("check", str(ROOT / "examples" / "pendulum.yaml")).stdout.splitlines()
    assert out[0].endswith("one-metre-pendulum: simple pendulum")
    assert out[1].endswith("rod-pivoted-at-its-end: compound pendulum")


@pytest.mark.slow
def test_ctrl_c_ends_with_130_and_no_traceback(tmp_path: Path) -> None:
    import signal

    many = tmp_path / "many.yaml"
    many.write_text("".join(f"---\nmass: 1\nsprings: [[mass, a, {i}], [a, ground, 5]]\n" for i in range(1, 40001)))
    process = subprocess.Popen(
        [str(SCRIPT), "solve", str(many), "-f", "ndjson"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    assert process.stdout is not None
    process.stdout.readline()  # it is under way
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130
    assert "Traceback" not in err


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_the_progress_display_changes_nothing_on_stdout(monkeypatch: pytest.MonkeyPatch, jobs: str) -> None:
    """With the display on (as on a terminal) and shown at once, the results are the same."""
    import springnet.cli.inputs as inputs
    import springnet.cli.solve as solving
    from springnet.render import ProgressCount

    seen: list[str] = []

    class Watched(ProgressCount):
        def doing(self, what: str) -> None:
            seen.append(what)
            super().doing(what)

    plain = run("solve", BATCH, FIG, "-", "-f", "ndjson", "-j", jobs, stdin=BAD_BATCH)
    monkeypatch.setattr(solving, "shows_progress", lambda out: True)
    monkeypatch.setattr(solving, "PROGRESS_AFTER", 0.0)
    monkeypatch.setattr(solving, "ProgressCount", Watched)
    shown = run("solve", BATCH, FIG, "-", "-f", "ndjson", "-j", jobs, stdin=BAD_BATCH)
    assert (shown.exit_code, shown.stdout) == (plain.exit_code, plain.stdout) == (1, plain.stdout)
    if jobs == "1":  # one process: what is being read and solved is named
        assert f"reading {FIG}" in seen and "solving <stdin>#3 (1 spring)" in seen
    assert inputs.size_of([BATCH, FIG]) == Path(BATCH).stat().st_size + Path(FIG).stat().st_size
    assert inputs.size_of([BATCH, "-"]) is None  # a pipe's length is not known


def test_progress_is_shown_only_on_a_terminal_that_results_do_not_use(monkeypatch: pytest.MonkeyPatch) -> None:
    import springnet.cli.report as cli

    class Stream(io.StringIO):
        def __init__(self, tty: bool) -> None:
            super().__init__()
            self.tty = tty

        def isatty(self) -> bool:
            return self.tty

    for stderr, stdout, shown in [(True, False, True), (True, True, False), (False, False, False)]:
        monkeypatch.setattr(sys, "stderr", Stream(stderr))
        assert cli.shows_progress(Stream(stdout)) is shown


def test_a_byte_that_is_not_utf8_fails_its_document_alone_on_every_path(tmp_path: Path) -> None:
    path = tmp_path / "b.yaml"
    path.write_bytes(b"mass: 1\nsprings: [[mass, ground, 4]]\n---\nmass: 1\nsprings: [[mass, gr\xffound, 4]]\n")
    for jobs in ("1", "2"):
        result = run("solve", str(path), "-f", "ndjson", "-j", jobs)
        assert result.exit_code == 1
        assert [json.loads(line).get("omega") for line in result.stdout.splitlines()] == [2.0, None]
        assert result.stderr == f"{path}:5: not UTF-8 text: byte 0xFF (column 20)\n"


def test_a_closed_stdin_is_a_clear_error() -> None:
    done = subprocess.run(
        [str(SCRIPT), "check", "-"],
        stdin=subprocess.DEVNULL,
        capture_output=True,
        text=True,
        timeout=60,
        close_fds=True,
    )
    assert done.returncode == 1
    closed = subprocess.run(
        f"{SCRIPT} check - <&-",
        shell=True,
        capture_output=True,
        text=True,
        timeout=60,  # noqa: S602
    )
    assert closed.returncode == 1
    assert closed.stderr == "<stdin>: cannot read: standard input is closed\n"


def test_check_counts_in_words() -> None:
    result = run("check", "-", stdin="mass: 1\nsprings: [[mass, ground, 1]]\ndampers: [[mass, ground, 2]]\n")
    assert result.stdout == "ok <stdin>#1 <stdin>#1: 1 spring, 1 damper\n"


@pytest.mark.parametrize(
    ("module", "command", "message"),
    [
        (
            "sympy",
            ["solve", FIG, "--formula"],
            "springnet: --formula needs sympy, which is not installed: pip install 'springnet[formula]'\n",
        ),
        (
            "matplotlib",
            ["draw", FIG, "-o", "x.svg"],
            "springnet: pictures need matplotlib, which is not installed: pip install 'springnet[plot]'\n",
        ),
    ],
)
def test_a_missing_extra_says_how_to_install_it(
    module: str, command: list[str], message: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, module, None)  # as if it were not installed
    done = CliRunner().invoke(springnet.cli.app, command)
    assert done.exit_code == 1 and done.stderr == message and done.stdout == ""
