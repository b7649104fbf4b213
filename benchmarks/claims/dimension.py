"""Statement P14: arching is more pronounced in two dimensions than in three (§2), measured on the same
silo in 2D and 3D (docs/model.md section 9), campaigns `dimension` (silos) and `dimension_sweep` (R_c
sweeps).

How it is judged (a rule fixed before this report's rerun; the first rule, a limit in L, is shown as
the old reading). The paper's words are an expectation about silos of its sizes ("arching effects are expected
to be more pronounced than in three dimensions"): an inequality at finite size, not a law about
L -> oo. Arching's effect in a dimension is the factor by which the slip rule shortens the Janssen
length at a half-width L: A_d(R_c, L) = lambda_L,d / lambda_d(R_c, L), with the q-model's exact slowest
decay length lambda_L,d (docs/model.md sections 7.1 and 9; the campaign's own q-model points, H = 10 L,
are shallower than their lambda_L from L = 20 on, so their fitted lambda is not the q-model's). Since
lambda_L,3D = lambda_L,2D / 2 exactly, rho(R_c, L) = A_2D / A_3D = 2 lambda_3D(R_c, L) / lambda_2D(R_c, L);
its error from the two lengths' jackknife errors, its systematic error the change when lambda is the
depth where the paired profile reaches (1 - 1/e) W_sat instead of the Janssen fit (as B2 does). The
statement holds at a point where rho lies above 1 by more than 4 total errors
(sam_cli.limits.bound_verdict), is contradicted where it lies below 1 by as much, and the points (every
arching R_c and L) combine as sam_cli.limits.verdict_over does. How rho moves with L (its change per
doubling of L), the old reading (A from the campaign's R_c = 1 points, rho extrapolated to L -> oo by
sam_cli.limits) and the other observables (the spread of W, the walls' share of the weight, the tail of
P(w), P(Delta) of static avalanches, each relative to its own dimension's q-model where that means
something) are shown beside it, each with its error, not judged.
"""

import math

import numpy as np

from sam_cli.limits import SIGMAS, bound_verdict, bound_verdict_of, total, verdict_over
from benchmarks.claims.common import Claim, extrapolate, pm, pm2, table, value_of
from benchmarks.claims.silo import crossing_length, depth
from sam_cli.lattice import q_model_screening_length, q_model_screening_length_3d


