"""Compile a checked `Site` into the GPP: a PDDL 2.1 temporal domain and its problems.

The domain depends only on the site (its derived actions, durations and the update arities
it needs); every problem of the site (the main one, and each situation of the validation
method) is emitted against that same domain from the same model, with its own scene, its own
done set and its own goal. Output is deterministic: facts follow the order of the file.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Iterable

import attrs
import jinja2

from gisdsl import __version__
from gisdsl.check.site import Site, require_site
from gisdsl.diagnostics import Diagnostic, GisError
from gisdsl.emit.scale import MAX_SCALE, is_whole, smallest_scale
from gisdsl.emit.scene import Scene, main_scene
from gisdsl.model import DEFAULT_DURATIONS, NOTHING, ActionKind, ProcessStep, Scenario

StepKey = tuple[str, str]


@lru_cache(maxsize=1)
def _templates() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("gisdsl.emit", "templates"),
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
        undefined=jinja2.StrictUndefined,
        autoescape=False,
    )
    env.filters["one_line"] = one_line
    return env


def one_line(text: str) -> str:
    """Text for a `;` comment: a plugin's doc with a line break would end the comment and
    put the rest of its text into the PDDL."""
    return " ".join(str(text).split())


def number(value: float) -> str:
    """`10`, `0.1`, `2.5`: PDDL numbers without float noise."""
    if float(value).is_integer():
        return str(int(value))
    return f"{value:.6f}".rstrip("0").rstrip(".")


def scaled(value: float, time_scale: int | None, what: str) -> str:
    """A duration for the output; with a time scale, a whole number or an error that says
    which scale would work."""
    if not time_scale:
        return number(value)
    product = value * time_scale
    if not is_whole(product):  # the rule of the hint's smallest_scale too
        raise GisError([Diagnostic("error", 
            "time-scale", f"--time-scale {time_scale} turns the duration {number(value)} of "
            f"`{what}` into {number(product)}, which is not a whole number",
            hint=f"use a time scale that is a multiple of {smallest_scale([value]) or MAX_SCALE}")])
    return str(int(round(product)))


# ---- the site's action kinds ---------------------------------------------------------------

def used_kinds(site: Site) -> list[ActionKind]:
    """The manipulate and collaborate kinds the domain declares: the two generic ones always,
    and one copy for each derived kind the process uses, in order of first use."""
    kinds = site.kinds
    out = {"manipulate": kinds.get("manipulate") or ActionKind("manipulate", "manipulate"),
           "collaborate": kinds.get("collaborate") or ActionKind("collaborate", "collaborate")}
    for step in site.scenario.steps:
        kind = site.kind_of(step)
        if kind.derived:
            out.setdefault(kind.name, kind)
    return list(out.values())


@attrs.frozen
class Join:
    """A partial join: when all `inputs` are done, the auxiliary step `output` is done.

    Emitted only with `max_join`: LPG-td crashes on predicates of more than eight
    arguments, and `process_step_precedence_typeK` has 2K + 2. A step with more parents than
    `max_join` is then activated by a tree of `join_typeJ` actions over auxiliary steps
    named `<step>-joinN` (see `join_step_name`), each over at most `max_join` inputs; the
    AND is the same.
    """

    inputs: tuple[StepKey, ...]
    output: StepKey


def join_step_name(step: ProcessStep, n: int) -> str:
    """The auxiliary step object of the n-th partial join of `step`: `<step>-join<n>`.

    The `-` makes it a name no `.gis` file can write (names there are `[a-z_][a-z0-9_]*`),
    while PDDL, every planner and VAL read it: a user's step can never be taken for it. (A
    step `s5_join1` beside `s5` was, and the plan then skipped that step.)
    """
    return f"{step.name}-join{n}"


def activation_plan(step: ProcessStep, max_join: int | None = None
                    ) -> tuple[list[Join], tuple[StepKey, ...]]:
    """The partial joins a step needs, and the inputs of its own activation rule."""
    inputs = list(step.parent_keys)
    joins: list[Join] = []
    if max_join is None or len(inputs) <= max_join:
        return joins, tuple(inputs)
    while len(inputs) > max_join:
        group, inputs = inputs[:max_join], inputs[max_join:]
        output = (step.item, join_step_name(step, len(joins) + 1))
        joins.append(Join(tuple(group), output))
        inputs.append(output)
    return joins, tuple(inputs)


def _joins(scenario: Scenario, max_join: int | None) -> list[Join]:
    return [j for s in scenario.steps for j in activation_plan(s, max_join)[0]]


def update_arities(scenario: Scenario, max_join: int | None = None) -> list[int]:
    """Only the arities the scenario needs; joins are AND over all parents."""
    return sorted({len(activation_plan(s, max_join)[1]) for s in scenario.steps if s.parents})


def join_arities(scenario: Scenario, max_join: int | None = None) -> list[int]:
    return sorted({len(j.inputs) for j in _joins(scenario, max_join)})


def durations(site: Site, time_scale: int | None) -> dict[str, str]:
    names = list(DEFAULT_DURATIONS) + [k.name for k in used_kinds(site)]
    return {n: scaled(site.scenario.duration(n, site.kinds), time_scale, n)
            for n in dict.fromkeys(names)}


def domain_name(scenario: Scenario) -> str:
    return scenario.name


def requirements(scenario: Scenario) -> list[str]:
    req = [":strips", ":typing", ":durative-actions"]
    if scenario.travel is not None:
        req.append(":numeric-fluents")
    return req


def domain_actions(site: Site, max_join: int | None = None) -> list[str]:
    """The durative actions of the site's domain, in the order the domain declares them."""
    scenario = require_site(site, "domain_actions").scenario
    generic = ["navigate", "grasp", "release", "fetch", "discard", "connect"]
    return (generic + [k.name for k in used_kinds(site)]
            + [f"update_type{k}" for k in update_arities(scenario, max_join)]
            + [f"join_type{k}" for k in join_arities(scenario, max_join)])


