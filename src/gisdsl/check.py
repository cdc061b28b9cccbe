"""The semantic pass: what spans several objects of a site (references, cycles, capacities).

`check` reports every error of the pass at once (a `GisError` that also carries the
warnings), and returns the warnings when there is no error. Warnings are for models that
parse and reference well but that no planner can solve (an item connected twice, a thing
with nowhere to be, a step nobody can do). `load` is parse + action kinds + check, the one
call the later stages make.

Every diagnostic has a stable `code` (listed in `ERROR_CODES` and `WARNING_CODES`, and in
docs/language.md), a position, and a hint that says how to fix it.
"""

from __future__ import annotations

import re
from collections import defaultdict
from pathlib import Path
from typing import Iterable, Mapping

import attrs
import networkx as nx
from rapidfuzz.distance import OSA

from gisdsl.diagnostics import Diagnostic, GisError, SourcePosition, did_you_mean, plural
from gisdsl.model import (
    DEFAULT_DURATIONS,
    DERIVABLE_FAMILIES,
    NOTHING,
    RESERVED_NAMES,
    ActionKind,
    Agent,
    PoseRef,
    ProcessStep,
    Scenario,
    Thing,
)
from gisdsl.parse import parse_file, parse_text, read_source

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

CLAUSES = ("at", "with", "by", "after")

# The initial state of the main problem holds at most this many facts (chosen by measurement:
# bench/compile_scale.py, docs/language.md (Limits)). A site beyond it is refused by `check`
# before emit writes anything.
MAX_FACTS = 5_000_000
# Predicates a derived action NAME creates (`process_step_NAME`) that the domain already has.
_TAKEN_PREDICATE_SUFFIX = re.compile(r"(todo|done|connect|fetch_item|discard|manipulate|"
                                     r"collaboration|precedence_type[0-9]+|join_type[0-9]+)")
_TAKEN_ACTION = re.compile(r"(update|join)_type[0-9]+")
# The names the compiled PDDL makes from a pattern, in any form (docs/gpp-domain.md,
# "Generated names"): what each one is, for the message.
_GENERATED_NAMES = (
    (re.compile(r"update_type([0-9]+)"), "the activation action of a step with {}", "parent"),
    (re.compile(r"join_type([0-9]+)"), "the partial join of {} (the --max-join form)", "input"),
    (re.compile(r"process_step_precedence_type([0-9]+)"),
     "the activation rule of a step with {}", "parent"),
    (re.compile(r"process_step_join_type([0-9]+)"),
     "the rule of a partial join of {} (the --max-join form)", "input"),
)


# ---- public API ------------------------------------------------------------------------------

def load(source: str | Path, strict: bool = False, *, text: str | None = None,
         kinds: Mapping[str, ActionKind] | None = None,
         ) -> tuple[Scenario, dict[str, ActionKind], list[Diagnostic]]:
    """Parse a `.gis` file (or `text`, shown as `source`), build its action kinds, check it.

    Returns (scenario, kinds, warnings); raises `GisError` (with `.sources`) on errors, and
    with `strict=True` on warnings too. `kinds` defaults to the installed plugins' kinds.
    """
    uri = str(source)
    if text is None:
        scenario = parse_file(source)
        shown = read_source(source)
    else:
        scenario = parse_text(text, uri)
        shown = text if isinstance(text, str) else bytes(text).decode("utf-8", "replace")
    all_kinds, plugin_notes = action_kinds_for(scenario, kinds)
    try:
        warnings = check(scenario, all_kinds, strict=strict, _extra=plugin_notes)
    except GisError as exc:
        exc.sources = {**(getattr(exc, "sources", None) or {}), uri: shown}
        raise
    return scenario, all_kinds, warnings


def load_text(text: str, uri: str = "<string>", strict: bool = False,
              kinds: Mapping[str, ActionKind] | None = None):
    """`load` for text in memory (tests, editors)."""
    return load(uri, strict, text=text, kinds=kinds)


def action_kinds_for(scenario: Scenario, kinds: Mapping[str, ActionKind] | None = None,
                     ) -> tuple[dict[str, ActionKind], list[Diagnostic]]:
    """The kinds a file may use: the plugins' (or `kinds`), then its own `action` lines,
    which win over a plugin's kind of the same name. Plugin problems come back as warnings."""
    notes: list[Diagnostic] = []
    if kinds is None:
        from gisdsl import plugins as hooks

        base = dict(hooks.action_kinds())
        for d in hooks.plugin_problems():
            notes.append(attrs.evolve(d, severity="warning"))
    else:
        base = dict(kinds)
    for action in scenario.actions:
        base[action.name] = action
    return base, notes


def check(scenario: Scenario, kinds: Mapping[str, ActionKind], strict: bool = False,
          _extra: Iterable[Diagnostic] = ()) -> list[Diagnostic]:
    """Every semantic error at once (raised as one `GisError`), else the list of warnings."""
    report = _Report()
    _Checker(scenario, dict(kinds), report).run()
    errors, warnings = report.split()
    if strict and warnings:
        errors += [attrs.evolve(w, severity="error",
                                hint=(w.hint + " " if w.hint else "") + "(an error with --strict)")
                   for w in warnings]
        warnings = []
    warnings += list(_extra)  # problems of the installed plugins, not of the file
    if errors:
        exc = GisError(errors + warnings)
        text = read_source(scenario.uri) if Path(scenario.uri).is_file() else None
        exc.sources = {scenario.uri: text} if text is not None else {}
        raise exc
    return warnings


# ---- collecting ------------------------------------------------------------------------------

class _Report:
    """Diagnostics keyed by what was written: a step block for four corners that names an
    unknown tool gives one error that lists the four steps, not four errors."""

    def __init__(self) -> None:
        self._entries: dict[tuple, list] = {}

    def add(self, severity: str, code: str, message: str, pos: SourcePosition | None,
            hint: str | None = None, related: Iterable[tuple[str, SourcePosition]] = (),
            subject: str | None = None, merge: str | None = None) -> None:
        """`merge` replaces the message in the key: diagnostics whose messages differ only in
        their subject (a cycle per item of a block) become one."""
        key = (severity, code, merge if merge is not None else message,
               pos.uri if pos else None, pos.line if pos else 0, pos.column if pos else 0)
        entry = self._entries.get(key)
        if entry is None:
            self._entries[key] = [severity, code, message, pos, hint, tuple(related), {}]
            entry = self._entries[key]
        if subject is not None:
            entry[6][subject] = None  # a dict: ordered, and a block of 5,000 items stays linear

    def error(self, code, message, pos, hint=None, related=(), subject=None, merge=None):
        self.add("error", code, message, pos, hint, related, subject, merge)

    def warning(self, code, message, pos, hint=None, related=(), subject=None, merge=None):
        self.add("warning", code, message, pos, hint, related, subject, merge)

    def split(self) -> tuple[list[Diagnostic], list[Diagnostic]]:
        out = []
        for severity, code, message, pos, hint, related, subjects in self._entries.values():
            if "{subject}" in message:
                message = message.replace("{subject}", _join(list(subjects)))
            out.append(Diagnostic(severity, code, message, pos, hint, related))
        out.sort(key=lambda d: (d.pos.line if d.pos else 0, d.pos.column if d.pos else 0))
        return [d for d in out if d.is_error], [d for d in out if not d.is_error]


def _join(subjects: list[str]) -> str:
    shown = [f"`{s}`" for s in subjects]
    if len(shown) <= 1:
        return shown[0] if shown else "it"
    if len(shown) <= 4:
        return ", ".join(shown[:-1]) + " and " + shown[-1]
    return ", ".join(shown[:3]) + f" and {len(shown) - 3} more"


