"""The shared plan parser reads what real planners print, and nothing makes it raise
anything but its own error."""

from __future__ import annotations

import pickle

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gisdsl.planners.plans import Plan, PlanAction, PlanParseError, parse_plan, parse_plans

KAIROS_ANYTIME = """\
; cost = 57.01
; makespan = 57.012
0.000: (grasp robot1 toolsbench1_agentpose1 screwdriver toolsbench1_toolpose1 robot1_thingpose1 nothing) [1.000]
1.001: (navigate robot1 toolsbench1_agentpose1 workbench1_agentpose2) [10.000]
; better plan 2
; cost = 46.01
0.000: (grasp human1 pallet1_agentpose1 base pallet1_itempose1 human1_thingpose1 nothing) [1.000]
"""

LPG_PLAN_FILE = """
; Version LPG-td-1.4
; Seed 1
; Time 0.55
; MetricValue 17.00

1.0005:   (NAVIGATE ROBOT1 TOOLSBENCH1_AGENTPOSE1 WORKBENCH1_AGENTPOSE1) [10.0000])
0.0002:   (GRASP ROBOT1 TOOLSBENCH1_AGENTPOSE1 SCREWDRIVER TOOLSBENCH1_TOOLPOSE1 ROBOT1_THINGPOSE1 NOTHING) [1.0000])
12.0010:   (UPDATE_TYPE1 BASE STEP1 PART1 STEP1) [0.1000])
"""

LPG_STDOUT = """\
Plan computed:
   Time: (ACTION) [action Duration; action Cost]
 0.0000: (grasp robot1 toolsbench1_agentpose1 screwdriver toolsbench1_toolpose1 robot1_thingpose1 nothing) [D:1.00; C:1.00]
 1.0000: (navigate robot1 toolsbench1_agentpose1 workbench1_agentpose1) [D:10.00; C:1.00]

Solution number: 1
Total time:      0.33
"""

ARIES_STDOUT = """\
0 Solving with depth 0
  [0.000s] Populated
# nodes: 224
************* SOLUTION FOUND **************

  0.0: (grasp robot1 pallet1_agentpose1 base pallet1_itempose1 robot1_thingpose1 nothing) [10.0]
 10.1: (navigate robot1 pallet1_agentpose1 workbench1_agentpose1) [100.0]

PLAN FOUND   (SOLVED_SATISFICING)
"""


def test_an_anytime_output_holds_several_plans_and_the_last_is_the_best():
    plans = parse_plans(KAIROS_ANYTIME)
    assert [len(p) for p in plans] == [2, 1]
    assert parse_plan(KAIROS_ANYTIME) == plans[-1]
    assert plans[0].actions[1] == PlanAction(1.001, "navigate", ("robot1", "toolsbench1_agentpose1",
                                                                  "workbench1_agentpose2"), 10.0)


def test_lpg_plan_files_with_an_extra_parenthesis_and_upper_case_are_read_and_sorted():
    plan = parse_plan(LPG_PLAN_FILE)
    assert [a.name for a in plan.actions] == ["grasp", "navigate", "update_type1"]
    assert plan.actions[0].args[-1] == "nothing"
    assert plan.actions[0].duration == 1.0
    assert plan.makespan == pytest.approx(12.101)
    assert (plan.n_actions, plan.n_updates) == (3, 1)  # QoI 3: every action of the plan


# LPG-td's plan for a step with four parents in the --max-join 3 form (tiny site: one robot,
# items a-e on one workbench, e.s5 after a.s1, b.s1, c.s1 and d.s1).
LPG_PARTIAL_JOIN_PLAN = """
; Version LPG-td-1.4
; MetricValue 7.00

0.0002:   (MANIPULATE ROBOT1 W_AGENTPOSE1 A W_ITEMPOSE1 S1 NOTHING ROBOT1_THINGPOSE1) [1.0000])
1.0005:   (MANIPULATE ROBOT1 W_AGENTPOSE1 B W_ITEMPOSE2 S1 NOTHING ROBOT1_THINGPOSE1) [1.0000])
2.0008:   (MANIPULATE ROBOT1 W_AGENTPOSE1 C W_ITEMPOSE3 S1 NOTHING ROBOT1_THINGPOSE1) [1.0000])
3.0010:   (MANIPULATE ROBOT1 W_AGENTPOSE1 D W_ITEMPOSE4 S1 NOTHING ROBOT1_THINGPOSE1) [1.0000])
3.0010:   (JOIN_TYPE3 A S1 B S1 C S1 E S5-JOIN1) [0.1000])
4.0012:   (UPDATE_TYPE2 D S1 E S5-JOIN1 E S5) [0.1000])
4.0015:   (MANIPULATE ROBOT1 W_AGENTPOSE1 E W_ITEMPOSE5 S5 NOTHING ROBOT1_THINGPOSE1) [1.0000])
"""
# The same schedule in the reference form: one update_type4 where LPG had a join and an update.
REFERENCE_PLAN = """
0.000: (manipulate robot1 w_agentpose1 a w_itempose1 s1 nothing robot1_thingpose1) [1.000]
1.001: (manipulate robot1 w_agentpose1 b w_itempose2 s1 nothing robot1_thingpose1) [1.000]
2.002: (manipulate robot1 w_agentpose1 c w_itempose3 s1 nothing robot1_thingpose1) [1.000]
3.003: (manipulate robot1 w_agentpose1 d w_itempose4 s1 nothing robot1_thingpose1) [1.000]
4.004: (update_type4 a s1 b s1 c s1 d s1 e s5) [0.100]
4.105: (manipulate robot1 w_agentpose1 e w_itempose5 s5 nothing robot1_thingpose1) [1.000]
"""


