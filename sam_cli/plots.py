"""Figures from results files only (never from a run in memory).

`figures(path)` returns (name, Figure) pairs for the file's kind; `plot_file`
saves them. matplotlib is an optional extra: `pip install "sam-cli[plot]"`.
"""

import os
from pathlib import Path

import numpy as np

from sam_cli.errors import COMMAND_LINE, UserError

INSTALL_HINT = 'sam plot needs matplotlib: pip install "sam-cli[plot]" (or pip install matplotlib)'


def require_matplotlib():
    """Import matplotlib with the Agg backend, or fail with the install hint."""
    try:
        import matplotlib
    except ImportError:
        raise UserError("matplotlib", "", INSTALL_HINT) from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams.update({"figure.dpi": 110, "font.size": 10, "axes.grid": True, "grid.alpha": 0.3,
                         "savefig.bbox": "tight"})
    return plt


def _read(path):
    from sam_cli.store import read_results

    root, summary, datasets = read_results(path)
    return root, summary, {name: ds.data for name, ds in datasets.items()}


def _new(plt, root, title, size=(5.2, 3.8)):
    fig, ax = plt.subplots(figsize=size)
    ax.set_title(f"{title}\n{root['kind']} spec {root['spec_id'][:10]}, seed {root['seed']}", fontsize=9)
    return fig, ax


def _density(counts, edges):
    total = counts.sum()
    return counts / (total * np.diff(edges)) if total else np.zeros(counts.size)


def _log_axes(ax, xlabel, ylabel):
    """Finish a log-log panel: scales, labels, legend."""
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=8)


def _silo(plt, root, s, d):
    out = []
    if "hist/W/counts" in d:
        fig, ax = _new(plt, root, "Apparent weight")
        ax.stairs(_density(d["hist/W/counts"], d["hist/W/edges"]), d["hist/W/edges"], label="sam", color="C0")
        ax.set_xlabel(r"$W / \langle W \rangle$")
        ax.set_ylabel(r"$P(W / \langle W \rangle)$")
        ax.text(0.97, 0.95, f"rel. std = {s['W_relstd']:.4f} ± {s['W_relstd_err']:.4f}", transform=ax.transAxes,
                ha="right", va="top")
        out.append(("W_hist", fig))
    if "hist/w_bottom/counts" in d:
        edges = d["hist/w_bottom/edges"]
        p = _density(d["hist/w_bottom/counts"], edges)
        centre = np.sqrt(edges[:-1] * edges[1:]) if edges[0] > 0 else 0.5 * (edges[:-1] + edges[1:])
        fig, ax = _new(plt, root, "Bottom local weights")
        keep = p > 0
        ax.plot(centre[keep], p[keep], "o", ms=3, label="sam", color="C0")
        v = np.geomspace(max(edges[0], 1e-3), edges[-1], 300)
        ax.plot(v, 4 * v * np.exp(-2 * v), "--", color="0.4", label=r"q-model $4v\,e^{-2v}$")
        gamma = s.get("w_bottom_tail_exponent", np.nan)
        if np.isfinite(gamma):
            lo, hi = s["w_bottom_tail_fit_min"], s["w_bottom_tail_fit_max"]
            x = np.geomspace(lo, hi, 50)
            ref = np.interp(np.log(lo), np.log(centre[keep]), np.log(p[keep]))
            ax.plot(x, np.exp(ref) * (x / lo) ** -gamma, "-", color="C3",
                    label=rf"fit $v^{{-{gamma:.2f} \pm {s['w_bottom_tail_exponent_err']:.2f}}}$")
        _log_axes(ax, r"$v = w(i, H) / \langle w \rangle$", r"$P(v)$")
        if keep.any():
            ax.set_ylim(p[keep].min() / 3, p[keep].max() * 3)
        out.append(("w_bottom", fig))
    if "silo/profile_mean" in d:
        W = d["silo/profile_mean"]
        n = np.arange(W.size)
        err = np.sqrt(d["silo/profile_var"] / s["n_silos"])
        fig, ax = _new(plt, root, "Janssen curve")
        ax.errorbar(n, W, yerr=err, fmt="-", color="C0", label=r"$\langle W(n) \rangle$")
        if np.isfinite(s.get("W_sat", np.nan)):
            ax.plot(n, s["W_sat"] * (1 - np.exp(-(n + 1) / s["lambda"])), "--", color="C3",
                    label=rf"fit $W_{{sat}} = {s['W_sat']:.4g}$, $\lambda = {s['lambda']:.4g}$")
        ax.set_xlabel("depth $n$ (rows)")
        ax.set_ylabel(r"$W(n)$ ($w_g$)")
        ax.legend(fontsize=8)
        out.append(("janssen", fig))
    if "fields/w" in d:
        for k in range(d["fields/w"].shape[0]):
            out.append((f"network_{k}", _network(plt, root, d["fields/w"][k], d["fields/q"][k], k)))
    return out


