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


def _unfinished_checkpoint(tmp):
    (tmp / "out.h5.partial").write_text("the work of an interrupted run")
    return ["silo", "-c", write(tmp, SILO)], tmp / "out.h5.partial", "(file)"


def _campaign(tmp):
    write(tmp, SILO, "base.toml")
    return write(tmp, f'kind = "campaign"\nbase = "base.toml"\n[grid]\n"arching.R_c" = [0.3, 0.5]\n'
                      f'[output]\ndir = "{tmp / "camp"}"\n', "c.toml")


def _campaign_text(tmp, grid='"arching.R_c" = [0.3, 0.5]', output=None):
    write(tmp, SILO, "base.toml")
    output = output if output is not None else f'dir = "{tmp / "camp"}"'
    return write(tmp, f'kind = "campaign"\nbase = "base.toml"\n[grid]\n{grid}\n[output]\n{output}\n', "c.toml")


def _shard_file(tmp, index=None):
    spec = sam.load_spec(write(tmp, SILO, "base.toml"))
    path = sam.save(sam.run(spec, shard=(1, 2)), tmp / "shard.h5")
    if index is not None:  # a sam file whose attribute is wrong (its checksum made again, as if sam wrote it)
        with h5py.File(path, "r+") as f:
            f.attrs["shard_index"] = index
        sam.store.stamp_checksum(path)
    return path


def _checkpoint_file(tmp):
    spec = sam.load_spec(write(tmp, SILO, "base.toml"))
    sam.api.write_checkpoint(spec, sam.run(spec).work, tmp / "c.h5.partial", None)
    return tmp / "c.h5.partial"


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
    "sweep perturbations in grid mode": option_case(
        lambda tmp: ["sweep-rc", "-c", "configs/sweep_rc.toml", "--set", "sweep.perturbations=10", "--set", "sweep.mode=grid",
                     "--set", "sweep.dR=0.01"], lambda tmp: "configs/sweep_rc.toml", "sweep.perturbations"),
    "sweep perturbation wider than the window": option_case(
        lambda tmp: ["sweep-rc", "-c", "configs/sweep_rc.toml", "--set", "sweep.perturbations=10", "--set", "sweep.perturb_max=0.5"],
        lambda tmp: "configs/sweep_rc.toml", "sweep.perturb_max"),
    "scaling of a file that is no table": option_case(
        lambda tmp: ["scaling", "configs/silo.toml", "--x", "lattice.L", "--y", "lambda"],
        lambda tmp: "configs/silo.toml", "(file)"),
    "validate, unknown key": option_case(
        lambda tmp: ["validate", write(tmp, SILO + "[ensemble2]\nx = 1\n")], lambda tmp: tmp / "spec.toml", "ensemble2"),
    "cost, out of range": option_case(
        lambda tmp: ["cost", write(tmp, SILO), "--set", "ensemble.target_error=-1"],
        lambda tmp: tmp / "spec.toml", "ensemble.target_error"),
    "info, not a sam file": option_case(lambda tmp: ["info", write(tmp, "hello", "x.h5")], lambda tmp: tmp / "x.h5", "(file)"),
    "info, missing file": option_case(lambda tmp: ["info", tmp / "no.h5"], lambda tmp: tmp / "no.h5", "(file)"),
    "seed below 0": option_case(lambda tmp: ["silo", "-c", write(tmp, SILO), "--seed", "-1"],
                                lambda tmp: "command line", "--seed"),
    "seed of 2^64": option_case(lambda tmp: ["silo", "-c", write(tmp, SILO), "--seed", "18446744073709551616"],
                                lambda tmp: "command line", "--seed"),
    "shard in superscript digits": option_case(lambda tmp: ["silo", "-c", write(tmp, SILO), "--shard", "\u00b2/3"],
                                               lambda tmp: "command line", "--shard"),
    "shard in Arabic-Indic digits": option_case(lambda tmp: ["silo", "-c", write(tmp, SILO), "--shard", "\u0661/\u0663"],
                                                lambda tmp: "command line", "--shard"),
    "a million shards": option_case(lambda tmp: ["silo", "-c", write(tmp, SILO), "--shard", "1/1000000"],
                                    lambda tmp: "command line", "--shard"),
    "checkpoint every nan seconds": option_case(
        lambda tmp: ["silo", "-c", write(tmp, SILO), "--checkpoint-every", "nan"], lambda tmp: "command line",
        "--checkpoint-every"),
    "checkpoint every inf seconds": option_case(
        lambda tmp: ["silo", "-c", write(tmp, SILO), "--checkpoint-every", "inf"], lambda tmp: "command line",
        "--checkpoint-every"),
    "a new run over an unfinished checkpoint": _unfinished_checkpoint,
    "TOML nested 50 000 deep": spec_case("v = " + "[" * 50_000 + "]" * 50_000 + "\n", "(file)"),
    "--set nested 50 000 deep": option_case(
        lambda tmp: ["silo", "-c", write(tmp, SILO), "--set", "x=" + "[" * 50_000 + "]" * 50_000],
        lambda tmp: "command line", "--set x"),
    "campaign task in superscript digits": option_case(
        lambda tmp: ["campaign", "run", "-c", _campaign(tmp), "--task", "\u00b2"], lambda tmp: "command line", "--task"),
    "campaign grid as a string": option_case(
        lambda tmp: ["campaign", "show", "-c", write(tmp, SILO, "base.toml") and write(
            tmp, 'kind = "campaign"\nbase = "base.toml"\ngrid = "arching.R_c"\n', "c.toml")],
        lambda tmp: tmp / "c.toml", "grid"),
    "campaign output dir as a number": option_case(
        lambda tmp: ["campaign", "show", "-c", _campaign_text(tmp, output="dir = 5")], lambda tmp: tmp / "c.toml",
        "output.dir"),
    "campaign of a million points": option_case(
        lambda tmp: ["campaign", "show", "-c", _campaign_text(
            tmp, f'"arching.R_c" = {[i / 100 for i in range(100)]}\n"lattice.L" = {list(range(4, 104))}\n'
                 f'"ensemble.n_silos" = {list(range(1, 101))}')],
        lambda tmp: tmp / "c.toml", "grid"),
    "gather to a .csv name": option_case(
        lambda tmp: ["campaign", "gather", "-c", _campaign_text(tmp), "-o", tmp / "T.csv"], lambda tmp: tmp / "T.csv",
        "--out"),
    "gather over an existing CSV": option_case(
        lambda tmp: ["campaign", "gather", "-c", _campaign_text(tmp), "-o", tmp / "T.h5"]
        if write(tmp, "a,b\n1,2\n", "T.csv") else None, lambda tmp: tmp / "T.csv", "output.path"),
    "plot of a shard": option_case(lambda tmp: ["plot", _shard_file(tmp)], lambda tmp: tmp / "shard.h5", "(file)"),
    "plot of a checkpoint": option_case(lambda tmp: ["plot", _checkpoint_file(tmp)], lambda tmp: tmp / "c.h5.partial",
                                        "(file)"),
    "campaign task in Arabic-Indic digits": option_case(
        lambda tmp: ["campaign", "run", "-c", _campaign(tmp), "--task", "\u0661"], lambda tmp: "command line", "--task"),
    "campaign task -1": option_case(
        lambda tmp: ["campaign", "run", "-c", _campaign(tmp), "--task", "-1"], lambda tmp: "command line", "--task"),
    "merge of a shard whose index is text": option_case(
        lambda tmp: ["merge", _shard_file(tmp, index="one"), "-o", tmp / "m.h5"], lambda tmp: tmp / "shard.h5",
        "shard_index"),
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


