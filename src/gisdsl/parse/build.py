"""The tree walk: a lark `Transformer` with one method per rule of grammar/gis.lark.

The rules below a statement build plain records of what was written (`Names`, `Range`,
`Ref`, `Clause`, `StepLine`), and report nothing; each statement rule reads its records into
the model in the order of the text (a clause written twice is reported, and its second
value not read; a range is expanded, and its errors reported, where a statement uses it).
So the errors come out in the order of the file, once each, as they always have.

The rules are split by what they read: `parse.reading` (the records and their readers),
`parse.execution` and `parse.process` (those blocks), and here the site's other lines and
the whole file (`start`).
"""

from __future__ import annotations

import re
from collections import defaultdict

import attrs
from lark import Token, Tree

from gisdsl.diagnostics import Collector, SourcePosition, did_you_mean
from gisdsl.model import (ActionKind, Agent, Bench, Execution, PoseRef, ProcessStep, Room,
                          Scenario, Thing, Travel)
from gisdsl.vocabulary import DEFAULT_DURATIONS, KIND_FAMILIES
from gisdsl.parse.execution import ExecutionRules
from gisdsl.parse.limits import MAX_NAMES
from gisdsl.parse.process import ProcessRules
from gisdsl.parse.reading import Named, RecordReader, rule, with_meta
from gisdsl.parse.records import Duration, Range

__all__ = ["Named", "SiteBuilder", "rule"]


