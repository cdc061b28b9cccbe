"""Partial joins (`--max-join`), a transformation of the PDDL model.

LPG-td crashes on predicates of more than eight arguments, and
`process_step_precedence_typeK` has 2K + 2. In the partial-join form, a step with more than
`max_join` parents is activated by a tree of `join_typeJ` actions over auxiliary steps named
`<step>-joinN`, each over at most `max_join` inputs; the AND is the same. The reference form
of a problem becomes this form by rewriting its precedence facts, adding the auxiliary steps
to its objects and marking done each partial join whose inputs are all done; the domain's
outline gets the update and join arities that result.

The rules are read where they are held as tuples (`Fact`s): every fact a reader returns, and
the activation rules the compiler builds; a section the compiler writes as the text of its
atoms (configurations, reachability, placement: static facts, no rules) is passed over, so
that the form of a big site costs no pass over its hundreds of thousands of facts.
"""

from __future__ import annotations

import attrs

from gisdsl.diagnostics import Diagnostic, GisError
from gisdsl.emit.document import DomainOutline, Problem, Section

StepKey = tuple[str, str]
PRECEDENCE = "process_step_precedence_type"
JOIN = "process_step_join_type"
DONE = "process_step_done"
WAITING = "process_step_waiting"  # the floor-sound domain: a rule that has not fired yet


def check_max_join(max_join: int | None) -> None:
    if max_join is not None and max_join < 2:
        raise GisError([Diagnostic("error", "max-join", f"--max-join {max_join} cannot build a "
                                   "join; it needs at least 2 inputs per partial join",
                                   hint="use --max-join 3 for LPG-td (8 arguments at most)")])


def join_step_name(step: str, n: int) -> str:
    """The auxiliary step object of the n-th partial join of `step`: `<step>-join<n>`.

    The `-` makes it a name no `.gis` file can write (names there are `[a-z_][a-z0-9_]*`),
    while PDDL, every planner and VAL read it: a user's step can never be taken for it. (A
    step `s5_join1` beside `s5` was, and the plan then skipped that step.)
    """
    return f"{step}-join{n}"


def join_tree(inputs: tuple[StepKey, ...], output: StepKey, max_join: int | None
              ) -> tuple[list[tuple[tuple[StepKey, ...], StepKey]], tuple[StepKey, ...]]:
    """The partial joins (inputs, auxiliary step) that activating `output` from `inputs`
    needs, and the inputs of its own activation rule."""
    inputs = list(inputs)
    joins: list[tuple[tuple[StepKey, ...], StepKey]] = []
    if max_join is None or len(inputs) <= max_join:
        return joins, tuple(inputs)
    while len(inputs) > max_join:
        group, inputs = inputs[:max_join], inputs[max_join:]
        aux = (output[0], join_step_name(output[1], len(joins) + 1))
        joins.append((tuple(group), aux))
        inputs.append(aux)
    return joins, tuple(inputs)


def rule(predicate: str, inputs: tuple[StepKey, ...], output: StepKey) -> tuple[str, ...]:
    """`(process_step_precedence_typeK i1 s1 ... iK sK i s)` (or a join rule) as a tuple."""
    return (f"{predicate}{len(inputs)}", *(x for key in inputs for x in key), *output)


def _precedence(fact) -> tuple[tuple[StepKey, ...], StepKey] | None:
    """(parents, child) of a precedence fact, None for any other fact."""
    if type(fact) is str:
        if not fact.startswith("(" + PRECEDENCE):
            return None
        fact = fact[1:-1].split()
    elif not isinstance(fact, tuple) or not fact[0].startswith(PRECEDENCE):
        return None
    args = fact[1:]
    pairs = [(args[i], args[i + 1]) for i in range(0, len(args) - 1, 2)]
    return tuple(pairs[:-1]), pairs[-1]


def _done_keys(problem: Problem) -> set[StepKey]:
    keys = set()
    for section in problem.init:
        for f in section.facts:
            if type(f) is str and f.startswith("(" + DONE + " "):
                f = f[1:-1].split()
            if isinstance(f, tuple) and f[0] == DONE and len(f) >= 3:
                keys.add((f[1], f[2]))
    return keys


def split_joins(problem: Problem, max_join: int | None) -> Problem:
    """The problem in the partial-join form of `max_join` (None: as it is)."""
    check_max_join(max_join)
    if max_join is None:
        return problem
    joins: list[tuple[tuple[StepKey, ...], StepKey]] = []
    sections = []
    for section in problem.init:
        if not section.facts or type(section.facts[0]) is str:  # see the module docstring
            sections.append(section)
            continue
        facts, changed = [], False
        for f in section.facts:
            found = _precedence(f)
            if found is None or len(found[0]) <= max_join:
                facts.append(f)
                continue
            tree, inputs = join_tree(found[0], found[1], max_join)
            joins += tree
            facts += [rule(JOIN, group, aux) for group, aux in tree]
            facts.append(rule(PRECEDENCE, inputs, found[1]))
            changed = True
        sections.append(Section(section.title, tuple(facts)) if changed else section)
    if not joins:
        return problem
    return attrs.evolve(problem, init=_mark_done(problem, tuple(sections), joins),
                        objects=_with_steps(problem.objects, [aux[1] for _, aux in joins]))


def _mark_done(problem: Problem, sections: tuple[Section, ...],
               joins: list[tuple[tuple[StepKey, ...], StepKey]]) -> tuple[Section, ...]:
    """Each partial join whose inputs are all done is done, after the done steps; under the
    floor-sound domain (a problem with waiting steps) every other one is waiting, after the
    waiting steps, so that it fires once."""
    joined = _done_keys(problem)
    done, waiting = [], []
    for inputs, aux in joins:  # in order: a partial join's inputs come before it
        if all(k in joined for k in inputs):
            joined.add(aux)
            done.append((DONE, *aux))
        else:
            waiting.append((WAITING, *aux))
    out = list(sections)
    for predicate, facts in ((DONE, done), (WAITING, waiting)):
        holding = [i for i, s in enumerate(out) if any(
            isinstance(f, tuple) and f[0] == predicate
            or type(f) is str and f.startswith("(" + predicate + " ") for f in s.facts)]
        if facts and holding:
            out[holding[-1]] = Section(out[holding[-1]].title, (*out[holding[-1]].facts, *facts))
    return tuple(out)


def _with_steps(objects: tuple, names: list[str]) -> tuple:
    for n, (group, kind) in enumerate(objects):
        if kind == "step":
            merged = tuple(dict.fromkeys([*group, *names]))
            return (*objects[:n], (merged, kind), *objects[n + 1:])
    return (*objects, (tuple(dict.fromkeys(names)), "step"))


def split_outline_joins(outline: DomainOutline, max_join: int | None) -> DomainOutline:
    """The domain's outline in the partial-join form: the arities of the activation rules
    and of the partial joins that the update arities of the reference form turn into."""
    check_max_join(max_join)
    if max_join is None:
        return outline
    updates, join_sizes = set(), set(outline.join_arities)
    for k in outline.update_arities:
        inputs = tuple((str(i), "") for i in range(k))
        tree, final = join_tree(inputs, ("", ""), max_join)
        updates.add(len(final))
        join_sizes.update(len(group) for group, _ in tree)
    return attrs.evolve(outline, update_arities=tuple(sorted(updates)),
                        join_arities=tuple(sorted(join_sizes)))


__all__ = ["check_max_join", "join_step_name", "join_tree", "rule", "split_joins",
           "split_outline_joins"]
