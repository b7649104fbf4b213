"""The critical statements: P7-P9 (P(tau), <tau> and <s> near alpha_c) and P13 (F at alpha_c is a random walk)."""

import math

import numpy as np

from sam_cli import spec as specs
from sam_cli.estimators import jackknife_groups, unit_groups
from sam_cli.experiments.stickslip import WINDOWS, critical_exponent, two_state_errors, two_state_free_slope, two_state_tau
from sam_cli.limits import chi2_sf, total, verdict, verdict_over
from benchmarks.claims.common import Claim, asymptotic_verdict, extrapolate, pm, pm2, table, value_of, verdict_word
from benchmarks.claims.phases import scan_cells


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
