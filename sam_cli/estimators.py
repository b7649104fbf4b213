"""Estimators on finished arrays: the weight statistics, the Janssen, tail
and power-law fits of docs/model.md section 4, jackknife errors, root
finding, a rank correlation.

Everything here is plain NumPy: every exp and log goes through
sam_cli.libm and every sum of products through NumPy's own summation
(never BLAS, whose kernels differ between processors), so the numbers are
the same on every processor (docs/reproducibility.md).
"""

import functools
import math

import numpy as np

from sam_cli import libm, libm_array
from sam_cli.libm_array import exp_array, expm1_array, log_array


def weight_statistics(W):
    """Mean, standard deviation and relative standard deviation of the
    apparent weights W, each with its standard error (delta method with the
    sample's third and fourth central moments)."""
    W = np.asarray(W, dtype=np.float64)
    n = W.size
    mean = W.mean()
    dev = W - mean
    dev2 = dev * dev
    var = dev2.sum() / (n - 1) if n > 1 else np.nan
    std = np.sqrt(var)
    mu3 = np.mean(dev2 * dev)
    mu4 = np.mean(dev2 * dev2)
    var_of_var = max(mu4 - var * var, 0.0) / n
    if n < 2:
        std_err = relstd_err = np.nan
    elif std == 0.0:
        std_err = relstd_err = 0.0
    else:
        std_err = np.sqrt(var_of_var) / (2 * std)
        # r = sqrt(v) / m:  dr/dv = 1 / (2 s m), dr/dm = -s / m^2.
        dr_dv, dr_dm = 1 / (2 * std * mean), -std / (mean * mean)
        relstd_var = dr_dv * dr_dv * var_of_var + dr_dm * dr_dm * var / n + 2 * dr_dv * dr_dm * mu3 / n
        relstd_err = np.sqrt(max(relstd_var, 0.0))
    return dict(
        W_mean=mean,
        W_mean_err=std / np.sqrt(n) if n > 1 else np.nan,
        W_std=std,
        W_std_err=std_err,
        W_relstd=std / mean if mean != 0 else np.nan,
        W_relstd_err=relstd_err,
    )


def _golden_minimum(f, lo, hi, tol=1e-10, rough=None):
    """Minimum of a unimodal f on [lo, hi] by golden-section search.

    `rough(xs)`, if given, returns (values, bounds) with |values - f(xs)| <=
    bounds, cheaper than f (NumPy's processor-dependent math where f has
    sam_cli.libm's): a comparison that the rough values decide beyond their
    bounds is not evaluated with f, so the search takes the same steps, and
    gives the same bits, as with f alone."""
    g = (np.sqrt(5) - 1) / 2

    def point(x):
        return [x, rough(np.array([x])) if rough is not None else None, None]

    def exact(p):
        if p[2] is None:
            p[2] = f(p[0])
        return p[2]

    def less(p, q):  # f(p) < f(q)
        if rough is not None:
            (vp, bp), (vq, bq) = ((v[0], b[0]) for v, b in (p[1], q[1]))
            if vp + bp < vq - bq:
                return True
            if vp - bp > vq + bq:
                return False
        return exact(p) < exact(q)

    a, b = lo, hi
    c, d = point(b - g * (b - a)), point(a + g * (b - a))
    while b - a > tol * (1 + abs(a) + abs(b)):
        if less(c, d):
            b, d = d[0], c
            c = point(b - g * (b - a))
        else:
            a, c = c[0], d
            d = point(a + g * (b - a))
    return (a + b) / 2


def _grid_then_golden(f, lo, hi, points=200, f_grid=None, rough=None):
    """Locate the global minimum on a grid (f_grid(grid) evaluates it at
    once, if given), then refine between neighbours. With `rough` (see
    `_golden_minimum`), only the grid points that the rough values cannot
    rule out are evaluated with f_grid: the same argmin."""
    grid = np.linspace(lo, hi, points)
    evaluate = f_grid if f_grid is not None else (lambda xs: np.array([f(x) for x in xs]))
    keep = np.arange(points)
    if rough is not None:
        values, bounds = rough(grid)
        if np.all(np.isfinite(values + bounds)):  # else NaN decides np.argmin: evaluate all
            keep = np.flatnonzero(values - bounds <= np.min(values + bounds))
    k = int(keep[np.argmin(evaluate(grid[keep]))])
    x = _golden_minimum(f, grid[max(k - 1, 0)], grid[min(k + 1, points - 1)], rough=rough)
    return x, k in (0, points - 1)


def _least_squares_bound(y, f, ff, scale, sum_squares):
    """A bound on how far sum((y - w f)^2), w = (f y) / (f f), computed in
    floating point, can move when each f changes by a relative 1e-13 (rows
    of f, one per point): some 40 times what NumPy's exp and expm1 (glibc's
    or SVML's, within 4 units in the last place) and libm's (tests/test_libm.py)
    may differ, with room for the roundings of the sums."""
    eta = 1e-13
    dw = ((np.abs(f * y)).sum(axis=1) + 2 * np.abs(scale) * ff) / ff  # |w| moves by at most eta dw
    t = ((np.abs(y) + (np.abs(scale) + dw)[:, None] * np.abs(f)) ** 2).sum(axis=1)
    return 2 * eta * np.sqrt(sum_squares * t) + eta * eta * t + 64 * 2.0**-52 * sum_squares


