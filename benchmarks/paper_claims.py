"""Which of the paper's statements the model reproduces: docs/paper-claims.md.

    python benchmarks/paper_claims.py                  # the campaigns of configs/paper/ (9 min on 2 cores)
    python benchmarks/paper_claims.py --quick --out /tmp/claims   # fewer points and samples: under a minute

Each claim is measured by the campaigns of configs/paper/ (points already
done are not rerun), then judged by the rules written at the top of the
report: a value agrees with the paper's when it lies within AGREE standard
errors of it. The full run writes docs/paper-claims.md, its figures in
docs/paper-claims/ and the summary block of the README; --quick writes the
same report from reduced campaigns (their files are kept under OUT) to OUT
and leaves the README alone.
"""

import argparse
import datetime
import re
import sys
import time
from pathlib import Path

import numpy as np
import tomli_w

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from sam_cli import __version__, api, store  # noqa: E402
from sam_cli import campaign as campaigns  # noqa: E402
from sam_cli import spec as specs  # noqa: E402
from sam_cli.estimators import compare_tails, fit_log_log  # noqa: E402
from sam_cli.formatting import with_error  # noqa: E402
from sam_cli.plots import save_figures  # noqa: E402

AGREE = 4.0  # standard errors: "agrees with the paper's value" (the project's rule for statistical tests)
BAND = (0.18, 0.22)  # claim 1: "about 20 %", read as 20 % +- 2 %
CAMPAIGNS = ("silo_rc_L", "janssen_qmodel", "sweep_L", "scan_b_p", "scan_rc", "traces")
# --quick: the same campaigns on fewer points and samples (overrides of the base, replaced grid lists).
QUICK_PISTON = {"piston.steps": 5000, "piston.n_runs": 4, "piston.n_fresh": 4000, "scan.n_alpha": 21}
QUICK = {
    "silo_rc_L": ({"ensemble.n_silos": 4000}, {"arching.R_c": [0.1, 0.3, 0.5, 1.0], "lattice.L": [10, 20]}),
    "janssen_qmodel": ({"ensemble.n_silos": 200}, {"lattice.L": [10, 20], "lattice.H": [1500, 6000]}),
    "sweep_L": ({}, {"lattice.L": [10, 20], "ensemble.n_silos": [80, 20]}),
    "scan_b_p": (QUICK_PISTON | {"scan.p": [0.05, 0.1]}, {"lattice.b": [0.5, 0.75]}),
    "scan_rc": (QUICK_PISTON | {"scan.R_c": [0.3, 0.6]}, {"piston.p": [0.1]}),
    "traces": ({"piston.steps": 4000, "piston.n_fresh": 4000}, {}),
}
README_BEGIN = "<!-- paper-claims summary: written by benchmarks/paper_claims.py -->"
README_END = "<!-- end of the paper-claims summary -->"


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
    """Run the points not done yet; return [(point, summary, data)] in point order."""
    rows = []
    for point in plan.points:
        if campaigns.status(point) != "done":
            began = time.perf_counter()
            point.path.parent.mkdir(parents=True, exist_ok=True)
            api.save(api.run(point.spec), point.path)
            print(f"  {plan.source.stem} point {point.index} ({point.label}): {time.perf_counter() - began:.1f} s",
                  flush=True)
        root, summary, datasets = store.read_results(point.path)
        rows.append((point, summary, {name: ds.data for name, ds in datasets.items()}, root["wall_seconds"]))
    return [row[:3] for row in rows], sum(row[3] for row in rows)


def value_of(point, key):
    return point.overrides.get(key, specs.spec_dict(point.spec)[key.split(".")[0]].get(key.split(".")[1]))


# ---------------------------------------------------------------- formatting and verdicts

def pm(value, err):
    """value ± err with the digits the error supports (sam_cli.formatting)."""
    if not np.isfinite(value):
        return "n/a"
    if not (np.isfinite(err) and err > 0):
        return f"{value:.3g}"
    return " ± ".join(with_error(value, err))


def agrees(value, err, target):
    return bool(np.isfinite(value) and np.isfinite(err) and abs(value - target) <= AGREE * err)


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


def where_by_L(flags, Rcs, Ls):
    """'L = 10: R_c = 0.1-0.3; L = 20: ...' for the (R_c, L) points whose flag is set."""
    return "; ".join(f"L = {L:g}: R_c = {ranges(Rcs, [flags[(r, L)] for r in Rcs])}"
                     for L in Ls if any(flags[(r, L)] for r in Rcs))


def verdict(holds, where, measured=None):
    """'holds' / 'holds only where ...' / 'does not hold' from per-case flags
    (`measured`: which cases have a value at all)."""
    holds = list(holds)
    measured = [True] * len(holds) if measured is None else list(measured)
    if not any(measured):
        return "not measured"
    if all(h for h, m in zip(holds, measured) if m):
        return "holds"
    return f"holds only where {where}" if any(holds) else "does not hold"


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


class Report:
    def __init__(self, out, figures):
        self.out, self.figures, self.rows, self.sections = out, figures, [], []

    def claim(self, number, statement, quantity, parameters, value, verdict_text, figure, details):
        self.rows.append((number, statement, quantity, parameters, value, f"**{verdict_text}**", f"[{figure}](paper-claims/{figure}.png)"
                          if figure else ""))
        self.sections.append(f"### {number}. {statement}\n\n{details}\n")

    def save(self, fig, name):
        save_figures([(name, fig)], self.figures, None)
        return name


# ---------------------------------------------------------------- the claims

def grid_of(rows, key):
    return sorted({float(value_of(p, key)) for p, _, _ in rows})


