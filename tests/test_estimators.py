"""Moments, error bars and fits against cases with known answers."""

import math

import numpy as np
import pytest

from sam_cli.estimators import fit_janssen, fit_power_tail, weight_statistics
from sam_cli.statistics import Counts, Moments


def test_merged_moments_equal_direct_moments():
    x = np.random.default_rng(0).normal(3.0, 2.0, size=(1000, 4))
    merged = Moments.empty(4)
    for part in np.array_split(x, 7):
        merged = merged.merge(Moments.of(part))
    assert merged.count == 1000
    np.testing.assert_allclose(merged.mean, x.mean(axis=0), rtol=1e-13)
    np.testing.assert_allclose(merged.var, x.var(axis=0, ddof=1), rtol=1e-12)


def test_weight_statistics_errors_match_the_scatter_of_replicas():
    """The reported standard errors equal the spread of independent replicas."""
    gen = np.random.default_rng(1)
    reps = [weight_statistics(gen.gamma(25.0, 4.0, size=400)) for _ in range(600)]
    for key in ("W_mean", "W_std", "W_relstd"):
        values = np.array([r[key] for r in reps])
        errs = np.array([r[key + "_err"] for r in reps])
        scatter = values.std(ddof=1)
        # the scatter of 600 replicas is known to about 3 %; allow 15 %
        assert abs(errs.mean() / scatter - 1) < 0.15, (key, errs.mean(), scatter)


def test_janssen_fit_recovers_an_exact_curve_and_refuses_a_linear_one():
    n = np.arange(301)
    w_sat, lam, status = fit_janssen(250.0 * (1 - np.exp(-(n + 1) / 17.5)))
    assert status == "ok"
    assert w_sat == pytest.approx(250.0, rel=1e-7) and lam == pytest.approx(17.5, rel=1e-7)
    w_sat, lam, status = fit_janssen(21.0 * (n + 1))  # periodic: no saturation
    assert np.isnan(w_sat) and np.isnan(lam) and status != "ok"


def test_power_tail_fit_recovers_a_pareto_exponent_within_its_error():
    gamma_true = 2.5
    v = np.random.default_rng(2).pareto(gamma_true - 1, size=50_000) + 1.0  # density ~ v^-2.5
    edges = np.geomspace(1e-2, 1e4, 61)
    counts = Counts.of(v, edges)
    gamma, err, lo, hi, status = fit_power_tail(counts.counts, edges, 1.0)
    assert status == "ok"
    assert lo >= 1.0 and hi <= 1e4
    assert abs(gamma - gamma_true) < 4 * err
    assert err < 0.05


def test_counts_keep_what_falls_outside_the_edges():
    c = Counts.of(np.array([-1.0, 0.5, 1.5, 2.5, 9.0]), np.array([0.0, 1.0, 2.0, 3.0]))
    assert c.counts.tolist() == [1, 1, 1] and c.underflow == 1 and c.overflow == 1
    both = c.merge(c)
    assert both.counts.sum() + both.underflow + both.overflow == 10


@pytest.mark.parametrize("g", [0.5, 1.0, 1.7])
def test_truncated_power_law_fit_recovers_the_exponent_within_its_error(g):
    """Samples of p(x) ~ x^-g on one decade: over 40 replicates the mean
    estimate is g within 4 standard errors, and the stated error matches
    the scatter within 4 standard errors of it."""
    from sam_cli.estimators import truncated_power_law_mle

    rng = np.random.default_rng(7)
    lo, hi = 1e-3, 1e-2
    fits = []
    for _ in range(40):
        u = rng.random(400)
        x = lo * (hi / lo) ** u if g == 1.0 else (lo ** (1 - g) + u * (hi ** (1 - g) - lo ** (1 - g))) ** (1 / (1 - g))
        fits.append(truncated_power_law_mle(np.r_[x, [0.5 * lo, 2 * hi]], lo, hi))  # two outside, ignored
    est, err = np.array(fits).T
    assert abs(est.mean() - g) < 4 * est.std(ddof=1) / np.sqrt(est.size)
    assert abs(err.mean() / est.std(ddof=1) - 1) < 4 / np.sqrt(2 * 39)
    assert np.isnan(truncated_power_law_mle(np.full(29, 2 * lo), lo, hi)[0])


