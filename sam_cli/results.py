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
