"""What accuracy costs in an R_c sweep: grid steps against the exact mode.

    python benchmarks/bench_sweep.py [--silos 16]

Same silos (L = 20, H = 200, uniform law, walls, seed 12345) swept over
R_c in [0.3, 0.6]. For each grid step dR and for the exact mode: wall time,
rearrangements found (jumps of W above their rounding bound) as a fraction
of the exact mode's, and the fitted exponent of P(Delta) on [1e-6, 1e-1].
Then the exact mode with the light cone against recomputing whole rows.
"""

import argparse
import os
import sys
import time
from pathlib import Path

import numba

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from sam_cli import spec as specs  # noqa: E402
from sam_cli.experiments import sweep_rc  # noqa: E402


def make(n, mode, dR=None):
    sweep = dict(R_c_min=0.3, R_c_max=0.6, mode=mode)
    if dR:
        sweep["dR"] = dR
    data = dict(kind="sweep-rc", seed=12345, lattice=dict(L=20, H=200), ensemble=dict(n_silos=n),
                sweep=sweep, output=dict(path="bench.h5"))
    return specs.resolve(specs.validate(data, "bench"))


def timed(fn):
    fn()  # compile
    t = time.perf_counter()
    value = fn()
    return value, time.perf_counter() - t


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--silos", type=int, default=16)
    n = parser.parse_args().silos
    print(f"{os.cpu_count()} cores, {numba.get_num_threads()} threads, {n} silos, L = 20, H = 200, "
          "R_c in [0.3, 0.6]\n")
    exact, t_exact = timed(lambda: sweep_rc.run_sweep(make(n, "exact")))
    base = exact.summary["n_rearrangements"]
    print("| mode | wall time (s) | rearrangements found | fraction of exact | exponent of P(Delta) |")
    print("|---|---|---|---|---|")
    for dR in (1e-2, 1e-3, 1e-4, 1e-5):
        result, t = timed(lambda: sweep_rc.run_sweep(make(n, "grid", dR)))
        s = result.summary
        print(f"| grid dR = {dR:g} | {t:.3f} | {s['n_rearrangements']} | {s['n_rearrangements'] / base:.3f} "
              f"| {s['delta_exponent']:.3f} ± {s['delta_exponent_err']:.3f} |")
    s = exact.summary
    print(f"| exact | {t_exact:.3f} | {base} | 1 | {s['delta_exponent']:.3f} ± {s['delta_exponent_err']:.3f} |")

    spec = make(n, "exact")
    _, t_cone = timed(lambda: sweep_rc.sweep_silos(spec, 0, n))
    _, t_full = timed(lambda: sweep_rc.sweep_silos(spec, 0, n, full=True))
    print(f"\nExact mode, {s['n_rows'] - n} breakpoints: light cone {t_cone:.3f} s, whole rows below "
          f"each flip {t_full:.3f} s: the cone saves a factor {t_full / t_cone:.1f}.")


if __name__ == "__main__":
    main()