class SiteBuilder(ProcessRules, ExecutionRules, RecordReader):
    """Builds the Scenario from Lark's tree; errors are collected in `problems` (the caller
    raises them). Not reusable: one builder per file."""

    def __init__(self, uri: str, text: str):
        super().__init__(visit_tokens=False)
        self.uri = uri
        self.text = text
        self.problems = Collector()
        self.last_step: dict[str, str] = {}  # an item's last step so far, across blocks
        self.travel_pos: SourcePosition | None = None
        self.execution_pos: SourcePosition | None = None
        self._rules: dict = {}

    def _transform_tree(self, tree):
        """lark's walk without its per-node generator and lookups (a third of the walk of a
        long site): the children first, then the rule's method, looked up once per rule.
        What a rule raises passes as it is (lark's would wrap it in a VisitError, which
        `_build` unwraps)."""
        children = [self._transform_tree(c) if isinstance(c, Tree) else c for c in tree.children]
        call = self._rules.get(tree.data)
        if call is None:
            call = self._rules[tree.data] = self._rule_call(tree.data)
        return call(tree, children)

    def _rule_call(self, name: str):
        method = getattr(self, name, None)
        if method is None:
            return lambda tree, children: self.__default__(tree.data, children, tree.meta)
        wrapper = getattr(method, "visit_wrapper", None)
        if wrapper is with_meta:  # a `rule`: what the wrapper would do, one call less
            return lambda tree, children: method(tree.meta, children)
        if wrapper is not None:
            return lambda tree, children: wrapper(method, name, children, tree.meta)
        return lambda tree, children: method(children)

    # ---- the statements ------------------------------------------------------------------
    @rule
    def start(self, meta, children) -> Scenario | None:
        (name_tok, title_tok, head_pos), *statements = children
        made: dict[type, list] = defaultdict(list)
        for objects in statements:
            for obj in objects:
                made[type(obj)].append(obj)
        if self.problems.errors:
            return None
        travel = made[Travel]
        execution = made[Execution]
        return Scenario(
            name=str(name_tok),
            title=_unquote(title_tok) if title_tok is not None else "",
            agents=tuple(made[Agent]), rooms=tuple(made[Room]), benches=tuple(made[Bench]),
            things=tuple(made[Thing]), steps=tuple(made[ProcessStep]),
            durations=tuple(d.entry for d in made[Duration]),
            travel=travel[0] if travel else None, actions=tuple(made[ActionKind]),
            execution=execution[0] if execution else None, uri=self.uri, pos=head_pos,
        )

    @rule
    def agent_line(self, meta, children) -> list[Agent]:
        kind, names_rec, *clauses = children
        hands, listed, refs, seen = 1, {"starts": (), "reaches": (), "does": ()}, [], {}
        negated = False
        names = self.expand(names_rec)
        owner = f"`{names[0][0]}`" if names else "the agent"
        for clause in clauses:
            if not self.once(seen, clause, owner):
                continue
            if clause.word == "hands":
                hands = self.whole(clause.value, "the number of hands {n}",
                                   f"an agent has 0 to {MAX_NAMES:,} hands")
                hands = 1 if hands is None else hands
                continue
            value = clause.value
            if clause.word == "does":  # (negated, names)
                negated, value = value
            expanded = self.expand(value)
            listed[clause.word] = tuple(n for n, _ in expanded)
            refs += [(clause.word, n, p) for n, p in expanded]
        does, does_not = ((), listed["does"]) if negated else (listed["does"], ())
        return [Agent(name, kind, hands, listed["starts"], pos, tuple(refs), does, does_not,
                      listed["reaches"]) for name, pos in names]

    @rule
    def bench(self, meta, children) -> list[Bench]:
        """The benches of a line (a range names several), their room filled in by
        `room_block` (a bench line does not name it)."""
        kind, name_rec, *counts = children
        values = {"agentposes": 0, "itemposes": 0, "toolposes": 0}
        seen: dict = {}
        names = self.expand_name(name_rec)
        owner = f"bench `{names[0][0]}`" if names else "the bench"
        for c in counts:
            if self.once(seen, c, owner):
                words = c.word.replace("poses", " poses")
                count = self.whole(c.value, f"the number of {words} {{n}}",
                                   f"a bench has 0 to {MAX_NAMES:,} {words}")
                values[c.word] = count or 0
        return [Bench(name, kind, "", values["agentposes"], values["itemposes"],
                      values["toolposes"], pos) for name, pos in names]

    @rule
    def room_block(self, meta, children) -> list:
        name_tok, *benches = children
        room_name = str(name_tok)
        made = [attrs.evolve(b, room=room_name) for line in benches for b in line]
        return [Room(room_name, tuple(b.name for b in made), self.pos(name_tok)), *made]

    @rule
    def thing_line(self, meta, children) -> list[Thing]:
        kind, names_rec, *clauses = children
        names = self.expand(names_rec)
        owner = f"`{names[0][0]}`" if names else f"the {kind}"
        listed: dict[str, tuple[str, ...]] = {"for": (), "stored": ()}
        at: PoseRef | None = None
        refs: list[tuple[str, str, SourcePosition]] = []
        seen: dict = {}
        for clause in clauses:
            if not self.once(seen, clause, owner):
                continue
            if clause.word in listed:
                expanded = self.expand(clause.value)
                listed[clause.word] = tuple(n for n, _ in expanded)
                refs += [(clause.word, n, p) for n, p in expanded]
            elif clause.word == "at":
                ref = clause.value
                poses = self.pose_refs(ref)
                if len(poses) != 1 or isinstance(ref.name, Range):
                    self.problems.error("syntax", f"{owner} stands at one pose, not a range",
                                        self.pos(ref.meta), hint="write `at bench.itempose1`")
                elif poses:
                    at = poses[0]
        fixed = "fixed" in seen
        return [Thing(name, kind, listed["for"], listed["stored"], at, fixed, pos, tuple(refs))
                for name, pos in names]

    @rule
    def duration_entry(self, meta, children) -> list[Duration]:
        n, value = children
        number = self.number(value, f"the duration {{n}} of `{n}`")
        return [] if number is None else [Duration((str(n), number, self.span(n, value)))]

    @rule
    def durations_block(self, meta, children) -> list[Duration]:
        return [d for entry in children for d in entry]

    @rule
    def travel_block(self, meta, children) -> list[Travel]:
        values: dict[str, float] = {}
        seen: dict = {}
        for entry in children:
            if self.once(seen, entry, "`travel`"):
                value = self.number(entry.value, f"the travel time {{n}} ({entry.word})")
                # None: out of range, already reported; 0 stays 0 for check's bad-duration
                values[entry.word] = 1.0 if value is None else value
        missing = [k for k in ("within room", "between rooms") if k not in values]
        new = None
        if missing:
            self.problems.error("syntax", f"`travel` needs `{missing[0]} N`", self.pos(meta),
                                hint="write `travel { within room 5  between rooms 15 }`")
        else:
            new = Travel(values["within room"], values["between rooms"], self.pos(meta))
        if self.travel_pos is not None:
            self.problems.error("duplicate-block", "a second `travel` block",
                                self.pos(meta), hint="keep one `travel` block",
                                related=[("the first one", self.travel_pos)])
            return []
        if new is None:
            return []
        self.travel_pos = self.pos(meta)
        return [new]

    @rule
    def action_line(self, meta, children) -> list[ActionKind]:
        name_tok, family_tok, duration_tok = children
        family = str(family_tok)
        if family not in KIND_FAMILIES:
            guess = did_you_mean(family, KIND_FAMILIES)
            meant = f"; did you mean `{guess}`?" if guess else ""
            self.problems.error("unknown-name", f"unknown action family `{family}`{meant}",
                                self.pos(family_tok),
                                hint="an `action` line derives from manipulate or collaborate")
            return []
        duration = None
        if duration_tok is not None:
            duration = self.number(duration_tok.value, f"the duration {{n}} of `{name_tok}`")
        if duration is None:
            duration = DEFAULT_DURATIONS.get(family, 1.0)
        return [ActionKind(str(name_tok), family, duration,
                           f"derived from {family} by an `action` line", "file", self.pos(meta))]


def _unquote(token: Token) -> str:
    inner = str(token)[1:-1]
    return re.sub(r"\\(.)", lambda m: m.group(1) if m.group(1) in '"\\' else m.group(0), inner)
