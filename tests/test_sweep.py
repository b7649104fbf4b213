"""sweep-rc: the breakpoint table against direct runs, jumps without cancellation."""

from fractions import Fraction

import numpy as np
import pytest
from typer.testing import CliRunner

import sam_cli as sam
from conftest import make_spec
from sam_cli import spec as specs
from sam_cli.cli import app
from sam_cli.experiments.silo import kernel_arguments, run_chunk
from sam_cli.experiments.sweep_rc import run_sweep, sweep_silos


def sweep_spec(mode="exact", dR=None, lo=0.2, hi=0.8, L=6, H=40, boundary="absorbing", law="uniform", n=4, seed=5):
    sweep = dict(R_c_min=lo, R_c_max=hi, mode=mode)
    if dR is not None:
        sweep["dR"] = dR
    data = dict(kind="sweep-rc", seed=seed, lattice=dict(L=L, H=H, boundary=boundary),
                grains=dict(q_law=law), ensemble=dict(n_silos=n), sweep=sweep)
    return specs.resolve(specs.validate(data, "test"))


def direct_W(spec, silo, R_c):
    """W of silo `silo` from the silo kernel at R_c (what `sam silo` computes)."""
    lat = spec.lattice
    s = make_spec(L=lat.L, H=lat.H, boundary=lat.boundary, law=spec.grains.q_law, R_c=R_c,
                  n_silos=silo + 1, seed=spec.seed)
    W, _, _, _ = run_chunk(s, kernel_arguments(s), silo, 1, False, False)
    return W[0]


def table_W(table, R_c):
    return table["W"][np.searchsorted(table["R_c"], R_c, side="right") - 1]


@pytest.mark.parametrize("boundary,law", [("absorbing", "uniform"), ("absorbing", "band"), ("periodic", "uniform")])
def test_exact_table_reproduces_direct_runs_bit_for_bit(boundary, law):
    spec = sweep_spec(boundary=boundary, law=law, n=3)
    gen = np.random.default_rng(1)
    for silo, table in enumerate(sweep_silos(spec, 0, 3)):
        assert table["R_c"][0] == 0.2 and np.all(np.diff(table["R_c"]) > 0)
        assert table["R_c"][-1] <= 0.8 and table["R_c"].size > 10
        breakpoints = table["R_c"][1:]
        picks = gen.choice(breakpoints, size=min(12, breakpoints.size), replace=False)
        probes = list(gen.uniform(0.2, 0.8, 12)) + list(picks) + [np.nextafter(b, 0) for b in picks]
        probes += [np.nextafter(b, 1) for b in picks] + [0.2, 0.8]
        for R_c in probes:
            assert direct_W(spec, silo, R_c) == table_W(table, R_c), (silo, R_c)


def test_grid_points_are_direct_runs_and_every_grid_jump_holds_a_breakpoint():
    grid = sweep_spec(mode="grid", dR=0.01, n=3)
    exact = sweep_silos(sweep_spec(n=3), 0, 3)
    for silo, (g, e) in enumerate(zip(sweep_silos(grid, 0, 3), exact)):
        assert np.array_equal(g["R_c"], grid.sweep.grid())
        for R_c, W in zip(g["R_c"][::7], g["W"][::7]):
            assert direct_W(grid, silo, R_c) == W
        jumps = np.nonzero(g["flips"][1:] > 0)[0] + 1
        assert jumps.size > 0
        for k in jumps:
            inside = (e["R_c"] > g["R_c"][k - 1]) & (e["R_c"] <= g["R_c"][k])
            assert inside.any(), g["R_c"][k]
        # and where the grid saw no change, its W equals the exact table's
        for R_c, W in zip(g["R_c"], g["W"]):
            assert table_W(e, R_c) == W


def test_no_breakpoint_at_or_above_threshold_one():
    for table in sweep_silos(sweep_spec(lo=1.0, hi=3.0), 0, 4):
        assert table["R_c"].size == 1
    for table in sweep_silos(sweep_spec(lo=0.5, hi=1.5), 0, 4):
        assert np.all(table["R_c"][1:] < 1.0)


