"""The rules of the `process` block: an item block's step lines read once, then made into
one step per item, with its parents.

Parents: a step's parents are its `after` list; without one, the last step of the same item
declared so far (the previous step of the block, or, in a later block of the same item, the
item's last step of the earlier blocks); an item's very first step has none.
"""

from __future__ import annotations

from gisdsl.diagnostics import SourcePosition
from gisdsl.model import ProcessStep, StepRef
from gisdsl.parse.reading import rule
from gisdsl.parse.records import Range, Ref, StepLine, StepSpec


class ProcessRules:
    """A mixin of `SiteBuilder` (it uses the readers of `RecordReader`, and the builder's
    `last_step`: each item's last step so far, across blocks)."""

    @rule
    def process_block(self, meta, children) -> list[ProcessStep]:
        return [st for block in children for st in block]

    @rule
    def item_block(self, meta, children) -> list[ProcessStep]:
        """The steps of a block, each step line for every item in turn (`a[1..2] { s1 .. s2 .. }`
        gives a1.s1, a2.s1, a1.s2, a2.s2); clauses are read once, so an error is reported once."""
        names_rec, *lines = children
        items = self.expand(names_rec)
        specs = [self.step_spec(line) for line in lines]
        out = []
        for spec in specs:
            s = spec.step
            for item, item_pos in items:
                parents, explicit = self.parents_of(item, s.name, spec.after, s.pos)
                # `attrs.evolve` of the shared step, without its lookups of every field
                out.append(ProcessStep(
                    item=item, name=s.name, action=s.action, with_=s.with_, by=s.by,
                    by_roles=s.by_roles, at=s.at, parents=parents, explicit_after=explicit,
                    pos=s.pos, ref_pos=(("item", item, item_pos), *s.ref_pos)))
        if items:
            self.step_refs([r for spec in specs for r in spec.after], items[0][0], report=True)
        return out

    def parents_of(self, item: str, step: str, after: list[Ref], pos: SourcePosition
                   ) -> tuple[tuple[StepRef, ...], bool]:
        """The `after` list of the step for this item, else the item's last step so far."""
        if after:
            parents, explicit = tuple(self.step_refs(after, item)), True
        elif item in self.last_step and self.last_step[item] != step:
            # (a step declared twice does not follow itself: check reports the duplicate)
            parents, explicit = (StepRef(item, self.last_step[item], pos),), False
        else:
            parents, explicit = (), False
        self.last_step[item] = step
        return parents, explicit

    def step_spec(self, line: StepLine) -> StepSpec:
        """A step line read once: the step of no item yet, and its `after` references (the
        parents are resolved per item)."""
        step = str(line.step)
        read: dict[str, object] = {"with": [], "by": [], "at": [], "after": []}
        roles: list[tuple[str, ...]] = []
        seen: dict = {}
        owner = f"step `{step}`"
        for clause in line.clauses:
            if not self.once(seen, clause, owner):
                continue
            if clause.word == "with":
                read["with"] = self.expand(clause.value)
            elif clause.word == "by":  # one names list per role, its alternatives
                for role in clause.value:
                    expanded = self.expand(role)
                    read["by"] += expanded
                    if len(role.entries) > 1:  # `a or b`: one role of alternatives
                        roles.append(tuple(n for n, _ in expanded))
                    else:  # a name, or a range: one role per name, as a list of names
                        roles += [(n,) for n, _ in expanded]
            elif clause.word == "at":
                read["at"] = [p for ref in clause.value for p in self.pose_refs(ref)]
            else:  # after
                read["after"] = list(clause.value)
        with_, by = read["with"], read["by"]
        refs = [("with", n, p) for n, p in with_] + [("by", n, p) for n, p in by]
        refs.append(("action", str(line.action), self.pos(line.action)))
        shared = ProcessStep(item="", name=step, action=str(line.action),
                             with_=tuple(n for n, _ in with_), by=tuple(n for n, _ in by),
                             by_roles=tuple(roles) if any(len(r) > 1 for r in roles) else (),
                             at=tuple(read["at"]), pos=self.pos(line.step), ref_pos=tuple(refs))
        return StepSpec(shared, read["after"])

    def step_refs(self, refs: list[Ref], item: str, report: bool = False) -> list[StepRef]:
        """`step1` (the same item), `base.step1`, `corner[1..4].step2` (each item of the range).

        Errors (a range without a step, a bad range) are reported once, on the `report` call.
        """
        out = []
        for ref in refs:
            pos = self.pos(ref.meta)
            if ref.suffix is None:
                only = ref.name
                if isinstance(only, Range):
                    if report:
                        self.problems.error("syntax", "an `after` reference to a range needs a "
                                            "step", pos,
                                            hint=f"write `{only.base}[{only.lo}..{only.hi}].step1`")
                    continue
                out.append(StepRef(item, str(only), pos))
            elif report:
                self.expand_name(ref.name)  # a bad range is reported here, once
            else:
                out += [StepRef(name, str(ref.suffix), pos)
                        for name, _ in self.expand_quietly(ref.name)]
        return out
