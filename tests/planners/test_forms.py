"""`compile_for` gives each planner the form of the PDDL its capabilities ask for, the same
bytes the emitter writes for that form."""

from pathlib import Path

from gisdsl.campaign.sites import load_site
from gisdsl.emit.pddl import compile_domain, compile_problem
from gisdsl.planners import Capabilities
from gisdsl.planners.forms import Form, compile_for, form_for

SITE = Path(__file__).parents[2] / "examples" / "product_a.gis"


def test_a_planner_without_limits_reads_the_reference_form():
    scenario, kinds, _, _ = load_site(SITE)
    pddl = compile_for(scenario, kinds, Capabilities())
    assert pddl.form == Form()
    assert (pddl.domain, pddl.problem) == (compile_domain(scenario, kinds),
                                           compile_problem(scenario, kinds))
    assert pddl.scaled_domain is None and pddl.scaled_problem is None


def test_a_whole_number_planner_gets_the_scaled_copy_beside_the_unscaled_form():
    scenario, kinds, _, _ = load_site(SITE)
    pddl = compile_for(scenario, kinds, Capabilities(whole_durations=True))
    assert pddl.form == Form(None, 10)
    assert pddl.scaled_domain == compile_domain(scenario, kinds, time_scale=10)
    assert pddl.scaled_problem == compile_problem(scenario, kinds, time_scale=10)
    assert pddl.domain == compile_domain(scenario, kinds)


def test_a_time_scale_of_one_asks_for_no_scaled_copy():
    scenario, kinds, _, _ = load_site(SITE)
    assert compile_for(scenario, kinds, Capabilities(whole_durations=True), 1).form == Form()


def test_a_narrow_planner_gets_partial_joins_and_no_scale_unless_it_needs_whole_numbers():
    caps = Capabilities(max_arguments=8)
    assert form_for(caps, 10) == Form(max_join=3)
    assert form_for(Capabilities(max_arguments=8, whole_durations=True), 10) == Form(3, 10)
    scenario, kinds, _, _ = load_site(SITE)
    assert compile_for(scenario, kinds, caps).domain == compile_domain(scenario, kinds, max_join=3)
