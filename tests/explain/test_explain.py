"""`gisdsl explain`: relaxed reachability of the grounded problem names the goal steps no plan
can do, with the first condition that never holds, in the site's words; on a solvable site
it finds nothing unreachable and says what the relaxation cannot see."""

from __future__ import annotations

import functools
import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gisdsl.check import load
from gisdsl.cli import cli
from gisdsl.emit.reader import read_problem
from gisdsl.explain import REACHABLE, explain_problem
from gisdsl.explain.relaxed import Reachability, relaxed_schemas
from gisdsl.emit.pddl import domain_model, problem_model

ROOT = Path(__file__).resolve().parents[2]
UNSOLVABLE = ROOT / "examples" / "unsolvable"
SOLVABLE = sorted((ROOT / "examples").glob("*.gis")) + sorted(
    (ROOT / "examples" / "floor").glob("*.gis")) + [ROOT / "examples" / "language" / "grippers.gis"]

# each deliberately unsolvable site: the step that carries the cause, and what the cause says
CAUSES = {
    "pose_taken": ("item1.step1", ["needs robot1", "at workbench1",
                                   "its one agent pose is taken by agv2, which never moves"]),
    "waits_for": ("item1.step1", ["at workbench1", "taken by agv2, which never moves"]),
    "fixed_item": ("item1.step1", ["needs item1 in the hand of robot1", "item1 to be moveable",
                                   "`item1` is `fixed` at pallet1.itempose1"]),
    "nowhere": ("item1.step1", ["needs item1 in the hand of robot1",
                                "item1 is in no pose (no `stored`, no `at`)"]),
    "stuck_agent": ("item1.step1", ["needs robot1 (who can hold screwdriver) at workbench1",
                                    "taken by human1, which never moves"]),
    "tool_nowhere": ("item1.step1", ["needs screwdriver in the hand of robot1",
                                     "screwdriver is in no pose"]),
    "out_of_reach": ("item1.step1", ["item1 is only ever on shelf1.itempose1",
                                     "which no agent pose reaches (`shelf1` has none)"]),
    # agent roles and reach (issue 18): the cause in the words of `reaches` and `does`
    "unreached_shelf": ("item1.step1", ["taking item1 needs arm1 at shelf1",
                                        "arm1 reaches only workbench1, not shelf1"]),
}


def test_explain_words_a_does_that_leaves_out_grasp_on_a_site_check_refuses():
    """`check` now refuses a connect whose one agent may not grasp (`may-not-do`); explain,
    given the parsed site, still says why in the words of `does`."""
    from gisdsl.check import Site
    from gisdsl.diagnostics import GisError

    with pytest.raises(GisError) as refused:
        load(ROOT / "tests" / "explain" / "fixtures" / "may_not_grasp.gis")
    assert [d.code for d in refused.value.diagnostics] == ["may-not-do"]
    scenario, kinds = refused.value.parsed
    for published in (False, True):
        found = explain_problem(Site.of(scenario, kinds, []), published=published)
        (root,) = found.roots
        assert root.step == "item1.step1"
        assert "taking item1 needs arm1 allowed to grasp" in root.message
        assert "the `does` of arm1 leaves it out" in root.message


