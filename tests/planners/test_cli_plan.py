"""`gisdsl plan` and `gisdsl planners` from the command line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.cli import cli
from gisdsl.planners.gantt import action_family, agents_of, draw_gantt
from gisdsl.planners.plans import PlanAction, parse_plan
from planner_testkit import FIXTURES, fake_command, read, toml_entry

ROOT = Path(__file__).resolve().parents[2]
DOMAIN = str(FIXTURES / "gpp-domain.pddl")


def invoke(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_plan_solves_hand_written_pddl_and_prints_a_table_with_the_agent():
    result = invoke("plan", "--domain", DOMAIN, "--problem", str(FIXTURES / "gpp-small.pddl"))
    assert result.exit_code == 0, result.output
    assert "solved" in result.output and "valid (VAL)" in result.output
    lines = [line for line in result.output.splitlines() if "navigate" in line]
    assert lines and all(("robot1" in line or "human1" in line) for line in lines)
    update = next(line for line in result.output.splitlines() if "update_type2" in line)
    assert "robot1" not in update.split("update_type2")[0]  # no agent for an activation


def test_plan_as_json_has_the_result_and_writes_the_plan_and_the_gantt_chart(tmp_path):
    out, chart = tmp_path / "plan.txt", tmp_path / "plan.png"
    result = invoke("plan", "--domain", DOMAIN, "--problem", str(FIXTURES / "gpp-pair.pddl"),
                    "--seed", "4", "--json", "-o", str(out), "--gantt", str(chart))
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["ok"] is True and data["result"]["status"] == "solved"
    assert data["result"]["seed"] == 4 and data["result"]["val_ok"] is True
    assert parse_plan(out.read_text()).n_actions == data["result"]["n_actions"]
    assert chart.read_bytes()[:4] == b"\x89PNG"


def test_an_unknown_planner_is_bad_input_with_a_suggestion():
    result = CliRunner().invoke(cli, ["plan", "--domain", DOMAIN, "--problem", DOMAIN,
                                      "--planner", "kairoz"])
    assert result.exit_code == 2
    assert "did you mean `kairos`" in result.output


def test_a_missing_file_is_bad_input():
    result = CliRunner().invoke(cli, ["plan", "no-such-site.gis"])
    assert result.exit_code == 2 and "does not exist" in result.output
    result = CliRunner().invoke(cli, ["plan", "--domain", DOMAIN, "--problem", "nope.pddl"])
    assert result.exit_code == 2 and "nope.pddl" in result.output


def test_a_planner_failure_is_a_result_with_exit_code_one(planners_toml):
    planners_toml(toml_entry("crasher", fake_command("crash")))
    result = CliRunner().invoke(cli, ["plan", "--domain", DOMAIN, "--problem",
                                      str(FIXTURES / "gpp-tiny.pddl"), "--planner", "crasher",
                                      "--json"])
    assert result.exit_code == 1
    assert json.loads(result.output)["result"]["status"] == "crashed"


def test_planners_lists_every_backend_with_availability_version_and_capabilities(planners_toml):
    planners_toml(toml_entry("optic", ["optic-not-here", "{domain}", "{problem}"]))
    data = json.loads(invoke("planners", "--json").output)
    by_name = {p["name"]: p for p in data["planners"]}
    assert data["default"] == "kairos"
    assert by_name["kairos"]["available"] and by_name["kairos"]["version"]
    assert by_name["aries"]["capabilities"]["whole_durations"] is True
    assert by_name["optic"]["available"] is False
    assert "not on PATH" in by_name["optic"]["reason"]
    text = invoke("planners").output
    assert "optic" in text and "aries" in text and "whole-number" in text


def test_plan_compiles_the_product_a_example():
    pytest.importorskip("gisdsl.emit.pddl")
    site = ROOT / "examples" / "product_a.gis"
    if not site.is_file():
        pytest.skip("examples/product_a.gis is not written yet")
    result = invoke("plan", str(site), "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["result"]["val_ok"] is True


def test_gantt_lanes_are_agents_and_activations_have_none():
    collab = PlanAction(0, "lift_together", tuple(f"a{k}" for k in range(11)), 2)
    assert action_family(collab) == "collaborate" and agents_of(collab, "collaborate") == ("a0", "a1")
    screw = PlanAction(0, "screw", ("human1", "p", "item", "pose", "step1", "tool", "hand"), 3)
    assert action_family(screw) == "manipulate" and agents_of(screw, "manipulate") == ("human1",)
    update = PlanAction(0, "update_type1", ("i", "s", "j", "t"), 0.1)
    assert action_family(update) == "update" and agents_of(update, "update") == ()


def test_a_gantt_chart_is_drawn_headless_for_a_plan_with_derived_actions(tmp_path):
    plan = parse_plan(read("gpp-tiny.plan") + "12.003: (screw robot1 workbench1_agentpose1 base "
                      "workbench1_itempose1 step2 nothing robot1_thingpose1) [3.0]\n"
                      "12.003: (update_type1 base step1 base step2) [0.1]\n")
    path = draw_gantt(plan, tmp_path / "chart.svg", families={"screw": "manipulate"})
    assert "<svg" in path.read_text()[:500]
