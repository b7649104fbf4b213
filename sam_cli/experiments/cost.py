"""`sam cost`: what a spec will cost, from a short pilot run.

The pilot is the spec itself at a smaller size (the first silos, or fewer
fresh configurations and runs), grown until it takes about half a second
after a first tiny run that compiles the kernels. Times scale linearly with
the size, errors as 1/sqrt(size), from the pilot's own variance.
"""

import math
import time
from dataclasses import dataclass, field

from sam_cli import memory
from sam_cli.experiments import experiment_of
from sam_cli.experiments.target import DEFAULT_STATISTIC, error_of, fixed_size, size_of, target_of

PILOT_SECONDS = 0.5


def with_size(spec, size):
    spec = fixed_size(spec)
    if spec.kind == "stickslip":
        runs = max(1, round(spec.piston.n_runs * size / spec.piston.n_fresh))
        spec.piston.n_fresh, spec.piston.n_runs = size, min(runs, spec.piston.n_runs)
    else:
        spec.ensemble.n_silos = size
        if spec.kind == "silo":
            spec.observables.fields = min(spec.observables.fields, size)
    return spec


def timed(spec, repeats=1):
    """(result, best wall time of `repeats` runs)."""
    run = experiment_of(spec.kind)
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        result = run(spec)
        best = min(best, time.perf_counter() - t)
    return result, best


def pilot(spec):
    """(size, seconds, result) of the pilot run."""
    full = size_of(spec)
    timed(with_size(spec, min(full, 4)))  # compiles
    size = min(full, 16 if spec.kind != "stickslip" else 200)
    while True:
        result, seconds = timed(with_size(spec, size), repeats=2)
        if seconds >= PILOT_SECONDS or size >= full:
            return size, seconds, result
        size = min(full, max(size + 1, int(size * min(8.0, 1.5 * PILOT_SECONDS / max(seconds, 1e-3)))))


@dataclass
class Estimate:
    kind: str
    statistic: str
    pilot_size: int
    pilot_seconds: float
    full_size: int
    pilot_error: float
    predicted_seconds: float = math.nan  # of the spec as given
    rows: list = field(default_factory=list)  # (quantity, value)
    toggles: list = field(default_factory=list)  # (what is turned off, seconds, saving)

    @property
    def seconds_per_unit(self):
        return self.pilot_seconds / self.pilot_size

    def seconds_for(self, size):
        return self.seconds_per_unit * size

    def error_at(self, size):
        return self.pilot_error * math.sqrt(self.pilot_size / size)

    def size_for(self, error):
        return math.ceil(self.pilot_size * (self.pilot_error / error) * (self.pilot_error / error))


def memory_rows(spec):
    """The memory estimate a run checks before it starts, part by part."""
    rows = [(f"memory: {what} (MB)", size / 1e6) for what, size, _ in memory.parts(spec)]
    return rows + [("predicted memory (MB)", memory.total(spec) / 1e6),
                   ("memory available (MB)", memory.available() / 1e6)]


def toggles(spec):
    """(name, spec without it) for each effect and observable the spec turns on."""
    out = []

    def without(name, change):
        s = fixed_size(spec).model_copy(deep=True)
        change(s)
        out.append((name, s))

    if spec.kind == "silo":
        obs = spec.observables
        for flag in ("profile", "hist_W", "hist_w_bottom", "per_silo"):
            if getattr(obs, flag):
                without(f"observable {flag}", lambda s, f=flag: setattr(s.observables, f, False))
        if obs.fields:
            without(f"observable fields ({obs.fields} silos)", lambda s: setattr(s.observables, "fields", 0))
    if spec.kind in ("silo", "stickslip") and spec.arching.enabled:
        without("effect arching (slip rule)", lambda s: setattr(s.arching, "enabled", False))
    if spec.kind in ("silo", "sweep-rc") and spec.lattice.boundary == "absorbing":
        without("effect walls (absorbing -> periodic)", lambda s: setattr(s.lattice, "boundary", "periodic"))
    if spec.grains.q_law != "fixed":
        without(f"effect random q ({spec.grains.q_law} -> fixed)", lambda s: setattr(s.grains, "q_law", "fixed"))
    if spec.kind == "stickslip":
        if spec.piston.dynamics == "direct":
            without("direct dynamics (-> two-state)", lambda s: setattr(s.piston, "dynamics", "two-state"))
        if spec.piston.trace_every and spec.scan is None:
            without("F(t) traces", lambda s: setattr(s.piston, "trace_every", 0))
    return out


