"""The critical statements: P7 (P(tau) just below alpha_c), P8, P9 (<tau> and <s> as alpha -> alpha_c) and
P13 (F at alpha_c is a random walk). Each statement is measured, drawn and written apart: `measure_*`
returns its numbers, `draw_*` its figure, `write_*` its Claim."""

import math

import numpy as np

from sam_cli import spec as specs
from sam_cli.estimators import jackknife_groups, unit_groups
from sam_cli.experiments.stickslip import two_state_errors, two_state_free_slope, two_state_tau
from sam_cli.experiments.stickslip.scan import critical_exponent
from sam_cli.limits import (P_MIN, P_MIN_RANGE, SIGMAS, bound_verdict, chi2_sf, limit, reading_at, total, verdict,
                             verdict_of, verdict_over)
from benchmarks.claims.common import Claim, asymptotic_verdict, extrapolate, pm, pm2, table, value_of
from benchmarks.claims.phases import scan_cells


def cell_label(key):
    return f"(b = {key[0]:g}, p = {key[1]:g})"


# P13 ------------------------------------------------------------------------------------------------------

LAGS = 40  # P13: lags of the increments, geometric from 1 to a twentieth of the run
LADDER = 8  # P13: lags of the local exponents, geometric from 16 to a twentieth of the run


def measure_random_walk(rows, plans=None, quick=False):
    """P13: F at the traces' point with the most runs, placed against alpha_c of the deep campaign's cell
    (its distance in sigma(alpha_c)), and tested as a walk. Var F ~ steps holds for a walk with a drift
    too, and F is reflected at 0, so the free process is tested: the steps taken at F > 0, in their order,
    the mean free step v taken out. The rule, fixed before this analysis ran:
    - their running sum's increments over l steps have a variance that grows like l in the limit of long
      lags (the law is about a limit: neighbouring steps are correlated over about 1/p of them, so the
      local exponent approaches 1 as 1/l): the local exponents between the lags of a geometric ladder
      from 16 to a twentieth of the run, their covariance by jackknife over 16 groups of runs,
      extrapolated by sam_cli.limits to 1/l -> 0 and judged by its verdict against 1;
    - two free steps are uncorrelated beyond the correlation time: the correlation at the lag of a 200th
      of the run within SIGMAS total errors of 0, judged against the scale 1 of a correlation
      coefficient (systematic: its change when that lag is doubled).
    The exponent of Var F against steps is shown beside."""
    drows = rows.get("critical_deep")
    point, _, d = max(rows["traces"], key=lambda row: row[2]["traces/F"].shape[0])
    F = np.asarray(d["traces/F"], dtype=float)
    runs, n = F.shape
    ks = np.unique(np.geomspace(10, n - 1, 30).astype(int))
    late = ks >= ks[-1] / 10
    top = int((n - 1) / 20)
    ladder = np.unique(np.geomspace(16, top, LADDER).astype(int))
    lags = np.unique(np.r_[np.geomspace(1, top, LAGS).astype(int), ladder])
    steps = np.diff(F, axis=1)
    # per run and lag the sums of squared increments of the free process's running sum and of products of
    # two free steps l apart (a step at F = 0 is a stick whatever the configuration: the reflection)
    free = [steps[r][F[r, :-1] > 0] for r in range(runs)]
    v = np.concatenate(free).mean()
    squares, products, pairs = (np.zeros((runs, lags.size)) for _ in range(3))
    single, counts = np.zeros(runs), np.zeros(runs)
    for r, x in enumerate(free):
        z = x - v
        y = np.r_[0.0, np.cumsum(z)]
        single[r], counts[r] = (z * z).sum(), z.size
        for j, l in enumerate(lags):
            if z.size > l:
                squares[r, j] = ((y[l:] - y[:-l]) ** 2).sum()
                products[r, j] = (z[l:] * z[:-l]).sum()
                pairs[r, j] = z.size - l

    def increments(keep):
        """Var of the free process's increments at every lag, and the correlation of two free steps."""
        return (squares[keep].sum(axis=0) / pairs[keep].sum(axis=0),
                products[keep].sum(axis=0) / pairs[keep].sum(axis=0) / (single[keep].sum() / counts[keep].sum()))

    rung = np.searchsorted(lags, ladder)

    def local(keep):
        var = increments(keep)[0][rung]
        return np.log(var[1:] / var[:-1]) / np.log(ladder[1:] / ladder[:-1])

    everyone = np.ones(runs, bool)
    var, corr = increments(everyone)
    groups = unit_groups(np.arange(runs))
    e_local = local(everyone)
    out = np.array([local(groups != g) for g in range(int(groups.max()) + 1)])
    G = out.shape[0]
    cov = (G - 1) / G * (out - out.mean(axis=0)).T @ (out - out.mean(axis=0))
    at = np.sqrt(ladder[1:] * ladder[:-1].astype(float))
    found = limit(at.tolist(), e_local.tolist(), cov.tolist())
    start = int(np.searchsorted(lags, top / 10))
    twice = int(np.searchsorted(lags, 2 * lags[start]))  # the judged lag doubled: the lag's choice, the syst
    c0 = float(corr[start])
    c_err = float(jackknife_groups(lambda keep: float(increments(keep)[1][start]), groups, c0))
    e = float(np.polyfit(np.log(ks[late]), np.log(F[:, ks].var(axis=0, ddof=1)[late]), 1)[0])
    err = float(jackknife_groups(lambda keep: float(np.polyfit(np.log(ks[late]), np.log(F[keep][:, ks].var(axis=0, ddof=1)[late]), 1)[0]),
                                 groups, e))
    key = (float(value_of(point, "lattice.b")), float(value_of(point, "piston.p")))
    deep = deep_cells(drows).get(key) if drows else None
    placed = ((float(deep["alpha_c_dynamics"]), float(deep["alpha_c_dynamics_err"])) if deep is not None
              else (np.nan, np.nan))
    return dict(alpha=float(value_of(point, "piston.alpha")), runs=runs, steps=n - 1, ks=ks,
                var=F[:, ks].var(axis=0, ddof=1), e=e, err=err, lags=lags, inc_var=var, corr=corr, at=at,
                e_local=e_local, e_local_err=np.sqrt(np.diag(cov)), limit=(found.value, found.stat, found.syst),
                found=found, ladder=(int(ladder[0]), int(ladder[-1])), c0=c0, c0_err=c_err,
                c0_syst=abs(c0 - float(corr[twice])), c0_lag=int(lags[start]), c0_twice=int(lags[twice]),
                alpha_c=placed, key=key)