def test_light_cone_and_whole_rows_give_the_same_table():
    for boundary in ("absorbing", "periodic"):
        spec = sweep_spec(boundary=boundary, n=2)
        for cone, full in zip(sweep_silos(spec, 0, 2), sweep_silos(spec, 0, 2, full=True)):
            for key in ("R_c", "W", "flips"):
                assert np.array_equal(cone[key], full[key])
            # the jumps agree within their rounding bounds (summation order differs)
            assert np.all(np.abs(cone["dW"] - full["dW"])[1:] <= cone["dW_bound"][1:] + full["dW_bound"][1:])


def exact_W(fw, fq, L, H, w_g=1):
    """W in exact rational arithmetic for a fixed q+ field (absorbing walls)."""
    ncols = 2 * L + 1
    prev = [Fraction(0)] * ncols
    for n in range(H + 1):
        row = [Fraction(0)] * ncols
        for c in range(n % 2, ncols, 2):
            w = Fraction(w_g)
            if n > 0 and c > 0:
                w += Fraction(fq[n - 1, c - 1]) * prev[c - 1]
            if n > 0 and c < ncols - 1:
                w += (1 - Fraction(fq[n - 1, c + 1])) * prev[c + 1]
            row[c] = w
        prev = row
    return sum(prev)


def test_tiny_jump_is_computed_without_cancellation():
    """docs/model.md section 8: a breakpoint that moves W by about 1e-15 relative is measured
    correctly (checked in exact arithmetic), where W(after) - W(before) is
    rounding noise."""
    L, H = 4, 60
    spec = sweep_spec(L=L, H=H, lo=0.05, hi=0.95, n=40, seed=11)
    found = None
    for silo, table in enumerate(sweep_silos(spec, 0, 40)):
        delta = np.abs(table["dW"][1:]) / table["W"][:-1]
        ok = (delta > 3e-16) & (delta < 3e-15) & (np.abs(table["dW"][1:]) > 10 * table["dW_bound"][1:])
        if ok.any():
            found = silo, table, np.nonzero(ok)[0][0] + 1
            break
    assert found is not None, "no breakpoint with a jump near 1e-15 in 40 silos"
    silo, table, k = found
    R_after = table["R_c"][k]
    fields = []
    for R_c in (np.nextafter(R_after, 0), R_after):
        s = make_spec(L=L, H=H, R_c=R_c, n_silos=silo + 1, seed=spec.seed)
        from sam_cli.lattice import n_columns

        fw, fq = np.zeros((silo + 1, H + 1, n_columns(L, False))), np.zeros((silo + 1, H + 1, n_columns(L, False)))
        run_chunk(s, kernel_arguments(s), 0, silo + 1, False, False, fw, fq)
        fields.append((fw[silo], fq[silo]))
    exact = exact_W(*fields[1], L, H) - exact_W(*fields[0], L, H)
    assert exact != 0
    error = abs(Fraction(table["dW"][k]) - exact)
    assert error <= Fraction(table["dW_bound"][k])
    assert error < abs(exact) / 10  # the jump is resolved to better than 10 %


@pytest.mark.parametrize(
    "change,key",
    [
        ("sweep.R_c_min=0.9", "sweep"),
        ("sweep.dR=0.0", "sweep.dR"),
        ("sweep.dR=-0.1", "sweep.dR"),
        ("sweep.R_c_min=-0.1", "sweep.R_c_min"),
        ("sweep.mode=binary", "sweep.mode"),
        ("arching.R_c=0.3", "arching"),
    ],
)
def test_bad_sweep_specs_get_one_line_and_exit_code_2(tmp_path, change, key):
    out = tmp_path / "s.h5"
    result = CliRunner().invoke(app, ["sweep-rc", "-c", "configs/sweep_rc.toml", "-o", str(out),
                                      "--set", "sweep.mode=grid", "--set", "sweep.dR=0.01", "--set", "sweep.perturbations=0",
                                      "--set", change])
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and f"configs/sweep_rc.toml: {key}" in lines[0], lines
    assert not out.exists()


