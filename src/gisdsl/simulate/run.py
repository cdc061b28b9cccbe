"""One simulated run: plan, execute, re-plan from the state reached, until done.

`simulate_run(site, ...)` (a checked `Site`, as every stage after `check` takes) is the
whole loop for one run from one seed. The planner is called exactly
as `gisdsl plan` calls it (`planners.task.run_task`: the same isolation, deadline, clock and
VAL check) on the PDDL form of that planner (`planners.forms.compile_for`: partial joins,
whole-number time scale; the scale is undone in the plan, so a trace is in site time units).
The first problem is the site's main problem, or a situation (`scene`, `done`, `goal` as
`emit.pddl.compile_problem` takes them). The plan is executed by `dispatch`; when an action
fails (or the plan blocks), the quiescent state reached becomes a situational problem
(`replan.state_problem`) and the same planner is called again under the same deadline,
from the simulated time the floor became quiet (by default planning takes no simulated
time: the planner's seconds are recorded beside it; `plan_time` charges them, or a fixed
cost). That is the blocking mode; with `replan=SMOOTH` the loop is `smooth_run`'s, where a
failure stops only what depends on it. With `horizon` (an n_ps), a re-plan asks for the
next n_ps goal steps only, and the run calls the planner again when they are done.

A run ends `completed` when every goal step is done; `unsolvable`, `timeout` or
`planner-error` when a call gives no valid plan; `max-replans` when a re-plan is needed
after `max_replans` of them; `stuck` when a plan executed nothing at all and the goal is
not reached (a re-plan would repeat it).

All randomness is one `random.Random(seed)` per run, drawn in plan order (`failures`), and
the planner's own seed is fixed: the same seed gives the same trace (`Trace.as_json` with
`timings=False` byte for byte; a planner that does not honour its seed aside). Inputs are
plain picklable values, so a campaign runs `simulate_run` in a process pool or on Dask;
`prepare` (the compile and the reading of the PDDL) is cached per process, so the runs of
one problem with other seeds pay for it once. A plan step the simulator cannot model
(`ground.NotSimulable`: an action the domain lacks, a numeric or quantified condition of a
hand-written domain) raises: that is no planner failure but a domain outside the GPP.
"""

from __future__ import annotations

import random
from typing import Callable, Iterable, Sequence

import attrs

from gisdsl.emit.document import Problem
from gisdsl.emit.reader import read_problem
from gisdsl.emit.scene import Scene
from gisdsl.check.site import Site, require_site
from gisdsl.model import Execution, Scenario
from gisdsl.order.plan_order import plan_order, shared_names
from gisdsl.planners.floor import roles_of
from gisdsl.planners.plans import PlanAction
from gisdsl.planners.results import SolveResult, Status
from gisdsl.simulate.dispatch import Outcome, dispatch
from gisdsl.simulate.failures import draws, overrun_draw
from gisdsl.simulate.ground import Grounder
from gisdsl.simulate.replan import goal_steps, process_order, remaining_goal, state_problem
from gisdsl.simulate.state import State
from gisdsl.simulate.trace import PlanCall, Trace

StepKey = tuple[str, str]

BLOCKING, SMOOTH = "blocking", "smooth"  # --replan
REPLAN_MODES = (BLOCKING, SMOOTH)
FLOOR_TIME = "floor"  # --plan-time floor: the planner's seconds pass on the floor clock

# how a call that gave no valid plan ends the run
_END_OF = {Status.UNSOLVABLE: "unsolvable", Status.TIMEOUT: "timeout"}


@attrs.frozen(eq=False)
class Prepared:
    """What every run of one problem shares: the planner's PDDL form of the site, the first
    problem read, the domain's ground actions (cached across runs), the process order."""

    domain_text: str
    problem_text: str
    time_scale: int | None
    first_problem: Problem
    grounder: Grounder
    targets: tuple[StepKey, ...]
    order: tuple[StepKey, ...]
    shared: frozenset[str]
    # a composite planner's (the portfolio's): the site's domain in its members' forms
    domains: tuple = ()


_PREPARED: dict[tuple, Prepared] = {}
_PREPARED_MAX = 16


def prepare(site: Site, planner: str, time_scale: int | None = None, scene: Scene | None = None,
            done: Iterable[StepKey] = frozenset(),
            goal: Iterable[StepKey] | None = None, published: bool = False) -> Prepared:
    """Compile and read once per problem and planner in a process; runs of other seeds
    reuse it. Keyed by value (the scenario and its kinds), not by the `Site` object: a
    worker unpickles a new `Site` for every task of one site."""
    done = frozenset(done)
    goal = None if goal is None else frozenset(goal)
    key = (site.scenario, tuple(sorted(site.kinds.items())), planner, time_scale, scene,
           done, goal, published)
    hit = _PREPARED.get(key)
    if hit is None:
        if len(_PREPARED) >= _PREPARED_MAX:
            del _PREPARED[next(iter(_PREPARED))]  # the oldest
        hit = _PREPARED[key] = _prepare(site, planner, time_scale, scene, done, goal, published)
    return hit


