"""The numba kernel against the NumPy reference, and the exact facts of docs/model.md sections 7-8."""

import numpy as np
import pytest

from conftest import fields_of, make_spec
from sam_cli import rng
from sam_cli.experiments.silo import kernel_arguments, run_chunk
from sam_cli.lattice import grains_in_row, on_lattice, total_grains
from sam_cli.reference import propagate_silo


@pytest.mark.parametrize("boundary", ["absorbing", "periodic"])
@pytest.mark.parametrize("law", ["uniform", "band", "beta", "fixed"])
@pytest.mark.parametrize("R_c", [None, 0.0, 0.4])
def test_kernel_equals_reference_bit_for_bit(boundary, law, R_c):
    spec = make_spec(L=4, H=15, boundary=boundary, law=law, R_c=R_c, n_silos=5)
    W, absorbed, row_sums, fw, fq = fields_of(spec)
    args = kernel_arguments(spec)
    keys = rng.silo_keys(spec.seed, 0, 5)
    for s, key in enumerate(keys):
        ref = propagate_silo(
            key, args["L"], args["H"], args["periodic"], args["law"], R_c, 1.0,
        )
        assert ref.W == W[s] and ref.absorbed == absorbed[s]
        assert np.array_equal(ref.row_sums, row_sums[s])
        assert np.array_equal(ref.w, fw[s]) and np.array_equal(ref.q, fq[s])


@pytest.mark.parametrize("R_c", [1.0, 1.5])
@pytest.mark.parametrize("boundary", ["absorbing", "periodic"])
def test_threshold_at_least_one_is_the_pure_q_model_bit_for_bit(R_c, boundary):
    pure = fields_of(make_spec(boundary=boundary, n_silos=20))
    slip = make_spec(boundary=boundary, R_c=R_c, n_silos=20)
    # Force the slip logic on, so this checks the rule itself, not only the
    # shortcut that skips it for R_c >= 1.
    args = dict(kernel_arguments(slip), arching=True, R_c=R_c)
    from sam_cli.lattice import n_columns

    shape = (20, 13, n_columns(4, boundary == "periodic"))
    fw, fq = np.zeros(shape), np.zeros(shape)
    W, absorbed, row_sums, _ = run_chunk(slip, args, 0, 20, True, False, fw, fq)
    assert np.array_equal(W, pure[0]) and np.array_equal(fq, pure[4]) and np.array_equal(fw, pure[3])


@pytest.mark.parametrize("R_c", [None, 0.0, 0.3])
@pytest.mark.parametrize("law", ["uniform", "beta"])
def test_mass_conservation_per_silo(R_c, law):
    spec = make_spec(L=6, H=60, law=law, R_c=R_c, n_silos=200)
    W, absorbed, _, _ = run_chunk(spec, kernel_arguments(spec), 0, 200, False, False)
    mass = total_grains(6, 60, False)
    assert np.max(np.abs(W + absorbed - mass)) / mass < 1e-13


@pytest.mark.parametrize("R_c", [None, 0.5])
def test_deep_silo_conserves_mass_to_1e_12(R_c):
    """docs/model.md section 8: H of 1e5 and more."""
    spec = make_spec(L=3, H=200_000, R_c=R_c, n_silos=4)
    W, absorbed, _, _ = run_chunk(spec, kernel_arguments(spec), 0, 4, False, False)
    mass = total_grains(3, 200_000, False)
    assert np.all(np.abs(W + absorbed - mass) / mass < 1e-12)
    assert np.all(W > 0)


@pytest.mark.parametrize("R_c", [None, 0.0, 0.25, 0.9])
def test_periodic_rows_carry_grains_times_depth_in_every_realisation(R_c):
    spec = make_spec(L=5, H=80, boundary="periodic", R_c=R_c, n_silos=100)
    _, absorbed, row_sums, _ = run_chunk(spec, kernel_arguments(spec), 0, 100, True, False)
    n = np.arange(81)
    expected = grains_in_row(5, n, True) * (n + 1.0)
    assert np.all(absorbed == 0)
    assert np.max(np.abs(row_sums - expected) / expected) < 1e-13


def _incoming(fw, fq, periodic):
    """w+ and w- of every site, recomputed from the stored fields."""
    share_right = fq * fw
    share_left = fw - share_right
    if periodic:
        w_plus = np.roll(share_right, 1, axis=-1)
        w_minus = np.roll(share_left, -1, axis=-1)
    else:
        w_plus = np.zeros_like(fw)
        w_minus = np.zeros_like(fw)
        w_plus[..., 1:] = share_right[..., :-1]
        w_minus[..., :-1] = share_left[..., 1:]
    out_p, out_m = np.zeros_like(fw), np.zeros_like(fw)
    out_p[:, 1:], out_m[:, 1:] = w_plus[:, :-1], w_minus[:, :-1]
    return out_p, out_m


