"""The hook specifications: what a gisdsl plugin may implement (as simonw/llm's hookspecs.py).

Each hook takes a `register` callback, so one plugin adds several things with one hook.
A plugin marks its implementations with `hookimpl`; loading, listing and the registries
built from these hooks are in `gisdsl.plugins`.
"""

from __future__ import annotations

from typing import Callable

import pluggy

PROJECT = "gisdsl"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)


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
        """Register planner backends: `register(backend)`, a `gisdsl.planners.Backend`."""


SPEC_NAMES = tuple(n for n in vars(Specs) if n.startswith("gisdsl_"))

# What this module offered before the plugin manager moved to gisdsl.plugins: forwarded on
# first use, so that importing the hook specifications still loads nothing else.
_MOVED = ("plugin_manager", "action_kinds", "plugins", "call_hook", "load_problems",
          "broken_plugins", "reset", "GisError")


def __getattr__(name: str):
    if name in _MOVED:
        import importlib
        import warnings

        _plugins = importlib.import_module("gisdsl.plugins")
        warnings.warn(f"gisdsl.hooks.{name} moved to gisdsl.plugins.{name}", DeprecationWarning,
                      stacklevel=2)
        return getattr(_plugins, name)
    raise AttributeError(f"module 'gisdsl.hooks' has no attribute {name!r}")

__all__ = ["PROJECT", "hookspec", "hookimpl", "Specs", "SPEC_NAMES"]