def _prepare(site: Site, planner: str, time_scale: int | None, scene: Scene | None,
             done: frozenset[StepKey], goal: frozenset[StepKey] | None,
             published: bool = False) -> Prepared:
    from gisdsl.planners.forms import compile_for, task_domains
    from gisdsl.planners.interface import Capabilities
    from gisdsl.planners.registry import UnknownPlanner, get_backend

    scenario = site.scenario
    try:
        backend = get_backend(planner)
        capabilities, domains = backend.capabilities, task_domains(site, backend,
                                                                   published=published)
    except UnknownPlanner:
        capabilities, domains = Capabilities(), ()  # run_task says `unavailable`: the end
    compiled = compile_for(site, capabilities, time_scale, scene=scene, done=done, goal=goal,
                           published=published)
    problem_text = compiled.problem
    first_problem = read_problem(problem_text)
    return Prepared(
        compiled.domain, problem_text, compiled.form.time_scale, first_problem,
        Grounder(compiled.model, site.families),
        goal_steps(first_problem), process_order(scenario), shared_names(scenario), domains)


def simulate_run(site: Site, planner: str = "kairos",
                 scene: Scene | None = None, done: Iterable[StepKey] = frozenset(),
                 goal: Iterable[StepKey] | None = None, seed: int = 0, timeout: float = 10.0,
                 clock: str = "wall", max_replans: int = 10, memory_mb: int | None = None,
                 *, execution: Execution | None = None, horizon: int | None = None,
                 planner_seed: int = 1, time_scale: int | None = None,
                 keep_problems: bool = False, first: SolveResult | None = None,
                 published: bool = False, replan: str = BLOCKING,
                 plan_time: str | float | None = None, overrun: float | None = None,
                 dispatcher=None) -> Trace:
    """Simulate one run of a checked site (see the module docstring).

    `execution`: the site's `execution` block by default (None: exact); `horizon`: the n_ps
    of a re-plan's goal (None: every goal step left); `first`: the first call's result when
    planned already (runs of one situation share it); `keep_problems`: keep each call's
    texts in the trace. `replan`: BLOCKING (the floor stops) or SMOOTH (only what depends
    on a failure stops); `plan_time`: a re-plan's cost on the floor clock (None, FLOOR: the
    planner's seconds, or time units); `overrun`: the percentage over its planned duration
    at which an action is cancelled as failed; `dispatcher`: runs each plan in `dispatch`'s
    place when blocking (the plan's behaviour tree on the same floor: `export.replay`)."""
    scenario = require_site(site, "simulate_run").scenario
    if replan not in REPLAN_MODES:
        raise ValueError(f"replan is one of {', '.join(REPLAN_MODES)}, not {replan!r}")
    execution = scenario.execution if execution is None else execution
    prepared = prepare(site, planner, time_scale, scene, done, goal, published)
    caller = PlannerCalls(planner, prepared, seed, timeout, clock, memory_mb, planner_seed,
                     keep_problems, tuple(sorted(site.families.items())), plan_time,
                     roles_of(scenario))
    floor = FloorRun(prepared, random.Random(seed), execution, scenario, overrun,
                 dispatcher or dispatch)
    if replan == SMOOTH:
        from gisdsl.simulate.smooth_run import smooth_run

        return smooth_run(caller, floor, first, horizon, max_replans)
    problem_text = prepared.problem_text
    state = State.from_problem(prepared.first_problem)
    now = 0.0
    executed, calls, failures = [], [], 0

    def finish(reason: str) -> Trace:
        return Trace(reason == "completed", reason, tuple(executed), tuple(calls), failures)

    while True:
        index = len(calls)
        result = first if index == 0 and first is not None else caller.solve(problem_text,
                                                                              index)
        calls.append(caller.record(result, index, now, problem_text))
        plan = result.plan if result.solved else None
        if plan is None:
            return finish(_END_OF.get(result.status, "planner-error"))
        now += caller.cost(calls[-1])
        outcome = floor.execute(state, plan.actions, now, index)
        executed.extend(outcome.executed)
        failures += sum(a.failed for a in outcome.executed)
        now = max(now, outcome.end)
        reason = _end_reason(state, prepared, outcome, replans=index, max_replans=max_replans)
        if reason is not None:
            return finish(reason)
        problem_text = _replan_text(prepared, state, horizon, index + 1, seed, scenario.name,
                                    now)


