"""The planner interface: what a backend is and can do, and the base of the ones that run
a program.

A backend is what `PlannerBackend` says: a name, capabilities, a version, `available()`
and `solve(domain_path, problem_path, timeout, seed, workdir)`; a registered object that
lacks a member is refused when it registers (`registry`), so callers never guard. The
built-in ones (kairos, lpg, aries, ..., external commands) register through the
`gisdsl_planner_backends` hook like any plugin (see `gisdsl.plugins`).
"""

from __future__ import annotations

import abc
import contextlib
import contextvars
import os
import time
from pathlib import Path
from typing import Iterator, Protocol, Sequence, runtime_checkable

import attrs

from gisdsl.planners.isolate import Finished, cpu_backstop, grace_for, run_isolated
from gisdsl.planners.plans import FoundPlan
from gisdsl.planners.results import Reading, SolveResult, Status
from gisdsl.planners.stream import STDOUT, PlanFiles, PlanStream, Stdout


@attrs.frozen
class Capabilities:
    """What a backend can plan with. `whole_durations`: takes only whole-number durations,
    so it gets the time-scaled PDDL. `anytime`: can keep improving its plan until the time
    limit. `numeric_fluents`: plans with numeric fluents (distance-based travel).
    `max_arguments`: the widest predicate it reads; a backend with a limit gets the PDDL
    compiled with partial joins (`--max-join`, see `max_join`)."""

    whole_durations: bool = False
    anytime: bool = False
    numeric_fluents: bool = False
    max_arguments: int | None = None

    @property
    def max_join(self) -> int | None:
        """The most parents one activation rule may join: its predicate has 2K + 2 arguments."""
        if self.max_arguments is None:
            return None
        return max(2, (self.max_arguments - 2) // 2)

    def as_json(self) -> dict:
        return attrs.asdict(self)



@runtime_checkable
class PlannerBackend(Protocol):
    """What gisdsl asks of a planner backend (`Backend` has all of it)."""

    name: str
    capabilities: Capabilities
    description: str
    cpu_clock: bool  # can limit the CPU time of its process tree (--clock cpu)

    @property
    def version(self) -> str: ...

    def available(self) -> tuple[bool, str]: ...

    def solve(self, domain_path: str | os.PathLike, problem_path: str | os.PathLike,
              timeout: float, seed: int, workdir: str | os.PathLike, *,
              anytime: bool = False, memory_mb: int | None = None) -> SolveResult: ...

    def describe(self) -> dict: ...


def protocol_members(protocol: type) -> tuple[str, ...]:
    """The attributes and methods a protocol class declares (what an object must have)."""
    declared = [*protocol.__annotations__,
                *(n for n, v in vars(protocol).items()
                  if not n.startswith("_") and (callable(v) or isinstance(v, property)))]
    return tuple(dict.fromkeys(declared))


class Backend(abc.ABC):
    """A planner gisdsl can run. Subclass it (or `ProcessBackend` for a program) and
    register an instance from a plugin's `gisdsl_planner_backends(register)` hook."""

    name: str = ""
    capabilities: Capabilities = Capabilities()
    description: str = ""
    cpu_clock: bool = False  # can limit the CPU time of its process tree (--clock cpu)

    @property
    def version(self) -> str:
        return "?"

    def available(self) -> tuple[bool, str]:
        """(True, where it is) or (False, why not)."""
        return True, "built in"

    @abc.abstractmethod
    def solve(self, domain_path: str | os.PathLike, problem_path: str | os.PathLike,
              timeout: float, seed: int, workdir: str | os.PathLike, *,
              anytime: bool = False, memory_mb: int | None = None) -> SolveResult:
        """Plan for the files; never hang past `timeout` plus a little grace. The plan is in
        the units of the files given (run_task scales it back and validates it). A backend
        with `cpu_clock = True` reads `current_clock()`: under "cpu" the timeout is CPU
        time of its process tree (see ProcessBackend.solve)."""

    def describe(self) -> dict:
        ok, reason = self.available()
        return {"name": self.name, "available": ok, "reason": reason,
                "version": self.version if ok else None, "description": self.description,
                "capabilities": self.capabilities.as_json()}

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name}>"



MEMORY_PATTERNS = ("std::bad_alloc", "MemoryError", "out of memory", "Cannot allocate memory",
                   "memory exhausted", "memory allocation failed", "out of dynamic memory",
                   "memory allocation of", "failed to spawn thread")
# the last three: LPG's flex scanner, Rust (Aries) under an address-space limit


def limit_message(run: Finished, timeout: float) -> str:
    """Why the hard limit stopped a run, with the clock that did it."""
    cpu = f"{run.cpu_time:.1f} s" if run.cpu_time is not None else "unknown"
    if run.stopped_by == "cpu":
        return (f"CPU limit reached: {cpu} of CPU time, {timeout:g} s allowed "
                f"(wall {run.wall_time:.1f} s)")
    if run.stopped_by == "backstop":
        return (f"killed at the wall-clock backstop of the CPU limit ({run.wall_time:.1f} s "
                f"of wall time, {cpu} of CPU time of {timeout:g} s allowed)")
    return f"killed at the hard limit ({timeout:g} s + grace, wall {run.wall_time:.1f} s, CPU {cpu})"