def claim_relstd(report, rows, plt):
    Rcs, Ls = grid_of(rows, "arching.R_c"), grid_of(rows, "lattice.L")
    at = {(float(value_of(p, "arching.R_c")), float(value_of(p, "lattice.L"))): (s, d) for p, s, d in rows}
    inside = {k: BAND[0] <= s["W_relstd"] <= BAND[1] for k, (s, _) in at.items()}
    where = where_by_L(inside, Rcs, Ls)
    lo = min(at, key=lambda k: at[k][0]["W_relstd"])
    hi = max(at, key=lambda k: at[k][0]["W_relstd"])
    value = (f"{pm(at[lo][0]['W_relstd'], at[lo][0]['W_relstd_err'])} (R_c = {lo[0]:g}, L = {lo[1]:g}) to "
             f"{pm(at[hi][0]['W_relstd'], at[hi][0]['W_relstd_err'])} (R_c = {hi[0]:g}, L = {hi[1]:g})")
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    ax.axhspan(*BAND, color="0.9", label="20 % ± 2 %")
    for L in Ls:
        ax.errorbar(Rcs, [at[(r, L)][0]["W_relstd"] for r in Rcs], yerr=[at[(r, L)][0]["W_relstd_err"] for r in Rcs],
                    fmt="o-", ms=3, capsize=2, label=f"L = {L:g}")
    ax.set_xlabel("$R_c$")
    ax.set_ylabel(r"std$(W)$ / $\langle W \rangle$")
    ax.legend(fontsize=8)
    figure = report.save(fig, "relstd")
    cells = [[f"{r:g}"] + [pm(at[(r, L)][0]["W_relstd"], at[(r, L)][0]["W_relstd_err"]) for L in Ls] for r in Rcs]
    n = at[lo][0]["n_silos"]
    details = (f"Relative standard deviation of `W` over {n:g} silos per point (campaign `silo_rc_L`, b = 5, "
               f"uniform law). Inside 20 % ± 2 %: {where or 'nowhere'}.\n\n"
               + table(["R_c"] + [f"L = {L:g}" for L in Ls], cells))
    report.claim(1, "The relative standard deviation of W is about 20 %", "std(W)/<W>",
                 f"R_c = {Rcs[0]:g}–{Rcs[-1]:g}, L = {Ls[0]:g}–{Ls[-1]:g}, b = 5", value,
                 verdict(inside.values(), where), figure, details)
    return at, Rcs, Ls


def claim_tail(report, at, Rcs, Ls, plt):
    tails = {k: compare_tails(d["hist/w_bottom/counts"], d["hist/w_bottom/edges"]) for k, (_, d) in at.items()}
    power = {k: t["status"] == "ok" and t["lr_normalised"] > AGREE for k, t in tails.items()}

    def favoured(t):
        law = ("power law" if t["lr_normalised"] > AGREE else "exponential" if t["lr_normalised"] < -AGREE
               else "undecided")
        return law + ("" if t["status"] == "ok" else f" ({t['status']})")

    where = where_by_L(power, Rcs, Ls)
    exps = [tails[k] for k in tails if power[k]]
    ends = [t["v_max"] for t in tails.values() if np.isfinite(t["v_max"])]
    value = (", ".join(f"γ = {pm(t['gamma'], t['gamma_err'])} on {t['v_min']:.2g}–{t['v_max']:.2g}" for t in exps[:4])
             + (" …" if len(exps) > 4 else "") + "; favoured over an exponential, but not exact: deviance/dof "
             f"{min(t['deviance_per_dof'] for t in exps):.2g}–{max(t['deviance_per_dof'] for t in exps):.2g}"
             ) if exps else (
        f"no power law over a decade: the tail ends at {min(ends):.2g}–{max(ends):.2g} <w>; R from "
        f"{min(t['lr_normalised'] for t in tails.values()):+.0f} to {max(t['lr_normalised'] for t in tails.values()):+.0f}")
    ratio = {k: t["lr_normalised"] for k, t in tails.items() if np.isfinite(t["lr_normalised"])}
    fig, ax = plt.subplots(figsize=(5.5, 4))
    if ratio:
        for k, style in ((max(ratio, key=ratio.get), "o"), (min(ratio, key=ratio.get), "s")):
            edges, counts = at[k][1]["hist/w_bottom/edges"], at[k][1]["hist/w_bottom/counts"]
            p = counts / (counts.sum() * np.diff(edges))
            centre = np.sqrt(edges[:-1] * edges[1:])
            t = tails[k]
            line = ax.plot(centre[p > 0], p[p > 0], style, ms=3, mfc="none",
                           label=f"R_c = {k[0]:g}, L = {k[1]:g}: R = {t['lr_normalised']:+.1f}")[0]
            if t["status"] == "ok":
                v = np.geomspace(t["v_min"], t["v_max"], 40)
                sel = (centre >= t["v_min"]) & (centre <= t["v_max"]) & (p > 0)
                amp = np.exp(np.mean(np.log(p[sel]) + t["gamma"] * np.log(centre[sel])))
                ax.plot(v, amp * v ** -t["gamma"], "-", color=line.get_color(), lw=1,
                        label=rf"power law $v^{{-{t['gamma']:.2f}}}$")
                amp = np.exp(np.mean(np.log(p[sel]) + centre[sel] / t["theta"]))
                ax.plot(v, amp * np.exp(-v / t["theta"]), ":", color=line.get_color(), lw=1,
                        label=rf"exponential, $\theta$ = {t['theta']:.2f}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$v = w(i, H) / \langle w \rangle$")
    ax.set_ylabel("$P(v)$")
    ax.legend(fontsize=7)
    figure = report.save(fig, "P_w")
    cells = []
    for (r, L), t in sorted(tails.items()):
        cells.append([f"{r:g}", f"{L:g}", f"{t['v_min']:.3g}–{t['v_max']:.3g}" if np.isfinite(t["v_min"]) else "—",
                      pm(t["gamma"], t["gamma_err"]), f"{t['deviance_per_dof']:.3g}", f"{t['theta']:.3g}",
                      f"{t['lr_normalised']:+.1f}", favoured(t)])
    details = ("Tail of `v = w(i, H) / <w>` above the mean (<w>: the mean of the same silo's bottom row, as "
               "docs/results-format.md defines the histogram), from each point's histogram (10 log bins per decade): "
               "the window [v_min, v_max] (at least one decade, to the last non-empty bin) whose power-law fit is "
               "closest to the data in KS distance, and on it Vuong's normalised log-likelihood ratio R of that power "
               f"law against an exponential e^(-v/θ) (R > {AGREE:g}: power law; R < -{AGREE:g}: exponential). Where "
               "the data end less than a decade above the mean, both laws are compared on the whole tail above it "
               "('short'). Deviance/dof near 1 means the power law fits the binned counts exactly. The histogram "
               "divides by each silo's own bottom-row mean, so the shape of the mean bottom profile (the walls carry "
               "part of the load) is part of this distribution; a normalisation by the ensemble mean of each column "
               "is not measured (it would need the bottom rows of every silo).\n\n"
               f"Power law over a decade: {where or 'nowhere'}.\n\n"
               + table(["R_c", "L", "window", "γ", "deviance/dof", "θ", "R", "favoured"], cells))
    report.claim(2, "P(w(i,H)) has a power-law tail", "tail of w(i,H)/<w>: power law vs exponential",
                 f"R_c = {Rcs[0]:g}–{Rcs[-1]:g}, L = {Ls[0]:g}–{Ls[-1]:g}", value,
                 verdict(power.values(), where), figure, details)


