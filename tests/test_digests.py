"""The numbers do not change, and do not depend on the processor: a SHA-256
digest of every dataset and the value of every summary statistic of the
shipped configs and of a matrix of small specs (every law, boundary,
threshold and observable), stored in tests/digests.json.

How a change of bits is judged:
- raw simulation data (RAW below: per-silo W and absorbed weight, the
  profile's sums, fields, jams and transmissions, return times, traces, the
  sweep tables) must never change: a change there is a change of the model,
  its draws or the order of its arithmetic, and is a bug unless an issue asks
  for exactly that;
- a statistic computed from them (histogram edges and counts, fits, errors,
  exponents, every summary value) may move when its definition or its
  arithmetic is changed on purpose; then regenerate the file with
  SAM_WRITE_DIGESTS=1 python -m pytest -n 0 tests/test_digests.py and say why in
  the commit.
Either way the test fails and names the datasets that moved.

History: the raw digests were made on 2026-12-14 (AMD EPYC, AVX2), before the
kernels were laid out for SIMD; the statistics were regenerated once on
2026-12-15 when they moved to sam_cli.libm and NumPy's own sums (the
reproducibility issue), which changed no raw dataset.

The second test runs the same cases in a subprocess that acts as another
processor (docs/reproducibility.md): NumPy with every optional CPU feature
off, numba compiling for a generic x86-64 (its own cache folder), and
glibc's math library in its SSE2 variants (no FMA, no AVX).
"""

import hashlib
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

import sam_cli as sam

DIGESTS = Path(__file__).with_name("digests.json")
RAW = ("silo/", "fields/", "fresh/", "returns/", "traces/", "sweep/")

CASES = {f"configs/{name}.toml": {} for name in ("silo", "qmodel_periodic", "arching_paper", "sweep_rc", "stickslip")}
CASES["configs/stickslip_scan.toml"] = {"scan.p": [0.05, 0.1], "piston.steps": 5000, "piston.n_fresh": 3000}
for law in ("uniform", "band", "beta", "fixed"):
    for boundary in ("absorbing", "periodic"):
        for R_c in (None, 0.0, 0.5, 1.5):
            overrides = {"grains.q_law": law, "lattice.boundary": boundary, "lattice.L": 6, "lattice.H": 50,
                         "ensemble.n_silos": 200, "observables.fields": 2}
            overrides.update({"arching.R_c": R_c} if R_c is not None else {"arching.enabled": False})
            CASES[f"silo {law} {boundary} R_c={R_c}"] = overrides


def fingerprint(result):
    """{"data:NAME": digest of the dataset, "summary:KEY": the value, every bit}."""
    out = {}
    for name in sorted(result.data):
        data = np.ascontiguousarray(result.data[name])
        h = hashlib.sha256(f"{name} {data.dtype} {data.shape}".encode())
        h.update(data.astype(str).tobytes() if data.dtype == object else data.tobytes())
        out[f"data:{name}"] = h.hexdigest()[:32]
    for key in sorted(result.summary):
        value = result.summary[key]
        if isinstance(value, (float, np.floating)):
            value = float(value).hex()  # every bit, in a form no library version changes
        elif isinstance(value, (bool, np.bool_, int, np.integer)):
            value = int(value)
        out[f"summary:{key}"] = str(value)
    return out


def run(case):
    config = case if case.startswith("configs/") else "configs/silo.toml"
    return sam.run(sam.load_spec(config, CASES[case]))


def group_of(case):
    """The shipped configs, and the matrix by q law: parts the tests may run side by side."""
    return "configs" if case.startswith("configs/") else case.split()[1]


GROUPS = sorted({group_of(case) for case in CASES})


def fingerprints(group):
    return {case: fingerprint(run(case)) for case in CASES if group_of(case) == group}


def changes(found):
    """Lines naming what differs from the stored digests, raw data first."""
    stored = json.loads(DIGESTS.read_text())
    raw, statistics = [], []
    for case in found:
        old, new = stored.get(case, {}), found[case]
        for key in sorted(set(old) | set(new)):
            if old.get(key) != new.get(key):
                name = key.split(":", 1)[1]
                (raw if key.startswith("data:") and name.startswith(RAW) else statistics).append(f"{case}: {key}")
    return [f"RAW DATA CHANGED {line}" for line in raw] + [f"statistic changed {line}" for line in statistics]


def other_processor_environment(cache):
    """The environment of a process that computes as a baseline x86-64 would."""
    from numpy._core._multiarray_umath import __cpu_dispatch__

    env = dict(os.environ)
    env.update(NPY_DISABLE_CPU_FEATURES=" ".join(__cpu_dispatch__), NUMBA_CPU_NAME="generic",
               NUMBA_CACHE_DIR=str(cache), GLIBC_TUNABLES="glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4,-AVX512F,-AVX")
    return env


@pytest.mark.slow
@pytest.mark.parametrize("group", GROUPS)
def test_results_have_the_stored_digests(group):
    found = fingerprints(group)
    if os.environ.get("SAM_WRITE_DIGESTS"):  # run without -n: the groups update one file
        stored = json.loads(DIGESTS.read_text()) if DIGESTS.exists() else {}
        DIGESTS.write_text(json.dumps(stored | found, indent=0, sort_keys=True) + "\n")
    differ = changes(found)
    assert not differ, "\n".join(differ)


@pytest.mark.slow
def test_results_are_the_same_on_another_processor(tmp_path):
    from sam_cli.kernels.jit import cache_key

    # one process for every case: each generic kernel is compiled once (42 s of its 48 s here, cold),
    # into a folder kept for the next run of this source (numba's cache is safe to share)
    cache = Path(tempfile.gettempdir()) / f"sam-generic-kernels-{os.getuid()}-{cache_key()}"
    out = tmp_path / "found.json"
    code = ("import json, sys; sys.path.insert(0, 'tests'); import test_digests as t; "
            f"json.dump({{c: v for g in t.GROUPS for c, v in t.fingerprints(g).items()}}, open({str(out)!r}, 'w'))")
    done = subprocess.run([sys.executable, "-c", code], cwd=Path(__file__).parents[1],
                          env=other_processor_environment(cache), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    differ = changes(json.loads(out.read_text()))
    assert not differ, "\n".join(differ)
