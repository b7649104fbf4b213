"""The phase statements: P5, P6, B4, B5 (the phase diagram and its critical curves) and P12 (irregular
stick-slip)."""

import math

import numpy as np

from sam_cli import spec as specs
from sam_cli.limits import P_MIN, SIGMAS, agrees, bound_verdict, chi2_sf, total, verdict_over
from benchmarks.claims.common import Claim, pm, pm2, ranges, table, value_of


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


def measure_irregular(rows, plans=None, quick=False):
    """P12: sticks and slips alternate irregularly (§1, §3): the stick durations and slip sizes of the F(t)
    traces have the broad, geometric laws of the two-state chain, not a period."""
    cells, cvs = [], []
    for point, s, d in rows["traces"]:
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
    return dict(cells=cells, cvs=cvs, first=cvs[0] if cvs else (np.nan, "", np.nan, np.nan))


def judge_irregular(m):
    """Irregular: every coefficient of variation above 1/2 (a periodic motion has 0) by SIGMAS sigma."""
    cvs = m["cvs"]
    return dict(word=verdict_over({f"α = {alpha:g}, {name}": bound_verdict(cv, err, 0.0, 0.5, "above")
                                   for alpha, name, cv, err in cvs}) if cvs else "undecided: too few runs")


def write_irregular(m, words, figure):
    cells, word, first = m["cells"], words["word"], m["first"]
    return Claim(
        "P12", "The stick-slip motion is irregular: sticks and slips alternate without a period.",
        "§1 (Introduction), the stick-slip experiments; §3 (Stick-slip motion), the piston's F(t)",
        "Sticks and slips alternate irregularly", f"coefficient of variation of the {first[1]} at α = {first[0]:g}",
        first[2], first[3], 0.0, None, word, ["traces"], figure,
        "As P5: the F(t) traces.",
        "From the F(t) traces of campaign `traces` (every step kept; the runs cut by a trace's ends left out): the "
        "lengths of the runs of sticks (F up a step at a time) and of slips (F down), their mean against the "
        "two-state chain's away from F = 0 (1/(p(1 - π)) and 1/π, from the measured π; in the slipping phase the "
        "boundary F = 0 cuts the runs, so the means are shorter) and their coefficient of variation, 0 for a "
        "periodic motion and sqrt(1 - 1/mean) for geometric laws. \"Irregular\" is read as a "
        f"coefficient of variation above 1/2 by {SIGMAS:g} σ for both, at both α.\n\n"
        + table(["α", "runs of", "number", "mean", "chain's mean", "CV"], cells))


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
    """Whether the values (alpha_c, stat, syst) never move against `sign` (-1: non-increasing):
    no step against it is beyond SIGMAS total errors (sam_cli.limits.bound_verdict), and none
    against it has an error that was not measured; infinities order as numbers (two equal
    infinities make no step)."""
    for (a, ea, sa), (b, eb, sb) in zip(values, values[1:]):
        with np.errstate(invalid="ignore"):
            step = (b - a) * sign
        if step == -np.inf:
            return False
        if np.isfinite(step):
            word = bound_verdict(step, total(ea, sa), total(eb, sb), 0.0, "above")
            if word == "contradicted" or (step < 0 and "not measured" in word):
                return False
    return True


def fit_line(x, y, err):
    """Slope of a weighted straight line, its error and the line's chi^2 and degrees of freedom (NaN with
    fewer than 3 points)."""
    x, y, err = map(np.asarray, (x, y, err))
    if x.size < 3:
        return np.nan, np.nan, np.nan, 0
    w = 1 / err ** 2
    sw, sx, sy, sxx, sxy = w.sum(), (w * x).sum(), (w * y).sum(), (w * x * x).sum(), (w * x * y).sum()
    det = sw * sxx - sx * sx
    slope = (sw * sxy - sx * sy) / det
    chi2 = float((w * (y - (sy - slope * sx) / sw - slope * x) ** 2).sum())
    return float(slope), float(math.sqrt(sw / det)), chi2, int(x.size - 2)


