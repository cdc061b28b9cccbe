"""gisdsl: one `.gis` file for a shop floor of mobile manipulators, compiled to temporal PDDL
(the generic planning problem) and validated with real planners."""

__version__ = "0.1.0"
