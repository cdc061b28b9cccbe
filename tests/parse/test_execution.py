"""The `execution` block: what it parses to, each of its errors (message, position, hint),
and the precedence of its lines (an agent's own line wins over its kind's, a `by` line over
a line for every agent), which hypothesis checks as an invariant of the model."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings, strategies as st

from gisdsl.check import load_text
from gisdsl.diagnostics import GisError
from gisdsl.model import Agent, Execution, FailureRate, Noise
from gisdsl.parse import parse_text

from parse_support import KINDS, small_site

DOCS = Path(__file__).resolve().parents[2] / "docs" / "language.md"
# small_site ends on line 25; the block starts at line 27
BLOCK_LINE = 27


def site_with(*lines: str) -> str:
    return small_site() + "\nexecution {\n" + "".join(f"    {ln}\n" for ln in lines) + "}\n"


def diagnostics(text: str, severity: str = "error") -> list:
    try:
        found = load_text(text, "site.gis", kinds=KINDS).warnings
    except GisError as exc:
        found = exc.diagnostics
    return [d for d in found if d.severity == severity]


def only(text: str, severity: str = "error"):
    found = diagnostics(text, severity)
    assert len(found) == 1, [d.message for d in found]
    return found[0]


def at(d) -> tuple[int, int]:
    return d.pos.line, d.pos.column


# ---- what it parses to ---------------------------------------------------------------------

def test_noise_and_fail_lines_parse_to_the_model_in_the_order_written():
    s = parse_text("scenario s\nexecution {\n  noise human lognormal 0.3\n"
                   "  noise arm[1..2], r normal 0.05\n  fail grasp 0.05\n"
                   "  fail screw by h1, r 0.2\n}\n")
    assert s.execution == Execution(
        (Noise("human", "lognormal", 0.3), Noise("arm1", "normal", 0.05),
         Noise("arm2", "normal", 0.05), Noise("r", "normal", 0.05)),
        (FailureRate("grasp", 0.05), FailureRate("screw", 0.2, ("h1", "r"))))
    arm2 = s.execution.noise[2]
    assert (arm2.pos.line, arm2.pos.column) == (4, 9)  # a range's names point at the range


def test_without_the_block_execution_is_exact_and_an_empty_block_is_an_empty_model():
    assert parse_text("scenario s\nrobot r\n").execution is None
    assert parse_text("scenario s\nexecution { }\n").execution == Execution()


def test_the_block_may_stand_anywhere_and_its_words_are_names_elsewhere():
    s = parse_text("scenario s\nexecution { noise noise normal 0.1 }\nrobot noise\n"
                   "robot fail, normal\n")
    assert [a.name for a in s.agents] == ["noise", "fail", "normal"]
    assert s.execution.noise == (Noise("noise", "normal", 0.1),)


def test_the_example_of_the_language_reference_checks_clean_beside_its_agents():
    docs = DOCS.read_text()
    block = re.search(r"## Execution\n\n```\n(execution \{.*?\n\})\n```", docs, re.S).group(1)
    text = small_site(("by human1 at workbench1", "by human1 at workbench1\n"
                       "        step3 screw with screwdriver by human1 at workbench1")
                      ) + "\n" + block + "\n"
    assert [w.code for w in load_text(text, "site.gis", kinds=KINDS).warnings] == []


# ---- errors of the text --------------------------------------------------------------------

def test_an_unknown_distribution_gets_a_did_you_mean_at_the_word():
    d = only(site_with("noise robot1 lognorml 0.1"))
    assert (d.code, d.message) == ("unknown-name",
                                   "unknown distribution `lognorml`; did you mean `lognormal`?")
    assert at(d) == (BLOCK_LINE + 1, 18)
    assert "lognormal S" in d.hint and "normal S" in d.hint


@pytest.mark.parametrize("line, word, meant", [
    ("nosie robot normal 0.1", "nosie", "noise"),
    ("fial grasp 0.1", "fial", "fail"),
])
def test_a_misspelt_keyword_of_the_block_gets_a_did_you_mean(line, word, meant):
    d = only(site_with(line))
    assert d.code == "syntax"
    assert d.message == f"unknown keyword `{word}`; did you mean `{meant}`?"
    assert at(d) == (BLOCK_LINE + 1, 5)
    assert "an execution line: `noise WHO DISTRIBUTION SPREAD`" in d.hint


def test_a_negative_spread_is_a_number_with_a_sign():
    d = only(site_with("noise robot normal -0.1"))
    assert (d.code, d.message) == ("syntax", "a number has no sign: `-0.1` cannot be negative")
    assert at(d) == (BLOCK_LINE + 1, 24)



def test_a_number_with_more_decimals_than_the_output_keeps_is_out_of_range_with_its_rule():
    d = only(site_with("fail grasp 0.0000001"))
    assert (d.code, d.message) == ("out-of-range", "the probability `0.0000001` is out of range: "
                                   "a probability is from 0 to below 1, with at most 6 digits "
                                   "after the point")
    assert at(d) == (BLOCK_LINE + 1, 16)
    d = only(site_with("noise robot normal 1" + "0" * 400))
    assert d.code == "out-of-range" and d.message.startswith("the spread `1000")
    assert "a spread is at most 3 (lognormal) or 0.5 (normal)" in d.message

def test_a_second_execution_block_is_a_duplicate_block_with_the_first_as_related():
    d = only(site_with("fail grasp 0.1") + "execution { fail release 0.1 }\n")
    assert (d.code, d.message) == ("duplicate-block", "a second `execution` block")
    assert at(d) == (BLOCK_LINE + 3, 1)
    assert [(r[0], r[1].line) for r in d.related] == [("the first one", BLOCK_LINE)]


# ---- errors of the site ----------------------------------------------------------------------

def test_an_unknown_agent_in_noise_suggests_an_agent_before_a_kind():
    d = only(site_with("noise robot2 normal 0.1"))
    assert (d.code, d.message) == (
        "unknown-name", "unknown agent or agent kind `robot2` in `noise`; did you mean `robot1`?")
    assert at(d) == (BLOCK_LINE + 1, 11)
    assert d.hint == ("the agents are `robot1`, `human1` (or `robot`, `human`: every agent of "
                      "that kind)")
    assert only(site_with("noise humans normal 0.1")).message.endswith("did you mean `human`?")


def test_a_thing_named_in_noise_is_the_wrong_kind():
    d = only(site_with("noise plate normal 0.1"))
    assert (d.code, d.message) == ("wrong-kind", "`plate` is an item, not an agent")
    assert d.related and d.related[0][0] == "item `plate` is declared here"


@pytest.mark.parametrize("line, limit", [("noise human lognormal 3.5", "3"),
                                         ("noise robot1 normal 0.51", "0.5")])
def test_a_spread_beyond_its_distributions_limit_says_the_limit_and_why(line, limit):
    d = only(site_with(line))
    assert d.code == "bad-spread"
    assert f"is too large: at most {limit} (" in d.message
    assert at(d) == (BLOCK_LINE + 1, line.rindex(" ") + 6)
    assert d.hint == f"write a spread from 0 to {limit}"


def test_spreads_at_the_limits_and_zero_are_accepted():
    assert diagnostics(site_with("noise human lognormal 3", "noise robot1 normal 0.5",
                                 "noise human1 normal 0")) == []


def test_a_probability_above_one_is_refused_at_the_number():
    d = only(site_with("fail connect 1.5"))
    assert (d.code, d.message) == ("bad-probability",
                                   "the probability `1.5` of `connect` failing is more than 1")
    assert at(d) == (BLOCK_LINE + 1, 18)


def test_a_probability_of_one_is_refused_because_no_run_could_complete():
    d = only(site_with("fail connect by robot1 1"))
    assert d.code == "bad-probability"
    assert d.message == ("a probability of 1 makes every `connect` fail: a run that needs one "
                         "can never complete")
    assert "0.999" in d.hint
    assert diagnostics(site_with("fail connect 0.999", "fail grasp 0")) == []


def test_an_unknown_action_names_the_allowed_ones():
    d = only(site_with("fail tigthen 0.1"))
    assert (d.code, d.message) == ("unknown-name",
                                   "unknown action `tigthen` in `fail`; did you mean `tighten`?")
    assert at(d) == (BLOCK_LINE + 1, 10)
    assert d.hint.startswith("`fail` names a GPP action (navigate, grasp, release, fetch, "
                             "discard, connect, manipulate, collaborate) or an action kind of "
                             "the site (")
    assert "`tighten`" in d.hint


@pytest.mark.parametrize("action", ["update", "update_type2", "join", "join_type3"])
def test_bookkeeping_actions_cannot_fail(action):
    d = only(site_with(f"fail {action} 0.1"))
    assert d.code == "cannot-fail"
    assert d.message.startswith(f"`{action}` cannot fail: it is bookkeeping of the plan")
    assert at(d) == (BLOCK_LINE + 1, 10)


def test_by_names_a_known_agent_with_a_did_you_mean():
    d = only(site_with("fail tighten by humna1 0.1"))
    assert (d.code, d.message) == (
        "unknown-name", "unknown agent `humna1` in `fail ... by`; did you mean `human1`?")
    assert at(d) == (BLOCK_LINE + 1, 21)


def test_by_with_an_agent_kind_says_by_names_agents_and_lists_them():
    d = only(site_with("fail grasp by human 0.1"))
    assert (d.code, d.message) == (
        "wrong-kind", "`human` is an agent kind, not an agent: `fail ... by` names agents")
    assert d.hint == "write `by human1`"


def test_a_second_line_for_one_who_or_one_action_and_agent_points_at_the_first():
    found = diagnostics(site_with("noise robot1 normal 0.05", "fail grasp by human1 0.1",
                                  "fail grasp 0.1", "noise robot1 normal 0.1",
                                  "fail grasp by robot1, human1 0.2", "fail grasp 0.3"))
    assert [(d.code, d.message, at(d), d.related[0][1].line) for d in found] == [
        ("duplicate-entry", "a second `noise` line for `robot1`", (BLOCK_LINE + 4, 11),
         BLOCK_LINE + 1),
        ("duplicate-entry", "a second `fail` line for `grasp` by `human1`", (BLOCK_LINE + 5, 27),
         BLOCK_LINE + 2),
        ("duplicate-entry", "a second `fail` line for `grasp` (for every agent)",
         (BLOCK_LINE + 6, 5), BLOCK_LINE + 3),
    ]


def test_a_kind_line_and_an_agent_line_for_one_agent_are_no_duplicate():
    assert diagnostics(site_with("noise robot normal 0.05", "noise robot1 normal 0.1",
                                 "fail grasp 0.1", "fail grasp by robot1 0.2")) == []


# ---- warnings ------------------------------------------------------------------------------

def test_an_agent_that_can_never_do_the_action_is_warned_about():
    d = only(site_with("fail tighten by robot1 0.1"), "warning")
    assert (d.code, at(d)) == ("never-applies", (BLOCK_LINE + 1, 21))
    assert d.message.startswith("`robot1` can never do `tighten`")
    assert d.hint == "remove the agent from `by`; the agents that can are `human1`"


def test_a_line_that_matches_no_action_or_agent_of_the_site_is_warned_about():
    found = diagnostics(site_with("fail fetch 0.1", "noise robot normal 0.1"), "warning")
    assert [d.message for d in found] == [
        "`fail fetch` never applies: no step of the site uses `fetch`"]
    text = small_site(("human human1 starts workbench1", "robot human1 starts workbench1"))
    d = only(text + "\nexecution { noise human normal 0.1 }\n", "warning")
    assert d.message == "`noise human` applies to no agent: the site has no humans"


def test_an_agent_without_hands_can_never_grasp():
    text = small_site(("robot robot1", "robot robot1\nrobot arm hands 0"))
    d = only(text + "\nexecution { fail grasp by arm 0.1  fail navigate by arm 0.1 }\n",
             "warning")
    assert d.message == "`arm` can never grasp: it has no hands"


# ---- the precedence of the lines (model) -------------------------------------------------------

def test_an_agents_own_noise_line_wins_over_its_kinds_and_no_line_is_exact():
    ex = Execution((Noise("robot", "normal", 0.05), Noise("robot1", "normal", 0.1),
                    Noise("human", "lognormal", 0.3)))
    assert ex.noise_for(Agent("robot1", "robot")).spread == 0.1
    assert ex.noise_for(Agent("robot2", "robot")).spread == 0.05
    assert ex.noise_for(Agent("human1", "human")).distribution == "lognormal"
    assert Execution((Noise("robot", "normal", 0.05),)).noise_for(Agent("h", "human")) is None


def test_a_by_line_wins_over_a_line_for_every_agent_and_no_line_never_fails():
    ex = Execution(failures=(FailureRate("screw", 0.2, ("human1",)), FailureRate("screw", 0.05),
                             FailureRate("grasp", 0.01, ("robot1", "human1"))))
    assert ex.failure_probability("screw", "human1") == 0.2
    assert ex.failure_probability("screw", "robot1") == 0.05
    assert ex.failure_probability("grasp", "robot2") == 0.0
    assert ex.failure_probability("connect", "human1") == 0.0
    # a collaboration fails with the larger probability of its two agents
    assert ex.failure_probability_of("screw", ("robot1", "human1")) == 0.2
    assert ex.failure_probability_of("screw", ()) == 0.0


AGENTS = ("a1", "a2", "b1")
KIND_OF = {"a1": "robot", "a2": "robot", "b1": "human"}


@settings(max_examples=200, deadline=None, derandomize=True)
@given(whos=st.lists(st.sampled_from(AGENTS + ("robot", "human")), unique=True),
       spreads=st.lists(st.floats(0, 0.5), min_size=5, max_size=5), order=st.randoms())
def test_noise_for_takes_the_agents_line_else_its_kinds_in_any_order(whos, spreads, order):
    lines = [Noise(w, "normal", s) for w, s in zip(whos, spreads)]
    shuffled = list(lines)
    order.shuffle(shuffled)
    for name in AGENTS:
        agent = Agent(name, KIND_OF[name])
        expected = next((n for n in lines if n.who == name), None) or next(
            (n for n in lines if n.who == agent.kind), None)
        assert Execution(tuple(shuffled)).noise_for(agent) == expected


@settings(max_examples=200, deadline=None, derandomize=True)
@given(rows=st.lists(st.tuples(st.sampled_from(("grasp", "screw")),
                               st.sampled_from([(), ("a1",), ("a2", "b1"), ("a1", "b1")]),
                               st.floats(0, 0.99)), max_size=6), order=st.randoms())
def test_failure_probability_takes_the_by_line_else_the_every_agent_line(rows, order):
    # the check refuses two lines for one (action, agent): keep the first of each, as it does
    taken, lines = set(), []
    for action, agents, p in rows:
        keys = {(action, a) for a in agents or (None,)}
        if not keys & taken:
            taken |= keys
            lines.append(FailureRate(action, p, agents))
    order.shuffle(lines)
    ex = Execution(failures=tuple(lines))
    for action in ("grasp", "screw", "connect"):
        for agent in AGENTS:
            own = [f.probability for f in lines if f.action == action and agent in f.agents]
            every = [f.probability for f in lines if f.action == action and not f.agents]
            assert ex.failure_probability(action, agent) == (own or every or [0.0])[0]
            assert 0.0 <= ex.failure_probability(action, agent) < 1.0
        both = ex.failure_probability_of(action, AGENTS[:2])
        assert both == max(ex.failure_probability(action, a) for a in AGENTS[:2])