@functools.lru_cache(maxsize=4)
def _janssen_shapes(log_lams, size, rough=False):
    """1 - exp(-(n+1)/lambda) for n = 0..size-1 at each log(lambda), by libm
    (rough: by NumPy's own exp and expm1), and their squared norms: the same
    for every jackknife fit of a profile, so a grid's are computed once."""
    n1 = np.arange(1, size + 1, dtype=np.float64)
    if rough:
        with np.errstate(all="ignore"):
            f = -np.expm1(-n1 / np.exp(np.array(log_lams))[:, None])
    else:
        f = -expm1_array(-n1 / exp_array(np.array(log_lams))[:, None])
    return f, (f * f).sum(axis=1)


def fit_janssen(profile, screen=None):
    """Least-squares fit of W(n) = W_sat (1 - exp(-(n+1)/lambda)), n = 0..H.

    Returns (W_sat, lambda, status). For fixed lambda the best W_sat is
    linear; lambda is searched over log(lambda) in [log 0.05, log 1e4 (H+1)].
    A profile that does not saturate inside the silo (periodic walls, or a
    screening length far beyond H) gives NaN and says why. On libm's NumPy
    path (a run that never loaded numba) the search compares NumPy's exp and
    expm1 first and takes libm's (the same bits everywhere) only where the
    comparison is too close to call (see `_golden_minimum`): the libm
    result at a sixth of the cost. `screen` True or False forces either way
    (the same result); compiled libm is faster without.
    """
    y = np.asarray(profile, dtype=np.float64)
    n1 = np.arange(1, y.size + 1, dtype=np.float64)

    def best(log_lam):
        f = -expm1_array(-n1 / exp_array(log_lam))
        w_sat = (f * y).sum() / (f * f).sum()
        r = y - w_sat * f
        return w_sat, (r * r).sum()  # as np.sum(r**2), without its Python overhead

    def shapes(log_lams, rough=False):  # a grid's cached, a golden-section point's not
        compute = _janssen_shapes if len(log_lams) > 1 else _janssen_shapes.__wrapped__
        return compute(tuple(log_lams), y.size, rough)

    def on_grid(log_lams):  # best() of grid points at once; only the grid's argmin is used
        f, ff = shapes(log_lams)
        w_sat = (f * y).sum(axis=1) / ff
        r = y - w_sat[:, None] * f
        return np.sum(r * r, axis=1)

    def rough(log_lams):
        f, ff = shapes(log_lams, rough=True)
        with np.errstate(all="ignore"):
            w_sat = (f * y).sum(axis=1) / ff
            r = y - w_sat[:, None] * f
            sum_squares = np.sum(r * r, axis=1)
            return sum_squares, _least_squares_bound(y, f, ff, w_sat, sum_squares)

    if screen is None:
        screen = not libm_array.current()["loops"]
    log_lam, at_edge = _grid_then_golden(lambda x: best(x)[1], libm.log(0.05), libm.log(1e4 * y.size),
                                         f_grid=on_grid, rough=rough if screen else None)
    if at_edge:
        return np.nan, np.nan, "no saturation inside the silo"
    return best(log_lam)[0], float(exp_array(log_lam)), "ok"


def truncated_power_law_mle(x, lo, hi):
    """Exponent g of p(x) ~ x^-g on [lo, hi) by maximum likelihood from the
    samples x (those inside are used), and its error from the likelihood's
    curvature; NaN with fewer than 30 samples inside.

    With u = log(x / lo) on [0, T), T = log(hi / lo), u is a truncated
    exponential of rate r = g - 1: the likelihood is maximal where its mean
    1/r - T/(e^(rT) - 1) equals the samples' mean of u (a decreasing function
    of r, solved by bisection), and the curvature is n Var(u) =
    n (1/r^2 - T^2 e^(rT) / (e^(rT) - 1)^2)."""
    x = np.asarray(x, dtype=np.float64)
    x = x[(x >= lo) & (x < hi)]
    n = x.size
    if n < 30:
        return np.nan, np.nan
    mean_u = float(np.mean(log_array(x / lo)))
    T = libm.log(hi / lo)

    def mean_of(r):  # mean of u at rate r (T/2 at r = 0)
        rt = r * T
        if abs(rt) < 1e-6:
            return T / 2 - r * T * T / 12
        if rt > 700:
            return 1 / r
        return 1 / r - T / _expm1(rt)

    lo_r, hi_r = -1000.0 / T, 1000.0 / T  # mean_of falls from T to 0 across this bracket
    for _ in range(200):
        mid = 0.5 * (lo_r + hi_r)
        if mean_of(mid) > mean_u:
            lo_r = mid
        else:
            hi_r = mid
        if hi_r - lo_r < 1e-12 * (1 + abs(mid)):
            break
    r = 0.5 * (lo_r + hi_r)
    rt = r * T
    if abs(rt) < 1e-6:
        var = T * T / 12
    elif abs(rt) > 700:
        var = 1 / (r * r)
    else:
        em1 = _expm1(rt)
        var = 1 / (r * r) - T * T * exp_array(rt) / (em1 * em1)
    return 1.0 + r, (1 / math.sqrt(n * var) if var > 0 else np.nan)


