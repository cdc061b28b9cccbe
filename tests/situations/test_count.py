"""The situations stage counts a site's situations and says what the numbers need said; the
command only prints the object (`SituationCount.as_json` is its --json)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.check import load
from gisdsl.cli import cli
from gisdsl.situations import count as counting
from gisdsl.situations.count import Refused, count_situations, write_counted
from gisdsl.situations.graph import process_graph

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "product_a.gis"


@pytest.fixture(scope="module")
def site():
    checked = load(EXAMPLE)
    return checked, process_graph(checked.scenario)


def _count(site, **options):
    checked, graph = site
    settings = {"nps": (1, 2), "scenes": 3, "seed": 7, **options}
    return count_situations(str(EXAMPLE), graph, checked, **settings)


def test_the_json_of_the_command_is_the_json_of_the_count(site):
    counted = _count(site, compare=True)
    result = CliRunner().invoke(cli, ["situations", str(EXAMPLE), "--nps", "1,2", "--scenes", "3",
                                      "--seed", "7", "--compare", "--json"])
    shown = json.loads(result.stdout)
    mine = counted.as_json()
    for timed in ("seconds", "load_seconds"):
        shown.pop(timed), mine.pop(timed)
    assert shown == mine
    assert mine["total"] == sum(mine["problems"].values()) and [c["n_ps"] for c in mine["compare"]] == [1, 2]


def test_a_sample_larger_than_the_situations_is_refused_with_the_largest_allowed(site):
    total = _count(site).total
    with pytest.raises(Refused) as refused:
        _count(site, sample=total + 1)
    assert f"more than the {total} situations" in str(refused.value)
    assert refused.value.hint == f"use --sample {total} or less"


def test_the_published_method_past_its_limit_is_refused_and_points_to_the_exact_one(site, monkeypatch):
    monkeypatch.setattr(counting, "SUBGRAPH_LIMIT", 1)
    with pytest.raises(Refused) as refused:
        _count(site, method="paper")
    assert "Algorithm 1 grows more than 1 sub-graphs" in str(refused.value)
    assert "--method exact" in refused.value.hint


def test_a_comparison_too_large_to_pair_lists_the_unclosed_subgraphs_instead(site, monkeypatch):
    monkeypatch.setattr(counting, "PAIRING_LIMIT", 1)
    counted = _count(site, compare=True)
    assert counted.comparisons == () and counted.unclosed is not None
    assert counted.as_json()["unclosed_subgraphs"]["subgraphs"] == len(counted.published.subgraphs)


def test_writing_more_than_max_problems_is_refused_and_a_sample_is_written(site, tmp_path):
    checked, _ = site
    counted = _count(site)
    with pytest.raises(Refused):
        write_counted(counted, checked, tmp_path / "all", max_problems=counted.total - 1)
    written = write_counted(_count(site, sample=2), checked, tmp_path / "two").written
    assert len(written.problems) == 2 and written.manifest_json.is_file()
    assert not (tmp_path / "all").exists()