def slope_of(xs, cells, log=False):
    """dalpha_c/dx (dalpha_c/d ln x with `log`) over the finite cells, stat from the fit, syst: the same slope
    of the drift's zeros; and the line's (chi^2, dof)."""
    pts = [(math.log(x) if log else x, c) for x, c in zip(xs, cells) if np.isfinite(alpha_c_of(c)[0])]
    if len(pts) < 3:
        return (np.nan, np.nan, np.nan), (np.nan, 0)
    a = [alpha_c_of(c) for _, c in pts]
    slope, err, chi2, dof = fit_line([x for x, _ in pts], [v[0] for v in a], [v[1] for v in a])
    dyn = [(x, float(c["alpha_c_dynamics"]), float(c["alpha_c_dynamics_err"])) for x, c in pts]
    other = fit_line(*zip(*dyn))[0] if all(np.isfinite(v) for _, v, _ in dyn) else np.nan
    return (slope, err, abs(other - slope) if np.isfinite(other) else np.nan), (chi2, dof)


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


CELL = ("alpha_c", "alpha_c_err", "alpha_c_dynamics", "alpha_c_dynamics_err", "reason")  # what the phase statements read


def measure_phases(rows, plans=None, quick=False):
    """The cells of the two scans (`scan_b_p`, `scan_rc`), their alpha_c, and the F(t) traces that P5, P6, B4
    and B5 read (numbers only; judge_phases gives the words)."""
    brows, rrows, trows = rows["scan_b_p"], rows["scan_rc"], rows["traces"]
    A, R = ({k: {n: c[n] for n in CELL} for k, c in scan_cells(r, key).items()}
            for r, key in ((brows, "lattice.b"), (rrows, "piston.p")))
    bs, ps = sorted({b for b, _ in A}), sorted({p for _, p in A})
    rps, rcs = sorted({p for p, _ in R}), sorted({r for _, r in R})
    spec, tspec = specs.spec_dict(brows[0][0].spec), specs.spec_dict(trows[0][0].spec)
    alpha_min = float(scan_cells(brows[:1], "lattice.b")[next(iter(A))]["alphas"][0]) if A else np.nan
    b0, p0 = min(bs, key=lambda b: abs(b - 0.75)), max(ps)
    # the traces at every tenth step: the figure's F(t)
    traces = [(float(value_of(point, "piston.alpha")), s["phase"], d["traces/t"][0][::10], d["traces/F"][0][::10])
              for point, s, d in trows if d["traces/F"].shape[0] <= 4]
    m = dict(A=A, R=R, bs=bs, ps=ps, rps=rps, rcs=rcs, alpha_min=alpha_min, L=spec["lattice"]["L"],
             Rc0=spec["arching"]["R_c"], b0=b0, p0=p0, traces=traces, trace_b=tspec["lattice"]["b"],
             trace_p=tspec["piston"]["p"])
    m["P5"] = dict(slope=slope_of(bs, [A[(b, p0)] for b in bs])[0])
    m["P6"] = dict(value=alpha_c_of(A[(b0, p0)]))
    # alpha_c(p) is concave: a line in p is refused by its chi^2 where a line in ln p is not; the slope quoted
    # is the one in ln p
    line, line_fit = slope_of(ps, [A[(b0, p)] for p in ps])
    log_line, log_fit = slope_of(ps, [A[(b0, p)] for p in ps], log=True)
    m["B4"] = dict(line=line, line_fit=line_fit, log_line=log_line, log_fit=log_fit)
    m["B5"] = dict(slopes={p: slope_of(rcs, [R[(p, r)] for r in rcs])[0] for p in rps})
    return m


