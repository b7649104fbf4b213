"""Limits of sequences, and the verdict on a law about a limit (docs/accuracy.md section 7).

A law about a limit (large L, a window shrinking onto alpha_c, tau_min
growing) is judged by extrapolating a sequence of finite values e_k at
x_k (x grows towards the limit) with their covariance. Written once here,
for `sam scaling` (sam_cli.finite_size), the piston's window sequences and
the claims report alike:

- Several correction forms are fitted by generalized least squares on the
  whole covariance (`FORMS`): e_inf + c/x, e_inf + c/x + c2/x^2,
  e_inf + c x^-omega (omega free in `OMEGA`), e_inf + c/ln x where the law
  allows a logarithmic correction (`log=True`), and each of these again
  without the smallest x.
- A form is acceptable when its chi^2 has a p-value of at least `P_MIN`
  (and it has a degree of freedom): the chance that a right form scatters
  that much is then not below 1 %, so a true form is refused one time in a
  hundred, while a wrong one is refused once its misfit is a few sigma.
- The limit is the value of the best acceptable form with at least `MIN_DOF`
  degrees of freedom (one is too few to test a form by): the fewest free
  parameters first, then all points before the smallest x dropped, then the
  larger p-value. Its statistical error is that fit's, never scaled by
  sqrt(chi^2/dof); its systematic error is half the spread of e_inf over all
  acceptable forms (the free exponent's counted at every acceptable omega of
  its profile).
- A sequence has converged only where such a form exists, the values it uses
  approach monotonically (every three consecutive ones: their two steps do
  not both differ from zero, by `STEP_SIGMAS` sigma, with opposite signs --
  the sequence turns round -- and the later step, where it differs from
  zero, is not larger than the one before by more than STEP_SIGMAS sigma of
  their difference -- the sequence still drifts), and the systematic error
  is measured: two forms at least are acceptable and their spread is not
  zero. Otherwise the result says why and carries no limit (never a
  systematic error of 0).
- The same is done at the ends of `P_MIN_RANGE` (`Limit.readings`): a limit
  whose convergence or best form changes there is fragile (`Limit.stable`),
  and a verdict that changes there is "undecided (fragile)" (`verdict_of`).
- Verdicts (`verdict`, `verdict_of`, `bound_verdict`, `verdict_over`): an
  error that was not measured (NaN) gives "undecided", never counts as 0;
  a value beyond SIGMAS total errors of the law is contradicted whatever
  the resolution; it is undecided where SIGMAS total errors exceed
  RESOLUTION of the scale the law is judged against (the law's own number,
  or a scale the caller names where that number is 0).

Arithmetic is plain IEEE on Python floats in a fixed order, with
sam_cli.libm's exp and log: the same numbers on every processor.
"""

import math
from dataclasses import dataclass, field, replace

from sam_cli import libm, libm_array

P_MIN = 0.01  # a form is acceptable when its chi^2 p-value is at least this
P_MIN_RANGE = (0.005, 0.02)  # a limit's verdict must be the same at these thresholds too, else it is fragile
MIN_DOF = 2  # the degrees of freedom the limit's form needs at least
OMEGA = (0.5, 3.0)  # bounds of the free exponent: below 1/2 the correction is degenerate with e_inf over a decade of x
STEP_SIGMAS = 2.0  # a step between consecutive values counts as non-zero beyond this many of its sigmas
SIGMAS = 4.0  # a value agrees with a law within this many total errors of it
RESOLUTION = 0.25  # undecided when SIGMAS total errors exceed this fraction of the scale (the law's number by default)
VERDICTS = ("holds", "holds asymptotically", "holds only where", "contradicted", "undecided")


# ---------------------------------------------------------------- linear algebra and the chi^2 distribution

def solve(matrix, columns):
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


def identity(n):
    return [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]


def independent_covariance(errors):
    """The covariance of values with independent errors."""
    return [[e * e if i == j else 0.0 for j, _ in enumerate(errors)] for i, e in enumerate(errors)]


def nested_covariance(errors):
    """The covariance of estimates from nested samples (each sample inside the
    one before): between two, the larger sample's (the smaller) variance."""
    var = [e * e for e in errors]
    return [[min(a, b) for b in var] for a in var]


