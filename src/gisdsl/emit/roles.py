"""The `roles` section of a problem (issue 18): the `may_*` facts, which only a site with
`does`, `reaches`, or `by` on a connect or a discard has. Who may do a step, and where, is
`check.alternatives`, which check counts with; this writes it. Kept apart from `emit.pddl`
so that the domain's and the problem's other parts are built without it."""

from __future__ import annotations

from gisdsl.check import alternatives
from gisdsl.check.site import Site
from gisdsl.emit.document import Section


def uses_roles(site: Site) -> bool:
    """Whether the domain and the problems carry the `may_*` facts: a site without them
    compiles to the very text it did before roles existed."""
    return alternatives.uses_roles(site.scenario, site.family_of)


def role_facts(site: Site) -> Section:
    return Section("roles: who may do what, and where it can go",
                   tuple(alternatives.role_atoms(site.scenario, site.family_of)))