def contacts(w, q):
    """Load-carrying contacts of a field: (segments, loads) with a segment
    from grain (i, n) to (i+1, n+1) carrying q w, and to (i-1, n+1)
    carrying w - q w; i = c - L. Contacts into the walls are left out."""
    rows, ncols = w.shape
    L = (ncols - 1) // 2
    segments, loads = [], []
    for n in range(rows - 1):
        for c in range(ncols):
            if w[n, c] <= 0:
                continue
            right = q[n, c] * w[n, c]
            for dc, load in ((1, right), (-1, w[n, c] - right)):
                if load > 0 and 0 <= c + dc < ncols:
                    segments.append([(c - L, n), (c + dc - L, n + 1)])
                    loads.append(load)
    return segments, np.array(loads)


def draw_network(ax, w, q):
    """The load-carrying contacts of a field on `ax`, each as wide as its
    load, with the walls; at equal aspect, so that a contact is at 45
    degrees as on the lattice."""
    from matplotlib.collections import LineCollection

    segments, loads = contacts(w, q)
    rows, ncols = w.shape
    L = (ncols - 1) // 2
    widths = 0.2 + 3.0 * loads / loads.max() if loads.size else []
    ax.add_collection(LineCollection(segments, linewidths=widths, colors="k"))
    for x in (-L - 0.5, L + 0.5):
        ax.axvline(x, color="C1", lw=3)
    ax.set_xlim(-L - 1, L + 1)
    ax.set_ylim(rows, -1)
    ax.set_aspect("equal")
    ax.set_xlabel("$i$ (lattice units)")
    ax.grid(False)


def _network(plt, root, w, q, k):
    fig, ax = _new(plt, root, f"Stress paths, silo {k}", size=(4.5, 6))
    draw_network(ax, w, q)
    ax.set_ylabel("depth $n$ (rows)")
    return fig


def _sweep(plt, root, s, d):
    out = []
    fig, ax = _new(plt, root, r"$W(R_c)$ of the first silos")
    silo, R, W = d["sweep/silo"], d["sweep/R_c"], d["sweep/W"]
    R_max = R.max()
    for k in np.unique(silo)[:4]:
        sel = silo == k
        x = np.r_[R[sel], R_max]
        y = np.r_[W[sel], W[sel][-1]]
        ax.step(x, y, where="post", lw=1, label=f"silo {k}")
        jumps = d["sweep/resolved"][sel]
        ax.plot(R[sel][jumps], W[sel][jumps], "|", ms=6, color="k")
    ax.set_xlabel("$R_c$")
    ax.set_ylabel("$W$ ($w_g$)")
    ax.legend(fontsize=8)
    out.append(("W_of_Rc", fig))

    edges = d["hist/delta/edges"]
    p = d["hist/delta/density"]
    centre = np.sqrt(edges[:-1] * edges[1:])
    fig, ax = _new(plt, root, r"Static avalanches: $\Delta\,P(\Delta)$")
    keep = p > 0
    ax.plot(centre[keep], centre[keep] * p[keep], "o", ms=3, label="sam")
    x = s.get("delta_exponent", np.nan)
    if np.isfinite(x):
        lo, hi = s["delta_fit_min"], s["delta_fit_max"]
        sel = keep & (centre >= lo) & (centre <= hi)
        grid = np.geomspace(lo, hi, 50)
        amp = np.exp(np.mean(np.log(centre[sel] * p[sel]) - (1 - x) * np.log(centre[sel])))
        ax.plot(grid, amp * grid ** (1 - x), "-", color="C3", label=rf"fit $\Delta^{{-{x:.2f} \pm {s['delta_exponent_err']:.2f}}}$")
        ax.axvspan(lo, hi, color="C3", alpha=0.06)
    _log_axes(ax, r"$\Delta = |\delta W| / W$", r"$\Delta\,P(\Delta)$")
    local = d.get("delta/local_exponent")
    if local is not None and np.isfinite(local).any():  # the local exponent per decade, on a twin axis
        decades = d["delta/decade_edges"]
        centre = np.sqrt(decades[:-1] * decades[1:])
        err = np.where(np.isfinite(d["delta/local_exponent_err"]), d["delta/local_exponent_err"], 0.0)
        twin = ax.twinx()
        twin.errorbar(centre, local, yerr=err, fmt="s", ms=3, color="C2", capsize=2, label="local exponent per decade")
        twin.axhline(1.0, color="C2", lw=0.8, ls=":")
        twin.set_ylabel("local exponent $x$ of $\\Delta^{-x}$", color="C2")
        twin.legend(fontsize=8, loc="lower right")
    out.append(("delta", fig))
    return out


