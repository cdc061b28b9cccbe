"""The planner backends installed here: the ones plugins register (through
`gisdsl.plugins.collect`, the built-in ones included) and the external commands of
gisdsl-planners.toml, with what went wrong registering them."""

from __future__ import annotations

from functools import lru_cache
from typing import Sequence

import attrs

from gisdsl.diagnostics import Diagnostic, did_you_mean
from gisdsl.planners.command import _load_config, config_path, config_problems
from gisdsl.planners.interface import Backend
from gisdsl.plugins import PLANNER_BACKENDS, collect, plugin_manager

DEFAULT_PLANNER = "kairos"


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


def backends() -> dict[str, Backend]:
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

    def __init__(self, name: str, known: Sequence[str], broken: Sequence[Diagnostic] = ()):
        self.name = name
        self.known = tuple(known)
        self.suggestion = did_you_mean(name, known)
        self.broken = tuple(broken)
        super().__init__(name)

    def __str__(self) -> str:
        msg = f"unknown planner `{self.name}`"
        if self.suggestion:
            msg += f"; did you mean `{self.suggestion}`?"
        for problem in self.broken:
            msg += f"; it may be missing because {problem.message}"
        return msg


def get_backend(name: str) -> Backend:
    found = backends()
    if name not in found:
        broken = [d for d in planner_problems() if d.code == "planner-broken"]
        raise UnknownPlanner(name, sorted(found), broken)
    return found[name]


__all__ = ["DEFAULT_PLANNER", "backends", "planner_problems", "planner_registry", "reset",
           "UnknownPlanner", "get_backend"]
