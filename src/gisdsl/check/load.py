"""`load`: parse + action kinds + check, the one call the later stages make; it returns
the checked `Site` they all take."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

from gisdsl.check.checker import check
from gisdsl.check.site import Site
from gisdsl.diagnostics import Diagnostic, GisError
from gisdsl.model import ActionKind, Scenario
from gisdsl.parse import parse_file, parse_text, read_source


def load(source: str | Path, strict: bool = False, *, text: str | None = None,
         kinds: Mapping[str, ActionKind] | None = None) -> Site:
    """Parse a `.gis` file (or `text`, shown as `source`), build its action kinds, check it.

    Returns the checked `Site`; raises `GisError` (with `.sources`) on errors, and with
    `strict=True` on warnings too; an error of the check (not of the parse) also has
    `.parsed`, the (scenario, kinds) it checked. `kinds` defaults to the installed plugins'
    kinds.
    """
    uri = str(source)
    if text is None:
        scenario = parse_file(source)
        shown = read_source(source)
    else:
        scenario = parse_text(text, uri)
        shown = text if isinstance(text, str) else bytes(text).decode("utf-8", "replace")
    try:
        return checked(scenario, kinds, strict)
    except GisError as exc:
        exc.sources = {**(getattr(exc, "sources", None) or {}), uri: shown}
        raise


def load_text(text: str, uri: str = "<string>", strict: bool = False,
              kinds: Mapping[str, ActionKind] | None = None) -> Site:
    """`load` for text in memory (tests, editors)."""
    return load(uri, strict, text=text, kinds=kinds)


def checked(scenario: Scenario, kinds: Mapping[str, ActionKind] | None = None,
            strict: bool = False) -> Site:
    """The `Site` of a scenario already built (by the parser, or as model objects in a
    test): its action kinds, then the check; `GisError` on errors, as `load` has it."""
    all_kinds, plugin_notes = action_kinds_for(scenario, kinds)
    try:
        warnings = check(scenario, all_kinds, strict=strict, _extra=plugin_notes)
    except GisError as exc:
        exc.parsed = (scenario, all_kinds)  # it parsed: `check --json` still sums it up
        raise
    return Site.of(scenario, all_kinds, warnings)


def action_kinds_for(scenario: Scenario, kinds: Mapping[str, ActionKind] | None = None,
                     ) -> tuple[dict[str, ActionKind], list[Diagnostic]]:
    """The kinds a file may use: the plugins' (or `kinds`), then its own `action` lines,
    which win over a plugin's kind of the same name. The plugins' problems come too: they
    are warnings (gisdsl works on without the plugin), never the file's errors."""
    notes: list[Diagnostic] = []
    if kinds is None:
        from gisdsl import plugins as hooks

        base = dict(hooks.action_kinds())
        notes = hooks.plugin_problems()
    else:
        base = dict(kinds)
    for action in scenario.actions:
        base[action.name] = action
    return base, notes
