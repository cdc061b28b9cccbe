"""Planner backends, their results, and the unit of work a campaign ships to its workers.

A backend is anything with a name, a version, `available()`, capabilities and
`solve(domain_path, problem_path, timeout, seed, workdir)`; the built-in ones (kairos, lpg,
aries, external commands) register through the `gisdsl_planner_backends` hook like any
plugin. `run_task(PlanTask)` is the one call a campaign needs: files in a temporary folder,
the solve isolated, a time-scaled plan turned back, VAL's verdict, and never an exception.
"""

from __future__ import annotations

import abc
import contextvars
import enum
import os
import re
import shutil
import tempfile
import time
import traceback
from functools import lru_cache
from pathlib import Path
from typing import Any, Sequence

import attrs

from gisdsl.diagnostics import Diagnostic, did_you_mean
from gisdsl.planners.isolate import CLOCKS, Finished, cpu_backstop, grace_for, run_isolated, tail
from gisdsl.planners.plans import Plan, PlanParseError, parse_plan
from gisdsl.planners.timescale import read_time_scale, scale_pddl, whole_scale


class Status(enum.StrEnum):
    """How a solve ended. Only `solved` counts as solved (as in the IPC, an invalid plan is
    no plan)."""

    SOLVED = "solved"            # a plan, accepted by the validator (or not checked: val_ok None)
    UNSOLVABLE = "unsolvable"    # the planner proved that no plan exists
    TIMEOUT = "timeout"          # no plan within the time limit
    MEMORY = "memory"            # the planner ran out of memory (its own limit or ours)
    ERROR = "error"              # the planner ran and gave no plan: bad input, unsupported
                                 # PDDL, gave up, printed no readable plan
    CRASHED = "crashed"          # the planner (or the backend code) died: signal, traceback
    INVALID = "invalid"          # a plan that VAL rejects
    UNAVAILABLE = "unavailable"  # no such backend here, or its binary is missing

    @property
    def is_solved(self) -> bool:
        return self is Status.SOLVED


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


@attrs.frozen
class SolveResult:
    """What one solve produced. Picklable; `as_json()` / `from_json()` for stores and `--json`.

    Times are in the units of the unscaled problem. `n_actions` is QoI 3, every action of
    the plan (`update_type*` included, the partial joins `join_type*` left out: see
    `Plan.n_actions`); `n_updates` the `update_type*` among them. `anytime` is the setting
    the planner actually ran with. `message` says in one line why the status is what it is.
    `wall_time` and `cpu_time` are seconds: the wall clock, and the CPU time (user + system)
    of the planner's whole process tree (None when the backend cannot measure it); `clock`
    says which of the two the timeout limited ("wall" or "cpu").
    """

    planner: str
    status: Status = attrs.field(converter=Status)
    plan: Plan | None = None
    makespan: float | None = attrs.field()
    n_actions: int = attrs.field()
    n_updates: int = attrs.field()
    wall_time: float = 0.0
    anytime: bool = False
    val_ok: bool | None = None
    val_reason: str | None = None
    validator: str | None = None
    message: str = ""
    stdout_tail: str = ""
    stderr_tail: str = ""
    returncode: int | None = None
    version: str = ""
    seed: int | None = None
    timeout: float | None = None
    time_scale: int | None = None  # the scale of the PDDL the planner saw; None: unscaled
    cpu_time: float | None = None
    clock: str = "wall"

    @makespan.default
    def _makespan(self) -> float | None:
        return self.plan.makespan if self.plan is not None else None

    @n_actions.default
    def _n_actions(self) -> int:
        return self.plan.n_actions if self.plan is not None else 0

    @n_updates.default
    def _n_updates(self) -> int:
        return self.plan.n_updates if self.plan is not None else 0

    @property
    def solved(self) -> bool:
        return self.status is Status.SOLVED

    def with_plan(self, plan: Plan | None, **changes: Any) -> SolveResult:
        """A copy with another plan (and its makespan and counts)."""
        values = {f.name: getattr(self, f.name) for f in attrs.fields(SolveResult)}
        for derived in ("makespan", "n_actions", "n_updates"):
            values.pop(derived)
        values.update(changes, plan=plan)
        return SolveResult(**values)

    def as_json(self) -> dict:
        data = {f.name: getattr(self, f.name) for f in attrs.fields(SolveResult)}
        data["status"] = self.status.value
        data["plan"] = self.plan.as_json() if self.plan is not None else None
        return data

    @classmethod
    def from_json(cls, data: dict) -> SolveResult:
        values = dict(data)
        plan = values.pop("plan", None)
        for derived in ("makespan", "n_actions", "n_updates"):
            values.pop(derived, None)
        return cls(plan=Plan.from_json(plan) if plan is not None else None, **values)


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

    @property
    def whole_numbers(self) -> bool:
        """Shorthand for `capabilities.whole_durations` (the campaign asks for it)."""
        return bool(self.capabilities.whole_durations)

    def describe(self) -> dict:
        ok, reason = self.available()
        return {"name": self.name, "available": ok, "reason": reason,
                "version": self.version if ok else None, "description": self.description,
                "capabilities": self.capabilities.as_json()}

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name}>"


