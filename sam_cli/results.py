"""What a run produces: datasets with their units, and a summary."""

from dataclasses import dataclass, field


@dataclass
class Dataset:
    """One array of a results file with its unit and description."""

    data: object
    unit: str
    description: str
    attrs: dict = field(default_factory=dict)
    resizable: bool = False  # a time series that can grow (chunked, maxshape None)


@dataclass
class Result:
    """What an experiment produced: HDF5 path -> Dataset, and /summary attributes.

    A run through the API (sam_cli.run) also fills `spec`, the resolved spec
    of the run that produced it, `provenance`, the root attributes of its
    results file (docs/results-format.md), and `work`, the finished work
    behind it in mergeable form (sam_cli.work)."""

    kind: str
    datasets: dict
    summary: dict
    spec: object = None
    provenance: dict = field(default_factory=dict)
    work: object = field(default=None, repr=False)

    @property
    def data(self):
        """Dataset path (e.g. "silo/W") -> numpy array."""
        return {name: ds.data for name, ds in self.datasets.items()}

    def __repr__(self):
        names = ", ".join(self.datasets)
        return f"Result(kind={self.kind!r}, seed={getattr(self.spec, 'seed', None)}, datasets=[{names}])"


def table_csv(result, prefix):
    """A table Result (one row per point or group) as CSV text: a column per
    dataset under `prefix`, named without it; a 2-D dataset gives columns NAME_K.
    Datasets of another length than the first (one per form, say) or of
    more dimensions stay in the HDF5 file only."""
    import csv
    import io

    import numpy as np

    columns, rows = [], None
    for name, ds in result.datasets.items():
        data, short = np.asarray(ds.data), name.removeprefix(prefix)
        rows = data.shape[0] if rows is None else rows
        if data.ndim > 2 or data.shape[0] != rows:
            continue
        columns += [(f"{short}_{k}", data[:, k]) for k in range(data.shape[1])] if data.ndim == 2 else [(short, data)]
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([name for name, _ in columns])
    for i in range(columns[0][1].size):
        writer.writerow([repr(float(c[i])) if c.dtype.kind == "f" else str(c[i]) for _, c in columns])
    return out.getvalue()