def judge_random_walk(m):
    """P13's words: the variance's exponent in the limit of long lags against 1 (verdict_of), the
    correlation against 0 on the scale 1 (verdict); both must hold (verdict_over)."""
    words = {"Var(ΔF) ~ lag": verdict_of(m["found"], 1.0, list(zip(m["e_local"], m["e_local_err"]))),
             "free steps uncorrelated": verdict(m["c0"], m["c0_err"], m["c0_syst"], 0.0, scale=1.0)}
    return dict(word=verdict_over(words), **words)


def draw_random_walk(plt, m):
    fig, (ax, ax2, ax3) = plt.subplots(1, 3, figsize=(15, 4))
    ks, var = m["ks"], m["var"]
    ax.plot(ks, var, "o", ms=3, label=f"Var F over {m['runs']} runs, α = {m['alpha']:g}")
    ax.plot(ks, var[-1] * ks / ks[-1], "k--", lw=0.8, label="∝ steps")
    lags, inc = m["lags"], m["inc_var"]
    ax.plot(lags, inc, "s", ms=3, mfc="none", label="free process: Var of its increments over l steps")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("steps, or lag l")
    ax.set_ylabel(r"variance ($dF^2$)")
    ax.legend(fontsize=7)
    ax2.errorbar(1 / m["at"], m["e_local"], yerr=m["e_local_err"], fmt="o", ms=3, capsize=2,
                 label="local exponent of Var(increments) against l")
    value, stat, syst = m["limit"]
    if np.isfinite(value):
        ax2.errorbar([0], [value], yerr=[total(stat, syst)], fmt="s", color="k", capsize=3,
                     label=f"limit l → ∞: {pm2(value, stat, syst)}")
    ax2.axhline(1.0, color="k", lw=0.6, ls="--", label="a random walk: 1")
    ax2.set_xlabel("1 / l")
    ax2.set_ylabel("local exponent")
    ax2.legend(fontsize=7)
    ax3.plot(lags, m["corr"], "o-", ms=3, label="correlation of two free steps l apart")
    ax3.axhline(0, color="k", lw=0.6)
    ax3.axvline(m["c0_lag"], color="0.6", lw=0.8, ls=":", label=f"judged from l = {m['c0_lag']}")
    ax3.set_xscale("log")
    ax3.set_xlabel("lag l (free steps)")
    ax3.set_ylabel("correlation")
    ax3.legend(fontsize=7)
    fig.tight_layout()
    return fig


def write_random_walk(m, judged, figure="P13_random_walk"):
    a_c, a_err = m["alpha_c"]
    placed = (f"α = {m['alpha']:g} lies {a_c - m['alpha']:.4f} below α_c = {pm(a_c, a_err)} of the deep campaign's "
              f"cell (b = {m['key'][0]:g}, p = {m['key'][1]:g}), {(a_c - m['alpha']) / a_err:.0f} of its errors: just "
              "below the critical point, as the paper's sentence reads" if np.isfinite(a_c) else
              "the deep campaign has no α_c for this cell")
    lo, hi = m["ladder"]
    return Claim(
        "P13", "Just below the critical point F behaves like a random walk (the paper reads the return times' "
        "exponent 3/2 so).", "§3 (Stick-slip motion), last paragraph", "At α_c, F behaves like a random walk",
        f"exponent of the variance of the free process's increments against their lag, l → ∞, α = {m['alpha']:g}",
        *m["limit"], 1.0, judged["word"], ["traces", "critical_deep"], figure,
        "Left: the variance of F over the runs against the number of steps, and that of the free process's "
        "increments (steps at F > 0, drift taken out) against their lag, with the slope of a random walk. Middle: "
        "the local exponents of the latter against 1/l and their limit. Right: the correlation of two free steps "
        "l apart.",
        f"Campaign `traces`, its point at α = {m['alpha']:g} ({placed}), {m['runs']} runs of {m['steps']} steps, F "
        "after every step. Var F ∝ steps holds for a walk with a drift as well (Var F over the last decade of "
        f"steps: exponent {pm(m['e'], m['err'])}), and F is reflected at 0, so the free process is tested: the "
        "steps taken at F > 0 in their order, the mean free step taken out. Its increments over l steps: the "
        f"local exponents of their variance between the lags {lo}..{hi} (geometric ladder), "
        + ", ".join(f"{x:.3g}: {pm(v, e)}" for x, v, e in zip(m["at"], m["e_local"], m["e_local_err"]))
        + f", extrapolated to 1/l → 0 by sam_cli.limits (jackknife covariance over 16 groups of runs): "
        f"{pm2(*m['limit'])} ({m['found'].best or m['found'].reason}): {judged['Var(ΔF) ~ lag']}. Two free "
        f"steps {m['c0_lag']} apart are uncorrelated (correlation {pm2(m['c0'], m['c0_err'], m['c0_syst'])}, "
        f"against the scale 1 of a correlation; systematic: its change to the lag {m['c0_twice']}): "
        f"{judged['free steps uncorrelated']}. A jammed configuration is kept with probability 1 - p a "
        "stick, which correlates neighbouring steps over about 1/p of them: the local exponents approach 1 from "
        "above as 1/l.")


