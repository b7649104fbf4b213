"""The command line through Typer's test runner, and one real process."""

import os
import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from sam_cli.cli import app

runner = CliRunner()

SMALL = """kind = "silo"
seed = 42
[lattice]
L = 6
H = 40
[arching]
R_c = 0.4
[ensemble]
n_silos = 300
[observables]
fields = 2
[output]
path = "{out}"
"""


def sam(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture
def config(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(SMALL.format(out=tmp_path / "small.h5"))
    return path


def read_all(path):
    """Every dataset and the summary of a results file (no timestamps/timings)."""
    data = {}
    with h5py.File(path) as f:
        f.visititems(lambda name, obj: data.__setitem__(name, obj[()]) if isinstance(obj, h5py.Dataset) else None)
        data["summary"] = dict(f["summary"].attrs)
    return data


def assert_same(a, b):
    assert a.keys() == b.keys()
    for key in a:
        if key == "summary":
            assert a[key].keys() == b[key].keys()
            for k in a[key]:
                assert np.array_equal(a[key][k], b[key][k]) or (a[key][k] != a[key][k] and b[key][k] != b[key][k]), k
        else:
            assert np.array_equal(a[key], b[key], equal_nan=True), key


def test_version_and_help():
    result = sam("--version")
    assert result.exit_code == 0 and result.output.startswith("sam ")
    result = sam("--help")
    assert result.exit_code == 0 and "silo" in result.output


def test_silo_writes_the_documented_layout(config, tmp_path):
    result = sam("silo", "--config", config)
    assert result.exit_code == 0, result.output
    path = tmp_path / "small.h5"
    with h5py.File(path) as f:
        for key in ("kind", "sam_format_version", "software_version", "spec_toml", "spec_id", "seed",
                    "created", "wall_seconds", "threads", "python_version", "numpy_version",
                    "numba_version", "h5py_version"):
            assert key in f.attrs, key
        assert f.attrs["kind"] == "silo" and f.attrs["seed"] == 42
        for name in ("silo/W", "silo/absorbed", "hist/W/counts", "hist/W/edges",
                     "hist/w_bottom/counts", "hist/w_bottom/edges"):
            assert name in f and "unit" in f[name].attrs, name
        assert f["silo/W"].shape == (300,)
        assert f["silo/profile_mean"].shape == f["silo/profile_var"].shape == (41,)
        assert f["fields/w"].shape == f["fields/q"].shape == (2, 41, 13)
        s = f["summary"].attrs
        for key in ("W_mean", "W_mean_err", "W_std", "W_relstd", "W_relstd_err",
                    "W_sat", "W_sat_err", "lambda", "lambda_err"):
            assert key in s, key
        W = f["silo/W"][()]
        assert s["W_mean"] == pytest.approx(W.mean(), rel=1e-12)
        assert f["silo/profile_mean"][-1] == pytest.approx(W.mean(), rel=1e-12)
        # W + absorbed = w_g x grains for every silo
        grains = 7 * 21 + 6 * 20
        assert np.max(np.abs(W + f["silo/absorbed"][()] - grains)) < 1e-12 * grains
        counts = f["hist/w_bottom/counts"]
        assert counts[()].sum() + counts.attrs["underflow"] + counts.attrs["overflow"] == 300 * 7
    info = sam("info", path)
    assert info.exit_code == 0 and "W_relstd" in info.output and "spec_id" in info.output


def test_unwanted_observables_are_not_written(config, tmp_path):
    out = tmp_path / "lean.h5"
    result = sam("silo", "-c", config, "--out", out, "-q", "--set", "observables.profile=false",
                 "--set", "observables.hist_w_bottom=false", "--set", "observables.fields=0",
                 "--set", "observables.per_silo=false")
    assert result.exit_code == 0, result.output
    with h5py.File(out) as f:
        assert "silo" not in f and "fields" not in f and "w_bottom" not in f["hist"]
        assert "W_sat" not in f["summary"].attrs and "W_relstd" in f["summary"].attrs


def test_set_seed_and_out_are_recorded_in_the_resolved_spec(config, tmp_path):
    out = tmp_path / "other.h5"
    result = sam("silo", "-c", config, "--out", out, "--seed", 9, "--set", "lattice.L=5", "-q")
    assert result.exit_code == 0, result.output
    with h5py.File(out) as f:
        spec = f.attrs["spec_toml"]
        assert f.attrs["seed"] == 9 and "seed = 9" in spec and "L = 5" in spec
        assert f["fields/w"].shape[-1] == 11


def test_same_seed_same_numbers_any_threads_and_other_seeds_differ(config, tmp_path):
    one, two, other = (tmp_path / n for n in ("t1.h5", "t2.h5", "s.h5"))
    assert sam("silo", "-c", config, "-o", one, "--threads", 1, "-q").exit_code == 0
    assert sam("silo", "-c", config, "-o", two, "--threads", 2, "-q").exit_code == 0
    assert sam("silo", "-c", config, "-o", other, "--seed", 43, "-q").exit_code == 0
    assert_same(read_all(one), read_all(two))
    assert not np.array_equal(read_all(one)["silo/W"], read_all(other)["silo/W"])


def test_rerun_from_the_stored_provenance_gives_identical_data(config, tmp_path):
    first = tmp_path / "first.h5"
    assert sam("silo", "-c", config, "-o", first, "-q").exit_code == 0
    with h5py.File(first) as f:
        stored = f.attrs["spec_toml"]
    replay = tmp_path / "replay.toml"
    replay.write_text(stored)
    second = tmp_path / "second.h5"
    assert sam("silo", "-c", replay, "-o", second, "-q").exit_code == 0
    assert_same(read_all(first), read_all(second))
    with h5py.File(first) as f, h5py.File(second) as g:
        assert f.attrs["spec_id"] == g.attrs["spec_id"]


def _bad(tmp_path, text):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "text,expected",
    [
        ('kind = "silo"\n[lattice\nL = 3\n', "line 2"),
        (SMALL.replace("L = 6", "L = 6\nwidth = 3"), "lattice.width"),
        (SMALL.replace("L = 6", 'L = "six"'), "lattice.L"),
        (SMALL.replace("R_c = 0.4", "R_c = -1.0"), "arching.R_c"),
        (SMALL.replace("n_silos = 300", "n_silos = 0"), "ensemble.n_silos"),
    ],
)
def test_bad_specs_get_one_line_and_exit_code_2(tmp_path, text, expected):
    out = tmp_path / "small.h5"
    path = _bad(tmp_path, text.format(out=out))
    for command in (["silo", "-c", path], ["validate", path]):
        result = sam(*command)
        assert result.exit_code == 2, result.output
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and str(path) in lines[0] and expected in lines[0], lines
        assert "Traceback" not in result.output
    assert not out.exists()


def test_missing_file_existing_output_and_unwritable_folder(config, tmp_path):
    result = sam("silo", "-c", tmp_path / "nope.toml")
    assert result.exit_code == 2 and "nope.toml: file not found" in result.stderr
    assert sam("silo", "-c", config, "-q").exit_code == 0
    out = tmp_path / "small.h5"
    before = out.stat().st_mtime_ns
    result = sam("silo", "-c", config)
    assert result.exit_code == 2 and "file exists" in result.stderr and "--force" in result.stderr
    assert out.stat().st_mtime_ns == before
    assert sam("silo", "-c", config, "--force", "-q").exit_code == 0
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if os.access(locked, os.W_OK):
            pytest.skip("running as a user who can write anywhere")
        result = sam("silo", "-c", config, "-o", locked / "x.h5")
        assert result.exit_code == 2 and "not writable" in result.stderr
    finally:
        locked.chmod(0o700)


def test_an_unwritable_folder_is_refused(config, tmp_path, monkeypatch):
    """Also as root (who may write anywhere): a folder that cannot be created."""
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = sam("silo", "-c", config, "-o", blocker / "sub" / "x.h5")
    assert result.exit_code == 2 and "output.path" in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_info_refuses_files_that_are_not_sam_results(tmp_path):
    plain = tmp_path / "plain.h5"
    with h5py.File(plain, "w") as f:
        f["x"] = 1
    text = tmp_path / "text.h5"
    text.write_text("hello")
    for path, reason in ((plain, "not a sam results file"), (text, "not an HDF5 file"), (tmp_path / "no.h5", "not found")):
        result = sam("info", path)
        assert result.exit_code == 2 and reason in result.stderr


def test_an_interrupted_run_leaves_no_file(config, tmp_path, monkeypatch):
    import sam_cli.experiments.silo as silo

    def interrupted(spec, progress=None):
        raise KeyboardInterrupt

    monkeypatch.setattr(silo, "run_silo", interrupted)
    result = sam("silo", "-c", config)
    assert result.exit_code == 130 and "interrupted" in result.stderr
    assert list(tmp_path.glob("*.h5")) == [] and list(tmp_path.glob(".*")) == []


def test_sigterm_during_a_run_leaves_no_file(tmp_path):
    out = tmp_path / "big.h5"
    config = tmp_path / "big.toml"
    config.write_text(SMALL.replace("n_silos = 300", "n_silos = 300000").replace("H = 40", "H = 4000").format(out=out))
    proc = subprocess.Popen([sys.executable, "-m", "sam_cli", "silo", "-c", str(config), "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(6)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and "interrupted" in err
    assert not out.exists() and list(tmp_path.glob(".*")) == []
