"""Plugins add action kinds through pluggy; broken or clashing plugins are reported, not fatal."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from gisdsl import hooks, plugins
from gisdsl.cli import cli


@pytest.fixture
def throwaway_plugin():
    """Register a plugin object for one test, then forget it (as llm's tests do)."""
    registered = []

    def register(plugin, name):
        plugins.reset()
        plugins.plugin_manager().register(plugin, name=name)
        registered.append(name)

    yield register
    for name in registered:
        plugins.plugin_manager().unregister(name=name)
    plugins.reset()


class Gluing:
    @hooks.hookimpl
    def gisdsl_action_kinds(self, register):
        register("glue", "manipulate", 5, "glue two parts")


class ClashingScrew:
    @hooks.hookimpl
    def gisdsl_action_kinds(self, register):
        register("screw", "manipulate", 7, "a slower screw")


class Broken:
    @hooks.hookimpl
    def gisdsl_action_kinds(self, register):
        raise RuntimeError("boom")


class BadFamily:
    @hooks.hookimpl
    def gisdsl_action_kinds(self, register):
        register("weld", "connect", 2, "")


def test_the_built_in_families_and_the_assembly_plugin_are_registered():
    kinds = plugins.action_kinds()
    assert [k for k in kinds if kinds[k].source == "builtin"] == [
        "connect", "fetch", "discard", "manipulate", "collaborate"]
    assert kinds["screw"].family == "manipulate" and kinds["screw"].source == "gisdsl-assembly"
    assert kinds["hold_and_screw"].family == "collaborate"
    assert kinds["hold_and_screw"].configuration_predicate == "process_step_hold_and_screw"


def test_a_plugin_object_adds_an_action_kind(throwaway_plugin):
    throwaway_plugin(Gluing(), "gluing")
    assert plugins.action_kinds()["glue"].duration == 5


def test_two_plugins_defining_one_action_differently_clash_by_name(throwaway_plugin):
    throwaway_plugin(ClashingScrew(), "slow-screw")
    problems = plugins.plugin_problems()
    clash = [d for d in problems if d.code == "plugin-clash"]
    assert clash and "screw" in clash[0].message and "gisdsl-assembly" in clash[0].message
    assert plugins.action_kinds()["screw"].duration == 3  # the first registration is kept


def test_a_plugin_whose_hook_raises_is_reported_and_the_others_still_work(throwaway_plugin):
    throwaway_plugin(Broken(), "broken")
    assert any(d.code == "plugin-broken" and "boom" in d.message for d in plugins.plugin_problems())
    assert "screw" in plugins.action_kinds()


def test_an_action_derived_from_connect_is_rejected(throwaway_plugin):
    throwaway_plugin(BadFamily(), "welding")
    assert "weld" not in plugins.action_kinds()
    assert any(d.code == "plugin-family" for d in plugins.plugin_problems())


def test_gisdsl_plugins_lists_every_plugin_with_the_kinds_it_adds():
    result = CliRunner().invoke(cli, ["plugins", "--json"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assembly = next(p for p in data["plugins"] if p["name"] == "gisdsl-assembly")
    assert assembly["action_kinds"] == ["screw", "press_button", "drill", "hold_and_screw"]
    assert any(k["name"] == "press_button" for k in data["action_kinds"])