def _critical(plt, root, d, over):
    """<tau> below alpha_c and <s> above it against |alpha - alpha_c|, with
    the fitted exponents (on the points within 0.1) and the two-state
    predictions from the measured pi."""
    import tomllib

    piston = tomllib.loads(root["spec_toml"]).get("piston", {})
    dt, dF = piston.get("dt", 1.0), piston.get("dF", 1.0)
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.8))
    fig.suptitle(f"Near the critical point\n{root['kind']} spec {root['spec_id'][:10]}, seed {root['seed']}", fontsize=9)
    alpha = d["scan/alpha"]
    for i, value in enumerate(d[f"scan/{over}"]):
        a_c, p, pi = d["scan/alpha_c"][i], d["scan/p"][i], d["scan/pi"][i]
        if not np.isfinite(a_c):
            continue
        free = p * (1 - pi)
        for ax, side, name, exponent, sign in ((left, alpha < a_c, "tau_mean_censored", "tau_mean_exponent", -1),
                                               (right, alpha > a_c, "slope_free", "slope_exponent", 1)):
            x, y, err = np.abs(alpha - a_c)[side], d[f"scan/{name}"][i][side], d[f"scan/{name}_err"][i][side]
            keep = np.isfinite(y) & (y > 0)
            line = ax.errorbar(x[keep], y[keep], yerr=np.nan_to_num(err[keep]), fmt="o", ms=3, capsize=2,
                               label=f"{over} = {value:g}")
            with np.errstate(divide="ignore", invalid="ignore"):
                two = dt * (1 + pi / (free - pi)) if sign < 0 else (1 - free / pi) * dF / dt
            two = two[side]
            ok = np.isfinite(two) & (two > 0)
            ax.plot(x[ok], two[ok], ":", color=line[0].get_color(), lw=1)
            e = d[f"scan/{exponent}"][i]
            near = keep & (x <= 0.1)
            if np.isfinite(e) and near.any():
                grid = np.geomspace(x[near].min(), x[near].max(), 20)
                amp = np.exp(np.mean(np.log(y[near]) - sign * e * np.log(x[near])))
                ax.plot(grid, amp * grid ** (sign * e), "-", color=line[0].get_color(), lw=1,
                        label=f"fit: exponent {e:.2f} ± {d[f'scan/{exponent}_err'][i]:.2f}")
    _log_axes(left, r"$\alpha_c - \alpha$", r"$\langle\tau\rangle$ (censored; dotted: two-state)")
    _log_axes(right, r"$\alpha - \alpha_c$", r"$\langle s\rangle$ (free slope; dotted: two-state)")
    return fig


