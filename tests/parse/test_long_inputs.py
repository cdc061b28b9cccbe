"""Long inputs within the limits (issue 21: an item of 60,000 steps, 100,000 errors, 140,000
`fail` lines) must be read and checked in time linear in their length: tested through what
reveals the complexity (how often names are compared, how often a suggestion is computed,
how many diagnostics are carried), never through a clock."""

from __future__ import annotations

import gc
import json

import attrs
import pytest
from click.testing import CliRunner

import gisdsl.check.context
import gisdsl.check.execution
import gisdsl.check.process
import gisdsl.diagnostics
import gisdsl.parse.build
from gisdsl.check import check, load_text
from gisdsl.cli import cli
from gisdsl.diagnostics import MAX_SHOWN, GisError
from gisdsl.parse import parse_text

from parse_support import KINDS

ROOM = ("robot r1\nroom hall { itemsbench pallet { agentposes 1 itemposes 1 }\n"
        "  workbench work { agentposes 2 itemposes 1 } }\nitem part stored pallet\n")


class CountedName(str):
    """A step name that counts how often it is compared for equality."""

    comparisons = 0

    def __eq__(self, other):
        CountedName.comparisons += 1
        return str.__eq__(self, other)

    __hash__ = str.__hash__


def long_item(steps: int) -> str:
    lines = "\n".join(f"  s{k} manipulate with nothing at work" for k in range(1, steps + 1))
    return f"scenario long\n{ROOM}process {{ part {{\n{lines}\n}} }}\n"


def comparisons_to_check(steps: int) -> int:
    scenario = parse_text(long_item(steps), "long.gis")
    counted = tuple(attrs.evolve(st, name=CountedName(st.name)) for st in scenario.steps)
    scenario = attrs.evolve(scenario, steps=counted)
    CountedName.comparisons = 0
    check(scenario, KINDS)
    return CountedName.comparisons


def test_the_steps_of_one_long_item_are_compared_a_bounded_number_of_times_each():
    """One item of n steps: the check compares step names O(n) times, not once per pair
    (a list of the item's step names, searched for every step, gave an item of 60,000
    steps no answer within three minutes)."""
    small, large = comparisons_to_check(500), comparisons_to_check(2_000)
    assert large <= 10 * 2_000
    assert large <= 5 * small


def test_a_file_is_read_with_the_cycle_collector_paused_and_restored(monkeypatch):
    """Reading a site makes millions of objects without cycles; the collector rescanning
    them made reading grow faster than the file. It is paused while a file is read, and
    left as it was found."""
    seen = []
    original = gisdsl.parse.build.SiteBuilder.expand

    def expand(self, *args, **kwargs):
        seen.append(gc.isenabled())
        return original(self, *args, **kwargs)

    monkeypatch.setattr(gisdsl.parse.build.SiteBuilder, "expand", expand)
    assert gc.isenabled()
    parse_text(long_item(3), "long.gis")
    assert seen and not any(seen)
    assert gc.isenabled()
    gc.disable()
    try:
        parse_text(long_item(3), "long.gis")
        assert not gc.isenabled()  # a caller that paused it keeps it paused
    finally:
        gc.enable()


def test_what_a_read_keeps_goes_to_the_oldest_generation_unscanned():
    """The model a read makes lives on; scanning its million objects as young ones at the
    next allocation took a second of a site at the step limit."""
    assert gc.isenabled()
    scenario = parse_text(long_item(3), "long.gis")
    assert any(o is scenario for o in gc.get_objects(generation=2))
    assert gc.isenabled()


def test_objects_the_program_froze_stay_frozen_through_a_read():
    keep = [object() for _ in range(3)]  # noqa: F841 (alive while frozen)
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        parse_text(long_item(3), "long.gis")
        assert gc.get_freeze_count() == frozen
    finally:
        gc.unfreeze()


# ---- diagnostics are bounded, and so is the work of wording them -------------------------

def unknown_items(n: int) -> str:
    """A step block over a range of `n` items no line declares: n unknown names."""
    return (f"scenario many\n{ROOM}process {{ prat[1..{n}] {{ s1 manipulate with nothing "
            "at work } }\n")


