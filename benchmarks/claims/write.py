"""Writing the report: the stress-path network, the summary table, docs/paper-claims.md and .json, the
README's summary block."""

import datetime
import json
import re

import numpy as np

from sam_cli import __version__, store
from sam_cli.limits import VERDICTS
from benchmarks.claims.common import PAPER, README_BEGIN, README_END, ROOT, RULES, pm2, table, value_of


NOT_JUDGED = """- **The model is close in spirit to self-organised criticality** (§2, after P4): an analogy, not a
  measurable statement.
- **Granular matter is extremely 'fragile', i.e. sensitive to small perturbations, and the model
  captures it** (§2, after P4): the paper's summary of P3, P4, P11 and P15 ("in that sense"), not a
  measurement of its own; those four statements are its parts, each judged."""


def network(report, rows):
    """The stress-path network of the paper's figure (§2): the first silo's fields at the R_c nearest 0.5
    and the smallest L of the silo campaign, drawn by sam's own silo figure; kept as report.network."""
    from sam_cli.plots import figures_of

    pick = min(rows, key=lambda row: (abs(float(value_of(row[0], "arching.R_c")) - 0.5), float(value_of(row[0], "lattice.L"))))
    root, summary, data = store.read_data(pick[0].path)
    drawn = dict(figures_of(root, summary, data))
    if "network_0" in drawn:
        report.network = (report.save(drawn["network_0"], "network"), float(value_of(pick[0], "lattice.L")),
                          float(value_of(pick[0], "arching.R_c")))


def summary_table(records, docs=""):
    """The summary: one row per statement from the JSON records, paper first."""
    def rows(paper):
        out = []
        for r in records:
            if (r["paper_statement"] is not None) != paper:
                continue
            value = r["shown"] or pm2(*(np.nan if r[k] is None else r[k] for k in ("value", "stat_err", "syst_err")))
            where = r["paper_location"].split(" (")[0] if paper else "—"
            out.append([r["id"], r["title"], where, r["quantity"], value,
                        "—" if r["reference_value"] is None else f"{r['reference_value']:g}", f"**{r['verdict_detail']}**",
                        f"[{r['figure']}]({docs}paper-claims/{r['figure']}.png)"])
        return out

    header = ["#", "statement", "where", "decisive quantity", "value ± stat ± syst", "law", "verdict", "figure"]
    return ("The paper's statements:\n\n" + table(header, rows(True)) + "\n\nBeyond the paper (the project's own "
            "checks, judged the same way):\n\n" + table(header, rows(False)))


