"""Extension points: plugins add action kinds and planner backends through pluggy.

Each hook takes a `register` callback, so one plugin adds several things with one hook
(as simonw/llm does). Built-in kinds and backends register through the same hooks as any
plugin; third-party plugins come from the `gisdsl` entry-point group. Set
`GISDSL_TRACE_HOOKS=1` to print every hook call.
"""

from __future__ import annotations

import importlib
import os
import sys
from functools import lru_cache
from typing import Callable

import attrs
import pluggy

from gisdsl.diagnostics import Collector, GisError
from gisdsl.model import DERIVABLE_FAMILIES, FAMILIES, ActionKind

PROJECT = "gisdsl"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)

# Modules registered before the entry points, as ordinary plugins.
BUILTIN_PLUGINS = ("gisdsl.actions", "gisdsl.planners.builtin")


class Specs:
    @hookspec
    def gisdsl_action_kinds(self, register: Callable[..., None]) -> None:
        """Register action kinds: `register(name, family, duration, doc)`.

        `family` is one of connect, fetch, discard, manipulate or collaborate; a kind whose
        name differs from its family is a derived action (a copy of manipulate or
        collaborate with its own name, configuration predicate and duration).
        """

    @hookspec
    def gisdsl_planner_backends(self, register: Callable[..., None]) -> None:
        """Register planner backends: `register(backend)`, a `gisdsl.planners.backend.Backend`."""


@attrs.frozen
class PluginInfo:
    name: str
    version: str
    builtin: bool
    hooks: tuple[str, ...]
    action_kinds: tuple[str, ...] = ()
    backends: tuple[str, ...] = ()
    error: str | None = None


@lru_cache(maxsize=1)
def plugin_manager() -> pluggy.PluginManager:
    """Built-ins first, then entry points, then `check_pending` so a misspelt hook fails loudly."""
    pm = pluggy.PluginManager(PROJECT)
    pm.add_hookspecs(Specs)
    _broken.clear()
    for module_name in BUILTIN_PLUGINS:
        try:
            pm.register(importlib.import_module(module_name), name=module_name)
        except ImportError as exc:  # a stage under construction must not hide the others
            _broken.append(f"built-in plugin {module_name} failed to load: {exc}")
    try:
        pm.load_setuptools_entrypoints(PROJECT)
    except Exception as exc:  # a plugin that fails to import must not take gisdsl down
        _broken.append(f"a plugin failed to load: {type(exc).__name__}: {exc}")
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        _broken.append(f"a plugin has a hook gisdsl does not know: {exc}")
    if os.environ.get("GISDSL_TRACE_HOOKS"):
        pm.trace.root.setwriter(lambda msg: print(msg, end="", file=sys.stderr))
        pm.enable_tracing()
    return pm


_broken: list[str] = []


def broken_plugins() -> list[str]:
    plugin_manager()
    return list(_broken)


def plugin_name(pm: pluggy.PluginManager, plugin: object) -> str:
    return pm.get_name(plugin) or getattr(plugin, "__name__", repr(plugin))


def _dist_version(pm: pluggy.PluginManager, plugin: object) -> tuple[str, str | None]:
    for p, dist in pm.list_plugin_distinfo():
        if p is plugin:
            return dist.metadata["name"], dist.version
    return plugin_name(pm, plugin), None


def action_kinds() -> dict[str, ActionKind]:
    """Every action kind the installed plugins provide, by name.

    Two plugins that register the same name with different meanings clash: an error that
    names both (see `plugin_problems`); the first registration is kept.
    """
    return dict(_collect_action_kinds()[0])


def plugin_source(pm: pluggy.PluginManager, plugin: object) -> str:
    """Who a plugin is in messages: `builtin`, or the name of its distribution."""
    name = plugin_name(pm, plugin)
    return "builtin" if name in BUILTIN_PLUGINS else _dist_version(pm, plugin)[0]


