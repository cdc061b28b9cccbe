"""The cause of each goal step that relaxed reachability never reaches, in the site's words.

A step is done by the action of its kind; the first condition of that action that never
holds (in `blocking`'s reading order) is what the step "needs". Why that never holds is
found the same way one level down: the actions that could make it true, each stopped at its
own first condition, the one that got furthest named ("no one ever takes item1: taking it
needs robot1 at pallet1; its one agent pose is taken by agv2, which never moves"). A step
whose parents are never done waits for them, and the parents carry the cause.
"""

from __future__ import annotations

import attrs

from gisdsl.check.site import Site
from gisdsl.explain.blocking import AGENTS, STATIC, Blocked, Statics, best, block, rank
from gisdsl.explain.relaxed import Fact, Reachability, unify
from gisdsl.explain.words import Words, plural

DEPTH = 2  # how many levels of "because" a cause goes down
PROJECTIONS = 8  # the distinct groundings of a condition a level down looks at

# how a level down names the action that could have made a condition true
_DOING = {"grasp": "taking {thing}", "release": "putting {thing} down",
          "release_tool": "putting {thing} down", "navigate": "moving {agent} there",
          "fetch": "fetching {item}", "connect": "connecting {item}",
          "discard": "discarding {item}"}


@attrs.frozen
class StepCause:
    """Why one goal step can never be done. `waits_for`: its parents that can never be done
    (then they carry the cause); else `needs`, the first condition that never holds, and
    `because`, why. `condition` is that condition in PDDL, with the objects known."""

    step: str
    action: str
    needs: str
    because: str
    waits_for: tuple[str, ...] = ()
    condition: str = ""

    @property
    def message(self) -> str:
        if self.waits_for:
            return (f"{self.step} waits for {' and '.join(self.waits_for)}, which can never "
                    f"be done")
        return f"{self.step} needs {self.needs}" + (f"; {self.because}" if self.because else "")

    def as_json(self) -> dict:
        return {"step": self.step, "action": self.action, "message": self.message,
                "waits_for": list(self.waits_for), "needs": self.needs,
                "because": self.because, "condition": self.condition}


