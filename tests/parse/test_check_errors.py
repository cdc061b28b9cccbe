"""One test per semantic error code, and the rules of the pass: every error at once, action
kinds from plugins and `action` lines, `--strict`."""

from __future__ import annotations

import pytest

from gisdsl.check import check, load, load_text
from gisdsl.diagnostics import GisError
from gisdsl.parse import parse_text

from parse_support import KINDS, bad, only_error, small_site


def errors(text: str, kinds=KINDS) -> list:
    with pytest.raises(GisError) as info:
        load_text(text, "site.gis", kinds=kinds)
    return [d for d in info.value.diagnostics if d.is_error]


def test_an_unknown_bench_is_reported_with_a_suggestion():
    d = only_error("unknown_bench")
    assert d.code == "unknown-name"
    assert d.message == "unknown bench `palet1`; did you mean `pallet1`?"
    assert d.hint == "the benches are `pallet1`, `toolsbench`, `workbench1`"


def test_an_unknown_agent_in_a_for_list_is_reported_with_a_suggestion():
    d = only_error("unknown_agent_in_for")
    assert d.message == "unknown agent `humann1`; did you mean `human1`?"


def test_an_unknown_step_in_an_after_list_is_reported_with_a_suggestion():
    d = only_error("unknown_step")
    assert d.message == "unknown step `plate.stpe1`; did you mean `plate.step1`?"
    assert (d.pos.line, d.pos.column) == (22, 53)


def test_an_unknown_item_block_is_reported_with_a_suggestion():
    first = bad("unknown_item_block").diagnostics[0]
    assert first.message == "unknown item `plates`; did you mean `plate`?"


def test_a_bench_named_where_an_agent_belongs_is_the_wrong_kind():
    d = only_error("bench_where_agent_belongs")
    assert d.code == "wrong-kind" and d.message == "`pallet1` is a bench, not an agent"


def test_an_action_nobody_defines_says_so():
    d = only_error("undefined_action")
    assert d.code == "undefined-action"
    assert d.message == ("action `weld` is not defined: no installed plugin provides it and no "
                         "`action` line derives it")
    assert "action weld from manipulate" in d.hint


def test_a_misspelt_clause_that_became_a_step_is_explained():
    d = only_error("misspelt_clause_starts_a_step")
    assert "`wiht` looks like a misspelt `with`" in d.hint


def test_two_declarations_with_one_name_are_reported_across_kinds():
    d = bad("duplicate_across_kinds").diagnostics[0]
    assert d.code == "duplicate-name"
    assert d.message == "`hall` is declared twice, as a room and as an item"
    assert [str(p) for _, p in d.related] == [d.pos.uri + ":7:6"]


def test_an_item_named_like_a_generated_pose_collides():
    d = only_error("pddl_object_collision")
    assert d.code == "duplicate-name"
    assert "`pallet1_itempose1` would be both an item pose of bench `pallet1`" in d.message


def test_a_step_declared_twice_is_reported_once_for_all_items_of_the_block():
    d = only_error("duplicate_step")
    assert d.message == "a step declared twice: `bolt1.step2` and `bolt2.step2`"


def test_a_reserved_name_is_rejected():
    d = only_error("reserved_name")
    assert d.code == "reserved-name" and d.message.startswith("`free` is a reserved name")


def test_a_derived_action_may_not_shadow_a_domain_predicate():
    (d,) = errors(small_site(("action tighten from manipulate duration 2",
                              "action todo from manipulate duration 2"),
                             ("step2 tighten", "step2 todo")))
    assert d.code == "reserved-name" and "process_step_todo" in d.message


def test_a_step_that_depends_on_itself_prints_the_cycle():
    d = only_error("cycle")
    assert d.code == "cycle"
    assert d.message == ("a step depends on itself: `plate.step1 -> bolt1.step1 -> bolt1.step2 "
                         "-> plate.step1`")
    assert (d.pos.line, d.pos.column) == (20, 57)  # the `after` that closes the loop


def test_a_self_reference_is_a_cycle_of_one_step():
    (d,) = errors(small_site(("step2 tighten with screwdriver by human1 at workbench1",
                              "step2 tighten with screwdriver by human1 at workbench1 after step2")))
    assert d.code == "cycle"
    assert d.message == ("a step depends on itself: `bolt1.step2 -> bolt1.step2` and "
                         "`bolt2.step2 -> bolt2.step2`")