def _log_gamma_half(a):
    """ln Gamma(a) for a a positive multiple of 1/2: Gamma(1) = 1, Gamma(1/2) = sqrt(pi), Gamma(a + 1) = a Gamma(a)."""
    total, base = 0.0, a
    while base > 1.0:
        base -= 1.0
        total += libm.log(base)
    return total + (0.5 * libm.log(math.pi) if base == 0.5 else 0.0)


def chi2_sf(chi2, dof):
    """P(X >= chi2) for X ~ chi^2 with `dof` degrees of freedom: the regularized
    upper incomplete gamma Q(dof/2, chi2/2), by its series below a + 1 and by
    its continued fraction (modified Lentz) above (Abramowitz & Stegun 6.5.29
    and 6.5.31). NaN without a degree of freedom."""
    if dof < 1 or not math.isfinite(chi2):
        return math.nan if dof < 1 or math.isnan(chi2) else 0.0
    a, y = dof / 2.0, max(chi2, 0.0) / 2.0
    if y == 0.0:
        return 1.0
    front = libm.exp(a * libm.log(y) - y - _log_gamma_half(a))
    if y < a + 1.0:  # P = front * sum y^n / (a (a+1) ... (a+n))
        term = total = 1.0 / a
        n = 0
        while abs(term) > 1e-17 * abs(total):
            n += 1
            term *= y / (a + n)
            total += term
        return max(0.0, 1.0 - front * total)
    tiny = 1e-300
    b = y + 1.0 - a
    c, d = 1.0 / tiny, 1.0 / b
    h = d
    for i in range(1, 1000):
        an = -i * (i - a)
        b += 2.0
        d = an * d + b
        d = tiny if abs(d) < tiny else d
        c = b + an / c
        c = tiny if abs(c) < tiny else c
        d = 1.0 / d
        step = d * c
        h *= step
        if abs(step - 1.0) < 1e-16:
            break
    return front * h


# ---------------------------------------------------------------- the correction forms

@dataclass(frozen=True)
class Form:
    name: str
    columns: tuple  # of the corrections: ("power", p) x^-p, ("omega",) x^-omega, ("log",) 1 / ln x
    drop_first: bool = False

    @property
    def parameters(self):
        return 1 + len(self.columns) + sum(1 for c in self.columns if c[0] == "omega")


def _base_forms(log):
    forms = [Form("c/x", (("power", 1),)), Form("c/x + c2/x^2", (("power", 1), ("power", 2))),
             Form("c x^-omega", (("omega",),))]
    return forms + ([Form("c/ln x", (("log",),))] if log else [])


def forms(log=False):
    """The correction forms fitted: each on all points and again without the smallest x."""
    base = _base_forms(log)
    return base + [Form(f.name + " (without the smallest x)", f.columns, True) for f in base]


@dataclass
class Fit:
    form: str
    e_inf: float
    err: float
    chi2: float
    dof: int
    p: float
    coefficients: list  # e_inf, then each correction's amplitude (and omega last for the free exponent)
    acceptable: bool
    drop_first: bool = False
    parameters: int = 0
    band: list = field(default_factory=list)  # e_inf at every acceptable omega of the free exponent's profile
    profile: list = field(default_factory=list)  # (omega, chi^2, e_inf) on the free exponent's grid

    def curve(self, x):
        """The fitted e(x)."""
        coef = self.coefficients
        if "omega" in self.form:
            return coef[0] + coef[1] * libm.exp(-coef[2] * libm.log(x))
        if "ln x" in self.form:
            return coef[0] + coef[1] / libm.log(x)
        return coef[0] + sum(coef[k] * math.prod([1.0 / x] * k) for k in range(1, len(coef)))


def _column(x, column):
    if column[0] == "power":
        return math.prod([1.0 / x] * column[1])  # products: C's pow differs by processor
    return 1.0 / libm.log(x)


def _gls(design, e, weight):
    """(coefficients, their covariance, chi^2) of generalized least squares; None if singular."""
    n, m = len(e), len(design[0])
    normal = [[sum(design[i][a] * weight[i][j] * design[j][b] for i in range(n) for j in range(n)) for b in range(m)]
              for a in range(m)]
    rhs = [sum(design[i][a] * weight[i][j] * e[j] for i in range(n) for j in range(n)) for a in range(m)]
    inverse = solve(normal, identity(m))
    if inverse is None:
        return None
    coef = [sum(inverse[a][b] * rhs[b] for b in range(m)) for a in range(m)]
    resid = [e[i] - sum(design[i][a] * coef[a] for a in range(m)) for i in range(n)]
    chi2 = sum(resid[i] * weight[i][j] * resid[j] for i in range(n) for j in range(n))
    return coef, inverse, chi2


