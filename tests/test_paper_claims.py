"""The claims report (benchmarks/paper_claims.py): its --quick variant runs
the real campaigns in a real process and writes every statement, figure and
JSON record; the README's summary is made from the shipped report's JSON."""

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from sam_cli import store
from sam_cli.formatting import with_error

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from benchmarks.claims import STATEMENTS  # noqa: E402  (the registry of the report's statements)

IDS = [s.id for s in STATEMENTS]
FIGURES = sorted({s.figure for s in STATEMENTS} | {"network"})
WORDS = ("holds", "holds asymptotically", "holds only where", "contradicted", "undecided")
KEYS = {"id", "paper_statement", "paper_location", "quantity", "value", "stat_err", "syst_err", "reference_value",
        "verdict", "campaigns"}


def judged(statement, rows, plans=None):
    """A statement's record measured from rows ({campaign: rows}), written to JSON and read back as the
    report reads its measurement file, and its words judged from that alone."""
    from benchmarks.claims import GROUPS, STATEMENTS
    from benchmarks.claims.common import decode, encode

    s = next(s for s in STATEMENTS if s.id == statement)
    record = decode(json.loads(json.dumps(encode(GROUPS[s.group].measure(rows, plans or {}, False)))))
    return record, s.judge(record)


def no_nan_or_inf(text):
    """The words nan and inf nowhere in a report's text: a number the report could not give is said in
    words ("n/a", "none", why), never printed raw."""
    found = re.findall(r".{0,40}(?<![\w-])(?:nan|inf)(?![\w-]).{0,20}", text, flags=re.IGNORECASE)
    assert not found, found[:5]


def summary_rows(text):
    block = text.split("## Summary", 1)[1].split("\n## ", 1)[0]
    return [line.split(" | ") for line in block.splitlines() if re.match(r"\| [PB]\d", line)]


def check_records(records, ids=IDS):
    assert [r["id"] for r in records] == ids
    for r in records:
        assert KEYS <= set(r), r["id"]
        assert r["verdict"] in WORDS, r
        assert r["verdict_detail"].startswith(r["verdict"]), r
        assert (r["paper_statement"] is None) == r["id"].startswith("B"), r["id"]
        assert r["paper_location"] and r["campaigns"], r["id"]
    refs = {r["id"]: r["reference_value"] for r in records}
    expected = {"P4": 1, "P7": 1.5, "P8": 1, "P9": 1, "B3": 2, "P14": 1}
    assert all(refs[k] == v for k, v in expected.items() if k in ids)


@pytest.mark.slow
def test_quick_report_has_a_verdict_a_figure_and_a_record_for_every_statement(tmp_path):
    readme = (ROOT / "README.md").read_text()
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "paper_claims.py"), "--quick", "--out", str(tmp_path)],
                          capture_output=True, text=True, cwd=tmp_path, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    text = (tmp_path / "paper-claims.md").read_text()
    rows = summary_rows(text)
    assert [r[0].strip("| ") for r in rows] == IDS
    for row in rows:
        assert row[6].strip("*").startswith(WORDS), row
    for name in FIGURES:
        assert (tmp_path / "paper-claims" / f"{name}.png").stat().st_size > 1000, name
        assert f"(paper-claims/{name}.png)" in text
    check_records(json.loads((tmp_path / "paper-claims.json").read_text()))
    # the numbers are the campaigns' own: P1's appendix cells are the points' W_relstd
    _, summary, _ = store.read_results(tmp_path / "results" / "silo_rc_L" / "point-000.h5")
    assert " ± ".join(with_error(summary["W_relstd"], summary["W_relstd_err"])) in text
    assert "A --quick report" in text
    no_nan_or_inf(text)
    assert (ROOT / "README.md").read_text() == readme  # --quick leaves the README alone
    # judged and drawn again from the measurement file alone: the same report, no campaign read
    measurements = tmp_path / "paper-claims-measurements.json"
    provenance = json.loads(measurements.read_text())["provenance"]
    assert provenance["step"] == "measure" and provenance["points"]["silo_rc_L"][0]["sha256"]
    assert f"`OUT/paper-claims-measurements.json` alone" in text
    for point in (tmp_path / "results").rglob("*.h5"):
        point.unlink()
    again = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "paper_claims.py"), "--judge", str(measurements)],
                           capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert again.returncode == 0, again.stderr[-3000:]
    redone = (tmp_path / "paper-claims.md").read_text()
    assert re.sub(r"took [0-9.]+ min", "", redone) == re.sub(r"took [0-9.]+ min", "", text)


