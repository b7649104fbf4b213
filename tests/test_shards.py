"""Shards of one run, merged, equal the unsharded run bit for bit."""


import h5py
import pytest
from typer.testing import CliRunner

import sam_cli as sam
from sam_cli.cli import app

from test_api import assert_same_results

RUNS = {
    "silo": ("configs/silo.toml", {"ensemble.n_silos": 1000, "lattice.H": 60, "observables.fields": 3}),
    "sweep-rc": ("configs/sweep_rc.toml", {"ensemble.n_silos": 9, "lattice.H": 40, "sweep.perturbations": 50}),
    "stickslip": ("configs/stickslip.toml", {"piston.steps": 3000, "piston.n_fresh": 700, "piston.n_runs": 9}),
    "two-state": ("configs/stickslip.toml", {"piston.steps": 3000, "piston.n_fresh": 700, "piston.n_runs": 9,
                                             "piston.dynamics": "two-state"}),
    "scan": ("configs/stickslip_scan.toml", {"piston.steps": 1000, "piston.n_fresh": 300, "piston.n_runs": 2,
                                             "scan.n_alpha": 4, "scan.p": [0.02, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5]}),
    "refined scan": ("configs/stickslip_scan.toml", {"piston.steps": 1000, "piston.n_fresh": 300, "piston.n_runs": 2,
                                                     "scan.n_alpha": 5, "scan.p": [0.05, 0.1, 0.2], "scan.refine": True,
                                                     "scan.refine_points": 4}),
}


def spec_of(name, **more):
    config, overrides = RUNS[name]
    return sam.load_spec(config, {**overrides, **more}, seed=21)


def shard_files(tmp_path, spec, n):
    paths = []
    for k in range(1, n + 1):
        paths.append(sam.save(sam.run(spec, shard=(k, n)), tmp_path / f"shard_{k}_of_{n}.h5"))
    return paths


@pytest.mark.parametrize("name", RUNS)
def test_merged_shards_equal_the_unsharded_run(tmp_path, name):
    spec = spec_of(name)
    whole = sam.run(spec)
    for n in (1, 2, 3, 7):
        paths = shard_files(tmp_path, spec, n)
        merged = sam.merge(paths[::-1])  # any order
        assert_same_results(merged, whole)
        saved = sam.open(sam.save(merged, tmp_path / f"merged_{n}.h5"))
        assert_same_results(saved, whole)
        shards = saved.provenance["shards"]
        assert all(f"{k}/{n}" in shards for k in range(1, n + 1)) and str(paths[0]) in shards


def test_shards_are_disjoint_slices_that_cover_the_run(tmp_path):
    spec = spec_of("silo")
    counts = [sam.run(spec, shard=(k, 7)).work.units()[0] for k in range(1, 8)]
    assert sum(counts) == 1000 and max(counts) - min(counts) <= 64  # uneven, by blocks of 64 silos


def _cli(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_merge_refuses_what_is_not_one_complete_run(tmp_path):
    spec = spec_of("silo")
    a1, a2, a3 = shard_files(tmp_path, spec, 3)
    other = sam.save(sam.run(spec_of("silo", **{"arching.R_c": 0.3}), shard=(2, 3)), tmp_path / "other.h5")
    whole = sam.save(sam.run(spec), tmp_path / "whole.h5")
    out = tmp_path / "m.h5"
    cases = [
        ([a1, a2], f"{a1}: shard_count: 1 of 3 shards are missing: 3 "),
        ([a1, a2, a2], "shard_index: shard 2 is given twice"),
        ([a1, other, a3], f"{other}: spec_id: "),
        ([a1, whole], f"{whole}: (file): not a shard"),
        ([a1, tmp_path / "nope.h5"], "nope.h5: (file): file not found"),
    ]
    for files, message in cases:
        result = _cli("merge", *files, "-o", out)
        assert result.exit_code == 2 and message in result.stderr, (files, result.stderr)
        assert result.stderr.startswith("error: ") and len(result.stderr.splitlines()) == 1
        assert not out.exists()
    result = _cli("merge", a1, a3, "-o", out, "--partial")
    assert result.exit_code == 0, result.output
    assert "missing: 2" in result.stderr
    with h5py.File(out) as f:
        present = sum(sam.run(spec, shard=(k, 3)).work.units()[0] for k in (1, 3))
        assert f["summary"].attrs["missing_shards"] == "2" and f["silo/W"].shape == (present,)
        assert f["summary"].attrs["n_silos"] == present


def test_shard_option_and_its_errors(tmp_path, monkeypatch):
    out = tmp_path / "s.h5"
    base = ["silo", "-c", "configs/silo.toml", "--set", "ensemble.n_silos=200", "--set", "lattice.H=40", "-o", out]
    for bad, message in (("0/3", "need 1 <= K <= N"), ("4/3", "need 1 <= K <= N"), ("x", "expected K/N"),
                         ("slurm", "not inside a SLURM array task")):
        monkeypatch.delenv("SLURM_ARRAY_TASK_ID", raising=False)
        result = _cli(*base, "--shard", bad)
        assert result.exit_code == 2 and "error: command line: --shard: " in result.stderr and message in result.stderr
    result = _cli(*base, "--shard", "1/2", "--set", "ensemble.target_error=0.01")
    assert result.exit_code == 2 and "ensemble.target_error: a run to a target error" in result.stderr
    monkeypatch.setenv("SLURM_ARRAY_TASK_ID", "7")
    monkeypatch.setenv("SLURM_ARRAY_TASK_MIN", "5")
    monkeypatch.setenv("SLURM_ARRAY_TASK_COUNT", "4")
    result = _cli(*base, "--shard", "slurm", "-q")
    assert result.exit_code == 0, result.output
    with h5py.File(out) as f:
        assert (f.attrs["shard_index"], f.attrs["shard_count"]) == (3, 4)
