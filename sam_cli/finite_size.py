"""Finite-size scaling of a campaign table: `sam scaling` (docs/model.md section 7.1).

A law y ~ x^e about a limit (large L) is judged by its limit, not at one
finite x. For each group of points (one value of `by`, or the whole table)
sorted by x:
- local exponents between consecutive x, e_k = ln(y_{k+1} / y_k) / ln(x_{k+1} / x_k),
  at the geometric mean of the two x, with errors from those of y
  (independent points); neighbours share a y, so their errors are correlated
  and the fits below use the whole covariance;
- the asymptotic exponent: generalized least squares of the local exponents
  on e(x) = e_inf + c / x (the leading correction to scaling), with
  chi^2 / dof; its statistical error is the fit's. The same fit with a
  second correction, e_inf + c / x + c2 / x^2, moves e_inf by what the
  choice of correction form is worth: that difference is quoted as the
  systematic error (NaN with fewer than three local exponents).
Arithmetic is plain IEEE on Python floats in a fixed order, and the
logarithms sam_cli.libm's, so the numbers are the same on every processor.
"""

import math

import numpy as np

from sam_cli import libm
from sam_cli.errors import UserError
from sam_cli.results import Dataset, Result

FORMS = ((1,), (1, 2))  # powers of 1/x in the corrections: the fit, and the one for the systematic error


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


def _solve(matrix, columns):
    """matrix^-1 columns (lists of rows) by Gauss-Jordan elimination with partial pivoting; None if singular."""
    n = len(matrix)
    a = [list(row) + list(extra) for row, extra in zip(matrix, columns)]
    for i in range(n):
        pivot = max(range(i, n), key=lambda r: abs(a[r][i]))
        if a[pivot][i] == 0.0 or not math.isfinite(a[pivot][i]):
            return None
        a[i], a[pivot] = a[pivot], a[i]
        for r in range(n):
            if r != i:
                f = a[r][i] / a[i][i]
                a[r] = [u - f * v for u, v in zip(a[r], a[i])]
    return [[v / a[i][i] for v in a[i][n:]] for i in range(n)]


def _identity(n):
    return [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]


def fit_corrections(at, e, cov, powers):
    """Generalized least squares of e(x) = e_inf + sum_k c_k x^-powers[k].
    Returns (coefficients [e_inf, c_1, ...], their errors, chi^2, dof); NaN
    where there are fewer local exponents than coefficients."""
    n, m = len(e), 1 + len(powers)
    nan = ([math.nan] * m, [math.nan] * m, math.nan, n - m)
    if n < m:
        return nan
    weight = _solve(cov, _identity(n))  # the inverse covariance
    if weight is None:
        return nan
    design = [[1.0] + [math.prod([1.0 / x] * p) for p in powers] for x in at]  # products: C's pow differs by processor
    normal = [[sum(design[i][a] * weight[i][j] * design[j][b] for i in range(n) for j in range(n)) for b in range(m)]
              for a in range(m)]
    rhs = [[sum(design[i][a] * weight[i][j] * e[j] for i in range(n) for j in range(n))] for a in range(m)]
    inverse = _solve(normal, _identity(m))
    if inverse is None:
        return nan
    coef = [sum(inverse[a][b] * rhs[b][0] for b in range(m)) for a in range(m)]
    resid = [e[i] - sum(design[i][a] * coef[a] for a in range(m)) for i in range(n)]
    chi2 = sum(resid[i] * weight[i][j] * resid[j] for i in range(n) for j in range(n))
    return coef, [math.sqrt(max(inverse[a][a], 0.0)) for a in range(m)], chi2, n - m


def scale(x, y, err):
    """The finite-size analysis of one group: a dict of the local exponents
    and the asymptotic exponent (docs/results-format.md, /scaling)."""
    keep = [k for k in range(len(x)) if all(math.isfinite(v) for v in (x[k], y[k], err[k])) and x[k] > 0 and y[k] > 0]
    order = sorted(keep, key=lambda k: x[k])
    xs, ys, es = [x[k] for k in order], [y[k] for k in order], [err[k] for k in order]
    at, e, cov = local_exponents(xs, ys, es) if len(xs) > 1 else ([], [], [])
    (e_inf, c, *_), (e_err, c_err, *_), chi2, dof = fit_corrections(at, e, cov, FORMS[0])
    (e_inf2, *_), _, _, _ = fit_corrections(at, e, cov, FORMS[1])
    if len(e) < 2:
        status = f"{len(xs)} usable points: need 3 for an extrapolation"
    elif not math.isfinite(e_inf):
        status = "the local exponents' covariance is singular (zero errors?)"
    else:
        status = "ok" if math.isfinite(e_inf2) else "ok; no systematic error: need 4 points for the second correction form"
    return dict(
        n_points=len(xs), local_x=at, local_exponent=e, local_exponent_err=[math.sqrt(cov[k][k]) for k in range(len(e))],
        exponent_asymptotic=e_inf, exponent_asymptotic_err=e_err, exponent_asymptotic_syst=abs(e_inf2 - e_inf),
        exponent_asymptotic_second=e_inf2, correction=c, correction_err=c_err,
        chi2_dof=chi2 / dof if dof > 0 else math.nan, status=status,
    )