def _omega_fit(x, e, weight):
    """e_inf + c x^-omega with omega free in OMEGA: chi^2 minimized over omega
    (a grid of 41, then golden sections to 1e-6), the error from the three
    parameters' linearized covariance (the two-parameter one where c = 0
    leaves omega free). Also returns the grid's profile [(omega, chi^2, e_inf)]."""
    logs = [libm.log(v) for v in x]

    def at(omega, column=None):
        column = libm_array.exp_array([-omega * g for g in logs]) if column is None else column
        return _gls([[1.0, float(c)] for c in column], e, weight)

    grid = [OMEGA[0] + (OMEGA[1] - OMEGA[0]) * k / 40 for k in range(41)]
    columns = libm_array.exp_array([[-w * g for g in logs] for w in grid])
    profile = [(w, fit[2], fit[0][0]) for w, column in zip(grid, columns) for fit in [at(w, column)] if fit is not None]
    if not profile:
        return None
    k = min(range(len(profile)), key=lambda i: profile[i][1])
    a, b = profile[max(k - 1, 0)][0], profile[min(k + 1, len(profile) - 1)][0]
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    u, v = b - ratio * (b - a), a + ratio * (b - a)
    fu, fv = at(u)[2], at(v)[2]
    while b - a > 1e-6:  # golden sections of [a, b], one new chi^2 a step
        if fu <= fv:
            b, v, fv = v, u, fu
            u = b - ratio * (b - a)
            fu = at(u)[2]
        else:
            a, u, fu = u, v, fv
            v = a + ratio * (b - a)
            fv = at(v)[2]
    omega = (a + b) / 2 if min(fu, fv) <= profile[k][1] else profile[k][0]
    design = [[1.0, libm.exp(-omega * g)] for g in logs]
    (e_inf, c), inverse, chi2 = _gls(design, e, weight)
    full = _gls([row + [-c * row[1] * g] for row, g in zip(design, logs)], e, weight)
    err = math.sqrt(max((full[1] if full is not None else inverse)[0][0], 0.0))
    return [e_inf, c, omega], err, chi2, profile


def fit_form(form, x, e, cov):
    """The Fit of one correction form to values e at x (sorted, growing) with
    covariance cov, judged at P_MIN (`at_threshold` judges it at another)."""
    if form.drop_first:
        x, e, cov = x[1:], e[1:], [row[1:] for row in cov[1:]]
    n, m = len(e), form.parameters
    none = Fit(form.name, math.nan, math.nan, math.nan, n - m, math.nan, [], False, form.drop_first, m)
    if n <= m or (any(c[0] == "log" for c in form.columns) and min(x) <= 1.0):
        return none
    weight = solve(cov, identity(n))
    if weight is None:
        return none
    if form.columns[0][0] == "omega":
        fit = _omega_fit(x, e, weight)
        if fit is None:
            return none
        coef, err, chi2, profile = fit
    else:
        profile = []
        fit = _gls([[1.0] + [_column(v, c) for c in form.columns] for v in x], e, weight)
        if fit is None:
            return none
        coef, inverse, chi2 = fit
        err = math.sqrt(max(inverse[0][0], 0.0))
    found = Fit(form.name, coef[0], err, chi2, n - m, chi2_sf(chi2, n - m), coef, False, form.drop_first, m,
                profile=profile)
    return at_threshold(found, P_MIN)


def at_threshold(fit, p_min):
    """The fit judged at the acceptance threshold p_min: acceptable where p >= p_min,
    and the free exponent's band the e_inf of its profile's omegas that are."""
    band = [v for _, c2, v in fit.profile if chi2_sf(c2, fit.dof) >= p_min]
    return replace(fit, acceptable=bool(fit.p >= p_min), band=band)


# ---------------------------------------------------------------- the limit

