"""Times of a trace are the dispatcher's, to the digit: an action's end is the instant the
dispatcher ended it, so whatever starts at that instant (the agent's next action, the first
action of a re-plan) starts after it, as at one instant ends come before starts."""

from __future__ import annotations

from gisdsl.planners.plans import PlanAction
from gisdsl.simulate.replay import replay
from gisdsl.simulate.trace import ExecutedAction, Trace

NAV = ("robot1", "workbench1_agentpose1", "pallet2_agentpose1")


def test_an_actions_end_is_the_instant_the_dispatcher_ended_it():
    # 122.021 + 10.0 is 132.02100000000002 in floating point; the dispatcher said 132.021
    action = ExecutedAction("navigate", NAV, ("robot1",), 3, 122.021, 10.0, 122.021, 10.0)
    assert action.end == 132.021


def test_a_replan_that_starts_when_a_failed_navigate_ends_replays_without_overlap(grippers):
    failed = ExecutedAction("navigate", NAV, ("robot1",), 3, 122.021, 10.0, 122.021, 10.0,
                            failed=True)
    again = ExecutedAction("navigate", NAV, ("robot1",), 4, 132.021, 10.0, 132.021, 10.0)
    ground = [grippers.grounder(PlanAction(a.start, a.name, a.args, a.duration))
              for a in (failed, again)]
    state = grippers.state()
    state.facts |= {("navigate_allowed", "robot1")}
    assert replay(state, [failed, again], ground) == []
    trace = Trace(True, "completed", (failed, again), (), 1)
    assert trace.executed_makespan == 142.021