def fit_discrete_power_law(k, k_min, k_max):
    """Exponent x of P(k) ~ k^-x on the integers k_min .. k_max (an explicit
    cutoff: the law is normalised on that window only), by maximum likelihood
    from the samples k inside it, and its error from the likelihood's
    curvature. Returns (x, err, n used); NaN with fewer than 30 samples or a
    window of fewer than 3 integers."""
    k = np.asarray(k)
    k = k[(k >= k_min) & (k <= k_max)].astype(np.float64)
    support = np.arange(int(k_min), int(k_max) + 1, dtype=np.float64)
    if k.size < 30 or support.size < 3:
        return np.nan, np.nan, int(k.size)
    mean_log = np.mean(log_array(k))
    log_support = log_array(support)

    def negloglike(x):  # per sample
        a = -x * log_support
        top = a.max()
        return x * mean_log + top + log_array(np.sum(exp_array(a - top)))

    x = _golden_minimum(negloglike, -5.0, 10.0)
    h = 1e-4
    curvature = k.size * (negloglike(x + h) - 2 * negloglike(x) + negloglike(x - h)) / (h * h)
    return x, (1 / np.sqrt(curvature) if curvature > 0 else np.nan), int(k.size)


def fit_discrete_power_law_cutoff(k, k_min, k_max, iterations=100):
    """x and tau_star of P(k) ~ k^-x exp(-k / tau_star) on the integers
    k_min .. k_max, by maximum likelihood from the samples inside. The law
    is an exponential family in (x, 1 / tau_star) with the statistics (ln k,
    k), so the negative log-likelihood is convex and Newton's method (with
    halving steps) finds its minimum; 1 / tau_star >= 0 (at 0: no cutoff
    within the window). Errors from the inverse Fisher information.
    Returns (x, x_err, tau_star, tau_star_err, n used, status); NaN with
    fewer than 30 samples or a window of fewer than 3 integers."""
    k = np.asarray(k)
    k = k[(k >= k_min) & (k <= k_max)].astype(np.float64)
    support = np.arange(int(k_min), int(k_max) + 1, dtype=np.float64)
    if k.size < 30 or support.size < 3:
        return np.nan, np.nan, np.nan, np.nan, int(k.size), f"{k.size} samples in {k_min} .. {k_max}, fewer than 30"
    n, mean_log, mean_k = k.size, np.mean(log_array(k)), np.mean(k)
    log_support = log_array(support)

    def moments(x, beta):
        """Per-sample NLL, gradient and Hessian of (x, beta)."""
        a = -x * log_support - beta * support
        top = a.max()
        weight = exp_array(a - top)
        z = np.sum(weight)
        p = weight / z
        e1, e2 = np.sum(p * log_support), np.sum(p * support)
        d1, d2 = log_support - e1, support - e2
        nll = x * mean_log + beta * mean_k + top + log_array(z)
        return nll, (mean_log - e1, mean_k - e2), ((np.sum(p * d1 * d1), np.sum(p * d1 * d2)),
                                                    (np.sum(p * d1 * d2), np.sum(p * d2 * d2)))

    x, beta = 1.5, 0.0
    nll, grad, hess = moments(x, beta)
    for _ in range(iterations):
        det = hess[0][0] * hess[1][1] - hess[0][1] * hess[1][0]
        if not det > 0:
            break
        dx = -(hess[1][1] * grad[0] - hess[0][1] * grad[1]) / det
        db = -(hess[0][0] * grad[1] - hess[1][0] * grad[0]) / det
        if beta == 0.0 and db < 0.0:  # held at the bound: Newton in x alone
            dx, db = -grad[0] / hess[0][0], 0.0
        step = 1.0
        while step > 1e-12:
            new = (x + step * dx, max(beta + step * db, 0.0))
            trial = moments(*new)
            if trial[0] <= nll:
                break
            step *= 0.5
        else:
            break
        moved = abs(new[0] - x) + abs(new[1] - beta) * support[-1]
        (x, beta), (nll, grad, hess) = new, trial
        if moved < 1e-12:
            break
    if beta == 0.0:  # on the boundary: the exponent alone, its error from its own curvature
        return (float(x), float(1 / np.sqrt(n * hess[0][0])) if hess[0][0] > 0 else np.nan, np.inf, np.nan, n,
                "no cutoff within the window (1 / tau_star at its bound 0)")
    det = hess[0][0] * hess[1][1] - hess[0][1] * hess[1][0]
    if not det > 0:
        return np.nan, np.nan, np.nan, np.nan, n, "the likelihood is flat: no estimate"
    var_x, var_b = hess[1][1] / det / n, hess[0][0] / det / n
    return float(x), float(np.sqrt(var_x)), float(1 / beta), float(np.sqrt(var_b) / (beta * beta)), n, "ok"


def rank_correlation(x, y):
    """Spearman's rank correlation of x and y (average ranks for ties); NaN
    with fewer than 3 pairs or a constant variable."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if x.size < 3:
        return np.nan
    rx, ry = _ranks(x), _ranks(y)
    rx, ry = rx - rx.mean(), ry - ry.mean()
    norm = np.sqrt((rx * rx).sum() * (ry * ry).sum())
    return float((rx * ry).sum() / norm) if norm > 0 else np.nan


def _ranks(x):
    order = np.argsort(x, kind="stable")
    ranks = np.empty(x.size)
    ranks[order] = np.arange(x.size)
    _, inverse, counts = np.unique(x, return_inverse=True, return_counts=True)
    return (np.bincount(inverse, ranks) / counts)[inverse]


def jackknife(estimates, full):
    """Jackknife standard error from leave-one-group-out estimates."""
    estimates = np.asarray(estimates, dtype=np.float64)
    g = estimates.size
    if g < 2 or not np.all(np.isfinite(estimates)) or not np.isfinite(full):
        return np.nan
    dev = estimates - estimates.mean()
    return float(np.sqrt((g - 1) / g * np.sum(dev * dev)))


def unit_groups(units, groups=16):
    """Jackknife group (0 .. G-1) of each entry by its unit (a silo, a run):
    G = min(groups, units) groups of consecutive units."""
    present = np.unique(units)
    if present.size == 0:
        return np.zeros(0, dtype=np.int64)
    groups = min(groups, present.size)
    return (np.arange(present.size) * groups // present.size)[np.searchsorted(present, units)]


def jackknife_groups(estimate, group, full):
    """Jackknife error of estimate(entries kept), leaving out one group at a
    time (elementwise for an array-valued estimate); NaN with fewer than 2 groups."""
    full = np.asarray(full, dtype=np.float64)
    groups = int(group.max()) + 1 if group.size else 0
    if groups < 2:
        return np.full(full.shape, np.nan)[()]
    leave_out = np.array([estimate(group != g) for g in range(groups)], dtype=np.float64).reshape(groups, -1)
    errors = [jackknife(leave_out[:, k], full.reshape(-1)[k]) for k in range(leave_out.shape[1])]
    return np.array(errors).reshape(full.shape)[()]


LN10 = libm.log(10.0)
LN2 = libm.log(2.0)
INF = np.inf


def log10(x):
    """log10 of a float or array, on sam_cli.libm's bits."""
    return log_array(x) / LN10


