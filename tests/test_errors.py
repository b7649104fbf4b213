"""Every bad input: one line `error: SOURCE: KEY: reason` on stderr, exit
code 2, no traceback, nothing written. The Python API raises the same line."""

import re

import h5py
import pytest
from typer.testing import CliRunner

import sam_cli as sam
from sam_cli.cli import app

runner = CliRunner()

SILO = """kind = "silo"
seed = 3
[lattice]
L = 4
H = 20
[ensemble]
n_silos = 10
[output]
path = "{out}"
"""


def write(tmp_path, text, name="spec.toml"):
    """A file in tmp_path; a spec's output goes to tmp_path/out.h5."""
    path = tmp_path / name
    path.write_text(text.replace("{out}", str(tmp_path / "out.h5")))
    return path


def spec_case(text, key, *extra):
    """A run of `sam silo` on a spec file written from `text`."""
    return lambda tmp: (["silo", "-c", write(tmp, text), *extra], tmp / "spec.toml", key)


def option_case(args, source, key):
    return lambda tmp: (args(tmp), source(tmp), key)


def _existing_output(tmp):
    (tmp / "out.h5").write_text("")
    return ["silo", "-c", write(tmp, SILO)], tmp / "out.h5", "output.path"


CASES = {
    "malformed TOML": spec_case('kind = "silo"\n[lattice\nL = 3\n', "line 2"),
    "unknown key": spec_case(SILO.replace("L = 4", "L = 4\nwidth = 3"), "lattice.width"),
    "wrong type": spec_case(SILO.replace("L = 4", 'L = "four"'), "lattice.L"),
    "out of range": spec_case(SILO.replace("[output]", "[arching]\nR_c = -1.0\n[output]"), "arching.R_c"),
    "zero silos": spec_case(SILO.replace("n_silos = 10", "n_silos = 0"), "ensemble.n_silos"),
    "unknown kind": spec_case(SILO.replace('"silo"', '"teapot"'), "kind"),
    "another kind's spec": spec_case(SILO.replace('"silo"', '"stickslip"'), "kind"),
    "partial section, bad value": spec_case(SILO.replace("[output]", '[histograms.W]\nscale = "log"\n[output]'), "histograms.W"),
    "weight overflows float64": spec_case(SILO.replace("[output]", "[grains]\nweight = 1e308\n[output]"), "grains.weight"),
    "weight underflows": spec_case(SILO.replace("[output]", "[grains]\nweight = 1e-300\n[output]"), "grains.weight"),
    "more memory than the machine has": spec_case(
        SILO.replace("L = 4", "L = 1000").replace("H = 20", "H = 100000").replace("n_silos = 10", "n_silos = 1000")
        .replace("[output]", "[observables]\nfields = 1000\n[output]"), "observables.fields"),
    "missing file": option_case(lambda tmp: ["silo", "-c", tmp / "nope.toml"], lambda tmp: tmp / "nope.toml", "(file)"),
    "spec is a folder": option_case(lambda tmp: ["silo", "-c", tmp], lambda tmp: tmp, "(file)"),
    "existing output": _existing_output,
    "unwritable folder": option_case(
        lambda tmp: ["silo", "-c", write(tmp, SILO), "-o", write(tmp, "", "blocker") / "sub" / "x.h5"],
        lambda tmp: tmp / "blocker" / "sub" / "x.h5", "output.path"),
    "bad --set": option_case(lambda tmp: ["silo", "-c", write(tmp, SILO), "--set", "lattice.L"],
                             lambda tmp: "command line", "--set lattice.L"),
    "bad --threads": option_case(lambda tmp: ["silo", "-c", write(tmp, SILO), "--threads", "999"],
                                 lambda tmp: "command line", "--threads"),
    "piston step overflows": option_case(
        lambda tmp: ["stickslip", "-c", "configs/stickslip.toml", "--set", "piston.dF=1e300"],
        lambda tmp: "configs/stickslip.toml", "piston.dF"),
    "scan larger than memory": option_case(
        lambda tmp: ["stickslip", "-c", "configs/stickslip_scan.toml", "--set", "scan.n_alpha=1001",
                     "--set", "piston.n_fresh=100000000"],
        lambda tmp: "configs/stickslip_scan.toml", "piston.n_fresh"),
    "sweep lattice larger than memory": option_case(
        lambda tmp: ["sweep-rc", "-c", "configs/sweep_rc.toml", "--set", "lattice.L=100000", "--set", "lattice.H=1000000"],
        lambda tmp: "configs/sweep_rc.toml", "lattice.H"),
    "validate, unknown key": option_case(
        lambda tmp: ["validate", write(tmp, SILO + "[ensemble2]\nx = 1\n")], lambda tmp: tmp / "spec.toml", "ensemble2"),
    "cost, out of range": option_case(
        lambda tmp: ["cost", write(tmp, SILO), "--set", "ensemble.target_error=-1"],
        lambda tmp: tmp / "spec.toml", "ensemble.target_error"),
    "info, not a sam file": option_case(lambda tmp: ["info", write(tmp, "hello", "x.h5")], lambda tmp: tmp / "x.h5", "(file)"),
    "info, missing file": option_case(lambda tmp: ["info", tmp / "no.h5"], lambda tmp: tmp / "no.h5", "(file)"),
    "plot, bad format": option_case(lambda tmp: ["plot", tmp / "x.h5", "--format", "gif"],
                                    lambda tmp: "command line", "--format"),
}


@pytest.mark.parametrize("case", CASES)
def test_bad_input_gets_one_error_line_and_exit_code_2(tmp_path, case):
    args, source, key = CASES[case](tmp_path)
    before = {p.name for p in tmp_path.rglob("*")}
    result = runner.invoke(app, [str(a) for a in args])
    assert result.exit_code == 2, result.output
    assert result.stdout == "" and "Traceback" not in result.output
    lines = result.stderr.splitlines()
    assert len(lines) == 1, lines
    assert re.fullmatch(rf"error: {re.escape(str(source))}: {re.escape(key)}: \S.*", lines[0]), lines[0]
    assert {p.name for p in tmp_path.rglob("*")} == before  # nothing written, not even a temporary file


def test_another_kinds_spec_names_the_command_to_use(tmp_path):
    result = runner.invoke(app, ["silo", "-c", "configs/stickslip.toml"])
    assert result.exit_code == 2
    assert result.stderr.strip() == ("error: configs/stickslip.toml: kind: this is a 'stickslip' spec: "
                                     "run it with `sam stickslip`, not `sam silo`")


def test_the_api_raises_the_command_lines_error_line(tmp_path):
    path = write(tmp_path, SILO.replace("L = 4", 'L = "four"'))
    line = runner.invoke(app, ["silo", "-c", str(path)]).stderr.strip()
    with pytest.raises(sam.UserError) as info:
        sam.load_spec(path)
    assert str(info.value) == line
    with pytest.raises(sam.UserError, match=r"^error: \(spec dict\): lattice.L: "):
        sam.load_spec({"kind": "silo", "lattice": {"L": 0, "H": 3}})
    with pytest.raises(sam.UserError, match=r"^error: command line: --threads: "):
        sam.run(sam.load_spec(write(tmp_path, SILO, "ok.toml")), threads=999)


def test_info_refuses_an_hdf5_file_that_is_not_sam_results(tmp_path):
    plain = tmp_path / "plain.h5"
    with h5py.File(plain, "w") as f:
        f["x"] = 1
    result = runner.invoke(app, ["info", str(plain)])
    assert result.exit_code == 2
    assert result.stderr.strip() == f"error: {plain}: (file): not a sam results file (no sam_format_version attribute)"
