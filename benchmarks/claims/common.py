"""The claims report's shared parts: its constants and rules, the campaigns it runs, numbers with their
errors, the adapters to sam_cli.limits, and the Claim and Report records."""

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import tomli_w

from sam_cli import api, store
from sam_cli import campaign as campaigns
from sam_cli import spec as specs
from sam_cli.finite_size import scale
from sam_cli.formatting import with_error
from sam_cli.limits import RESOLUTION, SIGMAS, VERDICTS, Limit, independent_covariance, limit, nested_covariance, verdict_of
from sam_cli.plots import save_figures


ROOT = Path(__file__).resolve().parents[2]

BAND = (0.10, 0.25)  # P1: the experiments' range of std(W)/<W> the paper's introduction quotes
NEGLIGIBLE = 0.1  # P3: |rank correlation| below this is no correlation (Cohen's "small" effect)
SINGLE = 0.1  # P3: "a very small change": decades of dR_c where at most this fraction rearranges


def verdict_word(text):
    """Which of the five verdicts a verdict's text is (the longest that starts it)."""
    return max((w for w in VERDICTS if text.startswith(w)), key=len)


CAMPAIGNS = ("silo_rc_L", "janssen_qmodel", "sweep_L", "scan_b_p", "scan_rc", "critical", "critical_deep",
             "critical_third", "traces", "dimension", "dimension_sweep", "jamming")

# --quick: the same campaigns on fewer points and samples (overrides of the base, replaced grid lists).
QUICK_PISTON = {"piston.steps": 5000, "piston.n_runs": 4, "piston.n_fresh": 4000, "scan.n_alpha": 21}
QUICK = {
    "silo_rc_L": ({"ensemble.n_silos": 2000}, {"arching.R_c": [0.3, 0.6, 1.0], "lattice.L": [10, 20, 40]}),
    "janssen_qmodel": ({}, {"lattice.L": [10, 20, 40], "lattice.H": [1500, 6000, 24000],
                            "ensemble.n_silos": [200, 200, 100]}),
    "sweep_L": ({}, {"lattice.L": [10, 20, 40], "ensemble.n_silos": [80, 20, 8], "sweep.perturbations": [500, 2000, 5000]}),
    "scan_b_p": (QUICK_PISTON | {"scan.p": [0.05, 0.1]}, {"lattice.b": [0.5, 0.75]}),
    "scan_rc": (QUICK_PISTON | {"scan.R_c": [0.3, 0.6]}, {"piston.p": [0.1]}),
    "critical": (QUICK_PISTON | {"scan.p": [0.1], "scan.alpha_min": 0.8, "scan.n_alpha": 11, "scan.refine_points": 6},
                 {"lattice.b": [0.75]}),
    "critical_deep": ({"piston.n_runs": 4, "piston.n_fresh": 4000},
                      {"lattice.b": [0.75] * 9, "piston.p": [0.1] * 9, "piston.steps": [5000] * 9,
                       "piston.alpha": [0.8523, 0.9023, 0.9323, 0.9473, 0.9503, 0.9543, 0.9573, 0.9723, 1.0]}),
    "traces": ({"piston.steps": 4000, "piston.n_fresh": 4000}, {}),
    "dimension": ({}, {"lattice.dimension": [2] * 6 + [3] * 6, "arching.R_c": [0.5, 0.5, 0.5, 1.0, 1.0, 1.0] * 2,
                       "lattice.L": [4, 8, 16] * 4, "ensemble.n_silos": [2000] * 6 + [2000, 1000, 300] * 2}),
    "dimension_sweep": ({}, {"lattice.dimension": [2, 3], "lattice.L": [4, 4], "ensemble.n_silos": [40, 10]}),
    "jamming": ({"piston.n_fresh": 100000}, {}),
    "critical_third": ({"piston.n_runs": 4, "piston.n_fresh": 4000},
                       {"lattice.b": [0.875] * 2, "piston.p": [0.05, 0.1], "piston.steps": [5000] * 2,
                        "piston.alpha": [0.6749, 0.7668]}),
}
README_BEGIN = "<!-- paper-claims summary: written by benchmarks/paper_claims.py -->"
README_END = "<!-- end of the paper-claims summary -->"
PAPER = "Claudin & Bouchaud, the scalar arching model"