def measure_dimension(rows, plans=None, quick=False):
    """P14's record: rho(R_c, L) at every point and its old limits, and the observables beside it, from the
    campaigns `dimension` and `dimension_sweep` ({campaign: rows}); numbers only (judge_dimension gives
    the words)."""
    rows, sweep_rows = rows["dimension"], rows.get("dimension_sweep", [])
    at = {}
    for point, s, d in rows:
        key = (int(value_of(point, "lattice.dimension")), float(value_of(point, "arching.R_c")),
               float(value_of(point, "lattice.L")))
        at[key] = (s, d)
    Rcs = sorted({k[1] for k in at})
    Ls = sorted({k[2] for k in at})
    arching = [r for r in Rcs if r < 1]

    def lam(dim, r, L, crossing):
        s, d = at[(dim, r, L)]
        value = crossing_length(d, s) if crossing else s["lambda"]
        return value, s["lambda_err"] * (value / s["lambda"] if crossing else 1.0)

    def rho(r, L, crossing=False):
        """A_2D / A_3D and its error (independent errors of the four lengths)."""
        parts = [lam(2, 1.0, L, crossing), lam(2, r, L, crossing), lam(3, 1.0, L, crossing), lam(3, r, L, crossing)]
        value = parts[0][0] / parts[1][0] / (parts[2][0] / parts[3][0])
        return value, value * math.sqrt(sum((e / v) ** 2 for v, e in parts))

    m = dict(Rcs=Rcs, Ls=Ls, arching=arching, rho={}, limits={}, exact={}, primary={}, per_doubling={}, found={},
             A={(dim, r, L): at[(dim, 1.0, L)][0]["lambda"] / at[(dim, r, L)][0]["lambda"]
                          for (dim, r, L) in at if r < 1})
    # the check beside the rule: the q-model's exact slowest mode instead of its R_c = 1 point, which is
    # shallower than its own lambda once lambda_L > H = 10 L (L >= 20 in 3D, L >= 40 in 2D)
    shallow = sorted({L for (dim, r, L) in at if r >= 1 and (q_model_screening_length(L) if dim == 2 else
                                                             q_model_screening_length_3d(L)) > depth(at[(dim, r, L)][1])})
    m["shallow"] = shallow
    for r in arching:
        values = [rho(r, L) for L in Ls]
        crossed = [rho(r, L, True) for L in Ls]
        m["rho"][r] = values
        m["exact"][r] = [q_model_screening_length(L) / at[(2, r, L)][0]["lambda"]
                         / (q_model_screening_length_3d(L) / at[(3, r, L)][0]["lambda"]) for L in Ls]
        found, other = (extrapolate(Ls, [v for v, _ in seq], [e for _, e in seq])[5] for seq in (values, crossed))
        definition = abs(other.value - found.value) if found.converged and other.converged else np.nan
        syst = math.hypot(found.syst, definition) if found.converged else np.nan
        if not found.converged:
            syst = np.nan
        m["limits"][r] = (found.value, found.stat, syst, found.converged, found.reason, found.best, definition)
        m["found"][r] = (found, other)
        # the rule: rho = 2 lambda_3D / lambda_2D at every L, judged point by point against 1
        primary = []
        for L in Ls:
            (a2, e2), (a3, e3) = lam(2, r, L, False), lam(3, r, L, False)
            value = 2 * a3 / a2
            crossed = 2 * lam(3, r, L, True)[0] / lam(2, r, L, True)[0]
            primary.append((value, value * math.hypot(e2 / a2, e3 / a3), abs(crossed - value)))
        m["primary"][r] = primary
        w = np.array([1 / total(e, sy) ** 2 for _, e, sy in primary])
        steps = np.log2(np.array(Ls) / Ls[0])
        mean_step = np.average(steps, weights=w)
        m["per_doubling"][r] = (float(np.sum(w * (steps - mean_step) * [v for v, _, _ in primary])
                                      / np.sum(w * (steps - mean_step) ** 2)),
                                float(1 / math.sqrt(np.sum(w * (steps - mean_step) ** 2))))
    ref = min(arching, key=lambda r: abs(r - 0.5))
    m["ref"] = ref
    big = Ls[-1]
    m["beside"] = []
    for r in Rcs:
        row = [f"{r:g}" + (" (q-model)" if r >= 1 else "")]
        for dim in (2, 3):
            s, _ = at[(dim, r, big)]
            q = at[(dim, 1.0, big)][0]
            gain = s["W_relstd"] / q["W_relstd"]
            row += [pm(s["W_relstd"], s["W_relstd_err"]),
                    pm(gain, gain * math.hypot(s["W_relstd_err"] / s["W_relstd"], q["W_relstd_err"] / q["W_relstd"]))
                    if r < 1 else "1", f"{s['absorbed_mean'] / s['n_grains']:.4f}",
                    pm(s["w_bottom_tail_exponent"], s["w_bottom_tail_exponent_err"])
                    if np.isfinite(s["w_bottom_tail_exponent"]) else "no fit"]
        m["beside"].append(row)
    m["lambda_rows"] = [[f"{dim}D", f"{r:g}"] + [pm(*lam(dim, r, L, False)) for L in Ls] for dim in (2, 3) for r in Rcs]

    def slope(dim, r):
        """d ln lambda / d ln L between the two largest L, and its error."""
        (a, ea), (b, eb) = lam(dim, r, Ls[-2], False), lam(dim, r, Ls[-1], False)
        step = math.log(Ls[-1] / Ls[-2])
        return math.log(b / a) / step, math.hypot(ea / a, eb / b) / step

    m["scaling_rows"] = [[f"{dim}D", f"{r:g}"] + [f"{lam(dim, r, L, False)[0] / L:.3f}" for L in Ls] + [pm(*slope(dim, r))]
                         for dim in (2, 3) for r in arching]
    m["sweeps"] = []
    for point, s, _ in sorted(sweep_rows, key=lambda t: (value_of(t[0], "lattice.dimension"), value_of(t[0], "lattice.L"))):
        m["sweeps"].append([f"{int(value_of(point, 'lattice.dimension'))}D", f"{float(value_of(point, 'lattice.L')):g}",
                            int(s["n_silos"]), int(s["n_rearrangements"]), pm(s["delta_exponent"], s["delta_exponent_err"]),
                            pm(s["rearrangements_per_unit_Rc"], s["rearrangements_per_unit_Rc_err"])])
    return m


