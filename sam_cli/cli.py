"""The `sam` command line: parse, load the spec, run one experiment, print.

numba, h5py and the experiments are imported inside the commands, so that
`sam --help` and `sam --version` answer at once.
"""

import math
import re
import signal
import sys
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from sam_cli.version import __version__
from sam_cli.errors import COMMAND_LINE, Interrupted, UserError
from sam_cli.experiments import COMMANDS
from sam_cli.formatting import plain, with_error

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
ShardOpt = Annotated[Optional[str], typer.Option(
    "--shard", help="Compute shard K/N of the run (or `slurm`: K, N from the array task); join them with sam merge.")]
CheckpointOpt = Annotated[float, typer.Option(
    "--checkpoint-every", help="Seconds between checkpoints (OUT.partial); 0: only when signalled.")]
ResumeOpt = Annotated[bool, typer.Option("--resume", help="Continue from the checkpoint OUT.partial.")]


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
    import warnings

    warnings.showwarning = _warning_line  # a warning is one line, as an error is


def fail(error):
    """Report an expected error in its one line on stderr and exit with code 2."""
    typer.echo(error.line(), err=True)
    raise typer.Exit(2)


class _Signals:
    """SIGTERM, SIGINT and SIGUSR1 (what SLURM sends before a job's time
    limit) stop a run. A run with a checkpoint notes them and stops after
    its current chunk, keeping its work; a run without one (a target run)
    raises Interrupted at once. While the results file is written they are
    noted and the write is abandoned at its next step, so that either the
    whole file or nothing is left."""

    SIGNALS = (signal.SIGTERM, signal.SIGINT, signal.SIGUSR1)

    def __init__(self, keep_work):
        self.keep_work = keep_work
        self.writing = False
        self.received = None

    def _handle(self, signum, frame):
        self.received = signum
        if not (self.keep_work or self.writing):
            raise Interrupted()

    def __enter__(self):
        self.previous = [signal.signal(s, self._handle) for s in self.SIGNALS]
        return self

    def __exit__(self, *exc):
        for s, handler in zip(self.SIGNALS, self.previous):
            signal.signal(s, handler)

    def stopped(self):
        return self.received is not None


def parse_shard(text):
    """--shard K/N, or `slurm`: K and N from the array task's environment."""
    from sam_cli.shards import check_shard, slurm_array_task

    if text is None:
        return None
    if text == "slurm":
        k, n = slurm_array_task("--shard", need_count=True)
        k += 1
    else:
        match = re.fullmatch(r"([0-9]+)/([0-9]+)", text)  # ASCII digits: str.isdigit accepts what int refuses
        if not match:
            raise UserError(COMMAND_LINE, "--shard", f"{text!r}: expected K/N (for example 3/8) or slurm")
        k, n = int(match.group(1)), int(match.group(2))
    return check_shard((k, n), "--shard")


RESUME_HINT = "resume with the same command and --resume"


