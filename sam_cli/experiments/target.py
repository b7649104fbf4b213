"""Runs to a target error instead of a count (what accuracy costs).

A target run repeats the experiment with a growing size (silos; for a
stick-slip scan, fresh configurations and runs) until the standard error of
the chosen statistic is below the target, or the time budget is spent. Each
round is a complete fixed-size run, so the result is exactly the fixed-count
run of the final size (the first N silos, since draws are counter-based);
the stored spec is that fixed-count run. A round that would not fit in
memory is not started: the run stops there and says so.
"""

import math
import time

import numpy as np

from sam_cli import memory

DEFAULT_STATISTIC = {"silo": "W_relstd", "sweep-rc": "delta_exponent", "stickslip": "alpha_c"}
SAFETY = 1.1  # aim 10 % past the 1/sqrt(N) prediction
MAX_GROWTH = 16.0


def target_of(spec):
    """(target_error, statistic, time_budget), or None for a fixed-size run."""
    if spec.kind == "stickslip":
        scan = spec.scan
        if scan is None or scan.target_error is None:
            return None
        return scan.target_error, "alpha_c", scan.time_budget
    ens = spec.ensemble
    if ens.target_error is None:
        return None
    return ens.target_error, ens.target_statistic or DEFAULT_STATISTIC[spec.kind], ens.time_budget


def size_of(spec):
    """The size that the error falls with as 1/sqrt(size)."""
    return spec.piston.n_fresh if spec.kind == "stickslip" else spec.ensemble.n_silos


def resized(spec, factor):
    """A copy of the spec with its size multiplied by `factor` (at least +1)."""
    spec = spec.model_copy(deep=True)
    if spec.kind == "stickslip":
        spec.piston.n_fresh = max(spec.piston.n_fresh + 1, math.ceil(spec.piston.n_fresh * factor))
        spec.piston.n_runs = max(spec.piston.n_runs, math.ceil(spec.piston.n_runs * factor))
    else:
        spec.ensemble.n_silos = max(spec.ensemble.n_silos + 1, math.ceil(spec.ensemble.n_silos * factor))
    return spec


def error_of(result, statistic):
    """The standard error of the statistic in a result (inf if undefined)."""
    if statistic == "alpha_c":
        d = result.datasets
        errs = np.concatenate([d["scan/alpha_c_err"].data, d["scan/alpha_c_dynamics_err"].data])
        return float(np.max(errs)) if np.all(np.isfinite(errs)) else math.inf
    err = result.summary.get(f"{statistic}_err", np.nan)
    return float(err) if np.isfinite(err) else math.inf


def fixed_size(spec):
    """The spec without its target: the fixed-count run that reproduces a file."""
    spec = spec.model_copy(deep=True)
    if spec.kind == "stickslip":
        if spec.scan is not None:
            spec.scan.target_error = None
    else:
        spec.ensemble.target_error = None
        spec.ensemble.target_statistic = None
    return spec


def run_to_target(spec, experiment, progress=None):
    """Run `experiment` on the spec, to its target if it has one.

    Returns (result, spec of the run that produced it). `progress(done,
    total, note)` shows the current error and the projected time left.
    """
    target = target_of(spec)
    if target is None:
        return experiment(spec, progress=progress), spec
    goal, statistic, budget = target
    start = time.perf_counter()
    current = fixed_size(spec)
    rounds, note = 0, f"first round: size {size_of(current)}"
    while True:
        rounds += 1

        def bar(done, total, note=note):
            if progress is not None:
                progress(done, total, note)

        t0 = time.perf_counter()
        result = experiment(current, progress=bar)
        took = time.perf_counter() - t0
        err = error_of(result, statistic)
        left = budget - (time.perf_counter() - start)
        if err <= goal:
            status = f"target reached: {statistic} error {err:.3g} <= {goal:g}"
            break
        factor = min(SAFETY * (err / goal) * (err / goal), MAX_GROWTH) if math.isfinite(err) else 4.0
        factor = min(factor, left / took) if took > 0 else factor
        if factor <= 1.05:
            status = f"time budget spent: {statistic} error {err:.3g} > {goal:g} after {budget:g} s"
            break
        bigger = resized(current, factor)
        need, free = memory.total(bigger), memory.available()
        if need > free:
            status = (f"memory: {statistic} error {err:.3g} > {goal:g}; the next round (size {size_of(bigger)}) "
                      f"would need {need / 1e9:.3g} GB of the {free / 1e9:.3g} GB available")
            break
        current = bigger
        note = f"error {err:.3g} > target {goal:g}: size {size_of(current)}, ~{took * factor:.0f} s"
    result.summary.update(
        target_error=goal, target_statistic=statistic, target_reached=err <= goal, target_status=status,
        target_rounds=rounds, target_final_error=err,
    )
    return result, current
