"""The checked `Site`: what loading returns and every later stage takes, and the one way to
a step's kind (issue 10). The checker, the emitter and the situations agree on it."""

from __future__ import annotations

import pickle
import re
import sys
from pathlib import Path

import attrs
import pytest

from gisdsl.check import Site, checked, load, load_text
from gisdsl.check.checker import _Checker
from gisdsl.check.report import Report
from gisdsl.emit.pddl import compile_domain, compile_problem, compile_scenario, init_facts
from gisdsl.emit.scene import main_scene
from gisdsl.model import ProcessStep
from gisdsl.plugins import action_kinds
from gisdsl.situations.problems import situation_problem
from gisdsl.situations.scenes import draw_scenes

from sites import product_a

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from golden_support import compiled_sources  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
COMPILED = compiled_sources()  # every example and fixture that checks
BINS = """scenario bins "fetched, connected, discarded"
robot robot1
human human1 hands 2
room hall {
  itemsbench pallet { agentposes 1 itemposes 2 }
  workbench table { agentposes 2 itemposes 2 toolposes 1 }
}
item plate stored pallet
item bolt1
item label
process {
  plate { step1 connect at table.itempose1 }
  bolt1 { step1 fetch by human1 at table  step2 connect at table.itempose1 after step1, plate.step1 }
  label { step1 fetch at table  step2 discard at table after step1 }
}
"""


def _configurations(problem: str, step: ProcessStep) -> set[str]:
    """The predicates of the configuration facts of one step in a problem."""
    found = set()
    for fact in init_facts(problem):
        words = fact.strip("()").split()
        if words[0].startswith("process_step_") and words[1:3] == [step.item, step.name] \
                and not re.match(r"process_step_(done|todo|waiting|precedence_type|join_type)", words[0]):
            found.add(words[0])
    return found


@pytest.mark.parametrize("path", COMPILED, ids=lambda p: p.stem)
def test_the_kind_of_every_step_is_the_one_the_checker_saw_and_the_emitter_writes(path):
    site = load(path)
    seen_by_check = _Checker(site.scenario, dict(site.kinds), Report())
    problem, domain = compile_problem(site), compile_domain(site)
    for step in site.scenario.steps:
        kind = site.kind_of(step)
        assert kind is site.kinds[step.action]
        assert site.family_of(step) == seen_by_check.family(step) == kind.family
        assert _configurations(problem, step) <= {kind.configuration_predicate}
        if kind.derived:
            assert f"(:durative-action {kind.name}\n" in domain


def test_the_items_a_site_fetches_are_those_of_its_fetch_steps_and_no_scene_places_them():
    site = load_text(BINS, "bins.gis")
    assert site.fetched == {"bolt1", "label"}
    assert not site.fetched & {t for t, _ in main_scene(site).things}
    assert all(not site.fetched & {t for t, _ in d.things} for d in draw_scenes(site, 4).draws)


def test_loading_returns_a_frozen_site_whose_kinds_cannot_change():
    site = load(ROOT / "examples" / "product_a.gis")
    assert isinstance(site, Site)
    with pytest.raises(attrs.exceptions.FrozenInstanceError):
        site.kinds = {}
    with pytest.raises(TypeError):
        site.kinds["weld"] = site.kinds["manipulate"]
    with pytest.raises(TypeError):
        site.step_kinds[("x", "y")] = site.kinds["manipulate"]
    assert isinstance(site.warnings, tuple)


def test_a_site_pickles_with_its_kinds_and_compiles_to_the_same_bytes():
    site = load(ROOT / "examples" / "product_a.gis")
    again = pickle.loads(pickle.dumps(site))
    assert dict(again.kinds) == dict(site.kinds) and again.fetched == site.fetched
    assert compile_scenario(again) == compile_scenario(site)


def test_a_step_the_site_does_not_have_is_a_bug_not_an_unknown_action():
    site = checked(product_a())
    with pytest.raises(KeyError):
        site.kind_of(ProcessStep("item9", "step1", "weld"))


@pytest.mark.parametrize("call", [
    lambda s, k: compile_domain(s, k),
    lambda s, k: compile_problem(s, k),
    lambda s, k: compile_scenario(s, k),
    lambda s, k: main_scene(s),
    lambda s, k: draw_scenes(s, 2),
    lambda s, k: situation_problem(s, k, None),
], ids=["compile_domain", "compile_problem", "compile_scenario", "main_scene", "draw_scenes",
        "situation_problem"])
def test_the_emitter_and_the_situations_refuse_a_scenario_and_its_kinds(call):
    with pytest.raises(TypeError, match="takes a checked Site"):
        call(product_a(), action_kinds())