RULES = f"""How the verdicts are made. These rules were written before the campaigns of this report ran
(they replace those of the earlier report, whose finite-distance verdicts a reader of the paper
could not accept); the three analysis details settled after a first look at the new campaigns are
listed at the end, with why. No fit range, window or tolerance was moved.

- Every value is quoted as value ± stat ± syst. The statistical error comes from the samples
  (jackknife over groups of silos or runs, or a fit's covariance); the systematic error is what an
  analysis choice the law does not fix is worth (the correction form of an extrapolation, a fit
  window, the estimator of α_c, the definition of λ), each stated where it is made. The total error
  is σ = √(stat² + syst²); a value agrees with a law when it lies within {SIGMAS:g} σ of it. Where the
  measurement makes no analysis choice (a probability or a count read off the runs: P10, P11, P12,
  P15 at each L, P16, P17), its systematic error is 0, and the report says so by printing it.
- **holds**: the statement is true at every case measured, within {SIGMAS:g} σ.
- **holds asymptotically**: a law about a limit (large L, α → α_c, long τ) whose finite-distance
  values approach it, and whose extrapolation to the limit agrees with it within {SIGMAS:g} σ.
- **holds only where ...**: true in the cases named, and false (beyond {SIGMAS:g} σ) in the others.
- **contradicted**: false beyond {SIGMAS:g} σ in every case, or the extrapolation to the limit
  disagrees with the law beyond {SIGMAS:g} σ.
- **undecided**: the total error is too large to tell ({SIGMAS:g} σ above {100 * RESOLUTION:g} % of the
  law's own number, or of the scale named for a law whose number is 0), an error was not measured
  (never taken as 0), or the limit cannot be extrapolated; the verdict says what would decide. A
  value beyond {SIGMAS:g} σ of the law is contradicted whatever the resolution. A bound (above or below a
  number) holds beyond {SIGMAS:g} σ on its side and is contradicted beyond {SIGMAS:g} σ on the other
  (`sam_cli.limits.bound_verdict`).
- Limits follow `sam_cli.limits` (docs/accuracy.md section 7), for extrapolations in L (`sam
  scaling` for power laws of a campaign table) and of exponents measured on shrinking windows (in α,
  or from τ_min upwards, in the window's width, with the covariance of nested samples): several
  correction forms (c/x, c/x + c₂/x², c x^-ω with ω in [0.5, 3], and each without the smallest x),
  those with a χ² p-value of at least 0.01 acceptable; the limit is the simplest acceptable form's
  with two degrees of freedom at least, its systematic error half the spread over all acceptable
  forms; no error is scaled by √(χ²/dof); a sequence with no such form, with only one acceptable
  form (no systematic error measured), or whose values do not approach monotonically over the
  points the form uses, has no limit and its verdict is undecided; a verdict that changes when the
  threshold 0.01 moves to 0.005 or 0.02 is "undecided (fragile)", with both readings.
- Statement-specific readings, fixed with the rules: the paper's "as large as 20 %, as found
  experimentally" is judged against the range its introduction gives for experiments,
  {100 * BAND[0]:g}–{100 * BAND[1]:g} %, at the largest L, the change since the L before counting as the
  systematic error of that limit (how the spread goes on with L is measured beside it): it holds where
  some arching R_c lies in that range and reaches 20 % (a larger spread elsewhere is "as large as",
  not against it; this reading replaced "every R_c in the range", which the words do not say); "not correlated" is judged by the size of the
  correlation, |ρ| < {NEGLIGIBLE:g} (a "small" effect in Cohen's convention), not by its significance, and
  against the change of R_c of the perturbation experiment, restricted to the "very small"
  changes: decades of δR_c where at most {100 * SINGLE:g} % of the perturbations rearrange the network.
- A power-law tail (P2) is judged at the largest L by Vuong's likelihood-ratio test of a power law
  against an exponential on the window the KS distance selects (Clauset, Shalizi and Newman), its
  v_min above the mean: R > {SIGMAS:g} says the tail is heavier than exponential, R < -{SIGMAS:g} that it is
  exponential; a heavier tail is a pure power law only where the bootstrap goodness of fit finds it
  plausible (p >= 0.1) and its exponent is below 6; the span of a constant local slope is measured
  beside it, and the ratio against a lognormal. The paper's sentence ("a power-law, meaning that
  extremely large values are expected") is read as "holds only where ..., as a tail heavier than exponential, not a pure
  power law" where that is what the numbers say.
- Rules settled for this report's rerun, each in its statement's module docstring before the rerun:
  P4 per window, the window of the large rearrangements the sentence is about deciding, undecided
  with both numbers where the windows disagree; P8 and P9 pooled over their cells as P7 is; P10 by
  the ratio of the conditional to the unconditional probability; P13 by the free process's
  increments (their variance's exponent in the limit of long lags, their correlation); P14 at finite
  size (the paper's "expected"), with the q-model's exact λ_L; the new P15-P17. `sam` has its own fitters
  (`sam_cli.estimators`, unit-tested on samples of known laws) rather than the `powerlaw` package,
  which needs the raw samples (`sam` keeps w(i, H) as histograms) and would add scipy to the
  dependencies the users fixed.
- Settled after the first look: (1) for P8 and P9 the code first took a fit with one correction
  term as the limit; it now follows the rule above (window exponents extrapolated to zero width)
  and keeps that fit as the systematic check (the verdicts were "undecided" either way); (2) the
  √(χ²/dof) scaling of a poor extrapolation's statistical error, added when λ's extrapolations showed
  χ²/dof up to 10³, was since replaced by refusing the forms that do not fit (above); (3) α_c of the critical laws is the drift's zero
  only: the static estimate from π is a different quantity (where fresh configurations jam), so its
  distance is shown beside the exponents but not counted as their systematic error."""