@lru_cache(maxsize=1)
def _collect_action_kinds() -> tuple[dict[str, ActionKind], tuple, dict[str, tuple[str, ...]]]:
    """(kinds by name, diagnostics, kind names by plugin name), built-ins first."""
    pm = plugin_manager()
    kinds: dict[str, ActionKind] = {}
    by_plugin: dict[str, list[str]] = {}
    problems = Collector()
    for impl in pm.hook.gisdsl_action_kinds.get_hookimpls():  # registration order
        source = plugin_source(pm, impl.plugin)
        added = by_plugin.setdefault(impl.plugin_name, [])

        def register(name: str, family: str, duration: float = 1.0, doc: str = "",
                     _source: str = source, _added: list = added) -> None:
            if family not in FAMILIES:
                problems.error("plugin-family", f"plugin `{_source}` registers action `{name}` "
                               f"with unknown family `{family}`",
                               hint=f"use one of {', '.join(FAMILIES)}")
                return
            if name != family and family not in DERIVABLE_FAMILIES:
                problems.error("plugin-family", f"plugin `{_source}` derives `{name}` from "
                               f"`{family}`; only {' and '.join(DERIVABLE_FAMILIES)} can be derived")
                return
            kind = ActionKind(name, family, float(duration), doc, _source)
            old = kinds.get(name)
            if old is not None and (old.family, old.duration) != (kind.family, kind.duration):
                problems.error("plugin-clash", f"plugins `{old.source}` and `{_source}` both "
                               f"define action `{name}` differently",
                               hint="uninstall one of them, or rename the action in one plugin")
                return
            kinds.setdefault(name, kind)
            _added.append(name)

        try:
            impl.function(register=register)
        except Exception as exc:
            problems.error("plugin-broken", f"plugin `{source}` failed in gisdsl_action_kinds: "
                           f"{type(exc).__name__}: {exc}", hint="fix or uninstall the plugin")
    return kinds, tuple(problems.diagnostics), {k: tuple(v) for k, v in by_plugin.items()}


def plugin_problems() -> list:
    """Diagnostics about broken or clashing plugins (shown by `gisdsl plugins` and `check`)."""
    from gisdsl.diagnostics import Diagnostic

    diags = list(_collect_action_kinds()[1])
    diags += [Diagnostic("error", "plugin-broken", msg) for msg in broken_plugins()]
    return diags


def _backend_names(pm: pluggy.PluginManager, plugin: object) -> tuple[str, ...]:
    names: list[str] = []
    for impl in pm.hook.gisdsl_planner_backends.get_hookimpls():
        if impl.plugin is plugin:
            try:
                impl.function(register=lambda backend, *a, **k: names.append(
                    getattr(backend, "name", str(backend))))
            except Exception:
                pass
    return tuple(names)


def plugins() -> list[PluginInfo]:
    """Every registered plugin with its version, hooks and what it adds (`gisdsl plugins`)."""
    pm = plugin_manager()
    by_plugin = _collect_action_kinds()[2]
    out = []
    for plugin in pm.get_plugins():
        name = plugin_name(pm, plugin)
        builtin = name in BUILTIN_PLUGINS
        dist, version = _dist_version(pm, plugin)
        out.append(PluginInfo(
            name=name if builtin else dist,
            version=_gisdsl_version() if builtin else (version or "?"),
            builtin=builtin,
            hooks=tuple(sorted(h.name for h in pm.get_hookcallers(plugin) or ())),
            action_kinds=by_plugin.get(name, ()),
            backends=_backend_names(pm, plugin),
        ))
    out.sort(key=lambda p: (not p.builtin, p.name))
    return out


def _gisdsl_version() -> str:
    from gisdsl import __version__

    return __version__


def reset() -> None:
    """Forget the cached manager (tests that register a throw-away plugin call this)."""
    plugin_manager.cache_clear()
    _collect_action_kinds.cache_clear()


__all__ = ["hookimpl", "hookspec", "plugin_manager", "action_kinds", "plugins", "reset", "GisError"]