def test_an_unknown_key_names_the_nearest_key_or_its_sections_keys(tmp_path):
    def line(text):
        return runner.invoke(app, ["validate", str(write(tmp_path, text))]).stderr.strip()
    spec = str(tmp_path / "spec.toml")
    assert line(SILO.replace("n_silos", "n_silo")) == f"error: {spec}: ensemble.n_silo: unknown key; did you mean ensemble.n_silos?"
    assert line(SILO.replace("[lattice]", "[latice]")).startswith(f"error: {spec}: latice: unknown key; did you mean lattice?")
    assert line(SILO.replace("n_silos = 10", "n_silos = 10\nzzz = 1")) == (
        f"error: {spec}: ensemble.zzz: unknown key; [ensemble] has n_silos, target_error, target_statistic, time_budget")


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


def test_the_api_raises_user_errors_for_bad_arguments(tmp_path):
    """What the command line refuses, the API refuses with the same kind of line."""
    spec = sam.load_spec(write(tmp_path, SILO))
    target = sam.load_spec(write(tmp_path, SILO, "target.toml"), {"ensemble.target_error": 0.1})
    (tmp_path / "left.partial").write_text("work")
    bad = {
        "no shards to merge": (lambda: sam.merge([]), "shards"),
        "shard 0 of 3": (lambda: sam.run(spec, shard=(0, 3)), "shard"),
        "shard 1 of 0": (lambda: sam.run(spec, shard=(1, 0)), "shard"),
        "shard of floats": (lambda: sam.run(spec, shard=(1.5, 3)), "shard"),
        "shard as text": (lambda: sam.run(spec, shard="1/3"), "shard"),
        "shard of 10^6": (lambda: sam.run(spec, shard=(1, 10**6)), "shard"),
        "resume without a checkpoint": (lambda: sam.run(spec, resume=True), "resume"),
        "checkpoint every nan": (lambda: sam.run(spec, checkpoint=tmp_path / "c.partial",
                                                 checkpoint_every=float("nan")), "checkpoint_every"),
        "a checkpoint left by another run": (lambda: sam.run(spec, checkpoint=tmp_path / "left.partial"), "(file)"),
        "seed -1": (lambda: sam.load_spec(write(tmp_path, SILO), seed=-1), "--seed"),
        "seed 2^63": (lambda: sam.load_spec(write(tmp_path, SILO), seed=2**63), "--seed"),
        "seed 1.5": (lambda: sam.load_spec(write(tmp_path, SILO), seed=1.5), "--seed"),
        "target run with a shard": (lambda: sam.run(target, shard=(1, 2)), "target_error"),
        "target run with a checkpoint": (lambda: sam.run(target, checkpoint=tmp_path / "t.partial"), "target_error"),
        "target run with resume": (lambda: sam.run(target, checkpoint=tmp_path / "t.partial", resume=True), "target_error"),
    }
    for name, (call, key) in bad.items():
        with pytest.raises(sam.UserError) as info:
            call()
        assert f": {key}: " in str(info.value), (name, str(info.value))
    assert (tmp_path / "left.partial").read_text() == "work"
    assert not (tmp_path / "c.partial").exists() and not (tmp_path / "t.partial").exists()


