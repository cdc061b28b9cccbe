"""Compile a checked `Site` into the GPP: a PDDL 2.1 temporal domain and its problems.

The domain depends only on the site (its derived actions, durations and the update arities
it needs); every problem of the site (the main one, and each situation of the validation
method) is emitted against that same domain from the same model, with its own scene, its own
done set and its own goal. Output is deterministic: facts follow the order of the file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable

import attrs

from gisdsl.check.site import Site, require_site
from gisdsl.emit import joins
from gisdsl.emit.document import Domain, DomainOutline, Fluent, NumericFact, Problem, Section
from gisdsl.emit.domain import build_domain
from gisdsl.emit.printer import print_domain, print_problem
from gisdsl.emit.reader import read_problem
from gisdsl.check.alternatives import alternatives
from gisdsl.emit.roles import role_facts, uses_roles
from gisdsl.emit.scene import Scene, main_scene
from gisdsl.emit.scale import smallest_scale
from gisdsl.emit.transform import NotWhole, literal_durations, scale_outline, scale_problem
from gisdsl.model import NOTHING, ActionKind, ProcessStep, Scenario
from gisdsl import vocabulary
from gisdsl.vocabulary import action_durations

StepKey = tuple[str, str]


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
    """The auxiliary step object of the n-th partial join of `step` (`joins.join_step_name`)."""
    return joins.join_step_name(step.name, n)


def activation_plan(step: ProcessStep, max_join: int | None = None
                    ) -> tuple[list[Join], tuple[StepKey, ...]]:
    """The partial joins a step needs, and the inputs of its own activation rule."""
    tree, inputs = joins.join_tree(step.parent_keys, step.key, max_join)
    return [Join(group, aux) for group, aux in tree], inputs


def _joins(scenario: Scenario, max_join: int | None) -> list[Join]:
    return [j for s in scenario.steps for j in activation_plan(s, max_join)[0]]


def update_arities(scenario: Scenario, max_join: int | None = None) -> list[int]:
    """Only the arities the scenario needs; joins are AND over all parents."""
    return sorted({len(activation_plan(s, max_join)[1]) for s in scenario.steps if s.parents})


def join_arities(scenario: Scenario, max_join: int | None = None) -> list[int]:
    return sorted({len(j.inputs) for j in _joins(scenario, max_join)})


def durations(site: Site) -> dict[str, float]:
    names = list(action_durations()) + [k.name for k in used_kinds(site)]
    return {n: site.scenario.duration(n, site.kinds) for n in dict.fromkeys(names)}


def domain_name(scenario: Scenario) -> str:
    return scenario.name


def requirements(scenario: Scenario) -> list[str]:
    req = [":strips", ":typing", ":durative-actions"]
    if scenario.travel is not None:
        req.append(":numeric-fluents")
    return req


def domain_actions(site: Site, max_join: int | None = None,
                   published: bool = False) -> list[str]:
    """The durative actions of the site's domain, in the order the domain declares them."""
    return [a.name for a in domain_model(site, max_join=max_join, published=published).actions]


def init_facts(problem: str) -> list[str]:
    """The facts of a problem's initial state, as text, read from the problem."""
    from gisdsl.emit.printer import fact_text

    return [fact_text(f) for f in read_problem(problem).init_facts()]


def domain_outline(site: Site, max_join: int | None = None, published: bool = False,
                   smallest: bool = False) -> DomainOutline:
    """The site's domain: the eight generic actions, one copy per derived action, and
    `update_typeK` for exactly the arities the process uses (with `max_join`, also the
    `join_typeJ` actions of the partial joins; see `Join`). Floor-sound unless `published`
    (docs/gpp-domain.md, "Floor soundness"). `smallest`: only the step families and kinds
    the process uses, and only the predicates their actions use (issue 19)."""
    scenario = require_site(site, "compile_domain").scenario
    joins.check_max_join(max_join)
    all_kinds = used_kinds(site)
    families = None
    if smallest:
        used = {site.kind_of(s).name for s in scenario.steps}
        all_kinds = [k for k in all_kinds if k.name in used]
        families = tuple(vocabulary.moves()) + tuple(dict.fromkeys(
            site.family_of(s) for s in scenario.steps))
    return joins.split_outline_joins(DomainOutline(
        scenario=scenario.name, name=domain_name(scenario),
        requirements=tuple(requirements(scenario)),
        manipulations=tuple(k for k in all_kinds if k.family == "manipulate"),
        collaborations=tuple(k for k in all_kinds if k.family == "collaborate"),
        update_arities=tuple(update_arities(scenario)),
        travel=scenario.travel is not None,
        durations=tuple(durations(site).items()), published=published,
        families=families, roles=uses_roles(site)), max_join)