def test_readme_summary_is_made_from_the_shipped_records():
    from benchmarks.claims.write import README_BEGIN, README_END, summary_table

    records = json.loads((ROOT / "docs" / "paper-claims.json").read_text())
    check_records(records)  # every statement of the registry, in the one shipped report
    readme = (ROOT / "README.md").read_text()
    block = readme.split(README_BEGIN, 1)[1].split(README_END, 1)[0].strip()
    assert block == summary_table(records, "docs/").strip()
    report = (ROOT / "docs" / "paper-claims.md").read_text()
    assert summary_table(records) in report
    assert "A --quick report" not in report
    no_nan_or_inf(report)
    for block in report.split("\n\n"):  # every table row has its header's cells (no stray '|' in a cell)
        rows = [line for line in block.splitlines() if line.startswith("|")]
        assert all(row.count("|") == rows[0].count("|") for row in rows), rows[0]
    for link in re.findall(r"\]\((docs/paper-claims/[^)]+)\)", block):
        assert (ROOT / link).is_file(), link


def test_drift_zero_recovers_a_known_zero_within_its_error():
    """P8, P9 take alpha_c from the drift's zero (benchmarks/claims/critical.py): on drifts drawn about a
    known straight line (the campaign's distances, its error sizes) the zero lies within 4 of its errors
    every time, within 2 in about 95 % of draws, and the parabola's distance (syst) is small against stat."""
    import numpy as np

    from benchmarks.claims.critical import drift_zero

    a_c, slope = 0.8568, 2.7
    d = np.geomspace(0.1, 0.0015, 13)
    alphas = np.sort(np.r_[a_c - d, a_c + d])
    err = 0.0027 * np.sqrt(1.6e6 / (32 * np.maximum(1e5, 13 / np.abs(alphas - a_c) ** 2)))
    rng = np.random.default_rng(5)
    pulls = []
    for _ in range(400):
        drift = slope * (alphas - a_c) + err * rng.standard_normal(alphas.size)
        zero, stat, syst, fitted, p_line = drift_zero(alphas, drift, err)
        assert abs(fitted - slope) < 4 * 0.3 * slope and 0 <= p_line <= 1
        pulls.append((zero - a_c) / stat)
    pulls = np.abs(pulls)
    assert pulls.max() < 4.5
    assert 0.91 < np.mean(pulls < 2) < 0.99
    assert np.isnan(drift_zero(alphas, slope * (alphas + 1), err)[0])  # no sign change: no zero


def _janssen_points(lengths, Ls, Rcs=(0.5, 1.0)):
    """Campaign rows (point, summary, data) of silos whose mean profile is exactly Janssen's with the
    lengths lengths[(dimension, R_c)](L), a relative error of 1e-3 on lambda, deep enough to saturate."""
    import math
    from types import SimpleNamespace

    import numpy as np

    from sam_cli import spec as specs

    spec = specs.resolve(specs.validate(dict(kind="silo", seed=1, lattice=dict(L=4, H=10)), "test"))
    rows = []
    for dim in (2, 3):
        for r in Rcs:
            for L in Ls:
                lam = lengths[(dim, r)](L)
                n = np.arange(int(12 * lam) + 2)
                profile = 100.0 * (1 - np.exp(-(n + 1) / lam))
                summary = dict(**{"lambda": lam, "lambda_err": 1e-3 * lam}, W_sat=100.0, W_relstd=0.1,
                               W_relstd_err=0.001, absorbed_mean=50.0, n_grains=100, w_bottom_tail_exponent=math.nan,
                               w_bottom_tail_exponent_err=math.nan, n_silos=1000)
                point = SimpleNamespace(overrides={"lattice.dimension": dim, "arching.R_c": r, "lattice.L": L}, spec=spec)
                rows.append((point, summary, {"silo/profile_mean": profile}))
    return rows