@dataclass
class Limit:
    value: float  # NaN unless converged
    stat: float
    syst: float
    converged: bool
    reason: str  # "converged", or why not
    best: str  # the best acceptable form's name ("" if none)
    fits: list = field(default_factory=list)
    p_min: float = P_MIN  # the acceptance threshold of this reading
    readings: dict = field(default_factory=dict)  # {p_min: Limit} at the ends of P_MIN_RANGE

    @property
    def total(self):
        return total(self.stat, self.syst)

    @property
    def syst_measured(self):
        """Whether the systematic error was measured (two acceptable forms at least, a spread above zero)."""
        return math.isfinite(self.syst) and self.syst > 0

    @property
    def stable(self):
        """Whether the limit is the same at every threshold of P_MIN_RANGE: converged
        at all or at none, and where converged by the same best form."""
        return all(r.converged == self.converged and (not r.converged or r.best == self.best)
                   for r in self.readings.values())

    def fragility(self):
        """'' where stable, else the readings that differ, in words."""
        if self.stable:
            return ""
        return "; ".join(f"at P_MIN = {r.p_min:g}: {r.describe()}" for r in self.readings.values()
                         if r.converged != self.converged or (r.converged and r.best != self.best))

    def describe(self):
        if not self.converged:
            return f"no limit ({self.reason})"
        return f"{self.value:.4g} ± {self.stat:.2g} ± {self.syst:.2g} ({self.best})"

    RECORD = ("value", "stat", "syst", "converged", "reason", "best", "p_min")

    def record(self):
        """The Limit as plain values (its fits left out), with its readings: what a verdict needs."""
        out = {k: getattr(self, k) for k in self.RECORD}
        out["readings"] = [{k: getattr(r, k) for k in self.RECORD} for r in self.readings.values()]
        return out

    @classmethod
    def of_record(cls, rec):
        """The Limit of a `record` (no fits)."""
        found = cls(*(rec[k] for k in cls.RECORD[:6]), [], rec["p_min"])
        found.readings = {r["p_min"]: cls(*(r[k] for k in cls.RECORD[:6]), [], r["p_min"]) for r in rec["readings"]}
        return found


def _turn(d1, s1, d2, s2, s21):
    """Why two consecutive steps d1, d2 (errors s1, s2; of their difference s21) are no monotone approach, or ''."""
    big1, big2 = abs(d1) > STEP_SIGMAS * s1, abs(d2) > STEP_SIGMAS * s2
    if big1 and big2 and d1 * d2 < 0:
        return f"they turn round (steps {d1:+.3g} ± {s1:.2g}, {d2:+.3g} ± {s2:.2g})"
    if big2 and abs(d2) - abs(d1) > STEP_SIGMAS * s21:
        return (f"still drifting: the step {d2:+.3g} ± {s2:.2g} exceeds the one before ({d1:+.3g}) by "
                f"{abs(d2) - abs(d1):.2g} ± {s21:.2g}")
    return ""


def monotone_approach(e, cov):
    """'' when the values approach monotonically, else why not. Every three consecutive
    values are tested: their two steps must not both differ from zero (STEP_SIGMAS sigma)
    with opposite signs (the sequence turns round), and the later step, where it differs
    from zero, must not exceed the one before by more than STEP_SIGMAS sigma of that
    difference (the sequence still drifts, as fast or faster)."""
    if len(e) < 3:
        return f"{len(e)} values: need 3 to see an approach"
    for i in range(len(e) - 2):
        d1, d2 = e[i + 1] - e[i], e[i + 2] - e[i + 1]
        s1 = math.sqrt(max(cov[i + 1][i + 1] + cov[i][i] - 2 * cov[i][i + 1], 0.0))
        s2 = math.sqrt(max(cov[i + 2][i + 2] + cov[i + 1][i + 1] - 2 * cov[i + 1][i + 2], 0.0))
        c = [[cov[i + a][i + b] for b in range(3)] for a in range(3)]  # of d2 - d1 = e0 - 2 e1 + e2
        s21 = math.sqrt(max(c[0][0] + 4 * c[1][1] + c[2][2] - 4 * c[0][1] - 4 * c[1][2] + 2 * c[0][2], 0.0))
        why = _turn(d1, s1, d2, s2, s21)
        if why:
            return f"values {i + 1}-{i + 3} of {len(e)}: {why}"
    return ""


def _rank(fit):
    return fit.parameters, fit.drop_first, -fit.p


