"""The `sam` command line: parse, load the spec, run one experiment, print.

numba, h5py and the experiments are imported inside the commands, so that
`sam --help` and `sam --version` answer at once.
"""

import importlib
import signal
import sys
import time
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from sam_cli import __version__
from sam_cli.errors import UserError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Experiment runner for the Scalar Arching Model (SAM) of granular silos.",
)

ConfigOpt = Annotated[Path, typer.Option("--config", "-c", help="Experiment spec (TOML).")]
OutOpt = Annotated[Optional[Path], typer.Option("--out", "-o", help="Results file; overrides output.path.")]
SeedOpt = Annotated[Optional[int], typer.Option("--seed", help="Seed; overrides the spec's seed.")]
ThreadsOpt = Annotated[Optional[int], typer.Option("--threads", "-t", help="Numba threads (default: all cores).")]
SetOpt = Annotated[
    Optional[List[str]], typer.Option("--set", "-s", help="Override a spec field: key.path=value (repeatable).")
]
ForceOpt = Annotated[bool, typer.Option("--force", "-f", help="Overwrite an existing results file.")]
QuietOpt = Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar and no summary table.")]
PlotOpt = Annotated[bool, typer.Option("--plot", help="Draw the figures of the results file after the run.")]


def _version(value: bool):
    if value:
        typer.echo(f"sam {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
):
    """Experiment runner for the Scalar Arching Model (SAM) of granular silos."""


def fail(error):
    """Report an expected error in one line on stderr and exit with code 2."""
    typer.echo(f"error: {error.line()}", err=True)
    raise typer.Exit(2)


class Interrupted(Exception):
    """SIGTERM, turned into an exception so that cleanup runs."""


def _on_sigterm(signum, frame):
    raise Interrupted()


def _set_threads(threads):
    import numba

    if threads is None:
        return numba.get_num_threads()
    if not 1 <= threads <= numba.config.NUMBA_NUM_THREADS:
        raise UserError("--threads", "", f"must be between 1 and {numba.config.NUMBA_NUM_THREADS}")
    numba.set_num_threads(threads)
    return threads


def run_experiment(kind, config, out, seed, threads, overrides, force, quiet, plot, experiment, report):
    """Shared driver of the run commands: spec -> run -> atomic results file."""
    from sam_cli import spec as specs
    from sam_cli import store

    spec = specs.resolve(specs.load_spec(config, overrides or (), kind=kind), seed=seed, out=out)
    path = Path(spec.output.path)
    store.check_output_path(path, force)
    if plot:
        from sam_cli.plots import require_matplotlib

        require_matplotlib()  # before the run, so that nothing is computed in vain
    n_threads = _set_threads(threads)
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        start = time.perf_counter()
        result, spec = _with_progress(experiment, spec, quiet)
        wall = time.perf_counter() - start
        attrs = store.provenance(kind, spec, specs.spec_toml(spec), specs.spec_id(spec), wall, n_threads)
        store.write_results(path, result, attrs)
    except (KeyboardInterrupt, Interrupted):
        typer.echo(f"interrupted: nothing written to {path}", err=True)
        raise typer.Exit(130) from None
    finally:
        signal.signal(signal.SIGTERM, previous)
    if not quiet:
        report(result, spec, path, wall, n_threads)
    else:
        typer.echo(str(path))
    if plot:
        from sam_cli.plots import plot_file

        for figure in plot_file(path):
            typer.echo(str(figure))


def _with_progress(experiment, spec, quiet):
    """Run (to the spec's target, if any) behind a progress bar; returns (result, spec run)."""
    from sam_cli.experiments.target import run_to_target

    if quiet:
        return run_to_target(spec, experiment)
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    columns = (TextColumn(f"[bold]{spec.kind}"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
               TextColumn("{task.fields[note]}"))
    with Progress(*columns, transient=True) as bar:
        task = bar.add_task(spec.kind, total=None, note="")

        def progress(done, total, note=""):
            bar.update(task, completed=done, total=total, note=note)

        return run_to_target(spec, experiment, progress)


def _target_rows(summary):
    if "target_status" not in summary:
        return []
    return [("target", summary["target_status"], None), ("rounds", summary["target_rounds"], None)]


def _summary_table(title, rows):
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title, title_justify="left")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("± error", justify="right")
    for name, value, err in rows:
        table.add_row(name, _fmt(value), _fmt(err) if err is not None else "")
    Console().print(table)