def overshoot(d, s):
    """Peak of the profile over its plateau, less 1, with rows paired (n, n+1)
    so that the odd rows' one grain less does not count; and its depth n."""
    W = d["silo/profile_mean"]
    pairs = 0.5 * (W[:-1] + W[1:])
    return float(pairs.max() / s["W_sat"] - 1), int(np.argmax(pairs))


def local_slopes(x, y, y_err):
    """Exponents e of y ~ x^e between consecutive points, with errors: [(x0, x1, e, err)]."""
    return [(x[a], x[a + 1], float(np.log(y[a + 1] / y[a]) / np.log(x[a + 1] / x[a])),
             float(np.hypot(y_err[a] / y[a], y_err[a + 1] / y[a + 1]) / np.log(x[a + 1] / x[a])))
            for a in range(len(x) - 1)]


def claim_janssen(report, at, Rcs, Ls, qrows, plt):
    arching = [r for r in Rcs if r < 1]
    fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(13, 3.8))
    mid = min(arching, key=lambda r: abs(r - 0.5))
    for L in Ls:
        s, d = at[(mid, L)]
        W = d["silo/profile_mean"]
        ax1.plot((np.arange(W.size - 1) + 0.5) / L, 0.5 * (W[:-1] + W[1:]) / s["W_sat"], label=f"L = {L:g}")
    ax1.set_xlabel("depth $n / L$")
    ax1.set_ylabel(r"$W(n) / W_{sat}$ (rows $n$, $n+1$ paired)")
    ax1.set_title(f"arching, R_c = {mid:g}", fontsize=9)
    q = [(float(value_of(p, "lattice.L")), s, d) for p, s, d in qrows]
    for L, s, d in q:
        W = d["silo/profile_mean"]
        ax2.plot(np.arange(W.size) / L**2, W / s["W_sat"], label=f"L = {L:g}")
    ax2.set_xlabel("depth $n / L^2$")
    ax2.set_title("pure q-model (no arching)", fontsize=9)
    for ax in (ax1, ax2):
        ax.legend(fontsize=8)
    fits = []
    for r in arching:
        lam = np.array([at[(r, L)][0]["lambda"] for L in Ls])
        err = np.array([at[(r, L)][0]["lambda_err"] for L in Ls])
        fits.append((r, *fit_log_log(Ls, lam, err), local_slopes(Ls, lam, err)))
        if r in (arching[0], mid, arching[-1]):
            ax3.errorbar(Ls, lam, yerr=err, fmt="o-", ms=3, capsize=2, label=f"R_c = {r:g}")
    qL = np.array([L for L, _, _ in q])
    qlam = np.array([s["lambda"] for _, s, _ in q])
    qerr = np.array([s["lambda_err"] for _, s, _ in q])
    q_exp, q_err = fit_log_log(qL, qlam, qerr)
    q_local = local_slopes(qL, qlam, qerr)
    ax3.errorbar(qL, qlam, yerr=qerr, fmt="s-", ms=3, capsize=2, color="k", label="q-model")
    ax3.set_xscale("log")
    ax3.set_yscale("log")
    ax3.set_xticks(Ls, [f"{L:g}" for L in Ls], minor=False)
    ax3.minorticks_off()
    ax3.set_xlabel("$L$")
    ax3.set_ylabel(r"$\lambda$ (rows)")
    ax3.legend(fontsize=8)
    figure = report.save(fig, "janssen")
    # saturated: the silo is at least 3 lambda deep, so its bottom carries W_sat to within e^-3
    saturated = {k: np.isfinite(s["lambda"]) and depth(d) >= 3 * s["lambda"] for k, (s, d) in at.items()}
    arching_keys = [k for k in at if k[0] < 1]
    residual = {k: overshoot(d, s) if np.isfinite(s["lambda"]) else (np.nan, 0) for k, (s, d) in at.items()}
    sat_where = where_by_L(saturated, arching, Ls)
    peaks = {k: residual[k] for k in arching_keys if saturated[k]}
    top = max(peaks, key=lambda k: peaks[k][0], default=None)
    worst, least = (peaks[top][0], min(v for v, _ in peaks.values())) if peaks else (np.nan, np.nan)
    cells = [[f"{r:g}"] + [f"{pm(at[(r, L)][0]['lambda'], at[(r, L)][0]['lambda_err'])} "
                           f"({depth(at[(r, L)][1]) / at[(r, L)][0]['lambda']:.3g} λ deep; peak "
                           f"{100 * residual[(r, L)][0]:+.2g} % at n = {residual[(r, L)][1] / L:.2g} L)" for L in Ls]
             for r in Rcs]
    details = ("Janssen fit `W(n) = W_sat (1 - exp(-(n+1)/λ))` of each point's mean profile (errors by jackknife, "
               "statistical only); in brackets the silo's depth H in units of λ, and the peak of the profile (rows "
               "paired, n and n+1, so that odd rows' one grain less does not count) relative to W_sat, with its depth. "
               f"Saturated (H ≥ 3 λ), among the arching points (R_c < 1): {sat_where or 'nowhere'}. R_c = 1 is the "
               "pure q-model, whose λ grows like L² and exceeds these silos' depth H = 10 L beyond L = 10 (3c). "
               "Unlike the Janssen form, the arching profile is not monotonic: its peak lies from "
               f"{100 * least:+.2g} % to {100 * worst:+.2g} % off its plateau (largest at R_c = {top[0]:g}, L = "
               f"{top[1]:g}), at a depth of about 1.5 L, then it settles (figure, left).\n\n"
               + table(["R_c"] + [f"λ at L = {L:g}" for L in Ls], cells))
    report.claim("3a", "Arching silos show the Janssen saturation of W(H)", "W(n) against the Janssen form",
                 f"R_c = {arching[0]:g}–{arching[-1]:g}, L = {Ls[0]:g}–{Ls[-1]:g}, b = 5",
                 f"saturated at {sum(saturated[k] for k in arching_keys)} of {len(arching_keys)} arching points "
                 f"(H ≥ 3 λ); the profile peaks up to {100 * worst:+.2g} % above W_sat near n ≈ 1.5 L, which the "
                 "Janssen form lacks", verdict([saturated[k] for k in arching_keys], sat_where), figure, details)
    steps = [(r, a, b, agrees(x, xe, 1.0)) for r, _, _, loc in fits for a, b, x, xe in loc]
    where = "; ".join(f"R_c = {r:g}: L = " + ", ".join(f"{a:g}→{b:g}" for q, a, b, ok in steps if q == r and ok)
                      for r, *_ in fits if any(ok for q, *_, ok in steps if q == r))
    q_ok = [agrees(x, xe, 2.0) for *_, x, xe in q_local]
    rows = [[f"{r:g}", pm(e, err), ", ".join(f"{a:g}→{b:g}: {pm(x, xe)}" for a, b, x, xe in loc)]
            for r, e, err, loc in fits]
    rows.append(["no arching", pm(q_exp, q_err), ", ".join(f"{a:g}→{b:g}: {pm(x, xe)}" for a, b, x, xe in q_local)])
    last = {r: loc[-1] for r, _, _, loc in fits}
    value = (f"local e at L = {Ls[-2]:g}→{Ls[-1]:g}: " + ", ".join(f"R_c = {r:g}: {pm(last[r][2], last[r][3])}"
                                                               for r in (arching[0], mid, arching[-1])))
    details = ("Exponent of λ ~ L^e by weighted least squares over all L, and between consecutive L (local: the "
               f"verdict is on these). Local exponents consistent with 1: {where or 'none'}. The errors are "
               "statistical; λ also carries the systematic of the Janssen form, which misses the profile's peak "
               "(3a), and is not included. The last row is the pure q-model of 3c.\n\n"
               + table(["R_c", "e (all L)", "local e"], rows))
    report.claim("3b", "With arching λ grows like L (Janssen)", "e in λ ~ L^e, between consecutive L",
                 f"R_c = {arching[0]:g}–{arching[-1]:g}, L = {Ls[0]:g}–{Ls[-1]:g}, b = 5", value,
                 verdict([ok for *_, ok in steps], where), figure, details)
    report.claim("3c", "Without arching λ grows like L² (diffusive)", "e in λ ~ L^e, between consecutive L",
                 f"pure q-model, L = {qL[0]:g}–{qL[-1]:g}, H = 15 L²",
                 ", ".join(f"L = {a:g}→{b:g}: {pm(x, xe)}" for a, b, x, xe in q_local),
                 verdict(q_ok, "L = " + ", ".join(f"{a:g}→{b:g}" for (a, b, *_), ok in zip(q_local, q_ok) if ok)),
                 figure, f"Campaign `janssen_qmodel`: the pure q-model with absorbing walls, H = 15 L² deep "
                 f"(H/λ from {min(depth(d) / s['lambda'] for _, s, d in q):.3g} to "
                 f"{max(depth(d) / s['lambda'] for _, s, d in q):.3g}), {int(q[0][1]['n_silos'])} silos per L. "
                 f"e = {pm(q_exp, q_err)} over all L; local exponents (last row of 3b's table) consistent with 2 at "
                 f"L = {', '.join(f'{a:g}→{b:g}' for (a, b, *_), ok in zip(q_local, q_ok) if ok) or 'none'}.")