@pytest.mark.parametrize("arching_3d, rho, word", [(0.3, 0.6, "contradicted"), (0.625, 1.25, "holds at L = 8–128")])
def test_the_dimension_statement_recomputes_rho_and_judges_it(arching_3d, rho, word):
    """P14 (benchmarks/claims/dimension.py) on points of known lengths. The rule: rho = 2 lambda_3D /
    lambda_2D (A_2D / A_3D with the q-model's exact lambda_L, lambda_L(3D) = lambda_L(2D) / 2) at every L,
    its error from the two lengths' (1e-3 each), its systematic error the change with the 1 - 1/e
    crossing's lengths, judged against 1 point by point (above beyond 4 sigma: holds; below: contradicted).
    The old reading beside it: A from the R_c = 1 points and rho's limit in L. The 3D length carries a
    small correction (1 + 0.01/L), so that rho approaches its limit and the correction forms' spread is
    measured (a sequence that is exactly constant has none, and no limit)."""
    import math

    Ls = [8, 16, 32, 64, 128]
    lengths = {(2, 1.0): lambda L: 2.0 * L * L, (3, 1.0): lambda L: 1.0 * L * L,
               (2, 0.5): lambda L: 1.0 * L, (3, 0.5): lambda L: arching_3d * L * (1 + 0.01 / L)}
    m, words = judged("P14", {"dimension": _janssen_points(lengths, Ls), "dimension_sweep": []})
    for L, (value, err, syst) in zip(Ls, m["primary"][0.5]):
        assert value == pytest.approx(2 * arching_3d * (1 + 0.01 / L), rel=1e-12)
        assert err == pytest.approx(value * math.sqrt(2) * 1e-3, rel=1e-9) and syst < 0.05 * value
    assert words["word"].startswith(word)
    for L, (value, err) in zip(Ls, m["rho"][0.5]):  # the old reading: A from the R_c = 1 points
        expected = (2.0 * L * L / L) / (L * L / (arching_3d * L * (1 + 0.01 / L)))
        assert value == pytest.approx(expected, rel=1e-12) and value == pytest.approx(rho, rel=0.01)
        assert err == pytest.approx(value * 2e-3, rel=1e-9)  # four independent relative errors of 1e-3
    value, stat, syst, converged = m["limits"][0.5][:4]
    assert converged and value == pytest.approx(rho, rel=1e-4) and math.isfinite(syst) and syst > 0
    assert words["old"][0.5] == word.split(" at")[0]


def test_the_dimension_statement_gives_lambda_over_L_and_its_exponent():
    """P14's table of lambda / L and of d ln lambda / d ln L between the two largest L, on points whose
    lengths grow as known powers of L (2D: lambda = L, exponent 1; 3D: lambda = 0.3 L^0.8)."""
    from benchmarks.claims.dimension import measure_dimension

    Ls = [4, 8, 16, 32]
    lengths = {(2, 1.0): lambda L: 2.0 * L * L, (3, 1.0): lambda L: 1.0 * L * L,
               (2, 0.5): lambda L: 1.0 * L, (3, 0.5): lambda L: 0.3 * L**0.8}
    rows = measure_dimension({"dimension": _janssen_points(lengths, Ls)})["scaling_rows"]
    assert [row[:2] for row in rows] == [["2D", "0.5"], ["3D", "0.5"]]
    assert rows[0][2:-1] == ["1.000"] * len(Ls)
    assert rows[1][2:-1] == [f"{0.3 * L**-0.2:.3f}" for L in Ls]
    # the exponent's error: two relative errors of 1e-3 over ln 2
    assert rows[0][-1].startswith("1.0000 ± 0.0020") and rows[1][-1].startswith("0.8000 ± 0.0020")


def _piston_spec(**piston):
    from sam_cli import spec as specs

    return specs.resolve(specs.validate(dict(kind="stickslip", seed=1, lattice=dict(L=4, b=1.0), arching=dict(R_c=0.5),
                                             piston=dict(n_fresh=1000, **piston)), "test"))


