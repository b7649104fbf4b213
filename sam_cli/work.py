"""The finished work of a run in mergeable form, and how parts of it add up.

Every kind's work is a few axes of independent units whose draws depend on
their index only (docs/model.md section 2). A shard, a checkpoint and a
resumed run all hold a `Work`: the ranges of units done and the kind's own
fields, declared on a dataclass (experiments/<kind>.py) as one of
- `concatenated()`: arrays over the units (or their rows), in unit order;
  a field may also be a dict of such arrays;
- `added()`: integer counts, summed;
- `trees()`: a list of MomentTrees (statistics.MomentTree), merged in
  their fixed order.
Adding the parts in unit order and finishing them gives the unsharded
run's results bit for bit, because every floating-point operation is the
same. A field that a spec does not ask for stays None.

On disk (shard files and checkpoints) the work lies under /partial:
done/AXIS, arrays/NAME (or arrays/NAME/KEY), counts/NAME and
trees/NAME_G/{index,mean,m2}.
"""

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from sam_cli.errors import UserError
from sam_cli.statistics import MomentTree, Moments

CONCATENATED, ADDED, TREES = "concatenated", "added", "trees"


def concatenated():
    return field(default=None, metadata={"merge": CONCATENATED})


def added():
    return field(default=None, metadata={"merge": ADDED})


def trees():
    return field(default=None, metadata={"merge": TREES})


@dataclass
class Work:
    """Finished work over ranges of a kind's axes of units."""

    done: list  # per axis: [lo, hi) ranges done, in order

    def units(self):
        """Units done, per axis."""
        return [sum(hi - lo for lo, hi in ranges) for ranges in self.done]

    @classmethod
    def merged_fields(cls):
        """(name, how it merges) of the kind's fields."""
        return [(f.name, f.metadata["merge"]) for f in dataclasses.fields(cls) if "merge" in f.metadata]


def _concatenate(values):
    if isinstance(values[0], dict):
        return {key: np.concatenate([v[key] for v in values]) for key in values[0]}
    return np.concatenate(values)


def combine(parts):
    """Add Works of disjoint ranges, taken in the order of their first unit
    (an iterable: each part is used once, so they can be read one by one)."""
    out, pieces = None, {}
    for part in sorted(parts, key=lambda p: [r[0][0] if r else 0 for r in p.done]):
        if out is None:
            out = type(part)([[] for _ in part.done])
        elif type(part) is not type(out) or len(part.done) != len(out.done):
            raise ValueError(f"cannot add a {type(part).__name__} to a {type(out).__name__}")
        for axis, ranges in enumerate(part.done):
            for lo, hi in ranges:
                if out.done[axis] and out.done[axis][-1][1] == lo:
                    out.done[axis][-1] = (out.done[axis][-1][0], hi)
                elif hi > lo:
                    out.done[axis].append((lo, hi))
        for name, how in part.merged_fields():
            value, total = getattr(part, name), getattr(out, name)
            if value is None:
                continue
            if how == CONCATENATED:
                pieces.setdefault(name, []).append(value)
            elif how == ADDED:
                setattr(out, name, value.copy() if total is None else total + value)
            else:
                total = total if total is not None else [MomentTree() for _ in value]
                for merged, tree in zip(total, value):
                    for node in tree.nodes:
                        merged.push(*node)
                setattr(out, name, total)
    for name, values in pieces.items():
        setattr(out, name, _concatenate(values))
    return out


def to_datasets(work):
    """The Work as (path, array) pairs under /partial of a file."""
    out = {}
    for axis, ranges in enumerate(work.done):
        out[f"partial/done/{axis}"] = np.array(ranges, dtype=np.int64).reshape(-1, 2)
    for name, how in work.merged_fields():
        value = getattr(work, name)
        if value is None:
            continue
        if how == CONCATENATED:
            items = value.items() if isinstance(value, dict) else [(None, value)]
            for key, data in items:
                out[f"partial/arrays/{name}" + (f"/{key}" if key is not None else "")] = data
        elif how == ADDED:
            out[f"partial/counts/{name}"] = value
        else:
            for g, tree in enumerate(value):
                index = np.array([(s, n, m.count) for s, n, m in tree.nodes], dtype=np.int64).reshape(-1, 3)
                out[f"partial/trees/{name}_{g}/index"] = index
                out[f"partial/trees/{name}_{g}/mean"] = np.array([m.mean for _, _, m in tree.nodes])
                out[f"partial/trees/{name}_{g}/m2"] = np.array([m.m2 for _, _, m in tree.nodes])
    return out


def from_datasets(data, work_type):
    """The Work of type `work_type` stored under /partial (a dict path -> array, as read)."""
    axes = sorted(int(k.split("/")[2]) for k in data if k.startswith("partial/done/"))
    work = work_type([[tuple(int(x) for x in r) for r in data[f"partial/done/{a}"]] for a in axes])
    for name, how in work.merged_fields():
        if how == CONCATENATED:
            prefix = f"partial/arrays/{name}/"
            keyed = {k[len(prefix):]: v for k, v in data.items() if k.startswith(prefix)}
            setattr(work, name, data.get(f"partial/arrays/{name}", keyed or None))
        elif how == ADDED:
            setattr(work, name, data.get(f"partial/counts/{name}"))
        else:
            groups = sorted(int(k.split("/")[2][len(name) + 1:]) for k in data
                            if k.startswith(f"partial/trees/{name}_") and k.endswith("/index"))
            if groups:
                setattr(work, name, [_tree(data, f"partial/trees/{name}_{g}") for g in groups])
    return work


def _tree(data, prefix):
    return MomentTree([(int(s), int(n), Moments(int(c), mean, m2)) for (s, n, c), mean, m2
                       in zip(data[f"{prefix}/index"], data[f"{prefix}/mean"], data[f"{prefix}/m2"])])


def check_shards(heads, version, allow_missing):
    """The checks before a merge. `heads`: (shard index, path, root attributes)
    of the shard files, sorted by index. Refuses (UserError) shards of
    different runs or versions, a shard given twice, a version other than
    `version`, and missing shards unless `allow_missing`; returns the shard
    count and the missing shard numbers."""
    from sam_cli.shards import ranges_text

    first_path, first = heads[0][1], heads[0][2]
    for _, path, root in heads:
        for key in ("spec_id", "software_version", "shard_count"):
            if root[key] != first[key]:
                raise UserError(path, key, f"{root[key]} differs from {first[key]} of {first_path}: not shards of one run")
    for (k, path, _), (k2, path2, _) in zip(heads, heads[1:]):
        if k == k2:
            raise UserError(path2, "shard_index", f"shard {k} is given twice ({path} and {path2})")
    if first["software_version"] != version:
        raise UserError(first_path, "software_version",
                        f"written by sam {first['software_version']}; merge with that version (this is {version})")
    n = int(first["shard_count"])
    missing = sorted(set(range(1, n + 1)) - {k for k, _, _ in heads})
    if missing and not allow_missing:
        raise UserError(first_path, "shard_count", f"{len(missing)} of {n} shards are missing: {ranges_text(missing)} "
                        "(--partial merges what is there)")
    return n, missing