def domain_model(site: Site, time_scale: int | None = None, max_join: int | None = None,
                 published: bool = False, smallest: bool = False) -> Domain:
    """The site's domain as data, in the form of `time_scale` and `max_join` (floor-sound
    unless `published`; the smallest one for the site with `smallest`): what
    `compile_domain` prints and a simulator grounds."""
    return build_domain(_scaled(scale_outline, domain_outline(site, max_join, published,
                                                              smallest), time_scale))


def site_time_scale(site: Site) -> int | None:
    """The smallest power of ten that makes every duration the site's PDDL writes whole (the
    domain's durations and the travel times), from the model; None when none up to
    `MAX_SCALE` does. The same in every form: partial joins add no duration."""
    schema = build_domain(domain_outline(site))
    scenario = site.scenario
    travel = travel_facts(scenario) if scenario.travel is not None else []
    values = literal_durations(schema) + [f.value for f in travel]
    return smallest_scale(values)


def compile_domain(site: Site, time_scale: int | None = None, max_join: int | None = None,
                   published: bool = False, smallest: bool = False) -> str:
    """The domain of the site, in the form of `time_scale` and `max_join`; the floor-sound
    domain unless `published`; only what the site uses with `smallest`."""
    return print_domain(domain_model(site, time_scale, max_join, published, smallest))


def _scaled(transform, model, time_scale: int | None):
    try:
        return transform(model, time_scale)
    except NotWhole as exc:
        raise exc.diagnostic() from None


# ---- configuration facts ---------------------------------------------------------------------

def configuration(site: Site, step: ProcessStep) -> list[str]:
    """One configuration fact for each alternative of a step (who, with what, where), as the
    text of the atom: the largest section of a big site."""
    kind = site.kind_of(step)
    head = f"({kind.configuration_predicate} {step.item} {step.name} "
    return [head + " ".join(args) + ")"
            for args in alternatives(site.scenario, kind.family, step)]


def activation(step: ProcessStep, max_join: int | None = None) -> list[tuple[str, ...]]:
    """The activation rule of a step, after the partial-join rules it needs (if any)."""
    if not step.parents:
        return []
    tree, inputs = activation_plan(step, max_join)
    rules = [joins.rule(joins.JOIN, j.inputs, j.output) for j in tree]
    return rules + [joins.rule(joins.PRECEDENCE, inputs, step.key)]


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
    """A site's domain and main problem, with what `compile` reports about them."""

    domain: str
    problem: str
    init_facts: int = 0  # the number of facts of the problem's initial state
    scenario: str = ""
    time_scale: int | None = None
    actions: tuple[str, ...] = ()  # the durative actions of the domain, in its order
    warnings: tuple = ()  # the site's check warnings (Diagnostic)

    def as_json(self, domain: Path, problem: Path) -> dict:
        """The `compile --json` record of the files written."""
        return {"ok": True, "scenario": self.scenario, "domain": str(domain),
                "problem": str(problem), "time_scale": self.time_scale,
                "actions": list(self.actions), "init_facts": self.init_facts,
                "warnings": [w.as_json() for w in self.warnings]}


def compile_problem(site: Site, scene: Scene | None = None,
                    done: Iterable[StepKey] = (), goal: Iterable[StepKey] | None = None,
                    time_scale: int | None = None, name: str | None = None,
                    description: str | None = None, max_join: int | None = None,
                    published: bool = False) -> str:
    """A problem of the site: constants, a scene, the done steps, the todo frontier and a goal.

    Defaults give the main problem: the main scene, nothing done, every step to finish, for
    the floor-sound domain (`published`: for the domain as published).
    """
    return problem_and_facts(site, scene, done, goal, time_scale, name, description,
                             max_join, published)[0]