def test_a_thing_whose_agents_have_no_hands_is_an_error():
    d = bad("thing_no_agent_may_handle").diagnostics[0]
    assert d.code == "no-agent-for-thing"
    assert d.message == "no agent may handle tool `screwdriver`: `arm` has no hands"


def test_a_site_without_agents_cannot_handle_anything():
    (d,) = errors('scenario s\nroom r { workbench w { agentposes 1 itemposes 1 } }\n'
                  "item a stored w\n")
    assert d.code == "no-agent-for-thing" and "has no agents" in d.message


def test_a_step_whose_agent_may_not_handle_its_tool_is_an_error():
    d = only_error("agent_may_not_handle_tool")
    assert d.code == "agent-may-not-handle"
    assert d.message == "`robot1` may not handle tool `screwdriver` (it is for `human1`)"


def test_a_fetch_by_an_agent_that_may_not_hold_the_item_is_an_error():
    (d,) = errors(small_site(("item plate stored pallet1", "item plate for robot1"),
                             ("    plate { step1 connect", "    plate { step0 fetch by human1 at pallet1\n"
                                                         "      step1 connect")))
    assert d.code == "agent-may-not-handle" and "`human1` may not handle item `plate`" in d.message


def test_more_things_than_poses_on_a_bench_is_an_error():
    d = only_error("over_capacity")
    assert d.code == "over-capacity"
    assert d.message == ("bench `pallet1` has 2 item poses, but 3 items must stand on it: "
                         "`plate`, `bolt1`, `bolt2`")


def test_things_stored_on_several_benches_that_do_not_fit_together_are_an_error():
    text = small_site(("itemposes 3 }", "itemposes 1 }"),
                      ("item plate stored pallet1", "item plate stored pallet1, workbench1"),
                      ("item bolt[1..2] stored pallet1", "item bolt[1..2], washer stored pallet1, "
                                                         "workbench1"))
    (d,) = errors(text)
    assert d.code == "over-capacity" and "no place is left for" in d.message


def test_more_agents_than_agent_poses_is_an_error():
    (d,) = errors(small_site(("robot robot1\n", "robot robot[1..5]\n"),
                             ("by human1", "by human1")))
    assert d.code == "over-capacity" and "cannot stand on distinct agent poses" in d.message


def test_a_thing_stored_on_a_bench_without_poses_of_its_kind_is_an_error():
    d = only_error("no_poses_of_kind")
    assert d.code == "no-poses-of-kind"
    assert d.message == "item `plate` is stored on `toolsbench`, which has no item poses"


def test_an_item_pose_out_of_range_is_an_error():
    d = only_error("pose_out_of_range")
    assert d.code == "pose-out-of-range"
    assert d.message == "`workbench1.itempose3` is out of range: `workbench1` has 2 item poses"


def test_an_agent_pose_out_of_range_is_an_error():
    d = only_error("agentpose_out_of_range")
    assert d.message == "`workbench1.agentpose3` is out of range: `workbench1` has 2 agent poses"


def test_two_things_at_one_pose_is_an_error():
    d = only_error("pose_taken")
    assert d.code == "pose-taken"


def test_an_item_at_a_tool_pose_is_the_wrong_pose_kind():
    d = only_error("item_at_a_tool_pose")
    assert d.code == "wrong-pose-kind"
    assert d.message == "item `plate` needs an item pose, not a tool pose (`toolsbench.toolpose1`)"


def test_a_connect_at_a_whole_bench_is_the_wrong_pose_kind():
    d = only_error("connect_at_a_bench")
    assert d.message == "a connect step needs an item pose of `workbench1`, not the whole bench"


def test_a_manipulation_at_an_item_pose_is_the_wrong_pose_kind():
    (d,) = errors(small_site(("by human1 at workbench1", "by human1 at workbench1.itempose1")))
    assert d.code == "wrong-pose-kind"
    assert d.hint == "write `workbench1` or `workbench1.agentpose1`"


def test_a_collaboration_with_the_same_agent_twice_is_an_error():
    d = only_error("collaboration_same_agent_twice")
    assert d.code == "same-agent-twice"


def test_a_collaboration_with_the_same_tool_twice_is_an_error():
    d = bad("collaboration_same_tool_twice").diagnostics[0]
    assert d.code == "same-tool-twice"


def test_a_collaboration_on_one_agent_pose_is_an_error():
    d = only_error("collaboration_same_pose_twice")
    assert d.code == "same-pose-twice"


