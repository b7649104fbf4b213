"""The three-dimensional silo of docs/model.md section 9: the exact facts of the NumPy
reference (sam_cli.reference.propagate_silo_3d), the silo and sweep kernels held to
its bits, and what `sam silo` and `sam sweep-rc` make of them in 3D."""

import math
from pathlib import Path

import numpy as np
import pytest

from conftest import make_spec
from sam_cli import laws, rng
from sam_cli.lattice import on_lattice_3d, q_model_screening_length_3d, row_size, total_grains
from sam_cli.reference import propagate_silo_3d, simplex_fractions

pytestmark = pytest.mark.xdist_group("three_d")  # one worker compiles the 3D kernels once for both files

UNIFORM = (laws.UNIFORM, 0.25, 0.5, 2.0)
FIXED = (laws.FIXED, 0.25, 0.5, 2.0)
SIMPLEX = (laws.SIMPLEX, 0.25, 0.5, 2.0)
KEYS = rng.silo_keys(7, 0, 6)


@pytest.mark.parametrize("R_c, law", [(None, UNIFORM), (0.3, UNIFORM), (0.0, UNIFORM), (None, SIMPLEX)])
def test_every_grains_weight_ends_on_the_plate_or_in_a_wall(R_c, law):
    for key in KEYS:
        s = propagate_silo_3d(key, 3, 14, False, law, R_c, 0.7)
        assert s.W + s.absorbed == pytest.approx(0.7 * total_grains(3, 14, False, 3), rel=1e-13)
        for n in range(15):
            mask = on_lattice_3d(3, n, False)
            assert np.all(s.w[n][mask] > 0) and np.all(s.w[n][~mask] == 0)


def test_a_periodic_lattice_carries_every_grain_of_each_row_above_it():
    for R_c in (None, 0.2):
        s = propagate_silo_3d(KEYS[0], 3, 12, True, UNIFORM, R_c, 1.0)
        n = np.arange(13)
        assert np.allclose(s.row_sums, 16 * (n + 1), rtol=1e-13, atol=0)  # (L + 1)^2 grains a row


def test_a_threshold_of_one_or_more_never_slips():
    for key in KEYS[:3]:
        free = propagate_silo_3d(key, 3, 16, False, UNIFORM, None, 1.0)
        for R_c in (1.0, 2.5):
            held = propagate_silo_3d(key, 3, 16, False, UNIFORM, R_c, 1.0)
            assert held.w.tobytes() == free.w.tobytes() and held.absorbed == free.absorbed


def mean_recursion(L, H, w_g=1.0):
    """w(x, y, n) = w_g + the quarter of each upper neighbour's load, nothing from beyond the walls."""
    ncols = 2 * L + 1
    w = np.zeros((H + 1, ncols + 2, ncols + 2))
    for n in range(H + 1):
        mask = np.pad(on_lattice_3d(L, n, False), 1)
        above = w[n - 1] if n else np.zeros_like(w[0])
        got = 0.25 * (np.roll(above, (1, 1), (0, 1)) + np.roll(above, (1, -1), (0, 1))
                      + np.roll(above, (-1, 1), (0, 1)) + np.roll(above, (-1, -1), (0, 1)))
        w[n] = np.where(mask, w_g + got, 0.0)
    return w[:, 1:-1, 1:-1]


def test_the_fixed_law_is_the_mean_recursion_and_the_ensemble_mean_follows_it():
    L, H = 3, 12
    exact = mean_recursion(L, H)
    fixed = propagate_silo_3d(KEYS[0], L, H, False, FIXED, None, 1.0)
    assert np.allclose(fixed.w, exact, rtol=1e-14, atol=0)
    runs = np.array([propagate_silo_3d(k, L, H, False, UNIFORM, None, 1.0).row_sums
                     for k in rng.silo_keys(11, 0, 300)])
    mean, err = runs.mean(axis=0), runs.std(axis=0, ddof=1) / math.sqrt(len(runs))
    assert np.all(np.abs(mean - exact.sum(axis=(1, 2)))[1:] <= 4.5 * err[1:])


