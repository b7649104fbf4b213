"""The silo ensemble (docs/model.md section 4): spec -> Result."""

from dataclasses import dataclass

import numpy as np

from sam_cli import laws, libm_array, rng
from sam_cli.estimators import fit_janssen, fit_power_tail, jackknife, power_tail_gof, weight_statistics
from sam_cli.experiments.kind import F8, Kind
from sam_cli.lattice import grains_in_row, n_columns, on_lattice, on_lattice_3d, total_grains
from sam_cli.results import Dataset, Result
from sam_cli.spec import SiloSpec
from sam_cli.statistics import Counts, MomentTree, Moments, histogram_edges
from sam_cli.work import Work, added, concatenated, trees

TAIL_BOOTSTRAP = 100  # synthetic histograms of the tail's goodness of fit (p known to about 0.03 near 0.1)


JACKKNIFE_GROUPS = 16


def kernel_arguments(spec):
    """The effect arguments of the silo kernel for a spec (docs/model.md sections 1 to 3)."""
    lattice, grains, arching = spec.lattice, spec.grains, spec.arching
    w_g = grains.weight
    # R_c >= 1 with w_g > 0 can never slip (|w+ - w-| < w): compile no slip logic.
    slips = arching.enabled and (arching.R_c < 1.0 or w_g == 0.0)
    return dict(
        L=lattice.L,
        H=lattice.depth,
        periodic=lattice.boundary == "periodic",
        dimension=lattice.dimension,
        law=laws.pack(grains),
        arching=slips,
        R_c=arching.R_c if slips else 0.0,
        w_g=w_g,
    )


BLOCK = 64  # silos: the kernel's parallel tasks; chunks, shards and checkpoints start at multiples of it


