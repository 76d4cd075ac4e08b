"""springnet.modes' speed on big systems: the lowest 10 modes, everything natural_modes does.

    python benchmarks/bench_modes.py            # every case, best of 3 (the 10^6 chain: of 2)
    python benchmarks/bench_modes.py --quick    # best of 1, without the 10^6 chain

Each case runs in a fresh process (its own peak memory, from getrusage); its stiffness matrix is
built with scipy.sparse in that process, outside the timing. Targets: a chain of 10^5 masses ≤ 5 s,
of 10^6 ≤ 40 s and < 4 GB, a 100×100 grid ≤ 10 s. The frequencies are checked against their exact
formulas too.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import time

import numpy as np
import scipy.sparse as sp

TARGETS = {"chain-1e5": 5.0, "chain-1e6": 40.0, "grid-100x100": 10.0}


def chain(n: int) -> tuple[sp.csr_matrix, np.ndarray]:
    """Ground–1–2–…–n, unit springs: ω_r = 2 sin((2r−1)π / (2(2n+1)))."""
    main = np.full(n, 2.0)
    main[-1] = 1.0
    off = -np.ones(n - 1)
    K = sp.diags([main, off, off], [0, 1, -1], format="csr")
    r = np.arange(1, 11)
    return K, 2.0 * np.sin((2 * r - 1) * np.pi / (2 * (2 * n + 1)))


def grid(s: int) -> tuple[sp.csr_matrix, np.ndarray]:
    """s×s masses, unit springs to the neighbours, the edge nodes sprung to the supports around."""
    one = sp.diags([np.full(s, 2.0), -np.ones(s - 1), -np.ones(s - 1)], [0, 1, -1])
    eye = sp.identity(s)
    K = sp.csr_matrix(sp.kron(one, eye) + sp.kron(eye, one))
    line = 4.0 * np.sin(np.arange(1, s + 1) * np.pi / (2 * (s + 1))) ** 2
    exact = np.sort(np.add.outer(line, line).ravel())[:10]
    return K, np.sqrt(exact)


def run_case(name: str, repeat: int) -> None:
    from springnet.modes import natural_modes

    K, exact = chain(10**5) if name == "chain-1e5" else chain(10**6) if name == "chain-1e6" else grid(100)
    n = K.shape[0]
    masses = np.ones(n)
    nodes = [f"m{i}" for i in range(n)]
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        result = natural_modes(K, masses, nodes=nodes, count=10)
        times.append(time.perf_counter() - start)
    error = float(np.max(np.abs(np.array(result.omegas) / exact - 1.0)))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # kB on Linux
    print(f"{name}\t{n}\t{min(times):.2f}\t{max(times):.2f}\t{peak:.0f}\t{error:.1e}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="one run each, no 10^6 chain")
    parser.add_argument("--case", help=argparse.SUPPRESS)
    parser.add_argument("--repeat", type=int, default=3, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.case:
        run_case(args.case, args.repeat)
        return
    print("case\tmasses\tbest s\tworst s\tpeak MB\tmax rel. error of ω")
    for name, target in TARGETS.items():
        if args.quick and name == "chain-1e6":
            continue
        repeat = 1 if args.quick else (2 if name == "chain-1e6" else 3)
        out = subprocess.run(
            [sys.executable, __file__, "--case", name, "--repeat", str(repeat)], capture_output=True, text=True
        )
        if out.returncode:
            print(f"{name}\tfailed\n{out.stderr}", file=sys.stderr)
            continue
        line = out.stdout.strip()
        best = float(line.split("\t")[2])
        print(f"{line}\t{'ok' if best <= target else 'OVER'} (target {target:g} s)", flush=True)


if __name__ == "__main__":
    main()