def test_a_check_carries_the_first_errors_in_full_and_counts_the_rest_in_one():
    """200 unknown names: 50 errors with their did-you-mean, then one `more-errors` at the
    first of the others that stands for the 150 (a compiler's `... and 150 more errors`)."""
    with pytest.raises(GisError) as info:
        load_text(unknown_items(200), "many.gis", kinds=KINDS)
    shown = info.value.diagnostics
    assert [d.code for d in shown] == ["unknown-name"] * MAX_SHOWN + ["more-errors"]
    assert shown[0].message == "unknown item `prat1`; did you mean `part`?"
    more = shown[-1]
    assert more.omitted == 150 and more.counted == 150
    assert (more.pos.line, more.pos.column) == (shown[0].pos.line, shown[0].pos.column)
    assert more.message == "... and 150 more errors from here on (200 in all; the first 50 are shown)"
    assert more.as_json()["omitted"] == 150


def test_did_you_mean_is_worked_out_only_for_the_errors_shown(monkeypatch):
    """100,000 unknown names against 10,000 items once took minutes of fuzzy matching (a
    sorted copy of the candidates and a search per name); now only the shown ones search."""
    calls = []
    original = gisdsl.diagnostics._fuzzy.extractOne

    def extract_one(*args, **kwargs):
        calls.append(args[0])
        return original(*args, **kwargs)

    monkeypatch.setattr(gisdsl.diagnostics._fuzzy, "extractOne", extract_one)
    with pytest.raises(GisError):
        load_text(unknown_items(2_000), "many.gis", kinds=KINDS)
    assert len(calls) == MAX_SHOWN


def test_the_candidates_of_a_suggestion_are_prepared_once_per_set(monkeypatch):
    """Each set of known names is sorted once, however many names are looked up in it."""
    made = []
    original = gisdsl.check.context.NearestName

    def nearest(candidates):
        made.append(1)
        return original(candidates)

    monkeypatch.setattr(gisdsl.check.context, "NearestName", nearest)
    with pytest.raises(GisError):
        load_text(unknown_items(300), "many.gis", kinds=KINDS)
    assert len(made) == 1


def test_the_command_prints_the_first_errors_then_how_many_more_and_the_total(tmp_path):
    path = tmp_path / "many.gis"
    path.write_text(unknown_items(200))
    result = CliRunner().invoke(cli, ["check", str(path)])
    assert result.exit_code == 2
    lines = result.output.splitlines()
    assert lines[-1] == "200 errors"
    assert sum(": error: unknown item" in line for line in lines) == MAX_SHOWN
    assert any(line.endswith("error: ... and 150 more errors from here on (200 in all; the "
                             "first 50 are shown)") for line in lines)
    data = json.loads(CliRunner().invoke(cli, ["check", str(path), "--json"]).output)
    assert len(data["diagnostics"]) == MAX_SHOWN + 1
    assert sum(d.get("omitted", 1) for d in data["diagnostics"]) == 200


def test_the_warnings_of_a_site_that_checks_are_bounded_too(tmp_path):
    """A site that checks with 80 warnings: 50 and one that counts 30; the total says 80."""
    text = f"scenario many\n{ROOM}item spare[1..80]\nprocess {{ part {{ s1 manipulate at work }} }}\n"
    site = load_text(text, "many.gis", kinds=KINDS)
    assert len(site.warnings) == MAX_SHOWN + 1 and site.warnings[-1].omitted == 30
    path = tmp_path / "many.gis"
    path.write_text(text)
    result = CliRunner().invoke(cli, ["check", str(path)])
    assert result.exit_code == 0 and "\n80 warnings\n" in result.output


def test_strict_bounds_the_warnings_it_turns_into_errors():
    text = f"scenario many\n{ROOM}item spare[1..80]\nprocess {{ part {{ s1 manipulate at work }} }}\n"
    with pytest.raises(GisError) as info:
        load_text(text, "many.gis", strict=True, kinds=KINDS)
    shown = info.value.diagnostics
    assert [d.severity for d in shown] == ["error"] * (MAX_SHOWN + 1)
    assert shown[-1].code == "more-errors" and shown[-1].omitted == 30


def test_the_errors_of_the_parse_are_bounded_the_same_way():
    """The builder reports in file order; past 50 one `more-errors` counts the rest."""
    lines = "\n".join(f"item b{k}_[2..1]" for k in range(70))
    with pytest.raises(GisError) as info:
        parse_text(f"scenario many\n{lines}\n", "many.gis")
    shown = info.value.diagnostics
    assert [d.code for d in shown] == ["bad-range"] * MAX_SHOWN + ["more-errors"]
    assert shown[-1].omitted == 20 and shown[-1].pos.line == 2 + MAX_SHOWN


