"""The one PDDL reader: every golden domain and problem reads into the model, a read problem
prints back to the same bytes, a printed model reads back to itself, and malformed PDDL is an
error that says what and where."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from gisdsl.diagnostics import GisError
from gisdsl.emit.document import (END, START, Fact, Fluent, NumericFact, Problem, Section)
from gisdsl.emit.printer import print_domain, print_problem
from gisdsl.emit.reader import read_domain, read_problem, read_sexpr

GOLDEN = Path(__file__).parent / "golden" / "forms"
DOMAINS = sorted(GOLDEN.glob("*.domain.pddl"))
PROBLEMS = sorted(GOLDEN.glob("*.problem.pddl"))


def test_the_golden_files_are_there_to_read():
    assert len(DOMAINS) == len(PROBLEMS) >= 70


@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.name)
def test_a_golden_problem_reads_and_prints_back_to_its_bytes(path):
    text = path.read_text()
    problem = read_problem(text, str(path))
    assert print_problem(problem) == text
    facts = path.with_name(path.name.replace(".problem.pddl", ".facts.txt"))
    assert problem.n_init_facts == int(facts.read_text())


@pytest.mark.parametrize("path", DOMAINS, ids=lambda p: p.name)
def test_a_golden_domain_reads_and_its_printed_copy_reads_the_same(path):
    domain = read_domain(path.read_text(), str(path))
    assert {"navigate", "grasp", "release", "fetch", "discard", "connect"} <= {
        a.name for a in domain.actions}
    assert read_domain(print_domain(domain)) == domain
    scale = "scale10" in path.name
    assert domain.time_scale == (10 if scale else None)


def test_a_ground_navigate_has_the_conditions_and_effects_of_its_schema():
    domain = read_domain((GOLDEN / "examples__product_a.reference.domain.pddl").read_text())
    move = domain.action("navigate").ground(["robot1", "p1", "p2"])
    assert move.conditions(START) == (Fact("not_acting", ("robot1",)),
                                      Fact("navigate_allowed", ("robot1",)),
                                      Fact("at", ("robot1", "p1")), Fact("free", ("p2",)))
    assert Fact("at", ("robot1", "p1")) in move.deletes(START)
    assert move.adds(END) == (Fact("at", ("robot1", "p2")), Fact("not_acting", ("robot1",)))
    assert move.duration_value() == 10.0
    with pytest.raises(ValueError, match="takes 3 arguments"):
        domain.action("navigate").ground(["robot1"])


def test_a_travel_duration_is_read_from_the_initial_fluents():
    domain = read_domain((GOLDEN / "examples__language__grippers.reference.domain.pddl").read_text())
    problem = read_problem((GOLDEN / "examples__language__grippers.reference.problem.pddl").read_text())
    assert domain.numeric_fluents and [f.name for f in domain.functions] == ["travel_time"]
    fluents = problem.fluents()
    (a, b), value = next(iter((k.args, v) for k, v in fluents.items()))
    assert domain.action("navigate").ground(["x", a, b]).duration_value(fluents) == value


# ---- the printed model reads back to itself -------------------------------------------------

NAMES = st.from_regex(r"[a-z][a-z0-9_]{0,6}(-join[1-9])?", fullmatch=True)
TITLES = st.from_regex(r"[a-z][a-z :,()`-]{0,20}[a-z)]", fullmatch=True)
FACTS = st.builds(Fact, NAMES, st.lists(NAMES, max_size=4).map(tuple))
VALUES = st.integers(0, 10**6).map(float) | st.integers(0, 4000).map(lambda k: k / 8)
NUMERIC = st.builds(NumericFact, st.builds(Fluent, NAMES, st.lists(NAMES, max_size=2).map(tuple)),
                    VALUES)


@st.composite
def problems(draw) -> Problem:
    objects = draw(st.lists(st.tuples(st.lists(NAMES, min_size=1, max_size=3).map(tuple), NAMES),
                            max_size=4))
    sections = draw(st.lists(st.builds(Section, TITLES, st.lists(FACTS | NUMERIC, min_size=1,
                                                                 max_size=5).map(tuple)),
                             max_size=5))
    return Problem(draw(NAMES), draw(NAMES), tuple(objects), tuple(sections),
                   tuple(draw(st.lists(FACTS, max_size=4))),
                   description=draw(TITLES), time_scale=draw(st.none() | st.integers(2, 1000)))


@settings(max_examples=150, deadline=None)
@given(problems())
def test_reading_a_printed_problem_gives_back_the_model(problem):
    assert read_problem(print_problem(problem)) == problem


# ---- malformed PDDL ---------------------------------------------------------------------------

def _error(call, text: str) -> str:
    with pytest.raises(GisError) as caught:
        call(text, "f.pddl")
    d = caught.value.diagnostics[0]
    return f"{d.pos.line}:{d.pos.column} {d.message}"


@pytest.mark.parametrize("text, where, words", [
    ("(define (problem p)\n  (:domain d)\n  (:init (at a b)\n", "3:3", "never closed"),
    ("(define (problem p))\n)", "2:1", "unbalanced `)`"),
    ("(define (domain d))", "1:1", "domain, not a problem"),
    ("", "1:1", "empty"),
    ("hello (there)", "1:1", "not a PDDL problem"),
    ("(define (problem p) (:domain d) (:objects a -) (:init) (:goal (and)))", "1:45", "`-`"),
    ("(define (problem p) (:domain d) (:init))", "1:1", "one goal"),
    ("(define (problem p) (:domain d) (:goal (and)))", "1:1", "no `:init`"),
])
def test_a_malformed_problem_is_an_error_at_its_place(text, where, words):
    message = _error(read_problem, text)
    assert message.startswith(where + " ") and words in message


@pytest.mark.parametrize("text, where, words", [
    ("(define (domain d)\n  (:durative-action a :parameters ()))", "2:3", "no `:duration`"),
    ("(define (domain d)\n  (:durative-action a :parameters () :duration (= ?duration 1)\n"
     "   :condition (and (p))))", "3:20", "needs `at start`"),
    ("(define (problem p) (:domain d) (:init) (:goal (and)))", "1:1", "problem, not a domain"),
])
def test_a_malformed_domain_is_an_error_at_its_place(text, where, words):
    message = _error(read_domain, text)
    assert message.startswith(where + " ") and words in message


def test_symbols_are_read_in_lower_case_and_comments_are_dropped():
    assert read_sexpr("(AT Robot1 ; where\n P1)") == [["at", "robot1", "p1"]]


def test_the_compilers_problem_model_is_the_problem_its_printed_text_reads_as():
    from gisdsl.check import load
    from gisdsl.emit.pddl import (compile_domain, compile_problem, domain_outline, domain_schema,
                                  problem_model)

    site = load(Path(__file__).parents[2] / "examples" / "product_a.gis")
    model = problem_model(site)
    assert read_problem(compile_problem(site)) == model
    assert Fact("process_step_todo", ("item1", "step1")) in model.state()
    assert domain_schema(domain_outline(site)) == read_domain(compile_domain(site))