def _stickslip(plt, root, s, d):
    out = []
    if "scan/alpha" in d:
        alpha = d["scan/alpha"]
        over = s["scan_over"]
        fig, ax = _new(plt, root, r"Jam probability $\pi(\alpha)$")
        for i, value in enumerate(d[f"scan/{over}"]):
            line = ax.errorbar(alpha, d["scan/pi"][i], yerr=d["scan/pi_err"][i], fmt="o-", ms=3, label=f"{over} = {value:g}")
            p = d["scan/p"][i]
            ax.axhline(p / (1 + p), color=line[0].get_color(), ls="--", lw=0.8)
        ax.set_xlabel(r"$\alpha$")
        ax.set_ylabel(r"$\pi$ (dashed: $p / (1+p)$)")
        ax.legend(fontsize=8)
        out.append(("pi_alpha", fig))

        x = d[f"scan/{over}"]
        fig, ax = _new(plt, root, rf"Phase diagram $\alpha_c({over})$")
        ax.errorbar(x, d["scan/alpha_c"], yerr=d["scan/alpha_c_err"], fmt="o", capsize=3, label=r"from $\pi(\alpha_c) = p/(1+p)$")
        ax.errorbar(x, d["scan/alpha_c_dynamics"], yerr=d["scan/alpha_c_dynamics_err"], fmt="s", mfc="none",
                    capsize=3, label="from the drift of $F$")
        ax.text(0.05, 0.92, "sticking stick-slip", transform=ax.transAxes)
        ax.text(0.95, 0.05, "slipping stick-slip", transform=ax.transAxes, ha="right")
        ax.set_xlabel(f"${over}$" if over == "p" else "$R_c$")
        ax.set_ylabel(r"$\alpha_c$")
        ax.legend(fontsize=8, loc="center right")
        out.append(("phase_diagram", fig))
        out.append(("critical", _critical(plt, root, d, over)))
        if "scan/tau_hist/counts" in d and np.isfinite(d["scan/tau_alpha"]).any():
            fig, ax = _new(plt, root, r"$P(\tau)$ just below $\alpha_c$")
            edges = d["scan/tau_hist/edges"]
            centre = np.sqrt(edges[:-1] * edges[1:])
            for i, value in enumerate(x):
                if not np.isfinite(d["scan/tau_alpha"][i]):
                    continue
                p_tau = _density(d["scan/tau_hist/counts"][i], edges)
                keep = p_tau > 0
                line = ax.plot(centre[keep], p_tau[keep], "o", ms=3,
                               label=f"{over} = {value:g}, alpha = {d['scan/tau_alpha'][i]:.3f}")
                e, lo, hi = d["scan/tau_exponent"][i], d["scan/tau_fit_min"][i], d["scan/tau_fit_max"][i]
                sel = keep & (centre >= lo) & (centre <= hi)
                if np.isfinite(e) and sel.any():
                    grid = np.geomspace(lo, hi, 20)
                    amp = np.exp(np.mean(np.log(p_tau[sel]) + e * np.log(centre[sel])))
                    ax.plot(grid, amp * grid**-e, "-", color=line[0].get_color(),
                            label=rf"$\tau^{{-{e:.2f} \pm {d['scan/tau_exponent_err'][i]:.2f}}}$ on [{lo:g}, {hi:g}]")
            _log_axes(ax, r"$\tau$ ($dt$)", r"$P(\tau)$")
            out.append(("P_tau_critical", fig))
        return out
    if "traces/F" in d:
        fig, (ax, zoom) = plt.subplots(1, 2, figsize=(9, 3.8))
        ax.set_title(f"Piston force $F(t)$\n{root['kind']} spec {root['spec_id'][:10]}, seed {root['seed']}", fontsize=9)
        t, F = d["traces/t"], d["traces/F"]
        for r in range(min(F.shape[0], 4)):
            ax.plot(t[r], F[r], lw=0.7, label=f"run {r}")
        first = slice(0, min(400, F.shape[1]))
        zoom.plot(t[0, first], F[0, first], "-", lw=0.8, color="C0", drawstyle="steps-post")
        zoom.set_title("run 0, first steps: sticks rise, slips drop at fixed $t$", fontsize=9)
        for a in (ax, zoom):
            a.set_xlabel("$t$ ($dt$)")
            a.set_ylabel("$F$ ($dF$)")
        ax.legend(fontsize=8)
        out.append(("F_t", fig))
    edges = d["hist/tau/edges"]
    p = _density(d["hist/tau/counts"], edges)
    centre = np.sqrt(edges[:-1] * edges[1:])
    fig, ax = _new(plt, root, r"Return times $P(\tau)$")
    keep = p > 0
    ax.plot(centre[keep], p[keep], "o", ms=3, label="sam")
    if keep.any():
        ref = centre[keep][0]
        ax.plot(centre[keep], p[keep][0] * (centre[keep] / ref) ** -1.5, "--", color="0.4", label=r"$\tau^{-3/2}$")
    _log_axes(ax, r"$\tau$ ($dt$)", r"$P(\tau)$")
    out.append(("P_tau", fig))
    return out


DRAWERS = {"silo": _silo, "sweep-rc": _sweep, "stickslip": _stickslip}


