"""Invariants of the emitted problem over generated valid sites (hypothesis)."""

from __future__ import annotations

from collections import Counter

from hypothesis import HealthCheck, given, settings, strategies as st

from gisdsl.check import Site, checked
from gisdsl.emit.pddl import compile_domain, compile_problem, configuration, init_facts
from gisdsl.emit.scene import main_scene
from gisdsl.plugins import action_kinds
from gisdsl.model import (Agent, Bench, PoseRef, ProcessStep, Room, Scenario, StepRef, Thing)

KINDS = action_kinds()


@st.composite
def sites(draw) -> Site:
    """A random valid site (checked): benches with room for every thing, a random DAG of
    steps."""
    n_agents = draw(st.integers(1, 3))
    agents = tuple(Agent(f"agent{k}", draw(st.sampled_from(["robot", "human"])),
                         hands=draw(st.integers(1, 2))) for k in range(1, n_agents + 1))
    n_items = draw(st.integers(1, 4))
    n_tools = draw(st.integers(0, 2))
    benches = (
        Bench("pallet", "itemsbench", "hall", draw(st.integers(1, 2)), n_items, 0),
        Bench("tools", "toolbench", "hall", 1, 0, max(n_tools, 1)),
        Bench("work", "workbench", draw(st.sampled_from(["hall", "shop"])),
              max(n_agents, draw(st.integers(1, 3))), draw(st.integers(1, 2)), 1),
    )
    rooms = tuple(Room(r, tuple(b.name for b in benches if b.room == r))
                  for r in dict.fromkeys(b.room for b in benches))
    things = [Thing(f"tool{k}", "tool", stored=("tools",),
                    for_agents=tuple(draw(st.sets(st.sampled_from([a.name for a in agents]),
                                                  max_size=n_agents))))
              for k in range(1, n_tools + 1)]
    things += [Thing(f"item{k}", "item", stored=("pallet",)) for k in range(1, n_items + 1)]
    steps: list[ProcessStep] = []
    for k in range(1, n_items + 1):
        item = f"item{k}"
        for j in range(1, draw(st.integers(1, 3)) + 1):
            earlier = [s.key for s in steps]
            parents = draw(st.lists(st.sampled_from(earlier), unique=True, max_size=3)) if earlier else []
            if j == 1:
                action, extra = "connect", dict(at=(PoseRef("work", "itempose", 1),))
            else:
                tool = draw(st.sampled_from(["nothing"] + [t.name for t in things if t.kind == "tool"]))
                action = draw(st.sampled_from(["manipulate", "screw", "press_button"]))
                extra = dict(with_=(tool,), at=(PoseRef("work"),))
                parents = list(dict.fromkeys([(item, f"step{j - 1}")] + parents))
            steps.append(ProcessStep(item, f"step{j}", action, parents=tuple(
                StepRef(i, s) for i, s in parents), **extra))
    return checked(Scenario("site", agents=agents, rooms=rooms, benches=benches,
                            things=tuple(things), steps=tuple(steps)), KINDS)


SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(sites())
def test_every_step_alternative_has_exactly_one_configuration_fact(site):
    facts = init_facts(compile_problem(site))
    counts = Counter(facts)
    for step in site.scenario.steps:
        alternatives = configuration(site, step)
        for fact in alternatives:
            assert counts[fact] == 1
        prefix = f"({KINDS[step.action].configuration_predicate} {step.item} {step.name} "
        assert sum(c for f, c in counts.items() if f.startswith(prefix)) == len(alternatives)


@SETTINGS
@given(sites())
def test_the_parents_in_every_activation_fact_are_the_parents_in_the_model(site):
    facts = [f for f in init_facts(compile_problem(site))
             if f.startswith("(process_step_precedence_type")]
    by_child = {}
    for fact in facts:
        words = fact.strip("()").split()
        k = int(words[0].removeprefix("process_step_precedence_type"))
        args = words[1:]
        assert len(args) == 2 * k + 2
        by_child[(args[-2], args[-1])] = [(args[2 * j], args[2 * j + 1]) for j in range(k)]
    assert by_child == {s.key: list(s.parent_keys) for s in site.scenario.steps if s.parents}


@SETTINGS
@given(sites())
def test_the_initial_state_places_agents_things_and_free_poses_consistently(site):
    facts = init_facts(compile_problem(site))
    site = site.scenario
    ats = [f.strip("()").split()[1:] for f in facts if f.startswith("(at ")]
    agents = {a.name for a in site.agents}
    agentposes = set(site.agentpose_names)
    on_pose = Counter(a for a, p in ats if a in agents and p in agentposes)
    assert all(on_pose[a] == 1 for a in agents)
    thingposes = list(site.thingpose_names) + list(site.hand_names)
    holders = Counter(p for t, p in ats if p in thingposes and (t in site.thing or t == "nothing"))
    assert all(holders[p] == 1 for p in thingposes)
    occupied = {p for a, p in ats if a in agents and p in agentposes}
    free = {f.strip("()").split()[1] for f in facts if f.startswith("(free ")}
    assert free == agentposes - occupied


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sites())
def test_generated_sites_compile_to_pddl_that_unified_planning_reads(tmp_path_factory, site):
    from unified_planning.io import PDDLReader

    folder = tmp_path_factory.mktemp("site")
    (folder / "d.pddl").write_text(compile_domain(site))
    (folder / "p.pddl").write_text(compile_problem(site))
    problem = PDDLReader().parse_problem(str(folder / "d.pddl"), str(folder / "p.pddl"))
    assert len(problem.goals) >= 1
    assert main_scene(site).agents
