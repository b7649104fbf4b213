"""`sam scaling`: local and asymptotic exponents of a campaign table (docs/model.md section 7.1)."""

import csv
import math

import h5py
import numpy as np
import pytest

import sam_cli as sam
from sam_cli.estimators import fit_janssen
from sam_cli.lattice import mean_field_profile, q_model_screening_length
from sam_cli.finite_size import scale
from test_cli import sam as cli

X = np.array([8.0, 16.0, 32.0, 64.0, 128.0])


def synthetic(rng, e_inf=1.5, b=2.0, rel=0.01):
    """y = 3 x^e_inf (1 + b / x), each point with a relative error `rel`: the local
    exponent is e_inf + ln((1 + b/x2) / (1 + b/x1)) / ln(x2/x1), a correction of order 1/x."""
    exact = 3.0 * X**e_inf * (1 + b / X)
    return exact * (1 + rel * rng.standard_normal(X.size)), rel * exact


def test_the_asymptotic_exponent_of_synthetic_data_is_recovered_and_its_error_is_the_scatter():
    rng = np.random.default_rng(11)
    found = [scale(X.tolist(), *(v.tolist() for v in synthetic(rng))) for _ in range(400)]
    ok = np.array([r["converged"] for r in found], dtype=bool)
    e = np.array([r["exponent_asymptotic"] for r in found])
    total = np.hypot([r["exponent_asymptotic_err"] for r in found], [r["exponent_asymptotic_syst"] for r in found])
    assert ok.mean() > 0.5 and np.all(np.isnan(e[~ok]))
    covered = np.mean(np.abs(e[ok] - 1.5) <= 2 * total[ok])  # 2 sigma of the total error
    assert covered >= 0.90 - 4 * math.sqrt(0.09 / ok.sum()), covered
    # the c/x form's statistical error is the scatter of its e_inf over data sets (known to 3.5 %)
    first = np.array([r["fits"][0].e_inf for r in found])
    first_err = np.array([r["fits"][0].err for r in found])
    assert abs(first.std() / first_err.mean() - 1) < 4 * 0.035
    # local exponents: their errors are the scatter too, and their mean the exact local exponent
    local = np.array([r["local_exponent"] for r in found])
    exact = 1.5 + np.log((1 + 2 / X[1:]) / (1 + 2 / X[:-1])) / np.log(2.0)
    err = np.array([r["local_exponent_err"] for r in found]).mean(axis=0)
    assert np.all(np.abs(local.mean(axis=0) - exact) < 4 * err / math.sqrt(local.shape[0]))
    assert np.all(np.abs(local.std(axis=0) / err - 1) < 4 * 0.035)
    assert all(r["status"] == "converged" for r in np.array(found)[ok])


def test_too_few_points_say_so():
    for n in (2, 3, 4):
        r = scale(X[:n].tolist(), (X[:n] ** 1.5).tolist(), (0.01 * X[:n] ** 1.5).tolist())
        assert math.isnan(r["exponent_asymptotic"]) and not r["converged"] and "need 5" in r["status"]
        assert len(r["local_exponent"]) == n - 1


def test_the_slowest_mode_of_the_mean_profile_is_the_q_models_screening_length():
    """docs/model.md section 7.1: W_sat - W(n) of the exact mean profile decays as cos(pi / (2L + 2))^n."""
    for L in (3, 10):
        W = mean_field_profile(L, 6 * L * L, False).sum(axis=1)
        rate = (W[-1] - W[-3]) / (W[-3] - W[-5])  # two rows at a time (the rows alternate sublattices)
        assert rate == pytest.approx(math.exp(-2 / q_model_screening_length(L)), rel=1e-9)


CAMPAIGN = """kind = "campaign"
[base]
kind = "silo"
seed = 5
lattice = {{ L = 4, H = 240, boundary = "absorbing" }}
ensemble = {{ n_silos = 400 }}
output = {{ path = "unused.h5" }}
[grid]
"lattice.L" = [4, 6, 8, 12, 16]
"lattice.H" = [240, 540, 960, 2160, 3840]
zip = true
[output]
dir = "{out}"
"""


@pytest.mark.slow
def test_the_pure_q_models_lambda_scales_as_the_exact_lambda_and_extrapolates_to_two(tmp_path):
    """A real campaign of the pure q-model (H = 15 L^2), gathered and scaled: every lambda equals the
    Janssen fit of the exact mean profile within its error, the local exponents those of the exact
    lambda(L), and the extrapolated exponent is 2 (docs/model.md section 7.1)."""
    config = tmp_path / "q.toml"
    config.write_text(CAMPAIGN.format(out=tmp_path / "points"))
    assert cli("campaign", "run", "-c", config).exit_code == 0
    table = tmp_path / "table.h5"
    assert cli("campaign", "gather", "-c", config, "-o", table).exit_code == 0
    out = tmp_path / "scaling.h5"
    done = cli("scaling", table, "--x", "lattice.L", "--y", "lambda", "-o", out)
    assert done.exit_code == 0, done.output
    assert "limit (statistical error)" in done.output and "status" in done.output
    assert "systematic error measured" in done.output and "the same at P_MIN 0.005-0.02" in done.output
    with h5py.File(table) as f:
        L, lam, err = (f[f"campaign/{k}"][()] for k in ("lattice.L", "lambda", "lambda_err"))
    exact = np.array([fit_janssen(mean_field_profile(int(l), 15 * int(l) ** 2, False).sum(axis=1))[1] for l in L])
    assert np.all(np.abs(lam - exact) < 4 * err), (lam, exact, err)
    with h5py.File(out) as f:
        d = {name: f[f"scaling/{name}"][()] for name in ("local_exponent", "local_exponent_err", "exponent_asymptotic",
                                                        "exponent_asymptotic_err", "exponent_asymptotic_syst")}
        assert f.attrs["kind"] == "scaling" and f.attrs["source_table"] == str(table)
    exact_local = np.log(exact[1:] / exact[:-1]) / np.log(L[1:] / L[:-1])
    assert np.all(np.abs(d["local_exponent"][0] - exact_local) < 4 * d["local_exponent_err"][0])
    total = math.hypot(d["exponent_asymptotic_err"][0], d["exponent_asymptotic_syst"][0])
    assert abs(d["exponent_asymptotic"][0] - 2.0) < 4 * total
    with open(out.with_suffix(".csv")) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 1 and float(rows[0]["exponent_asymptotic"]) == d["exponent_asymptotic"][0]
    api = sam.scaling(table, x="lattice.L", y="lambda")
    assert api.data["scaling/exponent_asymptotic"][0] == d["exponent_asymptotic"][0]
    from sam_cli import campaign

    gathered = campaign.gather(campaign.load_campaign(config))  # the table as a Result, never written
    assert sam.scaling(gathered, x="lattice.L", y="lambda").data["scaling/exponent_asymptotic"][0] == \
        d["exponent_asymptotic"][0]


