"""Experiment specs: pydantic models of every spec kind, TOML loading, --set.

A spec is a TOML file with a `kind`. The sections (`[lattice]`, `[grains]`,
`[arching]`, `[output]`, ...) are shared between kinds. Unknown keys are
errors. `resolve` fills in every default, the seed and both of `H` and `b`,
so that the resolved spec stored in a results file reruns the same numbers.
"""

import copy
import difflib
import hashlib
import json
import re
import secrets
import tomllib
from pathlib import Path
from typing import ClassVar, List, Literal, Optional, Union, get_args, get_origin

import tomli_w
from pydantic import BaseModel, ConfigDict, PrivateAttr, Field, ValidationError, field_validator, model_validator

from sam_cli import laws
from sam_cli.kind_table import COMMANDS, KIND_TABLE, row_for
from sam_cli.errors import COMMAND_LINE, SpecError


def command_of(model):
    """The type of a model's `kind`: the command of its row in the table of kinds."""
    return Literal[next(row.command for row in KIND_TABLE if row.spec_model == model)]


class KeyedValueError(ValueError):
    """A check across sections that knows which key the user should change."""

    def __init__(self, key, message):
        super().__init__(message)
        self.key = key


def _exact_type(value, annotation):
    """`value` if its type is one `annotation` allows without conversion (see Section._no_coercion)."""
    args = [a for a in (get_args(annotation) if get_origin(annotation) is Union else (annotation,)) if a is not type(None)]
    if value is None or not args:
        return value
    kind = get_origin(args[0]) or args[0]
    if kind in (list, List) and isinstance(value, list):
        inner = get_args(args[0])
        return [_exact_type(v, inner[0]) for v in value] if inner else value
    if kind is bool and not isinstance(value, bool):
        raise ValueError(f"{value!r}: expected true or false")
    if kind in (int, float) and isinstance(value, (bool, str)):
        raise ValueError(f"{value!r}: expected a number, not {'true or false' if isinstance(value, bool) else 'a text'}")
    if kind is str and not isinstance(value, str):
        raise ValueError(f"{value!r}: expected a text (in quotes)")
    return value