def hypot(a, b):
    """sqrt(a^2 + b^2) in IEEE arithmetic (the C library's hypot differs between libraries)."""
    return np.sqrt(a * a + b * b)


def log_add_array(a, b):
    """log(e^a + e^b) elementwise, as NumPy's logaddexp computes it, on sam_cli.libm's bits."""
    a, b = np.broadcast_arrays(np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64))
    hi, lo = np.maximum(a, b), np.minimum(a, b)
    with np.errstate(invalid="ignore"):
        d = lo - hi
    out = hi + libm_array.log1p_array(exp_array(np.where(np.isnan(d), -INF, d)))
    return np.where(a == b, a + LN2, np.where(np.isnan(d), a + b, out))


def _expm1(x):
    return float(expm1_array(x))


def _bin_log_mass(s, start, width):
    """Log probability of each bin [start, start + width) for a density
    proportional to e^(s u) on the bins' union (u relative to the first edge):
    log of (e^(s w) - 1) / s e^(s a), normalised, in log space so that steep
    laws neither underflow nor cancel. A power law v^-gamma is s = 1 - gamma
    in u = log v; an exponential e^(-v / theta) is s = -1/theta in u = v."""
    if abs(s) > 1e-12:
        log_mass = s * start + log_array(expm1_array(s * width) / s)
    else:
        log_mass = log_array(width)
    top = log_mass.max()
    return log_mass - (top + log_array(exp_array(log_mass - top).sum()))


def fit_power_tail(counts, edges, v_min, v_max=np.inf):
    """Exponent gamma of a density p(v) ~ v^-gamma on the bins whose lower
    edge is >= v_min (and upper edge <= v_max), by maximum likelihood on the binned counts (truncated
    power law on the fitted range); error from the likelihood's curvature.
    Returns (gamma, gamma_err, fit_lo, fit_hi, status); NaNs and the reason
    in `status` when fewer than 3 bins or 20 counts are in range, or when
    the best exponent lies outside [-5, 20] (the tail is no power law)."""
    counts = np.asarray(counts, dtype=np.float64)
    counts = np.where(edges[1:] <= v_max * (1 + 1e-12), counts, 0.0)
    first = int(np.searchsorted(edges[:-1], v_min * (1 - 1e-12)))
    nonzero = np.nonzero(counts[first:])[0]
    if nonzero.size < 3 or counts[first:].sum() < 20:
        return np.nan, np.nan, np.nan, np.nan, f"fewer than 3 bins or 20 counts above {v_min:g}"
    last = first + nonzero[-1] + 1
    k, e = counts[first:last], edges[first : last + 1]
    x = log_array(e / e[0])
    width = np.diff(x)

    def negloglike(gamma):
        # (Array methods rather than np.sum: the same reductions, less overhead.)
        return -(k * _bin_log_mass(1.0 - gamma, x[:-1], width)).sum()

    with np.errstate(over="ignore", invalid="ignore"):
        gamma, at_edge = _grid_then_golden(negloglike, -5.0, 20.0, points=251,
                                           f_grid=lambda gammas: _grid_negloglike(k, x[:-1], width, 1.0 - gammas))
    if at_edge:
        return np.nan, np.nan, float(e[0]), float(e[-1]), "best exponent outside [-5, 20]: no power-law tail"
    h = 1e-4
    curvature = (negloglike(gamma + h) - 2 * negloglike(gamma) + negloglike(gamma - h)) / (h * h)
    err = 1 / np.sqrt(curvature) if curvature > 0 else np.nan
    return float(gamma), float(err), float(e[0]), float(e[-1]), "ok"


def _grid_negloglike(k, start, width, ss):
    """-log-likelihood of the binned counts k under _bin_log_mass at every s of
    the grid ss at once (only the grid's argmin is used)."""
    s = ss[:, None]
    flat = np.abs(s) <= 1e-12
    safe = np.where(flat, 1.0, s)
    log_mass = np.where(flat, log_array(width), safe * start + log_array(expm1_array(safe * width) / safe))
    top = log_mass.max(axis=1, keepdims=True)
    log_norm = top + log_array(np.sum(exp_array(log_mass - top), axis=1, keepdims=True))
    return -np.sum(k * (log_mass - log_norm), axis=1)


