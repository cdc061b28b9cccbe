"""The totals of a site have limits (agents, things, steps, poses, references, facts): a file
just over one is a located error at the line that crosses it, raised before any range is
expanded (or, for facts, before any other check and before emit)."""

from __future__ import annotations

import pytest

import gisdsl.check
import gisdsl.parse.build
from gisdsl.check import MAX_FACTS, estimated_facts, load_text
from gisdsl.diagnostics import GisError
from gisdsl.parse import LIMITS, parse_text

from parse_support import KINDS

ROOM = "room hall { itemsbench pallet { agentposes 1 itemposes 2 } }\n"


@pytest.fixture
def no_expansion(monkeypatch):
    """Expanding a names list (or a range) fails the test: the limit must come first."""
    def refuse(*_args, **_kwargs):
        raise AssertionError("a names list was expanded before the limit was checked")

    monkeypatch.setattr(gisdsl.parse.build.SiteBuilder, "expand", refuse)
    monkeypatch.setattr(gisdsl.parse.build.SiteBuilder, "expand_name", refuse)


def too_large(text: str):
    with pytest.raises(GisError) as info:
        parse_text(text, "big.gis")
    (d,) = info.value.diagnostics
    assert d.code == "too-large" and "docs/language.md (Limits)" in d.hint
    return d


def ranges(word: str, total: int, tail: str = "") -> list[str]:
    """Lines `word name[a..b] tail` declaring `total` names, 10,000 a line at most."""
    out, lo = [], 1
    while lo <= total:
        hi = min(lo + 9_999, total)
        out.append(f"{word} n{lo}_[{lo}..{hi}]{tail}")
        lo = hi + 1
    return out


def test_one_agent_more_than_the_limit_is_refused_at_the_line_that_crosses_it(no_expansion):
    lines = ["scenario big", *ranges("robot", LIMITS["agents"]), "human extra"]
    d = too_large("\n".join(lines) + "\n")
    assert (d.pos.line, d.pos.column) == (len(lines), 7)
    assert d.message == (f"the site has more than {LIMITS['agents']:,} agents: this line adds 1, "
                         f"after {LIMITS['agents']:,} before it")


def test_one_thing_more_than_the_limit_is_refused(no_expansion):
    lines = ["scenario big", *ranges("item", LIMITS["things"] - 1), "tool t[1..2]"]
    d = too_large("\n".join(lines) + "\n")
    assert (d.pos.line, d.pos.column) == (len(lines), 6)
    assert "more than 50,000 items and tools: this line adds 2" in d.message


def test_one_step_more_than_the_limit_is_refused_at_the_step_line(no_expansion):
    per_item = LIMITS["steps"] // 10_000
    steps = "\n".join(f"    s{k} connect at w.itempose1" for k in range(1, per_item + 2))
    text = f"scenario big\nprocess {{ part[1..10000] {{\n{steps}\n}} }}\n"
    d = too_large(text)
    assert (d.pos.line, d.pos.column) == (3 + per_item, 5)
    assert "more than 100,000 process steps: this step line adds one per item, 10,000" in d.message


def test_pose_counts_and_hands_over_the_limit_are_refused_at_the_count(no_expansion):
    benches = " ".join(f"itemsbench b{k} {{ itemposes 10000 }}"
                       for k in range(LIMITS["poses"] // 10_000))
    d = too_large(f"scenario big\nroom hall {{ {benches} workbench w {{ agentposes 1 }} }}\n")
    assert d.message.startswith(f"the site has more than {LIMITS['poses']:,} poses")
    assert d.pos.line == 2 and "this count adds 1, after 100,000" in d.message
    d = too_large("scenario big\nrobot r[1..11] hands 10000\n")
    assert (d.pos.line, d.pos.column) == (2, 22) and "the hands of this line add 110,000" in d.message


def test_references_over_the_limit_are_refused(no_expansion):
    d = too_large("scenario big\nitem part[1..10000] stored b[1..101]\n")
    assert (d.pos.line, d.pos.column) == (2, 6)
    assert "more than 1,000,000 references" in d.message and "adds 1,010,000" in d.message
    d = too_large("scenario big\nprocess { part[1..10000] { s1 manipulate with t[1..101] } }\n")
    assert "this step line adds, for each item, 1,010,000" in d.message

    lines = "".join(f"  noise a{k}x[1..10000] normal 0.1\n" for k in range(100))
    d = too_large("scenario big\nexecution {\n" + lines + "  fail grasp by b[1..10000] 0.1\n}\n")
    assert (d.pos.line, d.pos.column) == (103, 17) and "adds 10,000" in d.message


def test_a_site_at_every_parse_limit_of_one_kind_is_accepted():
    lines = ["scenario big", *ranges("robot", LIMITS["agents"])]
    assert len(parse_text("\n".join(lines) + "\n").agents) == LIMITS["agents"]


def fact_heavy(items: int, agents: int) -> str:
    """Every item may be handled by every agent: `items x agents` thing_for_agent facts."""
    return (f"scenario heavy\nrobot r[1..{agents}]\n"
            f"room hall {{ itemsbench pallet {{ agentposes 1 itemposes {items} }}\n"
            f"  itemsbench depot {{ agentposes {agents} }} }}\n"
            f"item part[1..{items}] stored pallet\n")


def test_a_site_whose_initial_state_is_over_the_fact_limit_is_refused_before_other_checks(
        monkeypatch):
    def refuse(*_args):
        raise AssertionError("the other checks ran on a site over the fact limit")

    monkeypatch.setattr(gisdsl.check._Checker, "declarations", refuse)
    with pytest.raises(GisError) as info:
        load_text(fact_heavy(5_000, 1_000), "heavy.gis", kinds=KINDS)
    (d,) = info.value.diagnostics
    assert d.code == "too-large" and (d.pos.line, d.pos.column) == (5, 6)  # the item line
    assert d.message.startswith("the initial state would hold 5,0")
    assert "5,010,000 of them are facts of the things declared here" in d.message
    assert f"more than the {MAX_FACTS:,} gisdsl writes" in d.message


def test_the_fact_estimate_of_a_site_just_under_the_limit_is_under_it():
    from gisdsl.parse import parse_text as parse

    site = parse(fact_heavy(4_000, 1_000))
    assert estimated_facts(site, KINDS) <= MAX_FACTS
