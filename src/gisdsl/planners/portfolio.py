"""The portfolio: several planners on one problem at once, under one deadline, and the best
valid plan any of them found.

`portfolio` is a planner name like the built-in ones (registered by `builtin`), so `plan`,
`validate` and `simulate` take it; `portfolio:kairos+lpg` names its members, the same way
in every command (`registry.get_backend` reads it; `plan --planners kairos,lpg` is the same
portfolio). A campaign stores and hashes `portfolio` as the members it resolves to here
(`resolved_name`). It is a `Composite`: `run_task` hands it the whole task,
and it runs each member through `run_task` again, in a thread of its own (the planner runs
in its own process group; the thread only watches it), all started together with the
task's timeout. Each member plans on its own form of the PDDL (`forms.member_texts`: the
partial joins from the task's `domains`, the time scale as text), anytime where the
planner can (first-plan mode under `--clock cpu`, which an anytime planner cannot keep),
and each of its improving plans is judged as any run's (VAL and the floor check,
`task.judge_plan`). The best valid plan wins: the shortest makespan, then the one found
first, then the planner's name, so that the same plans always give the same winner. A
member that crashes, runs out of time or is missing is a member result like any other
(`SolveResult.members`); it never ends the portfolio.

`jobs` is the number of cores the members share: fewer than this process may use, and each
member's thread is bound to the first `jobs` of them before it starts its planner (the
planner's processes inherit the binding); None (the default), every core. A campaign runs
`--jobs` portfolios at once and binds none of them: with W runs on C cores each run gets
C / W cores from the scheduler, the share a single planner's run gets there.
"""

from __future__ import annotations

import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Callable, Sequence

import attrs

from gisdsl.planners.interface import Capabilities, Composite
from gisdsl.planners.plans import FoundPlan
from gisdsl.planners.results import SolveResult, Status

PORTFOLIO = "portfolio"

# a portfolio without a valid plan ends as the member that came closest did
_CLOSEST = (Status.SOLVED, Status.IMPOSSIBLE, Status.INVALID, Status.UNSOLVABLE, Status.TIMEOUT,
            Status.MEMORY, Status.ERROR, Status.CRASHED, Status.UNAVAILABLE)


@attrs.frozen
class Candidate:
    """One plan a member found: who, when (seconds since the portfolio started), its
    makespan and actions, and the judges' verdicts (`valid`: VAL and the floor check)."""

    planner: str
    time: float | None
    makespan: float
    n_actions: int
    valid: bool | None
    floor_ok: bool | None

    def as_json(self) -> dict:
        return attrs.asdict(self)


def candidates(result: SolveResult) -> list[Candidate]:
    """Every plan of a result's stream (a portfolio's: every member's), in the order found
    (then by planner); for a single planner, its own improving plans."""
    members = result.members or (result,)
    found = [Candidate(m.planner, f.time, f.makespan, f.n_actions, f.valid, f.floor_ok)
             for m in members for f in m.plans]
    return sorted(found, key=_when)


def improvement_log(result: SolveResult) -> list[Candidate]:
    """The first valid plan, then each valid plan that improved on every one before it."""
    log: list[Candidate] = []
    for c in candidates(result):
        if c.valid is not False and (not log or c.makespan < log[-1].makespan):
            log.append(c)
    return log


def _when(c: Candidate) -> tuple:
    return (c.time if c.time is not None else float("inf"), c.planner)


def default_members(numeric_fluents: bool = False) -> list[str]:
    """Every installed planner that can take the problem: available here, not a composite,
    and planning with numeric fluents when the domain uses them (registration order)."""
    from gisdsl.planners.registry import backends

    return [name for name, b in backends().items()
            if not isinstance(b, Composite) and b.available()[0]
            and (b.capabilities.numeric_fluents or not numeric_fluents)]


def portfolio_name(members: Sequence[str] = ()) -> str:
    """The planner name of a portfolio of these members (`portfolio:kairos+lpg`), or
    `portfolio` for the default one."""
    from gisdsl.planners.registry import MEMBER_SEP, MEMBERS_SEP

    return PORTFOLIO + (MEMBERS_SEP + MEMBER_SEP.join(members) if members else "")


def resolved_name(name: str, numeric_fluents: bool = False) -> str:
    """`portfolio` as the members it runs here (`portfolio:kairos+lpg+aries`, what a
    campaign stores and hashes, so that machines with other planners installed do not
    share a campaign id); any other name as it is."""
    members = default_members(numeric_fluents) if name == PORTFOLIO else ()
    return portfolio_name(members) if members else name


