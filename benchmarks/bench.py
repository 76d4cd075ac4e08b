"""springnet's speed, end to end, against the issue's targets.

    python benchmarks/bench.py            # all cases, best of 5 runs each
    python benchmarks/bench.py --quick    # best of 2
    python benchmarks/bench.py --heavy    # and the 10^6-spring and 10^5-system cases (minutes)
    python benchmarks/bench.py --huge     # once: a 10^7-spring network (needs 6 GB of free memory)
    python benchmarks/bench.py --only frf # the cases of one command (or whose label has the text)

Writes its generated inputs to benchmarks/data/ (not committed). Each case runs the
installed ``springnet`` in a fresh process, as a user would, and reports the best wall time
and the peak memory. In-process figures split the big cases into their stages.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"
ROOT = HERE.parent
SCRIPT = Path(sys.executable).parent / "springnet"


def write_parallel_chains(path: Path, branches: int, length: int, *, compact: bool = False) -> int:
    """``branches`` chains of ``length`` springs each, side by side between mass and ground;
    each spring as ``{name, between, k}``, or ``[a, b, k]`` when ``compact``."""
    lines = ["name: chains", "mass: 10.0", "springs:"]
    n = 0
    for b in range(branches):
        prev = "mass"
        for i in range(length):
            nxt = "ground" if i == length - 1 else f"b{b}n{i}"
            n += 1
            k = 1000.0 + (n % 97)
            spring = f"[{prev}, {nxt}, {k}]" if compact else f"{{name: k{n}, between: [{prev}, {nxt}], k: {k}}}"
            lines.append(f"  - {spring}")
            prev = nxt
    path.write_text("\n".join(lines) + "\n")
    return n


def write_random_sp(path: Path, springs: int, seed: int = 1) -> int:
    """A random series-parallel network of ``springs`` springs as ``[a, b, k]``: from one
    spring mass–ground, a spring chosen at random is split in two in series or doubled in
    parallel, again and again; then the springs are shuffled."""
    rng = random.Random(seed)
    ends = [("mass", "ground")]
    nodes = 0
    while len(ends) < springs:
        i = rng.randrange(len(ends))
        a, b = ends[i]
        if rng.random() < 0.5:
            nodes += 1
            middle = f"n{nodes}"
            ends[i] = (a, middle)
            ends.append((middle, b))
        else:
            ends.append((a, b))
    rng.shuffle(ends)
    lines = ["name: random-sp", "mass: 10.0", "springs:"]
    lines += [f"  - [{a}, {b}, {100.0 + rng.randrange(10000) / 8}]" for a, b in ends]
    path.write_text("\n".join(lines) + "\n")
    return springs


def write_grid(path: Path, side: int) -> int:
    """A side × side grid of springs (not series-parallel): mass at one corner, ground opposite."""

    def node(i: int, j: int) -> str:
        if (i, j) == (0, 0):
            return "mass"
        return "ground" if (i, j) == (side - 1, side - 1) else f"n{i}_{j}"

    lines = ["name: grid", "mass: 10.0", "springs:"]
    n = 0
    for i in range(side):
        for j in range(side):
            for di, dj in ((0, 1), (1, 0)):
                if i + di < side and j + dj < side:
                    n += 1
                    lines.append(f"  - [{node(i, j)}, {node(i + di, j + dj)}, {1000.0 + n % 89}]")
    path.write_text("\n".join(lines) + "\n")
    return n


def write_mass_chain(path: Path, masses: int) -> int:
    """A fixed–free chain: ground – m1 – m2 – … – mN, a spring between each pair."""
    names = [f"m{i}" for i in range(1, masses + 1)]
    lines = ["name: chain", "masses:"]
    lines += [f"  {n}: {1.0 + (i % 5) * 0.25}" for i, n in enumerate(names)]
    lines.append("springs:")
    prev = "ground"
    for i, n in enumerate(names):
        lines.append(f"  - [{prev}, {n}, {1000.0 + i % 89}]")
        prev = n
    path.write_text("\n".join(lines) + "\n")
    return masses


def write_mass_grid(path: Path, side: int) -> int:
    """A side × side grid of springs with a mass at every node, held at one corner's spring."""
    lines = ["name: mass-grid", "masses:"]
    lines += [f"  n{i}_{j}: 1.0" for i in range(side) for j in range(side)]
    lines += ["springs:", "  - [ground, n0_0, 1000.0]"]
    for i in range(side):
        for j in range(side):
            for di, dj in ((0, 1), (1, 0)):
                if i + di < side and j + dj < side:
                    lines.append(f"  - [n{i}_{j}, n{i + di}_{j + dj}, 1000.0]")
    path.write_text("\n".join(lines) + "\n")
    return side * side