def piston_parts(spec):
    """Seconds per fresh configuration (per alpha) and per dynamics step."""
    from sam_cli.experiments.stickslip import fresh_transmission, piston_arguments, run_dynamics

    args = piston_arguments(spec, spec.scan.R_c[0] if spec.scan is not None and spec.scan.R_c else None)
    alpha = spec.piston.alpha if spec.scan is None else 0.5 * (spec.scan.alpha_min + spec.scan.alpha_max)
    small = with_size(spec, min(spec.piston.n_fresh, 2000))
    small.piston.n_runs, small.piston.steps = 1, min(spec.piston.steps, 200_000)
    fresh_transmission(small, args, [alpha])  # compiles
    run_dynamics(small, args, alpha, spec.piston.p, 0.1, 0, False)
    t = time.perf_counter()
    fresh_transmission(small, args, [alpha])
    per_config = (time.perf_counter() - t) / small.piston.n_fresh
    t = time.perf_counter()
    run_dynamics(small, args, alpha, spec.piston.p, 0.1, 0, False)
    per_step = (time.perf_counter() - t) / small.piston.steps
    return per_config, per_step


def estimate(spec):
    """Pilot the spec and predict its time, memory and error."""
    if spec.kind == "stickslip":
        return estimate_piston(spec)
    target = target_of(spec)
    if target:
        statistic = target[1]
    else:
        statistic = "pi" if spec.kind == "stickslip" and spec.scan is None else DEFAULT_STATISTIC[spec.kind]
    size, seconds, result = pilot(spec)
    est = Estimate(spec.kind, statistic, size, seconds, size_of(spec), error_of(result, statistic))
    est.predicted_seconds = est.seconds_for(est.full_size)
    unit = "fresh configuration (with its share of the dynamics)" if spec.kind == "stickslip" else "silo"
    est.rows += [
        (f"pilot: {unit}s", size),
        ("pilot: seconds", seconds),
        (f"seconds per {unit}", est.seconds_per_unit),
        (f"predicted seconds for {est.full_size} ({spec.kind} size of the spec)", est.seconds_for(est.full_size)),
        *memory_rows(spec),
        (f"pilot error of {statistic}", est.pilot_error),
        (f"predicted error of {statistic} at {est.full_size}", est.error_at(est.full_size)),
    ]
    if math.isfinite(est.pilot_error):
        goals = [target[0]] if target else [est.error_at(est.full_size) / k for k in (2, 5)]
        for goal in goals:
            n = est.size_for(goal)
            est.rows.append((f"to reach {statistic} error {goal:.3g}: size, seconds", f"{n}, {est.seconds_for(n):.3g}"))
    for name, other in toggles(spec):
        timed(with_size(other, min(size, 4)))  # compiles that variant
        _, t = timed(with_size(other, size), repeats=2)
        est.toggles.append((name, t, 1 - t / seconds))
    return est


def estimate_piston(spec):
    """The piston's cost: fresh configurations and dynamics steps separately
    (their numbers do not scale together), errors from the pilot."""
    p, scan = spec.piston, spec.scan
    per_config, per_step = piston_parts(spec)
    values = len(scan.p or scan.R_c) if scan else 1
    alphas = scan.n_alpha + 14 if scan else 1  # the grid, then the bisection
    runs_per_value = scan.n_alpha if scan else 1
    seconds = values * (per_config * p.n_fresh * alphas + per_step * p.steps * p.n_runs * runs_per_value)
    est = Estimate("stickslip", "alpha_c" if scan else "pi", 1, 0.0, p.n_fresh, math.nan, seconds)
    est.rows += [
        ("seconds per fresh configuration (one alpha)", per_config),
        ("seconds per dynamics step (one run; runs go in parallel)", per_step),
        ("predicted seconds for the spec (one thread)", seconds),
        *memory_rows(spec),
    ]
    if scan is None:
        size, _, result = pilot(spec)
        pi = result.summary["pi"]
        err = math.sqrt(max(pi * (1 - pi), 1 / p.n_fresh) / p.n_fresh)
        est.rows += [(f"pilot pi ({size} configurations)", pi), (f"predicted pi error at n_fresh = {p.n_fresh}", err)]
        for goal in (err / 2, err / 5):
            n = math.ceil(p.n_fresh * (err / goal) * (err / goal))
            est.rows.append((f"to reach pi error {goal:.3g}: n_fresh, seconds", f"{n}, {per_config * n:.3g}"))
    for name, other in toggles(spec):
        if scan is None:
            timed(with_size(other, 4))
            _, t = timed(other)
            _, base = timed(fixed_size(spec))
            est.toggles.append((name, t, 1 - t / base))
    return est
