"""Statistical physics oracles of docs/model.md section 7, with tolerances from error bars."""

import numpy as np
import pytest

from conftest import fields_of, make_spec
from sam_cli.experiments.silo import kernel_arguments, run_chunk, run_silo
from sam_cli.lattice import mean_field_profile, on_lattice


@pytest.mark.parametrize("boundary", ["absorbing", "periodic"])
@pytest.mark.parametrize("law", ["uniform", "band", "beta"])
def test_pure_q_model_mean_equals_half_half_propagation(boundary, law):
    """E[w(i, n)] equals the deterministic q = 1/2 propagation, site by site."""
    N, L, H = 3000, 4, 14
    spec = make_spec(L=L, H=H, boundary=boundary, law=law, n_silos=N, seed=101)
    _, _, _, fw, _ = fields_of(spec)
    mean, se = fw.mean(axis=0), fw.std(axis=0, ddof=1) / np.sqrt(N)
    expected = mean_field_profile(L, H, boundary == "periodic")
    random = se > 0
    assert np.all(mean[~random] == expected[~random])  # top row and empty sites
    z = np.abs(mean[random] - expected[random]) / se[random]
    assert z.max() < 5.0, z.max()


def _v2_at_depth(law, H, L=100, N=400, seed=3):
    """<v^2> of v = w(i, H) / E[w] on a periodic lattice, with its error."""
    spec = make_spec(L=L, H=H, boundary="periodic", law=law, n_silos=N, seed=seed)
    _, _, _, bottom = run_chunk(spec, kernel_arguments(spec), 0, N, False, True)
    v = bottom[:, on_lattice(L, H, True)] / (H + 1.0)  # E[w] = (n+1) w_g exactly
    per_silo = (v**2).mean(axis=1)  # silos are independent; sites within one are not
    return per_silo.mean(), per_silo.std(ddof=1) / np.sqrt(N)


@pytest.mark.slow
@pytest.mark.parametrize("law,limit", [("uniform", 3 / 2), ("band", 12 / 11)])
def test_deep_periodic_second_moment_extrapolates_to_the_exact_limit(law, limit):
    """<v^2> = limit - c / sqrt(n): fit three depths, the intercept is the limit."""
    depths = np.array([500, 1500, 4500])
    m, e = np.array([_v2_at_depth(law, H) for H in depths]).T
    x = 1 / np.sqrt(depths)
    A = np.stack([np.ones_like(x), -x], axis=1) / e[:, None]
    cov = np.linalg.inv(A.T @ A)
    a, c = cov @ A.T @ (m / e)
    assert abs(a - limit) < 4 * np.sqrt(cov[0, 0]) + 0.5 / 101, (a, limit, np.sqrt(cov[0, 0]))
    assert c > 0  # approached from below
    assert np.all(m < limit + 4 * e)


def _screening_length(L, R_c, n_silos=400):
    H = 6 * L * L if R_c is None else 40 * L
    spec = make_spec(L=L, H=H, R_c=R_c, n_silos=n_silos, seed=L, hist_W=False, hist_w_bottom=False)
    result = run_silo(spec)
    return result.summary["lambda"], result.summary["lambda_err"]


@pytest.mark.slow
def test_screening_length_is_diffusive_without_arching_and_linear_with_it():
    """docs/model.md section 7: lambda grows like L^2 for the pure q-model, like L with arching."""
    lam_q = [_screening_length(L, None) for L in (6, 12)]
    lam_a = [_screening_length(L, 0.5) for L in (6, 12)]

    def ratio(pair):
        (a, ea), (b, eb) = pair
        r = b / a
        return r, r * np.hypot(ea / a, eb / b)

    rq, eq = ratio(lam_q)
    ra, ea = ratio(lam_a)
    # doubling L multiplies lambda by about 4 (diffusive) or 2 (Janssen-like)
    assert abs(np.log2(rq) - 2) < 0.35 + 4 * eq / rq, rq
    assert abs(np.log2(ra) - 1) < 0.35 + 4 * ea / ra, ra


@pytest.mark.slow
def test_error_bars_of_W_relstd_W_sat_and_lambda_match_the_scatter_over_seeds():
    """The delta-method error of W_relstd and the jackknife errors of the
    Janssen fit (W_sat, lambda) equal the scatter of the estimates over K
    independent ensembles. The scatter of K replicas is known to a relative
    1/sqrt(2 (K-1)), the rms of K error estimates (16 groups each) to about
    1/sqrt(30 K): the tolerance is 4 of their combined sigma."""
    K = 60
    estimates = []
    for seed in range(K):
        spec = make_spec(L=8, H=150, R_c=0.5, n_silos=400, seed=1000 + seed, hist_W=False, hist_w_bottom=False)
        s = run_silo(spec).summary
        assert s["janssen_fit"] == "ok"
        estimates.append([s[k] for k in ("W_relstd", "W_relstd_err", "W_sat", "W_sat_err", "lambda", "lambda_err")])
    estimates = np.array(estimates)
    sigma = np.sqrt(1 / (2 * (K - 1)) + 1 / (30 * K))
    for i, name in ((0, "W_relstd"), (2, "W_sat"), (4, "lambda")):
        scatter = estimates[:, i].std(ddof=1)
        rms_error = np.sqrt(np.mean(estimates[:, i + 1] ** 2))
        assert abs(rms_error / scatter - 1) < 4 * sigma, (name, rms_error, scatter)
