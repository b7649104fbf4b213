"""Parameter campaigns: one experiment across a grid of parameters (docs/campaign.md).

A campaign spec names a base spec (a file relative to it, or a [base]
table) and a grid of overrides in the `--set` key syntax:

    kind = "campaign"
    base = "silo.toml"
    [grid]
    "arching.R_c" = [0.3, 0.5, 0.7]
    "lattice.L" = [10, 20]
    zip = false                  # true pairs the lists instead of taking their product
    [output]
    dir = "results/rc_by_L"      # default: results/<campaign file's stem>

Point K (0, 1, ...) runs over the grid in the order of the product (the
last key fastest) and writes DIR/point-KKK.h5. Every point is validated
before anything runs. A campaign needs a fixed seed in its base. With
`seeds = "common"` (the default) every point uses it: parameters are
compared on common random numbers, and the points' results are correlated.
With `seeds = "independent"` each point's seed is derived from the base's
and the point's coordinates (`point_seed`), so that the points are
independent samples.
"""

import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sam_cli import spec as specs
from sam_cli.errors import COMMAND_LINE, SpecError, UserError


@dataclass
class Point:
    index: int
    overrides: dict  # key -> value
    spec: object  # the resolved spec of the point
    path: Path

    @property
    def label(self):
        return ", ".join(f"{k}={v}" for k, v in self.overrides.items())


@dataclass
class Campaign:
    source: Path
    keys: list
    points: list
    base_kind: str
    text: str  # the campaign file as given
    seeds: str = "common"  # or "independent" (docs/campaign.md)
    seed: int = None  # the base's seed (the table's); each point's is in its spec


MAX_POINTS = 10_000  # a campaign's points; each is one results file
SEEDS = ("common", "independent")


def point_seed(seed, overrides):
    """The seed of a point of a campaign with independent seeds: the first 63
    bits of SHA-256 of the base seed and the point's coordinates (its
    overrides as JSON, keys sorted), so the same point always gets the same
    seed and distinct points distinct ones."""
    text = f"sam campaign point {seed} {json.dumps(overrides, sort_keys=True)}"
    return int.from_bytes(hashlib.sha256(text.encode()).digest()[:8], "big") >> 1


def load_campaign(path):
    """Read and validate a campaign and every one of its points."""
    path = Path(path)
    data = specs.read_toml(path)
    if data.get("kind") != "campaign":
        raise SpecError(path, "kind", f"this is a {data.get('kind')!r} spec, not a campaign (kind = \"campaign\")")
    unknown = sorted(set(data) - {"kind", "base", "grid", "output", "seeds"})
    if unknown:
        raise SpecError(path, unknown[0], "unknown key; a campaign has kind, base, grid, output and seeds")
    seeds = data.get("seeds", "common")
    if seeds not in SEEDS:
        raise SpecError(path, "seeds", f"{seeds!r}: must be \"common\" (every point the base's seed) or "
                                       "\"independent\" (a seed per point, derived from it)")
    base = data.get("base")
    if isinstance(base, str):
        base_data = specs.read_toml(path.parent / base)
    elif isinstance(base, dict):
        base_data = base
    else:
        raise SpecError(path, "base", "required: a spec file (relative to this one) or a [base] table")
    grid = data.get("grid") or {}
    if not isinstance(grid, dict):
        raise SpecError(path, "grid", "must be a table: [grid] with a list of values for each spec key")
    grid = dict(grid)
    pair = grid.pop("zip", False)
    if not isinstance(pair, bool):
        raise SpecError(path, "grid.zip", "must be true or false")
    if not grid:
        raise SpecError(path, "grid", "needs at least one key with a list of values")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise SpecError(path, f"grid.{key}", "must be a non-empty list of values")
    for key in grid:
        if key == "output" or key.startswith("output."):
            raise SpecError(path, f"grid.{key}", "the campaign names each point's file itself (DIR/point-KKK.h5, "
                                                 "DIR its output.dir): not a grid key")
    if seeds == "independent" and "seed" in grid:
        raise SpecError(path, "grid.seed", "seeds = \"independent\" derives each point's seed: no seed grid key")
    lengths = {len(v) for v in grid.values()}
    if pair and len(lengths) > 1:
        raise SpecError(path, "grid.zip", f"zip = true needs lists of one length; got {sorted(lengths)}")
    count = lengths.pop() if pair else math.prod(len(v) for v in grid.values())
    if count > MAX_POINTS:  # before validating any: that alone would take minutes
        raise SpecError(path, "grid", f"{count} points: at most {MAX_POINTS} (split the campaign)")
    output = data.get("output") or {}
    if not isinstance(output, dict) or set(output) - {"dir"}:
        raise SpecError(path, "output", "takes one key, dir")
    if not isinstance(output.get("dir", ""), str):
        raise SpecError(path, "output.dir", "must be a folder name (a string)")
    folder = Path(output.get("dir") or Path("results") / path.stem)
    keys = list(grid)
    combos = zip(*grid.values()) if pair else itertools.product(*grid.values())
    points, seen = [], {}
    for k, values in enumerate(combos):
        overrides = dict(zip(keys, values))
        label = ", ".join(f"{key}={value}" for key, value in overrides.items())
        try:
            spec = specs.load_spec(base_data, overrides)
        except UserError as error:
            raise SpecError(path, f"grid point {k} ({label}): {error.key}", error.reason) from None
        if spec.seed is None:
            raise SpecError(path, "base.seed", "a campaign needs a fixed seed (every point uses it, or derives its "
                                               "own from it), so that a rerun skips the points already done")
        seed = point_seed(spec.seed, overrides) if seeds == "independent" else None
        out = folder / f"point-{k:03d}.h5"
        resolved = specs.resolve(spec, seed=seed, out=out)
        same = specs.spec_dict(resolved)  # a repeat: the same spec, whatever its file (and its derived seed)
        same.pop("output", None)
        if seeds == "independent":
            same.pop("seed", None)
        twin = seen.setdefault(json.dumps(same, sort_keys=True), k)
        if twin != k:
            raise SpecError(path, f"grid point {k} ({label})", f"the same spec as point {twin} "
                                                               f"({points[twin].label}): each point once")
        points.append(Point(k, overrides, resolved, out))
    seed = points[0].spec.seed if seeds == "common" else specs.load_spec(base_data, points[0].overrides).seed
    return Campaign(path, keys, points, points[0].spec.kind, path.read_text(), seeds, seed)