def test_the_jamming_statement_reads_essential_as_necessary():
    """P16 (benchmarks/claims/phases.py) on points of known jam probabilities: no jam at alpha = 0 and
    pi above 0 at the largest alpha: holds; one jammed configuration of 1000 at alpha = 0: contradicted;
    the local exponents of pi ~ alpha^2 are 2."""
    from types import SimpleNamespace

    spec = _piston_spec()

    def rows(pi_at_zero):
        pis = {0.0: pi_at_zero, 0.1: 0.01, 0.2: 0.04, 0.4: 0.16}
        return [(SimpleNamespace(overrides={"piston.alpha": a}, spec=spec), dict(pi=p, pi_err=max(p, 1e-3) * 0.05), {})
                for a, p in pis.items()]

    m, words = judged("P16", {"jamming": rows(0.0)})
    assert words["word"] == "holds" and m["jammed_at_zero"] == 0
    assert [e for _, e, _ in m["local"]] == pytest.approx([2.0, 2.0], rel=1e-12)
    assert judged("P16", {"jamming": rows(0.001)})[1]["word"].startswith("contradicted: 1 of 1000")


def test_the_rearrangement_statement_judges_every_l_and_the_limit():
    """P15 (benchmarks/claims/sweep.py) on synthetic perturbation experiments: P(rearrangement) in
    [1e-3, 1e-2) at five L; 0.9 - 0.4 / L with small errors: above 1/2 at every L and in the limit
    (holds); 0.3 everywhere: contradicted."""
    from types import SimpleNamespace

    from sam_cli import spec as specs

    edges = np.array([1e-8, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2])
    spec = specs.resolve(specs.validate(dict(kind="silo", seed=1, lattice=dict(L=4, H=10)), "test"))

    def rows(p_of_L):
        out = []
        for L in (10, 20, 40, 80, 160):
            prob = np.full(6, 0.01)
            prob[5] = p_of_L(L)
            out.append((SimpleNamespace(overrides={"lattice.L": L}, spec=spec), {},
                        {"perturb/decade_edges": edges, "perturb/probability": prob,
                         "perturb/probability_err": np.full(6, 0.002)}))
        return out

    m, words = judged("P15", {"sweep_L": rows(lambda L: 0.9 - 0.4 / L + 0.001 * math.sin(L))})
    assert words["word"] == "holds" and m["limit"][0] == pytest.approx(0.9, abs=0.01)
    assert judged("P15", {"sweep_L": rows(lambda L: 0.3 + 0.001 * math.sin(L))})[1]["word"] == "contradicted"
    assert all(w == "contradicted" for w in judged("P15", {"sweep_L": rows(lambda L: 0.3)})[1]["at"].values())


def test_the_stress_path_share_of_a_hand_made_field():
    """P17's share of the load on the heaviest 5 % of links, on fields built by hand (8 rows of 42
    columns, walls left out: the lower half holds 4 x 40 grains, 320 links): equal loads give 5 %; one
    grain of load 100 sending it all down one link, beside 159 grains of load 1 split in halves, gives
    (100 + 15 x 0.5) / 259."""
    from benchmarks.claims.silo import heavy_share

    w = np.ones((8, 42))
    q = np.full((8, 42), 0.5)
    assert heavy_share(w, q) == pytest.approx(0.05, rel=1e-12)
    w[5, 7], q[5, 7] = 100.0, 1.0
    assert heavy_share(w, q) == pytest.approx(107.5 / 259, rel=1e-12)


def _walk_rows(persistence, runs=64, steps=20000, seed=3):
    """Traces of a walk reflected at F = 0 (a step there is +1, as a stick at F = 0 is), its steps +-1 from
    a two-state chain that keeps its direction with probability `persistence` (correlation time
    1 / (1 - persistence) steps), with a slight downward bias."""
    from types import SimpleNamespace

    rng = np.random.default_rng(seed)
    keep = rng.random((runs, steps)) < persistence
    fresh = np.where(rng.random((runs, steps)) < 0.499, 1.0, -1.0)
    F = np.zeros((runs, steps + 1))
    step = np.ones(runs)
    for t in range(steps):
        step = np.where(keep[:, t], step, fresh[:, t])
        F[:, t + 1] = np.where(F[:, t] == 0, 1.0, F[:, t] + step)
    spec = _piston_spec(p=0.1, alpha=0.95)
    return [(SimpleNamespace(overrides={"piston.alpha": 0.95, "lattice.b": 1.0, "piston.p": 0.1}, spec=spec), {},
             {"traces/F": F})]


