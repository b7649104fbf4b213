"""Site-updates per second of the silo kernel against the NumPy reference.

    python benchmarks/bench_silo.py [--silos 16384] [--repeats 3]

Case of issue 2: L = 50, H = 500, R_c = 0.5, uniform law, absorbing walls.
Prints Markdown tables: the kernel per thread count against the reference,
the cost of each effect and of each observable (2 threads), and the wall time
of two `sam silo` runs in fresh processes (the second must not compile).
Each number is the best of --repeats runs; the machine is shared, so the
best is the least disturbed one.
"""

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.timing import best_time  # noqa: E402
from sam_cli import rng  # noqa: E402
from sam_cli import spec as specs  # noqa: E402
from sam_cli.experiments.silo import kernel_arguments, run_chunk, run_silo  # noqa: E402
from sam_cli.lattice import total_grains  # noqa: E402
from sam_cli.reference import propagate_silo  # noqa: E402

L, H = 50, 500


def make(**changes):
    data = dict(kind="silo", seed=1, lattice=dict(L=L, H=H), arching=dict(R_c=0.5),
                output=dict(path="bench.h5"))
    for key, value in changes.items():
        section, _, field = key.partition("__")
        data.setdefault(section, {})[field] = value
    return specs.resolve(specs.validate(data, "bench"))


def kernel_rate(spec, n, repeats, observables=(False, False)):
    args = kernel_arguments(spec)
    sites = n * total_grains(args["L"], args["H"], args["periodic"])
    return sites / best_time(lambda: run_chunk(spec, args, 0, n, *observables), repeats)


def reference_rate(spec, n):
    args = kernel_arguments(spec)
    keys = rng.silo_keys(spec.seed, 0, n)
    R_c = args["R_c"] if args["arching"] else None
    t = time.perf_counter()
    for key in keys:
        propagate_silo(key, args["L"], args["H"], args["periodic"], args["law"], R_c, args["w_g"])
    return n * total_grains(args["L"], args["H"], args["periodic"]) / (time.perf_counter() - t)


def run_rate(spec, repeats):
    sites = spec.ensemble.n_silos * total_grains(L, spec.lattice.H, spec.lattice.boundary == "periodic")
    return sites / best_time(lambda: run_silo(spec), repeats)


def cli_runs(n):
    """Wall time of `sam silo` twice in fresh processes, with a cache of its own."""
    with tempfile.TemporaryDirectory() as tmp:
        config = Path(tmp) / "c.toml"
        config.write_text(specs.spec_toml(make(ensemble__n_silos=n)))
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "cache"))
        times = []
        for k in range(2):
            t = time.perf_counter()
            subprocess.run([sys.executable, "-m", "sam_cli", "silo", "-c", str(config), "-q", "-f",
                            "-o", str(Path(tmp) / "r.h5")], check=True, env=env, capture_output=True)
            times.append(time.perf_counter() - t)
    return times


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--silos", type=int, default=16384)
    parser.add_argument("--reference-silos", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=3)
    opts = parser.parse_args()
    n, repeats = opts.silos, opts.repeats
    print(f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"numba {numba.__version__}, numpy {np.__version__}; L = {L}, H = {H}, {n} silos, "
          f"best of {repeats}\n")

    base = make()
    ref = reference_rate(base, opts.reference_silos)
    print("| implementation | threads | site-updates/s | vs reference |")
    print("|---|---|---|---|")
    print(f"| NumPy reference (row-vectorised) | 1 | {ref:.3g} | 1 |")
    for threads in (1, 2):
        numba.set_num_threads(threads)
        rate = kernel_rate(base, n, repeats)
        print(f"| numba kernel | {threads} | {rate:.3g} | {rate / ref:.0f} |")
    numba.set_num_threads(2)

    print("\nEffects (kernel only, 2 threads, R_c = 0.5 uniform absorbing unless changed):\n")
    print("| effect | site-updates/s | time vs base |")
    print("|---|---|---|")
    base_rate = kernel_rate(base, n, repeats)
    effects = [
        ("base: arching R_c = 0.5, walls, uniform", base),
        ("arching off (pure q-model)", make(arching__enabled=False)),
        ("R_c = 1.0 (compiles no slip logic)", make(arching__R_c=1.0)),
        ("periodic (no walls)", make(lattice__boundary="periodic")),
        ("q law band", make(grains__q_law="band")),
        ("q law fixed (no draws)", make(grains__q_law="fixed")),
        ("q law beta(2, 2)", make(grains__q_law="beta")),
    ]
    for name, spec in effects:
        rate = base_rate if spec is base else kernel_rate(spec, n if spec.grains.q_law != "beta" else n // 8, repeats)
        print(f"| {name} | {rate:.3g} | {base_rate / rate:.2f} |")

    print("\nObservables (whole `run_silo`, 2 threads):\n")
    print("| observables kept | site-updates/s | time vs W only |")
    print("|---|---|---|")
    off = dict(observables__profile=False, observables__hist_W=False, observables__hist_w_bottom=False,
               ensemble__n_silos=n)
    w_only = run_rate(make(**off), repeats)
    rows = [
        ("W and wall load only", w_only),
        ("+ profile W(n) and Janssen fit", run_rate(make(**dict(off, observables__profile=True)), repeats)),
        ("+ histogram of w(i,H)/<w>", run_rate(make(**dict(off, observables__hist_w_bottom=True)), repeats)),
        ("+ fields of 10 silos", run_rate(make(**dict(off, observables__fields=10)), repeats)),
        ("all (defaults)", run_rate(make(ensemble__n_silos=n), repeats)),
    ]
    for name, rate in rows:
        print(f"| {name} | {rate:.3g} | {w_only / rate:.2f} |")

    first, second = cli_runs(n)
    print(f"\n`sam silo` on this case ({n} silos) in fresh processes with an empty numba cache: "
          f"first run {first:.1f} s (compiles), second run {second:.1f} s (cached).")


if __name__ == "__main__":
    main()