def common_reading(run: Finished, timeout: float) -> Reading | None:
    """What any process-based backend says the same way: the hard limit, signals, memory."""
    text = run.stdout[-20000:] + run.stderr[-20000:]
    if run.killed_at_limit:
        return Reading(Status.TIMEOUT, message=limit_message(run, timeout))
    if any(p in text for p in MEMORY_PATTERNS):
        return Reading(Status.MEMORY, message="ran out of memory")
    if run.signal is not None:
        import signal as _signal

        try:
            name = _signal.Signals(run.signal).name
        except ValueError:
            name = str(run.signal)
        return Reading(Status.CRASHED, message=f"killed by signal {name}"
                       + (" (the out-of-memory killer?)" if name == "SIGKILL" else ""))
    return None


# what ended a run that still keeps the best plan it had fully printed by then: a limit
_KEEPS_ITS_PLAN = {Status.TIMEOUT: "the deadline came", Status.MEMORY: "it ran out of memory"}


def kept_plans(reading: Reading, run: Finished, anytime: bool) -> Reading:
    """The one anytime rule: a run ended by the deadline (its own limit or gisdsl's kill) or
    by running out of memory keeps the best plan its stream had fully read by then; in
    first-plan mode that is its first plan, printed within the deadline. A reading without
    plans whose planner printed a plan line that cannot be read says so."""
    plans = run.plans or ()
    if reading.status in _KEEPS_ITS_PLAN and plans:
        what = "the best plan" if anytime else "the plan it printed"
        return Reading(Status.SOLVED, plans, f"{what} when {_KEEPS_ITS_PLAN[reading.status]}")
    if not reading.plans and reading.status in (Status.ERROR, Status.CRASHED) \
            and run.unreadable and not plans:
        return Reading(Status.ERROR, message=f"unreadable plan: {run.unreadable}")
    return reading


_clock: contextvars.ContextVar[str] = contextvars.ContextVar("gisdsl_clock", default="wall")


@contextlib.contextmanager
def solving_under(clock: str) -> Iterator[None]:
    """Within: `current_clock()` is `clock` (run_task sets it around a solve)."""
    token = _clock.set(clock)
    try:
        yield
    finally:
        _clock.reset(token)


def current_clock() -> str:
    """The clock the running solve is limited by: "wall" (the default) or "cpu"."""
    return _clock.get()


