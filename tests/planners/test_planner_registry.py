"""Backends come from the plugin hook; clashes and broken plugins are reported, not fatal."""

from __future__ import annotations

import pickle

import pytest

from gisdsl import hooks, planners, plugins
from gisdsl.planners import Backend, Capabilities, PlanTask, SolveResult, Status, run_task
from gisdsl.planners.command import CommandBackend
from planner_testkit import fake_command, read


class _Exploding(Backend):
    name = "exploding"

    def solve(self, domain_path, problem_path, timeout, seed, workdir, **kw):
        raise ZeroDivisionError("a bug in the backend")


class _Plugin:
    def __init__(self, *backends, fail: bool = False):
        self.backends = backends
        self.fail = fail

    @hooks.hookimpl
    def gisdsl_planner_backends(self, register):
        for b in self.backends:
            register(b)
        if self.fail:
            raise RuntimeError("plugin bug")


@pytest.fixture
def plugin():
    pm = plugins.plugin_manager()
    added = []

    def add(obj, name):
        pm.register(obj, name=name)
        added.append(obj)
        planners.reset()

    yield add
    for obj in added:
        pm.unregister(obj)
    planners.reset()


def test_the_builtin_backends_register_through_the_hook():
    found = planners.backends()
    assert {"kairos", "lpg", "aries"} <= set(found)
    assert found["aries"].capabilities.whole_durations
    assert not found["kairos"].capabilities.whole_durations and found["kairos"].capabilities.anytime


def test_a_plugin_adds_a_command_backend(plugin):
    plugin(_Plugin(CommandBackend("fakeplan", fake_command("good-plan"))), "test-plugin")
    assert "fakeplan" in planners.backends()
    result = run_task(PlanTask("fakeplan", read("gpp-domain.pddl"), read("gpp-tiny.pddl")))
    assert result.status is Status.SOLVED


def test_two_plugins_with_the_same_planner_name_clash_and_the_first_wins(plugin):
    first = CommandBackend("twin", ["a"])
    plugin(_Plugin(first), "plugin-one")
    plugin(_Plugin(CommandBackend("twin", ["b"])), "plugin-two")
    assert planners.backends()["twin"] is first
    [clash] = [d for d in planners.planner_problems() if d.code == "planner-clash"]
    assert "plugin-one" in clash.message and "plugin-two" in clash.message


def test_a_plugin_that_raises_is_reported_and_keeps_what_it_registered(plugin):
    plugin(_Plugin(CommandBackend("half", ["a"]), fail=True), "broken-plugin")
    assert "half" in planners.backends()
    [broken] = [d for d in planners.planner_problems() if d.code == "planner-broken"]
    assert "broken-plugin" in broken.message and "RuntimeError: plugin bug" in broken.message


def test_a_backend_that_raises_becomes_a_crashed_result(plugin):
    plugin(_Plugin(_Exploding()), "exploding-plugin")
    result = run_task(PlanTask("exploding", "d", "p"))
    assert result.status is Status.CRASHED
    assert "ZeroDivisionError: a bug in the backend" in result.message


def test_something_that_is_not_a_backend_is_refused(plugin):
    plugin(_Plugin(object()), "odd-plugin")
    assert any("without a name" in d.message for d in planners.planner_problems())


def test_unknown_planner_names_suggest_the_closest():
    with pytest.raises(planners.UnknownPlanner) as exc:
        planners.get_backend("lgp")
    assert exc.value.suggestion == "lpg"


def test_results_and_tasks_pickle_and_results_round_trip_through_json():
    task = PlanTask("kairos", "d", "p", timeout=3, seed=2, memory_mb=100)
    assert pickle.loads(pickle.dumps(task)) == task
    result = SolveResult("kairos", Status.TIMEOUT, message="out of time", wall_time=3.2)
    assert pickle.loads(pickle.dumps(result)) == result
    assert SolveResult.from_json(result.as_json()) == result
    assert result.as_json()["status"] == "timeout"
    assert result.makespan is None and result.n_actions == 0


def test_capabilities_describe_what_a_backend_can_plan_with():
    info = planners.get_backend("aries").describe()
    assert info["capabilities"] == Capabilities(whole_durations=True, anytime=False,
                                                numeric_fluents=False).as_json()
    assert info["available"] is True and info["version"]


def test_lpg_reads_at_most_eight_arguments_and_so_gets_partial_joins():
    from gisdsl.planners import get_backend

    caps = get_backend("lpg").capabilities
    assert caps.max_arguments == 8 and caps.max_join == 3
    assert get_backend("kairos").capabilities.max_join is None


class _Incomplete:
    """Has a name and a solve, and nothing else of the interface."""

    name = "incomplete"

    def solve(self, *args, **kwargs):
        raise AssertionError("never called: it is not admitted")


class _OddCapabilities(Backend):
    name = "odd-capabilities"
    capabilities = {"anytime": True}

    def solve(self, *args, **kwargs):
        raise AssertionError("never called: it is not admitted")


def test_a_backend_without_every_member_of_the_interface_is_refused_by_name(plugin):
    plugin(_Plugin(_Incomplete(), _OddCapabilities()), "half-plugin")
    found = planners.backends()
    assert "incomplete" not in found and "odd-capabilities" not in found
    messages = [d.message for d in planners.planner_problems() if d.code == "planner-broken"]
    assert any("`incomplete` without capabilities, description, cpu_clock, version, "
               "available, describe" in m for m in messages)
    assert any("`odd-capabilities` whose capabilities are a dict" in m for m in messages)


def test_a_plugin_planner_named_like_a_built_in_one_loses_to_it(plugin):
    plugin(_Plugin(CommandBackend("kairos", ["not-kairos"])), "impostor")
    assert type(planners.backends()["kairos"]).__name__ == "KairosBackend"
    [clash] = [d for d in planners.planner_problems() if d.code == "planner-clash"]
    assert "impostor" in clash.message and "keeping the one from `builtin`" in clash.message


def test_admitting_a_backend_asks_no_program_for_its_version(plugin):
    class Slow(CommandBackend):
        @property
        def version(self):
            raise AssertionError("the version was asked for at registration")

    plugin(_Plugin(Slow("slow", ["x"])), "slow-plugin")
    assert "slow" in planners.backends()