def _column(data, key, source):
    name = f"campaign/{key}"
    if name not in data:
        stats = sorted(n.removeprefix("campaign/") for n in data if n.startswith("campaign/"))
        raise UserError(source, key, f"not a column of the table; it has {', '.join(stats)}")
    return np.asarray(data[name])


def scaling(root, summary, data, x, y, by=None, source="table"):
    """The Result (kind "scaling") of the finite-size analysis of a campaign
    table's statistic `y` against its grid parameter `x`, per value of `by`."""
    if root.get("kind") != "campaign":
        raise UserError(source, "kind", f"a {root.get('kind')!r} file, not a campaign table (sam campaign gather)")
    keys = str(summary.get("grid_keys", "")).split()
    for option, key in (("--x", x), ("--by", by)):
        if key is not None and key not in keys:
            raise UserError(source, option, f"{key!r} is not a grid parameter of the table; it has {', '.join(keys)}")
    if y in keys or y in ("point", "file", "status", "spec_id"):
        raise UserError(source, "--y", f"{y!r} is not a statistic of the table")
    xs = _column(data, x, source).astype(float)
    ys = _column(data, y, source).astype(float)
    if f"campaign/{y}_err" not in data:
        raise UserError(source, "--y", f"{y!r} has no error column {y}_err: the exponents need the errors of y")
    errs = np.asarray(data[f"campaign/{y}_err"], dtype=float)
    groups = _column(data, by, source) if by is not None else np.zeros(xs.size)
    values = sorted(set(groups.tolist()), key=lambda v: (isinstance(v, str), v))
    rows = [scale(xs[groups == v].tolist(), ys[groups == v].tolist(), errs[groups == v].tolist()) for v in values]
    width = max([len(r["local_x"]) for r in rows] + [0])

    def padded(name):
        return np.array([r[name] + [math.nan] * (width - len(r[name])) for r in rows]).reshape(len(rows), width)

    group_key = by or "group"
    datasets = {
        f"scaling/{group_key}": Dataset(np.array(values, dtype=object if any(isinstance(v, str) for v in values)
                                                 else float), "", f"the value of {by} of each row" if by else "one group: the whole table"),
        "scaling/n_points": Dataset(np.array([r["n_points"] for r in rows], dtype=np.int64), "1", "points used (y > 0 and finite, with an error)"),
        "scaling/local_x": Dataset(padded("local_x"), "", f"geometric mean of the consecutive {x} of each local exponent (NaN padded)"),
        "scaling/local_exponent": Dataset(padded("local_exponent"), "1", f"ln(y_k+1 / y_k) / ln(x_k+1 / x_k) of {y} against {x}"),
        "scaling/local_exponent_err": Dataset(padded("local_exponent_err"), "1", "its error, from the errors of y"),
        "scaling/status": Dataset(np.array([r["status"] for r in rows], dtype=object), "", "ok, or why an exponent is NaN"),
    }
    for name, text in (("exponent_asymptotic", "e_inf of e(x) = e_inf + c / x, generalized least squares on the local exponents"),
                       ("exponent_asymptotic_err", "its statistical error"),
                       ("exponent_asymptotic_syst", "systematic error: |e_inf(c / x + c2 / x^2) - e_inf(c / x)|"),
                       ("exponent_asymptotic_second", "e_inf of e(x) = e_inf + c / x + c2 / x^2"),
                       ("correction", "c of e(x) = e_inf + c / x"), ("correction_err", "its error"),
                       ("chi2_dof", "chi^2 / dof of the c / x fit (NaN without a degree of freedom)")):
        datasets[f"scaling/{name}"] = Dataset(np.array([r[name] for r in rows], dtype=float), "1", text)
    summary = dict(x=x, y=y, by=by or "", n_groups=len(rows), forms="e_inf + c/x; e_inf + c/x + c2/x^2 (systematic)")
    return Result("scaling", datasets, summary)