def _fmt(value):
    if isinstance(value, str):
        return value
    return f"{value:.6g}"


def _report_silo(result, spec, path, wall, threads):
    s = result.summary
    rows = [
        ("silos", s["n_silos"], None),
        ("W (apparent weight)", s["W_mean"], s["W_mean_err"]),
        ("std of W", s["W_std"], s["W_std_err"]),
        ("relative std of W", s["W_relstd"], s["W_relstd_err"]),
        ("wall load", s["absorbed_mean"], None),
        ("grains (w_g each)", s["n_grains"], None),
        ("max mass-balance error", s["mass_balance_max_relerr"], None),
    ]
    if "W_sat" in s:
        rows += [("W_sat (Janssen)", s["W_sat"], s["W_sat_err"]), ("lambda (Janssen)", s["lambda"], s["lambda_err"])]
        if s["janssen_fit"] != "ok":
            rows.append(("Janssen fit", s["janssen_fit"], None))
    if "w_bottom_tail_exponent" in s:
        rows.append(("tail exponent of w/<w>", s["w_bottom_tail_exponent"], s["w_bottom_tail_exponent_err"]))
        if s["w_bottom_tail_fit"] != "ok":
            rows.append(("tail fit", s["w_bottom_tail_fit"], None))
    rows += _target_rows(s)
    _summary_table(f"sam silo: {path} ({wall:.2f} s, {threads} threads, seed {spec.seed})", rows)


def _report_sweep(result, spec, path, wall, threads):
    s = result.summary
    rows = [
        ("silos", s["n_silos"], None),
        ("mode", s["mode"], None),
        ("table rows", s["n_rows"], None),
        ("configuration changes", s["n_configuration_changes"], None),
        ("rearrangements (|dW| > rounding bound)", s["n_rearrangements"], None),
        ("rearrangements per silo per unit R_c", s["rearrangements_per_unit_Rc"], s["rearrangements_per_unit_Rc_err"]),
        ("exponent of P(Delta)", s["delta_exponent"], s["delta_exponent_err"]),
        ("fit range of Delta", f"{s['delta_fit_min']:.3g} .. {s['delta_fit_max']:.3g}", None),
        ("smallest resolved Delta", s["delta_min"], None),
    ]
    if s["delta_fit"] != "ok":
        rows.append(("fit", s["delta_fit"], None))
    rows += _target_rows(s)
    _summary_table(f"sam sweep-rc: {path} ({wall:.2f} s, {threads} threads, seed {spec.seed})", rows)


def _report_stickslip(result, spec, path, wall, threads):
    s = result.summary
    title = f"sam stickslip: {path} ({wall:.2f} s, {threads} threads, seed {spec.seed})"
    if spec.scan is not None:
        d = {name: ds.data for name, ds in result.datasets.items()}
        over = s["scan_over"]
        rows = []
        for i, value in enumerate(d[f"scan/{over}"]):
            rows.append((f"{over} = {value:g}: alpha_c from pi", d["scan/alpha_c"][i], d["scan/alpha_c_err"][i]))
            rows.append((f"{over} = {value:g}: alpha_c from the drift", d["scan/alpha_c_dynamics"][i], d["scan/alpha_c_dynamics_err"][i]))
            if d["scan/reason"][i] != "ok":
                rows.append((f"{over} = {value:g}", str(d["scan/reason"][i]), None))
        _summary_table(title, rows + _target_rows(s))
        return
    rows = [
        ("jam probability pi (fresh)", s["pi"], s["pi_err"]),
        ("p / (1 + p)", s["pi_c"], None),
        ("phase", s["phase"], None),
        ("stick fraction", s["stick_fraction"], s["stick_fraction_err"]),
        ("  two-state prediction", s["stick_fraction_two_state"], None),
        ("slope F / t", s["slope"], s["slope_err"]),
        ("  two-state prediction", s["slope_two_state"], None),
        ("drift per step at F > 0", s["drift"], s["drift_err"]),
        ("<tau>", s["tau_mean"], s["tau_mean_err"]),
        ("  two-state prediction", s["tau_mean_two_state"], None),
        ("returns to F = 0", s["n_returns"], None),
        ("exponent of P(tau)", s["tau_exponent"], s["tau_exponent_err"]),
        ("smallest log10(F_s/F), fresh", s["log10_transmission_min"], None),
    ]
    _summary_table(title, rows)


