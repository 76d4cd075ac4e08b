"""Every file springnet writes: atomically for regular files, directly for devices and pipes,
never over an input, and a clean message (the old file intact) when it cannot be written."""

from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from springnet.cli import app
from springnet.cli.files import PerSystem

ROOT = Path(__file__).resolve().parent.parent
FIG = str(ROOT / "examples" / "fig-2-8.yaml")
SCRIPT = Path(sys.executable).parent / "springnet"
runner = CliRunner()


def test_a_device_is_written_directly_never_replaced() -> None:
    done = runner.invoke(app, ["solve", FIG, "-f", "json", "-o", "/dev/null"])
    assert done.exit_code == 0 and stat.S_ISCHR(os.stat("/dev/null").st_mode)


def test_a_fifo_is_written_directly(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[bytes] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_bytes()))
    reader.start()
    done = runner.invoke(app, ["solve", FIG, "-f", "csv", "-o", str(fifo)])
    reader.join(10)
    assert done.exit_code == 0 and got[0].startswith(b"name,source,keq") and stat.S_ISFIFO(os.stat(fifo).st_mode)


def test_a_regular_file_keeps_its_mode_and_a_new_one_follows_the_umask(tmp_path: Path) -> None:
    old = tmp_path / "old.json"
    old.write_text("x")
    old.chmod(0o604)
    assert runner.invoke(app, ["solve", FIG, "-f", "json", "-o", str(old)]).exit_code == 0
    assert stat.S_IMODE(old.stat().st_mode) == 0o604 and old.read_text().startswith("[")
    mask = os.umask(0o027)
    try:
        assert runner.invoke(app, ["solve", FIG, "-f", "json", "-o", str(tmp_path / "new.json")]).exit_code == 0
    finally:
        os.umask(mask)
    assert stat.S_IMODE((tmp_path / "new.json").stat().st_mode) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["new.json", "old.json"]  # no temporary file left


@pytest.mark.parametrize(
    ("target", "reason"),
    [
        ("/dev/full", "No space left on device"),
        ("{tmp}/no/such/folder/out.json", "No such file or directory"),
        ("{tmp}/" + "n" * 300 + ".json", "File name too long"),
    ],
)
def test_a_file_that_cannot_be_written_is_one_line_and_exit_1(tmp_path: Path, target: str, reason: str) -> None:
    path = target.format(tmp=tmp_path)
    done = runner.invoke(app, ["solve", FIG, "-f", "json", "-o", path])
    assert done.exit_code == 1 and done.stderr == f"springnet: cannot write {path}: {reason}\n"
    assert list(tmp_path.iterdir()) == []


def test_an_input_is_never_written_over(tmp_path: Path) -> None:
    source = tmp_path / "in.yaml"
    source.write_text(Path(FIG).read_text())
    link = tmp_path / "link.yaml"
    link.symlink_to(source)
    for output in (source, link):
        done = runner.invoke(app, ["solve", str(source), "-o", str(output)])
        assert done.exit_code == 2 and "is one of the inputs: refusing to write over it" in done.stderr
    assert source.read_text() == Path(FIG).read_text()


def test_per_system_names_never_collide() -> None:
    names = PerSystem("out/response.png")
    assert [names.name(n) for n in ("a b", "a_b", "a/b", "A_B", "")] == [
        "out/response-a_b.png",
        "out/response-a_b-2.png",
        "out/response-a_b-3.png",
        "out/response-A_B-4.png",
        "out/response-_.png",
    ]


@pytest.mark.slow
@pytest.mark.parametrize("number", [signal.SIGTERM, signal.SIGHUP])
def test_sigterm_and_sighup_remove_the_temporary_file(tmp_path: Path, number: int) -> None:
    out = tmp_path / "out.ndjson"
    out.write_text("previous\n")
    process = subprocess.Popen(
        [str(SCRIPT), "solve", "-", "-f", "ndjson", "-o", str(out)], stdin=subprocess.PIPE, stderr=subprocess.PIPE
    )
    assert process.stdin is not None
    process.stdin.write(Path(FIG).read_bytes() + b"---\n")
    process.stdin.flush()
    deadline = time.monotonic() + 20
    while not list(tmp_path.glob(".springnet-*.tmp")) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert list(tmp_path.glob(".springnet-*.tmp")), "the temporary file never appeared"
    process.send_signal(number)
    process.wait(20)
    assert process.returncode == -number
    assert out.read_text() == "previous\n" and not list(tmp_path.glob(".springnet-*.tmp"))
