"""The plugins: loading them, the registries their hooks fill, and `gisdsl plugins`.

Built-in kinds and backends register through the same hooks (`gisdsl.hooks`) as any
plugin; third-party plugins come from the `gisdsl` entry-point group, each distribution
loaded on its own so that a broken one hides nothing else. Every hook is called one plugin
at a time (`call_hook`), so one that raises cannot stop the others; `GISDSL_TRACE_HOOKS=1`
prints each call and each registration to stderr. The built-in planners are a plugin whose
module is imported only when backends are asked for: checking a `.gis` file imports no
planner.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import os
import re
import sys
from functools import lru_cache
from typing import Any, Callable

import attrs
import pluggy

from gisdsl.diagnostics import Collector, Diagnostic, GisError
from gisdsl.hooks import PROJECT, SPEC_NAMES, Specs, hookimpl
from gisdsl.model import ActionKind
from gisdsl.vocabulary import DERIVABLE, KIND_FAMILIES


class _PlannersOnDemand:
    """A plugin named by its module, as an entry point names one, whose module is imported
    when its hook is first called: the built-in planners, so that checking a `.gis` file
    imports no planner. This module never imports a stage above it: the planners stage
    registers through the manager like any plugin."""

    def __init__(self, module: str):
        self.module = module

    @hookimpl
    def gisdsl_planner_backends(self, register: Callable[..., None]) -> None:
        importlib.import_module(self.module).gisdsl_planner_backends(register)


# Registered before the entry points, as ordinary plugins: name -> the plugin object.
BUILTIN_PLUGINS: dict[str, Callable[[], object]] = {
    "gisdsl.actions": lambda: importlib.import_module("gisdsl.actions"),
    "gisdsl.planners.builtin": lambda: _PlannersOnDemand("gisdsl.planners.builtin"),
}


@attrs.frozen
class Lost:
    """A registration that lost a clash of names: `name`, kept from the plugin `kept`."""

    name: str
    kept: str

    def as_json(self) -> dict:
        return {"name": self.name, "kept": self.kept}


@attrs.frozen
class PluginInfo:
    """One plugin for `gisdsl plugins`; a distribution that failed to load has `error` set.
    `lost_*` are its registrations that lost a clash of names (another plugin's is used)."""

    name: str
    version: str
    builtin: bool
    hooks: tuple[str, ...]
    action_kinds: tuple[str, ...] = ()
    backends: tuple[str, ...] = ()
    error: str | None = None
    lost_action_kinds: tuple[Lost, ...] = ()
    lost_backends: tuple[Lost, ...] = ()

    def as_json(self) -> dict:
        return {"name": self.name, "version": self.version, "builtin": self.builtin,
                "hooks": list(self.hooks), "action_kinds": list(self.action_kinds),
                "planners": list(self.backends), "error": self.error,
                "lost_action_kinds": [lost.as_json() for lost in self.lost_action_kinds],
                "lost_planners": [lost.as_json() for lost in self.lost_backends]}


@attrs.frozen
class _Loaded:
    """What loading found: the manager, the distribution of each entry-point plugin (by
    plugin name), the distributions that failed, and the problems to report."""

    pm: pluggy.PluginManager
    dists: dict[str, tuple[str, str]]
    failed: tuple[PluginInfo, ...]
    problems: tuple[Diagnostic, ...]


def tracing() -> bool:
    return bool(os.environ.get("GISDSL_TRACE_HOOKS"))


def _trace(message: str) -> None:
    print(f"gisdsl hooks: {message}", file=sys.stderr, flush=True)


@lru_cache(maxsize=1)
def _load() -> _Loaded:
    """Built-ins first, then each distribution of the `gisdsl` entry-point group on its own
    (not pluggy's all-or-nothing `load_setuptools_entrypoints`): a distribution that fails to
    import is reported by name and version, and every other one is kept."""
    pm = pluggy.PluginManager(PROJECT)
    pm.add_hookspecs(Specs)
    if tracing():
        pm.add_hookcall_monitoring(_trace_before, _trace_after)
    dists: dict[str, tuple[str, str]] = {}
    failed: list[PluginInfo] = []
    problems: list[Diagnostic] = []
    for module_name, plugin in BUILTIN_PLUGINS.items():
        try:
            pm.register(plugin(), name=module_name)
        except ImportError as exc:  # a stage under construction must not hide the others
            problems.append(Diagnostic("warning", "plugin-broken", f"built-in plugin {module_name} "
                                       f"failed to load: {type(exc).__name__}: {exc}"))
    for dist, entry_points in _plugin_distributions():
        _load_distribution(pm, dist, entry_points, dists, failed, problems)
    return _Loaded(pm, dists, tuple(failed), tuple(problems))


def _plugin_distributions() -> list[tuple[importlib.metadata.Distribution, list]]:
    """Each installed distribution with entry points in the `gisdsl` group, once: a copy
    later on sys.path (an editable install seen twice) is shadowed, as for imports."""
    seen: set[str] = set()
    out = []
    for dist in importlib.metadata.distributions():
        entry_points = [ep for ep in dist.entry_points if ep.group == PROJECT]
        name = _dist_name(dist)
        key = re.sub(r"[-_.]+", "-", name).lower()
        if entry_points and key not in seen:
            seen.add(key)
            out.append((dist, entry_points))
    return out


def _dist_name(dist: importlib.metadata.Distribution) -> str:
    return dist.metadata["Name"] or "(a distribution without a name)"


def _load_distribution(pm: pluggy.PluginManager, dist, entry_points: list,
                       dists: dict, failed: list, problems: list) -> None:
    """Register every entry point of one distribution, or none of them: a half-loaded
    distribution would add some of its kinds and planners without the rest."""
    name, version = _dist_name(dist), dist.version or "?"
    label = f"{name} {version}"
    loaded: list[str] = []
    for ep in entry_points:
        if pm.get_plugin(ep.name) is not None:
            problems.append(Diagnostic(
                "warning", "plugin-clash", f"plugin `{label}` has entry point `{ep.name}`, a name "
                f"`{plugin_label(pm, pm.get_plugin(ep.name), dists)}` already uses; it is not "
                f"loaded", hint="rename the entry point in one of them, or uninstall one"))
            continue
        try:
            pm.register(ep.load(), name=ep.name)
        except (Exception, SystemExit) as exc:  # a plugin's import must not take gisdsl down
            if pm.get_plugin(ep.name) is not None:  # pluggy registers before it validates
                pm.unregister(name=ep.name)
            for done in loaded:
                pm.unregister(name=done)
                del dists[done]
            error = f"{type(exc).__name__}: {exc}"
            failed.append(PluginInfo(name, version, builtin=False, hooks=(), error=error))
            problems.append(Diagnostic(
                "warning", "plugin-broken", f"plugin `{label}` failed to load (entry point "
                f"`{ep.name} = {ep.value}`): {error}; its action kinds and planners are missing",
                hint=f"fix the plugin, or uninstall it: pip uninstall {name}"))
            return
        loaded.append(ep.name)
        dists[ep.name] = (name, version)
    for plugin_name_ in loaded:
        problems.extend(_unknown_hooks(pm, plugin_name_, label))


def _unknown_hooks(pm: pluggy.PluginManager, plugin_name_: str, label: str) -> list[Diagnostic]:
    """A misspelt hook would otherwise be silently never called."""
    unknown = sorted(c.name for c in pm.get_hookcallers(pm.get_plugin(plugin_name_)) or ()
                     if not c.has_spec())
    if not unknown:
        return []
    return [Diagnostic(
        "warning", "plugin-broken", f"plugin `{label}` implements hook"
        f"{'s' * (len(unknown) > 1)} {', '.join(f'`{u}`' for u in unknown)} that gisdsl "
        f"does not know; it is never called",
        hint="the hooks are " + ", ".join(f"`{h}`" for h in SPEC_NAMES))]


def plugin_manager() -> pluggy.PluginManager:
    return _load().pm


def broken_plugins() -> list[PluginInfo]:
    """The installed distributions that failed to load, with their errors."""
    return list(_load().failed)


def load_problems() -> list[Diagnostic]:
    """Problems found while loading the plugins (a distribution that failed, a clash of
    entry-point names, an unknown hook): for every command that depends on plugins."""
    return list(_load().problems)


def plugin_name(pm: pluggy.PluginManager, plugin: object) -> str:
    return pm.get_name(plugin) or getattr(plugin, "__name__", None) or type(plugin).__name__


def plugin_label(pm: pluggy.PluginManager, plugin: object, dists: dict | None = None) -> str:
    """A plugin in messages and traces: `gisdsl.actions (built-in)`, `gisdsl-assembly 0.1.0`
    (its distribution), or the name it was registered under; never a module's repr."""
    name = plugin_name(pm, plugin)
    if name in BUILTIN_PLUGINS:
        return f"{name} (built-in)"
    dist = (_load().dists if dists is None else dists).get(name)
    return f"{dist[0]} {dist[1]}" if dist else name


def plugin_source(pm: pluggy.PluginManager, plugin: object) -> str:
    """Who a plugin is in an action kind's `source`: `builtin`, or its distribution's name."""
    name = plugin_name(pm, plugin)
    if name in BUILTIN_PLUGINS:
        return "builtin"
    dist = _load().dists.get(name)
    return dist[0] if dist else name


def call_hook(hook_name: str, impl: pluggy.HookImpl, **kwargs) -> None:
    """Call one plugin's implementation of a hook, through pluggy (so GISDSL_TRACE_HOOKS sees
    it), and let its exception out to the caller: one plugin that raises cannot stop the
    others, as one call of `pm.hook.NAME` would."""
    pm = plugin_manager()
    if tracing():
        kwargs = {k: _traced_register(v) if k == "register" else v for k, v in kwargs.items()}
    others = [p for p in pm.get_plugins() if p is not impl.plugin]
    pm.subset_hook_caller(hook_name, remove_plugins=others)(**kwargs)


def _traced_register(register: Callable[..., None]) -> Callable[..., None]:
    def traced(*args, **kwargs):
        shown = [repr(a) for a in args] + [f"{k}={v!r}" for k, v in kwargs.items()]
        _trace(f"  register({', '.join(shown)})")
        return register(*args, **kwargs)

    return traced


def _trace_before(hook_name: str, hook_impls, kwargs) -> None:
    pm = plugin_manager()
    names = ", ".join(plugin_label(pm, impl.plugin) for impl in hook_impls) or "no plugin"
    _trace(f"{hook_name}({', '.join(kwargs)}) -> {names}")


def _trace_after(outcome, hook_name: str, hook_impls, kwargs) -> None:
    if outcome.exception is not None:
        exc = outcome.exception
        _trace(f"  {hook_name} raised {type(exc).__name__}: {exc}")
    else:
        result = outcome.get_result()
        _trace(f"  {hook_name} done" + (f", returned {result!r}" if result else ""))


# --------------------------------------------------------------------------- registries

class Refused(Exception):
    """A registration that is not taken: carries the diagnostic that says why."""

    def __init__(self, diagnostic: Diagnostic):
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic


@attrs.frozen
class Registration:
    """How one hook's registrations become a registry. `admit(source, *args, **kwargs)`
    returns (name, item, source) or raises `Refused`; `clash(name, old, old_source, item,
    source)` is the error for a second registration of a name, or None when it is the same
    thing again; `broken(label, exc)` reports a plugin whose hook raised."""

    hook: str
    admit: Callable[..., tuple[str, Any, str]]
    clash: Callable[[str, Any, str, Any, str], Diagnostic | None]
    broken: Callable[[str, Exception], Diagnostic]


@attrs.frozen
class Registry:
    """What one hook registered: items by name (the first registration kept, in
    registration order, built-ins first), the problems, the names each plugin added, and
    each plugin's registrations that lost a clash of names."""

    items: dict[str, Any]
    problems: tuple[Diagnostic, ...]
    by_plugin: dict[str, tuple[str, ...]]
    lost: dict[str, tuple[Lost, ...]] = attrs.field(factory=dict)


def collect(registration: Registration) -> Registry:
    """Call every plugin's implementation of `registration.hook`, one at a time, and keep
    what it registers: the one register-and-collect loop for every kind of thing."""
    pm = plugin_manager()
    items: dict[str, Any] = {}
    source_of: dict[str, str] = {}
    by_plugin: dict[str, list[str]] = {}
    lost: dict[str, list[Lost]] = {}
    problems: list[Diagnostic] = []
    for impl in getattr(pm.hook, registration.hook).get_hookimpls():  # registration order
        added = by_plugin.setdefault(impl.plugin_name, [])
        lost_here = lost.setdefault(impl.plugin_name, [])

        def register(*args, _source: str = plugin_source(pm, impl.plugin),
                     _added: list = added, _lost: list = lost_here, **kwargs) -> None:
            try:
                name, item, source = registration.admit(_source, *args, **kwargs)
            except Refused as refused:
                problems.append(refused.diagnostic)
                return
            if name in items:
                clash = registration.clash(name, items[name], source_of[name], item, source)
                if clash is not None:
                    problems.append(clash)
                    _lost.append(Lost(name, source_of[name]))
                    return
            else:
                items[name], source_of[name] = item, source
            _added.append(name)

        try:
            call_hook(registration.hook, impl, register=register)
        except Exception as exc:
            problems.append(registration.broken(plugin_label(pm, impl.plugin), exc))
    return Registry(items, tuple(problems), {k: tuple(v) for k, v in by_plugin.items()},
                    {k: tuple(v) for k, v in lost.items() if v})


def _admit_kind(source: str, name: str, family: str, duration: float = 1.0,
                doc: str = "") -> tuple[str, ActionKind, str]:
    problems = Collector()
    if family not in KIND_FAMILIES:
        problems.warning("plugin-family", f"plugin `{source}` registers action `{name}` "
                       f"with unknown family `{family}`", hint=f"use one of {', '.join(KIND_FAMILIES)}")
    elif name != family and family not in DERIVABLE:
        problems.warning("plugin-family", f"plugin `{source}` derives `{name}` from "
                       f"`{family}`; only {' and '.join(DERIVABLE)} can be derived")
    if problems.diagnostics:
        raise Refused(problems.diagnostics[0])
    return name, ActionKind(name, family, float(duration), doc, source), source


def _kind_clash(name: str, old: ActionKind, old_source: str, kind: ActionKind,
                source: str) -> Diagnostic | None:
    if (old.family, old.duration) == (kind.family, kind.duration):
        return None
    return Diagnostic("warning", "plugin-clash", f"plugins `{old.source}` and `{source}` both "
                      f"define action `{name}` differently",
                      hint="uninstall one of them, or rename the action in one plugin")


ACTION_KINDS = Registration(
    "gisdsl_action_kinds", _admit_kind, _kind_clash,
    lambda label, exc: Diagnostic(
        "warning", "plugin-broken", f"plugin `{label}` failed in gisdsl_action_kinds: "
        f"{type(exc).__name__}: {exc}; the kinds it registered before are kept",
        hint="fix the plugin, or uninstall it"))


def _admit_backend(source: str, backend: Any) -> tuple[str, Any, str]:
    source = getattr(backend, "source", None) or source
    name = getattr(backend, "name", None)
    if not isinstance(name, str) or not name:
        raise Refused(Diagnostic("error", "planner-broken", f"plugin `{source}` registers a "
                                 f"planner without a name: {backend!r}"))
    missing = [a for a in ("solve", "available", "capabilities") if not hasattr(backend, a)]
    if missing:
        raise Refused(Diagnostic("error", "planner-broken", f"plugin `{source}` registers "
                                 f"planner `{name}` without {', '.join(missing)}",
                                 hint="subclass gisdsl.planners.Backend"))
    return name, backend, source


def _backend_clash(name: str, old: Any, old_source: str, backend: Any, source: str) -> Diagnostic:
    return Diagnostic("error", "planner-clash", f"plugins `{old_source}` and `{source}` both "
                      f"register planner `{name}`; keeping the one from `{old_source}`",
                      hint="uninstall one of them, or rename the planner in one")


def _backends_broken(label: str, exc: Exception) -> Diagnostic:
    if label.endswith("(built-in)"):  # gisdsl's own planners: a bug or a broken install
        return Diagnostic("error", "planner-broken", f"the built-in planners of gisdsl did not "
                          f"all load: {type(exc).__name__}: {exc}; the planners named there are "
                          "missing", hint="reinstall gisdsl (pip install --force-reinstall "
                          "gisdsl); if that does not help, it is a bug in gisdsl: report it")
    return Diagnostic("error", "planner-broken", f"plugin `{label}` failed in "
                      f"gisdsl_planner_backends: {type(exc).__name__}: {exc}",
                      hint="fix or uninstall the plugin")


PLANNER_BACKENDS = Registration("gisdsl_planner_backends", _admit_backend, _backend_clash,
                                _backends_broken)


@lru_cache(maxsize=1)
def _action_kinds() -> Registry:
    return collect(ACTION_KINDS)


def action_kinds() -> dict[str, ActionKind]:
    """Every action kind the installed plugins provide, by name.

    Two plugins that register the same name with different meanings clash: an error that
    names both (see `plugin_problems`); the first registration is kept.
    """
    return dict(_action_kinds().items)


def plugin_problems() -> list[Diagnostic]:
    """Diagnostics about broken or clashing plugins (shown by `gisdsl plugins` and `check`)."""
    return load_problems() + list(_action_kinds().problems)


def plugins(planners: Registry | None = None) -> list[PluginInfo]:
    """Every plugin with its version, hooks and what it adds (`gisdsl plugins`), and every
    distribution that failed to load, with its error. `planners` is the planner stage's
    registry (`gisdsl.planners.registry.planner_registry()`): given by the caller, so that
    listing the plugins imports no planner, and this module no stage above it."""
    pm = plugin_manager()
    kinds = _action_kinds()
    planners = planners or Registry({}, (), {})
    out = list(broken_plugins())
    for plugin in pm.get_plugins():
        name = plugin_name(pm, plugin)
        builtin = name in BUILTIN_PLUGINS
        dist, version = _load().dists.get(name, (name, None))
        out.append(PluginInfo(
            name=name if builtin else dist,
            version=_gisdsl_version() if builtin else (version or "?"),
            builtin=builtin,
            hooks=tuple(sorted(h.name for h in pm.get_hookcallers(plugin) or ())),
            action_kinds=kinds.by_plugin.get(name, ()),
            backends=planners.by_plugin.get(name, ()),
            lost_action_kinds=kinds.lost.get(name, ()),
            lost_backends=planners.lost.get(name, ()),
        ))
    out.sort(key=lambda p: (not p.builtin, p.name))
    return out


def _gisdsl_version() -> str:
    from gisdsl import __version__

    return __version__


def reset() -> None:
    """Forget the cached manager and registries (tests that register a throw-away plugin)."""
    _load.cache_clear()
    reset_registries()


def reset_registries() -> None:
    """Collect the action kinds again from the same manager (a plugin was registered into
    it); the planner registry is keyed by the manager, and `planners.reset` clears it."""
    _action_kinds.cache_clear()


__all__ = ["plugin_manager", "action_kinds", "plugins", "plugin_problems", "call_hook",
           "collect", "Registration", "Registry", "Refused", "load_problems",
           "broken_plugins", "reset", "reset_registries", "PluginInfo", "Lost", "GisError"]
