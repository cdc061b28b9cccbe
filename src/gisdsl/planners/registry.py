"""The planner backends installed here: the ones plugins register (through
`gisdsl.plugins.collect`, the built-in ones included) and the external commands of
gisdsl-planners.toml, with what went wrong registering them. A backend is admitted only
when it has what `interface.PlannerBackend` asks for, so that no caller has to guard."""

from __future__ import annotations

from functools import lru_cache
from typing import Any, Sequence

import attrs

from gisdsl.diagnostics import Diagnostic, did_you_mean
from gisdsl.planners.command import _load_config, config_path, config_problems
from gisdsl.planners.interface import Capabilities, Composite, PlannerBackend, protocol_members
from gisdsl.plugins import Refused, Registration, collect, plugin_manager

DEFAULT_PLANNER = "kairos"
# the entry-point group of plugins that add planners only: loaded when backends are first
# asked for (gisdsl's own planners are there), so that checking a site imports no planner
PLANNERS_GROUP = "gisdsl.planners"


def _admit_backend(source: str, backend: Any) -> tuple[str, Any, str]:
    """A registered object, admitted as a backend when it has every member of the
    interface and its capabilities are `Capabilities`; `Refused` (planner-broken) says
    what it lacks. The one place that looks at an object of a plugin without trusting it."""
    source = getattr(backend, "source", None) or source  # a TOML entry names its file
    name = getattr(backend, "name", None)
    if not isinstance(name, str) or not name:
        raise Refused(Diagnostic("error", "planner-broken", f"plugin `{source}` registers a "
                                 f"planner without a name: {backend!r}"))
    members = dir(backend)  # not hasattr: a property (a version asked of a program) stays unread
    missing = [m for m in protocol_members(PlannerBackend) if m not in members]
    if missing:
        raise Refused(Diagnostic("error", "planner-broken", f"plugin `{source}` registers "
                                 f"planner `{name}` without {', '.join(missing)}",
                                 hint="subclass gisdsl.planners.Backend (the interface is "
                                      "gisdsl.planners.interface.PlannerBackend)"))
    if not isinstance(backend.capabilities, Capabilities):
        raise Refused(Diagnostic("error", "planner-broken", f"plugin `{source}` registers "
                                 f"planner `{name}` whose capabilities are a "
                                 f"{type(backend.capabilities).__name__}, not Capabilities",
                                 hint="use gisdsl.planners.Capabilities(...)"))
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
                                _backends_broken, group=PLANNERS_GROUP)


def _config_key() -> tuple:
    path = config_path()
    try:
        mtime = path.stat().st_mtime_ns if path is not None else None
    except OSError:
        mtime = None
    return id(plugin_manager()), str(path), mtime


@lru_cache(maxsize=4)
def _collect(key: tuple):
    """The registry for one plugin manager and one state of the TOML (`_config_key`)."""
    found = collect(PLANNER_BACKENDS)
    return attrs.evolve(found, problems=found.problems + tuple(config_problems()))


def planner_registry():
    """The backends, the problems and the backend names each plugin registered."""
    return _collect(_config_key())


def backends() -> dict[str, PlannerBackend]:
    """Every planner backend the installed plugins (and gisdsl-planners.toml) provide."""
    return dict(planner_registry().items)


def planner_problems() -> list[Diagnostic]:
    """Clashing or broken planner plugins and configuration entries."""
    return list(planner_registry().problems)


def reset() -> None:
    """Forget the collected backends (tests that change plugins or the TOML call this)."""
    _collect.cache_clear()
    _load_config.cache_clear()


class UnknownPlanner(KeyError):
    """A name no backend has. `broken` are the planner-broken problems of the moment: the
    planner may be missing because its plugin (or gisdsl's own module) failed to load."""

    def __init__(self, name: str, known: Sequence[str], broken: Sequence[Diagnostic] = (),
                 reason: str | None = None):
        self.name = name
        self.known = tuple(known)
        self.suggestion = did_you_mean(name, known)
        self.broken = tuple(broken)
        self.reason = reason  # why a composite's name (`portfolio:A+B`) names no planner
        super().__init__(name)

    def __str__(self) -> str:
        if self.reason:
            return f"`{self.name}` names no planner: {self.reason}"
        msg = f"unknown planner `{self.name}`"
        if self.suggestion:
            msg += f"; did you mean `{self.suggestion}`?"
        for problem in self.broken:
            msg += f"; it may be missing because {problem.message}"
        return msg


MEMBERS_SEP, MEMBER_SEP = ":", "+"  # `portfolio:kairos+lpg`: a composite and its members


def get_backend(name: str) -> PlannerBackend:
    """The backend of that name; `NAME:A+B` is the composite NAME (the portfolio) of the
    members A and B, a planner name like any other."""
    found = backends()
    base, sep, members = name.partition(MEMBERS_SEP)
    if sep and isinstance(found.get(base), Composite):
        try:
            return found[base].with_members(members.split(MEMBER_SEP))
        except ValueError as exc:
            raise UnknownPlanner(name, sorted(found), reason=str(exc)) from None
    if name not in found:
        broken = [d for d in planner_problems() if d.code == "planner-broken"]
        raise UnknownPlanner(name, sorted(found), broken)
    return found[name]


__all__ = ["DEFAULT_PLANNER", "PLANNERS_GROUP", "PLANNER_BACKENDS", "backends", "planner_problems", "planner_registry", "reset",
           "UnknownPlanner", "get_backend", "MEMBERS_SEP", "MEMBER_SEP"]