class Causes:
    def __init__(self, site: Site, reach: Reachability):
        self.site = site
        self.reach = reach
        self.statics = Statics(reach)
        self.words = Words(site.scenario)

    # ---- a goal step ----------------------------------------------------------------------

    def of_step(self, key: tuple[str, str]) -> StepCause:
        scenario = self.site.scenario
        step = scenario.step[key]
        text = f"{key[0]}.{key[1]}"
        kind = self.site.kind_of(step).name
        goal = ("process_step_done", *key)
        blocked = self._blocked_achievers(goal, prefer=kind)
        if blocked is None:
            return StepCause(text, kind, "an action that does it",
                             "no action of the domain marks it done")
        if blocked.condition is not None and blocked.condition[0] == "process_step_todo":
            waiting = tuple(f"{i}.{s}" for i, s in step.parent_keys
                            if not self.reach.holds(("process_step_done", i, s)))
            if waiting:
                return StepCause(text, blocked.schema.name, "its parent steps done", "",
                                 waiting, self._text(blocked))
        needs, because = self.describe(blocked, 0)
        return StepCause(text, blocked.schema.name, needs, because, (), self._text(blocked))

    def _blocked_achievers(self, fact: Fact, prefer: str | None = None) -> Blocked | None:
        """Each action that adds `fact`, stopped at its first condition that never holds;
        the one of the step's own kind when there is one, else the one that got furthest."""
        found = []
        for schema in self.reach.schemas:
            for add in schema.adds:
                binding = unify(add, fact, {})
                if binding is not None and all(
                        self.reach.types.is_a(v, schema.type_of(k)) for k, v in binding.items()):
                    found.append(block(self.statics, schema, binding))
        own = [b for b in found if b.schema.name == prefer]
        return best(own or found)

    # ---- a condition in words ----------------------------------------------------------------

    def describe(self, blocked: Blocked, depth: int) -> tuple[str, str]:
        """(what the action needs, why it never holds) for the condition it stopped at."""
        cond, schema = blocked.condition, blocked.schema
        if cond is None:
            return ("nothing the relaxation cannot give",
                    "its arguments are of no object of the right type")
        kind = rank(self.statics, schema, cond)
        values = {a: blocked.values(a) for a in cond[1:] if a.startswith("?")}
        if cond[0] == "process_step_todo":
            return self._todo(blocked, values)
        if cond[0] == "thing_moveable":
            thing = self._one(cond[1], values)
            why = self.words.thing_fixed_why(thing) or f"`{thing}` is connected to an assembly"
            return f"{thing} to be moveable", why
        if kind == STATIC:
            return self._static(blocked, cond, values)
        if kind == AGENTS and cond[0] == "at":
            return self._agent_at(blocked, cond, values)
        if cond[0] == "at" and len(cond) == 3:
            return self._thing_at(blocked, cond, values, depth)
        return self._fact_words(cond, values), self._deeper(blocked, cond, values, depth)

    def _todo(self, blocked: Blocked, values: dict) -> tuple[str, str]:
        cond = blocked.condition
        item, step = self._one(cond[1], values), self._one(cond[2], values)
        key = (item, step)
        parents = self.site.scenario.step[key].parent_keys if key in self.site.scenario.step else ()
        waiting = [f"{i}.{s}" for i, s in parents
                   if not self.reach.holds(("process_step_done", i, s))]
        if waiting:
            return (f"{item}.{step} done", f"it waits for {' and '.join(waiting)}, which can "
                    "never be done")
        return f"{item}.{step} done", f"{item}.{step} is never ready to do"

    def _static(self, blocked: Blocked, cond: Fact, values: dict) -> tuple[str, str]:
        # the roles' facts (issue 18, check/alternatives.py), in the words of `reaches` and `does`
        if cond[0] == "may_reach":
            who, poses = self._one(cond[1], values), values.get(cond[2]) or [cond[2]]
            bench = self.words.benches(poses)
            return (f"{who} at {bench}",
                    self._out_of_reach(who, poses) or f"{who} does not reach {bench}")
        if cond[0] == "may_do_step":
            step = f"{self._one(cond[2], values)}.{self._one(cond[3], values)}"
            return (f"an agent allowed to do {step}",
                    "its `by` and the agents' `does` leave no agent that may")
        if cond[0] in _MAY:
            who = self._one(cond[1], values)
            return f"{who} allowed to {_MAY[cond[0]]}", f"the `does` of {who} leaves it out"
        if cond[0].startswith("process_step_"):
            return ("an agent allowed to do it there",
                    f"the problem configures no agent for it (no `{cond[0]}` fact matches)")
        return self._fact_words(cond, values), "which the problem never states"

    def _agent_at(self, blocked: Blocked, cond: Fact, values: dict) -> tuple[str, str]:
        agents = values.get(cond[1], []) if cond[1].startswith("?") else [cond[1]]
        poses = values.get(cond[2], []) if cond[2].startswith("?") else [cond[2]]
        if not poses:
            poses = list(self.site.scenario.agentpose_names)
        who = self.words.words(agents) if agents else "an agent"
        holding = self._holding(blocked)
        if holding and agents:
            who += f" (who can hold {holding})"
        elif holding:
            who = f"an agent holding {holding}"
        return f"{who} at {self.words.benches(poses)}", self._pose_story(poses, agents)

    def _holding(self, blocked: Blocked) -> str:
        """What the action's agent must hold, from the conditions that held before."""
        held = []
        for cond in blocked.held:
            if cond[0] == "at" and len(cond) == 3 and cond[2].startswith("?"):
                hands = blocked.values(cond[2])
                if hands and all(self.words.is_hand(h) for h in hands):
                    held += [t for t in blocked.values(cond[1]) if t != "nothing"] \
                        if cond[1].startswith("?") else [cond[1]]
        return self.words.words(held, "and")

    def _pose_story(self, poses: list[str], agents: list[str]) -> str:
        """Why none of `agents` (any agent, if empty) ever stands on one of `poses`."""
        holds, words = self.reach.holds, self.words
        occupant = {f[2]: f[1] for f in self.reach.init
                    if f[0] == "at" and len(f) == 3 and words.is_agent(f[1])}
        stuck = [p for p in poses if not holds(("free", p)) and p in occupant]
        bench = words.benches(poses)
        if stuck and len(stuck) == len(poses):
            who = [occupant[p] for p in stuck]
            if len(poses) == 1:
                return f"its one agent pose is taken by {who[0]}, which never moves"
            return (f"its {plural(len(poses), 'agent pose')} are taken by "
                    f"{words.words(who, 'and')}, which never move")
        if not agents:
            return f"no agent ever gets to {bench}"
        reasons = []
        for a in agents:
            start = next((p for p, o in occupant.items() if o == a), None)
            if start is not None and not holds(("free", start)):
                reasons.append(f"{a} never moves from {words.word(start)}")
            elif out_of_reach := self._out_of_reach(a, poses):
                reasons.append(out_of_reach)
        if reasons:
            return "; ".join(reasons)
        return f"{words.words(agents, 'nor')} never gets there"

    def _out_of_reach(self, agent: str, poses: list[str]) -> str | None:
        """Why `agent` never stands on one of `poses` when its `reaches` says so (issue 18)."""
        a = self.site.scenario.agent.get(agent)
        benches = list(dict.fromkeys(self.words.bench_of.get(p, p) for p in poses))
        if a is None or not a.reaches or any(a.reaches_bench(b) for b in benches):
            return None
        return (f"{agent} reaches only {self.words.words(a.reaches, 'and')}, not "
                f"{self.words.words(benches)}")

    def _thing_at(self, blocked: Blocked, cond: Fact, values: dict, depth: int) -> tuple[str, str]:
        things = values.get(cond[1], []) if cond[1].startswith("?") else [cond[1]]
        places = values.get(cond[2], []) if cond[2].startswith("?") else [cond[2]]
        what = self.words.words(things) or "a thing"
        if places and all(self.words.is_hand(p) for p in places):
            owners = [self.words.agent_of_hand[p] for p in places]
            needs = f"{what} in the hand of {self.words.words(owners)}"
        elif places:
            needs = f"{what} on {self.words.words(places)}"
        else:
            needs = f"{what} somewhere"
        nowhere = [t for t in things if not self._placed(t)]
        if nowhere and len(nowhere) == len(things):
            return (needs,
                    f"{self.words.words(nowhere, 'and')} {'is' if len(nowhere) == 1 else 'are'} "
                    "in no pose (no `stored`, no `at`) and nothing ever puts "
                    f"{'it' if len(nowhere) == 1 else 'them'} anywhere")
        if len(things) == 1 and places and not all(self.words.is_hand(p) for p in places):
            elsewhere = self._elsewhere(things[0], places)
            if elsewhere.endswith("has none)"):
                return f"{what} on a thing pose that an agent pose reaches", elsewhere
            if elsewhere:
                return needs, elsewhere
        return needs, self._deeper(blocked, cond, values, depth)

    def _elsewhere(self, thing: str, places: list[str]) -> str:
        """`item1 is only ever on shelf1.itempose1, which no agent pose reaches`: where a
        thing ever is, when that is none of the places wanted."""
        ever = [f[2] for f in self.reach.facts.by_arg.get(("at", 0, thing), ())]
        if not ever or set(ever) & set(places):
            return ""
        reached = {f[1] for f in self.reach.init if f[0] == "at" and len(f) == 3
                   and self.words.is_agentpose(f[2])}
        text = f"{thing} is only ever {self._on(ever)}"
        lonely = [p for p in ever if not self.words.is_hand(p) and p not in reached]
        if lonely:
            text += f", which no agent pose reaches (`{self.words.benches(lonely)}` has none)"
        return text

    def _on(self, places: list[str]) -> str:
        hands = [p for p in places if self.words.is_hand(p)]
        poses = [p for p in places if not self.words.is_hand(p)]
        parts = ([f"on {self.words.words(poses)}"] if poses else []) + (
            [f"in the hand of {self.words.words([self.words.agent_of_hand[h] for h in hands])}"]
            if hands else [])
        return " or ".join(parts)

    def _placed(self, thing: str) -> bool:
        """Whether a thing is ever anywhere (on a pose, in a hand): relaxed, once there,
        always there."""
        return bool(self.reach.facts.by_arg.get(("at", 0, thing)))

    def _deeper(self, blocked: Blocked, cond: Fact, values: dict, depth: int) -> str:
        """Why the condition never holds: the actions that could make it true, each stopped
        at its own first condition; the one that got furthest, in words."""
        if depth + 1 >= DEPTH:
            return ""
        found = []
        projections = list(dict.fromkeys(
            tuple(b.get(a, a) if a.startswith("?") else a for a in cond[1:])
            for b in blocked.before))[:PROJECTIONS]
        for args in projections:
            fact = (cond[0], *args)
            for schema, add in self.statics.achievers(blocked.schema, cond):
                binding = _unify_partial(add, fact)
                if binding is not None and all(self.reach.types.is_a(v, schema.type_of(k))
                                               for k, v in binding.items()):
                    found.append(block(self.statics, schema, binding))
        chosen = best(found)
        if chosen is None:
            return "nothing ever makes it so"
        needs, because = self.describe(chosen, depth + 1)
        doing = self._doing(chosen)
        return f"{doing} needs {needs}" + (f", and {because}" if because else "")

    def _doing(self, blocked: Blocked) -> str:
        name = blocked.schema.name
        family = self.site.families.get(name, name)
        template = _DOING.get(family)
        if template is None:
            return f"`{name}`"
        fill = {}
        for role in ("thing", "agent", "item"):
            var = f"?{role}"
            fill[role] = self.words.words(blocked.values(var)) if var in blocked.schema.parameters \
                else role
        return template.format(**fill)

    # ---- small helpers ------------------------------------------------------------------------

    def _one(self, arg: str, values: dict) -> str:
        if not arg.startswith("?"):
            return arg
        found = values.get(arg) or [arg]
        return found[0]

    def _fact_words(self, cond: Fact, values: dict) -> str:
        args = []
        for a in cond[1:]:
            found = values.get(a) if a.startswith("?") else [a]
            args.append(self.words.words(found) if found else "any")
        return f"({cond[0]} {' '.join(args)})"

    def _text(self, blocked: Blocked) -> str:
        if blocked.condition is None:
            return ""
        values = {a: blocked.values(a) for a in blocked.condition[1:] if a.startswith("?")}
        args = [(v[0] if len(v) == 1 else a) if (v := values.get(a)) else a
                for a in blocked.condition[1:]]
        return f"({blocked.condition[0]} {' '.join(args)})"


# the roles' static facts (check/alternatives.py) of an action an agent's `does` may leave out
_MAY = {"may_navigate": "navigate", "may_grasp": "grasp", "may_release": "release"}


def _unify_partial(add: Fact, fact: Fact) -> dict | None:
    """Bind the add pattern's variables to the ground arguments of `fact` (a `?` argument
    of `fact` matches anything)."""
    if add[0] != fact[0] or len(add) != len(fact):
        return None
    binding: dict = {}
    for a, f in zip(add[1:], fact[1:]):
        if f.startswith("?"):
            continue
        if a.startswith("?"):
            if binding.setdefault(a, f) != f:
                return None
        elif a != f:
            return None
    return binding