def chunk_size(H, ncols, dimension=2):
    """Silos per kernel call: a multiple of BLOCK and a function of the
    lattice only (never of the thread count)."""
    return int(np.clip(2**22 // (H + 1 + ncols ** (dimension - 1)) // BLOCK * BLOCK, BLOCK, 16384))


def plate(L, periodic, dimension):
    """The shape of one row's field: (ncols,) or, in three dimensions, (ncols, ncols)."""
    return (n_columns(L, periodic),) * (dimension - 1)


def bottom_sites(L, H, periodic, dimension):
    """The mask of the bottom row's sites in a field of shape plate(...)."""
    return on_lattice(L, H, periodic) if dimension == 2 else on_lattice_3d(L, H, periodic)


NUMPY_SECONDS = 0.05  # runs predicted to take less in NumPy skip numba (it takes ~0.5 s to load)


def numpy_is_faster(args, count):
    """Whether `count` silos take less than NUMPY_SECONDS in the NumPy
    implementation (sam_cli.reference: ~15 us + 0.3 us per column per row,
    measured; the beta law draws site by site there, so never; in three
    dimensions never either: the reference builds whole fields a row)."""
    ncols = n_columns(args["L"], args["periodic"])
    return args["dimension"] == 2 and laws.numpy_vectorises(args["law"]) and count * (args["H"] + 1) * (15e-6 + 0.3e-6 * ncols) < NUMPY_SECONDS


def kernel_pass(spec, args, first, count, pieces=None, w_edges=None, rows=False, bottom=False,
                fields_w=None, fields_q=None, numpy=False):
    """One kernel call over silos first .. first+count-1 (first a multiple of BLOCK).

    `pieces`: chunk-relative silo indices where the profile's pieces start
    (and count at the end) -- returns their Moments; `w_edges`: bin the
    bottom row's w / <w> -- returns its Counts; `rows`, `bottom`: also return
    W(n) and w(c, H) per silo. Returns a dict of what was asked for, with W and absorbed.
    `numpy`: compute it with sam_cli.reference instead, which gives the same
    bits (tests/test_kernels.py) without loading numba.
    """
    if numpy:
        return _numpy_pass(spec, args, first, count, pieces, w_edges, rows, bottom, fields_w, fields_q)
    from sam_cli.kernels.silo import silo_chunk
    from sam_cli.kernels.silo3d import silo_chunk_3d

    L, H = args["L"], args["H"]
    blocks = -(-count // BLOCK)
    out = dict(W=np.zeros(count), absorbed=np.zeros(count))
    piece_start = np.asarray(pieces if pieces is not None else [0], dtype=np.int64)
    n_pieces = piece_start.size - 1
    block_piece = np.searchsorted(piece_start[:-1], np.arange(blocks + 1) * BLOCK).astype(np.int64)
    piece_mean, piece_m2 = np.zeros((n_pieces, H + 1)), np.zeros((n_pieces, H + 1))
    edges = np.zeros(1) if w_edges is None else np.asarray(w_edges, dtype=np.float64)
    w_counts = np.zeros((0 if w_edges is None else blocks, edges.size + 1), dtype=np.int64)
    row_sums = np.zeros((count, H + 1) if rows else (0, 0))
    shape = plate(L, args["periodic"], args["dimension"])
    bottom_rows = np.zeros((count,) + shape if bottom else (0,) * (1 + len(shape)))
    if fields_w is None:
        fields_w = np.zeros((0, 0) + shape)
        fields_q = np.zeros((0, 0) + shape if args["dimension"] == 2 else (0, 0, 2) + shape)
    chunk = silo_chunk if args["dimension"] == 2 else silo_chunk_3d
    chunk(args["law"][0], args["arching"])(
        rng.silo_keys(spec.seed, first, count), first, BLOCK, L, H, args["periodic"],
        args["law"], args["R_c"], args["w_g"], out["W"], out["absorbed"],
        piece_start, block_piece, piece_mean, piece_m2, edges, w_counts,
        row_sums, bottom_rows, fields_w, fields_q,
    )
    if n_pieces:
        out["pieces"] = [Moments(int(piece_start[k + 1] - piece_start[k]), piece_mean[k], piece_m2[k])
                         for k in range(n_pieces)]
    if w_edges is not None:
        packed = w_counts.sum(axis=0)
        out["w_counts"] = Counts(packed[:-2], int(packed[-2]), int(packed[-1]))
    if rows:
        out["row_sums"] = row_sums
    if bottom:
        out["bottom_rows"] = bottom_rows
    return out


def _numpy_pass(spec, args, first, count, pieces, w_edges, rows, bottom, fields_w, fields_q):
    """kernel_pass by the NumPy reference, silo by silo, reduced as the kernel does."""
    from sam_cli.reference import propagate_silo, propagate_silo_3d

    L, H, periodic, dimension = args["L"], args["H"], args["periodic"], args["dimension"]
    R_c = args["R_c"] if args["arching"] else None
    propagate = propagate_silo if dimension == 2 else propagate_silo_3d
    silos = [propagate(key, L, H, periodic, args["law"], R_c, args["w_g"])
             for key in rng.silo_keys(spec.seed, first, count)]
    out = dict(W=np.array([s.W for s in silos]), absorbed=np.array([s.absorbed for s in silos]))
    row_sums = np.array([s.row_sums for s in silos]).reshape(count, H + 1)
    bottom_rows = np.array([s.w[H] for s in silos]).reshape((count,) + plate(L, periodic, dimension))
    if pieces is not None:
        out["pieces"] = [Moments.of(row_sums[p0:p1]) for p0, p1 in zip(pieces[:-1], pieces[1:])]
    if w_edges is not None:
        mask = bottom_sites(L, H, periodic, dimension)
        out["w_counts"] = Counts.of(bottom_rows[:, mask] / (out["W"][:, None] / mask.sum()), w_edges)
    if rows:
        out["row_sums"] = row_sums
    if bottom:
        out["bottom_rows"] = bottom_rows
    if fields_w is not None:
        for s in range(max(0, min(count, fields_w.shape[0] - first))):
            fields_w[first + s], fields_q[first + s] = silos[s].w, silos[s].q
    return out


def run_chunk(spec, args, first, count, profile, bottom, fields_w=None, fields_q=None):
    """Run silos first .. first+count-1; returns W, absorbed, and per silo
    the row sums W(n) (with `profile`) and the bottom rows w(c, H) (with `bottom`)."""
    out = kernel_pass(spec, args, first, count, rows=profile, bottom=bottom, fields_w=fields_w, fields_q=fields_q)
    return out["W"], out["absorbed"], out.get("row_sums"), out.get("bottom_rows")


@dataclass
class SiloWork(Work):
    """The silos done: W and the wall load per silo, the fields of the first
    ones, the bottom row's histogram counts (with under- and overflow last)
    and the profile's moments, a MomentTree per jackknife group."""

    W: np.ndarray = concatenated()
    absorbed: np.ndarray = concatenated()
    fields_w: np.ndarray = concatenated()
    fields_q: np.ndarray = concatenated()
    w_counts: np.ndarray = added()
    profile: list = trees()


def axes(spec):
    """The silo ensemble's one axis of work: (silos, step of shard boundaries)."""
    return [(spec.ensemble.n_silos, BLOCK)]


def group_bounds(N):
    """Silo index where each jackknife group starts (and N at the end)."""
    groups = min(JACKKNIFE_GROUPS, N)
    return [g * N // groups for g in range(groups + 1)]


def compute(spec, ranges, progress=None, stop=None, numpy=None):
    """Simulate silos [lo, hi) of a resolved silo spec into a SiloWork.

    The profile's moments are kept per jackknife group in a MomentTree of
    pieces (a BLOCK of silos cut at group boundaries), so that shards and
    checkpoints add up exactly. `progress(done, total)` is called after each
    chunk; when `stop()` says True the silos done so far are returned.
    `numpy`: the NumPy reference (True) or the kernels (False) instead of
    the faster for this many silos (the same bits either way).
    """
    (lo, hi), = ranges
    args = kernel_arguments(spec)
    L, H, periodic, dimension = args["L"], args["H"], args["periodic"], args["dimension"]
    obs = spec.observables
    N = spec.ensemble.n_silos
    shape = plate(L, periodic, dimension)
    chunk = chunk_size(H, shape[0], dimension)
    bounds = group_bounds(N)
    groups = [MomentTree() for _ in bounds[:-1]]
    w_edges = histogram_edges(spec.histograms.w_bottom) if obs.hist_w_bottom else None
    w_counts = Counts(np.zeros(w_edges.size - 1, dtype=np.int64)) if obs.hist_w_bottom else None
    W, absorbed = np.zeros(hi - lo), np.zeros(hi - lo)
    fields_w = fields_q = None
    if obs.fields:
        fields_w = np.zeros((obs.fields, H + 1) + shape)
        fields_q = np.zeros((obs.fields, H + 1) + ((2,) if dimension == 3 else ()) + shape)
    if numpy is None:
        numpy = numpy_is_faster(args, hi - lo)
    end = lo
    for first in range(lo, hi, chunk):
        count = min(chunk, hi - first)
        # pieces: the blocks of this chunk, cut at the jackknife groups' bounds
        starts = sorted(set(range(first, first + count, BLOCK)) | {g for g in bounds if first < g < first + count})
        pieces = np.array(starts + [first + count]) - first if obs.profile else None
        out = kernel_pass(spec, args, first, count, pieces, w_edges, fields_w=fields_w, fields_q=fields_q,
                          numpy=numpy)
        W[first - lo : first - lo + count] = out["W"]
        absorbed[first - lo : first - lo + count] = out["absorbed"]
        if obs.profile:
            for p0, moments in zip(starts, out["pieces"]):
                g = int(np.searchsorted(bounds, p0, side="right")) - 1
                groups[g].push(p0 // BLOCK - bounds[g] // BLOCK, 1, moments)
        if obs.hist_w_bottom:
            w_counts = w_counts.merge(out["w_counts"])
        end = first + count
        if progress is not None:
            progress(end, N)
        if stop is not None and stop() and end < hi:
            break
    work = SiloWork([[(lo, end)]], W=W[: end - lo], absorbed=absorbed[: end - lo])
    if obs.hist_w_bottom:
        work.w_counts = np.r_[w_counts.counts, w_counts.underflow, w_counts.overflow]
    if obs.profile:
        work.profile = groups
    if obs.fields:
        k0, k1 = min(lo, obs.fields), min(end, obs.fields)
        work.fields_w, work.fields_q = fields_w[k0:k1], fields_q[k0:k1]
    return work


def finish(spec, work):
    """The Result of the silos of a SiloWork (all of the spec's, unless a
    merge with missing shards left some out)."""
    args = kernel_arguments(spec)
    L, H, periodic, dimension = args["L"], args["H"], args["periodic"], args["dimension"]
    obs = spec.observables
    W, absorbed = work.W, work.absorbed
    N = W.size
    if not numpy_is_faster(args, N):  # a run of the kernels: the statistics' math compiled too
        from sam_cli.kernels import vecmath

        libm_array.use(vecmath.compiled())
    grains = total_grains(L, H, periodic, dimension)
    mass = spec.grains.weight * grains
    summary = weight_statistics(W)
    summary.update(
        n_silos=N,
        n_grains=grains,
        absorbed_mean=float(absorbed.mean()),
        mass_balance_max_relerr=float(np.max(np.abs(W + absorbed - mass)) / mass) if mass else 0.0,
    )
    datasets = {}
    if obs.per_silo:
        datasets["silo/W"] = Dataset(W, "w_g", "apparent weight W = sum_i w(i, H) of each silo")
        datasets["silo/absorbed"] = Dataset(absorbed, "w_g", "load absorbed by the walls, per silo")
    if obs.profile:
        _profile(datasets, summary, [tree.total(H + 1) for tree in work.profile], L, H, periodic, dimension)
    if obs.hist_W:
        edges = histogram_edges(spec.histograms.W)
        counts = Counts.of(W / summary["W_mean"], edges)
        _histogram(datasets, "W", counts, edges, "W / <W>", "<W>: ensemble mean of W")
    if obs.hist_w_bottom:
        w_edges = histogram_edges(spec.histograms.w_bottom)
        packed = work.w_counts
        w_counts = Counts(packed[:-2], int(packed[-2]), int(packed[-1]))
        _histogram(
            datasets, "w_bottom", w_counts, w_edges, "w(i, H) / <w>",
            "<w>: mean of w(i, H) over the bottom row of the same silo",
        )
        gamma, err, lo, hi, status = fit_power_tail(w_counts.counts, w_edges, spec.histograms.tail_min)
        gof = np.nan
        if status == "ok" and lo <= 1.0:  # w / <w> has mean 1
            status = f"ok; the fitted range starts at {lo:g}, not above the mean 1: no tail, no goodness of fit"
        elif status == "ok":
            first, last = (int(np.searchsorted(w_edges, v * (1 - 1e-12))) for v in (lo, hi))
            gof = power_tail_gof(w_counts.counts, w_edges, first, last, 1.0 - gamma, TAIL_BOOTSTRAP, spec.seed)
        summary.update(w_bottom_tail_exponent=gamma, w_bottom_tail_exponent_err=err,
                       w_bottom_tail_fit_min=lo, w_bottom_tail_fit_max=hi, w_bottom_tail_fit=status,
                       w_bottom_tail_gof_p=gof)
    if obs.fields:
        fields_w, fields_q = work.fields_w, work.fields_q
        if dimension == 2:
            datasets["fields/w"] = Dataset(fields_w, "w_g", "w(i, n) of the first silos, (silo, n, i + L); 0 off the lattice")
            datasets["fields/q"] = Dataset(fields_q, "1", "q+(i, n) after the slip rule, (silo, n, i + L); 0 off the lattice")
        else:
            datasets["fields/w"] = Dataset(fields_w, "w_g", "w(i, j, n) of the first silos, (silo, n, i + L, j + L); "
                                           "0 off the lattice")
            datasets["fields/q"] = Dataset(fields_q, "1", "fractions of w(i, j, n) passed to +x (axis 0) and to +y "
                                           "(axis 1) after the slip rule, (silo, n, axis, i + L, j + L); 0 off the lattice")
    return Result(KIND.command, datasets, summary)


def _profile(datasets, summary, group_moments, L, H, periodic, dimension):
    """Mean profile W(n), its variance, and the Janssen fit with jackknife errors."""
    total = Moments.empty(H + 1)
    for m in group_moments:
        total = total.merge(m)
    datasets["silo/profile_mean"] = Dataset(total.mean, "w_g", "ensemble mean of W(n) = sum_i w(i, n), n = 0..H")
    datasets["silo/profile_var"] = Dataset(total.var, "w_g^2", "ensemble variance of W(n)")
    datasets["silo/grains_per_row"] = Dataset(grains_in_row(L, np.arange(H + 1), periodic, dimension), "1",
                                                  "grains in row n")
    w_sat, lam, status = fit_janssen(total.mean)
    leave_out = []
    N = total.count
    for m in group_moments:
        rest = N - m.count
        if rest > 0 and m.count > 0:
            leave_out.append(fit_janssen((total.mean * N - m.mean * m.count) / rest)[:2])
    leave_out = np.array(leave_out).reshape(-1, 2)
    summary.update(
        W_sat=w_sat,
        W_sat_err=jackknife(leave_out[:, 0], w_sat),
        **{"lambda": lam, "lambda_err": jackknife(leave_out[:, 1], lam)},
        janssen_fit=status,
    )


def _histogram(datasets, name, counts, edges, quantity, mean_note):
    attrs = dict(underflow=counts.underflow, overflow=counts.overflow, quantity=quantity, normalised_by=mean_note)
    datasets[f"hist/{name}/counts"] = Dataset(counts.counts, "1", f"counts of {quantity} per bin", attrs)
    datasets[f"hist/{name}/edges"] = Dataset(edges, "1", f"bin edges of {quantity}")


def memory_parts(spec, threads):
    """The arrays a silo run holds at once (sam_cli.memory)."""
    lattice = spec.lattice
    H, dimension = lattice.depth, lattice.dimension
    ncols = n_columns(lattice.L, lattice.boundary == "periodic")
    obs, N = spec.observables, spec.ensemble.n_silos
    chunk = min(chunk_size(H, ncols, dimension), N)
    # W and the wall load per silo, and the temporaries of their statistics
    out = [("per-silo W, wall load and their statistics", 5 * F8 * N, "ensemble.n_silos")]
    if dimension == 3:  # each thread's row buffer: four shares a site of LANES silos, a line's sites and two ghosts
        from sam_cli.kernels.silo import LANES

        cells = (ncols + 2) * (ncols // 2 + 3)
        out.append(("row buffers of the 3D kernel", F8 * threads * 4 * cells * LANES, "lattice.L"))
    if obs.profile:  # W(n) of the silos of a block per thread, the moments of a chunk's pieces
        pieces = chunk // BLOCK + 16
        out.append(("profile rows and moments of a chunk", F8 * (H + 1) * (threads * BLOCK + 2 * pieces),
                    "observables.profile"))
    if obs.fields:  # w and q+ (2D), w and the two fractions (3D), per site of every row
        plate_sites = ncols ** (dimension - 1)
        out.append((f"fields w, q+ of {obs.fields} silos", (dimension + 1) * F8 * obs.fields * (H + 1) * plate_sites,
                    "observables.fields"))
    return out


def summary_rows(result):
    s = result.summary
    rows = [
        ("silos", s["n_silos"], None),
        ("W (apparent weight)", s["W_mean"], s["W_mean_err"]),
        ("std of W", s["W_std"], s["W_std_err"]),
        ("relative std of W", s["W_relstd"], s["W_relstd_err"]),
        ("wall load", s["absorbed_mean"], None),
        ("grains (w_g each)", s["n_grains"], None),
        ("max mass-balance error", s["mass_balance_max_relerr"], None),
    ]
    if "W_sat" in s:
        rows += [("W_sat (Janssen)", s["W_sat"], s["W_sat_err"]), ("lambda (Janssen)", s["lambda"], s["lambda_err"])]
        if s["janssen_fit"] != "ok":
            rows.append(("Janssen fit", s["janssen_fit"], None))
    if "w_bottom_tail_exponent" in s:
        rows.append(("tail exponent of w/<w>", s["w_bottom_tail_exponent"], s["w_bottom_tail_exponent_err"]))
        if s["w_bottom_tail_fit"] != "ok":
            rows.append(("tail fit", s["w_bottom_tail_fit"], None))
    return rows


def figures(plt, root, s, d):
    """The silo figures of a results file: histograms, the Janssen curve, stress paths."""
    from sam_cli import figure_kit as kit

    out = []
    if "hist/W/counts" in d:
        fig, ax = kit.panel(plt, root, "Apparent weight")
        ax.stairs(kit.density(d["hist/W/counts"], d["hist/W/edges"]), d["hist/W/edges"], label="sam", color="C0")
        ax.set_xlabel(r"$W / \langle W \rangle$")
        ax.set_ylabel(r"$P(W / \langle W \rangle)$")
        ax.text(0.97, 0.95, f"rel. std = {s['W_relstd']:.4f} ± {s['W_relstd_err']:.4f}", transform=ax.transAxes,
                ha="right", va="top")
        out.append(("W_hist", fig))
    if "hist/w_bottom/counts" in d:
        edges = d["hist/w_bottom/edges"]
        p = kit.density(d["hist/w_bottom/counts"], edges)
        centre = np.sqrt(edges[:-1] * edges[1:]) if edges[0] > 0 else 0.5 * (edges[:-1] + edges[1:])
        fig, ax = kit.panel(plt, root, "Bottom local weights")
        keep = p > 0
        ax.plot(centre[keep], p[keep], "o", ms=3, label="sam", color="C0")
        v = np.geomspace(max(edges[0], 1e-3), edges[-1], 300)
        if _dimension(root) == 2:
            ax.plot(v, 4 * v * np.exp(-2 * v), "--", color="0.4", label=r"q-model $4v\,e^{-2v}$")
        else:  # Coppersmith et al.'s N = 4 (the simplex law's exact deep P(v), docs/model.md section 9)
            ax.plot(v, 128 / 3 * v**3 * np.exp(-4 * v), "--", color="0.4", label=r"q-model $\frac{128}{3}v^3 e^{-4v}$")
        gamma = s.get("w_bottom_tail_exponent", np.nan)
        if np.isfinite(gamma):
            lo, hi = s["w_bottom_tail_fit_min"], s["w_bottom_tail_fit_max"]
            x = np.geomspace(lo, hi, 50)
            ref = np.interp(np.log(lo), np.log(centre[keep]), np.log(p[keep]))
            ax.plot(x, np.exp(ref) * (x / lo) ** -gamma, "-", color="C3",
                    label=rf"fit $v^{{-{gamma:.2f} \pm {s['w_bottom_tail_exponent_err']:.2f}}}$")
        kit.log_axes(ax, r"$v = w(i, H) / \langle w \rangle$", r"$P(v)$")
        if keep.any():
            ax.set_ylim(p[keep].min() / 3, p[keep].max() * 3)
        out.append(("w_bottom", fig))
    if "silo/profile_mean" in d:
        W = d["silo/profile_mean"]
        n = np.arange(W.size)
        err = np.sqrt(d["silo/profile_var"] / s["n_silos"])
        fig, ax = kit.panel(plt, root, "Janssen curve")
        ax.errorbar(n, W, yerr=err, fmt="-", color="C0", label=r"$\langle W(n) \rangle$")
        if np.isfinite(s.get("W_sat", np.nan)):
            ax.plot(n, s["W_sat"] * (1 - np.exp(-(n + 1) / s["lambda"])), "--", color="C3",
                    label=rf"fit $W_{{sat}} = {s['W_sat']:.4g}$, $\lambda = {s['lambda']:.4g}$")
        ax.set_xlabel("depth $n$ (rows)")
        ax.set_ylabel(r"$W(n)$ ($w_g$)")
        ax.legend(fontsize=8)
        out.append(("janssen", fig))
    if "fields/w" in d and d["fields/w"].ndim == 3:
        for k in range(d["fields/w"].shape[0]):
            out.append((f"network_{k}", _network(plt, root, d["fields/w"][k], d["fields/q"][k], k)))
    elif "fields/w" in d:
        for k in range(d["fields/w"].shape[0]):
            out.append((f"slice_{k}", _slice(plt, root, d["fields/w"][k], k)))
            out.append((f"plate_{k}", _plate(plt, root, d["fields/w"][k], k)))
    return out


def _dimension(root):
    """The lattice's dimension of a results file (its resolved spec; 2 where the key is absent)."""
    import tomllib

    return tomllib.loads(root.get("spec_toml", "")).get("lattice", {}).get("dimension", 2)


def _slice(plt, root, w, k):
    """A 3D silo's load on the vertical plane j = 0 (cy = L; the sites of rows of L's parity)."""
    from sam_cli import figure_kit as kit

    rows, ncols, _ = w.shape
    L = (ncols - 1) // 2
    plane = w[:, :, L].astype(float)
    plane[plane == 0] = np.nan  # off the lattice
    fig, ax = kit.panel(plt, root, f"Load on the plane j = 0, silo {k}", size=(4.5, 6))
    image = ax.imshow(plane, extent=(-L - 0.5, ncols - L - 0.5, rows - 0.5, -0.5), aspect="auto",
                      interpolation="nearest", cmap="viridis")
    fig.colorbar(image, ax=ax, label=r"$w(i, 0, n)$ ($w_g$)")
    ax.set_xlabel("$i$ (lattice units)")
    ax.set_ylabel("depth $n$ (rows)")
    ax.grid(False)
    return fig


def _plate(plt, root, w, k):
    """A 3D silo's bottom plate: w(i, j, H) of its grains."""
    from sam_cli import figure_kit as kit

    rows, ncols, _ = w.shape
    L = (ncols - 1) // 2
    bottom = w[rows - 1].astype(float)
    bottom[bottom == 0] = np.nan
    fig, ax = kit.panel(plt, root, f"Bottom plate n = {rows - 1}, silo {k}", size=(5, 4.4))
    image = ax.imshow(bottom.T, origin="lower", extent=(-L - 0.5, ncols - L - 0.5, -L - 0.5, ncols - L - 0.5),
                      interpolation="nearest", cmap="magma")
    fig.colorbar(image, ax=ax, label=r"$w(i, j, H)$ ($w_g$)")
    ax.set_xlabel("$i$")
    ax.set_ylabel("$j$")
    ax.set_aspect("equal")
    ax.grid(False)
    return fig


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
    from sam_cli import figure_kit as kit

    fig, ax = kit.panel(plt, root, f"Stress paths, silo {k}", size=(4.5, 6))
    draw_network(ax, w, q)
    ax.set_ylabel("depth $n$ (rows)")
    return fig


class Silo(Kind):
    unit_name = "silo"
    spec_model = SiloSpec
    statistic = "W_relstd"
    effects = ("arching", "walls", "random q")

    def work_type(self, spec):
        return SiloWork

    axes, compute, finish = staticmethod(axes), staticmethod(compute), staticmethod(finish)
    memory_parts, summary_rows, figures = staticmethod(memory_parts), staticmethod(summary_rows), staticmethod(figures)

    def with_size(self, spec, size):
        spec = super().with_size(spec, size)
        spec.observables.fields = min(spec.observables.fields, size)
        return spec

    def pilot_run(self, spec, size, full):
        numpy = numpy_is_faster(kernel_arguments(spec), full)
        if not numpy:  # as the full run's finish does
            from sam_cli.kernels import vecmath

            libm_array.use(vecmath.compiled())
        small = self.with_size(spec, size)
        return finish(small, compute(small, [(0, size)], numpy=numpy))

    def toggles(self, spec):
        obs, out = spec.observables, []
        for flag in ("profile", "hist_W", "hist_w_bottom", "per_silo"):
            if getattr(obs, flag):
                out.append((f"observable {flag}", lambda s, f=flag: setattr(s.observables, f, False)))
        if obs.fields:
            out.append((f"observable fields ({obs.fields} silos)", lambda s: setattr(s.observables, "fields", 0)))
        return out + super().toggles(spec)


KIND = Silo()
run_silo = KIND.run  # spec, progress=None -> Result (the benchmarks' name)
