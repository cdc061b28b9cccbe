"""The portfolio: its members at once under one deadline, each in its own form; the best
valid plan wins, and a member that fails is reported, never fatal.

The orchestration tests run the portfolio with a test double for its members' runs
(`run_member`); the real planners (kairos, LPG, Aries, and the study planners) run in the
tests at the end."""

from __future__ import annotations

import json
import os
import threading
from pathlib import Path

import attrs
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from gisdsl.check import load
from gisdsl.cli import cli
from gisdsl.planners import PlanTask, get_backend, run_task
from gisdsl.planners.forms import Form, compile_for, member_domains, member_texts
from gisdsl.planners.plans import FoundPlan, Plan, PlanAction
from gisdsl.planners.portfolio import (PORTFOLIO, PortfolioBackend, candidates, default_members,
                                       improvement_log, winner)
from gisdsl.planners.results import SolveResult, Status

ROOT = Path(__file__).resolve().parents[2]
GRIPPERS = ROOT / "examples" / "custom_grippers.gis"
PRODUCT_A = ROOT / "examples" / "product_a.gis"
MEMBERS = ("kairos", "lpg", "aries")


def plan_of(makespan: float) -> Plan:
    return Plan((PlanAction(0.0, "navigate", ("r1", "a", "b"), makespan),))


def solved(planner: str, *found: tuple[float, float, bool]) -> SolveResult:
    """A member's result as run_task gives it: its judged stream, the best valid plan."""
    plans = tuple(FoundPlan(plan_of(m), t, v, v) for t, m, v in found)
    valid = [f for f in plans if f.valid]
    best = valid[-1] if valid else None
    return SolveResult(planner, Status.SOLVED if best else Status.INVALID,
                       plan=best.plan if best else plans[-1].plan, plans=plans,
                       val_ok=bool(best), validator="VAL", anytime=True)


def portfolio_of(results: dict[str, SolveResult | Exception], members=MEMBERS) -> SolveResult:
    """The portfolio's result when its members' runs give `results` (the test double)."""
    def run_member(task: PlanTask) -> SolveResult:
        outcome = results[task.planner]
        if isinstance(outcome, Exception):
            raise outcome
        return outcome

    site = load(str(PRODUCT_A))
    pddl = compile_for(site, PortfolioBackend.capabilities)
    task = PlanTask(PORTFOLIO, pddl.domain, pddl.problem, timeout=5, members=members)
    return PortfolioBackend().run(task, run_member)


def test_the_shortest_valid_plan_of_any_member_wins_and_says_who_found_it_and_when():
    result = portfolio_of({"kairos": solved("kairos", (0.1, 56.0, True), (0.9, 35.0, True)),
                           "lpg": solved("lpg", (0.5, 40.0, True), (1.5, 34.0, True)),
                           "aries": solved("aries", (2.0, 45.0, True))})
    assert result.status is Status.SOLVED and result.makespan == 34.0
    assert "lpg found the best plan at" in result.message
    assert [m.planner for m in result.members] == list(MEMBERS)


def test_a_shorter_plan_that_the_judges_reject_never_wins():
    result = portfolio_of({"kairos": solved("kairos", (0.1, 56.0, True)),
                           "lpg": solved("lpg", (0.2, 20.0, False)),
                           "aries": solved("aries", (0.3, 50.0, True))})
    assert result.makespan == 50.0 and result.message.startswith("aries found")
    rejected = [c for c in candidates(result) if c.planner == "lpg"]
    assert rejected and rejected[0].valid is False  # still listed among the candidates


def test_a_member_that_crashes_times_out_or_raises_is_reported_and_the_portfolio_goes_on():
    result = portfolio_of({"kairos": solved("kairos", (0.4, 60.0, True)),
                           "lpg": SolveResult("lpg", Status.CRASHED, message="SIGSEGV"),
                           "aries": RuntimeError("the member's code broke")})
    assert result.status is Status.SOLVED and result.makespan == 60.0
    statuses = {m.planner: m.status for m in result.members}
    assert statuses == {"kairos": Status.SOLVED, "lpg": Status.CRASHED, "aries": Status.CRASHED}
    assert "lpg crashed (SIGSEGV)" in result.message and "RuntimeError" in result.message


