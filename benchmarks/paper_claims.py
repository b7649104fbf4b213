"""Which of the paper's statements the model reproduces: docs/paper-claims.md
and docs/paper-claims.json.

    python benchmarks/paper_claims.py                  # the campaigns of configs/paper/ (33 min on 2 cores from a fresh clone)
    python benchmarks/paper_claims.py --quick --out /tmp/claims   # fewer points and samples: a few minutes

Each statement of Claudin & Bouchaud's paper is measured by the campaigns of
configs/paper/ (points already done are not rerun) and judged by the rules
written at the top of the report (RULES below, fixed before the campaigns
ran): every verdict weighs the statistical and the systematic error, and a
law about a limit is judged by the extrapolation to it. The full run writes
docs/paper-claims.md, docs/paper-claims.json, the figures in
docs/paper-claims/ and the summary block of the README; --quick writes the
same report from reduced campaigns (their files are kept under OUT) to OUT
and leaves the docs and the README alone.
"""

import argparse
import datetime
import json
import math
import re
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import tomli_w

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sam_cli import __version__, api, store  # noqa: E402
from sam_cli import campaign as campaigns  # noqa: E402
from sam_cli import spec as specs  # noqa: E402
from sam_cli.estimators import (compare_tails, fit_janssen, jackknife_groups, rank_correlation,  # noqa: E402
                                truncated_power_law_mle, unit_groups)
from sam_cli.experiments.stickslip import (WINDOWS, critical_exponent, two_state_errors,  # noqa: E402
                                           two_state_free_slope, two_state_tau)
from sam_cli.finite_size import local_exponents, scale  # noqa: E402
from sam_cli.limits import (RESOLUTION, SIGMAS, VERDICTS, agrees, chi2_sf, independent_covariance,  # noqa: E402
                            limit, nested_covariance, total, verdict, verdict_over)
from sam_cli.formatting import with_error  # noqa: E402
from sam_cli.lattice import mean_field_profile, q_model_screening_length  # noqa: E402
from sam_cli.plots import save_figures  # noqa: E402

BAND = (0.10, 0.25)  # P1: the experiments' range of std(W)/<W> the paper's introduction quotes
NEGLIGIBLE = 0.1  # P3: |rank correlation| below this is no correlation (Cohen's "small" effect)
SINGLE = 0.1  # P3: "a very small change": decades of dR_c where at most this fraction rearranges


def verdict_word(text):
    """Which of the five verdicts a verdict's text is (the longest that starts it)."""
    return max((w for w in VERDICTS if text.startswith(w)), key=len)


CAMPAIGNS = ("silo_rc_L", "janssen_qmodel", "sweep_L", "scan_b_p", "scan_rc", "critical", "traces")
# --quick: the same campaigns on fewer points and samples (overrides of the base, replaced grid lists).
QUICK_PISTON = {"piston.steps": 5000, "piston.n_runs": 4, "piston.n_fresh": 4000, "scan.n_alpha": 21}
QUICK = {
    "silo_rc_L": ({"ensemble.n_silos": 2000}, {"arching.R_c": [0.3, 0.6, 1.0], "lattice.L": [10, 20, 40]}),
    "janssen_qmodel": ({}, {"lattice.L": [10, 20, 40], "lattice.H": [1500, 6000, 24000],
                            "ensemble.n_silos": [200, 200, 100]}),
    "sweep_L": ({}, {"lattice.L": [10, 20, 40], "ensemble.n_silos": [80, 20, 8], "sweep.perturbations": [500, 2000, 5000]}),
    "scan_b_p": (QUICK_PISTON | {"scan.p": [0.05, 0.1]}, {"lattice.b": [0.5, 0.75]}),
    "scan_rc": (QUICK_PISTON | {"scan.R_c": [0.3, 0.6]}, {"piston.p": [0.1]}),
    "critical": (QUICK_PISTON | {"scan.p": [0.1], "scan.alpha_min": 0.8, "scan.n_alpha": 11, "scan.refine_points": 6},
                 {"lattice.b": [0.75]}),
    "traces": ({"piston.steps": 4000, "piston.n_fresh": 4000}, {}),
}
README_BEGIN = "<!-- paper-claims summary: written by benchmarks/paper_claims.py -->"
README_END = "<!-- end of the paper-claims summary -->"
PAPER = "Claudin & Bouchaud, the scalar arching model"

RULES = f"""How the verdicts are made. These rules were written before the campaigns of this report ran
(they replace those of the earlier report, whose finite-distance verdicts a reader of the paper
could not accept); the three analysis details settled after a first look at the new campaigns are
listed at the end, with why. No fit range, window or tolerance was moved.

- Every value is quoted as value ± stat ± syst. The statistical error comes from the samples
  (jackknife over groups of silos or runs, or a fit's covariance); the systematic error is what an
  analysis choice the law does not fix is worth (the correction form of an extrapolation, a fit
  window, the estimator of α_c, the definition of λ), each stated where it is made. The total error
  is σ = √(stat² + syst²); a value agrees with a law when it lies within {SIGMAS:g} σ of it.
- **holds**: the statement is true at every case measured, within {SIGMAS:g} σ.
- **holds asymptotically**: a law about a limit (large L, α → α_c, long τ) whose finite-distance
  values approach it, and whose extrapolation to the limit agrees with it within {SIGMAS:g} σ.
- **holds only where ...**: true in the cases named, and false (beyond {SIGMAS:g} σ) in the others.
- **contradicted**: false beyond {SIGMAS:g} σ in every case, or the extrapolation to the limit
  disagrees with the law beyond {SIGMAS:g} σ.
- **undecided**: the total error is too large to tell ({SIGMAS:g} σ above {100 * RESOLUTION:g} % of the
  law's own number), or the limit cannot be extrapolated; the verdict says what would decide.
- Limits follow `sam_cli.limits` (docs/accuracy.md section 7), for extrapolations in L (`sam
  scaling` for power laws of a campaign table) and of exponents measured on shrinking windows (in α,
  or from τ_min upwards, in the window's width, with the covariance of nested samples): several
  correction forms (c/x, c/x + c₂/x², c x^-ω with ω in [0.5, 3], and each without the smallest x),
  those with a χ² p-value of at least 0.01 acceptable; the limit is the simplest acceptable form's,
  its systematic error half the spread over all acceptable forms; no error is scaled by √(χ²/dof); a
  sequence with no acceptable form, or whose last three values do not approach monotonically, has no
  limit and its verdict is undecided.
- Statement-specific readings, fixed with the rules: the paper's "as large as 20 %, as found
  experimentally" is judged against the range its introduction gives for experiments,
  {100 * BAND[0]:g}–{100 * BAND[1]:g} %, at the largest L, the change since the L before counting as the
  systematic error of that limit (how the spread goes on with L is measured beside it): it holds where
  some arching R_c lies in that range and reaches 20 % (a larger spread elsewhere is "as large as",
  not against it; this reading replaced "every R_c in the range", which the words do not say); "not correlated" is judged by the size of the
  correlation, |ρ| < {NEGLIGIBLE:g} (a "small" effect in Cohen's convention), not by its significance, and
  against the change of R_c of the perturbation experiment, restricted to the "very small"
  changes: decades of δR_c where at most {100 * SINGLE:g} % of the perturbations rearrange the network.
- A power-law tail (P2) is judged at the largest L by Vuong's likelihood-ratio test of a power law
  against an exponential on the window the KS distance selects (Clauset, Shalizi and Newman), its
  v_min above the mean: R > {SIGMAS:g} favours the power law, R < -{SIGMAS:g} the exponential, and a
  favoured power law counts only where the bootstrap goodness of fit finds it plausible (p >= 0.1);
  the ratio against a lognormal is shown beside it. `sam` has its own fitters
  (`sam_cli.estimators`, unit-tested on samples of known laws) rather than the `powerlaw` package,
  which needs the raw samples (`sam` keeps w(i, H) as histograms) and would add scipy to the
  dependencies the users fixed.
- Settled after the first look: (1) for P8 and P9 the code first took a fit with one correction
  term as the limit; it now follows the rule above (window exponents extrapolated to zero width)
  and keeps that fit as the systematic check (the verdicts were "undecided" either way); (2) the
  √(χ²/dof) scaling of a poor extrapolation's statistical error, added when λ's extrapolations showed
  χ²/dof up to 10³, was since replaced by refusing the forms that do not fit (above); (3) α_c of the critical laws is the drift's zero
  only: the static estimate from π is a different quantity (where fresh configurations jam), so its
  distance is shown beside the exponents but not counted as their systematic error."""


# ---------------------------------------------------------------- campaigns

def prepare(name, quick, out):
    """The campaign of configs/paper/NAME.toml, or its reduced --quick copy
    (written to OUT/campaigns/NAME.toml, with its results under OUT)."""
    path = ROOT / "configs" / "paper" / f"{name}.toml"
    if not quick:
        return campaigns.load_campaign(path)
    data = specs.read_toml(path)
    base = data["base"] if isinstance(data["base"], dict) else specs.read_toml(path.parent / data["base"])
    overrides, grid = QUICK[name]
    data["base"] = specs.apply_overrides(base, overrides)
    data["grid"].update(grid)
    data["output"] = {"dir": str(out / "results" / name)}
    copy = out / "campaigns" / f"{name}.toml"
    copy.parent.mkdir(parents=True, exist_ok=True)
    copy.write_text(f"# --quick copy of configs/paper/{name}.toml, written by benchmarks/paper_claims.py\n"
                    + tomli_w.dumps(data))
    return campaigns.load_campaign(copy)


def run_campaign(plan):
    """Run the points not done yet (sam.campaign_run); return [(point, summary, data)] in point order and their wall time."""
    began = [time.perf_counter()]

    def notify(point, what):
        if what != "already done":
            print(f"  {plan.source.stem} point {point.index} ({point.label}): {time.perf_counter() - began[0]:.1f} s", flush=True)
        began[0] = time.perf_counter()

    api.campaign_run(plan, notify=notify)
    rows = []
    for point in plan.points:
        root, summary, datasets = store.read_results(point.path)
        rows.append((point, summary, {name: ds.data for name, ds in datasets.items()}, root["wall_seconds"]))
    return [row[:3] for row in rows], sum(row[3] for row in rows)


def value_of(point, key):
    return point.overrides.get(key, specs.spec_dict(point.spec)[key.split(".")[0]].get(key.split(".")[1]))


# ---------------------------------------------------------------- numbers, errors and verdicts

def pm(value, err):
    """value ± err with the digits the error supports (sam_cli.formatting)."""
    if not np.isfinite(value):
        return "n/a"
    if not (np.isfinite(err) and err > 0):
        return f"{value:.3g}"
    return " ± ".join(with_error(value, err))


def pm2(value, stat, syst):
    """value ± stat ± syst, the digits set by the larger error."""
    if not np.isfinite(value):
        return "n/a"
    big = max(e for e in (stat, syst, 0.0) if np.isfinite(e))
    if big <= 0:
        return f"{value:.4g}"
    digits = max(0, 1 - int(math.floor(math.log10(big))))
    return " ± ".join(f"{v:.{digits}f}" for v in (value, stat if np.isfinite(stat) else 0, syst if np.isfinite(syst) else 0))


def asymptotic_verdict(finite, limit_, target, decide):
    """sam_cli.limits.verdict on a law about a limit, with what would decide
    where it is undecided. `finite`: [(value, error)] in the order of
    approach; `limit_`: (value, stat, syst) of the extrapolation, NaN where
    the sequence has not converged."""
    value, stat, syst = limit_
    word = verdict(value, stat, syst, target, bool(np.isfinite(value)), finite,
                   "the sequence has not converged (no acceptable correction form, or it turns round or still drifts)")
    return f"{word}; {decide}" if word.startswith("undecided") else word


def extrapolate(x, values, errors, nested=False):
    """(limit, stat, syst, chi^2/dof, c) of the values at x by sam_cli.limits
    (c and chi^2/dof of the best acceptable form; NaN where not converged)."""
    keep = [k for k in range(len(x)) if np.isfinite(values[k]) and np.isfinite(errors[k]) and errors[k] > 0]
    xs, vs, es = [float(x[k]) for k in keep], [float(values[k]) for k in keep], [float(errors[k]) for k in keep]
    found = limit(xs, vs, nested_covariance(es) if nested else independent_covariance(es))
    best = next((f for f in found.fits if f.form == found.best), None)
    if best is None or not found.converged:
        return np.nan, np.nan, np.nan, np.nan, np.nan
    return found.value, found.stat, found.syst, best.chi2 / best.dof, best.coefficients[1]


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def ranges(values, flags):
    """The values whose flag is set, consecutive grid values joined: '0.1-0.4, 0.7'."""
    runs, current = [], []
    for v, f in zip(values, flags):
        if f:
            current.append(v)
        elif current:
            runs.append(current)
            current = []
    if current:
        runs.append(current)
    return ", ".join(f"{r[0]:g}" if len(r) == 1 else f"{r[0]:g}–{r[-1]:g}" for r in runs)


def finite(v):
    return v if np.isfinite(v) else None


@dataclass
class Claim:
    id: str
    paper_statement: str | None  # in the report's words; None for the checks beyond the paper
    paper_location: str
    title: str
    quantity: str
    value: float
    stat_err: float
    syst_err: float
    reference_value: float | None
    verdict: str
    campaigns: list
    figure: str
    caption: str
    details: str
    appendix: str = ""
    shown: str = ""  # the value column of the summary where value ± stat ± syst needs words

    def word(self):
        return verdict_word(self.verdict)

    def record(self):
        out = {k: v for k, v in asdict(self).items() if k in JSON_KEYS}
        for k in ("value", "stat_err", "syst_err", "reference_value"):
            out[k] = finite(float(out[k])) if out[k] is not None else None
        out["verdict"] = self.word()
        out["verdict_detail"] = self.verdict
        return out


JSON_KEYS = ("id", "paper_statement", "paper_location", "quantity", "value", "stat_err", "syst_err",
             "reference_value", "verdict", "campaigns")


TAIL_BOOTSTRAP = (100, 20)  # synthetic histograms of the tails' goodness of fit: the report, its --quick variant


class Report:
    def __init__(self, figures, plt, quick=False):
        self.figures, self.plt, self.claims = figures, plt, []
        self.tail_bootstrap = TAIL_BOOTSTRAP[quick]
        self.network = None  # (figure name, L) of the stress-path network

    def add(self, claim):
        self.claims.append(claim)

    def save(self, fig, name):
        save_figures([(name, fig)], self.figures, None)
        return name


# ---------------------------------------------------------------- the silo: P1, P2, B1-B3

def grid_of(rows, key):
    return sorted({float(value_of(p, key)) for p, _, _ in rows})


