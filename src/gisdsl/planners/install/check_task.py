"""A tiny planning task that the tfd and nextflap recipes plan once, before their install is
accepted (popf and optic are checked by their real-planner tests instead).

It has what GPP domains use (types, durative actions, a duration read from a numeric
fluent given in the initial state), so an install fails at once, with its log, when a
planner builds but cannot plan with them on this machine.
"""

from __future__ import annotations

from pathlib import Path

CHECK_DOMAIN = """(define (domain check)
  (:requirements :typing :durative-actions :numeric-fluents)
  (:types place)
  (:predicates (at ?p - place))
  (:functions (distance ?a - place ?b - place))
  (:durative-action go
    :parameters (?a - place ?b - place)
    :duration (= ?duration (distance ?a ?b))
    :condition (at start (at ?a))
    :effect (and (at start (not (at ?a))) (at end (at ?b)))))
"""
CHECK_PROBLEM = """(define (problem check) (:domain check)
  (:objects here there - place)
  (:init (at here) (= (distance here there) 2.5) (= (distance there here) 2.5))
  (:goal (at there)))
"""


def write_check_task(folder: Path) -> tuple[Path, Path]:
    """domain.pddl and problem.pddl of the check task, in a new `folder`."""
    folder.mkdir(parents=True, exist_ok=True)
    domain, problem = folder / "domain.pddl", folder / "problem.pddl"
    domain.write_text(CHECK_DOMAIN)
    problem.write_text(CHECK_PROBLEM)
    return domain, problem
