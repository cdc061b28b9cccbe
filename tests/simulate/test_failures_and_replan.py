"""Draws of the execution model, failed forms per family (docs/language.md, "What a failed
action leaves behind"), and the state reached as a problem again."""

from __future__ import annotations

import math
import random

from gisdsl.emit.printer import print_problem
from gisdsl.emit.reader import read_problem
from gisdsl.model import Execution, FailureRate, Noise
from gisdsl.planners.plans import parse_plan
from gisdsl.simulate.dispatch import dispatch
from gisdsl.simulate.failures import Draw, draw, draws
from gisdsl.simulate.replan import process_order, remaining_goal, state_problem
from gisdsl.simulate.state import GroundAction, State, inconsistencies

# robot1 brings the base to the assembly and connects it
CONNECT_BASE = parse_plan("""
0.000: (navigate robot1 workbench1_agentpose1 pallet2_agentpose1) [10.000]
10.001: (grasp robot1 pallet2_agentpose1 base pallet2_itempose1 robot1_thingpose1 nothing) [1.000]
11.002: (navigate robot1 pallet2_agentpose1 workbench2_agentpose1) [10.000]
21.003: (connect robot1 workbench2_agentpose1 base step1 robot1_thingpose1 workbench2_itempose1 nothing) [1.000]
22.004: (update_type1 base step1 profile_big1 step1) [0.100]
""").actions


def _execute(site, actions, draws_):
    state = site.state()
    ground = [site.grounder(a) for a in actions]
    return state, dispatch(state, actions, ground, site.order(actions), draws_, 0.0)


def test_a_failed_connect_leaves_the_item_in_the_hand_moveable_and_its_step_todo(grippers):
    state, out = _execute(grippers, CONNECT_BASE[:4], [Draw()] * 3 + [Draw(fails=True)])
    assert out.failed and [a.failed for a in out.executed] == [False] * 3 + [True]
    assert ("at", "base", "robot1_thingpose1") in state.facts
    assert ("thing_moveable", "base") in state.facts
    assert ("process_step_todo", "base", "step1") in state.facts
    assert ("process_step_done", "base", "step1") not in state.facts
    assert ("not_acting", "robot1") in state.facts
    assert inconsistencies(state, grippers.site) == []


def test_a_connect_that_works_joins_the_item_and_activates_the_next_steps(grippers):
    state, out = _execute(grippers, CONNECT_BASE, [Draw()] * 5)
    assert out.complete
    assert ("at", "base", "workbench2_itempose1") in state.facts
    assert ("process_step_todo", "profile_big1", "step1") in state.facts
    assert inconsistencies(state, grippers.site) == []


def test_the_state_reached_prints_as_a_problem_that_reads_back_to_it(grippers):
    state, _ = _execute(grippers, CONNECT_BASE, [Draw()] * 5)
    goal = remaining_goal(state, [s.key for s in grippers.scenario.steps],
                          process_order(grippers.scenario))
    problem = state_problem(grippers.problem, state, goal, "again", "the state reached")
    back = read_problem(print_problem(problem))
    assert State.from_problem(back) == state
    assert ("base", "step1") not in {g.args for g in back.goal}
    assert len(back.goal) == len(grippers.scenario.steps) - 1


def test_a_horizon_keeps_the_next_steps_in_process_order(grippers):
    state, _ = _execute(grippers, CONNECT_BASE, [Draw()] * 5)
    keys = [s.key for s in grippers.scenario.steps]
    order = process_order(grippers.scenario)
    assert remaining_goal(state, keys, order, horizon=2) == (("profile_big1", "step1"),
                                                             ("profile_big2", "step1"))
    # every step comes after its parents
    place = {k: n for n, k in enumerate(order)}
    assert all(place[p] < place[s.key] for s in grippers.scenario.steps for p in s.parent_keys)


def test_a_collaboration_lasts_as_long_as_its_slower_agent_and_fails_by_the_likelier(grippers):
    collab = GroundAction("collaborate", ("robot1", "human1"), "collaborate", ("robot1", "human1"))
    execution = Execution(noise=(Noise("robot1", "lognormal", 0.5),
                                 Noise("human1", "lognormal", 0.5)),
                          failures=(FailureRate("collaborate", 0.3, ("human1",)),
                                    FailureRate("collaborate", 0.1)))
    rng = random.Random(5)
    z1, z2, u = rng.gauss(0, 1), rng.gauss(0, 1), rng.random()
    d = draw(random.Random(5), collab, execution, grippers.scenario)
    assert abs(d.factor - max(math.exp(0.5 * z1), math.exp(0.5 * z2))) < 1e-12
    assert d.fails == (u < 0.3)


def test_bookkeeping_never_fails_and_is_never_noisy(grippers):
    update = GroundAction("update_type1", ("base", "step1", "corner1", "step1"), "update")
    execution = Execution(noise=(Noise("robot", "lognormal", 2.0),),
                          failures=(FailureRate("update_type1", 0.99),))
    assert all(d == Draw() for d in draws(random.Random(1), [update] * 50, execution,
                                          grippers.scenario))


def test_a_normal_factor_is_always_above_zero(grippers):
    grasp = GroundAction("grasp", ("robot1",), "grasp", ("robot1",))
    execution = Execution(noise=(Noise("robot", "normal", 0.5),))
    factors = [d.factor for d in draws(random.Random(3), [grasp] * 5000, execution,
                                       grippers.scenario)]
    assert min(factors) > 0 and abs(sum(factors) / len(factors) - 1) < 0.05


def test_the_same_seed_draws_the_same_and_another_seed_does_not(grippers):
    grasp = GroundAction("grasp", ("human1",), "grasp", ("human1",))
    execution = Execution(noise=(Noise("human", "lognormal", 0.3),),
                          failures=(FailureRate("grasp", 0.2),))
    one, two, other = (draws(random.Random(s), [grasp] * 20, execution, grippers.scenario)
                       for s in (11, 11, 12))
    assert one == two and one != other