def write_report(report, out, quick, seconds, computed, threads, plans, only=None, measurements=None):
    records = []
    for c in report.claims:
        rec = c.record()
        rec.update(title=c.title, figure=c.figure, shown=c.shown)
        records.append(rec)
    paper = [c for c in report.claims if c.paper_statement is not None]
    beyond = [c for c in report.claims if c.paper_statement is None]
    counts = {}
    for c in report.claims:
        counts.setdefault(c.word(), []).append(c.id)
    folder = out.relative_to(ROOT).as_posix() + "/" if out.is_relative_to(ROOT) else "OUT/"
    flags = f" --only {','.join(only)} --out {folder.rstrip('/')}" if only else ""
    where = folder if only or not quick else "OUT/"
    judged = (f"Every verdict, table and figure below was made from the measurements in `{where}{measurements[0]}` "
              f"alone (written {measurements[2]}, SHA-256 {measurements[1][:16]}…; `python benchmarks/paper_claims.py "
              f"--judge {where}{measurements[0]}` makes them again in seconds), which record the campaign points read "
              "and their checksums. " if measurements else "")
    head = f"""# Which of the paper's statements the model reproduces

Written by `python benchmarks/paper_claims.py{' --quick' if quick else ''}{flags}` (sam {__version__},
{datetime.date.today().isoformat()}) with `{where}paper-claims.json`, the same numbers as data. {judged}The
campaigns took {computed / 60:.1f} min of computation on {threads} threads (the sum of their points' wall
times, as their files record them); this run of the script took {seconds / 60:.1f} min (points already
done are read, not run again).
{'**A --quick report: reduced campaigns, not the measurement of record.**' if quick else ''}
{f"**A partial report (`--only {','.join(only)}`): these statements alone, by the same code and rules as the full report, from their own campaigns.**" if only else ''}
Every number comes from the campaigns of `configs/paper/` ({', '.join(f'`{p.source.name}`' for p in plans)});
their results files, each with its resolved spec and provenance, are under
`{'OUT/results' if quick else 'results/paper'}/`. The paper is {PAPER} (its sections are cited as §1
Introduction, §2 The SAM, §3 Stick-slip motion); docs/model.md describes the model as `sam` simulates it.

{RULES}

## Summary

"""
    summary = summary_table(records)
    short = "; ".join(f"{w}: {', '.join(counts[w])}" for w in VERDICTS if w in counts)
    unlike = [c for c in report.claims if c.word() not in ("holds", "holds asymptotically")]
    parts = [head, summary, f"\n\nIn short: {short}.\n\n## Where the model and the paper do not (yet) agree\n\n"
             + "\n".join(f"- **{c.id}** ({c.title}): {c.verdict}; {c.quantity} = "
                         f"{c.shown or pm2(c.value, c.stat_err, c.syst_err)}"
                         + ("" if c.reference_value is None else f" against the law's {c.reference_value:g}") + "."
                         for c in unlike) + "\n"]
    if report.network is not None:
        name, L, R_c = report.network
        parts.append(f"\n## The stress-path network\n\nThe paper's figure of the model (§2) shows the paths along which "
                     f"the weight flows down, where arches form and where links are cut. `sam` keeps the fields w(i, n) "
                     f"and q+(i, n) of each point's first silo; here R_c = {R_c:g}, L = {L:g} of the campaign `silo_rc_L`, "
                     "drawn by `sam plot` (the width of a link the weight it carries).\n\n"
                     f"![network](paper-claims/{name}.png)\n")
    for title, claims in (("The paper's statements", paper), ("Beyond the paper", beyond)):
        parts.append(f"\n## {title}\n")
        for c in claims:
            said = (f"**The paper** ({c.paper_location}): {c.paper_statement}\n\n" if c.paper_statement else
                    f"**Not a statement of the paper** ({c.paper_location}).\n\n")
            value = c.shown or pm2(c.value, c.stat_err, c.syst_err)
            law = "" if c.reference_value is None else f" (the law: {c.reference_value:g})"
            parts.append(f"\n### {c.id}. {c.title}\n\n{said}**Measured**: {c.details}\n\n"
                         f"![{c.id}](paper-claims/{c.figure}.png)\n\n*Figure {c.id}.* {c.caption}\n\n"
                         f"**Verdict: {c.verdict}.** {c.quantity}: {value}{law}.\n")
    parts.append("\n## Statements not judged here\n\n" + NOT_JUDGED + "\n")
    parts.append("\n## Appendix: the long tables\n\n" + "\n\n".join(c.appendix for c in report.claims if c.appendix)
                 + "\n")
    store.atomic_text(out / "paper-claims.md", "".join(parts))
    store.atomic_text(out / "paper-claims.json", json.dumps(records, indent=1, ensure_ascii=False) + "\n")
    return records


def update_readme(records):
    readme = ROOT / "README.md"
    text = readme.read_text()
    block = f"{README_BEGIN}\n{summary_table(records, 'docs/')}\n{README_END}"
    pattern = re.compile(re.escape(README_BEGIN) + ".*?" + re.escape(README_END), re.S)
    if not pattern.search(text):
        raise SystemExit(f"README.md has no block between {README_BEGIN!r} and {README_END!r}")
    store.atomic_text(readme, pattern.sub(lambda _: block, text))
