"""The `sam` command line: parse, load the spec, run one experiment, print.

numba, h5py and the experiments are imported inside the commands, so that
`sam --help` and `sam --version` answer at once.
"""

import math
import signal
import sys
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from sam_cli import __version__
from sam_cli.errors import COMMAND_LINE, Interrupted, UserError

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
    """Report an expected error in its one line on stderr and exit with code 2."""
    typer.echo(error.line(), err=True)
    raise typer.Exit(2)


class _Signals:
    """SIGTERM and SIGINT stop a run: while it computes they raise
    Interrupted at once; while the results file is written they are noted,
    and the write is abandoned at its next step, so that either the whole
    file or nothing is left."""

    SIGNALS = (signal.SIGTERM, signal.SIGINT)

    def __init__(self):
        self.writing = False
        self.received = None

    def _handle(self, signum, frame):
        if self.writing:
            self.received = signum
        else:
            raise Interrupted()

    def __enter__(self):
        self.previous = [signal.signal(s, self._handle) for s in self.SIGNALS]
        return self

    def __exit__(self, *exc):
        for s, handler in zip(self.SIGNALS, self.previous):
            signal.signal(s, handler)

    def cancelled(self):
        return self.received is not None


def run_experiment(kind, config, out, seed, threads, overrides, force, quiet, plot, report):
    """Shared driver of the run commands: spec -> api.run -> atomic results file."""
    from sam_cli import api, store

    spec = api.load_spec(config, overrides, seed, kind=kind, out=out)
    path = Path(spec.output.path)
    store.check_output_path(path, force)
    if plot:
        from sam_cli.plots import require_matplotlib

        require_matplotlib()  # before the run, so that nothing is computed in vain
    with _Signals() as signals:
        try:
            result = api.run(spec, threads, progress=not quiet)
            signals.writing = True
            api.save(result, path, cancel=signals.cancelled)
        except (KeyboardInterrupt, Interrupted):
            typer.echo(f"interrupted: nothing written to {path}", err=True)
            raise typer.Exit(130) from None
    if signals.received is not None:
        typer.echo(f"interrupted after {path} was complete", err=True)
        raise typer.Exit(130)
    if not quiet:
        report(result, result.spec, path, result.provenance["wall_seconds"], result.provenance["threads"])
    else:
        typer.echo(str(path))
    if plot:
        from sam_cli.plots import plot_file

        for figure in plot_file(path):
            typer.echo(str(figure))


def _target_rows(summary):
    if "target_status" not in summary:
        return []
    return [("target", summary["target_status"], None), ("rounds", summary["target_rounds"], None)]


def _summary_table(title, rows):
    from rich.console import Console
    from rich.table import Table

    Console().print(title, highlight=False, soft_wrap=True)
    table = Table()
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("± error", justify="right")
    for name, value, err in rows:
        table.add_row(name, *with_error(value, err))
    Console().print(table)


def _fmt(value):
    if isinstance(value, str):
        return value
    return f"{value:.6g}"


def with_error(value, err):
    """(value, error) as text, with the digits the error supports: the error
    to one significant digit (two when it starts with 1 or 2), the value to
    the same decimal place: 298.3 and 0.5, 0.1819 and 0.0008."""
    if err is None or isinstance(value, str) or not math.isfinite(err) or err <= 0 or not math.isfinite(value):
        return _fmt(value), ("" if err is None else _fmt(err))
    exponent = math.floor(math.log10(err))
    digits = 2 if float(f"{err:.1e}"[0]) <= 2 else 1
    place = exponent - digits + 1  # the last decimal place shown
    err_text = f"{round(err, -place):.{max(-place, 0)}f}"
    if abs(value) >= 1e6 or (value != 0 and abs(value) < 1e-4):  # both in units of the value's power of ten
        power = math.floor(math.log10(abs(value)))
        decimals = max(power - place, 0)
        return f"{value / 10.0**power:.{decimals}f}e{power}", f"{err / 10.0**power:.{decimals}f}e{power}"
    return f"{round(value, -place):.{max(-place, 0)}f}", err_text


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


def _run_command(kind, doc, report):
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
            run_experiment(kind, config, out, seed, threads, set_, force, quiet, plot, report)
        except UserError as error:
            fail(error)

    command.__doc__ = doc
    app.command(kind)(command)


_run_command("silo", "Run an ensemble of silos (docs/model.md section 4) and write an HDF5 results file.", _report_silo)
_run_command("sweep-rc", "Sweep R_c over silos with fixed draws (docs/model.md section 5): W(R_c) and its jumps.",
             _report_sweep)
_run_command("stickslip", "The piston (docs/model.md section 6): F(t) traces, return times, and the phase scan.",
             _report_stickslip)


@app.command()
def plot(
    file: Annotated[Path, typer.Argument(help="A sam results file (HDF5).")],
    out: Annotated[Optional[Path], typer.Option("--out", "-o", help="Folder for the figures (default: the file's).")] = None,
    fmt: Annotated[str, typer.Option("--format", help="png, pdf or svg.")] = "png",
):
    """Draw the figures that fit a results file's kind, and print their paths."""
    try:
        if fmt not in ("png", "pdf", "svg"):
            raise UserError(COMMAND_LINE, "--format", f"{fmt!r} is not one of png, pdf, svg")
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
    from sam_cli import api

    try:
        spec = api.load_spec(file, set_)
        n_threads = api.set_threads(threads)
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
    """Check a spec without running it; print the resolved spec (every
    default filled in, both H and b; a missing seed is drawn at run time)."""
    from sam_cli import spec as specs

    try:
        spec = specs.resolve(specs.load_spec(file, set_), draw_seed=False)
    except UserError as error:
        fail(error)
    seed = "" if spec.seed is not None else " (no seed: one is drawn and recorded at run time)"
    typer.echo(f"# {file}: valid {spec.kind} spec{seed}")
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