def calibration() -> float:
    """Seconds for a 10^7-step Python loop: how fast this machine is running just now.

    Shared machines vary (this one by 2x in an hour); compare figures by this.
    """
    start = time.perf_counter()
    x = 0
    for i in range(10_000_000):
        x += i
    return time.perf_counter() - start


def first_result(path: Path) -> tuple[float, float]:
    """(seconds to the first NDJSON line, seconds to the end) with ``path`` on stdin."""
    start = time.perf_counter()
    with path.open("rb") as stdin:
        proc = subprocess.Popen(
            [str(SCRIPT), "solve", "-", "-f", "ndjson"], stdin=stdin, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL
        )
        assert proc.stdout is not None
        proc.stdout.readline()
        first = time.perf_counter() - start
        proc.stdout.read()
        proc.wait()
    return first, time.perf_counter() - start


def write_batch(path: Path, systems: int) -> int:
    """``systems`` documents of 8 springs each: a small series-parallel network."""
    docs = []
    for s in range(systems):
        k = 100.0 + s % 50
        docs.append(
            f"name: sys{s}\nmass: {1.0 + s % 7}\nground: [top, bottom]\nsprings:\n"
            f"  - [top, a, {k}]\n  - [a, mass, {k}]\n  - [top, mass, {2 * k}]\n  - [a, b, 50]\n"
            f"  - [b, mass, 50]\n  - [mass, bottom, {k}]\n  - [mass, c, 30]\n  - [c, bottom, 30]\n"
        )
    path.write_text("---\n".join(docs))
    return systems * 8


def timed(cmd: list[str], repeat: int) -> tuple[float, float]:
    """(best wall seconds, peak RSS MiB) of ``cmd`` over ``repeat`` runs."""
    best = float("inf")
    peak = 0.0
    probe = (
        "import resource, subprocess, sys, time\n"
        "t = time.perf_counter()\n"
        "subprocess.run(sys.argv[1:], stdout=subprocess.DEVNULL, check=False)\n"
        "print(time.perf_counter() - t, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"
    )
    for _ in range(repeat):
        out = subprocess.run([sys.executable, "-c", probe, *cmd], capture_output=True, text=True, check=True).stdout
        seconds, rss_kb = out.split()
        best = min(best, float(seconds))
        peak = max(peak, int(rss_kb) / 1024)
    return best, peak


def parse_floor(path: Path, repeat: int) -> float:
    """The floor of a YAML → JSON solve: yaml-rs reading the file, in a fresh process."""
    code = "import sys, yaml_rs; yaml_rs.loads(open(sys.argv[1]).read())"
    return timed([sys.executable, "-c", code, str(path)], repeat)[0]


def sparse_floor(side: int, repeat: int) -> float:
    """The floor of a grid's nodal solve: its grounded Laplacian assembled from arrays and
    factored as springnet factors it (CHOLMOD's Cholesky where cvxopt is installed, else
    SuperLU with the ordering springnet uses), one solve; best of ``repeat``."""
    import numpy as np

    from springnet import nodal

    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        n = side * side
        index = np.arange(n).reshape(side, side)
        iu = np.concatenate([index[:, :-1].ravel(), index[:-1, :].ravel()])
        iv = np.concatenate([index[:, 1:].ravel(), index[1:, :].ravel()])
        w = 1000.0 + np.arange(len(iu)) % 89
        iu, iv = np.where(iu == n - 1, -1, iu), np.where(iv == n - 1, -1, iv)  # the ground: the last node
        solve = nodal._cholesky(n - 1, iu, iv, w) or nodal._superlu(n - 1, iu, iv, w)
        force = np.zeros(n - 1)
        force[0] = 1.0
        solve(force)
        best = min(best, time.perf_counter() - start)
    return best