@pytest.mark.slow
def test_the_random_walk_statement_on_walks_of_known_correlation():
    """P13 (benchmarks/claims/critical.py) on synthetic traces: a reflected walk whose steps are
    correlated over 10 of them is a random walk in the limit of long lags (the local exponents of its
    free increments' variance extrapolate to 1, two steps a 200th of the run apart are uncorrelated);
    one whose steps keep their direction over 2000 of them is not (their correlation at that lag is
    far from 0)."""
    walk, words = judged("P13", {"traces": _walk_rows(0.9), "critical_deep": []})
    assert words["word"].startswith("holds"), words
    assert abs(walk["limit"][0] - 1.0) < 4 * math.hypot(*walk["limit"][1:])
    words = judged("P13", {"traces": _walk_rows(0.9995), "critical_deep": []})[1]
    assert words["free steps uncorrelated"] == "contradicted" and not words["word"].startswith("holds"), words



def test_a_measurement_survives_its_json_exactly():
    """benchmarks.claims.common.encode / decode: tuples, tuple-keyed dicts, arrays, NaN and infinities, and
    a sam_cli.limits.Limit (with its readings) come back as they were, and a verdict on the Limit read
    back is the verdict on the original; a value of another kind is refused."""
    from benchmarks.claims.common import decode, encode
    from sam_cli import limits

    found = limits.limit([14.1, 28.3, 56.6, 113, 226], [0.9152, 0.9551, 0.9812, 1.0086, 1.0095],
                         limits.independent_covariance([0.003] * 5))
    record = {"a": (1.0, float("nan"), -float("inf")), "cells": {(0.3, 10.0): np.arange(3.0), (0.5, 20.0): [None, True]},
              "limit": found, "labels": np.array(["x", "y"], dtype=object), "n": np.int64(7)}
    back = decode(json.loads(json.dumps(encode(record), allow_nan=False)))
    assert back["a"][0] == 1.0 and math.isnan(back["a"][1]) and back["a"][2] == -math.inf
    assert list(back["cells"]) == [(0.3, 10.0), (0.5, 20.0)] and back["cells"][(0.3, 10.0)].tolist() == [0.0, 1.0, 2.0]
    assert back["labels"].tolist() == ["x", "y"] and back["n"] == 7
    assert limits.verdict_of(back["limit"], 1.0) == limits.verdict_of(found, 1.0)
    assert "fragile" in limits.verdict_of(back["limit"], 1.0)
    with pytest.raises(TypeError):
        encode({"x": object()})


def _statement(ident):
    from benchmarks.claims import STATEMENTS

    return next(s for s in STATEMENTS if s.id == ident)


def _limit_of(values, noise=0.003, at=(14.1, 28.3, 56.6, 113.0, 226.0)):
    from sam_cli import limits

    return limits.limit(list(at), list(values), limits.independent_covariance([noise] * len(values)))


def test_the_tail_rule_reads_heavier_than_exponential_apart_from_a_pure_power_law():
    """P2's judge on synthetic records: at the largest L a tail favoured over an exponential (R > 4) whose
    goodness of fit refuses it is 'heavier than exponential, not a pure power law'; exponential tails
    everywhere: contradicted; a plausible one: holds only where."""
    def record(R, plausible):
        Rcs, Ls = [0.5, 0.8], [40.0, 80.0]
        tails = {(r, L): dict(status="ok", lr_normalised=R[r], plausible=plausible, gamma=2.5, gamma_err=0.01,
                              gamma_syst=0.05, gof_p=0.5 if plausible else 0.0) for r in Rcs for L in Ls}
        return dict(Rcs=Rcs, Ls=Ls, big=80.0, arching=Rcs, tails=tails, span={k: 1.0 for k in tails},
                    star={L: (0.8, 0.03) for L in Ls})

    judge = _statement("P2").judge
    heavy = judge(record({0.5: -30.0, 0.8: 50.0}, False))["word"]
    assert heavy.startswith("holds only where R_c = 0.8 as a tail heavier than exponential, not a pure power law")
    assert judge(record({0.5: -30.0, 0.8: -10.0}, False))["word"].startswith("contradicted")
    assert judge(record({0.5: -30.0, 0.8: 50.0}, True))["word"].startswith("holds only where R_c = 0.8 (a plausible")


