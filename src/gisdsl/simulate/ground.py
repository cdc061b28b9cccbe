"""Plan steps as ground actions of the simulator, from the domain the planner planned on.

The schemas come from the one PDDL reader (`emit.reader.read_domain`); an action of a plan
is its schema with the plan's arguments (`DurativeAction.ground`), turned into the
simulator's `GroundAction`: literals as plain tuples (a state is a set of them), who does
it (`planners.gantt.agents_of`: none for the bookkeeping `update_typeK` / `join_typeJ`),
and its family (navigate, grasp, ..., manipulate or collaborate for derived kinds).
Grounding is cached per (name, args): a re-plan repeats most of its plan's actions.
"""

from __future__ import annotations

from typing import Mapping

from gisdsl.emit.document import END, OVER_ALL, START, Domain, Fact as PddlFact, Not
from gisdsl.planners.gantt import action_family, agents_of
from gisdsl.planners.plans import PlanAction
from gisdsl.simulate.state import GroundAction, Literal


class NotSimulable(ValueError):
    """A plan step the simulator cannot execute: an action the domain does not have, or a
    condition or effect it does not model (numeric, quantified, conditional)."""


def _literal(expr, action: str) -> Literal:
    if isinstance(expr, PddlFact):
        return Literal((expr.predicate, *expr.args), True)
    if isinstance(expr, Not) and isinstance(expr.expr, PddlFact):
        return Literal((expr.expr.predicate, *expr.expr.args), False)
    from gisdsl.emit.printer import sexpr

    raise NotSimulable(f"`{action}` has a condition or effect the simulator does not model: "
                       f"{sexpr(expr)}")


class Grounder:
    """Ground actions of one domain; `families` maps action names to their family (the site's
    action kinds), for derived kinds whose name says nothing."""

    def __init__(self, domain: Domain, families: Mapping[str, str] | None = None):
        self.schemas = {a.name: a for a in domain.actions}
        self.families = dict(families or {})
        self._cache: dict[tuple[str, tuple[str, ...]], GroundAction] = {}

    def __call__(self, step: PlanAction) -> GroundAction:
        key = (step.name, step.args)
        hit = self._cache.get(key)
        if hit is None:
            hit = self._cache[key] = self._ground(step)
        return hit

    def _ground(self, step: PlanAction) -> GroundAction:
        schema = self.schemas.get(step.name)
        if schema is None:
            raise NotSimulable(f"the plan has an action `{step.name}` the domain does not have")
        try:
            g = schema.ground(step.args)
        except ValueError as exc:
            raise NotSimulable(str(exc)) from None
        family = "join" if step.is_join else action_family(step, self.families)

        def lits(exprs) -> tuple[Literal, ...]:
            return tuple(_literal(e, step.name) for e in exprs)

        return GroundAction(
            name=step.name, args=step.args, family=family,
            agents=agents_of(step, "update" if family == "join" else family),
            at_start=lits(g.conditions(START)), over_all=lits(g.conditions(OVER_ALL)),
            at_end=lits(g.conditions(END)), start_effects=lits(g.effects(START)),
            end_effects=lits(g.effects(END)))


__all__ = ["Grounder", "NotSimulable"]