def scaling_by(plan, y, by):
    """`sam scaling` of the campaign's table (y against lattice.L, per value of
    `by`): {group value: (local L, local e, errors, e_inf, stat, syst, chi2/dof)}."""
    result = api.scaling(api.campaign_gather(plan), "lattice.L", y, by)
    d = result.data
    groups = d[f"scaling/{by or 'group'}"]
    names = list(d["scaling/forms/name"])
    out = {}
    for k, g in enumerate(groups):
        ok = np.isfinite(d["scaling/local_x"][k])
        best = names.index(d["scaling/best_form"][k]) if d["scaling/best_form"][k] in names else None
        chi2_dof = (d["scaling/forms/chi2"][k][best] / d["scaling/forms/dof"][k][best]) if best is not None else np.nan
        out[float(g)] = (d["scaling/local_x"][k][ok], d["scaling/local_exponent"][k][ok],
                         d["scaling/local_exponent_err"][k][ok], float(d["scaling/exponent_asymptotic"][k]),
                         float(d["scaling/exponent_asymptotic_err"][k]), float(d["scaling/exponent_asymptotic_syst"][k]),
                         float(chi2_dof))
    return out


def local_text(fit):
    at, e, err = fit[:3]
    return ", ".join(f"{a:.3g}: {pm(v, s)}" for a, v, s in zip(at, e, err))


