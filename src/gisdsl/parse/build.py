"""The tree walk: a lark `Transformer` with one method per rule of grammar/gis.lark.

The rules below a statement build plain records of what was written (`Names`, `Range`,
`Ref`, `Clause`, `StepLine`), and report nothing; each statement rule reads its records into
the model in the order of the text (a clause written twice is reported, and its second
value not read; a range is expanded, and its errors reported, where a statement uses it).
So the errors come out in the order of the file, once each, as they always have.

Parents: a step's parents are its `after` list; without one, the last step of the same item
declared so far (the previous step of the block, or, in a later block of the same item, the
item's last step of the earlier blocks); an item's very first step has none.
"""

from __future__ import annotations

import re
from collections import defaultdict

import attrs
from lark import Token, Transformer

from gisdsl.diagnostics import Collector, SourcePosition, did_you_mean
from gisdsl.model import (
    DEFAULT_DURATIONS,
    FAMILIES,
    POSE_KINDS,
    ActionKind,
    Agent,
    Bench,
    Execution,
    FailureRate,
    Noise,
    NOISE_DISTRIBUTIONS,
    PoseRef,
    ProcessStep,
    Room,
    Scenario,
    StepRef,
    Thing,
    Travel,
)
from gisdsl.parse.limits import DURATION_RULE, MAX_BOUND, MAX_DECIMALS, MAX_DURATION, MAX_NAMES, \
    bounded, fill, shown
from gisdsl.parse.records import Clause, Duration, Names, Range, Ref, StepLine, StepSpec

_POSE_SUFFIX = re.compile(r"(agentpose|itempose|toolpose)([0-9]+)")
_LIMITS_HINT = "check the number; docs/language.md (Limits) lists the ranges of every number"
_SPREAD_RULE = (f"a spread is at most 3 (lognormal) or 0.5 (normal), with at most "
                f"{MAX_DECIMALS} digits after the point")
_PROBABILITY_RULE = (f"a probability is from 0 to below 1, with at most {MAX_DECIMALS} "
                     "digits after the point")



def rule(method):
    """A rule method that also takes the tree's `meta`: `(self, meta, children)`.

    What `lark.v_args(meta=True)` does, without its wrapper object, which lark builds again
    at every lookup of the method (a quarter of the walk's time on a site of 4,000 steps):
    lark calls `method.visit_wrapper(method, data, children, meta)` when it is set."""
    method.visit_wrapper = _with_meta
    return method


def _with_meta(method, _data, children, meta):
    return method(meta, children)

Named = list[tuple[str, SourcePosition]]


