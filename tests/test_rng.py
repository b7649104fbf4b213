"""Counter-based draws: pure functions of their indices, with the right laws."""

import importlib

import numpy as np
import pytest

from sam_cli import rng
from sam_cli.lattice import on_lattice


def test_silo_keys_are_a_pure_function_of_the_silo_index():
    assert np.array_equal(rng.silo_keys(11, 5, 3), rng.silo_keys(11, 0, 8)[5:])
    assert not np.array_equal(rng.silo_keys(11, 0, 8), rng.silo_keys(12, 0, 8))
    assert np.unique(rng.silo_keys(11, 0, 100_000)).size == 100_000


def test_uniform_draws_have_mean_half_and_variance_one_twelfth():
    with np.errstate(over="ignore"):
        keys = rng.silo_keys(3, 0, 200)
        u = np.concatenate([rng.to_unit(rng.site_draw(rng.row_key(k, n, 0), np.arange(50))) for k in keys for n in range(5)])
    n = u.size
    assert u.min() >= 0.0 and u.max() < 1.0
    assert abs(u.mean() - 0.5) < 5 * np.sqrt(1 / 12 / n)
    # var of (u - 1/2)^2 is 1/180 for a uniform law
    assert abs(np.mean((u - 0.5) ** 2) - 1 / 12) < 5 * np.sqrt(1 / 180 / n)
    # neighbouring columns and rows are uncorrelated
    grid = u.reshape(-1, 50)
    corr = np.mean((grid[:, 1:] - 0.5) * (grid[:, :-1] - 0.5)) * 12
    assert abs(corr) < 5 / np.sqrt(grid[:, 1:].size)


@pytest.mark.parametrize("a", [0.5, 2.0, 7.0])
def test_beta_law_has_the_moments_of_beta_a_a(a):
    with np.errstate(over="ignore"):
        draws = rng.site_draw(rng.row_key(rng.silo_keys(5, 0, 1)[0], 0, 0), np.arange(20000))
        q = np.array([rng.beta_symmetric(d, a) for d in draws])
    n = q.size
    var = 1 / (4 * (2 * a + 1))
    assert np.all((q >= 0) & (q <= 1))
    assert abs(q.mean() - 0.5) < 5 * np.sqrt(var / n)
    # fourth central moment of beta(a, a): 3 / (16 (2a+1)(2a+3))
    mu4 = 3 / (16 * (2 * a + 1) * (2 * a + 3))
    assert abs(np.mean((q - 0.5) ** 2) - var) < 5 * np.sqrt((mu4 - var**2) / n)


@pytest.mark.slow
@pytest.mark.parametrize("a", [0.3, 0.7, 1.0, 2.0, 7.0])
def test_beta_law_of_the_silo_kernel_is_beta_a_a(a):
    """10^6 draws of the silo kernel's beta law (its q+ fields with arching
    off: the draws themselves) against the exact CDF of Beta(a, a) (SciPy's
    regularised incomplete beta), by Kolmogorov-Smirnov: a p-value below
    1e-4 (more than 3.9 sigma) fails. a < 1 puts most weight near 0 and 1,
    where the sampler keeps the small q's relative precision."""
    stats = pytest.importorskip("scipy.stats")
    import sam_cli as sam

    spec = sam.load_spec("configs/silo.toml", {
        "grains.q_law": "beta", "grains.q_beta_a": a, "arching.enabled": False, "lattice.L": 50,
        "lattice.H": 1999, "ensemble.n_silos": 64, "observables.fields": 10,
        "observables.profile": False, "observables.hist_W": False, "observables.hist_w_bottom": False})
    fields_q = sam.run(spec).data["fields/q"]
    grains = np.array([on_lattice(50, n, False) for n in range(2000)])
    q = fields_q[:, grains].ravel()
    assert q.size == 10 * 1000 * (51 + 50)  # every grain of the ten silos: 1.01e6 draws
    assert np.all((q >= 0.0) & (q <= 1.0))
    assert stats.kstest(q, stats.beta(a, a).cdf).pvalue > 1e-4


def test_beta_law_draws_do_not_depend_on_the_thread_count():
    """The row-at-a-time beta draws of the silo kernel: identical W, profile
    sums and q+ fields with 1 and 2 threads, equal to the scalar draw."""
    import numba

    from conftest import make_spec
    from sam_cli.experiments.silo import kernel_arguments, run_chunk
    from sam_cli.lattice import n_columns

    spec = make_spec(L=7, H=41, law="beta", R_c=0.4, n_silos=300)
    args = kernel_arguments(spec)
    out = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        fq = np.zeros((3, 42, n_columns(7, False)))
        W, _, rows, _ = run_chunk(spec, args, 0, 300, True, False, np.zeros_like(fq), fq)
        out.append((W, rows, fq))
    numba.set_num_threads(2)
    for a, b in zip(*out):
        assert a.tobytes() == b.tobytes()
    with np.errstate(over="ignore"):  # an unslipped site of silo 0, row 0: the draw itself
        key = rng.row_key(rng.silo_keys(spec.seed, 0, 1)[0], 0, rng.PURPOSE_Q)
        assert out[0][2][0, 0, 0] == rng.beta_symmetric(rng.site_draw(key, 0), spec.grains.q_beta_a)


def test_compiled_fractions_and_simplex_uniforms_are_the_numpy_bits():
    """The kernels make u 2^-bits from the bits of 1 + u 2^-bits (kernels/jit.py): the same doubles as
    NumPy's u * 2^-bits at the ends of the range and between; the simplex law's three uniforms likewise,
    each a multiple of 2^-42 in [0, 1)."""
    from numba import njit

    importlib.import_module("sam_cli.kernels.jit")  # registers the compiled forms

    halves = njit(lambda x: rng.halves_to_unit(x))
    simplex = njit(lambda x: rng.simplex_uniforms(x))
    with np.errstate(over="ignore"):
        draws = rng.site_draw(np.uint64(12345), np.arange(5000))
    edges = np.array([0, 1, 2**22 - 1, 2**32 - 1, 2**32, 2**42 - 1, 2**63, 2**64 - 1], dtype=np.uint64)
    draws = np.concatenate([edges, draws])
    for compiled, numpy_form in ((halves, rng.halves_to_unit), (simplex, rng.simplex_uniforms)):
        got = np.array([compiled(d) for d in draws])
        with np.errstate(over="ignore"):
            want = np.stack(numpy_form(draws), axis=1)
        assert np.array_equal(got.view(np.int64), want.view(np.int64))
    u = np.array([simplex(d) for d in draws])
    assert u.min() >= 0.0 and u.max() < 1.0
    assert np.array_equal(u * 2.0**42, np.floor(u * 2.0**42))
    assert np.array_equal(np.array([halves(d) for d in edges[[0, -1]]]), [[0.0, 0.0], [1 - 2.0**-32, 1 - 2.0**-32]])