def _list(names: Iterable[str], limit: int = 6) -> str:
    names = list(names)
    shown = ", ".join(f"`{n}`" for n in names[:limit])
    return shown + (f" and {len(names) - limit} more" if len(names) > limit else "")


def ref_position(node, clause: str, name: str) -> SourcePosition:
    """Where `name` was written in `clause` of `node` (from the parser's `ref_pos`)."""
    for c, n, pos in getattr(node, "ref_pos", ()):
        if c == clause and n == name:
            return pos
    return node.pos


def _fits(groups: Mapping[frozenset[str], list], free: Mapping[str, int]) -> list:
    """What does not fit when each member of a group takes one free place on one bench of its
    group: a max flow source -> group -> bench -> sink (groups, not members, keep it small).
    Returns the members left over, the last ones of each short group."""
    graph = nx.DiGraph()
    for i, (home, members) in enumerate(groups.items()):
        graph.add_edge("source", ("group", i), capacity=len(members))
        for b in home:
            graph.add_edge(("group", i), ("bench", b))
    for b, n in free.items():
        graph.add_edge(("bench", b), "sink", capacity=max(n, 0))
    if "sink" not in graph:
        return [m for members in groups.values() for m in members]
    _, flow = nx.maximum_flow(graph, "source", "sink")
    left = []
    for i, members in enumerate(groups.values()):
        placed = flow["source"][("group", i)]
        left += members[placed:]
    return left


# ---- the checks ------------------------------------------------------------------------------

