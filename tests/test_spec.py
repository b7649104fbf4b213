"""Spec validation, --set overrides and the resolved spec."""

import numpy as np
import pytest

from sam_cli import spec as specs
from sam_cli.errors import SpecError

BASE = dict(kind="silo", seed=1, lattice=dict(L=10, H=50), output=dict(path="r.h5"))


def check(data):
    return specs.validate(data, "spec.toml")


def with_(section, **fields):
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in BASE.items()}
    data.setdefault(section, {}).update(fields)
    return data


def test_shipped_configs_validate():
    for name in ("silo", "qmodel_periodic", "arching_paper"):
        assert specs.load_spec(f"configs/{name}.toml").kind == "silo"


def test_aspect_ratio_gives_the_depth_and_the_resolved_spec_records_both():
    spec = specs.resolve(check(dict(BASE, lattice=dict(L=10, b=2.5))))
    assert spec.lattice.H == 50 and spec.lattice.b == 2.5
    spec = specs.resolve(check(BASE))
    assert spec.lattice.b == 2.5
    with pytest.raises(SpecError, match="lattice: .*disagree"):
        check(dict(BASE, lattice=dict(L=10, H=51, b=2.5)))
    with pytest.raises(SpecError, match="give H or b"):
        check(dict(BASE, lattice=dict(L=10)))


@pytest.mark.parametrize(
    "data,key",
    [
        (with_("lattice", L=0), "lattice.L"),
        (with_("lattice", L="wide"), "lattice.L"),
        (with_("lattice", boundary="open"), "lattice.boundary"),
        (with_("grains", q_law="gauss"), "grains.q_law"),
        (with_("grains", q_delta=0.7), "grains.q_delta"),
        (with_("grains", colour="red"), "grains.colour"),
        (with_("arching", R_c=-0.1), "arching.R_c"),
        (with_("ensemble", n_silos=0), "ensemble.n_silos"),
        (with_("grains", weight=0.0), "grains.weight"),
        (dict(with_("observables", fields=80), ensemble=dict(n_silos=50)), "observables"),
        (dict(BASE, kind="bake"), "kind"),
    ],
)
def test_bad_values_name_their_key(data, key):
    with pytest.raises(SpecError) as info:
        check(data)
    assert info.value.key == key
    assert info.value.line().startswith(f"error: spec.toml: {key}: ")


def test_arching_is_off_without_its_section_and_needs_a_threshold():
    assert check(BASE).arching.enabled is False
    assert check(with_("arching", enabled=False)).arching.enabled is False
    with pytest.raises(SpecError, match="R_c is required"):
        check(with_("arching", enabled=True))


def test_set_overrides_parse_toml_values_and_bare_strings():
    data = specs.apply_overrides(
        {k: (dict(v) if isinstance(v, dict) else v) for k, v in BASE.items()},
        ["lattice.L=30", "grains.q_law=band", "arching.R_c=0.25", "observables.profile=false"],
    )
    spec = check(data)
    assert spec.lattice.L == 30 and spec.grains.q_law == "band"
    assert spec.arching.R_c == 0.25 and spec.observables.profile is False
    with pytest.raises(SpecError, match="expected key.path=value"):
        specs.apply_overrides({}, ["lattice.L"])


def test_resolved_spec_round_trips_and_its_id_ignores_the_output_path(tmp_path):
    spec = specs.resolve(check(dict(BASE, seed=None)))
    assert spec.seed is not None
    path = tmp_path / "again.toml"
    path.write_text(specs.spec_toml(spec))
    again = specs.load_spec(path)
    assert specs.spec_id(again) == specs.spec_id(spec)
    assert specs.spec_id(specs.resolve(spec, out="elsewhere.h5")) == specs.spec_id(spec)
    assert specs.spec_id(specs.resolve(spec, seed=spec.seed + 1)) != specs.spec_id(spec)


def test_a_section_given_in_part_keeps_the_defaults_it_leaves_out():
    spec = check(dict(BASE, histograms={"W": dict(scale="log", min=0.01, max=10.0)}))
    assert spec.histograms.W.bins == 60 and spec.histograms.W.scale == "log"
    assert spec.histograms.w_bottom == specs.Histograms().w_bottom
    sweep = check(dict(kind="sweep-rc", lattice=dict(L=4, H=9), sweep=dict(R_c_min=0.1, R_c_max=0.2),
                       ensemble=dict(target_error=0.1), histograms={"delta": dict(bins=10)}))
    assert sweep.ensemble.n_silos == 10  # the sweep's own default, not the silo's
    assert sweep.histograms.delta.bins == 10 and sweep.histograms.delta.min == 1e-16
    piston = check(dict(kind="stickslip", lattice=dict(L=4, H=9), grains=dict(q_law="band"), output=dict(precision="float64")))
    assert piston.grains.weight == 0.0 and piston.output.path == "results/stickslip.h5"
    # an [arching] table means arching: it does not inherit "off"
    assert check(with_("arching", R_c=0.3)).arching.enabled is True


def test_extreme_weights_inside_the_limits_scale_the_silo_exactly():
    """docs/model.md section 2: the silo is linear in w_g. A power of two
    scales every load exactly, so at the smallest and at a huge w_g allowed
    the results are those of w_g = 1, scaled bit for bit, with no inf or NaN."""
    from sam_cli.experiments.silo import run_silo

    def run(w_g):
        data = dict(kind="silo", seed=5, lattice=dict(L=5, H=30), grains=dict(weight=w_g),
                    arching=dict(R_c=0.3), ensemble=dict(n_silos=200))
        return run_silo(specs.resolve(check(data)))

    one = run(1.0)
    for w_g in (2.0**-240, 2.0**220):
        assert specs.LOAD_MIN <= w_g and w_g * one.summary["n_grains"] <= specs.LOAD_MAX
        scaled = run(w_g)
        assert np.array_equal(scaled.datasets["silo/W"].data, one.datasets["silo/W"].data * w_g)
        assert np.array_equal(scaled.datasets["hist/W/counts"].data, one.datasets["hist/W/counts"].data)
        for key in ("W_relstd", "W_relstd_err", "lambda", "lambda_err"):
            assert scaled.summary[key] == pytest.approx(one.summary[key], rel=1e-12), key
        for key in ("W_mean", "W_std", "W_mean_err", "W_std_err", "W_sat", "W_sat_err"):
            assert np.isfinite(scaled.summary[key]) and scaled.summary[key] == pytest.approx(one.summary[key] * w_g, rel=1e-12), key


def test_the_claimed_python_versions_are_the_tested_ones():
    """pyproject claims Python >= 3.11 (tomllib is in the standard library
    from 3.11 on); the suite runs on such a Python."""
    import sys
    import tomllib

    with open("pyproject.toml", "rb") as f:
        claim = tomllib.load(f)["project"]["requires-python"]
    assert claim == ">=3.11"
    assert sys.version_info >= (3, 11)