def test_rank_correlation_on_known_cases():
    from sam_cli.estimators import rank_correlation

    x = np.arange(10.0)
    assert rank_correlation(x, x**3) == 1.0 and rank_correlation(x, -np.exp(x)) == -1.0
    assert rank_correlation([1, 2, 2, 3], [1, 2, 2, 3]) == pytest.approx(1.0)  # ties: average ranks
    assert np.isnan(rank_correlation([1, 2], [2, 1])) and np.isnan(rank_correlation(x, np.ones(10)))
    rng = np.random.default_rng(3)
    assert abs(rank_correlation(rng.random(10000), rng.random(10000))) < 4 / np.sqrt(10000)


def test_discrete_power_law_fit_recovers_the_exponent_where_the_binned_fit_does_not():
    """Return times are integers: samples of P(k) ~ k^-1.5 on k = 1 .. 200
    (a cutoff at 200). Over 20 replicates of 3000 samples the discrete
    maximum-likelihood fit gives 1.5 within 4 standard errors and its stated
    error matches the scatter within 4 standard errors of it; the binned
    continuous fit on log bins is off by more than 10 of its errors."""
    from sam_cli.estimators import fit_discrete_power_law

    rng = np.random.default_rng(2)
    k = np.arange(1, 201)
    p = k**-1.5 / np.sum(k**-1.5)
    fits, binned = [], []
    edges = np.geomspace(1, 1e4, 41)
    for _ in range(20):
        sample = rng.choice(k, size=3000, p=p)
        fits.append(fit_discrete_power_law(np.r_[sample, [500, 1000]], 1, 200)[:2])  # beyond the cutoff: ignored
        binned.append(fit_power_tail(np.histogram(sample, edges)[0], edges, 1.0)[:2])
    est, err = np.array(fits).T
    assert abs(est.mean() - 1.5) < 4 * est.std(ddof=1) / np.sqrt(est.size)
    assert abs(err.mean() / est.std(ddof=1) - 1) < 4 / np.sqrt(2 * 19)
    b, b_err = np.array(binned).T
    assert abs(b.mean() - 1.5) > 10 * b_err.mean()
    assert np.isnan(fit_discrete_power_law(np.ones(29, dtype=int), 1, 200)[0])


def test_tail_comparison_tells_a_power_law_from_an_exponential():
    """Vuong's ratio favours the law the samples were drawn from, on a window
    of at least a decade chosen by the KS distance; a tail that ends within a
    decade of the mean is still compared, and says it is short."""
    from sam_cli.estimators import compare_tails

    rng = np.random.default_rng(3)
    edges = np.geomspace(1e-3, 1e3, 61)
    pareto = compare_tails(np.histogram((1 - rng.random(100_000)) ** (-1 / 1.5), edges)[0], edges)
    assert pareto["status"] == "ok" and pareto["decades"] >= 1 and pareto["lr_normalised"] > 4
    assert abs(pareto["gamma"] - 2.5) < 4 * pareto["gamma_err"]
    assert pareto["deviance_per_dof"] < 2
    gamma_law = compare_tails(np.histogram(rng.gamma(2.0, 0.5, 400_000), edges)[0], edges, min_decades=0.8)
    assert gamma_law["status"] == "ok" and gamma_law["lr_normalised"] < -4 and gamma_law["v_min"] > 1.0  # above the mean
    short = compare_tails(np.histogram(rng.gamma(2.0, 0.5, 2_000_000) * 0.3, edges)[0], edges)
    assert short["status"].startswith("short") and short["decades"] < 1 and short["lr_normalised"] < -4
    empty = compare_tails(np.histogram(rng.random(50) * 3, edges)[0], edges)
    assert empty["status"].startswith("fewer") and np.isnan(empty["gamma"])