def depth(data):
    """H of a silo point, from its profile (rows 0 .. H)."""
    return data["silo/profile_mean"].size - 1


def decade_spans(edges, flags):
    """'[1e-15, 1e-04), ...': the runs of consecutive decades whose flag is set."""
    spans, start = [], None
    for k, flag in enumerate(list(flags) + [False]):
        if flag and start is None:
            start = k
        elif not flag and start is not None:
            spans.append(f"[{edges[start]:.0e}, {edges[k]:.0e})")
            start = None
    return ", ".join(spans)


def claim_delta(report, rows, plt):
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    cells, holds, measured, wheres, corr = [], [], [], [], []
    for point, s, d in rows:
        L = float(value_of(point, "lattice.L"))
        edges, counts = d["hist/delta/edges"], d["hist/delta/counts"]
        p = counts / (max(counts.sum(), 1) * np.diff(edges))
        centre = np.sqrt(edges[:-1] * edges[1:])
        line = ax.plot(centre[p > 0], p[p > 0], "o", ms=3, label=f"L = {L:g}")[0]
        dec, x, xe = d["delta/decade_edges"], d["delta/local_exponent"], d["delta/local_exponent_err"]
        ok = np.isfinite(x) & np.isfinite(xe)
        mids = np.sqrt(dec[:-1] * dec[1:])
        ax2.errorbar(mids[ok], x[ok], yerr=xe[ok], fmt="o-", ms=3, capsize=2, color=line.get_color(), label=f"L = {L:g}")
        one = [agrees(a, b, 1.0) for a, b in zip(x, xe)]
        holds += [o for o, m in zip(one, ok) if m]
        measured += [True] * int(ok.sum())
        where = decade_spans(dec, one)
        wheres.append(f"L = {L:g}: Δ in {where}" if where else None)
        cells.append([f"{L:g}", int(s["n_silos"]), int(s["n_rearrangements"]), pm(s["delta_exponent"], s["delta_exponent_err"]),
                      "; ".join(f"{dec[k]:.0e}: {pm(x[k], xe[k])}" for k in range(x.size) if ok[k]), where or "none"])
        corr.append((L, s["delta_dRc_correlation"], s["delta_dRc_correlation_err"], d))
        window = f"[{s['delta_fit_min']:g}, {s['delta_fit_max']:g}]"
    grid = np.geomspace(1e-8, 1, 50)
    ax.plot(grid, 1e-2 / grid, "--", color="0.4", label=r"$1/\Delta$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\Delta = |\delta W| / W$")
    ax.set_ylabel(r"$P(\Delta)$")
    ax.legend(fontsize=8)
    ax2.axhline(1.0, color="0.4", ls="--")
    ax2.set_xscale("log")
    ax2.set_xlabel(r"$\Delta$ (decade centre)")
    ax2.set_ylabel("local exponent per decade")
    ax2.legend(fontsize=8)
    figure = report.save(fig, "P_delta")
    Ls = [c[0] for c in cells]
    details = ("Every breakpoint of W(R_c) on [0.3, 0.6], found exactly (campaign `sweep_L`, b = 5). The local exponent "
               "of P(Δ) is the maximum-likelihood exponent of a power law truncated to each decade (decades with at "
               "least 30 jumps; errors by jackknife over groups of silos); the overall exponent is the fit on "
               f"{window}. A decade agrees with 1/Δ when its exponent is within {AGREE:g} errors of 1.\n\n"
               + table(["L", "silos", "rearrangements", f"exponent on {window}", "local exponent (decade from)",
                        "decades consistent with 1"], cells))
    report.claim(4, "P(Δ) ~ 1/Δ", "local exponent of P(Δ) per decade",
                 f"L = {Ls[0]}–{Ls[-1]}, R_c = 0.3–0.6, b = 5",
                 "; ".join(f"L = {c[0]}: {c[3]} overall" for c in cells),
                 verdict(holds, "; ".join(w for w in wheres if w), measured), figure, details)
    # claim 5
    fig, ax = plt.subplots(figsize=(5.5, 4))
    _, _, _, d = corr[-1]
    silo, Rc, delta, resolved = d["sweep/silo"], d["sweep/R_c"], d["sweep/delta"], d["sweep/resolved"].astype(bool)
    first = np.r_[True, silo[1:] != silo[:-1]]
    dRc = np.where(first, np.nan, Rc - np.r_[np.nan, Rc[:-1]])
    keep = resolved & np.isfinite(dRc) & (dRc > 0)
    ax.loglog(dRc[keep], delta[keep], ".", ms=2, alpha=0.5)
    ax.set_xlabel(r"$\delta R_c$ since the silo's previous breakpoint")
    ax.set_ylabel(r"$\Delta$")
    ax.set_title(f"L = {corr[-1][0]:g}: rank correlation {pm(corr[-1][1], corr[-1][2])}", fontsize=9)
    figure = report.save(fig, "delta_vs_dRc")
    ok = [agrees(r, e, 0.0) for _, r, e, _ in corr]
    where = ", ".join(f"L = {L:g}" for (L, *_), o in zip(corr, ok) if o)
    details = ("Spearman rank correlation between each rearrangement's Δ and the step of R_c since the silo's "
               "previous breakpoint (errors by jackknife over groups of silos); uncorrelated when within "
               f"{AGREE:g} errors of 0.\n\n" + table(["L", "rank correlation"], [[f"{L:g}", pm(r, e)] for L, r, e, _ in corr]))
    report.claim(5, "Δ is not correlated with the change of R_c", "rank correlation of Δ and δR_c",
                 f"L = {Ls[0]}–{Ls[-1]}", ", ".join(f"L = {L:g}: {pm(r, e)}" for L, r, e, _ in corr),
                 verdict(ok, where), figure, details)