def test_sweep_command_writes_the_documented_layout(tmp_path):
    import h5py

    out = tmp_path / "s.h5"
    result = CliRunner().invoke(app, ["sweep-rc", "-c", "configs/sweep_rc.toml", "-o", str(out),
                                      "--set", "ensemble.n_silos=3", "--set", "lattice.H=60"])
    assert result.exit_code == 0, result.output
    with h5py.File(out) as f:
        assert f.attrs["kind"] == "sweep-rc"
        silo, R_c = f["sweep/silo"][()], f["sweep/R_c"][()]
        assert np.all(np.diff(silo) >= 0) and set(silo) == {0, 1, 2}
        for s in range(3):
            assert R_c[silo == s][0] == 0.3 and np.all(np.diff(R_c[silo == s]) > 0)
        for name in ("hist/delta/counts", "hist/delta/edges", "hist/delta/density", "sweep/W"):
            assert name in f
        s = f["summary"].attrs
        for key in ("rearrangements_per_unit_Rc", "delta_exponent", "delta_exponent_err",
                    "delta_fit_min", "delta_fit_max"):
            assert key in s
        assert s["n_rearrangements"] == f["hist/delta/counts"][()].sum() + f["hist/delta/counts"].attrs["underflow"] + f["hist/delta/counts"].attrs["overflow"]


def test_sweep_is_the_same_for_any_thread_count():
    import numba

    spec = sweep_spec(n=6)
    numba.set_num_threads(1)
    one = run_sweep(spec)
    numba.set_num_threads(2)
    two = run_sweep(spec)
    for name, ds in one.datasets.items():
        assert np.array_equal(ds.data, two.datasets[name].data, equal_nan=True), name


def test_jumps_have_the_sign_and_size_of_the_change_of_W():
    """Every row's dW has the sign of W(row) - W(previous row) and equals it
    within the rounding bound plus the rounding of the two W; Delta is
    |dW| / W(previous row), positive, for every rearrangement."""
    result = run_sweep(sweep_spec(n=5, H=60))
    d = {name: ds.data for name, ds in result.datasets.items()}
    same_silo = d["sweep/silo"][1:] == d["sweep/silo"][:-1]
    W, dW, bound = d["sweep/W"], d["sweep/dW"][1:][same_silo], d["sweep/dW_bound"][1:][same_silo]
    diff = (W[1:] - W[:-1])[same_silo]
    rounding = bound + 2 * np.spacing(np.abs(W[1:]))[same_silo]
    assert np.all(np.abs(dW - diff) <= rounding)
    clear = np.abs(diff) > rounding
    assert clear.sum() > 20 and np.all(np.sign(dW[clear]) == np.sign(diff[clear]))
    resolved = d["sweep/resolved"][1:][same_silo]
    delta = d["sweep/delta"][1:][same_silo]
    assert np.all(delta[resolved] > 0)
    assert np.allclose(delta[resolved], np.abs(dW[resolved]) / W[:-1][same_silo][resolved], rtol=1e-15, atol=0)
    counts = d["hist/delta/counts"]
    attrs = result.datasets["hist/delta/counts"].attrs
    assert counts.sum() + attrs["underflow"] + attrs["overflow"] == resolved.sum() == result.summary["n_rearrangements"]


def test_jackknife_errors_of_the_delta_statistics_match_the_scatter_over_seeds():
    """delta_exponent_err (jackknife over silos: one silo's jumps are
    correlated) and the rank correlation's error against the scatter of 30
    independent runs: the ratio within 4 standard errors of that scatter
    (its relative error is 1/sqrt(2 x 29)); the correlation is 0 within
    4 standard errors of its mean (the paper: Delta does not depend on the
    step of R_c)."""
    import sam_cli as sam

    runs = [sam.run(sam.load_spec("configs/sweep_rc.toml", {"seed": seed, "ensemble.n_silos": 8, "lattice.L": 10,
                                                             "lattice.H": 100})).summary for seed in range(30)]
    band = 4 / np.sqrt(2 * 29)
    for name in ("delta_exponent", "delta_dRc_correlation"):
        values = np.array([r[name] for r in runs])
        errors = np.array([r[f"{name}_err"] for r in runs])
        assert np.all(np.isfinite(values)) and np.all(np.isfinite(errors))
        ratio = errors.mean() / values.std(ddof=1)
        assert abs(ratio - 1) < band, (name, ratio)
    rho = np.array([r["delta_dRc_correlation"] for r in runs])
    assert abs(rho.mean()) < 4 * rho.std(ddof=1) / np.sqrt(rho.size)


