"""The rules below a statement, and the readers of what they hold.

The record rules build plain records of what was written (`Names`, `Range`, `Ref`, `Clause`,
`StepLine`) and report nothing; the readers (`number`, `whole`, `expand`, `pose_refs`,
`once`) are called by the statement rules where they use a record, so that an error is
reported once, in the order of the file. The statement rules are in `parse.build` (the
site's lines), `parse.execution` and `parse.process` (those blocks).
"""

from __future__ import annotations

import re

from lark import Token, Transformer

from gisdsl.diagnostics import Collector, SourcePosition, did_you_mean
from gisdsl.model import POSE_KINDS, PoseRef
from gisdsl.parse.fast import Span
from gisdsl.parse.limits import DURATION_RULE, MAX_BOUND, MAX_DECIMALS, MAX_DURATION, MAX_NAMES, \
    bounded, fill, shown
from gisdsl.parse.records import Clause, Names, Range, Ref, StepLine

_POSE_SUFFIX = re.compile(r"(agentpose|itempose|toolpose)([0-9]+)")
_LIMITS_HINT = "check the number; docs/language.md (Limits) lists the ranges of every number"


def rule(method):
    """A rule method that also takes the tree's `meta`: `(self, meta, children)`.

    What `lark.v_args(meta=True)` does, without its wrapper object, which lark builds again
    at every lookup of the method (a quarter of the walk's time on a site of 4,000 steps):
    lark calls `method.visit_wrapper(method, data, children, meta)` when it is set."""
    method.visit_wrapper = with_meta
    return method


def with_meta(method, _data, children, meta):
    return method(meta, children)


Named = list[tuple[str, SourcePosition]]