@attrs.frozen
class Outcome:
    """A backend's reading of a finished process: status, plan, and why."""

    status: Status
    plan: Plan | None = None
    message: str = ""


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


def common_outcome(run: Finished, timeout: float) -> Outcome | None:
    """What any process-based backend says the same way: the hard limit, signals, memory."""
    text = run.stdout[-20000:] + run.stderr[-20000:]
    if run.killed_at_limit:
        return Outcome(Status.TIMEOUT, None, limit_message(run, timeout))
    if any(p in text for p in MEMORY_PATTERNS):
        return Outcome(Status.MEMORY, None, "ran out of memory")
    if run.signal is not None:
        import signal as _signal

        try:
            name = _signal.Signals(run.signal).name
        except ValueError:
            name = str(run.signal)
        return Outcome(Status.CRASHED, None, f"killed by signal {name}"
                       + (" (the out-of-memory killer?)" if name == "SIGKILL" else ""))
    return None


def read_plan(text: str, partial: bool = False) -> Plan | None:
    """The last plan in a planner's output; `partial`: the output may end mid-line (the
    process was killed), so a broken last line is dropped."""
    if partial and text and not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    return parse_plan(text)


_clock: contextvars.ContextVar[str] = contextvars.ContextVar("gisdsl_clock", default="wall")


def current_clock() -> str:
    """The clock the running solve is limited by: "wall" (the default) or "cpu"."""
    return _clock.get()


