"""A name the user writes never collides with a name the compiler generates, in any form.

Forms: the reference form, the partial joins of `--max-join 3` (what LPG-td gets) and the
time-scaled form (what Aries gets). Sites are written as `.gis` text, so the names go through
the parser and the checker as a user's would: a site is either refused with a located name
error, or it compiles to PDDL in which every declaration has its own name (unified-planning
reads types, predicates, actions and objects as one namespace) and in which a real planner
performs every step of the site.
"""

from __future__ import annotations

import functools
import re
from collections import Counter

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from gisdsl.check import load_text
from gisdsl.diagnostics import GisError
from gisdsl.emit.pddl import compile_domain, compile_problem
from gisdsl.model import ActionKind, ProcessStep
from gisdsl.planners import PlanTask, run_task

FORMS = {"reference": {}, "max-join 3": {"max_join": 3}, "time-scaled": {"time_scale": 10}}
NAME_ERRORS = {"reserved-name", "duplicate-name"}
PLAIN = ["a", "b", "c", "d", "e", "f", "g", "part", "base", "corner", "x1", "w", "hall2",
         "pallet", "tray", "weld", "glue", "robot1", "human1", "arm"]  # steps: s1, s5, ...


# ---- the sites ---------------------------------------------------------------------------

def site_text(n: dict) -> str:
    """Items 1..k-1 connect at their own pose; item k waits for all of them (a join of 4 or
    5 parents: partial joins with --max-join 3), then a derived action with the tool."""
    items = n["items"]
    first = [f"    {i} {{ {s} connect at {n['b3']}.itempose{k} }}"
             for k, (i, s) in enumerate(zip(items[:-1], n["steps"]), start=1)]
    after = ", ".join(f"{i}.{s}" for i, s in zip(items[:-1], n["steps"]))
    return "\n".join([
        "scenario site",
        f"robot {n['a1']}",
        f"human {n['a2']}",
        "room hall {",
        f"    itemsbench {n['b1']} {{ agentposes 1 itemposes {len(items)} }}",
        f"    toolbench {n['b2']} {{ agentposes 1 toolposes 1 }}",
        f"    workbench {n['b3']} {{ agentposes 2 itemposes {len(items)} }}",
        "}",
        f"tool {n['tool']} stored {n['b2']}",
        f"item {', '.join(items)} stored {n['b1']}",
        f"action {n['derived']} from manipulate",
        "process {",
        *first,
        f"    {items[-1]} {{",
        f"        {n['join']} connect at {n['b3']}.itempose{len(items)} after {after}",
        f"        {n['last']} {n['derived']} with {n['tool']} at {n['b3']}",
        "    }",
        "}",
        "",
    ])


def generated_like(n: dict) -> list[list[str]]:
    """Every pattern of a generated name, made from the site's own names, by family."""
    return [
        [f"{p}{k}" for p in ("update_type", "join_type", "process_step_precedence_type",
                             "process_step_join_type") for k in (1, 2, 3, 4)],
        [f"{s}_join{k}" for s in [n["join"], *n["steps"]] for k in (1, 2)],
        [f"{n[b]}_{kind}1" for b in ("b1", "b2", "b3")
         for kind in ("agentpose", "itempose", "toolpose")]
        + [f"{n[a]}_thingpose1" for a in ("a1", "a2")],
        [n["derived"], f"process_step_{n['derived']}", "free", "nothing"],
    ]


@st.composite
def named_sites(draw) -> str:
    k = draw(st.integers(5, 6))
    plain = draw(st.lists(st.sampled_from(PLAIN), min_size=k + 7, max_size=k + 7, unique=True))
    n = dict(zip(("a1", "a2", "b1", "b2", "b3", "tool", "derived"), plain))
    n["items"] = plain[7:]
    n["steps"] = [draw(st.sampled_from(["step1", "s1", "fix", "s5"])) for _ in range(k - 1)]
    n["join"], n["last"] = draw(st.lists(st.sampled_from(["s5", "step2", "fix2", "w2"]),
                                         min_size=2, max_size=2, unique=True))
    # Then rename a few of them after generated names (of this site's own names).
    slots = ["a1", "a2", "b1", "b2", "b3", "tool", "derived", "join", "last"]
    for _ in range(draw(st.integers(1, 3))):
        slot = draw(st.sampled_from(slots + ["items", "steps"]))
        name = draw(st.sampled_from(draw(st.sampled_from(generated_like(n)))))
        if slot in ("items", "steps"):
            n[slot] = list(n[slot])
            n[slot][draw(st.integers(0, len(n[slot]) - 1))] = name
        else:
            n[slot] = name
    return site_text(n)


# ---- what a compiled site declares ---------------------------------------------------------