def _judge(e, cov, fits, p_min):
    """The Limit of the sequence e (sorted by x, covariance cov) from its forms' fits judged at p_min."""
    good = sorted((f for f in fits if f.acceptable), key=_rank)
    eligible = [f for f in good if f.dof >= MIN_DOF]

    def none(reason, best=""):
        return Limit(math.nan, math.nan, math.nan, False, reason, best, fits, p_min)

    if not eligible:
        tested = [f for f in fits if math.isfinite(f.p)]
        if not tested:
            return none(f"{len(e)} values: too few for any correction form with a degree of freedom")
        turn = monotone_approach(e, cov)
        if turn:
            return none(turn, good[0].form if good else "")
        if good:
            return none(f"no acceptable form has {MIN_DOF} degrees of freedom (acceptable: "
                        + ", ".join(f"{f.form}, {f.dof}" for f in good) + ")")
        return none(f"no correction form is acceptable (best p = {max(f.p for f in tested):.2g} < {p_min:g})")
    best = eligible[0]
    skip = int(best.drop_first)
    turn = monotone_approach(e[skip:], [row[skip:] for row in cov[skip:]])
    if turn:
        return none(f"over the values {best.form} uses, {turn}", best.form)
    if len(good) < 2:
        return none(f"only one form is acceptable ({best.form}): no spread measures the systematic error", best.form)
    values = [v for f in good for v in [f.e_inf] + f.band]
    syst = (max(values) - min(values)) / 2
    if not syst > 0:
        return none("the acceptable forms' limits coincide: a spread of zero measures no systematic error", best.form)
    return Limit(best.e_inf, best.err, syst, True, "converged", best.form, fits, p_min)


def limit(x, e, cov, log=False):
    """The Limit of the sequence e at x (any order; sorted here) with covariance cov,
    judged at P_MIN, with its readings at the ends of P_MIN_RANGE."""
    order = sorted(range(len(x)), key=lambda k: x[k])
    x = [float(x[k]) for k in order]
    e = [float(e[k]) for k in order]
    cov = [[float(cov[i][j]) for j in order] for i in order]
    fits = [fit_form(f, x, e, cov) for f in forms(log)]
    found = _judge(e, cov, fits, P_MIN)
    found.readings = {p: _judge(e, cov, [at_threshold(f, p) for f in fits], p) for p in P_MIN_RANGE}
    return found


# ---------------------------------------------------------------- verdicts

def total(stat, syst):
    """The total error sqrt(stat^2 + syst^2); NaN where either is unknown (an unknown error is not none)."""
    if math.isnan(stat) or math.isnan(syst):
        return math.nan
    return math.hypot(stat, syst)


def unknown(value, stat, syst):
    """Why a measured (value, stat, syst) can carry no verdict, or ''."""
    if not math.isfinite(value):
        return "no value"
    if not math.isfinite(stat):
        return "the statistical error was not measured"
    if not math.isfinite(syst):
        return "the systematic error was not measured"
    return ""


def _no_verdict(value, stat, syst, converged, reason):
    """'undecided: why' where no verdict can be given (not converged, an error not measured), else ''."""
    if not converged:
        return f"undecided: {reason or 'no limit'}"
    why = unknown(value, stat, syst)
    return f"undecided: {why}" if why else ""


def agrees(value, stat, syst, law, sigmas=SIGMAS):
    """Whether value is within `sigmas` total errors of the law's number (False where an error is unknown)."""
    sigma = total(stat, syst)
    return math.isfinite(value) and math.isfinite(sigma) and abs(value - law) <= sigmas * sigma


def resolved(stat, syst, scale, sigmas=SIGMAS, resolution=RESOLUTION):
    """Whether `sigmas` total errors are within `resolution` of `scale` (the size of the
    effect the law is about: its own number, where not 0)."""
    sigma = total(stat, syst)
    return math.isfinite(sigma) and sigmas * sigma <= resolution * scale


def _scale(law, scale):
    scale = abs(law) if scale is None else float(scale)
    if not scale > 0:
        raise ValueError("a law whose number is 0 needs a scale to resolve it against (verdict(..., scale=...))")
    return scale