class _Checker:
    def __init__(self, scenario: Scenario, kinds: dict[str, ActionKind], report: _Report):
        self.s = scenario
        self.kinds = kinds
        self.r = report
        # every user declaration by name: (kind word, node); the first one wins
        self.declared: dict[str, tuple[str, object]] = {}
        self.fetched = {st.item for st in scenario.steps if self.family(st) == "fetch"}
        # Built once, used by every diagnostic: a site with 5,000 misspelt references must
        # not scan every declaration (or fuzzy-match them) 5,000 times.
        self._known: dict[tuple, list[str]] = {}
        self._guesses: dict[tuple, str | None] = {}
        self._hints: dict[tuple, str] = {}
        self.workbenches = {b.name for b in scenario.benches if b.kind == "workbench"}
        self.handy_names = frozenset(a.name for a in scenario.agents if a.hands > 0)
        self.handless = [a.name for a in scenario.agents if a.hands == 0]

    # helpers
    def family(self, step: ProcessStep) -> str | None:
        """The step's family; None for an undefined (or wrongly derived) action."""
        kind = self.kinds.get(step.action)
        return kind.family if kind is not None and self.family_ok(kind) else None

    def known_for(self, thing: Thing) -> bool:
        """The thing has a `for` list and every name in it is an agent (else that is the error)."""
        return bool(thing.for_agents) and all(a in self.s.agent for a in thing.for_agents)

    def allowed(self, thing: str) -> frozenset[str] | None:
        """Who may handle a thing by its `for` list; None: everyone (no list, `nothing`, or a
        name that is not a thing, which is an error of its own)."""
        t = self.s.thing.get(thing) if thing != NOTHING else None
        return frozenset(t.for_agents) if t is not None and t.for_agents else None

    def lookup(self, name: str, want: tuple[str, ...], pos: SourcePosition, what: str,
               subject: str | None = None, allow_nothing: bool = False) -> object | None:
        """The declaration of `name` if it is one of `want`; else an unknown/wrong-kind error."""
        if allow_nothing and name == NOTHING:
            return NOTHING
        found = self.declared.get(name)
        if found is not None and found[0] in want:
            return found[1]
        if found is not None:
            kind_word = found[0]
            self.r.error("wrong-kind", f"`{name}` is {_article(kind_word)}, not {_article(what)}",
                         pos, hint=self._candidates_hint(want, what), subject=subject,
                         related=[(f"{kind_word} `{name}` is declared here", found[1].pos)])
            return None
        guess = self.guess(name, self.known(want, allow_nothing), key=(want, allow_nothing))
        meant = f"; did you mean `{guess}`?" if guess else ""
        self.r.error("unknown-name", f"unknown {what} `{name}`{meant}", pos,
                     hint=self._candidates_hint(want, what, allow_nothing), subject=subject)
        return None

    def known(self, want: tuple[str, ...], allow_nothing: bool = False) -> list[str]:
        """The declared names of the kinds in `want`, in file order (once per `want`)."""
        key = (want, allow_nothing)
        names = self._known.get(key)
        if names is None:
            names = [n for n, (k, _) in self.declared.items() if k in want]
            if allow_nothing:
                names.append(NOTHING)
            self._known[key] = names
        return names

    def guess(self, name: str, candidates: Iterable[str], key: object) -> str | None:
        """`did_you_mean`, once per distinct (name, candidate set): `key` names the set."""
        memo = (name, key)
        if memo not in self._guesses:
            self._guesses[memo] = did_you_mean(name, candidates)
        return self._guesses[memo]

    def _candidates_hint(self, want, what, allow_nothing=False) -> str:
        key = (want, what, allow_nothing)
        hint = self._hints.get(key)
        if hint is not None:
            return hint
        names = self.known(want, allow_nothing)
        if not names:
            hint = f"declare {_article(what)} first"
        elif len(names) == 1:
            hint = f"the only {what} is `{names[0]}`"
        else:
            hint = f"the {_plural_word(what)} are {_list(names, 8)}"
        self._hints[key] = hint
        return hint

    # the pass
    def run(self) -> None:
        if not self.size():
            return  # a site too large to write is refused at once, before the other checks
        self.declarations()
        self.reserved_and_pddl_names()
        self.object_collisions()
        self.generated_name_clashes()
        self.actions()
        self.agents()
        self.things()
        self.capacity()
        graph = self.steps()
        self.durations()
        if graph is not None:
            self.lifecycle(graph)

    # -- size ----------------------------------------------------------------------------
    def size(self) -> bool:
        """The initial state must stay within MAX_FACTS: counted here, from the model, before
        emit writes a single fact (the parser has already bounded agents, things, steps,
        poses and references), and said at the line that contributes the most."""
        groups = self.fact_groups()
        total = sum(n for n, _, _ in groups.values())
        if total <= MAX_FACTS:
            return True
        n, what, pos = max(groups.values(), key=lambda g: g[0])
        self.r.error("too-large", f"the initial state would hold {total:,} facts, more than the "
                     f"{MAX_FACTS:,} gisdsl writes: {n:,} of them are {what}", pos,
                     hint="name the agents (`by`) or the agent poses (`at BENCH.agentposeK`) "
                          "that may do the steps, or split the site; docs/language.md (Limits)")
        return False

    def fact_groups(self) -> dict[object, tuple[int, str, SourcePosition | None]]:
        """The facts of the main problem's initial state, counted (never listed) per line of
        the file that makes them: {key: (facts, what they are, where)}. Mirrors the sections
        of `emit.pddl.compile_problem` (tests/emit/test_fact_count.py keeps the two equal)."""
        s = self.s
        groups: dict[object, list] = {}

        def add(key, n: int, what: str, pos) -> None:
            if n:
                entry = groups.setdefault(key, [0, what, pos])
                entry[0] += n

        agentposes = sum(b.agentposes for b in s.benches)
        thingposes = sum(b.itemposes + b.toolposes for b in s.benches)
        hands = sum(a.hands for a in s.agents)
        for b in s.benches:
            add(("reach", b.name), (b.itemposes + b.toolposes) * b.agentposes,
                f"reachability facts of bench `{b.name}`", b.pos)
        work = sum(b.agentposes for b in s.benches if b.kind == "workbench")
        for t in s.things:
            homes = [n for n in dict.fromkeys([*t.stored, *([t.at.bench] if t.at else [])])
                     if n in s.bench and n not in self.workbenches]
            allowed = self.allowed(t.name)
            handlers = len(s.agents) if allowed is None else sum(a in s.agent for a in t.for_agents)
            add(("thing", t.pos), work + sum(s.bench[n].agentposes for n in homes) + handlers
                + (not t.fixed),
                "facts of the things declared here (where each may be put down, who may "
                "handle it)", t.pos)
        for st in s.steps:
            add(("step", st.pos), self.configurations(st) + bool(st.parents),
                f"configurations of the steps of this line ({st} and every item of its block)",
                st.pos)
        add("agents", hands + 2 * len(s.agents) + agentposes + thingposes + hands,
            "facts of the agents, their hands and the scene", s.pos)
        add("todo", sum(not st.parents for st in s.steps), "start steps to do", s.pos)
        if s.travel is not None:
            add("travel", agentposes * (agentposes - 1),
                f"travel times between every two of the {agentposes:,} agent poses", s.travel.pos)
        return {k: tuple(v) for k, v in groups.items()}

    def configurations(self, st: ProcessStep) -> int:
        """How many configuration facts `emit.pddl.configuration` writes for a step, from
        counts and `for` lists (no agent list per step)."""
        family = self.family(st)
        if family is None:
            return 0
        if family == "connect":
            return sum(r.kind is not None and r.index is not None for r in st.at)
        where = [self._agentposes(r) for r in st.at] or [("all",)]
        poses = self._pose_count(where[0])
        if family == "discard":
            return poses
        if family == "fetch":
            return self._able_count(st, [st.item]) * poses
        if family == "manipulate":
            return sum(self._able_count(st, [t, st.item]) for t in (st.with_ or (NOTHING,))) * poses
        tools = list(st.with_) + [NOTHING, NOTHING] if len(st.with_) != 1 else [st.with_[0]] * 2
        first, second = (self._able(tools[k], st.item) for k in (0, 1))
        size = len(self.handy_names)
        n1 = size if first is None else len(first)
        n2 = size if second is None else len(second)
        both = (n1 if second is None else n2 if first is None else len(first & second))
        if len(st.by) >= 2:
            pairs = 1
        elif len(st.by) == 1:
            b = st.by[0]
            in1 = b in (self.handy_names if first is None else first)
            in2 = b in (self.handy_names if second is None else second)
            pairs = in1 * (n2 - in2) + in2 * (n1 - in1)
        else:
            pairs = n1 * n2 - both
        other = where[min(1, len(where) - 1)]
        return pairs * (poses * self._pose_count(other) - self._pose_overlap(where[0], other))

    def _able(self, *things: str) -> frozenset[str] | None:
        """The agents with hands that may handle all `things`; None: every agent with hands."""
        out = None
        for t in things:
            limit = self.allowed(t)
            if limit is not None:
                out = (self.handy_names if out is None else out) & limit
        return out

    def _able_count(self, st: ProcessStep, things: list[str]) -> int:
        if st.by:
            return len(st.by)
        able = self._able(*things)
        return len(self.handy_names) if able is None else len(able)

    def _agentposes(self, ref: PoseRef) -> tuple:
        """What `Scenario.agentposes_at` gives, as a description: one pose, or a bench."""
        if ref.kind == "agentpose" and ref.index is not None:
            return ("pose", ref.bench, ref.index)
        return ("bench", ref.bench)

    def _pose_count(self, where: tuple) -> int:
        if where[0] == "all":
            return len(self.s.agentpose_names)
        if where[0] == "pose":
            return 1
        bench = self.s.bench.get(where[1])
        return bench.agentposes if bench is not None else 0

    def _pose_overlap(self, a: tuple, b: tuple) -> int:
        """How many agent poses two descriptions share (a collaboration needs two distinct)."""
        if a == b:
            return self._pose_count(a)
        if a[0] == "pose" and b[0] == "pose":
            return 0
        if a[0] == "pose" or b[0] == "all":
            a, b = b, a
        if b[0] != "pose":  # ("all", bench) or (bench, other bench)
            return self._pose_count(b) if a[0] == "all" else 0
        bench = self.s.bench.get(b[1])
        exists = bench is not None and 1 <= b[2] <= bench.agentposes
        return int(exists and (a[0] == "all" or a[1] == b[1]))

    # -- names ---------------------------------------------------------------------------
    def declarations(self) -> None:
        s = self.s
        nodes: list[tuple[str, object]] = (
            [(a.kind, a) for a in s.agents] + [("room", r) for r in s.rooms]
            + [("bench", b) for b in s.benches]
            + [(t.kind, t) for t in s.things]
        )
        for kind_word, node in nodes:
            name = node.name
            first = self.declared.get(name)
            if first is None:
                self.declared[name] = (kind_word, node)
                continue
            how = (f"as {_article(first[0])} and as {_article(kind_word)}"
                   if first[0] != kind_word else f"both times as {_article(kind_word)}")
            self.r.error("duplicate-name", f"`{name}` is declared twice, {how}", node.pos,
                         hint="give every agent, room, bench and thing its own name",
                         related=[(f"the first `{name}`", first[1].pos)])
        seen_steps: dict[tuple[str, str], ProcessStep] = {}
        for st in s.steps:
            if st.key in seen_steps:
                self.r.error("duplicate-name", "a step declared twice: {subject}", st.pos,
                             hint=f"rename one of them (e.g. `{st.name}b`)", subject=str(st),
                             related=[("the first one", seen_steps[st.key].pos)])
            else:
                seen_steps[st.key] = st
        seen_actions: dict[str, ActionKind] = {}
        for a in s.actions:
            if a.name in seen_actions:
                self.r.error("duplicate-name", f"action `{a.name}` is derived twice", a.pos,
                             hint="keep one `action` line per name",
                             related=[("the first one", seen_actions[a.name].pos)])
            seen_actions.setdefault(a.name, a)

    def reserved_and_pddl_names(self) -> None:
        s = self.s
        named: list[tuple[str, str, SourcePosition]] = [("scenario", s.name, s.pos)]
        named += [(a.kind, a.name, a.pos) for a in s.agents]
        named += [("room", r.name, r.pos) for r in s.rooms]
        named += [("bench", b.name, b.pos) for b in s.benches]
        named += [(t.kind, t.name, t.pos) for t in s.things]
        steps_seen = set()
        for st in s.steps:
            if st.name not in steps_seen:
                steps_seen.add(st.name)
                named.append(("step", st.name, st.pos))
        for kind_word, name, pos in named:
            if name in RESERVED_NAMES:
                self.r.error("reserved-name", f"`{name}` is a reserved name: PDDL or the domain "
                             f"already uses it, so it cannot name {_article(kind_word)}", pos,
                             hint=f"rename it, e.g. `{name}1` or `my_{name}`")
            elif name.startswith("_"):
                self.r.warning("pddl-name", f"`{name}` starts with `_`, which many PDDL planners "
                               "do not accept in a name", pos,
                               hint=f"rename it, e.g. `x{name}`")
        for a in s.actions:
            if _taken_kind_name(a.name):
                self.r.error("reserved-name", f"`{a.name}` cannot name a derived action: the "
                             f"domain already has an action or a predicate "
                             f"`process_step_{a.name}` of that name", a.pos,
                             hint=f"rename it, e.g. `my_{a.name}`")

    def object_collisions(self) -> None:
        """Generated PDDL objects (hands, poses) and step names must differ from each other
        and from agents and things: `pallet1_agentpose1` cannot also be an item."""
        s = self.s
        owners: dict[str, tuple[str, SourcePosition, bool]] = {}

        def claim(name: str, what: str, pos: SourcePosition, declared: bool = False) -> None:
            first = owners.get(name)
            if first is None:
                owners[name] = (what, pos, declared)
                return
            if first[0] == what or (declared and first[2]):
                return  # two declarations with one name are reported by `declarations`
            self.r.error("duplicate-name", f"the PDDL object `{name}` would be both {first[0]} "
                         f"and {what}", pos, hint="rename the one you declared; objects of a "
                         "PDDL problem need distinct names",
                         related=[(first[0], first[1])])

        for b in s.benches:
            for kind in ("agentpose", "itempose", "toolpose"):
                for p in b.poses(kind):
                    claim(p, f"{_article(kind.replace('pose', ' pose'))} of bench `{b.name}`", b.pos)
        for a in s.agents:
            for h in a.hand_names:
                claim(h, f"a hand of agent `{a.name}`", a.pos)
        for a in s.agents:
            claim(a.name, f"the {a.kind} `{a.name}`", a.pos, declared=True)
        for t in s.things:
            claim(t.name, f"the {t.kind} `{t.name}`", t.pos, declared=True)
        for st in s.steps:
            claim(st.name, f"the step name `{st.name}`", st.pos)

    def generated_name_clashes(self) -> None:
        """No PDDL object may be named like an action or predicate the compiled domain
        generates: unified-planning reads types, predicates, actions and objects as one
        namespace ("already defined"), and a clash breaks other planners too. Objects: the
        agents, things and steps, and the generated poses and hands. Domain names: the
        activation patterns of every form (`update_typeK`, `join_typeK` and their rules), the
        derived actions in play and their predicates `process_step_NAME`. (The auxiliary
        steps of partial joins, `<step>-joinN`, cannot be written in a `.gis` file at all.)"""
        s = self.s
        in_play = {a.name: (a, a.pos) for a in s.actions}
        for st in s.steps:
            kind = self.kinds.get(st.action)
            if kind is not None and kind.derived and kind.name not in in_play:
                in_play[kind.name] = (kind, st.pos)
                if _taken_kind_name(kind.name):
                    self.r.error("reserved-name", f"the action `{kind.name}` of plugin "
                                 f"`{kind.source}` cannot be used: the domain already has an "
                                 f"action or a predicate `process_step_{kind.name}` of that "
                                 "name", st.pos, hint=f"derive your own with `action "
                                 f"my_{kind.name} from {kind.family}`, or rename it in the plugin")
        domain: dict[str, tuple[str, SourcePosition]] = {}
        for kind, pos in in_play.values():
            pred = kind.configuration_predicate
            for name, what in ((kind.name, f"the action `{kind.name}`"),
                               (pred, f"the predicate `{pred}` of the action `{kind.name}`")):
                first = domain.setdefault(name, (what, pos))
                if first[0] != what:
                    self.r.error("duplicate-name", f"the PDDL name `{name}` would be both "
                                 f"{first[0]} and {what}", pos, hint="rename one of the actions",
                                 related=[(first[0], first[1])])
        first_step: dict[str, ProcessStep] = {}
        for st in s.steps:
            first_step.setdefault(st.name, st)
        named = [(a.kind, a.name, a.pos) for a in s.agents]
        named += [(t.kind, t.name, t.pos) for t in s.things]
        named += [("step", name, st.pos) for name, st in first_step.items()]
        for kind_word, name, pos in named:
            meaning = _generated_meaning(name)
            if meaning is not None:
                self.r.error("reserved-name", f"`{name}` cannot name {_article(kind_word)}: the "
                             f"compiled PDDL uses it for {meaning}", pos,
                             hint=f"rename it, e.g. `my_{name}`")
        objects = [(f"the {kind_word} `{name}`", name, pos) for kind_word, name, pos in named]
        objects += [(f"a pose of bench `{b.name}`", p, b.pos) for b in s.benches
                    for kind in ("agentpose", "itempose", "toolpose") for p in b.poses(kind)]
        objects += [(f"a hand of agent `{a.name}`", h, a.pos) for a in s.agents
                    for h in a.hand_names]
        for what, name, pos in objects:
            if name in domain:
                self.r.error("duplicate-name", f"the PDDL name `{name}` would be both {what} "
                             f"and {domain[name][0]}", pos,
                             hint="rename one of them: a PDDL name names one thing",
                             related=[(domain[name][0], domain[name][1])])

    # -- action kinds ----------------------------------------------------------------------
    def actions(self) -> None:
        for a in self.s.actions:
            if a.family not in DERIVABLE_FAMILIES:
                self.r.error("not-derivable", f"action `{a.name}` derives from `{a.family}`; only "
                             "manipulate and collaborate can be derived", a.pos,
                             hint=f"write `action {a.name} from manipulate`, or use `{a.family}` "
                                  "itself in the steps")
            if a.duration <= 0:
                self.r.error("bad-duration", f"action `{a.name}` lasts {a.duration:g}: a duration "
                             "must be positive", a.pos, hint="write e.g. `duration 1`")

    # -- agents and things -----------------------------------------------------------------
    def agents(self) -> None:
        for a in self.s.agents:
            for b in a.starts:
                self.lookup(b, ("bench",), ref_position(a, "starts", b), "bench")

    def things(self) -> None:
        s = self.s
        handy = [a.name for a in s.agents if a.hands > 0]
        if s.things and not handy:
            first = s.things[0]
            why = "has no agents" if not s.agents else "has no agent with hands"
            self.r.error("no-agent-for-thing", f"the site {why}: nobody may handle `{first.name}` "
                         "or any other thing", first.pos,
                         hint="declare e.g. `robot robot1` (an agent has 1 hand by default)")
        at_owner: dict[str, Thing] = {}
        for t in s.things:
            known = []
            for a in t.for_agents:
                agent = self.lookup(a, ("robot", "human"), ref_position(t, "for", a), "agent")
                if agent is not None:
                    known.append(agent)
            if t.for_agents and handy and len(known) == len(t.for_agents) \
                    and not any(a.hands > 0 for a in known):
                self.r.error("no-agent-for-thing", f"no agent may handle {t.kind} `{t.name}`: "
                             f"{_list(a.name for a in known)} {'has' if len(known) == 1 else 'have'}"
                             " no hands", t.pos,
                             hint=f"add an agent with hands to its `for` list, or give "
                                  f"`{known[0].name}` `hands 1`")
            for b in t.stored:
                bench = self.lookup(b, ("bench",), ref_position(t, "stored", b), "bench")
                if bench is not None and not _pose_count(bench, t.pose_kind):
                    self.r.error("no-poses-of-kind", f"{t.kind} `{t.name}` is stored on `{b}`, "
                                 f"which has no {t.pose_kind.replace('pose', ' poses')}",
                                 ref_position(t, "stored", b),
                                 hint=f"give `{b}` `{t.pose_kind}s N`, or store the {t.kind} "
                                      "elsewhere", related=[(f"bench `{b}`", bench.pos)])
            if t.at is not None:
                ok = self.pose_ref(t.at, want=(t.pose_kind,), what=f"{t.kind} `{t.name}`",
                                   need_index=True)
                if ok:
                    name = t.at.pose_name
                    if name in at_owner:
                        other = at_owner[name]
                        self.r.error("pose-taken", f"`{t.at}` holds `{other.name}` already: "
                                     f"`{t.name}` cannot stand there too in the main scene",
                                     t.at.pos, hint="place it at another pose",
                                     related=[(f"`{other.name}` is placed here", other.at.pos)])
                    else:
                        at_owner[name] = t

    def pose_ref(self, ref: PoseRef, want: tuple[str | None, ...], what: str,
                 need_index: bool = False, subject: str | None = None) -> bool:
        """A pose reference names a known bench, a pose kind it `want`s (None: the whole
        bench) and an index the bench has."""
        bench = self.lookup(ref.bench, ("bench",), ref.pos, "bench", subject=subject)
        if bench is None:
            return False
        kinds = [k for k in want if k]
        expected = " or ".join(_article(k.replace("pose", " pose")) for k in kinds)
        if None in want:
            expected = "a bench" + (f" or {expected}" if expected else "")
        examples = " or ".join([f"`{ref.bench}`"] * (None in want)
                               + [f"`{ref.bench}.{k}1`" for k in kinds])
        if ref.kind is None and (need_index or None not in want):
            self.r.error("wrong-pose-kind", f"{what} needs {expected} of `{ref.bench}`, not the "
                         "whole bench", ref.pos, hint=f"write {examples}", subject=subject)
            return False
        if ref.kind is None:
            return True
        if ref.kind not in want:
            self.r.error("wrong-pose-kind", f"{what} needs {expected}, not "
                         f"{_article(ref.kind.replace('pose', ' pose'))} (`{ref}`)", ref.pos,
                         hint=f"write {examples}", subject=subject)
            return False
        count = _pose_count(bench, ref.kind)
        if not 1 <= (ref.index or 0) <= count:
            words = ref.kind.replace("pose", " pose")
            has = f"has {plural(count, words)}" if count else f"has no {words}s"
            fix = (f"use `{ref.bench}.{ref.kind}1`" + (f"..`{ref.kind}{count}`" if count > 1 else "")
                   + f", or give the bench `{ref.kind}s {ref.index}`" if count else
                   f"give `{ref.bench}` `{ref.kind}s {max(ref.index or 1, 1)}`")
            self.r.error("pose-out-of-range", f"`{ref}` is out of range: `{ref.bench}` {has}",
                         ref.pos, hint=fix, subject=subject,
                         related=[(f"bench `{ref.bench}`", bench.pos)])
            return False
        return True

    def capacity(self) -> None:
        """The main scene must fit: things on distinct poses of their benches, agents on
        distinct agent poses of their `starts` benches."""
        s = self.s
        benches = s.bench
        # things that need a pose of their own in the main scene
        needing = [t for t in s.things
                   if not (t.kind == "item" and t.name in self.fetched and t.at is None)
                   and (t.stored or t.at is not None)]
        reported = False
        # the plain case first: things stored on one bench only, with a message about it
        by_bench: dict[tuple[str, str], list[Thing]] = defaultdict(list)
        for t in needing:
            if t.at is not None and t.at.bench in benches:
                by_bench[(t.at.bench, t.pose_kind)].append(t)
            elif t.at is None and len(set(t.stored)) == 1 and t.stored[0] in benches:
                by_bench[(t.stored[0], t.pose_kind)].append(t)
        for (b, kind), things in by_bench.items():
            count = _pose_count(benches[b], kind)
            if count and len(things) > count:
                reported = True
                words = kind.replace("pose", " pose")
                self.r.error("over-capacity", f"bench `{b}` has {plural(count, words)}, "
                             f"but {len(things)} {things[0].kind}s must stand on it: "
                             f"{_list(t.name for t in things)}", benches[b].pos,
                             hint=f"give `{b}` `{kind}s {len(things)}`, or store some of them "
                                  "on another bench",
                             related=[(f"`{t.name}` is stored here", t.pos) for t in things[:3]])
        # things stored on several benches: they must fit together (a flow over the benches)
        if not reported:
            for kind in ("itempose", "toolpose"):
                taken: dict[str, set[str]] = defaultdict(set)
                for t in needing:
                    ref = t.at
                    if ref is not None and ref.bench in benches and ref.kind == kind \
                            and 1 <= (ref.index or 0) <= _pose_count(benches[ref.bench], kind):
                        taken[ref.bench].add(ref.pose_name)
                groups: dict[frozenset[str], list[Thing]] = defaultdict(list)
                for t in needing:
                    if t.at is None and t.pose_kind == kind:
                        home = frozenset(b for b in t.stored if b in benches)
                        if home:
                            groups[home].append(t)
                if not any(len(g) > 1 for g in groups):
                    continue  # one bench each: the count above is exact
                free = {b: _pose_count(benches[b], kind) - len(taken[b])
                        for g in groups for b in g}
                homeless = _fits(groups, free)
                if homeless:
                    names = [t.name for t in homeless]
                    where = sorted({b for t in homeless for b in t.stored})
                    self.r.error("over-capacity", f"the things stored on {_list(where)} do not "
                                 f"fit on their free poses: no place is left for {_list(names)}",
                                 homeless[0].pos, hint="add item or tool poses to those benches, "
                                 "or store the things on more benches")
        # agents, on distinct agent poses of their `starts` benches (or of any bench)
        if s.agents:
            for a in s.agents:
                if a.starts and all(b in benches for b in a.starts) \
                        and not any(benches[b].agentposes for b in a.starts):
                    self.r.error("over-capacity", f"agent `{a.name}` starts at {_list(a.starts)}, "
                                 "which have no agent poses", a.pos,
                                 hint="give those benches `agentposes N`, or widen `starts`")
            groups = defaultdict(list)
            nowhere = []
            anywhere = frozenset(b for b in benches if benches[b].agentposes)  # no `starts`
            for a in s.agents:
                home = (frozenset(b for b in a.starts if b in benches and benches[b].agentposes)
                        if a.starts else anywhere)
                if home:
                    groups[home].append(a)
                elif not a.starts:
                    nowhere.append(a)  # (an agent whose `starts` have no poses is reported above)
            stuck = nowhere + _fits(groups, {b: benches[b].agentposes for g in groups for b in g})
            if stuck:
                total = len(s.agentpose_names)
                self.r.error("over-capacity", f"the agents cannot stand on distinct agent poses "
                             f"(the site has {plural(total, 'agent pose')}): no place is left for "
                             f"{_list(a.name for a in stuck)}", stuck[0].pos,
                             hint="add agent poses to the benches, or widen the agents' `starts`")
        # a bench nobody can reach (the things on each bench gathered in one pass)
        on_bench: dict[str, list[str]] = defaultdict(list)
        for t in s.things:
            for b in dict.fromkeys([*t.stored, *([t.at.bench] if t.at is not None else [])]):
                on_bench[b].append(t.name)
        for b in s.benches:
            if b.agentposes:
                continue
            users = on_bench.get(b.name)
            if users:
                self.r.warning("unreachable", f"bench `{b.name}` has no agent poses, so nobody can "
                               f"reach {_list(users)} on it", b.pos,
                               hint=f"give `{b.name}` `agentposes 1`")

    # -- the process -----------------------------------------------------------------------
    def steps(self) -> nx.DiGraph | None:
        s = self.s
        keys = {st.key for st in s.steps}
        steps_of: dict[str, list[str]] = defaultdict(list)
        for st in s.steps:
            if st.name not in steps_of[st.item]:
                steps_of[st.item].append(st.name)
        graph = nx.DiGraph()
        graph.add_nodes_from(keys)
        for st in s.steps:
            subject = str(st)
            self.lookup(st.item, ("item",), ref_position(st, "item", st.item), "item",
                        subject=subject)
            self.step_action(st)
            for parent in st.parents:
                if parent.key in keys:
                    graph.add_edge(parent.key, st.key)
                    continue
                if parent.item not in steps_of and self.declared.get(parent.item, ("",))[0] != "item":
                    self.lookup(parent.item, ("item",), parent.pos, "item", subject=subject)
                    continue
                names = steps_of.get(parent.item, [])
                guess = did_you_mean(parent.step, names)
                meant = f"; did you mean `{parent.item}.{guess}`?" if guess else ""
                has = f"has the steps {_list(names)}" if names else "has no steps"
                self.r.error("unknown-name", f"unknown step `{parent}`{meant}", parent.pos,
                             hint=f"`{parent.item}` {has}", subject=subject)
        if nx.is_directed_acyclic_graph(graph):
            return graph  # (the components below are for saying where a cycle is)
        cyclic = False
        order = {st.key: i for i, st in reversed(list(enumerate(s.steps)))}  # first declaration
        components = sorted(nx.strongly_connected_components(graph),
                            key=lambda c: min(order[k] for k in c))
        for component in components:
            first = min(component, key=order.__getitem__)
            if len(component) == 1 and not graph.has_edge(first, first):
                continue
            cyclic = True
            sub = graph.subgraph(component)
            cycle = nx.find_cycle(sub, source=first)
            path = [cycle[0][0]] + [v for _, v in cycle]
            text = " -> ".join(f"{i}.{n}" for i, n in path)
            closing = s.step[cycle[-1][1]]  # the step whose parent closes the loop
            parent_key = cycle[-1][0]
            ref = next((p for p in closing.parents if p.key == parent_key), None)
            pos = ref.pos if ref is not None else closing.pos
            implicit = "" if closing.explicit_after else (" (a step without `after` follows the "
                                                           "previous step of its item)")
            self.r.error("cycle", "a step depends on itself: {subject}" + implicit, pos,
                         hint="remove one of these `after` references", subject=text,
                         merge="cycle" + implicit,
                         related=[(f"`{i}.{n}`", s.step[(i, n)].pos) for i, n in path[:-1]])
        return None if cyclic else graph

    def step_action(self, st: ProcessStep) -> None:
        subject = str(st)
        kind = self.kinds.get(st.action)
        pos = ref_position(st, "action", st.action)
        if kind is not None and self.family(st) is None:
            return  # the `action` line is wrong, and already reported
        if kind is None:
            self.undefined_action(st, pos, subject)
            return
        family = kind.family
        allowed = {"connect": ("at",), "fetch": ("by", "at"), "discard": ("at",),
                   "manipulate": ("with", "by", "at"), "collaborate": ("with", "by", "at")}[family]
        present = {"with": st.with_, "by": st.by, "at": st.at}
        for clause, values in present.items():
            if values and clause not in allowed:
                where = {"with": f"with {', '.join(st.with_)}", "by": f"by {', '.join(st.by)}",
                         "at": "at"}[clause]
                pos = ref_position(st, clause, values[0]) if clause != "at" else st.at[0].pos
                why = {"connect": "connect takes only `at BENCH.itemposeK` (any agent that may "
                                  "handle the item does it)",
                       "discard": "discard takes only `at BENCH[.agentposeK]`",
                       "fetch": "fetch takes `by AGENT` and `at BENCH[.agentposeK]`"}[family]
                self.r.error("clause-not-allowed", f"`{where}` does not fit `{st.action}` "
                             f"(a {family} step)", pos, hint=f"remove it: {why}", subject=subject)
        agents = [self.lookup(a, ("robot", "human"), ref_position(st, "by", a), "agent",
                              subject=subject) for a in st.by] if "by" in allowed else []
        tools = [self.lookup(t, ("tool",), ref_position(st, "with", t), "tool", subject=subject,
                             allow_nothing=True) for t in st.with_] if "with" in allowed else []
        item = self.s.thing.get(st.item)

        if family == "connect":
            if not st.at:
                self.r.error("clause-missing", f"the connect step {{subject}} needs "
                             "`at BENCH.itemposeK`: where the item joins the assembly", st.pos,
                             hint="write e.g. `step1 connect at workbench1.itempose1`",
                             subject=subject)
            elif len(st.at) > 1:
                self.r.error("clause-count", "a connect step joins its item at one item pose, "
                             f"not {len(st.at)}", st.at[1].pos, hint="keep one `at` pose",
                             subject=subject)
            else:
                self.pose_ref(st.at[0], ("itempose",), "a connect step", need_index=True,
                              subject=subject)
            return
        if family in ("fetch", "discard", "manipulate"):
            if len(st.at) > 1:
                self.r.error("clause-count", f"a {family} step happens at one bench or agent "
                             f"pose, not {len(st.at)}", st.at[1].pos,
                             hint="keep one `at`; `at BENCH` already means every agent pose of it",
                             subject=subject)
            for ref in st.at[:1]:
                self.pose_ref(ref, (None, "agentpose"), f"a {family} step", subject=subject)
        if family == "fetch":
            for a in agents:
                if a is not None and item is not None and self.known_for(item) \
                        and a.name not in item.for_agents:
                    self.r.error("agent-may-not-handle", f"`{a.name}` may not handle item "
                                 f"`{item.name}`, which the fetch step {{subject}} puts in its hand",
                                 ref_position(st, "by", a.name), subject=subject,
                                 hint=f"add `{a.name}` to the item's `for` list, or pick another "
                                      "agent", related=[(f"item `{item.name}`", item.pos)])
        if family == "manipulate":
            for a in agents:
                for t in tools:
                    if isinstance(t, Thing) and a is not None and self.known_for(t) \
                            and a.name not in t.for_agents:
                        self.r.error("agent-may-not-handle", f"`{a.name}` may not handle tool "
                                     f"`{t.name}` (it is for {_list(t.for_agents)})",
                                     ref_position(st, "by", a.name), subject=subject,
                                     hint=f"add `{a.name}` to the `for` list of `{t.name}`, or "
                                          f"let {_list(t.for_agents)} do the step",
                                     related=[(f"tool `{t.name}`", t.pos)])
        if family == "collaborate":
            self.collaboration(st, agents, tools)

    def undefined_action(self, st: ProcessStep, pos: SourcePosition, subject: str) -> None:
        """An action no kind provides: the hint says how to define it, from the family the
        step's shape asks for (two agents, tools or places: collaborate), with a known kind
        of that shape when one is close. Only when the `action` is a name of the site (`wiht
        driver` reads as step `wiht`, action `driver`) is the step's name taken for a
        misspelt clause."""
        declared = self.declared.get(st.action)
        clause = min(CLAUSES, key=lambda c: OSA.distance(st.name, c))
        if (declared is not None or st.action == NOTHING) and st.name not in CLAUSES \
                and OSA.distance(st.name, clause) <= 2:
            what = f"{_article(declared[0])}" if declared is not None else "the empty hand"
            self.r.error("undefined-action", f"`{st.action}` is {what}, not an action kind",
                         pos, subject=subject,
                         hint=f"`{st.name}` looks like a misspelt `{clause}`: a word that is not a "
                              f"clause starts a new step `{st.name}` whose action is `{st.action}`")
            return
        pair = max(len(st.by), len(st.with_), len(st.at)) == 2
        family = "collaborate" if pair else "manipulate"
        shaped = [k for k, v in self.kinds.items()
                  if (v.family == "collaborate") == pair and self.family_ok(v)]
        guess = self.guess(st.action, shaped, key=("kinds", pair))
        meant = f"; did you mean `{guess}`?" if guess else ""
        why = (" (two agents, tools or places: a collaboration, `with T1, T2 by A1, A2 at P1, "
               "P2`)" if pair else "")
        self.r.error("undefined-action", f"action `{st.action}` is not defined: no installed "
                     f"plugin provides it and no `action` line derives it{meant}", pos,
                     hint=f"define it with `action {st.action} from {family} duration 1`{why}, "
                          "or install the plugin that provides it (`gisdsl plugins` lists "
                          "them); docs/language.md (Action lines) has the syntax",
                     subject=subject)

    @staticmethod
    def family_ok(kind: ActionKind) -> bool:
        """A kind a step may use: not one an `action` line derives from a wrong family."""
        return not (kind.source == "file" and kind.derived
                    and kind.family not in DERIVABLE_FAMILIES)

    def collaboration(self, st: ProcessStep, agents: list, tools: list) -> None:
        subject = str(st)
        for clause, values, rule in (("with", st.with_, "`with T1, T2` (a tool or `nothing` each)"),
                                     ("at", st.at, "`at P1, P2` (a bench or agent pose each)")):
            if len(values) != 2:
                pos = st.pos if not values else (ref_position(st, clause, values[0])
                                                 if clause == "with" else values[0].pos)
                code = "clause-missing" if not values else "clause-count"
                self.r.error(code, f"a collaboration needs two of each: `{clause}` has "
                             f"{len(values)}", pos, hint=f"write {rule}", subject=subject)
        if st.by and len(st.by) != 2:
            self.r.error("clause-count", f"a collaboration is done by two agents: `by` has "
                         f"{len(st.by)}", ref_position(st, "by", st.by[0]),
                         hint="write `by A1, A2`, or leave `by` out for every pair that may",
                         subject=subject)
        if len(st.by) == 2 and st.by[0] == st.by[1]:
            self.r.error("same-agent-twice", f"a collaboration needs two different agents: "
                         f"`{st.by[0]}` is named twice", ref_position(st, "by", st.by[0]),
                         hint="name two different agents in `by`", subject=subject)
        if len(st.with_) == 2 and st.with_[0] == st.with_[1] != NOTHING:
            self.r.error("same-tool-twice", f"both agents cannot hold the same tool "
                         f"`{st.with_[0]}`", ref_position(st, "with", st.with_[0]),
                         hint="give each agent its own tool, or `nothing`", subject=subject)
        for ref in st.at[:2]:
            self.pose_ref(ref, (None, "agentpose"), "a collaboration", subject=subject)
        if len(st.at) == 2:
            a, b = st.at
            same = a.pose_name is not None and a.pose_name == b.pose_name
            bench = self.s.bench.get(a.bench)
            lonely = (a.kind is None and b.kind is None and a.bench == b.bench and bench is not None
                      and bench.agentposes < 2)
            if same or lonely:
                self.r.error("same-pose-twice", "the two agents of a collaboration cannot stand on "
                             f"one agent pose (`{a}` and `{b}`)", b.pos,
                             hint="name two different agent poses, or a bench with two",
                             subject=subject)
        for i, (a, t) in enumerate(zip(agents, tools)):
            if isinstance(t, Thing) and a is not None and self.known_for(t) \
                    and a.name not in t.for_agents:
                self.r.error("agent-may-not-handle", f"`{a.name}` may not handle tool `{t.name}` "
                             f"(it is for {_list(t.for_agents)})",
                             ref_position(st, "by", a.name), subject=subject,
                             hint="swap the tools, or change the tool's `for` list")

    def durations(self) -> None:
        valid = set(DEFAULT_DURATIONS) | set(self.kinds)
        seen: dict[str, SourcePosition] = {}
        for name, value, pos in self.s.durations:
            if name in seen:
                self.r.error("duplicate-name", f"the duration of `{name}` is given twice", pos,
                             hint="keep one entry", related=[("the first one", seen[name])])
            seen.setdefault(name, pos)
            if name not in valid:
                guess = did_you_mean(name, valid)
                meant = f"; did you mean `{guess}`?" if guess else ""
                self.r.error("unknown-name", f"unknown action `{name}` in `durations`{meant}", pos,
                             hint=f"durations name the generic actions ({', '.join(DEFAULT_DURATIONS)})"
                                  " or an action kind")
            if value <= 0:
                self.r.error("bad-duration", f"`{name}` lasts {value:g}: a duration must be "
                             "positive", pos, hint=f"write e.g. `{name} 1`")
        t = self.s.travel
        if t is not None and (t.within_room <= 0 or t.between_rooms <= 0):
            self.r.error("bad-duration", "travel times must be positive", t.pos,
                         hint="write e.g. `travel { within room 5  between rooms 15 }`")

    # -- warnings: models no planner can solve ------------------------------------------------
    def lifecycle(self, graph: nx.DiGraph) -> None:
        s = self.s
        steps_by_item: dict[str, list[ProcessStep]] = defaultdict(list)
        for st in s.steps:
            steps_by_item[st.item].append(st)

        for t in s.things:
            fetched = t.kind == "item" and t.name in self.fetched
            if not fetched and not t.stored and t.at is None:
                self.r.warning("thing-nowhere", f"{t.kind} `{t.name}` has nowhere to be: no "
                               "`stored`, no `at`" + (", and no step fetches it"
                                                       if t.kind == "item" else ""), t.pos,
                               hint=f"add `stored BENCH` (or `at BENCH.{t.pose_kind}K`)"
                                    + (", or a fetch step" if t.kind == "item" else ""))
            if fetched and (t.stored or t.at is not None):
                fetch = next(st for st in steps_by_item[t.name] if self.family(st) == "fetch")
                self.r.warning("fetch-but-placed", f"item `{t.name}` is fetched by `{fetch}` but "
                               "also has `stored`/`at`: it would be in the scene before it is "
                               "fetched", fetch.pos,
                               hint="remove `stored`/`at` from the item, or the fetch step",
                               related=[(f"item `{t.name}`", t.pos)])

        # The connect, fetch and discard steps of its own item before each step: bit sets
        # over each item's own events, carried along the graph in topological order per item
        # (one global bit set per step was quadratic: 50,000 connects made 50,000-bit ints).
        # An item's entry is dropped once the order is past the item's last step, since no
        # later step can use it, and a step's sets are freed once its children have them.
        events: dict[str, list[ProcessStep]] = defaultdict(list)
        bit: dict[tuple[str, str], int] = {}
        for st in s.steps:
            if self.family(st) in ("connect", "fetch", "discard") and st.key not in bit:
                bit[st.key] = 1 << len(events[st.item])
                events[st.item].append(st)
        order = list(nx.topological_sort(graph))
        last = {key[0]: i for i, key in enumerate(order)}
        waiting = {key: graph.out_degree(key) for key in order}
        carried: dict[tuple[str, str], dict[str, int]] = {}
        own_before: dict[tuple[str, str], int] = {}
        for i, key in enumerate(order):
            sets: dict[str, int] = {}
            for parent in graph.predecessors(key):
                for item, mask in carried[parent].items():
                    sets[item] = sets.get(item, 0) | mask
                if parent in bit:
                    sets[parent[0]] = sets.get(parent[0], 0) | bit[parent]
                waiting[parent] -= 1
                if not waiting[parent]:
                    del carried[parent]
            own_before[key] = sets.get(key[0], 0)
            if waiting[key]:
                carried[key] = {item: mask for item, mask in sets.items() if last[item] > i}

        def earlier(item: str, mask: int) -> list[ProcessStep]:
            out = []
            while mask:
                low = mask & -mask
                out.append(events[item][low.bit_length() - 1])
                mask ^= low
            return out

        for st in s.steps:
            family = self.family(st)
            if family is None:
                continue
            item = s.thing.get(st.item)
            if item is None or item.kind != "item":
                continue
            own = earlier(st.item, own_before.get(st.key, 0))
            connects = [a for a in own if self.family(a) == "connect"]
            fetches = [a for a in own if self.family(a) == "fetch"]
            discards = [a for a in own if self.family(a) == "discard"]
            subject = str(st)

            if family == "connect" and connects:
                self.r.warning("reconnect", f"a second connect of the same item in {{subject}}: "
                               f"its step `{connects[0].name}` already connected it, and a "
                               "connected item cannot be grasped any more", st.pos, subject=subject,
                               hint="remove one of the connect steps, or make it a manipulate step",
                               related=[(f"`{connects[0]}`", connects[0].pos)])
            if family == "discard" and connects:
                self.r.warning("connected-item", f"a discard of a connected item in {{subject}}: its "
                               f"step `{connects[0].name}` connected it, so it cannot be grasped "
                               "any more",
                               st.pos, subject=subject, hint="discard it before connecting it",
                               related=[(f"`{connects[0]}`", connects[0].pos)])
            if discards and not any(own_before[f.key] & bit[d.key] for d in discards
                                    for f in fetches):
                self.r.warning("after-discard", f"work on a discarded item in {{subject}}: its step "
                               f"`{discards[0].name}` discarded it before", st.pos, subject=subject,
                               hint="fetch the item again first, or drop the discard step",
                               related=[(f"`{discards[0]}`", discards[0].pos)])
            if item.name in self.fetched and family != "fetch" and not fetches \
                    and not item.stored and item.at is None:
                self.r.warning("before-fetch", "the item may not be there yet for {subject}: no "
                               "fetch step of the item comes before it", st.pos, subject=subject,
                               hint="add the fetch step to its `after` list")
            if item.fixed and family in ("connect", "discard") and not fetches:
                self.r.warning("fixed-thing", "the item is `fixed`, so nobody can grasp it for "
                               "{subject}", st.pos, subject=subject,
                               hint="remove `fixed` from the item, or this step",
                               related=[(f"item `{st.item}`", item.pos)])
            if family in ("manipulate", "collaborate"):
                for t in st.with_:
                    tool = s.thing.get(t)
                    if tool is not None and tool.kind == "tool" and tool.fixed:
                        self.r.warning("fixed-thing", f"tool `{t}` is `fixed`: nobody can pick it "
                                       f"up for {{subject}}", ref_position(st, "with", t),
                                       subject=subject, hint="remove `fixed` from the tool")
                if st.at:
                    self.item_there(st, item, connects)
            for ref in st.at:
                bench = s.bench.get(ref.bench)
                if bench is not None and bench.agentposes == 0:
                    self.r.warning("unreachable", f"{{subject}} happens at `{ref.bench}`, which has "
                                   "no agent poses: nobody can stand there", ref.pos,
                                   subject=subject, hint=f"give `{ref.bench}` `agentposes 1`")
            self.able_agents(st, family, item)

    def item_there(self, st: ProcessStep, item: Thing, connects: list[ProcessStep]) -> None:
        """A manipulation works on an item at a thing pose of the bench it happens at."""
        s = self.s
        bench_name = st.at[0].bench
        bench = s.bench.get(bench_name)
        if bench is None:
            return
        subject = str(st)
        targets = {c.at[0].bench for c in connects if c.at}
        if targets:
            if bench_name not in targets:
                where = ", ".join(f"`{b}`" for b in sorted(targets))
                self.r.warning("item-not-there", f"the item is not at `{bench_name}` for {{subject}}: "
                               f"its step `{connects[0].name}` connected it at {where}",
                               st.at[0].pos, subject=subject,
                               hint=f"do the step at {where}",
                               related=[(f"`{connects[0]}`", connects[0].pos)])
            return
        if item.fixed:
            places = {item.at.bench} if item.at is not None else set(item.stored)
        else:
            places = set(item.stored) | ({item.at.bench} if item.at is not None else set())
            places |= self.workbenches
        places = {p for p in places if p in s.bench and s.bench[p].itemposes > 0}
        if bench_name not in places:
            self.r.warning("item-not-there", f"the item can never lie at `{bench_name}` for "
                           "{subject}", st.at[0].pos,
                           subject=subject,
                           hint="do it at a workbench with item poses, at a bench the item is "
                                "stored on, or after connecting it there")

    def able_agents(self, st: ProcessStep, family: str, item: Thing) -> None:
        """Someone must be able to do the step: an agent with a hand that may hold what the
        step needs held.

        Without `by`, the able agents are the agents with hands, cut down by the `for` lists
        of what is held: set operations over those lists, not a test of every agent per step
        (which made this check quadratic on a large site).
        """
        s = self.s
        subject = str(st)
        needed = 2 if family == "collaborate" else 1
        if st.by:
            pool = [s.agent[a] for a in st.by if a in s.agent]
            if len(pool) != len(st.by):
                return  # an unknown agent is already an error
            # who may hold what is an error of its own (agent-may-not-handle); here: hands
            if family == "collaborate" and len(set(st.by)) < 2:
                return
            if len({a.name for a in pool if a.hands > 0}) >= needed:
                return
            handless = [a.name for a in pool if a.hands == 0]
        else:
            if not s.agents:
                return
            pool = s.agents
            if family == "manipulate":
                tools = [self.allowed(t) for t in (st.with_ or (NOTHING,))]
                any_tool = None if any(t is None for t in tools) else set().union(*tools)
                limits = [self.allowed(item.name), any_tool]
            elif family == "collaborate":
                limits = []
            else:
                limits = [self.allowed(item.name)]
            able = self.handy_names
            for limit in limits:
                if limit is not None:
                    able = able & limit
            if len(able) >= needed:
                return
            handless = self.handless
        held = family in ("connect", "fetch", "discard")
        if handless and len(handless) == len(pool):
            what = ("hold " + _list(t for t in st.with_ if t != NOTHING)
                    if family in ("manipulate", "collaborate") and any(t != NOTHING for t in st.with_)
                    else f"hold `{item.name}`" if held else "use a hand")
            why = f"{_list(handless)} {'has' if len(handless) == 1 else 'have'} no hands to {what}"
        elif family == "collaborate":
            why = "a collaboration needs two agents with hands"
        else:
            why = "no agent with hands may handle what it must hold"
        self.r.warning("no-able-agent", f"no agent can do {{subject}}: {why}",
                       ref_position(st, "by", st.by[0]) if st.by else st.pos, subject=subject,
                       hint="give the agent `hands 1`, or let another agent do the step")