def _block(text: str, head: str) -> str:
    start = text.index(f"({head}")
    depth = 0
    for end in range(start, len(text)):
        depth += {"(": 1, ")": -1}.get(text[end], 0)
        if depth == 0:
            return text[start + len(head) + 1:end]
    raise AssertionError(f"unclosed {head}")


def declarations(domain: str, problem: str) -> list[str]:
    """Every name a domain and its problem declare: types, predicates, functions, actions,
    objects (one namespace for unified-planning)."""
    def before_dashes(block: str) -> list[str]:
        words, out = block.split(), []
        for j, w in enumerate(words):
            if w != "-" and (j == 0 or words[j - 1] != "-"):
                out.append(w)
        return out

    names = before_dashes(_block(domain, ":types"))
    names += re.findall(r"^\s*\((\S+)", _block(domain, ":predicates"), re.M)
    if "(:functions" in domain:
        names += re.findall(r"\((\S+)", _block(domain, ":functions"))
    names += re.findall(r"\(:durative-action (\S+)", domain)
    names += before_dashes(_block(problem, ":objects"))
    return names


@functools.cache
def _reader():
    from unified_planning.io import PDDLReader

    return PDDLReader()  # building its grammar takes longer than a parse: once per session


def _up_reads(domain: str, problem: str):
    return _reader().parse_problem_string(domain, problem)


def performed(step: ProcessStep, plan) -> bool:
    """The plan has the step's own action on the step's item and step objects."""
    return any(a.name == step.action and step.item in a.args and step.name in a.args
               for a in plan.actions)


# ---- the property ----------------------------------------------------------------------

@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(named_sites(), st.sampled_from(sorted(FORMS)))
def test_a_site_named_after_generated_names_is_refused_or_compiles_without_a_clash(text, parsed):
    """Every form is checked for names declared twice; unified-planning (a second or so a
    parse) reads one form per example, drawn, so that the test costs seconds."""
    try:
        site = load_text(text, "site.gis")
    except GisError as exc:
        errors = [d for d in exc.diagnostics if d.severity == "error"]
        assert {d.code for d in errors} & NAME_ERRORS, [d.message for d in errors]
        assert all(d.pos is not None and d.pos.line >= 1 for d in errors)
        return
    for form, options in FORMS.items():
        domain = compile_domain(site, **options)
        problem = compile_problem(site, **options)
        twice = [n for n, c in Counter(declarations(domain, problem)).items() if c > 1]
        assert not twice, f"{form}: declared twice: {twice}"
        if form == parsed:
            read = _up_reads(domain, problem)
            assert read.goals and len(read.actions) == domain.count("(:durative-action ")


def _planned_sites():
    """A few generated sites that check, each with a step named like a partial join of its
    neighbour (the case of issue 9: `s5_join1` beside `s5`)."""
    base = dict(a1="robot1", a2="human1", b1="pallet", b2="tray", b3="w", tool="driver",
                derived="weld", items=["a", "b", "c", "d", "e"], steps=["s1"] * 4,
                join="s5", last="s5_join1")
    yield site_text(base)
    yield site_text({**base, "items": ["a", "b", "c", "d", "e", "f"], "steps": ["s5_join1"] * 5,
                     "last": "s5_join2", "derived": "update_typed"})
    yield site_text({**base, "join": "join_type", "last": "join_type_join1",
                     "b3": "process_step", "tool": "w_join1"})


@pytest.mark.parametrize("form", ["reference", "max-join 3", "max-join 3, time-scaled"])
@pytest.mark.parametrize("text", list(_planned_sites()), ids=["s5_join1", "wide", "join_type"])
def test_kairos_performs_every_step_of_a_site_named_after_generated_names(text, form):
    site = load_text(text, "site.gis")
    options = {**FORMS, "max-join 3, time-scaled": {"max_join": 3, "time_scale": 10}}[form]
    result = run_task(PlanTask("kairos", compile_domain(site, **options),
                               compile_problem(site, **options), timeout=30))
    assert result.solved and result.val_ok, result.message
    missing = [str(s) for s in site.scenario.steps if not performed(s, result.plan)]
    assert not missing, f"steps the plan never performs: {missing}"


# ---- the located errors ----------------------------------------------------------------

def _error(text: str, kinds=None):
    with pytest.raises(GisError) as info:
        load_text(text, "site.gis", kinds=kinds)
    errors = [d for d in info.value.diagnostics if d.severity == "error"]
    assert len(errors) == 1, [d.message for d in errors]
    return errors[0]


BASE = dict(a1="robot1", a2="human1", b1="pallet", b2="tray", b3="w", tool="driver",
            derived="weld", items=["a", "b", "c", "d", "e"], steps=["s1"] * 4, join="s5",
            last="s6")