def prepare(name, quick, out):
    """The campaign of configs/paper/NAME.toml, or its reduced --quick copy
    (written to OUT/campaigns/NAME.toml, with its results under OUT)."""
    path = ROOT / "configs" / "paper" / f"{name}.toml"
    if not quick:
        return campaigns.load_campaign(path)
    data = specs.read_toml(path)
    base = data["base"] if isinstance(data["base"], dict) else specs.read_toml(path.parent / data["base"])
    overrides, grid = QUICK[name]
    data["base"] = specs.apply_overrides(base, overrides)
    data["grid"].update(grid)
    data["output"] = {"dir": str(out / "results" / name)}
    copy = out / "campaigns" / f"{name}.toml"
    copy.parent.mkdir(parents=True, exist_ok=True)
    copy.write_text(f"# --quick copy of configs/paper/{name}.toml, written by benchmarks/paper_claims.py\n"
                    + tomli_w.dumps(data))
    return campaigns.load_campaign(copy)


SUMMARIES_ONLY = {"critical_deep", "critical_third"}  # campaigns whose statements use the points' summaries alone (their return
# times, tens of millions a file, are not read: all of them would not fit in memory)


def run_campaign(plan):
    """Run the points not done yet (sam.campaign_run); return [(point, summary, data)] in point order and their
    wall time (data empty for the campaigns of SUMMARIES_ONLY)."""
    began = [time.perf_counter()]

    def notify(point, what):
        if what != "already done":
            print(f"  {plan.source.stem} point {point.index} ({point.label}): {time.perf_counter() - began[0]:.1f} s", flush=True)
        began[0] = time.perf_counter()

    api.campaign_run(plan, notify=notify)
    rows = []
    for point in plan.points:
        if plan.source.stem in SUMMARIES_ONLY:
            root, summary, _ = store.read_info(point.path)
            rows.append((point, summary, {}, root["wall_seconds"]))
            continue
        root, summary, datasets = store.read_results(point.path)
        rows.append((point, summary, {name: ds.data for name, ds in datasets.items()}, root["wall_seconds"]))
    return [row[:3] for row in rows], sum(row[3] for row in rows)