def scan_points(rows, key):
    """(grid value, scan value, point data) for every scan value of every campaign point."""
    out = []
    for point, s, d in rows:
        values = d[f"scan/{s['scan_over']}"]
        per_value = [name for name in d if name.startswith("scan/") and name != "scan/alpha" and len(d[name]) == len(values)]
        for i, v in enumerate(values):
            out.append((float(value_of(point, key)), float(v), {name[5:]: d[name][i] for name in per_value}, d["scan/alpha"]))
    return out


def decreasing(values, errors):
    """Non-increasing within errors: no step up by more than AGREE errors
    (+inf: alpha_c above the grid, -inf: below it; both without error)."""
    for (a, ea), (b, eb) in zip(zip(values, errors), zip(values[1:], errors[1:])):
        with np.errstate(invalid="ignore"):
            rise = b - a  # NaN between two equal infinities
        if rise > AGREE * np.hypot(np.nan_to_num(ea), np.nan_to_num(eb)):
            return False
    return True


def alpha_c_or_inf(point):
    """alpha_c; +inf where pi stays below p/(1+p) on the whole grid (slipping
    at every alpha), -inf where it stays above (sticking at every alpha)."""
    a = float(point["alpha_c"])
    if not np.isfinite(a):
        why = str(point["reason"]).split(";")[0]
        return np.inf if "stays below" in why else -np.inf if "stays above" in why else a
    return a


def phase_cell(v, alpha_min):
    if v[0] == np.inf:
        return "slipping at every α"
    if v[0] == -np.inf:
        return f"sticking at every α ≥ {alpha_min:g}"
    return f"{pm(v[0], v[1])} / {pm(v[2], v[3])}"


def cell_of(rows, keys=("L", "R_c")):
    """'L = 20, R_c = 0.5': the piston cell of a campaign's first point."""
    spec = specs.spec_dict(rows[0][0].spec)
    named = {"L": spec["lattice"]["L"], "b": spec["lattice"].get("b"), "R_c": spec["arching"].get("R_c")}
    return ", ".join(f"{k} = {named[k]:g}" for k in keys)