def test_merge_names_the_missing_shards_by_ranges(tmp_path):
    spec = sam.load_spec(write(tmp_path, SILO))
    one = sam.save(sam.run(spec, shard=(3, 100_000)), tmp_path / "one.h5")
    with pytest.raises(sam.UserError) as info:
        sam.merge([one])
    assert str(info.value).endswith("99999 of 100000 shards are missing: 1-2, 4-100000 (--partial merges what is there)")


def damaged_copies(path, folder):
    """Copies of a results file with 4 KiB zeroed at several offsets, and one cut short."""
    data = path.read_bytes()
    out = []
    for offset in (600, 2048, 4096, 8192, 12288, len(data) // 2, len(data) - 5000):
        bad = bytearray(data)
        bad[offset:offset + 4096] = bytes(4096)
        out.append(folder / f"zeroed_at_{offset}.h5")
        out[-1].write_bytes(bytes(bad))
    out.append(folder / "cut_short.h5")
    out[-1].write_bytes(data[: len(data) * 2 // 3])
    return out


def test_damaged_files_are_refused_at_once_by_every_reader(tmp_path):
    """merge, info, plot, reproduce's open and campaign gather name a damaged
    file in one line (its SHA-256 differs) before HDF5 parses it: no
    traceback, no hang, and no merge of wrong numbers."""
    spec = sam.load_spec(write(tmp_path, SILO), {"ensemble.n_silos": 3000})
    shards = [sam.save(sam.run(spec, shard=(k, 2)), tmp_path / f"s{k}.h5") for k in (1, 2)]
    for bad in damaged_copies(shards[0], tmp_path):
        for args in (["merge", bad, shards[1], "-o", tmp_path / "m.h5"], ["info", bad], ["plot", bad]):
            result = runner.invoke(app, [str(a) for a in args])
            assert result.exit_code == 2 and "Traceback" not in result.output, (bad, args, result.output)
            assert result.stderr.strip() == (f"error: {bad}: (file): damaged or changed since sam wrote it: its SHA-256 "
                                             "differs from the one stored in it (a copy cut short, a disk error, or an edit)")
        with pytest.raises(sam.UserError):
            sam.open(bad)
    assert not (tmp_path / "m.h5").exists()
    assert runner.invoke(app, ["merge", str(shards[0]), str(shards[1]), "-o", str(tmp_path / "m.h5")]).exit_code == 0


def test_a_damaged_campaign_point_is_listed_as_invalid(tmp_path):
    config = _campaign_text(tmp_path)
    assert runner.invoke(app, ["campaign", "run", "-c", str(config)]).exit_code == 0
    point = tmp_path / "camp" / "point-001.h5"
    damaged = damaged_copies(point, tmp_path)[3]
    point.write_bytes(damaged.read_bytes())
    result = runner.invoke(app, ["campaign", "gather", "-c", str(config), "-o", str(tmp_path / "T.h5")])
    assert result.exit_code == 0 and "points not done: 1" in result.stderr, result.output
    table = sam.open(tmp_path / "T.h5")
    assert list(table.data["campaign/status"])[1].startswith("invalid: damaged or changed since sam wrote it")