def _fit_bins(k, start, width, lo, hi):
    """Maximum-likelihood s of _bin_log_mass on binned counts k, searched on
    [lo, hi]; returns (s, its error from the curvature, log P of each bin)."""
    def negloglike(s):
        return -(k * _bin_log_mass(s, start, width)).sum()

    with np.errstate(over="ignore", invalid="ignore"):
        s, _ = _grid_then_golden(negloglike, lo, hi, points=301,
                                 f_grid=lambda ss: _grid_negloglike(k, start, width, ss))
    h = 1e-4 * max(1.0, abs(s))
    curvature = (negloglike(s + h) - 2 * negloglike(s) + negloglike(s - h)) / (h * h)
    return s, (1 / np.sqrt(curvature) if curvature > 0 else np.nan), _bin_log_mass(s, start, width)


PLAUSIBLE = 0.1  # a power law is plausible where its bootstrap goodness-of-fit p-value is at least this (CSN 4.1)
GAMMA_CAP = 6.0  # a fitted tail steeper than v^-6 is no power-law tail (it falls 5 decades a decade: no upper bound
# on gamma can be told from a thin, exponential-like end on the one or two decades a histogram holds)


EXPECTED_MIN = 5.0  # the deviance's bins are merged from the top until each expects this many counts


def _deviance_per_dof(k, log_p):
    """The binned deviance (G statistic) of counts k against bin probabilities
    exp(log_p), per degree of freedom (bins less 2: the exponent and v_min),
    the bins merged from the top until each expects EXPECTED_MIN counts (so
    that each adds about 1 where the law fits, however many sparse bins the
    window ends with). NaN with fewer than 3 bins after merging."""
    n = k.sum()
    expected = n * exp_array(log_p)
    merged_k, merged_e, run_k, run_e = [], [], 0.0, 0.0
    for count, mean in zip(k[::-1], expected[::-1]):
        run_k, run_e = run_k + count, run_e + mean
        if run_e >= EXPECTED_MIN:
            merged_k.append(run_k)
            merged_e.append(run_e)
            run_k = run_e = 0.0
    if run_e > 0 and merged_e:  # what is left at the bottom joins the lowest merged bin
        merged_k[-1] += run_k
        merged_e[-1] += run_e
    if len(merged_k) < 3:
        return np.nan
    km, em = np.array(merged_k), np.array(merged_e)
    seen = km > 0
    deviance = 2 * ((km[seen] * log_array(km[seen] / em[seen])).sum() - (km - em).sum())
    return float(deviance / (km.size - 2))


def _binned_ks(k, log_p):
    """Kolmogorov-Smirnov distance between binned counts and a law's bin
    probabilities, at the bin edges (all a histogram knows)."""
    return float(np.max(np.abs(np.cumsum(k) / k.sum() - np.cumsum(exp_array(log_p)))))


def _power_window(counts, edges, first, last):
    """(KS distance, first, s, s_err, log P of each bin) of the power-law fit
    to the bins [first, last)."""
    k, e = counts[first:last], edges[first : last + 1]
    x = log_array(e / e[0])
    s, s_err, log_p = _fit_bins(k, x[:-1], np.diff(x), -19.0, 4.0)
    return _binned_ks(k, log_p), first, s, s_err, log_p


def erfc_array(x):
    """The complementary error function, elementwise, on sam_cli.libm's exp
    (the C library's erfc calls its own exp, whose bits differ between
    processors): below |x| = 2 from erf's series of positive terms
    2x/sqrt(pi) e^(-x^2) sum (2x^2)^n / (1 3 5 ... (2n+1)) (80 terms),
    above from Laplace's continued fraction e^(-x^2) / sqrt(pi) /
    (x + (1/2)/(x + 1/(x + (3/2)/(x + ...)))) evaluated from depth 60;
    erfc(-x) = 2 - erfc(x). Relative error below 2e-13 (tests/test_estimators.py)."""
    x = np.asarray(x, dtype=np.float64)
    a = np.abs(x)
    out = np.empty(a.shape)
    small = a < 2.0
    s = a[small]
    t, term, total = 2.0 * s * s, np.ones(s.shape), np.ones(s.shape)
    for n in range(1, 80):
        term = term * t / (2 * n + 1)
        total = total + term
    out[small] = 1.0 - 2.0 * s / math.sqrt(math.pi) * exp_array(-s * s) * total
    big = a[~small]
    f = big.copy()
    for k in range(60, 0, -1):
        f = big + (k / 2) / f
    out[~small] = exp_array(-big * big) / math.sqrt(math.pi) / f
    return np.where(x < 0, 2.0 - out, out)[()]


def _lognormal_log_mass(z, mu, sigma):
    """Log probability of each bin [z_j, z_j+1) of ln v for a lognormal law
    (ln v Gaussian, mean mu, width sigma) truncated to the bins' union; the
    upper tail by erfc, so that bins far out keep their digits."""
    t = (np.asarray(z) - mu) / (sigma * math.sqrt(2.0))
    upper = erfc_array(t) / 2  # P(ln v > z)
    lower = erfc_array(-t) / 2  # P(ln v < z)
    mass = np.where(t[:-1] > 0, upper[:-1] - upper[1:], lower[1:] - lower[:-1])
    with np.errstate(divide="ignore"):
        log_mass = log_array(np.maximum(mass, 1e-300))
    top = log_mass.max()
    return log_mass - (top + log_array(exp_array(log_mass - top).sum()))