def claim_phases(report, brows, rrows, plt):
    pts = scan_points(brows, "lattice.b")
    bs = sorted({b for b, *_ in pts})
    ps = sorted({p for _, p, *_ in pts})
    A = {(b, p): (alpha_c_or_inf(d), float(d["alpha_c_err"]), float(d["alpha_c_dynamics"]), float(d["alpha_c_dynamics_err"]))
         for b, p, d, _ in pts}
    rpts = scan_points(rrows, "piston.p")
    R = {(p, r): (alpha_c_or_inf(d), float(d["alpha_c_err"]), float(d["alpha_c_dynamics"]), float(d["alpha_c_dynamics_err"]))
         for p, r, d, _ in rpts}
    rps, rcs = sorted({p for p, *_ in rpts}), sorted({r for _, r, *_ in rpts})
    alpha_min, alpha_max = float(pts[0][3][0]), float(pts[0][3][-1])
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    for ax, xs, curves, xlabel in ((axes[0], bs, [(f"p = {p:g}", [A[(b, p)] for b in bs]) for p in ps], "$b = H / 2L$"),
                                   (axes[1], ps, [(f"b = {b:g}", [A[(b, p)] for p in ps]) for b in bs], "$p$"),
                                   (axes[2], rcs, [(f"p = {p:g}", [R[(p, r)] for r in rcs]) for p in rps], "$R_c$")):
        for label, vals in curves:
            a = np.array([v[0] for v in vals])
            line = ax.errorbar(xs, np.where(np.isfinite(a), a, np.nan), yerr=[v[1] for v in vals], fmt="o-", ms=3,
                               capsize=2, label=label)[0]
            ax.errorbar(xs, [v[2] for v in vals], yerr=[v[3] for v in vals], fmt="s", ms=4, mfc="none", capsize=2,
                        color=line.get_color())
            for sign, y, marker in ((1, 1.02, "v"), (-1, alpha_min - 0.02, "^")):
                beyond = [x for x, v in zip(xs, a) if v == sign * np.inf]
                if beyond:
                    ax.plot(beyond, [y] * len(beyond), marker, color=line.get_color())
        ax.set_xlabel(xlabel)
        ax.set_ylabel(r"$\alpha_c$")
        ax.legend(fontsize=7)
    fig.suptitle(r"$\alpha_c$ from $\pi(\alpha_c) = p/(1+p)$ (o) and from the drift of $F$ (□); ▼: slipping at "
                 f"every α ≤ 1, ▲: sticking at every α ≥ {alpha_min:g}. Slipping below the line, sticking above.",
                 fontsize=9)
    figure = report.save(fig, "phase_diagram")

    def cell(v):
        return phase_cell(v, alpha_min)

    b_ok = [decreasing([A[(b, p)][0] for b in bs], [A[(b, p)][1] for b in bs]) for p in ps]
    p_ok = [decreasing([A[(b, p)][0] for p in ps][::-1], [A[(b, p)][1] for p in ps][::-1]) for b in bs]
    two_ways = [agrees(v[0] - v[2], np.hypot(v[1], v[3]), 0.0) for v in list(A.values()) + list(R.values()) if np.isfinite(v[0]) and np.isfinite(v[2])]
    slipping_small_b = [np.isinf(A[(bs[0], p)][0]) or A[(bs[0], p)][0] > A[(bs[-1], p)][0] for p in ps]
    details = ("α_c from the jam probability of fresh configurations, π(α_c) = p/(1+p), and from the zero of the "
               f"drift of F in the dynamics (first / second number in each cell); {cell_of(brows)}, α searched on "
               f"[{alpha_min:g}, {alpha_max:g}] (campaigns `scan_b_p`, `scan_rc`). The two estimates agree within {AGREE:g} errors at "
               f"{sum(two_ways)} of {len(two_ways)} points. Below α_c the cell is in the slipping phase, above it in the "
               "sticking phase; 'slipping at every α' means π stays below p/(1+p) up to α = 1, 'sticking at every "
               "α' that it stays above it down to the grid's lowest α.\n\n"
               + table(["b"] + [f"p = {p:g}" for p in ps], [[f"{b:g}"] + [cell(A[(b, p)]) for p in ps] for b in bs])
               + f"\n\nα_c against R_c ({cell_of(rrows, ('L', 'b'))}):\n\n"
               + table(["R_c"] + [f"p = {p:g}" for p in rps], [[f"{r:g}"] + [cell(R[(p, r)]) for p in rps] for r in rcs]))
    trend_b = verdict([a and b for a, b in zip(b_ok, slipping_small_b)], "p = " + ", ".join(f"{p:g}" for p, o in zip(ps, b_ok) if o))
    report.claim("6a", "Slipping phase for small b, sticking for large b", "α_c against b (per p)",
                 f"b = {bs[0]:g}–{bs[-1]:g}, p = {', '.join(f'{p:g}' for p in ps)}, {cell_of(brows)}",
                 "; ".join(f"p = {p:g}: " + ", ".join(cell(A[(b, p)]).split(" / ")[0] for b in bs) for p in ps),
                 trend_b, figure, details)
    report.claim("6b", "Slipping for small α, sticking for large; the critical line α_c(p) rises with p",
                 "α_c against p (per b)", f"p = {', '.join(f'{p:g}' for p in ps)}",
                 "; ".join(f"b = {b:g}: " + ", ".join(cell(A[(b, p)]).split(" / ")[0] for p in ps) for b in bs),
                 verdict(p_ok, "b = " + ", ".join(f"{b:g}" for b, o in zip(bs, p_ok) if o)), figure,
                 "See 6a: the same scans, read along p at each b (α_c non-decreasing in p within errors).")
    finite = [(p, r) for (p, r), v in R.items() if np.isfinite(v[0])]
    slope = {p: fit_line([r for (q, r) in finite if q == p], [R[(p, r)][0] for (q, r) in finite if q == p],
                         [R[(p, r)][1] for (q, r) in finite if q == p]) for p in rps}
    report.claim("6c", "Slipping for small α, sticking for large, at every R_c", f"α_c(R_c) at fixed p, {cell_of(rrows, ('L', 'b'))}",
                 f"R_c = {rcs[0]:g}–{rcs[-1]:g}",
                 "; ".join(f"p = {p:g}: dα_c/dR_c = {pm(*slope[p])}" for p in rps),
                 verdict([np.isfinite(R[k][0]) for k in R], "; ".join(
                     f"p = {p:g}: R_c = {ranges(rcs, [np.isfinite(R[(p, r)][0]) for r in rcs])}" for p in rps)), figure,
                 "See 6a for the table. The slope is a weighted straight-line fit of α_c against R_c at each p "
                 "(where α_c exists): the critical line rises with R_c, and at large R_c (fewer slips, fewer arches "
                 "to jam the cell) it slips at every α. The verdict says where a critical point exists inside α ≤ 1.")
    return pts


