"""The numbers do not change: SHA-256 digests of every dataset and summary
value of the shipped configs and of a matrix of small specs (every law,
boundary, threshold and observable), stored in tests/digests.json.

A change that alters any bit fails here. Where a change of the numbers is
intended (a new rule, a new statistic), regenerate the file with
SAM_WRITE_DIGESTS=1 python -m pytest tests/test_digests.py and say why in
the commit. The digests were made on 2026-12-14, before the kernels were
laid out for SIMD (the speed issue), so that work can show it changed no bit.
"""

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pytest

import sam_cli as sam

DIGESTS = Path(__file__).with_name("digests.json")

CASES = {f"configs/{name}.toml": {} for name in ("silo", "qmodel_periodic", "arching_paper", "sweep_rc", "stickslip")}
CASES["configs/stickslip_scan.toml"] = {"scan.p": [0.05, 0.1], "piston.steps": 5000, "piston.n_fresh": 3000}
for law in ("uniform", "band", "beta", "fixed"):
    for boundary in ("absorbing", "periodic"):
        for R_c in (None, 0.0, 0.5, 1.5):
            overrides = {"grains.q_law": law, "lattice.boundary": boundary, "lattice.L": 6, "lattice.H": 50,
                         "ensemble.n_silos": 200, "observables.fields": 2}
            overrides.update({"arching.R_c": R_c} if R_c is not None else {"arching.enabled": False})
            CASES[f"silo {law} {boundary} R_c={R_c}"] = overrides


def digest(result):
    h = hashlib.sha256()
    for name in sorted(result.data):
        data = np.ascontiguousarray(result.data[name])
        h.update(f"{name} {data.dtype} {data.shape}".encode())
        h.update(data.astype(str).tobytes() if data.dtype == object else data.tobytes())
    for key in sorted(result.summary):
        value = result.summary[key]
        if isinstance(value, (float, np.floating)):
            value = float(value).hex()  # every bit, in a form no library version changes
        elif isinstance(value, (bool, np.bool_, int, np.integer)):
            value = int(value)
        h.update(f"{key}={value}".encode())
    return h.hexdigest()


def run(case):
    config = case if case.startswith("configs/") else "configs/silo.toml"
    return sam.run(sam.load_spec(config, CASES[case]))


@pytest.mark.slow
def test_results_have_the_stored_digests():
    found = {case: digest(run(case)) for case in CASES}
    if os.environ.get("SAM_WRITE_DIGESTS"):
        DIGESTS.write_text(json.dumps(found, indent=1, sort_keys=True) + "\n")
    stored = json.loads(DIGESTS.read_text())
    changed = [case for case in CASES if stored.get(case) != found[case]]
    assert not changed, f"results changed for: {changed}"