def run_experiment(kind, config, out, seed, threads, overrides, force, quiet, plot, report,
                   shard=None, checkpoint_every=300.0, resume=False, resume_hint=RESUME_HINT):
    """Shared driver of the run commands: spec -> api.run -> atomic results file."""
    from sam_cli import api, store
    from sam_cli.experiments import KINDS

    spec = api.load_spec(config, overrides, seed, kind=kind, out=out)
    shard = parse_shard(shard)
    target = KINDS.of(spec).target_of(spec) is not None
    if target and (shard or resume):
        raise UserError(spec.source, KINDS.of(spec).target_key,
                        "a run to a target error sizes itself: it cannot be sharded or resumed (give a fixed size)")
    api.check_checkpoint_every(checkpoint_every, "--checkpoint-every")
    path = Path(spec.output.path)
    store.check_output_path(path, force)
    checkpoint = None if target else api.checkpoint_path(path)
    if plot:
        from sam_cli.figure_kit import require_matplotlib

        require_matplotlib()  # before the run, so that nothing is computed in vain
    with store.claimed(path), _Signals(keep_work=not target) as signals:
        try:
            result = api.run(spec, threads, progress=not quiet, shard=shard, checkpoint=checkpoint,
                             checkpoint_every=checkpoint_every, resume=resume, stop=None if target else signals.stopped)
            signals.writing = True
            api.save(result, path, cancel=signals.stopped)
        except (KeyboardInterrupt, Interrupted):
            if checkpoint is not None and signals.writing:  # the work is done: keep it
                api.write_checkpoint(result.spec, result.work, checkpoint, shard)
                _stopped(signals.received, checkpoint, "all units done, results file not written", resume_hint)
            typer.echo(f"interrupted: nothing written to {path}", err=True)
            raise typer.Exit(130) from None
        except api.Stopped as stop:
            _stopped(signals.received, checkpoint, f"{stop.done} of {stop.total} units done", resume_hint)
    if checkpoint is not None:
        checkpoint.unlink(missing_ok=True)
    if signals.received is not None:
        typer.echo(f"interrupted after {path} was complete", err=True)
        raise typer.Exit(130)
    if quiet:
        typer.echo(str(path))
    elif shard:
        typer.echo(f"sam {kind}: shard {shard[0]}/{shard[1]} ({result.summary['units']} units) -> {path}")
    else:
        report(result, result.spec, path, result.provenance["wall_seconds"], result.provenance["threads"])
    if plot and not shard:
        from sam_cli.plots import plot_file

        for figure in plot_file(path):
            typer.echo(str(figure))


def _stopped(signum, checkpoint, how_far, resume_hint):
    name = signal.Signals(signum).name if signum else "a signal"
    typer.echo(f"stopped by {name}: {how_far}, kept in {checkpoint}; {resume_hint}", err=True)
    raise typer.Exit(130)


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


def _report(result, spec, path, wall, threads):
    """The summary table of a finished run: its kind's rows, then a target run's."""
    from sam_cli.experiments import KINDS

    rows = KINDS.of(spec).summary_rows(result) + _target_rows(result.summary)
    _summary_table(f"sam {result.kind}: {path} ({wall:.2f} s, {threads} threads, seed {spec.seed})", rows)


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
        shard: ShardOpt = None,
        checkpoint_every: CheckpointOpt = 300.0,
        resume: ResumeOpt = False,
    ):
        try:
            run_experiment(kind, config, out, seed, threads, set_, force, quiet, plot, report,
                           shard, checkpoint_every, resume)
        except UserError as error:
            fail(error)

    command.__doc__ = doc
    app.command(kind)(command)


for _kind, _doc in COMMANDS.items():
    _run_command(_kind, _doc, _report)


