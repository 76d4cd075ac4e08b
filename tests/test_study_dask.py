"""Studies and batches on a real Dask cluster: a scheduler and workers started here, on
127.0.0.1, with the ``dask scheduler`` and ``dask worker`` commands. Oracle: the same run in
one process, byte for byte; and a worker killed mid-run loses no result."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

pytest.importorskip("distributed")

from springnet import study  # noqa: E402
from springnet.cli import app  # noqa: E402
from springnet.cluster import connected, study_partitions  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
DASK = str(Path(sys.executable).parent / "dask")
ENV = {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
runner = CliRunner()


class Cluster:
    def __init__(self, folder: Path) -> None:
        self.file = folder / "scheduler.json"
        self.folder = folder
        self.scheduler = subprocess.Popen(
            [
                DASK,
                "scheduler",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
                "--dashboard-address",
                "127.0.0.1:0",
                "--scheduler-file",
                str(self.file),
            ],
            env=ENV,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        deadline = time.monotonic() + 60
        while not (self.file.exists() and self.file.stat().st_size):
            assert time.monotonic() < deadline and self.scheduler.poll() is None, "the scheduler did not start"
            time.sleep(0.1)
        time.sleep(0.2)
        self.address = json.loads(self.file.read_text())["address"]
        self.workers: list[subprocess.Popen[bytes]] = []

    def add_worker(self) -> subprocess.Popen[bytes]:
        worker = subprocess.Popen(
            [
                DASK,
                "worker",
                self.address,
                "--nthreads",
                "1",
                "--no-nanny",
                "--no-dashboard",
                "--local-directory",
                str(self.folder),
            ],
            env=ENV,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        self.workers.append(worker)
        return worker

    def alive(self) -> list[subprocess.Popen[bytes]]:
        return [w for w in self.workers if w.poll() is None]

    def wait_for(self, count: int) -> None:
        from distributed import Client

        with Client(self.address, timeout=30, set_as_default=False) as client:
            client.wait_for_workers(count, timeout=60)

    def stop(self) -> None:
        for process in [*self.workers, self.scheduler]:
            if process.poll() is None:
                process.terminate()
        for process in [*self.workers, self.scheduler]:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Cluster]:
    running = Cluster(tmp_path_factory.mktemp("dask"))
    try:
        running.add_worker()
        running.add_worker()
        running.wait_for(2)
        yield running
    finally:
        running.stop()


@pytest.fixture
def two_workers(cluster: Cluster) -> Cluster:
    while len(cluster.alive()) < 2:
        cluster.add_worker()
    cluster.wait_for(2)
    return cluster


STUDY = [
    "study",
    "examples/tolerances.yaml",
    "-n",
    "150000",
    "--seed",
    "5",
    "-f",
    "json",
    "--limit",
    "frequency>=12 Hz",
]


def test_a_study_on_the_cluster_is_the_local_study_byte_for_byte(two_workers: Cluster) -> None:
    local = runner.invoke(app, STUDY)
    assert local.exit_code == 0, local.stderr
    for where in (two_workers.address, str(two_workers.file)):
        remote = runner.invoke(app, [*STUDY, "--scheduler", where])
        assert remote.exit_code == 0, remote.stderr
        assert remote.stdout == local.stdout and remote.stderr == ""
    (obj,) = json.loads(local.stdout)
    assert obj["samples"] == 150000 and obj["evaluation"] == "vectorised"


def test_local_processes_give_the_same_bytes() -> None:
    args = [
        "study",
        "examples/fig-2-8.yaml",
        "--vary",
        "k1=normal(1000, 5%)",
        "-n",
        "40000",
        "--seed",
        "2",
        "-f",
        "csv",
    ]
    local = runner.invoke(app, args)
    spread = runner.invoke(app, [*args, "--scheduler", "processes"])
    assert spread.exit_code == 0, spread.stderr
    assert spread.stdout == local.stdout


def test_a_batch_solved_on_the_cluster_comes_back_in_input_order(two_workers: Cluster, tmp_path: Path) -> None:
    path = tmp_path / "big.ndjson"
    lines = []
    for i in range(1500):
        k = 100 + i % 50
        lines.append(
            json.dumps(
                {
                    "name": f"s{i}",
                    "mass": 1 + i % 7,
                    "springs": [["ground", "a", k], ["a", "mass", k], ["ground", "mass", 2 * k]],
                }
            )
        )
    lines.insert(700, '{"name": "bad", "mass": -1, "springs": [["ground", "mass", 1]]}')
    path.write_text("\n".join(lines) + "\n")
    for fmt in ("ndjson", "csv", "table"):
        local = runner.invoke(app, ["solve", str(path), "--format", fmt])
        remote = runner.invoke(app, ["solve", str(path), "--format", fmt, "--scheduler", two_workers.address])
        assert remote.exit_code == local.exit_code == 1  # the one bad system
        assert remote.stdout == local.stdout and remote.stderr == local.stderr


def test_a_worker_killed_mid_run_loses_no_result(two_workers: Cluster) -> None:
    # A compound pendulum's r has no vectorised path: each sample is built again from the
    # input, so that each partition takes a while (a tenth of a second or so).
    text = "name: rod\nkind: compound\nmass: 3\npivot_to_cm: 0.5\ninertia_cm: 0.25\n"
    spec = study.spec_of(
        text,
        {"pivot_to_cm": "uniform(0.3, 0.6)", "mass": "normal(3, 2%)"},
        samples=24 * 1500,
        seed=8,
        partition_size=1500,
    )
    expected = study.run(spec)
    victim = two_workers.alive()[0]
    seen: list[int] = []
    with connected(two_workers.address) as client:

        def on_cluster(spec: Any, indices: list[int]) -> Iterator[Any]:
            for part in study_partitions(client, spec, indices):
                seen.append(part.index)
                if len(seen) == 3:
                    victim.send_signal(signal.SIGKILL)
                    victim.wait(timeout=10)
                yield part

        got = study.run(spec, mapper=on_cluster)
        assert len(client.scheduler_info()["workers"]) == 1  # it was lost, and the other did its work
    assert victim.returncode == -signal.SIGKILL
    assert sorted(seen) == list(range(24))
    assert got == expected
    assert all(got.values[q].tobytes() == expected.values[q].tobytes() for q in expected.values)