def init_facts(problem: str) -> list[str]:
    """The facts of a problem's initial state, one per line as `compile_problem` writes them."""
    body = problem[problem.index("(:init"):problem.index("(:goal")]
    lines = (line.strip() for line in body.splitlines())
    return [line for line in lines if line.startswith("(") and not line.startswith("(:")]


def _check_max_join(max_join: int | None) -> None:
    if max_join is not None and max_join < 2:
        raise GisError([Diagnostic("error", "max-join", f"--max-join {max_join} cannot build a "
                                   "join; it needs at least 2 inputs per partial join",
                                   hint="use --max-join 3 for LPG-td (8 arguments at most)")])


def compile_domain(site: Site, time_scale: int | None = None,
                   max_join: int | None = None) -> str:
    """The domain of the site: the eight generic actions, one copy per derived action, and
    `update_typeK` for exactly the arities the process uses (with `max_join`, also the
    `join_typeJ` actions of the partial joins; see `Join`)."""
    scenario = require_site(site, "compile_domain").scenario
    _check_max_join(max_join)
    all_kinds = used_kinds(site)
    return _templates().get_template("domain.pddl.j2").render(
        version=__version__,
        scenario=scenario.name,
        domain_name=domain_name(scenario),
        time_scale=time_scale,
        requirements=requirements(scenario),
        manipulations=[k for k in all_kinds if k.family == "manipulate"],
        collaborations=[k for k in all_kinds if k.family == "collaborate"],
        update_arities=update_arities(scenario, max_join),
        join_arities=join_arities(scenario, max_join),
        travel=scenario.travel is not None,
        durations=durations(site, time_scale),
    )


# ---- configuration facts ---------------------------------------------------------------------

def _agents(scenario: Scenario, step: ProcessStep, things: Iterable[str]) -> tuple[str, ...]:
    """`by` as written, else every agent that may handle all the involved things."""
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


def _agentposes(scenario: Scenario, step: ProcessStep, index: int = 0) -> tuple[str, ...]:
    if not step.at:
        return scenario.agentpose_names
    ref = step.at[min(index, len(step.at) - 1)]
    return scenario.agentposes_at(ref)


