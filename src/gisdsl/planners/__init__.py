"""Planners: backends behind one interface, run isolated, their plans checked by VAL.

    from gisdsl.planners import PlanTask, run_task, backends
    result = run_task(PlanTask("kairos", domain_text, problem_text, timeout=10, seed=1))
    result.status, result.makespan, result.val_ok

The interface (`interface`), the results (`results`), the installed backends (`registry`)
and the run pipeline (`task`) are separate modules, each importing only the ones before it;
`result.plans` is the plan stream (each improving plan, when it was found, VAL's verdict).
"""

from gisdsl.planners.interface import Backend, Capabilities, PlannerBackend, ProcessBackend
from gisdsl.planners.plans import (FoundPlan, Plan, PlanAction, PlanParseError, parse_plan,
                                  parse_plans)
from gisdsl.planners.registry import (DEFAULT_PLANNER, UnknownPlanner, backends, get_backend,
                                      planner_problems, reset)
from gisdsl.planners.results import SolveResult, Status
from gisdsl.planners.task import PlanTask, run_task
from gisdsl.planners.timescale import read_time_scale, scale_pddl, whole_scale

__all__ = ["Backend", "PlannerBackend", "ProcessBackend", "Capabilities", "FoundPlan", "Status", "SolveResult", "PlanTask",
           "run_task", "backends", "get_backend", "planner_problems", "reset", "UnknownPlanner",
           "DEFAULT_PLANNER", "Plan", "PlanAction", "PlanParseError", "parse_plan",
           "parse_plans", "read_time_scale", "scale_pddl", "whole_scale"]
