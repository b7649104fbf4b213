"""The piston: exact jams, the two-state chain, the phase scan, the CLI."""

import math

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

import sam_cli as sam
from sam_cli import laws, rng
from sam_cli import spec as specs
from sam_cli.cli import app
from sam_cli.experiments.stickslip import (
    dynamics_statistics, fresh_transmission, phase_of, piston_arguments, run_dynamics, run_stickslip,
    two_state_predictions,
)
from sam_cli.reference import piston_transmission


def piston_spec(L=6, H=10, R_c=0.5, law="uniform", scan=None, **piston):
    data = dict(kind="stickslip", seed=4, lattice=dict(L=L, H=H), grains=dict(q_law=law),
                piston=dict(dict(n_fresh=300), **piston))
    if R_c is not None:
        data["arching"] = dict(R_c=R_c)
    if scan is not None:
        data["scan"] = scan
    return specs.resolve(specs.validate(data, "test"))


def kernel_fresh(spec, alpha):
    log_fs, log_fw = fresh_transmission(spec, piston_arguments(spec), [alpha])
    return log_fs[0], log_fw[0]


def reference_fresh(spec, alpha, F=1.0):
    a = piston_arguments(spec)
    R_c = spec.arching.R_c if spec.arching.enabled else None
    keys = rng.silo_keys(spec.seed, 0, spec.piston.n_fresh)
    return np.array([piston_transmission(k, a["L"], a["H"], a["law"], R_c, alpha, F)
                     for k in keys])


def test_tall_narrow_cell_without_arching_transmits_below_the_smallest_double():
    """docs/model.md section 8: F_s / F < 1e-308 but a load path exists: a slip, not a jam."""
    spec = piston_spec(L=2, H=6000, R_c=None, n_fresh=20)
    log_fs, log_fw = kernel_fresh(spec, 0.2)
    log10 = log_fs / math.log(10)
    assert np.all(np.isfinite(log_fs))  # nothing ever jams without arching
    assert np.all(log10 < -308)
    assert np.all(np.abs(np.expm1(np.logaddexp(log_fs, log_fw))) < 1e-12)  # F = F_w + F_s
    # plain floating point calls every one of them jammed
    assert np.all(reference_fresh(spec, 0.2)[:, 0] == 0.0)


def test_jammed_cells_have_no_load_path_and_agree_with_plain_floats_where_those_suffice():
    spec = piston_spec(L=6, H=10, R_c=0.5)
    log_fs, log_fw = kernel_fresh(spec, 0.7)
    ref = reference_fresh(spec, 0.7)
    jammed = np.isneginf(log_fs)
    assert 0.05 < jammed.mean() < 0.95
    assert np.array_equal(jammed, ref[:, 0] == 0.0)
    assert np.allclose(np.exp(log_fs[~jammed]), ref[~jammed, 0], rtol=1e-12, atol=0)
    assert np.all(np.abs(np.exp(log_fw[jammed]) - 1) < 1e-12)  # a jammed cell: F_w = F


def test_a_cell_whose_walls_take_everything_jams_in_row_zero():
    spec = piston_spec(L=1, H=8, n_fresh=10)
    log_fs, log_fw = kernel_fresh(spec, 1.0)
    assert np.all(np.isneginf(log_fs)) and np.allclose(log_fw, 0.0)


def test_exact_ties_follow_the_tie_rule_like_the_linear_reference():
    spec = piston_spec(L=6, H=12, R_c=0.0, law="fixed")
    log_fs, _ = kernel_fresh(spec, 0.5)
    ref = reference_fresh(spec, 0.5)
    assert np.array_equal(np.isneginf(log_fs), ref[:, 0] == 0.0)
    assert np.allclose(np.exp(log_fs[np.isfinite(log_fs)]), ref[ref[:, 0] > 0, 0], rtol=1e-12)


def test_jamming_does_not_depend_on_the_force():
    spec = piston_spec(L=6, H=10, R_c=0.5)
    kernel_jammed = np.isneginf(kernel_fresh(spec, 0.7)[0])
    for F in (1e-300, 3.7, 2.0**900):
        ref = reference_fresh(spec, 0.7, F)
        assert np.array_equal(ref[:, 0] == 0.0, kernel_jammed), F