def crossover() -> None:
    """The walk against the array engine, in process, at sizes around the threshold."""
    import springnet
    from springnet import engine
    from springnet import reduce as walk

    engine.reduce_arrays(springnet.System("warm", 1.0, (springnet.Spring("k1", "mass", "ground", 1.0),)), "auto")
    print(f"{'springs':>8}  {'walk s':>8}  {'engine s':>8}  (random series-parallel, best of 5)")
    for n in (1000, 2000, 5000, 10_000, 20_000, 50_000, 100_000):
        path = DATA / f"sp-{n}.yaml"
        write_random_sp(path, n, seed=n)
        (system,) = springnet.load(path.read_text(), str(path))
        row = []
        for run in (walk._reduce, engine.reduce_arrays):
            best = float("inf")
            for _ in range(5):
                start = time.perf_counter()
                run(system, "auto")
                best = min(best, time.perf_counter() - start)
            row.append(best)
        print(f"{n:>8}  {row[0]:8.4f}  {row[1]:8.4f}")


def stages(path: Path) -> dict[str, float]:
    """Seconds spent reading, loading and solving one file, in this process."""
    import springnet
    from springnet import yamlio

    text = path.read_text()
    t0 = time.perf_counter()
    docs = list(yamlio.iter_documents(text, str(path)))
    t1 = time.perf_counter()
    systems = springnet.load(text, str(path))
    t2 = time.perf_counter()
    for system in systems:
        springnet.solve_system(system)
    t3 = time.perf_counter()
    assert all(d.error is None for d in docs)
    return {"parse": t1 - t0, "parse+validate": t2 - t1, "reduce+dynamics": t3 - t2}


def batch_stages(path: Path) -> dict[str, float]:
    """Seconds a batch spends being split and parsed (the floor), solved and written the plain
    way (a Result a system) and the quick way (springnet.batch), NDJSON to /dev/null, here."""
    import springnet
    from springnet import batch, yamlio
    from springnet.render import render

    text = path.read_text()
    times = {}
    for label, run in (
        ("parse", lambda: list(yamlio.iter_documents(text, str(path)))),
        ("plain", lambda: _written(springnet.solve_text(text, str(path)), render)),
        ("quick", lambda: _written(batch.solve_quickly(text, str(path)), render)),
    ):
        start = time.perf_counter()
        run()
        times[label] = time.perf_counter() - start
    return times


def _written(outcomes: object, render: object) -> None:
    with open(os.devnull, "w") as out:
        for _ in render(outcomes, out, "ndjson"):  # type: ignore[operator]
            pass


def run_huge() -> None:
    """The 10^7-spring random series-parallel network, once, if the memory allows (its run
    peaks near 3.2 GB; with less than 6 GB free it is skipped)."""
    with open("/proc/meminfo") as info:
        free = next(int(line.split()[1]) for line in info if line.startswith("MemAvailable")) / 2**20
    if free < 6:
        print(f"skipped: {free:.1f} GB of memory free, 6 GB wanted")
        return
    path = DATA / "sp-1e7.yaml"
    if not path.exists():
        write_random_sp(path, 10_000_000)
    seconds, rss = timed([str(SCRIPT), "solve", str(path), "-f", "json"], 1)
    print(f"solve a 10^7-spring random series-parallel network: {seconds:.1f} s, {rss / 1024:.2f} GB (target < 10 GB)")


