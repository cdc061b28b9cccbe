"""The transformations of the PDDL model: partial joins keep the AND of every activation
rule within `max_join` inputs, and the time scale multiplies exactly the durations."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from hypothesis import given, strategies as st

from gisdsl.diagnostics import GisError
from gisdsl.emit.document import Fact, Fluent, NumericFact, Problem, Section
from gisdsl.emit.joins import JOIN, PRECEDENCE, split_joins
from gisdsl.emit.pddl import domain_outline, problem_model
from gisdsl.emit.transform import NotWhole, scale_problem, scale_time

sys.path.insert(0, str(Path(__file__).parent))
from test_properties import SETTINGS, sites  # noqa: E402

def _rules(problem: Problem, prefix: str) -> dict[tuple, tuple]:
    """output step -> input steps of every rule whose predicate starts with `prefix`."""
    out = {}
    for f in problem.init_facts():
        if isinstance(f, tuple) and f[0].startswith(prefix):
            pairs = [tuple(f[i:i + 2]) for i in range(1, len(f), 2)]
            out[pairs[-1]] = tuple(pairs[:-1])
    return out


@SETTINGS
@given(sites(), st.integers(2, 3), st.data())
def test_partial_joins_keep_the_and_of_every_step_within_max_join_inputs(site, max_join, data):
    steps = site.scenario.steps
    done = {s.key for s in steps[:data.draw(st.integers(0, len(steps)))]}
    joined = problem_model(site, done=done, max_join=max_join)
    joins, precedence = _rules(joined, JOIN), _rules(joined, PRECEDENCE)
    assert all(len(inputs) <= max_join for inputs in [*joins.values(), *precedence.values()])

    def expand(key):
        return {k for i in joins[key] for k in expand(i)} if key in joins else {key}

    for step in steps:
        if step.parents:
            assert {k for i in precedence[step.key] for k in expand(i)} == set(step.parent_keys)
    state = joined.state()
    for aux in joins:
        assert (Fact("process_step_done", aux) in state) == (expand(aux) <= done)
    assert {k[1] for k in joins} <= {n for names, kind in joined.objects if kind == "step"
                                      for n in names}
    outline = domain_outline(site, max_join)
    assert set(outline.join_arities) == {len(v) for v in joins.values()}
    assert set(outline.update_arities) == {len(v) for v in precedence.values()}


def test_a_problem_without_wide_joins_is_its_own_partial_join_form():
    problem = Problem("p", "d", init=(Section("rules", (("process_step_precedence_type1",
                                                         "i", "a", "i", "b"),)),))
    assert split_joins(problem, 3) is problem


def test_a_max_join_below_two_is_refused():
    with pytest.raises(GisError, match="at least 2 inputs"):
        split_joins(Problem("p", "d"), 1)


def test_the_time_scale_multiplies_the_travel_times_and_nothing_else():
    travel = NumericFact(Fluent("travel_time", ("a", "b")), 2.5)
    other = NumericFact(Fluent("fuel", ("r",)), 0.5)
    problem = Problem("p", "d", init=(Section("t", (travel, other, ("at", "r", "a"))),))
    scaled = scale_problem(problem, 10)
    assert scaled.time_scale == 10
    assert scaled.init[0].facts == (NumericFact(travel.fluent, 25.0), other, ("at", "r", "a"))
    with pytest.raises(GisError, match="not a whole number"):
        from gisdsl.emit.pddl import _scaled
        _scaled(scale_problem, problem, 3)


def test_scale_time_scales_a_read_domain_and_refuses_a_fraction_it_cannot_make_whole():
    from gisdsl.emit.reader import read_domain

    domain = read_domain("(define (domain d) (:durative-action a :parameters ()"
                         " :duration (= ?duration 0.25) :condition () :effect ()))")
    assert scale_time(domain, 100).actions[0].duration.right == 25.0
    with pytest.raises(NotWhole, match="use a time scale of 100"):
        scale_time(domain, 10)
    with pytest.raises(TypeError):
        scale_time("text", 10)