def configuration(site: Site, step: ProcessStep) -> list[str]:
    """One configuration fact for each alternative of a step (who, with what, where)."""
    scenario = site.scenario
    kind = site.kind_of(step)
    family = kind.family
    pred = kind.configuration_predicate
    i, s = step.item, step.name
    if family == "connect":
        return [f"({pred} {i} {s} {ref.pose_name})" for ref in step.at if ref.pose_name]
    poses = _agentposes(scenario, step)
    if family == "fetch":
        return [f"({pred} {i} {s} {a} {p})" for a in _agents(scenario, step, [i]) for p in poses]
    if family == "discard":
        return [f"({pred} {i} {s} {p})" for p in poses]
    if family == "manipulate":
        tools = step.with_ or (NOTHING,)
        return [f"({pred} {i} {s} {t} {a} {p})" for t in tools
                for a in _agents(scenario, step, [t, i]) for p in poses]
    # collaborate: two agents, two poses, two things
    t1, t2 = (list(step.with_) + [NOTHING, NOTHING])[:2] if len(step.with_) != 1 else (step.with_[0],) * 2
    if len(step.by) >= 2:
        pairs = [(step.by[0], step.by[1])]
    else:
        anyone = attrs.evolve(step, by=())
        first = _agents(scenario, anyone, [t1, i])
        second = _agents(scenario, anyone, [t2, i])
        pairs = [(a1, a2) for a1 in first for a2 in second if a1 != a2]
        if len(step.by) == 1:
            pairs = [p for p in pairs if step.by[0] in p]
    second_poses = _agentposes(scenario, step, 1)
    return [f"({pred} {i} {s} {a1} {a2} {p1} {p2} {t1} {t2})" for a1, a2 in pairs
            for p1 in poses for p2 in second_poses if p1 != p2]


def _rule(predicate: str, inputs: Iterable[StepKey], output: StepKey) -> str:
    inputs = list(inputs)
    args = " ".join(f"{i} {s}" for i, s in inputs)
    return f"({predicate}{len(inputs)} {args} {output[0]} {output[1]})"


def activation(step: ProcessStep, max_join: int | None = None) -> list[str]:
    """The activation rule of a step, after the partial-join rules it needs (if any)."""
    if not step.parents:
        return []
    joins, inputs = activation_plan(step, max_join)
    rules = [_rule("process_step_join_type", j.inputs, j.output) for j in joins]
    return rules + [_rule("process_step_precedence_type", inputs, step.key)]


# ---- problems --------------------------------------------------------------------------------

def frontier(scenario: Scenario, done: frozenset[StepKey]) -> list[ProcessStep]:
    """The enabled steps: not done, with every parent done."""
    return [s for s in scenario.steps if s.key not in done and all(p in done for p in s.parent_keys)]


def connected_items(site: Site, done: frozenset[StepKey]) -> dict[str, str]:
    """Items joined to an assembly by a done connect step, with their target pose; an item
    discarded since (a done discard step) is gone, as the scenes of `situations` have it."""
    out = {}
    discarded = set()
    for s in site.scenario.steps:
        if s.key not in done:
            continue
        family = site.family_of(s)
        if family == "connect" and s.at and s.at[0].pose_name:
            out[s.item] = s.at[0].pose_name
        elif family == "discard":
            discarded.add(s.item)
    return {item: pose for item, pose in out.items() if item not in discarded}


@attrs.frozen
class Compiled:
    domain: str
    problem: str
    init_facts: int = 0  # the number of facts of the problem's initial state


def compile_problem(site: Site, scene: Scene | None = None,
                    done: Iterable[StepKey] = (), goal: Iterable[StepKey] | None = None,
                    time_scale: int | None = None, name: str | None = None,
                    description: str | None = None, max_join: int | None = None) -> str:
    """A problem of the site: constants, a scene, the done steps, the todo frontier and a goal.

    Defaults give the main problem: the main scene, nothing done, every step to finish.
    """
    return problem_and_facts(site, scene, done, goal, time_scale, name, description,
                             max_join)[0]


