"""The silo statements: P1 (the spread of W), P2 (the tail of P(w)), P10 (the static avalanche), B1-B3 and
B6 (saturation, lambda's scaling, Janssen's form)."""

import math

import numpy as np

from sam_cli.estimators import GAMMA_CAP, compare_tails, fit_janssen, jackknife_groups, unit_groups
from sam_cli.finite_size import local_exponents, scale
from sam_cli.lattice import mean_field_profile, q_model_screening_length
from sam_cli.limits import RESOLUTION, SIGMAS, bound_verdict, bound_verdict_of, resolved, total, unknown, verdict_over
from benchmarks.claims.common import (BAND, TAIL_BOOTSTRAP, Claim, asymptotic_verdict, extrapolate, grid_of, local_text, pm,
                                      pm2, ranges, scaling_by, table, value_of)


def silo_points(rows):
    """{(R_c, L): (summary, data)} of the silo campaign's points."""
    return {(float(value_of(p, "arching.R_c")), float(value_of(p, "lattice.L"))): (s, d) for p, s, d in rows}


def measure_relstd(rows, plans, quick=False):
    """P1's record: std(W)/<W> at every point of `silo_rc_L`, its scaling in L, P(W) at the largest L, and
    the baseline without arching at saturation (`janssen_qmodel`)."""
    qrows = rows["janssen_qmodel"]
    rows = rows["silo_rc_L"]
    Rcs, Ls = grid_of(rows, "arching.R_c"), grid_of(rows, "lattice.L")
    at = silo_points(rows)
    arching = [r for r in Rcs if r < 1]
    big, half = Ls[-1], Ls[-2] if len(Ls) > 1 else Ls[-1]
    rel = {k: (s["W_relstd"], s["W_relstd_err"]) for k, (s, _) in at.items()}
    drift = {r: abs(rel[(r, big)][0] - rel[(r, half)][0]) for r in Rcs}  # the finite-size drift: syst
    scaled = scaling_by(plans["silo_rc_L"], "W_relstd", "arching.R_c")
    ref = min(arching, key=lambda r: abs(r - 0.5))
    # the baseline without arching compared at saturation: the pure q-model of janssen_qmodel, H = 15 L^2
    qsat = sorted((float(value_of(p, "lattice.L")), s["W_relstd"], s["W_relstd_err"], depth(d) / s["lambda"])
                  for p, s, d in qrows)
    shallow = [depth(at[(Rcs[-1], L)][1]) / at[(Rcs[-1], L)][0]["lambda"] for L in Ls
               if Rcs[-1] >= 1 and np.isfinite(at[(Rcs[-1], L)][0]["lambda"])]
    hists = {r: (at[(r, big)][1]["hist/W/edges"], at[(r, big)][1]["hist/W/counts"], at[(r, big)][0]["W_relstd"])
             for r in sorted({arching[0], ref, Rcs[-1]})}
    return dict(Rcs=Rcs, Ls=Ls, arching=arching, big=big, half=half, ref=ref, rel=rel, drift=drift, scaled=scaled,
                qsat=qsat, qscaled=scaling_by(plans["janssen_qmodel"], "W_relstd", None)[0.0], shallow=shallow,
                hists=hists, n_silos=int(at[(ref, big)][0]["n_silos"]))


def judge_relstd(m):
    """P1: in the experiments' band where neither of its bounds is contradicted, and reaching 20 % where
    that bound is not contradicted (sam_cli.limits.bound_verdict): "as large as 20 %, as found
    experimentally" holds where some arching R_c lies in the band and reaches 20 % at the largest L."""
    rel, drift, big, arching = m["rel"], m["drift"], m["big"], m["arching"]
    # measured and resolved: errors known, SIGMAS total errors within RESOLUTION of the band's width
    known = {r: not unknown(rel[(r, big)][0], rel[(r, big)][1], drift[r]) and
             resolved(rel[(r, big)][1], drift[r], BAND[1] - BAND[0]) for r in arching}
    inside = {r: known[r] and bound_verdict(rel[(r, big)][0], rel[(r, big)][1], drift[r], BAND[0], "above") != "contradicted"
              and bound_verdict(rel[(r, big)][0], rel[(r, big)][1], drift[r], BAND[1], "below") != "contradicted"
              for r in arching}
    # "as large as 20 %, as found experimentally": the spread reaches the experiments' range somewhere in the
    # arching regime; a larger spread at other R_c does not contradict "as large as"
    reaches = {r: known[r] and bound_verdict(rel[(r, big)][0], rel[(r, big)][1], drift[r], 0.2, "above") != "contradicted"
               for r in arching}
    where = ranges(arching, [inside[r] for r in arching])
    word = (f"holds (in the experiments' range at R_c = {where}, L = {big:g}; larger elsewhere)"
            if any(inside[r] and reaches[r] for r in arching) else
            "undecided: the spread is not resolved against the experiments' band at any R_c" if not any(known.values()) else
            "contradicted" if not any(reaches.values()) else
            f"undecided: the spread passes 20 % but never lies in {100 * BAND[0]:g}–{100 * BAND[1]:g} % at L = {big:g}")
    qm = m["scaled"].get(m["Rcs"][-1]) if m["Rcs"][-1] >= 1 else None
    vanishes = qm is not None and bound_verdict_of(qm[7], 0.0, "below") == "holds"
    return dict(word=word, inside=inside, known=known, vanishes=vanishes)


def draw_relstd(plt, m):
    Rcs, Ls, big, rel = (m[k] for k in ("Rcs", "Ls", "big", "rel"))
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
    for r, (edges, counts, relstd) in m["hists"].items():
        nz = np.nonzero(counts)[0]
        lo_hi += [edges[nz[0]], edges[nz[-1] + 1]]
        ax2.stairs(counts / (counts.sum() * np.diff(edges)), edges, label=f"R_c = {r:g}: std/mean {relstd:.3f}")
    ax2.set_xlim(min(lo_hi), max(lo_hi))
    ax2.set_xlabel(r"$W / \langle W \rangle$")
    ax2.set_ylabel("$P(W)$")
    ax2.set_title(f"L = {big:g}", fontsize=9)
    ax2.legend(fontsize=7)
    return fig


