"""Small sites built directly as model objects, so the emitter is tested apart from the parser."""

from __future__ import annotations

from gisdsl.model import (Agent, Bench, PoseRef, ProcessStep, Room, Scenario, StepRef, Thing,
                          Travel)


def product_a(travel: bool = False) -> Scenario:
    """Three items, four steps: item1 in sequence, item2 in parallel, item3 a join of both."""
    return Scenario(
        name="product_a",
        title="three items, four steps",
        agents=(Agent("robot1", "robot"), Agent("human1", "human")),
        rooms=(Room("hall", ("pallet1", "workbench1")),),
        benches=(Bench("pallet1", "itemsbench", "hall", 1, 3, 0),
                 Bench("workbench1", "workbench", "hall", 2, 2, 1)),
        things=(Thing("item1", "item", stored=("pallet1",)),
                Thing("item2", "item", stored=("pallet1",)),
                Thing("item3", "item", stored=("pallet1",)),
                Thing("screwdriver", "tool", stored=("workbench1",))),
        steps=(
            ProcessStep("item1", "step1", "connect", at=(PoseRef("workbench1", "itempose", 1),)),
            ProcessStep("item1", "step2", "screw", with_=("screwdriver",),
                        at=(PoseRef("workbench1"),), parents=(StepRef("item1", "step1"),)),
            ProcessStep("item2", "step1", "connect", at=(PoseRef("workbench1", "itempose", 2),)),
            ProcessStep("item3", "step1", "connect", at=(PoseRef("workbench1", "itempose", 1),),
                        parents=(StepRef("item1", "step1"), StepRef("item2", "step1"))),
        ),
        travel=Travel(5, 15) if travel else None,
    )