# P7 -------------------------------------------------------------------------------------------------------

BELOW = 3.0  # P7: a cell is "just below" alpha_c when alpha_c(drift) - alpha exceeds this many of its errors


def pooled_limit(cells, law, decide):
    """((value, stat, syst), verdict, cells used) of the converged limits of the cells that count
    {key: (Limit or None, counts, finite values, extra)}: weights 1/stat^2, the systematic errors fully
    correlated (their weighted mean; `extra(reading)`, where given, adds a cell's analysis systematic in
    quadrature), and sam_cli.limits.verdict on the pooled value with the finite values of those cells;
    the same pooling at the thresholds of P_MIN_RANGE, "undecided (fragile)" where its verdict differs."""
    def at(p_min):
        use, finite = [], []
        for found, counts, values, extra in cells.values():
            reading = reading_at(found, p_min) if found is not None else None
            if not counts or reading is None or not reading.converged or not reading.stat > 0:
                continue
            use.append((reading.value, reading.stat,
                        reading.syst if extra is None else total(reading.syst, float(extra(reading)))))
            finite += list(values)
        if not use:
            return (np.nan, np.nan, np.nan), "undecided: no cell that counts has a converged limit", 0
        w = np.array([1 / u[1] ** 2 for u in use])
        pooled = (float(np.sum(w * [u[0] for u in use]) / w.sum()), float(1 / math.sqrt(w.sum())),
                  float(np.sum(w * [u[2] for u in use]) / w.sum()))  # syst NaN where one is not measured: no verdict
        return pooled, verdict(*pooled, law, True, finite, ""), len(use)

    pooled, word, used = at(P_MIN)
    for p_min in P_MIN_RANGE:
        other, other_word, n = at(p_min)
        if other_word.split(":")[0] != word.split(":")[0]:
            word = (f"undecided (fragile): {word.split(':')[0]} at P_MIN = {P_MIN:g} ({pm2(*pooled)} over {used} "
                    f"cells), {other_word.split(':')[0]} at P_MIN = {p_min:g} ({pm2(*other)} over {n} cells)")
            break
    return pooled, (f"{word}; {decide}" if word.startswith("undecided") else word), used


def critical_cells(crows):
    """The cells of campaign `critical` with both estimates of alpha_c, and the base's piston numbers."""
    C = scan_cells(crows, "lattice.b")
    C = {k: v for k, v in C.items() if np.isfinite(float(v["alpha_c_dynamics"])) and np.isfinite(float(v["alpha_c"]))}
    spec = specs.spec_dict(crows[0][0].spec)
    return C, dict(L=spec["lattice"]["L"], R_c=spec["arching"]["R_c"], **spec["piston"])


def measure_tau_law(rows, plans=None, quick=False):
    """P7's record, per cell: the cutoff fit's exponent by tau_min (>= 5) extrapolated in 1/tau_min, and
    the cell's distance below alpha_c(drift) with its error."""
    C, base = critical_cells(rows["critical"])
    out = []
    for key, rec in sorted(C.items()):
        tmin = np.asarray(rec["tau_min_grid"], dtype=float)
        x, xe = np.asarray(rec["tau_exponent_by_min"], dtype=float), np.asarray(rec["tau_exponent_by_min_err"], dtype=float)
        use = tmin >= 5  # below 5 dt the lattice's first steps dominate
        limit = extrapolate(tmin[use], x[use], xe[use], nested=True)
        gap, gap_err = float(rec["alpha_c_dynamics"]) - float(rec["tau_alpha"]), float(rec["alpha_c_dynamics_err"])
        counts, edges = np.asarray(rec["tau_hist/counts"], dtype=float), np.asarray(rec["tau_hist/edges"], dtype=float)
        out.append(dict(key=key, alpha=float(rec["tau_alpha"]), fit_max=float(rec["tau_fit_max"]), gap=gap,
                        gap_err=gap_err, tmin=tmin[use], x=x[use], xe=xe[use], all_tmin=tmin, all_x=x, all_xe=xe,
                        tau_star=(float(rec["tau_star"]), float(rec["tau_star_err"])), limit=limit,
                        density=counts / (max(counts.sum(), 1) * np.diff(edges)), mid=np.sqrt(edges[:-1] * edges[1:])))
    return dict(cells=out, base=base)