def write_relstd(m, judged, figure="P1_relstd"):
    Rcs, Ls, big, half, ref, rel, drift, scaled, arching = (m[k] for k in ("Rcs", "Ls", "big", "half", "ref", "rel",
                                                                           "drift", "scaled", "arching"))
    inside, qm, qscaled = judged["inside"], scaled.get(Rcs[-1]) if Rcs[-1] >= 1 else None, m["qscaled"]
    limit_rows = [[f"{r:g}", pm(rel[(r, big)][0], rel[(r, big)][1]), f"{drift[r]:.2g}",
                   local_text(scaled[r]), pm2(*scaled[r][3:6]), "in the band" if inside.get(r) else
                   ("no arching" if r >= 1 else "outside" if judged["known"][r] else
                    f"not resolved ({SIGMAS:g} σ above {RESOLUTION:g} of the band's width)")] for r in Rcs]
    saturated_text = (
        " At saturation (campaign `janssen_qmodel`, the same walls and q law without arching, H = 15 L², "
        + ", ".join(f"L = {L:g}: {pm(v, e)} ({h:.3g} λ deep)" for L, v, e, h in m["qsat"])
        + f"; e_∞ = {pm2(*qscaled[3:6]) if np.isfinite(qscaled[3]) else 'none (not converged)'}) the spread without "
        "arching is what the comparison needs: the silo_rc_L baseline at R_c = 1 is only "
        + ", ".join(f"{h:.2g}" for h in m["shallow"]) + " λ deep (H = 10 L while λ ~ L²), not saturated.")
    e_arching = [scaled[r][3] for r in arching if np.isfinite(scaled[r][3])]
    details = (
        f"std(W)/<W> over {m['n_silos']} silos per point (campaign `silo_rc_L`, b = 5: H = 10 L, "
        f"uniform q law, L = {Ls[0]:g}–{big:g}). The decisive value is R_c = {ref:g} at L = {big:g}; the systematic "
        f"error of each value at L = {big:g} is its change since L = {half:g}, the finite-size drift that remains; "
        f"a value is judged against the band where its {SIGMAS:g} total errors are within {RESOLUTION:g} of the band's width. "
        f"`sam scaling` of W_relstd against L gives the local exponents of std/mean ~ L^e and their limit e_∞: "
        + (f"with arching from {min(e_arching):+.2g} to {max(e_arching):+.2g} where the sequence converged "
           f"({len(e_arching)} of {len(arching)} R_c)" if e_arching else "with arching at no R_c (no sequence converged)")
        + " (e_∞ = 0: a spread that stays finite as L grows; errors in the table), without arching "
        + (f"e_∞ = {pm2(*qm[3:6])}" + (": the spread of W vanishes as L grows, so the model reaches the paper's "
                                       "20 % only with arches" if judged["vanishes"] else "")
           if qm else "not measured") + "." + saturated_text + "\n\n"
        + table(["R_c", f"value at L = {big:g}", "syst", "local e of std/mean vs L (at L)", "e_∞ ± stat ± syst",
                 f"{100 * BAND[0]:g}–{100 * BAND[1]:g} %"], limit_rows))
    cells = [[f"{r:g}"] + [pm(*rel[(r, L)]) for L in Ls] for r in Rcs]
    return Claim(
        "P1", "Over an ensemble of silos filled alike, the relative spread std(W)/<W> of the apparent weight "
        "can be as large as about 20 %, the size seen in experiments (which the introduction puts at 10–25 %). "
        "Read here as: somewhere in the arching regime the spread lies in the experiments' range and reaches "
        "20 %; a larger spread at other R_c does not contradict \"as large as\".",
        "§2 (The SAM), paragraph on the walls and the p.d.f. of W; experiments: §1 (Introduction), first paragraph",
        "std(W)/<W> is about 20 %, as in experiments", f"std(W)/<W>, arching silo, R_c = {ref:g}, L = {big:g}",
        rel[(ref, big)][0], rel[(ref, big)][1], drift[ref], None, judged["word"], ["silo_rc_L"], figure,
        f"Left: std(W)/<W> against L at each R_c (b = 5), the experiments' band and the paper's 20 %; R_c = 1 "
        f"(black) has no arching; dotted: a 1/L guide. Right: P(W) at L = {big:g} for three R_c.", details,
        "#### P1: std(W)/<W> at every point\n\n" + table(["R_c"] + [f"L = {L:g}" for L in Ls], cells))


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


SLOPE_BINS = 5  # P2: the local slope of P(v) on pieces of this many log bins (half a decade at 10 a decade)


def local_slopes(counts, edges):
    """P2: the exponent of P(v) ~ v^-gamma fitted by maximum likelihood on each piece of SLOPE_BINS bins of
    the tail, from the first bin above the histogram's mean to the data's end (fit_power_tail; pieces with
    fewer than 20 counts or 3 non-empty bins end it), and the longest run of pieces whose exponents are one
    constant (flat_decades' chi^2 rule). Returns (piece edges, exponents, errors, the run or None)."""
    from benchmarks.claims.sweep import flat_decades
    from sam_cli.estimators import fit_power_tail, histogram_mean

    start = int(np.searchsorted(edges, histogram_mean(counts, edges) * (1 + 1e-12)))
    cuts, x, err = [edges[start]], [], []
    for first in range(start, counts.size - SLOPE_BINS + 1, SLOPE_BINS):
        gamma, gamma_err, _, _, status = fit_power_tail(np.where(np.arange(counts.size) < first + SLOPE_BINS, counts, 0.0),
                                                        edges, edges[first], edges[first + SLOPE_BINS])
        if status != "ok":
            break
        cuts.append(edges[first + SLOPE_BINS])
        x.append(gamma)
        err.append(gamma_err)
    x, err = np.array(x), np.array(err)
    return np.array(cuts), x, err, flat_decades(np.array(cuts), x, err) if x.size >= 2 else None