def test_erfc_on_libms_exp_matches_the_c_library_to_rounding():
    from sam_cli.estimators import erfc_array

    x = np.r_[np.linspace(-6.0, 26.0, 20001), 1.9999999, 2.0, 2.0000001, 0.0, 1e-300, -1e-300]
    ref = np.array([math.erfc(v) for v in x])
    assert np.all(np.abs(erfc_array(x) - ref) <= 2e-13 * ref)  # to erfc(26) = 6e-296 (below: subnormal digits)


@pytest.mark.slow
def test_the_bootstrap_goodness_of_fit_finds_a_power_law_plausible_and_the_others_not():
    """CSN's semi-parametric bootstrap on histograms of 400 000 samples (w / <w> of each law, 50 log bins
    a decade from 1e-2): the power law v^-2.5 is plausible (p >= 0.1); an exponential, a lognormal and a
    power law with an exponential cutoff are not, though the likelihood ratio against an exponential
    favours a power law for the last two; every tail starts above the mean."""
    from sam_cli.estimators import PLAUSIBLE, compare_tails

    rng = np.random.default_rng(5)
    edges = np.logspace(-2, 3, 51)
    pareto = (1 - rng.random(4_000_000)) ** (-1 / 1.5)
    samples = {"power law": pareto[:400_000], "exponential": rng.exponential(1.0, 400_000),
               "lognormal": rng.lognormal(0.0, 1.0, 400_000),
               "cutoff": pareto[rng.random(pareto.size) < np.exp(-pareto / 30)][:400_000]}
    found = {}
    for name, v in samples.items():
        counts = np.histogram(v / v.mean(), edges)[0]
        found[name] = compare_tails(counts, edges, n_boot=50, seed=1)
        assert found[name]["v_min"] > 1.0 and found[name]["status"] == "ok", (name, found[name])
    assert found["power law"]["gof_p"] >= PLAUSIBLE and found["power law"]["plausible"]
    assert abs(found["power law"]["gamma"] - 2.5) < 4 * found["power law"]["gamma_err"]
    for name in ("exponential", "lognormal", "cutoff"):
        assert found[name]["gof_p"] < PLAUSIBLE and not found[name]["plausible"], (name, found[name])
    assert found["cutoff"]["lr_normalised"] > 4 and found["exponential"]["lr_normalised"] < -4
    assert found["lognormal"]["lr_lognormal_normalised"] < 0  # the lognormal fits its own samples better


def test_the_fixed_window_bootstrap_is_reproducible_and_rejects_a_wrong_exponent():
    """power_tail_gof on a fixed window (the silo summary's): the same seed, the same p; the data's own
    fit is plausible, the same data measured against gamma + 0.3 are not."""
    from sam_cli.estimators import fit_power_tail, power_tail_gof

    rng = np.random.default_rng(8)
    edges = np.logspace(0, 3, 31)
    counts = np.histogram((1 - rng.random(50_000)) ** (-1 / 1.5), edges)[0]
    gamma, _, lo, hi, status = fit_power_tail(counts, edges, 1.0)
    first, last = (int(np.searchsorted(edges, v * (1 - 1e-12))) for v in (lo, hi))
    p = power_tail_gof(counts, edges, first, last, 1.0 - gamma, 60, seed=4)
    assert status == "ok" and p >= 0.1 and p == power_tail_gof(counts, edges, first, last, 1.0 - gamma, 60, seed=4)
    assert power_tail_gof(counts, edges, first, last, 1.0 - (gamma + 0.3), 60, seed=4) == 0.0


def _discrete(rng, n, x, tau_star, k_min, k_max):
    k = np.arange(k_min, k_max + 1)
    p = k**-x * np.exp(-k / tau_star)
    return rng.choice(k, size=n, p=p / p.sum())