def judge_phases(m):
    """The words of P5, P6, B4 and B5 (sam_cli.limits: monotone by bound_verdict, agreement of the two
    estimators by agrees)."""
    A, R, bs, ps, rps, rcs, b0 = (m[k] for k in ("A", "R", "bs", "ps", "rps", "rcs", "b0"))
    # P5: alpha_c falls with b at every p; the smallest b slips
    by_b = {p: [alpha_c_of(A[(b, p)]) for b in bs] for p in ps}
    ok_b = {p: monotone(by_b[p], -1) and by_b[p][0][0] > by_b[p][-1][0] for p in ps}
    P5 = "holds" if all(ok_b.values()) else (
        "holds only where p = " + ", ".join(f"{p:g}" for p in ps if ok_b[p]) if any(ok_b.values()) else "contradicted")
    # P6: the critical curves alpha_c(p) and alpha_c(R_c) at fixed b
    # the two estimators agree where both have a value and an error (an error not measured tells nothing)
    two = [agrees(alpha_c_of(c)[0], alpha_c_of(c)[1], float(c["alpha_c_dynamics_err"]), float(c["alpha_c_dynamics"]))
           for c in list(A.values()) + list(R.values()) if np.isfinite(alpha_c_of(c)[0]) and np.isfinite(float(c["alpha_c_dynamics"]))
           and np.isfinite(alpha_c_of(c)[1]) and np.isfinite(float(c["alpha_c_dynamics_err"]))]
    # a cell whose pi never crosses p/(1+p) on the grid has its alpha_c outside the measured range
    # (beyond alpha = 1, or below alpha_min): not a failure of the statement, which is about the curves
    every = [alpha_c_of(A[(b0, p)])[0] for p in ps] + [alpha_c_of(R[(p, r)])[0] for p in rps for r in rcs]
    unknown, outside = [v for v in every if np.isnan(v)], [v for v in every if np.isinf(v)]
    beyond = (f"; at {len(outside)} of the {len(every)} cells of the two curves at b = {b0:g} (α_c(p): {len(ps)}, "
              f"α_c(R_c): {len(rps) * len(rcs)}) α_c lies outside the measured α range (the cell slips at every α ≤ 1 "
              "or sticks at every α of the grid): not a failure, the curve is beyond the scan" if outside else "")
    if not unknown and all(two):
        P6 = "holds" + (f" (within the measured α range{beyond})" if outside else "")
    elif not unknown:
        P6 = (f"holds only where the two estimators of α_c agree ({sum(two)} of the {len(two)} cells of both scans "
              f"where both have a value){beyond}")
    else:
        P6 = f"undecided: {len(unknown)} cells without an α_c for another reason{beyond}"
    ok_p = {b: monotone([alpha_c_of(A[(b, p)]) for p in ps], +1) for b in bs}
    ok_r = {p: monotone([alpha_c_of(R[(p, r)]) for r in rcs], +1) for p in rps}
    return dict(P5=dict(word=P5), P6=dict(word=P6, agree=sum(two), of=len(two)),
                B4=dict(word=_where(ok_p, "b")), B5=dict(word=_where(ok_r, "p")))


def _where(ok, name):
    """holds at every value, holds only where it does, contradicted at none."""
    if all(ok.values()):
        return "holds"
    held = [v for v, good in ok.items() if good]
    return f"holds only where {name} = " + ", ".join(f"{v:g}" for v in held) if held else "contradicted"


def draw_phases(plt, m):
    """{figure name: figure} of P5, P6, B4 and B5."""
    A, R, bs, ps, rps, rcs, alpha_min, b0 = (m[k] for k in ("A", "R", "bs", "ps", "rps", "rcs", "alpha_min", "b0"))
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    draw_alpha_c(ax, bs, [(f"p = {p:g}", [A[(b, p)] for b in bs]) for p in ps], alpha_min, "$b = H / 2L$")
    ax.set_title(f"L = {m['L']:g}, R_c = {m['Rc0']:g}", fontsize=9)
    for alpha, phase, t, F in m["traces"]:
        ax2.plot(t, F, lw=0.7, label=f"α = {alpha:g}: {phase}")
    ax2.set_xlabel("$t$ ($dt$)")
    ax2.set_ylabel("$F$ ($dF$)")
    ax2.set_yscale("symlog", linthresh=10)
    ax2.legend(fontsize=7)
    ax2.set_title(f"F(t), b = {m['trace_b']:g}, p = {m['trace_p']:g}", fontsize=9)
    figures = {"P5_phases_b": fig}
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    draw_alpha_c(ax, ps, [(f"b = {b0:g}", [A[(b0, p)] for p in ps])], alpha_min, "$p$")
    draw_alpha_c(ax2, rcs, [(f"p = {p:g}", [R[(p, r)] for r in rcs]) for p in rps], alpha_min, "$R_c$")
    ax.set_title(f"b = {b0:g}, R_c = {m['Rc0']:g}", fontsize=9)
    ax2.set_title(f"b = {b0:g}", fontsize=9)
    figures["P6_critical_curves"] = fig
    fig, ax = plt.subplots(figsize=(5.5, 4))
    draw_alpha_c(ax, ps, [(f"b = {b:g}", [A[(b, p)] for p in ps]) for b in bs], alpha_min, "$p$")
    slope = m["B4"]["log_line"][0]
    pts = [(math.log(p), *alpha_c_of(A[(b0, p)])[:2]) for p in ps if np.isfinite(alpha_c_of(A[(b0, p)])[0])]
    if len(pts) >= 3 and np.isfinite(slope):  # the line in ln p whose slope is quoted
        x, y, e = (np.array(v) for v in zip(*pts))
        w = 1 / e ** 2
        grid = np.linspace(x.min(), x.max(), 50)
        ax.plot(np.exp(grid), np.sum(w * (y - slope * x)) / w.sum() + slope * grid, "--", color="k", lw=1.2,
                label=f"b = {b0:g}: a line in ln p", zorder=0)
        ax.legend(fontsize=7)
    ax.set_xscale("log")
    ax.set_xticks(ps, [f"{p:g}" for p in ps])
    ax.xaxis.set_minor_formatter(plt.NullFormatter())
    figures["B4_alpha_c_p"] = fig
    fig, ax = plt.subplots(figsize=(5.5, 4))
    draw_alpha_c(ax, rcs, [(f"p = {p:g}", [R[(p, r)] for r in rcs]) for p in rps], alpha_min, "$R_c$")
    for p in rps:
        slope = m["B5"]["slopes"][p][0]
        pts = [(r, *alpha_c_of(R[(p, r)])[:2]) for r in rcs if np.isfinite(alpha_c_of(R[(p, r)])[0])]
        if len(pts) >= 3 and np.isfinite(slope):
            x, y, e = (np.array(v) for v in zip(*pts))
            w = 1 / e ** 2
            ax.plot(x, np.sum(w * (y - slope * x)) / w.sum() + slope * x, ":", color="0.4", lw=0.8)
    figures["B5_alpha_c_Rc"] = fig
    return figures


