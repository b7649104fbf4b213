"""The three-dimensional silo's numbers do not change, and do not depend on the processor:
test_digests.py's fingerprints (a SHA-256 digest of every dataset, every summary value's
bits) of a matrix of small 3D specs, stored in tests/digests_3d.json, here and in a
process that computes as a baseline x86-64 would (docs/reproducibility.md). A file of its
own, so that the 2D matrix and its digests stay exactly as they were (docs/model.md
section 9). Regenerate, for an intended change of a statistic only, with
SAM_WRITE_DIGESTS=1 python -m pytest -n 0 tests/test_digests_3d.py."""

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

import sam_cli as sam
from test_digests import RAW, fingerprint, other_processor_environment

pytestmark = pytest.mark.xdist_group("three_d")  # one worker compiles the 3D kernels once for both files
DIGESTS = Path(__file__).with_name("digests_3d.json")
SMALL = {"lattice.L": 4, "lattice.H": 30, "ensemble.n_silos": 150, "observables.fields": 2}
# the (law, slip rule) pairs of tests/test_three_d.py's kernel cases: no kernel compiled for this file alone
CASES = {"configs/silo_3d.toml": {"ensemble.n_silos": 1000}}
for law, boundary, R_c in (("uniform", "absorbing", 0.4), ("uniform", "periodic", 0.0), ("uniform", "absorbing", 1.5),
                           ("band", "periodic", None), ("beta", "absorbing", 0.25), ("fixed", "periodic", 0.0),
                           ("simplex", "absorbing", None), ("simplex", "periodic", None)):
    overrides = SMALL | {"grains.q_law": law, "lattice.boundary": boundary}
    overrides.update({"arching.R_c": R_c} if R_c is not None else {"arching.enabled": False})
    CASES[f"silo 3D {law} {boundary} R_c={R_c}"] = overrides
SWEEPS = {"sweep 3D exact absorbing": {"lattice.boundary": "absorbing"},
          "sweep 3D grid periodic": {"lattice.boundary": "periodic", "sweep.mode": "grid", "sweep.dR": 0.01,
                                     "sweep.perturbations": 0}}
for case, overrides in SWEEPS.items():
    CASES[case] = {"lattice.dimension": 3, "lattice.L": 3, "lattice.H": 24, "ensemble.n_silos": 30,
                   "sweep.perturbations": 100} | overrides


# another processor: the cases of three kernels (the draws of the uniform and beta laws, the slip rule,
# both walls, the sweep), as each kernel compiles anew for the generic processor (some 10 s each); the
# simplex law's hashes and sort are integer and min/max operations, the 2D file's other processor covers them
ELSEWHERE = ("configs/silo_3d.toml", "silo 3D uniform periodic R_c=0.0", "silo 3D beta absorbing R_c=0.25",
             "sweep 3D exact absorbing")


def fingerprints(cases=tuple(CASES)):
    config = {case: "configs/sweep_rc.toml" if case in SWEEPS else "configs/silo_3d.toml" for case in CASES}
    return {case: fingerprint(sam.run(sam.load_spec(config[case], CASES[case]))) for case in cases}


def changes(found):
    """Lines naming what differs from the stored digests, raw data first."""
    stored = json.loads(DIGESTS.read_text())
    raw, statistics = [], []
    for case, new in found.items():
        old = stored.get(case, {})
        for key in sorted(set(old) | set(new)):
            if old.get(key) != new.get(key):
                name = key.split(":", 1)[1]
                (raw if key.startswith("data:") and name.startswith(RAW) else statistics).append(f"{case}: {key}")
    return [f"RAW DATA CHANGED {line}" for line in raw] + [f"statistic changed {line}" for line in statistics]


@pytest.mark.slow
def test_3d_results_have_the_stored_digests():
    found = fingerprints()
    if os.environ.get("SAM_WRITE_DIGESTS"):
        DIGESTS.write_text(json.dumps(found, indent=0, sort_keys=True) + "\n")
    differ = changes(found)
    assert not differ, "\n".join(differ)


@pytest.mark.slow
def test_3d_results_are_the_same_on_another_processor(tmp_path):
    from sam_cli.kernels.jit import cache_key

    cache = Path(tempfile.gettempdir()) / f"sam-generic-kernels-{os.getuid()}-{cache_key()}"
    out = tmp_path / "found.json"
    code = ("import json, sys; sys.path.insert(0, 'tests'); import test_digests_3d as t; "
            f"json.dump(t.fingerprints(t.ELSEWHERE), open({str(out)!r}, 'w'))")
    done = subprocess.run([sys.executable, "-c", code], cwd=Path(__file__).parents[1],
                          env=other_processor_environment(cache), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    differ = changes(json.loads(out.read_text()))
    assert not differ, "\n".join(differ)
