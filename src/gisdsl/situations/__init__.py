"""Situations: the many problems the validation method derives from a site's main problem.

A situation is a scene (where agents and things are) and a pair (D, F) of parent-closed step
sets: D done, F \\ D to do now. `graph` builds the dependency graph of the process (from the
model or from a problem file), `stepsets` lists, counts and samples the pairs, `scenes` draws
the scenes and fits them to D, `problems` names the situations and writes their problems.
See docs/situations.md.
"""
