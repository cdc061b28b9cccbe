"""Orchestration of a campaign with a stand-in site and planner: what is stored, skipped on
resume, and how failures are counted. The real planners are in test_real_campaign.py."""

from __future__ import annotations

import attrs
import pytest

from gisdsl.campaign.executors import LocalExecutor, Reply
from gisdsl.campaign.run import Campaign, CampaignConfig, RunKey, campaign_id, model_hash, \
    run_from_reply, run_seed
from gisdsl.campaign.store import Store

import fakes


@attrs.frozen
class Sit:
    id: str
    scene: int
    n_ps: int


class FakeSource:
    """Six situations over two n_ps; a problem is just its situation's id."""

    def __init__(self):
        self.written = []

    def situations(self):
        return [Sit(f"n{n}-s{s}", s, n) for n in (1, 2) for s in range(3)]

    def count(self):
        return 6

    def population(self):
        return 6

    def problem(self, situation, time_scale=None, max_join=None):
        self.written.append(situation.id)
        return f"problem {situation.id}"


def make_task(**kw):
    return fakes.FakeTask(**kw)


def campaign(planners=("p", "q"), **kw):
    return Campaign(FakeSource(), "domain", "main", CampaignConfig(planners, nps=(1, 2),
                    scenes=3, **kw), make_task, site="fake", path="fake.gis")


def test_every_situation_is_planned_by_every_planner_and_stored():
    c = campaign()
    with Store(":memory:") as store:
        stats = c.run(store, LocalExecutor(2), fakes.fake_solve)
        runs = store.runs(c.id)
    assert stats.ran == 12 and len(runs) == 12
    assert {r.key for r in runs} == {(f"n{n}-s{s}", p) for n in (1, 2) for s in range(3)
                                     for p in "pq"}
    assert all(r.status == "solved" and r.val_ok for r in runs if r.planner == "p")


def test_each_problem_is_written_once_for_all_planners():
    c = campaign()
    list(c.tasks())
    assert sorted(c.source.written) == sorted(s.id for s in c.source.situations())


def test_a_second_run_skips_what_is_stored_and_plans_the_rest(tmp_path):
    c = campaign()
    db = tmp_path / "r.sqlite"
    with Store(db) as store:
        store.open_campaign(c.info())
        first = list(c.tasks())[:5]
        for key, task in first:
            store.add(c.id, run_from_reply(key, Reply(fakes.fake_solve(task))))
    with Store(db) as store:
        stats = c.run(store, LocalExecutor(2), fakes.fake_solve)
        assert (stats.skipped, stats.ran) == (5, 7) and store.count(c.id) == 12


def test_an_exception_in_a_task_is_a_crashed_run_with_its_message():
    c = campaign(planners=("p", "boom"))
    with Store(":memory:") as store:
        c.run(store, LocalExecutor(2), fakes.fake_solve)
        runs = store.runs(c.id)
    boom = [r for r in runs if r.planner == "boom"]
    assert len(runs) == 12 and all(r.status == "crashed" for r in boom)
    assert "ValueError" in boom[0].message


def test_the_seed_of_a_run_comes_from_the_campaign_seed_and_the_situation():
    keys = [k for k, _ in campaign().tasks()]
    assert all(k.seed == run_seed(1, k.situation) for k in keys)
    assert run_seed(1, "a") == run_seed(1, "a") != run_seed(2, "a")
    assert len({k.seed for k in keys}) == 6


def test_a_changed_model_or_configuration_is_a_new_campaign():
    config = CampaignConfig(("p",))
    base = campaign_id(model_hash("d", "p"), config)
    assert base == campaign_id(model_hash("d", "p"), CampaignConfig(("p",)))
    assert base != campaign_id(model_hash("d2", "p"), config)
    assert base != campaign_id(model_hash("d", "p2"), config)
    assert base != campaign_id(model_hash("d", "p"), CampaignConfig(("p",), timeout=5))
    assert base != campaign_id(model_hash("d", "p"), CampaignConfig(("p",), sample=10))


def test_the_store_never_holds_a_run_twice(tmp_path):
    c = campaign()
    key, task = next(iter(c.tasks()))
    run = run_from_reply(key, Reply(fakes.fake_solve(task)))
    with Store(tmp_path / "r.sqlite") as store:
        store.open_campaign(c.info())
        assert store.add(c.id, run) and not store.add(c.id, run)
        assert store.count(c.id) == 1 and store.runs(c.id) == [run]


def test_a_campaign_is_found_by_a_prefix_of_its_id(tmp_path):
    c = campaign()
    with Store(tmp_path / "r.sqlite") as store:
        store.open_campaign(c.info())
        assert store.campaign(c.id[:6]).id == c.id and store.campaign("zz") is None
        assert store.campaigns()[0].population == 6


def test_quick_runs_are_held_back_and_handed_out_last_without_losing_one():
    from gisdsl.campaign.run import Tally, balanced
    from gisdsl.campaign.store import Run

    tally = Tally(100)
    tally.add(Run("x", 1, 0, "slow", 1, "solved", wall_time=10.0))
    tally.add(Run("y", 1, 0, "quick", 1, "solved", wall_time=0.1))
    keys = [RunKey(f"s{i}", 1, 0, p, 1) for i in range(10) for p in ("slow", "quick")]
    order = [k for k, _ in balanced(((k, None) for k in keys), tally, jobs=2)]
    assert sorted(order, key=keys.index) == keys
    assert [k.planner for k in order] == ["slow"] * 10 + ["quick"] * 10


def test_a_result_that_cannot_be_read_is_a_crashed_run_and_the_campaign_goes_on():
    c = campaign(planners=("p",))
    with Store(":memory:") as store:
        c.run(store, LocalExecutor(2), fakes.echo_task)
        runs = store.runs(c.id)
    assert len(runs) == 6 and {r.status for r in runs} == {"crashed"}
    assert "could not be read" in runs[0].message


def test_a_planner_with_its_own_form_of_the_pddl_gets_that_form_for_every_situation():
    from gisdsl.planners.forms import Form

    c = Campaign(FakeSource(), "domain", "main", CampaignConfig(("p", "q"), nps=(1, 2), scenes=3),
                 make_task, domains={(3, None): "joined domain", (3, 10): "joined scaled"},
                 forms={"q": Form(max_join=3, time_scale=10)})
    tasks = {key.planner: task for key, task in c.tasks() if key.situation == "n1-s0"}
    assert tasks["p"].domain == "domain" and tasks["p"].scaled_domain is None
    assert tasks["q"].domain == "joined domain" and tasks["q"].scaled_domain == "joined scaled"
    assert tasks["q"].time_scale == 10