def _fit_lognormal(k, e):
    """Maximum-likelihood (mu, sigma) of a lognormal on binned counts k in
    the bins of edges e: golden sections in ln sigma around those in mu."""
    z = log_array(e)
    span = float(z[-1] - z[0])

    def best_mu(log_sigma):
        sigma = float(libm.exp(log_sigma))

        def negloglike(mu):
            return -(k * _lognormal_log_mass(z, mu, sigma)).sum()

        mu = _golden_minimum(negloglike, float(z[0]) - 10 * span, float(z[-1]) + span, tol=1e-7)
        return mu, negloglike(mu)

    log_sigma = _golden_minimum(lambda v: best_mu(v)[1], libm.log(0.02 * span), libm.log(20.0 * span), tol=1e-6)
    mu = best_mu(log_sigma)[0]
    sigma = float(libm.exp(log_sigma))
    return mu, sigma, _lognormal_log_mass(z, mu, sigma)


def _vuong(k, log_p, log_q):
    """(log-likelihood ratio of p over q on binned counts, Vuong's normalised R)."""
    n = k.sum()
    d = log_p - log_q
    lr = float((k * d).sum())
    spread = d - lr / n
    sigma = np.sqrt((k * spread * spread).sum() / n)
    return lr, float(lr / (sigma * np.sqrt(n))) if sigma > 0 else np.nan


def histogram_mean(counts, edges):
    """The mean of a histogram's values, each bin at its midpoint."""
    counts, edges = np.asarray(counts, dtype=np.float64), np.asarray(edges, dtype=np.float64)
    return float((counts * (edges[:-1] + edges[1:]) / 2).sum() / counts.sum()) if counts.sum() > 0 else np.nan


def compare_tails(counts, edges, v_from=1.0, min_decades=1.0, min_counts=100, n_boot=0, seed=0, n_windows=0):
    """A binned tail tested the Clauset, Shalizi and Newman way (SIAM Rev. 51,
    661 (2009), CSN below): for every lower bin edge v_min above both v_from
    and the histogram's mean (a tail starts above the mean), fit a power law
    v^-gamma to the bins from v_min to the last non-empty one by maximum
    likelihood and keep the v_min whose fit is closest to the data in
    Kolmogorov-Smirnov distance; on that window, compare with an exponential
    e^(-v/theta) and with a lognormal by Vuong's normalised log-likelihood
    ratios `lr_normalised`, `lr_lognormal_normalised` (> 0 favours the power
    law; |R| > 2 is significant at about 5 %, > 4 at 6e-5). `deviance_per_dof`
    (the G statistic of the power law over its bins, per bin less 2) is near 1
    only where it fits exactly. With `n_boot` > 0, `gof_p` is the power law's
    goodness of fit by CSN's semi-parametric bootstrap (`power_tail_gof`,
    v_min chosen again in every synthetic histogram, `gof_v_min` the v_min
    each chose, its windows ending where the data's do) and `plausible` says
    whether gof_p >= PLAUSIBLE. A window must span `min_decades` (v_max /
    v_min >= 10^min_decades: on a shorter one any smooth tail passes for a
    power law) and hold >= 3 non-empty bins and `min_counts` counts. Where
    the data end sooner, both laws are still fitted and compared on the
    whole tail from v_from, and `status` says "short: ..."; NaN fields and
    the reason where not even that qualifies. A fitted exponent above
    GAMMA_CAP is no tail: `status` says "no tail: ...".

    The exponent's systematic error `gamma_syst` adds in quadrature the
    estimator's choice (`gamma_estimator_syst`: the distance to Hill's
    continuous estimator `gamma_hill` on the same window, each count at its
    bin's geometric centre) and, with `n_windows` > 0, the window's
    (`gamma_window_syst`: half the spread of the data's gamma over the
    admissible windows, those the selection picks on `n_windows`
    nonparametric resamples of the data, listed by their v_min in
    `v_min_admissible`); NaN without resamples. Returns a dict."""
    counts = np.asarray(counts, dtype=np.float64)
    edges = np.asarray(edges, dtype=np.float64)
    nonzero = np.nonzero(counts)[0]
    out = dict(gamma=np.nan, gamma_err=np.nan, v_min=np.nan, v_max=np.nan, decades=np.nan, n_tail=0, ks=np.nan,
               deviance_per_dof=np.nan, theta=np.nan, lr=np.nan, lr_normalised=np.nan, lognormal_mu=np.nan,
               lognormal_sigma=np.nan, lr_lognormal=np.nan, lr_lognormal_normalised=np.nan, gof_p=np.nan,
               plausible=False, n_boot=int(n_boot), gamma_hill=np.nan, gamma_estimator_syst=np.nan,
               gamma_window_syst=np.nan, gamma_syst=np.nan, v_min_admissible=[], gof_v_min=[], status="")
    if nonzero.size == 0:
        return out | dict(status="no counts")
    found = _select_tail(counts, edges, v_from, min_decades, min_counts)
    if isinstance(found, str):
        return out | dict(status=found)
    (ks, first, s, s_err, log_p_power), last, status, found_start = found
    k, e = counts[first:last], edges[first : last + 1]
    span = e[-1] - e[0]
    r, _, log_p_exp = _fit_bins(k, e[:-1] - e[0], np.diff(e), -2000.0 / span, 50.0 / span)
    mu, sigma_ln, log_p_ln = _fit_lognormal(k, e)
    n = k.sum()
    lr, lr_normalised = _vuong(k, log_p_power, log_p_exp)
    lr_ln, lr_ln_normalised = _vuong(k, log_p_power, log_p_ln)
    found = out | dict(gamma=1.0 - s, gamma_err=s_err, v_min=float(e[0]), v_max=float(e[-1]),
                       decades=float(log10(e[-1] / e[0])), n_tail=int(n), ks=float(ks),
                       deviance_per_dof=_deviance_per_dof(k, log_p_power),
                       theta=float(-1 / r) if r != 0 else np.inf, lr=lr, lr_normalised=lr_normalised,
                       lognormal_mu=float(mu), lognormal_sigma=float(sigma_ln), lr_lognormal=lr_ln,
                       lr_lognormal_normalised=lr_ln_normalised, status=status)
    # the estimator's own choice: Hill's continuous estimator on the same window, each count at its bin's
    # geometric centre (no truncation at v_max), against the binned, truncated maximum likelihood
    centre = np.sqrt(e[:-1] * e[1:])
    hill = 1.0 + n / float((k * log_array(centre / e[0])).sum())
    found.update(gamma_hill=hill, gamma_estimator_syst=abs(hill - found["gamma"]))
    if found["gamma"] > GAMMA_CAP:
        steep = f"no tail: γ = {found['gamma']:.3g} above the cap {GAMMA_CAP:g}"
        found["status"] = steep if status == "ok" else f"{status}; {steep}"
    select = functools.partial(_select_tail, edges=edges, v_from=v_from, min_decades=min_decades,
                               min_counts=min_counts, last=last)
    if n_windows > 0:
        # the windows the selection picks on nonparametric resamples of the data (the data's own bins'
        # probabilities from the first candidate bin on): the admissible ones; gamma on each, from the data
        picked = [first]
        for _, again in zip(range(n_windows), _draws(counts, found_start, last, counts[found_start:last], seed + 1)):
            chosen = select(again)
            if not isinstance(chosen, str):
                picked.append(chosen[0][1])
        gammas = {f: 1.0 - _power_window(counts, edges, f, last)[2] for f in sorted(set(picked))}
        spread = (max(gammas.values()) - min(gammas.values())) / 2
        found.update(gamma_window_syst=spread, v_min_admissible=[float(edges[f]) for f in gammas],
                     gamma_syst=float(math.hypot(spread, found["gamma_estimator_syst"])))
    if n_boot > 0:
        chosen = []
        gof = power_tail_gof(counts, edges, first, last, s, n_boot, seed, select, low=found_start, windows=chosen)
        found.update(gof_p=gof, plausible=bool(gof >= PLAUSIBLE), gof_v_min=[float(edges[f]) for f in chosen])
    return found