def fit_line(x, y, err):
    """Slope of a weighted straight line and its error (NaN with fewer than 3 points)."""
    x, y, err = map(np.asarray, (x, y, err))
    if x.size < 3:
        return np.nan, np.nan
    A = np.stack([np.ones(x.size), x], axis=1) / err[:, None]
    cov = np.linalg.pinv(A.T @ A)
    return float((cov @ A.T @ (y / err))[1]), float(np.sqrt(cov[1, 1]))


def claim_critical(report, pts, brows, plt):
    from sam_cli import plots

    entries = [(b, p, d) for b, p, d, _ in pts if np.isfinite(float(d["alpha_c"]))]
    shown = min(brows, key=lambda r: abs(float(value_of(r[0], "lattice.b")) - 0.75))[0]  # the figures' scans
    for number, statement, quantity, key, target in (
            (7, "P(τ) ~ τ^-3/2 just below α_c", "exponent of P(τ) at the grid α just below α_c", "tau_exponent", 1.5),
            (8, "<τ> ~ 1/(α_c - α)", "x in <τ> ~ (α_c - α)^-x, points within 0.1 of α_c", "tau_mean_exponent", 1.0),
            (9, "<s> ~ α - α_c above α_c", "y in <s> ~ (α - α_c)^y, points within 0.1 of α_c", "slope_exponent", 1.0)):
        vals = [(b, p, float(d[key]), float(d[f"{key}_err"])) for b, p, d in entries]
        ok = [agrees(v, e, target) for *_, v, e in vals]
        measured = [np.isfinite(v) and np.isfinite(e) for *_, v, e in vals]
        where = ", ".join(f"(b = {b:g}, p = {p:g})" for (b, p, *_), o in zip(vals, ok) if o)
        mean, mean_err, chi2 = weighted_mean([v for *_, v, _ in vals], [e for *_, e in vals])
        combined = (f"weighted mean {pm(mean, mean_err)} ({abs(mean - target) / mean_err:.1f} errors from "
                    f"{target:g}; χ²/dof {chi2:.2g})")
        dof = sum(measured) - 1
        if dof >= 1 and chi2 <= 1 + AGREE * np.sqrt(2 / dof):  # the cases agree with one value: judge that value
            said = "holds" if agrees(mean, mean_err, target) else (
                f"does not hold: the cases agree with one another, and their {combined}")
        else:
            said = verdict(ok, where, measured)
        extra = ""
        if key == "tau_exponent":
            extra = ("τ is fitted by discrete maximum likelihood on [tau_fit_min, a tenth of the median run length] "
                     "(a power law with an explicit cutoff, normalised on that window).\n\n")
        rows = [[f"{b:g}", f"{p:g}", f"{float(d['alpha_c']):.4f}", pm(v, e)] for (b, p, v, e), (_, _, d) in zip(vals, entries)]
        details = (extra + f"Campaign `scan_b_p` ({cell_of(brows)}; α grid step {_step(pts):.3g}). The paper's value is "
                   f"{target:g}; agreement means within {AGREE:g} errors"
                   f"{'' if key == 'tau_exponent' else ' (with that of α_c propagated)'}. A critical "
                   "exponent is the same at every (b, p) if the paper is right, so the cases are also combined: "
                   f"{combined} (cases treated as independent; a case without an error is left out). Where the "
                   f"cases agree with one another (χ²/dof within {AGREE:g} of its spread, 1 ± √(2/dof)) the verdict "
                   f"is on their weighted mean, otherwise case by case. The figure shows the scans at b = "
                   f"{value_of(shown, 'lattice.b'):g}.\n\n" + table(["b", "p", "α_c", key], rows))
        report.claim(number, statement, quantity, f"{cell_of(brows)}, b and p of 6a where α_c exists",
                     ("; ".join(f"(b = {b:g}, p = {p:g}): {pm(v, e)}" for b, p, v, e in vals) + f"; {combined}")
                     if vals else "no α_c found", said, "critical" if number > 7 else "P_tau_critical", details)
    for name, fig in plots.figures(shown.path):
        if name in ("critical", "P_tau_critical"):
            report.save(fig, name)
        else:
            plt.close(fig)


def weighted_mean(values, errors):
    """Inverse-variance mean, its error and the chi^2 per degree of freedom of the values about it."""
    v, e = np.asarray(values, dtype=float), np.asarray(errors, dtype=float)
    ok = np.isfinite(v) & np.isfinite(e) & (e > 0)
    if not ok.any():
        return np.nan, np.nan, np.nan
    w = 1 / e[ok] ** 2
    mean = float(w @ v[ok] / w.sum())
    chi2 = float(w @ (v[ok] - mean) ** 2 / (ok.sum() - 1)) if ok.sum() > 1 else np.nan
    return mean, float(1 / np.sqrt(w.sum())), chi2


def _step(pts):
    alphas = pts[0][3]
    return float(alphas[1] - alphas[0])


def figures_of_fields(report, at, Rcs, plt):
    """The stress-path network at three R_c (L = 20, or the narrowest), and P(W) there."""
    from sam_cli.experiments.silo import draw_network

    L = 20.0 if any(k[1] == 20.0 for k in at) else min(k[1] for k in at)
    chosen = sorted({min(Rcs), min(Rcs, key=lambda r: abs(r - 0.5)), max(Rcs)})
    fig, axes = plt.subplots(1, len(chosen), figsize=(3.2 * len(chosen), 9))
    for ax, r in zip(np.atleast_1d(axes), chosen):
        d = at[(r, L)][1]
        draw_network(ax, d["fields/w"][0], d["fields/q"][0])
        ax.set_title(f"R_c = {r:g}" + (" (no slip: q-model)" if r >= 1 else ""), fontsize=9)
    np.atleast_1d(axes)[0].set_ylabel("depth $n$")
    report.save(fig, "network")
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for r in chosen:
        s, d = at[(r, L)]
        edges, counts = d["hist/W/edges"], d["hist/W/counts"]
        ax.stairs(counts / (counts.sum() * np.diff(edges)), edges, label=f"R_c = {r:g}: std/mean {s['W_relstd']:.3f}")
    ax.set_xlabel(r"$W / \langle W \rangle$")
    ax.set_ylabel("$P(W)$")
    ax.set_title(f"L = {L:g}, b = {depth(d) / (2 * L):g}", fontsize=9)
    ax.legend(fontsize=8)
    report.save(fig, "P_W")