def judge_tau_law(m):
    """P7: a cell counts where its alpha lies below alpha_c(drift) by more than BELOW of that alpha_c's
    errors (sam_cli.limits.bound_verdict); each counted cell's limit judged against 3/2 (verdict_of), and
    the pooled limit of the counted cells (pooled_limit) gives the verdict."""
    cells, said = {}, []
    for c in m["cells"]:
        below = bound_verdict(c["gap"], c["gap_err"] * BELOW / SIGMAS, 0.0, 0.0, "above") == "holds"
        finite = list(zip(c["x"], c["xe"]))
        word = (asymptotic_verdict(finite, c["limit"][5], 1.5, "longer runs, larger τ_min") if below else
                f"not below α_c: α_c(drift) - α = {c['gap']:+.4f} ± {c['gap_err']:.4f}")
        cells[c["key"]] = (c["limit"][5], below, finite if below else [], None)
        said.append(word)
    pooled, word, used = pooled_limit(cells, 1.5, "longer runs, larger τ_min")
    return dict(word=word, cells=said, pooled=pooled, used=used)


def draw_tau_law(plt, m):
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    for c in m["cells"]:
        dens, mid = c["density"], c["mid"]
        line = ax.plot(mid[dens > 0], dens[dens > 0], "o", ms=2.5, mfc="none",
                       label=f"{cell_label(c['key'])}, α = {c['alpha']:.2f}")[0]
        ax2.errorbar(1 / c["tmin"], c["x"], yerr=c["xe"], fmt="o-", ms=3, capsize=2, color=line.get_color(),
                     label=cell_label(c["key"]))
        ax2.errorbar([0], [c["limit"][0]], yerr=[total(*c["limit"][1:3])], fmt="s", color=line.get_color(), capsize=3)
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
    return fig


def write_tau_law(m, judged, figure="P7_P_tau"):
    b = m["base"]
    rows = [[cell_label(c["key"]), f"{c['alpha']:.3f}", f"{c['fit_max']:g}", f"{c['gap']:+.4f} ± {c['gap_err']:.4f}",
             ", ".join(f"{t:g}: {pm(a, e)}" for t, a, e in zip(c["all_tmin"], c["all_x"], c["all_xe"])),
             pm(*c["tau_star"]), pm2(*c["limit"][:3]), word] for c, word in zip(m["cells"], judged["cells"])]
    return Claim(
        "P7", "Just below the critical point the return times τ of F to zero are distributed as a power law of "
        "exponent 3/2, that of a random walk's first returns.", "§3 (Stick-slip motion), last paragraph",
        "P(τ) ~ τ^-3/2 just below α_c", f"exponent of P(τ) at τ_min → ∞, pooled over {judged['used']} cells",
        *judged["pooled"], 1.5, judged["word"], ["critical"], figure,
        "Left: P(τ) at the grid α just below α_c of each cell, with τ^-3/2 (dashed). Right: the exponent of the "
        "cutoff fit P(τ) ~ τ^-x e^(-τ/τ*) on [τ_min, τ_fit,max] against 1/τ_min, and its extrapolation to "
        "long τ (squares).",
        f"Campaign `critical` (L = {b['L']:g}, R_c = {b['R_c']:g}, 16 runs of {b['steps']} steps per α). The law is "
        "about long return times: a random walk's first-return distribution is τ^-3/2 (1 + O(1/τ)), and below α_c the "
        "walk's drift cuts it off at τ*. The fit has the cutoff; its exponent is measured from τ_min = 5 to 50 "
        "and extrapolated as x(τ_min) = x_∞ + c/τ_min (nested samples). The systematic error is the correction "
        f"form's. A cell counts only where its α lies below α_c of the drift by more than {BELOW:g} of that α_c's "
        "errors (otherwise it is at the critical point, not below it); the limits of the cells that count and "
        "converged are pooled (weights 1/stat², the systematic errors taken as fully correlated: their weighted "
        "mean), and the verdict is the pooled value's.\n\n"
        + table(["cell", "α", "τ_fit,max", "α_c(drift) - α", "x by τ_min", "τ*", "x_∞ ± stat ± syst", "verdict"], rows))


# P8, P9 ---------------------------------------------------------------------------------------------------

WINDOWS = (0.1, 0.05, 0.02, 0.01, 0.005)  # P8, P9: half-widths of the windows of the plain exponents
ZERO = 0.0065  # the drift's zero: a line through the points within this of the sign change
RESOLVE = 10  # a point counts where its distance to alpha_c exceeds this many sigma(alpha_c) ...
BIAS = 0.1  # ... and its runs are long enough that the bias of F/t is below this fraction of the drift there
MARGIN = 1.5  # the factor of steps by which critical_deep's runs exceed what BIAS needs at its planned distances
FIELDS = ("drift", "tau_mean_censored", "slope_free", "pi")
LAWS = (("P8", "tau_mean_censored", -1, "As α approaches α_c from below, the mean return time diverges like "
         "1/(α_c - α).", "<τ> ~ 1/(α_c - α)", "x", r"$\langle\tau\rangle$ ($dt$)", "<τ>", "P8_tau_mean"),
        ("P9", "slope_free", +1, "Above α_c the mean slope s = F/t of the sticking phase vanishes like α - α_c.",
         "<s> ~ α - α_c above α_c", "y", r"$\langle s\rangle$", "<s>", "P9_slope"))


def steps_needed(slope, d):
    """The run length T at which the bias of F/t, about sqrt(2/(pi T)) a step, is BIAS of the drift slope d."""
    return 2 / (math.pi * (BIAS * slope * d) ** 2)


