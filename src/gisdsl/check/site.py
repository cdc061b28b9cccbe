"""`Site`: a scenario that passed `check`, with what the check derived from it.

Every stage after `check` (emit, situations, planners' forms, campaigns, the CLI) takes a
`Site`, never a scenario and its kinds side by side: a step's kind (and so its family) is
looked up once, here, the way the checker saw it, instead of four ways with four answers
for an action nobody defined. Only `check.load`/`load_text`/`checked` make sites, so every
step's action is known: `kind_of` meeting an unknown step is a bug, not bad input.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Iterable, Mapping

import attrs

from gisdsl.diagnostics import Diagnostic
from gisdsl.model import ActionKind, ProcessStep, Scenario

StepKey = tuple[str, str]


def _read_only(mapping: Mapping) -> Mapping:
    return mapping if isinstance(mapping, MappingProxyType) else MappingProxyType(dict(mapping))


@attrs.frozen(eq=False)  # one site per load: compared (and hashed, for caches) by identity
class Site:
    """A checked site.

    `kinds`: the action kinds the file may use (the plugins', then its own `action` lines);
    `warnings`: what the check warned of; `step_kinds`: each step's `ActionKind` by step key;
    `fetched`: the items a fetch step brings in, in no pose until it is done (the main
    scene and every situation's scene leave them out).
    """

    scenario: Scenario
    kinds: Mapping[str, ActionKind] = attrs.field(converter=_read_only, repr=False)
    warnings: tuple[Diagnostic, ...] = attrs.field(converter=tuple, repr=False)
    step_kinds: Mapping[StepKey, ActionKind] = attrs.field(converter=_read_only, repr=False)
    fetched: frozenset[str] = attrs.field(converter=frozenset, repr=False)

    @classmethod
    def of(cls, scenario: Scenario, kinds: Mapping[str, ActionKind],
           warnings: Iterable[Diagnostic] = ()) -> Site:
        """The site of a scenario that `check` accepted with these kinds: every step's
        kind, and the items it fetches."""
        step_kinds = {s.key: kinds[s.action] for s in scenario.steps}
        fetched = {s.item for s in scenario.steps if step_kinds[s.key].family == "fetch"}
        return cls(scenario, kinds, tuple(warnings), step_kinds, fetched)

    def kind_of(self, step: ProcessStep) -> ActionKind:
        """The step's action kind: the one way to a step's family."""
        return self.step_kinds[step.key]

    def family_of(self, step: ProcessStep) -> str:
        return self.kind_of(step).family

    @property
    def families(self) -> dict[str, str]:
        """Action name -> family, for every kind the site may use (a plan's actions are named
        after them: the Gantt chart colours them by it)."""
        return {name: kind.family for name, kind in self.kinds.items()}

    def __reduce__(self):  # read-only mappings do not pickle; their contents do
        return (Site, (self.scenario, dict(self.kinds), self.warnings, dict(self.step_kinds),
                       self.fetched))


def require_site(value: object, who: str) -> Site:
    """`value`, when it is a `Site`; a TypeError naming the caller otherwise (a scenario and
    its kinds side by side are what a `Site` replaced)."""
    if not isinstance(value, Site):
        raise TypeError(f"{who} takes a checked Site (from gisdsl.check.load, load_text or "
                        f"checked), not {type(value).__name__}")
    return value


__all__ = ["Site", "StepKey", "require_site"]