def write_phases(m, words, ident):
    """The Claim `ident` of P5, P6, B4 and B5 (words: judge_phases')."""
    A, R, bs, ps, rps, rcs, alpha_min, b0, p0 = (m[k] for k in ("A", "R", "bs", "ps", "rps", "rcs", "alpha_min", "b0", "p0"))
    L, Rc0 = m["L"], m["Rc0"]
    cells = [[f"{b:g}"] + [phase_cell(alpha_c_of(A[(b, p)]), alpha_min) for p in ps] for b in bs]
    rcells = [[f"{r:g}"] + [phase_cell(alpha_c_of(R[(p, r)]), alpha_min) for p in rps] for r in rcs]
    slopes = m["B5"]["slopes"]
    claims = [Claim(
        "P5", "For small aspect ratio b or small jamming ability α of the walls the piston keeps slipping "
        "(F keeps returning to zero); for large b and α it sticks (F grows).",
        "§3 (Stick-slip motion), paragraph on the two phases", "Slipping for small b or α, sticking for large",
        f"dα_c/db at p = {p0:g}", *m["P5"]["slope"], None, words["P5"]["word"], ["scan_b_p", "traces"], "P5_phases_b",
        f"Left: the critical jamming ability α_c against b at each p ({PHASE_NOTE}) Right: one run's F(t) at "
        "α below and above α_c (symmetric-log axis): F returns to 0 again and again in the slipping phase and "
        "grows in the sticking one.",
        f"Campaign `scan_b_p` (L = {L:g}, R_c = {Rc0:g}, α on [{alpha_min:g}, 1]). Cells below α_c slip and cells "
        "above stick by the definition of α_c, so the statement is that α_c falls as b grows and that small b "
        f"slips at every α: checked at each p (no rise beyond {SIGMAS:g} total errors; systematic error of α_c: "
        "the difference between its two estimators). The decisive value is the slope of α_c against b at "
        f"p = {p0:g} (weighted line; systematic: the same slope of the drift's zeros).\n\n"
        + table(["b"] + [f"p = {p:g}" for p in ps], cells)), Claim(
        "P6", "At fixed b, critical curves α_c(p) and α_c(R_c) separate the slipping phase from the sticking one.",
        "§3 (Stick-slip motion), paragraph on the two phases", "Critical curves α_c(p), α_c(R_c) at fixed b",
        f"α_c at b = {b0:g}, p = {p0:g}, R_c = {Rc0:g}", *m["P6"]["value"], None, words["P6"]["word"],
        ["scan_b_p", "scan_rc"], "P6_critical_curves",
        f"The critical curves at b = {b0:g}: α_c against p (left) and against R_c at three p (right). {PHASE_NOTE}",
        f"Campaigns `scan_b_p` and `scan_rc` (L = {L:g}). A critical curve exists where π crosses p/(1+p) inside "
        f"α ≤ 1; that it separates the phases is checked by the second estimator, the zero of the drift of F in the "
        f"dynamics: the two agree within {SIGMAS:g} total errors at {words['P6']['agree']} of the {words['P6']['of']} cells of "
        "both scans (every b, p and R_c) where both have a value. The "
        "decisive value is α_c of the shipped cell from π (systematic error: the distance to the drift's zero).\n\n"
        f"α_c against R_c (b = {b0:g}):\n\n" + table(["R_c"] + [f"p = {p:g}" for p in rps], rcells)), Claim(
        "B4", None, "none: §3 names the curves α_c(p), not their direction", "α_c rises with p",
        f"dα_c/d ln p at b = {b0:g}", *m["B4"]["log_line"], None, words["B4"]["word"], ["scan_b_p"], "B4_alpha_c_p",
        f"α_c against p at every b. {PHASE_NOTE}",
        f"α_c non-decreasing in p within {SIGMAS:g} total errors at each b (cells that slip or stick everywhere "
        f"order as ±∞). " + (
            f"At b = {b0:g} a straight line in p has χ² = {m['B4']['line_fit'][0]:.3g} on {m['B4']['line_fit'][1]} "
            f"degree(s) of freedom (p-value {chi2_sf(*m['B4']['line_fit']):.2g}; slope {pm2(*m['B4']['line'])}), a "
            f"straight line in ln p χ² = {m['B4']['log_fit'][0]:.3g} (p-value {chi2_sf(*m['B4']['log_fit']):.2g})"
            + (": α_c(p) is concave, and the decisive value is the slope in ln p" if chi2_sf(*m['B4']['line_fit']) < P_MIN
               <= chi2_sf(*m['B4']['log_fit']) else "; the decisive value is the slope in ln p")
            if m['B4']['line_fit'][1] > 0 else f"Fewer than 3 p have an α_c at b = {b0:g}: no line is tested")
        + " (systematic: the same slope of the drift's zeros)."), Claim(
        "B5", None, "none: §3 names the curves α_c(R_c), not their direction or extent",
        "α_c rises with R_c", f"dα_c/dR_c at p = {max(rps):g}, b = {b0:g}", *slopes[max(rps)], None, words["B5"]["word"],
        ["scan_rc"], "B5_alpha_c_Rc", f"α_c against R_c at b = {b0:g} for each p, with the weighted straight "
        f"lines (dotted) whose slopes are quoted. {PHASE_NOTE}",
        "Slopes (where at least three R_c have a critical point): " + "; ".join(
            f"p = {p:g}: {pm2(*slopes[p])}" for p in rps) + ". Where the cell slips at every α ≤ 1 (P6: "
        + ("; ".join(f"p = {p:g}, R_c = {ranges(rcs, [alpha_c_of(R[(p, r)])[0] == np.inf for r in rcs])}"
                     for p in rps if any(alpha_c_of(R[(p, r)])[0] == np.inf for r in rcs)) or "nowhere")
        + ") the critical line has left the range α ≤ 1.")]
    return next(c for c in claims if c.id == ident)