def drift_zero(alphas, drift, err):
    """alpha_c where the drift vanishes: a weighted straight line through the points within ZERO of the sign
    change (alpha_c - c0/c1 about their middle), its error from the fit's covariance; syst: the distance to
    the zero of a parabola through the same points (where there are 4). Returns (alpha_c, stat, syst, drift
    slope, p-value of the line)."""
    ok = np.isfinite(alphas) & np.isfinite(drift) & (err > 0)
    a, y, e = alphas[ok], drift[ok], err[ok]
    up = np.flatnonzero((y[:-1] < 0) & (y[1:] >= 0))
    if up.size == 0:
        return (np.nan,) * 5
    mid = 0.5 * (a[up[0]] + a[up[0] + 1])
    near = np.abs(a - mid) <= ZERO
    if near.sum() < 3:
        return (np.nan,) * 5
    x, y, w = a[near] - mid, y[near], 1 / e[near]

    def fit(degree):
        basis = np.vander(x, degree + 1, increasing=True) * w[:, None]
        coef, *_ = np.linalg.lstsq(basis, y * w, rcond=None)
        return coef, np.linalg.inv(basis.T @ basis), float(np.sum((basis @ coef - y * w) ** 2))

    (c0, c1), cov, chi2 = fit(1)
    zero = mid - c0 / c1
    grad = np.array([-1 / c1, c0 / c1 ** 2])
    stat = float(math.sqrt(grad @ cov @ grad))
    syst = np.nan
    if near.sum() >= 4:
        q = fit(2)[0][::-1]
        roots = np.roots(q) if q[0] != 0 else np.array([-q[2] / q[1]])
        roots = roots[np.isreal(roots)].real
        if roots.size:
            syst = float(abs(mid + roots[np.argmin(np.abs(roots - (zero - mid)))] - zero))
    return float(zero), stat, syst, float(c1), float(chi2_sf(chi2, int(near.sum()) - 2))


def deep_cells(rows):
    """{(b, p): record} of campaign critical_deep: its points' alphas, steps and statistics in alpha's order,
    alpha_c from their drift's zero and, per point, whether it counts (RESOLVE, BIAS)."""
    grouped = {}
    for point, s, _ in rows:
        key = (float(value_of(point, "lattice.b")), float(value_of(point, "piston.p")))
        grouped.setdefault(key, []).append((float(value_of(point, "piston.alpha")), float(value_of(point, "piston.steps")), s))
    out = {}
    for key, points in sorted(grouped.items()):
        points.sort(key=lambda t: t[0])
        rec = dict(all_alphas=np.array([a for a, _, _ in points]), steps=np.array([t for _, t, _ in points]))
        for name in FIELDS:
            rec[name] = np.array([float(s[name]) for _, _, s in points])
            rec[f"{name}_err"] = np.array([float(s[f"{name}_err"]) for _, _, s in points])
        a_c, stat, syst, slope, p_line = drift_zero(rec["all_alphas"], rec["drift"], rec["drift_err"])
        # which points count (a selection, no verdict): where the parabola had too few points its syst is
        # not measured, and the line's error alone places the points
        sigma = total(stat, syst if np.isfinite(syst) else 0.0)
        dist = np.abs(rec["all_alphas"] - a_c)
        with np.errstate(invalid="ignore"):
            counts = (dist > RESOLVE * sigma) & (rec["steps"] >= [steps_needed(slope, d) if d > 0 else np.inf for d in dist])
        rec.update(alpha_c_dynamics=a_c, alpha_c_dynamics_err=sigma, alpha_c_stat=stat, alpha_c_syst=syst, slope=slope,
                   p_line=p_line, counts=counts, alphas=np.where(counts, rec["all_alphas"], np.nan))
        out[key] = rec
    return out


SECOND = (0.0043, 0.003, 0.0021)  # the distances of the second stage of critical_deep (3: the smallest window)


def second_stage(D):
    """The points critical_deep's second stage adds, from deep_cells of its first stage's points (D): where a
    side of a cell has fewer than 3 counted points within the smallest window (WINDOWS[-1]) of the alpha_c
    they measure (the old alpha_c the first stage was placed around was off by more than its nearest
    distances), the distances SECOND on that side of the new alpha_c (alpha <= 1), with the first stage's
    steps rule. Returns [(b, p, alpha, steps)]."""
    out = []
    for key, rec in sorted(D.items()):
        a_c = rec["alpha_c_dynamics"]
        for side in (-1, +1):
            d = side * (rec["alphas"] - a_c)
            if np.isfinite(a_c) and np.sum((d > 0) & (d <= WINDOWS[-1])) < 3:
                out += [(key[0], key[1], round(a_c + side * x, 5), int(max(1e5, math.ceil(13 / x ** 2 / 1e4) * 1e4)))
                        for x in SECOND if a_c + side * x <= 1]
    return out


def near(rec, a_c, side, window, name):
    alphas = np.asarray(rec["alphas"], dtype=float)
    y, err = np.asarray(rec[name], dtype=float), np.asarray(rec[f"{name}_err"], dtype=float)
    dist = side * (alphas - a_c)
    keep = np.isfinite(alphas) & (dist > 0) & (dist <= window) & np.isfinite(y) & np.isfinite(err) & (err > 0) & (y > 0)
    return dist[keep], y[keep], err[keep]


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