class Section(BaseModel):
    """A TOML table. A sub-table given in part keeps the defaults of the keys
    it leaves out: `[histograms.W]` with only `scale`, `min` and `max` keeps
    `bins = 60`, and a stick-slip `[grains]` keeps `weight = 0`."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)
    # Whether a partial table of this section keeps its field's default
    # values (False where giving the table means something, as [arching] does).
    keeps_defaults: ClassVar[bool] = True

    @field_validator("*", mode="before")
    @classmethod
    def _no_coercion(cls, value, info):
        """A value of the wrong type is an error, not converted: true is not 1, "0.5" is not 0.5, "yes" is
        not true (pydantic's lax mode would take them); a whole-number float (4.0, 1e5) still fills an
        integer, as TOML writes big numbers that way."""
        return _exact_type(value, cls.model_fields[info.field_name].annotation)

    @model_validator(mode="before")
    @classmethod
    def _keep_defaults(cls, data):
        if not isinstance(data, dict):
            return data
        data = dict(data)
        for name, info in cls.model_fields.items():
            default, given = info.default, data.get(name)
            if isinstance(default, Section) and isinstance(given, dict) and default.keeps_defaults:
                data[name] = {**default.model_dump(exclude_none=True), **given}
        return data


class Lattice(Section):
    L: int = Field(description="Half-width: columns -L <= i <= L (docs/model.md section 1).", ge=1, le=100_000)
    H: Optional[int] = Field(None, description="Depth: rows 0 <= n <= H.", ge=1, le=10_000_000)
    b: Optional[float] = Field(
        None, description="Aspect ratio H / (2L); gives H = round(b 2L) when H is absent.", gt=0
    )
    boundary: Literal["absorbing", "periodic"] = Field(
        "absorbing",
        description="absorbing walls (the silo) or periodic (the pure q-model, 2L+2 columns).",
    )
    dimension: Literal[2, 3] = Field(
        2,
        description="2: the plane lattice; 3: a silo of square cross-section -L <= i, j <= L on the "
        "body-centred lattice, four contacts a grain (docs/model.md section 9).",
    )

    @model_validator(mode="after")
    def _height(self):
        if self.H is None and self.b is None:
            raise ValueError("give H or b")
        if self.b is not None:
            from_b = round(self.b * 2 * self.L)
            if self.H is not None and self.H != from_b:
                raise ValueError(f"H = {self.H} and b = {self.b} disagree (b gives H = {from_b})")
            if from_b < 1:
                raise ValueError(f"b = {self.b} gives H = {from_b} < 1")
        return self

    @property
    def depth(self):
        """The resolved H."""
        return self.H if self.H is not None else round(self.b * 2 * self.L)


class Grains(Section):
    weight: float = Field(1.0, description="Weight w_g of one grain (units of w_g).", ge=0)
    q_law: Literal[tuple(laws.IDS)] = Field(
        "uniform",
        description="Law of q+: uniform on [0,1], band = uniform on [1/2-delta, 1/2+delta], "
        "beta(a, a), or fixed = 1/2 (in three dimensions drawn for each axis); simplex: "
        "three dimensions only, the four fractions uniform on the simplex.",
    )
    q_delta: float = Field(0.25, description="Half-width delta of the band law.", gt=0, le=0.5)
    q_beta_a: float = Field(2.0, description="Parameter a of the beta(a, a) law.", gt=0, le=1e6)


class Arching(Section):
    # An [arching] table switches the slip rule on: it does not inherit the
    # default (which is off).
    keeps_defaults: ClassVar[bool] = False

    enabled: bool = Field(True, description="Apply the local slip rule (docs/model.md section 3).")
    R_c: Optional[float] = Field(None, description="Slip threshold R_c >= 0.", ge=0)

    @model_validator(mode="after")
    def _threshold(self):
        if self.enabled and self.R_c is None:
            raise ValueError("R_c is required when arching is enabled")
        return self


class Ensemble(Section):
    n_silos: int = Field(
        1000, description="Number of independent silos (with target_error: the first batch).", ge=1, le=10**10
    )
    target_error: Optional[float] = Field(
        None, description="Run batches until the standard error of target_statistic is below this.", gt=0
    )
    target_statistic: Optional[str] = Field(
        None, description="Summary statistic of target_error (default: W_relstd, or delta_exponent for sweep-rc)."
    )
    time_budget: float = Field(600.0, description="Seconds a target run may take.", gt=0)


class Observables(Section):
    per_silo: bool = Field(True, description="Store W and the wall load of every silo.")
    profile: bool = Field(True, description="Mean profile W(n) and its Janssen fit.")
    hist_W: bool = Field(True, description="Histogram of W / <W>.")
    hist_w_bottom: bool = Field(
        True, description="Histogram of w(i, H) / <w> (<w>: that silo's bottom-row mean)."
    )
    fields: int = Field(
        0, description="Store the fields w(i, n) and q+(i, n) of the first k silos.", ge=0, le=1000
    )


class Histogram(Section):
    bins: int = Field(description="Number of bins.", ge=1, le=100_000)
    scale: Literal["linear", "log"] = Field(description="Linear or logarithmic bins.")
    min: float = Field(description="Lower edge, in units of the mean.", ge=0)
    max: float = Field(description="Upper edge, in units of the mean.", gt=0)

    @model_validator(mode="after")
    def _range(self):
        if self.max <= self.min:
            raise ValueError("max must be larger than min")
        if self.scale == "log" and self.min <= 0:
            raise ValueError("log bins need min > 0")
        return self


class Histograms(Section):
    W: Histogram = Field(
        Histogram(bins=60, scale="linear", min=0.0, max=3.0),
        description="Bins of W / <W>; values outside go to underflow/overflow.",
    )
    w_bottom: Histogram = Field(
        Histogram(bins=60, scale="log", min=1e-3, max=1e3),
        description="Bins of w(i, H) / <w>; values outside go to underflow/overflow.",
    )
    tail_min: float = Field(
        2.0, description="Fit the power-law tail of w(i,H)/<w> from here to the last bin.", gt=0
    )


class Output(Section):
    path: str = Field(description="Results file (HDF5).")
    precision: Literal["float64"] = Field(
        "float64", description="Floating-point precision of the computation and stored arrays."
    )


SILO_TARGETS = ("W_relstd", "W_mean", "W_std", "W_sat", "lambda", "w_bottom_tail_exponent")
SWEEP_TARGETS = ("delta_exponent", "rearrangements_per_unit_Rc")


def _check_statistic(ensemble, allowed):
    if ensemble.target_statistic is not None and ensemble.target_statistic not in allowed:
        raise ValueError(f"target_statistic {ensemble.target_statistic!r} is not one of {', '.join(allowed)}")
    return ensemble


# The error bars use fourth moments of the loads, so every load and its
# fourth power must stay inside float64: w_g and the total mass
# w_g x grains lie in [LOAD_MIN, LOAD_MAX]. The silo is linear in w_g,
# so any unit of weight fits (docs/model.md section 2).
LOAD_MIN, LOAD_MAX = 1e-75, 1e75


def _positive_weight(grains):
    if grains.weight == 0:
        raise KeyedValueError("weight", "must be > 0 in a silo (w_g = 0 is the piston)")
    if grains.weight < LOAD_MIN:
        raise KeyedValueError("weight", f"{grains.weight:g} is below {LOAD_MIN:g}: the loads' powers in the error bars would underflow")
    return grains


def _finite_loads(spec):
    """The whole mass w_g x grains must stay below LOAD_MAX (no overflow)."""
    from sam_cli.lattice import total_grains

    lattice = spec.lattice
    mass = spec.grains.weight * total_grains(lattice.L, lattice.depth, lattice.boundary == "periodic", lattice.dimension)
    if mass > LOAD_MAX:
        raise KeyedValueError(
            "grains.weight",
            f"w_g x grains = {mass:.3g} exceeds {LOAD_MAX:g}: the loads' fourth moments would overflow "
            "float64; use a smaller unit of weight (the silo is linear in w_g)",
        )
    return spec


def _laws_of_the_dimension(spec):
    """The simplex law exists in three dimensions only, and has no axes for the slip rule."""
    simplex = spec.grains.q_law == "simplex"
    if simplex and spec.lattice.dimension != 3:
        raise KeyedValueError("grains.q_law", "the simplex law splits a load four ways: it needs lattice.dimension = 3")
    arching = getattr(spec, "arching", None)
    if simplex and (arching is None or arching.enabled):
        raise KeyedValueError(
            "arching" if arching is not None else "grains.q_law",
            "the slip rule compares the loads along each axis of a separable law (docs/model.md section 9); "
            "the simplex law has no such axes: use a separable law or switch arching off",
        )
    return spec


def _plane_only(what):
    """A model validator refusing lattice.dimension = 3 for a kind that is two-dimensional."""

    def check(spec):
        if spec.lattice.dimension != 2:
            raise KeyedValueError("lattice.dimension", f"{what} (docs/model.md section 9)")
        return spec

    return model_validator(mode="after")(check)


class Experiment(Section):
    """What every spec kind shares: the seed."""

    seed: Optional[int] = Field(
        None, description="Seed; drawn at random and recorded when absent.", ge=0, lt=2**63
    )
    _source: str = PrivateAttr("(spec)")

    @property
    def source(self):
        """The file (or dict) the spec was read from, for error lines."""
        return self._source


class SiloSpec(Experiment):
    kind: command_of("SiloSpec") = Field(description="Experiment kind.")
    lattice: Lattice = Field(description="The lattice (docs/model.md section 1).")
    grains: Grains = Field(Grains(), description="Grains and the q law (docs/model.md section 2).")
    arching: Arching = Field(
        Arching(enabled=False), description="The slip rule (docs/model.md section 3); absent means pure q-model."
    )
    ensemble: Ensemble = Field(Ensemble(), description="The ensemble of silos.")
    observables: Observables = Field(Observables(), description="What to measure and keep.")
    histograms: Histograms = Field(Histograms(), description="Histogram settings.")
    output: Output = Field(Output(path="results/silo.h5"), description="Where to write.")

    _weighted = field_validator("grains")(_positive_weight)
    _finite = model_validator(mode="after")(_finite_loads)
    _laws = model_validator(mode="after")(_laws_of_the_dimension)

    @field_validator("observables")
    @classmethod
    def _fields(cls, observables, info):
        ensemble = info.data.get("ensemble")
        if ensemble is not None and observables.fields > ensemble.n_silos:
            raise ValueError("fields exceeds ensemble.n_silos")
        if ensemble is not None and ensemble.target_error is not None:
            statistic = ensemble.target_statistic or "W_relstd"
            needs = {"W_sat": "profile", "lambda": "profile", "w_bottom_tail_exponent": "hist_w_bottom"}
            if statistic in needs and not getattr(observables, needs[statistic]):
                raise ValueError(f"ensemble.target_statistic = {statistic} needs observables.{needs[statistic]}")
        return observables

    _target = field_validator("ensemble")(lambda ensemble: _check_statistic(ensemble, SILO_TARGETS))


class Sweep(Section):
    R_c_min: float = Field(description="Start of the R_c range (inclusive).", ge=0)
    R_c_max: float = Field(description="End of the R_c range (inclusive).", ge=0)
    mode: Literal["grid", "exact"] = Field(
        "exact", description="grid: direct runs every dR; exact: every breakpoint of W(R_c)."
    )
    dR: Optional[float] = Field(None, description="Grid step (grid mode).", gt=0)
    delta_fit_min: float = Field(1e-6, description="Lower end of the fit of P(Delta) ~ Delta^-x.", gt=0)
    delta_fit_max: float = Field(1e-1, description="Upper end of the fit of P(Delta).", gt=0)
    perturbations: int = Field(0, description="Perturbations R_c -> R_c + dR_c per silo (exact mode; 0: none).",
                               ge=0, le=1_000_000)
    perturb_min: float = Field(1e-8, description="Smallest dR_c of the perturbations (log-uniform).", gt=0)
    perturb_max: float = Field(1e-2, description="Largest dR_c of the perturbations.", gt=0)

    @model_validator(mode="after")
    def _range(self):
        if self.R_c_min > self.R_c_max:
            raise ValueError(f"R_c_min = {self.R_c_min} > R_c_max = {self.R_c_max}")
        if self.mode == "grid":
            if self.dR is None:
                raise ValueError("grid mode needs dR")
            if (self.R_c_max - self.R_c_min) / self.dR > 10_000_000:
                raise ValueError("more than 1e7 grid points: use a larger dR or the exact mode")
        if self.delta_fit_min >= self.delta_fit_max:
            raise ValueError("delta_fit_min must be below delta_fit_max")
        if self.perturbations:
            if self.mode != "exact":
                raise KeyedValueError("perturbations", "perturbations need the exact mode (W between grid points is unknown)")
            if self.perturb_min >= self.perturb_max:
                raise KeyedValueError("perturb_min", "perturb_min must be below perturb_max")
            if self.perturb_max >= self.R_c_max - self.R_c_min:
                raise KeyedValueError("perturb_max", f"perturb_max must be below R_c_max - R_c_min = {self.R_c_max - self.R_c_min:g}")
        return self

    def grid(self):
        """The grid R_c_min + k dR, k = 0, 1, ... up to R_c_max (inclusive)."""
        import numpy as np

        count = int(np.floor((self.R_c_max - self.R_c_min) / self.dR * (1 + 1e-12))) + 1
        return self.R_c_min + self.dR * np.arange(count)


class DeltaHistograms(Section):
    delta: Histogram = Field(
        Histogram(bins=68, scale="log", min=1e-16, max=10.0),
        description="Bins of the relative jumps Delta = |dW| / W.",
    )


class SweepRcSpec(Experiment):
    kind: command_of("SweepRcSpec") = Field(description="Experiment kind.")
    lattice: Lattice = Field(description="The lattice (docs/model.md section 1).")
    grains: Grains = Field(Grains(), description="Grains and the q law (docs/model.md section 2).")
    ensemble: Ensemble = Field(Ensemble(n_silos=10), description="The silos to sweep (0 .. n_silos-1).")
    sweep: Sweep = Field(description="The R_c range and the mode (docs/model.md section 5).")
    _target = field_validator("ensemble")(lambda ensemble: _check_statistic(ensemble, SWEEP_TARGETS))
    histograms: DeltaHistograms = Field(DeltaHistograms(), description="Histogram settings.")
    output: Output = Field(Output(path="results/sweep_rc.h5"), description="Where to write.")

    _weighted = field_validator("grains")(_positive_weight)
    _finite = model_validator(mode="after")(_finite_loads)
    _laws = model_validator(mode="after")(_laws_of_the_dimension)


STEP_MIN, STEP_MAX = 1e-60, 1e60


class Piston(Section):
    alpha: float = Field(0.5, description="Jamming ability of the walls (docs/model.md section 6).", ge=0, le=1)
    p: float = Field(0.1, description="Probability to redraw the configuration on a stick.", ge=0, le=1)
    dF: float = Field(1.0, description="Force step of a stick or a slip (1e-60 .. 1e60).", gt=0)
    dt: float = Field(1.0, description="Time step of a stick (1e-60 .. 1e60).", gt=0)
    steps: int = Field(100_000, description="Steps per run (sticks and slips).", ge=1, le=10**9)
    n_runs: int = Field(4, description="Independent runs, each from F = 0.", ge=1, le=100_000)
    n_fresh: int = Field(4000, description="Fresh configurations for the jam probability pi.", ge=1, le=10**8)
    dynamics: Literal["direct", "two-state"] = Field(
        "direct",
        description="direct: propagate every redrawn configuration; two-state: a redrawn "
        "configuration is jammed with the measured probability pi (docs/model.md section 7).",
    )
    trace_every: int = Field(1, description="Keep every k-th step of F(t); 0 keeps no trace.", ge=0)
    tau_fit_min: float = Field(10.0, description="Fit P(tau) ~ tau^-x from here (units of dt).", gt=0)

    @field_validator("dF", "dt")
    @classmethod
    def _step_scale(cls, value):
        # F, t, F/t and their squares (error bars) must stay inside float64.
        if not STEP_MIN <= value <= STEP_MAX:
            raise ValueError(f"{value:g} is outside [{STEP_MIN:g}, {STEP_MAX:g}]: F, t and the squares in their error bars must stay inside float64")
        return value

    @model_validator(mode="after")
    def _size(self):
        if self.n_runs * self.steps > 2 * 10**8:
            raise ValueError("n_runs x steps exceeds 2e8 (return times are kept in memory)")
        return self


class Scan(Section):
    p: Optional[List[float]] = Field(None, description="Values of p: maps alpha_c(p) at the spec's R_c.")
    R_c: Optional[List[float]] = Field(None, description="Values of R_c: maps alpha_c(R_c) at the spec's p.")
    alpha_min: float = Field(0.0, description="Lower end of the alpha search.", ge=0, le=1)
    alpha_max: float = Field(1.0, description="Upper end of the alpha search.", ge=0, le=1)
    n_alpha: int = Field(11, description="Points of the alpha grid.", ge=3, le=1001)
    refine: bool = Field(False, description="After the grid, add points within refine_width of each alpha_c estimate.")
    refine_width: float = Field(0.03, description="Half-width of the refined window around alpha_c.", gt=0, le=1)
    refine_points: int = Field(16, description="Points added per scan value (shared by the estimates of alpha_c).",
                               ge=2, le=1000)
    target_error: Optional[float] = Field(
        None, description="Grow n_fresh and n_runs until every alpha_c error is below this.", gt=0
    )
    time_budget: float = Field(600.0, description="Seconds a target run may take.", gt=0)

    @model_validator(mode="after")
    def _values(self):
        if (self.p is None) == (self.R_c is None):
            raise ValueError("give exactly one of p = [...] or R_c = [...]")
        values = self.p if self.p is not None else self.R_c
        if not values:
            raise ValueError("the list of scan values is empty")
        if self.p is not None and not all(0 <= v <= 1 for v in values):
            raise ValueError("every p must lie in [0, 1]")
        if self.R_c is not None and not all(v >= 0 for v in values):
            raise ValueError("every R_c must be >= 0")
        if self.alpha_min >= self.alpha_max:
            raise ValueError("alpha_min must be below alpha_max")
        if self.refine and 2 * self.refine_width >= self.alpha_max - self.alpha_min:
            raise KeyedValueError("refine_width", f"{self.refine_width:g}: the refined window (twice it) must be "
                                  f"narrower than the alpha range [{self.alpha_min:g}, {self.alpha_max:g}]")
        return self


class TauHistograms(Section):
    tau: Histogram = Field(
        Histogram(bins=48, scale="log", min=1.0, max=1e8),
        description="Bins of the return times tau (units of dt).",
    )


class PistonSpec(Experiment):
    kind: command_of("PistonSpec") = Field(description="Experiment kind.")
    lattice: Lattice = Field(description="The cell (docs/model.md section 1); absorbing walls.")
    grains: Grains = Field(Grains(weight=0.0), description="The q law; the grain weight is 0 (docs/model.md section 6).")
    arching: Arching = Field(Arching(enabled=False), description="The slip rule (docs/model.md section 3).")
    piston: Piston = Field(Piston(), description="The piston dynamics (docs/model.md section 6).")
    histograms: TauHistograms = Field(TauHistograms(), description="Histogram settings.")
    output: Output = Field(Output(path="results/stickslip.h5"), description="Where to write.")

    @field_validator("grains")
    @classmethod
    def _weightless(cls, grains):
        if grains.weight != 0:
            raise KeyedValueError("weight", "must be 0: the piston neglects the grains' weight (docs/model.md section 6)")
        return grains

    @field_validator("lattice")
    @classmethod
    def _walls(cls, lattice):
        if lattice.boundary != "absorbing":
            raise ValueError("the piston needs walls: boundary must be absorbing")
        return lattice

    _plane = _plane_only(
        "the piston is two-dimensional: a 2D wall grain has one wall contact that jams with probability "
        "alpha, a 3D corner grain has two, and the model does not say which of the two carry-overs holds"
    )
    _laws = model_validator(mode="after")(_laws_of_the_dimension)


class ScanSpec(PistonSpec):
    """A stick-slip spec with a [scan] table: the phase scan (its own kind, kind_table.py)."""

    scan: Scan = Field(description="A phase scan: alpha_c(p) or alpha_c(R_c).")


# kind name -> its model, and each command's kinds, from the table of kinds
SPEC_MODELS = {row.name: globals()[row.spec_model] for row in KIND_TABLE}
SPEC_COMMANDS = tuple(COMMANDS)


def _error_key(error):
    parts = [str(part) for part in error["loc"]]
    cause = error.get("ctx", {}).get("error")
    if isinstance(cause, KeyedValueError):
        parts.append(cause.key)
    return ".".join(parts) or "(top level)"


def parse_override(text):
    """Parse one --set `key.path=value`; the value is TOML, else a bare string."""
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise SpecError(COMMAND_LINE, f"--set {text}", "expected key.path=value")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    except RecursionError:
        raise SpecError(COMMAND_LINE, f"--set {key}", "value nested too deeply") from None
    return key, value


def apply_overrides(data, overrides):
    """Set each override in the raw spec dict: `overrides` is a dict
    {"key.path": value} (values as Python data) or an iterable of
    `key.path=value` texts (values read as TOML, as `--set` does)."""
    items = overrides.items() if isinstance(overrides, dict) else map(parse_override, overrides)
    for key, value in items:
        path = key.split(".")
        node = data
        for part in path[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise SpecError(COMMAND_LINE, f"--set {key}", f"{part} is not a section")
            node = child
        node[path[-1]] = value
    return data


def validate(data, source, kind=None):
    """Validate a raw spec dict; errors name `source` and the key. With
    `kind`, a spec of another kind is refused as that (naming its command)."""
    given = data.get("kind")
    if given == "campaign":
        raise SpecError(source, "kind", "this is a campaign: run it with `sam campaign run -c FILE` (list it with `sam campaign show`)")
    if not isinstance(given, str) or given not in SPEC_COMMANDS:
        raise SpecError(source, "kind", f"unknown kind {given!r}; expected one of {', '.join(SPEC_COMMANDS)}")
    if kind is not None and given != kind:
        raise SpecError(source, "kind", f"this is a {given!r} spec: run it with `sam {given}`, not `sam {kind}`")
    model = SPEC_MODELS[row_for(given, data).name]
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")  # a typo explains a missing key
        first = errors[0]
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        message = first["msg"].removeprefix("Value error, ")
        if first["type"] == "extra_forbidden":
            message = _unknown_key(model, [str(part) for part in first["loc"]])
        raise SpecError(source, _error_key(first), message + more) from None


def _unknown_key(model, path):
    """'unknown key' with the nearest key of its section (`did you mean ...?`), or the section's keys."""
    for part in path[:-1]:
        field = model.model_fields.get(part)
        inner = getattr(field, "annotation", None) if field is not None else None
        inner = next((a for a in getattr(inner, "__args__", ()) if isinstance(a, type) and issubclass(a, BaseModel)), inner)
        if not (isinstance(inner, type) and issubclass(inner, BaseModel)):
            return "unknown key"
        model = inner
    known = sorted(model.model_fields)
    near = difflib.get_close_matches(path[-1], known, n=1, cutoff=0.6)
    where = ".".join(path[:-1] + near) if near else ""
    return (f"unknown key; did you mean {where}?" if near else
            f"unknown key; {'[' + '.'.join(path[:-1]) + ']' if path[:-1] else 'a spec'} has {', '.join(known)}")


def read_toml(path):
    """Read a TOML file; a missing file or bad syntax is a SpecError
    (the key of a syntax error is its line)."""
    path = Path(path)
    try:
        with path.open("rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise SpecError(path, "", "file not found") from None
    except IsADirectoryError:
        raise SpecError(path, "", "is a directory, not a spec file") from None
    except PermissionError:
        raise SpecError(path, "", "not readable (permission denied)") from None
    except OSError as exc:  # a FIFO's end gone, a device, an I/O error
        raise SpecError(path, "", f"cannot be read: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise SpecError(path, "", "not a text (UTF-8) file") from None
    except tomllib.TOMLDecodeError as exc:
        at = re.search(r"\(at line (\d+), column \d+\)", str(exc))
        where = f"line {at.group(1)}" if at else ""
        raise SpecError(path, where, f"malformed TOML: {exc}") from None
    except RecursionError:
        raise SpecError(path, "", "malformed TOML: arrays or tables nested too deeply") from None


DICT_SOURCE = "(spec dict)"


def load_spec(source, overrides=(), kind=None):
    """Read (a TOML path, or a dict of its content), override and validate a spec."""
    if isinstance(source, dict):
        data, name = copy.deepcopy(source), DICT_SOURCE
    else:
        data, name = read_toml(source), source
    spec = validate(apply_overrides(data, overrides or ()), name, kind)
    spec._source = str(name)
    return spec


def resolve(spec, seed=None, out=None, draw_seed=True):
    """The resolved spec: seed fixed (drawn at random if absent, unless not
    `draw_seed`), H and b both set, output path set."""
    spec = spec.model_copy(deep=True)
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
            raise SpecError(COMMAND_LINE, "--seed", f"{seed!r}: must be an integer from 0 to 2^63 - 1")
        spec.seed = seed
    if spec.seed is None and draw_seed:
        spec.seed = secrets.randbelow(2**63)
    lattice = spec.lattice
    H = lattice.depth
    spec.lattice = Lattice(L=lattice.L, H=H, b=lattice.b if lattice.b is not None else H / (2 * lattice.L),
                           boundary=lattice.boundary, dimension=lattice.dimension)
    if out is not None:
        spec.output.path = str(out)
    return spec


def spec_dict(spec):
    """The spec as plain data (no None values), ready for TOML. A plane lattice leaves
    `dimension` out (its default), so that a 2D spec reads, and hashes, as it always did."""
    data = spec.model_dump(mode="json", exclude_none=True)
    if data.get("lattice", {}).get("dimension") == 2:
        del data["lattice"]["dimension"]
    return data


def spec_toml(spec):
    """The spec as TOML text."""
    return tomli_w.dumps(spec_dict(spec))


def spec_id(spec):
    """SHA-256 of the canonical resolved spec, without the output path:
    two runs with the same id compute the same numbers."""
    data = spec_dict(spec)
    data["output"].pop("path", None)
    canonical = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(canonical.encode()).hexdigest()