def problem_and_facts(site: Site, scene: Scene | None = None, done: Iterable[StepKey] = (),
                      goal: Iterable[StepKey] | None = None, time_scale: int | None = None,
                      name: str | None = None, description: str | None = None,
                      max_join: int | None = None,
                      published: bool = False) -> tuple[str, int]:
    """`compile_problem` and the number of facts of its initial state, read from the model."""
    problem = problem_model(site, scene, done, goal, name, description, max_join, published)
    problem = _scaled(scale_problem, problem, time_scale)
    return print_problem(problem), problem.n_init_facts


def problem_model(site: Site, scene: Scene | None = None, done: Iterable[StepKey] = (),
                  goal: Iterable[StepKey] | None = None, name: str | None = None,
                  description: str | None = None, max_join: int | None = None,
                  published: bool = False) -> Problem:
    """The problem as data (unscaled; see `transform.scale_problem`). Facts are plain tuples
    (which are `Fact`s) or, in the big constant sections, the text of the atom (a site of
    1000 items has 200,000 of them; see `document.Section`)."""
    scenario = require_site(site, "compile_problem").scenario
    joins.check_max_join(max_join)
    done = frozenset(done)
    goal_keys = [s.key for s in scenario.steps] if goal is None else list(goal)
    order = {s.key: n for n, s in enumerate(scenario.steps)}
    goal_keys = sorted(set(goal_keys), key=lambda k: order.get(k, len(order)))
    scene = scene if scene is not None else main_scene(site)
    connected = connected_items(site, done)  # read by the constants, the scene and the floor
    init = [*_constants(site, connected), *_scene_facts(site, scene, connected),
            *_status(scenario, done)]
    if uses_roles(site):
        init.append(role_facts(site))
    if not published:
        init += _floor_facts(site, scene, done, connected)
    if scenario.travel is not None:
        init.append(Section("travel times", tuple(travel_facts(scenario))))
    reference = Problem(
        name=name or f"{scenario.name}_main", domain=domain_name(scenario),
        objects=_objects(scenario), init=tuple(s for s in init if s.facts),
        goal=tuple(("process_step_done", i, s) for i, s in goal_keys),
        description=description or f"main problem of site `{scenario.name}`")
    return joins.split_joins(reference, max_join)


def _objects(scenario: Scenario) -> tuple:
    objects = [
        ([a.name for a in scenario.agents if a.kind == "robot"], "robot"),
        ([a.name for a in scenario.agents if a.kind == "human"], "human"),
        (list(scenario.agentpose_names), "agentpose"),
        (list(scenario.thingpose_names) + list(scenario.hand_names), "thingpose"),
        ([t.name for t in scenario.tools], "tool"),
        ([t.name for t in scenario.items], "item"),
        (list(dict.fromkeys(scenario.step_names)), "step"),
        ([NOTHING], "no_thing"),
    ]
    return tuple((tuple(names), kind) for names, kind in objects if names)


def object_types(scenario: Scenario) -> dict[str, str]:
    """Each object of the site's problems with its PDDL type, as `:objects` declares them."""
    return {name: kind for names, kind in _objects(scenario) for name in names}


def _constants(site: Site, connected: dict[str, str]) -> list[Section]:
    scenario = site.scenario
    # the big sections as the text of their atoms (tuples cost twice the time to print)
    reach = [f"(at {tp} {ap})" for b in scenario.benches for tp in b.thingpose_names
             for ap in b.agentpose_names]
    reach += [f"(at {h} {a.name})" for a in scenario.agents for h in a.hand_names]
    placeable = [f"(thing_placeable {t.name} {p})" for t in scenario.things
                 for p in scenario.placeable_agentposes(t)]
    for_agent = [f"(thing_for_agent {t.name} {a})" for t in scenario.things
                 for a in scenario.agents_for(t.name)]
    moveable = [("thing_moveable", t.name) for t in scenario.things
                if not t.fixed and t.name not in connected]
    config = [fact for s in scenario.steps for fact in configuration(site, s)]
    rules = [r for s in scenario.steps for r in activation(s)]
    idle = [("not_acting", a.name) for a in scenario.agents]
    idle += [("navigate_allowed", a.name) for a in scenario.agents]
    return [
        Section("constants: reachability of thing poses and hands", tuple(reach)),
        Section("constants: where things may be put down, and who may handle them",
                tuple(placeable + for_agent)),
        Section("constants: moveable things", tuple(moveable)),
        Section("constants: process step configurations", tuple(config)),
        Section("constants: activation rules", tuple(rules)),
        Section("constants: idle agents", tuple(idle)),
    ]