def _select_tail(counts, edges, v_from=1.0, min_decades=1.0, min_counts=100, last=None):
    """CSN's choice of v_min on a histogram: (the best window's
    _power_window, its end, status, the first bin considered), or why there
    is none. The windows end after the last non-empty bin, or at bin `last`
    where given (a synthetic histogram's: the end of the data it mimics)."""
    nonzero = np.nonzero(counts)[0]
    if nonzero.size == 0:
        return "no counts"
    last = nonzero[-1] + 1 if last is None else last
    mean = histogram_mean(counts, edges)
    lowest = max(v_from, mean)
    start = int(np.searchsorted(edges[:-1], lowest * (1 - 1e-12)))
    start += int(start < edges.size - 1 and edges[start] <= mean)  # strictly above the mean

    def power_fit(first):
        k = counts[first:last]
        if np.count_nonzero(k) < 3 or k.sum() < min_counts:
            return None
        return _power_window(counts, edges, first, last)

    span_factor = libm.exp(min_decades * LN10)
    spans = [f for f in range(start, last) if edges[last] >= edges[f] * span_factor * (1 - 1e-12)]
    fits = [fit for fit in map(power_fit, spans) if fit is not None]
    status = "ok"
    if not fits:
        fits = [fit for fit in [power_fit(start)] if fit is not None] if start < last else []
        if not fits:
            return f"fewer than 3 non-empty bins or {min_counts} counts above {lowest:g} (v_from and the mean)"
        status = (f"short: the tail above {lowest:g} spans {log10(edges[last] / edges[start]):.2g} decades "
                  f"(the data end at {edges[last]:.3g})")
    return min(fits, key=lambda fit: fit[0]), last, status, start


def _draws(counts, low, last, probability, seed):
    """Synthetic histograms like `counts`: below bin `low` its own counts; from `low` to
    `last` as many values as it holds there, each drawn into a bin with `probability`
    (of the bins low .. last-1) by inverse CDF of a uniform of NumPy's PCG64 stream of
    `seed` (integer arithmetic: the same bits everywhere). A generator."""
    n_all = int(counts[low:last].sum())
    cumulative = np.cumsum(probability)
    cumulative /= cumulative[-1]
    rng = np.random.Generator(np.random.PCG64(seed))
    while True:
        drawn = np.searchsorted(cumulative, rng.random(n_all), side="right")
        synthetic = np.where(np.arange(counts.size) < low, counts, 0.0)
        synthetic[low:last] = np.bincount(np.minimum(drawn, last - low - 1), minlength=last - low)
        yield synthetic


