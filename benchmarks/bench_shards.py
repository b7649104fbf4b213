"""What sharding costs: N shards plus the merge against one run.

    python benchmarks/bench_shards.py [--silos 1000000] [--shards 8]

`configs/silo.toml` scaled to --silos silos (all its observables, no
fields), run once whole and once as N shards one after the other, each a
fresh `sam` process as a cluster task would be (kernels cached), then
`sam merge`. Also the peak memory of `sam merge` for several shard counts
of the same run (it reads the shards one by one).
"""

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SAM = [sys.executable, "-m", "sam_cli"]


def timed(args):
    """Wall seconds and peak RSS (MB) of a sam process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    t = time.perf_counter()
    subprocess.run(SAM + args, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return wall, peak / 1024 if peak > before else float("nan")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--silos", type=int, default=1_000_000)
    parser.add_argument("--shards", type=int, default=8)
    a = parser.parse_args()
    base = ["silo", "-c", "configs/silo.toml", "--set", f"ensemble.n_silos={a.silos}", "--set", "observables.fields=0",
            "-q", "--force"]
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        timed(base + ["-o", str(tmp / "warm.h5"), "--set", "ensemble.n_silos=100"])  # compile
        whole, _ = timed(base + ["-o", str(tmp / "whole.h5")])
        shard_times = [timed(base + ["-o", str(tmp / f"s{k}.h5"), "--shard", f"{k}/{a.shards}"])[0]
                       for k in range(1, a.shards + 1)]
        merge, _ = timed(["merge", *[str(tmp / f"s{k}.h5") for k in range(1, a.shards + 1)], "-o", str(tmp / "m.h5"), "-q"])
        startup, _ = timed(["--version"])
        import h5py

        def compute(path):  # the run's own wall time, without the process start-up
            with h5py.File(path) as f:
                return float(f.attrs["wall_seconds"])

        whole_compute = compute(tmp / "whole.h5")
        shard_compute = sum(compute(tmp / f"s{k}.h5") for k in range(1, a.shards + 1))
        print(f"Machine: {os.uname().machine}, {os.cpu_count()} cores, 2 numba threads; silo.toml with {a.silos} silos\n")
        print("| run | wall s |")
        print("|---|---|")
        print(f"| one run | {whole:.2f} |")
        print(f"| {a.shards} shards, one after the other (each a process) | {sum(shard_times):.2f} |")
        print(f"| one shard (mean, min, max) | {sum(shard_times) / a.shards:.2f} ({min(shard_times):.2f} .. {max(shard_times):.2f}) |")
        print(f"| sam merge | {merge:.2f} |")
        print(f"| overhead: (shards + merge) / one run - 1 | {(sum(shard_times) + merge) / whole - 1:+.1%} |")
        print(f"| simulation and measurement alone (wall_seconds in the files): one run, {a.shards} shards | "
              f"{whole_compute:.2f}, {shard_compute:.2f} ({shard_compute / whole_compute - 1:+.1%}) |")
        print(f"| start-up of one sam process (`sam --version`) | {startup:.2f} |\n")
        print("| shards merged | peak memory of sam merge (MB) |")
        print("|---|---|")
        for n in (2, 8, 32):
            for k in range(1, n + 1):
                subprocess.run(SAM + base + ["-o", str(tmp / f"n{n}_{k}.h5"), "--shard", f"{k}/{n}"], check=True,
                               stdout=subprocess.DEVNULL)
            code = ("import resource, sys, sam_cli as sam; sam.save(sam.merge(sys.argv[1:]), sys.argv[1] + '.m');"
                    "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)")
            out = subprocess.run([sys.executable, "-c", code, *[str(tmp / f"n{n}_{k}.h5") for k in range(1, n + 1)]],
                                 check=True, capture_output=True, text=True).stdout
            print(f"| {n} | {float(out):.0f} |")


if __name__ == "__main__":
    main()