def _scene_facts(site: Site, scene: Scene, connected: dict[str, str]) -> list[Section]:
    scenario = site.scenario
    agents_at = [("at", a, p) for a, p in scene.agents]
    taken = set(scene.agent_pose.values())
    free = [("free", p) for p in scenario.agentpose_names if p not in taken]
    holding = dict(scene.things)
    holding.update(connected)
    filled = set(holding.values())
    things_at = [("at", t.name, holding[t.name]) for t in scenario.things if t.name in holding]
    empty = [("at", NOTHING, p) for p in (*scenario.thingpose_names, *scenario.hand_names)
             if p not in filled]
    return [Section("scene: agents", tuple(agents_at + free)),
            Section("scene: things", tuple(things_at + empty))]


def _status(scenario: Scenario, done: frozenset[StepKey]) -> list[Section]:
    done_facts = [("process_step_done", s.item, s.name) for s in scenario.steps if s.key in done]
    todo = [("process_step_todo", s.item, s.name) for s in frontier(scenario, done)]
    return [Section("process-step status: done", tuple(done_facts)),
            Section("process-step status: todo (the enabled frontier)", tuple(todo))]


def _floor_facts(site: Site, scene: Scene, done: frozenset[StepKey],
                 connected: dict[str, str]) -> list[Section]:
    """What the floor-sound domain's positive conditions read (docs/gpp-domain.md, "Floor
    soundness"): the kind of each thing pose (items are put on item poses, tools on tool
    poses), the thing poses where no loose thing lies (empty, or holding only an assembly
    or a fixed thing), and the steps whose activation rule has not fired (neither done nor
    todo)."""
    scenario = site.scenario
    kinds = [(f"{kind}_pose", p) for b in scenario.benches for kind in ("item", "tool")
             for p in b.poses(f"{kind}pose")]
    loose = {pose for thing, pose in scene.things  # a fixed thing is part of the assembly
             if thing not in connected and not scenario.thing[thing].fixed}
    clear = [("no_loose_thing", p) for p in scenario.thingpose_names if p not in loose]
    enabled = {s.key for s in frontier(scenario, done)}
    waiting = [("process_step_waiting", s.item, s.name) for s in scenario.steps
               if s.key not in done and s.key not in enabled]
    return [Section("floor: the kind of each thing pose", tuple(kinds)),
            Section("floor: thing poses where no loose thing lies", tuple(clear)),
            Section("floor: steps whose activation has not fired", tuple(waiting))]


def travel_facts(scenario: Scenario) -> list[NumericFact]:
    """`travel_time` of every ordered pair of distinct agent poses, from the room layout."""
    travel = scenario.travel
    room_of = {p: b.room for b in scenario.benches for p in b.agentpose_names}
    facts = []
    for a in scenario.agentpose_names:
        for b in scenario.agentpose_names:
            if a == b:
                continue
            value = travel.within_room if room_of[a] == room_of[b] else travel.between_rooms
            facts.append(NumericFact(Fluent("travel_time", (a, b)), float(value)))
    return facts


def compile_scenario(site: Site, time_scale: int | None = None,
                     max_join: int | None = None, published: bool = False) -> Compiled:
    """The domain and the main problem of a site (for the domain as published, or by
    default the floor-sound one)."""
    problem, n_facts = problem_and_facts(site, time_scale=time_scale, max_join=max_join,
                                         published=published)
    return Compiled(compile_domain(site, time_scale, max_join, published), problem, n_facts,
                    site.scenario.name, time_scale,
                    tuple(domain_actions(site, max_join, published)),
                    tuple(site.warnings))