def _run_command(kind, doc, experiment, report):
    """Register `sam KIND`: the shared options, then run_experiment."""

    def command(
        config: ConfigOpt,
        out: OutOpt = None,
        seed: SeedOpt = None,
        threads: ThreadsOpt = None,
        set_: SetOpt = None,
        force: ForceOpt = False,
        quiet: QuietOpt = False,
        plot: PlotOpt = False,
    ):
        try:
            run_experiment(kind, config, out, seed, threads, set_, force, quiet, plot, experiment(), report)
        except UserError as error:
            fail(error)

    command.__doc__ = doc
    app.command(kind)(command)


def _experiment(module, name):
    """The experiment function, imported only when a command runs."""
    return lambda: getattr(importlib.import_module(f"sam_cli.experiments.{module}"), name)


_run_command("silo", "Run an ensemble of silos (SPEC section 4) and write an HDF5 results file.",
             _experiment("silo", "run_silo"), _report_silo)
_run_command("sweep-rc", "Sweep R_c over silos with fixed draws (SPEC section 5): W(R_c) and its jumps.",
             _experiment("sweep_rc", "run_sweep"), _report_sweep)
_run_command("stickslip", "The piston (SPEC section 6): F(t) traces, return times, and the phase scan.",
             _experiment("stickslip", "run_stickslip"), _report_stickslip)


@app.command()
def plot(
    file: Annotated[Path, typer.Argument(help="A sam results file (HDF5).")],
    out: Annotated[Optional[Path], typer.Option("--out", "-o", help="Folder for the figures (default: the file's).")] = None,
    fmt: Annotated[str, typer.Option("--format", help="png, pdf or svg.")] = "png",
):
    """Draw the figures that fit a results file's kind, and print their paths."""
    try:
        if fmt not in ("png", "pdf", "svg"):
            raise UserError("--format", "", f"{fmt!r} is not one of png, pdf, svg")
        from sam_cli.plots import plot_file

        for figure in plot_file(file, out, fmt):
            typer.echo(str(figure))
    except UserError as error:
        fail(error)


@app.command()
def cost(
    file: Annotated[Path, typer.Argument(help="Experiment spec (TOML).")],
    set_: SetOpt = None,
    threads: ThreadsOpt = None,
):
    """Estimate time, memory and error of a spec from a short pilot run."""
    from sam_cli import spec as specs

    try:
        spec = specs.resolve(specs.load_spec(file, set_ or ()))
        n_threads = _set_threads(threads)
        from sam_cli.experiments.cost import estimate

        est = estimate(spec)
    except UserError as error:
        fail(error)
    rows = [(name, value, None) for name, value in est.rows]
    rows += [(f"without {name}: seconds (saves)", f"{t:.3g} ({saving:+.0%})", None) for name, t, saving in est.toggles]
    _summary_table(f"sam cost: {file} ({n_threads} threads; pilot of the same spec, times scale with size)", rows)


@app.command("validate")
def validate_cmd(
    file: Annotated[Path, typer.Argument(help="Experiment spec (TOML).")],
    set_: SetOpt = None,
):
    """Check a spec without running it; print the resolved spec."""
    from sam_cli import spec as specs

    try:
        spec = specs.load_spec(file, set_ or ())
    except UserError as error:
        fail(error)
    typer.echo(f"{file}: valid {spec.kind} spec")
    typer.echo(specs.spec_toml(spec).rstrip())


@app.command()
def info(file: Annotated[Path, typer.Argument(help="A sam results file (HDF5).")]):
    """Print the provenance and the summary of a results file."""
    from sam_cli import store

    try:
        root, summary, datasets = store.read_info(file)
    except UserError as error:
        fail(error)
    typer.echo(f"{file}")
    for key in store.PROVENANCE_KEYS:
        if key in root:
            typer.echo(f"  {key:20} {root[key]}")
    typer.echo("summary")
    for key, value in summary.items():
        typer.echo(f"  {key:28} {_fmt(value)}")
    typer.echo("datasets")
    for name, shape in datasets:
        typer.echo(f"  /{name:27} {shape}")
    typer.echo("spec (resolved)")
    typer.echo("  " + str(root.get("spec_toml", "")).rstrip().replace("\n", "\n  "))


def main():
    app()


if __name__ == "__main__":
    sys.exit(main())