def corrected_at_drift_zero(rec, name, side, window=0.1):
    """(x, err) of the corrected fit at the drift's alpha_c, err adding the shift
    when alpha_c moves by its error."""
    a_c, a_err = float(rec["alpha_c_dynamics"]), float(rec["alpha_c_dynamics_err"])
    x, err = corrected_exponent(*near(rec, a_c, side, window, name), side)
    moved = [corrected_exponent(*near(rec, a_c + s * a_err, side, window, name), side)[0] for s in (1, -1)]
    return x, (math.hypot(err, 0.5 * abs(moved[0] - moved[1])) if np.all(np.isfinite(moved)) else err)


def window_exponents(rec, name, side):
    """The plain log-log exponents on WINDOWS at the drift's alpha_c (a window with the same points as the
    one before it is the same measurement: once)."""
    a_c, a_err = float(rec["alpha_c_dynamics"]), float(rec["alpha_c_dynamics_err"])
    alphas = np.asarray(rec["alphas"], dtype=float)
    ok = np.isfinite(alphas)
    y, err = np.asarray(rec[name], dtype=float)[ok], np.asarray(rec[f"{name}_err"], dtype=float)[ok]
    out, seen = [], None
    for w in WINDOWS:
        points = int(np.sum((side * (alphas[ok] - a_c) > 0) & (side * (alphas[ok] - a_c) <= w) & (y > 0)))
        if points != seen:
            out.append((w, *critical_exponent(alphas[ok], y, err, a_c, a_err, side, w)))
        seen = points
    return out


def law_of(rec, name, side):
    """The exponent in the limit alpha -> alpha_c: the window exponents
    extrapolated to zero width, e(w) = e_0 + c w (nested samples); syst adds
    the correction form and the distance to the corrected fit in quadrature.
    Returns (value, stat, syst), the window exponents, the corrected fit and the Limit (sam_cli.limits)."""
    windows = window_exponents(rec, name, side)
    e0, stat, form, *_, found = extrapolate([1 / w for w, _, _ in windows], [e for _, e, _ in windows],
                                           [err for _, _, err in windows], nested=True)
    corrected = corrected_at_drift_zero(rec, name, side)
    syst = total(form, corrected[0] - e0)  # NaN where either is not measured: no verdict
    return (e0, stat, syst), windows, corrected, found


