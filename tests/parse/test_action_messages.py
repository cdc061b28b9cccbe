"""An unknown action kind is always explained as one to define (`action NAME from FAMILY`),
with the family the step's shape asks for and a close known kind of that shape; only a step
whose `action` is a name of the site is taken for a misspelt clause."""

from __future__ import annotations

import pytest

from gisdsl.check import load_text
from gisdsl.diagnostics import GisError
from gisdsl.model import ActionKind

from parse_support import KINDS, small_site

KINDS_WITH_PAIR = {**KINDS, "hold_and_screw": ActionKind("hold_and_screw", "collaborate", 3.0,
                                                         source="test")}


def undefined(*replacements: tuple[str, str], kinds=KINDS):
    with pytest.raises(GisError) as info:
        load_text(small_site(*replacements), "site.gis", kinds=kinds)
    found = [d for d in info.value.diagnostics if d.code == "undefined-action"]
    assert len(found) == 1, [d.message for d in info.value.diagnostics]
    return found[0]


def test_a_step_named_like_a_clause_with_an_unknown_kind_is_told_to_define_the_kind():
    d = undefined(("step2 tighten with screwdriver by human1 at workbench1",
                   "s1 weld at workbench1"))
    assert d.message.startswith("action `weld` is not defined")
    assert "misspelt" not in d.hint
    assert d.hint.startswith("define it with `action weld from manipulate duration 1`")
    assert "docs/language.md (Action lines)" in d.hint


def test_a_misspelt_clause_before_a_name_of_the_site_is_still_explained():
    d = undefined(("step2 tighten with screwdriver", "step2 tighten wiht screwdriver"))
    assert d.message == "`screwdriver` is a tool, not an action kind"
    assert "`wiht` looks like a misspelt `with`" in d.hint


def test_a_step_with_two_agents_is_told_to_derive_from_collaborate():
    d = undefined(("step2 tighten with screwdriver by human1 at workbench1",
                   "step2 weld with screwdriver, nothing by human1, robot1 "
                   "at workbench1.agentpose1, workbench1.agentpose2"))
    assert "`action weld from collaborate duration 1`" in d.hint
    assert "from manipulate" not in d.hint


@pytest.mark.parametrize("shape", ["by human1, robot1", "with screwdriver, nothing",
                                   "at workbench1.agentpose1, workbench1.agentpose2"])
def test_any_clause_of_two_makes_the_suggestion_a_collaboration(shape):
    d = undefined(("step2 tighten with screwdriver by human1 at workbench1", f"step2 weld {shape}"))
    assert "from collaborate" in d.hint


def test_a_close_known_kind_is_suggested_among_the_kinds_of_the_same_shape():
    alone = undefined(("step2 tighten with", "step2 tighten2 with"))
    assert alone.message.endswith("did you mean `tighten`?")
    pair = undefined(("step2 tighten with screwdriver by human1 at workbench1",
                      "step2 hold_and_scre with screwdriver, nothing by human1, robot1 "
                      "at workbench1.agentpose1, workbench1.agentpose2"), kinds=KINDS_WITH_PAIR)
    assert pair.message.endswith("did you mean `hold_and_screw`?")
    assert "from collaborate" in pair.hint


def test_a_kind_of_another_shape_is_not_suggested():
    d = undefined(("step2 tighten with screwdriver by human1 at workbench1",
                   "step2 tighten2 with screwdriver, nothing by human1, robot1 "
                   "at workbench1.agentpose1, workbench1.agentpose2"))
    assert "did you mean" not in d.message  # `tighten` is a manipulation, not a pair
