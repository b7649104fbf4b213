"""`sam campaign`: one experiment across a grid of parameters (docs/campaign.md)."""

import csv
import re

import h5py
import numpy as np
import pytest

from test_cli import SMALL, assert_same, read_all, sam

CAMPAIGN = """kind = "campaign"
base = "base.toml"
[grid]
"arching.R_c" = [0.3, 0.7]
"lattice.L" = [4, 6]
{extra}
[output]
dir = "{out}"
"""


@pytest.fixture
def campaign(tmp_path):
    (tmp_path / "base.toml").write_text(SMALL.format(out=tmp_path / "ignored.h5").replace("n_silos = 300", "n_silos = 100"))

    def write(extra="", name="c.toml"):
        path = tmp_path / name
        path.write_text(CAMPAIGN.format(extra=extra, out=tmp_path / "out"))
        return path

    return write


def test_every_point_is_the_run_of_its_spec_and_a_rerun_skips_what_is_done(campaign, tmp_path):
    config = campaign()
    done = sam("campaign", "run", "-c", config)
    assert done.exit_code == 0, done.output
    grid = [(0.3, 4), (0.3, 6), (0.7, 4), (0.7, 6)]  # the product, last key fastest
    for k, (R_c, L) in enumerate(grid):
        point = tmp_path / "out" / f"point-{k:03d}.h5"
        direct = tmp_path / f"direct-{k}.h5"
        assert sam("silo", "-c", tmp_path / "base.toml", "--set", f"arching.R_c={R_c}", "--set", f"lattice.L={L}",
                   "-o", direct, "-q").exit_code == 0
        assert_same(read_all(point), read_all(direct))
    again = sam("campaign", "run", "-c", config)
    assert again.output.count("already done") == 4
    (tmp_path / "out" / "point-002.h5").unlink()
    one = sam("campaign", "run", "-c", config, "--task", 2)
    assert one.exit_code == 0 and "point 2 of 4" in one.output and "point 1 of 4" not in one.output
    assert (tmp_path / "out" / "point-002.h5").exists()


def test_gather_writes_one_table_with_every_point_and_lists_the_missing_ones(campaign, tmp_path):
    config = campaign()
    assert sam("campaign", "run", "-c", config).exit_code == 0
    (tmp_path / "out" / "point-001.h5").unlink()
    table = tmp_path / "table.h5"
    out = sam("campaign", "gather", "-c", config, "-o", table)
    assert out.exit_code == 0 and "points not done: 1" in out.output
    with h5py.File(table) as f:
        assert list(f["campaign/arching.R_c"][()]) == [0.3, 0.3, 0.7, 0.7]
        assert list(f["campaign/lattice.L"][()]) == [4, 6, 4, 6]
        assert [s.decode() for s in f["campaign/status"][()]] == ["done", "missing", "done", "done"]
        relstd, err = f["campaign/W_relstd"][()], f["campaign/W_relstd_err"][()]
        assert np.isnan(relstd[1]) and np.isnan(err[1])
        for k in (0, 2, 3):
            with h5py.File(tmp_path / "out" / f"point-{k:03d}.h5") as g:
                assert relstd[k] == g["summary"].attrs["W_relstd"] and err[k] == g["summary"].attrs["W_relstd_err"]
                assert f["campaign/spec_id"][k].decode() == g.attrs["spec_id"]
        assert f.attrs["kind"] == "campaign" and f["summary"].attrs["not_done"] == "1"
    with open(table.with_suffix(".csv")) as f:
        rows = list(csv.DictReader(f))
    assert [r["status"] for r in rows] == ["done", "missing", "done", "done"]
    assert float(rows[2]["W_relstd"]) == relstd[2] and rows[1]["W_relstd"] == "nan"
    figure = sam("plot", table, "--x", "arching.R_c", "--y", "W_relstd")
    assert figure.exit_code == 0 and figure.output.strip().endswith("table_W_relstd_vs_arching.R_c.png")
    bad = sam("plot", table, "--x", "lattice.H", "--y", "W_relstd")
    assert bad.exit_code == 2 and "--x: 'lattice.H' is not a grid parameter" in bad.output


def test_zip_pairs_the_lists(campaign, tmp_path):
    config = campaign("zip = true")
    assert sam("campaign", "run", "-c", config).exit_code == 0
    assert sorted(p.name for p in (tmp_path / "out").glob("*.h5")) == ["point-000.h5", "point-001.h5"]
    with h5py.File(tmp_path / "out" / "point-001.h5") as f:
        assert "R_c = 0.7" in f.attrs["spec_toml"] and "L = 6" in f.attrs["spec_toml"]


