"""Speed of the piston: fresh-configuration transmission and the dynamics.

    python benchmarks/bench_stickslip.py

Cell of issue 4: L = 20, b = 0.75 (H = 30), R_c = 0.5, uniform law,
alpha = 0.9, p = 0.1. Transmission in configurations per second (exact
log-space kernel, per thread count, against the plain-float NumPy
reference); dynamics in steps per second, direct (every redrawn
configuration propagated) against the two-state reduction.
"""

import os
import sys
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.timing import best_time  # noqa: E402
from sam_cli import rng  # noqa: E402
from sam_cli import spec as specs  # noqa: E402
from sam_cli.experiments.stickslip import fresh_transmission, piston_arguments, run_dynamics  # noqa: E402
from sam_cli.reference import piston_transmission  # noqa: E402


def make(**piston):
    data = dict(kind="stickslip", seed=1, lattice=dict(L=20, b=0.75), arching=dict(R_c=0.5),
                piston=dict(dict(alpha=0.9, p=0.1), **piston))
    return specs.resolve(specs.validate(data, "bench"))


def main():
    print(f"{os.cpu_count()} cores; L = 20, H = 30, R_c = 0.5, alpha = 0.9, p = 0.1; best of 3\n")
    print("| transmission of fresh configurations | threads | configurations/s |")
    print("|---|---|---|")
    spec = make(n_fresh=200_000)
    args = piston_arguments(spec)
    keys = rng.silo_keys(1, 0, 200)
    t = time.perf_counter()
    for k in keys:
        piston_transmission(k, 20, 30, 0, 0.0, 1.0, 2.0, 0.5, 0.9)
    print(f"| NumPy reference, plain floats (F_s underflows in tall cells) | 1 | {200 / (time.perf_counter() - t):.3g} |")
    for threads in (1, 2):
        numba.set_num_threads(threads)
        rate = spec.piston.n_fresh / best_time(lambda: fresh_transmission(spec, args, [0.9]))
        print(f"| numba, linear loads (exact jams) | {threads} | {rate:.3g} |")

    print("\n| dynamics (4 runs of 500 000 steps, 2 threads) | steps/s | configurations propagated per step |")
    print("|---|---|---|")
    numba.set_num_threads(2)
    for mode in ("direct", "two-state"):
        s = make(steps=500_000, n_runs=4, dynamics=mode, trace_every=0)
        out = {}

        def go():
            out["dyn"] = run_dynamics(s, args, 0.9, 0.1, 0.07, 0, False)

        elapsed = best_time(go)
        counts = out["dyn"]["counts"]
        redraws = counts[:, 1].sum() + 0.1 * counts[:, 0].sum()
        per_step = redraws / counts[:, :2].sum() if mode == "direct" else 0.0
        print(f"| {mode} | {4 * 500_000 / elapsed:.3g} | {per_step:.2f} |")


if __name__ == "__main__":
    main()