def power_tail_gof(counts, edges, first, last, s, n_boot=100, seed=0, select=None, low=None, windows=None):
    """The bootstrap p-value of a binned power-law tail's goodness of fit
    (CSN section 4.1): the fraction of synthetic histograms whose refitted
    power law is at least as far from them as the fit on bins [first, last)
    (exponent gamma = 1 - s) is from the data.

    The binning is respected: a synthetic histogram has the data's edges,
    its values drawn as bins (the power law's bin probabilities, the data's
    counts), and is fitted and measured on bins as the data are. Without
    `select`, v_min is fixed, only the tail's counts are drawn, and the
    distance is the binned KS distance (the silo summary's test). With
    `select` (a function of a histogram returning _select_tail's answer; its
    windows end where the data's do, at `last`, since the fitted law has no
    mass beyond), CSN's semi-parametric version: the data's counts from bin
    `low` (the first a v_min may be chosen from) to the end are kept in
    number; each is drawn from the fitted power law with the tail's share of
    them, otherwise from the data's own bins between `low` and v_min; the
    bins below `low` keep the data's counts; v_min is chosen again in each
    (the first bin chosen is appended to the list `windows`, if given); and
    the distance is the binned deviance per degree of freedom of the chosen
    window's fit. The KS distance that chooses the window would be a biased
    distance here: the data's is the smallest of its windows', and windows
    of fewer counts have larger ones, so its p-values came out too large
    (200 histograms drawn from a fitted law: mean p 0.61, Kolmogorov distance
    to uniform 0.154; with the deviance, its bins merged until each expects
    EXPECTED_MIN counts, 0.50-0.56 and 0.03-0.10, tests/test_estimators.py).
    A synthetic histogram whose refit fails (too few counts, no window) is
    left out of the fraction, not counted as far; NaN where more than half
    fail (too few counts for the test).
    Draws by `_draws`. Loads the compiled statistics (sam_cli.kernels.vecmath:
    the same bits, 50 times faster)."""
    from sam_cli.kernels import vecmath

    libm_array.use(vecmath.compiled())
    counts = np.asarray(counts, dtype=np.float64)
    k = counts[first:last]
    x = log_array(edges[first : last + 1] / edges[first])
    log_p = _bin_log_mass(s, x[:-1], np.diff(x))
    observed = _binned_ks(k, log_p) if select is None else _deviance_per_dof(k, log_p)
    if not np.isfinite(observed):  # too few bins after merging for a deviance: no test
        return np.nan
    low = first if low is None else low
    tail_share = k.sum() / int(counts[low:last].sum())
    probability = np.concatenate([counts[low:first] / int(counts[low:last].sum()), tail_share * exp_array(log_p)])
    above = fitted = 0
    for _, synthetic in zip(range(n_boot), _draws(counts, low, last, probability, seed)):
        if select is None:  # the fixed window's fit, as fit_power_tail makes it
            gamma, _, lo, hi, state = fit_power_tail(synthetic, edges, edges[first], edges[last])
            end = int(np.searchsorted(edges, hi * (1 - 1e-12))) if state == "ok" else first
            if state != "ok":
                continue
            distance = _binned_ks(synthetic[first:end], _bin_log_mass(1.0 - gamma, log_array(edges[first:end] / edges[first]),
                                                                      np.diff(log_array(edges[first:end + 1] / edges[first]))))
        else:
            found = select(synthetic)
            if isinstance(found, str):
                continue
            distance = _deviance_per_dof(synthetic[found[0][1]:found[1]], found[0][4])
            if not np.isfinite(distance):  # a refit whose window has too few bins for a deviance: left out
                continue
            if windows is not None:
                windows.append(found[0][1])
        fitted += 1
        above += distance >= observed
    return above / fitted if 2 * fitted >= n_boot else np.nan


def find_crossing(x, y, y_err, target, curve, level):
    """Where the curve y(x) first crosses `target`, by linear interpolation
    between the two grid points around the crossing; the error propagates
    theirs (y_err) through the interpolation. Returns (x_c, x_c_err, k,
    reason) with the crossing in [x[k], x[k+1]]; NaNs, -1 and the reason
    when the curve does not cross inside the range (it never extrapolates)."""
    x, y, y_err = (np.asarray(v, dtype=float) for v in (x, y, y_err))
    ok = np.isfinite(y)
    above = y - target > 0
    change = np.nonzero(ok[:-1] & ok[1:] & (above[:-1] != above[1:]))[0]
    if change.size == 0:
        if not ok.any():
            return np.nan, np.nan, -1, f"{curve}: no finite points"
        side = "above" if above[ok].all() else "below"
        return np.nan, np.nan, -1, f"{curve} stays {side} {level} on [{x[0]:g}, {x[-1]:g}]"
    k = int(change[0])
    slope = (y[k + 1] - y[k]) / (x[k + 1] - x[k])
    u = (target - y[k]) / (y[k + 1] - y[k])
    x_c = x[k] + u * (x[k + 1] - x[k])
    err = hypot((1 - u) * y_err[k], u * y_err[k + 1]) / abs(slope)
    return float(x_c), float(err), k, ""


def fit_log_log(x, y, y_err, negate=False):
    """Exponent of y ~ x^e by weighted least squares of log y on log x
    (sigma of log y = y_err / y); returns (e, err), or -e with `negate`.
    NaNs with fewer than 2 usable points."""
    x, y, y_err = (np.asarray(v, dtype=float) for v in (x, y, y_err))
    ok = (x > 0) & (y > 0) & np.isfinite(y) & np.isfinite(y_err) & (y_err > 0)
    if ok.sum() < 2:
        return np.nan, np.nan
    lx, ly, w = log_array(x[ok]), log_array(y[ok]), np.square(y[ok] / y_err[ok])  # weights 1 / sigma(log y)^2
    # the normal equations of ly = c + e lx, solved in closed form (no LAPACK: its bits depend on the processor)
    sw, sx, sy = w.sum(), (w * lx).sum(), (w * ly).sum()
    sxx, sxy = (w * lx * lx).sum(), (w * lx * ly).sum()
    det = sw * sxx - sx * sx
    slope = (sw * sxy - sx * sy) / det
    err = float(np.sqrt(sw / det)) if ok.sum() > 2 else np.nan
    return (-slope if negate else slope), err