def problem_and_facts(site: Site, scene: Scene | None = None, done: Iterable[StepKey] = (),
                      goal: Iterable[StepKey] | None = None, time_scale: int | None = None,
                      name: str | None = None, description: str | None = None,
                      max_join: int | None = None) -> tuple[str, int]:
    """`compile_problem` and the number of facts of its initial state, counted while they are
    written (re-reading a problem of hundreds of MB to count them cost a sixth of compile)."""
    scenario = require_site(site, "compile_problem").scenario
    _check_max_join(max_join)
    done = frozenset(done)
    joins = _joins(scenario, max_join)
    goal_keys = [s.key for s in scenario.steps] if goal is None else list(goal)
    order = {s.key: n for n, s in enumerate(scenario.steps)}
    goal_keys = sorted(set(goal_keys), key=lambda k: order.get(k, len(order)))
    scene = scene if scene is not None else main_scene(site)
    connected = connected_items(site, done)

    objects = [
        ([a.name for a in scenario.agents if a.kind == "robot"], "robot"),
        ([a.name for a in scenario.agents if a.kind == "human"], "human"),
        (list(scenario.agentpose_names), "agentpose"),
        (list(scenario.thingpose_names) + list(scenario.hand_names), "thingpose"),
        ([t.name for t in scenario.tools], "tool"),
        ([t.name for t in scenario.items], "item"),
        (list(dict.fromkeys([*scenario.step_names, *(j.output[1] for j in joins)])), "step"),
        ([NOTHING], "no_thing"),
    ]
    objects = [(names, kind) for names, kind in objects if names]

    reach = [f"(at {tp} {ap})" for b in scenario.benches for tp in b.thingpose_names
             for ap in b.agentpose_names]
    reach += [f"(at {h} {a.name})" for a in scenario.agents for h in a.hand_names]
    placeable = [f"(thing_placeable {t.name} {p})" for t in scenario.things
                 for p in scenario.placeable_agentposes(t)]
    for_agent = [f"(thing_for_agent {t.name} {a})" for t in scenario.things
                 for a in scenario.agents_for(t.name)]
    moveable = [f"(thing_moveable {t.name})" for t in scenario.things
                if not t.fixed and t.name not in connected]
    config = [fact for s in scenario.steps for fact in configuration(site, s)]
    rules = [r for s in scenario.steps for r in activation(s, max_join)]
    idle = [f"(not_acting {a.name})" for a in scenario.agents]
    idle += [f"(navigate_allowed {a.name})" for a in scenario.agents]

    occupied = scene.agent_pose
    agents_at = [f"(at {a} {p})" for a, p in scene.agents]
    taken = set(occupied.values())
    free = [f"(free {p})" for p in scenario.agentpose_names if p not in taken]
    holding = dict(scene.things)
    for item, target in connected.items():
        holding[item] = target
    filled = set(holding.values())
    ordered_things = [t.name for t in scenario.things if t.name in holding]
    things_at = [f"(at {t} {holding[t]})" for t in ordered_things]
    empty = [f"(at {NOTHING} {p})" for p in list(scenario.thingpose_names) + list(scenario.hand_names)
             if p not in filled]

    done_facts = [f"(process_step_done {s.item} {s.name})" for s in scenario.steps if s.key in done]
    joined = set(done)
    for j in joins:  # in order: a partial join's inputs come before it
        if all(k in joined for k in j.inputs):
            joined.add(j.output)
            done_facts.append(f"(process_step_done {j.output[0]} {j.output[1]})")
    todo_facts = [f"(process_step_todo {s.item} {s.name})" for s in frontier(scenario, done)]

    init = [
        ("constants: reachability of thing poses and hands", reach),
        ("constants: where things may be put down, and who may handle them", placeable + for_agent),
        ("constants: moveable things", moveable),
        ("constants: process step configurations", config),
        ("constants: activation rules", rules),
        ("constants: idle agents", idle),
        ("scene: agents", agents_at + free),
        ("scene: things", things_at + empty),
        ("process-step status: done", done_facts),
        ("process-step status: todo (the enabled frontier)", todo_facts),
    ]
    if scenario.travel is not None:
        init.append(("travel times", travel_facts(scenario, time_scale)))
    n_facts = sum(len(facts) for _, facts in init)
    init = [(section, "\n    ".join(facts)) for section, facts in init if facts]

    return _templates().get_template("problem.pddl.j2").render(
        version=__version__,
        description=description or f"main problem of site `{scenario.name}`",
        time_scale=time_scale,
        problem_name=name or f"{scenario.name}_main",
        domain_name=domain_name(scenario),
        objects=objects,
        init=init,
        goal=[f"(process_step_done {i} {s})" for i, s in goal_keys], extra=(), metric=(),
    ), n_facts


def travel_facts(scenario: Scenario, time_scale: int | None) -> list[str]:
    """`travel_time` of every ordered pair of distinct agent poses, from the room layout."""
    travel = scenario.travel
    room_of = {p: b.room for b in scenario.benches for p in b.agentpose_names}
    facts = []
    for a in scenario.agentpose_names:
        for b in scenario.agentpose_names:
            if a == b:
                continue
            value = travel.within_room if room_of[a] == room_of[b] else travel.between_rooms
            facts.append(f"(= (travel_time {a} {b}) {scaled(value, time_scale, 'travel')})")
    return facts


def compile_scenario(site: Site, time_scale: int | None = None,
                     max_join: int | None = None) -> Compiled:
    """The domain and the main problem of a site."""
    problem, n_facts = problem_and_facts(site, time_scale=time_scale, max_join=max_join)
    return Compiled(compile_domain(site, time_scale, max_join), problem, n_facts)
