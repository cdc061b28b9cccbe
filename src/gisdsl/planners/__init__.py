"""Planners: backends behind one interface, run isolated, their plans checked by VAL.

    from gisdsl.planners import PlanTask, run_task, backends
    result = run_task(PlanTask("kairos", domain_text, problem_text, timeout=10, seed=1))
    result.status, result.makespan, result.val_ok

The interface (`interface`), the results (`results`), the installed backends (`registry`)
and the run pipeline (`task`) are separate modules, each importing only the ones before it.
"""

from gisdsl.planners.interface import Backend, Capabilities, ProcessBackend
from gisdsl.planners.plans import Plan, PlanAction, PlanParseError, parse_plan, parse_plans
from gisdsl.planners.registry import (DEFAULT_PLANNER, UnknownPlanner, backends, get_backend,
                                      planner_problems, reset)
from gisdsl.planners.results import SolveResult, Status
from gisdsl.planners.task import PlanTask, run_task
from gisdsl.planners.timescale import read_time_scale, scale_pddl, whole_scale

__all__ = ["Backend", "ProcessBackend", "Capabilities", "Status", "SolveResult", "PlanTask",
           "run_task", "backends", "get_backend", "planner_problems", "reset", "UnknownPlanner",
           "DEFAULT_PLANNER", "Plan", "PlanAction", "PlanParseError", "parse_plan",
           "parse_plans", "read_time_scale", "scale_pddl", "whole_scale"]