def _generated_meaning(name: str) -> str | None:
    """What the compiled PDDL uses `name` for, when it makes that name from a pattern."""
    for pattern, meaning, noun in _GENERATED_NAMES:
        m = pattern.fullmatch(name)
        if m:  # the digits as written: a 400-digit K is still a name, not a number
            return meaning.format(f"{m[1]} {noun}" + ("" if m[1] == "1" else "s"))
    return None


def _taken_kind_name(name: str) -> bool:
    """An action kind of this name would make an action or a predicate `process_step_NAME`
    that the domain already has."""
    return (name in RESERVED_NAMES or _TAKEN_ACTION.fullmatch(name) is not None
            or _TAKEN_PREDICATE_SUFFIX.fullmatch(name) is not None)


def estimated_facts(scenario: Scenario, kinds: Mapping[str, ActionKind]) -> int:
    """The number of facts of the main problem's initial state, counted from the model."""
    checker = _Checker(scenario, dict(kinds), _Report())
    return sum(n for n, _, _ in checker.fact_groups().values())


def _pose_count(bench, kind: str) -> int:
    """How many poses of a kind a bench has, without building their names (once per
    reference, that was quadratic in the size of a large bench)."""
    return {"agentpose": bench.agentposes, "itempose": bench.itemposes,
            "toolpose": bench.toolposes}[kind]


def _plural_word(word: str) -> str:
    return word + ("es" if word.endswith(("ch", "s", "sh", "x")) else "s")


def _article(word: str) -> str:
    return ("an " if word[:1] in "aeiou" else "a ") + word


__all__ = ["check", "load", "load_text", "action_kinds_for", "ref_position", "estimated_facts",
           "ERROR_CODES", "WARNING_CODES", "MAX_FACTS"]
