"""Random scenes: allowed poses only, one thing per pose, and agreement with what D did."""

from __future__ import annotations

import itertools
from collections import Counter

import attrs
import pytest
from hypothesis import given, settings, strategies as st

from gisdsl.check import Site, checked
from gisdsl.diagnostics import GisError
from gisdsl.emit.scene import allowed_agentposes, allowed_thingposes
from gisdsl.situations.graph import process_graph
from gisdsl.situations.scenes import count_placements, count_scenes, draw_scenes, item_whereabouts
from gisdsl.situations.stepsets import ideals

from situation_sites import bins, grippers, two_chains_one_bench

SITES = {"grippers": checked(grippers()), "bins": checked(bins())}
IDEALS = {name: list(ideals(process_graph(s.scenario))) for name, s in SITES.items()}
DRAWS = {name: draw_scenes(s, 12, seed=5) for name, s in SITES.items()}


def assert_scene_agrees(site, scene, done, draw):
    where = item_whereabouts(site, done)
    scenario = site.scenario
    targets = {pose for state, pose in where.values() if state == "connected"}
    names = [t for t, _ in scene.things]
    assert len(names) == len(set(names)), "a thing is on two poses"
    # agents: distinct allowed agent poses, the same as in the draw
    poses = [p for _, p in scene.agents]
    assert len(poses) == len(set(poses))
    assert all(p in allowed_agentposes(scenario, a) for a, p in scene.agents)
    assert scene.agents == draw.agents
    # things: each on an allowed pose, a target shared only by connected items
    drawn = dict(draw.things)
    holders = Counter(p for _, p in scene.things)
    hands = set(scenario.hand_names)
    for thing, pose in scene.things:
        state = where.get(thing, ("loose", None))
        if state[0] == "connected":
            assert pose == state[1]
            continue
        assert holders[pose] == 1, f"{pose} holds {thing} and another thing"
        assert pose not in targets
        if state[0] == "held":
            assert pose in hands or pose in scenario.thingpose_names
        else:
            assert state[0] == "loose"
            assert pose in allowed_thingposes(scenario, scenario.thing[thing])
            if drawn[thing] not in targets:
                assert pose == drawn[thing], "a thing D did not touch moved away from its draw"
    placed = set(names)
    for item, (state, _) in where.items():
        assert (item in placed) == (state in ("held", "connected"))


@settings(max_examples=80, deadline=None)
@given(st.sampled_from(sorted(SITES)), st.data())
def test_every_scene_puts_things_on_allowed_free_poses_and_agrees_with_d(name, data):
    site, draws = SITES[name], DRAWS[name]
    done = data.draw(st.sampled_from(IDEALS[name]))
    index = data.draw(st.integers(0, len(draws) - 1))
    scene = draws.scene(index, done)
    assert_scene_agrees(site, scene, done, draws.draws[index])


def test_connected_items_share_their_target_and_fetched_items_wait_for_their_fetch():
    scenario, draws = bins(), DRAWS["bins"]
    before = draws.scene(0, ())
    assert {t for t, _ in before.things} == {"plate", "spare", "driver"}
    done = {("plate", "step1"), ("bolt1", "step1"), ("bolt1", "step2"), ("bolt2", "step1"),
            ("label", "step1"), ("label", "step2")}
    scene = dict(draws.scene(0, done).things)
    assert scene["plate"] == scene["bolt1"] == "table_itempose1"
    assert scene["bolt2"] in scenario.agent["human1"].hand_names
    assert "label" not in scene  # discarded


def test_a_thing_on_a_new_target_moves_to_another_allowed_pose():
    scenario = bins()
    draws = draw_scenes(checked(scenario), 40, seed=2)
    moved = [d for d in draws.draws if dict(d.things)["spare"] == "table_itempose1"]
    assert moved, "some draw puts the spare on the future target"
    for draw in moved:
        scene = dict(draws.scene(draw.index, {("plate", "step1")}).things)
        assert scene["plate"] == "table_itempose1"
        assert scene["spare"] != "table_itempose1"
        assert scene["spare"] in allowed_thingposes(scenario, scenario.thing["spare"])


