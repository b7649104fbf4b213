"""How the work of a run splits: shard ranges, what is left to do, SLURM
array tasks.

Every kind's work is a few axes of independent units (silos for `silo`
and `sweep-rc`; fresh configurations and runs for one `stickslip`
experiment; scan points for a `stickslip` scan). A shard is a contiguous
slice of each axis; its finished work is a sam_cli.work.Work, which adds
up with the other shards' to the unsharded run's bit for bit.
"""

import os

def remaining(assigned, part):
    """The ranges of `assigned` (one per axis) that a Work has not done
    yet; a Work's ranges start at the start of each assigned range."""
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