def test_power_law_with_a_cutoff_is_recovered_with_errors_that_match_the_scatter():
    from sam_cli.estimators import fit_discrete_power_law, fit_discrete_power_law_cutoff

    rng = np.random.default_rng(4)
    fits = np.array([fit_discrete_power_law_cutoff(_discrete(rng, 3000, 1.5, 200.0, 5, 3000), 5, 3000)[:4]
                     for _ in range(150)])
    x, x_err, tau, tau_err = fits.T
    # the means within 4 errors of the mean; the errors within 4 sigma of the scatter (std known to 5.8 %)
    assert abs(x.mean() - 1.5) < 4 * x.std() / np.sqrt(x.size)
    assert abs(tau.mean() - 200.0) < 4 * tau.std() / np.sqrt(tau.size)
    assert abs(x.std() / x_err.mean() - 1) < 4 * 0.058
    assert abs(tau.std() / tau_err.mean() - 1) < 4 * 0.058
    # without a cutoff in the window: 1 / tau_star at its bound 0, and the exponent of the plain fit
    k = _discrete(rng, 3000, 1.2, 1e12, 5, 500)
    x0, err0, tau0, _, n, status = fit_discrete_power_law_cutoff(k, 5, 500)
    plain = fit_discrete_power_law(k, 5, 500)
    assert tau0 == np.inf and "no cutoff" in status and x0 == pytest.approx(plain[0], abs=1e-6)  # two optimisers
    assert err0 == pytest.approx(plain[1], rel=1e-6)
    assert np.isnan(fit_discrete_power_law_cutoff(k[:20], 5, 500)[0])


@pytest.mark.parametrize("compiled", [False, True])
def test_janssen_screening_by_numpy_math_gives_libms_bits(compiled):
    """fit_janssen compares NumPy's (processor-dependent) exp and expm1
    first and evaluates libm only where the comparison is too close to call:
    its result must be the bits of libm at every point, for smooth, noisy,
    tiny, flat and periodic-like profiles, on libm's NumPy path and compiled."""
    from sam_cli import libm_array
    from sam_cli.kernels import vecmath

    with libm_array.using(vecmath.compiled() if compiled else {}):
        rng = np.random.default_rng(4)
        n1 = np.arange(1, 302)
        profiles = [s * -np.expm1(-n1 / lam) * (1 + noise * rng.standard_normal(n1.size))
                    for s, lam, noise in ((40, 12.0, 0.0), (40, 12.0, 1e-9), (1e-70, 3.0, 0.2), (5e60, 150.0, 0.05),
                                          (1.0, 0.3, 0.0), (3.0, 40.0, 0.3))]
        profiles += [np.full(301, 7.0), 2.0 * n1, rng.random(301)]
        for profile in profiles:
            screened, everywhere = fit_janssen(profile, screen=True), fit_janssen(profile, screen=False)
            assert np.array(screened[:2]).tobytes() == np.array(everywhere[:2]).tobytes(), profile[:3]
            assert screened[2] == everywhere[2]


# P2's histogram of v = w(i, H) / <w> at L = 160, R_c = 0.6 (campaign silo_rc_L of the claims report),
# its bins 8..42 of 10 log bins a decade from 1e-3; the fitted window 2-20 has gamma = 11.8 and a binned
# deviance of 753 per degree of freedom, and the first bootstrap found it plausible (p = 1.00)
P2_L160_RC06 = [2492, 8219, 21191, 32898, 39429, 43047, 41153, 41095, 49896, 56813, 66205, 78674, 95382, 117669,
                145078, 181223, 225152, 278227, 343824, 422564, 512768, 614598, 723938, 836879, 915692, 505161, 34401,
                4600, 1172, 373, 122, 45, 15, 3, 2]


def _p2_histogram():
    edges = np.logspace(-3, 3, 61)
    counts = np.zeros(60)
    counts[8:43] = P2_L160_RC06
    return counts, edges


