"""How the work of a run splits, and how its finished parts add up again.

Every kind's work is a few axes of independent units whose draws depend on
their index only (docs/model.md section 2): silos for `silo` and
`sweep-rc`; fresh configurations and runs for one `stickslip` experiment;
scan points for a `stickslip` scan. A shard, a checkpoint and a resumed run
all compute a `Partial`, the finished units of some ranges of the axes in a
mergeable form: arrays over the units (concatenated in unit order), integer
counts (added), and moments merged in a fixed tree (MomentTree). Adding the
parts in unit order and finishing them gives the unsharded run's results
bit for bit, because every floating-point operation is the same.
"""

import os
from dataclasses import dataclass, field

import numpy as np

from sam_cli.observables import MomentTree, Moments


@dataclass
class Partial:
    """Finished work over ranges of a kind's axes of units."""

    done: list  # per axis: [lo, hi) ranges done, in order
    arrays: dict = field(default_factory=dict)  # name -> array over those units (or their rows), concatenated
    counts: dict = field(default_factory=dict)  # name -> integer array, added
    trees: dict = field(default_factory=dict)  # name -> MomentTree

    def units(self):
        """Units done, per axis."""
        return [sum(hi - lo for lo, hi in ranges) for ranges in self.done]


def combine(parts):
    """Add Partials of disjoint ranges, taken in the order of their first
    unit (an iterable: each part is used once, so they can be read one by one)."""
    out, arrays = None, {}
    for part in sorted(parts, key=lambda p: [r[0][0] if r else 0 for r in p.done]):
        if out is None:
            out = Partial([[] for _ in part.done])
        for axis, ranges in enumerate(part.done):
            for lo, hi in ranges:
                if out.done[axis] and out.done[axis][-1][1] == lo:
                    out.done[axis][-1] = (out.done[axis][-1][0], hi)
                elif hi > lo:
                    out.done[axis].append((lo, hi))
        for name, data in part.arrays.items():
            arrays.setdefault(name, []).append(data)
        for name, data in part.counts.items():
            out.counts[name] = out.counts[name] + data if name in out.counts else data.copy()
        for name, tree in part.trees.items():
            merged = out.trees.setdefault(name, MomentTree())
            for node in tree.nodes:
                merged.push(*node)
    out.arrays = {name: np.concatenate(pieces) for name, pieces in arrays.items()}
    return out


def remaining(assigned, part):
    """The ranges of `assigned` (one per axis) that a Partial has not done
    yet; a Partial's work starts at the start of each assigned range."""
    out = []
    for (lo, hi), ranges in zip(assigned, part.done):
        end = ranges[-1][1] if ranges else lo
        out.append((end, hi))
    return out


MAX_SHARDS = 100_000  # more shards than any cluster array; merge lists what is missing by ranges


def check_shard(shard, where="shard"):
    """(k, n) as two ints with 1 <= k <= n <= MAX_SHARDS, else UserError."""
    from sam_cli.errors import COMMAND_LINE, UserError

    try:
        k, n = shard
    except (TypeError, ValueError):
        raise UserError(COMMAND_LINE, where, f"{shard!r}: expected (K, N)") from None
    if isinstance(k, bool) or isinstance(n, bool) or not (isinstance(k, int) and isinstance(n, int)):
        raise UserError(COMMAND_LINE, where, f"{shard!r}: K and N must be integers")
    if not 1 <= k <= n:
        raise UserError(COMMAND_LINE, where, f"shard {k} of {n}: need 1 <= K <= N")
    if n > MAX_SHARDS:
        raise UserError(COMMAND_LINE, where, f"{n} shards: at most {MAX_SHARDS}")
    return k, n


def ranges_text(numbers, most=10):
    """Sorted integers as '1-4, 7, 9-12' (the first `most` runs, then how many more)."""
    runs = []
    for x in numbers:
        if runs and x == runs[-1][1] + 1:
            runs[-1][1] = x
        else:
            runs.append([x, x])
    text = ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in runs[:most])
    return text + (f" and {len(runs) - most} more ranges" if len(runs) > most else "")


def shard_ranges(sizes, k, n):
    """Shard k of n (1-based) of axes of the given sizes: a contiguous slice
    of each axis, [floor((k-1) size / n), floor(k size / n)); a `step`
    divides every slice boundary except the axis end."""
    out = []
    for size, step in sizes:
        blocks = -(-size // step)
        lo, hi = (k - 1) * blocks // n * step, k * blocks // n * step
        out.append((min(lo, size), min(hi, size)))
    return out


def to_datasets(partial):
    """The Partial as (path, array) pairs under /partial of a file."""
    out = {}
    for axis, ranges in enumerate(partial.done):
        out[f"partial/done/{axis}"] = np.array(ranges, dtype=np.int64).reshape(-1, 2)
    for name, data in partial.arrays.items():
        out[f"partial/arrays/{name}"] = data
    for name, data in partial.counts.items():
        out[f"partial/counts/{name}"] = data
    for name, tree in partial.trees.items():
        index = np.array([(s, n, m.count) for s, n, m in tree.nodes], dtype=np.int64).reshape(-1, 3)
        out[f"partial/trees/{name}/index"] = index
        out[f"partial/trees/{name}/mean"] = np.array([m.mean for _, _, m in tree.nodes])
        out[f"partial/trees/{name}/m2"] = np.array([m.m2 for _, _, m in tree.nodes])
    return out


def from_datasets(data):
    """The Partial stored under /partial (a dict path -> array, as read)."""
    prefix = "partial/"
    axes = sorted(int(k.split("/")[2]) for k in data if k.startswith(prefix + "done/"))
    part = Partial([[tuple(int(x) for x in r) for r in data[f"{prefix}done/{a}"]] for a in axes])
    for key, value in data.items():
        if key.startswith(prefix + "arrays/"):
            part.arrays[key[len(prefix + "arrays/"):]] = value
        elif key.startswith(prefix + "counts/"):
            part.counts[key[len(prefix + "counts/"):]] = value
        elif key.startswith(prefix + "trees/") and key.endswith("/index"):
            name = key[len(prefix + "trees/"):-len("/index")]
            means, m2s = data[f"{prefix}trees/{name}/mean"], data[f"{prefix}trees/{name}/m2"]
            part.trees[name] = MomentTree([(int(s), int(n), Moments(int(c), mean, m2))
                                          for (s, n, c), mean, m2 in zip(value, means, m2s)])
    return part


def slurm_array_task(option, need_count=False):
    """The 0-based position of this task in its SLURM array (from the array's
    first index, over its step) and the array's task count (None if unset);
    outside an array, a UserError naming the command-line `option`."""
    from sam_cli.errors import COMMAND_LINE, UserError

    env = os.environ
    if "SLURM_ARRAY_TASK_ID" not in env or (need_count and "SLURM_ARRAY_TASK_COUNT" not in env):
        raise UserError(COMMAND_LINE, option, "slurm: not inside a SLURM array task (no SLURM_ARRAY_TASK_ID)")
    step = int(env.get("SLURM_ARRAY_TASK_STEP") or 1)
    k = (int(env["SLURM_ARRAY_TASK_ID"]) - int(env.get("SLURM_ARRAY_TASK_MIN", 0))) // step
    count = env.get("SLURM_ARRAY_TASK_COUNT")
    return k, int(count) if count else None