def measure_tail(rows, plans=None, quick=False):
    """P2: the tail of P(w(i,H)) at every point (likelihood ratios; the bootstrap goodness of fit where the
    power law is favoured; the span of a constant local slope), its exponent's limit in L where it is
    plausible, and the crossover R_c*(L).

    The rule (fixed before this report's rerun): the paper found the p.d.f. of w(i, H) "to be a power-law,
    meaning that extremely large values are expected", at its own sizes. Each point is read three ways:
    heavier than exponential (Vuong's R of the power law against an exponential above SIGMAS on the KS
    window); a pure power law (that, a plausible bootstrap goodness of fit, p >= 0.1, and gamma below the
    cap); and the span, in decades of v, of the longest run of half-decades whose local exponents are one
    constant (local_slopes), as P4 reads its decades. At the largest L: holds where every arching R_c has
    a pure power law, holds only where some do; where none does but some R_c is heavier than exponential,
    "holds only where R_c = ... as a tail heavier than exponential, not a pure power law", with the
    goodness of fit and the span; contradicted where every R_c is exponential (R below -SIGMAS); else
    undecided. How the span moves with L is shown beside."""
    at = silo_points(rows["silo_rc_L"])
    Rcs, Ls = sorted({r for r, _ in at}), sorted({L for _, L in at})
    n_boot = TAIL_BOOTSTRAP[quick]
    tails = {k: compare_tails(d["hist/w_bottom/counts"], d["hist/w_bottom/edges"]) for k, (_, d) in at.items()}
    for i, (k, (_, d)) in enumerate(sorted(at.items())):
        # the window's systematic error where there is a tail; the bootstrap where the power law is favoured
        # over an exponential (elsewhere it cannot be a power law's tail anyway)
        if tails[k]["status"] == "ok":
            favoured = tails[k]["lr_normalised"] > SIGMAS
            tails[k] = compare_tails(d["hist/w_bottom/counts"], d["hist/w_bottom/edges"], n_boot=n_boot if favoured else 0,
                                     seed=i, n_windows=n_boot // 5)
    slopes = {k: local_slopes(d["hist/w_bottom/counts"], d["hist/w_bottom/edges"]) for k, (_, d) in at.items()}
    span = {k: (math.log10(run[3] / run[2]) if run is not None else 0.0) for k, (_, _, _, run) in slopes.items()}
    arching = [r for r in Rcs if r < 1]
    # the crossover R_c*(L) where the tail is most power-law-like, and how it moves with L
    star = {L: crossover(np.array(arching), np.array([tails[(r, L)]["lr_normalised"] for r in arching])) for L in Ls}
    move = extrapolate(Ls, [star[L][0] for L in Ls], [star[L][1] for L in Ls])
    lnL = np.log(np.array(Ls))
    w = np.array([1 / star[L][1] ** 2 for L in Ls])
    slope = float(np.sum(w * (lnL - np.average(lnL, weights=w)) * [star[L][0] for L in Ls])
                  / np.sum(w * (lnL - np.average(lnL, weights=w)) ** 2)) * math.log(2)
    # a v_min that moves by a decade or more from the L before: the window is not stable
    jumps = {(r, L): abs(math.log10(tails[(r, L)]["v_min"] / tails[(r, before)]["v_min"])) >= 1
             for r in Rcs for before, L in zip(Ls, Ls[1:]) if np.isfinite(tails[(r, L)]["v_min"] * tails[(r, before)]["v_min"])}
    hists = {k: (d["hist/w_bottom/edges"], d["hist/w_bottom/counts"]) for k, (_, d) in at.items()}
    return dict(Rcs=Rcs, Ls=Ls, big=Ls[-1], arching=arching, tails=tails, span=span, star=star, move=move[:3],
                slope=slope, jumps=jumps, hists=hists)


def judge_tail(m):
    """P2's words by measure_tail's rule (sam_cli.limits: the gamma limit by extrapolate, the R of a
    tail against SIGMAS); also which R_c is drawn and the exponent's limit where a power law is plausible."""
    Rcs, Ls, big, tails, span, star, arching = (m[k] for k in ("Rcs", "Ls", "big", "tails", "span", "star", "arching"))
    # favoured over an exponential, and plausible in itself (the bootstrap goodness of fit)
    power = {k: t["status"] == "ok" and t["lr_normalised"] > SIGMAS and t["plausible"] for k, t in tails.items()}
    heavy = {k: t["lr_normalised"] > SIGMAS and "no tail" not in t["status"] and not t["status"].startswith(("fewer", "no counts"))
             for k, t in tails.items()}
    favoured = [r for r in Rcs if power[(r, big)]]
    best = max(favoured, key=lambda r: sum(power[(r, L)] for L in Ls)) if favoured else None
    if best is not None:
        series = [(L, tails[(best, L)]) for L in Ls if power[(best, L)]]
        e_inf, stat, syst, chi2, c, _ = extrapolate([L for L, _ in series], [t["gamma"] for _, t in series],
                                                    [total(t["gamma_err"], t["gamma_syst"]) for _, t in series])
        word = ("holds" if all(power[(r, big)] for r in arching) else
                f"holds only where R_c = {ranges(Rcs, [power[(r, big)] for r in Rcs])} (a plausible power law at L = {big:g})")
        word += f"; a crossover that moves with L (R_c* = {star[Ls[0]][0]:.2f} at L = {Ls[0]:g}, {star[big][0]:.2f} at L = {big:g})"
    else:
        series, e_inf, stat, syst, chi2, c = [], np.nan, np.nan, np.nan, np.nan, np.nan
        heavier = [r for r in Rcs if heavy[(r, big)]]
        neither = [r for r in Rcs if not heavy[(r, big)] and not tails[(r, big)]["lr_normalised"] < -SIGMAS]
        if heavier and neither:
            word = (f"undecided: heavier than exponential at R_c = {ranges(Rcs, [r in heavier for r in Rcs])}, neither "
                    f"law (or no tail) at R_c = {ranges(Rcs, [r in neither for r in Rcs])} at L = {big:g}")
        elif heavier:
            word = (f"holds only where R_c = {ranges(Rcs, [r in heavier for r in Rcs])} as a tail heavier than "
                    f"exponential, not a pure power law (at L = {big:g}: R = "
                    + ", ".join(f"{tails[(r, big)]['lr_normalised']:+.0f}" for r in heavier) + "; goodness of fit p = "
                    + ", ".join(f"{tails[(r, big)]['gof_p']:.2g}" for r in heavier) + "; a constant local slope over "
                    + ", ".join(f"{span[(r, big)]:.1f}" for r in heavier) + " decades)")
        elif all(tails[(r, big)]["lr_normalised"] < -SIGMAS for r in Rcs):
            word = "contradicted: the exponential is favoured at every R_c at the largest L"
        else:
            word = ("undecided: neither law favoured, or no tail, at the largest L at R_c = "
                    + ranges(Rcs, [r in neither for r in Rcs]) + " (larger L would decide)")
    laws = {}
    for (r, L), t in tails.items():
        laws[(r, L)] = (f"no tail (γ above {GAMMA_CAP:g})" if "no tail" in t["status"] else
                        ("power law" if power[(r, L)] else "heavier than exponential, not a power law" if heavy[(r, L)]
                         else "exponential" if t["lr_normalised"] < -SIGMAS else "neither")
                        + ("" if t["status"] == "ok" else " (tail shorter than a decade above the mean)"))
    # drawn: the R_c of the verdict, or where none has a plausible power law the most power-law-like at the largest L
    drawn = best if best is not None else max(arching, key=lambda r: tails[(r, big)]["lr_normalised"])
    return dict(word=word, power=power, best=best, drawn=drawn, series=series, limit=(e_inf, stat, syst), c=c,
                chi2=chi2, laws=laws, lost=[r for r in arching if any(power[(r, L)] for L in Ls) and not power[(r, big)]])


def draw_tail(plt, m, judged):
    Ls, big, tails, hists = m["Ls"], m["big"], m["tails"], m["hists"]
    best, drawn, series, c = judged["best"], judged["drawn"], judged["series"], judged["c"]
    e_inf, stat, syst = judged["limit"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for L in Ls:
        edges, counts = hists[(drawn, L)]
        p = counts / (counts.sum() * np.diff(edges))
        centre = np.sqrt(edges[:-1] * edges[1:])
        t = tails[(drawn, L)]
        line = ax.plot(centre[p > 0], p[p > 0], "o", ms=2.5, mfc="none",
                       label=f"L = {L:g}: R = {t['lr_normalised']:+.0f}")[0]
        if t["status"] == "ok":
            v = np.geomspace(t["v_min"], t["v_max"], 40)
            sel = (centre >= t["v_min"]) & (centre <= t["v_max"]) & (p > 0)
            amp = np.exp(np.mean(np.log(p[sel]) + t["gamma"] * np.log(centre[sel])))
            ax.plot(v, amp * v ** -t["gamma"], "-" if judged["power"][(drawn, L)] else ":", color=line.get_color(), lw=1)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$v = w(i, H) / \langle w \rangle$")
    ax.set_ylabel("$P(v)$")
    ax.set_title(f"R_c = {drawn:g}" + ("" if best is not None else " (largest R at the largest L; no plausible power law)")
                 + "; lines: the power law $v^{-\\gamma}$ on its KS window (dotted: refused by its goodness of fit)",
                 fontsize=8)
    ax.legend(fontsize=7)
    if not series:  # gamma(L) of the drawn R_c wherever it was fitted, plausible or not
        shown = [(L, tails[(drawn, L)]) for L in Ls if np.isfinite(tails[(drawn, L)]["gamma"])]
        ax2.errorbar([1 / L for L, _ in shown], [t["gamma"] for _, t in shown],
                     yerr=[total(t["gamma_err"], t["gamma_syst"]) if np.isfinite(t["gamma_syst"]) else t["gamma_err"]
                           for _, t in shown],
                     fmt="o", mfc="none", ms=4, capsize=2, label=f"γ(L), R_c = {drawn:g} (not plausible at L = {big:g})")
    if series:
        x = np.array([1 / L for L, _ in series])
        ax2.errorbar(x, [t["gamma"] for _, t in series], yerr=[total(t["gamma_err"], t["gamma_syst"]) for _, t in series],
                     fmt="o", ms=4, capsize=2, label=f"γ(L), R_c = {best:g}")
        if np.isfinite(e_inf):
            g = np.linspace(0, x.max() * 1.05, 20)
            ax2.plot(g, e_inf + c * g, "--", color="0.4", label=f"γ∞ + c/L: γ∞ = {pm2(e_inf, stat, syst)}")
            ax2.errorbar([0], [e_inf], yerr=[total(stat, syst)], fmt="s", color="k", capsize=3)
    ax2.set_xlabel("1 / L")
    ax2.set_ylabel("tail exponent γ (total error where measured)")
    ax2.legend(fontsize=7)
    return fig


def write_tail(m, judged, figure="P2_tail"):
    Rcs, Ls, big, tails, span, star, jumps = (m[k] for k in ("Rcs", "Ls", "big", "tails", "span", "star", "jumps"))
    best, drawn, series, power = judged["best"], judged["drawn"], judged["series"], judged["power"]
    e_inf, stat, syst = judged["limit"]
    chi2 = judged["chi2"]
    move = m["move"]
    cells = []
    for (r, L), t in sorted(tails.items()):
        window = f"{t['v_min']:.3g}–{t['v_max']:.3g}" if np.isfinite(t["v_min"]) else "—"
        cells.append([f"{r:g}", f"{L:g}", window + (" (v_min moved a decade)" if jumps.get((r, L)) else ""),
                      f"{span[(r, L)]:.1f}",
                      pm2(t["gamma"], t["gamma_err"], t["gamma_syst"]) if np.isfinite(t["gamma_syst"]) else pm(t["gamma"], t["gamma_err"]),
                      f"{t['gamma_hill']:.3g}" if np.isfinite(t["gamma_hill"]) else "—",
                      ", ".join(f"{v:.3g}" for v in t["v_min_admissible"]) or "—", f"{t['deviance_per_dof']:.3g}",
                      f"{t['lr_normalised']:+.1f}", f"{t['lr_lognormal_normalised']:+.1f}",
                      f"{t['gof_p']:.2f}" if np.isfinite(t["gof_p"]) else "—", judged["laws"][(r, L)]])
    crossover_text = (
        f"At fixed R_c the tail goes away as L grows: it is favoured and plausible at some L but not at L = {big:g} "
        f"for R_c = {', '.join(f'{r:g}' for r in judged['lost']) or 'none'}. The R_c where the tail is most "
        "power-law-like (R_c*(L), the peak of R over R_c, error a third of the grid step) moves with L: "
        + ", ".join(f"L = {L:g}: {pm(*star[L])}" for L in Ls)
        + f", by {m['slope']:+.3f} per doubling of L (weighted line in ln L); its limit by the rules of the "
        "extrapolations: " + (pm2(*move) if np.isfinite(move[0]) else "none (the sequence has not converged)") + ". ")
    details = (
        "Tail of v = w(i, H)/<w> (<w>: the mean of the same silo's bottom row) from each point's histogram (10 log "
        "bins per decade): the window [v_min, v_max] of at least a decade whose power-law fit is closest in KS "
        "distance (its v_min above the mean), and on it Vuong's normalised likelihood ratios R of that power law "
        "against an exponential and R_ln against a lognormal, and the power law's own goodness of fit p (the "
        "Clauset-Shalizi-Newman bootstrap on the binned histogram, v_min chosen again in each synthetic one; "
        "computed where R > 4, elsewhere the power law is not favoured anyway; the synthetic windows end where the "
        "data's do). γ's systematic error adds the window's (half the spread of the data's γ over the admissible "
        "windows: those the selection picks on resamples of the data's histogram) and the estimator's (the distance "
        f"to Hill's continuous estimate on the same window); a fitted γ above {GAMMA_CAP:g} is no tail, and a v_min "
        "that moves by a decade from the L before is marked. "
        "The power law counts as favoured where R > 4 and it is plausible (p >= 0.1). It is favoured at " + "; ".join(f"L = {L:g}: R_c = {ranges(Rcs, [power[(r, L)] for r in Rcs]) or 'none'}"
                                                    for L in Ls) + ". The verdict is read at the largest L. "
        + (f"The decisive value is the tail exponent γ at R_c = {best:g} extrapolated in L (γ(L) = γ∞ + c/L over the L "
           f"where the power law is favoured{f'; χ²/dof {chi2:.2g}' if np.isfinite(chi2) else ''}): "
           + ", ".join(f"L = {L:g}: {pm(t['gamma'], t['gamma_err'])}" for L, t in series)
           if best is not None else "No R_c has a plausible power law at the largest L: there is no exponent to extrapolate")
        + (f". Where the power law is favoured its deviance per degree of freedom on the binned counts is "
           f"{min(t['deviance_per_dof'] for _, t in series):.3g}–{max(t['deviance_per_dof'] for _, t in series):.3g} "
           "(1 for counts drawn from that power law): γ is the slope of the tail over its window. " if series else ". ")
        + "The limit and its errors follow docs/accuracy.md section 7 (several correction forms; none where the "
          "sequence has not converged). The span of v over which the local slope is one constant (half-decades, "
          "P4's χ² rule), in decades, by L: "
        + "; ".join(f"R_c = {r:g}: " + ", ".join(f"{span[(r, L)]:.1f}" for L in Ls) for r in Rcs if r < 1)
        + f" (L = {', '.join(f'{L:g}' for L in Ls)}). " + crossover_text)
    return Claim(
        "P2", "The distribution of the local weight on the bottom, P(w(i,H)), has a power-law tail, so very large "
        "local loads occur.", "§2 (The SAM), paragraph on the walls and the p.d.f. of W (its last sentence)",
        "P(w(i,H)) has a power-law tail", (f"tail exponent γ of P(w(i,H)/<w>) at R_c = {best:g}, L → ∞" if best is not None else
         f"tail exponent γ of P(w(i,H)/<w>), L → ∞: no R_c with a plausible power law at L = {big:g}"),
        e_inf, stat, syst, None, judged["word"], ["silo_rc_L"], figure,
        f"Left: P(v) of v = w(i,H)/<w> at R_c = {drawn:g} for every L"
        + ("" if best is not None else " (no R_c has a plausible power law at the largest L: the one with the largest R)")
        + ", with the power law fitted on its window; R > "
        f"{SIGMAS:g} favours the power law over an exponential. Right: γ against 1/L and its extrapolation.",
        details, "#### P2: the tail at every point\n\n" + table(
            ["R_c", "L", "window", "constant slope (decades)", "γ ± stat ± syst", "Hill's γ", "admissible v_min",
             "deviance/dof", "R", "R_ln", "p (bootstrap)", "favoured"], cells))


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


def measure_janssen(rows, plans, quick=False):
    """The record of B1 (saturation), B6 (Janssen's monotone form), B2 (lambda ~ L with arching) and B3
    (lambda ~ L^2 without), from `silo_rc_L` and `janssen_qmodel`."""
    qrows, qplan, splan = rows["janssen_qmodel"], plans["janssen_qmodel"], plans["silo_rc_L"]
    at = silo_points(rows["silo_rc_L"])
    Rcs, Ls = sorted({r for r, _ in at}), sorted({L for _, L in at})
    arching = [r for r in Rcs if r < 1]
    big = Ls[-1]
    ref = min(arching, key=lambda r: abs(r - 0.5))
    peaks = {k: overshoot(d, s) for k, (s, d) in at.items() if k[0] < 1 and np.isfinite(s["lambda"])}
    m = dict(Rcs=Rcs, Ls=Ls, arching=arching, big=big, ref=ref, peaks=peaks,
             lam={k: (s["lambda"], s["lambda_err"]) for k, (s, _) in at.items()},
             profiles={L: at[(ref, L)][1]["silo/profile_mean"] / at[(ref, L)][0]["W_sat"] for L in Ls},
             depth_big=depth(at[(ref, big)][1]))
    # B1: saturation, judged with the larger of two definitions of lambda (the Janssen fit, the 1 - 1/e depth)
    deep = {k: (depth(d) / s["lambda"], depth(d) / crossing_length(d, s)) for k, (s, d) in at.items()
            if np.isfinite(s["lambda"])}
    m["B1"] = dict(deep=deep)

    # B6: Janssen's form rises monotonically to its plateau; an overshoot of the mean profile departs from it
    def plateau_overshoot(k):
        s, d = at[k]
        W = d["silo/profile_mean"]
        pairs = 0.5 * (W[:-1] + W[1:])
        tail = pairs[int(0.8 * pairs.size):].mean()  # the plateau as the last fifth of the profile
        return float(pairs.max() / tail - 1)

    syst6 = {k: abs(plateau_overshoot(k) - v[0]) for k, v in peaks.items()}
    m["B6"] = dict(syst=syst6, top=max(peaks, key=lambda k: peaks[k][0]))
    # B2: lambda ~ L with arching, by sam scaling; syst adds the (1 - 1/e) crossing's exponent
    fitted = scaling_by(splan, "lambda", "arching.R_c")
    cross = {}
    for r in arching:
        lam = [crossing_length(at[(r, L)][1], at[(r, L)][0]) for L in Ls]
        rel = [at[(r, L)][0]["lambda_err"] / at[(r, L)][0]["lambda"] for L in Ls]
        cross[r] = scale(Ls, lam, [v * e for v, e in zip(lam, rel)])["exponent_asymptotic"]
    # the systematic error adds the 1 - 1/e crossing's distance (NaN where its exponents have no limit: not measured)
    limits = {r: (fitted[r][3], fitted[r][4], total(fitted[r][5], cross[r] - fitted[r][3])) for r in arching}
    m["B2"] = dict(fitted=fitted, limits=limits, cross=cross)
    # B3: the pure q-model, lambda ~ L^2, and the exact lambda_L
    q = sorted(((float(value_of(p, "lattice.L")), s, d) for p, s, d in qrows), key=lambda t: t[0])
    qfit = scaling_by(qplan, "lambda", None)[0.0]
    exact = [q_model_screening_length(L) for L, _, _ in q]
    # the estimator's own exact value: the same Janssen fit of the exact mean profile (docs/model.md section 7.1)
    own = [fit_janssen(mean_field_profile(int(L), depth(d), False).sum(axis=1))[1] for L, _, d in q]
    m["B3"] = dict(q=[(L, s["lambda"], s["lambda_err"]) for L, s, _ in q], qfit=qfit, exact=exact, own=own,
                   ratio=[s["lambda"] / x for (_, s, _), x in zip(q, exact)],
                   rows=[[f"{L:g}", f"{depth(d):g}", int(s["n_silos"]), pm(s["lambda"], s["lambda_err"]), f"{x:.4g}",
                          f"{j:.4g}", f"{(s['lambda'] - j) / s['lambda_err']:+.1f}"] for (L, s, d), x, j in zip(q, exact, own)])
    return m


def judge_janssen(m):
    """The words of B1, B6, B2 and B3: B1 saturated where at least 3 lambda deep by both definitions; B6
    an overshoot above 0 by SIGMAS total errors departs from the form (bound_verdict); B2 each R_c's limit
    against 1 (verdict_of, the 1 - 1/e crossing's distance an added systematic error), combined by
    verdict_over; B3 the limit against 2 (verdict_of)."""
    arching, Ls, big, peaks = m["arching"], m["Ls"], m["big"], m["peaks"]
    deep = m["B1"]["deep"]
    saturated = {(r, L): (r, L) in deep and min(deep[(r, L)]) >= 3 for r in m["Rcs"] for L in Ls}
    n_sat = sum(saturated[(r, L)] for r in arching for L in Ls)
    B1 = ("holds" if n_sat == len(arching) * len(Ls) else "holds only where " + "; ".join(
        f"L = {L:g}: R_c = {ranges(arching, [saturated[(r, L)] for r in arching]) or 'none'}" for L in Ls))
    # an overshoot above 0 by SIGMAS total errors departs from the form; within them, the form holds there
    above = {k: bound_verdict(v[0], v[2], m["B6"]["syst"][k], 0.0, "above") for k, v in peaks.items() if saturated[k]}
    significant = {k: w == "holds" for k, w in above.items()}
    # within SIGMAS errors of 0, or below it (the profile stays under its plateau): no overshoot there
    flat = [k for k, w in above.items() if w.startswith("undecided: within") or w == "contradicted"]
    missing = [k for k, w in above.items() if w != "holds" and k not in flat]
    B6 = (f"undecided: the overshoot's error was not measured at {len(missing)} cells" if missing else
          "holds" if not any(significant.values()) else "contradicted" if not flat else
          "holds only where " + "; ".join(f"L = {L:g}: R_c = {ranges(arching, [(r, L) in flat for r in arching])}"
                                          for L in Ls if any((r, L) in flat for r in arching)))
    fitted, cross = m["B2"]["fitted"], m["B2"]["cross"]
    B2 = {r: asymptotic_verdict(list(zip(fitted[r][1], fitted[r][2])), fitted[r][7], 1.0, f"L beyond {big:g}",
                                extra=lambda reading, r=r: cross[r] - reading.value) for r in arching}
    qfit = m["B3"]["qfit"]
    return dict(B1=dict(word=B1, n_sat=n_sat),
                B6=dict(word=B6, significant=sum(significant.values()), of=len(significant)),
                B2=dict(word=verdict_over({f"R_c = {r:g}": B2[r] for r in arching}), cells=B2),
                B3=dict(word=asymptotic_verdict(list(zip(qfit[1], qfit[2])), qfit[7], 2.0, f"L beyond {m['B3']['q'][-1][0]:g}")))


def draw_janssen(plt, m):
    """{figure name: figure} of B1 (and B6), B2 and B3."""
    Ls, arching, big, ref, lam = (m[k] for k in ("Ls", "arching", "big", "ref", "lam"))
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for L in Ls:
        W = m["profiles"][L]
        n = np.arange(W.size - 1) + 0.5
        ax.plot(n / L, 0.5 * (W[:-1] + W[1:]), lw=1, label=f"L = {L:g}")
    n = np.linspace(0, m["depth_big"], 400)
    ax.plot(n / big, 1 - np.exp(-(n + 1) / lam[(ref, big)][0]), "k--", lw=0.8, label=f"Janssen form, λ fitted (L = {big:g})")
    ax.set_xlabel("depth $n / L$")
    ax.set_ylabel(r"$W(n) / W_{sat}$")
    ax.set_xlim(0, 6)
    ax.legend(fontsize=7)
    figures = {"B1_janssen": fig}
    fitted, limits = m["B2"]["fitted"], m["B2"]["limits"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for r in arching:
        ax.errorbar(Ls, [lam[(r, L)][0] for L in Ls], yerr=[lam[(r, L)][1] for L in Ls],
                    fmt="o-", ms=3, capsize=2, label=f"R_c = {r:g}")
    Lg = np.array([Ls[0], Ls[-1]])
    lam0 = lam[(ref, Ls[0])][0]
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
    figures["B2_lambda_arching"] = fig
    q, qfit, exact = m["B3"]["q"], m["B3"]["qfit"], m["B3"]["exact"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    qL = np.array([L for L, _, _ in q])
    ax.errorbar(qL, [v for _, v, _ in q], yerr=[e for _, _, e in q], fmt="o", ms=4, capsize=2, label="measured")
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
    figures["B3_lambda_qmodel"] = fig
    return figures


def write_janssen(m, words, ident):
    """The Claim `ident` of B1, B6, B2 and B3 (words: judge_janssen's)."""
    Ls, arching, big, ref, peaks, lam = (m[k] for k in ("Ls", "arching", "big", "ref", "peaks", "lam"))
    cross = m["B2"]["cross"]
    h_lam, h_cross = m["B1"]["deep"][(ref, big)]
    depth_of = m["B1"]["deep"]
    cells = [[f"{r:g}"] + [f"{pm(*lam[(r, L)])} ({depth_of[(r, L)][0]:.3g} λ deep; peak {100 * peaks[(r, L)][0]:+.2g} %)"
                           if (r, L) in peaks else pm(*lam[(r, L)]) for L in Ls] for r in m["Rcs"]]
    fitted, limits = m["B2"]["fitted"], m["B2"]["limits"]
    b2_rows = [[f"{r:g}", local_text(fitted[r]), pm2(*limits[r]), f"{fitted[r][6]:.2g}" if np.isfinite(fitted[r][6]) else "—",
                f"{cross[r]:.3f}" if np.isfinite(cross[r]) else "no limit", words["B2"]["cells"][r]] for r in arching]
    value, err = peaks[(ref, big)][0], peaks[(ref, big)][2]
    top = m["B6"]["top"]
    qfit, exact, own, ratio = (m["B3"][k] for k in ("qfit", "exact", "own", "ratio"))
    claims = [Claim(
        "B1", None, "none: §1 recalls Janssen's effect as the known background",
        "W(n) of the arching silo saturates", f"depth H/λ of the silo, R_c = {ref:g}, L = {big:g}", h_lam, 0.0,
        abs(h_lam - h_cross), None, words["B1"]["word"], ["silo_rc_L"], "B1_janssen",
        f"The mean profile W(n)/W_sat of the arching silo (R_c = {ref:g}) against depth n/L for each L, rows n and n+1 "
        "paired; dashed: the Janssen form with the fitted λ, which rises monotonically to its plateau.",
        "A silo saturates where it is at least 3 λ deep (W within e^-3 = 5 % of its plateau), λ taken as the larger "
        "of the Janssen fit's and the depth where the paired profile reaches (1 - 1/e) W_sat (the profile is not "
        f"exactly Janssen's, B6): {words['B1']['n_sat']} of {len(arching) * len(Ls)} arching points. The decisive value is "
        f"H/λ at R_c = {ref:g}, L = {big:g}, its systematic error the difference between the two definitions of λ.",
        "#### B1, B2, B6: λ at every point (depth in λ; overshoot)\n\n" + table(["R_c"] + [f"L = {L:g}" for L in Ls],
                                                                               cells)), Claim(
        "B6", None, "none: §1 recalls Janssen's effect as the known background",
        "W(n) has Janssen's monotone form", f"overshoot of the mean profile over W_sat, R_c = {ref:g}, L = {big:g}",
        value, err, m["B6"]["syst"][(ref, big)], 0.0, words["B6"]["word"], ["silo_rc_L"], "B1_janssen",
        "As B1: the paired mean profiles and the Janssen form, which has no overshoot.",
        f"Janssen's form W_sat (1 - exp(-(n+1)/λ)) rises monotonically; the decisive value is the overshoot of the "
        f"paired mean profile above its plateau, {100 * value:+.3g} % at R_c = {ref:g}, L = {big:g}, from "
        f"{100 * min(v for v, *_ in peaks.values()):+.2g} % to {100 * peaks[top][0]:+.2g} % over the arching points "
        f"(largest at R_c = {top[0]:g}, L = {top[1]:g}), at depths of "
        f"{min(k / L for (_, L), (_, k, _) in peaks.items()):.2g}–{max(k / L for (_, L), (_, k, _) in peaks.items()):.2g} L. "
        "Its statistical error is that of the paired mean at the peak (rows taken as perfectly correlated: an upper "
        "bound); its systematic error the change when the plateau is the mean of the profile's last fifth instead "
        f"of W_sat. Significant (beyond {SIGMAS:g} total errors) at {words['B6']['significant']} of {words['B6']['of']} "
        "saturated arching points. The Janssen form's miss is the systematic error of λ that B2 takes into account.",
        shown=f"{100 * value:+.3g} %"), Claim(
        "B2", None, "none: §1 recalls Janssen's effect as background only", "With arching, λ grows like L",
        f"e_∞ of λ ~ L^e, R_c = {ref:g}", *m["B2"]["limits"][ref], 1.0, words["B2"]["word"], ["silo_rc_L"],
        "B2_lambda_arching",
        "Left: the Janssen length λ against L at several R_c, with L and L² guides. Right: the local exponents "
        "between consecutive L against 1/L, and (squares at 1/L = 0) the extrapolation e_∞ ± total error.",
        "`sam scaling` of lambda against lattice.L per R_c (campaign `silo_rc_L`): local exponents, e_∞ of "
        "e_∞ + c/L, statistical error and chi²/dof of that fit. The systematic error adds in quadrature the "
        "correction form (c₂/L²) and the definition of λ: the profile is not the Janssen form (B1), so λ is also "
        "measured as the depth where the paired profile reaches (1 - 1/e) W_sat, and the difference of its e_∞ "
        "counts.\n\n" + table(["R_c", "local e (at L)", "e_∞ ± stat ± syst", "χ²/dof", "e_∞ of the 1 - 1/e depth",
                               "verdict"], b2_rows)), Claim(
        "B3", None, "none: the q-model of Liu, Coppersmith et al. that §2 extends, without the slip rule",
        "Without arching, λ grows like L²", "e_∞ of λ ~ L^e, pure q-model", *qfit[3:6], 2.0, words["B3"]["word"],
        ["janssen_qmodel"], "B3_lambda_qmodel",
        "Left: λ of the pure q-model with absorbing walls against L, the exact slowest decay length and L, L² guides. "
        "Right: the local exponents against 1/L (measured, and those of the exact λ_L) and e_∞.",
        f"Campaign `janssen_qmodel`, H = 15 L² (about 18 λ deep). `sam scaling`: local exponents {local_text(qfit)}, "
        f"e_∞ = {pm2(*qfit[3:6])}" + (f" (χ²/dof {qfit[6]:.2g})" if np.isfinite(qfit[6]) else "") + ". The exact λ_L = -1/ln cos(π/(2L+2)) (docs/model.md "
        f"section 7.1) is the slowest mode: measured / λ_L = {min(ratio):.4f}–{max(ratio):.4f}, because a single "
        "exponential fitted to the whole profile also absorbs its faster modes; the estimator's own exact value is "
        "the same Janssen fit of the exact mean profile (λ_J, "
        f"{min(j / x for j, x in zip(own, exact)):.4f}–{max(j / x for j, x in zip(own, exact)):.4f} λ_L), and the "
        "pulls (λ - λ_J) / err are taken against it. A ratio that does not change with L leaves the exponent as it "
        "is.\n\n" + table(["L", "H", "silos", "λ measured", "λ_L exact", "λ_J (fit of the exact profile)", "pull"],
                          m["B3"]["rows"]))]
    return next(c for c in claims if c.id == ident)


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


def measure_avalanche(rows, plans=None, quick=False):
    """P10: once a link is cut, the next along the same diagonal is very likely cut too (§2). Judged by
    the conditional probability against the unconditional one, not by its size alone: where nearly every
    grain slips (R_c <= 0.6), P(cut) is near 1/2 a link and the conditional near 1 in any case of strong
    arching, so the rule is the ratio P(next cut | cut) / P(cut), above 1 by SIGMAS total errors (both
    probabilities' errors: the larger of the binomial one and the scatter over the L, one silo each), and
    the conditional above 1/2; beside it, how far the conditional lies from independence towards
    certainty, (P(next | cut) - P(cut)) / (1 - P(cut))."""
    at = {(float(value_of(p, "arching.R_c")), float(value_of(p, "lattice.L"))): d for p, _, d in rows["silo_rc_L"]
          if "fields/q" in d}
    Rcs = sorted({r for r, _ in at if r < 1})
    Ls = sorted({L for _, L in at})
    per = {k: chained_removals(d) for k, d in at.items()}

    def error(p, n, each):
        binomial = math.sqrt(p * (1 - p) / n) if n else np.nan
        scatter = float(np.std(each, ddof=1) / math.sqrt(len(each))) if len(each) > 1 else np.nan
        return float(np.nanmax([binomial, scatter]))

    found, cells = {}, []
    for r in Rcs:
        counts = [per[(r, L)] for L in Ls if (r, L) in per]
        chained, cut_next, cut, links = (sum(c[k] for c in counts) for k in range(4))
        cond = chained / cut_next if cut_next else np.nan
        base = cut / links if links else np.nan
        stat = error(cond, cut_next, [c / n for c, n, _, _ in counts if n > 0])
        base_err = error(base, links, [c / n for _, _, c, n in counts if n > 0])
        ratio = cond / base
        ratio_err = ratio * math.hypot(stat / cond, base_err / base)
        found[r] = (cond, stat, base, None, ratio, ratio_err, base_err)
        cells.append([f"{r:g}", f"{cut_next}", pm(cond, stat), pm(base, base_err), pm(ratio, ratio_err),
                      f"{(cond - base) / (1 - base):.3f}", ", ".join(f"{c / n:.3f}" for c, n, _, _ in counts if n > 0)])
    return dict(Rcs=Rcs, found=found, cells=cells, ref=min(Rcs, key=lambda r: abs(r - 0.5)))


def judge_avalanche(m):
    """P10: the ratio above 1 and the conditional above 1/2 (bound_verdict), every R_c by verdict_over."""
    states = {}
    for r in m["Rcs"]:
        cond, stat, _, _, ratio, ratio_err, _ = m["found"][r]
        both = [bound_verdict(ratio, ratio_err, 0.0, 1.0, "above"), bound_verdict(cond, stat, 0.0, 0.5, "above")]
        states[r] = ("holds" if all(w == "holds" for w in both) else "contradicted" if "contradicted" in both else
                     "undecided")
    return dict(word=verdict_over({f"R_c = {r:g}": states[r] for r in m["Rcs"]}), states=states)


def draw_avalanche(plt, m):
    Rcs, found = m["Rcs"], m["found"]
    fig, ax = plt.subplots(figsize=(5.5, 4.4))
    ax.errorbar(Rcs, [found[r][0] for r in Rcs], yerr=[found[r][1] for r in Rcs], fmt="o-", capsize=2,
                label="P(next link cut, given a cut link)")
    ax.errorbar(Rcs, [found[r][2] for r in Rcs], yerr=[found[r][6] for r in Rcs], fmt="s--", capsize=2,
                label="P(link cut)")
    ax.axhline(0.5, color="k", lw=0.8, ls=":", label="1/2")
    ax.set_xlabel("$R_c$")
    ax.set_ylabel("probability")
    ax.set_ylim(0, 1.05)
    twin = ax.twinx()
    twin.errorbar(Rcs, [found[r][4] for r in Rcs], yerr=[found[r][5] for r in Rcs], fmt="^:", color="C2", capsize=2,
                  label="ratio (right axis)")
    twin.axhline(1.0, color="C2", lw=0.6, ls="-.")
    twin.set_ylabel("P(next cut | cut) / P(cut)", color="C2")
    twin.set_ylim(0, max(found[r][4] for r in Rcs) * 1.15)
    lines = ax.get_legend_handles_labels()
    more = twin.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.0),
              ncol=2, frameon=False)
    return fig


def write_avalanche(m, judged, figure="P10_static_avalanche"):
    found, ref, word = m["found"], m["ref"], judged["word"]
    cells = [row + [judged["states"][r]] for row, r in zip(m["cells"], m["Rcs"])]
    return Claim(
        "P10", "Once the slip rule cuts a link, the grain below along the same diagonal receives a much larger force "
        "from that side and very likely has its corresponding link cut too: a static avalanche, the formation of "
        "an arch.", "§2 (The SAM), paragraph after the slip rule", "A cut link is very likely followed by the next",
        f"P(next link along the diagonal cut, given a cut link) / P(cut link), R_c = {ref:g}", found[ref][4],
        found[ref][5], 0.0, 1.0, word, ["silo_rc_L"], figure,
        "The conditional probability that the next link along the same diagonal is cut, given a cut link, against "
        "R_c (pooled over the L of the campaign), beside the unconditional probability of a cut link and 1/2; "
        "their ratio on the right axis (1: independent links).",
        "From the kept fields q+(i, n) of each point's first silo (campaign `silo_rc_L`, wall columns left out): a "
        "cut left link (q+ = 1) followed by a cut left link of grain (i+1, n+1), and the mirror image. Where nearly "
        "every grain slips (R_c ≤ 0.6: P(cut) is near 1/2 a link), a conditional probability near 1 says little "
        "by itself, so \"very likely\" is judged against the unconditional probability: the ratio P(next cut | cut) "
        f"/ P(cut) above 1 by {SIGMAS:g} total errors (both probabilities' errors, each the larger of the binomial "
        "one and the scatter over the L, one silo each, independent), and the conditional above 1/2. Beside it, "
        "(P(next | cut) - P(cut)) / (1 - P(cut)): 0 for independent links, 1 where a cut always continues.\n\n"
        + table(["R_c", "cut links with a next", "P(next cut, given a cut)", "P(cut)", "ratio",
                 "from independence to certainty", "by L", "verdict"], cells))


# P17 -----------------------------------------------------------------------------------------------------

TOP = 0.05  # P17: the heaviest links, as a fraction of all


def heavy_share(w, q, keep=None):
    """The share of the load carried down by the heaviest TOP of links in the lower half of a silo's fields
    (each grain's two links carry w q+ and w (1 - q+); wall columns left out), over the rows `keep` (a mask
    of the lower half's rows; all where None)."""
    H = w.shape[0]
    w, q = w[H // 2:, 1:-1], q[H // 2:, 1:-1]
    if keep is not None:
        w, q = w[keep], q[keep]
    on = w > 0
    links = np.sort(np.r_[(w * q)[on], (w * (1 - q))[on]])[::-1]
    return float(links[:max(1, int(TOP * links.size))].sum() / links.sum())


def measure_paths(rows, plans=None, quick=False):
    """P17: "clear stress paths are present and carry an important part of the total weight" (§1). The
    rule (fixed before this report's rerun): in the first silo of each point of campaign `silo_rc_L`, the
    share of the load carried by the heaviest TOP of links (lower half of the silo), against the same share
    in the q-model silo of the same L (R_c = 1, common random numbers); the error of their difference by
    jackknife over 16 blocks of rows. Paths carry more than the q-model's inhomogeneity where the
    difference is above 0 by SIGMAS total errors (sam_cli.limits.bound_verdict); judged at the largest L,
    the R_c combined as sam_cli.limits.verdict_over does."""
    at = {(float(value_of(p, "arching.R_c")), float(value_of(p, "lattice.L"))): d for p, _, d in rows["silo_rc_L"]
          if "fields/q" in d}
    Rcs, Ls = sorted({r for r, _ in at}), sorted({L for _, L in at})
    arching, big = [r for r in Rcs if r < 1], Ls[-1]
    share, excess = {}, {}
    for (r, L), d in at.items():
        w, q = d["fields/w"][0], d["fields/q"][0]
        share[(r, L)] = heavy_share(w, q)
    for r in arching:
        for L in Ls:
            d, base = at[(r, L)], at[(1.0, L)]
            n = d["fields/w"].shape[1] - d["fields/w"].shape[1] // 2
            group = unit_groups(np.arange(n))

            def diff(keep):
                return (heavy_share(d["fields/w"][0], d["fields/q"][0], keep)
                        - heavy_share(base["fields/w"][0], base["fields/q"][0], keep))

            value = share[(r, L)] - share[(1.0, L)]
            excess[(r, L)] = (value, float(jackknife_groups(diff, group, value)))
    return dict(Rcs=Rcs, Ls=Ls, big=big, share=share, excess=excess, arching=arching,
                strongest=max(arching, key=lambda r: excess[(r, big)][0]))


def judge_paths(m):
    """P17: the excess over the q-model above 0 by SIGMAS total errors at the largest L (bound_verdict),
    the R_c by verdict_over."""
    words = {r: bound_verdict(*m["excess"][(r, m["big"])], 0.0, 0.0, "above") for r in m["arching"]}
    return dict(word=verdict_over({f"R_c = {r:g}": words[r] for r in m["arching"]}), at=words)


def draw_paths(plt, m):
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for r in m["Rcs"]:
        ax.plot(m["Ls"], [m["share"][(r, L)] for L in m["Ls"]], "o-" if r < 1 else "s-k", ms=3,
                label=f"R_c = {r:g}" + (" (q-model)" if r >= 1 else ""))
    ax.set_xscale("log")
    ax.set_xticks(m["Ls"], [f"{L:g}" for L in m["Ls"]])
    ax.minorticks_off()
    ax.set_xlabel("$L$ (b = 5)")
    ax.set_ylabel(f"share of the load on the heaviest {100 * TOP:g} % of links")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=6, ncol=2)
    return fig


def write_paths(m, judged, figure="P17_stress_paths"):
    big, r, Ls, share = m["big"], m["strongest"], m["Ls"], m["share"]
    cells = [[f"{q:g}" + (" (q-model)" if q >= 1 else "")] + [f"{share[(q, L)]:.3f}" for L in Ls]
             + ([pm(*m["excess"][(q, big)]), judged["at"][q]] if q < 1 else ["—", "—"]) for q in m["Rcs"]]
    return Claim(
        "P17", "Stress propagation in granular media is strongly inhomogeneous: clear stress paths are present and "
        "carry an important part of the total weight (the paper's picture of arching, which the model is built to "
        "reproduce).", "§1 (Introduction), paragraph on arching", "Clear stress paths carry much of the weight",
        f"share of the load on the heaviest {100 * TOP:g} % of links, arching less q-model, R_c = {r:g}, L = {big:g}",
        *m["excess"][(r, big)], 0.0, 0.0, judged["word"], ["silo_rc_L"], figure,
        f"The share of the load carried down by the heaviest {100 * TOP:g} % of links (lower half of the first silo of "
        "each point) against L at each R_c; black: the q-model (R_c = 1), whose loads are inhomogeneous too.",
        f"From the kept fields w(i, n) and q+(i, n) of each point's first silo (campaign `silo_rc_L`): each grain's "
        f"two links carry w q+ and w (1 - q+) down; the share of the lower half's load carried by its heaviest "
        f"{100 * TOP:g} % of links, at every point, and at the largest L the difference to the q-model silo of the "
        "same L (the same random numbers: a paired comparison), with its error by jackknife over 16 blocks of rows. "
        f"Paths carry more of the weight than the q-model's own inhomogeneity where that difference is above 0 by "
        f"{SIGMAS:g} total errors: "
        + "; ".join(f"R_c = {q:g}: {pm(*m['excess'][(q, big)])} ({judged['at'][q]})" for q in m["arching"]) + ".\n\n"
        + table(["R_c"] + [f"L = {L:g}" for L in m["Ls"]] + [f"less the q-model, L = {big:g}", "verdict"], cells))
