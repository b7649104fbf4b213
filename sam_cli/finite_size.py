"""Finite-size scaling of a campaign table: `sam scaling` (docs/model.md section 7.1).

A law y ~ x^e about a limit (large L) is judged by its limit, not at one
finite x. For each group of points (one value of `by`, or the whole table)
sorted by x:
- local exponents between consecutive x, e_k = ln(y_{k+1} / y_k) / ln(x_{k+1} / x_k),
  at the geometric mean of the two x, with errors from those of y;
  neighbours share a y, so their errors are correlated and the fits use
  the whole covariance;
- their limit by sam_cli.limits: several correction forms, those with a
  chi^2 p-value of at least 0.01 acceptable, the limit the best acceptable
  form's (two degrees of freedom at least), its systematic error half the
  spread over all acceptable forms, no limit where the sequence has not
  converged or the systematic error is not measured, and whether the
  result is the same at the thresholds 0.005 and 0.02 (docs/accuracy.md
  section 7).
Arithmetic is plain IEEE on Python floats in a fixed order, and the
logarithms sam_cli.libm's, so the numbers are the same on every processor.
"""

import math

import numpy as np

from sam_cli import libm, limits
from sam_cli.errors import UserError
from sam_cli.results import Dataset, Result

CURVE_POINTS = 64  # each form's fitted e(x) is stored at this many values of 1/x, from 0 to the largest


def local_exponents(x, y, err):
    """(x of each, e, covariance matrix) of the local exponents of points sorted by x."""
    logs = [libm.log(v) for v in x]
    logy = [libm.log(v) for v in y]
    rel2 = [(s / v) * (s / v) for s, v in zip(err, y)]
    step = [b - a for a, b in zip(logs[:-1], logs[1:])]
    e = [(logy[k + 1] - logy[k]) / step[k] for k in range(len(step))]
    at = [math.sqrt(x[k] * x[k + 1]) for k in range(len(step))]
    n = len(e)
    cov = [[0.0] * n for _ in range(n)]
    for k in range(n):
        cov[k][k] = (rel2[k] + rel2[k + 1]) / (step[k] * step[k])
        if k + 1 < n:
            cov[k][k + 1] = cov[k + 1][k] = -rel2[k + 1] / (step[k] * step[k + 1])
    return at, e, cov


def scale(x, y, err, log=False):
    """The finite-size analysis of one group: a dict of the local exponents,
    their Limit's numbers and flags, every form's fit (docs/results-format.md,
    /scaling) and the Limit itself (`limit`)."""
    keep = [k for k in range(len(x)) if all(math.isfinite(v) for v in (x[k], y[k], err[k])) and x[k] > 0 and y[k] > 0]
    order = sorted(keep, key=lambda k: x[k])
    xs, ys, es = [x[k] for k in order], [y[k] for k in order], [err[k] for k in order]
    at, e, cov = local_exponents(xs, ys, es) if len(xs) > 1 else ([], [], [])
    found = limits.limit(at, e, cov, log)
    if len(xs) < 5:
        found.reason = f"{len(xs)} usable points: need 5 (4 local exponents: two correction forms tested) for a limit"
    good = [f.e_inf for f in found.fits if f.acceptable] + [v for f in found.fits if f.acceptable for v in f.band]
    u = [max((1 / v for v in at), default=0.0) * k / (CURVE_POINTS - 1) for k in range(CURVE_POINTS)]
    curves = [[f.e_inf if k == 0 else f.curve(1 / u[k]) for k in range(CURVE_POINTS)] if math.isfinite(f.e_inf)
              else [math.nan] * CURVE_POINTS for f in found.fits]
    return dict(
        n_points=len(xs), local_x=at, local_exponent=e, local_exponent_err=[math.sqrt(cov[k][k]) for k in range(len(e))],
        exponent_asymptotic=found.value, exponent_asymptotic_err=found.stat, exponent_asymptotic_syst=found.syst,
        converged=found.converged, status=found.reason, best_form=found.best, stable=found.stable,
        fragility=found.fragility(), syst_measured=found.syst_measured, limit=found,
        band_lo=min(good, default=math.nan), band_hi=max(good, default=math.nan), fits=found.fits,
        curve_u=u, curves=curves,
    )