def figure_traces(report, rows, plt):
    fig, axes = plt.subplots(1, len(rows), figsize=(5.5 * len(rows), 3.8))
    for ax, (point, s, d) in zip(np.atleast_1d(axes), rows):
        t, F = d["traces/t"], d["traces/F"]
        for r in range(F.shape[0]):
            ax.plot(t[r], F[r], lw=0.6)
        ax.set_title(f"α = {value_of(point, 'piston.alpha'):g}: {s['phase']} (π = {pm(s['pi'], s['pi_err'])})", fontsize=9)
        ax.set_xlabel("$t$ ($dt$)")
        ax.set_ylabel("$F$ ($dF$)")
    report.save(fig, "F_t")


# ---------------------------------------------------------------- the report

def write_report(report, path, quick, seconds, computed, threads, plans):
    head = f"""# Which of the paper's statements the model reproduces

Written by `python benchmarks/paper_claims.py{' --quick' if quick else ''}` (sam {__version__},
{datetime.date.today().isoformat()}). The campaigns took {computed / 60:.1f} min of computation on {threads}
threads (the sum of their points' wall times, as their files record them); this run of the script
took {seconds:.0f} s (it reads the points already done instead of running them again).
{'**A --quick report: reduced campaigns, not the measurement of record.**' if quick else ''}
Every number comes from the campaigns of `configs/paper/` ({', '.join(f'`{p.source.name}`' for p in plans)});
their results files, each with its resolved spec and provenance, are under
`{'OUT/results' if quick else 'results/paper'}/`. The statements are those of Claudin & Bouchaud's
scalar arching model (docs/model.md describes the model as `sam` simulates it).

How the verdicts are made, fixed before looking at the numbers:
- A measured value agrees with the paper's when it lies within {AGREE:g} standard errors of it.
  "holds" means it agrees in every case measured, "holds only where ..." names the cases where it
  does, "does not hold" means it agrees in none. The fit ranges are those stated in each section;
  none was moved after seeing a result.
- "About 20 %" is read as 20 % ± 2 % (the value itself, whose errors are ~0.1 %).
- A critical exponent (claims 7 to 9) is the same at every (b, p) if the paper is right: where the
  cases agree with one another, the verdict is on their weighted mean; otherwise case by case.
- Tails (claim 2) are tested the Clauset, Shalizi and Newman way on each point's binned counts: the
  lower end of the power-law window by the KS distance, and Vuong's likelihood-ratio test of that
  power law against an exponential on the same window. `sam` extends its own fitters
  (`sam_cli.estimators.compare_tails`, and the discrete truncated fit of τ) rather than depend on
  the `powerlaw` package: that package needs the raw samples, while `sam` accumulates w(i, H) in
  histograms inside the kernel's pass (keeping every bottom weight would cost memory and time for
  nothing else); its discrete fits have no upper cutoff, which the finite runs of the piston need;
  and it would add scipy and mpmath to the dependencies fixed by the users. The same estimators
  are unit-tested on samples of known laws (tests/test_estimators.py).

## Summary

"""
    summary = table(["#", "statement", "quantity", "parameters", "value", "verdict", "figure"], report.rows)
    kinds = {"holds": [], "holds only": [], "does not hold": []}
    for row in report.rows:
        said = row[5].strip("*")
        kinds["holds only" if said.startswith("holds only") else "holds" if said == "holds" else "does not hold"].append(row[0])
    summary += ("\n\nIn short: " + "; ".join(f"{name}: {', '.join(map(str, numbers))}" for name, numbers in kinds.items()
                                            if numbers) + ".")
    text = head + summary + "\n\n## The claims in detail\n\n" + "\n".join(report.sections) + "\n## Figures\n\n" + "\n".join(
        f"![{p.stem}](paper-claims/{p.name})" for p in sorted(report.figures.glob("*.png"))) + "\n"
    store.atomic_text(path, text)
    return summary


def update_readme(summary):
    readme = ROOT / "README.md"
    text = readme.read_text()
    block = f"{README_BEGIN}\n{summary.replace('](paper-claims/', '](docs/paper-claims/')}\n{README_END}"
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
    plans = [prepare(name, args.quick, out) for name in CAMPAIGNS]
    rows, computed = {}, 0.0
    for plan in plans:
        print(f"campaign {plan.source.name}: {len(plan.points)} points", flush=True)
        rows[plan.source.stem], seconds = run_campaign(plan)
        computed += seconds
    report = Report(out, out / "paper-claims")
    at, Rcs, Ls = claim_relstd(report, rows["silo_rc_L"], plt)
    claim_tail(report, at, Rcs, Ls, plt)
    claim_janssen(report, at, Rcs, Ls, rows["janssen_qmodel"], plt)
    claim_delta(report, rows["sweep_L"], plt)
    pts = claim_phases(report, rows["scan_b_p"], rows["scan_rc"], plt)
    claim_critical(report, pts, rows["scan_b_p"], plt)
    figures_of_fields(report, at, Rcs, plt)
    figure_traces(report, rows["traces"], plt)
    summary = write_report(report, out / "paper-claims.md", args.quick, time.perf_counter() - began, computed,
                           api.set_threads(None), plans)
    if not args.quick:
        update_readme(summary)
    print(f"wrote {out / 'paper-claims.md'} and {len(list(report.figures.glob('*.png')))} figures "
          f"in {time.perf_counter() - began:.0f} s")


if __name__ == "__main__":
    main()
