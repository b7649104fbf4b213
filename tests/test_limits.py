"""sam_cli.limits: limits of sequences and the verdicts on laws about them (docs/accuracy.md section 7)."""

import math

import numpy as np
import pytest

from sam_cli import limits
from sam_cli.lattice import q_model_screening_length

L = np.array([10.0, 20.0, 40.0, 80.0, 160.0, 320.0])
AT = np.sqrt(L[:-1] * L[1:])  # where the local exponents of a campaign over L sit


def test_chi2_survival_function_against_scipy():
    stats = pytest.importorskip("scipy.stats")
    for dof in (1, 2, 3, 4, 5, 10, 37, 120):
        for chi2 in (0.0, 1e-3, 0.5, 1.0, 3.0, 10.0, 50.0, 200.0, 900.0):
            assert limits.chi2_sf(chi2, dof) == pytest.approx(stats.chi2.sf(chi2, dof), rel=1e-11, abs=1e-300)
    assert math.isnan(limits.chi2_sf(1.0, 0))


def test_exact_data_of_each_form_are_recovered_by_that_form_and_c_over_x_is_the_limit():
    """e_inf + c/x exactly: the c/x form returns e_inf to rounding, with chi^2 = 0 and p = 1, and
    is the limit (the fewest parameters); a different main form would move the limit by its bias."""
    for e_inf, c in ((1.0, -3.0), (2.0, 0.7)):
        e = (e_inf + c / AT).tolist()
        found = limits.limit(AT.tolist(), e, limits.independent_covariance([1e-3] * len(e)))
        first = found.fits[0]
        assert first.form == "c/x" and found.best == "c/x" and found.converged
        assert found.value == pytest.approx(e_inf, abs=1e-12) and first.chi2 < 1e-18 and first.p == 1.0
        assert found.stat == pytest.approx(first.err)
        omega = next(f for f in found.fits if f.form == "c x^-omega")
        assert omega.coefficients[2] == pytest.approx(1.0, abs=1e-4) and omega.e_inf == pytest.approx(e_inf, abs=1e-6)
    e = (1.5 - 0.4 / np.log(AT)).tolist()  # the log form, where the law allows it
    found = limits.limit(AT.tolist(), e, limits.independent_covariance([1e-4] * 5), log=True)
    log_fit = next(f for f in found.fits if f.form == "c/ln x")
    assert log_fit.e_inf == pytest.approx(1.5, abs=1e-12) and log_fit.acceptable
    assert not next(f for f in found.fits if f.form == "c/x").acceptable  # 1e-4 errors tell 1/ln x from 1/x


CORRECTIONS = (("1/x", lambda x: -3.0 / x, False), ("x^-1/2", lambda x: -0.3 / np.sqrt(x), False),
               ("1/ln x", lambda x: -0.3 / np.log(x), True))
NOISES = (0.001, 0.003, 0.01)


@pytest.mark.slow
def test_coverage_of_the_total_error_on_synthetic_sequences_with_known_limits():
    """e(x) = 1 + correction + Gaussian noise at the local exponents of L = 10..320, 100 seeds
    for each correction and noise level: the stated total error covers the limit at 2 sigma in
    90 to 99 % of the converged sequences pooled (measured: 861 of 895, 96.2 %), and in each case
    no less than 90 % by more than 4 binomial sigmas (measured: 1/x 100 %; x^-1/2, at the edge of
    the free exponent's range, 88-95 %; 1/ln x 89-100 %); the verdict on the true law (4 total
    errors) is never "contradicted" in more than 1 % of the sequences and fragile in at most 5 %
    (measured: 0 and 11 of 900; docs/accuracy.md section 7)."""
    rng = np.random.default_rng(7)
    pooled = [0, 0]
    words = {"contradicted": 0, "fragile": 0}
    for name, correction, log in CORRECTIONS:
        for noise in NOISES:
            covered = converged = 0
            for _ in range(100):
                e = 1.0 + correction(AT) + rng.normal(0.0, noise, AT.size)
                found = limits.limit(AT.tolist(), e.tolist(), limits.independent_covariance([noise] * AT.size), log)
                if found.converged:
                    converged += 1
                    covered += abs(found.value - 1.0) <= 2 * found.total
                said = limits.verdict_of(found, 1.0)
                words["contradicted"] += said == "contradicted"
                words["fragile"] += said.startswith("undecided (fragile)")
            assert converged >= 50, (name, noise, converged)
            assert covered / converged >= 0.90 - 4 * math.sqrt(0.9 * 0.1 / converged), (name, noise, covered, converged)
            pooled[0] += covered
            pooled[1] += converged
    assert 0.90 <= pooled[0] / pooled[1] <= 0.99, pooled
    assert words["contradicted"] <= 9 and words["fragile"] <= 45, words


