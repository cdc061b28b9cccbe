"""Long inputs within the limits (issue 21: an item of 60,000 steps, 100,000 errors, 140,000
`fail` lines) must be read and checked in time linear in their length: tested through what
reveals the complexity (how often names are compared, how often a suggestion is computed,
how many diagnostics are carried), never through a clock."""

from __future__ import annotations

import gc

import attrs

import gisdsl.parse.build
from gisdsl.check import check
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
