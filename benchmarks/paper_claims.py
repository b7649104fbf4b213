"""Which of the paper's statements the model reproduces: docs/paper-claims.md
and docs/paper-claims.json.

    python benchmarks/paper_claims.py                  # the campaigns of configs/paper/ (on 2 cores from a fresh clone: see the report's head)
    python benchmarks/paper_claims.py --quick --out /tmp/claims   # fewer points and samples: a few minutes
    python benchmarks/paper_claims.py --only P14 --out /tmp/p14       # a statement of SEPARATE alone

Each statement of Claudin & Bouchaud's paper is measured by the campaigns of
configs/paper/ (points already done are not rerun) and judged by the rules
written at the top of the report (benchmarks/claims/common.py, RULES):
every verdict weighs the statistical and the systematic error, and a law
about a limit is judged by its limit (sam_cli.limits). The full run writes
docs/paper-claims.md, docs/paper-claims.json, the figures in
docs/paper-claims/ and the summary block of the README; --quick writes the
same report from reduced campaigns (their files are kept under OUT) to OUT
and leaves the docs and the README alone. The code is the package
benchmarks/claims/ (its registry of statements in benchmarks/claims/__init__.py).
"""

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.claims import SEPARATE, STATEMENTS  # noqa: E402
from benchmarks.claims.common import CAMPAIGNS, Report, prepare, run_campaign  # noqa: E402
from benchmarks.claims.critical import claim_critical, claim_random_walk  # noqa: E402
from benchmarks.claims.dimension import claim_dimension  # noqa: E402
from benchmarks.claims.phases import claim_irregular, claim_jamming, claim_phases  # noqa: E402
from benchmarks.claims.silo import claim_avalanche, claim_janssen, claim_paths, claim_relstd, claim_tail  # noqa: E402
from benchmarks.claims.sweep import claim_delta, claim_likely, claim_perturb, claim_sometimes  # noqa: E402
from benchmarks.claims.write import network, update_readme, write_report  # noqa: E402
from sam_cli import api  # noqa: E402


def measure(report, rows, plans, only=None):
    """Every statement of the registry (or those of `only`, of SEPARATE), measured and judged, in the
    registry's order."""
    if only:
        claim_dimension(report, rows["dimension"], rows["dimension_sweep"])
        return check(report, [s for s in STATEMENTS if s.id in only])
    at, Rcs, Ls = claim_relstd(report, rows["silo_rc_L"], plans["silo_rc_L"], rows["janssen_qmodel"],
                               plans["janssen_qmodel"])
    claim_tail(report, at, Rcs, Ls)
    claim_perturb(report, rows["sweep_L"])
    claim_sometimes(report, rows["sweep_L"])
    claim_likely(report, rows["sweep_L"])
    claim_avalanche(report, rows["silo_rc_L"])
    claim_paths(report, rows["silo_rc_L"])
    claim_delta(report, rows["sweep_L"])
    claim_phases(report, rows["scan_b_p"], rows["scan_rc"], rows["traces"])
    claim_critical(report, rows["critical"], rows["critical_deep"] + rows["critical_third"])
    claim_irregular(report, rows["traces"])
    claim_jamming(report, rows["jamming"])
    claim_random_walk(report, rows["traces"], rows["critical_deep"])
    claim_janssen(report, at, Rcs, Ls, rows["janssen_qmodel"], plans["janssen_qmodel"], plans["silo_rc_L"])
    claim_dimension(report, rows["dimension"], rows["dimension_sweep"])
    network(report, rows["silo_rc_L"])
    check(report, STATEMENTS)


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
    args = parser.parse_args(argv)
    if (args.quick or args.only) and args.out is None:
        parser.error("--quick and --only need --out (docs/paper-claims.md is the full report only)")
    only = args.only.split(",") if args.only else None
    if only and not set(only) <= set(SEPARATE):
        parser.error(f"--only takes statements of {', '.join(SEPARATE)}")
    out = (args.out or ROOT / "docs").resolve()
    from sam_cli.figure_kit import require_matplotlib

    plt = require_matplotlib()
    began = time.perf_counter()
    needed = {c for s in STATEMENTS if s.id in only for c in s.campaigns} if only else set(CAMPAIGNS)
    plans = {name: prepare(name, args.quick, out) for name in CAMPAIGNS if name in needed}
    rows, computed = {}, 0.0
    for name, plan in plans.items():
        print(f"campaign {plan.source.name}: {len(plan.points)} points", flush=True)
        rows[name], seconds = run_campaign(plan)
        computed += seconds
    report = Report(out / "paper-claims", plt, args.quick)
    for old in report.figures.glob("*.png"):  # figures of an earlier layout must not linger
        old.unlink()
    measure(report, rows, plans, only)
    records = write_report(report, out, args.quick, time.perf_counter() - began, computed, api.set_threads(None),
                           list(plans.values()), only)
    if not (args.quick or only):
        update_readme(records)
    print(f"wrote {out / 'paper-claims.md'}, {out / 'paper-claims.json'} and "
          f"{len(list(report.figures.glob('*.png')))} figures in {time.perf_counter() - began:.0f} s")


if __name__ == "__main__":
    main()
