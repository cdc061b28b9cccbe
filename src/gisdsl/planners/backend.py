"""The names `gisdsl.planners.backend` had before the planners were split (plugins written
against it import from here): the interface, the results, the registry and the run."""

from gisdsl.planners.interface import (MEMORY_PATTERNS, Backend, Capabilities, PrepareError,
                                       ProcessBackend, common_reading, current_clock,
                                       limit_message, read_plan)
from gisdsl.planners.registry import (DEFAULT_PLANNER, UnknownPlanner, backends, get_backend,
                                      planner_problems, reset)
from gisdsl.planners.results import Reading, SolveResult, Status
from gisdsl.planners.task import (PlanTask, numeric_fluents_refused, run_task, scaled_texts,
                                  uses_numeric_fluents)

# the names of before the split, for plugins that subclass ProcessBackend
Outcome = Reading
common_outcome = common_reading

__all__ = ["Outcome", "common_outcome", "MEMORY_PATTERNS", "Backend", "ProcessBackend", "Capabilities", "Status", "SolveResult", "Reading",
           "PlanTask", "run_task", "backends", "get_backend", "planner_problems", "reset",
           "UnknownPlanner", "DEFAULT_PLANNER", "PrepareError", "common_reading", "read_plan",
           "uses_numeric_fluents", "numeric_fluents_refused", "current_clock", "limit_message",
           "scaled_texts"]