def test_a_derived_action_named_like_a_partial_join_is_refused_where_it_is_written():
    d = _error(site_text({**BASE, "derived": "join_type3"}))
    assert d.code == "reserved-name" and (d.pos.line, d.pos.column) == (11, 1)
    assert "`join_type3` cannot name a derived action" in d.message and "my_join_type3" in d.hint


@pytest.mark.parametrize("name", ["process_step_join_type3", "process_step_precedence_type2"])
def test_a_derived_action_named_like_a_generated_predicate_is_refused(name):
    # found by the property test: the partial-join form declared `process_step_join_type3`
    # as a predicate and as the user's action
    d = _error(site_text({**BASE, "derived": name}))
    assert d.code == "reserved-name" and (d.pos.line, d.pos.column) == (11, 1)
    assert f"the compiled PDDL uses `{name}` for" in d.message


def test_an_item_named_like_an_activation_action_is_refused_at_the_name():
    d = _error(site_text({**BASE, "items": ["a", "b", "update_type2", "d", "e"]}))
    assert d.code == "reserved-name" and (d.pos.line, d.pos.column) == (10, 12)
    assert "the activation action of a step with 2 parents" in d.message


def test_a_step_named_like_an_activation_rule_is_refused():
    d = _error(site_text({**BASE, "last": "process_step_join_type3"}))
    assert d.code == "reserved-name" and "partial join of 3 inputs" in d.message


def test_a_thing_named_like_a_derived_action_or_its_predicate_is_refused():
    d = _error(site_text({**BASE, "tool": "weld"}))
    assert d.code == "duplicate-name" and d.message == (
        "the PDDL name `weld` would be both the tool `weld` and the action `weld`")
    d = _error(site_text({**BASE, "tool": "process_step_weld"}))
    assert "the predicate `process_step_weld` of the action `weld`" in d.message


def test_a_generated_pose_named_like_a_derived_action_is_refused_at_the_bench():
    d = _error(site_text({**BASE, "derived": "w_agentpose1"}))
    assert d.code == "duplicate-name" and "a pose of bench `w`" in d.message
    assert d.pos.line == 7


def test_a_plugin_action_named_like_a_generated_action_is_refused_at_the_step():
    kinds = {f: ActionKind(f, f) for f in ("connect", "fetch", "discard", "manipulate",
                                           "collaborate")}
    kinds["join_type2"] = ActionKind("join_type2", "manipulate", source="gisdsl-evil")
    text = site_text(BASE).replace("action weld from manipulate\n", "").replace(
        "s6 weld", "s6 join_type2")
    d = _error(text, kinds)
    assert d.code == "reserved-name" and "plugin `gisdsl-evil`" in d.message
    assert d.pos.line == 18 and "action my_join_type2 from manipulate" in d.hint


def test_a_user_step_named_like_a_partial_join_keeps_its_own_facts(tmp_path):
    site = load_text(site_text({**BASE, "last": "s5_join1"}), "site.gis")
    problem = compile_problem(site, max_join=3)
    assert "(process_step_join_type3 a s1 b s1 c s1 e s5-join1)" in problem
    assert "(process_step_precedence_type2 d s1 e s5-join1 e s5)" in problem
    assert "(process_step_precedence_type1 e s5 e s5_join1)" in problem


def test_a_plugin_doc_with_line_breaks_stays_inside_its_comment():
    kinds = {f: ActionKind(f, f) for f in ("connect", "fetch", "discard", "manipulate",
                                           "collaborate")}
    kinds["glue"] = ActionKind("glue", "manipulate", doc="glues\n(:durative-action x)\n",
                               source="gisdsl-x")
    text = site_text(BASE).replace("action weld from manipulate\n", "").replace(
        "s6 weld", "s6 glue")
    site = load_text(text, "site.gis", kinds=kinds)
    domain = compile_domain(site)
    assert "; process step `glue` (derived from manipulate): glues (:durative-action x)\n" in domain
    assert "\n(:durative-action x)" not in domain


# ---- one definition of the generated names ------------------------------------------------

@settings(max_examples=300, deadline=None)
@given(st.from_regex(r"(process_step_)?(update|join|precedence)_type[0-9]{0,3}[a-z٣]?",
                     fullmatch=True))
def test_the_checker_and_the_plan_reader_agree_on_which_names_are_generated(name):
    """`model`'s generated names are the ones the plan reader counts as activations and the
    ones the checker keeps a derived action's name off."""
    from gisdsl.check.names import _taken_kind_name
    from gisdsl.planners.plans import PlanAction

    activation = re.fullmatch(r"(update|join)_type[0-9]+", name) is not None
    generated = activation or re.fullmatch(
        r"process_step_(precedence|join)_type[0-9]+|(precedence|join)_type[0-9]+", name) is not None
    assert PlanAction(0, name).is_update == activation
    assert PlanAction(0, name).is_join == (activation and name.startswith("join"))
    assert _taken_kind_name(name) == generated
