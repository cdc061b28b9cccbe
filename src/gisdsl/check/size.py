"""The size of the initial state: counted from the model before emit writes a fact, and
refused above MAX_FACTS at the line that contributes the most."""

from __future__ import annotations

from gisdsl.check.alternatives import alternatives, role_atoms, uses_roles
from gisdsl.check.context import Context
from gisdsl.check.report import pose_count_of
from gisdsl.diagnostics import SourcePosition
from gisdsl.model import NOTHING, PoseRef, ProcessStep

# The initial state of the main problem holds at most this many facts (chosen by measurement:
# bench/compile_scale.py, docs/language.md (Limits)). A site beyond it is refused by `check`
# before emit writes anything.
MAX_FACTS = 5_000_000


class SizeChecks(Context):
    """The fact count of the main problem (kept equal to emit by tests/emit/test_fact_count.py)."""

    def size(self) -> bool:
        """The initial state must stay within MAX_FACTS: counted here, from the model, before
        emit writes a single fact (the parser has already bounded agents, things, steps,
        poses and references), and said at the line that contributes the most."""
        groups = self.fact_groups()
        total = sum(n for n, _, _ in groups.values())
        if total <= MAX_FACTS:
            return True
        n, what, pos = max(groups.values(), key=lambda g: g[0])
        self.r.error("too-large", f"the initial state would hold {total:,} facts, more than the "
                     f"{MAX_FACTS:,} gisdsl writes: {n:,} of them are {what}", pos,
                     hint="name the agents (`by`) or the agent poses (`at BENCH.agentposeK`) "
                          "that may do the steps, or split the site; docs/language.md (Limits)")
        return False

    def fact_groups(self) -> dict[object, tuple[int, str, SourcePosition | None]]:
        """The facts of the main problem's initial state, counted (never listed) per line of
        the file that makes them: {key: (facts, what they are, where)}. Mirrors the sections
        of `emit.pddl.compile_problem` (tests/emit/test_fact_count.py keeps the two equal)."""
        s = self.s
        groups: dict[object, list] = {}

        def add(key, n: int, what: str, pos) -> None:
            if n:
                entry = groups.setdefault(key, [0, what, pos])
                entry[0] += n

        agentposes = sum(b.agentposes for b in s.benches)
        thingposes = sum(b.itemposes + b.toolposes for b in s.benches)
        hands = sum(a.hands for a in s.agents)
        for b in s.benches:
            add(("reach", b.name), (b.itemposes + b.toolposes) * b.agentposes,
                f"reachability facts of bench `{b.name}`", b.pos)
        work = sum(b.agentposes for b in s.benches if b.kind == "workbench")
        for t in s.things:
            homes = [n for n in dict.fromkeys([*t.stored, *([t.at.bench] if t.at else [])])
                     if n in s.bench and n not in self.workbenches]
            allowed = self.allowed(t.name)
            handlers = len(s.agents) if allowed is None else sum(a in s.agent for a in t.for_agents)
            add(("thing", t.pos), work + sum(s.bench[n].agentposes for n in homes) + handlers
                + (not t.fixed),
                "facts of the things declared here (where each may be put down, who may "
                "handle it)", t.pos)
        roles = uses_roles(s, self.family)
        for st in s.steps:
            add(("step", st.pos), self.configurations(st, roles) + bool(st.parents),
                f"configurations of the steps of this line ({st} and every item of its block)",
                st.pos)
        add("agents", hands + 2 * len(s.agents) + agentposes + thingposes + hands,
            "facts of the agents, their hands and the scene", s.pos)
        add("todo", sum(not st.parents for st in s.steps), "start steps to do", s.pos)
        self._floor_facts(add, thingposes)
        if roles:
            add("roles", len(role_atoms(s, self.family)),
                "facts of the roles (who may do what, and where it can go)", s.pos)
        if s.travel is not None:
            add("travel", agentposes * (agentposes - 1),
                f"travel times between every two of the {agentposes:,} agent poses", s.travel.pos)
        return {k: tuple(v) for k, v in groups.items()}

    def _floor_facts(self, add, thingposes: int) -> None:
        """The floor-sound domain's facts (`emit.pddl._floor_facts`): the kind of each thing
        pose, the thing poses no loose thing lies on in the main scene, the steps whose
        activation has not fired."""
        s = self.s
        fetched = {st.item for st in s.steps if self.family(st) == "fetch"}
        loose = 0
        for t in s.things:
            in_scene = t.at is not None or (
                not (t.kind == "item" and t.name in fetched)
                and any(pose_count_of(s.bench[n], t.pose_kind) for n in t.stored if n in s.bench))
            loose += in_scene and not t.fixed
        add("agents", 2 * thingposes - loose, "facts of the agents, their hands and the scene",
            s.pos)
        add("waiting", sum(bool(st.parents) for st in s.steps), "steps waiting for their parents",
            s.pos)

    def configurations(self, st: ProcessStep, roles: bool = False) -> int:
        """How many configuration facts `emit.pddl.configuration` writes for a step, from
        counts and `for` lists (no agent list per step). On a site with roles, a `does` or a
        `reaches` leaves agents and poses out: they are counted one by one
        (`check.alternatives`, which emit writes), unless the count from the numbers, which
        is never below it, is already past the limit (then that one stands)."""
        family = self.family(st)
        if family is None:
            return 0
        counted = self._configurations(st, family)
        if not roles or counted > MAX_FACTS:
            return counted
        return sum(1 for _ in alternatives(self.s, family, st))

    def _configurations(self, st: ProcessStep, family: str) -> int:
        if family == "connect":
            return sum(r.kind is not None and r.index is not None for r in st.at)
        where = [self._agentposes(r) for r in st.at] or [("all",)]
        poses = self._agentpose_count(where[0])
        if family == "discard":
            return poses
        if family == "fetch":
            return self._able_count(st, [st.item]) * poses
        if family == "manipulate":
            return sum(self._able_count(st, [t, st.item]) for t in (st.with_ or (NOTHING,))) * poses
        tools = list(st.with_) + [NOTHING, NOTHING] if len(st.with_) != 1 else [st.with_[0]] * 2
        first, second = (self._able(tools[k], st.item) for k in (0, 1))
        size = len(self.handy_names)
        n1 = size if first is None else len(first)
        n2 = size if second is None else len(second)
        both = (n1 if second is None else n2 if first is None else len(first & second))
        if st.by_roles:  # a role with alternatives: a pair per two different agents
            first_role, second_role = (st.by_roles + ((), ()))[:2]
            pairs = sum(a != b for a in first_role for b in second_role)
        elif len(st.by) >= 2:
            pairs = 1
        elif len(st.by) == 1:
            b = st.by[0]
            in1 = b in (self.handy_names if first is None else first)
            in2 = b in (self.handy_names if second is None else second)
            pairs = in1 * (n2 - in2) + in2 * (n1 - in1)
        else:
            pairs = n1 * n2 - both
        other = where[min(1, len(where) - 1)]
        return pairs * (poses * self._agentpose_count(other) - self._pose_overlap(where[0], other))

    def _able(self, *things: str) -> frozenset[str] | None:
        """The agents with hands that may handle all `things`; None: every agent with hands."""
        out = None
        for t in things:
            limit = self.allowed(t)
            if limit is not None:
                out = (self.handy_names if out is None else out) & limit
        return out

    def _able_count(self, st: ProcessStep, things: list[str]) -> int:
        if st.by:
            return len(st.by)
        able = self._able(*things)
        return len(self.handy_names) if able is None else len(able)

    def _agentposes(self, ref: PoseRef) -> tuple:
        """What `Scenario.agentposes_at` gives, as a description: one pose, or a bench."""
        if ref.kind == "agentpose" and ref.index is not None:
            return ("pose", ref.bench, ref.index)
        return ("bench", ref.bench)

    def _agentpose_count(self, where: tuple) -> int:
        if where[0] == "all":
            return len(self.s.agentpose_names)
        if where[0] == "pose":
            return 1
        bench = self.s.bench.get(where[1])
        return bench.agentposes if bench is not None else 0

    def _pose_overlap(self, a: tuple, b: tuple) -> int:
        """How many agent poses two descriptions share (a collaboration needs two distinct)."""
        if a == b:
            return self._agentpose_count(a)
        if a[0] == "pose" and b[0] == "pose":
            return 0
        if a[0] == "pose" or b[0] == "all":
            a, b = b, a
        if b[0] != "pose":  # ("all", bench) or (bench, other bench)
            return self._agentpose_count(b) if a[0] == "all" else 0
        bench = self.s.bench.get(b[1])
        exists = bench is not None and 1 <= b[2] <= bench.agentposes
        return int(exists and (a[0] == "all" or a[1] == b[1]))