def claim_relstd(report, rows, plan, qrows, qplan):
    plt = report.plt
    Rcs, Ls = grid_of(rows, "arching.R_c"), grid_of(rows, "lattice.L")
    at = {(float(value_of(p, "arching.R_c")), float(value_of(p, "lattice.L"))): (s, d) for p, s, d in rows}
    arching = [r for r in Rcs if r < 1]
    big, half = Ls[-1], Ls[-2] if len(Ls) > 1 else Ls[-1]
    rel = {k: (s["W_relstd"], s["W_relstd_err"]) for k, (s, _) in at.items()}
    drift = {r: abs(rel[(r, big)][0] - rel[(r, half)][0]) for r in Rcs}  # the finite-size drift: syst
    sigma = {r: total(rel[(r, big)][1], drift[r]) for r in Rcs}
    inside = {r: BAND[0] - SIGMAS * sigma[r] <= rel[(r, big)][0] <= BAND[1] + SIGMAS * sigma[r] for r in arching}
    scaled = scaling_by(plan, "W_relstd", "arching.R_c")
    where = ranges(arching, [inside[r] for r in arching])
    # "as large as 20 %, as found experimentally": the spread reaches the experiments' range somewhere in the
    # arching regime; a larger spread at other R_c does not contradict "as large as"
    reaches = {r: rel[(r, big)][0] + SIGMAS * sigma[r] >= 0.2 for r in arching}
    word = (f"holds (in the experiments' range at R_c = {where}, L = {big:g}; larger elsewhere)"
            if any(inside[r] and reaches[r] for r in arching) else
            "contradicted" if not any(reaches.values()) else
            f"undecided: the spread passes 20 % but never lies in {100 * BAND[0]:g}–{100 * BAND[1]:g} % at L = {big:g}")
    ref = min(arching, key=lambda r: abs(r - 0.5))
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    ax.axhspan(*BAND, color="0.88", label=f"experiments, {100 * BAND[0]:g}–{100 * BAND[1]:g} %")
    ax.axhline(0.2, color="0.5", ls="--", lw=0.8, label="the paper's 20 %")
    for r in Rcs:
        ax.errorbar(Ls, [rel[(r, L)][0] for L in Ls], yerr=[rel[(r, L)][1] for L in Ls], fmt="o-" if r < 1 else "s-k",
                    ms=3, capsize=2, label=f"R_c = {r:g}" + (" (no arching)" if r >= 1 else ""))
    q = [rel[(Rcs[-1], L)][0] for L in Ls] if Rcs[-1] >= 1 else None
    if q:
        ax.plot(Ls, q[0] * (np.array(Ls) / Ls[0]) ** -1.0, ":", color="k", lw=0.8, label=r"$\propto 1/L$ (guide)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(Ls, [f"{L:g}" for L in Ls])
    ax.minorticks_off()
    ax.set_xlabel("$L$ (b = 5)")
    ax.set_ylabel(r"std$(W)$ / $\langle W \rangle$")
    ax.legend(fontsize=6, ncol=2)
    lo_hi = []
    for r in sorted({arching[0], ref, Rcs[-1]}):
        s, d = at[(r, big)]
        edges, counts = d["hist/W/edges"], d["hist/W/counts"]
        nz = np.nonzero(counts)[0]
        lo_hi += [edges[nz[0]], edges[nz[-1] + 1]]
        ax2.stairs(counts / (counts.sum() * np.diff(edges)), edges, label=f"R_c = {r:g}: std/mean {s['W_relstd']:.3f}")
    ax2.set_xlim(min(lo_hi), max(lo_hi))
    ax2.set_xlabel(r"$W / \langle W \rangle$")
    ax2.set_ylabel("$P(W)$")
    ax2.set_title(f"L = {big:g}", fontsize=9)
    ax2.legend(fontsize=7)
    figure = report.save(fig, "P1_relstd")
    limit_rows = [[f"{r:g}", pm(rel[(r, big)][0], rel[(r, big)][1]), f"{drift[r]:.2g}",
                   local_text(scaled[r]), pm2(*scaled[r][3:6]), "in the band" if inside.get(r) else
                   ("outside" if r < 1 else "no arching")] for r in Rcs]
    qm = scaled.get(Rcs[-1]) if Rcs[-1] >= 1 else None
    # the baseline without arching compared at saturation: the pure q-model of janssen_qmodel, H = 15 L^2
    qsat = sorted((float(value_of(p, "lattice.L")), s["W_relstd"], s["W_relstd_err"], depth(d) / s["lambda"])
                  for p, s, d in qrows)
    qscaled = scaling_by(qplan, "W_relstd", None)[0.0]
    saturated_text = (
        " At saturation (campaign `janssen_qmodel`, the same walls and q law without arching, H = 15 L², "
        + ", ".join(f"L = {L:g}: {pm(v, e)} ({h:.3g} λ deep)" for L, v, e, h in qsat)
        + f"; e_∞ = {pm2(*qscaled[3:6]) if np.isfinite(qscaled[3]) else 'none (not converged)'}) the spread without "
        "arching is what the comparison needs: the silo_rc_L baseline at R_c = 1 is only "
        + ", ".join(f"{depth(at[(Rcs[-1], L)][1]) / at[(Rcs[-1], L)][0]['lambda']:.2g}" for L in Ls
                    if Rcs[-1] >= 1 and np.isfinite(at[(Rcs[-1], L)][0]["lambda"]))
        + " λ deep (H = 10 L while λ ~ L²), not saturated.")
    details = (
        f"std(W)/<W> over {int(at[(ref, big)][0]['n_silos'])} silos per point (campaign `silo_rc_L`, b = 5: H = 10 L, "
        f"uniform q law, L = {Ls[0]:g}–{big:g}). The decisive value is R_c = {ref:g} at L = {big:g}; the systematic "
        f"error of each value at L = {big:g} is its change since L = {half:g}, the finite-size drift that remains. "
        f"`sam scaling` of W_relstd against L gives the local exponents of std/mean ~ L^e and their limit e_∞: "
        f"with arching from {min(scaled[r][3] for r in arching):+.2g} to {max(scaled[r][3] for r in arching):+.2g} "
        "(e_∞ = 0: a spread that stays finite as L grows; errors in the table), without arching "
        + (f"e_∞ = {pm2(*qm[3:6])}" + (": the spread of W vanishes as L grows, so the model reaches the paper's "
                                       "20 % only with arches" if qm[3] + SIGMAS * total(*qm[4:6]) < 0 else "")
           if qm else "not measured") + "." + saturated_text + "\n\n"
        + table(["R_c", f"value at L = {big:g}", "syst", "local e of std/mean vs L (at L)", "e_∞ ± stat ± syst",
                 f"{100 * BAND[0]:g}–{100 * BAND[1]:g} %"], limit_rows))
    cells = [[f"{r:g}"] + [pm(*rel[(r, L)]) for L in Ls] for r in Rcs]
    report.add(Claim(
        "P1", "Over an ensemble of silos filled alike, the relative spread std(W)/<W> of the apparent weight "
        "can be as large as about 20 %, the size seen in experiments (which the introduction puts at 10–25 %). "
        "Read here as: somewhere in the arching regime the spread lies in the experiments' range and reaches "
        "20 %; a larger spread at other R_c does not contradict \"as large as\".",
        "§2 (The SAM), paragraph on the walls and the p.d.f. of W; experiments: §1 (Introduction), first paragraph",
        "std(W)/<W> is about 20 %, as in experiments", f"std(W)/<W>, arching silo, R_c = {ref:g}, L = {big:g}",
        rel[(ref, big)][0], rel[(ref, big)][1], drift[ref], None, word, ["silo_rc_L"], figure,
        f"Left: std(W)/<W> against L at each R_c (b = 5), the experiments' band and the paper's 20 %; R_c = 1 "
        f"(black) has no arching; dotted: a 1/L guide. Right: P(W) at L = {big:g} for three R_c.", details,
        "#### P1: std(W)/<W> at every point\n\n" + table(["R_c"] + [f"L = {L:g}" for L in Ls], cells)))
    return at, Rcs, Ls


def crossover(Rcs, R):
    """R_c* where Vuong's R (power law against exponential) peaks on the R_c grid: the vertex of the
    parabola through the largest value and its neighbours (the grid's end where it peaks there), with
    a third of the grid step as its error."""
    k = int(np.nanargmax(R))
    step = Rcs[1] - Rcs[0] if len(Rcs) > 1 else np.nan
    if 0 < k < len(Rcs) - 1 and np.all(np.isfinite(R[k - 1:k + 2])):
        a, b, c = R[k - 1], R[k], R[k + 1]
        curvature = a - 2 * b + c
        shift = 0.5 * (a - c) / curvature if curvature < 0 else 0.0
        return Rcs[k] + shift * step, step / 3
    return Rcs[k], step / 3


def claim_tail(report, at, Rcs, Ls):
    plt = report.plt
    tails = {k: compare_tails(d["hist/w_bottom/counts"], d["hist/w_bottom/edges"], n_boot=report.tail_bootstrap, seed=i)
             for i, (k, (_, d)) in enumerate(sorted(at.items()))}
    # favoured over an exponential, and plausible in itself (the bootstrap goodness of fit)
    power = {k: t["status"] == "ok" and t["lr_normalised"] > SIGMAS and t["plausible"] for k, t in tails.items()}
    big = Ls[-1]
    favoured = [r for r in Rcs if power[(r, big)]]
    where = ranges(Rcs, [power[(r, big)] for r in Rcs])
    best = max(favoured, key=lambda r: sum(power[(r, L)] for L in Ls)) if favoured else None
    if best is not None:
        series = [(L, tails[(best, L)]) for L in Ls if power[(best, L)]]
        e_inf, stat, syst, chi2, c = extrapolate([L for L, _ in series], [t["gamma"] for _, t in series],
                                                 [t["gamma_err"] for _, t in series])
        word = ("holds" if all(power.values()) else
                f"holds only where R_c = {where} (power law favoured at L = {big:g}; exponential elsewhere)")
    else:
        series, e_inf, stat, syst, chi2, c = [], np.nan, np.nan, np.nan, np.nan, np.nan
        word = "contradicted" if all(tails[(r, big)]["lr_normalised"] < -SIGMAS for r in Rcs) else (
            "undecided: neither law favoured at the largest L (larger L would decide)")
    # the tail at fixed R_c as L grows, and the crossover R_c*(L) where it is most power-law-like
    arching = [r for r in Rcs if r < 1]
    lost = [r for r in arching if any(power[(r, L)] for L in Ls) and not power[(r, big)]]
    star = {L: crossover(np.array(arching), np.array([tails[(r, L)]["lr_normalised"] for r in arching])) for L in Ls}
    move = extrapolate(Ls, [star[L][0] for L in Ls], [star[L][1] for L in Ls])
    lnL = np.log(np.array(Ls))
    w = np.array([1 / star[L][1] ** 2 for L in Ls])
    slope = float(np.sum(w * (lnL - np.average(lnL, weights=w)) * [star[L][0] for L in Ls])
                  / np.sum(w * (lnL - np.average(lnL, weights=w)) ** 2)) * math.log(2)
    crossover_text = (
        f"At fixed R_c the tail goes away as L grows: it is favoured and plausible at some L but not at L = {big:g} "
        f"for R_c = {', '.join(f'{r:g}' for r in lost) or 'none'}. The R_c where the tail is most power-law-like "
        "(R_c*(L), the peak of R over R_c, error a third of the grid step) moves with L: "
        + ", ".join(f"L = {L:g}: {pm(*star[L])}" for L in Ls)
        + f", by {slope:+.3f} per doubling of L (weighted line in ln L); its limit by the rules of the extrapolations: "
        + (pm2(*move[:3]) if np.isfinite(move[0]) else "none (the sequence has not converged)") + ". ")
    if best is not None:
        word += f"; a crossover that moves with L (R_c* = {star[Ls[0]][0]:.2f} at L = {Ls[0]:g}, {star[big][0]:.2f} at L = {big:g})"
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for L in Ls:
        if best is None:
            break
        edges, counts = at[(best, L)][1]["hist/w_bottom/edges"], at[(best, L)][1]["hist/w_bottom/counts"]
        p = counts / (counts.sum() * np.diff(edges))
        centre = np.sqrt(edges[:-1] * edges[1:])
        t = tails[(best, L)]
        line = ax.plot(centre[p > 0], p[p > 0], "o", ms=2.5, mfc="none",
                       label=f"L = {L:g}: R = {t['lr_normalised']:+.0f}")[0]
        if t["status"] == "ok":
            v = np.geomspace(t["v_min"], t["v_max"], 40)
            sel = (centre >= t["v_min"]) & (centre <= t["v_max"]) & (p > 0)
            amp = np.exp(np.mean(np.log(p[sel]) + t["gamma"] * np.log(centre[sel])))
            ax.plot(v, amp * v ** -t["gamma"], "-", color=line.get_color(), lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$v = w(i, H) / \langle w \rangle$")
    ax.set_ylabel("$P(v)$")
    ax.set_title(f"R_c = {best:g}; lines: the power law $v^{{-\\gamma}}$ on its KS window" if best is not None else "",
                 fontsize=9)
    ax.legend(fontsize=7)
    if series:
        x = np.array([1 / L for L, _ in series])
        ax2.errorbar(x, [t["gamma"] for _, t in series], yerr=[t["gamma_err"] for _, t in series], fmt="o", ms=4,
                     capsize=2, label=f"γ(L), R_c = {best:g}")
        if np.isfinite(e_inf):
            g = np.linspace(0, x.max() * 1.05, 20)
            ax2.plot(g, e_inf + c * g, "--", color="0.4", label=f"γ∞ + c/L: γ∞ = {pm2(e_inf, stat, syst)}")
            ax2.errorbar([0], [e_inf], yerr=[total(stat, syst)], fmt="s", color="k", capsize=3)
    ax2.set_xlabel("1 / L")
    ax2.set_ylabel("tail exponent γ")
    ax2.legend(fontsize=7)
    figure = report.save(fig, "P2_tail")
    cells = []
    for (r, L), t in sorted(tails.items()):
        law = ("power law" if power[(r, L)] else "favoured, not plausible" if t["lr_normalised"] > SIGMAS
               else "exponential" if t["lr_normalised"] < -SIGMAS
               else "neither") + ("" if t["status"] == "ok" else " (tail shorter than a decade above the mean)")
        cells.append([f"{r:g}", f"{L:g}", f"{t['v_min']:.3g}–{t['v_max']:.3g}" if np.isfinite(t["v_min"]) else "—",
                      pm(t["gamma"], t["gamma_err"]), f"{t['deviance_per_dof']:.3g}", f"{t['lr_normalised']:+.1f}",
                      f"{t['lr_lognormal_normalised']:+.1f}", f"{t['gof_p']:.2f}", law])
    details = (
        "Tail of v = w(i, H)/<w> (<w>: the mean of the same silo's bottom row) from each point's histogram (10 log "
        "bins per decade): the window [v_min, v_max] of at least a decade whose power-law fit is closest in KS "
        "distance (its v_min above the mean), and on it Vuong's normalised likelihood ratios R of that power law "
        "against an exponential and R_ln against a lognormal, and the power law's own goodness of fit p (the "
        "Clauset-Shalizi-Newman bootstrap on the binned histogram, v_min chosen again in each synthetic one). "
        "The power law counts as favoured where R > 4 and it is plausible (p >= 0.1). It is favoured at " + "; ".join(f"L = {L:g}: R_c = {ranges(Rcs, [power[(r, L)] for r in Rcs]) or 'none'}"
                                                    for L in Ls) + ". The verdict is read at the largest L. "
        "The decisive value is the tail exponent "
        f"γ at R_c = {best if best is not None else float('nan'):g} extrapolated in L (γ(L) = γ∞ + c/L over the L where "
        f"the power law is favoured; χ²/dof {chi2:.2g}): " + ", ".join(f"L = {L:g}: {pm(t['gamma'], t['gamma_err'])}"
                                                                      for L, t in series)
        + (f". Where the power law is favoured its deviance per degree of freedom on the binned counts is "
           f"{min(t['deviance_per_dof'] for _, t in series):.3g}–{max(t['deviance_per_dof'] for _, t in series):.3g} "
           "(1 for counts drawn from that power law): γ is the slope of the tail over its window. " if series else ". ")
        + "The limit and its errors follow docs/accuracy.md section 7 (several correction forms; none where the "
          "sequence has not converged). " + crossover_text)
    report.add(Claim(
        "P2", "The distribution of the local weight on the bottom, P(w(i,H)), has a power-law tail, so very large "
        "local loads occur.", "§2 (The SAM), paragraph on the walls and the p.d.f. of W (its last sentence)",
        "P(w(i,H)) has a power-law tail", f"tail exponent γ of P(w(i,H)/<w>) at R_c = {best}, L → ∞",
        e_inf, stat, syst, None, word, ["silo_rc_L"], figure,
        f"Left: P(v) of v = w(i,H)/<w> at R_c = {best} for every L, with the power law fitted on its window; R > "
        f"{SIGMAS:g} favours the power law over an exponential. Right: γ against 1/L and its extrapolation.",
        details, "#### P2: the tail at every point\n\n" + table(
            ["R_c", "L", "window", "γ", "deviance/dof", "R", "R_ln", "p (bootstrap)", "favoured"], cells)))


def overshoot(d, s):
    """Peak of the profile over its plateau, less 1, with rows paired (n, n+1)
    so that the odd rows' one grain less does not count; its depth n and its
    statistical error (that of the paired mean at the peak)."""
    W, var = d["silo/profile_mean"], d["silo/profile_var"]
    pairs = 0.5 * (W[:-1] + W[1:])
    k = int(np.argmax(pairs))
    err = math.sqrt(max(var[k] + var[k + 1], 0.0) / 2 / s["n_silos"]) / s["W_sat"]  # upper bound: rows correlated
    return float(pairs[k] / s["W_sat"] - 1), k, err


def depth(data):
    """H of a silo point, from its profile (rows 0 .. H)."""
    return data["silo/profile_mean"].size - 1


def crossing_length(d, s):
    """The depth where the paired profile first reaches (1 - 1/e) W_sat, plus
    one row (the Janssen form's lambda if the profile were that form)."""
    W = d["silo/profile_mean"]
    pairs = 0.5 * (W[:-1] + W[1:])
    level = (1 - math.exp(-1)) * s["W_sat"]
    k = int(np.argmax(pairs >= level))
    if pairs[k] < level or k == 0:
        return np.nan
    return float(k - 1 + (level - pairs[k - 1]) / (pairs[k] - pairs[k - 1]) + 0.5 + 1)


def claim_janssen(report, at, Rcs, Ls, qrows, qplan, splan):
    plt = report.plt
    arching = [r for r in Rcs if r < 1]
    big = Ls[-1]
    ref = min(arching, key=lambda r: abs(r - 0.5))
    peaks = {k: overshoot(d, s) for k, (s, d) in at.items() if k[0] < 1 and np.isfinite(s["lambda"])}
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for L in Ls:
        s, d = at[(ref, L)]
        W = d["silo/profile_mean"]
        n = np.arange(W.size - 1) + 0.5
        ax.plot(n / L, 0.5 * (W[:-1] + W[1:]) / s["W_sat"], lw=1, label=f"L = {L:g}")
    s = at[(ref, big)][0]
    n = np.linspace(0, depth(at[(ref, big)][1]), 400)
    ax.plot(n / big, 1 - np.exp(-(n + 1) / s["lambda"]), "k--", lw=0.8, label=f"Janssen form, λ fitted (L = {big:g})")
    ax.set_xlabel("depth $n / L$")
    ax.set_ylabel(r"$W(n) / W_{sat}$")
    ax.set_xlim(0, 6)
    ax.legend(fontsize=7)
    figure = report.save(fig, "B1_janssen")
    top = max(peaks, key=lambda k: peaks[k][0])
    cells = [[f"{r:g}"] + [f"{pm(at[(r, L)][0]['lambda'], at[(r, L)][0]['lambda_err'])} "
                           f"({depth(at[(r, L)][1]) / at[(r, L)][0]['lambda']:.3g} λ deep; peak "
                           f"{100 * peaks[(r, L)][0]:+.2g} %)" if (r, L) in peaks else
                           pm(at[(r, L)][0]['lambda'], at[(r, L)][0]['lambda_err']) for L in Ls] for r in Rcs]
    # B1: saturation, judged with the larger of two definitions of lambda (the Janssen fit, the 1 - 1/e depth)
    deep = {k: (depth(d) / s["lambda"], depth(d) / crossing_length(d, s)) for k, (s, d) in at.items()
            if np.isfinite(s["lambda"])}
    saturated = {k: k in deep and min(deep[k]) >= 3 for k in at}
    n_sat = sum(saturated[(r, L)] for r in arching for L in Ls)
    word = "holds" if n_sat == len(arching) * len(Ls) else "holds only where " + "; ".join(
        f"L = {L:g}: R_c = {ranges(arching, [saturated[(r, L)] for r in arching]) or 'none'}" for L in Ls)
    h_lam, h_cross = deep[(ref, big)]
    report.add(Claim(
        "B1", None, "none: §1 recalls Janssen's effect as the known background",
        "W(n) of the arching silo saturates", f"depth H/λ of the silo, R_c = {ref:g}, L = {big:g}", h_lam, 0.0,
        abs(h_lam - h_cross), None, word, ["silo_rc_L"], figure,
        f"The mean profile W(n)/W_sat of the arching silo (R_c = {ref:g}) against depth n/L for each L, rows n and n+1 "
        "paired; dashed: the Janssen form with the fitted λ, which rises monotonically to its plateau.",
        "A silo saturates where it is at least 3 λ deep (W within e^-3 = 5 % of its plateau), λ taken as the larger "
        "of the Janssen fit's and the depth where the paired profile reaches (1 - 1/e) W_sat (the profile is not "
        f"exactly Janssen's, B6): {n_sat} of {len(arching) * len(Ls)} arching points. The decisive value is H/λ at "
        f"R_c = {ref:g}, L = {big:g}, its systematic error the difference between the two definitions of λ.",
        "#### B1, B2, B6: λ at every point (depth in λ; overshoot)\n\n" + table(["R_c"] + [f"L = {L:g}" for L in Ls], cells)))
    # B6: Janssen's form rises monotonically to its plateau; an overshoot of the mean profile departs from it
    def plateau_overshoot(k):
        s, d = at[k]
        W = d["silo/profile_mean"]
        pairs = 0.5 * (W[:-1] + W[1:])
        tail = pairs[int(0.8 * pairs.size):].mean()  # the plateau as the last fifth of the profile
        return float(pairs.max() / tail - 1)

    syst6 = {k: abs(plateau_overshoot(k) - v[0]) for k, v in peaks.items()}
    significant = {k: v[0] - SIGMAS * total(v[2], syst6[k]) > 0 for k, v in peaks.items() if saturated[k]}
    flat = [k for k, sig in significant.items() if not sig]
    word6 = ("holds" if not any(significant.values()) else "contradicted" if not flat else
             "holds only where " + "; ".join(f"L = {L:g}: R_c = {ranges(arching, [(r, L) in flat for r in arching])}"
                                              for L in Ls if any((r, L) in flat for r in arching)))
    value, err = peaks[(ref, big)][0], peaks[(ref, big)][2]
    report.add(Claim(
        "B6", None, "none: §1 recalls Janssen's effect as the known background",
        "W(n) has Janssen's monotone form", f"overshoot of the mean profile over W_sat, R_c = {ref:g}, L = {big:g}",
        value, err, syst6[(ref, big)], 0.0, word6, ["silo_rc_L"], figure,
        "As B1: the paired mean profiles and the Janssen form, which has no overshoot.",
        f"Janssen's form W_sat (1 - exp(-(n+1)/λ)) rises monotonically; the decisive value is the overshoot of the "
        f"paired mean profile above its plateau, {100 * value:+.3g} % at R_c = {ref:g}, L = {big:g}, from "
        f"{100 * min(v for v, *_ in peaks.values()):+.2g} % to {100 * peaks[top][0]:+.2g} % over the arching points "
        f"(largest at R_c = {top[0]:g}, L = {top[1]:g}), at depths of "
        f"{min(k / L for (_, L), (_, k, _) in peaks.items()):.2g}–{max(k / L for (_, L), (_, k, _) in peaks.items()):.2g} L. "
        "Its statistical error is that of the paired mean at the peak (rows taken as perfectly correlated: an upper "
        "bound); its systematic error the change when the plateau is the mean of the profile's last fifth instead "
        f"of W_sat. Significant (beyond {SIGMAS:g} total errors) at {sum(significant.values())} of {len(significant)} "
        "saturated arching points. The Janssen form's miss is the systematic error of λ that B2 takes into account.",
        shown=f"{100 * value:+.3g} %"))
    # B2: lambda ~ L with arching, by sam scaling; syst adds the (1 - 1/e) crossing's exponent
    fitted = scaling_by(splan, "lambda", "arching.R_c")
    cross = {}
    for r in arching:
        lam = [crossing_length(at[(r, L)][1], at[(r, L)][0]) for L in Ls]
        rel = [at[(r, L)][0]["lambda_err"] / at[(r, L)][0]["lambda"] for L in Ls]
        cross[r] = scale(Ls, lam, [v * e for v, e in zip(lam, rel)])["exponent_asymptotic"]
    limits = {r: (fitted[r][3], fitted[r][4], math.hypot(np.nan_to_num(fitted[r][5]), np.nan_to_num(cross[r] - fitted[r][3])))
              for r in arching}
    verdicts = {r: asymptotic_verdict(list(zip(fitted[r][1], fitted[r][2])), limits[r], 1.0, f"L beyond {big:g}")
                for r in arching}
    good = [r for r in arching if verdicts[r].startswith("holds")]
    word = (verdicts[ref] if len(good) == len(arching) else
            f"holds only where R_c = {ranges(arching, [r in good for r in arching])} (asymptotically)" if good
            else "contradicted")
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for r in arching:
        ax.errorbar(Ls, [at[(r, L)][0]["lambda"] for L in Ls], yerr=[at[(r, L)][0]["lambda_err"] for L in Ls],
                    fmt="o-", ms=3, capsize=2, label=f"R_c = {r:g}")
    Lg = np.array([Ls[0], Ls[-1]])
    lam0 = at[(ref, Ls[0])][0]["lambda"]
    ax.plot(Lg, lam0 * Lg / Ls[0], "k--", lw=0.8, label=r"$\propto L$")
    ax.plot(Lg, lam0 * (Lg / Ls[0]) ** 2, "k:", lw=0.8, label=r"$\propto L^2$")
    for scale_ax in (ax.set_xscale, ax.set_yscale):
        scale_ax("log")
    ax.set_xlabel("$L$")
    ax.set_ylabel(r"$\lambda$ (rows)")
    ax.legend(fontsize=7)
    for r in arching:
        f = fitted[r]
        line = ax2.errorbar(1 / f[0], f[1], yerr=f[2], fmt="o-", ms=3, capsize=2, label=f"R_c = {r:g}")[0]
        ax2.errorbar([0], [f[3]], yerr=[total(*limits[r][1:])], fmt="s", color=line.get_color(), capsize=3)
    ax2.axhline(1.0, color="k", ls="--", lw=0.8, label="Janssen: e = 1")
    ax2.set_xlabel("1 / L (local exponent between consecutive L)")
    ax2.set_ylabel(r"local $e$ of $\lambda \sim L^e$")
    ax2.legend(fontsize=7)
    figure = report.save(fig, "B2_lambda_arching")
    rows = [[f"{r:g}", local_text(fitted[r]), pm2(*limits[r]), f"{fitted[r][6]:.2g}", f"{cross[r]:.3f}", verdicts[r]]
            for r in arching]
    report.add(Claim(
        "B2", None, "none: §1 recalls Janssen's effect as background only", "With arching, λ grows like L",
        f"e_∞ of λ ~ L^e, R_c = {ref:g}", *limits[ref], 1.0, word, ["silo_rc_L"], figure,
        "Left: the Janssen length λ against L at several R_c, with L and L² guides. Right: the local exponents "
        "between consecutive L against 1/L, and (squares at 1/L = 0) the extrapolation e_∞ ± total error.",
        "`sam scaling` of lambda against lattice.L per R_c (campaign `silo_rc_L`): local exponents, e_∞ of "
        "e_∞ + c/L, statistical error and chi²/dof of that fit. The systematic error adds in quadrature the "
        "correction form (c₂/L²) and the definition of λ: the profile is not the Janssen form (B1), so λ is also "
        "measured as the depth where the paired profile reaches (1 - 1/e) W_sat, and the difference of its e_∞ "
        "counts.\n\n" + table(["R_c", "local e (at L)", "e_∞ ± stat ± syst", "χ²/dof", "e_∞ of the 1 - 1/e depth",
                               "verdict"], rows)))
    # B3: the pure q-model, lambda ~ L^2, and the exact lambda_L
    q = sorted(((float(value_of(p, "lattice.L")), s, d) for p, s, d in qrows), key=lambda t: t[0])
    qfit = scaling_by(qplan, "lambda", None)[0.0]
    word = asymptotic_verdict(list(zip(qfit[1], qfit[2])), qfit[3:6], 2.0, f"L beyond {q[-1][0]:g}")
    exact = [q_model_screening_length(L) for L, _, _ in q]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    qL = np.array([L for L, _, _ in q])
    ax.errorbar(qL, [s["lambda"] for _, s, _ in q], yerr=[s["lambda_err"] for _, s, _ in q], fmt="o", ms=4, capsize=2,
                label="measured")
    Lg = np.geomspace(qL[0], qL[-1], 50)
    ax.plot(Lg, [q_model_screening_length(L) for L in Lg], "k-", lw=0.8, label=r"exact $-1/\ln\cos(\pi/(2L+2))$")
    ax.plot(Lg, exact[0] * (Lg / qL[0]) ** 2, "k:", lw=0.8, label=r"$\propto L^2$")
    ax.plot(Lg, exact[0] * Lg / qL[0], "k--", lw=0.8, label=r"$\propto L$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("$L$")
    ax.set_ylabel(r"$\lambda$ (rows)")
    ax.legend(fontsize=7)
    ax2.errorbar(1 / qfit[0], qfit[1], yerr=qfit[2], fmt="o-", ms=4, capsize=2, label="measured local e")
    xe, ee, _ = local_exponents(list(qL), exact, [1e-9 * v for v in exact])
    ax2.plot(1 / np.array(xe), ee, "k^", mfc="none", label="exact λ_L's local e")
    ax2.errorbar([0], [qfit[3]], yerr=[total(*qfit[4:6])], fmt="s", color="C0", capsize=3, label="e_∞")
    ax2.axhline(2.0, color="k", ls=":", lw=0.8, label="e = 2")
    ax2.set_xlabel("1 / L")
    ax2.set_ylabel(r"local $e$ of $\lambda \sim L^e$")
    ax2.legend(fontsize=7)
    figure = report.save(fig, "B3_lambda_qmodel")
    ratio = [s["lambda"] / x for (_, s, _), x in zip(q, exact)]
    # the estimator's own exact value: the same Janssen fit of the exact mean profile (docs/model.md section 7.1)
    own = [fit_janssen(mean_field_profile(int(L), depth(d), False).sum(axis=1))[1] for L, _, d in q]
    rows = [[f"{L:g}", f"{depth(d):g}", int(s["n_silos"]), pm(s["lambda"], s["lambda_err"]), f"{x:.4g}",
             f"{j:.4g}", f"{(s['lambda'] - j) / s['lambda_err']:+.1f}"] for (L, s, d), x, j in zip(q, exact, own)]
    report.add(Claim(
        "B3", None, "none: the q-model of Liu, Coppersmith et al. that §2 extends, without the slip rule",
        "Without arching, λ grows like L²", "e_∞ of λ ~ L^e, pure q-model", *qfit[3:6], 2.0, word,
        ["janssen_qmodel"], figure,
        "Left: λ of the pure q-model with absorbing walls against L, the exact slowest decay length and L, L² guides. "
        "Right: the local exponents against 1/L (measured, and those of the exact λ_L) and e_∞.",
        f"Campaign `janssen_qmodel`, H = 15 L² (about 18 λ deep). `sam scaling`: local exponents {local_text(qfit)}, "
        f"e_∞ = {pm2(*qfit[3:6])} (χ²/dof {qfit[6]:.2g}). The exact λ_L = -1/ln cos(π/(2L+2)) (docs/model.md "
        f"section 7.1) is the slowest mode: measured / λ_L = {min(ratio):.4f}–{max(ratio):.4f}, because a single "
        "exponential fitted to the whole profile also absorbs its faster modes; the estimator's own exact value is "
        "the same Janssen fit of the exact mean profile (λ_J, "
        f"{min(j / x for j, x in zip(own, exact)):.4f}–{max(j / x for j, x in zip(own, exact)):.4f} λ_L), and the "
        "pulls (λ - λ_J) / err are taken against it. A ratio that does not change with L leaves the exponent as it "
        "is.\n\n" + table(["L", "H", "silos", "λ measured", "λ_L exact", "λ_J (fit of the exact profile)", "pull"], rows)))


# ---------------------------------------------------------------- static avalanches: P3, P4

WINDOWS_DELTA = ((1e-6, 1e-1), (1e-9, 1e-4))  # P4: the declared fit window, and the one for the systematic error


def jumps(d):
    """Delta of every resolved rearrangement and the jackknife group of its silo."""
    keep = d["sweep/resolved"].astype(bool)
    return d["sweep/delta"][keep], unit_groups(d["sweep/silo"][keep])


def window_exponent(delta, group, lo, hi):
    full = truncated_power_law_mle(delta, lo, hi)[0]
    return full, float(jackknife_groups(lambda keep: truncated_power_law_mle(delta[keep], lo, hi)[0], group, full))


def flat_decades(decades, x, err):
    """The longest run (at least two) of consecutive decades whose local exponents are one constant: the
    chi^2 of their weighted mean has p >= 0.01 (sam_cli.limits.P_MIN); ties to the larger p. Returns
    (decades, p, from, to, exponent, its error, chi^2/dof), or None."""
    from sam_cli.limits import P_MIN, chi2_sf

    ok = np.isfinite(x) & np.isfinite(err) & (err > 0)
    best = None
    for i in range(len(x)):
        for j in range(i + 2, len(x) + 1):
            if not ok[i:j].all():
                break
            w = 1 / err[i:j] ** 2
            mean = float(np.sum(w * x[i:j]) / w.sum())
            chi2 = float(np.sum(w * (x[i:j] - mean) ** 2))
            p = chi2_sf(chi2, j - i - 1)
            if p >= P_MIN and (best is None or (j - i, p) > best[:2]):
                best = (j - i, p, float(decades[i]), float(decades[j]), mean, float(1 / np.sqrt(w.sum())), chi2 / (j - i - 1))
    return best


def claim_delta(report, rows):
    plt = report.plt
    Ls = [float(value_of(p, "lattice.L")) for p, _, _ in rows]
    fits = {w: [window_exponent(*jumps(d), *w) for _, _, d in rows] for w in WINDOWS_DELTA}
    limits = {w: extrapolate(Ls, [v for v, _ in fits[w]], [e for _, e in fits[w]]) for w in WINDOWS_DELTA}
    main, other = WINDOWS_DELTA
    # the law judged per L on the decades where the local exponent is flat, and in the limit of those exponents
    flat = [flat_decades(d["delta/decade_edges"], d["delta/local_exponent"], d["delta/local_exponent_err"])
            for _, _, d in rows]
    have = [k for k, f in enumerate(flat) if f is not None]
    flat_limit = extrapolate([Ls[k] for k in have], [flat[k][4] for k in have], [flat[k][5] for k in have])
    e_inf, stat, syst, chi2, _ = flat_limit
    word = asymptotic_verdict([(flat[k][4], flat[k][5]) for k in have], (e_inf, stat, syst), 1.0,
                              f"L beyond {Ls[-1]:g}, and a flat range that holds its place")
    steps = [fits[w][-1][0] - fits[w][-2][0] if len(Ls) > 1 else np.nan for w in WINDOWS_DELTA]
    one_law = [abs(a[0] - b[0]) <= SIGMAS * math.hypot(a[1], b[1]) for a, b in zip(fits[main], fits[other])]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for (point, s, d), L, f in zip(rows, Ls, flat):
        delta = jumps(d)[0]
        delta = delta[delta > 0]
        edges = np.logspace(np.floor(np.log10(delta.min())), np.ceil(np.log10(delta.max())),
                            int(2 * (np.ceil(np.log10(delta.max())) - np.floor(np.log10(delta.min())))) + 1)
        counts = np.histogram(delta, edges)[0]
        centre = np.sqrt(edges[:-1] * edges[1:])
        compensated = centre * counts / (delta.size * np.diff(edges))  # Delta P(Delta): flat for 1/Delta
        line = ax.plot(centre[counts > 0], compensated[counts > 0], "o-", ms=2.5, lw=0.6, label=f"L = {L:g}")[0]
        if f is not None:
            ax.axvspan(f[2], f[3], color=line.get_color(), alpha=0.08, zorder=0)
    for lo, hi in WINDOWS_DELTA[:1]:
        ax.axvline(lo, color="0.6", lw=0.6, ls=":")
        ax.axvline(hi, color="0.6", lw=0.6, ls=":")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\Delta = |\delta W| / W$ (every rearrangement)")
    ax.set_ylabel(r"$\Delta\, P(\Delta)$ (flat for $1/\Delta$; shaded: each L's flat decades)")
    ax.legend(fontsize=7)
    x = 1 / np.array(Ls)
    ax2.errorbar(x[have], [flat[k][4] for k in have], yerr=[flat[k][5] for k in have], fmt="D", ms=4, capsize=2,
                 color="k", label="exponent on each L's flat decades")
    if np.isfinite(e_inf):
        ax2.errorbar([0], [e_inf], yerr=[total(stat, syst)], fmt="D", color="k", mfc="none", capsize=3)
    for w, marker in zip(WINDOWS_DELTA, "os"):
        ax2.errorbar(x, [v for v, _ in fits[w]], yerr=[e for _, e in fits[w]], fmt=marker, ms=4, capsize=2,
                     label=f"exponent on [{w[0]:g}, {w[1]:g})")
        ax2.errorbar([0], [limits[w][0]], yerr=[total(*limits[w][1:3])], fmt=marker, color="0.4", mfc="none", capsize=3)
    ax2.axhline(1.0, color="k", ls="--", lw=0.8, label=r"$P(\Delta) \sim 1/\Delta$")
    ax2.set_xlabel("1 / L")
    ax2.set_ylabel(r"exponent of $P(\Delta)$")
    ax2.legend(fontsize=7)
    figure = report.save(fig, "P4_P_delta")
    cells, local = [], []
    for (point, s, d), L, a, b, f in zip(rows, Ls, fits[main], fits[other], flat):
        span = (f"{f[2]:.0e}–{f[3]:.0e} ({f[0]} decades, χ²/dof {f[6]:.2g})", pm(f[4], f[5])) if f else ("none", "—")
        cells.append([f"{L:g}", int(s["n_silos"]), int(s["n_rearrangements"]), f"{jumps(d)[0].min():.1e}", *span,
                      pm(*a), pm(*b)])
        dec, xx, xe = d["delta/decade_edges"], d["delta/local_exponent"], d["delta/local_exponent_err"]
        ok = np.isfinite(xx) & np.isfinite(xe)
        local.append([f"{L:g}", "; ".join(f"{dec[k]:.0e}: {pm(xx[k], xe[k])}" for k in range(xx.size) if ok[k])])
    report.add(Claim(
        "P4", "The relative jumps Δ of W at the rearrangements are distributed as P(Δ) ~ 1/Δ: large rearrangements "
        "are as likely as small ones (per decade).", "§2 (The SAM), paragraph on perturbing R_c",
        "P(Δ) ~ 1/Δ", "exponent of P(Δ) on each L's flat decades, L → ∞", e_inf, stat, syst, 1.0, word,
        ["sweep_L"], figure,
        "Left: Δ P(Δ) (compensated: flat for 1/Δ) of every rearrangement of W(R_c) on R_c = 0.3–0.6 (b = 5) over "
        "the whole observed range, each L's flat decades shaded, the declared window dotted. Right: the exponent on "
        "each L's flat decades (diamonds) and on the two fixed windows against 1/L, with their limits (open symbols "
        "at 1/L = 0) where the sequences converged.",
        "Every breakpoint of W(R_c) on [0.3, 0.6] found exactly (campaign `sweep_L`, b = 5). The distribution's "
        "features move with L, so the law is judged per L where it can hold: on the longest run of decades whose "
        "local exponents (maximum likelihood per decade, jackknife errors) are one constant (χ² p ≥ 0.01 of their "
        "weighted mean), that constant; then the limit of those exponents in L (docs/accuracy.md section 7: "
        f"{pm2(e_inf, stat, syst)}; NaN where the sequence has not converged). The fixed windows, for comparison: "
        "the maximum-likelihood exponent of a power law truncated to each (errors by jackknife over 16 groups of "
        f"silos); their limits {pm2(*limits[main][:3])} on [{main[0]:g}, {main[1]:g}) and "
        f"{pm2(*limits[other][:3])} on [{other[0]:g}, {other[1]:g}). Between the last two L the exponents still move by "
        f"{steps[0]:+.3f} and {steps[1]:+.3f}; the two windows' exponents agree within {SIGMAS:g} σ (one power law "
        f"over both) at L = {', '.join(f'{L:g}' for L, same in zip(Ls, one_law) if same) or 'none'}. The local "
        "exponent per decade is in the appendix.\n\n"
        + table(["L", "silos", "rearrangements", "smallest Δ", "flat decades", "exponent there",
                 f"on [{main[0]:g}, {main[1]:g})", f"on [{other[0]:g}, {other[1]:g})"], cells),
        "#### P4: the local exponent of P(Δ) per decade (decade from)\n\n" + table(["L", "local exponents"], local)))


def chained_removals(d):
    """The static avalanche in the first silo's fields: a grain whose left link is cut (q- = 0, so q+ = 1)
    sends all its load to (i+1, n+1), whose left link is then likely cut too; mirrored for right links
    (q+ = 0, next grain (i-1, n+1)). Wall columns left out (their q is the walls' share). Returns
    (chained, cut with a next grain, cut, links) counts: P(cut next | cut) = chained / cut with a next
    grain, against P(cut) = cut / links."""
    q, w = d["fields/q"][0], d["fields/w"][0]
    on = w > 0
    on[:, 0] = on[:, -1] = False
    left, right = on & (q == 1.0), on & (q == 0.0)
    down_right = on[:-1, :-1] & on[1:, 1:]
    down_left = on[:-1, 1:] & on[1:, :-1]
    chained = int((left[:-1, :-1] & left[1:, 1:] & down_right).sum() + (right[:-1, 1:] & right[1:, :-1] & down_left).sum())
    cut_next = int((left[:-1, :-1] & down_right).sum() + (right[:-1, 1:] & down_left).sum())
    return chained, cut_next, int(left.sum() + right.sum()), int(2 * on.sum())


def claim_avalanche(report, rows):
    """P10: once a link is cut, the next along the same diagonal is very likely cut too (§2)."""
    plt = report.plt
    at = {(float(value_of(p, "arching.R_c")), float(value_of(p, "lattice.L"))): d for p, _, d in rows if "fields/q" in d}
    Rcs = sorted({r for r, _ in at if r < 1})
    Ls = sorted({L for _, L in at})
    per = {k: chained_removals(d) for k, d in at.items()}
    found, cells = {}, []
    for r in Rcs:
        counts = [per[(r, L)] for L in Ls if (r, L) in per]
        each = [c / n for c, n, _, _ in counts if n > 0]
        chained, cut_next, cut, links = (sum(c[k] for c in counts) for k in range(4))
        cond = chained / cut_next if cut_next else np.nan
        base = cut / links if links else np.nan
        binomial = math.sqrt(cond * (1 - cond) / cut_next) if cut_next else np.nan
        scatter = float(np.std(each, ddof=1) / math.sqrt(len(each))) if len(each) > 1 else np.nan
        stat = float(np.nanmax([binomial, scatter]))
        state = ("holds" if cond - SIGMAS * stat > max(0.5, base) else
                 "contradicted" if cond + SIGMAS * stat < 0.5 or cond + SIGMAS * stat < base else "undecided")
        found[r] = (cond, stat, base, state)
        cells.append([f"{r:g}", f"{cut_next}", pm(cond, stat), f"{base:.3f}", f"{cond / base:.3g}" if base else "—",
                      ", ".join(f"{v:.3f}" for v in each), state])
    ref = min(Rcs, key=lambda r: abs(r - 0.5))
    held = [r for r in Rcs if found[r][3] == "holds"]
    word = ("holds" if len(held) == len(Rcs) else "contradicted" if all(found[r][3] == "contradicted" for r in Rcs)
            else f"holds only where R_c = {ranges(Rcs, [r in held for r in Rcs])}" if held and
            all(found[r][3] == "contradicted" for r in Rcs if r not in held) else
            "undecided: " + "; ".join(f"R_c = {r:g}: {found[r][3]}" for r in Rcs if found[r][3] == "undecided"))
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.errorbar(Rcs, [found[r][0] for r in Rcs], yerr=[found[r][1] for r in Rcs], fmt="o-", capsize=2,
                label="P(next link cut, given a cut link)")
    ax.plot(Rcs, [found[r][2] for r in Rcs], "s--", label="P(link cut)")
    ax.axhline(0.5, color="k", lw=0.8, ls=":", label="1/2")
    ax.set_xlabel("$R_c$")
    ax.set_ylabel("probability")
    ax.legend(fontsize=7)
    figure = report.save(fig, "P10_static_avalanche")
    report.add(Claim(
        "P10", "Once the slip rule cuts a link, the grain below along the same diagonal receives a much larger force "
        "from that side and very likely has its corresponding link cut too: a static avalanche, the formation of "
        "an arch.", "§2 (The SAM), paragraph after the slip rule", "A cut link is very likely followed by the next",
        f"P(next link along the diagonal cut, given a cut link), R_c = {ref:g}", found[ref][0], found[ref][1], np.nan, None,
        word, ["silo_rc_L"], figure,
        "The conditional probability that the next link along the same diagonal is cut, given a cut link, against "
        "R_c (pooled over the L of the campaign), beside the unconditional probability of a cut link and 1/2.",
        "From the kept fields q+(i, n) of each point's first silo (campaign `silo_rc_L`, wall columns left out): a "
        "cut left link (q+ = 1) followed by a cut left link of grain (i+1, n+1), and the mirror image. \"Very "
        f"likely\" is read as above 1/2 and above the unconditional probability, each by {SIGMAS:g} σ; the error is "
        "the larger of the binomial one and the scatter over the L (one silo each, independent).\n\n"
        + table(["R_c", "cut links with a next", "P(next cut, given a cut)", "P(cut)", "ratio", "by L", "verdict"], cells)))


def claim_sometimes(report, rows):
    """P11: a very small change of R_c sometimes rearranges the network and sometimes does not (§2)."""
    Ls = [float(value_of(p, "lattice.L")) for p, _, _ in rows]
    states, cells = {}, []
    for (point, s, d), L in zip(rows, Ls):
        prob, err, edges = d["perturb/probability"], d["perturb/probability_err"], d["perturb/decade_edges"]
        inside = (prob - SIGMAS * err > 0) & (prob + SIGMAS * err < 1)
        small = prob <= SINGLE  # P3's "very small changes": decades where at most SINGLE of them rearrange
        k = int(np.flatnonzero(small & inside)[0]) if (small & inside).any() else 0
        states[L] = (float(prob[k]), float(err[k]), bool((small & inside).any()), k)
        cells.append([f"{L:g}"] + [pm(a, b) + (" ✓" if ok else "") for a, b, ok in zip(prob, err, inside)])
    big = Ls[-1]
    good = [L for L in Ls if states[L][2]]
    word = ("holds" if len(good) == len(Ls) else
            f"holds only where L = {', '.join(f'{L:g}' for L in good)}" if good else "contradicted")
    edges = rows[-1][2]["perturb/decade_edges"]
    k = states[big][3]
    report.add(Claim(
        "P11", "A very small change of R_c sometimes rearranges the stress-path network and sometimes does not.",
        "§2 (The SAM), paragraph on perturbing R_c", "A very small change sometimes rearranges, sometimes not",
        f"P(rearrangement) for dR_c in [{edges[k]:.0e}, {edges[k + 1]:.0e}), L = {big:g}", states[big][0], states[big][1],
        np.nan, None, word, ["sweep_L"], "P3_delta_vs_dRc",
        "As P3: the perturbation experiment.",
        "The perturbation experiment of campaign `sweep_L` (R_c uniform in the window, dR_c log-uniform over six "
        "decades from 1e-8): the probability that the change rearranges the network, per decade of dR_c (jackknife "
        f"errors over groups of silos). \"Sometimes ... sometimes not\" holds in a decade where it lies strictly "
        f"between 0 and 1 by {SIGMAS:g} σ (✓); the statement is about very small changes, read as in P3: the decades "
        f"where at most {100 * SINGLE:g} % of the perturbations rearrange. It holds at an L where such a decade has "
        "a ✓; the decisive value is the smallest such decade at the largest L.\n\n" + table(["L"] + [f"[{a:.0e}, {b:.0e})" for a, b in zip(edges[:-1], edges[1:])], cells)))


def small_changes(d, share):
    """Mask of the rearranging perturbations whose dR_c lies in a decade where
    at most `share` of the perturbations rearrange (and that has some)."""
    edges, prob = d["perturb/decade_edges"], d["perturb/probability"]
    small = (prob <= share) & (d["perturb/n_rearranged"] > 0)
    k = np.clip(np.searchsorted(edges, d["perturb/dRc"], side="right") - 1, 0, prob.size - 1)
    return d["perturb/rearranged"].astype(bool) & small[k], edges[:-1][small], edges[1:][small]


def correlation(d, mask):
    dRc, delta, group = d["perturb/dRc"][mask], d["perturb/delta"][mask], unit_groups(d["perturb/silo"][mask])
    if dRc.size < 10:
        return np.nan, np.nan, np.nan, np.nan, dRc.size
    rho = rank_correlation(dRc, delta)
    rho_err = float(jackknife_groups(lambda k: rank_correlation(dRc[k], delta[k]), group, rho))
    moved = delta > 0  # Delta = 0: the network rearranged and came back (no log)
    x, y = np.log10(dRc[moved]), np.log10(delta[moved])

    def slope(k):
        return float(np.polyfit(x[k], y[k], 1)[0])

    full = slope(np.ones(x.size, bool))
    return rho, rho_err, full, float(jackknife_groups(slope, group[moved], full)), dRc.size


def claim_perturb(report, rows):
    plt = report.plt
    Ls = [float(value_of(p, "lattice.L")) for p, _, _ in rows]
    per_L, cells, decades = [], [], []
    for (point, s, d), L in zip(rows, Ls):
        mask, lo, hi = small_changes(d, SINGLE)
        rho, rho_err, slope, slope_err, n = correlation(d, mask)
        rho2, rho2_err = correlation(d, small_changes(d, SINGLE / 3)[0])[:2]
        syst = abs(rho2 - rho) if np.isfinite(rho2) else np.nan
        sigma = total(rho_err, syst)
        state = ("holds" if abs(rho) + SIGMAS * sigma < NEGLIGIBLE else
                 "contradicted" if abs(rho) - SIGMAS * sigma >= NEGLIGIBLE else "undecided") if np.isfinite(rho) else "undecided"
        per_L.append((L, rho, rho_err, syst, slope, slope_err, n, state, d))
        span = f"[{lo.min():.0e}, {hi.max():.0e})" if lo.size else "none"
        ks = d["perturb/ks_pvalue"]
        cells.append([f"{L:g}", int(s["perturb_n"]), span, n, pm2(rho, rho_err, syst), pm(rho2, rho2_err),
                      pm(slope, slope_err),
                      ", ".join(f"{v:.2g}" for v in ks if np.isfinite(v)) or "—", state])
        pr, pe, edges = d["perturb/probability"], d["perturb/probability_err"], d["perturb/decade_edges"]
        decades.append([f"{L:g}"] + [pm(a, b) for a, b in zip(pr, pe)])
    states = [t[7] for t in per_L]
    if all(s == "holds" for s in states):
        word = "holds"
    elif all(s == "contradicted" for s in states):
        word = "contradicted"
    elif "holds" in states and "contradicted" in states:
        word = "holds only where L = " + ", ".join(f"{t[0]:g}" for t in per_L if t[7] == "holds")
    else:
        word = "undecided: no correlation at L = " + ", ".join(f"{t[0]:g}" for t in per_L if t[7] == "holds") + \
            "; ρ's size cannot be told from 0.1 at L = " + ", ".join(f"{t[0]:g}" for t in per_L if t[7] == "undecided") + \
            " (more silos there would decide)"
    last = per_L[-1]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for (point, s, d), L in zip(rows, Ls):
        edges = d["perturb/decade_edges"]
        mids = np.sqrt(edges[:-1] * edges[1:])
        ok = d["perturb/n_rearranged"] > 0
        prob, err = d["perturb/probability"][ok], d["perturb/probability_err"][ok]
        ax.errorbar(mids[ok], prob, yerr=[np.minimum(err, 0.9 * prob), err], fmt="o-", ms=3, capsize=2,
                    label=f"L = {L:g}")
    if ok.any():  # through the largest L's first populated decade
        k = int(np.argmax(ok))
        g = np.geomspace(edges[0], edges[-1], 10)
        ax.plot(g, d["perturb/probability"][k] * g / mids[k], "k--", lw=0.8, label=r"$\propto \delta R_c$")
    ax.axhline(SINGLE, color="0.5", ls=":", lw=0.8, label=f"'very small': at most {SINGLE:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\delta R_c$ (decade centre)")
    ax.set_ylabel("probability of a rearrangement")
    ax.legend(fontsize=7)
    d = last[8]
    mask, _, _ = small_changes(d, SINGLE)
    rest = d["perturb/rearranged"].astype(bool) & ~mask
    ax2.loglog(d["perturb/dRc"][rest], d["perturb/delta"][rest], ".", ms=1.5, color="0.75", label="larger δR_c")
    ax2.loglog(d["perturb/dRc"][mask], d["perturb/delta"][mask], ".", ms=2, color="C0", label="very small δR_c")
    edges = d["perturb/decade_edges"]
    q = d["perturb/delta_quartiles"]
    mids = np.sqrt(edges[:-1] * edges[1:])
    okq = np.isfinite(q[:, 1])
    ax2.errorbar(mids[okq], q[okq, 1], yerr=[q[okq, 1] - q[okq, 0], q[okq, 2] - q[okq, 1]], fmt="s", color="k",
                 capsize=3, label="median and quartiles per decade")
    if mask.any():
        ax2.axhline(float(np.median(d["perturb/delta"][mask])), color="k", ls="--", lw=0.8,
                    label="no correlation (flat at the median)")
    ax2.set_xlabel(r"$\delta R_c$")
    ax2.set_ylabel(r"$\Delta$ given a rearrangement")
    ax2.set_title(f"L = {last[0]:g}: ρ = {pm2(*last[1:4])}", fontsize=9)
    ax2.legend(fontsize=6)
    figure = report.save(fig, "P3_delta_vs_dRc")
    report.add(Claim(
        "P3", "A very small change of R_c sometimes rearranges the stress paths and sometimes does not; when it "
        "does, the relative jump Δ of W can be small or large whatever the size of the change: Δ is not correlated "
        "with it.", "§2 (The SAM), paragraph on perturbing R_c",
        "Δ is not correlated with the change of R_c", f"rank correlation ρ of Δ and δR_c (very small δR_c), L = {last[0]:g}",
        last[1], last[2], last[3], None, word, ["sweep_L"], figure,
        "Left: the probability that a perturbation R_c → R_c + δR_c rearranges the network, per decade of δR_c, "
        "for each L (dashed: a line ∝ δR_c). Right: Δ against δR_c at the largest L for every rearranging "
        "perturbation (blue: the 'very small' decades the verdict uses), with the median and quartiles per decade; "
        "no correlation means a flat median.",
        "The perturbation experiment (campaign `sweep_L`: " + ", ".join(
            f"{int(s['perturb_n'] / s['n_silos'])}" for _, s, _ in rows) + " perturbations per silo at L = "
        + ", ".join(f"{L:g}" for L in Ls) + "; δR_c log-uniform on [1e-8, 1e-2], R_c uniform on [0.3, 0.6]): Δ is read exactly "
        f"off each silo's W(R_c). 'Very small' changes are the decades of δR_c where at most {100 * SINGLE:g} % "
        "of the perturbations rearrange (fewer than one breakpoint crossed on average). On them: Spearman's ρ of δR_c "
        "and Δ over the rearranging perturbations (error by jackknife over 16 groups of silos; systematic error: the "
        f"change of ρ when the cut is {100 * SINGLE / 3:.3g} % instead), and the effect size, the slope of log Δ on "
        "log δR_c (decades of Δ per decade of δR_c; the few perturbations with Δ = 0, where the network rearranged "
        "and came back to the same W, count in ρ but have no logarithm). Per L the rule reads: no correlation when |ρ| + 4 σ < "
        f"{NEGLIGIBLE:g}, a correlation when |ρ| - 4 σ ≥ {NEGLIGIBLE:g}, undecided between. The KS p-values "
        "between consecutive decades (Δ's distribution, given a rearrangement) are the test beside the effect size.\n\n"
        + table(["L", "perturbations", "very small δR_c", "rearrangements there", "ρ ± stat ± syst",
                 f"ρ with the {100 * SINGLE / 3:.3g} % cut", "slope of log Δ on log δR_c", "KS p between decades",
                 "verdict"], cells),
        "#### P3: probability of a rearrangement per decade of δR_c\n\n" + table(
            ["L"] + [f"[{a:.0e}, {b:.0e})" for a, b in zip(rows[0][2]["perturb/decade_edges"][:-1],
                                                            rows[0][2]["perturb/decade_edges"][1:])], decades)))


# ---------------------------------------------------------------- the piston: P5, P6, B4, B5

def run_lengths(F):
    """Lengths of the runs of sticks (F up) and of slips (F down) of one F(t) trace, the first and last run
    (cut by the trace's ends) left out, and steps at F = 0 (the boundary) ending a run."""
    step = np.sign(np.diff(F))
    out = {1: [], -1: []}
    k = 0
    while k < step.size:
        j = k
        while j < step.size and step[j] == step[k]:
            j += 1
        if k > 0 and j < step.size and step[k] != 0:
            out[int(step[k])].append(j - k)
        k = j
    return np.array(out[1], dtype=float), np.array(out[-1], dtype=float)


def claim_irregular(report, rows):
    """P12: sticks and slips alternate irregularly (§1, §3): the stick durations and slip sizes of the F(t)
    traces have the broad, geometric laws of the two-state chain, not a period."""
    cells, cvs = [], []
    for point, s, d in rows:
        alpha = float(value_of(point, "piston.alpha"))
        p = float(value_of(point, "piston.p"))
        F = d["traces/F"]
        sticks = np.concatenate([run_lengths(F[r])[0] for r in range(F.shape[0])])
        slips = np.concatenate([run_lengths(F[r])[1] for r in range(F.shape[0])])
        pi = float(s["pi"])
        for name, runs, mean in (("stick durations (dt)", sticks, 1 / (p * (1 - pi))), ("slip sizes (dF)", slips, 1 / pi)):
            if runs.size < 10:
                cells.append([f"{alpha:g}", name, runs.size, "—", "—", "—"])
                continue
            cv = float(runs.std() / runs.mean())
            # a geometric law of mean m has CV sqrt(1 - 1/m); error of the CV by blocks of runs (16 groups)
            groups = np.array_split(runs, 16)
            cv_err = float(np.std([g.std() / g.mean() for g in groups if g.size > 1], ddof=1) / 4)
            cvs.append((alpha, name, cv, cv_err))
            cells.append([f"{alpha:g}", name, runs.size, pm(runs.mean(), runs.std() / math.sqrt(runs.size)),
                          f"{mean:.3g}", f"{pm(cv, cv_err)} (geometric: {math.sqrt(max(1 - 1 / mean, 0)):.3f})"])
    irregular = all(cv - SIGMAS * err > 0.5 for _, _, cv, err in cvs) and cvs
    word = "holds" if irregular else "contradicted" if cvs and all(cv + SIGMAS * err < 0.5 for _, _, cv, err in cvs) \
        else "undecided: too few runs, or a coefficient of variation near 1/2"
    first = cvs[0] if cvs else (np.nan, "", np.nan, np.nan)
    report.add(Claim(
        "P12", "The stick-slip motion is irregular: sticks and slips alternate without a period.",
        "§1 (Introduction), the stick-slip experiments; §3 (Stick-slip motion), the piston's F(t)",
        "Sticks and slips alternate irregularly", f"coefficient of variation of the {first[1]} at α = {first[0]:g}",
        first[2], first[3], np.nan, None, word, ["traces"], "P5_phases_b",
        "As P5: the F(t) traces.",
        "From the F(t) traces of campaign `traces` (every step kept; the runs cut by a trace's ends left out): the "
        "lengths of the runs of sticks (F up a step at a time) and of slips (F down), their mean against the "
        "two-state chain's away from F = 0 (1/(p(1 - π)) and 1/π, from the measured π; in the slipping phase the "
        "boundary F = 0 cuts the runs, so the means are shorter) and their coefficient of variation, 0 for a "
        "periodic motion and sqrt(1 - 1/mean) for geometric laws. \"Irregular\" is read as a "
        f"coefficient of variation above 1/2 by {SIGMAS:g} σ for both, at both α.\n\n"
        + table(["α", "runs of", "number", "mean", "chain's mean", "CV"], cells)))


def claim_random_walk(report, rows):
    """P13: at the critical point F behaves like a random walk (§3): Var F over runs grows like the number
    of steps."""
    plt = report.plt
    point, s, d = max(rows, key=lambda row: row[2]["traces/F"].shape[0])
    F = np.asarray(d["traces/F"], dtype=float)
    runs, n = F.shape
    ks = np.unique(np.geomspace(10, n - 1, 30).astype(int))
    late = ks >= ks[-1] / 10  # the last decade of steps

    def exponent(keep):
        var = F[keep][:, ks].var(axis=0, ddof=1)
        return float(np.polyfit(np.log(ks[late]), np.log(var[late]), 1)[0])

    group = unit_groups(np.arange(runs))
    e = exponent(np.ones(runs, bool))
    err = float(jackknife_groups(exponent, group, e))
    alpha = float(value_of(point, "piston.alpha"))
    word = verdict(e, err, 0.0, 1.0, True, (), "")
    fig, ax = plt.subplots(figsize=(5.5, 4))
    var = F[:, ks].var(axis=0, ddof=1)
    ax.plot(ks, var, "o", ms=3, label=f"Var F over {runs} runs, α = {alpha:g}")
    ax.plot(ks, var[-1] * ks / ks[-1], "k--", lw=0.8, label="∝ steps")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("steps")
    ax.set_ylabel(r"Var $F$ ($dF^2$)")
    ax.legend(fontsize=7)
    figure = report.save(fig, "P13_random_walk")
    report.add(Claim(
        "P13", "At the critical point the force F on the piston wanders like a random walk.",
        "§3 (Stick-slip motion), last paragraph", "At α_c, F behaves like a random walk",
        f"exponent of Var F against steps at α = {alpha:g}", e, err, np.nan, 1.0, word, ["traces"], figure,
        "The variance of F over the runs against the number of steps at α_c (drift), with the slope of a random walk.",
        f"Campaign `traces`, its point at α = {alpha:g} (the drift's zero of campaign `critical` for this cell, "
        f"known to about 0.0007), {runs} runs of {n - 1} steps, F after every step. A random walk, reflected at "
        "F = 0 or not, has Var F ∝ steps: the exponent of Var F over the last decade of steps (a straight line in "
        "log-log), its error by jackknife over 16 groups of runs. Steps count sticks and slips; time advances on "
        "sticks, about half the steps at α_c."))


def scan_cells(rows, key):
    """{(grid value, scan value): per-value record} of a campaign of phase scans;
    each record has the scan's per-value datasets (scalars or alpha rows) and `alphas`."""
    out = {}
    for point, s, d in rows:
        values = d[f"scan/{s['scan_over']}"]
        shared = {f"scan/{n}" for n in ("alpha", "window", "tau_min_grid", "tau_hist/edges", s["scan_over"])}
        per_value = [n for n in d if n.startswith("scan/") and n not in shared and d[n].shape[:1] == values.shape]
        for i, v in enumerate(values):
            rec = {n[5:]: d[n][i] for n in per_value} | {n[5:]: d[n] for n in shared if n in d}
            rec["alphas"] = rec["alpha_points"] if "alpha_points" in rec else d["scan/alpha"]
            rec["p"] = float(d["scan/p"][i])
            out[(float(value_of(point, key)), float(v))] = rec
    return out


def alpha_c_of(rec):
    """(alpha_c from pi, stat, syst) with +inf where pi stays below p/(1+p) on the
    whole grid (slipping at every alpha), -inf where it stays above (sticking);
    syst: the difference to the zero of the drift (the other estimator)."""
    a, err, dyn = float(rec["alpha_c"]), float(rec["alpha_c_err"]), float(rec["alpha_c_dynamics"])
    if not np.isfinite(a):
        why = str(rec["reason"]).split(";")[0]
        a = np.inf if "stays below" in why else -np.inf if "stays above" in why else a
        return a, np.nan, np.nan
    return a, err, abs(dyn - a) if np.isfinite(dyn) else np.nan


def phase_cell(v, alpha_min):
    if v[0] == np.inf:
        return "slipping at every α ≤ 1"
    if v[0] == -np.inf:
        return f"sticking at every α ≥ {alpha_min:g}"
    return pm2(*v)


def monotone(values, sign):
    """Whether the values (alpha_c, stat, syst) never move against `sign`
    (-1: non-increasing) by more than SIGMAS total errors; infinities order as numbers."""
    for (a, ea, sa), (b, eb, sb) in zip(values, values[1:]):
        with np.errstate(invalid="ignore"):
            step = (b - a) * sign
        if step < -SIGMAS * math.hypot(total(np.nan_to_num(ea), sa), total(np.nan_to_num(eb), sb)):
            return False
    return True


def fit_line(x, y, err):
    """Slope of a weighted straight line and its error (NaN with fewer than 3 points)."""
    x, y, err = map(np.asarray, (x, y, err))
    if x.size < 3:
        return np.nan, np.nan
    w = 1 / err ** 2
    sw, sx, sy, sxx, sxy = w.sum(), (w * x).sum(), (w * y).sum(), (w * x * x).sum(), (w * x * y).sum()
    det = sw * sxx - sx * sx
    return float((sw * sxy - sx * sy) / det), float(math.sqrt(sw / det))


def slope_of(xs, cells):
    """dalpha_c/dx over the finite cells, stat from the fit, syst: the same slope of the drift's zeros."""
    pts = [(x, c) for x, c in zip(xs, cells) if np.isfinite(alpha_c_of(c)[0])]
    if len(pts) < 3:
        return np.nan, np.nan, np.nan
    a = [alpha_c_of(c) for _, c in pts]
    slope, err = fit_line([x for x, _ in pts], [v[0] for v in a], [v[1] for v in a])
    dyn = [(x, float(c["alpha_c_dynamics"]), float(c["alpha_c_dynamics_err"])) for x, c in pts]
    other = fit_line(*zip(*dyn))[0] if all(np.isfinite(v) for _, v, _ in dyn) else np.nan
    return slope, err, abs(other - slope) if np.isfinite(other) else np.nan


def draw_alpha_c(ax, xs, curves, alpha_min, xlabel):
    """alpha_c (o: from pi, open squares: the drift's zero) against xs, one curve per label;
    triangles where the cell slips (down) or sticks (up) at every alpha of the grid."""
    for label, cells in curves:
        a = np.array([alpha_c_of(c)[0] for c in cells])
        line = ax.errorbar(xs, np.where(np.isfinite(a), a, np.nan), yerr=[np.nan_to_num(alpha_c_of(c)[1]) for c in cells],
                           fmt="o-", ms=3, capsize=2, label=label)[0]
        ax.errorbar(xs, [float(c["alpha_c_dynamics"]) for c in cells],
                    yerr=[np.nan_to_num(float(c["alpha_c_dynamics_err"])) for c in cells], fmt="s", ms=4, mfc="none",
                    capsize=2, color=line.get_color())
        for sign, y, marker in ((1, 1.02, "v"), (-1, alpha_min - 0.02, "^")):
            beyond = [x for x, v in zip(xs, a) if v == sign * np.inf]
            if beyond:
                ax.plot(beyond, [y] * len(beyond), marker, color=line.get_color())
    ax.set_xlabel(xlabel)
    ax.set_ylabel(r"$\alpha_c$")
    ax.legend(fontsize=7)


PHASE_NOTE = ("α_c: o from the jam probability of fresh configurations, π(α_c) = p/(1+p); □ from the zero of the drift "
              "of F in the dynamics; ▼ the cell slips at every α ≤ 1, ▲ it sticks at every α of the grid. "
              "Slipping below the line, sticking above.")


def claim_phases(report, brows, rrows, trows):
    plt = report.plt
    A = scan_cells(brows, "lattice.b")
    R = scan_cells(rrows, "piston.p")
    bs, ps = sorted({b for b, _ in A}), sorted({p for _, p in A})
    rps, rcs = sorted({p for p, _ in R}), sorted({r for _, r in R})
    alpha_min = float(next(iter(A.values()))["alphas"][0])
    spec = specs.spec_dict(brows[0][0].spec)
    L, Rc0 = spec["lattice"]["L"], spec["arching"]["R_c"]
    b0 = min(bs, key=lambda b: abs(b - 0.75))
    p0 = max(ps)
    # P5: alpha_c falls with b at every p; the smallest b slips
    by_b = {p: [alpha_c_of(A[(b, p)]) for b in bs] for p in ps}
    ok_b = {p: monotone(by_b[p], -1) and by_b[p][0][0] > by_b[p][-1][0] for p in ps}
    slope_b = slope_of(bs, [A[(b, p0)] for b in bs])
    word = "holds" if all(ok_b.values()) else ("holds only where p = " + ", ".join(f"{p:g}" for p in ps if ok_b[p])
                                               if any(ok_b.values()) else "contradicted")
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    draw_alpha_c(ax, bs, [(f"p = {p:g}", [A[(b, p)] for b in bs]) for p in ps], alpha_min, "$b = H / 2L$")
    ax.set_title(f"L = {L:g}, R_c = {Rc0:g}", fontsize=9)
    for point, s, d in trows:
        t, F = d["traces/t"], d["traces/F"]
        ax2.plot(t[0], F[0], lw=0.7, label=f"α = {value_of(point, 'piston.alpha'):g}: {s['phase']}")
    ax2.set_xlabel("$t$ ($dt$)")
    ax2.set_ylabel("$F$ ($dF$)")
    ax2.set_yscale("symlog", linthresh=10)
    ax2.legend(fontsize=7)
    tspec = specs.spec_dict(trows[0][0].spec)
    ax2.set_title(f"F(t), b = {tspec['lattice']['b']:g}, p = {tspec['piston']['p']:g}", fontsize=9)
    figure = report.save(fig, "P5_phases_b")
    cells = [[f"{b:g}"] + [phase_cell(alpha_c_of(A[(b, p)]), alpha_min) for p in ps] for b in bs]
    report.add(Claim(
        "P5", "For small aspect ratio b or small jamming ability α of the walls the piston keeps slipping "
        "(F keeps returning to zero); for large b and α it sticks (F grows).",
        "§3 (Stick-slip motion), paragraph on the two phases", "Slipping for small b or α, sticking for large",
        f"dα_c/db at p = {p0:g}", *slope_b, None, word, ["scan_b_p", "traces"], figure,
        f"Left: the critical jamming ability α_c against b at each p ({PHASE_NOTE}) Right: one run's F(t) at "
        "α below and above α_c (symmetric-log axis): F returns to 0 again and again in the slipping phase and "
        "grows in the sticking one.",
        f"Campaign `scan_b_p` (L = {L:g}, R_c = {Rc0:g}, α on [{alpha_min:g}, 1]). Cells below α_c slip and cells "
        "above stick by the definition of α_c, so the statement is that α_c falls as b grows and that small b "
        f"slips at every α: checked at each p (no rise beyond {SIGMAS:g} total errors; systematic error of α_c: "
        "the difference between its two estimators). The decisive value is the slope of α_c against b at "
        f"p = {p0:g} (weighted line; systematic: the same slope of the drift's zeros).\n\n"
        + table(["b"] + [f"p = {p:g}" for p in ps], cells)))
    # P6: the critical curves alpha_c(p) and alpha_c(R_c) at fixed b
    two = [agrees(alpha_c_of(c)[0], alpha_c_of(c)[1], float(c["alpha_c_dynamics_err"]), float(c["alpha_c_dynamics"]))
           for c in list(A.values()) + list(R.values()) if np.isfinite(alpha_c_of(c)[0]) and np.isfinite(float(c["alpha_c_dynamics"]))]
    # a cell whose pi never crosses p/(1+p) on the grid has its alpha_c outside the measured range
    # (beyond alpha = 1, or below alpha_min): not a failure of the statement, which is about the curves
    cells_p = {p: alpha_c_of(A[(b0, p)])[0] for p in ps}
    cells_r = {(p, r): alpha_c_of(R[(p, r)])[0] for p in rps for r in rcs}
    every = list(cells_p.values()) + list(cells_r.values())
    unknown = [v for v in every if np.isnan(v)]
    outside = [k for k, v in list(cells_p.items()) + list(cells_r.items()) if np.isinf(v)]
    beyond = (f"; at {len(outside)} of {len(every)} cells α_c lies outside the measured α range (the cell slips at "
              "every α ≤ 1 or sticks at every α of the grid): not a failure, the curve is beyond the scan" if outside else "")
    if not unknown and all(two):
        word = "holds" + (f" (within the measured α range{beyond})" if outside else "")
    elif not unknown:
        word = (f"holds only where the two estimators of α_c agree ({sum(two)} of {len(two)} cells with a "
                f"crossing){beyond}")
    else:
        word = f"undecided: {len(unknown)} cells without an α_c for another reason{beyond}"
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    draw_alpha_c(ax, ps, [(f"b = {b0:g}", [A[(b0, p)] for p in ps])], alpha_min, "$p$")
    draw_alpha_c(ax2, rcs, [(f"p = {p:g}", [R[(p, r)] for r in rcs]) for p in rps], alpha_min, "$R_c$")
    ax.set_title(f"b = {b0:g}, R_c = {Rc0:g}", fontsize=9)
    ax2.set_title(f"b = {b0:g}", fontsize=9)
    figure = report.save(fig, "P6_critical_curves")
    c0 = A[(b0, p0)]
    rcells = [[f"{r:g}"] + [phase_cell(alpha_c_of(R[(p, r)]), alpha_min) for p in rps] for r in rcs]
    report.add(Claim(
        "P6", "At fixed b, critical curves α_c(p) and α_c(R_c) separate the slipping phase from the sticking one.",
        "§3 (Stick-slip motion), paragraph on the two phases", "Critical curves α_c(p), α_c(R_c) at fixed b",
        f"α_c at b = {b0:g}, p = {p0:g}, R_c = {Rc0:g}", *alpha_c_of(c0), None, word, ["scan_b_p", "scan_rc"], figure,
        f"The critical curves at b = {b0:g}: α_c against p (left) and against R_c at three p (right). {PHASE_NOTE}",
        f"Campaigns `scan_b_p` and `scan_rc` (L = {L:g}). A critical curve exists where π crosses p/(1+p) inside "
        f"α ≤ 1; that it separates the phases is checked by the second estimator, the zero of the drift of F in the "
        f"dynamics: the two agree within {SIGMAS:g} total errors at {sum(two)} of {len(two)} cells. The decisive "
        "value is α_c of the shipped cell from π (systematic error: the distance to the drift's zero).\n\n"
        f"α_c against R_c (b = {b0:g}):\n\n" + table(["R_c"] + [f"p = {p:g}" for p in rps], rcells)))
    # B4: alpha_c rises with p
    ok_p = {b: monotone([alpha_c_of(A[(b, p)]) for p in ps], +1) for b in bs}
    slope_p = slope_of(ps, [A[(b0, p)] for p in ps])
    fig, ax = plt.subplots(figsize=(5.5, 4))
    draw_alpha_c(ax, ps, [(f"b = {b:g}", [A[(b, p)] for p in ps]) for b in bs], alpha_min, "$p$")
    figure = report.save(fig, "B4_alpha_c_p")
    report.add(Claim(
        "B4", None, "none: §3 names the curves α_c(p), not their direction", "α_c rises with p",
        f"dα_c/dp at b = {b0:g}", *slope_p, None,
        "holds" if all(ok_p.values()) else "holds only where b = " + ", ".join(f"{b:g}" for b in bs if ok_p[b]),
        ["scan_b_p"], figure, f"α_c against p at every b. {PHASE_NOTE}",
        f"α_c non-decreasing in p within {SIGMAS:g} total errors at each b (cells that slip or stick everywhere "
        f"order as ±∞); the decisive value is the slope at b = {b0:g} (systematic: the same slope of the drift's "
        "zeros)."))
    # B5: alpha_c rises with R_c, and a critical point at every R_c?
    ok_r = {p: monotone([alpha_c_of(R[(p, r)]) for r in rcs], +1) for p in rps}
    slopes = {p: slope_of(rcs, [R[(p, r)] for r in rcs]) for p in rps}
    fig, ax = plt.subplots(figsize=(5.5, 4))
    draw_alpha_c(ax, rcs, [(f"p = {p:g}", [R[(p, r)] for r in rcs]) for p in rps], alpha_min, "$R_c$")
    for p in rps:
        pts = [(r, alpha_c_of(R[(p, r)])[0]) for r in rcs if np.isfinite(alpha_c_of(R[(p, r)])[0])]
        if len(pts) >= 3 and np.isfinite(slopes[p][0]):
            x = np.array([r for r, _ in pts])
            y = np.array([a for _, a in pts])
            w = np.array([1 / alpha_c_of(R[(p, r)])[1] ** 2 for r in x])
            c = np.sum(w * (y - slopes[p][0] * x)) / w.sum()
            ax.plot(x, c + slopes[p][0] * x, ":", color="0.4", lw=0.8)
    figure = report.save(fig, "B5_alpha_c_Rc")
    report.add(Claim(
        "B5", None, "none: §3 names the curves α_c(R_c), not their direction or extent",
        "α_c rises with R_c", f"dα_c/dR_c at p = {max(rps):g}, b = {b0:g}", *slopes[max(rps)], None,
        "holds" if all(ok_r.values()) else "holds only where p = " + ", ".join(f"{p:g}" for p in rps if ok_r[p]),
        ["scan_rc"], figure, f"α_c against R_c at b = {b0:g} for each p, with the weighted straight lines "
        f"(dotted) whose slopes are quoted. {PHASE_NOTE}",
        "Slopes (where at least three R_c have a critical point): " + "; ".join(
            f"p = {p:g}: {pm2(*slopes[p])}" for p in rps) + ". Where the cell slips at every α ≤ 1 (P6: "
        + ("; ".join(f"p = {p:g}, R_c = {ranges(rcs, [alpha_c_of(R[(p, r)])[0] == np.inf for r in rcs])}"
                     for p in rps if any(alpha_c_of(R[(p, r)])[0] == np.inf for r in rcs)) or "nowhere")
        + ") the critical line has left the range α ≤ 1."))


# ---------------------------------------------------------------- the critical laws: P7, P8, P9

def corrected_exponent(d, y, err, side):
    """The exponent of the leading singular term with its first correction fitted
    too (docs/model.md section 6.2, the two-state chain's forms): below alpha_c
    <tau> = a + C d^-x, above <s> = C d^y (1 + k d). Weighted least squares,
    linear in the amplitudes at each exponent, the exponent by a scan of chi^2;
    its error from chi^2_min + 1 (scaled by chi^2/dof when above 1). NaN with
    fewer than 4 points."""
    if d.size < 4:
        return np.nan, np.nan
    grid = np.arange(0.2, 3.0005, 0.001)
    chi = np.empty(grid.size)
    w = 1 / err
    for k, e in enumerate(grid):
        basis = np.stack([np.ones(d.size), d ** -e] if side < 0 else [d ** e, d ** (e + 1)], axis=1) * w[:, None]
        coef = np.linalg.lstsq(basis, y * w, rcond=None)[0]
        chi[k] = float(np.sum((basis @ coef - y * w) ** 2))
    best = int(np.argmin(chi))
    if best in (0, grid.size - 1):
        return np.nan, np.nan
    scale = max(1.0, chi[best] / (d.size - 3))
    inside = grid[chi <= chi[best] + scale]
    return float(grid[best]), float(0.5 * (inside.max() - inside.min()))


def against_chain(rec, name, side, p, dt, dF, window=0.2):
    """The direct test of the two-state chain: chi^2 of the measured <tau> (side -1) or free slope (+1)
    within `window` of alpha_c (drift) against the chain's curve from the measured pi, the errors of
    both (the curve's propagated from pi's). Returns (chi^2, points, p-value)."""
    a_c = float(rec["alpha_c_dynamics"])
    alphas = np.asarray(rec["alphas"], dtype=float)
    y, err = np.asarray(rec[name], dtype=float), np.asarray(rec[f"{name}_err"], dtype=float)
    pi, pi_err = np.asarray(rec["pi"], dtype=float), np.asarray(rec["pi_err"], dtype=float)
    dist = side * (alphas - a_c)
    chi2, n = 0.0, 0
    for k in np.flatnonzero(np.isfinite(alphas) & (dist > 0) & (dist <= window) & np.isfinite(y) & (err > 0)):
        model = float(two_state_tau(pi[k], p, dt) if side < 0 else two_state_free_slope(pi[k], p, dt, dF))
        model_err = two_state_errors(pi[k], pi_err[k], p, dt, dF)["tau_mean_two_state_err" if side < 0 else
                                                                  "slope_free_two_state_err"]
        if np.isfinite(model) and np.isfinite(model_err):
            chi2 += (y[k] - model) ** 2 / (err[k] ** 2 + model_err ** 2)
            n += 1
    return chi2, n, chi2_sf(chi2, n) if n else np.nan


def requirements(rec, side, steps, window=0.05):
    """What the limit needs at the nearest distance d measured: sigma(alpha_c) below d/10, so this many
    times the runs now; and runs so long that the bias of F/t, about sqrt(2/(pi T)) a step, stays below
    a tenth of the drift there (the drift's slope at alpha_c from a line through the points within
    `window`): T >= 200 / (pi drift(d)^2). Returns (d, sigma(alpha_c), runs factor, T needed / T now)."""
    a_c, a_err = float(rec["alpha_c_dynamics"]), float(rec["alpha_c_dynamics_err"])
    alphas, drift = np.asarray(rec["alphas"], dtype=float), np.asarray(rec["drift"], dtype=float)
    dist = side * (alphas - a_c)
    mine = np.isfinite(alphas) & (dist > 0) & np.isfinite(drift)
    if not mine.any():
        return (np.nan,) * 4
    d = float(dist[mine].min())
    close = np.isfinite(alphas) & (np.abs(alphas - a_c) <= window) & np.isfinite(drift)
    slope = float(np.polyfit(alphas[close], drift[close], 1)[0]) if close.sum() >= 2 else np.nan
    need_T = 200 / (math.pi * (slope * d) ** 2)
    return d, a_err, (a_err / (d / 10)) ** 2, need_T / steps


def near(rec, a_c, side, window, name):
    alphas = np.asarray(rec["alphas"], dtype=float)
    y, err = np.asarray(rec[name], dtype=float), np.asarray(rec[f"{name}_err"], dtype=float)
    dist = side * (alphas - a_c)
    keep = np.isfinite(alphas) & (dist > 0) & (dist <= window) & np.isfinite(y) & np.isfinite(err) & (err > 0) & (y > 0)
    return dist[keep], y[keep], err[keep]


def corrected_at_drift_zero(rec, name, side, window=0.1):
    """(x, err) of the corrected fit at the drift's alpha_c, err adding the shift
    when alpha_c moves by its error."""
    a_c, a_err = float(rec["alpha_c_dynamics"]), float(rec["alpha_c_dynamics_err"])
    x, err = corrected_exponent(*near(rec, a_c, side, window, name), side)
    moved = [corrected_exponent(*near(rec, a_c + s * a_err, side, window, name), side)[0] for s in (1, -1)]
    return x, (math.hypot(err, 0.5 * abs(moved[0] - moved[1])) if np.all(np.isfinite(moved)) else err)


def law_of(rec, name, side):
    """The exponent in the limit alpha -> alpha_c: the window exponents
    extrapolated to zero width, e(w) = e_0 + c w (nested samples); syst adds
    the correction form and the distance to the corrected fit in quadrature.
    Returns (value, stat, syst), the window exponents and the corrected fit."""
    windows = window_exponents(rec, name, side)
    e0, stat, form, *_ = extrapolate([1 / w for w, _, _ in windows], [e for _, e, _ in windows],
                                    [err for _, _, err in windows], nested=True)
    corrected = corrected_at_drift_zero(rec, name, side)
    syst = math.hypot(np.nan_to_num(form), np.nan_to_num(corrected[0] - e0))
    return (e0, stat, syst), windows, corrected


def window_exponents(rec, name, side):
    """The plain log-log exponents on the windows 0.1 .. 0.01 at the drift's alpha_c."""
    a_c, a_err = float(rec["alpha_c_dynamics"]), float(rec["alpha_c_dynamics_err"])
    alphas = np.asarray(rec["alphas"], dtype=float)
    ok = np.isfinite(alphas)
    y, err = np.asarray(rec[name], dtype=float)[ok], np.asarray(rec[f"{name}_err"], dtype=float)[ok]
    out, seen = [], None
    for w in WINDOWS:  # a window with the same points as the one before it is the same measurement: once
        points = int(np.sum((side * (alphas[ok] - a_c) > 0) & (side * (alphas[ok] - a_c) <= w) & (y > 0)))
        if points != seen:
            out.append((w, *critical_exponent(alphas[ok], y, err, a_c, a_err, side, w)))
        seen = points
    return out


def combine(cells, label, shown):
    """One verdict from the cells' verdicts (sam_cli.limits.verdict_over), with the reason of the cell
    `shown` where none decides."""
    if all(verdict_word(v) == "undecided" for v in cells.values()):
        return f"undecided at every cell; at {label(shown)}{cells[shown].removeprefix('undecided')}"
    return verdict_over({label(k): v for k, v in cells.items()})


def censoring(rec, side, steps):
    """The point nearest alpha_c on the law's side: its distance, <tau> and how many
    mean return times a run holds (a run ends inside an excursion at most once)."""
    dist, tau, _ = near(rec, float(rec["alpha_c_dynamics"]), -1, 0.1, "tau_mean_censored")
    if side > 0:
        dist = near(rec, float(rec["alpha_c_dynamics"]), +1, 0.1, "slope_free")[0]
        return f"α - α_c = {dist.min():.4f}" if dist.size else "—"
    if not dist.size:
        return "—"
    k = int(np.argmin(dist))
    return f"α_c - α = {dist[k]:.4f}: <τ> = {tau[k]:.3g}, a run {steps / tau[k]:.3g} <τ> long"


BELOW = 3.0  # P7: a cell is "just below" alpha_c when alpha_c(drift) - alpha exceeds this many of its errors


def pooled_limit(cells, law, decide):
    """((value, stat, syst), verdict, cells used) of the converged limits of the cells that count
    {key: ((value, stat, syst, ...), verdict, counts, finite values)}: weights 1/stat^2, the systematic
    errors fully correlated (their weighted mean), and sam_cli.limits.verdict on the pooled value with
    the finite values of those cells."""
    counted = [c for c in cells.values() if c[2] and np.isfinite(c[0][0]) and np.isfinite(c[0][1]) and c[0][1] > 0]
    use = [c[0] for c in counted]
    if not use:
        return (np.nan, np.nan, np.nan), f"undecided: no cell below α_c with a converged limit; {decide}", 0
    w = np.array([1 / u[1] ** 2 for u in use])
    value = float(np.sum(w * [u[0] for u in use]) / w.sum())
    syst = float(np.sum(w * [np.nan_to_num(u[2]) for u in use]) / w.sum())
    stat = float(1 / math.sqrt(w.sum()))
    word = verdict(value, stat, syst, law, True, [f for c in counted for f in c[3]], "")
    return (value, stat, syst), (f"{word}; {decide}" if word.startswith("undecided") else word), len(use)


def cell_label(key):
    return f"(b = {key[0]:g}, p = {key[1]:g})"


def claim_critical(report, crows):
    plt = report.plt
    C = scan_cells(crows, "lattice.b")
    C = {k: v for k, v in C.items() if np.isfinite(float(v["alpha_c_dynamics"])) and np.isfinite(float(v["alpha_c"]))}
    spec = specs.spec_dict(crows[0][0].spec)
    L, Rc0, steps = spec["lattice"]["L"], spec["arching"]["R_c"], spec["piston"]["steps"]
    dt, dF = spec["piston"]["dt"], spec["piston"]["dF"]
    shipped = min(C, key=lambda k: (abs(k[0] - 0.75), -k[1]))
    # P7: P(tau) ~ tau^-3/2, its exponent from tau_min upwards, extrapolated in 1/tau_min
    p7, rows7 = {}, []
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for key, rec in sorted(C.items()):
        tmin = np.asarray(rec["tau_min_grid"], dtype=float)
        x, xe = np.asarray(rec["tau_exponent_by_min"], dtype=float), np.asarray(rec["tau_exponent_by_min_err"], dtype=float)
        use = tmin >= 5  # below 5 dt the lattice's first steps dominate
        limit = extrapolate(tmin[use], x[use], xe[use], nested=True)
        gap, gap_err = float(rec["alpha_c_dynamics"]) - float(rec["tau_alpha"]), float(rec["alpha_c_dynamics_err"])
        if not gap > BELOW * gap_err:  # "just below" alpha_c(drift), by more than BELOW of its errors
            p7[key] = (limit, f"not below α_c: α_c(drift) - α = {gap:+.4f} ± {gap_err:.4f}", False, [])
        else:
            p7[key] = (limit, asymptotic_verdict(list(zip(x[use], xe[use])), limit[:3], 1.5, "longer runs, larger τ_min"),
                       True, list(zip(x[use], xe[use])))
        rows7.append([cell_label(key), f"{float(rec['tau_alpha']):.3f}", f"{float(rec['tau_fit_max']):g}", f"{gap:+.4f} ± {gap_err:.4f}",
                      ", ".join(f"{t:g}: {pm(a, b)}" for t, a, b in zip(tmin, x, xe)), pm(float(rec["tau_star"]), float(rec["tau_star_err"])),
                      pm2(*limit[:3]), p7[key][1]])
        counts, edges = np.asarray(rec["tau_hist/counts"], dtype=float), np.asarray(rec["tau_hist/edges"], dtype=float)
        dens = counts / (max(counts.sum(), 1) * np.diff(edges))
        mid = np.sqrt(edges[:-1] * edges[1:])
        line = ax.plot(mid[dens > 0], dens[dens > 0], "o", ms=2.5, mfc="none", label=f"{cell_label(key)}, α = {float(rec['tau_alpha']):.2f}")[0]
        ax2.errorbar(1 / tmin[use], x[use], yerr=xe[use], fmt="o-", ms=3, capsize=2, color=line.get_color(),
                     label=cell_label(key))
        ax2.errorbar([0], [limit[0]], yerr=[total(*limit[1:3])], fmt="s", color=line.get_color(), capsize=3)
    g = np.geomspace(1, 1e5, 20)
    ax.plot(g, 0.5 * g ** -1.5, "k--", lw=0.8, label=r"$\tau^{-3/2}$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"return time $\tau$ ($dt$)")
    ax.set_ylabel(r"$P(\tau)$")
    ax.legend(fontsize=6)
    ax2.axhline(1.5, color="k", ls="--", lw=0.8, label="3/2")
    ax2.set_xlabel(r"$1 / \tau_{min}$ (fit on $[\tau_{min}, \tau_{fit,max}]$ with a cutoff; $\tau_{min} \geq 5$)")
    ax2.set_ylabel(r"exponent of $P(\tau)$")
    ax2.legend(fontsize=6)
    figure = report.save(fig, "P7_P_tau")
    pooled, word7, used = pooled_limit(p7, 1.5, "longer runs, larger τ_min")
    v, s, y = pooled
    report.add(Claim(
        "P7", "Just below the critical point the return times τ of F to zero are distributed as a power law of "
        "exponent 3/2, that of a random walk's first returns.", "§3 (Stick-slip motion), last paragraph",
        "P(τ) ~ τ^-3/2 just below α_c", f"exponent of P(τ) at τ_min → ∞, pooled over {used} cells", v, s, y, 1.5,
        word7, ["critical"], figure,
        "Left: P(τ) at the grid α just below α_c of each cell, with τ^-3/2 (dashed). Right: the exponent of the "
        "cutoff fit P(τ) ~ τ^-x e^(-τ/τ*) on [τ_min, τ_fit,max] against 1/τ_min, and its extrapolation to "
        "long τ (squares).",
        f"Campaign `critical` (L = {L:g}, R_c = {Rc0:g}, 16 runs of {steps} steps per α). The law is about long "
        "return times: a random walk's first-return distribution is τ^-3/2 (1 + O(1/τ)), and below α_c the "
        "walk's drift cuts it off at τ*. The fit has the cutoff; its exponent is measured from τ_min = 5 to 50 "
        "and extrapolated as x(τ_min) = x_∞ + c/τ_min (nested samples). The systematic error is the correction "
        f"form's. A cell counts only where its α lies below α_c of the drift by more than {BELOW:g} of that α_c's "
        "errors (otherwise it is at the critical point, not below it); the limits of the cells that count and "
        "converged are pooled (weights 1/stat², the systematic errors taken as fully correlated: their weighted "
        "mean), and the verdict is the pooled value's.\n\n"
        + table(["cell", "α", "τ_fit,max", "α_c(drift) - α", "x by τ_min", "τ*", "x_∞ ± stat ± syst", "verdict"], rows7)))
    # P8, P9: <tau> ~ (alpha_c - alpha)^-1, <s> ~ (alpha - alpha_c)
    for ident, name, side, paper, title, symbol, ylabel, plain in (
            ("P8", "tau_mean_censored", -1, "As α approaches α_c from below, the mean return time diverges like "
             "1/(α_c - α).", "<τ> ~ 1/(α_c - α)", "x", r"$\langle\tau\rangle$ ($dt$)", "<τ>"),
            ("P9", "slope_free", +1, "Above α_c the mean slope s = F/t of the sticking phase vanishes like "
             "α - α_c.", "<s> ~ α - α_c above α_c", "y", r"$\langle s\rangle$", "<s>")):
        laws, rows, fig = {}, [], plt.figure(figsize=(11, 4))
        ax, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
        for key, rec in sorted(C.items()):
            limit, windows, corrected = law_of(rec, name, side)
            laws[key] = asymptotic_verdict([(e, err) for _, e, err in windows], limit, 1.0,
                                           "more refined points nearer α_c, longer runs")
            nearest = censoring(rec, side, steps)
            chi2, n_chain, p_chain = against_chain(rec, name, side, key[1], dt, dF)
            d_near, a_err, more_runs, longer = requirements(rec, side, steps)
            rows.append([cell_label(key), pm(float(rec["alpha_c_dynamics"]), float(rec["alpha_c_dynamics_err"])),
                         f"{float(rec['alpha_c']) - float(rec['alpha_c_dynamics']):+.4f}", nearest,
                         ", ".join(f"{w:g}: {pm(e, err)}" for w, e, err in windows), pm(*corrected), pm2(*limit),
                         f"{chi2:.3g} / {n_chain} (p {p_chain:.2g})",
                         f"d = {d_near:.4f}: σ(α_c) = {a_err:.4f}, ×{more_runs:.3g} runs, ×{longer:.3g} steps", laws[key]])
            a_c = float(rec["alpha_c_dynamics"])
            dist, y, err = near(rec, a_c, side, 0.2, name)
            line = ax.errorbar(dist, y, yerr=err, fmt="o", ms=3, capsize=1.5, label=cell_label(key))[0]
            alphas = np.asarray(rec["alphas"], dtype=float)
            order = np.argsort(alphas)
            pi = np.asarray(rec["pi"], dtype=float)[order]
            dd = side * (alphas[order] - a_c)
            model = (two_state_tau(pi, key[1], dt) if side < 0 else two_state_free_slope(pi, key[1], dt, dF))
            show = (dd > 0) & (dd <= 0.2) & np.isfinite(model) & (model > 0)
            ax.plot(dd[show], model[show], "-", lw=0.8, color=line.get_color())
            ws = [w for w, e, _ in windows if np.isfinite(e)]
            ax2.errorbar(ws, [e for _, e, _ in windows if np.isfinite(e)],
                         yerr=[err for _, e, err in windows if np.isfinite(e)], fmt="o-", ms=3, capsize=2,
                         color=line.get_color(), label=cell_label(key))
            ax2.errorbar([0.004], [limit[0]], yerr=[total(*limit[1:])], fmt="s", color=line.get_color(), capsize=3)
            ax2.errorbar([0.0035], [corrected[0]], yerr=[corrected[1]], fmt="D", mfc="none", color=line.get_color(),
                         capsize=2)
        g = np.geomspace(1e-3, 0.2, 10)
        rec = C[shipped]
        ref_y = near(rec, float(rec["alpha_c_dynamics"]), side, 0.2, name)
        if ref_y[0].size:
            k = int(np.argmax(ref_y[0]))
            ax.plot(g, ref_y[1][k] * (g / ref_y[0][k]) ** side, "k--", lw=0.8,
                    label=r"$1/(\alpha_c-\alpha)$" if side < 0 else r"$\alpha-\alpha_c$")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"$|\alpha - \alpha_c|$ ($\alpha_c$: the drift's zero)")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=6)
        ax2.axhline(1.0, color="k", ls="--", lw=0.8, label="the paper: 1")
        ax2.set_xscale("log")
        ax2.set_xlabel(r"window: points within this of $\alpha_c$ (squares: $w \to 0$; diamonds: corrected fit)")
        ax2.set_ylabel(f"exponent {symbol}")
        ax2.legend(fontsize=6)
        figure = report.save(fig, f"{ident}_{'tau_mean' if side < 0 else 'slope'}")
        report.add(Claim(
            ident, paper, "§3 (Stick-slip motion), last paragraph", title,
            f"{symbol} extrapolated to a zero window, {cell_label(shipped)}", *law_of(C[shipped], name, side)[0], 1.0,
            combine(laws, cell_label, shipped), ["critical"], figure,
            f"Left: {plain} against the distance to α_c for each cell (points: the runs, refined ones included; "
            "lines: the two-state chain's prediction from the measured π(α), docs/model.md section 6.1; dashed: the "
            "paper's law). Right: the plain log-log exponent on the points within each window of α_c; at the "
            "left edge the extrapolation to a zero window (squares, total error) and the corrected fit (diamonds).",
            "Campaign `critical`. α_c is the zero of the drift of F, where <τ> diverges and <s> starts: the "
            "dynamics' own critical point (the static estimate from π differs by the amount in the table; it "
            "locates where fresh configurations jam, not where the walk of F turns). A plain log-log fit on a "
            "window of width w measures the local exponent at a distance ~ w, which for the two-state chain is "
            "below 1 by an amount linear in w (docs/model.md section 6.2): the exponents on the windows 0.1, 0.05, "
            "0.02 and 0.01 (each with α_c's error propagated) are extrapolated to w → 0 as e(w) = e_0 + c w "
            "(nested samples). The systematic error adds in quadrature the correction form (c₂ w²) and the "
            "distance to a second way to the limit: a fit of the chain's form with its first correction, "
            + ("<τ> = a + C (α_c - α)^-x" if side < 0 else "<s> = C (α - α_c)^y (1 + k (α - α_c))")
            + ", on the window 0.1. The direct test beside it: χ² of the measured " + plain + " within 0.2 of α_c "
            "against the two-state chain's curve from the measured π (both errors; the chain's exponent is exactly 1, "
            "docs/model.md section 6.2), with its p-value. What a limit needs at the nearest distance d: σ(α_c) below "
            "d/10 (the runs that takes, as a factor of today's, σ falling as 1/√runs), and runs long enough that the "
            "bias of F/t, about √(2/(πT)) a step, stays below a tenth of the drift at d (T ≥ 200/(π drift(d)²), the "
            "drift's slope at α_c from the points within 0.05; as a factor of today's steps): both grow like d⁻², "
            "and on a cluster the points are independent array tasks (scripts/slurm/campaign.sh). "
            "The verdict combines the cells.\n\n"
            + table(["cell", "α_c (drift)", "α_c(π) - α_c(drift)", "nearest point",
                     f"plain {symbol} by window",
                     f"{symbol} corrected fit", f"{symbol} at w → 0 ± stat ± syst", "χ² / points vs the chain",
                     "a limit needs", "verdict"], rows)))


# ---------------------------------------------------------------- the report

NOT_JUDGED = """- **Arching is more pronounced in two dimensions than in three** (§2, where the model is introduced): not
  testable with this report's campaigns, which are two-dimensional; it needs the same measurements on
  three-dimensional silos.
- **The model is close in spirit to self-organised criticality** (§2, after P4): an analogy, not a
  measurable statement."""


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


def write_report(report, out, quick, seconds, computed, threads, plans):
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
    head = f"""# Which of the paper's statements the model reproduces

Written by `python benchmarks/paper_claims.py{' --quick' if quick else ''}` (sam {__version__},
{datetime.date.today().isoformat()}) with `docs/paper-claims.json`, the same numbers as data. The
campaigns took {computed / 60:.1f} min of computation on {threads} threads (the sum of their points' wall
times, as their files record them); this run of the script took {seconds / 60:.1f} min (points already
done are read, not run again).
{'**A --quick report: reduced campaigns, not the measurement of record.**' if quick else ''}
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


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="reduced campaigns (a few minutes)")
    parser.add_argument("--out", type=Path, default=None, help="folder of the report (default: docs/; --quick needs one)")
    args = parser.parse_args(argv)
    if args.quick and args.out is None:
        parser.error("--quick needs --out (the docs hold the full report only)")
    out = (args.out or ROOT / "docs").resolve()
    from sam_cli.figure_kit import require_matplotlib

    plt = require_matplotlib()
    began = time.perf_counter()
    plans = {name: prepare(name, args.quick, out) for name in CAMPAIGNS}
    rows, computed = {}, 0.0
    for name, plan in plans.items():
        print(f"campaign {plan.source.name}: {len(plan.points)} points", flush=True)
        rows[name], seconds = run_campaign(plan)
        computed += seconds
    report = Report(out / "paper-claims", plt, args.quick)
    for old in report.figures.glob("*.png"):  # figures of an earlier layout must not linger
        old.unlink()
    at, Rcs, Ls = claim_relstd(report, rows["silo_rc_L"], plans["silo_rc_L"], rows["janssen_qmodel"],
                               plans["janssen_qmodel"])
    claim_tail(report, at, Rcs, Ls)
    claim_perturb(report, rows["sweep_L"])
    claim_sometimes(report, rows["sweep_L"])
    claim_avalanche(report, rows["silo_rc_L"])
    claim_delta(report, rows["sweep_L"])
    claim_phases(report, rows["scan_b_p"], rows["scan_rc"], rows["traces"])
    claim_critical(report, rows["critical"])
    claim_irregular(report, rows["traces"])
    claim_random_walk(report, rows["traces"])
    claim_janssen(report, at, Rcs, Ls, rows["janssen_qmodel"], plans["janssen_qmodel"], plans["silo_rc_L"])
    network(report, rows["silo_rc_L"])
    order = [f"P{k}" for k in range(1, 14)] + [f"B{k}" for k in range(1, 7)]
    report.claims.sort(key=lambda c: order.index(c.id))
    records = write_report(report, out, args.quick, time.perf_counter() - began, computed, api.set_threads(None),
                           list(plans.values()))
    if not args.quick:
        update_readme(records)
    print(f"wrote {out / 'paper-claims.md'}, {out / 'paper-claims.json'} and "
          f"{len(list(report.figures.glob('*.png')))} figures in {time.perf_counter() - began:.0f} s")


if __name__ == "__main__":
    main()
