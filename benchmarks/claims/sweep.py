"""The R_c-sweep statements: P3 (Delta against dR_c), P4 (P(Delta) ~ 1/Delta), P11 (a very small change
sometimes rearranges)."""

import math

import numpy as np

from sam_cli.estimators import jackknife_groups, rank_correlation, truncated_power_law_mle, unit_groups
from sam_cli.limits import SIGMAS, agrees, bound_verdict, bound_verdict_of, total, verdict_over
from benchmarks.claims.common import Claim, NEGLIGIBLE, SINGLE, asymptotic_verdict, extrapolate, pm, pm2, table, value_of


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


def measure_delta(rows, plans=None, quick=False):
    """P4's record: the exponent of P(Delta) on each fixed window at every L and its limit in L; the flat
    decades beside; Delta P(Delta) of every L over its whole range."""
    rows = rows["sweep_L"]
    Ls = [float(value_of(p, "lattice.L")) for p, _, _ in rows]
    fits = {w: [window_exponent(*jumps(d), *w) for _, _, d in rows] for w in WINDOWS_DELTA}
    limits = {w: extrapolate(Ls, [v for v, _ in fits[w]], [e for _, e in fits[w]]) for w in WINDOWS_DELTA}
    # the decades where the local exponent is flat, and the limit of the exponent there (shown beside)
    flat = [flat_decades(d["delta/decade_edges"], d["delta/local_exponent"], d["delta/local_exponent_err"])
            for _, _, d in rows]
    have = [k for k, f in enumerate(flat) if f is not None]
    flat_limit = extrapolate([Ls[k] for k in have], [flat[k][4] for k in have], [flat[k][5] for k in have])
    e_inf, stat, syst, chi2, _, found = flat_limit
    main, other = WINDOWS_DELTA
    steps = [fits[w][-1][0] - fits[w][-2][0] if len(Ls) > 1 else np.nan for w in WINDOWS_DELTA]
    one_law = [agrees(a[0] - b[0], a[1], b[1], 0.0) for a, b in zip(fits[main], fits[other])]
    curves = []
    for _, _, d in rows:
        delta = jumps(d)[0]
        delta = delta[delta > 0]
        edges = np.logspace(np.floor(np.log10(delta.min())), np.ceil(np.log10(delta.max())),
                            int(2 * (np.ceil(np.log10(delta.max())) - np.floor(np.log10(delta.min())))) + 1)
        counts = np.histogram(delta, edges)[0]
        centre = np.sqrt(edges[:-1] * edges[1:])
        compensated = centre * counts / (delta.size * np.diff(edges))  # Delta P(Delta): flat for 1/Delta
        curves.append((centre[counts > 0], compensated[counts > 0]))
    cells, local = [], []
    for (point, s, d), L, a, b, f in zip(rows, Ls, fits[main], fits[other], flat):
        span = (f"{f[2]:.0e}–{f[3]:.0e} ({f[0]} decades, χ²/dof {f[6]:.2g})", pm(f[4], f[5])) if f else ("none", "—")
        cells.append([f"{L:g}", int(s["n_silos"]), int(s["n_rearrangements"]), f"{jumps(d)[0].min():.1e}", *span,
                      pm(*a), pm(*b)])
        dec, xx, xe = d["delta/decade_edges"], d["delta/local_exponent"], d["delta/local_exponent_err"]
        ok = np.isfinite(xx) & np.isfinite(xe)
        local.append([f"{L:g}", "; ".join(f"{dec[k]:.0e}: {pm(xx[k], xe[k])}" for k in range(xx.size) if ok[k])])
    return dict(Ls=Ls, fits=fits, limits=limits, flat=flat, have=have, limit=(e_inf, stat, syst), flat_found=found,
                steps=steps, one_law=one_law, curves=curves, cells=cells, local=local)


def judge_delta(m):
    """P4's rule: per window, the exponent's limit in L judged against 1 (sam_cli.limits); the sentence is
    about the large rearrangements ("as probable as small ones"), so the window [1e-6, 0.1) is the one it
    is about and its limit the decisive value; the lower window [1e-9, 1e-4) reads it at small Delta;
    where the two disagree, undecided with both. The flat decades (far below, down to 1e-16) beside."""
    Ls, fits, limits, flat, have = m["Ls"], m["fits"], m["limits"], m["flat"], m["have"]
    words = {w: asymptotic_verdict(list(fits[w]), limits[w][5], 1.0, f"L beyond {Ls[-1]:g}") for w in WINDOWS_DELTA}
    flat_word = asymptotic_verdict([(flat[k][4], flat[k][5]) for k in have], m["flat_found"], 1.0,
                                   f"L beyond {Ls[-1]:g}, and a flat range that holds its place")
    main, other = WINDOWS_DELTA
    if words[main].split(":")[0].split(";")[0] == words[other].split(":")[0].split(";")[0]:
        word = words[main]
    else:
        word = (f"undecided: the windows disagree: on [{main[0]:g}, {main[1]:g}) (the large rearrangements the "
                f"sentence is about) {words[main].split(';')[0]} ({pm2(*limits[main][:3])}), on [{other[0]:g}, "
                f"{other[1]:g}) {words[other].split(';')[0]} ({pm2(*limits[other][:3])})")
    return dict(word=word, windows=words, flat_word=flat_word)