def test_a_sequence_that_turns_round_or_still_drifts_has_no_limit():
    err = [0.01] * 4
    at = AT[:4].tolist()
    turning = limits.limit(at, [0.90, 0.96, 1.00, 0.94], limits.independent_covariance(err))
    assert not turning.converged and math.isnan(turning.value) and "turn round" in turning.reason
    p2 = limits.limit(at, [2.32, 2.43, 2.73, 3.03], limits.independent_covariance(err))  # P2 at R_c = 0.7
    assert not p2.converged and math.isnan(p2.value)
    steady = limits.limit(at, [2.0, 2.1, 2.2, 2.31], limits.independent_covariance([0.001] * 4), log=True)
    assert not steady.converged and "still drifting" in steady.reason
    b2 = limits.limit(at, [0.971, 0.965, 0.944, 0.925], limits.independent_covariance([0.002] * 4))
    # B2 at R_c = 0.5, falling away from 1: where it converges, its limit is not 1
    assert not limits.verdict(b2.value, b2.stat, b2.syst, 1.0, b2.converged, reason=b2.reason).startswith("holds")


def test_the_exact_q_model_lambda_extrapolates_to_two_inside_the_band():
    """docs/model.md section 7.1: lambda_L = -1 / ln cos(pi / (2L + 2)), local exponent 2 - 2/L + ...;
    with the errors of a campaign (1e-3 of each lambda) the limit 2 lies within the stated errors."""
    Ls = [10.0, 20.0, 40.0, 80.0, 160.0]
    lam = [q_model_screening_length(int(v)) for v in Ls]
    from sam_cli.finite_size import local_exponents

    at, e, cov = local_exponents(Ls, lam, [1e-3 * v for v in lam])
    found = limits.limit(at, e, cov)
    assert found.converged and abs(found.value - 2.0) <= 2 * found.total, found
    assert min(f.e_inf for f in found.fits if f.acceptable) <= 2.0 + 2 * found.stat


def test_no_error_is_scaled_and_an_unacceptable_form_does_not_set_the_spread():
    rng = np.random.default_rng(2)
    e = (1.0 - 3.0 / AT + rng.normal(0, 0.002, AT.size)).tolist()
    found = limits.limit(AT.tolist(), e, limits.independent_covariance([0.002] * 5))
    for f in found.fits:
        assert f.acceptable == (f.p >= limits.P_MIN)
    good = [f.e_inf for f in found.fits if f.acceptable] + [v for f in found.fits if f.acceptable for v in f.band]
    assert found.syst == pytest.approx((max(good) - min(good)) / 2)
    best = next(f for f in found.fits if f.form == found.best)
    assert found.stat == best.err  # the fit's own error, whatever its chi^2


def test_verdict_rules():
    v = limits.verdict
    assert v(1.0, 0.01, 0.0, 1.0, finite=[(1.0, 0.01)]) == "holds"
    assert v(1.0, 0.01, 0.0, 1.0, finite=[(0.8, 0.01), (0.95, 0.01)]) == "holds asymptotically"
    assert v(1.2, 0.01, 0.01, 1.0) == "contradicted"
    assert v(1.0, 0.1, 0.0, 1.0).startswith("undecided")  # 4 sigma = 0.4 > 0.25 of the law
    assert v(1.0, 0.01, 0.0, 1.0, converged=False, reason="still drifting").startswith("undecided: still drifting")
    assert v(1.0, 0.01, 0.07, 1.0).startswith("undecided")  # the systematic error counts
    assert v(1.05, 0.01, 0.01, 1.0) == "holds"  # within 4 total errors
    assert limits.verdict_over({"a": "holds", "b": "holds asymptotically"}) == "holds asymptotically"
    assert limits.verdict_over({"a": "holds", "b": "contradicted"}) == "holds only where a"
    assert limits.verdict_over({"a": "contradicted", "b": "contradicted"}) == "contradicted"
    assert limits.verdict_over({"a": "holds", "b": "undecided: x"}).startswith("undecided")


def test_a_value_beyond_four_total_errors_is_contradicted_whatever_the_resolution():
    """Agreement is tested before resolution: 2.0 ± 0.07 is 14 σ from 1, although 4 σ (0.28) exceeds a
    quarter of the law's number; within 4 σ, the same errors leave it undecided."""
    v = limits.verdict
    assert v(2.0, 0.07, 0.0, 1.0) == "contradicted"
    assert v(1.2, 0.07, 0.0, 1.0).startswith("undecided")
    assert v(0.5, 0.01, 0.02, 0.0, scale=1.0) == "contradicted"  # a law whose number is 0 (a correlation, a drift)
    assert v(0.03, 0.01, 0.02, 0.0, scale=1.0) == "holds"  # 4 σ = 0.089 < 0.25 of the named scale
    assert v(0.03, 0.1, 0.0, 0.0, scale=1.0).startswith("undecided: 4 σ = 0.4 exceeds 0.25 of the scale 1")
    with pytest.raises(ValueError, match="needs a scale"):
        v(0.0, 0.01, 0.0, 0.0)


