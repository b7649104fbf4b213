"""Statement P14: arching is more pronounced in two dimensions than in three (§2), measured on the same
silo in 2D and 3D (docs/model.md section 9), campaigns `dimension` (silos) and `dimension_sweep` (R_c
sweeps).

How it is judged (fixed before the campaigns ran). Arching's effect in a dimension is the factor by which
the slip rule shortens the Janssen length at a half-width L: A_d(R_c, L) = lambda_d(q-model, L) /
lambda_d(R_c, L), the q-model being the same campaign's R_c = 1 point (it cannot slip), measured with the
same estimator, so that the estimator's own bias on each lattice (3D rows alternate (L+1)^2 and L^2
grains) mostly cancels. The statement is rho(R_c, L) = A_2D / A_3D > 1, and it is a statement about silos,
so about large L: rho is extrapolated to L -> oo by sam_cli.limits over the campaign's L (every acceptable
correction form; the limit's systematic error half their spread), and, in quadrature, the difference it
makes to define lambda as the depth where the paired profile reaches (1 - 1/e) W_sat instead of the
Janssen fit (as B2 does). Per arching R_c: holds where rho_oo - 4 sigma > 1 (asymptotically where some
finite L does not already show it), contradicted where rho_oo + 4 sigma < 1, undecided otherwise or
without a limit; the R_c combine as sam_cli.limits.verdict_over does. The errors of lambda are the points'
jackknife errors, taken as independent although the points share their seed (common random numbers make
the R_c = 1 and R_c < 1 points of one L positively correlated, so the ratio's true error is smaller: the
verdict errs on the side of undecided). The other observables the comparison is made with (the spread of
W, the walls' share of the weight, the tail of P(w), P(Delta) of static avalanches) are shown beside it,
each with its error, not judged.
"""

import math

import numpy as np

from sam_cli.limits import SIGMAS, bound_verdict, total, verdict_over
from benchmarks.claims.common import Claim, extrapolate, pm, pm2, table, value_of
from benchmarks.claims.silo import crossing_length, depth
from sam_cli.lattice import q_model_screening_length, q_model_screening_length_3d


def measure_dimension(rows, sweep_rows):
    """rho(R_c, L) and its limits, and the observables beside it, from the two campaigns' rows."""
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

    m = dict(at=at, Rcs=Rcs, Ls=Ls, arching=arching, rho={}, limits={}, verdicts={}, fits={}, exact={})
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
        m["verdicts"][r] = _verdict(values, m["limits"][r])
    m["word"] = verdict_over({f"R_c = {r:g}": m["verdicts"][r] for r in arching})
    ref = min(arching, key=lambda r: abs(r - 0.5))
    m["ref"] = ref
    big = Ls[-1]
    m["beside"] = []
    for r in Rcs:
        row = [f"{r:g}" + (" (q-model)" if r >= 1 else "")]
        for dim in (2, 3):
            s, _ = at[(dim, r, big)]
            row += [pm(s["W_relstd"], s["W_relstd_err"]), f"{s['absorbed_mean'] / s['n_grains']:.4f}",
                    pm(s["w_bottom_tail_exponent"], s["w_bottom_tail_exponent_err"])]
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


def _verdict(values, found):
    """rho > 1 (sam_cli.limits.bound_verdict): in the limit where there is one, and at every L."""
    value, stat, syst, converged, reason, _, _ = found
    each = [bound_verdict(v, e, 0.0, 1.0, "above") for v, e in values]
    if not converged or not math.isfinite(syst):
        finite = (f"; at every L measured ρ is above 1 by more than {SIGMAS:g} σ ({min(v for v, _ in values):.3g}"
                  f"–{max(v for v, _ in values):.3g}), larger L would decide the limit" if all(w == "holds" for w in each)
                  else f"; at every L measured ρ is below 1 by more than {SIGMAS:g} σ"
                  if all(w == "contradicted" for w in each) else "")
        return f"undecided: no limit in L ({reason}){finite}"
    word = bound_verdict(value, stat, syst, 1.0, "above")
    if word == "holds":
        return "holds" if all(w == "holds" for w in each) else "holds asymptotically"
    if word == "contradicted":
        return word
    return f"undecided: ρ_∞ = {value:.3g} lies within {SIGMAS:g} σ = {SIGMAS * total(stat, syst):.2g} of 1"