def test_scaling_by_a_parameter_and_its_bad_input(tmp_path):
    """One row per value of --by; a key that is not there, a table that is not one: one error line."""
    from sam_cli.results import Dataset, Result

    rng = np.random.default_rng(3)
    xs, ys, errs, groups = [], [], [], []
    for g, e_inf in ((0.3, 1.0), (0.7, 2.0)):
        y, err = synthetic(rng, e_inf=e_inf, rel=0.001)
        xs += X.tolist()
        ys += y.tolist()
        errs += err.tolist()
        groups += [g] * X.size
    data = {"campaign/lattice.L": np.array(xs), "campaign/arching.R_c": np.array(groups),
            "campaign/lambda": np.array(ys), "campaign/lambda_err": np.array(errs)}
    table = Result("campaign", {k: Dataset(v, "", "") for k, v in data.items()},
                   dict(grid_keys="arching.R_c lattice.L"), provenance=dict(kind="campaign", seed=1))
    r = sam.scaling(table, x="lattice.L", y="lambda", by="arching.R_c")
    assert list(r.data["scaling/arching.R_c"]) == [0.3, 0.7]
    e, stat, syst = (r.data[f"scaling/{k}"] for k in ("exponent_asymptotic", "exponent_asymptotic_err",
                                                       "exponent_asymptotic_syst"))
    assert np.all(r.data["scaling/converged"] == 1) and np.all(np.abs(e - [1.0, 2.0]) < 4 * np.hypot(stat, syst))
    forms = r.data["scaling/forms/name"]
    assert r.data["scaling/forms/e_inf"].shape == (2, len(forms)) and r.data["scaling/forms/curve"].shape[:2] == (2, len(forms))
    assert np.all(r.data["scaling/band_lo"] <= e) and np.all(e <= r.data["scaling/band_hi"])
    path = tmp_path / "s.h5"
    sam.save(r, path)
    assert sam.open(path).data["scaling/exponent_asymptotic"].tolist() == e.tolist()
    drawn = cli("plot", path, "-o", tmp_path)
    assert drawn.exit_code == 0 and (tmp_path / "s_lambda_scaling.png").exists(), drawn.output
    for kwargs, key in ((dict(x="lattice.H", y="lambda"), "--x"), (dict(x="lattice.L", y="nope"), "nope"),
                        (dict(x="lattice.L", y="lambda", by="seed"), "--by")):
        with pytest.raises(sam.UserError, match=key):
            sam.scaling(table, **kwargs)
    result = cli("scaling", path, "--x", "lattice.L", "--y", "lambda")
    assert result.exit_code == 2 and "not a campaign table" in result.stderr and "Traceback" not in result.output


def test_sam_scaling_stores_whether_the_limit_is_measured_and_stable():
    """The flags of the limit (sam_cli.limits; `sam scaling` prints them: the test above): converged, why
    not, the systematic error measured, stable or fragile at the thresholds 0.005-0.02; on a synthetic
    table (y ~ L^1.5 (1 + 2/L) with 0.4 % noise, found by a search) whose limit converges at P_MIN = 0.01
    and has none at 0.02."""
    from sam_cli.results import Dataset, Result

    Ls = [10.0, 20.0, 40.0, 80.0, 160.0, 320.0]
    y = [38.179, 97.787, 263.011, 735.24, 2070.04, 5737.049]
    data = {"campaign/lattice.L": np.array(Ls + Ls), "campaign/arching.R_c": np.array([0.5] * 6 + [0.7] * 6),
            "campaign/lambda": np.array(y + [3.0 * v**1.5 * (1 + 2 / v) for v in Ls]),
            "campaign/lambda_err": np.array([0.004 * v for v in y] + [1e-4 * 3.0 * v**1.5 for v in Ls])}
    table = Result("campaign", {k: Dataset(v, "", "") for k, v in data.items()},
                   dict(grid_keys="arching.R_c lattice.L"), provenance=dict(kind="campaign", seed=1))
    r = sam.scaling(table, x="lattice.L", y="lambda", by="arching.R_c")
    d = r.data
    assert d["scaling/converged"].tolist() == [1, 1] and d["scaling/syst_measured"].tolist() == [1, 1]
    assert d["scaling/stable"].tolist() == [0, 1] and d["scaling/fragility"][1] == ""
    assert "at P_MIN = 0.02: no limit" in d["scaling/fragility"][0] and r.summary["p_min_range"] == "0.005 0.02"