def test_an_unknown_error_gives_no_verdict():
    """A NaN error is not measured, not zero: no verdict, whichever verdict function asks."""
    assert math.isnan(limits.total(0.0077, math.nan)) and not limits.agrees(0.9739, 0.0077, math.nan, 1.0)
    assert limits.verdict(0.9739, 0.0077, math.nan, 1.0) == "undecided: the systematic error was not measured"
    assert limits.verdict(0.9739, math.nan, 0.0, 1.0) == "undecided: the statistical error was not measured"
    assert limits.bound_verdict(3.0, 0.01, math.nan, 1.0, "above") == "undecided: the systematic error was not measured"


def _limit(e, noise):
    at = AT[:len(e)].tolist()
    return limits.limit(at, e, limits.independent_covariance([noise] * len(e)))


def test_one_acceptable_form_measures_no_systematic_error():
    """A sequence where c/x alone is acceptable (found by a search on synthetic sequences; the first
    version gave it the limit 1.023 with a systematic error of 0): no limit."""
    found = _limit([0.7635, 0.8999, 0.9336, 1.007], 0.01)
    assert [f.form for f in found.fits if f.acceptable] == ["c/x"]
    assert not found.converged and math.isnan(found.syst) and "only one form is acceptable" in found.reason
    assert limits.verdict(found.value, found.stat, found.syst, 1.0, found.converged, reason=found.reason).startswith(
        "undecided: only one form")


def test_the_approach_is_tested_over_every_value_the_form_uses_and_the_form_needs_two_dof():
    """B2 at R_c = 0.9 of the report (local exponents of λ ~ L^e, their errors as independent): the first
    version tested only the last three values and accepted a three-parameter form with one degree of
    freedom (0.974 ± 0.007, syst 0); the values it uses fall, then rise: no limit."""
    b2 = _limit([0.882, 0.849, 0.827, 0.866, 0.923], 0.005)
    assert not b2.converged and "turn round" in b2.reason and "values 2-4" in b2.reason
    best_one_dof = _limit([0.8937, 0.9735, 0.9581, 0.9972], 0.01)  # acceptable: one form of one dof
    assert [(f.form, f.dof) for f in best_one_dof.fits if f.acceptable] == [("c/x (without the smallest x)", 1)]
    assert not best_one_dof.converged and "2 degrees of freedom" in best_one_dof.reason


def test_a_verdict_that_moves_with_the_threshold_is_fragile():
    """A synthetic sequence whose verdict at P_MIN = 0.01 is 'holds' and at 0.02 'contradicted' (the
    form c x^-omega stops being acceptable there and the spread shrinks): undecided (fragile), with both
    readings; the same sequence against a law far from both readings is contradicted at all three."""
    found = _limit([0.9152, 0.9551, 0.9812, 1.0086, 1.0095], 0.003)
    assert found.converged and limits.verdict(found.value, found.stat, found.syst, 1.0) == "holds"
    text = limits.verdict_of(found, 1.0)
    assert text.startswith("undecided (fragile): holds at P_MIN = 0.01") and "contradicted at P_MIN = 0.02" in text
    assert limits.verdict_of(found, 1.2) == "contradicted"
    assert set(found.readings) == set(limits.P_MIN_RANGE)
    steady = _limit((1.0 - 3.0 / AT).tolist(), 1e-3)  # exact data: every form at every threshold
    assert steady.stable and limits.verdict_of(steady, 1.0) == "holds"


def test_bound_verdicts():
    b = limits.bound_verdict
    assert b(1.5, 0.01, 0.1, 1.0, "above") == "holds"  # 4 σ = 0.40 < 0.5
    assert b(1.5, 0.01, 0.1, 1.0, "below") == "contradicted"
    assert b(1.3, 0.01, 0.1, 1.0, "above").startswith("undecided: within 4 σ")
    assert b(0.05, 0.01, 0.005, 0.1, "below") == "holds"
    assert b(0.05, 0.01, 0.005, 0.1, "above") == "contradicted"
    assert b(2.0, 0.01, 0.0, 1.0, "above", converged=False, reason="no limit in L").startswith("undecided: no limit")
    with pytest.raises(ValueError):
        b(1.0, 0.1, 0.1, 0.0, "over")
