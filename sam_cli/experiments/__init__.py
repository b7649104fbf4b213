"""The experiment kinds: a resolved spec in, a Result out (docs/architecture.md).

`KINDS` maps a spec's `kind` to its object (experiments/kind.py): the
commands, memory, target runs, `sam cost`, the tables and the figures loop
over it. A new kind is a module here with a `KIND`, its import below and
its command's help in COMMANDS (known without importing any kind, so that
`sam --help` loads neither NumPy nor pydantic).
"""

COMMANDS = {
    "silo": "Run an ensemble of silos (docs/model.md section 4) and write an HDF5 results file.",
    "sweep-rc": "Sweep R_c over silos with fixed draws (docs/model.md section 5): W(R_c) and its jumps.",
    "stickslip": "The piston (docs/model.md section 6): F(t) traces, return times, and the phase scan.",
}


def __getattr__(name):
    if name == "KINDS":  # imported on first use
        from sam_cli.experiments import silo, stickslip, sweep_rc

        globals()["KINDS"] = {kind.name: kind for kind in (silo.KIND, sweep_rc.KIND, stickslip.KIND)}
        return globals()["KINDS"]
    raise AttributeError(f"module 'sam_cli.experiments' has no attribute {name!r}")