def figures_of(root, summary, data, source="results"):
    """(name, Figure) pairs for a kind's root attributes, summary and data."""
    plt = require_matplotlib()
    kind = root.get("kind")
    if kind not in DRAWERS:
        raise UserError(source, "kind", f"no figures for results of kind {kind!r}")
    return DRAWERS[kind](plt, root, summary, data)


def figures(path):
    """(name, Figure) pairs for a results file, chosen by its kind."""
    return figures_of(*_read(path), source=path)


def save_figures(pairs, out_dir, stem, fmt="png", close=True):
    """Save (name, Figure) pairs as out_dir/STEM_NAME.FMT (NAME.FMT without
    a stem), each atomically; returns the paths."""
    plt = require_matplotlib()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name, fig in pairs:
        target = out_dir / (f"{stem}_{name}.{fmt}" if stem else f"{name}.{fmt}")
        tmp = target.with_name(f".{target.name}.{os.getpid()}.tmp")
        try:
            fig.savefig(tmp, format=fmt)
            os.replace(tmp, target)
        finally:
            tmp.unlink(missing_ok=True)
            if close:
                plt.close(fig)
        written.append(target)
    return written


def campaign_figure(root, summary, data, x, y, source="table"):
    """A statistic against a grid parameter of a campaign table, with error
    bars (from its _err column), one line per value of the other parameters."""
    plt = require_matplotlib()
    keys = str(summary.get("grid_keys", "")).split()
    if x not in keys:
        raise UserError(COMMAND_LINE, "--x", f"{x!r} is not a grid parameter of {source}; it has {', '.join(keys)}")
    stats = sorted(n.removeprefix("campaign/") for n in data if n.startswith("campaign/"))
    if y is None or f"campaign/{y}" not in data or y in keys or y in ("point", "file", "status"):
        raise UserError(COMMAND_LINE, "--y", f"{y!r} is not a statistic of {source}; it has {', '.join(stats)}")
    others = [k for k in keys if k != x]
    xs, ys = np.asarray(data[f"campaign/{x}"], dtype=float), np.asarray(data[f"campaign/{y}"], dtype=float)
    errs = np.asarray(data.get(f"campaign/{y}_err", np.full(ys.shape, np.nan)), dtype=float)
    groups = {}
    for i in range(xs.size):
        groups.setdefault(tuple(data[f"campaign/{k}"][i] for k in others), []).append(i)
    fig, ax = plt.subplots(figsize=(5.2, 3.8))
    ax.set_title(f"{y} against {x}\n{summary.get('base_kind')} campaign, {summary.get('n_done')} of "
                 f"{summary.get('n_points')} points, seed {root['seed']}", fontsize=9)
    for values, rows in groups.items():
        rows = sorted((i for i in rows if np.isfinite(ys[i])), key=lambda i: xs[i])
        label = ", ".join(f"{k} = {_text(v)}" for k, v in zip(others, values)) or None
        ax.errorbar(xs[rows], ys[rows], yerr=np.where(np.isfinite(errs[rows]), errs[rows], 0.0), marker="o",
                    capsize=3, label=label)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    if others:
        ax.legend(fontsize=8)
    return [(f"{y}_vs_{x}", fig)]


def _text(value):
    return value.decode() if isinstance(value, bytes) else f"{value:g}" if isinstance(value, float) else str(value)


def plot_file(path, out_dir=None, fmt="png", x=None, y=None):
    """Draw and save every figure of a results file (for a campaign table,
    the statistic y against the parameter x); returns the paths."""
    path = Path(path)
    root, summary, data = _read(path)
    if root.get("checkpoint"):
        raise UserError(path, "(file)", "a checkpoint, not a results file: finish its run with --resume, then plot that")
    if root.get("shard_count") and not root.get("shards"):
        raise UserError(path, "(file)", "a shard: merge the shards (sam merge), then plot the merged file")
    if root.get("kind") == "campaign":
        if x is None or y is None:
            raise UserError(COMMAND_LINE, "--x" if x is None else "--y",
                            "a campaign table needs --x PARAMETER and --y STATISTIC")
        pairs = campaign_figure(root, summary, data, x, y, path)
    elif x is not None or y is not None:
        raise UserError(COMMAND_LINE, "--x" if x is not None else "--y", "only for a campaign table")
    else:
        pairs = figures_of(root, summary, data, source=path)
    return save_figures(pairs, out_dir if out_dir is not None else path.parent, path.stem, fmt)