def _two_state(pi, p, steps=200_000, n_runs=8):
    spec = piston_spec(p=p, steps=steps, n_runs=n_runs, dynamics="two-state", trace_every=0)
    stats, tau = dynamics_statistics(run_dynamics(spec, piston_arguments(spec), 0.5, p, pi, 0, False), spec)
    return stats, two_state_predictions(pi, p, 1.0, 1.0)


def test_two_state_chain_matches_the_formulas_in_the_sticking_phase():
    stats, pred = _two_state(pi=0.3, p=0.2)
    assert pred["stick_fraction_two_state"] == pytest.approx(0.3 / (0.3 + 0.2 * 0.7))
    assert abs(stats["stick_fraction"] - pred["stick_fraction_two_state"]) < 4 * stats["stick_fraction_err"]
    assert abs(stats["slope"] - pred["slope_two_state"]) < 4 * stats["slope_err"]
    assert abs(stats["drift"] - pred["drift_two_state"]) < 4 * stats["drift_err"]


def test_two_state_chain_matches_the_formulas_in_the_slipping_phase():
    stats, pred = _two_state(pi=0.1, p=0.3)
    assert abs(stats["tau_mean"] - pred["tau_mean_two_state"]) < 4 * stats["tau_mean_err"]
    assert abs(stats["drift"] - pred["drift_two_state"]) < 4 * stats["drift_err"]
    assert stats["stick_fraction"] == pytest.approx(0.5, abs=1e-3)


def test_drift_vanishes_at_the_critical_jam_probability():
    p = 0.25
    stats, _ = _two_state(pi=p / (1 + p), p=p)
    assert abs(stats["drift"]) < 4 * stats["drift_err"]


def test_direct_dynamics_agrees_with_the_two_state_reduction():
    for alpha in (0.6, 0.95):
        spec = piston_spec(L=10, H=16, alpha=alpha, p=0.1, steps=100_000, n_runs=8, n_fresh=20_000)
        s = run_stickslip(spec).summary
        for key, pred in (("stick_fraction", "stick_fraction_two_state"), ("drift", "drift_two_state")):
            # the prediction inherits the error of the measured pi
            h = 1e-6
            slope = (two_state_predictions(s["pi"] + h, 0.1, 1, 1)[pred] - two_state_predictions(s["pi"] - h, 0.1, 1, 1)[pred]) / (2 * h)
            allowed = 4 * math.hypot(s[f"{key}_err"], slope * s["pi_err"])
            assert abs(s[key] - s[pred]) < allowed, (alpha, key, s[key], s[pred], allowed)


@pytest.mark.slow
def test_phase_scan_finds_alpha_c_twice_and_it_grows_with_p():
    scan = dict(p=[0.05, 0.15], alpha_min=0.4, alpha_max=1.0, n_alpha=9)
    spec = piston_spec(L=10, H=16, scan=scan, steps=20_000, n_runs=8, n_fresh=20_000)
    d = {k: v.data for k, v in run_stickslip(spec).datasets.items()}
    a, ea, b, eb = d["scan/alpha_c"], d["scan/alpha_c_err"], d["scan/alpha_c_dynamics"], d["scan/alpha_c_dynamics_err"]
    assert np.all(np.isfinite(a)) and np.all(np.isfinite(b)), d["scan/reason"]
    assert np.all(np.abs(a - b) < 4 * np.hypot(ea, eb)), (a, ea, b, eb)
    assert a[1] > a[0] + 4 * math.hypot(ea[0], ea[1])
    assert np.all(np.diff(d["scan/pi"], axis=1) >= -4 * d["scan/pi_err"][:, 1:])  # more jamming with alpha


def test_scan_without_a_crossing_says_so():
    scan = dict(p=[0.95], alpha_min=0.0, alpha_max=0.3, n_alpha=4)
    spec = piston_spec(L=6, H=10, scan=scan, steps=2000, n_runs=2)
    d = {k: v.data for k, v in run_stickslip(spec).datasets.items()}
    assert np.isnan(d["scan/alpha_c"][0]) and "stays below" in d["scan/reason"][0]


