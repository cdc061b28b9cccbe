"""The state reached, as a situational problem for the planner.

The problem is the run's first problem (its objects, its constants) with a new initial state
and a new goal: the init is the facts that hold now (the done steps among them, the todo
frontier as the activations left it, where every agent and thing stands), in the first
problem's sections and order, with the facts the run added since under a section of their
own, sorted; the goal is the goal steps not done yet, or, with a horizon of `n_ps`, the
next `n_ps` of them in the process order (a topological order of the steps, ties in file
order). The state is quiescent (no action in flight: `dispatch`), so it is a plain PDDL
state. Printed by the one problem printer (`emit.printer.print_problem`).
"""

from __future__ import annotations

from typing import Iterable

import attrs
import networkx as nx

from gisdsl.emit.document import Fact as PddlFact
from gisdsl.emit.document import Fluent, NumericFact, Problem, Section
from gisdsl.model import Scenario
from gisdsl.simulate.state import State

StepKey = tuple[str, str]


def process_order(scenario: Scenario) -> tuple[StepKey, ...]:
    """The steps in a topological order of the process, ties in file order."""
    graph = nx.DiGraph()
    place = {s.key: n for n, s in enumerate(scenario.steps)}
    graph.add_nodes_from(place)
    graph.add_edges_from((p, s.key) for s in scenario.steps for p in s.parent_keys if p in place)
    return tuple(nx.lexicographical_topological_sort(graph, key=place.__getitem__))


def goal_steps(problem: Problem) -> tuple[StepKey, ...]:
    """The steps a problem's goal asks to be done (`(process_step_done i s)`)."""
    return tuple((g.args[0], g.args[1]) for g in problem.goal
                 if isinstance(g, PddlFact) and g.predicate == "process_step_done")


def remaining_goal(state: State, goal: Iterable[StepKey], order: Iterable[StepKey],
                   horizon: int | None = None) -> tuple[StepKey, ...]:
    """The goal steps not done, in process order; the first `horizon` of them if given."""
    done = state.done_steps()
    wanted = set(goal) - done
    left = tuple(k for k in order if k in wanted)
    left += tuple(sorted(wanted - set(left)))  # a goal step the process does not know
    return left[:horizon] if horizon else left


def state_problem(first: Problem, state: State, goal: Iterable[StepKey], name: str,
                  description: str) -> Problem:
    """`first` with `state` as its init and the steps `goal` to be done."""
    now = set(state.facts)
    sections = []
    for section in first.init:
        kept = []
        for f in section.facts:
            if isinstance(f, PddlFact):
                key = (f.predicate, *f.args)
                if key in now:
                    kept.append(f)
                    now.discard(key)
            elif isinstance(f, NumericFact):
                key = (f.fluent.function, *f.fluent.args)
                if key in state.fluents:
                    kept.append(NumericFact(f.fluent, state.fluents[key]))
            else:
                kept.append(f)
        if kept:
            sections.append(Section(section.title, tuple(kept)))
    if now:
        sections.append(Section("state reached: facts that hold since the problem began",
                                 tuple(PddlFact(f[0], f[1:]) for f in sorted(now))))
    known = {(f.fluent.function, *f.fluent.args) for s in first.init for f in s.facts
             if isinstance(f, NumericFact)}
    extra = [NumericFact(Fluent(k[0], k[1:]), v) for k, v in sorted(state.fluents.items())
             if k not in known]
    if extra:
        sections.append(Section("state reached: numeric values", tuple(extra)))
    return attrs.evolve(first, name=name, description=description, init=tuple(sections),
                        goal=tuple(PddlFact("process_step_done", k) for k in goal))


__all__ = ["process_order", "goal_steps", "remaining_goal", "state_problem"]