@pytest.mark.parametrize("extra, key, reason", [
    ('"ensemble.n_silos" = [100, -5]', "grid point 1 (arching.R_c=0.3, lattice.L=4, ensemble.n_silos=-5): ensemble.n_silos",
     "greater than or equal to 1"),
    ('zip = true\n"grains.q_law" = ["uniform"]', "grid.zip", "lists of one length"),
    ('"lattice.W" = [3]', "grid point 0 (arching.R_c=0.3, lattice.L=4, lattice.W=3): lattice.W", "unknown key"),
    ('"arching.R_c" = []', "grid.arching.R_c", "non-empty list"),
])
def test_a_bad_point_is_refused_before_anything_runs(campaign, tmp_path, extra, key, reason):
    text = CAMPAIGN.format(extra="", out=tmp_path / "out")
    if extra.startswith('"arching.R_c"'):
        text = text.replace('"arching.R_c" = [0.3, 0.7]', extra)
    else:
        text = text.replace("[output]", extra + "\n[output]")
    config = tmp_path / "bad.toml"
    config.write_text(text)
    out = sam("campaign", "run", "-c", config)
    assert out.exit_code == 2, out.output
    line = out.output.strip()
    assert line.startswith(f"error: {config}: {key}: ") and reason in line and "\n" not in line, line
    assert not (tmp_path / "out").exists()


def test_a_campaign_needs_a_seed_and_is_not_a_spec(campaign, tmp_path):
    base = tmp_path / "base.toml"
    base.write_text(base.read_text().replace("seed = 42\n", ""))
    config = campaign()
    out = sam("campaign", "run", "-c", config)
    assert out.exit_code == 2 and out.output.startswith(f"error: {config}: base.seed: a campaign needs a fixed seed")
    out = sam("silo", "-c", config)
    assert out.exit_code == 2 and "this is a campaign: run it with `sam campaign run -c FILE`" in out.output


def test_the_shipped_campaign_validates_and_cost_counts_the_points_not_done(campaign, tmp_path):
    from sam_cli.campaign import load_campaign

    shipped = load_campaign("configs/campaign_rc_by_L.toml")
    assert len(shipped.points) == 12 and shipped.base_kind == "silo"
    assert shipped.points[5].overrides == {"arching.R_c": 0.5, "lattice.L": 40}
    config = campaign()
    assert sam("campaign", "run", "-c", config).exit_code == 0
    (tmp_path / "out" / "point-003.h5").unlink()
    out = sam("cost", config)
    assert out.exit_code == 0 and len(re.findall(r"│\s+done\s+│", out.output)) == 3, out.output
    total = [line for line in out.output.splitlines() if "points not done" in line][0]
    assert float(total.split("│")[2]) > 0


def test_independent_seeds_give_each_point_its_own_derived_seed(campaign, tmp_path):
    """seeds = "independent": point K's seed is point_seed(base seed, its coordinates), in its file
    and in the table's seed column; the table and sam scaling say which; the API's loop runs it."""
    import sam_cli as sam_api
    from sam_cli.campaign import load_campaign, point_seed

    config = campaign()
    config.write_text(config.read_text().replace('base = "base.toml"\n', 'base = "base.toml"\nseeds = "independent"\n'))
    seen = []
    plan = sam_api.campaign_run(config, notify=lambda point, what: seen.append((point.index, what)))
    assert seen == [(k, "done") for k in range(4)]
    seeds = [point_seed(42, p.overrides) for p in plan.points]
    assert len(set(seeds)) == 4 and seeds == [point_seed(42, dict(p.overrides)) for p in load_campaign(config).points]
    for k, seed in enumerate(seeds):
        with h5py.File(tmp_path / "out" / f"point-{k:03d}.h5") as f:
            assert f.attrs["seed"] == seed
    table = sam_api.campaign_gather(config)
    assert table.data["campaign/seed"].tolist() == seeds and table.summary["seeds"] == "independent"
    assert table.provenance["seed"] == 42
    assert sam_api.campaign_run(config, task=1, notify=lambda p, w: seen.append((p.index, w))) is not None
    assert seen[-1] == (1, "already done")
    common = campaign(name="common.toml")
    gathered = sam_api.campaign_gather(common)
    assert gathered.summary["seeds"] == "common" and set(gathered.data["campaign/seed"].tolist()) == {42}


@pytest.mark.parametrize("text, key, reason", [
    ('seeds = "fresh"\n', "seeds", "must be \"common\""),
    ('seeds = "independent"\n', "grid.seed", "no seed grid key"),
])
def test_bad_seeds_are_refused(campaign, tmp_path, text, key, reason):
    config = campaign(extra='"seed" = [1, 2]' if key == "grid.seed" else "")
    config.write_text(config.read_text().replace('base = "base.toml"\n', 'base = "base.toml"\n' + text))
    out = sam("campaign", "run", "-c", config)
    line = out.output.strip()
    assert out.exit_code == 2 and line.startswith(f"error: {config}: {key}: ") and reason in line and "\n" not in line
