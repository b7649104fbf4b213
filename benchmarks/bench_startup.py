"""Start-up: a one-silo `sam silo` process against the floor of its libraries, paired.

    python benchmarks/bench_startup.py [--pairs 15]

Each pair runs `python -c "import numba, numpy, h5py"` (the floor: what any
process using these libraries pays before doing anything) and then a
one-silo `sam silo` (L = 50, H = 500, R_c = 0.5, kernels cached, the run of
bench_speed.py), one right after the other, so that the machine's drift
hits both alike. Prints the median of each and the median of the pairs'
ratios (the figure quoted in docs/speed.md).
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CONFIG = ('kind = "silo"\nseed = 1\n[lattice]\nL = 50\nH = 500\n[arching]\nR_c = 0.5\n'
          '[ensemble]\nn_silos = 1\n[output]\npath = "r.h5"\n')


def wall(command, env, cwd):
    t = time.perf_counter()
    subprocess.run(command, env=env, cwd=cwd, check=True, capture_output=True)
    return time.perf_counter() - t


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--pairs", type=int, default=15)
    opts = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "cache"))
        env.pop("PYTHONDONTWRITEBYTECODE", None)  # as installed for users: compiled bytecode kept, not recompiled per run
        config = Path(tmp) / "one.toml"
        config.write_text(CONFIG)
        floor = [sys.executable, "-c", "import numba, numpy, h5py"]
        silo = [sys.executable, "-m", "sam_cli", "silo", "-c", str(config), "-q", "-f"]
        wall(silo, env, tmp)  # fills the caches (numba's, if the run compiles anything; Python's bytecode)
        pairs = [(wall(floor, env, tmp), wall(silo, env, tmp)) for _ in range(opts.pairs)]
    bare, sam = zip(*pairs)
    print(f"{opts.pairs} pairs: floor median {statistics.median(bare):.3f} s, one-silo `sam silo` median "
          f"{statistics.median(sam):.3f} s, median ratio {statistics.median(s / b for b, s in pairs):.2f}")


if __name__ == "__main__":
    main()
