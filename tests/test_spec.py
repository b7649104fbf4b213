"""Spec validation, --set overrides and the resolved spec."""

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
        (with_("grains", weight=0.0), "grains"),
        (dict(with_("observables", fields=80), ensemble=dict(n_silos=50)), "observables"),
        (dict(BASE, kind="bake"), "kind"),
    ],
)
def test_bad_values_name_their_key(data, key):
    with pytest.raises(SpecError) as info:
        check(data)
    assert info.value.key == key
    assert info.value.line().startswith(f"spec.toml: {key}: ")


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
