"""The simulator's state: read from the real emitted problem, changed by ground actions of
the real emitted domain, and checked for consistency."""

from __future__ import annotations

from gisdsl.planners.plans import PlanAction
from gisdsl.simulate.state import Literal, State, inconsistencies


def test_the_main_problem_of_the_published_site_is_a_consistent_state(grippers):
    state = grippers.state()
    assert ("at", "base", "pallet2_itempose1") in state.facts
    assert ("at", "robot1", "workbench1_agentpose1") in state.facts
    assert inconsistencies(state, grippers.site) == []


def test_effects_of_one_instant_delete_before_they_add():
    state = State([("p",)])
    state.apply([Literal(("p",), True), Literal(("p",), False), Literal(("q",), True)])
    assert state.facts == {("p",), ("q",)}


def test_a_grasp_grounds_to_the_domains_conditions_and_effects(grippers):
    g = grippers.grounder(PlanAction(10.001, "grasp", ("robot1", "pallet2_agentpose1", "base",
                                                       "pallet2_itempose1", "robot1_thingpose1",
                                                       "nothing"), 1.0))
    assert g.agents == ("robot1",) and g.family == "grasp"
    assert Literal(("at", "base", "pallet2_itempose1")) in g.at_start
    assert Literal(("at", "base", "pallet2_itempose1"), False) in g.start_effects
    assert Literal(("at", "base", "robot1_thingpose1")) in g.end_effects


def test_an_update_has_no_agent(grippers):
    g = grippers.grounder(PlanAction(22.0, "update_type1", ("base", "step1", "profile_big1",
                                                            "step1"), 0.1))
    assert g.agents == () and g.family == "update"


def test_a_thing_in_two_places_is_inconsistent(grippers):
    state = grippers.state()
    state.facts.add(("at", "base", "robot1_thingpose1"))
    found = inconsistencies(state, grippers.site)
    assert any("base is in 2 places" in line for line in found)
    assert any("hand robot1_thingpose1 holds 2 things" in line for line in found)


def test_an_agent_at_two_poses_is_inconsistent(grippers):
    state = grippers.state()
    state.facts.add(("at", "robot1", "pallet1_agentpose1"))
    found = inconsistencies(state, grippers.site)
    assert any(line.startswith("agent robot1 is at 2 agent poses") for line in found)
    assert any("pallet1_agentpose1 is free with 1 agents" in line for line in found)


def test_a_done_step_whose_parent_is_not_done_is_inconsistent(grippers):
    state = grippers.state()
    state.facts.add(("process_step_done", "profile_big1", "step1"))
    found = inconsistencies(state, grippers.site)
    assert any("profile_big1.step1 is done but its parent base.step1 is not" in line
               for line in found)


def test_a_connected_item_back_in_a_hand_is_inconsistent(grippers):
    state = grippers.state()
    state.facts -= {("at", "base", "pallet2_itempose1"), ("at", "nothing", "robot1_thingpose1")}
    state.facts |= {("process_step_done", "base", "step1"), ("at", "base", "robot1_thingpose1"),
                    ("at", "nothing", "pallet2_itempose1")}
    found = inconsistencies(state, grippers.site)
    assert any("base is connected (base.step1) but not on its target" in line for line in found)
    assert any("base is connected (base.step1) but still moveable" in line for line in found)


def test_a_state_with_a_part_left_under_the_assembly_breaks_the_floor(grippers):
    """The re-plan states are checked with the floor check's invariants: base connected at
    workbench2's item pose, and a profile still lying loose there."""
    state = grippers.state()
    state.facts -= {("at", "base", "pallet2_itempose1"), ("thing_moveable", "base"),
                    ("at", "nothing", "workbench2_itempose1")}
    state.facts |= {("at", "base", "workbench2_itempose1"),
                    ("process_step_done", "base", "step1")}
    profile = next(f for f in state.facts if f[0] == "at" and f[1] == "profile_big1")
    state.facts -= {profile}
    state.facts |= {("at", "profile_big1", "workbench2_itempose1"), ("at", "nothing", profile[2])}
    found = inconsistencies(state, grippers.site)
    assert any("profile_big1 lies loose on workbench2.itempose1, under or on the assembly "
               "of base" in line and "nothing is taken from under an assembly" in line
               for line in found), found


def test_a_state_with_two_loose_things_on_one_pose_breaks_the_floor(grippers):
    state = grippers.state()
    moved = next(f for f in state.facts if f[0] == "at" and f[1] == "profile_big2")
    state.facts -= {moved}
    state.facts |= {("at", "profile_big2", "pallet2_itempose1"), ("at", "nothing", moved[2])}
    assert any("lie loose on pallet2.itempose1" in line
               for line in inconsistencies(state, grippers.site))