def encode(value):
    """A measurement as JSON's values, losslessly: tuples, dicts with keys that are not strings, NumPy
    arrays and scalars, NaN and infinities, and sam_cli.limits.Limit (its record) are tagged (keys that
    start with '__'); `decode` reverses it."""
    if isinstance(value, Limit):
        return {"__limit__": encode(value.record())}
    if isinstance(value, np.ndarray):
        return {"__array__": encode(value.tolist()), "__dtype__": str(value.dtype)}
    if isinstance(value, np.generic):
        return encode(value.item())
    if isinstance(value, float):
        return value if math.isfinite(value) else {"__float__": repr(value)}
    if isinstance(value, tuple):
        return {"__tuple__": [encode(v) for v in value]}
    if isinstance(value, list):
        return [encode(v) for v in value]
    if isinstance(value, dict):
        if all(isinstance(k, str) and not k.startswith("__") for k in value):
            return {k: encode(v) for k, v in value.items()}
        return {"__pairs__": [[encode(k), encode(v)] for k, v in value.items()]}
    if value is None or isinstance(value, (bool, int, str)):
        return value
    raise TypeError(f"a measurement holds {type(value).__name__}: not a number, a label or a container of them")


def decode(value):
    """The measurement `encode` wrote."""
    if isinstance(value, list):
        return [decode(v) for v in value]
    if not isinstance(value, dict):
        return value
    if "__limit__" in value:
        return Limit.of_record(decode(value["__limit__"]))
    if "__array__" in value:
        return np.array(decode(value["__array__"]), dtype=value["__dtype__"])
    if "__float__" in value:
        return float(value["__float__"])
    if "__tuple__" in value:
        return tuple(decode(v) for v in value["__tuple__"])
    if "__pairs__" in value:
        return {_key(decode(k)): decode(v) for k, v in value["__pairs__"]}
    return {k: decode(v) for k, v in value.items()}


def _key(k):
    return tuple(_key(v) for v in k) if isinstance(k, (list, tuple)) else k


def shared(fn):
    """fn, computed once for the same arguments (by identity) while they live: measurements several
    statements share (the phase scan's cells, the silo points' Janssen fits)."""
    last = {}

    def once(*args):
        key = tuple(id(a) for a in args)
        if key not in last:
            last.clear()
            last[key] = (args, fn(*args))  # the arguments kept alive, so that their ids stay theirs
        return last[key][1]

    return once


def value_of(point, key):
    return point.overrides.get(key, specs.spec_dict(point.spec)[key.split(".")[0]].get(key.split(".")[1]))


def pm(value, err):
    """value ± err with the digits the error supports (sam_cli.formatting)."""
    if not np.isfinite(value):
        return "n/a"
    if not (np.isfinite(err) and err > 0):
        return f"{value:.3g}"
    return " ± ".join(with_error(value, err))


def pm2(value, stat, syst):
    """value ± stat ± syst, the digits set by the larger error; an error that was not measured (NaN) is
    printed as such, never as 0."""
    if not np.isfinite(value):
        return "n/a"
    finite = [e for e in (stat, syst) if np.isfinite(e)]
    big = max(finite + [0.0])
    if big <= 0:
        return f"{value:.4g}" + "".join(" ± n/a" for e in (stat, syst) if not np.isfinite(e))
    digits = max(0, 1 - int(math.floor(math.log10(big))))
    return " ± ".join([f"{value:.{digits}f}"] + [f"{e:.{digits}f}" if np.isfinite(e) else "n/a" for e in (stat, syst)])


def asymptotic_verdict(finite, found, target, decide, extra=None):
    """sam_cli.limits.verdict_of on a law about a limit (the Limit `found`, tested
    for its threshold), with what would decide where it is undecided. `finite`:
    [(value, error)] in the order of approach; `extra(reading)`: a systematic
    error added to the limit's (verdict_of)."""
    word = verdict_of(found, target, finite, extra=extra) if found is not None else "undecided: no limit"
    return f"{word}; {decide}" if word.startswith("undecided") else word


def extrapolate(x, values, errors, nested=False):
    """(limit, stat, syst, chi^2/dof, c, Limit) of the values at x by sam_cli.limits
    (c and chi^2/dof of the best acceptable form; NaN where not converged)."""
    keep = [k for k in range(len(x)) if np.isfinite(values[k]) and np.isfinite(errors[k]) and errors[k] > 0]
    xs, vs, es = [float(x[k]) for k in keep], [float(values[k]) for k in keep], [float(errors[k]) for k in keep]
    found = limit(xs, vs, nested_covariance(es) if nested else independent_covariance(es))
    best = next((f for f in found.fits if f.form == found.best), None)
    if best is None or not found.converged:
        return np.nan, np.nan, np.nan, np.nan, np.nan, found
    return found.value, found.stat, found.syst, best.chi2 / best.dof, best.coefficients[1], found