def test_the_mean_profile_saturates_with_the_separable_screening_length():
    """W(n+2) - W(n) (rows of one parity: even and odd rows hold different numbers of
    grains) falls by cos(pi / (2L + 2))^4 every two rows: lambda_3D(L) = lambda_2D(L) / 2."""
    for L in (2, 3, 5):
        # deep enough for the next mode to be gone (relative 1e-8), not so deep that the
        # differences drown in the roundings of W (the slowest mode is still 1e-9 of W)
        W = mean_recursion(L, round(20 * q_model_screening_length_3d(L)) + 4).sum(axis=(1, 2))
        step = W[2:] - W[:-2]
        n = step.size - 3
        ratio = step[n + 2] / step[n]
        assert ratio == pytest.approx(math.cos(math.pi / (2 * L + 2)) ** 4, rel=1e-6)
        assert -2 / math.log(ratio) == pytest.approx(q_model_screening_length_3d(L), rel=1e-5)


def test_the_simplex_fractions_are_uniform_on_the_simplex():
    with np.errstate(over="ignore"):
        draws = rng.site_draw(rng.row_key(KEYS[0], 3, rng.PURPOSE_Q), np.arange(200_000))
    f = np.array(simplex_fractions(draws))
    f = np.vstack([f, 1.0 - f.sum(axis=0)])
    assert np.all(f >= 0)
    n = f.shape[1]
    for k in range(4):  # Dirichlet(1, 1, 1, 1): mean 1/4, variance 3/80, fourth central moment known
        m, v = f[k].mean(), f[k].var()
        assert abs(m - 0.25) < 4 * math.sqrt(3 / 80 / n)
        mu4 = 0.25 ** 4 - 4 * 0.25 ** 3 * 0.25 + 6 * 0.25 ** 2 / 10 - 4 * 0.25 / 20 + 1 / 35  # E (f - 1/4)^4
        assert abs(v - 3 / 80) < 4 * math.sqrt((mu4 - (3 / 80) ** 2) / n)


@pytest.mark.slow
@pytest.mark.parametrize("a", [0.3, 2.0, 7.0])
def test_the_3d_beta_law_draws_two_independent_beta_variates(a):
    """About 10^6 grains of the 3D kernel's beta law (q_x, q_y fields at R_c = 1, which never
    slips: the draws themselves, each from the halves of one hash, docs/model.md section 9; the
    kernel with the slip rule, which the other beta cases compile): each axis against
    the exact CDF of Beta(a, a) by Kolmogorov-Smirnov (a p-value below 1e-4 fails), and q_x,
    q_y of a grain uncorrelated (4 sigma)."""
    stats = pytest.importorskip("scipy.stats")
    import sam_cli as sam

    L, H, silos = 20, 119, 10
    spec = sam.load_spec("configs/silo_3d.toml", {
        "grains.q_law": "beta", "grains.q_beta_a": a, "arching.R_c": 1.0, "lattice.L": L, "lattice.H": H,
        "ensemble.n_silos": silos, "observables.fields": silos, "observables.profile": False,
        "observables.hist_W": False, "observables.hist_w_bottom": False})
    fields_q = sam.run(spec).data["fields/q"]
    grains = np.array([on_lattice_3d(L, n, False) for n in range(H + 1)])
    qx, qy = fields_q[:, :, 0][:, grains].ravel(), fields_q[:, :, 1][:, grains].ravel()
    assert qx.size == silos * total_grains(L, H, False, 3)
    assert np.all((qx >= 0.0) & (qx <= 1.0) & (qy >= 0.0) & (qy <= 1.0))
    for q in (qx, qy):
        assert stats.kstest(q, stats.beta(a, a).cdf).pvalue > 1e-4
    assert abs(np.corrcoef(qx, qy)[0, 1]) < 4 / math.sqrt(qx.size)


def test_rows_hold_the_square_of_the_2d_count():
    for L, n, periodic in ((3, 0, False), (3, 1, False), (4, 5, True)):
        assert on_lattice_3d(L, n, periodic).sum() == row_size(L, n, periodic) ** 2