def measure_jamming(rows, plans=None, quick=False):
    """P16: the walls' anchored sites "are essential to get the system jammed" (§3). The rule (fixed before
    the campaign `jamming` ran): essential is read as necessary; it holds where no fresh configuration of
    the alpha = 0 point jams (of its n_fresh) while the jam probability at the largest alpha lies above 0
    by SIGMAS errors (anchors do jam the piston), and is contradicted where a configuration jams at
    alpha = 0. Beside it: how pi vanishes as alpha -> 0, the local exponent d ln pi / d ln alpha between
    consecutive alpha."""
    rows = rows["jamming"]
    points = sorted(((float(value_of(p, "piston.alpha")), {k: s[k] for k in ("pi", "pi_err")}) for p, s, _ in rows),
                    key=lambda t: t[0])
    alphas = [a for a, _ in points]
    pi = [(float(s["pi"]), float(s["pi_err"])) for _, s in points]
    n_fresh = int(specs.spec_dict(rows[0][0].spec)["piston"]["n_fresh"])
    zero = dict(points).get(0.0)
    jammed_at_zero = int(round(float(zero["pi"]) * n_fresh)) if zero is not None else None
    local = [(math.sqrt(a * b), math.log(q / p) / math.log(b / a),
              math.hypot(ep / p, eq / q) / math.log(b / a))
             for (a, (p, ep)), (b, (q, eq)) in zip(zip(alphas, pi), zip(alphas[1:], pi[1:])) if a > 0 and p > 0 and q > 0]
    spec = specs.spec_dict(rows[0][0].spec)
    return dict(alphas=alphas, pi=pi, n_fresh=n_fresh, jammed_at_zero=jammed_at_zero, local=local,
                L=spec["lattice"]["L"], b=spec["lattice"]["b"], R_c=spec["arching"]["R_c"], p=spec["piston"]["p"])