def table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def ranges(values, flags):
    """The values whose flag is set, consecutive grid values joined: '0.1-0.4, 0.7'."""
    runs, current = [], []
    for v, f in zip(values, flags):
        if f:
            current.append(v)
        elif current:
            runs.append(current)
            current = []
    if current:
        runs.append(current)
    return ", ".join(f"{r[0]:g}" if len(r) == 1 else f"{r[0]:g}–{r[-1]:g}" for r in runs)


def finite(v):
    return v if np.isfinite(v) else None


@dataclass
class Claim:
    id: str
    paper_statement: str | None  # in the report's words; None for the checks beyond the paper
    paper_location: str
    title: str
    quantity: str
    value: float
    stat_err: float
    syst_err: float
    reference_value: float | None
    verdict: str
    campaigns: list
    figure: str
    caption: str
    details: str
    appendix: str = ""
    shown: str = ""  # the value column of the summary where value ± stat ± syst needs words

    def word(self):
        return verdict_word(self.verdict)

    def record(self):
        out = {k: v for k, v in asdict(self).items() if k in JSON_KEYS}
        for k in ("value", "stat_err", "syst_err", "reference_value"):
            out[k] = finite(float(out[k])) if out[k] is not None else None
        out["verdict"] = self.word()
        out["verdict_detail"] = self.verdict
        return out


JSON_KEYS = ("id", "paper_statement", "paper_location", "quantity", "value", "stat_err", "syst_err",
             "reference_value", "verdict", "campaigns")

TAIL_BOOTSTRAP = (100, 20)  # synthetic histograms of the tails' goodness of fit: the report, its --quick variant


class Report:
    def __init__(self, figures, plt):
        self.figures, self.plt, self.claims = figures, plt, []
        self.network = None  # (figure name, L, R_c) of the stress-path network

    def add(self, claim):
        self.claims.append(claim)

    def save(self, fig, name):
        save_figures([(name, fig)], self.figures, None)
        return name


def grid_of(rows, key):
    return sorted({float(value_of(p, key)) for p, _, _ in rows})


def scaling_by(plan, y, by):
    """`sam scaling` of the campaign's table (y against lattice.L, per value of
    `by`): {group value: (local L, local e, errors, e_inf, stat, syst, chi2/dof,
    Limit)}, the Limit (sam_cli.limits, with its readings at the thresholds of
    P_MIN_RANGE) from the same analysis of the group's points (finite_size.scale)."""
    gathered = api.campaign_gather(plan)
    result = api.scaling(gathered, "lattice.L", y, by)
    d = result.data
    groups = d[f"scaling/{by or 'group'}"]
    names = list(d["scaling/forms/name"])
    column = {k: np.asarray(gathered.data[f"campaign/{k}"], dtype=float) for k in ("lattice.L", y, f"{y}_err")}
    of_group = np.asarray(gathered.data[f"campaign/{by}"], dtype=float) if by else np.zeros(column["lattice.L"].size)
    out = {}
    for k, g in enumerate(groups):
        ok = np.isfinite(d["scaling/local_x"][k])
        best = names.index(d["scaling/best_form"][k]) if d["scaling/best_form"][k] in names else None
        chi2_dof = (d["scaling/forms/chi2"][k][best] / d["scaling/forms/dof"][k][best]) if best is not None else np.nan
        mine = of_group == float(g)
        found = scale(*(column[c][mine].tolist() for c in ("lattice.L", y, f"{y}_err")))["limit"]
        out[float(g)] = (d["scaling/local_x"][k][ok], d["scaling/local_exponent"][k][ok],
                         d["scaling/local_exponent_err"][k][ok], float(d["scaling/exponent_asymptotic"][k]),
                         float(d["scaling/exponent_asymptotic_err"][k]), float(d["scaling/exponent_asymptotic_syst"][k]),
                         float(chi2_dof), found)
    return out


def local_text(fit):
    at, e, err = fit[:3]
    return ", ".join(f"{a:.3g}: {pm(v, s)}" for a, v, s in zip(at, e, err))