def test_with_on_connect_does_not_fit_the_family():
    d = only_error("with_on_connect")
    assert d.code == "clause-not-allowed"
    assert d.message == "`with screwdriver` does not fit `connect` (a connect step)"


def test_a_connect_without_at_misses_its_target():
    d = only_error("connect_without_at")
    assert d.code == "clause-missing"


def test_a_collaboration_needs_two_of_each():
    d = bad("collaboration_with_one_tool").diagnostics[0]
    assert d.code == "clause-count" and d.message == "a collaboration needs two of each: `with` has 1"


def test_an_action_line_may_not_derive_from_connect():
    d = only_error("action_from_connect")
    assert d.code == "not-derivable"


def test_a_duration_must_be_positive():
    d = only_error("zero_duration")
    assert d.code == "bad-duration"


def test_a_travel_time_of_zero_is_refused_not_read_as_one():
    d = only_error("zero_travel_time")
    assert d.code == "bad-duration" and d.message == "travel times must be positive"


def test_an_unknown_duration_entry_is_reported_with_a_suggestion():
    d = only_error("unknown_duration")
    assert d.message == "unknown action `navigat` in `durations`; did you mean `navigate`?"


def test_every_error_of_the_pass_is_reported_at_once():
    text = small_site(("item plate stored pallet1", "item plate stored palet1"),
                      ("by human1 at", "by robot1 at"),
                      ("    plate { step1 connect at workbench1.itempose1 }",
                       "    plate { step1 connect at workbench1.itempose7 }"))
    assert sorted(d.code for d in errors(text)) == [
        "agent-may-not-handle", "pose-out-of-range", "unknown-name"]


def test_errors_come_in_the_order_of_the_file():
    text = small_site(("item plate stored pallet1", "item plate stored palet1"),
                      ("robot robot1", "robot robot1 starts nowhere"))
    lines = [d.pos.line for d in errors(text)]
    assert lines == sorted(lines)


def test_an_action_line_wins_over_a_plugin_kind_of_the_same_name_silently():
    text = small_site(("action tighten from manipulate duration 2",
                       "action screw from manipulate duration 9"), ("step2 tighten", "step2 screw"))
    site = load_text(text, kinds=KINDS)
    kinds = site.kinds
    warnings = list(site.warnings)
    assert warnings == []
    assert (kinds["screw"].duration, kinds["screw"].source) == (9, "file")


def test_load_takes_the_installed_plugins_kinds_by_default():
    kinds = load_text(small_site()).kinds
    assert {"connect", "fetch", "discard", "manipulate", "collaborate", "tighten"} <= set(kinds)


def test_check_alone_returns_the_warnings_of_a_parsed_scenario():
    scenario = parse_text(small_site(("item bolt[1..2] stored pallet1",
                                      "item bolt[1..2] stored pallet1\nitem spare")))
    kinds = {**KINDS, "tighten": scenario.actions[0]}
    assert [w.code for w in check(scenario, kinds)] == ["thing-nowhere"]


def test_strict_turns_warnings_into_errors():
    text = small_site(("item bolt[1..2] stored pallet1", "item bolt[1..2] stored pallet1\nitem spare"))
    with pytest.raises(GisError) as info:
        load_text(text, "site.gis", strict=True, kinds=KINDS)
    (d,) = info.value.diagnostics
    assert (d.severity, d.code) == ("error", "thing-nowhere")
    assert info.value.sources["site.gis"] == text


def test_load_reads_a_file_and_keeps_its_text_for_the_caret(tmp_path):
    path = tmp_path / "site.gis"
    path.write_text(small_site(("item plate stored pallet1", "item plate stored palet1")))
    with pytest.raises(GisError) as info:
        load(path, kinds=KINDS)
    assert info.value.sources[str(path)] == path.read_text()


def test_a_collaboration_kind_from_a_file_checks_clean():
    text = small_site(("action tighten from manipulate duration 2",
                       "action tighten from manipulate duration 2\naction hold from collaborate"),
                      ("        step2 tighten with screwdriver by human1 at workbench1",
                       "        step2 tighten with screwdriver by human1 at workbench1\n"
                       "        step3 hold with nothing, screwdriver by robot1, human1 "
                       "at workbench1, workbench1"))
    site = load_text(text, kinds=KINDS)
    kinds = site.kinds
    warnings = list(site.warnings)
    hold = kinds["hold"]
    assert warnings == [] and (hold.family, hold.duration, hold.source) == ("collaborate", 1.0, "file")