def _v2_at_depth(law, H, seed, L=7, n=200):
    """<v^2> of v = w / E[w] in row H of a periodic lattice (E[w] = (H + 1) w_g), and its error over silos
    (the kernel: the reference's bits, tests above)."""
    from sam_cli.experiments.silo import kernel_arguments, kernel_pass

    name = "simplex" if law[0] == laws.SIMPLEX else "uniform"
    spec = make_spec(L=L, H=H, boundary="periodic", law=name, n_silos=n, seed=seed, dimension=3)
    bottom = kernel_pass(spec, kernel_arguments(spec), 0, n, bottom=True)["bottom_rows"]
    per_silo = np.mean((bottom[:, on_lattice_3d(L, H, True)] / (H + 1)) ** 2, axis=1)
    return np.mean(per_silo), np.std(per_silo, ddof=1) / math.sqrt(n)


@pytest.mark.parametrize("law, name", [(SIMPLEX, "simplex"), (UNIFORM, "separable")])
def test_the_second_moment_is_the_exact_recursions_at_every_depth_and_in_the_limit(law, name):
    """<v^2> in row H of the periodic 3D pure q-model (L = 7: 8 x 8 grains a row) against the exact
    recursion of the two-point function (sam_cli.lattice.second_moment_3d, docs/model.md section 9)
    at each of five depths on independent silos, within 4 of their errors; and the limit of the five,
    extrapolated by sam_cli.limits, against the recursion's deep limit on this lattice: 5/4 P/(P + 1/4)
    = 1.2451 for the simplex law (P = 64 grains: no correlations between neighbours) and 1.3651 for
    the separable uniform law, whose neighbours are correlated (1.3748 on an infinite row), so that
    the uncorrelated 27/20 is not its limit: at H = 320 (exact 1.3593) the measurement is above 27/20
    by more than 4 errors."""
    from sam_cli import limits
    from sam_cli.lattice import deep_second_moment_3d, same_site_moments_3d, second_moment_3d

    depths = [20, 40, 80, 160, 320]
    moments = same_site_moments_3d(name, 1 / 3)
    exact = second_moment_3d(moments, 8, depths)
    # 2000 silos at H = 320: an error of 0.002, to tell the exact 1.3593 there from 27/20
    m, e = zip(*(_v2_at_depth(law, H, seed=100 + j, n=2000 if H == 320 else 200) for j, H in enumerate(depths)))
    assert all(abs(a - b) < 4 * s for a, b, s in zip(m, exact, e)), list(zip(m, exact, e))
    found = limits.limit(depths, m, limits.independent_covariance(e))
    deep = deep_second_moment_3d(moments, 8)
    assert found.converged, found.reason
    assert abs(found.value - deep) < 4 * found.total and found.total < 0.03, (found.value, found.stat, found.syst, deep)
    if name == "simplex":
        assert deep == pytest.approx(5 / 4 * 64 / 64.25, rel=1e-12)
    else:
        assert deep == pytest.approx(1.36508, abs=1e-5) and m[-1] - 27 / 20 > 4 * e[-1]


# The kernel (sam_cli/kernels/silo3d.py) against the reference, and what a run of it gives.
# The (law, slip rule) pairs are few: each compiles its own kernel (about 10 s).
KERNEL_CASES = [
    ("uniform", "absorbing", 0.4, 1.0), ("band", "periodic", None, 0.37), ("beta", "absorbing", 0.25, 1.0),
    ("fixed", "periodic", 0.0, 1.0), ("simplex", "absorbing", None, 1.0),
    ("simplex", "periodic", None, 0.5),
]


