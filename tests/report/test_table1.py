"""bench/table1.py: the published Table 1 kept as data with its source, printed beside
gisdsl's measurement with sample sizes and Wilson intervals."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

from gisdsl.report import published
from gisdsl.report.qoi import summarise

ROOT = Path(__file__).resolve().parents[2]
BENCH = ROOT / "bench" / "table1.py"
REFERENCE = ROOT.parent / "shared" / "reference" / "000_37b9cb95272617bc.txt"


def _bench():
    spec = importlib.util.spec_from_file_location("table1", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_published_values_are_those_printed_in_table_1_of_the_paper():
    if not REFERENCE.is_file():
        pytest.skip("the paper's text is not beside this worktree")
    text = REFERENCE.read_text()
    for planner, row in published.TABLE_1.items():
        line = next(ln for ln in text.splitlines() if ln.startswith(planner + "\t"))
        assert [float(v.rstrip("%")) for v in line.split("\t")[1:]] == [row[n] for n in published.NPS]
    assert "141 + 101 + 55 + 27 + 14 = 338" in text and "84,500" in text
    assert sum(published.runs(n) for n in published.NPS) == 84_500


def test_a_published_share_gets_the_interval_of_its_number_of_situations():
    low, high = published.interval("popf", 12)  # 64.6 % of 3,500
    assert low < 0.646 < high and high - low < 0.035
    assert published.solved("tfd", 4) == round(0.988 * 35_250)


class Row:
    def __init__(self, situation, planner, n_ps, status):
        self.situation, self.planner, self.n_ps, self.status = situation, planner, n_ps, status
        self.makespan, self.n_actions = (10.0, 5) if status == "solved" else (None, None)


def test_the_side_by_side_table_has_a_paper_row_and_a_gisdsl_row_per_published_planner():
    rows = [Row(f"s{k}", p, 4, "solved" if k % 2 or p == "kairos" else "timeout")
            for k in range(10) for p in ("kairos", "popf")]
    grid = _bench().side_by_side(summarise(rows, ("kairos", "popf"), (4,)), (4,),
                                 ("kairos", "popf"))
    by = {(r[0], r[1]): r[2:] for r in grid.rows}
    assert by[("kairos", "gisdsl")][0] == "100 [72.2–100] n=10"
    assert by[("popf", "paper")][0] == "84.1 [83.7–84.5] n=35,250"
    assert by[("popf", "gisdsl")][0] == "50.0 [23.7–76.3] n=10"
    assert by[("tfd", "gisdsl")][0] == "not installed"
    assert ("nextflap (tflap in the paper)", "paper") in by
    assert "Table 1" in grid.note or "Table 1" in grid.title


@pytest.mark.slow
def test_table1_runs_a_tiny_sample_with_kairos_and_prints_both_tables(tmp_path):
    done = subprocess.run([sys.executable, str(BENCH), "--sample", "2", "--planners", "kairos",
                           "--db", str(tmp_path / "t.sqlite"), "--json"],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["planners"] == ["kairos"] and data["timeout"] == 10.0
    labels = [(r[0], r[1]) for r in data["rows"]]
    assert ("kairos", "gisdsl") in labels and ("popf", "paper") in labels
    assert data["published"]["table_1"]["tfd"]["4"] == 98.8


def test_the_side_by_side_table_says_when_gisdsl_sampled_k_at_each_n_ps():
    rows = [Row(f"s{k}", "kairos", n, "solved") for k in range(3) for n in (4, 6)]
    summary = summarise(rows, ("kairos",), (4, 6))
    grid = _bench().side_by_side(summary, (4, 6), ("kairos",), per_nps=3)
    assert "gisdsl: 3 situations at each n_ps, drawn uniformly within it" in grid.note
    assert "a uniform sample" in _bench().side_by_side(summary, (4, 6), ("kairos",)).note


@pytest.mark.parametrize("args, said", [
    (["--sample", "3", "--sample-per-nps", "2"], "not allowed with argument --sample"),
    (["--sample-per-nps", "0"], "--sample-per-nps takes a number of situations of at least 1"),
])
def test_table1_refuses_two_samples_or_an_empty_one_with_exit_2(args, said, tmp_path):
    done = subprocess.run([sys.executable, str(BENCH), *args, "--db", str(tmp_path / "t.sqlite")],
                          capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert done.returncode == 2 and said in done.stderr and "Traceback" not in done.stderr
    assert not (tmp_path / "t.sqlite").exists()


@pytest.mark.slow
def test_table1_samples_k_situations_at_each_n_ps_with_kairos(tmp_path):
    done = subprocess.run([sys.executable, str(BENCH), "--sample-per-nps", "1", "--planners",
                           "kairos", "--db", str(tmp_path / "t.sqlite"), "--json"],
                          capture_output=True, text=True, timeout=600, cwd=ROOT)
    assert done.returncode == 0, done.stderr
    data = json.loads(done.stdout)
    assert data["sample"] is None and data["sample_per_nps"] == 1
    assert data["drawn_by_nps"] == {"4": 1, "6": 1, "8": 1, "10": 1, "12": 1}
    runs = {c["n_ps"]: c["runs"] for c in data["cells"] if c["planner"] == "kairos"}
    assert runs == {4: 1, 6: 1, 8: 1, 10: 1, 12: 1, None: 5}
