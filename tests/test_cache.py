"""Compiled kernels are never stale: their cache folder is named by a hash of
every source file they are compiled from (sam_cli/kernels/jit.py)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import sam_cli
from sam_cli.kernels import jit

# 500 silos: enough to load the kernels (smaller runs go through NumPy)
RUN = """
import sam_cli as sam
from sam_cli.kernels import jit
assert sam.__file__.startswith({package!r}), sam.__file__
spec = sam.load_spec({{"kind": "silo", "seed": 3, "lattice": {{"L": 4, "H": 30}}, "arching": {{"R_c": 0.4}},
                      "ensemble": {{"n_silos": 500}}, "observables": {{"hist_W": False, "hist_w_bottom": False, "profile": False}}}})
print(repr(float(sam.run(spec).summary["W_mean"])), jit.CACHE_DIR)
"""


def test_the_kernels_are_compiled_from_the_package_modules_they_import():
    names = {p.relative_to(jit.PACKAGE).as_posix() for p in jit.kernel_sources()}
    assert {"kernels/silo.py", "kernels/sweep.py", "kernels/piston.py", "kernels/jit.py", "rng.py"} <= names
    assert "cli.py" not in names and "spec.py" not in names


def test_the_cache_lies_outside_the_package():
    """So that a read-only or shared install works: nothing is written next
    to the sources."""
    assert jit.CACHE_DIR is not None and not jit.CACHE_DIR.is_relative_to(jit.PACKAGE)
    assert jit.CACHE_DIR.name == f"kernels-{jit.cache_key()}"


@pytest.mark.slow
def test_a_changed_helper_recompiles_the_kernels_and_changes_the_result(tmp_path):
    """Change only rng.py (the draws) in a copy of the package: the next run
    compiles again and gives the new numbers, those of an empty cache."""
    package = tmp_path / "copy" / "sam_cli"
    shutil.copytree(Path(sam_cli.__file__).parent, package, ignore=shutil.ignore_patterns("__pycache__"))
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")

    def run(cache_home):
        env = dict(os.environ, PYTHONPATH=str(package.parent), XDG_CACHE_HOME=str(cache_home),
                   NUMBA_CACHE_DIR=str(blocker / "sub"))  # unwritable: the user's cache folder is used
        code = RUN.format(package=str(package))
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=tmp_path,
                             timeout=300)
        assert out.returncode == 0, out.stderr
        W, folder = out.stdout.split()
        return float(W), Path(folder)

    W_before, folder_before = run(tmp_path / "cache")
    assert folder_before.parent == tmp_path / "cache" / "sam" and any(folder_before.iterdir())
    assert run(tmp_path / "cache") == (W_before, folder_before)  # unchanged sources: the same kernels

    rng = package / "rng.py"
    text = rng.read_text()
    old = "    return (x >> _S11) * _UNIT\n"
    assert old in text
    rng.write_text(text.replace(old, "    return (np.uint64(2**53 - 1) - (x >> _S11)) * _UNIT  # mirrored draws\n"))

    W_after, folder_after = run(tmp_path / "cache")
    assert folder_after != folder_before and any(folder_after.iterdir())  # compiled again
    assert W_after != W_before
    assert run(tmp_path / "empty")[0] == W_after
