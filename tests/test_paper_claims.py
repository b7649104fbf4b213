"""The claims report (benchmarks/paper_claims.py): its --quick variant runs
the real campaigns in a real process and writes every row and figure; the
README's summary is the shipped report's."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

from sam_cli import store

ROOT = Path(__file__).resolve().parents[1]
CLAIMS = ["1", "2", "3a", "3b", "3c", "4", "5", "6a", "6b", "6c", "7", "8", "9"]
FIGURES = ["network", "P_W", "P_w", "relstd", "janssen", "P_delta", "delta_vs_dRc", "F_t", "phase_diagram",
           "critical", "P_tau_critical"]
VERDICT = re.compile(r"^\*\*(holds|does not hold(: .+)?|holds only where .+)\*\*$")


def summary_rows(text):
    block = text.split("## Summary", 1)[1].split("\n## ", 1)[0]
    return [line.split(" | ") for line in block.splitlines() if re.match(r"\| \d", line)]


@pytest.mark.slow
def test_quick_report_has_a_verdict_and_a_figure_for_every_claim(tmp_path):
    readme = (ROOT / "README.md").read_text()
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "paper_claims.py"), "--quick", "--out", str(tmp_path)],
                          capture_output=True, text=True, cwd=tmp_path, timeout=900)
    assert done.returncode == 0, done.stderr[-3000:]
    text = (tmp_path / "paper-claims.md").read_text()
    rows = summary_rows(text)
    assert [r[0].strip("| ") for r in rows] == CLAIMS
    for row in rows:
        assert VERDICT.search(row[5]), row
    for name in FIGURES:
        assert (tmp_path / "paper-claims" / f"{name}.png").stat().st_size > 1000, name
    # the numbers are the campaigns' own: claim 1's cells are the points' W_relstd
    _, summary, _ = store.read_results(tmp_path / "results" / "silo_rc_L" / "point-000.h5")
    assert f"{summary['W_relstd']:.4f} ± {summary['W_relstd_err']:.4f}" in text
    assert "A --quick report" in text
    assert (ROOT / "README.md").read_text() == readme  # --quick leaves the README alone


def test_readme_summary_is_the_shipped_report():
    sys.path.insert(0, str(ROOT))
    from benchmarks.paper_claims import README_BEGIN, README_END

    readme = (ROOT / "README.md").read_text()
    block = readme.split(README_BEGIN, 1)[1].split(README_END, 1)[0].strip()
    report = (ROOT / "docs" / "paper-claims.md").read_text()
    table = report.split("## Summary", 1)[1].split("\n## ", 1)[0].strip()
    assert block == table.replace("](paper-claims/", "](docs/paper-claims/")
    assert "A --quick report" not in report
    for link in re.findall(r"\]\((docs/paper-claims/[^)]+)\)", block):
        assert (ROOT / link).is_file(), link