def test_an_unknown_member_is_reported_as_unavailable_without_running_it():
    result = portfolio_of({"kairos": solved("kairos", (0.4, 60.0, True))},
                          members=("kairos", "no_such_planner"))
    assert result.solved
    missing = result.members[1]
    assert missing.status is Status.UNAVAILABLE and "no_such_planner" in missing.message


def test_without_a_valid_plan_the_portfolio_ends_as_the_member_that_came_closest():
    result = portfolio_of({"kairos": SolveResult("kairos", Status.TIMEOUT),
                           "lpg": solved("lpg", (0.2, 20.0, False)),
                           "aries": SolveResult("aries", Status.CRASHED)})
    assert result.status is Status.INVALID and result.makespan == 20.0
    assert result.message.startswith("no valid plan from 3 planners")


def test_the_improvement_log_starts_with_the_first_valid_plan_and_only_gets_shorter():
    result = portfolio_of({"kairos": solved("kairos", (0.1, 56.0, True), (3.0, 34.0, True)),
                           "lpg": solved("lpg", (0.5, 40.0, True), (0.7, 38.0, False)),
                           "aries": solved("aries", (2.0, 45.0, True))})
    log = improvement_log(result)
    assert [(c.planner, c.makespan) for c in log] == [("kairos", 56.0), ("lpg", 40.0),
                                                      ("kairos", 34.0)]
    assert [f.makespan for f in result.plans] == [56.0, 40.0, 34.0]  # the portfolio's stream


found_plans = st.lists(st.tuples(st.floats(0, 10, allow_nan=False),
                                 st.sampled_from([30.0, 31.0, 32.0]), st.booleans()),
                       min_size=1, max_size=4)


@settings(max_examples=60, deadline=None)
@given(st.lists(found_plans, min_size=3, max_size=3), st.permutations(range(3)))
def test_the_winner_is_the_same_whatever_order_the_members_are_listed_in(streams, order):
    results = [solved(name, *sorted(stream)) for name, stream in zip(MEMBERS, streams)]
    shuffled = [results[i] for i in order]
    best, again = winner(results), winner(shuffled)
    assert (best is None) == (again is None)
    if best is not None:
        assert again.planner == best.planner
        assert best.makespan == min(r.makespan for r in results if r.solved)


def test_a_members_form_is_exactly_what_the_compiler_writes_for_that_planner():
    site = load(str(GRIPPERS))
    lpg = get_backend("lpg").capabilities
    reference = compile_for(site, PortfolioBackend.capabilities)
    domains = dict(member_domains(site, [lpg, get_backend("kairos").capabilities]))
    assert list(domains) == [Form(max_join=3)]  # kairos reads the reference form
    pddl, note = member_texts(lpg, reference.domain, reference.problem, domains)
    direct = compile_for(site, lpg)
    assert note is None
    assert (pddl.domain, pddl.problem) == (direct.domain, direct.problem)


def test_a_member_of_whole_durations_gets_the_scale_and_hand_written_pddl_the_reference_form():
    site = load(str(GRIPPERS))
    reference = compile_for(site, PortfolioBackend.capabilities)
    aries, _ = member_texts(get_backend("aries").capabilities, reference.domain,
                            reference.problem, {})
    assert aries.form.time_scale == compile_for(site, get_backend("aries").capabilities
                                                ).form.time_scale
    lpg, note = member_texts(get_backend("lpg").capabilities, reference.domain,
                             reference.problem, {})
    assert lpg.domain == reference.domain and "reference form" in note


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two cores to leave one out")
def test_jobs_binds_every_members_thread_to_that_many_cores():
    seen = {}

    def run_member(task):
        seen[task.planner] = (threading.current_thread().name, os.sched_getaffinity(0))
        return SolveResult(task.planner, Status.TIMEOUT)

    site = load(str(PRODUCT_A))
    pddl = compile_for(site, PortfolioBackend.capabilities)
    PortfolioBackend().run(PlanTask(PORTFOLIO, pddl.domain, pddl.problem, members=MEMBERS,
                                    jobs=1), run_member)
    assert set(seen) == set(MEMBERS)
    assert all(len(cores) == 1 and name.startswith("gisdsl-portfolio")
               for name, cores in seen.values())
    assert len(os.sched_getaffinity(0)) >= 2  # the caller's own binding is left as it was