def test_qoi_3_counts_every_action_of_the_plan_as_the_published_domain_has_it():
    reference = parse_plan(REFERENCE_PLAN)
    assert (reference.n_actions, reference.n_updates, reference.n_joins) == (6, 1, 0)
    joined = parse_plan(LPG_PARTIAL_JOIN_PLAN)
    assert len(joined) == 7
    assert (joined.n_actions, joined.n_updates, joined.n_joins) == (6, 1, 1)
    assert [a.is_update for a in joined.actions].count(True) == 2  # both are activations


def test_a_derived_action_that_starts_like_an_activation_is_an_agents_action():
    plan = parse_plan("0: (update_typed robot1 p1 a pose s1 nothing hand) [1]\n"
                      "1: (join_types robot1 p1 a pose s2 nothing hand) [1]\n")
    assert (plan.n_actions, plan.n_updates, plan.n_joins) == (2, 0, 0)
    assert not any(a.is_update for a in plan.actions)


def test_lpg_stdout_with_duration_and_cost_brackets_is_read():
    plan = parse_plan(LPG_STDOUT)
    assert [a.duration for a in plan.actions] == [1.0, 10.0]


def test_aries_output_with_statistics_around_the_plan_is_read():
    plan = parse_plan(ARIES_STDOUT)
    assert [a.start for a in plan.actions] == [0.0, 10.1]
    assert plan.makespan == pytest.approx(110.1)


def test_comments_after_a_step_and_a_missing_colon_are_accepted():
    plan = parse_plan("0.5 (a x) [2] ; why\n3: (b) [1.5]\n")
    assert plan.actions == (PlanAction(0.5, "a", ("x",), 2.0), PlanAction(3, "b", (), 1.5))


def test_an_output_without_plan_lines_has_no_plan():
    assert parse_plan("Welcome\n%%% garbage\nno plan found\n") is None
    assert parse_plans("") == []


def test_a_broken_plan_line_is_a_parse_error_with_its_line_number():
    with pytest.raises(PlanParseError, match="line 2"):
        parse_plan("; header\n0.000: (grasp robot1 [1.0]\n")


def test_to_text_writes_six_decimals_for_val():
    plan = Plan((PlanAction(1.0005, "navigate", ("r", "a", "b"), 10),))
    assert plan.to_text() == "1.000500: (navigate r a b) [10.000000]\n"


def test_a_scaled_plan_turns_back_to_the_units_of_the_problem():
    plan = parse_plan(ARIES_STDOUT).scaled(1 / 10)
    assert [(a.start, a.duration) for a in plan.actions] == [(0.0, 1.0), (1.01, 10.0)]


def test_plans_pickle_and_round_trip_through_json():
    plan = parse_plan(LPG_PLAN_FILE)
    assert pickle.loads(pickle.dumps(plan)) == plan
    assert Plan.from_json(plan.as_json()) == plan


# ----------------------------------------------------------------------------- fuzzing

_LETTERS = "abcdefghijklmnopqrstuvwxyz"
names = st.builds(lambda head, rest: head + rest, st.sampled_from(_LETTERS),
                  st.text(alphabet=_LETTERS + "0123456789_-", max_size=12))
times = st.integers(0, 10**9).map(lambda n: n / 10**6)
actions = st.builds(PlanAction, start=times, name=names, args=st.lists(names, max_size=6).map(tuple),
                    duration=st.one_of(st.none(), times))


@settings(max_examples=150, deadline=None)
@given(st.lists(actions, max_size=12))
def test_to_text_and_parse_round_trip(action_list):
    plan = Plan(tuple(action_list))
    back = parse_plan(plan.to_text())
    if not action_list:
        assert back is None
    else:
        assert back == plan


line_parts = st.sampled_from(["0.5", ":", "(", ")", "[", "]", "; c", "D:", " ", "x", "1e308",
                              "1e999", "-", ".", "nan", "\t", "\n", "])", "GRASP", "\x00", "é"])


@settings(max_examples=300, deadline=None)
@given(st.one_of(st.text(max_size=200), st.lists(line_parts, max_size=40).map("".join)))
def test_the_parser_never_raises_anything_but_its_own_error(text):
    try:
        plans = parse_plans(text)
    except PlanParseError:
        return
    for plan in plans:
        assert all(a.name for a in plan.actions)
        plan.to_text()
