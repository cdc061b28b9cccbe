"""Campaign ids are the keys of every stored study: a refactoring of the planners or the
campaign must not change them. The ids below were computed before issue 10's redesign, when
every campaign ran on the domain as published: with `gpp="published"` they hold."""

import hashlib
from pathlib import Path

import pytest

from gisdsl.campaign.sites import prepare
from gisdsl.check import load

EXAMPLES = Path(__file__).parents[2] / "examples"

GOLDEN = {
    ("product_a.gis", ("kairos",), (4, 6), 5, 1, 10.0, None, None, "wall"): "b1fe2350b087c2a2",
    ("product_a.gis", ("kairos", "lpg", "aries"), (4, 6, 8, 10, 12), 250, 1, 10.0, None, None,
     "wall"): "930f73beadcb08d8",
    ("product_a.gis", ("lpg", "aries"), (6,), 3, 7, 2.5, 4, 2048, "cpu"): "970210850ca2d51c",
    ("grippers_extended.gis", ("kairos", "lpg"), (4,), 2, 3, 5.0, 10, None, "wall"): "45ec778d6186650a",
    ("custom_grippers.gis", ("aries",), (4, 8), 4, 2, 10.0, None, None, "wall"): "82d3ffc9c8553b9e",
}

# the form each planner of the portfolio reads, and a digest of each form's domain
FORMS = ({"lpg": (3, None), "aries": (None, 10)},
         {(3, None): "48e8b43560d3", (None, 10): "f7ac5304d8f1", (None, None): "48e8b43560d3"})


@pytest.mark.parametrize("case", list(GOLDEN), ids=lambda c: f"{c[0]}-{'+'.join(c[1])}-{c[8]}")
def test_a_campaign_keeps_the_id_it_had_before_the_redesign(case):
    name, planners, nps, scenes, seed, timeout, sample, memory_mb, clock = case
    campaign = prepare(load(EXAMPLES / name), planners=planners, nps=nps, scenes=scenes, seed=seed,
                       timeout=timeout, sample=sample, memory_mb=memory_mb, clock=clock,
                       gpp="published")
    assert campaign.id == GOLDEN[case]
    floor = prepare(load(EXAMPLES / name), planners=planners, nps=nps, scenes=scenes, seed=seed,
                    timeout=timeout, sample=sample, memory_mb=memory_mb, clock=clock)
    assert floor.id != campaign.id  # the floor-sound domain's campaign is another one


def test_each_planner_reads_the_form_of_the_pddl_it_read_before_the_redesign():
    campaign = prepare(load(EXAMPLES / "product_a.gis"), planners=("kairos", "lpg", "aries"), nps=(4,),
                       scenes=2, seed=1, timeout=10.0, gpp="published")
    forms = {p: (v.max_join, v.time_scale) for p, v in campaign.forms.items()}
    digests = {k: hashlib.sha256(v.encode()).hexdigest()[:12]
               for k, v in sorted(campaign.domains.items(), key=repr)}
    assert (forms, digests) == FORMS