@attrs.frozen
class PlannerCalls:
    """One run's planner calls: every call (the first plan and each re-plan) is made as
    `gisdsl plan` makes it, under the same limits, and recorded the same way."""

    planner: str
    prepared: Prepared
    seed: int
    timeout: float
    clock: str
    memory_mb: int | None
    planner_seed: int
    keep_problems: bool
    families: tuple[tuple[str, str], ...]  # the site's kinds: every plan is floor-checked
    plan_time: str | float | None = None
    roles: tuple | None = None  # the agents' `does` and `reaches` (planners.floor.roles_of)

    def cost(self, call: PlanCall) -> float:
        """What a re-plan costs on the floor clock (the first plan is made before the floor
        starts): nothing, the planner's seconds (one second one time unit), or a fixed
        number of time units."""
        if call.index == 0 or self.plan_time is None:
            return 0.0
        if self.plan_time == FLOOR_TIME:
            return round(call.planner_seconds, 9)
        return float(self.plan_time)

    def solve(self, problem_text: str, index: int) -> SolveResult:
        """Call the planner through `run_task` (looked up at call time, as bench/simulate.py
        times it there)."""
        from gisdsl.planners import PlanTask, run_task

        task = PlanTask(self.planner, self.prepared.domain_text, problem_text,
                        timeout=self.timeout, seed=self.planner_seed,
                        memory_mb=self.memory_mb, clock=self.clock,
                        time_scale=self.prepared.time_scale, families=self.families,
                        numeric_fluents=self.prepared.grounder.numeric_fluents,
                        domains=self.prepared.domains, roles=self.roles,
                        label=f"seed {self.seed} call {index}")
        return run_task(task)

    def record(self, result: SolveResult, index: int, now: float,
               problem_text: str) -> PlanCall:
        """The call as the trace keeps it; its seconds on the clock the limits use."""
        seconds = result.cpu_time if self.clock == "cpu" and result.cpu_time is not None \
            else result.wall_time
        plan = result.plan if result.solved else None
        keep = self.keep_problems
        return PlanCall(index, now, result.status.value, result.makespan,
                        result.n_actions if result.plan is not None else None, seconds,
                        result.val_ok, result.message, problem_text if keep else None,
                        plan.to_text() if keep and plan is not None else None)


@attrs.frozen
class FloorRun:
    """What a run's plans are executed with: the problem's grounder, the run's one `rng`
    (drawn in plan order as each plan arrives) and the execution model."""

    prepared: Prepared
    rng: random.Random
    execution: Execution | None
    scenario: Scenario
    overrun: float | None = None
    dispatcher: Callable[..., Outcome] = dispatch

    def received(self, actions: Sequence[PlanAction]):
        """A plan as the floor receives it: its ground actions, its order, its draws."""
        ground = [self.prepared.grounder(a) for a in actions]
        drawn = draws(self.rng, ground, self.execution, self.scenario)
        if self.overrun is not None:
            drawn = [overrun_draw(d, self.overrun) for d in drawn]
        return ground, plan_order(actions, ground, self.prepared.shared), drawn

    def execute(self, state: State, actions: Sequence[PlanAction], now: float,
                index: int) -> Outcome:
        """Execute one plan from `state` in the blocking mode: `dispatch` it (or the
        run's dispatcher)."""
        ground, order, drawn = self.received(actions)
        return self.dispatcher(state, actions, ground, order, drawn, now, index)


def _end_reason(state: State, prepared: Prepared, outcome: Outcome, replans: int,
                max_replans: int) -> str | None:
    """Why the run ends after a plan executed, or None when it re-plans."""
    if not remaining_goal(state, prepared.targets, prepared.order):
        return "completed"
    if not outcome.executed:
        return "stuck"
    if replans >= max_replans:
        return "max-replans"
    return None


def _replan_text(prepared: Prepared, state: State, horizon: int | None, number: int,
                 seed: int, site_name: str, now: float) -> str:
    """The PDDL of re-plan `number`: the state reached as the initial state, the goal steps
    left (the next `horizon` of them with a horizon)."""
    from gisdsl.emit.printer import print_problem

    first_problem = prepared.first_problem
    problem = state_problem(
        first_problem, state, remaining_goal(state, prepared.targets, prepared.order, horizon),
        name=f"{first_problem.name}_replan{number}",
        description=(f"re-plan {number} of run seed {seed} of site `{site_name}` "
                     f"at time {now:g}: {len(state.done_steps())} steps done"))
    return print_problem(problem)


__all__ = ["simulate_run", "prepare", "Prepared", "PlannerCalls", "FloorRun", "BLOCKING",
           "SMOOTH", "REPLAN_MODES", "FLOOR_TIME"]