def test_local_exponents_cover_the_jumps_decade_by_decade(tmp_path):
    import sam_cli as sam

    result = sam.run(sam.load_spec("configs/sweep_rc.toml", {"ensemble.n_silos": 6}))
    d = result.data
    jumps = d["sweep/delta"][d["sweep/resolved"]]
    edges = d["delta/decade_edges"]
    assert edges[0] <= jumps.min() and jumps.max() < edges[-1] and np.allclose(np.diff(np.log10(edges)), 1)
    inside = np.histogram(jumps, edges)[0]
    local = d["delta/local_exponent"]
    assert np.array_equal(np.isfinite(local), inside >= 30)


def test_perturbations_read_W_of_direct_runs_from_the_table_and_the_jumps_between():
    """docs/model.md section 5: each perturbation's W(R_c) is the direct run's at
    R_c (bit for bit), Delta is |sum of the jumps in (R_c, R_c + dR_c]| / W(R_c)
    and 0 without a change there; the draws are the silo's own (shards agree)."""
    spec = sam.load_spec("configs/sweep_rc.toml", {"ensemble.n_silos": 3, "lattice.H": 60,
                                                  "sweep.perturbations": 200}, seed=8)
    d = sam.run(spec).data
    R, dR, delta, silo = (d[f"perturb/{k}"] for k in ("R_c", "dRc", "delta", "silo"))
    assert R.size == 600 and np.all((R >= 0.3) & (R + dR <= 0.6)) and np.all((dR >= 1e-8) & (dR <= 1e-2))
    table_silo, table_R, table_W, table_dW = (d[f"sweep/{k}"] for k in ("silo", "R_c", "W", "dW"))
    for m in (0, 250, 599, int(np.argmax(delta))):
        rows = table_silo == silo[m]
        i0 = np.searchsorted(table_R[rows], R[m], side="right") - 1
        i1 = np.searchsorted(table_R[rows], R[m] + dR[m], side="right") - 1
        assert delta[m] == abs(np.sum(table_dW[rows][i0 + 1 : i1 + 1])) / table_W[rows][i0]
        direct = sam.run(sam.load_spec("configs/silo.toml", {"lattice.L": 20, "lattice.H": 60, "arching.R_c": float(R[m]),
                                                            "ensemble.n_silos": int(silo[m]) + 1, "observables.fields": 0},
                                        seed=8)).data["silo/W"]
        assert direct[silo[m]] == table_W[rows][i0]
    assert np.all(delta[~d["perturb/rearranged"]] <= 1e-12)
    assert d["perturb/n"].sum() == 600 and np.all(d["perturb/n_rearranged"] <= d["perturb/n"])
    one = sam.run(sam.load_spec("configs/sweep_rc.toml", {"ensemble.n_silos": 1, "lattice.H": 60,
                                                         "sweep.perturbations": 200}, seed=8)).data
    assert np.array_equal(one["perturb/dRc"], dR[:200]) and np.array_equal(one["perturb/delta"], delta[:200])


def test_ks_distance_tells_equal_from_different_samples():
    from sam_cli.experiments.sweep_rc import ks_two_sample

    rng = np.random.default_rng(9)
    p_same = [ks_two_sample(rng.exponential(size=300), rng.exponential(size=400))[1] for _ in range(200)]
    assert 0.4 < np.mean(p_same) < 0.6  # uniform p-values under the null (mean 1/2, error 0.02)
    distance, p = ks_two_sample(rng.exponential(size=300), 1.5 * rng.exponential(size=400))
    assert p < 1e-4 and 0 < distance < 1
