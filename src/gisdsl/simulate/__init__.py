"""Execute plans against a simulated shop floor: noise, failures, re-planning (issue 11).

The stage after `campaign`: a run executes the first plan of a planner on a situation with
the site's `execution` model, re-plans from the state reached when an action fails, and
records a `Trace`; runs are stored and resumed like campaign runs, and `report` reads them.
"""