def test_a_fetched_item_finds_no_hand_and_lies_where_it_may_be_put_down():
    scenario = attrs.evolve(bins(), agents=tuple(attrs.evolve(a, hands=1) for a in bins().agents))
    draws = draw_scenes(checked(scenario), 3, seed=1)
    scene = dict(draws.scene(1, {("bolt1", "step1"), ("bolt2", "step1")}).things)
    assert scene["bolt1"] == "human1_thingpose1"
    assert scene["bolt2"].startswith("table_itempose")


def test_the_same_seed_gives_the_same_scenes_and_another_seed_others():
    assert draw_scenes(checked(grippers()), 30, seed=9).draws == draw_scenes(checked(grippers()), 30, seed=9).draws
    assert draw_scenes(checked(grippers()), 30, seed=9).draws != draw_scenes(checked(grippers()), 30, seed=10).draws


def test_scene_k_is_the_same_draw_whatever_the_number_of_scenes():
    assert draw_scenes(checked(grippers()), 10, seed=4).draws == draw_scenes(checked(grippers()), 30, seed=4).draws[:10]


def test_scenes_are_distinct_and_a_small_site_says_how_many_exist():
    draws = draw_scenes(checked(grippers()), 250, seed=1)
    assert len({(d.agents, d.things) for d in draws.draws}) == len(draws) == 250
    tiny = draw_scenes(checked(two_chains_one_bench()), 10, seed=1)  # 2 agent poses x 2 orders of a, b
    assert tiny.distinct == 4 and len(tiny) == 4 and tiny.short
    assert len({(d.agents, d.things) for d in tiny.draws}) == 4


def test_counting_placements_agrees_with_listing_them():
    allowed = {"a": ("p1", "p2", "p3"), "b": ("p2", "p3"), "c": ("p3", "p4"), "d": ("p9",)}
    brute = sum(1 for combo in itertools.product(*allowed.values()) if len(set(combo)) == len(combo))
    assert count_placements(allowed) == brute
    # human1 on one of its 3 start poses, robot1 on one of the 5 others; two tools on two
    # poses; the base on one of the 2 poses of pallet2; six items on the six poses of pallet1
    assert count_scenes(checked(grippers())) == (3 * 5) * 2 * 2 * 720


def test_a_site_without_any_scene_is_a_clear_error():
    scenario = grippers()
    crowded = attrs.evolve(scenario, benches=tuple(
        attrs.evolve(b, itemposes=3) if b.name == "pallet1" else b for b in scenario.benches))
    with pytest.raises(GisError) as exc:  # check refuses it first (over-capacity)
        draw_scenes(Site.of(crowded, checked(scenario).kinds), 5, seed=1)
    assert exc.value.diagnostics[0].code == "no-scene"
    assert "do not fit" in exc.value.diagnostics[0].message


def _with_a_stray_item():
    """The grippers with a `stray` item stored nowhere (`check` warns `thing-nowhere`) that is
    connected onto the assembly after the base."""
    from gisdsl.model import PoseRef, ProcessStep, StepRef, Thing

    scenario = grippers()
    connect = ProcessStep("stray", "step1", "connect", parents=(StepRef("base", "step1"),),
                          at=(PoseRef("workbench2", "itempose", 1),))
    return checked(attrs.evolve(scenario, things=(*scenario.things, Thing("stray", "item")),
                                steps=(*scenario.steps, connect)))


def test_a_thing_with_no_allowed_pose_is_not_drawn_and_stands_nowhere_until_connected():
    site = _with_a_stray_item()
    draws = draw_scenes(site, 20, seed=3)
    assert count_scenes(site) == count_scenes(checked(grippers()))
    assert all("stray" not in dict(d.things) for d in draws.draws)
    for index in range(len(draws)):
        assert "stray" not in dict(draws.scene(index, ()).things)
        assert "stray" not in dict(draws.scene(index, {("base", "step1")}).things)
        connected = dict(draws.scene(index, {("base", "step1"), ("stray", "step1")}).things)
        assert connected["stray"] == connected["base"] == "workbench2_itempose1"
    for done in ideals(process_graph(site.scenario)):
        assert_scene_agrees(site, draws.scene(0, done), done, draws.draws[0])


def test_random_scenes_leave_out_the_same_things_as_the_main_scene():
    from gisdsl.emit.scene import main_scene

    site = _with_a_stray_item()
    main = {t for t, _ in main_scene(site).things}
    assert "stray" not in main
    assert all({t for t, _ in d.things} == main for d in draw_scenes(site, 5, seed=1).draws)