@pytest.mark.parametrize(
    "change,key",
    [("piston.alpha=1.2", "piston.alpha"), ("piston.p=-0.1", "piston.p"), ("piston.dF=0", "piston.dF"),
     ("piston.steps=0", "piston.steps"), ("grains.weight=1.0", "grains"), ("lattice.boundary=periodic", "lattice"),
     ("scan.alpha_min=1.0", "scan")],
)
def test_bad_piston_specs_get_one_line_and_exit_code_2(tmp_path, change, key):
    out = tmp_path / "p.h5"
    args = ["stickslip", "-c", "configs/stickslip_scan.toml", "-o", str(out), "--set", change]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and f"configs/stickslip_scan.toml: {key}" in lines[0], lines
    assert not out.exists()


def test_stickslip_command_writes_the_documented_layout(tmp_path):
    out = tmp_path / "p.h5"
    result = CliRunner().invoke(app, ["stickslip", "-c", "configs/stickslip.toml", "-o", str(out), "--set",
                                      "piston.steps=5000", "--set", "piston.n_fresh=500", "--set", "piston.trace_every=3"])
    assert result.exit_code == 0, result.output
    with h5py.File(out) as f:
        assert f.attrs["kind"] == "stickslip"
        t, F = f["traces/t"], f["traces/F"]
        assert t.shape == F.shape == (4, 1667) and t.maxshape == (None, None) and t.chunks is not None
        assert np.all(np.diff(t[()], axis=1) >= 0) and np.all(F[()] >= 0)
        for name in ("returns/tau", "hist/tau/counts", "hist/tau/edges", "fresh/jammed", "fresh/log10_transmission"):
            assert name in f, name
        s = f["summary"].attrs
        for key in ("pi", "pi_err", "stick_fraction", "slope", "slope_err", "tau_mean", "tau_mean_err", "phase"):
            assert key in s, key


@pytest.mark.parametrize("alpha,phase", [(1.0, "sticking stick-slip"), (0.3, "slipping stick-slip")])
def test_the_phase_follows_the_jam_probability(alpha, phase):
    """Walls that always jam (alpha = 1) make every cell of this size jam:
    pi = 1 > p/(1+p), F grows. Weak walls (alpha = 0.3) rarely jam: F keeps
    returning to 0."""
    spec = piston_spec(L=6, H=10, alpha=alpha, p=0.1, steps=20_000, n_runs=4, n_fresh=2000, trace_every=0)
    s = run_stickslip(spec).summary
    assert s["phase"] == phase
    margin = 2 * s["pi_err"]
    if phase.startswith("sticking"):
        assert s["pi"] > s["pi_c"] + margin and s["slope"] > 4 * s["slope_err"] and s["n_returns"] == 0
    else:
        assert s["pi"] < s["pi_c"] - margin and s["n_returns"] > 100


def test_phase_of_classifies_by_two_errors():
    assert phase_of(0.2, 0.01, 0.1) == "sticking stick-slip"
    assert phase_of(0.05, 0.01, 0.1) == "slipping stick-slip"
    assert phase_of(0.115, 0.01, 0.1).startswith("critical")


def test_extreme_force_and_time_steps_stay_finite():
    """dF and dt at the ends of their allowed range: F, t, F/t and the error
    bars stay finite, and scale as the steps do."""
    base = run_stickslip(piston_spec(alpha=0.9, p=0.1, steps=5000, n_runs=3, trace_every=0)).summary
    big = run_stickslip(piston_spec(alpha=0.9, p=0.1, steps=5000, n_runs=3, trace_every=0, dF=1e60, dt=1e-60)).summary
    for key in ("slope", "slope_err", "tau_mean", "tau_mean_err"):
        assert np.isfinite(big[key]) == np.isfinite(base[key]), key
    assert big["slope"] == pytest.approx(base["slope"] * 1e120, rel=1e-12)
    assert big["tau_mean"] == pytest.approx(base["tau_mean"] * 1e-60, rel=1e-12)