def draw_delta(plt, m):
    Ls, fits, limits, flat, have = m["Ls"], m["fits"], m["limits"], m["flat"], m["have"]
    e_inf, stat, syst = m["limit"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for (centre, compensated), L, f in zip(m["curves"], Ls, flat):
        line = ax.plot(centre, compensated, "o-", ms=2.5, lw=0.6, label=f"L = {L:g}")[0]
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
    return fig


def write_delta(m, judged, figure="P4_P_delta"):
    Ls, limits, steps, one_law, cells, local = (m[k] for k in ("Ls", "limits", "steps", "one_law", "cells", "local"))
    word, words = judged["word"], judged["windows"]
    e_inf, stat, syst = m["limit"]
    main, other = WINDOWS_DELTA
    return Claim(
        "P4", "The relative jumps Δ of W at the rearrangements are distributed as P(Δ) ~ 1/Δ: large rearrangements "
        "are as likely as small ones (per decade).", "§2 (The SAM), paragraph on perturbing R_c",
        "P(Δ) ~ 1/Δ", f"exponent of P(Δ) on [{main[0]:g}, {main[1]:g}), L → ∞", *limits[main][:3], 1.0, word,
        ["sweep_L"], figure,
        "Left: Δ P(Δ) (compensated: flat for 1/Δ) of every rearrangement of W(R_c) on R_c = 0.3–0.6 (b = 5) over "
        "the whole observed range, each L's flat decades shaded, the declared window dotted. Right: the exponent on "
        "the two fixed windows and on each L's flat decades (diamonds) against 1/L, with their limits (open symbols "
        "at 1/L = 0) where the sequences converged.",
        "Every breakpoint of W(R_c) on [0.3, 0.6] found exactly (campaign `sweep_L`, b = 5). The rule (fixed before "
        "this report's rerun): on each fixed window, the maximum-likelihood exponent of a power law truncated to it "
        "(errors by jackknife over 16 groups of silos) at every L, and its limit in L (docs/accuracy.md section 7), "
        "judged against 1. The sentence reads 1/Δ as \"large rearrangements as probable as small ones\" (§2): it "
        f"is about the large Δ, so the window [{main[0]:g}, {main[1]:g}) is the one it is about and its limit the "
        f"decisive value ({pm2(*limits[main][:3])}: {words[main]}); the window [{other[0]:g}, {other[1]:g}) reads the "
        f"law at small Δ ({pm2(*limits[other][:3])}: {words[other]}); where the two windows' verdicts differ, the "
        "verdict is undecided with both. Between the last two L the exponents still move by "
        f"{steps[0]:+.3f} and {steps[1]:+.3f}; the two windows' exponents agree within {SIGMAS:g} σ (one power law "
        f"over both) at L = {', '.join(f'{L:g}' for L, same in zip(Ls, one_law) if same) or 'none'}. Beside it, not "
        "judged (the first rule of this statement): the longest run of decades whose local exponents (maximum "
        "likelihood per decade, jackknife errors) are one constant (χ² p ≥ 0.01 of their weighted mean), that "
        f"constant, and its limit in L ({pm2(e_inf, stat, syst)}; n/a where the sequence has not converged: "
        f"{judged['flat_word']}); those decades lie far below the large rearrangements. The local exponent per decade is "
        "in the appendix.\n\n"
        + table(["L", "silos", "rearrangements", "smallest Δ", "flat decades", "exponent there",
                 f"on [{main[0]:g}, {main[1]:g})", f"on [{other[0]:g}, {other[1]:g})"], cells),
        "#### P4: the local exponent of P(Δ) per decade (decade from)\n\n" + table(["L", "local exponents"], local))


def measure_sometimes(rows, plans=None, quick=False):
    """P11's record: the probability of a rearrangement per decade of dR_c at every L."""
    rows = rows["sweep_L"]
    return dict(Ls=[float(value_of(p, "lattice.L")) for p, _, _ in rows],
                probability=[d["perturb/probability"] for _, _, d in rows],
                error=[d["perturb/probability_err"] for _, _, d in rows], edges=rows[-1][2]["perturb/decade_edges"])


def judge_sometimes(m):
    """P11: "sometimes ... sometimes not" holds in a decade where the probability lies strictly between 0 and
    1 by SIGMAS sigma (two bounds, sam_cli.limits.bound_verdict), among P3's very small changes (at most
    SINGLE rearrange); it holds at an L with such a decade."""
    states, inside = {}, {}
    for L, prob, err in zip(m["Ls"], m["probability"], m["error"]):
        inside[L] = np.array([bound_verdict(a, b, 0.0, 0.0, "above") == "holds" and
                              bound_verdict(a, b, 0.0, 1.0, "below") == "holds" for a, b in zip(prob, err)], dtype=bool)
        small = prob <= SINGLE  # P3's "very small changes": decades where at most SINGLE of them rearrange
        k = int(np.flatnonzero(small & inside[L])[0]) if (small & inside[L]).any() else 0
        states[L] = (float(prob[k]), float(err[k]), bool((small & inside[L]).any()), k)
    # per L: holds with a very small decade strictly inside (0, 1); contradicted where no very small change
    # ever rearranged (none of the very small decades has a rearrangement: "never"); undecided otherwise
    per_L = {}
    for L, prob in zip(m["Ls"], m["probability"]):
        small = prob <= SINGLE
        per_L[L] = ("holds" if states[L][2] else "contradicted" if small.any() and not (prob[small] > 0).any() else
                    "undecided: no very small decade lies strictly between 0 and 1 by 4 σ")
    return dict(word=verdict_over({f"L = {L:g}": w for L, w in per_L.items()}), states=states, inside=inside)


def write_sometimes(m, judged, figure="P3_delta_vs_dRc"):
    word, states, edges, big = judged["word"], judged["states"], m["edges"], m["Ls"][-1]
    cells = [[f"{L:g}"] + [pm(a, b) + (" ✓" if ok else "") for a, b, ok in zip(prob, err, judged["inside"][L])]
             for L, prob, err in zip(m["Ls"], m["probability"], m["error"])]
    k = states[big][3]
    return Claim(
        "P11", "A very small change of R_c sometimes rearranges the stress-path network and sometimes does not.",
        "§2 (The SAM), paragraph on perturbing R_c", "A very small change sometimes rearranges, sometimes not",
        f"P(rearrangement) for dR_c in [{edges[k]:.0e}, {edges[k + 1]:.0e}), L = {big:g}", states[big][0], states[big][1],
        0.0, None, word, ["sweep_L"], figure,
        "As P3: the perturbation experiment.",
        "The perturbation experiment of campaign `sweep_L` (R_c uniform in the window, dR_c log-uniform over six "
        "decades from 1e-8): the probability that the change rearranges the network, per decade of dR_c (jackknife "
        f"errors over groups of silos). \"Sometimes ... sometimes not\" holds in a decade where it lies strictly "
        f"between 0 and 1 by {SIGMAS:g} σ (✓); the statement is about very small changes, read as in P3: the decades "
        f"where at most {100 * SINGLE:g} % of the perturbations rearrange. It holds at an L where such a decade has "
        "a ✓; the decisive value is the smallest such decade at the largest L.\n\n" + table(["L"] + [f"[{a:.0e}, {b:.0e})" for a, b in zip(edges[:-1], edges[1:])], cells))


LIKELY = (1e-3, 1e-2)  # P15: the decade of dR_c read as "small perturbations" (the largest the experiment makes)


def measure_likely(rows, plans=None, quick=False):
    """P15: the network is "very likely to rearrange under small perturbations" (§2). The rule (fixed before
    this report's rerun): the probability that a change of R_c in the decade LIKELY rearranges the network
    (the perturbation experiment's, jackknife errors), above 1/2 by SIGMAS total errors at an L (the
    statement holds there), below it by as much (contradicted there); and its limit in L by sam_cli.limits,
    judged the same way: holds where every L from some L on and the limit are above 1/2, holds
    asymptotically where the limit is and some smaller L are not, undecided without a limit (with the
    finite-L reading said)."""
    rows = rows["sweep_L"]
    Ls = [float(value_of(p, "lattice.L")) for p, _, _ in rows]
    values = []
    for _, _, d in rows:
        k = int(np.argmin(np.abs(np.log10(d["perturb/decade_edges"][:-1] / LIKELY[0]))))
        values.append((float(d["perturb/probability"][k]), float(d["perturb/probability_err"][k])))
    e_inf, stat, syst, _, _, found = extrapolate(Ls, [v for v, _ in values], [e for _, e in values])
    return dict(Ls=Ls, values=values, limit=(e_inf, stat, syst), found=found)


def judge_likely(m):
    """P15's rule (measure_likely's docstring), by sam_cli.limits.bound_verdict."""
    Ls, values, (e_inf, stat, syst), found = m["Ls"], m["values"], m["limit"], m["found"]
    words = {L: bound_verdict(v, e, 0.0, 0.5, "above") for L, (v, e) in zip(Ls, values)}
    limit_word = (bound_verdict_of(found, 0.5, "above") if found.converged
                  else f"undecided: no limit in L ({found.reason})")
    held = [L for L in Ls if words[L] == "holds"]
    from_on = next((L for L in Ls if all(words[M] == "holds" for M in Ls if M >= L)), None)
    if limit_word == "holds":
        word = "holds" if len(held) == len(Ls) else "holds asymptotically"
    elif limit_word == "contradicted":
        word = "contradicted"
    elif from_on is not None:
        word = (f"undecided: above 1/2 by {SIGMAS:g} σ at L = {from_on:g}–{Ls[-1]:g} (" + ", ".join(
            f"{v:.3f}" for L, (v, _) in zip(Ls, values) if L >= from_on) + f"), rising with L; its limit in L: "
                + limit_word.removeprefix("undecided: "))
    else:
        word = f"undecided: {limit_word.removeprefix('undecided: ')}"
    return dict(word=word, at=words, limit=limit_word)


def write_likely(m, judged, figure="P3_delta_vs_dRc"):
    Ls, values, words = m["Ls"], m["values"], judged["at"]
    rows = [[f"{L:g}", pm(v, e), words[L]] for L, (v, e) in zip(Ls, values)]
    return Claim(
        "P15", "The stress-path network is very likely to rearrange under small perturbations of R_c.",
        "§2 (The SAM), paragraph on the stress-path network (before perturbing R_c)",
        "The network very likely rearranges under small perturbations",
        f"P(rearrangement) for dR_c in [{LIKELY[0]:.0e}, {LIKELY[1]:.0e}), L → ∞", *m["limit"], None, judged["word"],
        ["sweep_L"], figure, "As P3: the perturbation experiment.",
        "The perturbation experiment of campaign `sweep_L` (R_c uniform in [0.3, 0.6], dR_c log-uniform over six "
        f"decades from 1e-8): the probability that a change of R_c in [{LIKELY[0]:.0e}, {LIKELY[1]:.0e}) rearranges "
        "the network (the largest changes of the experiment, 0.1-1 % of R_c: small perturbations by the paper's "
        f"reading), per L (jackknife errors over groups of silos). \"Very likely\" is read as above 1/2 by "
        f"{SIGMAS:g} total errors; the probability rises with L, so its limit in L (sam_cli.limits: "
        f"{pm2(*m['limit'])}; {judged['limit']}) is judged too.\n\n" + table(["L", "P(rearrangement)", "verdict at L"], rows))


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


SCATTER = 20000  # P3's figure: at most this many of the largest L's rearranging perturbations (a fixed random subset)


def measure_perturb(rows, plans=None, quick=False):
    """P3's record: per L, the rank correlation of Delta and dR_c over the very small changes that rearrange;
    what its figure draws."""
    rows = rows["sweep_L"]
    Ls = [float(value_of(p, "lattice.L")) for p, _, _ in rows]
    per_L, cells, decades = [], [], []
    for (point, s, d), L in zip(rows, Ls):
        mask, lo, hi = small_changes(d, SINGLE)
        rho, rho_err, slope, slope_err, n = correlation(d, mask)
        rho2, rho2_err = correlation(d, small_changes(d, SINGLE / 3)[0])[:2]
        syst = abs(rho2 - rho) if np.isfinite(rho2) else np.nan
        per_L.append((L, rho, rho_err, syst, slope, slope_err, n))
        span = f"[{lo.min():.0e}, {hi.max():.0e})" if lo.size else "none"
        ks = d["perturb/ks_pvalue"]
        cells.append([f"{L:g}", int(s["perturb_n"]), span, n, pm2(rho, rho_err, syst), pm(rho2, rho2_err),
                      pm(slope, slope_err), ", ".join(f"{v:.2g}" for v in ks if np.isfinite(v)) or "—"])
        pr, pe = d["perturb/probability"], d["perturb/probability_err"]
        decades.append([f"{L:g}"] + [pm(a, b) for a, b in zip(pr, pe)])
    d = rows[-1][2]
    mask = small_changes(d, SINGLE)[0]
    moved = np.flatnonzero(d["perturb/rearranged"].astype(bool))
    shown = np.sort(np.random.Generator(np.random.PCG64(0)).permutation(moved)[:SCATTER])
    figure = dict(curves=[(d["perturb/decade_edges"], d["perturb/n_rearranged"] > 0, d["perturb/probability"],
                           d["perturb/probability_err"]) for _, _, d in rows],
                  dRc=d["perturb/dRc"][shown], delta=d["perturb/delta"][shown], small=mask[shown],
                  median=float(np.median(d["perturb/delta"][mask])) if mask.any() else np.nan,
                  quartiles=d["perturb/delta_quartiles"], edges=d["perturb/decade_edges"], moved=int(moved.size))
    return dict(Ls=Ls, per_L=per_L, cells=cells, decades=decades, figure=figure, edges=d["perturb/decade_edges"],
                per_silo=[int(s["perturb_n"] / s["n_silos"]) for _, s, _ in rows])


def judge_perturb(m):
    """P3's rule, per L: no correlation where |rho| lies below NEGLIGIBLE by SIGMAS total errors, a
    correlation where above it by as much (sam_cli.limits.bound_verdict); the L combined."""
    per_L = m["per_L"]
    said = {t[0]: bound_verdict(abs(t[1]), t[2], t[3], NEGLIGIBLE, "below") for t in per_L}
    word = verdict_over({f"L = {L:g}": w for L, w in said.items()})
    if word.startswith("undecided"):
        word += " (more silos there would decide)"
    return dict(word=word, states=[w.split(":")[0] for w in said.values()])


def draw_perturb(plt, m):
    last, f = m["per_L"][-1], m["figure"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for (edges, ok, prob, err), L in zip(f["curves"], m["Ls"]):
        mids = np.sqrt(edges[:-1] * edges[1:])
        ax.errorbar(mids[ok], prob[ok], yerr=[np.minimum(err[ok], 0.9 * prob[ok]), err[ok]], fmt="o-", ms=3, capsize=2,
                    label=f"L = {L:g}")
    if ok.any():  # through the largest L's first populated decade
        k = int(np.argmax(ok))
        g = np.geomspace(edges[0], edges[-1], 10)
        ax.plot(g, prob[k] * g / mids[k], "k--", lw=0.8, label=r"$\propto \delta R_c$")
    ax.axhline(SINGLE, color="0.5", ls=":", lw=0.8, label=f"'very small': at most {SINGLE:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\delta R_c$ (decade centre)")
    ax.set_ylabel("probability of a rearrangement")
    ax.legend(fontsize=7)
    small = f["small"]
    ax2.loglog(f["dRc"][~small], f["delta"][~small], ".", ms=1.5, color="0.75", label="larger δR_c")
    ax2.loglog(f["dRc"][small], f["delta"][small], ".", ms=2, color="C0", label="very small δR_c")
    q, edges = f["quartiles"], f["edges"]
    mids = np.sqrt(edges[:-1] * edges[1:])
    okq = np.isfinite(q[:, 1])
    ax2.errorbar(mids[okq], q[okq, 1], yerr=[q[okq, 1] - q[okq, 0], q[okq, 2] - q[okq, 1]], fmt="s", color="k",
                 capsize=3, label="median and quartiles per decade")
    if np.isfinite(f["median"]):
        ax2.axhline(f["median"], color="k", ls="--", lw=0.8, label="no correlation (flat at the median)")
    ax2.set_xlabel(r"$\delta R_c$")
    ax2.set_ylabel(r"$\Delta$ given a rearrangement")
    ax2.set_title(f"L = {last[0]:g}: ρ = {pm2(*last[1:4])}; {min(SCATTER, f['moved'])} of {f['moved']} "
                  "rearrangements drawn", fontsize=9)
    ax2.legend(fontsize=6)
    return fig


def write_perturb(m, judged, figure="P3_delta_vs_dRc"):
    Ls, last, decades, word, edges = m["Ls"], m["per_L"][-1], m["decades"], judged["word"], m["edges"]
    cells = [row + [state] for row, state in zip(m["cells"], judged["states"])]
    return Claim(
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
            f"{n}" for n in m["per_silo"]) + " perturbations per silo at L = "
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
            ["L"] + [f"[{a:.0e}, {b:.0e})" for a, b in zip(edges[:-1], edges[1:])], decades))
