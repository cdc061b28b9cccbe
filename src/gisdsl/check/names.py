"""Names: declared twice, reserved by PDDL or the domain, not portable, or clashing with
the objects and the actions the compiled PDDL generates."""

from __future__ import annotations

import re

from gisdsl.check.context import Context
from gisdsl.check.report import article
from gisdsl.diagnostics import SourcePosition
from gisdsl.model import RESERVED_NAMES, ActionKind, ProcessStep
from gisdsl.vocabulary import JOIN_ACTION, JOIN_RULE, PRECEDENCE_RULE, UPDATE_ACTION

# Predicates a derived action NAME creates (`process_step_NAME`) that the domain already has
# (besides the generated ones below).
_TAKEN_PREDICATE_SUFFIX = re.compile(r"(todo|done|connect|fetch_item|discard|manipulate|"
                                     r"collaboration)")
# The names the compiled PDDL makes from a pattern, in any form (docs/gpp-domain.md,
# "Generated names"): what each one is, for the message.
_GENERATED_NAMES = (
    (UPDATE_ACTION, "the activation action of a step with {}", "parent"),
    (JOIN_ACTION, "the partial join of {} (the --max-join form)", "input"),
    (PRECEDENCE_RULE, "the activation rule of a step with {}", "parent"),
    (JOIN_RULE, "the rule of a partial join of {} (the --max-join form)", "input"),
)


class NameChecks(Context):
    """Every name of the site, and every name the compiled PDDL makes from it."""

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
            how = (f"as {article(first[0])} and as {article(kind_word)}"
                   if first[0] != kind_word else f"both times as {article(kind_word)}")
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
                             f"already uses it, so it cannot name {article(kind_word)}", pos,
                             hint=f"rename it, e.g. `{name}1` or `my_{name}`")
            elif name.startswith("_"):
                self.r.warning("pddl-name", f"`{name}` starts with `_`, which many PDDL planners "
                               "do not accept in a name", pos,
                               hint=f"rename it, e.g. `x{name}`")
        for a in s.actions:
            if _taken_kind_name(a.name):
                self.r.error("reserved-name", f"`{a.name}` cannot name a derived action: "
                             f"{_why_taken(a.name)}", a.pos,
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
                    claim(p, f"{article(kind.replace('pose', ' pose'))} of bench `{b.name}`", b.pos)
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
                                 f"`{kind.source}` cannot be used: {_why_taken(kind.name)}",
                                 st.pos, hint=f"derive your own with `action "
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
                self.r.error("reserved-name", f"`{name}` cannot name {article(kind_word)}: the "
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


def _generated_meaning(name: str) -> str | None:
    """What the compiled PDDL uses `name` for, when it makes that name from a pattern."""
    for generated, meaning, noun in _GENERATED_NAMES:
        k = generated.count(name)
        if k is not None:
            return meaning.format(f"{k} {noun}" + ("" if k == "1" else "s"))
    return None


def _taken_kind_name(name: str) -> bool:
    """An action kind of this name would make an action or a predicate `process_step_NAME`
    that the domain already has, or its own name is one the PDDL generates (in any form:
    `process_step_join_type3` is a predicate of the partial-join form)."""
    return (name in RESERVED_NAMES or _TAKEN_PREDICATE_SUFFIX.fullmatch(name) is not None
            or _generated_meaning(name) is not None
            or _generated_meaning(f"process_step_{name}") is not None)


def _why_taken(name: str) -> str:
    meaning = _generated_meaning(name)
    if meaning is not None and name.startswith("process_step_"):
        return f"the compiled PDDL uses `{name}` for {meaning}"
    return f"the domain already has an action or a predicate `process_step_{name}` of that name"