def test_the_default_members_are_the_available_single_planners():
    members = default_members()
    assert PORTFOLIO not in members and set(MEMBERS) <= set(members)
    assert "aries" not in default_members(numeric_fluents=True)  # it plans without fluents


def test_plan_refuses_an_unknown_member_or_a_portfolio_inside_a_portfolio_as_bad_input():
    for members, said in (("kairos,lpgg", "did you mean `lpg`"),
                          ("kairos,portfolio", "cannot be a member of itself")):
        result = CliRunner().invoke(cli, ["plan", str(PRODUCT_A), "--planners", members])
        assert result.exit_code == 2 and said in result.output
    result = CliRunner().invoke(cli, ["plan", str(PRODUCT_A), "--planners", "kairos",
                                      "--planner", "lpg"])
    assert result.exit_code == 2 and "--planner portfolio" in result.output
    result = CliRunner().invoke(cli, ["plan", str(PRODUCT_A), "--jobs", "2"])
    assert result.exit_code == 2 and "kairos alone runs on one" in result.output


def test_validate_all_leaves_the_portfolio_out_and_a_portfolio_run_carries_its_member_domains():
    from gisdsl.campaign.sites import choose_planners, prepare

    chosen, left_out = choose_planners(["all"], with_left_out=True)
    assert PORTFOLIO not in chosen and PORTFOLIO in dict(left_out)
    campaign = prepare(load(str(GRIPPERS)), planners=(PORTFOLIO, "kairos"), sample=1,
                       nps=(4,), scenes=2, timeout=1, seed=1)
    tasks = {key.planner: task for key, task in campaign.tasks()}
    resolved = "portfolio:" + "+".join(default_members())
    assert [Form(*f) for f, _ in tasks[resolved].domains] == [Form(max_join=3)]
    assert tasks["kairos"].domains == ()


def test_the_simulator_plans_with_the_portfolio_on_its_members_domains():
    from gisdsl.simulate.run import prepare

    prepared = prepare(load(str(GRIPPERS)), PORTFOLIO)
    assert [Form(*f) for f, _ in prepared.domains] == [Form(max_join=3)]


def test_the_portfolios_improvement_log_keeps_each_plans_own_verdicts():
    """What a campaign stores per plan (found_plan): VAL's verdict and the floor check's
    as the member's run judged them, not one in the other's place."""
    member = solved("kairos", (0.5, 40, True))
    member = attrs.evolve(member, plans=(attrs.evolve(member.plans[0], val_ok=True,
                                                      floor_ok=False, valid=False),
                                         FoundPlan(plan_of(30), 0.9, True, True, True)))
    result = portfolio_of({"kairos": member}, members=("kairos",))
    assert [(f.valid, f.val_ok, f.floor_ok) for f in result.plans] == [(True, True, True)]
    assert result.plans[0].time >= 0.9


def test_portfolio_colon_names_its_members_as_one_planner_name():
    backend = get_backend("portfolio:lpg+kairos+lpg")
    assert backend.name == "portfolio:lpg+kairos" and backend.members == ("lpg", "kairos")
    assert backend.available() == (True, "members: lpg, kairos")
    assert list(backend.member_capabilities()) == ["lpg", "kairos"]
    assert get_backend(PORTFOLIO).members == ()


@pytest.mark.parametrize("command", [["plan", str(PRODUCT_A), "--planner"],
                                     ["validate", str(PRODUCT_A), "--planners"],
                                     ["simulate", str(PRODUCT_A), "--planners"]])