def frf_stages(path: Path) -> dict[str, float]:
    """Seconds the frf case spends loading and finding the modes, solving its frequencies,
    and writing its CSV (to /dev/null), in this process: the floors of each."""
    from springnet.pipeline import frequency_response, solve_text
    from springnet.render import write_frf

    t0 = time.perf_counter()
    (result,) = solve_text(path.read_text(), str(path))
    t1 = time.perf_counter()
    response = frequency_response(result, 0.01, 10, 1000)
    t2 = time.perf_counter()
    with open(os.devnull, "w") as out:
        for _ in write_frf([response], out, "csv"):
            pass
    t3 = time.perf_counter()
    return {"load+modes": t1 - t0, "solves": t2 - t1, "csv": t3 - t2}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="best of 2 instead of 5")
    parser.add_argument("--heavy", action="store_true", help="also the 10^6-spring grid (a minute or more)")
    parser.add_argument("--crossover", action="store_true", help="only the walk against the array engine, by size")
    parser.add_argument("--huge", action="store_true", help="only the 10^7-spring network, once (6 GB free)")
    parser.add_argument("--only", metavar="TEXT", help="only the cases whose label has TEXT, or of that command (frf)")
    args = parser.parse_args()
    if args.crossover:
        DATA.mkdir(exist_ok=True)
        crossover()
        return
    if args.huge:
        DATA.mkdir(exist_ok=True)
        run_huge()
        return
    repeat = 2 if args.quick else 5
    DATA.mkdir(exist_ok=True)
    big = DATA / "chains-1e5.yaml"
    batch = DATA / "batch-1e4.yaml"
    springs = write_parallel_chains(big, branches=1000, length=100)
    write_batch(batch, 10_000)
    grid = DATA / "grid-1e5.yaml"
    grid_springs = write_grid(grid, 224)
    small = ROOT / "examples" / "fig-2-8.yaml"
    chain = DATA / "mass-chain-1e5.yaml"
    write_mass_chain(chain, 100_000)
    mass_grid = DATA / "mass-grid-100.yaml"
    write_mass_grid(mass_grid, 100)
    frf_chain = DATA / "mass-chain-1e3-damped.yaml"
    write_mass_chain(frf_chain, 1000)
    frf_chain.write_text(frf_chain.read_text() + "dampers: [[ground, m1, 5.0]]\n")

    baseline, base_rss = timed([sys.executable, "-c", "import typer, rich, networkx, yaml"], repeat)
    rows = [("python -c 'import typer, rich, networkx, yaml'", baseline, base_rss, "")]
    cases = [
        ("solve fig-2-8.yaml (table)", [str(SCRIPT), "solve", str(small)], f"≤ {1.3 * baseline:.3f} s (1.3× imports)"),
        (
            "solve fig-2-8.yaml --format json",
            [str(SCRIPT), "solve", str(small), "-f", "json"],
            f"≤ {1.3 * baseline:.3f} s",
        ),
        (f"solve {springs:,}-spring network --format json", [str(SCRIPT), "solve", str(big), "-f", "json"], "< 1 s"),
        (
            "solve 10^4 systems × 8 springs --format ndjson",
            [str(SCRIPT), "solve", str(batch), "-f", "ndjson"],
            "≤ 0.4 s",
        ),
        ("solve 10^4 systems × 8 springs (table)", [str(SCRIPT), "solve", str(batch)], ""),
        (f"solve {grid_springs:,}-spring grid --format json", [str(SCRIPT), "solve", str(grid), "-f", "json"], "< 2 s"),
        ("  the same with --loads", [str(SCRIPT), "solve", str(grid), "-f", "json", "--loads"], ""),
        (
            "modes: chain of 10^5 masses, lowest 10, --format json",
            [str(SCRIPT), "modes", str(chain), "--count", "10", "-f", "json"],
            "≤ 5 s",
        ),
        (
            "frf: chain of 1000 masses, 1000 frequencies, --format csv",
            [str(SCRIPT), "frf", str(frf_chain), "--from", "0.01", "--to", "10", "--points", "1000", "-f", "csv"],
            "≤ 3 s",
        ),
        (
            "  the same at one node (--at m1000)",
            [
                str(SCRIPT),
                "frf",
                str(frf_chain),
                "--from",
                "0.01",
                "--to",
                "10",
                "--points",
                "1000",
                "-f",
                "csv",
                "--at",
                "m1000",
            ],
            "",
        ),
        (
            "modes: 100×100 grid, a mass at every node, lowest 10",
            [str(SCRIPT), "modes", str(mass_grid), "--count", "10", "-f", "json"],
            "≤ 10 s",
        ),
        (
            "study fig-2-8.yaml: 10^6 samples of k1 and mass, a limit, JSON",
            [
                str(SCRIPT),
                "study",
                str(small),
                "--vary",
                "k1=normal(1000, 5%)",
                "--vary",
                "mass=uniform(1.9, 2.1)",
                "--samples",
                "1000000",
                "--seed",
                "7",
                "--limit",
                "frequency>=4.4 Hz",
                "-f",
                "json",
            ],
            "≤ 2 s",
        ),
        (
            "study two-storey.yaml: 10^5 samples of both masses, both springs and the damper, JSON",
            [
                str(SCRIPT),
                "study",
                str(ROOT / "examples" / "two-storey.yaml"),
                *("--vary", "masses.floor2=normal(1.5 t, 10%)", "--vary", "masses.floor1=3%"),
                *("--vary", "k1=5%", "--vary", "k2=5%", "--vary", "c1=10%"),
                *("--samples", "100000", "--seed", "3", "-f", "json"),
            ],
            "≤ 10 s",
        ),
    ]
    heavy = []
    floors: dict[str, float] = {}
    if args.heavy:
        named = DATA / "chains-1e6.yaml"
        compact = DATA / "chains-compact-1e6.yaml"
        many = DATA / "batch-1e5.yaml"
        huge = DATA / "grid-1e6.yaml"
        write_parallel_chains(named, branches=10_000, length=100)
        write_parallel_chains(compact, branches=10_000, length=100, compact=True)
        write_batch(many, 100_000)
        huge_springs = write_grid(huge, 708)
        long_chain = DATA / "mass-chain-1e6.yaml"
        write_mass_chain(long_chain, 1_000_000)
        random_sp = DATA / "sp-1e6.yaml"
        write_random_sp(random_sp, 1_000_000)
        solve = [str(SCRIPT), "solve"]
        once = 1 if args.quick else 2
        floors.update(
            {
                "random-sp": parse_floor(random_sp, once),
                "grid": parse_floor(huge, once) + sparse_floor(708, once),
                "batch-1e5": parse_floor(many, once),
                "mass-chain": parse_floor(long_chain, once),
            }
        )
        heavy += [
            (
                "solve 10^6-spring random series-parallel network, [a, b, k] form",
                [*solve, str(random_sp), "-f", "json"],
                "≤ 3 s, < 1 GB",
            ),
            ("solve 10^6-spring network, [a, b, k] form", [*solve, str(compact), "-f", "json"], "< 8 s, < 2 GB"),
            ("solve 10^6-spring network, {name, between, k}", [*solve, str(named), "-f", "json"], "< 8 s, < 2 GB"),
            ("solve 10^5 systems --format ndjson", [*solve, str(many), "-f", "ndjson"], "≤ 3 s"),
            ("  the same with -j 2", [*solve, str(many), "-f", "ndjson", "-j", "2"], "≤ 3 s"),
            (f"solve {huge_springs:,}-spring grid --format json", [*solve, str(huge), "-f", "json"], "< 15 s, < 3 GB"),
            (
                "modes: chain of 10^6 masses, lowest 10",
                [str(SCRIPT), "modes", str(long_chain), "--count", "10", "-f", "json"],
                "≤ 20 s, < 4 GB",
            ),
        ]
    if args.only is not None:
        cases, heavy = [[c for c in group if args.only in c[0] or args.only == c[1][1]] for group in (cases, heavy)]
    for label, cmd, target in cases:
        seconds, rss = timed(cmd, repeat)
        rows.append((label, seconds, rss, target))
    for label, cmd, target in heavy:
        seconds, rss = timed(cmd, 1 if args.quick else 2)
        rows.append((label, seconds, rss, target))

    width = max(len(r[0]) for r in rows)
    print(f"{'case':<{width}}  {'best s':>7}  {'peak MiB':>8}  target")
    for label, seconds, rss, target in rows:
        print(f"{label:<{width}}  {seconds:7.3f}  {rss:8.1f}  {target}")
    if floors and args.only is None:
        by_label = {r[0]: r[1] for r in rows}
        sp_time = by_label["solve 10^6-spring random series-parallel network, [a, b, k] form"]
        grid_time = next(v for k, v in by_label.items() if k.startswith("solve 1,00") and "grid" in k)
        sp_floor, grid_floor = floors["random-sp"], floors["grid"]
        print(f"\nfloor of the random network (parsing it): {sp_floor:.3f} s, ratio {sp_time / sp_floor:.2f}")
        ratio = grid_time / grid_floor
        print(f"floor of the grid (parsing it, one factorisation): {grid_floor:.3f} s, ratio {ratio:.2f}")
        print(f"floor of 10^5 systems (parsing them): {floors['batch-1e5']:.3f} s")
        print(f"floor of the chain of 10^6 masses (parsing it): {floors['mass-chain']:.3f} s")
    if args.only is None:
        print(f"\nsmall solve / imports: {rows[2][1] / baseline:.2f}× (json), {rows[1][1] / baseline:.2f}× (table)")
        first, end = first_result(batch)
        print(f"10^4 systems piped to stdin: first result after {first:.3f} s, last after {end:.3f} s")
        for path in (big, batch):
            print(
                f"stages of {path.name} (in process): {json.dumps({k: round(v, 3) for k, v in stages(path).items()})}"
            )
        figures = {k: round(v, 3) for k, v in batch_stages(batch).items()}
        print(f"{batch.name}, NDJSON (in process): {json.dumps(figures)}")
    if args.only is None or args.only == "frf":
        figures = {k: round(v, 3) for k, v in frf_stages(frf_chain).items()}
        print(f"stages of {frf_chain.name} (in process): {json.dumps(figures)}")
    loop = calibration()
    print(f"\n{os.cpu_count()} cores, Python {sys.version.split()[0]}; a 10^7-step Python loop took {loop:.2f} s")


if __name__ == "__main__":
    main()