def test_the_bootstrap_sees_a_misfit_of_753_per_degree_of_freedom_and_a_steep_fit_is_no_tail():
    """The synthetic histograms' windows end where the data's do: the first version let each synthetic
    histogram end at its own last count, and a steep fitted law (gamma 11.8) ends within a decade of
    v_min, so every synthetic window had to start in the body, far from the law, and p was 1.00.
    And gamma = 11.8, above the cap, is no power-law tail."""
    from sam_cli.estimators import PLAUSIBLE, compare_tails

    counts, edges = _p2_histogram()
    found = compare_tails(counts, edges, n_boot=20, seed=0)
    assert found["v_min"] == pytest.approx(10**0.3, rel=1e-3) and found["deviance_per_dof"] > 700
    assert found["gof_p"] < PLAUSIBLE and not found["plausible"]
    from sam_cli.estimators import GAMMA_CAP

    assert found["gamma"] > GAMMA_CAP and found["status"].startswith("no tail")


def test_v_min_is_chosen_again_in_every_synthetic_histogram():
    """CSN's bootstrap chooses v_min again in each synthetic histogram: on a power law's histogram the
    synthetic ones choose several windows, and the p-value differs from the one whose synthetic
    histograms all keep the data's window (same histogram, fit and seed)."""
    from sam_cli.estimators import _power_window, _select_tail, compare_tails, power_tail_gof

    rng = np.random.default_rng(9)
    edges = np.logspace(-3, 3, 61)
    v = (1 - rng.random(200_000)) ** (-1 / 1.5)
    counts = np.histogram(v / v.mean(), edges)[0].astype(float)
    found = compare_tails(counts, edges, n_boot=40, seed=3)
    assert len(set(found["gof_v_min"])) >= 2 and len(found["gof_v_min"]) == 40
    _, last, status, start = _select_tail(counts, edges)
    first = int(np.searchsorted(edges, found["v_min"] * (1 - 1e-12)))

    def keep(synthetic):  # the data's window in every synthetic histogram
        return _power_window(synthetic, edges, first, last), last, status, start

    kept = power_tail_gof(counts, edges, first, last, 1.0 - found["gamma"], 40, 3, keep, low=start)
    assert np.isfinite(kept) and found["gof_p"] != kept, (found["gof_p"], kept)


@pytest.mark.slow
def test_the_bootstrap_p_value_is_uniform_for_histograms_drawn_from_the_fitted_law():
    """200 histograms drawn from a fitted law by the bootstrap's own model (a power law's histogram of
    100 000 values, 10 log bins a decade from 1e-3 as P2's, fitted; its own bins below v_min, the
    fitted law above), each tested with 20 synthetic histograms: the p-values are uniform on
    0, 1/20, ..., 1 (each with probability 1/21) within the Kolmogorov distance of the 1e-3 level
    (1.95 / sqrt(200) = 0.138; measured 0.097, mean p 0.556: slightly conservative), and no more of
    them fall at or below 0.1 than 3/21 by 4 binomial sigmas (measured 0.115): the test refuses a true
    law no more often than it says. With the KS distance as its statistic the distance was 0.154 and
    the mean 0.61 (on P2's histogram at L = 40, R_c = 0.7, scaled to 100 000 values); with the
    unmerged deviance 0.124 here."""
    from sam_cli import estimators as E

    rng = np.random.default_rng(21)
    edges = np.logspace(-3, 3, 61)
    v = (1 - rng.random(100_000)) ** (-1 / 1.5)
    base = np.histogram(v / v.mean(), edges)[0].astype(float)
    (_, first, s, _, log_p), last, _, start = E._select_tail(base, edges)
    n_all = base[start:last].sum()
    probability = np.concatenate([base[start:first] / n_all, base[first:last].sum() / n_all * E.exp_array(log_p)])
    p = np.array([E.compare_tails(data, edges, n_boot=20, seed=1000 + i)["gof_p"]
                  for i, data in zip(range(200), E._draws(base, start, last, probability, 99))])
    grid = np.arange(21)
    distance = np.max(np.abs([(p <= (j + 1e-9) / 20).mean() - (j + 1) / 21 for j in grid]))
    assert distance < 1.95 / math.sqrt(200), (distance, np.histogram(p, 21)[0])
    low = np.mean(p <= 0.1 + 1e-9)
    assert low <= 3 / 21 + 4 * math.sqrt(3 / 21 * 18 / 21 / 200), low