@pytest.mark.parametrize("name, said", [("portfolio:kairos+lpgg", "did you mean `lpg`"),
                                        ("portfolio:kairos+portfolio", "member of a portfolio"),
                                        ("portfolio:", "name its members after the colon")])
def test_every_command_refuses_a_portfolio_of_bad_members_as_bad_input(command, name, said,
                                                                       tmp_path):
    result = CliRunner().invoke(cli, [*command, name, "--json"] + (
        ["--db", str(tmp_path / "r.sqlite")] if command[0] != "plan" else []))
    assert result.exit_code == 2, result.output
    assert said in json.loads(result.output)["diagnostics"][0]["message"]


def test_a_campaign_stores_and_hashes_the_portfolio_as_the_members_it_runs_here(monkeypatch):
    """Two machines with other planners installed run other portfolios: other ids; a
    campaign without the portfolio keeps its id."""
    from gisdsl.campaign.sites import prepare
    from gisdsl.planners import portfolio

    site = load(str(GRIPPERS))
    options = dict(sample=1, nps=(4,), scenes=2, timeout=1, seed=1)
    here = prepare(site, planners=(PORTFOLIO,), **options)
    named = prepare(site, planners=("portfolio:" + "+".join(default_members()),), **options)
    assert here.config.planners == named.config.planners and here.id == named.id
    assert here.config.planners == ("portfolio:" + "+".join(default_members()),)
    kairos = prepare(site, planners=("kairos",), **options)
    monkeypatch.setattr(portfolio, "default_members", lambda numeric_fluents=False: ["kairos"])
    elsewhere = prepare(site, planners=(PORTFOLIO,), **options)
    assert elsewhere.config.planners == ("portfolio:kairos",) and elsewhere.id != here.id
    assert prepare(site, planners=("kairos",), **options).id == kairos.id


def test_a_simulation_stores_and_hashes_the_portfolio_as_the_members_it_runs_here():
    from gisdsl.simulate.campaign import SimulationConfig, prepare_simulation

    site = load(str(PRODUCT_A))
    here = prepare_simulation(site, SimulationConfig(("kairos", PORTFOLIO)))
    named = "portfolio:" + "+".join(default_members())
    assert here.config.planners == ("kairos", named)
    assert here.id == prepare_simulation(site, SimulationConfig(("kairos", named))).id
    assert "--planners kairos," + named in " ".join(here.config.argv())


def test_a_portfolios_members_decide_the_forms_its_campaign_and_simulator_tasks_carry():
    from gisdsl.campaign.sites import prepare
    from gisdsl.simulate.run import prepare as prepare_simulator

    site = load(str(GRIPPERS))
    campaign = prepare(site, planners=("portfolio:kairos+lpg", "portfolio:kairos+aries"),
                       sample=1, nps=(4,), scenes=2, timeout=1, seed=1)
    tasks = {key.planner: task for key, task in campaign.tasks()}
    assert [Form(*f) for f, _ in tasks["portfolio:kairos+lpg"].domains] == [Form(max_join=3)]
    assert tasks["portfolio:kairos+aries"].domains == ()  # Aries: the reference, scaled
    assert [Form(*f) for f, _ in prepare_simulator(site, "portfolio:kairos+lpg").domains] \
        == [Form(max_join=3)]
    assert prepare_simulator(site, "portfolio:kairos+aries").domains == ()


# ---- the real planners ------------------------------------------------------------------