@app.command()
def merge(
    shards: Annotated[List[Path], typer.Argument(help="Shard files (any order).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="The merged results file.")],
    partial: Annotated[bool, typer.Option("--partial", help="Merge the shards that are there; record the missing ones.")] = False,
    force: ForceOpt = False,
    quiet: QuietOpt = False,
):
    """Join the shards of one run into its results file (identical to the unsharded run's)."""
    from sam_cli import api, store

    try:
        store.check_output_path(out, force)
        result = api.merge(shards, partial=partial, check_memory=True)
        with _Signals(keep_work=False) as signals:
            try:
                signals.writing = True
                api.save(result, out, cancel=signals.stopped)
            except Interrupted:
                typer.echo(f"interrupted: nothing written to {out}", err=True)
                raise typer.Exit(130) from None
    except UserError as error:
        fail(error)
    if "missing_shards" in result.summary:
        typer.echo(f"partial merge: {result.summary['merged_shards']} shards; missing: {result.summary['missing_shards']}",
                   err=True)
    typer.echo(str(out) if quiet else f"sam merge: {len(shards)} shards -> {out}")


campaign_app = typer.Typer(help="One experiment across a grid of parameters (docs/campaign.md).", no_args_is_help=True)
app.add_typer(campaign_app, name="campaign")
CampaignOpt = Annotated[Path, typer.Option("--config", "-c", help="Campaign spec (TOML, kind = \"campaign\").")]


def _no_report(*args):
    pass


@campaign_app.command("run")
def campaign_run(
    config: CampaignOpt,
    task: Annotated[Optional[str], typer.Option("--task", help="Run point K only (0-based), or `slurm`: K from the array task.")] = None,
    threads: ThreadsOpt = None,
    checkpoint_every: CheckpointOpt = 300.0,
):
    """Run every point of a campaign (or one), skipping points whose results are already there."""
    from sam_cli import api
    from sam_cli import campaign as campaigns
    from sam_cli import spec as specs

    def run_point(point, threads, resume):
        run_experiment(point.spec.kind, specs.spec_dict(point.spec), None, None, threads, None, True, False, False,
                       _no_report, None, checkpoint_every, resume, "rerun the same command: it resumes the point")

    def notify(point, what):
        typer.echo(f"sam campaign: point {point.index} of {len(plan.points)} ({point.label}): {what}, {point.path}")

    try:
        plan = campaigns.load_campaign(config)
        api.campaign_run(plan, task, threads, run_point=run_point, notify=notify)
    except UserError as error:
        fail(error)


@campaign_app.command("show")
def campaign_show(config: CampaignOpt):
    """Validate a campaign and list its points, each with its file and whether it is done."""
    from sam_cli import campaign as campaigns

    try:
        plan = campaigns.load_campaign(config)
    except UserError as error:
        fail(error)
    typer.echo(f"{config}: {len(plan.points)} points of sam {plan.base_kind} -> {plan.points[0].path.parent}")
    for point in plan.points:
        typer.echo(f"  {point.index}: {point.label} -> {point.path} ({campaigns.status(point)})")


@campaign_app.command("gather")
def campaign_gather(
    config: CampaignOpt,
    out: Annotated[Path, typer.Option("--out", "-o", help="The table (HDF5); its CSV is written next to it.")],
    force: ForceOpt = False,
):
    """Gather the points' summaries into one table (HDF5 and CSV); points not done are listed, with NaN."""
    from sam_cli import api, store
    from sam_cli import campaign as campaigns
    from sam_cli.results import table_csv

    try:
        plan = campaigns.load_campaign(config)
        if out.suffix != ".h5":
            raise UserError(out, "--out", "the table is HDF5, its CSV is written beside it: give a name ending in .h5")
        store.check_output_path(out, force)
        store.check_output_path(out.with_suffix(".csv"), force)
        result = api.campaign_gather(plan)
        api.save(result, out)
        store.atomic_text(out.with_suffix(".csv"), table_csv(result, "campaign/"))
    except UserError as error:
        fail(error)
    s = result.summary
    if s["not_done"]:
        typer.echo(f"sam campaign: points not done: {s['not_done']} (NaN in the table; status says why)", err=True)
    typer.echo(f"sam campaign: {s['n_done']} of {s['n_points']} points -> {out}, {out.with_suffix('.csv')}")


@app.command()
def plot(
    file: Annotated[Path, typer.Argument(help="A sam results file (HDF5).")],
    out: Annotated[Optional[Path], typer.Option("--out", "-o", help="Folder for the figures (default: the file's).")] = None,
    fmt: Annotated[str, typer.Option("--format", help="png, pdf or svg.")] = "png",
    x: Annotated[Optional[str], typer.Option("--x", help="Campaign table: the grid parameter on the x axis.")] = None,
    y: Annotated[Optional[str], typer.Option("--y", help="Campaign table: the statistic drawn (with its _err).")] = None,
):
    """Draw the figures that fit a results file's kind, and print their paths."""
    try:
        if fmt not in ("png", "pdf", "svg"):
            raise UserError(COMMAND_LINE, "--format", f"{fmt!r} is not one of png, pdf, svg")
        from sam_cli.plots import plot_file

        for figure in plot_file(file, out, fmt, x=x, y=y):
            typer.echo(str(figure))
    except UserError as error:
        fail(error)


@app.command()
def cost(
    file: Annotated[Path, typer.Argument(help="Experiment spec (TOML).")],
    set_: SetOpt = None,
    threads: ThreadsOpt = None,
):
    """Estimate time, memory and error of a spec (or of every point of a campaign) from short pilot runs."""
    from sam_cli import api
    from sam_cli import spec as specs

    try:
        if specs.read_toml(file).get("kind") == "campaign":
            return _campaign_cost(file, threads)
        spec = api.load_spec(file, set_)
        n_threads = api.set_threads(threads)
        from sam_cli.cost import estimate

        est = estimate(spec)
    except UserError as error:
        fail(error)
    rows = [(name, value, None) for name, value in est.rows]
    rows += [(f"without {name}: seconds (saves)", f"{t:.3g} ({saving:+.0%})", None) for name, t, saving in est.toggles]
    _summary_table(f"sam cost: {file} ({n_threads} threads; pilot of the same spec, times scale with size)", rows)


def _campaign_cost(file, threads):
    from sam_cli import api
    from sam_cli import campaign as campaigns
    from sam_cli.cost import campaign_estimate

    plan = campaigns.load_campaign(file)
    n_threads = api.set_threads(threads)
    rows = [(name, value, None) for name, value in campaign_estimate(plan)[0]]
    _summary_table(f"sam cost: {file} ({len(plan.points)} points, {n_threads} threads; a pilot of each)", rows)


@app.command("scaling")
def scaling_cmd(
    table: Annotated[Path, typer.Argument(help="A campaign table (sam campaign gather).")],
    x: Annotated[str, typer.Option("--x", help="The grid parameter the law is about (for example lattice.L).")],
    y: Annotated[str, typer.Option("--y", help="The statistic (its _err column gives the errors), e.g. lambda.")],
    by: Annotated[Optional[str], typer.Option("--by", help="A grid parameter: one analysis per value.")] = None,
    log: Annotated[bool, typer.Option("--log", help="The law allows a logarithmic correction: fit e_inf + c/ln x too.")] = False,
    out: Annotated[Optional[Path], typer.Option("--out", "-o", help="Write the table (HDF5, and CSV beside it).")] = None,
    force: ForceOpt = False,
):
    """Finite-size scaling: local exponents of y against x, every correction form's fit, and the limit where the
    sequence converged, with statistical and systematic (spread of the acceptable forms) errors."""
    from sam_cli import api, store
    from sam_cli.results import table_csv

    try:
        if out is not None:
            if out.suffix != ".h5":
                raise UserError(out, "--out", "the table is HDF5, its CSV is written beside it: give a name ending in .h5")
            store.check_output_path(out, force)
            store.check_output_path(out.with_suffix(".csv"), force)
        result = api.scaling(table, x, y, by, log=log)
        if out is not None:
            api.save(result, out)
            store.atomic_text(out.with_suffix(".csv"), table_csv(result, "scaling/"))
    except UserError as error:
        fail(error)
    d = result.data
    rows = []
    for i, value in enumerate(d[f"scaling/{by or 'group'}"]):
        head = f"{by} = {plain(value)}: " if by else ""
        for at, e, err in zip(d["scaling/local_x"][i], d["scaling/local_exponent"][i], d["scaling/local_exponent_err"][i]):
            if math.isfinite(at):
                rows.append((f"{head}local exponent at {x} = {at:.4g}", e, err))
        for k, name in enumerate(d["scaling/forms/name"]):
            if math.isfinite(d["scaling/forms/e_inf"][i][k]):
                mark = "acceptable" if d["scaling/forms/acceptable"][i][k] else "refused"
                rows.append((f"{head}  e_inf + {name}: chi^2 {d['scaling/forms/chi2'][i][k]:.3g} / "
                             f"{d['scaling/forms/dof'][i][k]}, p {d['scaling/forms/p_value'][i][k]:.2g}, {mark}",
                             d["scaling/forms/e_inf"][i][k], d["scaling/forms/e_inf_err"][i][k]))
        rows.append((f"{head}limit (statistical error), form {d['scaling/best_form'][i] or 'none'}",
                     d["scaling/exponent_asymptotic"][i], d["scaling/exponent_asymptotic_err"][i]))
        rows.append((f"{head}  systematic error (spread of the acceptable forms)", d["scaling/exponent_asymptotic_syst"][i], None))
        rows.append((f"{head}  status", str(d["scaling/status"][i]), None))
        rows.append((f"{head}  systematic error measured", "yes" if d["scaling/syst_measured"][i] else "no", None))
        low, high = result.summary["p_min_range"].split()
        rows.append((f"{head}  the same at P_MIN {low}-{high}",
                     "stable" if d["scaling/stable"][i] else f"fragile: {d['scaling/fragility'][i]}", None))
    _summary_table(f"sam scaling: {y} against {x} in {table}" + (f" -> {out}" if out else ""), rows)
    typer.echo(f"sam scaling: {result.summary['covariance']}")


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
    chain = store.chain_of(root)
    typer.echo("provenance chain" + ("" if chain else ": none (written before sam kept one)"))
    for k, rec in enumerate(chain, 1):
        typer.echo(f"  {k}. {rec['step']:8} {rec['software']} {rec['version']}, {rec['created']}, on {rec['host']}")
        for item in rec["inputs"]:
            typer.echo(f"     input {item['path']} (sha256 {item['sha256'][:16]}...)")
        typer.echo("     " + ", ".join(f"{key} = {_parameter(value)}" for key, value in rec["parameters"].items()))
    typer.echo("summary")
    for key, value in summary.items():
        typer.echo(f"  {key:28} {plain(value)}")
    typer.echo("datasets")
    for name, shape in datasets:
        typer.echo(f"  /{name:27} {shape}")
    typer.echo("spec (resolved)")
    typer.echo("  " + str(root.get("spec_toml", "")).rstrip().replace("\n", "\n  "))


def _parameter(value):
    """A provenance record's parameter as `sam info` prints it."""
    import json

    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        return json.dumps(value)
    return plain(value)


@app.command()
def reproduce(
    file: Annotated[Path, typer.Argument(help="A sam results file (HDF5): a run, a shard or a merged file.")],
    threads: ThreadsOpt = None,
):
    """Rerun the spec, seed and shard(s) a results file records and compare every value bit for bit."""
    from sam_cli import api

    try:
        found = api.reproduce(file, threads, notify=lambda line: typer.echo(f"note: {line}", err=True))
    except UserError as error:
        fail(error)
    for line in found.notes:
        typer.echo(f"note: {line}", err=True)
    compared = f"{found.datasets} datasets and {found.summary_values} summary values"
    if found.identical:
        typer.echo(f"identical: all {compared} of {file} are, bit for bit, those of the rerun")
        return
    typer.echo(f"{'dataset':40} {'differing':>12} {'max |abs diff|':>15} {'max rel diff':>13}")
    for d in found.differences:
        count = d.note if d.note and not d.total else f"{d.differing}/{d.total}"
        typer.echo(f"{d.name:40} {count:>12} {d.max_abs:>15.3g} {d.max_rel:>13.3g}" + (f"  {d.note}" if d.note and d.total else ""))
    values = sum(d.name.startswith("summary/") for d in found.differences)
    typer.echo(f"different: {len(found.differences) - values} of the {found.datasets} datasets and {values} of the "
               f"{found.summary_values} summary values of {file} differ from the rerun")
    raise typer.Exit(1)


def _warning_line(message, category, filename, lineno, file=None, line=None):
    """A warning in one line on stderr (`warning: FILE: reason`), as errors are."""
    typer.echo(f"warning: {message}", err=True)


def usage_line(exc):
    """The one `error:` line of a mistake Typer (click) found on the command line itself: an unknown
    option, a value of the wrong type, a missing argument."""
    param = getattr(exc, "param", None)
    key = (param.opts[0] if param is not None and getattr(param, "opts", None) else
           getattr(exc, "option_name", None) or getattr(param, "name", None) or "(arguments)")
    reason = (param is not None and getattr(exc, "message", "")) or exc.format_message()
    return UserError(COMMAND_LINE, key, " ".join(str(reason).split()) or type(exc).__name__).line()


def main():
    try:
        code = app(standalone_mode=False)
    except typer.Abort:
        typer.echo("Aborted.", err=True)
        code = 1
    except Exception as exc:  # click's own usage errors (vendored by Typer, or click's): one line, exit 2
        if not (hasattr(exc, "format_message") and hasattr(exc, "exit_code")):
            raise
        ctx = getattr(exc, "ctx", None)
        if type(exc).__name__ == "NoArgsIsHelpError" and ctx is not None:  # `sam` alone: its help
            typer.echo(ctx.get_help(), err=True)
        else:
            typer.echo(usage_line(exc), err=True)
        code = 2
    return code if isinstance(code, int) else 0


if __name__ == "__main__":
    sys.exit(main())