class PortfolioBackend(Composite):
    """Every installed planner (or the members named, or the task's `members`) at once;
    the best valid plan."""

    capabilities = Capabilities(anytime=True, numeric_fluents=True)
    description = ("every installed planner at once, each in its own PDDL form, anytime where "
                   "it can; the best valid plan (portfolio:a+b+c names the members)")
    cpu_clock = True

    def __init__(self, members: Sequence[str] = ()):
        self.members = tuple(members)

    @property
    def name(self) -> str:
        return portfolio_name(self.members)

    @property
    def version(self) -> str:
        from gisdsl import __version__

        return __version__

    def with_members(self, members: Sequence[str]) -> "PortfolioBackend":
        """The portfolio of these single planners, each once, in the order given."""
        from gisdsl.diagnostics import did_you_mean
        from gisdsl.planners.registry import backends

        names = tuple(dict.fromkeys(m.strip() for m in members if m.strip()))
        if not names:
            raise ValueError("name its members after the colon, e.g. portfolio:kairos+lpg")
        known = backends()
        for name in names:
            if name not in known:
                guess = did_you_mean(name, known)
                raise ValueError(f"it has an unknown member `{name}`" + (
                    f" (did you mean `{guess}`?)" if guess else ""))
            if isinstance(known[name], Composite):
                raise ValueError("a portfolio cannot be a member of a portfolio: name single "
                                 "planners")
        return PortfolioBackend(names)

    def available(self) -> tuple[bool, str]:
        from gisdsl.planners.registry import backends

        known = backends()
        for name in self.members:  # named ones must each be here (the default ones are)
            ok, reason = known[name].available()
            if not ok:
                return False, f"its member {name} is not available: {reason}"
        members = self.members or default_members()
        if not members:
            return False, "no planner is available to run in it"
        return True, "members: " + ", ".join(members)

    def member_capabilities(self, names: Sequence[str] = ()) -> dict[str, Capabilities]:
        """The capabilities of the members named (default: its own, or every available
        planner), for `forms.member_domains`; unknown names are left to `run` to report."""
        from gisdsl.planners.registry import backends

        known = backends()
        return {n: known[n].capabilities
                for n in (names or self.members or default_members()) if n in known}

    def run(self, task, run_member: Callable) -> SolveResult:
        from gisdsl.planners.task import uses_numeric_fluents

        names = (task.members or self.members
                 or tuple(default_members(uses_numeric_fluents(task.domain))))
        name = portfolio_name(task.members) if task.members else self.name
        if not names:
            return SolveResult(planner=name, status=Status.UNAVAILABLE,
                               message="no planner is available to run in the portfolio",
                               seed=task.seed, timeout=task.timeout, clock=task.clock)
        tasks = [_member_task(task, member) for member in names]
        _warm_up(tasks)
        started = time.monotonic()
        results = _run_members(tasks, run_member, task.jobs, started)
        return combined(task, results, time.monotonic() - started, name)


def _member_task(task, name: str):
    """The member's task (its form of the texts), or the result that stands for it when it
    cannot have one (an unknown planner, texts that no scale makes whole)."""
    from gisdsl.planners.forms import Form, member_texts
    from gisdsl.planners.registry import UnknownPlanner, get_backend

    base = dict(planner=name, seed=task.seed, timeout=task.timeout, clock=task.clock)
    try:
        backend = get_backend(name)
    except UnknownPlanner as exc:
        return SolveResult(status=Status.UNAVAILABLE, message=str(exc), **base)
    if isinstance(backend, Composite):
        return SolveResult(status=Status.ERROR, message=f"{name} is a portfolio itself: "
                           "name single planners as its members", **base)
    try:
        pddl, note = member_texts(backend.capabilities, task.domain, task.problem,
                                  {Form(*form): text for form, text in task.domains},
                                  task.time_scale)
    except ValueError as exc:
        return SolveResult(status=Status.ERROR, message=f"cannot put the PDDL in {name}'s "
                           f"form: {exc}", **base)
    return attrs.evolve(task, planner=name, members=(), domains=(), jobs=None,
                        anytime=task.clock != "cpu", domain=pddl.domain, problem=pddl.problem,
                        scaled_domain=None, scaled_problem=None,
                        time_scale=pddl.form.time_scale,
                        label=f"{task.label} {name}".strip() + (f" ({note})" if note else ""))


def _warm_up(tasks: list) -> None:
    """Each member's one-off work (Aries imports unified-planning: seconds on a loaded
    machine) before the portfolio's clock starts, as a single run does it before its own."""
    from gisdsl.planners.interface import ProcessBackend
    from gisdsl.planners.registry import get_backend

    for task in tasks:
        if isinstance(task, SolveResult):
            continue
        backend = get_backend(task.planner)
        if isinstance(backend, ProcessBackend) and backend.available()[0]:
            try:
                backend.warm_up()
            except Exception:  # noqa: BLE001 - a broken conversion shows up when it runs
                pass