def campaign_id(campaign):
    """SHA-256 of the points' spec ids, in order: the same id, the same table."""
    return hashlib.sha256(" ".join(specs.spec_id(p.spec) for p in campaign.points).encode()).hexdigest()


def status(point):
    """'done' when the point's results file holds this point's run, else why not."""
    from sam_cli import store

    if not point.path.exists():
        return "missing"
    try:
        root, summary, _ = store.read_info(point.path)
    except UserError as error:
        return f"invalid: {error.reason}"
    if root.get("spec_id") != specs.spec_id(point.spec):
        return "invalid: the file holds another spec (the campaign or its base changed)"
    if "missing_shards" in summary or "shard" in summary:
        return "invalid: a shard or a partial merge, not the point's complete run"
    return "done"


def task_index(text, campaign):
    """--task K, or `slurm`: K from the array task (0-based from the array's first index)."""
    n = len(campaign.points)
    if text == "slurm":
        from sam_cli.shards import slurm_array_task

        k = slurm_array_task("--task")[0]
    elif re.fullmatch(r"[0-9]+", text):  # ASCII digits only: str.isdigit accepts what int refuses
        k = int(text)
    else:
        raise UserError(COMMAND_LINE, "--task", f"{text!r}: expected a point index K or slurm")
    if not 0 <= k < n:
        raise UserError(COMMAND_LINE, "--task", f"point {k}: the campaign has points 0 to {n - 1}")
    return k


def gather(campaign):
    """The campaign's table: a Result of kind 'campaign' with one row per
    point (missing or invalid points kept, with NaN and their status)."""
    from sam_cli import store
    from sam_cli.results import Dataset, Result

    rows, stats = [], []
    for point in campaign.points:
        state = status(point)
        summary = store.read_info(point.path)[1] if state == "done" else {}
        numbers = {k: float(v) for k, v in summary.items()
                   if isinstance(v, (int, float, np.number)) and not isinstance(v, bool)}
        stats += [k for k in numbers if k not in stats]
        rows.append((point, state, numbers))
    datasets = {
        "campaign/point": Dataset(np.arange(len(rows)), "1", "point index K (file point-KKK.h5)"),
        "campaign/file": Dataset(np.array([str(p.path) for p, _, _ in rows], dtype=object), "", "results file of each point"),
        "campaign/spec_id": Dataset(np.array([specs.spec_id(p.spec) for p, _, _ in rows], dtype=object), "",
                                    "spec id of each point (its file's spec_id; its resolved spec is in that file)"),
        "campaign/status": Dataset(np.array([s for _, s, _ in rows], dtype=object), "",
                                   "done, missing, or invalid: why (then every statistic is NaN)"),
        "campaign/seed": Dataset(np.array([p.spec.seed for p, _, _ in rows], dtype=np.int64), "1",
                                 f"the seed of each point (seeds = {campaign.seeds})"),
    }
    for key in campaign.keys:
        values = [p.overrides[key] for p, _, _ in rows]
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)
        data = np.array(values, dtype=float) if numeric else np.array([str(v) for v in values], dtype=object)
        datasets[f"campaign/{key}"] = Dataset(data, "", f"grid parameter {key} of each point")
    for name in stats:
        datasets[f"campaign/{name}"] = Dataset(np.array([n.get(name, np.nan) for _, _, n in rows]), "",
                                               f"summary statistic {name} of each point")
    missing = [p.index for p, s, _ in rows if s != "done"]
    summary = dict(n_points=len(rows), n_done=len(rows) - len(missing), base_kind=campaign.base_kind,
                   grid_keys=" ".join(campaign.keys), not_done=" ".join(map(str, missing)), seeds=campaign.seeds)
    return Result("campaign", datasets, summary)
