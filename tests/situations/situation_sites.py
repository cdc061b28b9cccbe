"""Sites and graphs built directly as model objects, so that situations are tested apart from
the parser. (Named apart from tests/emit/sites.py: test folders share one import path.)"""

from __future__ import annotations

import networkx as nx
from hypothesis import strategies as st

from gisdsl.model import Agent, Bench, PoseRef, ProcessStep, Room, Scenario, StepRef, Thing


def chain_graph(edges) -> nx.DiGraph:
    graph = nx.DiGraph()
    graph.add_edges_from(edges)
    return graph


@st.composite
def dags(draw, max_vertices: int = 12, forest: bool = False):
    """Random DAGs: vertices 0..n-1, edges only from lower to higher numbers."""
    n = draw(st.integers(1, max_vertices))
    graph = nx.DiGraph()
    graph.add_nodes_from((f"i{v}", "s") for v in range(n))
    for child in range(1, n):
        if forest:
            parent = draw(st.integers(-1, child - 1))
            if parent >= 0:
                graph.add_edge((f"i{parent}", "s"), (f"i{child}", "s"))
        else:
            for parent in draw(st.sets(st.integers(0, child - 1), max_size=3)):
                graph.add_edge((f"i{parent}", "s"), (f"i{child}", "s"))
    return graph


def simple_process() -> nx.DiGraph:
    """The published simple process: item1.step1 -> item1.step2 -> {item2.step1, item3.step1}."""
    return chain_graph([(("item1", "step1"), ("item1", "step2")),
                        (("item1", "step2"), ("item2", "step1")),
                        (("item1", "step2"), ("item3", "step1"))])


def _step(item, name, action, parents=(), **kw) -> ProcessStep:
    return ProcessStep(item, name, action, parents=tuple(StepRef(i, s) for i, s in parents), **kw)


def grippers(corners: int = 4) -> Scenario:
    """The custom grippers of the language reference, as a model."""
    wb2 = PoseRef("workbench2", "itempose", 1)
    corner_names = [f"corner{k}" for k in range(1, corners + 1)]
    steps = [_step("base", "step1", "connect", at=(wb2,))]
    steps += [_step(p, "step1", "connect", [("base", "step1")], at=(wb2,)) for p in ("profile_big1", "profile_big2")]
    steps += [_step(c, "step1", "connect", [("profile_big1", "step1"), ("profile_big2", "step1")], at=(wb2,))
              for c in corner_names]
    steps += [_step(c, "step2", "screw", [(c, "step1")], with_=("tool_for_human",), by=("human1",),
                    at=(PoseRef("workbench2"),)) for c in corner_names]
    steps += [_step("base", "step2", "press_button", [(c, "step2") for c in corner_names],
                    with_=("nothing",), by=("robot1",), at=(PoseRef("workbench2"),))]
    return Scenario(
        name="custom_grippers",
        agents=(Agent("robot1", "robot"), Agent("human1", "human", starts=("pallet1", "workbench1"))),
        rooms=(Room("assembly_hall", ("pallet1", "pallet2", "toolsbench1", "workbench1", "workbench2")),),
        benches=(Bench("pallet1", "itemsbench", "assembly_hall", 1, 6, 0),
                 Bench("pallet2", "itemsbench", "assembly_hall", 1, 2, 0),
                 Bench("toolsbench1", "toolbench", "assembly_hall", 1, 0, 2),
                 Bench("workbench1", "workbench", "assembly_hall", 2, 2, 1),
                 Bench("workbench2", "workbench", "assembly_hall", 1, 1, 0)),
        things=(Thing("tool_for_human", "tool", for_agents=("human1",), stored=("toolsbench1",)),
                Thing("tool_for_robot", "tool", for_agents=("robot1",), stored=("toolsbench1",)),
                Thing("base", "item", for_agents=("robot1",), stored=("pallet2",), at=PoseRef("pallet2", "itempose", 1)),
                Thing("profile_big1", "item", stored=("pallet1",)),
                Thing("profile_big2", "item", stored=("pallet1",)),
                *(Thing(c, "item", for_agents=("human1",), stored=("pallet1",)) for c in corner_names)),
        steps=tuple(steps),
    )


def bins() -> Scenario:
    """Fetch, connect and discard: bolts come from a bin, a label is fetched and thrown away,
    a plate waits on a pallet that shares its poses with a workbench target."""
    target = PoseRef("table", "itempose", 1)
    return Scenario(
        name="bins",
        agents=(Agent("robot1", "robot", hands=1), Agent("human1", "human", hands=2)),
        rooms=(Room("hall", ("shelf", "table", "tools")),),
        benches=(Bench("shelf", "itemsbench", "hall", 1, 3, 0),
                 Bench("table", "workbench", "hall", 2, 2, 1),
                 Bench("tools", "toolbench", "hall", 1, 0, 1)),
        things=(Thing("plate", "item", stored=("shelf",)),
                Thing("spare", "item", stored=("shelf", "table")),
                Thing("bolt1", "item"), Thing("bolt2", "item"), Thing("label", "item"),
                Thing("driver", "tool", stored=("tools",))),
        steps=(
            _step("plate", "step1", "connect", at=(target,)),
            _step("bolt1", "step1", "fetch", by=("human1",), at=(PoseRef("shelf"),)),
            _step("bolt1", "step2", "connect", [("bolt1", "step1"), ("plate", "step1")], at=(target,)),
            _step("bolt2", "step1", "fetch", by=("human1",), at=(PoseRef("shelf"),)),
            _step("bolt2", "step2", "connect", [("bolt2", "step1"), ("plate", "step1")], at=(target,)),
            _step("label", "step1", "fetch", by=("robot1",), at=(PoseRef("shelf"),)),
            _step("label", "step2", "discard", [("label", "step1")], at=(PoseRef("table"),)),
            _step("spare", "step1", "screw", [("bolt1", "step2"), ("bolt2", "step2")],
                  with_=("driver",), at=(PoseRef("table"),)),
        ),
    )


def two_chains_one_bench() -> Scenario:
    """A tiny site with few distinct scenes: one agent pose per agent, two items, two poses."""
    return Scenario(
        name="tiny",
        agents=(Agent("robot1", "robot"),),
        rooms=(Room("hall", ("pallet", "table")),),
        benches=(Bench("pallet", "itemsbench", "hall", 1, 2, 0), Bench("table", "workbench", "hall", 1, 1, 0)),
        things=(Thing("a", "item", stored=("pallet",)), Thing("b", "item", stored=("pallet",))),
        steps=(_step("a", "step1", "connect", at=(PoseRef("table", "itempose", 1),)),
               _step("b", "step1", "connect", [("a", "step1")], at=(PoseRef("table", "itempose", 1),))),
    )