def _cores(jobs: int | None) -> list[int] | None:
    """The cores the members are bound to: the first `jobs` this process may use, or None
    when `jobs` leaves none out."""
    try:
        allowed = sorted(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux: no binding
        return None
    if jobs is None or jobs >= len(allowed):
        return None
    return allowed[:max(1, jobs)]


def _run_members(tasks: list, run_member: Callable, jobs: int | None,
                 started: float) -> list[SolveResult]:
    """Every member's result, its plans timed on the portfolio's clock; all started at once.
    Interrupted (Ctrl-C, or a campaign worker's SIGTERM), it kills every member's planner
    at once (`isolate.stop_runs`: the signal reaches only this thread) before it passes the
    interruption on, instead of waiting for them until the deadline."""
    from gisdsl.planners.isolate import release, stop_runs

    cores = _cores(jobs)
    watching: set[int] = set()  # the threads of the members started
    lock = threading.Lock()
    stopping = False

    def one(task) -> SolveResult:
        if isinstance(task, SolveResult):
            return task
        with lock:
            if stopping:
                return SolveResult(planner=task.planner, status=Status.ERROR,
                                   message="interrupted before it started", seed=task.seed,
                                   timeout=task.timeout, clock=task.clock)
            watching.add(threading.get_ident())
        if cores is not None:
            os.sched_setaffinity(0, cores)  # this thread; its planner inherits it
        offset = time.monotonic() - started
        try:
            result = run_member(task)
        except Exception as exc:  # noqa: BLE001 - one member never ends the portfolio
            return SolveResult(planner=task.planner, status=Status.CRASHED,
                               message=f"{type(exc).__name__}: {exc}", seed=task.seed,
                               timeout=task.timeout, clock=task.clock)
        return _shifted(result, offset)

    pool = ThreadPoolExecutor(max_workers=len(tasks), thread_name_prefix="gisdsl-portfolio")
    try:
        futures = [pool.submit(one, task) for task in tasks]
        return [f.result() for f in futures]
    except BaseException:
        with lock:
            stopping = True
        stop_runs(watching)
        raise
    finally:
        pool.shutdown(wait=True)
        release(watching)


def _shifted(result: SolveResult, offset: float) -> SolveResult:
    """A member's result with the times of its plans on the portfolio's clock."""
    plans = tuple(f if f.time is None else attrs.evolve(f, time=f.time + offset)
                  for f in result.plans)
    return attrs.evolve(result, plans=plans)


def _found_at(member: SolveResult) -> float | None:
    """When the member found the plan it counts (the first of its stream that is it)."""
    return next((f.time for f in member.plans if f.plan == member.plan), None)


def winner(results: Sequence[SolveResult]) -> SolveResult | None:
    """The member whose plan counts: the shortest valid makespan, then the earliest, then
    the planner's name (None: no member has a valid plan)."""
    solved = [r for r in results if r.solved and r.plan is not None]
    if not solved:
        return None

    def key(r: SolveResult) -> tuple:
        found = _found_at(r)
        return (round(r.makespan, 6), found if found is not None else float("inf"), r.planner)

    return min(solved, key=key)


def combined(task, results: Sequence[SolveResult], wall_time: float,
             name: str = PORTFOLIO) -> SolveResult:
    """The portfolio's result (its planner `name`) from its members' (see the module
    docstring)."""
    best = winner(results)
    if best is None:
        closest = min(results, key=lambda r: _CLOSEST.index(r.status))
        chosen, status = closest, closest.status
    else:
        chosen, status = best, Status.SOLVED
    log = [_found_of(results, c)
           for c in improvement_log(SolveResult(PORTFOLIO, Status.SOLVED, members=results))]
    cpu = [r.cpu_time for r in results if r.cpu_time is not None]
    keep = chosen if chosen.plan is not None else None
    return SolveResult(
        planner=name, status=status, plan=keep.plan if keep else None, plans=tuple(log),
        wall_time=wall_time, cpu_time=sum(cpu) if cpu else None,
        anytime=any(r.anytime for r in results), val_ok=keep.val_ok if keep else None,
        val_reason=keep.val_reason if keep else None,
        validator=keep.validator if keep else None, floor_ok=keep.floor_ok if keep else None,
        floor_reason=keep.floor_reason if keep else None,
        message=_message(best, results), seed=task.seed, timeout=task.timeout,
        clock=task.clock, memory_mb=task.memory_mb, members=tuple(results),
        version=PortfolioBackend().version)


def _found_of(results: Sequence[SolveResult], c: Candidate) -> FoundPlan:
    """The member's own plan of a candidate, with every verdict (VAL's, the floor check's)."""
    member = next(r for r in results if r.planner == c.planner)
    return next(f for f in member.plans if f.time == c.time and f.makespan == c.makespan)


def _message(best: SolveResult | None, results: Sequence[SolveResult]) -> str:
    """Who found the plan that counts and when, then how every other member ended."""
    others = [f"{r.planner} {r.status.value}" + (f" ({_short(r.message)})" if r.message
                                                  and not r.solved else "")
              for r in results if r is not best]
    if best is None:
        head = f"no valid plan from {len(results)} planner{'s' if len(results) != 1 else ''}"
    else:
        found = _found_at(best)
        head = f"{best.planner} found the best plan" + (
            f" at {found:.2f} s" if found is not None else "")
    return "; ".join([head, *others])


def _short(message: str, chars: int = 120) -> str:
    line = message.splitlines()[0] if message else ""
    return line if len(line) <= chars else line[:chars - 1] + "…"


__all__ = ["PORTFOLIO", "PortfolioBackend", "portfolio_name", "resolved_name", "Candidate", "candidates", "improvement_log",
           "default_members", "winner", "combined"]