def invoke(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_every_unsolvable_example_has_its_expected_cause_listed():
    assert {p.stem for p in UNSOLVABLE.glob("*.gis")} == set(CAUSES)


@pytest.mark.parametrize("gpp", ["floor", "published"])
@pytest.mark.parametrize("name", sorted(CAUSES))
def test_explain_names_the_step_and_the_cause_of_each_unsolvable_site(name, gpp):
    step, words = CAUSES[name]
    found = explain_problem(load(UNSOLVABLE / f"{name}.gis"), published=gpp == "published")
    assert not found.reachable
    (root,) = found.roots
    assert root.step == step
    for word in words:
        assert word in root.message


def test_steps_that_wait_for_an_unreachable_step_name_it_and_carry_no_cause_of_their_own():
    found = explain_problem(load(UNSOLVABLE / "waits_for.gis"))
    assert [c.message for c in found.causes][1:] == [
        "item1.step2 waits for item1.step1, which can never be done",
        "item2.step1 waits for item1.step2, which can never be done"]


@pytest.mark.parametrize("path", SOLVABLE, ids=lambda p: p.stem)
def test_on_every_solvable_example_nothing_is_unreachable(path):
    found = explain_problem(load(path))
    assert found.reachable and found.causes == ()
    assert found.lines()[1] == REACHABLE


@pytest.mark.parametrize("name", sorted(CAUSES))
def test_the_unsolvable_sites_are_unsolvable_for_a_real_planner(name):
    """The relaxation is sound: what it calls unreachable, kairos proves has no plan."""
    result = invoke("plan", str(UNSOLVABLE / f"{name}.gis"), "--timeout", "20", "--json")
    assert result.exit_code == 1
    assert json.loads(result.output)["result"]["status"] in ("unsolvable", "timeout")


def test_the_relaxation_reaches_every_fact_of_a_valid_plans_states():
    """Soundness on a solvable site: every action of a kairos plan fires in the relaxation,
    and each fact it makes true is reachable."""
    site = load(ROOT / "examples" / "product_a.gis")
    domain = domain_model(site)
    reach = Reachability(domain, problem_model(site))
    result = invoke("plan", str(ROOT / "examples" / "product_a.gis"), "--json")
    plan = json.loads(result.output)["result"]
    assert plan["status"] == "solved"
    for line in plan["plan"]:
        assert tuple(line["args"]) in reach.fired[line["name"]]
        action = domain.action(line["name"]).ground(line["args"])
        for when in ("start", "end"):
            assert all(reach.holds(f) for f in action.adds(when))


def test_a_durative_action_is_relaxed_to_its_start_and_end_with_no_deletes():
    site = load(ROOT / "examples" / "product_a.gis")
    navigate = next(s for s in relaxed_schemas(domain_model(site))
                    if s.name == "navigate")
    assert ("at", "?agent", "?to") in navigate.adds and ("free", "?from") in navigate.adds
    assert all(c[0] != "not" for c in navigate.conditions)
    assert ("free", "?to") in navigate.conditions


def test_explain_prints_each_cause_and_exits_zero():
    result = invoke("explain", str(UNSOLVABLE / "pose_taken.gis"))
    assert result.exit_code == 0
    assert result.output.splitlines() == [
        "pose_taken, the main problem (floor domain): 1 goal step, 0 reachable, 1 never",
        "  item1.step1 needs robot1 (who can hold item1) at workbench1; its one agent pose is "
        "taken by agv2, which never moves"]


def test_explain_json_lists_the_unreachable_steps_with_the_condition_in_pddl():
    result = invoke("explain", str(UNSOLVABLE / "pose_taken.gis"), "--json")
    data = json.loads(result.output)
    assert data["ok"] and not data["reachable"] and data["problem"] == "main"
    (cause,) = data["unreachable"]
    assert cause["step"] == "item1.step1" and cause["action"] == "connect"
    assert cause["condition"] == "(at robot1 workbench1_agentpose1)"
    assert data["sizes"]["ground_actions"] > 0


def test_explain_gives_the_same_bytes_for_the_same_input():
    args = ("explain", str(ROOT / "examples" / "custom_grippers.gis"), "--json")
    assert invoke(*args).output == invoke(*args).output


def test_a_situation_is_explained_on_the_problem_situations_writes_for_it(tmp_path):
    site_path = ROOT / "examples" / "custom_grippers.gis"
    written = invoke("situations", str(site_path), "--sample", "2", "--seed", "3", "-o",
                     str(tmp_path))
    assert written.exit_code == 0, written.output
    row = json.loads((tmp_path / "manifest.json").read_text())["situations"][0]
    from gisdsl.explain.situation import find_situation

    site = load(site_path)
    found = find_situation(site, row["id"], 250, 3)
    model = problem_model(site, found.scene, found.situation.done, found.situation.todo)
    assert model.state() == read_problem((tmp_path / row["problem"]).read_text()).state()
    result = invoke("explain", str(site_path), "--situation", row["id"], "--seed", "3", "--json")
    data = json.loads(result.output)
    assert data["problem"] == row["id"] and data["reachable"]
    assert data["goals"] == row["todo"]


@pytest.mark.parametrize("situation, words", [
    ("s0-n04-abc", "is not a situation id"),
    ("s000-n04-000000000000", "the site has no situation"),
    ("s300-n04-000000000000", "is not among the 250 scenes"),
])
def test_a_situation_id_that_names_none_is_bad_input(situation, words):
    result = invoke("explain", str(ROOT / "examples" / "product_a.gis"), "--situation", situation)
    assert result.exit_code == 2
    assert words in result.output and "hint:" in result.output


def test_plan_explain_explains_after_the_planner_proves_no_plan():
    result = invoke("plan", str(UNSOLVABLE / "fixed_item.gis"), "--explain")
    assert result.exit_code == 1
    assert "unsolvable" in result.output
    assert "item1.step1 needs item1 in the hand of robot1" in result.output


def test_plan_explain_says_nothing_after_a_plan_is_found():
    result = invoke("plan", str(ROOT / "examples" / "product_a.gis"), "--explain", "--json")
    assert result.exit_code == 0
    assert json.loads(result.output)["explain"] is None


def test_plan_explain_needs_a_site_file():
    fixtures = ROOT / "tests" / "planners" / "fixtures"
    result = invoke("plan", "--domain", str(fixtures / "gpp-domain.pddl"), "--problem",
                    str(fixtures / "gpp-small.pddl"), "--explain")
    assert result.exit_code == 2 and "--explain needs FILE.gis" in result.output


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rank=st.integers(min_value=0))
def test_every_situation_of_the_published_grippers_has_every_goal_step_reachable(rank):
    """The grippers are solvable from every situation (the planners solve them): the
    relaxation, which only over-approximates, must find each goal step reachable."""
    site, situations, scenes = _grippers()
    (situation,) = situations.sample(1, rank)
    scene = scenes.scene(situation.scene, situation.done)
    found = explain_problem(site, scene, situation.done, situation.todo, situation.id)
    assert found.reachable, found.lines()


@functools.lru_cache(maxsize=1)
def _grippers():
    """The published grippers, their situations and their 250 scenes, drawn once."""
    from gisdsl.situations.graph import process_graph
    from gisdsl.situations.problems import SituationSet
    from gisdsl.situations.scenes import draw_scenes

    site = load(ROOT / "examples" / "custom_grippers.gis")
    situations = SituationSet(process_graph(site.scenario), [4, 6, 8, 10, 12], 250)
    return site, situations, draw_scenes(site, 250, 1)


@pytest.mark.parametrize("status, explained", [
    ("unsolvable", True), ("timeout", True), ("solved", False), ("memory", False),
    ("error", False), ("crashed", False), ("invalid", False)])
def test_plan_explains_after_unsolvable_and_timeout_only(status, explained):
    """The rule of `plan --explain`, on each status a run can end with (a real timeout is
    the machine's load, which no test may depend on)."""
    from gisdsl.cli.plan import _explained
    from gisdsl.planners.results import SolveResult

    result = SolveResult("kairos", status)
    found = _explained(str(UNSOLVABLE / "pose_taken.gis"), result, "floor")
    assert (found is not None) == explained
    if explained:
        assert found.roots[0].step == "item1.step1"