def verdict(value, stat, syst, law, converged=True, finite=(), reason="", scale=None):
    """The verdict on a law y = law about a measured (value, stat, syst):
    - undecided: not converged (with the reason), or an error not measured (NaN);
    - contradicted: more than SIGMAS total errors away, whatever the resolution;
    - undecided: SIGMAS total errors exceed RESOLUTION of `scale`, the size the
      law is judged against (its own number |law| by default; a law of 0, such as
      a correlation or a drift, must name one);
    - holds: every finite value (value, error) of the sequence, where given,
      already within SIGMAS of its error of the law;
    - holds asymptotically: the limit agrees, the finite values do not all.
    For a law at one point (no limit), `finite` is empty: holds or contradicted."""
    scale = _scale(law, scale)
    none = _no_verdict(value, stat, syst, converged, reason)
    if none:
        return none
    sigma = total(stat, syst)
    if abs(value - law) > SIGMAS * sigma:
        return "contradicted"
    if not resolved(stat, syst, scale):
        return (f"undecided: {SIGMAS:g} σ = {SIGMAS * sigma:.2g} exceeds {RESOLUTION:g} of "
                + (f"the law's {law:g}" if scale == abs(law) else f"the scale {scale:g}"))
    usable = [(v, s) for v, s in finite if math.isfinite(v) and math.isfinite(s)]
    if all(abs(v - law) <= SIGMAS * s for v, s in usable):
        return "holds"
    return "holds asymptotically"


def verdict_of(found, law, finite=(), scale=None, extra=None):
    """`verdict` on the Limit `found`, tested for its threshold: where the verdict at an
    end of P_MIN_RANGE differs from the one at P_MIN, "undecided (fragile)" with both
    readings. `extra(reading)`, where given, is a systematic error added in quadrature
    to each reading's (an analysis choice beside the correction form; NaN: not measured)."""
    def at(reading):
        syst = reading.syst if extra is None else total(reading.syst, float(extra(reading)))
        return verdict(reading.value, reading.stat, syst, law, reading.converged, finite, reading.reason, scale)

    return fragile(found, at)


def reading_at(found, p_min):
    """The Limit `found` read at the threshold p_min (itself at its own; None where it has no such reading)."""
    return found if p_min == found.p_min else found.readings.get(p_min)


def fragile(found, judge):
    """judge(reading) -> verdict at P_MIN and at the ends of P_MIN_RANGE: the one at P_MIN, or
    "undecided (fragile)" with both readings where an end's verdict differs."""
    main = judge(found)
    for reading in found.readings.values():
        other = judge(reading)
        if other.split(":")[0] != main.split(":")[0]:
            return (f"undecided (fragile): {main.split(':')[0]} at P_MIN = {found.p_min:g} ({found.describe()}), "
                    f"{other.split(':')[0]} at P_MIN = {reading.p_min:g} ({reading.describe()})")
    return main


def bound_verdict_of(found, bound, side, extra=None):
    """`bound_verdict` on the Limit `found`, tested for its threshold as `verdict_of` is."""
    def at(reading):
        syst = reading.syst if extra is None else total(reading.syst, float(extra(reading)))
        return bound_verdict(reading.value, reading.stat, syst, bound, side, reading.converged, reading.reason)

    return fragile(found, at)


def bound_verdict(value, stat, syst, bound, side, converged=True, reason=""):
    """The verdict on a bound, value above (side "above") or below ("below") `bound`:
    holds where the value lies on that side by more than SIGMAS total errors,
    contradicted where it lies on the other side by as much, else undecided;
    undecided where not converged or an error was not measured (NaN)."""
    if side not in ("above", "below"):
        raise ValueError(f"side is 'above' or 'below', not {side!r}")
    none = _no_verdict(value, stat, syst, converged, reason)
    if none:
        return none
    sigma = total(stat, syst)
    margin = (value - bound) if side == "above" else (bound - value)
    if margin > SIGMAS * sigma:
        return "holds"
    if margin < -SIGMAS * sigma:
        return "contradicted"
    return f"undecided: within {SIGMAS:g} σ = {SIGMAS * sigma:.2g} of the bound {bound:g}"


def verdict_over(cases):
    """One verdict from those of several cases {label: verdict}: holds (or
    holds asymptotically) where all do, contradicted where all are,
    'holds only where <labels>' where some hold and every other is
    contradicted, else undecided."""
    words = {k: v.split(":")[0] for k, v in cases.items()}
    held = [k for k, w in words.items() if w.startswith("holds")]
    if len(held) == len(cases) and cases:
        return "holds asymptotically" if any(w == "holds asymptotically" for w in words.values()) else "holds"
    if all(w == "contradicted" for w in words.values()) and cases:
        return "contradicted"
    if held and all(words[k] == "contradicted" for k in cases if k not in held):
        return "holds only where " + ", ".join(str(k) for k in held)
    return "undecided: " + "; ".join(f"{k}: {v}" for k, v in cases.items() if not v.startswith(("holds", "contradicted")))