class ProcessBackend(Backend):
    """A backend that runs one program: `command()` builds the argument list, `interpret()`
    reads the finished process. Isolation, the hard limit and the result come from here.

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
    def interpret(self, run: Finished, workdir: Path, timeout: float, anytime: bool) -> Outcome:
        ...

    def hard_limit(self, timeout: float) -> float:
        return timeout + grace_for(timeout)

    def prepare(self, domain: Path, problem: Path, workdir: Path) -> tuple[Path, Path]:
        """Hook for backends that convert the input first (aries: to protobuf)."""
        return domain, problem

    def solve(self, domain_path, problem_path, timeout, seed, workdir, *, anytime=False,
              memory_mb=None) -> SolveResult:
        anytime = bool(anytime and self.capabilities.anytime)
        clock = current_clock()
        base = dict(planner=self.name, anytime=anytime, seed=seed, timeout=timeout, clock=clock)
        ok, reason = self.available()
        if not ok:
            return SolveResult(status=Status.UNAVAILABLE, message=reason, **base)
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
        try:
            run = run_isolated(argv, workdir, self.hard_limit(flag), memory_mb,
                               cpu_limit=timeout if clock == "cpu" else None)
        except (FileNotFoundError, PermissionError) as exc:
            return SolveResult(status=Status.UNAVAILABLE, message=f"cannot start {argv[0]}: {exc}",
                               **base)
        outcome = common_outcome(run, timeout)
        if outcome is None:
            try:
                outcome = self.interpret(run, workdir, timeout, anytime)
            except PlanParseError as exc:
                outcome = Outcome(Status.ERROR, None, f"unreadable plan: {exc}")
        prepared = run_started - t0  # converting the input counts as planning time
        cpu = None if run.cpu_time is None else prepared_cpu + run.cpu_time
        return SolveResult(status=outcome.status, plan=outcome.plan, message=outcome.message,
                           wall_time=prepared + run.wall_time, cpu_time=cpu,
                           stdout_tail=run.stdout_tail,
                           stderr_tail=run.stderr_tail, returncode=run.returncode,
                           version=self.version, **base)


class _PrepareError(Exception):
    """The input could not be prepared for this planner (an error result, not a crash)."""


PrepareError = _PrepareError


# --------------------------------------------------------------------------- the registry

@attrs.frozen
class _Registry:
    backends: dict
    problems: tuple


def _config_key() -> tuple:
    from gisdsl.hooks import plugin_manager
    from gisdsl.planners.command import config_path

    path = config_path()
    try:
        mtime = path.stat().st_mtime_ns if path is not None else None
    except OSError:
        mtime = None
    return id(plugin_manager()), str(path), mtime


@lru_cache(maxsize=4)
def _collect(key: tuple) -> _Registry:
    from gisdsl.hooks import call_hook, plugin_label, plugin_manager, plugin_source

    pm = plugin_manager()
    found: dict[str, Backend] = {}
    source_of: dict[str, str] = {}
    problems: list[Diagnostic] = []
    for impl in pm.hook.gisdsl_planner_backends.get_hookimpls():  # registration order
        source = plugin_source(pm, impl.plugin)

        def register(backend: Backend, _source: str = source) -> None:
            _source = getattr(backend, "source", None) or _source
            name = getattr(backend, "name", None)
            if not isinstance(name, str) or not name:
                problems.append(Diagnostic("error", "planner-broken",
                                           f"plugin `{_source}` registers a planner without a name: {backend!r}"))
                return
            missing = [a for a in ("solve", "available", "capabilities") if not hasattr(backend, a)]
            if missing:
                problems.append(Diagnostic("error", "planner-broken",
                                           f"plugin `{_source}` registers planner `{name}` without "
                                           f"{', '.join(missing)}", hint="subclass gisdsl.planners.backend.Backend"))
                return
            if name in found:
                problems.append(Diagnostic("error", "planner-clash",
                                           f"plugins `{source_of[name]}` and `{_source}` both register "
                                           f"planner `{name}`; keeping the one from `{source_of[name]}`",
                                           hint="uninstall one of them, or rename the planner in one"))
                return
            found[name] = backend
            source_of[name] = _source

        try:
            call_hook("gisdsl_planner_backends", impl, register=register)
        except Exception as exc:
            problems.append(Diagnostic("error", "planner-broken",
                                       f"plugin `{plugin_label(pm, impl.plugin)}` failed in gisdsl_planner_backends: "
                                       f"{type(exc).__name__}: {exc}", hint="fix or uninstall the plugin"))
    from gisdsl.planners.command import config_problems

    problems += config_problems()
    return _Registry(found, tuple(problems))


def backends() -> dict[str, Backend]:
    """Every planner backend the installed plugins (and gisdsl-planners.toml) provide."""
    return dict(_collect(_config_key()).backends)


def planner_problems() -> list[Diagnostic]:
    """Clashing or broken planner plugins and configuration entries."""
    return list(_collect(_config_key()).problems)


def reset() -> None:
    """Forget the collected backends (tests that change plugins or the TOML call this)."""
    _collect.cache_clear()
    from gisdsl.planners.command import _load_config

    _load_config.cache_clear()


DEFAULT_PLANNER = "kairos"


class UnknownPlanner(KeyError):
    def __init__(self, name: str, known: Sequence[str]):
        self.name = name
        self.known = tuple(known)
        self.suggestion = did_you_mean(name, known)
        super().__init__(name)

    def __str__(self) -> str:
        msg = f"unknown planner `{self.name}`"
        if self.suggestion:
            msg += f"; did you mean `{self.suggestion}`?"
        return msg


def get_backend(name: str) -> Backend:
    found = backends()
    if name not in found:
        raise UnknownPlanner(name, sorted(found))
    return found[name]


# --------------------------------------------------------------------------- the unit of work

@attrs.frozen
class PlanTask:
    """One solve, as a campaign ships it to a worker process or a Dask worker: texts, not
    paths, so it travels. `scaled_domain` / `scaled_problem` (with `time_scale`) are the
    whole-number copies the compiler can emit; without them a backend that needs whole
    numbers gets a copy scaled here."""

    planner: str
    domain: str
    problem: str
    timeout: float = 10.0
    seed: int = 1
    memory_mb: int | None = None
    anytime: bool = False
    scaled_domain: str | None = None
    scaled_problem: str | None = None
    time_scale: int | None = None
    label: str = ""  # the caller's key for this task (a situation, a run id); not used here
    clock: str = "wall"  # what the timeout limits: "wall" clock or "cpu" time of the tree


def run_task(task: PlanTask, backend: Backend | None = None,
             keep_dir: str | os.PathLike | None = None) -> SolveResult:
    """Solve `task` with isolation, turn a time-scaled plan back, validate it with VAL.

    Never raises (an exception in a backend becomes `crashed`, with the message kept).
    `backend` overrides the lookup by name; `keep_dir` keeps the files there instead of a
    temporary folder that is removed afterwards.
    """
    base = dict(planner=task.planner, seed=task.seed, timeout=task.timeout,
                anytime=task.anytime, clock=task.clock)
    try:
        if task.clock not in CLOCKS:
            return SolveResult(status=Status.ERROR, message=f"unknown clock {task.clock!r}: "
                               f"use {' or '.join(CLOCKS)}", **base)
        if backend is None:
            try:
                backend = get_backend(task.planner)
            except UnknownPlanner as exc:
                return SolveResult(status=Status.UNAVAILABLE, message=str(exc), **base)
        folder = Path(keep_dir) if keep_dir else Path(tempfile.mkdtemp(prefix="gisdsl-plan-"))
        folder.mkdir(parents=True, exist_ok=True)
        try:
            return _run_in(task, backend, folder)
        finally:
            if not keep_dir:
                shutil.rmtree(folder, ignore_errors=True)
    except Exception as exc:  # the promise: a task never raises
        return SolveResult(status=Status.CRASHED, message=f"{type(exc).__name__}: {exc}",
                           stderr_tail=tail(traceback.format_exc()), **base)


def uses_numeric_fluents(domain_text: str) -> bool:
    """Whether a domain asks for numeric fluents (`:numeric-fluents` or `:fluents` among its
    requirements; the compiler writes it for a site with a `travel` block)."""
    text = re.sub(r";[^\n]*", "", domain_text).lower()
    m = re.search(r"\(\s*:requirements([^()]*)\)", text)
    return bool(m) and bool(re.search(r":(numeric-)?fluents\b", m.group(1)))


def numeric_fluents_refused(task: PlanTask, backend: Backend) -> SolveResult | None:
    """An `error` result, without running the planner, when the domain uses numeric fluents
    and the backend does not plan with them; None otherwise."""
    if getattr(backend.capabilities, "numeric_fluents", False) or not uses_numeric_fluents(task.domain):
        return None
    name = getattr(backend, "name", task.planner)
    try:
        capable = sorted(n for n, b in backends().items()
                         if getattr(b.capabilities, "numeric_fluents", False) and n != name)
    except Exception:  # a broken registry must not hide the real message
        capable = []
    advice = f"; use {' or '.join(capable)}" if capable else ""
    return SolveResult(planner=task.planner, status=Status.ERROR,
                       message=f"{name} does not plan with numeric fluents (:numeric-fluents, "
                               f"the site's travel block){advice}",
                       seed=task.seed, timeout=task.timeout, anytime=task.anytime,
                       version=str(getattr(backend, "version", "") or ""))


def _run_in(task: PlanTask, backend: Backend, folder: Path) -> SolveResult:
    refused = numeric_fluents_refused(task, backend)
    if refused is not None:
        return refused
    domain = folder / "domain.pddl"
    problem = folder / "problem.pddl"
    domain.write_text(task.domain)
    problem.write_text(task.problem)
    solve_domain, solve_problem, scale = domain, problem, None
    if getattr(backend.capabilities, "whole_durations", False):
        try:
            scaled = scaled_texts(task)
        except ValueError as exc:
            return SolveResult(planner=task.planner, status=Status.ERROR,
                               message=f"cannot scale the PDDL to whole numbers: {exc}",
                               seed=task.seed, timeout=task.timeout)
        if scaled is not None:
            scale = scaled[2]
            solve_domain = folder / "domain.scaled.pddl"
            solve_problem = folder / "problem.scaled.pddl"
            solve_domain.write_text(scaled[0])
            solve_problem.write_text(scaled[1])
    workdir = folder / "run"
    workdir.mkdir(exist_ok=True)
    if task.clock == "cpu" and not getattr(backend, "cpu_clock", False):
        return SolveResult(planner=task.planner, status=Status.ERROR, clock=task.clock,
                           message=f"the {task.planner} backend cannot limit CPU time: "
                                   "use --clock wall", seed=task.seed, timeout=task.timeout)
    token = _clock.set(task.clock)
    try:
        result = backend.solve(solve_domain, solve_problem, task.timeout, task.seed, workdir,
                               anytime=task.anytime, memory_mb=task.memory_mb)
    except Exception as exc:
        return SolveResult(planner=task.planner, status=Status.CRASHED,
                           message=f"the backend raised {type(exc).__name__}: {exc}",
                           stderr_tail=tail(traceback.format_exc()), seed=task.seed,
                           timeout=task.timeout, anytime=task.anytime, clock=task.clock)
    finally:
        _clock.reset(token)
    if not isinstance(result, SolveResult):
        return SolveResult(planner=task.planner, status=Status.CRASHED,
                           message=f"the backend returned {type(result).__name__}, not a SolveResult",
                           seed=task.seed, timeout=task.timeout, anytime=task.anytime)
    if scale is not None:
        result = result.with_plan(result.plan.scaled(1 / scale) if result.plan else None,
                                  time_scale=scale)
    if result.plan is None or result.status is not Status.SOLVED:
        return result
    from gisdsl.planners.validate import validate_plan

    verdict = validate_plan(domain, problem, result.plan, folder)
    status = Status.SOLVED if verdict.ok is not False else Status.INVALID
    message = result.message
    if verdict.ok is False:
        message = f"{verdict.validator} rejects the plan: {verdict.reason}"
    elif verdict.ok is None:
        message = (message + "; " if message else "") + f"not validated: {verdict.reason}"
    return attrs.evolve(result, status=status, val_ok=verdict.ok, val_reason=verdict.reason,
                        validator=verdict.validator, message=message)


def scaled_texts(task: PlanTask) -> tuple[str, str, int] | None:
    """The whole-number domain and problem for `task`, and their scale (None: already whole
    and no scale asked for)."""
    if task.scaled_domain is not None and task.scaled_problem is not None:
        scale = task.time_scale or read_time_scale(task.scaled_domain) or 1
        return task.scaled_domain, task.scaled_problem, scale
    if read_time_scale(task.domain) is not None:
        return None  # the task's own texts are a scaled copy: plan and validate in its units
    scale = task.time_scale or whole_scale(task.domain, task.problem)
    if scale == 1:
        return None
    return scale_pddl(task.domain, scale), scale_pddl(task.problem, scale), scale


__all__ = ["Backend", "ProcessBackend", "Capabilities", "Status", "SolveResult", "Outcome",
           "PlanTask", "run_task", "backends", "get_backend", "planner_problems", "reset",
           "UnknownPlanner", "DEFAULT_PLANNER", "PrepareError", "common_outcome", "read_plan",
           "uses_numeric_fluents", "numeric_fluents_refused", "current_clock", "limit_message"]