@pytest.mark.slow
def test_the_bootstrap_refuses_a_cutoff_power_law_and_a_lognormal_with_a_deviance_of_a_few_per_bin():
    """2 000 000 values in P2's binning: a power law v^-2.5 with an exponential cutoff at 1000 (binned
    deviance 4.4 per degree of freedom on the chosen window) and a lognormal of width 0.7 (16) are
    refused (p < 0.1), while the pure power law is plausible. Measured, not tested: near a deviance of
    1.7 the test is at its edge (a cutoff at 3000: p = 0.025 on one sample, 0.33 on another), and a
    lognormal of width 1, whose chosen window (10-100) has a deviance of 1.8, is plausible at this
    size (p = 0.18)."""
    from sam_cli.estimators import PLAUSIBLE, compare_tails

    rng = np.random.default_rng(3)
    edges = np.logspace(-3, 3, 61)
    pareto = (1 - rng.random(8_000_000)) ** (-1 / 1.5)
    samples = {"cutoff 1000": pareto[rng.random(pareto.size) < np.exp(-pareto / 1000)][:2_000_000],
               "lognormal": rng.lognormal(0.0, 0.7, 2_000_000), "power law": pareto[:2_000_000]}
    found = {name: compare_tails(np.histogram(x / x.mean(), edges)[0], edges, n_boot=40, seed=2)
             for name, x in samples.items()}
    for name in ("cutoff 1000", "lognormal"):
        assert found[name]["gof_p"] < PLAUSIBLE and found[name]["deviance_per_dof"] > 1.5, (name, found[name])
    assert found["power law"]["plausible"] and found["power law"]["deviance_per_dof"] < 1.5


def test_the_exponents_systematic_errors_the_window_and_the_estimator():
    """On a power law's histogram (v^-2.5, 400 000 samples): the admissible windows (those chosen on
    resamples of the data) are listed and the window's error is half the spread of gamma over them;
    Hill's continuous estimate on the same window is within a few errors of the binned fit. On P2's
    histogram at L = 160, R_c = 0.6 (no power law) Hill's estimate is 3.4 away: the estimator's choice
    is a systematic error there."""
    from sam_cli.estimators import _power_window, compare_tails

    rng = np.random.default_rng(3)
    edges = np.logspace(-3, 3, 61)
    v = (1 - rng.random(400_000)) ** (-1 / 1.5)
    counts = np.histogram(v / v.mean(), edges)[0].astype(float)
    found = compare_tails(counts, edges, n_windows=10, seed=2)
    last = int(np.searchsorted(edges, found["v_max"] * (1 - 1e-12)))
    gammas = [1 - _power_window(counts, edges, int(np.searchsorted(edges, w * (1 - 1e-12))), last)[2]
              for w in found["v_min_admissible"]]
    assert found["v_min"] in found["v_min_admissible"] and len(gammas) >= 2
    assert found["gamma_window_syst"] == pytest.approx((max(gammas) - min(gammas)) / 2, rel=1e-12)
    assert abs(found["gamma_hill"] - 2.5) < 4 * found["gamma_err"] and found["gamma_estimator_syst"] < 4 * found["gamma_err"]
    assert found["gamma_syst"] == pytest.approx(math.hypot(found["gamma_window_syst"], found["gamma_estimator_syst"]))
    steep = compare_tails(*_p2_histogram())
    assert steep["gamma_estimator_syst"] > 3 and math.isnan(steep["gamma_syst"])  # no resamples: not measured
