"""The number of facts of an initial state: counted while emit writes them (compile prints
it without re-reading the problem), and estimated by check from the model before emit runs
(the `too-large` limit); all three agree."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given

from gisdsl.check import Site, estimated_facts, load
from gisdsl.emit.pddl import compile_scenario, init_facts, problem_and_facts
from gisdsl.model import Agent, Bench, PoseRef, ProcessStep, Room, Scenario, Thing, Travel

from test_properties import KINDS, SETTINGS, sites

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("example", ["product_a", "custom_grippers", "kitting_cell",
                                     "unsolvable/unreached_shelf"])
def test_the_counted_and_the_estimated_facts_of_each_example_are_its_facts(example):
    site = load(EXAMPLES / f"{example}.gis")
    compiled = compile_scenario(site)
    assert compiled.init_facts == len(init_facts(compiled.problem)) > 0
    assert estimated_facts(site.scenario, site.kinds) == compiled.init_facts


@SETTINGS
@given(sites())
def test_on_any_site_the_estimate_is_the_number_of_facts_emit_writes(site):
    problem, counted = problem_and_facts(site)
    assert counted == len(init_facts(problem))
    assert estimated_facts(site.scenario, KINDS) == counted


def collaboration_site(by: tuple[str, ...], at: tuple[PoseRef, ...], with_=("nothing", "nothing"),
                       for_item: tuple[str, ...] = ()) -> Scenario:
    agents = (Agent("r1", "robot"), Agent("r2", "robot", hands=2), Agent("h1", "human"),
              Agent("h0", "human", hands=0))
    benches = (Bench("pallet", "itemsbench", "hall", 1, 2, 0),
               Bench("work", "workbench", "hall", 3, 2, 1),
               Bench("side", "workbench", "shop", 2, 1, 0))
    return Scenario(
        "collab", agents=agents, benches=benches,
        rooms=(Room("hall", ("pallet", "work")), Room("shop", ("side",))),
        things=(Thing("plate", "item", for_agents=for_item, stored=("pallet",)),
                Thing("fixture", "item", at=PoseRef("side", "itempose", 1), fixed=True),
                Thing("driver", "tool", for_agents=("r1", "h1"), stored=("work",))),
        steps=(ProcessStep("plate", "s1", "connect", at=(PoseRef("work", "itempose", 1),)),
               ProcessStep("plate", "s2", "collaborate", with_=with_, by=by, at=at)),
        travel=Travel(5, 15))


@pytest.mark.parametrize("by", [(), ("r1",), ("h1", "r2")])
@pytest.mark.parametrize("at", [
    (PoseRef("work"), PoseRef("work")),
    (PoseRef("work"), PoseRef("side")),
    (PoseRef("work", "agentpose", 2), PoseRef("work")),
    (PoseRef("side"), PoseRef("side", "agentpose", 1)),
    (PoseRef("work", "agentpose", 1), PoseRef("work", "agentpose", 1)),
])
@pytest.mark.parametrize("with_, for_item", [(("nothing", "nothing"), ()),
                                              (("driver", "nothing"), ("r1", "r2")),
                                              (("driver",), ())])
def test_the_estimate_counts_collaborations_exactly(by, at, with_, for_item):
    scenario = collaboration_site(by, at, with_, for_item)
    # check refuses some of them (one pose twice): the two counts agree all the same
    problem, counted = problem_and_facts(Site.of(scenario, KINDS))
    assert estimated_facts(scenario, KINDS) == counted == len(init_facts(problem))
