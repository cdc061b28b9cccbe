"""The plugins: loading them, the registries their hooks fill, and `gisdsl plugins`.

Every plugin is an entry point, gisdsl's own ones too: its distribution declares the
built-in action kinds (`gisdsl.actions`) in the `gisdsl` group and the built-in planners
(`gisdsl.planners.builtin`) in the `gisdsl.planners` group (pyproject.toml), loaded like any
plugin's, gisdsl's first (as miniwdl's default plugins are entry points of its own, of the
group that needs them). The `gisdsl` group is loaded when the manager is first asked for;
another group when a registry that needs it collects (`Registration.group`): checking a
`.gis` file imports no planner, and this module imports no stage above it. Each
distribution is loaded on its own, so that a broken one hides nothing else. Every hook is
called one plugin at a time (`call_hook`), so one that raises cannot stop the others;
`GISDSL_TRACE_HOOKS=1` prints each call and each registration to stderr.
"""

from __future__ import annotations

import importlib.metadata
import os
import re
import sys
from functools import lru_cache
from typing import Any, Callable

import attrs
import pluggy

from gisdsl.diagnostics import Collector, Diagnostic, GisError
from gisdsl.hooks import PROJECT, SPEC_NAMES, Specs
from gisdsl.model import ActionKind
from gisdsl.vocabulary import DERIVABLE, KIND_FAMILIES


GISDSL = "gisdsl"  # gisdsl's own distribution, whose plugins are the built-in ones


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


@attrs.define
class _Loaded:
    """What loading found so far: the manager, the distribution of each entry-point plugin
    (by plugin name), the distributions that failed, the problems to report, and the
    entry-point groups loaded."""

    pm: pluggy.PluginManager
    dists: dict[str, tuple[str, str]] = attrs.field(factory=dict)
    failed: list[PluginInfo] = attrs.field(factory=list)
    problems: list[Diagnostic] = attrs.field(factory=list)
    groups: set[str] = attrs.field(factory=set)


def tracing() -> bool:
    return bool(os.environ.get("GISDSL_TRACE_HOOKS"))


def _trace(message: str) -> None:
    print(f"gisdsl hooks: {message}", file=sys.stderr, flush=True)


@lru_cache(maxsize=1)
def _load() -> _Loaded:
    """The manager with the hook specifications and the plugins of the `gisdsl` group."""
    pm = pluggy.PluginManager(PROJECT)
    pm.add_hookspecs(Specs)
    if tracing():
        pm.add_hookcall_monitoring(_trace_before, _trace_after)
    loaded = _Loaded(pm)
    _load_group(loaded, PROJECT)
    return loaded


def load_group(group: str) -> None:
    """Load the plugins of an entry-point group into the manager, once (a registry that
    needs them asks: the planners' `gisdsl.planners`)."""
    loaded = _load()
    if group not in loaded.groups:
        _load_group(loaded, group)


def _load_group(loaded: _Loaded, group: str) -> None:
    """Each distribution with entry points in `group` on its own, gisdsl's first (not
    pluggy's all-or-nothing `load_setuptools_entrypoints`): a distribution that fails to
    import is reported by name and version, and every other one is kept."""
    loaded.groups.add(group)
    found = _plugin_distributions(group)
    if group == PROJECT and not any(_key(_dist_name(d)) == GISDSL for d, _ in found):
        loaded.problems.append(Diagnostic(
            "warning", "plugin-broken", "gisdsl's own plugins (its action kinds and planners) "
            "were not found: gisdsl runs without being installed as a distribution",
            hint="install it: pip install -e . (or make install)"))
    for dist, entry_points in found:
        _load_distribution(loaded, dist, entry_points)