class ProcessBackend(Backend):
    """A backend that runs one program: `command()` builds the argument list,
    `plan_source()` says where its plans appear, `interpret()` reads the finished process.
    Isolation, the hard limit, the plan stream and the result come from here, the same for
    every backend (none overrides `solve`): `warm_up`, `limit_message` and `explain` are the
    hooks for what is particular to one.

    Under the CPU clock the planner's own timeout flag gets the wall-clock backstop
    (`cpu_backstop(timeout)`), so that gisdsl's limit on the CPU time of the process tree
    is the one that decides; the backstop ends a planner that sleeps or waits."""

    cpu_clock = True

    def executable(self) -> str | None:
        """The program to run, or None when it is missing."""
        return None

    def missing_reason(self) -> str:
        return f"{self.name}: its program was not found"

    def available(self) -> tuple[bool, str]:
        exe = self.executable()
        return (True, exe) if exe else (False, self.missing_reason())

    @abc.abstractmethod
    def command(self, domain: Path, problem: Path, timeout: float, seed: int, workdir: Path,
                anytime: bool, memory_mb: int | None) -> list[str]:
        ...

    @abc.abstractmethod
    def interpret(self, run: Finished, workdir: Path, timeout: float, anytime: bool) -> Reading:
        """How the run ended, in this planner's words; a solved reading carries
        `self.plans(run, workdir, anytime)`."""

    def plan_source(self, workdir: Path, anytime: bool) -> Stdout | PlanFiles:
        """Where the planner's plans appear: its standard output, or files it writes."""
        return STDOUT

    def plans(self, run: Finished, workdir: Path, anytime: bool) -> tuple[FoundPlan, ...]:
        """The improving plans of a finished run, as its stream read them while it ran
        (or read now from what it left, for a run made without a stream)."""
        if run.plans is None:
            run = self.plans_read(run, workdir, anytime)
        return run.plans

    def plans_read(self, run: Finished, workdir: Path, anytime: bool) -> Finished:
        """`run` with the plans of its stream read after it ended."""
        stream = PlanStream(self.plan_source(Path(workdir), anytime), Path(workdir),
                            first_only=not anytime)
        return stream.finish(run, live=False)

    def hard_limit(self, timeout: float) -> float:
        return timeout + grace_for(timeout)

    def prepare(self, domain: Path, problem: Path, workdir: Path) -> tuple[Path, Path]:
        """Hook for backends that convert the input first (aries: to protobuf)."""
        return domain, problem

    def warm_up(self) -> None:
        """Hook: one-off work before the clock starts (imports that a conversion needs)."""

    def limit_message(self, run: Finished, timeout: float) -> str:
        """Hook: why the hard limit stopped a run without a plan."""
        return limit_message(run, timeout)

    def explain(self, reading: Reading, domain: Path, problem: Path) -> Reading:
        """Hook: a reading told better with the files the planner was given."""
        return reading

    def reading(self, run: Finished, workdir: Path, timeout: float, anytime: bool) -> Reading:
        """How a finished run ended, by one rule for every backend: the limits, signals
        and memory first, then the planner's own words, then `kept_plans`."""
        reading = common_reading(run, timeout)
        if reading is not None and run.killed_at_limit:
            reading = attrs.evolve(reading, message=self.limit_message(run, timeout))
        if reading is None:
            reading = self.interpret(run, workdir, timeout, anytime)
        if not anytime:
            reading = attrs.evolve(reading, plans=reading.plans[:1])
        return kept_plans(reading, run, anytime)

    def solve(self, domain_path, problem_path, timeout, seed, workdir, *, anytime=False,
              memory_mb=None) -> SolveResult:
        anytime = bool(anytime and self.capabilities.anytime)
        clock = current_clock()
        base = dict(planner=self.name, anytime=anytime, seed=seed, timeout=timeout, clock=clock,
                    memory_mb=memory_mb)
        ok, reason = self.available()
        if not ok:
            return SolveResult(status=Status.UNAVAILABLE, message=reason, **base)
        try:
            self.warm_up()
        except Exception:  # noqa: BLE001 - a broken conversion shows up in prepare()
            pass
        workdir = Path(workdir)
        t0, c0 = time.monotonic(), time.thread_time()
        # under the CPU clock the planner's own flag is only the backstop (see the class)
        flag = timeout if clock == "wall" else cpu_backstop(timeout)
        try:
            domain, problem = self.prepare(Path(domain_path), Path(problem_path), workdir)
            argv = self.command(domain, problem, flag, seed, workdir, anytime, memory_mb)
        except _PrepareError as exc:
            return SolveResult(status=Status.ERROR, message=str(exc),
                               wall_time=time.monotonic() - t0,
                               cpu_time=time.thread_time() - c0, version=self.version, **base)
        run_started, prepared_cpu = time.monotonic(), time.thread_time() - c0
        stream = PlanStream(self.plan_source(workdir, anytime), workdir, first_only=not anytime)
        try:
            run = run_isolated(argv, workdir, self.hard_limit(flag), memory_mb,
                               cpu_limit=timeout if clock == "cpu" else None,
                               on_poll=stream.poll)
        except (FileNotFoundError, PermissionError) as exc:
            return SolveResult(status=Status.UNAVAILABLE, message=f"cannot start {argv[0]}: {exc}",
                               **base)
        run = stream.finish(run)
        reading = self.explain(self.reading(run, workdir, timeout, anytime),
                               Path(domain_path), Path(problem_path))
        prepared = run_started - t0  # converting the input counts as planning time
        cpu = None if run.cpu_time is None else prepared_cpu + run.cpu_time
        return SolveResult(status=reading.status, plan=reading.plan, plans=reading.plans,
                           message=reading.message, wall_time=prepared + run.wall_time,
                           cpu_time=cpu, stdout_tail=run.stdout_tail,
                           stderr_tail=run.stderr_tail, returncode=run.returncode,
                           version=self.version, **base)


class Composite(Backend):
    """A backend made of other backends (the portfolio): `run_task` hands it the whole task,
    since its members each plan on their own form of the PDDL (the task's `domains`) and
    each member's plans are judged as the member's own. `run(task, run_member)` runs the
    members through `run_member` (`run_task`, passed in so that this stage's order holds)
    and never raises."""

    @abc.abstractmethod
    def run(self, task, run_member) -> SolveResult:
        """The task's result: the best valid plan of the members, with `members` set."""

    def with_members(self, members: Sequence[str]) -> "Composite":
        """The composite of these members, named `NAME:A+B` (`registry.get_backend` reads
        the name); ValueError when they cannot be its members."""
        raise ValueError(f"{self.name} takes no members")

    def solve(self, domain_path, problem_path, timeout, seed, workdir, *, anytime=False,
              memory_mb=None) -> SolveResult:
        """Files alone do not say each member's form: a composite runs through `run_task`."""
        return SolveResult(planner=self.name, status=Status.ERROR,
                           message=f"{self.name} runs through gisdsl.planners.run_task, "
                                   "not on files")


class _PrepareError(Exception):
    """The input could not be prepared for this planner (an error result, not a crash)."""


PrepareError = _PrepareError


__all__ = ["PlannerBackend", "protocol_members", "Backend", "ProcessBackend", "Composite",
           "Capabilities",
           "PrepareError", "common_reading", "kept_plans", "current_clock", "solving_under",
           "limit_message", "MEMORY_PATTERNS", "STDOUT", "PlanFiles"]