@pytest.mark.parametrize("L, H, R_c, alpha, n", [(20, 30, 0.5, 0.9, 200_000), (20, 30, 0.0, 0.9, 50_000),
                                                 (20, 30, 1.0, 0.9, 50_000), (20, 30, None, 0.2, 50_000),
                                                 (2, 6000, None, 0.9, 50)])
def test_linear_loads_jam_exactly_where_log_loads_do(L, H, R_c, alpha, n):
    """The linear transmission (rescaled by powers of two) and the log-space
    one it falls back on decide the same jams and give the same log(F_s/F),
    log(F_w/F) to rounding, down to F_s/F = 1e-1000 in the tall cell."""
    import numba

    from sam_cli.kernels.piston import NEG_INF, SMALL, transmission, transmission_linear, transmission_log

    UNIFORM_LAW = (laws.UNIFORM, 0.0, 1.0, 2.0)

    @numba.njit
    def both(keys, arching, R_c, gap, one_sided, out, small):
        right, left = np.zeros((2, 2 * L + 3)), np.zeros((2, 2 * L + 3))
        for j in range(keys.shape[0]):
            out[j, 0], out[j, 1] = transmission_log(keys[j], L, H, UNIFORM_LAW, arching, gap, one_sided, alpha,
                                                    right, left)
            out[j, 2], out[j, 3], out[j, 4] = transmission_linear(keys[j], L, H, UNIFORM_LAW, arching, R_c,
                                                                  alpha, right, left, small)
            out[j, 5], out[j, 6] = transmission(keys[j], L, H, UNIFORM_LAW, arching, R_c, gap, one_sided, alpha,
                                                right, left, small)

    R = R_c or 0.0
    gap = math.log1p(R) - math.log1p(-R) if R < 1 else math.inf
    out = np.zeros((n, 7))
    both(rng.silo_keys(5, 0, n), R_c is not None, R, gap, R <= 1.0, out, SMALL)
    assert not out[:, 4].any()  # no share underflowed: no fallback was needed
    assert np.array_equal(out[:, 5:7], out[:, 2:4])
    assert np.array_equal(out[:, 0] == NEG_INF, out[:, 2] == NEG_INF)
    carried = out[:, 0] > NEG_INF
    assert np.allclose(out[carried, 2], out[carried, 0], rtol=1e-12, atol=1e-12)
    assert np.allclose(out[:, 3], out[:, 1], rtol=0, atol=1e-14)
    if H == 6000:
        assert out[:, 2].max() / math.log(10) < -540
        both(rng.silo_keys(5, 0, n), False, R, gap, True, out, 0.0)  # never rescaled: the loads underflow
        assert out[:, 4].all() and np.array_equal(out[:, 5:7], out[:, 0:2])  # lost, so recomputed in log loads


def test_censored_mean_return_time_and_bulk_slope_are_unbiased_where_the_direct_ones_are_not():
    """Runs of 60 steps near alpha_c (two-state chain, whose <tau> and free
    slope are known exactly from its pi): the mean of completed excursions
    is biased low by many errors, the survival (Kaplan-Meier) estimate with
    the censored last excursions agrees within 4 errors; so does the free
    process's slope from the configuration changes at F > 0 (negative here),
    while F/t at the end stays >= 0."""
    import sam_cli as sam

    s = sam.run(sam.load_spec("configs/stickslip.toml", {"piston.alpha": 0.875, "piston.dynamics": "two-state",
                                                          "piston.steps": 60, "piston.n_runs": 4000,
                                                          "piston.trace_every": 0})).summary
    exact = s["tau_mean_two_state"]
    assert s["n_censored"] > 1000
    assert exact - s["tau_mean"] > 10 * s["tau_mean_err"]
    assert abs(s["tau_mean_censored"] - exact) < 4 * s["tau_mean_censored_err"]
    assert abs(s["slope_free"] - s["slope_free_two_state"]) < 4 * s["slope_free_err"] and s["slope_free"] < 0 <= s["slope"]
    assert s["tau_mean_two_state_err"] > 0 and s["slope_free_two_state_err"] > 0


