"""The simulated shop floor's state: ground facts and numeric fluents, and ground actions.

A state is what a PDDL initial state is (true ground atoms, numeric fluent values), so it
turns back into a problem (`replan`) and is read from one (`State.from_facts`). A ground
action is one plan step with its conditions and effects instantiated: at-start, over-all
and at-end conditions, at-start and at-end effects. Effects of one instant apply as PDDL
2.1 and VAL apply them: the deletes first, then the adds.

`inconsistencies` names what would make a state unphysical (a thing in two places, an agent
at two poses, a done step with a parent not done, an item connected twice): the property
every state handed to a planner must have.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Iterable, Mapping

import attrs

from gisdsl.check.site import Site
from gisdsl.emit.pddl import object_types
from gisdsl.model import NOTHING
from gisdsl.planners.floor import INVARIANT, Floor

if TYPE_CHECKING:
    from gisdsl.emit.document import Problem

Fact = tuple[str, ...]  # ("at", "robot1", "workbench1_agentpose1")


@attrs.frozen
class Literal:
    fact: Fact
    positive: bool = True

    def __str__(self) -> str:
        atom = f"({' '.join(self.fact)})"
        return atom if self.positive else f"(not {atom})"


@attrs.frozen
class GroundAction:
    """One plan step, instantiated: who does it, what must hold, what it changes."""

    name: str
    args: tuple[str, ...]
    family: str  # navigate, grasp, ..., manipulate, collaborate, update, join
    agents: tuple[str, ...] = ()
    at_start: tuple[Literal, ...] = ()
    over_all: tuple[Literal, ...] = ()
    at_end: tuple[Literal, ...] = ()
    start_effects: tuple[Literal, ...] = ()
    end_effects: tuple[Literal, ...] = ()

    @property
    def conditions(self) -> tuple[Literal, ...]:
        return self.at_start + self.over_all + self.at_end

    def __str__(self) -> str:
        return f"({' '.join((self.name, *self.args))})"


class State:
    """Mutable during a run: the facts that hold now and the numeric fluents' values."""

    __slots__ = ("facts", "fluents")

    def __init__(self, facts: Iterable[Fact] = (), fluents: Mapping[Fact, float] | None = None):
        self.facts: set[Fact] = set(facts)
        self.fluents: dict[Fact, float] = dict(fluents or {})

    @classmethod
    def from_problem(cls, problem: "Problem") -> "State":
        """A problem's initial state (`emit.reader.read_problem`)."""
        return cls(((f.predicate, *f.args) for f in problem.state()),
                   {(k.function, *k.args): v for k, v in problem.fluents().items()})

    def copy(self) -> "State":
        return State(self.facts, self.fluents)

    def holds(self, literal: Literal) -> bool:
        return (literal.fact in self.facts) == literal.positive

    def unmet(self, literals: Iterable[Literal]) -> list[Literal]:
        return [lit for lit in literals if (lit.fact in self.facts) != lit.positive]

    def apply(self, effects: Iterable[Literal]) -> None:
        """One instant's effects: deletes, then adds (an add wins over a delete)."""
        effects = tuple(effects)
        for lit in effects:
            if not lit.positive:
                self.facts.discard(lit.fact)
        for lit in effects:
            if lit.positive:
                self.facts.add(lit.fact)

    def done_steps(self) -> frozenset[tuple[str, str]]:
        return frozenset((f[1], f[2]) for f in self.facts if f[0] == "process_step_done")

    def __eq__(self, other: object) -> bool:
        return isinstance(other, State) and (self.facts, self.fluents) == (other.facts,
                                                                           other.fluents)

    __hash__ = None  # mutable


def inconsistencies(state: State, site: Site) -> list[str]:
    """What is physically wrong with a quiescent state (no action in flight), one line each;
    empty when it is consistent. Checked: each thing in at most one place (exactly one
    unless it was never fetched or was discarded), each agent at exactly one agent pose and
    a pose free exactly when nobody stands on it, each hand holding exactly one thing or
    `nothing`, every done step's parents done, and no item connected twice: a connected
    item sits on its target (and nowhere else: not back in a hand), no longer moveable;
    and what of the floor check's invariants a state itself can break (`Floor.broken`)."""
    scenario = site.scenario
    out: list[str] = []
    places: dict[str, list[str]] = {}
    for f in state.facts:
        if f[0] == "at" and len(f) == 3:
            places.setdefault(f[1], []).append(f[2])
    agents = set(scenario.agent_names)
    agentposes = set(scenario.agentpose_names)
    for agent in scenario.agent_names:
        poses = sorted(p for p in places.get(agent, ()) if p in agentposes)
        if len(poses) != 1:
            out.append(f"agent {agent} is at {len(poses)} agent poses: "
                       f"{', '.join(poses) or 'none'}")
    for pose in scenario.agentpose_names:
        standing = sorted(a for a in agents if pose in places.get(a, ()))
        free = ("free", pose) in state.facts
        if len(standing) > 1:
            out.append(f"agent pose {pose} holds {len(standing)} agents: {', '.join(standing)}")
        if free == bool(standing):
            out.append(f"agent pose {pose} is {'free' if free else 'not free'} with "
                       f"{len(standing)} agents on it")
    unplaced = _may_be_nowhere(site, state.done_steps())
    for thing in scenario.things:
        where = sorted(places.get(thing.name, ()))
        if len(where) > 1:
            out.append(f"{thing.name} is in {len(where)} places: {', '.join(where)}")
        elif not where and thing.name not in unplaced:
            out.append(f"{thing.name} is nowhere")
    for hand in scenario.hand_names:
        held = sorted(t for t, ps in places.items() if hand in ps and t not in agents)
        if len(held) != 1:
            out.append(f"hand {hand} holds {len(held)} things: {', '.join(held) or 'none'}")
    done = state.done_steps()
    for step in scenario.steps:
        if step.key in done:
            missing = [f"{i}.{s}" for i, s in step.parent_keys if (i, s) not in done]
            if missing:
                out.append(f"{step} is done but its parent{'s' if len(missing) > 1 else ''} "
                           f"{', '.join(missing)} {'are' if len(missing) > 1 else 'is'} not")
    for step in scenario.steps:
        if step.key in done and site.family_of(step) == "connect":
            target = step.at[0].pose_name if step.at else None
            if target and target not in places.get(step.item, ()):
                out.append(f"{step.item} is connected ({step}) but not on its target {target}")
            if ("thing_moveable", step.item) in state.facts:
                out.append(f"{step.item} is connected ({step}) but still moveable")
    out += [f"{what} (the floor: {INVARIANT[code].text})"
            for code, what in Floor(state.facts, object_types(scenario)).broken]
    return out


def _may_be_nowhere(site: Site, done: frozenset) -> set[str]:
    """Things with no tracked place: items a fetch step brings (before it is done) and items
    a done discard step dropped."""
    out = set()
    for step in site.scenario.steps:
        family = site.family_of(step)
        if family == "fetch" and step.key not in done:
            out.add(step.item)
        elif family == "discard" and step.key in done:
            out.add(step.item)
    out.discard(NOTHING)
    return out


__all__ = ["Fact", "Literal", "GroundAction", "State", "inconsistencies"]
