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


MODULES = {"silo": ("silo", "run_silo"), "sweep-rc": ("sweep_rc", "run_sweep"), "stickslip": ("stickslip", "run_stickslip")}


def module_of(kind):
    """The module of a kind: `axes`, `compute` (a Partial of some ranges),
    `finish` (the Result of a Partial) and its run function."""
    import importlib

    return importlib.import_module(f"sam_cli.experiments.{MODULES[kind][0]}")


def experiment_of(kind):
    """The function that runs a spec of this kind: spec, progress -> Result."""
    return getattr(module_of(kind), MODULES[kind][1])
