"""`sam cost`: what a spec will cost, from a short pilot run (a kind's
`estimate`; the piston has its own, experiments/stickslip.py).

The pilot is the spec itself at a smaller size (the first silos, or fewer
fresh configurations and runs), grown until it takes about half a second
after a first tiny run that compiles the kernels. Times scale linearly with
the size, errors as 1/sqrt(size), from the pilot's own variance.
"""

import math
import sys
import time
from dataclasses import dataclass, field

from sam_cli import memory

PILOT_SECONDS = 0.5


def timed(kind, spec, repeats=1):
    """(result, best wall time of `repeats` runs)."""
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        result = kind.run(spec)
        best = min(best, time.perf_counter() - t)
    return result, best


def pilot(kind, spec):
    """(size, seconds, result) of the pilot run."""
    full = kind.size_of(spec)
    timed(kind, kind.with_size(spec, min(full, 4)))  # compiles
    size = min(full, kind.pilot_start)
    while True:
        result, seconds = timed(kind, kind.with_size(spec, size), repeats=2)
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


def estimate_by_pilot(kind, spec):
    """Pilot the spec and predict its time, memory and error."""
    target = kind.target_of(spec)
    statistic = target[1] if target else kind.statistic
    size, seconds, result = pilot(kind, spec)
    est = Estimate(kind.name, statistic, size, seconds, kind.size_of(spec), kind.error_of(result, statistic))
    est.predicted_seconds = est.seconds_for(est.full_size)
    est.rows += [
        ("pilot: silos", size),
        ("pilot: seconds", seconds),
        ("seconds per silo", est.seconds_per_unit),
        (f"predicted seconds for {est.full_size} ({kind.name} size of the spec)", est.seconds_for(est.full_size)),
        *memory_rows(spec),
        (f"pilot error of {statistic}", est.pilot_error),
        (f"predicted error of {statistic} at {est.full_size}", est.error_at(est.full_size)),
    ]
    if math.isfinite(est.pilot_error):
        goals = [target[0]] if target else [est.error_at(est.full_size) / k for k in (2, 5)]
        for goal in goals:
            n = est.size_for(goal)
            est.rows.append((f"to reach {statistic} error {goal:.3g}: size, seconds", f"{n}, {est.seconds_for(n):.3g}"))
    for name, change in kind.toggles(spec):
        other = kind.fixed_size(spec)
        change(other)
        timed(kind, kind.with_size(other, min(size, 4)))  # compiles that variant
        _, t = timed(kind, kind.with_size(other, size), repeats=2)
        est.toggles.append((name, t, 1 - t / seconds))
    return est


def estimate(spec):
    """`sam cost` of a spec: its kind's estimate."""
    from sam_cli.experiments import KINDS

    return KINDS[spec.kind].estimate(spec, sys.modules[__name__])
