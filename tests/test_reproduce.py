"""`sam reproduce`: a results file against a fresh run of what it records."""

import h5py
import pytest
from typer.testing import CliRunner

import sam_cli as sam
from sam_cli import store
from sam_cli.cli import app

runner = CliRunner()


def sam_cli(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture
def silo_file(tmp_path):
    spec = sam.load_spec("configs/silo.toml", {"ensemble.n_silos": 300, "lattice.H": 40, "observables.fields": 2},
                         seed=11)
    return sam.save(sam.run(spec), tmp_path / "silo.h5")


def test_a_fresh_file_is_identical_with_any_thread_count(silo_file):
    for threads in ([], ["--threads", "1"]):
        done = sam_cli("reproduce", silo_file, *threads)
        assert done.exit_code == 0, done.output
        assert done.output.startswith("identical: all ")
    assert sam.reproduce(silo_file).identical


def test_one_edited_value_is_reported_with_its_dataset(silo_file):
    with h5py.File(silo_file, "r+") as f:
        f["silo/W"][17] *= 1 + 2**-52  # one bit of one value
    done = sam_cli("reproduce", silo_file)
    assert done.exit_code == 1
    assert done.stderr == "note: the file changed since sam wrote it (its SHA-256 differs); the comparison shows where\n"
    rows = [line.split() for line in done.stdout.splitlines()]
    assert ["silo/W", "1/300"] == rows[1][:2] and len(rows) == 3, done.output
    assert float(rows[1][3]) > 0  # the relative difference, about 2.2e-16
    assert rows[-1][0] == "different:"
    found = sam.reproduce(silo_file)
    assert [(d.name, d.differing) for d in found.differences] == [("silo/W", 1)]


def test_a_summary_value_edited_is_found_too(silo_file):
    with h5py.File(silo_file, "r+") as f:
        f["summary"].attrs["W_relstd"] = 0.2
    assert [d.name for d in sam.reproduce(silo_file).differences] == ["summary/W_relstd"]


def test_a_file_of_another_version_says_so_before_running(silo_file, monkeypatch):
    import sam_cli.api as api

    with h5py.File(silo_file, "r+") as f:
        f.attrs["software_version"] = "0.0.1"
    store.stamp_checksum(silo_file)  # as that version would have written it
    heard, ran = [], []
    real = api.run
    monkeypatch.setattr(api, "run", lambda *args, **kwargs: ran.append(heard[:]) or real(*args, **kwargs))
    found = api.reproduce(silo_file, notify=heard.append)
    note = ("the file was written by sam 0.0.1, this is sam 0.2.0: another version of sam may compute "
            "other numbers by design")
    assert ran == [[note]] and found.identical  # said before the rerun, which still matches
    done = sam_cli("reproduce", silo_file)
    assert done.exit_code == 0 and "note: " + note in done.output


def test_shards_and_a_merged_file_are_rerun_shard_by_shard(tmp_path):
    spec = sam.load_spec("configs/sweep_rc.toml", {"ensemble.n_silos": 5, "lattice.H": 30}, seed=3)
    shards = [sam.save(sam.run(spec, shard=(k, 3)), tmp_path / f"s{k}.h5") for k in (1, 2, 3)]
    merged = sam.save(sam.merge(shards), tmp_path / "merged.h5")
    partial = sam.save(sam.merge(shards[:2], partial=True), tmp_path / "partial.h5")
    for path in (shards[1], merged, partial):
        done = sam_cli("reproduce", path)
        assert done.exit_code == 0, (path, done.output)
    with h5py.File(merged, "r+") as f:
        f["sweep/W"][0] = 0.0
    assert [d.name for d in sam.reproduce(merged).differences] == ["sweep/W"]


def test_a_target_run_is_rerun_at_its_final_size(tmp_path):
    spec = sam.load_spec("configs/silo.toml", {"ensemble.n_silos": 200, "lattice.H": 30,
                                               "ensemble.target_error": 0.01}, seed=4)
    path = sam.save(sam.run(spec), tmp_path / "target.h5")
    found = sam.reproduce(path)
    assert found.identical and found.notes and "target_*" in found.notes[0]
    with h5py.File(path, "r+") as f:
        f["silo/W"][0] = -1.0
    assert [d.name for d in sam.reproduce(path).differences] == ["silo/W"]


def test_bad_input_gets_one_error_line(tmp_path, silo_file):
    not_hdf5 = tmp_path / "x.h5"
    not_hdf5.write_text("not a results file")
    with h5py.File(tmp_path / "table.h5", "w") as f:
        f.attrs.update(sam_format_version=1, kind="campaign", spec_toml="kind = 'campaign'")
    for path, reason in ((tmp_path / "none.h5", "file not found"), (not_hdf5, "not an HDF5 file"),
                         (tmp_path / "table.h5", "a campaign table")):
        done = sam_cli("reproduce", path)
        assert done.exit_code == 2
        assert len(done.output.strip().splitlines()) == 1 and reason in done.output, done.output
