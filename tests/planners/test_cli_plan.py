"""`gisdsl plan` and `gisdsl planners` from the command line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.cli import cli
from gisdsl.planners.gantt import action_family, draw_gantt
from gisdsl.vocabulary import family_of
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
    planners_toml(toml_entry("optic-local", ["optic-not-here", "{domain}", "{problem}"]))
    data = json.loads(invoke("planners", "--json").output)
    by_name = {p["name"]: p for p in data["planners"]}
    assert data["default"] == "kairos"
    assert by_name["kairos"]["available"] and by_name["kairos"]["version"]
    assert by_name["aries"]["capabilities"]["whole_durations"] is True
    assert by_name["optic-local"]["available"] is False
    assert "not on PATH" in by_name["optic-local"]["reason"]
    text = invoke("planners").output
    assert "optic" in text and "aries" in text and "whole-number" in text


def test_plan_compiles_the_product_a_example():
    site = ROOT / "examples" / "product_a.gis"
    result = invoke("plan", str(site), "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["result"]["val_ok"] is True


def agents(action: PlanAction) -> tuple[str, ...]:
    return family_of(action.name, arity=len(action.args)).agents(action.args)


def test_gantt_lanes_are_agents_and_activations_have_none():
    collab = PlanAction(0, "lift_together", tuple(f"a{k}" for k in range(11)), 2)
    assert action_family(collab) == "collaborate" and agents(collab) == ("a0", "a1")
    screw = PlanAction(0, "screw", ("human1", "p", "item", "pose", "step1", "tool", "hand"), 3)
    assert action_family(screw) == "manipulate" and agents(screw) == ("human1",)
    update = PlanAction(0, "update_type1", ("i", "s", "j", "t"), 0.1)
    assert action_family(update) == "update" and agents(update) == ()


def test_a_plan_of_a_site_takes_each_action_s_family_from_the_site_not_from_its_shape():
    from gisdsl.check import load_text

    site = load_text((ROOT / "tests" / "parse" / "fixtures" / "good" / "small_site.gis").read_text()
                     + "action lift from collaborate\n", "site.gis")
    assert site.families["tighten"] == "manipulate" and site.families["lift"] == "collaborate"
    eleven = tuple(f"a{k}" for k in range(11))
    assert action_family(PlanAction(0, "tighten", eleven, 1), site.families) == "manipulate"
    assert action_family(PlanAction(0, "lift", eleven[:7], 1), site.families) == "collaborate"
    assert action_family(PlanAction(0, "tighten", eleven, 1)) == "collaborate"  # no site: shape


def test_a_gantt_chart_is_drawn_headless_for_a_plan_with_derived_actions(tmp_path):
    plan = parse_plan(read("gpp-tiny.plan") + "12.003: (screw robot1 workbench1_agentpose1 base "
                      "workbench1_itempose1 step2 nothing robot1_thingpose1) [3.0]\n"
                      "12.003: (update_type1 base step1 base step2) [0.1]\n")
    path = draw_gantt(plan, tmp_path / "chart.svg", families={"screw": "manipulate"})
    assert "<svg" in path.read_text()[:500]


def _bad_outputs(tmp_path):
    a_file = tmp_path / "a-file.txt"
    a_file.write_text("")
    cases = [("--gantt", str(a_file / "x.png"), "is a file, not a folder"),
             ("--gantt", str(tmp_path / "chart.txt"), ".png, .svg or .pdf"),
             ("--gantt", str(tmp_path / "chart.jpg"), ".png, .svg or .pdf")]
    if Path("/proc").is_dir():
        cases.append(("-o", "/proc/x.txt", "does not take new files"))
    return cases


def test_an_output_path_that_cannot_be_written_is_bad_input_before_planning(tmp_path, planners_toml):
    marker = tmp_path / "planned"
    planners_toml(toml_entry("marker", fake_command("plan-file", str(marker))))
    for option, path, reason in _bad_outputs(tmp_path):
        result = CliRunner().invoke(cli, ["plan", "--domain", DOMAIN, "--problem",
                                          str(FIXTURES / "gpp-tiny.pddl"), "--planner", "marker",
                                          option, path])
        assert result.exit_code == 2, (option, path, result.output)
        assert f"cannot write {path}" in result.output and reason in result.output
        assert "hint:" in result.output and "internal error" not in result.output
        assert not marker.exists()  # the planner never ran


def test_a_missing_output_folder_is_created_when_its_parent_may_be_written(tmp_path):
    out, chart = tmp_path / "new" / "plan.txt", tmp_path / "new" / "deeper" / "plan.svg"
    result = invoke("plan", "--domain", DOMAIN, "--problem", str(FIXTURES / "gpp-tiny.pddl"),
                    "-o", str(out), "--gantt", str(chart))
    assert result.exit_code == 0, result.output
    assert out.is_file() and "<svg" in chart.read_text()[:500]


def test_a_domain_without_a_problem_says_that_the_problem_is_missing_and_vice_versa():
    result = CliRunner().invoke(cli, ["plan", "--domain", DOMAIN])
    assert result.exit_code == 2 and "--problem is missing" in result.output
    result = CliRunner().invoke(cli, ["plan", "--problem", str(FIXTURES / "gpp-tiny.pddl")])
    assert result.exit_code == 2 and "--domain is missing" in result.output


def test_a_file_that_is_not_a_pddl_domain_or_problem_is_bad_input_with_its_location(tmp_path):
    tiny = str(FIXTURES / "gpp-tiny.pddl")
    result = CliRunner().invoke(cli, ["plan", "--domain", tiny, "--problem", tiny])
    assert result.exit_code == 2
    assert f"{tiny}:2:1: this is a PDDL problem, not a domain" in result.output
    notes = tmp_path / "notes.txt"
    notes.write_text("; a comment\n\n  hello world\n")
    result = CliRunner().invoke(cli, ["plan", "--domain", DOMAIN, "--problem", str(notes)])
    assert result.exit_code == 2
    assert f"{notes}:3:3: not a PDDL problem" in result.output and "`hello`" in result.output


def test_the_gantt_chart_of_a_site_is_titled_with_the_scenario_name_and_title(tmp_path, monkeypatch):
    import gisdsl.planners.gantt as gantt

    titles = []
    monkeypatch.setattr(gantt, "draw_gantt", lambda plan, path, title=None, families=None:
                        titles.append(title) or Path(path))
    site = ROOT / "examples" / "product_a.gis"
    result = invoke("plan", str(site), "--gantt", str(tmp_path / "cell.png"))
    assert result.exit_code == 0, result.output
    assert titles and titles[0].startswith("product_a - Product A")
    assert "cell" not in titles[0] and "kairos, makespan" in titles[0]


def test_activation_labels_that_would_overlap_are_staggered_and_the_fourth_is_left_out():
    from gisdsl.planners.gantt import LABEL_LEVELS, place_label

    rows = [[] for _ in range(LABEL_LEVELS)]
    assert place_label(rows, 10.0, 5.0) == 0
    assert place_label(rows, 12.0, 5.0) == 1   # would overlap the first
    assert place_label(rows, 13.0, 5.0) == 2   # overlaps both
    assert place_label(rows, 14.0, 1.0) is None  # no room on any row
    assert place_label(rows, 16.0, 5.0) == 0   # clear of the first


def test_plan_under_the_cpu_clock_reports_the_cpu_time_and_its_clock():
    result = invoke("plan", "--domain", DOMAIN, "--problem", str(FIXTURES / "gpp-small.pddl"),
                    "--clock", "cpu", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)["result"]
    assert data["clock"] == "cpu" and data["cpu_time"] is not None and data["cpu_time"] >= 0
    wall = invoke("plan", "--domain", DOMAIN, "--problem", str(FIXTURES / "gpp-small.pddl"))
    assert "(CPU " in wall.output.splitlines()[0]


def test_a_fake_planner_that_burns_past_its_cpu_limit_times_out_by_the_cpu_clock(planners_toml):
    planners_toml(toml_entry("burner", fake_command("burn", "60")))
    result = invoke("plan", "--domain", DOMAIN, "--problem", str(FIXTURES / "gpp-tiny.pddl"),
                    "--planner", "burner", "--clock", "cpu", "--timeout", "0.5", "--json")
    assert result.exit_code == 1
    data = json.loads(result.output)["result"]
    assert data["status"] == "timeout" and data["message"].startswith("CPU limit reached")
    assert data["cpu_time"] >= 0.5


def test_anytime_needs_the_wall_clock_and_memory_is_mib_in_plan_and_validate():
    result = invoke("plan", "--domain", DOMAIN, "--problem", str(FIXTURES / "gpp-small.pddl"),
                    "--clock", "cpu", "--anytime")
    assert result.exit_code == 2 and "--clock wall" in result.output
    for command in ("plan", "validate"):
        help_text = " ".join(invoke(command, "--help").output.split())
        assert "in MiB (1 MiB = 1,048,576 bytes)" in help_text and "--clock [wall|cpu]" in help_text


def test_a_planner_stopped_at_its_memory_limit_says_the_limit_and_json_gives_it(planners_toml):
    planners_toml(toml_entry("hog", fake_command("memory")))
    args = ("plan", "--domain", DOMAIN, "--problem", str(FIXTURES / "gpp-tiny.pddl"),
            "--planner", "hog", "--memory", "200")
    text = invoke(*args)
    assert text.exit_code == 1 and "memory after" in text.output
    assert "(limit 200 MiB)" in text.output
    data = json.loads(invoke(*args, "--json").output)["result"]
    assert data["status"] == "memory" and data["memory_mb"] == 200