@pytest.mark.parametrize("boundary", ["absorbing", "periodic"])
def test_tie_rule_with_fixed_law_and_zero_threshold(boundary):
    """docs/model.md sections 3, 8: a site with w+ == w- never slips; with R_c = 0 every other site does."""
    spec = make_spec(L=6, H=40, boundary=boundary, law="fixed", R_c=0.0, n_silos=1)
    _, _, _, fw, fq = fields_of(spec)
    w_plus, w_minus = _incoming(fw, fq, boundary == "periodic")
    sites = np.stack([on_lattice(6, n, boundary == "periodic") for n in range(41)])[None]
    tie = sites & (w_plus == w_minus)
    unequal = sites & (w_plus != w_minus)
    assert np.all(fq[tie] == 0.5)
    assert np.all((fq[unequal] == 0.0) | (fq[unequal] == 1.0))
    assert np.all(fq[unequal] == (w_plus[unequal] > w_minus[unequal]))
    if boundary == "periodic":
        assert not unequal.any()  # translation invariance: ties everywhere
    else:
        assert unequal.any()  # the walls break the ties


def test_zero_threshold_random_law_slips_every_untied_site():
    spec = make_spec(L=5, H=30, law="uniform", R_c=0.0, n_silos=3)
    _, _, _, fw, fq = fields_of(spec)
    w_plus, w_minus = _incoming(fw, fq, False)
    sites = np.stack([on_lattice(5, n, False) for n in range(31)])[None]
    unequal = sites & (w_plus != w_minus)
    assert unequal.sum() > 0.8 * sites[:, 1:].sum()
    assert np.all(fq[unequal] == (w_plus[unequal] > w_minus[unequal]))
    # a wall grain fed nothing (its neighbour slipped away) is a 0 == 0 tie
    tie = sites & (w_plus == w_minus)
    assert np.all((fq[tie] > 0) & (fq[tie] < 1))


def test_several_chunks_are_the_same_for_any_thread_count_and_silo_by_silo():
    """A run of more silos than one kernel call holds (3 chunks, the last
    one short) gives identical results with 1 and 2 threads, and each silo
    equals that silo computed alone."""
    import numba

    from sam_cli.experiments.silo import chunk_size, run_silo

    L, H = 2, 70_000
    chunk = chunk_size(H, 2 * L + 1)
    N = 2 * chunk + 17
    spec = make_spec(L=L, H=H, R_c=0.3, n_silos=N, seed=77)
    results = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        results.append(run_silo(spec))
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    one, two = results
    assert one.datasets.keys() == two.datasets.keys()
    for name in one.datasets:
        assert np.array_equal(one.datasets[name].data, two.datasets[name].data), name
    for key, value in one.summary.items():
        assert value == two.summary[key] or (value != value and two.summary[key] != two.summary[key]), key
    args = kernel_arguments(spec)
    for s in list(range(0, N, 7)) + [chunk - 1, chunk, 2 * chunk, N - 1]:
        W, absorbed, _, bottom = run_chunk(spec, args, s, 1, False, True)
        assert W[0] == one.datasets["silo/W"].data[s] and absorbed[0] == one.datasets["silo/absorbed"].data[s], s


def test_deep_weighted_silo_equals_the_reference_and_sums_the_wall_load_exactly():
    """w_g != 1, H = 20 000: kernel == reference bit for bit, and the wall
    load equals math.fsum of the absorbed shares to the last bit or so,
    where a plain running sum is off by many rounding units."""
    import math

    w_g = 0.37
    spec = make_spec(L=3, H=20_000, R_c=0.45, n_silos=2, seed=9, w_g=w_g)
    args = kernel_arguments(spec)
    W, absorbed, row_sums, _ = run_chunk(spec, args, 0, 2, True, False)
    for s, key in enumerate(rng.silo_keys(spec.seed, 0, 2)):
        ref = propagate_silo(key, args["L"], args["H"], args["periodic"], args["law"], 0.45, w_g)
        assert ref.W == W[s] and ref.absorbed == absorbed[s] and np.array_equal(ref.row_sums, row_sums[s])
        exact = math.fsum(ref.wall_shares)
        ulp = math.ulp(exact)
        assert abs(absorbed[s] - exact) <= ulp
        plain = 0.0
        for x in ref.wall_shares:
            plain += x
        assert abs(plain - exact) > 4 * ulp  # a plain sum would not do


