"""springnet in a shell: closed and broken streams, version and completion, literal names,
narrow terminals. Each case runs the installed script, as a user's shell would."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = Path(sys.executable).parent / "springnet"
FIG = str(ROOT / "examples" / "fig-2-8.yaml")
BATCH = str(ROOT / "examples" / "batch.yaml")

pytestmark = pytest.mark.slow


def bash(line: str, **env: str) -> subprocess.CompletedProcess[str]:
    """``line`` in bash with pipefail, ``springnet`` being the installed script."""
    full = {"PATH": f"{SCRIPT.parent}:/usr/bin:/bin", "HOME": "/tmp", **env}
    return subprocess.run(
        ["bash", "-o", "pipefail", "-c", line.replace("springnet", str(SCRIPT))],
        capture_output=True,
        text=True,
        timeout=60,
        env=full,
    )


@pytest.mark.parametrize(
    "command", ["--help", "schema", f"solve {BATCH}", f"solve {BATCH} -f json", f"solve {BATCH} -j 2 -f ndjson"]
)
def test_a_reader_that_goes_ends_every_command_quietly_with_141(command: str) -> None:
    # Enough output that the pipe fills after head has gone.
    many = " ".join([BATCH] * 400) if "solve" in command else ""
    done = bash(f"springnet {command} {many} | head -c 1")
    assert done.returncode == 141 and done.stderr == ""


def test_closed_standard_streams() -> None:
    closed_err = bash(f"springnet solve {FIG} -f csv 2>&-")
    assert closed_err.returncode == 0 and closed_err.stdout.startswith("name,source,keq")
    closed_out = bash(f"springnet solve {FIG} >&-")
    assert closed_out.returncode == 1
    assert closed_out.stderr == "springnet: cannot write the results: standard output is closed\n"
    to_file = bash(f"springnet solve {FIG} -f json -o /dev/null >&-")
    assert to_file.returncode == 0


def test_version_and_completion() -> None:
    assert bash("springnet -V").stdout == bash("springnet --version").stdout != ""
    shown = bash("springnet --show-completion bash", SHELL="/bin/bash")
    assert shown.returncode == 0 and "_springnet_completion" in shown.stdout


def test_names_are_printed_as_written_never_as_markup(tmp_path: Path) -> None:
    for name in ("[/]", "[red]x[/red]", "[bold"):
        path = tmp_path / "m.yaml"
        path.write_text(f'name: "{name}"\nmass: 1\nsprings: [[mass, ground, 1]]\n')
        done = bash(f"springnet solve {path}", FORCE_COLOR="1", COLUMNS="100")
        assert done.returncode == 0 and done.stderr == ""
        assert name in done.stdout


def test_a_narrow_terminal_gets_blocks_not_cut_numbers() -> None:
    wide = bash(f"springnet solve {ROOT / 'examples' / 'damped.yaml'}", FORCE_COLOR="1", COLUMNS="200", NO_COLOR="1")
    narrow = bash(f"springnet solve {ROOT / 'examples' / 'damped.yaml'}", FORCE_COLOR="1", COLUMNS="60", NO_COLOR="1")
    assert "…" not in narrow.stdout and "\x1b[3" not in narrow.stdout  # nothing cut; NO_COLOR: no colours
    assert "  δ static (m)  0.0245166" in narrow.stdout
    plain = re.sub(r"\x1b\[[0-9;]*m", "", narrow.stdout)  # bold stays under NO_COLOR
    assert max(len(line) for line in plain.splitlines()) <= 60, plain
    assert "0.0245166" in wide.stdout and "…" not in wide.stdout


def test_python_warnings_never_reach_stderr(tmp_path: Path) -> None:
    done = bash(f"springnet solve {FIG} -f json", PYTHONWARNINGS="always")
    assert done.returncode == 0 and done.stderr == ""


def test_failed_systems_are_in_the_table_with_their_error_and_nothing_is_cut(tmp_path: Path) -> None:
    path = tmp_path / "mixed-with-a-rather-long-file-name.yaml"
    path.write_text(
        "name: good\nmass: 1\nsprings: [[mass, ground, 1]]\n---\nname: bad\nmass: -1\nsprings: [[mass, ground, 1]]\n"
    )
    error = f"{path}:6: mass: mass must be a positive finite number, got -1"
    plain = bash(f"springnet solve {path}")
    assert plain.returncode == 1 and plain.stderr == error + "\n"
    assert "failed\nname  source" in plain.stdout and error in plain.stdout
    drawn = bash(f"springnet solve {path}", FORCE_COLOR="1", NO_COLOR="1", COLUMNS="80")
    flat = re.sub(r"\x1b\[[0-9;]*m", "", drawn.stdout)
    assert "…" not in flat and "0.159155" in flat
    assert error.replace(" ", "") in re.sub(r"\s", "", flat)  # wrapped, never cut
