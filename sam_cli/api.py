"""The Python API: what the `sam` commands do, for notebooks and scripts.

    import sam_cli as sam
    spec = sam.load_spec("configs/silo.toml", {"arching.R_c": 0.3}, seed=1)
    result = sam.run(spec)
    result.summary["W_relstd"], result.data["silo/W"]
    sam.save(result, "results/rc03.h5")
    sam.plot(sam.open("results/rc03.h5"))

The command line is a thin layer over these functions: for the same spec
and seed both give the same datasets and summary. Bad input raises
sam_cli.UserError, whose message is the command line's error line. A
walk-through is in docs/notebook.md.
"""

import time
from pathlib import Path

from sam_cli.errors import COMMAND_LINE, UserError


def load_spec(source, overrides=None, seed=None, *, kind=None, out=None):
    """The validated, resolved spec (docs/spec.md) from `source`, a TOML path
    or a dict of its content. `overrides` is a dict in the `--set` key syntax,
    {"arching.R_c": 0.3, "lattice.L": 40}; `seed` overrides the spec's seed
    (a spec without one gets a random seed, recorded in the result); `kind`
    refuses a spec of another kind; `out` sets output.path."""
    from sam_cli import spec as specs

    return specs.resolve(specs.load_spec(source, overrides, kind), seed=seed, out=out)


def set_threads(threads):
    """Set numba's thread count (None: leave it, all cores by default); returns it."""
    import numba

    if threads is None:
        return numba.get_num_threads()
    if not 1 <= threads <= numba.config.NUMBA_NUM_THREADS:
        raise UserError(COMMAND_LINE, "--threads", f"must be between 1 and {numba.config.NUMBA_NUM_THREADS}")
    numba.set_num_threads(threads)
    return threads


def run(spec, threads=None, progress=False):
    """Run a spec of any kind and return its Result, with `.kind`, `.summary`
    (dict), `.data` (dataset path -> array), `.spec` (the resolved spec of
    the run, the fixed-size one for a target run) and `.provenance` (what the
    results file's root attributes say). `spec` may also be a path or a dict.
    `threads`: numba threads (default: all cores; the numbers do not depend
    on it). `progress`: True for a bar (plain lines when stderr is no
    terminal), or a callable progress(done, total, note)."""
    from sam_cli import memory, store
    from sam_cli import spec as specs
    from sam_cli.experiments import experiment_of
    from sam_cli.experiments.target import run_to_target
    from sam_cli.progress import reporter

    if not isinstance(spec, specs.Experiment):
        spec = load_spec(spec)
    if spec.seed is None:
        spec = specs.resolve(spec)
    n_threads = set_threads(threads)
    memory.check(spec, spec.source, n_threads)
    start = time.perf_counter()
    with reporter(spec.kind, progress) as report:
        result, ran = run_to_target(spec, experiment_of(spec.kind), report)
    wall = time.perf_counter() - start
    result.spec = ran
    result.provenance = store.provenance(spec.kind, ran, specs.spec_toml(ran), specs.spec_id(ran), wall, n_threads)
    return result


def save(result, path, cancel=None):
    """Write a Result to `path` (HDF5, docs/results-format.md), exactly the
    file the command line writes; an existing file is replaced. The write is
    atomic: `cancel()`, if given, is asked between datasets, and a True
    abandons it, leaving nothing behind."""
    from sam_cli import spec as specs
    from sam_cli import store

    path = Path(path)
    attrs = dict(result.provenance)
    if result.spec is not None:
        spec = specs.resolve(result.spec, out=path)
        attrs["spec_toml"] = specs.spec_toml(spec)
    store.write_results(path, result, attrs, cancel)
    return path


def open(path):
    """Read a results file back into a Result (as `run` returns it)."""
    from sam_cli import spec as specs
    from sam_cli import store
    from sam_cli.experiments import Result

    root, summary, datasets = store.read_results(path)
    spec = None
    if root.get("spec_toml"):
        import tomllib

        spec = specs.validate(tomllib.loads(root["spec_toml"]), path)
    return Result(root.get("kind"), datasets, summary, spec, root)


def plot(result_or_path, out=None, fmt="png"):
    """The figures of a Result or a results file (docs/plots in the README):
    a dict name -> matplotlib Figure. With `out`, a folder, they are also
    saved there as `sam plot` names them. Needs matplotlib."""
    from sam_cli import plots

    if isinstance(result_or_path, (str, Path)):
        stem = Path(result_or_path).stem
        figures = dict(plots.figures(result_or_path))
    else:
        result = result_or_path
        stem = result.kind
        figures = dict(plots.figures_of(result.provenance, result.summary, result.data, source=result.kind))
    if out is not None:
        plots.save_figures(figures.items(), out, stem, fmt, close=False)
    return figures