def judge_dimension(m):
    """P14's words (sam_cli.limits): the rule's bound at every point, combined; the old reading's."""
    arching, Ls = m["arching"], m["Ls"]
    points = {r: [bound_verdict(*v, 1.0, "above") for v in m["primary"][r]] for r in arching}
    old = {r: _verdict(m["rho"][r], m["limits"][r], *m["found"][r]) for r in arching}
    word = verdict_over({f"R_c = {r:g}, L = {L:g}": points[r][k] for r in arching for k, L in enumerate(Ls)})
    if word == "holds":
        word = (f"holds at L = {Ls[0]:g}–{Ls[-1]:g}, R_c = {', '.join(f'{r:g}' for r in arching)} (ρ above 1 "
                f"by {min((v - 1) / total(e, sy) for r in arching for v, e, sy in m['primary'][r]):.0f} or more "
                "total errors at every point)")
    return dict(word=word, points=points, old=old, old_word=verdict_over({f"R_c = {r:g}": old[r] for r in arching}))


def _verdict(values, limit_, found, other):
    """rho > 1 (sam_cli.limits.bound_verdict): in the limit where there is one (tested for its threshold,
    the definition of lambda an added systematic error), and at every L."""
    value, stat, syst, converged, reason, _, _ = limit_
    each = [bound_verdict(v, e, 0.0, 1.0, "above") for v, e in values]
    if not converged or not math.isfinite(syst):
        finite = (f"; at every L measured ρ is above 1 by more than {SIGMAS:g} σ ({min(v for v, _ in values):.3g}"
                  f"–{max(v for v, _ in values):.3g}), larger L would decide the limit" if all(w == "holds" for w in each)
                  else f"; at every L measured ρ is below 1 by more than {SIGMAS:g} σ"
                  if all(w == "contradicted" for w in each) else "")
        return f"undecided: no limit in L ({reason}){finite}"
    word = bound_verdict_of(found, 1.0, "above",
                            extra=lambda r: abs(other.value - r.value) if other.converged else math.nan)
    if word == "holds":
        return "holds" if all(w == "holds" for w in each) else "holds asymptotically"
    if word == "contradicted":
        return word
    return f"undecided: ρ_∞ = {value:.3g} lies within {SIGMAS:g} σ = {SIGMAS * total(stat, syst):.2g} of 1"


