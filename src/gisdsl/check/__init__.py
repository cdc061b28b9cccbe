"""The semantic pass: what spans several objects of a site (references, cycles, capacities).

`check` reports every error of the pass at once (a `GisError` that also carries the
warnings), and returns the warnings when there is no error. Warnings are for models that
parse and reference well but that no planner can solve (an item connected twice, a thing
with nowhere to be, a step nobody can do). `load` is parse + action kinds + check, the one
call the later stages make.

Every diagnostic has a stable `code` (listed in `ERROR_CODES` and `WARNING_CODES`, and in
docs/language.md), a position, and a hint that says how to fix it.

The modules: `load` (parse, kinds, check), `checker` (the pass, family by family), `report`
(collecting and wording), `context` (lookups shared by the families), and one module per
family: `size`, `names`, `things` (action lines, agents, things, capacity), `process`
(steps, cycles, durations), `lifecycle` (the warnings).
"""

from __future__ import annotations

from gisdsl.check.checker import _Checker, check, estimated_facts  # noqa: F401  (_Checker: for tests)
from gisdsl.check.load import action_kinds_for, load, load_text
from gisdsl.check.report import ref_position
from gisdsl.check.size import MAX_FACTS

ERROR_CODES = {
    "unknown-name": "a name that no declaration gives (agent, bench, thing, room, step, family)",
    "wrong-kind": "a name of another kind than the place needs (a bench where an agent belongs)",
    "undefined-action": "a step's action that no plugin provides and no `action` line derives",
    "duplicate-name": "two declarations, or two generated PDDL objects, with one name",
    "reserved-name": "a name that PDDL or the domain already uses",
    "cycle": "a step that depends on itself",
    "no-agent-for-thing": "a thing that no agent with hands may handle",
    "agent-may-not-handle": "a step's agent that may not handle the thing it must hold",
    "over-capacity": "more things (or agents) that must stand on a bench than it has poses",
    "no-poses-of-kind": "a thing stored on a bench without poses of its kind",
    "pose-out-of-range": "an agent, item or tool pose index the bench does not have",
    "pose-taken": "two things placed at the same pose in the main scene",
    "wrong-pose-kind": "a pose of the wrong kind (an item at a tool pose, connect at a bench)",
    "same-agent-twice": "a collaboration with the same agent twice",
    "same-tool-twice": "a collaboration in which both agents hold the same tool",
    "same-pose-twice": "a collaboration in which both agents stand on the same agent pose",
    "clause-not-allowed": "a clause the action's family does not take (`with` on connect)",
    "clause-missing": "a clause the action's family needs (connect without `at`)",
    "clause-count": "a clause with the wrong number of entries (collaborate needs two of each)",
    "not-derivable": "an `action` line that derives from connect, fetch or discard",
    "bad-duration": "a duration or travel time that is not positive",
}
WARNING_CODES = {
    "reconnect": "a connect of an item that an earlier step already connected",
    "connected-item": "a step that must grasp an item an earlier step connected",
    "fetch-but-placed": "a fetched item that also has `stored` or `at`",
    "before-fetch": "a step of a fetched item that may run before the fetch",
    "after-discard": "a step of an item that an earlier step discarded",
    "thing-nowhere": "a thing with no `stored` and no `at`, not fetched",
    "no-able-agent": "a step that no agent can do (no hands, not allowed, too few agents)",
    "fixed-thing": "a step that must grasp a `fixed` thing",
    "item-not-there": "a step that works on an item at a bench where it cannot be",
    "unreachable": "a bench without agent poses that things or steps need",
    "pddl-name": "a name that is not a portable PDDL name (starts with `_`)",
    "plugin-broken": "an installed plugin failed or clashes (from `gisdsl plugins`)",
}

__all__ = ["check", "load", "load_text", "action_kinds_for", "ref_position", "estimated_facts",
           "ERROR_CODES", "WARNING_CODES", "MAX_FACTS"]
