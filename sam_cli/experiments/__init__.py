"""The experiment kinds: a resolved spec in, a Result out (docs/architecture.md).

KINDS maps a spec's `kind` to its object (experiments/kind.py): the
commands, memory, target runs, `sam cost`, the tables and the figures loop
over it. A new kind is a module here with a `KIND` and a line below.
"""

from sam_cli.experiments import silo, stickslip, sweep_rc

KINDS = {kind.name: kind for kind in (silo.KIND, sweep_rc.KIND, stickslip.KIND)}
