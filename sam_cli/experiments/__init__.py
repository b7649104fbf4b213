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
    """What an experiment produced: HDF5 path -> Dataset, and /summary attributes."""

    kind: str
    datasets: dict
    summary: dict
