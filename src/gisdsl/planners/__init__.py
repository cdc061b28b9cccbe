"""Planners: backends behind one interface, run isolated, their plans checked by VAL.

    from gisdsl.planners import PlanTask, run_task, backends
    result = run_task(PlanTask("kairos", domain_text, problem_text, timeout=10, seed=1))
    result.status, result.makespan, result.val_ok
"""

from gisdsl.planners.backend import (DEFAULT_PLANNER, Backend, Capabilities, PlanTask,
                                     ProcessBackend, SolveResult, Status, UnknownPlanner,
                                     backends, get_backend, planner_problems, reset, run_task)
from gisdsl.planners.plans import Plan, PlanAction, PlanParseError, parse_plan, parse_plans
from gisdsl.planners.timescale import read_time_scale, scale_pddl, whole_scale

__all__ = ["Backend", "ProcessBackend", "Capabilities", "Status", "SolveResult", "PlanTask",
           "run_task", "backends", "get_backend", "planner_problems", "reset", "UnknownPlanner",
           "DEFAULT_PLANNER", "Plan", "PlanAction", "PlanParseError", "parse_plan",
           "parse_plans", "read_time_scale", "scale_pddl", "whole_scale"]