def draw_dimension(plt, m):
    Ls, arching = m["Ls"], m["arching"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for k, r in enumerate(arching):
        for dim, style in ((2, "o-"), (3, "s--")):
            a = [m["A"][(dim, r, L)] for L in Ls]
            ax.plot(Ls, a, style, color=f"C{k}", ms=4, label=f"{dim}D, R_c = {r:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(Ls, [f"{L:g}" for L in Ls])
    ax.xaxis.set_minor_formatter(plt.NullFormatter())
    ax.set_xlabel("$L$")
    ax.set_ylabel(r"$A = \lambda_{q\mathrm{-model}} / \lambda(R_c)$")
    ax.legend(fontsize=7, ncol=2)
    for k, r in enumerate(arching):
        primary = m["primary"][r]
        ax2.errorbar(Ls, [v for v, _, _ in primary], yerr=[total(e, sy) for _, e, sy in primary], fmt="o-", ms=4,
                     capsize=2, color=f"C{k}", label=f"R_c = {r:g}: 2 λ_3D / λ_2D")
        ax2.errorbar(Ls, [v for v, _ in m["rho"][r]], yerr=[e for _, e in m["rho"][r]], fmt="s:", ms=3, mfc="none",
                     capsize=2, color=f"C{k}", label=f"R_c = {r:g}: with the R_c = 1 points")
    ax2.axhline(1.0, color="k", ls="--", lw=0.8, label="ρ = 1: as pronounced in 3D")
    ax2.set_xscale("log")
    ax2.set_xticks(Ls, [f"{L:g}" for L in Ls])
    ax2.xaxis.set_minor_formatter(plt.NullFormatter())
    ax2.set_xlabel("$L$")
    ax2.set_ylabel(r"$\rho = A_{2D} / A_{3D}$")
    ax2.legend(fontsize=6, ncol=2)
    return fig


def write_dimension(m, words, figure):
    r, Ls, arching = m["ref"], m["Ls"], m["arching"]
    big = Ls[-1]
    value, stat, syst = m["primary"][r][-1]
    rows = [[f"{q:g}"] + [pm2(*v) for v in m["primary"][q]] + [pm(*m["per_doubling"][q])] for q in arching]
    old_rows = []
    for q in arching:
        v, st, sy, ok, why, form, dfn = m["limits"][q]
        local = ", ".join(f"{L:g}: {pm(x, e)}" for L, (x, e) in zip(Ls, m["rho"][q]))
        old_rows.append([f"{q:g}", local, pm2(v, st, sy) if ok else f"no limit ({why})", form or "—",
                         f"{dfn:.2g}" if np.isfinite(dfn) else "n/a", words["old"][q]])
    falls = ", ".join(f"R_c = {q:g}: {pm(*m['per_doubling'][q])}" for q in arching)
    return Claim(
        "P14", "Arching effects are expected to be more pronounced in two dimensions than in three.",
        "§2 (The SAM), first paragraph (where the model is kept to two dimensions)",
        "Arching is stronger in 2D than in 3D",
        f"ρ = 2 λ_3D / λ_2D (A_2D / A_3D with the q-model's exact λ_L) at R_c = {r:g}, L = {big:g}",
        value, stat, syst, 1.0, words["word"], ["dimension", "dimension_sweep"], figure,
        "Left: A = λ(q-model) / λ(R_c), the factor by which the slip rule shortens the Janssen length, against "
        "L in 2D (circles) and 3D (squares), with the campaign's R_c = 1 points. Right: ρ = A_2D / A_3D "
        "against L with the q-model's exact λ_L (filled; the rule) and with the R_c = 1 points (open; the old "
        "reading); above the dashed line arching is more pronounced in two dimensions.",
        "How it is judged " + __doc__.split("How it is judged ", 1)[1].split("\n\n")[0].replace("\n", " ")
        + "\n\nρ = 2 λ_3D / λ_2D ± stat ± syst (the definition of λ) at every point, and its change per doubling "
        "of L (a weighted line in log₂ L):\n\n"
        + table(["R_c"] + [f"L = {L:g}" for L in Ls] + ["change per doubling of L"], rows)
        + f"\n\nρ changes by {falls} per doubling of L: whether it stays above 1 as L → ∞ is a separate, open "
        "question, which the paper's expectation about its silos does not ask. The old reading (A from the "
        "campaign's own R_c = 1 points, ρ extrapolated to L → ∞ by sam_cli.limits), not judged; it said: "
        f"{words['old_word']}.\n\n"
        + table(["R_c", "ρ at L", "ρ_∞ ± stat ± syst", "form", "λ definition (syst)", "verdict then"], old_rows),
        "#### P14: λ at every point (Janssen fit)\n\n"
        + table(["lattice", "R_c"] + [f"L = {L:g}" for L in Ls], m["lambda_rows"])
        + "\n\n#### P14: λ / L and its scaling with L (not judged)\n\nJanssen's picture (λ as the cross-section over "
        "the walls' perimeter, times a friction factor) gives λ ∝ L in both dimensions and λ_3D / λ_2D = 1/2 at equal "
        "wall friction; the last column is the local exponent between the two largest L.\n\n"
        + table(["lattice", "R_c"] + [f"L = {L:g}" for L in Ls]
                + [f"d ln λ / d ln L, L = {Ls[-2]:g}–{Ls[-1]:g}"], m["scaling_rows"])
        + f"\n\n#### P14: the direction by observable, at L = {big:g} (not judged)\n\nEach observable says which "
        "dimension arches more in its own way: the spread of W is larger in 2D at every R_c, yet its gain over the "
        "same dimension's q-model (the campaign's R_c = 1 point) can be larger in 3D; a fitted tail exponent of "
        "P(w) exists where the silo summary's fit found one.\n\n"
        + table(["R_c", "2D std(W)/<W>", "2D gain over the q-model", "2D walls' share", "2D tail exponent of P(w)",
                 "3D std(W)/<W>", "3D gain over the q-model", "3D walls' share", "3D tail exponent of P(w)"],
                m["beside"])
        + "\n\nThe walls' share is the mean load absorbed by the walls over the silo's weight w_g × grains. "
        "Static avalanches (campaign `dimension_sweep`, R_c from 0.3 to 0.6): the exponent of P(Δ) ~ Δ^-x "
        "(jackknife over silos; flatter in 3D where it is smaller) and the rearrangements per silo per unit R_c.\n\n"
        + table(["lattice", "L", "silos", "rearrangements", "exponent of P(Δ)", "per silo per unit R_c"], m["sweeps"]),
    )