def test_the_delta_rule_decides_by_window_and_says_both_where_they_disagree():
    """P4's judge on synthetic records: both windows' exponents approaching 1: holds asymptotically; the
    large-rearrangement window at 1 and the small one at 0.7: undecided, with both numbers."""
    from benchmarks.claims.common import extrapolate
    from benchmarks.claims.sweep import WINDOWS_DELTA

    Ls = [10.0, 20.0, 40.0, 80.0, 160.0]

    def record(low_limit):
        fits = {WINDOWS_DELTA[0]: [(1.0 - 0.9 / L, 0.003) for L in Ls],
                WINDOWS_DELTA[1]: [(low_limit - 0.9 / L, 0.003) for L in Ls]}
        limits = {w: extrapolate(Ls, [v for v, _ in f], [e for _, e in f]) for w, f in fits.items()}
        return dict(Ls=Ls, fits=fits, limits=limits, flat=[None] * 5, have=[], limit=(np.nan,) * 3,
                    flat_found=_limit_of([], at=()), steps=[0.0, 0.0], one_law=[True] * 5, curves=[], cells=[], local=[])

    judge = _statement("P4").judge
    assert judge(record(1.0))["word"] == "holds asymptotically"
    split = judge(record(0.7))["word"]
    assert split.startswith("undecided: the windows disagree: on [1e-06, 0.1) (the large rearrangements the sentence "
                            "is about) holds asymptotically") and "contradicted" in split


def test_the_avalanche_rule_judges_the_ratio_of_the_conditional_to_the_unconditional():
    """P10's judge: a conditional of 0.99 against an unconditional of 0.49 (ratio 2.0 ± 0.05) holds; a
    conditional of 0.99 against 0.98 (ratio 1.01 ± 0.01) is not shown to exceed independence."""
    judge = _statement("P10").judge
    rec = dict(Rcs=[0.3], found={0.3: (0.99, 0.002, 0.49, None, 2.02, 0.05, 0.01)})
    assert judge(rec)["word"] == "holds"
    rec = dict(Rcs=[0.3], found={0.3: (0.99, 0.002, 0.98, None, 1.01, 0.01, 0.005)})
    assert judge(rec)["word"].startswith("undecided")


def test_the_mean_laws_are_pooled_over_their_cells():
    """P8's judge pools the cells' converged limits (weights 1/stat^2, systematic errors fully correlated)
    and judges the pooled value: two cells at 0.99 and 1.01 with small errors hold together."""
    cells = []
    for key, e_inf in (((0.75, 0.1), 0.99), ((0.875, 0.1), 1.01)):
        found = _limit_of([e_inf - 0.3 / w for w in (14.1, 28.3, 56.6, 113.0, 226.0)], noise=0.002)
        cells.append(dict(key=key, found=found, limit=(found.value, found.stat, found.syst), corrected=(found.value, 0.01),
                          windows=[(w, found.value, 0.01) for w in (0.1, 0.05)]))
    words = _statement("P8").judge({"P8": dict(cells=cells)})
    assert words["used"] == 2 and words["pooled"][0] == pytest.approx(1.0, abs=0.01)
    assert words["word"].startswith("holds"), words
    # a cell whose limit holds at P_MIN = 0.01 and is contradicted at 0.02 (test_limits' fragile sequence):
    # the pooled verdict is tested at the thresholds too
    fragile = _limit_of([0.9152, 0.9551, 0.9812, 1.0086, 1.0095])
    cell = dict(key=(0.75, 0.1), found=fragile, limit=(fragile.value, fragile.stat, fragile.syst), corrected=(fragile.value, 0.0),
                windows=[(0.1, fragile.value, 0.01)])
    assert _statement("P8").judge({"P8": dict(cells=[cell])})["word"].startswith("undecided (fragile): holds at P_MIN = 0.01")