def judge_jamming(m):
    """P16's words: no jam at alpha = 0 and pi above 0 at the largest alpha (sam_cli.limits.bound_verdict)."""
    top = bound_verdict(*m["pi"][-1], 0.0, 0.0, "above")
    if m["jammed_at_zero"] is None:
        return dict(word="undecided: no point at α = 0")
    if m["jammed_at_zero"] > 0:
        return dict(word=f"contradicted: {m['jammed_at_zero']} of {m['n_fresh']} fresh configurations jam at α = 0")
    return dict(word="holds" if top == "holds" else f"undecided: π at α = {m['alphas'][-1]:g} is not above 0 ({top})")


def draw_jamming(plt, m):
    fig, ax = plt.subplots(figsize=(5.5, 4))
    shown = [(a, p, e) for a, (p, e) in zip(m["alphas"], m["pi"]) if a > 0]
    ax.errorbar([a for a, _, _ in shown], [p for _, p, _ in shown], yerr=[e for _, _, e in shown], fmt="o-", ms=4,
                capsize=2, label=f"π(α) of fresh configurations ({m['n_fresh']:.0e} a point)")
    a = np.array([s[0] for s in shown])
    ax.plot(a, shown[0][1] * (a / a[0]) ** 2, "k:", lw=0.8, label=r"$\propto \alpha^2$ (guide)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(a, [f"{v:g}" for v in a])
    ax.xaxis.set_minor_formatter(plt.NullFormatter())
    ax.set_xlabel(r"$\alpha$ (the walls' jamming ability)")
    ax.set_ylabel(r"jam probability $\pi$")
    ax.set_title(f"L = {m['L']:g}, b = {m['b']:g}, R_c = {m['R_c']:g}; at α = 0: {m['jammed_at_zero']} of "
                 f"{m['n_fresh']} jam", fontsize=8)
    ax.legend(fontsize=7)
    return fig


def write_jamming(m, words, figure):
    rows = [[f"{a:g}", pm(p, e) if p > 0 else f"0 of {m['n_fresh']}"] for a, (p, e) in zip(m["alphas"], m["pi"])]
    return Claim(
        "P16", "A local arch anchored on a wall (probability α a wall site) is essential to get the piston jammed.",
        "§3 (Stick-slip motion), paragraph on the walls' jamming ability", "Anchored walls are essential to jam",
        f"π at the largest α ({m['alphas'][-1]:g})", *m["pi"][-1], 0.0, None, words["word"], ["jamming"], figure,
        "The jam probability of fresh configurations against the walls' jamming ability α (log-log), with an α² "
        "guide; at α = 0 no configuration jams.",
        f"Campaign `jamming` (L = {m['L']:g}, b = {m['b']:g}, R_c = {m['R_c']:g}): the jam probability π of "
        f"{m['n_fresh']} fresh configurations a point as α → 0. \"Essential\" is read as necessary: the statement "
        "holds where no configuration jams at α = 0 while anchored sites do jam it at α > 0 (π above 0 by "
        f"{SIGMAS:g} errors at the largest α), and is contradicted by any jammed configuration at α = 0. At α = 0: "
        f"{m['jammed_at_zero']} of {m['n_fresh']} jam. How π vanishes: the local exponent d ln π / d ln α is "
        + ", ".join(f"{pm(e, s)} at α = {x:.3g}" for x, e, s in m["local"])
        + ": an exponent of 2, where the smallest α tend, is what a jam that needs an anchored site on each wall "
        "(each with probability ∝ α) would give.\n\n"
        + table(["α", "π"], rows))