@pytest.mark.parametrize("N, boundary", [(1, "absorbing"), (5, "periodic"), (17, "absorbing"), (100, "periodic"), (1000, "absorbing")])
def test_observables_summed_in_the_pass_equal_numpy_on_the_per_silo_rows(N, boundary):
    """The profile's moments (pieces cut at blocks and jackknife groups) and
    the w(i, H) histogram, accumulated inside the kernel's pass for any
    number of silos (fewer than the lanes, not a multiple of them), equal
    Moments.of and Counts.of on the per-silo rows bit for bit."""
    from sam_cli.experiments.silo import BLOCK, group_bounds, kernel_pass
    from sam_cli.statistics import Counts, Moments

    L, H = 6, 41
    spec = make_spec(L=L, H=H, boundary=boundary, R_c=0.4, n_silos=N, seed=3)
    bounds = group_bounds(N)
    starts = sorted(set(range(0, N, BLOCK)) | set(bounds[1:-1]))
    edges = np.linspace(0.3, 1.7, 29)
    out = kernel_pass(spec, kernel_arguments(spec), 0, N, np.array(starts + [N]), edges, rows=True, bottom=True)
    assert len(out["pieces"]) == len(starts)
    for p0, p1, moments in zip(starts, starts[1:] + [N], out["pieces"]):
        ref = Moments.of(out["row_sums"][p0:p1])
        assert moments.count == ref.count == p1 - p0
        assert np.array_equal(moments.mean, ref.mean) and np.array_equal(moments.m2, ref.m2)
    mask = on_lattice(L, H, boundary == "periodic")
    ref = Counts.of(out["bottom_rows"][:, mask] / (out["W"][:, None] / mask.sum()), edges)
    got = out["w_counts"]
    assert np.array_equal(got.counts, ref.counts) and (got.underflow, got.overflow) == (ref.underflow, ref.overflow)
    assert N < 100 or (ref.underflow > 0 and ref.overflow > 0)
    alone = [run_chunk(spec, kernel_arguments(spec), s, 1, True, True) for s in range(0, N, max(1, N // 7))]
    for s, (W, _, rows, bottom) in zip(range(0, N, max(1, N // 7)), alone):
        assert W[0] == out["W"][s] and np.array_equal(rows[0], out["row_sums"][s]) and np.array_equal(bottom[0], out["bottom_rows"][s])


@pytest.mark.parametrize("law, boundary, R_c, w_g", [
    ("uniform", "absorbing", 0.4, 1.0), ("band", "periodic", 0.2, 1.0), ("fixed", "absorbing", 0.0, 1.0),
    ("uniform", "periodic", None, 0.37), ("band", "absorbing", 1.0, 2.5),
])
def test_small_runs_in_numpy_give_the_kernels_bits(law, boundary, R_c, w_g):
    """Runs too small to be worth loading numba go through sam_cli.reference:
    every output of the pass (W, wall load, profile pieces, histogram,
    per-silo rows, fields) is the kernel's, bit for bit."""
    from sam_cli.experiments.silo import kernel_pass
    from sam_cli.lattice import n_columns

    L, H, N = 5, 30, 70
    spec = make_spec(L=L, H=H, boundary=boundary, law=law, R_c=R_c, w_g=w_g, n_silos=N, seed=11)
    args = kernel_arguments(spec)
    ncols = n_columns(L, boundary == "periodic")
    outs, fields = [], []
    for numpy in (False, True):
        fw, fq = np.zeros((3, H + 1, ncols)), np.zeros((3, H + 1, ncols))
        outs.append(kernel_pass(spec, args, 0, N, np.array([0, 9, 64, N]), np.linspace(0.5, 1.5, 11), True, True,
                                fw, fq, numpy=numpy))
        fields.append((fw, fq))
    kernel, numpy = outs
    assert kernel.keys() == numpy.keys()
    for name in ("W", "absorbed", "row_sums", "bottom_rows"):
        assert np.array_equal(kernel[name], numpy[name]), name
    for a, b in zip(kernel["pieces"], numpy["pieces"]):
        assert a.count == b.count and np.array_equal(a.mean, b.mean) and np.array_equal(a.m2, b.m2)
    assert np.array_equal(kernel["w_counts"].counts, numpy["w_counts"].counts)
    assert (kernel["w_counts"].underflow, kernel["w_counts"].overflow) == (numpy["w_counts"].underflow, numpy["w_counts"].overflow)
    assert all(np.array_equal(a, b) for a, b in zip(fields[0], fields[1])) and fields[0][0].any()


def test_a_one_silo_run_never_imports_numba(tmp_path):
    """The start-up of a small run is Python's and the libraries' imports
    only: numba is not imported, and the thread count recorded is numba's
    default, as numba itself reports it."""
    import subprocess
    import sys

    code = (
        "import sys, sam_cli as sam\n"
        "r = sam.run(dict(kind='silo', seed=1, lattice=dict(L=50, H=500), arching=dict(R_c=0.5),"
        " ensemble=dict(n_silos=1), output=dict(path='x.h5')))\n"
        "assert 'numba' not in sys.modules, 'numba imported'\n"
        "import numba\n"
        "assert r.provenance['threads'] == numba.get_num_threads(), r.provenance['threads']\n"
        "assert r.provenance['numba_version'] == numba.__version__\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
