"""What a run will hold in memory, estimated before it starts.

Every run, the `sam cost` table and a target run's next round use the same
estimate: the largest arrays a run holds at once, with the spec key that
sizes each. A run whose estimate exceeds the memory available is refused
with one line naming the key to change. The estimates count the arrays the
code allocates (results, per-chunk buffers, per-thread lattices and the
temporaries of the statistics); Python's own overhead is not in them.
"""

import os

from sam_cli.errors import UserError
from sam_cli.lattice import n_columns

F8 = 8  # bytes of a float64 or int64


def parts(spec, threads=None):
    """(what, bytes, key to change) of the arrays a run of `spec` holds,
    with `threads` numba threads (default: the current number)."""
    if threads is None:
        from sam_cli.api import set_threads

        threads = set_threads(None)
    H = spec.lattice.depth
    ncols = n_columns(spec.lattice.L, spec.lattice.boundary == "periodic")
    if spec.kind == "silo":
        from sam_cli.experiments.silo import BLOCK, chunk_size

        obs, N = spec.observables, spec.ensemble.n_silos
        chunk = min(chunk_size(H, ncols), N)
        # W and the wall load per silo, and the temporaries of their statistics
        out = [("per-silo W, wall load and their statistics", 5 * F8 * N, "ensemble.n_silos")]
        if obs.profile:  # W(n) of the silos of a block per thread, the moments of a chunk's pieces
            pieces = chunk // BLOCK + 16
            out.append(("profile rows and moments of a chunk", F8 * (H + 1) * (threads * BLOCK + 2 * pieces),
                        "observables.profile"))
        if obs.fields:
            out.append((f"fields w, q+ of {obs.fields} silos", 2 * F8 * obs.fields * (H + 1) * ncols, "observables.fields"))
        return out
    if spec.kind == "sweep-rc":
        from sam_cli.experiments.sweep_rc import FIRST_CAPACITY, SILOS_PER_CALL

        sweep = spec.sweep
        rows = FIRST_CAPACITY if sweep.mode == "exact" else sweep.grid().size
        return [
            ("lattice state of the silos being swept (one per thread)", 4 * F8 * threads * (H + 1) * ncols, "lattice.H"),
            ("breakpoint tables of one call", 5 * F8 * SILOS_PER_CALL * rows, "sweep.dR" if sweep.mode == "grid" else "ensemble.n_silos"),
            (f"the table of all silos (at least {rows} rows each)", 20 * F8 * spec.ensemble.n_silos * rows, "ensemble.n_silos"),
        ]
    p = spec.piston
    runs_returns = F8 * p.n_runs * (p.steps // 2 + 1)
    if spec.scan is not None:
        values = len(spec.scan.p or spec.scan.R_c)
        return [
            ("fresh configurations at every alpha", 4 * F8 * spec.scan.n_alpha * p.n_fresh, "piston.n_fresh"),
            ("return times at every alpha of a scan point", 2 * runs_returns * (spec.scan.n_alpha + 1), "piston.steps"),
            ("scan tables", 16 * F8 * values * spec.scan.n_alpha, "scan.n_alpha"),
        ]
    points = -(-p.steps // p.trace_every) if p.trace_every else 0
    return [
        ("fresh configurations", 4 * F8 * p.n_fresh, "piston.n_fresh"),
        ("return times of the runs", 3 * runs_returns, "piston.steps"),
        ("F(t) traces", 4 * F8 * p.n_runs * points, "piston.trace_every"),
    ]


def total(spec, threads=None):
    """Bytes a run of `spec` holds at most (the sum of its parts)."""
    return sum(size for _, size, _ in parts(spec, threads))


def available():
    """Bytes this process may still allocate: the system's available memory,
    or less where a cgroup (a container, a SLURM job) limits it."""
    limit = None
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    limit = int(line.split()[1]) * 1024
    except OSError:
        pass
    if limit is None:
        limit = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES")
    try:
        with open("/sys/fs/cgroup/memory.max") as f:
            cap = f.read().strip()
        with open("/sys/fs/cgroup/memory.current") as f:
            used = int(f.read())
        if cap != "max":
            limit = min(limit, int(cap) - used)
    except (OSError, ValueError):
        pass
    return limit


def check(spec, source, threads=None):
    """Refuse (UserError naming the key) a run that would not fit in memory."""
    need, free = total(spec, threads), available()
    if need > free:
        what, size, key = max(parts(spec, threads), key=lambda part: part[1])
        raise UserError(source, key, f"the run needs about {need / 1e9:.3g} GB ({what}: {size / 1e9:.3g} GB), "
                        f"more than the {free / 1e9:.3g} GB available; lower {key}")
