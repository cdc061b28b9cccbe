"""The symbol index and the rename rules in-process, on every shipped example: every name is
found at the characters it is written at, and a rename gives a site that still checks."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from gisdsl.check import load_text
from gisdsl.lsp.index import Moved, SymbolIndex
from gisdsl.lsp.rename import RenameRefused, rename_edits

ROOT = Path(__file__).resolve().parents[2]
SITES = sorted((ROOT / "examples").glob("*.gis")) + [
    ROOT / "examples" / "language" / "grippers.gis",
    ROOT / "tests" / "parse" / "fixtures" / "good" / "small_site.gis",
    ROOT / "tests" / "lsp" / "sites" / "ranges.gis"]


def indexed(path: Path) -> tuple[str, SymbolIndex, tuple]:
    text = path.read_text()
    site = load_text(text, str(path))
    return text, SymbolIndex(site.scenario, text, site.kinds), (site.scenario, site.warnings)


def applied(text: str, edits) -> str:
    for a, b, new in sorted(edits, reverse=True):
        text = text[:a] + new + text[b:]
    return text


@pytest.mark.parametrize("path", SITES, ids=lambda p: p.stem)
def test_every_name_is_indexed_at_the_characters_that_write_it(path):
    text, index, (site, _) = indexed(path)
    for o in index.occurrences:
        assert text[o.start:o.end] == o.text
        if o.range_text is not None:
            assert text[o.start:].replace(" ", "").startswith(o.range_text)
        for key in o.keys:
            name = key[2] if key[0] == "step" else key[1]
            if key[0] == "pose":
                assert f"_{o.text.rstrip('s')}" in name  # itempose1, or the count itemposes
            elif o.range_text is None:
                assert name == o.text
            else:
                assert name.startswith(o.text) and name[len(o.text):].isdigit()
    declared = {k for o in index.occurrences if o.definition for k in o.keys}
    assert {("agent", a.name) for a in site.agents} <= declared
    assert {("thing", t.name) for t in site.things} <= declared
    assert {("step", s.item, s.name) for s in site.steps} <= declared
    assert {("bench", b.name) for b in site.benches} <= declared


@settings(max_examples=60, deadline=None)
@given(site=st.sampled_from(SITES), where=st.floats(0, 1), new=st.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True))
def test_a_rename_that_is_not_refused_gives_a_site_that_checks_the_same(site, where, new):
    text, index, (before, warnings) = indexed(site)
    occurrence = index.occurrences[int(where * (len(index.occurrences) - 1))]
    try:
        edits = rename_edits(index, occurrence.start, new)
    except RenameRefused:
        return
    renamed = load_text(applied(text, edits), str(site))
    after, warned = renamed.scenario, renamed.warnings
    assert len(after.steps) == len(before.steps) and len(after.things) == len(before.things)
    assert [w.code for w in warned] == [w.code for w in warnings]
    assert [len(s.parents) for s in after.steps] == [len(s.parents) for s in before.steps]


def test_a_rename_onto_a_taken_or_reserved_name_is_refused():
    text, index, _ = indexed(ROOT / "examples" / "custom_grippers.gis")
    robot = text.index("robot robot1") + len("robot ")
    for new, why in [("human1", "already the name"), ("free", "reserved"), ("join_type2", "reserved"),
                     ("Robot", "not a name"), ("1robot", "not a name"), ("workbench1", "already"),
                     ("step1", "already the name of a step"), ("screw", "the action `screw`"),
                     ("drill", "already an action kind")]:
        with pytest.raises(RenameRefused, match=why):
            rename_edits(index, robot, new)


def test_a_bench_also_written_in_a_range_is_renamed_only_through_the_range():
    text, index, _ = indexed(ROOT / "tests" / "lsp" / "sites" / "ranges.gis")
    alone = text.index("itemsbench bench1") + len("itemsbench ")
    with pytest.raises(RenameRefused, match=r"also written in the range `bench\[1..2\]`"):
        rename_edits(index, alone, "shelf1")
    renamed = applied(text, rename_edits(index, text.index("starts bench[") + 7, "shelf"))
    assert "itemsbench shelf1" in renamed and "itemsbench shelf2" in renamed
    assert "starts shelf[1..2]" in renamed and "stored shelf[1..2]" in renamed
    assert "starts shelf1, work[1..2]" in renamed and "stored shelf1" in renamed
    assert load_text(renamed).scenario.bench.keys() == {"shelf1", "shelf2", "rack", "work1", "work2"}


@given(old=st.text("ab \n", max_size=30), at=st.floats(0, 1), cut=st.integers(0, 5),
       insert=st.text("ab \n", max_size=6))
def test_a_place_of_an_older_text_maps_to_the_same_character_of_the_edited_one(old, at, cut, insert):
    k = int(at * len(old))
    new = old[:k] + insert + old[k + cut:]
    moved = Moved(old, new)
    kept = 0
    for offset in range(len(old)):
        there = moved.to_new(offset)
        if there is not None:
            assert new[there] == old[offset]
            assert moved.to_old(there) == offset
            kept += 1
    assert kept >= len(old) - cut - 1 - len(insert)  # only the edit itself loses its places


def test_a_rename_onto_a_keyword_or_a_reserved_scenario_name_is_refused():
    """Found by the rename property: `step2` renamed `with` made the next line a clause of
    the step before it, and the scenario could be renamed `robot`, which check refuses."""
    text, index, _ = indexed(ROOT / "examples" / "custom_grippers.gis")
    step = next(o for o in index.occurrences if o.keys[0][0] == "step" and o.definition)
    for new in ("with", "after", "by", "at", "stored", "room", "execution"):
        with pytest.raises(RenameRefused, match="keyword of the language"):
            rename_edits(index, step.start, new)
    scenario = next(o for o in index.occurrences if o.keys[0][0] == "scenario")
    with pytest.raises(RenameRefused, match="reserved|keyword"):
        rename_edits(index, scenario.start, "nothing")
