"""How the popf/optic backends read their planner's output (captured from the real POPF
built by gisdsl; the real runs are in test_popf_family.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from gisdsl.planners import Status
from gisdsl.planners.isolate import Finished
from gisdsl.planners.popf import OpticBackend, PopfBackend

SOLVED = """\
Constructing lookup tables: [10%] [20%] [30%] [40%] [50%] [60%] [70%] [80%] [90%] [100%]
91% of the ground temporal actions in this problem are compression-safe
b (13.000 | 11.001)b (11.000 | 12.002)b (1.000 | 45.009);;;; Solution Found
; Time 0.02
0.000: (grasp robot1 pallet1_agentpose1 item1 pallet1_itempose1 robot1_thingpose1 nothing)  [1.000]
1.001: (navigate robot1 pallet1_agentpose1 workbench1_agentpose1)  [10.000]
12.003: (update_type1 item1 step1 item1 step2)  [0.100]
"""

PARSE_ERROR = """\
Critical Errors Encountered in Domain/Problem File
--------------------------------------------------

Due to critical errors in the supplied domain/problem file, the planner
has to terminate.  The errors encountered are as follows:

Errors: 2, warnings: 19
/tmp/x/domain.pddl: line: 3: Error: Syntax error in domain
problem.pddl: line: 12: Warning: Undeclared requirement :typing
"""

# OPTIC without -N: every better plan, each after its own header
ANYTIME = """\
; Plan found with metric 57.012
; States evaluated so far: 120
0.000: (navigate human1 workbench1_agentpose1 workbench1_agentpose2)  [10.000]
10.001: (grasp human1 workbench1_agentpose2 item1 pallet1_itempose1 human1_thingpose1 nothing)  [1.000]

; Plan found with metric 46.011
0.000: (grasp robot1 pallet1_agentpose1 item1 pallet1_itempose1 robot1_thingpose1 nothing)  [1.000]
"""


def finished(stdout: str, returncode: int = 0, stderr: str = "") -> Finished:
    return Finished(argv=("popf",), returncode=returncode, stdout=stdout, stderr=stderr,
                    wall_time=0.1, killed_at_limit=False)


def test_the_plan_after_the_solution_marker_is_read_even_behind_the_search_progress():
    outcome = PopfBackend().interpret(finished(SOLVED), Path("."), 10, False)
    assert outcome.status is Status.SOLVED
    assert [a.name for a in outcome.plan.actions] == ["grasp", "navigate", "update_type1"]
    assert outcome.plan.actions[2].duration == pytest.approx(0.1)


def test_a_parse_error_is_an_error_with_the_located_message_although_popf_exits_0():
    outcome = PopfBackend().interpret(finished(PARSE_ERROR), Path("."), 10, False)
    assert outcome.status is Status.ERROR
    assert "2 parse errors" in outcome.message
    assert "line: 3: Error: Syntax error in domain" in outcome.message


def test_an_exhausted_search_space_is_unsolvable():
    outcome = PopfBackend().interpret(finished(";; Problem unsolvable!\n; Time 0.01\n", 1),
                                      Path("."), 10, False)
    assert outcome.status is Status.UNSOLVABLE


def test_no_plan_and_an_unknown_exit_code_is_a_crash_with_the_last_line():
    outcome = PopfBackend().interpret(finished("reading\nSegmentation fault\n", 139),
                                      Path("."), 10, False)
    assert outcome.status is Status.CRASHED and "Segmentation fault" in outcome.message


def test_optic_anytime_takes_its_last_and_best_plan():
    outcome = OpticBackend().interpret(finished(ANYTIME), Path("."), 10, True)
    assert outcome.status is Status.SOLVED
    assert [a.name for a in outcome.plan.actions] == ["grasp"]


def test_the_deadline_is_the_kill_without_grace():
    assert PopfBackend().hard_limit(10) == 10 and OpticBackend().hard_limit(2.5) == 2.5
