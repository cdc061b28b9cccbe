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

__all__ = ["PROJECT", "hookspec", "hookimpl", "Specs", "SPEC_NAMES"]
