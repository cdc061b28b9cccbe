"""Invariants of the dispatcher on kairos' real plan of the published site, under any noise
and any failures (hypothesis draws a factor and a failure flag per action)."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gisdsl.planners.plans import PlanAction
from gisdsl.simulate.dispatch import dispatch
from gisdsl.simulate.failures import Draw
from gisdsl.simulate.replay import replay
from gisdsl.simulate.state import inconsistencies

N_ACTIONS = 200  # more than the plan has: hypothesis draws a list, the plan takes its head
draws_strategy = st.lists(
    st.builds(Draw, st.floats(0.2, 5.0, allow_nan=False),
              st.sampled_from([False] * 30 + [True])),
    min_size=N_ACTIONS, max_size=N_ACTIONS)
SETTINGS = settings(max_examples=25, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow, HealthCheck.data_too_large])


def _execute(site, plan, draws):
    actions = plan.actions
    ground = [site.grounder(a) for a in actions]
    state = site.state()
    out = dispatch(state, actions, ground, site.order(actions), draws[:len(actions)], 0.0)
    return state, out


def _ground(site, executed):
    return [site.grounder(PlanAction(a.start, a.name, a.args, a.duration)) for a in executed]


@SETTINGS
@given(draws=draws_strategy)
def test_every_executed_action_started_with_its_conditions_met_and_its_agents_free(
        grippers, grippers_plan, draws):
    _, out = _execute(grippers, grippers_plan, draws)
    assert replay(grippers.state(), out.executed, _ground(grippers, out.executed)) == []


@SETTINGS
@given(draws=draws_strategy)
def test_the_state_a_run_stops_in_is_consistent(grippers, grippers_plan, draws):
    state, out = _execute(grippers, grippers_plan, draws)
    assert inconsistencies(state, grippers.site) == []
    assert not out.violations


@SETTINGS
@given(draws=draws_strategy)
def test_without_failures_every_action_runs_and_every_step_gets_done(grippers, grippers_plan,
                                                                     draws):
    draws = [Draw(d.factor) for d in draws]
    state, out = _execute(grippers, grippers_plan, draws)
    assert out.complete and len(out.executed) == len(grippers_plan.actions)
    assert state.done_steps() == {s.key for s in grippers.scenario.steps}


@SETTINGS
@given(draws=draws_strategy)
def test_a_failure_stops_the_plan_and_is_recorded(grippers, grippers_plan, draws):
    _, out = _execute(grippers, grippers_plan, draws)
    failed = [a for a in out.executed if a.failed]
    assert out.failed == bool(failed)
    if failed:
        first_end = min(a.end for a in failed)
        # nothing starts after the first failure showed
        assert all(a.start <= first_end for a in out.executed)
