"""Experiments: a resolved spec in, a Result (datasets and summary) out."""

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
    of the run that produced it, and `provenance`, the root attributes of its
    results file (docs/results-format.md)."""

    kind: str
    datasets: dict
    summary: dict
    spec: object = None
    provenance: dict = field(default_factory=dict)
    partial: object = field(default=None, repr=False)  # the mergeable work behind it (sam_cli.shards)

    @property
    def data(self):
        """Dataset path (e.g. "silo/W") -> numpy array."""
        return {name: ds.data for name, ds in self.datasets.items()}

    def __repr__(self):
        names = ", ".join(self.datasets)
        return f"Result(kind={self.kind!r}, seed={getattr(self.spec, 'seed', None)}, datasets=[{names}])"


def experiment_of(kind):
    """The function that runs a spec of this kind: spec, progress -> Result."""
    if kind == "silo":
        from sam_cli.experiments.silo import run_silo as run
    elif kind == "sweep-rc":
        from sam_cli.experiments.sweep_rc import run_sweep as run
    else:
        from sam_cli.experiments.stickslip import run_stickslip as run
    return run