def test_critical_exponents_use_only_the_asymptotic_points_and_carry_the_error_of_alpha_c():
    """y = (alpha_c - alpha)^-1 near alpha_c, bent far from it: the fit on
    the points within 0.1 of alpha_c gives 1; moving alpha_c by its error
    enters the error; fewer than 3 points there give NaN."""
    from sam_cli.experiments.stickslip.scan import critical_exponent

    a_c = 0.8
    alphas = np.linspace(0.5, 0.79, 30)
    d = a_c - alphas
    y = 1 / d * np.where(d > 0.1, np.exp(3 * (d - 0.1)), 1.0)
    err = 1e-3 * y
    x, x_err = critical_exponent(alphas, y, err, a_c, 0.0, -1)
    assert abs(x - 1) < 4 * x_err and x_err < 0.01
    x2, x2_err = critical_exponent(alphas, y, err, a_c, 0.005, -1)
    assert x2 == x and x2_err > 5 * x_err
    s_alpha = np.linspace(0.81, 1.0, 20)
    s, s_err = critical_exponent(s_alpha, (s_alpha - a_c) ** 0.5, np.full(20, 1e-4), a_c, 0.0, +1)
    assert abs(s - 0.5) < 4 * s_err
    assert np.isnan(critical_exponent(np.array([0.75, 0.78, 0.6]), np.ones(3), np.ones(3), a_c, 0.0, -1)[0])


def test_a_refined_scan_adds_marked_points_near_alpha_c_with_the_same_draws():
    """refine = true: refine_points more columns, marked, within refine_width of
    the estimates of alpha_c; pi there is the fresh configurations' (common
    random numbers), and the grid's columns are those of the scan without it."""
    from sam_cli.experiments.stickslip import fresh_transmission, jam_probability, piston_arguments

    over = {"scan.p": [0.1], "piston.steps": 4000, "piston.n_fresh": 1000, "piston.n_runs": 2}
    plain = sam.run(sam.load_spec("configs/stickslip_scan.toml", over, seed=3)).data
    spec = sam.load_spec("configs/stickslip_scan.toml", {**over, "scan.refine": True, "scan.refine_points": 6}, seed=3)
    d = sam.run(spec).data
    na = plain["scan/alpha"].size
    assert d["scan/pi"].shape == (1, na + 6) and d["scan/refined"][0].tolist() == [False] * na + [True] * 6
    added = d["scan/alpha_points"][0, na:]
    estimates = [d["scan/alpha_c"][0], d["scan/alpha_c_dynamics"][0]]
    assert np.all(np.min(np.abs(added[:, None] - np.array(estimates)[None]), axis=1) <= 0.03 + 1e-12)
    pi = jam_probability(fresh_transmission(spec, piston_arguments(spec), added)[0])[0]
    assert np.array_equal(d["scan/pi"][0, na:], pi)
    for name in ("pi", "drift", "tau_mean_censored"):
        assert np.array_equal(d[f"scan/{name}"][0, :na], plain[f"scan/{name}"][0], equal_nan=True)
    assert d["scan/window"].tolist() == [0.1, 0.05, 0.02, 0.01]
    assert d["scan/tau_mean_exponent_window"].shape == (1, 4)
    assert d["scan/tau_mean_exponent_window"][0, 0] == d["scan/tau_mean_exponent"][0]


