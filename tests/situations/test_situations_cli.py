"""`gisdsl situations` and `gisdsl graph` on .gis sites and on problem files."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.check import checked
from gisdsl.cli import cli
from gisdsl.emit.pddl import compile_problem

from situation_sites import grippers

ROOT = Path(__file__).resolve().parents[2]
GRIPPERS_GIS = """scenario custom_grippers "Custom grippers assembled by a robot and a human"
robot robot1
human human1 hands 1 starts pallet1, workbench1
room assembly_hall {
    itemsbench pallet1     { agentposes 1  itemposes 6 }
    itemsbench pallet2     { agentposes 1  itemposes 2 }
    toolbench  toolsbench1 { agentposes 1  toolposes 2 }
    workbench  workbench1  { agentposes 2  itemposes 2  toolposes 1 }
    workbench  workbench2  { agentposes 1  itemposes 1 }
}
tool tool_for_human for human1 stored toolsbench1
tool tool_for_robot for robot1 stored toolsbench1
item base for robot1 stored pallet2 at pallet2.itempose1
item profile_big[1..2] stored pallet1
item corner[1..4] for human1 stored pallet1
process {
    base { step1 connect at workbench2.itempose1 }
    profile_big[1..2] { step1 connect at workbench2.itempose1 after base.step1 }
    corner[1..4] {
        step1 connect at workbench2.itempose1 after profile_big[1..2].step1
        step2 screw with tool_for_human by human1 at workbench2
    }
    base { step2 press_button with nothing by robot1 at workbench2 after corner[1..4].step2 }
}
"""


@pytest.fixture
def site(tmp_path) -> Path:
    path = tmp_path / "custom_grippers.gis"
    path.write_text(GRIPPERS_GIS)
    return path


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def test_situations_prints_the_pairs_and_the_size_of_the_campaign(site):
    result = run("situations", site, "--nps", "4,6,8,10,12", "--scenes", "250")
    assert result.exit_code == 0, result.output
    assert "276" in result.output and "69,000" in result.output
    assert "110,500" in result.output  # 442 pairs x 250 scenes


def test_situations_json_gives_counts_per_nps(site):
    result = run("situations", site, "--nps", "4,12", "--scenes", "10", "--json")
    data = json.loads(result.output)
    assert data["pairs"] == {"4": 276, "12": 1} and data["total"] == 2770 and data["scenes"] == 10


def test_situations_writes_every_problem_and_the_manifest(site, tmp_path):
    out = tmp_path / "out"
    result = run("situations", site, "--nps", "10", "--scenes", "2", "-o", out)
    assert result.exit_code == 0, result.output
    assert len(list((out / "problems").glob("*.pddl"))) == 14  # 7 pairs x 2 scenes
    assert (out / "domain.pddl").is_file() and (out / "manifest.csv").is_file()
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["method"] == "exact" and len(manifest["situations"]) == 14


def test_situations_sample_writes_k_problems_and_the_same_seed_the_same_bytes(site, tmp_path):
    outputs = []
    for name in ("a", "b"):
        out = tmp_path / name
        assert run("situations", site, "--nps", "4,6", "--scenes", "20", "--sample", "7", "--seed", "3",
                   "-o", out).exit_code == 0
        outputs.append({p.name: p.read_bytes() for p in (out / "problems").iterdir()})
    assert len(outputs[0]) == 7 and outputs[0] == outputs[1]


def test_compare_lists_the_pairs_only_the_published_method_yields(site):
    result = run("situations", site, "--nps", "4", "--compare", "--count-only")
    assert result.exit_code == 0
    assert "without all its parents" in result.output and "corner1.step1 without profile_big2.step1" in result.output
    data = json.loads(run("situations", site, "--nps", "4", "--compare", "--count-only", "--json").output)
    assert data["compare"][0]["exact"] == 276 and data["published_start"] == "base.step1"
    # the pairs it misses are those with D = ∅: its start base.step1 is in every sub-graph
    assert len(data["compare"][0]["missed"]) == 4 and all(m["done"] == [] for m in data["compare"][0]["missed"])
    assert "(its start base.step1 is in every sub-graph, so in every D)" in result.output


def test_the_paper_method_counts_its_own_pairs(site):
    data = json.loads(run("situations", site, "--nps", "4", "--method", "paper", "--count-only", "--json").output)
    assert data["pairs"]["4"] == 3366


@pytest.mark.parametrize("args, words", [
    (["--nps", "0"], "--nps"),
    (["--nps", "four"], "--nps"),
    (["--count-only", "-o", "x"], "--count-only writes nothing"),
    (["--sample", "100000000"], "more than"),
    (["--nps", "4", "-o", "x", "--max-problems", "100"], "would write 69,000 problems"),
])
def test_bad_input_ends_with_exit_code_2_and_a_message(site, args, words):
    result = CliRunner().invoke(cli, ["situations", str(site), *args])
    assert result.exit_code == 2
    assert words in result.output


def test_a_missing_file_ends_with_exit_code_2():
    result = CliRunner().invoke(cli, ["situations", "no/such.gis"])
    assert result.exit_code == 2 and "no such file" in result.output


def test_situations_of_a_problem_file_rewrite_its_status_and_goal(tmp_path):
    path = tmp_path / "main.pddl"
    path.write_text(compile_problem(checked(grippers())))
    out = tmp_path / "out"
    result = run("situations", path, "--nps", "11", "-o", out)
    assert result.exit_code == 0, result.output
    assert "one scene per pair" in result.output
    assert len(list((out / "problems").glob("*.pddl"))) == 2


def test_graph_lists_the_steps_by_depth_and_draws_them(site, tmp_path):
    result = run("graph", site)
    assert result.exit_code == 0
    assert "2: corner1.step1, corner2.step1, corner3.step1, corner4.step1" in result.output
    for suffix in (".png", ".dot"):
        assert run("graph", site, "-o", tmp_path / f"g{suffix}").exit_code == 0
        assert (tmp_path / f"g{suffix}").stat().st_size > 100
    assert CliRunner().invoke(cli, ["graph", str(site), "-o", str(tmp_path / "g.jpg")]).exit_code == 2


def test_graph_of_a_problem_file_equals_the_graph_of_its_site(site, tmp_path):
    path = tmp_path / "main.pddl"
    path.write_text(compile_problem(checked(grippers())))
    from_site = json.loads(run("graph", site, "--json").output)
    from_file = json.loads(run("graph", path, "--json").output)
    assert from_site["steps"] == from_file["steps"] and sorted(from_site["edges"]) == sorted(from_file["edges"])


LISTING11 = Path(__file__).parent / "fixtures" / "listing11_published.pddl"


@pytest.mark.parametrize("reading, edges, pairs", [
    # the published Definition 4: item1.step2 is the parent of item2.step1 and item3.step1
    # (Figure 8), whose pairs are the published simple process's 6, 4, 3, 1
    ("published", [["item1.step1", "item1.step2"], ["item1.step2", "item2.step1"], ["item1.step2", "item3.step1"]],
     {"1": 6, "2": 4, "3": 3, "4": 1}),
    # gisdsl's encoding: item1.step2 and item2.step1 are the parents of item3.step1 (an AND-join);
    # by hand, 7 ideals and 8, 6, 3, 1 pairs
    ("gisdsl", [["item1.step1", "item1.step2"], ["item1.step2", "item3.step1"], ["item2.step1", "item3.step1"]],
     {"1": 8, "2": 6, "3": 3, "4": 1}),
])
def test_a_hand_written_problem_file_reads_in_the_precedence_meaning_asked_for(reading, edges, pairs):
    graph = json.loads(run("graph", LISTING11, "--precedence", reading, "--json").output)
    assert graph["precedence"] == reading and sorted(graph["edges"]) == edges
    counted = json.loads(run("situations", LISTING11, "--nps", "1,2,3,4", "--precedence", reading,
                             "--json").output)
    assert counted["precedence"] == reading and counted["pairs"] == pairs
    assert f"precedence read as {reading}" in run("graph", LISTING11, "--precedence", reading).output


def test_a_problem_file_reads_in_gisdsl_s_meaning_unless_told_otherwise():
    assert json.loads(run("graph", LISTING11, "--json").output)["precedence"] == "gisdsl"
    assert json.loads(run("situations", LISTING11, "--count-only", "--json").output)["precedence"] == "gisdsl"


@pytest.mark.parametrize("command", ["graph", "situations"])
def test_precedence_on_a_site_is_refused_with_exit_code_2(site, command):
    result = CliRunner().invoke(cli, [command, str(site), "--precedence", "published"])
    assert result.exit_code == 2 and "--precedence reads the precedence facts of a problem file" in result.output


def test_a_cycle_in_one_precedence_meaning_suggests_the_other(tmp_path):
    # published meaning: p.s1 is the parent of c1.s1 and c2.s1, and c2.s1 of c1.s1: no cycle;
    # read as gisdsl's, the first fact makes c1.s1 a parent of c2.s1: a cycle with the second
    path = tmp_path / "hand.pddl"
    path.write_text("(define (problem hand) (:domain gpp) (:init\n"
                    "  (process_step_precedence_type2 p s1 c1 s1 c2 s1)\n"
                    "  (process_step_precedence_type1 c2 s1 c1 s1)\n"
                    "  (process_step_todo p s1)) (:goal (process_step_done c1 s1)))\n")
    result = CliRunner().invoke(cli, ["graph", str(path)])
    assert result.exit_code == 2 and "cycle" in result.output and "--precedence published" in result.output
    assert run("graph", path, "--precedence", "published").exit_code == 0


PUBLISHED = ROOT / "examples" / "custom_grippers.gis"   # the published site
EXTENDED = ROOT / "examples" / "grippers_extended.gis"  # the richer 25-step one


@pytest.mark.parametrize("example", [PUBLISHED, EXTENDED], ids=["custom_grippers", "grippers_extended"])
def test_each_grippers_example_counts_equal_its_enumeration_and_its_problem_file_gives_its_graph(tmp_path, example):
    from gisdsl.check import load
    from gisdsl.situations.graph import process_graph, read_problem_graph, same_graph
    from gisdsl.situations.stepsets import exact_pairs, pair_counts

    site = load(example)
    graph = process_graph(site.scenario)
    data = json.loads(run("situations", example, "--count-only", "--json").output)
    assert data["pairs"]["12"] == len(list(exact_pairs(graph, 12)))
    assert data["pairs"] == {str(n): c for n, c in pair_counts(graph, [4, 6, 8, 10, 12]).items()}
    path = tmp_path / "main.pddl"
    path.write_text(compile_problem(site))
    assert same_graph(read_problem_graph(path), graph)


def test_the_published_site_has_190_exact_pairs_and_26666_published_ones_against_the_published_338():
    # the published study counts 141 + 101 + 55 + 27 + 14 = 338 pairs; its process graph
    # (Appendix A) is a figure only, so examples/custom_grippers.gis chooses one (docs/situations.md)
    exact = json.loads(run("situations", PUBLISHED, "--count-only", "--json").output)
    assert exact["pairs"] == {"4": 80, "6": 64, "8": 31, "10": 13, "12": 2}
    paper = json.loads(run("situations", PUBLISHED, "--count-only", "--method", "paper", "--json").output)
    assert paper["pairs"] == {"4": 18904, "6": 6560, "8": 1118, "10": 83, "12": 1}
    assert paper["published_start"] == "base.step1"


def test_the_published_pass_grows_167984_sub_graphs_on_the_extended_grippers():
    from gisdsl.check import load
    from gisdsl.situations.graph import process_graph
    from gisdsl.situations.stepsets import VIRTUAL_ROOT, paper_subgraphs, published_start

    graph = process_graph(load(EXTENDED).scenario)
    assert published_start(graph) == VIRTUAL_ROOT  # three start steps: base.step1 and the fingers' drilling
    assert len(paper_subgraphs(graph)) == 167_984


@pytest.mark.slow
def test_the_extended_grippers_problems_of_a_small_nps_parse_in_unified_planning(tmp_path):
    from unified_planning.io import PDDLReader

    out = tmp_path / "out"
    result = run("situations", EXTENDED, "--nps", "24", "--scenes", "2", "-o", out)
    assert result.exit_code == 0, result.output
    problems = sorted((out / "problems").glob("*.pddl"))
    assert len(problems) == 2 * json.loads(run("situations", EXTENDED, "--nps", "24", "--count-only",
                                                "--json").output)["pairs"]["24"]
    for path in problems[:2]:
        assert PDDLReader().parse_problem(str(out / "domain.pddl"), str(path)).goals


# ---- output paths that cannot be written, checked before the work ------------------------------

def test_graph_into_a_folder_that_does_not_exist_says_so_and_exits_2(site, tmp_path):
    target = tmp_path / "no" / "such" / "g.png"
    result = CliRunner().invoke(cli, ["graph", str(site), "-o", str(target)])
    assert result.exit_code == 2, result.output
    assert f"cannot write {target}" in result.output and "does not exist" in result.output
    assert "hint:" in result.output and not target.parent.exists()


@pytest.mark.parametrize("command, extra", [("graph", ["-o", "{file}/g.dot"]),
                                            ("situations", ["--nps", "12", "--scenes", "1", "-o", "{file}/out"])])
def test_an_output_path_under_a_file_is_refused_before_any_work(site, tmp_path, command, extra):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    args = [a.replace("{file}", str(blocker)) for a in extra]
    result = CliRunner().invoke(cli, [command, str(site), *args, "--json"])
    assert result.exit_code == 2, result.output
    message = json.loads(result.output)["diagnostics"][0]
    assert message["message"].startswith("cannot write ") and "is a file, not a folder" in message["message"]
    assert message["hint"]


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() == 0, reason="root writes into read-only folders")
def test_situations_into_a_read_only_folder_exit_2_without_writing(site, tmp_path):
    locked = tmp_path / "ro"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        result = CliRunner().invoke(cli, ["situations", str(site), "--nps", "12", "--scenes", "1",
                                          "-o", str(locked / "s")])
    finally:
        locked.chmod(0o755)
    assert result.exit_code == 2 and "cannot write" in result.output
    assert not (locked / "s").exists()


def test_a_folder_that_takes_no_new_files_is_refused(site, tmp_path, monkeypatch):
    import gisdsl.cli.output as command

    monkeypatch.setattr(command, "_cannot_create_in", lambda folder: "Read-only file system")
    result = CliRunner().invoke(cli, ["situations", str(site), "--nps", "12", "--scenes", "1",
                                      "-o", str(tmp_path / "s")])
    assert result.exit_code == 2
    assert f"cannot write {tmp_path / 's'}: {tmp_path}: read-only file system" in result.output
    assert not (tmp_path / "s").exists()


def test_situations_create_missing_output_folders(site, tmp_path):
    out = tmp_path / "build" / "deep" / "s"
    assert run("situations", site, "--nps", "12", "--scenes", "1", "-o", out).exit_code == 0
    assert (out / "manifest.json").is_file()


# ---- wording --------------------------------------------------------------------------------

def test_graph_counts_its_levels_as_it_lists_them_and_edges_agree_in_number(site, tmp_path):
    result = run("graph", site)
    listed = [line for line in result.output.splitlines() if line.startswith("  ")]
    assert listed[-1].startswith(f"  {len(listed) - 1}:")
    assert f"{len(listed)} levels (0 to {len(listed) - 1})" in result.output
    single = tmp_path / "one.pddl"
    single.write_text("(define (problem one) (:domain gpp) (:init (process_step_todo a s1) "
                      "(process_step_connect a s1 p) (process_step_connect a s2 p) "
                      "(process_step_precedence_type1 a s1 a s2)) (:goal (and (process_step_done a s2))))")
    assert "2 steps, 1 edge, 2 levels (0 to 1)" in run("graph", single).output


def test_compare_writes_the_empty_set_as_the_empty_set_sign(site):
    result = run("situations", site, "--nps", "4", "--compare", "--count-only")
    assert "D = ∅  F \\ D = {base.step1, " in result.output  # a missed pair
    assert "{∅}" not in result.output


def test_an_nps_larger_than_the_process_is_explained(site):
    result = run("situations", site, "--nps", "4,100", "--count-only")
    assert result.exit_code == 0
    assert "no pair has n_ps = 100: the process has only 12 steps" in result.output
    data = json.loads(run("situations", site, "--nps", "100", "--count-only", "--json").output)
    assert data["pairs"] == {"100": 0} and "only 12 steps" in data["note"]
    assert json.loads(run("situations", site, "--nps", "12", "--count-only", "--json").output)["note"] is None
