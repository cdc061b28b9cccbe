"""The semantic pass: what spans several objects of a site (references, cycles, capacities).

`check` reports every error of the pass at once (a `GisError` that also carries the
warnings), and returns the warnings when there is no error. Warnings are for models that
parse and reference well but that no planner can solve (an item connected twice, a thing
with nowhere to be, a step nobody can do). `load` is parse + action kinds + check, the one
call the later stages make: it returns a `Site`, the checked scenario they all take.

Every diagnostic has a stable `code` (registered in `gisdsl.codes`, and listed in
docs/language.md), a position, and a hint that says how to fix it.

The modules: `load` (parse, kinds, check), `site` (the checked site), `checker` (the pass,
family by family), `report` (collecting and wording), `context` (lookups shared by the
families), and one module per family: `size`, `names`, `things` (action lines, agents,
things, capacity), `process` (steps, cycles, durations), `lifecycle` (the warnings).
"""

from __future__ import annotations

# (_Checker: for the tests that replace one family of checks)
from gisdsl.check.checker import _Checker, check, estimated_facts  # noqa: F401
from gisdsl.check.load import action_kinds_for, checked, load, load_text
from gisdsl.check.report import ref_position
from gisdsl.check.site import Site
from gisdsl.check.size import MAX_FACTS
from gisdsl.codes import codes_of

# The codes of the diagnostics of the pass (gisdsl.codes has every stage's).
ERROR_CODES = codes_of("check", "error")
WARNING_CODES = codes_of("check", "warning")

__all__ = ["Site", "check", "checked", "load", "load_text", "action_kinds_for", "ref_position", "estimated_facts",
           "ERROR_CODES", "WARNING_CODES", "MAX_FACTS"]