class SiteBuilder(Transformer):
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

    # ---- positions -----------------------------------------------------------------------
    def pos(self, node) -> SourcePosition:
        if isinstance(node, Token):
            return SourcePosition(self.uri, node.line or 1, node.column or 1,
                                  node.end_line or node.line or 1, node.end_column or node.column or 1)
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
        hands, starts, refs, seen = 1, (), [], {}
        names = self.expand(names_rec)
        owner = f"`{names[0][0]}`" if names else "the agent"
        for clause in clauses:
            if not self.once(seen, clause, owner):
                continue
            if clause.word == "hands":
                hands = self.whole(clause.value, "the number of hands {n}",
                                   f"an agent has 0 to {MAX_NAMES:,} hands")
                hands = 1 if hands is None else hands
            else:  # starts
                listed = self.expand(clause.value)
                starts = tuple(n for n, _ in listed)
                refs += [("starts", n, p) for n, p in listed]
        return [Agent(name, kind, hands, starts, pos, tuple(refs)) for name, pos in names]

    @rule
    def bench(self, meta, children) -> Bench:
        """A bench, with its room filled in by `room_block` (a bench line does not name it)."""
        kind, bname, *counts = children
        values = {"agentposes": 0, "itemposes": 0, "toolposes": 0}
        seen: dict = {}
        for c in counts:
            if self.once(seen, c, f"bench `{bname}`"):
                words = c.word.replace("poses", " poses")
                count = self.whole(c.value, f"the number of {words} {{n}}",
                                   f"a bench has 0 to {MAX_NAMES:,} {words}")
                values[c.word] = count or 0
        return Bench(str(bname), kind, "", values["agentposes"], values["itemposes"],
                     values["toolposes"], self.pos(bname))

    @rule
    def room_block(self, meta, children) -> list:
        name_tok, *benches = children
        room_name = str(name_tok)
        made = [attrs.evolve(b, room=room_name) for b in benches]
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
        if family not in FAMILIES:
            guess = did_you_mean(family, FAMILIES)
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

    @rule
    def noise_line(self, meta, children) -> list[Noise]:
        """One `Noise` per name of the list (a range is one line per agent)."""
        names_rec, dist_tok, spread_tok = children
        names = self.expand(names_rec)
        distribution = str(dist_tok)
        spread = self.number(spread_tok, "the spread {n}", _SPREAD_RULE)
        if distribution not in NOISE_DISTRIBUTIONS:
            guess = did_you_mean(distribution, NOISE_DISTRIBUTIONS)
            meant = f"; did you mean `{guess}`?" if guess else ""
            self.problems.error("unknown-name", f"unknown distribution `{distribution}`{meant}",
                                self.pos(dist_tok),
                                hint="a noise is `lognormal S` (× exp(N(0, S))) or `normal S` "
                                     "(× N(1, S))")
            return []
        if spread is None:
            return []
        refs = (("distribution", distribution, self.pos(dist_tok)),
                ("spread", str(spread_tok), self.pos(spread_tok)))
        return [Noise(name, distribution, spread, pos, refs) for name, pos in names]

    @rule
    def fail_line(self, meta, children) -> list[FailureRate]:
        action_tok, by, probability_tok = children
        probability = self.number(probability_tok, "the probability {n}", _PROBABILITY_RULE)
        if probability is None:
            return []
        agents = self.expand(by.value) if by is not None else []
        refs = (("action", str(action_tok), self.pos(action_tok)),
                *(("by", n, p) for n, p in agents),
                ("probability", str(probability_tok), self.pos(probability_tok)))
        return [FailureRate(str(action_tok), probability, tuple(n for n, _ in agents),
                            self.pos(meta), refs)]

    @rule
    def execution_block(self, meta, children) -> list[Execution]:
        """At most one block; its lines in file order (check reports duplicate lines)."""
        lines = [obj for entry in children for obj in entry]
        if self.execution_pos is not None:
            self.problems.error("duplicate-block", "a second `execution` block",
                                self.pos(meta), hint="keep one `execution` block: move its "
                                "lines into the first one",
                                related=[("the first one", self.execution_pos)])
            return []
        self.execution_pos = self.pos(meta)
        return [Execution(tuple(x for x in lines if isinstance(x, Noise)),
                          tuple(x for x in lines if isinstance(x, FailureRate)),
                          self.pos(meta))]

    @rule
    def process_block(self, meta, children) -> list[ProcessStep]:
        return [st for block in children for st in block]

    @rule
    def item_block(self, meta, children) -> list[ProcessStep]:
        """The steps of a block, each step line for every item in turn (`a[1..2] { s1 .. s2 .. }`
        gives a1.s1, a2.s1, a1.s2, a2.s2); clauses are read once, so an error is reported once."""
        names_rec, *lines = children
        items = self.expand(names_rec)
        specs = [self.step_spec(line) for line in lines]
        out = []
        for spec in specs:
            for item, item_pos in items:
                parents, explicit = self.parents_of(item, spec.step.name, spec.after,
                                                    spec.step.pos)
                out.append(attrs.evolve(spec.step, item=item, parents=parents,
                                        explicit_after=explicit,
                                        ref_pos=(("item", item, item_pos), *spec.step.ref_pos)))
        if items:
            self.step_refs([r for spec in specs for r in spec.after], items[0][0], report=True)
        return out

    def parents_of(self, item: str, step: str, after: list[Ref], pos: SourcePosition
                   ) -> tuple[tuple[StepRef, ...], bool]:
        """The `after` list of the step for this item, else the item's last step so far."""
        if after:
            parents, explicit = tuple(self.step_refs(after, item)), True
        elif item in self.last_step and self.last_step[item] != step:
            # (a step declared twice does not follow itself: check reports the duplicate)
            parents, explicit = (StepRef(item, self.last_step[item], pos),), False
        else:
            parents, explicit = (), False
        self.last_step[item] = step
        return parents, explicit

    def step_spec(self, line: StepLine) -> StepSpec:
        """A step line read once: the step of no item yet, and its `after` references (the
        parents are resolved per item)."""
        step = str(line.step)
        read: dict[str, object] = {"with": [], "by": [], "at": [], "after": []}
        seen: dict = {}
        owner = f"step `{step}`"
        for clause in line.clauses:
            if not self.once(seen, clause, owner):
                continue
            if clause.word in ("with", "by"):
                read[clause.word] = self.expand(clause.value)
            elif clause.word == "at":
                read["at"] = [p for ref in clause.value for p in self.pose_refs(ref)]
            else:  # after
                read["after"] = list(clause.value)
        with_, by = read["with"], read["by"]
        refs = [("with", n, p) for n, p in with_] + [("by", n, p) for n, p in by]
        refs.append(("action", str(line.action), self.pos(line.action)))
        shared = ProcessStep(item="", name=step, action=str(line.action),
                             with_=tuple(n for n, _ in with_), by=tuple(n for n, _ in by),
                             at=tuple(read["at"]), pos=self.pos(line.step), ref_pos=tuple(refs))
        return StepSpec(shared, read["after"])

    def step_refs(self, refs: list[Ref], item: str, report: bool = False) -> list[StepRef]:
        """`step1` (the same item), `base.step1`, `corner[1..4].step2` (each item of the range).

        Errors (a range without a step, a bad range) are reported once, on the `report` call.
        """
        out = []
        for ref in refs:
            pos = self.pos(ref.meta)
            if ref.suffix is None:
                only = ref.name
                if isinstance(only, Range):
                    if report:
                        self.problems.error("syntax", "an `after` reference to a range needs a "
                                            "step", pos,
                                            hint=f"write `{only.base}[{only.lo}..{only.hi}].step1`")
                    continue
                out.append(StepRef(item, str(only), pos))
            elif report:
                self.expand_name(ref.name)  # a bad range is reported here, once
            else:
                out += [StepRef(name, str(ref.suffix), pos)
                        for name, _ in self.expand_quietly(ref.name)]
        return out


def _unquote(token: Token) -> str:
    inner = str(token)[1:-1]
    return re.sub(r"\\(.)", lambda m: m.group(1) if m.group(1) in '"\\' else m.group(0), inner)
