"""Which of the paper's statements the model reproduces: docs/paper-claims.md
and docs/paper-claims.json.

    python benchmarks/paper_claims.py                  # the campaigns of configs/paper/ (on 2 cores from a fresh clone: see the report's head)
    python benchmarks/paper_claims.py --quick --out /tmp/claims   # fewer points and samples: a few minutes
    python benchmarks/paper_claims.py --only P14 --out /tmp/p14       # a statement of SEPARATE alone
    python benchmarks/paper_claims.py --judge docs/paper-claims-measurements.json   # verdicts and figures again, in seconds

Each statement of Claudin & Bouchaud's paper is measured by the campaigns of
configs/paper/ (points already done are not rerun) and judged by the rules
written at the top of the report (benchmarks/claims/common.py, RULES):
every verdict weighs the statistical and the systematic error, and a law
about a limit is judged by its limit (sam_cli.limits). The run is two steps:
every group of the registry (benchmarks/claims/__init__.py) measures its
campaigns into a record of numbers, all of which are written to
OUT/paper-claims-measurements.json first (with the provenance of the step
and of every campaign point read); then each statement is judged, drawn and
written from that file alone. `--judge FILE` does the second step only. The
full run writes docs/paper-claims.md, docs/paper-claims.json, the
measurements, the figures in docs/paper-claims/ and the summary block of the
README; --quick writes the same report from reduced campaigns (their files
are kept under OUT) to OUT and leaves the docs and the README alone.
"""

import argparse
import datetime
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.claims import GROUPS, SEPARATE, STATEMENTS  # noqa: E402
from benchmarks.claims.common import CAMPAIGNS, Report, decode, encode, prepare, run_campaign  # noqa: E402
from benchmarks.claims.write import network, update_readme, write_report  # noqa: E402
from sam_cli import __version__, api, store  # noqa: E402

MEASUREMENTS = "paper-claims-measurements.json"


def measure(rows, plans, quick, statements):
    """{group name: record} of the groups the statements use, each from its campaigns' rows."""
    out = {}
    for name in dict.fromkeys(s.group for s in statements):
        group = GROUPS[name]
        began = time.perf_counter()
        out[name] = group.measure({c: rows[c] for c in group.needs}, {c: plans[c] for c in group.needs}, quick)
        print(f"measured {name} in {time.perf_counter() - began:.1f} s", flush=True)
    return out


def write_measurements(path, records, plans, quick, computed, threads, network_of):
    """The records as JSON (benchmarks.claims.common.encode) with the step's provenance: what wrote them,
    when, from which campaign points (each file's SHA-256 as sam stored it; reading the file checked it)."""
    points = {name: [{"point": p.index, "file": str(p.path.relative_to(ROOT) if p.path.is_relative_to(ROOT) else p.path),
                      "sha256": store.stored_checksum(p.path)} for p in plan.points] for name, plan in plans.items()}
    provenance = dict(step="measure", software=f"sam {__version__}", script="benchmarks/paper_claims.py",
                      quick=quick, date=datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
                      computed_seconds=computed, threads=threads, campaigns={n: str(p.source.relative_to(ROOT)
                                                                              if p.source.is_relative_to(ROOT) else p.source)
                                                                          for n, p in plans.items()}, points=points)
    text = json.dumps(dict(provenance=provenance, network=network_of, records=encode(records)), ensure_ascii=False)
    store.atomic_text(path, text + "\n")


def judge_and_write(report, measured, statements):
    """Judge, draw and write every statement from the measurement file's records alone."""
    records = {name: decode(record) for name, record in measured["records"].items()}
    words = {s.id: s.judge(records[s.group]) for s in statements}
    for name in dict.fromkeys(s.group for s in statements):
        group = GROUPS[name]
        if group.draw is not None:
            for figure, fig in group.draw(report.plt, records[name], words).items():
                report.save(fig, figure)
    for s in statements:
        report.add(s.write(records[s.group], words[s.id]))
    check(report, statements)


def check(report, statements):
    """Order the report's claims as the registry does, and check that they are exactly `statements`."""
    order = [s.id for s in statements]
    report.claims.sort(key=lambda c: order.index(c.id))
    made = [(c.id, c.paper_location, tuple(c.campaigns), c.figure) for c in report.claims]
    listed = [(s.id, s.paper_location, s.campaigns, s.figure) for s in statements]
    if made != listed:
        raise SystemExit(f"the statements made differ from the registry: {sorted(set(made) ^ set(listed))}")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="reduced campaigns (a few minutes)")
    parser.add_argument("--out", type=Path, default=None, help="folder of the report (default: docs/; --quick needs one)")
    parser.add_argument("--only", default=None, help=f"comma-separated statements of {', '.join(SEPARATE)}: "
                        "their campaigns and report alone (needs --out)")
    parser.add_argument("--judge", type=Path, default=None, help="judge, draw and write from this measurement file "
                        "alone (the report goes beside it)")
    args = parser.parse_args(argv)
    if (args.quick or args.only) and args.out is None:
        parser.error("--quick and --only need --out (docs/paper-claims.md is the full report only)")
    only = args.only.split(",") if args.only else None
    if only and not set(only) <= set(SEPARATE):
        parser.error(f"--only takes statements of {', '.join(SEPARATE)}")
    from sam_cli.figure_kit import require_matplotlib

    plt = require_matplotlib()
    began = time.perf_counter()
    statements = [s for s in STATEMENTS if s.id in only] if only else STATEMENTS
    if args.judge is not None:
        measured = json.loads(args.judge.read_text())
        out = args.judge.resolve().parent
        quick = measured["provenance"]["quick"]
        plan_names = measured["provenance"]["campaigns"]
        plans = campaigns_named(plan_names)
    else:
        out = (args.out or ROOT / "docs").resolve()
        quick = args.quick
        needed = {c for s in statements for c in GROUPS[s.group].needs}
        plans = {name: prepare(name, quick, out) for name in CAMPAIGNS if name in needed}
        rows, computed = {}, 0.0
        for name, plan in plans.items():
            print(f"campaign {plan.source.name}: {len(plan.points)} points", flush=True)
            rows[name], seconds = run_campaign(plan)
            computed += seconds
        records = measure(rows, plans, quick, statements)
        drawn = Report(out / "paper-claims", plt)
        for old in drawn.figures.glob("*.png"):  # figures of an earlier layout must not linger
            old.unlink()
        if not only:
            network(drawn, rows["silo_rc_L"])
        write_measurements(out / MEASUREMENTS, records, plans, quick, computed, api.set_threads(None), drawn.network)
        measured = json.loads((out / MEASUREMENTS).read_text())
        plans = list(plans.values())
    report = Report(out / "paper-claims", plt)
    report.network = tuple(measured["network"]) if measured["network"] else None
    judge_and_write(report, measured, statements)
    provenance = measured["provenance"]
    write_report(report, out, quick, time.perf_counter() - began, provenance["computed_seconds"], provenance["threads"],
                 plans, only, measurements=(MEASUREMENTS, store.file_digest(out / MEASUREMENTS, 0), provenance["date"]))
    if not (quick or only):
        update_readme(json.loads((out / "paper-claims.json").read_text()))
    print(f"wrote {out / 'paper-claims.md'}, {out / 'paper-claims.json'} and "
          f"{len(list(report.figures.glob('*.png')))} figures in {time.perf_counter() - began:.0f} s")


def campaigns_named(names):
    """The campaigns' sources, for the report's head, from a measurement file (no campaign is run)."""
    from types import SimpleNamespace

    return [SimpleNamespace(source=ROOT / path) for path in names.values()]


if __name__ == "__main__":
    main()