@pytest.mark.parametrize("law, boundary, R_c, w_g", KERNEL_CASES)
def test_the_kernel_gives_the_references_bits(law, boundary, R_c, w_g):
    """Every output of the 3D kernel's pass (W, wall load, profile pieces, histogram,
    per-silo rows and bottom plates, fields) equals the NumPy reference's, bit for bit,
    for a number of silos that is not a multiple of the lanes."""
    from sam_cli.experiments.silo import kernel_arguments, kernel_pass

    L, H, N = 3, 17, 21
    spec = make_spec(L=L, H=H, boundary=boundary, law=law, R_c=R_c, w_g=w_g, n_silos=N, seed=11, dimension=3)
    args = kernel_arguments(spec)
    ncols = 2 * L + (2 if boundary == "periodic" else 1)
    outs, fields = [], []
    for numpy in (False, True):
        fw, fq = np.zeros((3, H + 1, ncols, ncols)), np.zeros((3, H + 1, 2, ncols, ncols))
        outs.append(kernel_pass(spec, args, 0, N, np.array([0, 5, 16, N]), np.linspace(0.5, 1.5, 11), True, True,
                                fw, fq, numpy=numpy))
        fields.append((fw, fq))
    kernel, numpy = outs
    assert kernel.keys() == numpy.keys()
    for name in ("W", "absorbed", "row_sums", "bottom_rows"):
        assert np.array_equal(kernel[name], numpy[name]), name
    for a, b in zip(kernel["pieces"], numpy["pieces"]):
        assert a.count == b.count and np.array_equal(a.mean, b.mean) and np.array_equal(a.m2, b.m2)
    assert np.array_equal(kernel["w_counts"].counts, numpy["w_counts"].counts)
    assert (kernel["w_counts"].underflow, kernel["w_counts"].overflow) == (numpy["w_counts"].underflow,
                                                                          numpy["w_counts"].overflow)
    assert all(np.array_equal(a, b) for a, b in zip(fields[0], fields[1])) and fields[0][0].any()
    if boundary == "absorbing":
        assert np.all(kernel["absorbed"] > 0)
        mass = w_g * total_grains(L, H, False, 3)
        assert np.max(np.abs(kernel["W"] + kernel["absorbed"] - mass)) < 1e-13 * mass


@pytest.mark.parametrize("boundary", ["absorbing", "periodic"])
def test_the_slip_rule_at_a_threshold_of_one_is_the_pure_q_model_bit_for_bit(boundary):
    """With the slip logic forced on (not only the shortcut that compiles none for R_c >= 1)."""
    from sam_cli.experiments.silo import kernel_arguments, run_chunk

    pure = make_spec(L=4, H=20, boundary=boundary, n_silos=40, dimension=3)
    held = make_spec(L=4, H=20, boundary=boundary, R_c=1.0, n_silos=40, dimension=3)
    ncols = 9 if boundary == "absorbing" else 10
    got = []
    for spec, args in ((pure, kernel_arguments(pure)), (held, dict(kernel_arguments(held), arching=True, R_c=1.0))):
        fw, fq = np.zeros((40, 21, ncols, ncols)), np.zeros((40, 21, 2, ncols, ncols))
        got.append(run_chunk(spec, args, 0, 40, True, True, fw, fq) + (fw, fq))
    for a, b in zip(*got):
        assert np.array_equal(a, b)


def test_runs_do_not_depend_on_threads_chunks_or_the_silo_alone():
    """Two chunks and a short third, with 1 and 2 threads: the same results, and each
    silo equals that silo computed alone."""
    import numba

    from sam_cli.experiments.silo import chunk_size, kernel_arguments, run_chunk, run_silo

    L, H = 1, 40_000
    chunk = chunk_size(H, 3, 3)
    N = 2 * chunk + 5
    spec = make_spec(L=L, H=H, R_c=0.3, n_silos=N, seed=77, dimension=3)
    results = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        results.append(run_silo(spec))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    one, two = results
    for name in one.datasets:
        assert np.array_equal(one.datasets[name].data, two.datasets[name].data), name
    args = kernel_arguments(spec)
    for s in (0, chunk - 1, chunk, 2 * chunk, N - 1):
        W, absorbed, _, _ = run_chunk(spec, args, s, 1, False, False)
        assert W[0] == one.datasets["silo/W"].data[s] and absorbed[0] == one.datasets["silo/absorbed"].data[s], s


SMALL_3D = {"ensemble.n_silos": 300, "lattice.L": 4, "lattice.H": 30, "observables.fields": 2}