def _numbers(data, key, source, option):
    """A numeric column of the table as floats; a text column is refused."""
    column = _column(data, key, source)
    if column.dtype.kind not in "biuf":
        raise UserError(source, option, f"{key!r} is text, not a number: the law needs numbers")
    return column.astype(float)


def _column(data, key, source):
    name = f"campaign/{key}"
    if name not in data:
        stats = sorted(n.removeprefix("campaign/") for n in data if n.startswith("campaign/"))
        raise UserError(source, key, f"not a column of the table; it has {', '.join(stats)}")
    return np.asarray(data[name])


def scaling(root, summary, data, x, y, by=None, source="table", log=False):
    """The Result (kind "scaling") of the finite-size analysis of a campaign
    table's statistic `y` against its grid parameter `x`, per value of `by`;
    `log`: the law allows a logarithmic correction (the form c / ln x)."""
    if root.get("kind") != "campaign":
        raise UserError(source, "kind", f"a {root.get('kind')!r} file, not a campaign table (sam campaign gather)")
    keys = str(summary.get("grid_keys", "")).split()
    for option, key in (("--x", x), ("--by", by)):
        if key is not None and key not in keys:
            raise UserError(source, option, f"{key!r} is not a grid parameter of the table; it has {', '.join(keys)}")
    if y in keys or y in ("point", "file", "status", "spec_id", "seed"):
        raise UserError(source, "--y", f"{y!r} is not a statistic of the table")
    if by is not None and by == x:
        raise UserError(source, "--by", f"{by!r} is --x itself: group by another grid parameter, or leave --by out")
    xs, ys = _numbers(data, x, source, "--x"), _numbers(data, y, source, "--y")
    if f"campaign/{y}_err" not in data:
        raise UserError(source, "--y", f"{y!r} has no error column {y}_err: the exponents need the errors of y")
    errs = _numbers(data, f"{y}_err", source, "--y")
    groups = _column(data, by, source) if by is not None else np.zeros(xs.size)
    values = sorted(set(groups.tolist()), key=lambda v: (isinstance(v, str), v))
    for v in values:  # one point per x in a group: two would make a local exponent of 0/0
        seen = xs[groups == v]
        twice = sorted({float(a) for a in seen if np.sum(seen == a) > 1})
        if twice:
            others = [k for k in keys if k not in (x, by)]
            where = f" where {by} = {v}" if by is not None else ""
            raise UserError(source, "--x", f"{x} = {twice[0]:g} is in {int(np.sum(seen == twice[0]))} points{where}: "
                                           f"one point per {x} in each group"
                                           + (f" (group the others with --by {others[0]})" if others else ""))
    rows = [scale(xs[groups == v].tolist(), ys[groups == v].tolist(), errs[groups == v].tolist(), log) for v in values]
    width = max([len(r["local_x"]) for r in rows] + [0])
    names = [f.name for f in limits.forms(log)]

    def padded(name):
        return np.array([r[name] + [math.nan] * (width - len(r[name])) for r in rows]).reshape(len(rows), width)

    def per_form(attribute, dtype=float):
        return np.array([[getattr(f, attribute) for f in r["fits"]] for r in rows], dtype=dtype).reshape(len(rows), len(names))

    seeds = str(summary.get("seeds", "common"))
    shared = ("the points share their seed (seeds = common): the errors of y are correlated across points by an amount "
              "the table does not hold; the fits use the covariance of independent points (neighbours' shared y only), "
              "so their p-values are approximate" if seeds == "common" else
              "independent seeds: the points' errors are independent; the local exponents' covariance (neighbours "
              "share a y) is exact")
    group_key = by or "group"
    datasets = {
        f"scaling/{group_key}": Dataset(np.array(values, dtype=object if any(isinstance(v, str) for v in values)
                                                 else float), "", f"the value of {by} of each row" if by else "one group: the whole table"),
        "scaling/n_points": Dataset(np.array([r["n_points"] for r in rows], dtype=np.int64), "1", "points used (y > 0 and finite, with an error)"),
        "scaling/local_x": Dataset(padded("local_x"), "", f"geometric mean of the consecutive {x} of each local exponent (NaN padded)"),
        "scaling/local_exponent": Dataset(padded("local_exponent"), "1", f"ln(y_k+1 / y_k) / ln(x_k+1 / x_k) of {y} against {x}"),
        "scaling/local_exponent_err": Dataset(padded("local_exponent_err"), "1", "its error, from the errors of y"),
        "scaling/converged": Dataset(np.array([r["converged"] for r in rows], dtype=np.int8), "1",
                                     f"1 where a form of {limits.MIN_DOF} degrees of freedom is acceptable, the local exponents "
                                     "it uses approach monotonically, and the systematic error is measured"),
        "scaling/status": Dataset(np.array([r["status"] for r in rows], dtype=object), "", "converged, or why there is no limit"),
        "scaling/stable": Dataset(np.array([r["stable"] for r in rows], dtype=np.int8), "1",
                                  "1 where convergence and the best form are the same at every acceptance threshold "
                                  f"{limits.P_MIN_RANGE[0]:g}-{limits.P_MIN_RANGE[1]:g}; 0: fragile"),
        "scaling/fragility": Dataset(np.array([r["fragility"] for r in rows], dtype=object), "",
                                     "empty where stable, else the readings at the thresholds that differ"),
        "scaling/syst_measured": Dataset(np.array([r["syst_measured"] for r in rows], dtype=np.int8), "1",
                                         "1 where two acceptable forms at least give a spread above zero"),
        "scaling/best_form": Dataset(np.array([r["best_form"] for r in rows], dtype=object), "",
                                     "the best acceptable form (fewest parameters, all points, larger p); empty if none"),
        "scaling/forms/name": Dataset(np.array(names, dtype=object), "", "the correction forms e(x) = e_inf + ... fitted"),
        "scaling/forms/e_inf": Dataset(per_form("e_inf"), "1", "e_inf of each form (NaN where it has no degree of freedom)"),
        "scaling/forms/e_inf_err": Dataset(per_form("err"), "1", "its statistical error (the fit's, never scaled by chi^2/dof)"),
        "scaling/forms/chi2": Dataset(per_form("chi2"), "1", "chi^2 of the fit"),
        "scaling/forms/dof": Dataset(per_form("dof", np.int64), "1", "its degrees of freedom"),
        "scaling/forms/p_value": Dataset(per_form("p"), "1", "P(chi^2 >= the fit's) for a right form"),
        "scaling/forms/acceptable": Dataset(per_form("acceptable", np.int8), "1", f"1 where the p-value is at least {limits.P_MIN:g}"),
        "scaling/forms/curve_inverse_x": Dataset(np.array([r["curve_u"] for r in rows]).reshape(len(rows), CURVE_POINTS),
                                                 "", f"1 / {x} where each form's e(x) is stored"),
        "scaling/forms/curve": Dataset(np.array([r["curves"] for r in rows]).reshape(len(rows), len(names), CURVE_POINTS),
                                       "1", "each form's fitted e(x) there (its e_inf at 1/x = 0)"),
    }
    for name, text in (("exponent_asymptotic", "the limit: e_inf of the best acceptable form; NaN unless converged"),
                       ("exponent_asymptotic_err", "its statistical error"),
                       ("exponent_asymptotic_syst", "systematic error: half the spread of e_inf over the acceptable forms "
                                                    "(the free exponent's at every acceptable omega of its profile)"),
                       ("band_lo", "the lowest acceptable e_inf (also where not converged)"),
                       ("band_hi", "the highest acceptable e_inf")):
        datasets[f"scaling/{name}"] = Dataset(np.array([r[name] for r in rows], dtype=float), "1", text)
    summary = dict(x=x, y=y, by=by or "", n_groups=len(rows), forms="; ".join(names), p_min=limits.P_MIN,
                   p_min_range=f"{limits.P_MIN_RANGE[0]:g} {limits.P_MIN_RANGE[1]:g}", min_dof=limits.MIN_DOF,
                   omega_range=f"{limits.OMEGA[0]:g} {limits.OMEGA[1]:g}", seeds=seeds, covariance=shared)
    return Result("scaling", datasets, summary)