def _key(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _plugin_distributions(group: str) -> list[tuple[importlib.metadata.Distribution, list]]:
    """Each installed distribution with entry points in `group`, once (a copy later on
    sys.path, an editable install seen twice, is shadowed, as for imports), gisdsl's own
    first: its plugins are the built-in ones, which win a clash of names."""
    seen: set[str] = set()
    out = []
    for dist in importlib.metadata.distributions():
        entry_points = [ep for ep in dist.entry_points if ep.group == group]
        key = _key(_dist_name(dist))
        if entry_points and key not in seen:
            seen.add(key)
            out.append((dist, entry_points))
    return sorted(out, key=lambda found: _key(_dist_name(found[0])) != GISDSL)


def _dist_name(dist: importlib.metadata.Distribution) -> str:
    return dist.metadata["Name"] or "(a distribution without a name)"


def _load_distribution(loaded: _Loaded, dist, entry_points: list) -> None:
    """Register every entry point of one distribution, or none of them: a half-loaded
    distribution would add some of its kinds and planners without the rest."""
    pm, dists = loaded.pm, loaded.dists
    name, version = _dist_name(dist), dist.version or "?"
    label = f"{name} {version}"
    done: list[str] = []
    for ep in entry_points:
        if pm.get_plugin(ep.name) is not None:
            loaded.problems.append(Diagnostic(
                "warning", "plugin-clash", f"plugin `{label}` has entry point `{ep.name}`, a name "
                f"`{plugin_label(pm, pm.get_plugin(ep.name), dists)}` already uses; it is not "
                f"loaded", hint="rename the entry point in one of them, or uninstall one"))
            continue
        try:
            pm.register(ep.load(), name=ep.name)
        except (Exception, SystemExit) as exc:  # a plugin's import must not take gisdsl down
            if pm.get_plugin(ep.name) is not None:  # pluggy registers before it validates
                pm.unregister(name=ep.name)
            for registered in done:
                pm.unregister(name=registered)
                del dists[registered]
            error = f"{type(exc).__name__}: {exc}"
            loaded.failed.append(PluginInfo(name, version, builtin=False, hooks=(), error=error))
            loaded.problems.append(Diagnostic(
                "warning", "plugin-broken", f"plugin `{label}` failed to load (entry point "
                f"`{ep.name} = {ep.value}`): {error}; its action kinds and planners are missing",
                hint=f"fix the plugin, or uninstall it: pip uninstall {name}"))
            return
        done.append(ep.name)
        dists[ep.name] = (name, version)
    for plugin_name_ in done:
        loaded.problems.extend(_unknown_hooks(pm, plugin_name_, label))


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


def _builtin(name: str, dists: dict | None = None) -> bool:
    """Whether the plugin registered as `name` is an entry point of gisdsl itself."""
    dist = (_load().dists if dists is None else dists).get(name)
    return dist is not None and _key(dist[0]) == GISDSL


def plugin_label(pm: pluggy.PluginManager, plugin: object, dists: dict | None = None) -> str:
    """A plugin in messages and traces: `gisdsl.actions (built-in)`, `gisdsl-assembly 0.1.0`
    (its distribution), or the name it was registered under; never a module's repr."""
    name = plugin_name(pm, plugin)
    if _builtin(name, dists):
        return f"{name} (built-in)"
    dist = (_load().dists if dists is None else dists).get(name)
    return f"{dist[0]} {dist[1]}" if dist else name


def plugin_source(pm: pluggy.PluginManager, plugin: object) -> str:
    """Who a plugin is in an action kind's `source`: `builtin`, or its distribution's name."""
    name = plugin_name(pm, plugin)
    if _builtin(name):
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
    thing again; `broken(label, exc)` reports a plugin whose hook raised; `group` names the
    entry-point group of the plugins that register only this (loaded on first use)."""

    hook: str
    admit: Callable[..., tuple[str, Any, str]]
    clash: Callable[[str, Any, str, Any, str], Diagnostic | None]
    broken: Callable[[str, Exception], Diagnostic]
    group: str | None = None  # an entry-point group loaded before collecting (load_group)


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
    what it registers: the one register-and-collect loop for every kind of thing. The
    built-in plugins are called first (their registrations win a clash), then the others
    in the order they were registered."""
    if registration.group is not None:
        load_group(registration.group)
    pm = plugin_manager()
    items: dict[str, Any] = {}
    source_of: dict[str, str] = {}
    by_plugin: dict[str, list[str]] = {}
    lost: dict[str, list[Lost]] = {}
    problems: list[Diagnostic] = []
    impls = getattr(pm.hook, registration.hook).get_hookimpls()  # registration order
    for impl in sorted(impls, key=lambda impl: not _builtin(impl.plugin_name)):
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
        builtin = _builtin(name)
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
           "collect", "load_group", "Registration", "Registry", "Refused", "load_problems",
           "broken_plugins", "reset", "reset_registries", "PluginInfo", "Lost", "GisError"]