def test_3d_fields_and_figures(tmp_path):
    """A 3D run keeps its fields as 3D arrays, counts the grains of the 3D lattice, and `sam plot`
    draws the slice and the bottom plate of each kept field."""
    import sam_cli as sam

    whole = sam.run(sam.load_spec("configs/silo_3d.toml", SMALL_3D))
    assert whole.data["fields/w"].shape == (2, 31, 9, 9) and whole.data["fields/q"].shape == (2, 31, 2, 9, 9)
    assert whole.summary["n_grains"] == total_grains(4, 30, False, 3)
    assert np.array_equal(whole.data["silo/grains_per_row"], [row_size(4, n, False) ** 2 for n in range(31)])
    names = set(sam.plot(whole, out=tmp_path / "figs"))
    assert {"slice_0", "plate_0", "slice_1", "plate_1", "w_bottom", "janssen", "W_hist"} <= names


def test_a_campaign_compares_the_two_dimensions(tmp_path):
    """`lattice.dimension` is a campaign axis like any key: each point is the run of its spec."""
    import sam_cli as sam

    from test_api import assert_same_results

    base = {"ensemble.n_silos": 200, "lattice.H": 20, "observables.fields": 0}
    (tmp_path / "base.toml").write_text(
        Path("configs/silo.toml").read_text().replace("H = 200", "H = 20").replace("n_silos = 10000", "n_silos = 200")
        .replace("fields = 4", "fields = 0"))
    (tmp_path / "c.toml").write_text('kind = "campaign"\nbase = "base.toml"\n[grid]\n"lattice.dimension" = [2, 3]\n'
                                     f'"lattice.L" = [3, 5]\n[output]\ndir = "{tmp_path / "out"}"\n')
    sam.campaign_run(tmp_path / "c.toml")
    table = sam.campaign_gather(tmp_path / "c.toml")
    assert list(table.data["campaign/lattice.dimension"]) == [2, 2, 3, 3]
    point = sam.open(tmp_path / "out" / "point-003.h5")
    alone = sam.run(sam.load_spec("configs/silo.toml", base | {"lattice.dimension": 3, "lattice.L": 5}, seed=point.spec.seed))
    assert_same_results(point, alone)


P_V_POINTS = (0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)


def _gamma_cdf(v, N=4):
    """The distribution function of Coppersmith et al.'s P(v) = N^N v^(N-1) e^(-N v) / (N-1)!."""
    return 1 - math.exp(-N * v) * sum((N * v) ** j / math.factorial(j) for j in range(N))


def _deep_cdf(law):
    """P(v < x) at the points P_V_POINTS, v = w / ((H + 1) w_g) on the bottom row of a periodic 3D lattice
    (L = 15, 256 grains a row), extrapolated over five depths 40 .. 640 (400 silos each, independent seeds)
    by sam_cli.limits: a Limit per point. The error of a depth's value is that of its per-silo fractions."""
    from sam_cli import limits
    from sam_cli.experiments.silo import kernel_arguments, kernel_pass

    L, n, depths = 15, 400, [40, 80, 160, 320, 640]
    values = []
    for j, H in enumerate(depths):
        spec = make_spec(L=L, H=H, boundary="periodic", law=law, n_silos=n, seed=200 + j, dimension=3)
        bottom = kernel_pass(spec, kernel_arguments(spec), 0, n, bottom=True)["bottom_rows"]
        v = bottom[:, on_lattice_3d(L, H, True)] / (H + 1)
        per_silo = np.array([(v < x).mean(axis=1) for x in P_V_POINTS])
        values.append((per_silo.mean(axis=1), per_silo.std(axis=1, ddof=1) / math.sqrt(n)))
    return [limits.limit(depths, [m[k] for m, _ in values], limits.independent_covariance([e[k] for _, e in values]))
            for k in range(len(P_V_POINTS))]


