"""The alternatives of a process step: who may do it, with what, at which agent poses, and the
roles' facts of a site that says who may do what where (issue 18). The emitter writes one
configuration fact for each alternative; `check` counts them (its fact estimate and the
`too-large` limit) on a site with roles, where a count from the numbers of agents and poses
alone would miss the agents a `does` or a `reaches` leaves out. One definition for both,
so the estimate is the number of facts emit writes."""

from __future__ import annotations

from typing import Callable, Iterable, Iterator

import attrs

from gisdsl.model import NOTHING, ProcessStep, Scenario

MOVES = ("navigate", "grasp", "release")  # the moves a `may_*` fact allows


def handlers(scenario: Scenario, step: ProcessStep, things: Iterable[str]) -> tuple[str, ...]:
    """`by` as written, else every agent with hands that may handle all the things."""
    if step.by:
        return step.by
    order = scenario.agent_order
    allowed = None  # every agent with hands, the same tuple for every step
    for thing in things:
        t = scenario.thing.get(thing) if thing != NOTHING else None
        if t is not None and t.for_agents:  # narrowed by its `for` list, not agent by agent
            may = set(t.for_agents) if allowed is None else set(t.for_agents) & set(allowed)
            allowed = sorted((a for a in may if a in order and scenario.agent[a].hands > 0),
                             key=order.__getitem__)
    return scenario.handy_agent_names if allowed is None else tuple(allowed)


def agents_for_step(scenario: Scenario, step: ProcessStep,
                    things: Iterable[str]) -> tuple[str, ...]:
    """`by` as written, else every agent that may handle all the involved things; of them,
    those whose `does` lets them do the step (`check` says when a `by` agent may not)."""
    agents = handlers(scenario, step, things)
    if not scenario.restricted_agents:
        return agents
    return tuple(a for a in agents if scenario.agent[a].may_do(step.action))


def reach_of(scenario: Scenario) -> Callable[[str, tuple[str, ...]], tuple[str, ...]]:
    """`reach(agent, poses)`: the poses of those the agent can get to (all, on a site
    without `reaches`, as before)."""
    if not any(a.reaches for a in scenario.agents):
        return lambda agent, poses: poses
    bench_of = scenario.bench_of_agentpose

    def reach(agent: str, poses: tuple[str, ...]) -> tuple[str, ...]:
        a = scenario.agent[agent]
        return poses if not a.reaches else tuple(p for p in poses
                                                 if bench_of.get(p) in a.reaches)
    return reach


def step_agentposes(scenario: Scenario, step: ProcessStep, index: int = 0) -> tuple[str, ...]:
    """The agent poses of the `index`-th `at` of a step (every one without `at`)."""
    if not step.at:
        return scenario.agentpose_names
    ref = step.at[min(index, len(step.at) - 1)]
    return scenario.agentposes_at(ref)


def alternatives(scenario: Scenario, family: str, step: ProcessStep) -> Iterator[tuple[str, ...]]:
    """The arguments after the item and the step of each configuration fact of a step, one
    at a time (check counts them without holding them)."""
    i = step.item
    if family == "connect":
        yield from ((ref.pose_name,) for ref in step.at if ref.pose_name)
        return
    poses = step_agentposes(scenario, step)
    reach = reach_of(scenario)
    if family == "fetch":
        yield from ((a, p) for a in agents_for_step(scenario, step, [i]) for p in reach(a, poses))
    elif family == "discard":
        yield from ((p,) for p in poses)
    elif family == "manipulate":
        yield from ((t, a, p) for t in step.with_ or (NOTHING,)
                    for a in agents_for_step(scenario, step, [t, i]) for p in reach(a, poses))
    else:  # collaborate: two agents, two poses, two things
        t1, t2 = ((list(step.with_) + [NOTHING, NOTHING])[:2] if len(step.with_) != 1
                  else (step.with_[0],) * 2)
        second = step_agentposes(scenario, step, 1)
        yield from ((a1, a2, p1, p2, t1, t2) for a1, a2 in _pairs(scenario, step, t1, t2)
                    for p1 in reach(a1, poses) for p2 in reach(a2, second) if p1 != p2)


def _pairs(scenario: Scenario, step: ProcessStep, t1: str, t2: str) -> list[tuple[str, str]]:
    """The two agents of each alternative of a collaboration, each holding its tool."""
    if step.by_roles:  # a role with alternatives: every pair of two different agents
        first, second = (tuple(a for a in role if scenario.agent[a].may_do(step.action))
                         for role in step.by_roles[:2])
        return [(a1, a2) for a1 in first for a2 in second if a1 != a2]
    if len(step.by) >= 2:
        return [(step.by[0], step.by[1])]
    anyone = attrs.evolve(step, by=())
    first = agents_for_step(scenario, anyone, [t1, step.item])
    second = agents_for_step(scenario, anyone, [t2, step.item])
    pairs = [(a1, a2) for a1 in first for a2 in second if a1 != a2]
    return [p for p in pairs if step.by[0] in p] if len(step.by) == 1 else pairs


def uses_roles(scenario: Scenario, family_of: Callable[[ProcessStep], str | None]) -> bool:
    """Whether the site says who may do what where beyond the `for` lists and the
    configurations: an agent with `does` or `reaches`, or a connect or a discard with
    `by`. Only then do the domain and the problems carry the `may_*` facts, so a site
    without them compiles to the very text it did before."""
    return bool(scenario.restricted_agents) or any(
        s.by and family_of(s) in ("connect", "discard") for s in scenario.steps)


def role_atoms(scenario: Scenario,
               family_of: Callable[[ProcessStep], str | None]) -> list[tuple[str, ...]]:
    """The static facts of the roles: who may navigate, grasp and release, the agent poses
    each agent can get to, and the agents that may do each connect and discard step."""
    agents = scenario.agents
    moves = [(f"may_{m}", a.name) for m in MOVES for a in agents if a.may_do(m)]
    reach = [("may_reach", a.name, p) for a in agents for p in scenario.agentposes_of(a.name)]
    steps = []
    for st in scenario.steps:
        if family_of(st) not in ("connect", "discard"):
            continue
        bench = st.at[0].bench if st.at else None
        for a in agents_for_step(scenario, st, [st.item]):
            if bench is None or scenario.agent[a].reaches_bench(bench):
                steps.append(("may_do_step", a, st.item, st.name))
    return moves + reach + steps


__all__ = ["handlers", "agents_for_step", "reach_of", "step_agentposes", "alternatives",
           "uses_roles", "role_atoms"]