@pytest.mark.slow
def test_a_real_portfolio_named_by_its_members_runs_only_them_in_plan_and_validate(tmp_path):
    result = CliRunner().invoke(cli, ["plan", str(PRODUCT_A), "--planner",
                                      "portfolio:kairos+aries", "--timeout", "5", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["result"]["planner"] == "portfolio:kairos+aries"
    assert [m["planner"] for m in data["members"]] == ["kairos", "aries"]
    db = tmp_path / "r.sqlite"
    result = CliRunner().invoke(cli, ["validate", str(PRODUCT_A), "--planners",
                                      "kairos,portfolio:kairos+aries", "--nps", "1",
                                      "--sample", "2", "--timeout", "5", "--db", str(db), "--quiet",
                                      "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert "--planners kairos,portfolio:kairos+aries" in data["resume"]
    listed = json.loads(CliRunner().invoke(cli, ["results", str(db), "--json"]).output)
    assert listed["campaigns"][0]["config"]["planners"] == ["kairos", "portfolio:kairos+aries"]
    runs = json.loads(CliRunner().invoke(cli, ["results", str(db), "--campaign",
                                               data["campaign"], "--json"]).output)["runs"]
    assert sorted({r["planner"] for r in runs}) == ["kairos", "portfolio:kairos+aries"]



@pytest.mark.slow
def test_a_real_portfolio_of_kairos_lpg_and_aries_returns_a_valid_plan_and_lists_each_member():
    result = CliRunner().invoke(cli, ["plan", str(PRODUCT_A), "--planners", "kairos,lpg,aries",
                                      "--timeout", "5", "--jobs", "2", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["result"]["status"] == "solved" and data["result"]["val_ok"] is True
    assert [m["planner"] for m in data["members"]] == list(MEMBERS)
    assert data["winner"]["planner"] in MEMBERS
    assert data["winner"]["makespan"] == pytest.approx(data["result"]["makespan"])
    kairos = [c for c in data["candidates"] if c["planner"] == "kairos"]
    assert kairos and all(c["valid"] and c["floor_ok"] for c in kairos)
    best = min(c["makespan"] for c in data["candidates"] if c["valid"])
    assert data["result"]["makespan"] == pytest.approx(best)


@pytest.mark.slow
def test_a_real_portfolio_of_lpg_and_kairos_on_the_published_site_keeps_the_better_plan():
    """LPG-td plans the published site on its own form (partial joins, the narrow split;
    issue 19): both members solve it, and the winner is the shortest valid plan of the two,
    as the printed log and members say."""
    result = CliRunner().invoke(cli, ["plan", str(GRIPPERS), "--planners", "lpg,kairos",
                                      "--timeout", "10"])
    assert result.exit_code == 0, result.output
    assert "best plan: " in result.output and "improvements: first makespan" in result.output
    rows = {line.split()[0]: line.split() for line in result.output.splitlines()
            if line.strip().startswith(("lpg ", "kairos "))}
    assert rows["lpg"][1] == rows["kairos"][1] == "solved", result.output
    data = json.loads(CliRunner().invoke(cli, ["plan", str(GRIPPERS), "--planners",
                                               "lpg,kairos", "--timeout", "10",
                                               "--json"]).output)
    valid = [c for c in data["candidates"] if c["valid"]]
    assert data["winner"]["makespan"] == min(c["makespan"] for c in valid)
    assert {m["planner"]: m["status"] for m in data["members"]} == {"lpg": "solved",
                                                                    "kairos": "solved"}


@pytest.mark.slow
def test_kairos_anytime_alone_prints_its_first_makespan_and_what_came_after():
    result = CliRunner().invoke(cli, ["plan", str(PRODUCT_A), "--anytime", "--timeout", "3"])
    assert result.exit_code == 0, result.output
    line = next(x for x in result.output.splitlines() if x.startswith("anytime: "))
    assert "first makespan" in line
    assert "improvement" in line or "no better plan before the deadline" in line


@pytest.mark.slow
def test_a_portfolio_with_the_study_planners_takes_the_best_of_them(study_planner):
    for name in ("popf", "tfd"):
        study_planner(name)
    site = load(str(PRODUCT_A))
    pddl = compile_for(site, PortfolioBackend.capabilities)
    task = PlanTask(PORTFOLIO, pddl.domain, pddl.problem, timeout=5, jobs=2,
                    members=("kairos", "popf", "tfd"),
                    families=tuple(sorted(site.families.items())))
    result = run_task(task)
    assert result.solved, result.message
    assert {m.planner for m in result.members} == {"kairos", "popf", "tfd"}
    valid = [m.makespan for m in result.members if m.solved]
    assert result.makespan == pytest.approx(min(valid))
