"""Who may do what and where: the `does` and `reaches` clauses of the agents, and each step's
agents held to them. An AGV that only carries parts must not be the one that assembles them,
and a rail-bound arm must not be sent to a bench off its rail; a step nobody may do, or
nobody allowed can reach, is an error at the step, not a plan that never comes."""

from __future__ import annotations

from gisdsl.check.context import Context, meant
from gisdsl.check.report import listed, ref_position
from gisdsl.model import NOTHING, Agent, ProcessStep
from gisdsl.vocabulary import moves


class RoleChecks(Context):
    """The agents' roles and reach, and the steps against them."""

    def agent_roles(self) -> None:
        """`does` names actions the site has; `reaches` names benches; an agent starts only
        where it can be."""
        known = list(dict.fromkeys([*moves(), *self.kinds]))
        for a in self.s.agents:
            for k in a.does or a.does_not:
                if k not in known:
                    self.r.error("unknown-name", f"unknown action `{k}` in `does` of {{subject}}",
                                 ref_position(a, "does", k), subject=a.name,
                                 suggest=lambda k=k: meant(self.guess(k, known, key="does")),
                                 hint="an agent does the moves (navigate, grasp, release) and "
                                      "action kinds (connect, fetch, discard, manipulate, "
                                      "collaborate, a plugin's or an `action` line's)")
            for b in a.reaches:
                self.lookup(b, ("bench",), ref_position(a, "reaches", b), "bench")
            for b in a.starts:
                if a.reaches and b in self.s.bench and b not in a.reaches:
                    self.r.error("out-of-reach", f"{{subject}} starts at `{b}`, which it does "
                                 "not reach", ref_position(a, "starts", b), subject=a.name,
                                 hint=f"add `{b}` to its `reaches`, or drop it from `starts`",
                                 related=[(f"it reaches {listed(a.reaches)}",
                                           ref_position(a, "reaches", a.reaches[0]))])

    # ---- steps -------------------------------------------------------------------------------
    def step_roles(self, st: ProcessStep, family: str) -> None:
        """Each agent of `by` may do the step's kind and reach its place; without `by`, some
        agent that may hold what it needs may also do it there."""
        places = self._places(st, family)
        for i, role in enumerate(st.roles):
            bench = places[min(i, len(places) - 1)]
            for name in role:
                a = self.s.agent.get(name)
                if a is not None:
                    self._by_agent(st, a, bench, _held_by(st, family, i))
        if not st.by and self.s.restricted_agents:
            self._someone(st, family, places)

    def _by_agent(self, st: ProcessStep, a: Agent, bench: str | None,
                  held: str | None) -> None:
        subject = str(st)
        pos = ref_position(st, "by", a.name)
        if not a.may_do(st.action):
            self.r.error("may-not-do", f"`{a.name}` may not {_do(st.action)} ({{subject}}): "
                         f"{_its_does(a)}", pos, subject=subject,
                         hint=f"let another agent do it, or add `{st.action}` to what "
                              f"`{a.name}` does")
        elif held is not None and not a.may_do("grasp"):
            self.r.error("may-not-do", f"`{a.name}` may not grasp, and {{subject}} needs it to "
                         f"hold `{held}`: {_its_does(a)}", pos, subject=subject,
                         hint=f"let another agent do it, or add `grasp` to what `{a.name}` does")
        elif not self._reaches(a, bench):
            where = f"`{bench}`" if bench is not None else "any bench with agent poses"
            self.r.error("out-of-reach", f"`{a.name}` cannot reach {where} for {{subject}}: "
                         f"it reaches {listed(a.reaches)}", pos, subject=subject,
                         hint=f"let another agent do it, or add `{bench}` to the `reaches` "
                              f"of `{a.name}`" if bench else "give one of its benches agent poses")

    def _someone(self, st: ProcessStep, family: str, places: list[str | None]) -> None:
        """Without `by`: of the agents with hands that may hold what the step needs (none
        is `no-able-agent`'s warning), one (two, for a collaboration) may do it there."""
        s = self.s
        subject = str(st)
        needs = 2 if family == "collaborate" else 1
        held = ([st.item] if family in ("connect", "fetch", "discard")
                else [*[t for t in st.with_ if t != NOTHING][:1], st.item] if family == "manipulate"
                else [st.item])
        pool = [a for a in s.agents if a.hands > 0
                and all((self.allowed(t) is None or a.name in self.allowed(t)) for t in held)]
        if len(pool) < needs:
            return
        doers = [a for a in pool if a.may_do(st.action)]
        pos = ref_position(st, "action", st.action)
        if len(doers) < needs:
            refused = [a.name for a in pool if not a.may_do(st.action)]
            self.r.error("no-agent-may-do", f"no agent may {_do(st.action)} ({{subject}}): "
                         f"{listed(refused)} may not (`does`)", pos, subject=subject,
                         hint=f"add `{st.action}` to what an agent does, or give the step "
                              "`by` an agent that does it")
            return
        held = [t for t in (_held_by(st, family, k) for k in range(needs)) if t is not None]
        if held and sum(a.may_do("grasp") for a in doers) < (needs if len(held) == needs else 1):
            self.r.error("no-agent-may-do", f"no agent may both {_do(st.action)} and grasp "
                         f"{listed(held)} ({{subject}}): {listed(a.name for a in doers)} may not "
                         "grasp (`does`)", pos, subject=subject,
                         hint=f"add `grasp` to what one of them does, or give the step `by` an "
                              "agent that does both")
            return
        for k in range(needs):
            bench = places[min(k, len(places) - 1)]
            if not any(self._reaches(a, bench) for a in doers):
                where = f"`{bench}`" if bench is not None else "a bench with agent poses"
                at = st.at[min(k, len(st.at) - 1)].pos if st.at else pos
                self.r.error("no-agent-reaches", f"no agent that may {_do(st.action)} reaches "
                             f"{where} ({{subject}}): {listed(a.name for a in doers)} "
                             f"{'reaches' if len(doers) == 1 else 'reach'} only "
                             f"{listed(b for a in doers for b in dict.fromkeys(a.reaches))}",
                             at, subject=subject,
                             hint=f"do the step at a bench they reach, or add `{bench}` to "
                                  "the `reaches` of one of them" if bench else
                                  "give a bench they reach agent poses")
                return
        if needs == 2:
            self._two_reach(st, doers, places, pos)

    def _two_reach(self, st: ProcessStep, doers: list[Agent], places: list[str | None],
                   pos) -> None:
        """A collaboration needs two agents, one at each role's bench: each bench reached
        by someone is not enough when the one agent reaching both is the only one."""
        first, second = places[0], places[min(1, len(places) - 1)]
        if any(a is not b and self._reaches(a, first) and self._reaches(b, second)
               for a in doers for b in doers):
            return
        reach = sorted({a.name for a in doers
                        if self._reaches(a, first) or self._reaches(a, second)})
        where = listed(dict.fromkeys(b for b in (first, second) if b is not None)) or "its benches"
        self.r.error("no-agent-reaches", f"no two agents that may {_do(st.action)} reach "
                     f"{where} ({{subject}}): only {listed(reach)} {'does' if len(reach) == 1 else 'do'}",
                     pos, subject=str(st),
                     hint="add the bench to the `reaches` of a second agent that does "
                          f"`{st.action}`, or give the step `by` two agents")

    def _places(self, st: ProcessStep, family: str) -> list[str | None]:
        """The bench of each role (None: any bench): a connect's target, else its `at`."""
        if not st.at:
            return [None]
        return [ref.bench if ref.bench in self.s.bench else None for ref in st.at]

    def _reaches(self, a: Agent, bench: str | None) -> bool:
        if not a.reaches:
            return True
        if bench is None:
            return any(self.s.bench[b].agentposes for b in a.reaches if b in self.s.bench)
        return bench in a.reaches


def _held_by(st: ProcessStep, family: str, role: int) -> str | None:
    """What the agent of a step's `role` must hold as it starts, so must have grasped: a
    connect's or a discard's item, a manipulation's tool, a collaborator's tool."""
    if family in ("connect", "discard"):
        return st.item if role == 0 else None
    if family in ("manipulate", "collaborate"):
        tools = list(st.with_)
        tool = tools[min(role, len(tools) - 1)] if tools else NOTHING
        return None if tool == NOTHING else tool
    return None


def _do(kind: str) -> str:
    return f"do `{kind}`"


def _its_does(a: Agent) -> str:
    if a.does:
        return f"it does only {listed(a.does)}"
    return f"it does not {listed(a.does_not)}"