def against_chain(rec, name, side, p, dt, dF, window=0.2):
    """The direct test of the two-state chain: chi^2 of the measured <tau> (side -1) or free slope (+1) at the
    counted points within `window` of alpha_c against the chain's curve from the measured pi, the errors of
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
    """What a limit needs at the nearest distance d campaign `critical` measured: sigma(alpha_c) below
    d/RESOLVE, so this many times the runs now; and runs so long that the bias of F/t stays below BIAS of
    the drift there (the drift's slope at alpha_c from a line through the points within `window`).
    Returns (d, sigma(alpha_c), runs factor, T needed / T now)."""
    a_c, a_err = float(rec["alpha_c_dynamics"]), float(rec["alpha_c_dynamics_err"])
    alphas, drift = np.asarray(rec["alphas"], dtype=float), np.asarray(rec["drift"], dtype=float)
    dist = side * (alphas - a_c)
    mine = np.isfinite(alphas) & (dist > 0) & np.isfinite(drift)
    if not mine.any():
        return (np.nan,) * 4
    d = float(dist[mine].min())
    close = np.isfinite(alphas) & (np.abs(alphas - a_c) <= window) & np.isfinite(drift)
    slope = float(np.polyfit(alphas[close], drift[close], 1)[0]) if close.sum() >= 2 else np.nan
    return d, a_err, (a_err / (d / RESOLVE)) ** 2, steps_needed(slope, d) / steps


def measure_mean_laws(rows, plans=None, quick=False):
    """P8's and P9's record: the cells of campaigns critical_deep and critical_third (their window
    exponents, limits, corrected fits and the chain's test), with what campaign `critical` would have
    needed."""
    C, base = critical_cells(rows["critical"])
    D = deep_cells(rows["critical_deep"] + rows.get("critical_third", []))
    dt, dF = base["dt"], base["dF"]
    laws = {}
    for ident, name, side, *_ in LAWS:
        cells = []
        for key, rec in D.items():
            if not np.isfinite(rec["alpha_c_dynamics"]):
                cells.append(dict(key=key, rec=rec, limit=(np.nan,) * 3, windows=[], corrected=(np.nan, np.nan),
                                  chain=(np.nan, 0, np.nan), found=None))
                continue
            limit, windows, corrected, found = law_of(rec, name, side)
            d = side * (rec["all_alphas"] - rec["alpha_c_dynamics"])
            mine = d > 0
            cells.append(dict(
                key=key, rec=rec, limit=limit, windows=windows, corrected=corrected, found=found,
                chain=against_chain(rec, name, side, key[1], dt, dF),
                counted=int(np.sum(mine & rec["counts"])), planned=int(np.sum(mine)),
                nearest=float(np.min(d[mine & rec["counts"]])) if np.any(mine & rec["counts"]) else np.nan))
        old = [(key, requirements(rec, side, base["steps"])) for key, rec in sorted(C.items())]
        shown = min((c["key"] for c in cells), key=lambda k: (abs(k[0] - 0.75), -k[1]))
        laws[ident] = dict(cells=cells, old=old, shown=shown, base=base)
    return laws


def judge_mean_law(m):
    """P8 or P9: each cell's limit at a zero window against 1 (verdict_of, the corrected fit's distance as
    an added systematic error); one rule for P7, P8 and P9: the cells' converged limits pooled
    (pooled_limit), judged together."""
    decide = "points nearer α_c with longer runs and more of them"
    said = []
    for c in m["cells"]:
        said.append("undecided: the drift has no zero among the points" if c["found"] is None else
                    asymptotic_verdict([(e, err) for _, e, err in c["windows"]], c["found"], 1.0, decide,
                                       extra=lambda reading, fit=c["corrected"][0]: fit - reading.value))
    pooled, word, used = pooled_limit({c["key"]: (c["found"], True, [(e, err) for _, e, err in c["windows"]],
                                                  lambda reading, fit=c["corrected"][0]: fit - reading.value)
                                       for c in m["cells"]}, 1.0, decide)
    return dict(word=word, cells=said, pooled=pooled, used=used)


def draw_mean_law(plt, m, ident):
    _, name, side, _, _, symbol, ylabel, _, _ = next(entry for entry in LAWS if entry[0] == ident)
    base = m["base"]
    fig = plt.figure(figsize=(11, 4))
    ax, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for c in m["cells"]:
        rec, key = c["rec"], c["key"]
        a_c = float(rec["alpha_c_dynamics"])
        if not np.isfinite(a_c):
            continue
        dist, y, err = near(rec, a_c, side, 0.2, name)
        line = ax.errorbar(dist, y, yerr=err, fmt="o", ms=3, capsize=1.5, label=cell_label(key))[0]
        left = {**rec, "alphas": np.where(rec["counts"], np.nan, rec["all_alphas"])}  # the points that do not count
        ax.plot(*near(left, a_c, side, 0.2, name)[:2], "x", ms=4, color=line.get_color())
        alphas = rec["all_alphas"]
        dd = side * (alphas - a_c)
        model = (two_state_tau(rec["pi"], key[1], base["dt"]) if side < 0 else
                 two_state_free_slope(rec["pi"], key[1], base["dt"], base["dF"]))
        show = (dd > 0) & (dd <= 0.2) & np.isfinite(model) & (model > 0)
        order = np.argsort(dd[show])
        ax.plot(dd[show][order], model[show][order], "-", lw=0.8, color=line.get_color())
        windows = [(w, e, s) for w, e, s in c["windows"] if np.isfinite(e)]
        ax2.errorbar([w for w, _, _ in windows], [e for _, e, _ in windows], yerr=[s for _, _, s in windows],
                     fmt="o-", ms=3, capsize=2, color=line.get_color(), label=cell_label(key))
        for x, (value, err), marker in ((0.002, (c["limit"][0], total(*c["limit"][1:])), "s"),
                                        (0.0017, c["corrected"], "D")):
            if np.isfinite(value):
                ax2.errorbar([x], [value], yerr=[np.nan_to_num(err)], fmt=marker, mfc="none" if marker == "D" else None,
                             color=line.get_color(), capsize=2)
    g = np.geomspace(1e-3, 0.2, 10)
    ref = next(c for c in m["cells"] if c["key"] == m["shown"])["rec"]
    if np.isfinite(ref["alpha_c_dynamics"]):
        dist, y, _ = near(ref, float(ref["alpha_c_dynamics"]), side, 0.2, name)
        if dist.size:
            k = int(np.argmax(dist))
            ax.plot(g, y[k] * (g / dist[k]) ** side, "k--", lw=0.8,
                    label=r"$1/(\alpha_c-\alpha)$" if side < 0 else r"$\alpha-\alpha_c$")
    ax.set_xscale("log")
    ax.set_xlim(1e-3, 0.25)
    if ax.has_data():
        ax.set_yscale("log")
    ax.set_xlabel(r"$|\alpha - \alpha_c|$ ($\alpha_c$: the drift's zero)")
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=6)
    ax2.axhline(1.0, color="k", ls="--", lw=0.8, label="the paper: 1")
    ax2.set_xscale("log")
    ax2.set_xlim(1.2e-3, 0.15)
    ax2.set_xlabel(r"window: points within this of $\alpha_c$ (squares: $w \to 0$; diamonds: corrected fit)")
    ax2.set_ylabel(f"exponent {symbol}")
    ax2.legend(fontsize=6)
    return fig


def capped(m):
    """Where a window holds the same points as a wider one (alpha <= 1 caps the distance above alpha_c at
    1 - alpha_c), it is the same measurement, shown once: say which."""
    notes = []
    for c in m["cells"]:
        shown = {w for w, _, _ in c["windows"]}
        dropped = [w for w in WINDOWS if w not in shown and c["windows"]]
        if dropped:
            notes.append(f"at {cell_label(c['key'])} the window{'s' if len(dropped) > 1 else ''} "
                         f"{', '.join(f'{w:g}' for w in dropped)} hold{'' if len(dropped) > 1 else 's'} the same "
                         "points as the wider one before (α ≤ 1 caps the distance above α_c at "
                         f"{1 - float(c['rec']['alpha_c_dynamics']):.3g}), shown once")
    return ("; ".join(notes).capitalize() + ". ") if notes else ""


def write_mean_law(m, judged, ident):
    law = next(entry for entry in LAWS if entry[0] == ident)
    _, name, side, paper, title, symbol, _, plain, figure = law
    base = m["base"]
    rows = []
    for c, word in zip(m["cells"], judged["cells"]):
        rec = c["rec"]
        zero = (f"{pm2(rec['alpha_c_dynamics'], rec['alpha_c_stat'], rec['alpha_c_syst'])} "
                f"(line p {rec['p_line']:.2g})" if np.isfinite(rec["alpha_c_dynamics"]) else "none")
        chi2, n, p = c["chain"]
        nearest = c.get("nearest", np.nan)
        rows.append([cell_label(c["key"]), zero, f"{c.get('counted', 0)} of {c.get('planned', 0)}",
                     f"{nearest:.4f}" if np.isfinite(nearest) else "—",
                     ", ".join(f"{w:g}: {pm(e, err)}" for w, e, err in c["windows"]) or "—",
                     pm(*c["corrected"]), pm2(*c["limit"]), f"{chi2:.3g} / {n} (p {p:.2g})" if n else "—", word])
    old = [[cell_label(key), f"{d:.4f}", f"{s:.4f}", f"×{runs:.3g}", f"×{longer:.3g}"] if np.isfinite(d) else
           [cell_label(key), "—", f"{s:.4f}", "—", "—"] for key, (d, s, runs, longer) in m["old"]]
    return Claim(
        ident, paper, "§3 (Stick-slip motion), last paragraph", title,
        f"{symbol} extrapolated to a zero window, pooled over {judged['used']} cells", *judged["pooled"], 1.0,
        judged["word"],
        ["critical", "critical_deep", "critical_third"], figure,
        f"Left: {plain} against the distance to α_c for each cell of campaign `critical_deep` (points: those that "
        "count; crosses: those nearer α_c than its error allows or with runs too short for their distance; lines: "
        "the two-state chain's prediction from the measured π(α), docs/model.md section 6.1; dashed: the paper's "
        "law). Right: the plain log-log exponent on the counted points within each window of α_c; at the left edge "
        "the extrapolation to a zero window (squares, total error) and the corrected fit (diamonds).",
        "What a limit needs, computed from campaign `critical` (16 runs of "
        f"{base['steps']} steps at every α): at the nearest distance d it measured, σ(α_c) below d/{RESOLVE:g} (the "
        "runs that takes, as a factor of its runs, σ falling as 1/√runs) and runs long enough that the bias of F/t, "
        f"about √(2/(πT)) a step, stays below {BIAS:g} of the drift at d (T ≥ 2/(π ({BIAS:g} drift(d))²), the drift's "
        "slope at α_c from its points within 0.05; as a factor of its steps): both grow like d⁻².\n\n"
        + table(["cell", "nearest d", "σ(α_c)", "runs needed", "steps needed"], old) + "\n\n"
        "Campaign `critical_deep` is built on those requirements (configs/paper/critical_deep.toml): at each cell "
        "13 distances from α_c on each side (α ≤ 1), geometric from 0.1 down to 0.0015, 32 runs a point with their "
        f"own seeds, runs of T = max(10⁵, {MARGIN:g} × the steps the bias needs) steps, so T grows like d⁻²; a second "
        f"stage adds, on each side of a cell that kept fewer than 3 counted points within {WINDOWS[-1]:g} of the α_c "
        f"the first stage measured (the old α_c was off by more than the nearest distances), the distances "
        f"{', '.join(f'{x:g}' for x in SECOND)} from that α_c (`second_stage`). A third stage (campaign "
        "`critical_third`) adds at the two b = 0.875 cells, whose P8 limits had a systematic error that decided "
        "their verdicts, four distances below α_c between 0.002 and 0.01, interleaved with the counted points, "
        "64 runs each (a run factor of 2: errors 1/√2 of a first-stage point's at the same distance; σ(α_c) "
        "needs no more), with the steps of the same rule. α_c is measured again from all these "
        f"runs: the zero of a weighted line through the drift of the points within "
        f"{ZERO:g} of its sign change (the line's p-value in the table), its systematic error the distance to a "
        f"parabola's zero. A point counts only where it lies more than {RESOLVE:g} σ(α_c) from α_c and its runs meet "
        "the bias requirement at its distance; the others are drawn as crosses and used nowhere. On the counted "
        "points, as before: a plain log-log fit on a window of width w measures the local exponent at a distance "
        "~ w, which for the two-state chain is below 1 by an amount linear in w (docs/model.md section 6.2); the "
        f"exponents on the windows {', '.join(f'{w:g}' for w in WINDOWS)} (each with α_c's error propagated) are "
        "extrapolated to w → 0 by sam_cli.limits (nested samples). The systematic error adds in quadrature that of "
        "the correction forms and the distance to a second way to the limit: a fit of the chain's form with its first "
        "correction, " + ("<τ> = a + C (α_c - α)^-x" if side < 0 else "<s> = C (α - α_c)^y (1 + k (α - α_c))")
        + ", on the window 0.1. The direct test beside it: χ² of the measured " + plain + " at the counted points "
        "within 0.2 of α_c against the two-state chain's curve from the measured π (both errors; the chain's exponent "
        "is exactly 1), with its p-value. The verdict is the pooled limit's, by the rule of P7: the cells' "
        "converged limits weighted by 1/stat², their systematic errors taken as fully correlated (their weighted "
        f"mean): {pm2(*judged['pooled'])} over {judged['used']} cells. " + capped(m) + "On a cluster each point is one array "
        "task (`scripts/slurm/campaign.sh configs/paper/critical_deep.toml` submits the array of 101 tasks and "
        "the gather after it); its longest point is about a sixteenth of the whole (6 % of the steps).\n\n"
        + table(["cell", "α_c (drift) ± stat ± syst", "points counted", "nearest counted d", f"plain {symbol} by window",
                 f"{symbol} corrected fit", f"{symbol} at w → 0 ± stat ± syst", "χ² / points vs the chain", "verdict"],
                rows))