def draw_dimension(plt, m):
    at, Ls, arching = m["at"], m["Ls"], m["arching"]
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for k, r in enumerate(arching):
        for dim, style in ((2, "o-"), (3, "s--")):
            a = [at[(dim, 1.0, L)][0]["lambda"] / at[(dim, r, L)][0]["lambda"] for L in Ls]
            ax.plot(Ls, a, style, color=f"C{k}", ms=4, label=f"{dim}D, R_c = {r:g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(Ls, [f"{L:g}" for L in Ls])
    ax.xaxis.set_minor_formatter(plt.NullFormatter())
    ax.set_xlabel("$L$")
    ax.set_ylabel(r"$A = \lambda_{q\mathrm{-model}} / \lambda(R_c)$")
    ax.legend(fontsize=7, ncol=2)
    for k, r in enumerate(arching):
        values = m["rho"][r]
        ax2.errorbar(1 / np.array(Ls), [v for v, _ in values], yerr=[e for _, e in values], fmt="o-", ms=3, capsize=2,
                     color=f"C{k}", label=f"R_c = {r:g}")
        value, stat, syst = m["limits"][r][:3]
        if np.isfinite(value):
            ax2.errorbar([0], [value], yerr=[total(stat, np.nan_to_num(syst))], fmt="s", color=f"C{k}", capsize=3)
    ax2.axhline(1.0, color="k", ls="--", lw=0.8, label="ρ = 1: as pronounced in 3D")
    ax2.set_xlabel("1 / L")
    ax2.set_ylabel(r"$\rho = A_{2D} / A_{3D}$")
    ax2.legend(fontsize=7)
    return fig


def write_dimension(m, figure):
    r = m["ref"]
    value, stat, syst, converged, reason, best, definition = m["limits"][r]
    rows = []
    for q in m["arching"]:
        v, st, sy, ok, why, form, dfn = m["limits"][q]
        local = ", ".join(f"{L:g}: {pm(x, e)}" for L, (x, e) in zip(m["Ls"], m["rho"][q]))
        rows.append([f"{q:g}", local, pm2(v, st, sy) if ok else f"no limit ({why})", form or "—",
                     f"{dfn:.2g}" if np.isfinite(dfn) else "n/a", m["verdicts"][q]])
    big = m["Ls"][-1]
    return Claim(
        "P14", "Arching effects are more pronounced in two dimensions than in three.",
        "§2 (The SAM), first paragraph (where the model is kept to two dimensions)",
        "Arching is stronger in 2D than in 3D",
        f"ρ_∞ = A_2D / A_3D at R_c = {r:g} (A: the q-model's λ over the arching λ, same L)",
        value, stat, syst, 1.0, m["word"], ["dimension", "dimension_sweep"], figure,
        "Left: A = λ(q-model) / λ(R_c), the factor by which the slip rule shortens the Janssen length, against "
        "L in 2D (circles) and 3D (squares). Right: ρ = A_2D / A_3D against 1/L, and (squares at 1/L = 0) its "
        "extrapolation ± total error; above the dashed line arching is more pronounced in two dimensions.",
        __doc__.split("How it is judged (fixed before the campaigns ran). ", 1)[1].split("\n\n")[0].replace("\n", " ")
        + f" At R_c = {r:g}: ρ_∞ = {pm2(value, stat, syst)} (best form {best or '—'}; the definition of λ "
        + (f"moves it by {definition:.2g}" if np.isfinite(definition) else "has no measured effect: a limit is missing")
        + ").\n\n"
        + table(["R_c", "ρ at L", "ρ_∞ ± stat ± syst", "form", "λ definition (syst)", "verdict"], rows)
        + "\n\nA weakness of the rule, seen after the campaigns ran and not used for the verdict: the q-model "
        f"points (R_c = 1, H = 10 L) are shallower than their own slowest decay length λ_L at L = "
        f"{', '.join(f'{L:g}' for L in m['shallow'])} (in one dimension or both), so their Janssen fit "
        "extrapolates beyond the silo. With the exact λ_L of each dimension instead (docs/model.md sections 7.1 "
        "and 9; since λ_L(3D) = λ_L(2D) / 2 exactly, ρ is then 2 λ_3D(R_c) / λ_2D(R_c)), ρ is "
        + "; ".join(f"{q:g}: " + ", ".join(f"{v:.3f}" for v in m["exact"][q]) for q in m["arching"])
        + " at L = " + ", ".join(f"{L:g}" for L in m["Ls"]) + ": above 1 at every point as well, and no more "
        "settled in L; the next campaign should take the q-model from λ_L or from silos deeper than it (as B3 does).",
        "#### P14: λ at every point (Janssen fit)\n\n"
        + table(["lattice", "R_c"] + [f"L = {L:g}" for L in m["Ls"]], m["lambda_rows"])
        + "\n\n#### P14: λ / L and its scaling with L (not judged)\n\nJanssen's picture (λ as the cross-section over "
        "the walls' perimeter, times a friction factor) gives λ ∝ L in both dimensions and λ_3D / λ_2D = 1/2 at equal "
        "wall friction; the last column is the local exponent between the two largest L.\n\n"
        + table(["lattice", "R_c"] + [f"L = {L:g}" for L in m["Ls"]]
                + [f"d ln λ / d ln L, L = {m['Ls'][-2]:g}–{m['Ls'][-1]:g}"], m["scaling_rows"])
        + f"\n\n#### P14: beside it, at L = {big:g} (not judged)\n\n"
        + table(["R_c", "2D std(W)/<W>", "2D walls' share", "2D tail exponent of P(w)", "3D std(W)/<W>",
                 "3D walls' share", "3D tail exponent of P(w)"], m["beside"])
        + "\n\nThe walls' share is the mean load absorbed by the walls over the silo's weight w_g × grains. "
        "Static avalanches (campaign `dimension_sweep`, R_c from 0.3 to 0.6): the exponent of P(Δ) ~ Δ^-x "
        "(jackknife over silos) and the rearrangements per silo per unit R_c.\n\n"
        + table(["lattice", "L", "silos", "rearrangements", "exponent of P(Δ)", "per silo per unit R_c"], m["sweeps"]),
    )


def claim_dimension(report, rows, sweep_rows):
    m = measure_dimension(rows, sweep_rows)
    report.add(write_dimension(m, report.save(draw_dimension(report.plt, m), "P14_dimension")))
