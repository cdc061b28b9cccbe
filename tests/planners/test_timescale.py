"""The time scale makes every duration whole, says so in a comment, and turns back."""

from __future__ import annotations

import pytest

from gisdsl.planners.task import PlanTask, scaled_texts
from gisdsl.planners.timescale import durations, read_time_scale, scale_pddl, whole_scale
from planner_testkit import read


def test_scaling_multiplies_every_duration_and_writes_it_whole(domain_text):
    scaled = scale_pddl(domain_text, 10)
    assert read_time_scale(scaled) == 10
    assert sorted(set(durations(scaled))) == [1.0, 10.0, 100.0]
    assert "(= ?duration 0.1)" not in scaled and "(= ?duration 1)" in scaled


def test_the_smallest_whole_scale_of_the_gpp_domain_is_ten(domain_text):
    assert whole_scale(domain_text) == 10
    assert whole_scale(_domain("(= ?duration 4)")) == 1
    assert whole_scale(_domain("(= ?duration 0.25)")) == 100


def test_a_scale_too_small_for_a_duration_is_refused():
    with pytest.raises(ValueError, match="not a whole number"):
        scale_pddl(_domain("(= ?duration 0.25)"), 10)


def test_an_already_scaled_text_is_not_scaled_twice(domain_text):
    scaled = scale_pddl(domain_text, 10)
    assert scale_pddl(scaled, 10) == scaled
    with pytest.raises(ValueError, match="already scaled"):
        scale_pddl(scaled, 100)


def test_travel_times_in_a_problem_are_scaled_too():
    problem = "(define (problem p) (:domain d) (:init (= (travel_time a b) 2.5) (at r a)) (:goal (and)))"
    assert "(= (travel_time a b) 25)" in scale_pddl(problem, 10)


def test_the_bounds_of_a_duration_are_scaled_and_the_rest_of_the_file_is_kept():
    scaled = scale_pddl(_domain("(and (>= ?duration 0.5) (<= ?duration 2))"), 10)
    assert "(and (>= ?duration 5) (<= ?duration 20))" in scaled
    assert "(:action other :parameters () :effect (p))" in scaled


def _domain(duration: str) -> str:
    return ("(define (domain d) (:requirements :durative-actions)\n"
            "  (:action other :parameters () :effect (p))\n"
            f"  (:durative-action a :parameters () :duration {duration}\n"
            "   :condition (and (at start (p))) :effect (and (at end (not (p))))))\n")


def test_the_scale_comment_is_read_from_a_problem_without_durations():
    assert read_time_scale("; gisdsl time-scale 1000\n(define (problem p))") == 1000
    assert read_time_scale("(define (problem p))") is None


def test_a_task_without_scaled_texts_gets_a_copy_scaled_by_the_smallest_whole_scale(domain_text):
    problem = read("gpp-tiny.pddl")
    d, p, n = scaled_texts(PlanTask("aries", domain_text, problem))
    assert n == 10 and read_time_scale(d) == 10 and read_time_scale(p) == 10


def test_a_task_with_the_compilers_scaled_texts_uses_them_as_they_are(domain_text):
    task = PlanTask("aries", domain_text, "p", scaled_domain="; gisdsl time-scale 100\nd",
                    scaled_problem="sp", time_scale=None)
    assert scaled_texts(task) == ("; gisdsl time-scale 100\nd", "sp", 100)