class RecordReader(Transformer):
    """The record rules and the readers every statement rule uses. It expects `uri` and
    `problems` (a `Collector`) to be set by the builder."""

    uri: str
    problems: Collector

    # ---- positions -----------------------------------------------------------------------
    def pos(self, node) -> SourcePosition:
        kind = type(node)
        if kind is Token:
            return SourcePosition(self.uri, node.line or 1, node.column or 1,
                                  node.end_line or node.line or 1, node.end_column or node.column or 1)
        if kind is Span:  # the fast reading's place: its first and last token
            first, last = node.first, node.last
            if first is None:
                return SourcePosition(self.uri, 1, 1)
            return SourcePosition(self.uri, first.line, first.column, last.end_line,
                                  last.end_column)
        meta = getattr(node, "meta", node)
        if meta is None or getattr(meta, "empty", True):
            return SourcePosition(self.uri, 1, 1)
        return SourcePosition(self.uri, meta.line, meta.column, meta.end_line, meta.end_column)

    def span(self, first, last) -> SourcePosition:
        a, b = self.pos(first), self.pos(last)
        return SourcePosition(self.uri, a.line, a.column, b.end_line, b.end_column)

    # ---- the records below the statements --------------------------------------------------
    @rule
    def names(self, meta, children) -> Names:
        return Names(tuple(children))

    @rule
    def range(self, meta, children) -> Range:
        base, lo, _, hi = children
        return Range(base, lo, hi, meta)

    @rule
    def pose_ref(self, meta, children) -> Ref:
        return Ref(children[0], children[1] if len(children) > 1 else None, meta)

    step_ref = pose_ref

    def _kind(self, children) -> str:
        return str(children[0])

    agent_kind = bench_kind = thing_kind = pose_count_kind = _kind

    def _clause(word: str, *, many: bool = False):
        @rule
        def build(self, meta, children) -> Clause:
            value = tuple(children) if many else (children[0] if children else None)
            return Clause(word, value, meta)
        return build

    hands_clause = _clause("hands")
    starts_clause = _clause("starts")
    reaches_clause = _clause("reaches")
    step_by_clause = _clause("by", many=True)
    for_clause = _clause("for")
    stored_clause = _clause("stored")
    place_clause = _clause("at")
    fixed_clause = _clause("fixed")
    with_clause = _clause("with")
    by_clause = _clause("by")
    at_clause = _clause("at", many=True)
    after_clause = _clause("after", many=True)
    travel_within = _clause("within room")
    travel_between = _clause("between rooms")
    duration_clause = _clause("duration")
    del _clause

    @rule
    def does_clause(self, meta, children) -> Clause:
        """`does KINDS` or `does not KINDS`: the value is (negated, names)."""
        negated, names = children
        return Clause("does", (negated is not None, names), meta)

    @rule
    def agent_role(self, meta, children) -> Names:
        """One role of `by`: its alternatives (`operator1 or operator2`), as a names list."""
        return Names(tuple(children))

    @rule
    def pose_count(self, meta, children) -> Clause:
        kind, number = children
        return Clause(kind, number, meta)

    def step(self, children) -> StepLine:
        step_tok, action_tok, *clauses = children
        return StepLine(step_tok, action_tok, tuple(clauses))

    @rule
    def scenario_line(self, meta, children) -> tuple:
        name_tok, title_tok = children
        return name_tok, title_tok, self.pos(meta)

    # ---- numbers, names and clauses, read where a statement uses them -----------------------
    def number(self, token: Token, what: str, rule: str = DURATION_RULE) -> float | None:
        """A duration or travel time (or a spread, a probability: `rule` says which): at most
        MAX_DURATION, at most MAX_DECIMALS decimals (check holds a spread or a probability to
        its own, smaller limit, and says why).

        Checked on the digits before any float is made: `float` of a 400-digit number is
        `inf`, and more decimals than the output writes would turn 1e-7 into a duration 0.
        """
        text = str(token)
        digits, _, decimals = text.partition(".")
        if len(decimals.rstrip("0")) > MAX_DECIMALS or bounded(digits, MAX_DURATION) is None \
                or float(text) > MAX_DURATION:
            self.problems.error("out-of-range", f"{fill(what, text)} is out of range: "
                                f"{rule}", self.pos(token), hint=_LIMITS_HINT)
            return None
        return float(text)

    def whole(self, token: Token, what: str, rule: str, high: int = MAX_NAMES) -> int | None:
        """A count or a range bound: a whole number from 0 to `high`, read exactly (no float:
        `int(float("1" + "0" * 400))` is an OverflowError, and 10**17 + 1 is not exact)."""
        text = str(token)
        digits, _, decimals = text.partition(".")
        if decimals.strip("0"):
            below = bounded(digits, 10**15)
            fix = (f"write `{below}` or `{below + 1}`" if below is not None
                   else f"write a whole number: {rule}")
            self.problems.error("syntax", f"{fill(what, None)} must be a whole number, not "
                                f"`{shown(text)}`", self.pos(token), hint=fix)
            return None
        value = bounded(digits, high)
        if value is None:
            self.problems.error("out-of-range", f"{fill(what, text)} is out of range: {rule}",
                                self.pos(token), hint=_LIMITS_HINT)
        return value

    def expand(self, names: Names) -> Named:
        """A `names` list with ranges expanded, each name with the place it was written."""
        out: Named = []
        for entry in names.entries:
            out.extend(self.expand_name(entry))
        return out

    def expand_name(self, entry: Token | Range) -> Named:
        if isinstance(entry, Token):
            return [(str(entry), self.pos(entry))]
        written = entry.written  # as the file has it
        lo, hi = (self.whole(t, "the range bound {n}", f"in `{written}`, a bound is a whole "
                             f"number from 0 to {MAX_BOUND:,}", high=MAX_BOUND)
                  for t in (entry.lo, entry.hi))
        if lo is None or hi is None:
            return []
        if lo > hi:
            self.problems.error("bad-range", f"the range `{written}` is empty: it counts "
                                "down", self.pos(entry.meta),
                                hint=f"write `{entry.base}[{entry.hi}..{entry.lo}]`")
            return []
        if hi - lo + 1 > MAX_NAMES:
            self.problems.error("bad-range", f"the range `{written}` names {hi - lo + 1:,} "
                                f"things: a range names at most {MAX_NAMES:,}",
                                self.pos(entry.meta),
                                hint="check the bounds")
            return []
        pos = self.pos(entry.meta)
        return [(f"{entry.base}{k}", pos) for k in range(lo, hi + 1)]

    def expand_quietly(self, entry: Token | Range) -> Named:
        """`expand_name` without reporting: the `report` pass of step_refs does that once."""
        saved = self.problems
        self.problems = Collector()
        try:
            return self.expand_name(entry)
        finally:
            self.problems = saved

    def pose_refs(self, ref: Ref) -> list[PoseRef]:
        """`bench`, `bench.agentpose2`, `bench[1..2].itempose1`: one PoseRef per bench."""
        suffix = ref.suffix
        kind = index = None
        if suffix is not None:
            match = _POSE_SUFFIX.fullmatch(str(suffix))
            if match is None:
                guess = did_you_mean(re.sub(r"[0-9]+$", "", str(suffix)), POSE_KINDS)
                digits = re.search(r"[0-9]+$", str(suffix))
                meant = f"; did you mean `{guess}{digits.group(0) if digits else 1}`?" if guess else ""
                self.problems.error("syntax", f"`{suffix}` is not a pose{meant}", self.pos(suffix),
                                    hint="a pose is agentposeK, itemposeK or toolposeK, "
                                         "e.g. `pallet1.itempose2`")
            else:
                kind, index = match.group(1), bounded(match.group(2), MAX_NAMES)
                if index is None:
                    self.problems.error("out-of-range", f"the pose index of `{shown(str(suffix))}`"
                                        f" is out of range: a bench has at most {MAX_NAMES:,} "
                                        "poses of a kind", self.pos(suffix),
                                        hint=f"write e.g. `{kind}1`")
        pos = self.pos(ref.meta)
        return [PoseRef(bench, kind, index, pos) for bench, _ in self.expand_name(ref.name)]

    def once(self, seen: dict, clause: Clause, owner: str) -> bool:
        """A clause written twice in one line is an error; the first one counts."""
        word = clause.word
        if word in seen:
            self.problems.error("duplicate-clause", f"`{word}` is given twice for {owner}",
                                self.pos(clause.meta), hint="keep one of them",
                                related=[(f"the first `{word}`", self.pos(seen[word]))])
            return False
        seen[word] = clause.meta
        return True