def test_unknown_steps_of_a_long_item_list_its_steps_once(monkeypatch):
    """Every `after part.sX` that misses lists the item's steps in its hint: once per item,
    not once per reference (each listing is as long as the item)."""
    listings = []
    original = gisdsl.check.process.listed

    def listed(names, *args):
        listings.append(1)
        return original(names, *args)

    monkeypatch.setattr(gisdsl.check.process, "listed", listed)
    steps = "\n".join(f"  s{k} manipulate with nothing at work" for k in range(1, 301))
    misses = "\n".join(f"  t{k} manipulate with nothing at work after part.x{k}"
                       for k in range(1, 301))
    text = f"scenario long\n{ROOM}process {{ part {{\n{steps}\n{misses}\n}} }}\n"
    with pytest.raises(GisError):
        load_text(text, "long.gis", kinds=KINDS)
    assert len(listings) == 1


def test_who_can_do_an_action_is_worked_out_once_for_all_its_fail_lines(monkeypatch):
    """140,000 `fail grasp` lines once walked every thing (or step) of the site per line."""
    walks = []
    original = gisdsl.check.execution.ExecutionChecks._performers_of

    def performers_of(self, action):
        walks.append(action)
        return original(self, action)

    monkeypatch.setattr(gisdsl.check.execution.ExecutionChecks, "_performers_of", performers_of)
    fails = "\n".join(["  fail grasp 0.1"] * 300 + ["  fail manipulate 0.1"] * 300)
    text = (f"scenario fails\n{ROOM}process {{ part {{ s1 manipulate at work }} }}\n"
            f"execution {{\n{fails}\n}}\n")
    with pytest.raises(GisError) as info:
        load_text(text, "fails.gis", kinds=KINDS)
    assert sorted(walks) == ["grasp", "manipulate"]
    assert sum(d.counted for d in info.value.diagnostics if d.is_error) == 598


def test_checking_many_things_on_one_large_bench_never_lists_its_poses_per_thing(monkeypatch):
    """The floor facts asked each thing whether its benches have poses of its kind by listing
    them: 10,000 items on a pallet of 10,000 poses built 10^8 names (28 s of a 30 s check)."""
    import gisdsl.model

    built = []
    original = gisdsl.model.Bench.poses

    def poses(self, kind):
        names = original(self, kind)
        built.append(len(names))
        return names

    monkeypatch.setattr(gisdsl.model.Bench, "poses", poses)
    items = 2_000
    text = ("scenario many\nrobot r1\nroom hall { itemsbench pallet { agentposes 1 itemposes "
            f"{items} }}\n  workbench work {{ agentposes 2 itemposes 1 }} }}\n"
            f"item part[1..{items}] stored pallet\n"
            f"process {{ part[1..{items}] {{ s1 manipulate with nothing at work }} }}\n")
    load_text(text, "many.gis", kinds=KINDS)
    assert sum(built) <= 10 * items


def families_asked_to_check(connects: int) -> int:
    """How often the check asks a step's family, for one item of `connects` connect steps."""
    lines = "\n".join(f"  c{k} connect at work.itempose1" for k in range(1, connects + 1))
    scenario = parse_text(f"scenario connects\n{ROOM}process {{ part {{\n{lines}\n}} }}\n",
                          "connects.gis")
    asked = []
    original = gisdsl.check.context.Context.family

    def family(self, step):
        asked.append(1)
        return original(self, step)

    gisdsl.check.context.Context.family = family
    try:
        check(scenario, KINDS)
    finally:
        gisdsl.check.context.Context.family = original
    return len(asked)


def test_what_came_before_each_step_of_a_long_item_is_asked_of_its_bit_set_not_listed():
    """One item of n connect steps: each step's earlier connects were listed (and each asked
    its family) to find the first: 37 million questions for 5,000 steps."""
    small, large = families_asked_to_check(500), families_asked_to_check(2_000)
    assert large <= 20 * 2_000
    assert large <= 5 * small


def test_a_long_cycle_is_named_by_its_ends_and_its_length_with_a_bounded_number_of_notes():
    """A cycle through 20,000 steps printed a 300 kB message and 20,000 notes."""
    lines = "\n".join(f"  s{k} manipulate with nothing at work" + (" after s300" if k == 1 else "")
                      for k in range(1, 301))
    with pytest.raises(GisError) as info:
        load_text(f"scenario loop\n{ROOM}process {{ part {{\n{lines}\n}} }}\n", "loop.gis",
                  kinds=KINDS)
    (cycle,) = [d for d in info.value.diagnostics if d.code == "cycle"]
    assert cycle.message == ("a step depends on itself: `part.s1 -> part.s2 -> part.s3 -> "
                             "part.s4 -> part.s5 -> ... (300 steps in all) -> part.s297 -> "
                             "part.s298 -> part.s299 -> part.s300 -> part.s1`")
    assert len(cycle.related) == 10