def test_window_exponents_of_the_exact_two_state_chain_approach_one():
    """docs/model.md section 6.2: with pi(alpha) smooth through pi_c, the
    two-state chain's <tau> = dt (1 + pi / ((1+p)(pi_c - pi))) and free slope
    have exponents 1 as alpha -> alpha_c, and at a distance d the local ones
    1 / (1 + (1+p) pi' d) and about 1 - pi' d / pi_c. The estimator, fed the
    exact curves, follows them window by window towards 1."""
    from sam_cli.experiments.stickslip import two_state_free_slope, two_state_tau
    from sam_cli.experiments.stickslip.scan import WINDOWS, critical_exponent

    p, slope = 0.1, 0.56  # pi'(alpha_c) of the shipped cell
    pi_c = p / (1 + p)
    a_c = 0.9
    alphas = np.r_[np.linspace(0.6, 1.0, 41), a_c + np.geomspace(1e-4, 0.02, 12), a_c - np.geomspace(1e-4, 0.02, 12)]
    pi = pi_c + slope * (alphas - a_c)
    for curve, side, local in ((two_state_tau(pi, p, 1.0), -1, lambda d: 1 / (1 + (1 + p) * slope * d)),
                               (two_state_free_slope(pi, p, 1.0, 1.0), +1, lambda d: 1 - slope * d / (pi_c + slope * d))):
        found = [critical_exponent(alphas, curve, 1e-6 * np.abs(curve), a_c, 0.0, side, w)[0] for w in WINDOWS]
        assert np.all(np.diff(np.abs(np.array(found) - 1)) < 0)  # closer to 1 as the window shrinks
        for w, e in zip(WINDOWS, found):  # between the local exponent at the window's edge and 1
            assert min(local(w), 1.0) - 1e-9 <= e <= 1.0 + 1e-9, (w, e, local(w))


def test_the_free_slope_estimator_on_counts_built_by_hand_and_on_the_two_state_chain():
    """free_slope(runs) = 1 - a / b from the configuration changes at F > 0, pooled over runs:
    a = jammed -> free per jammed step, b = free -> jammed per free step. By hand: 150 jammed steps
    with 15 changes and 75 free steps with 30 give a = 0.1, b = 0.4, 0.75; without a free step or a
    change to jammed, no estimate. On 8 runs of 200 000 steps of the two-state chain with a known pi
    (0.3, p = 0.2: exactly 1 - p (1 - pi) / pi = 0.5333), the summary's slope_free within 4 of its
    errors of that value, an error below 0.6 % of it (a 5 % error of the estimator is 9 errors off)."""
    from sam_cli.experiments.stickslip import free_slope

    assert free_slope([(100, 10, 50, 20), (50, 5, 25, 10)]) == pytest.approx(0.75, rel=1e-15)
    assert free_slope([(100, 10, 0, 0)]) != free_slope([(100, 10, 0, 0)])  # NaN: no free step
    assert math.isnan(free_slope([(100, 10, 50, 0)]))
    stats, _ = _two_state(pi=0.3, p=0.2)
    exact = 1 - 0.2 * 0.7 / 0.3
    assert abs(stats["slope_free"] - exact) < 4 * stats["slope_free_err"] and stats["slope_free_err"] < 0.006 * exact


def test_the_cutoff_fit_of_return_times_starts_at_tau_min():
    """tau_cutoff_fit on return times whose smallest value carries the signal (a cut-off power law
    x = 1.5, tau* = 50 on 5 .. 1000, plus 3000 returns at exactly tau_min = 5): the maximum-likelihood
    answer is known by its moment equations, the fitted law's <ln k> and <k> on tau_min .. k_max equal
    the sample's there; a fit from tau_min + 1 misses the excess at 5 and moves x by many errors."""
    from sam_cli.experiments.stickslip import tau_cutoff_fit

    rng_ = np.random.default_rng(6)
    k = np.arange(5, 1001, dtype=float)
    law = k**-1.5 * np.exp(-k / 50.0)
    tau = np.r_[rng_.choice(k, size=20_000, p=law / law.sum()), np.full(3000, 5.0)]
    x, x_err, tau_star, _ = tau_cutoff_fit(tau, 10_000.0, 5)  # k_max: a tenth of the run length
    p = k**-x * np.exp(-k / tau_star)
    p /= p.sum()
    assert np.sum(p * np.log(k)) == pytest.approx(np.mean(np.log(tau)), rel=1e-9)
    assert np.sum(p * k) == pytest.approx(np.mean(tau), rel=1e-9)
    later = tau_cutoff_fit(tau, 10_000.0, 6)
    assert abs(later[0] - x) > 10 * x_err