def test_the_simplex_laws_deep_distribution_is_coppersmiths():
    """Coppersmith et al. (Phys. Rev. E 53, 4673 (1996)) show that with the fractions uniform on the
    simplex the deep distribution of v = w / <w> is exactly P(v) = N^N v^(N-1) e^(-N v) / (N-1)!,
    N = 4 here (docs/model.md section 9). Its distribution function at seven points, each the depth
    limit (every acceptable correction form, its systematic error measured), within 4 total errors
    (measured: -0.6 .. +1.1); the separable uniform law, whose <v^2> is 1.365 rather than 5/4, is
    told apart (measured: 7 to 15 total errors off at every point)."""
    for x, found in zip(P_V_POINTS, _deep_cdf("simplex")):
        assert found.converged, (x, found.reason)
        assert abs(found.value - _gamma_cdf(x)) < 4 * limits_total(found), (x, found.value, found.stat, found.syst)
        assert limits_total(found) < 0.01
    off = [abs(f.value - _gamma_cdf(x)) / limits_total(f) for x, f in zip(P_V_POINTS, _deep_cdf("uniform")) if f.converged]
    assert off and max(off) > 6, off


def limits_total(found):
    from sam_cli import limits

    return limits.total(found.stat, found.syst)


# sam sweep-rc in three dimensions (kernels/sweep3d.py)

def sweep_spec_3d(lo=0.2, hi=0.8, L=3, H=20, boundary="absorbing", law="uniform", n=3, seed=5, mode="exact", dR=None):
    from sam_cli import spec as specs

    sweep = dict(R_c_min=lo, R_c_max=hi, mode=mode) | ({"dR": dR} if dR else {})
    data = dict(kind="sweep-rc", seed=seed, lattice=dict(L=L, H=H, boundary=boundary, dimension=3),
                grains=dict(q_law=law), ensemble=dict(n_silos=n), sweep=sweep)
    return specs.resolve(specs.validate(data, "test"))


def direct_run(spec, silo, R_c, fields=False):
    """W of silo `silo` at R_c by the 3D silo kernel (what `sam silo` computes), with its fields if asked."""
    from sam_cli.experiments.silo import kernel_arguments, run_chunk

    lat = spec.lattice
    s = make_spec(L=lat.L, H=lat.H, boundary=lat.boundary, law=spec.grains.q_law, R_c=R_c, n_silos=silo + 1,
                  seed=spec.seed, dimension=3)
    ncols = 2 * lat.L + (2 if lat.boundary == "periodic" else 1)
    fw, fq = np.zeros((silo + 1, lat.H + 1, ncols, ncols)), np.zeros((silo + 1, lat.H + 1, 2, ncols, ncols))
    W = run_chunk(s, kernel_arguments(s), 0, silo + 1, False, False, fw, fq)[0][silo]
    return (W, fw[silo], fq[silo]) if fields else W


@pytest.mark.parametrize("boundary, law", [("absorbing", "uniform"), ("periodic", "uniform"), ("absorbing", "beta")])
def test_the_3d_breakpoint_table_is_the_direct_runs_bit_for_bit(boundary, law):
    """At random R_c, at every sampled breakpoint and one double either side of it, W from the
    table is the direct run's; the light cone gives the whole rows' table."""
    from sam_cli.experiments.sweep_rc import sweep_silos

    spec = sweep_spec_3d(boundary=boundary, law=law, n=2)
    gen = np.random.default_rng(1)
    tables = sweep_silos(spec, 0, 2)
    for silo, table in enumerate(tables):
        assert table["R_c"][0] == 0.2 and np.all(np.diff(table["R_c"]) > 0) and table["R_c"].size > 50
        picks = gen.choice(table["R_c"][1:], size=8, replace=False)
        probes = list(gen.uniform(0.2, 0.8, 8)) + list(picks) + [np.nextafter(b, 0) for b in picks] + [0.8]
        for R_c in probes:
            assert direct_run(spec, silo, R_c) == table["W"][np.searchsorted(table["R_c"], R_c, side="right") - 1]
    for cone, full in zip(tables, sweep_silos(spec, 0, 2, full=True)):
        for key in ("R_c", "W", "flips"):
            assert np.array_equal(cone[key], full[key])
        assert np.all(np.abs(cone["dW"] - full["dW"])[1:] <= cone["dW_bound"][1:] + full["dW_bound"][1:])


