"""`compile_for` gives each planner the form of the PDDL its capabilities ask for, the same
bytes the emitter writes for that form."""

from pathlib import Path

from gisdsl.check import load
from gisdsl.emit.pddl import compile_domain, compile_problem
from gisdsl.planners import Capabilities
from gisdsl.planners.forms import Form, compile_for, form_for

SITE = Path(__file__).parents[2] / "examples" / "product_a.gis"


def test_a_planner_without_limits_reads_the_reference_form():
    site = load(SITE)
    pddl = compile_for(site, Capabilities())
    assert pddl.form == Form()
    assert (pddl.domain, pddl.problem) == (compile_domain(site), compile_problem(site))
    assert pddl.scaled_domain is None and pddl.scaled_problem is None


def test_a_whole_number_planner_gets_the_scaled_copy_beside_the_unscaled_form():
    site = load(SITE)
    pddl = compile_for(site, Capabilities(whole_durations=True))
    assert pddl.form == Form(None, 10)
    assert pddl.scaled_domain == compile_domain(site, time_scale=10)
    assert pddl.scaled_problem == compile_problem(site, time_scale=10)
    assert pddl.domain == compile_domain(site)


def test_a_time_scale_of_one_asks_for_no_scaled_copy():
    site = load(SITE)
    assert compile_for(site, Capabilities(whole_durations=True), 1).form == Form()


def test_a_narrow_planner_gets_partial_joins_and_no_scale_unless_it_needs_whole_numbers():
    caps = Capabilities(max_arguments=8)
    assert form_for(caps, 10) == Form(max_join=3)
    assert form_for(Capabilities(max_arguments=8, whole_durations=True), 10) == Form(3, 10)
    site = load(SITE)
    assert compile_for(site, caps).domain == compile_domain(site, max_join=3)
