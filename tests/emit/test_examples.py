"""The shipped examples compile, unified-planning reads their PDDL, and kairos plans product_a."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.cli import cli

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
BIN = Path(sys.executable).parent


@pytest.mark.parametrize("example", ["product_a", "custom_grippers", "grippers_extended"])
def test_each_example_compiles_to_pddl_that_unified_planning_reads(tmp_path, example):
    from unified_planning.io import PDDLReader

    result = CliRunner().invoke(cli, ["compile", str(EXAMPLES / f"{example}.gis"),
                                      "-o", str(tmp_path), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["ok"] and Path(data["domain"]).is_file()
    problem = PDDLReader().parse_problem(data["domain"], data["problem"])
    assert len(problem.goals) >= 1 and problem.name


def test_compile_writes_into_build_scenario_by_default(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(cli, ["compile", str(EXAMPLES / "product_a.gis")])
    assert result.exit_code == 0, result.output
    assert (tmp_path / "build" / "product_a" / "domain.pddl").is_file()
    assert (tmp_path / "build" / "product_a" / "problem.pddl").is_file()


def test_compiling_twice_gives_byte_identical_files(tmp_path):
    for out in ("a", "b"):
        assert CliRunner().invoke(cli, ["compile", str(EXAMPLES / "grippers_extended.gis"), "-o",
                                        str(tmp_path / out), "--time-scale", "10"]).exit_code == 0
    for name in ("domain.pddl", "problem.pddl"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()


def test_compile_of_a_missing_file_exits_2_without_a_traceback(tmp_path):
    result = CliRunner().invoke(cli, ["compile", str(tmp_path / "nope.gis")])
    assert result.exit_code == 2
    assert "Traceback" not in result.output


def test_kairos_finds_a_plan_for_product_a(tmp_path):
    assert CliRunner().invoke(cli, ["compile", str(EXAMPLES / "product_a.gis"),
                                    "-o", str(tmp_path)]).exit_code == 0
    run = subprocess.run([str(BIN / "kairos"), "domain.pddl", "problem.pddl", "--timeout", "20",
                          "--no-anytime", "--threads", "1", "--seed", "1"],
                         cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stderr
    assert "(connect " in run.stdout and "(manipulate " in run.stdout


def test_compile_into_a_folder_that_cannot_be_made_exits_2_and_names_the_path(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("not a folder")
    result = CliRunner().invoke(cli, ["compile", str(EXAMPLES / "product_a.gis"),
                                      "-o", str(blocker / "out")])
    assert result.exit_code == 2
    assert "cannot write" in result.output and "a-file is a file, not a folder" in result.output
    assert "Traceback" not in result.output and "internal error" not in result.output


def _compiled(tmp_path, example: str) -> tuple[str, str]:
    result = CliRunner().invoke(cli, ["compile", str(EXAMPLES / f"{example}.gis"), "-o", str(tmp_path), "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    return Path(data["domain"]).read_text(), Path(data["problem"]).read_text()


def _action(domain: str, name: str) -> str:
    """The text of one durative action, up to the blank line after it."""
    start = domain.index(f"(:durative-action {name}\n")
    return domain[start:domain.index("\n\n", start)]


def test_the_custom_grippers_example_keeps_every_published_fact(tmp_path):
    """Listings 8-10, equations 2-3 and section 3.2.2 of the publication, in gisdsl's names
    (workbench11 = workbench1_agentpose1, workbench2_thingpose1 = workbench2_itempose1)."""
    from gisdsl.check import load
    from gisdsl.emit.scene import allowed_thingposes

    scenario = load(EXAMPLES / "custom_grippers.gis").scenario
    assert {(a.name, a.kind, a.hands) for a in scenario.agents} == {("robot1", "robot", 1), ("human1", "human", 1)}
    items = {t.name for t in scenario.things if t.kind == "item"}
    assert items == {"base", "profile_big1", "profile_big2", *(f"corner{k}" for k in range(1, 5)),
                     *(f"connector{k}" for k in range(1, 5))}
    assert {t.name for t in scenario.things if t.kind == "tool"} == {"tool_for_human", "tool_for_robot"}
    assert {b.name for b in scenario.benches} >= {"workbench1", "workbench2", "pallet1", "pallet2",
                                                   "toolsbench1", "itembench1", "itembench2"}
    # equation 3: connectors only on item bench 1, corners only on item bench 2, four poses each
    thing = {t.name: t for t in scenario.things}
    for k in range(1, 5):
        assert allowed_thingposes(scenario, thing[f"connector{k}"]) == tuple(f"itembench1_itempose{j}" for j in range(1, 5))
        assert allowed_thingposes(scenario, thing[f"corner{k}"]) == tuple(f"itembench2_itempose{j}" for j in range(1, 5))
    domain, problem = _compiled(tmp_path, "custom_grippers")
    for fact in ("(at workbench1_itempose1 workbench1_agentpose1)",      # Listing 9, line 3
                 "(thing_moveable base)", "(thing_placeable tool_for_human toolsbench1_agentpose1)",
                 "(thing_for_agent base robot1)", "(thing_for_agent corner1 human1)",
                 "(process_step_connect base step1 workbench2_itempose1)",
                 "(process_step_precedence_type1 base step1 profile_big1 step1)",
                 "(process_step_precedence_type1 base step1 profile_big2 step1)",
                 "(at robot1 workbench1_agentpose1)", "(at nothing robot1_thingpose1)",
                 "(at base pallet2_itempose1)", "(process_step_todo base step1)",
                 "(process_step_done profile_big1 step1)", "(process_step_done profile_big2 step1)",
                 "(process_step_done corner1 step1)"):
        assert fact in problem, fact
    assert "(thing_for_agent base human1)" not in problem
    assert problem.count("(process_step_todo ") == 1  # base.step1 is the one start step
    # base.step1 is followed directly by the two big profiles, and by nothing else
    from gisdsl.situations.graph import process_graph

    assert list(process_graph(scenario).successors(("base", "step1"))) == [("profile_big1", "step1"),
                                                                        ("profile_big2", "step1")]
    # section 3.2.2: a derived action is its family with only the name and predicate replaced
    assert _action(domain, "screw") == _action(domain, "manipulate").replace("manipulate", "screw")


@pytest.mark.parametrize("example", ["custom_grippers",
                                     pytest.param("grippers_extended", marks=pytest.mark.slow)])
def test_kairos_solves_the_main_problem_of_each_grippers_example_with_a_plan_val_accepts(example):
    result = CliRunner().invoke(cli, ["plan", str(EXAMPLES / f"{example}.gis"), "--planner", "kairos",
                                      "--timeout", "60", "--json"])
    data = json.loads(result.output)
    assert data["result"]["status"] == "solved", data["result"].get("message")
    assert data["result"]["val_ok"] is True