def exact_W_3d(w_field, q_field, L, H, w_g=1):
    """W in exact rational arithmetic for the fractions of a 3D field (absorbing walls)."""
    from fractions import Fraction

    ncols = 2 * L + 1
    prev = {}
    for n in range(H + 1):
        row = {}
        for cx in range(n % 2, ncols, 2):
            for cy in range(n % 2, ncols, 2):
                w = Fraction(w_g)
                for (dx, dy) in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
                    sx, sy = cx - dx, cy - dy
                    if (sx, sy) in prev:
                        qx, qy = Fraction(q_field[n - 1, 0, sx, sy]), Fraction(q_field[n - 1, 1, sx, sy])
                        w += prev[sx, sy] * (qx if dx > 0 else 1 - qx) * (qy if dy > 0 else 1 - qy)
                row[cx, cy] = w
        prev = row
    return sum(prev.values())


def test_the_jumps_of_w_hold_their_rounding_bounds_in_exact_arithmetic():
    """Each jump dW of a 3D sweep against the exact difference of the two configurations' W (rational
    arithmetic): within its bound, and the smallest jumps (about 1e-15 of W, where W(after) - W(before)
    in doubles is rounding noise) resolved to 10 %."""
    from fractions import Fraction

    from sam_cli.experiments.sweep_rc import sweep_silos

    L, H, N = 3, 30, 40
    spec = sweep_spec_3d(L=L, H=H, lo=0.05, hi=0.95, n=N, seed=11)
    tiny = 0
    for silo, table in enumerate(sweep_silos(spec, 0, N)):
        delta = np.abs(table["dW"][1:]) / table["W"][:-1]
        small = np.flatnonzero((delta > 3e-16) & (delta < 3e-15) & (np.abs(table["dW"][1:]) > 10 * table["dW_bound"][1:]))
        rows = set(small + 1) | (set(range(1, table["R_c"].size, 25)) if silo < 2 else set())
        for k in sorted(rows):
            after = table["R_c"][k]
            exact = exact_W_3d(*direct_run(spec, silo, after, True)[1:], L, H) - \
                exact_W_3d(*direct_run(spec, silo, np.nextafter(after, 0), True)[1:], L, H)
            error = abs(Fraction(table["dW"][k]) - exact)
            assert error <= Fraction(table["dW_bound"][k]), (silo, k)
            if k - 1 in small:
                tiny += 1
                assert exact != 0 and error < abs(exact) / 10
    assert tiny > 0


SWEEP_3D = {"lattice.dimension": 3, "lattice.L": 3, "lattice.H": 24, "ensemble.n_silos": 70, "sweep.perturbations": 50}


@pytest.mark.parametrize("config, overrides", [("configs/sweep_rc.toml", SWEEP_3D),
                                               ("configs/silo_3d.toml", {"ensemble.n_silos": 9000})])
def test_3d_shards_checkpoints_reproduce_and_plots(tmp_path, config, overrides):
    """A 3D sweep and a 3D silo run: three shards merge into the whole run's numbers; a run stopped
    after its first chunk and resumed from its checkpoint is the whole run; `sam reproduce` finds the
    file identical; `sam plot` draws its figures."""
    import sam_cli as sam
    from sam_cli.api import Stopped

    from test_api import assert_same_results

    spec = sam.load_spec(config, overrides, seed=3)
    whole = sam.run(spec)
    paths = []
    for k in range(1, 4):
        paths.append(tmp_path / f"shard{k}.h5")
        sam.save(sam.run(spec, shard=(k, 3)), paths[-1])
    assert_same_results(sam.merge(paths), whole)
    checkpoint = tmp_path / "run.partial"
    with pytest.raises(Stopped) as stopped:
        sam.run(spec, checkpoint=checkpoint, stop=lambda: True)
    assert 0 < stopped.value.done < stopped.value.total and checkpoint.exists()
    assert_same_results(sam.run(spec, checkpoint=checkpoint, resume=True), whole)
    sam.save(whole, tmp_path / "whole.h5")
    assert sam.reproduce(tmp_path / "whole.h5").identical
    assert sam.plot(tmp_path / "whole.h5", out=tmp_path / "figs")
