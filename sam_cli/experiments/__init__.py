"""The experiment kinds: a resolved spec in, a Result out (docs/architecture.md).

`KINDS` maps a spec's `kind` to its object (experiments/kind.py): the
commands, memory, target runs, `sam cost`, the tables and the figures loop
over it. A new kind is a module here with a `KIND`, its name in
`_Registry.modules` and its command's help in COMMANDS (known without
importing any kind, so that `sam --help` loads neither NumPy nor pydantic).
"""

import importlib
from collections.abc import Mapping

COMMANDS = {
    "silo": "Run an ensemble of silos (docs/model.md section 4) and write an HDF5 results file.",
    "sweep-rc": "Sweep R_c over silos with fixed draws (docs/model.md section 5): W(R_c) and its jumps.",
    "stickslip": "The piston (docs/model.md section 6): F(t) traces, return times, and the phase scan.",
}


class _Registry(Mapping):
    """kind name -> its KIND, each kind's module imported when it is first
    asked for (a silo run does not load the piston's 30 ms of module)."""

    modules = {"silo": "silo", "sweep-rc": "sweep_rc", "stickslip": "stickslip"}

    def __getitem__(self, name):
        return importlib.import_module(f"sam_cli.experiments.{self.modules[name]}").KIND

    def __iter__(self):
        return iter(self.modules)

    def __len__(self):
        return len(self.modules)


KINDS = _Registry()
