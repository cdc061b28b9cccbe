"""The unit of work a campaign ships to its workers, and the pipeline that runs it.

`run_task(PlanTask)` is the one call a campaign needs: files in a temporary folder, the
solve isolated, a time-scaled plan turned back, VAL's verdict, and never an exception.
"""

from __future__ import annotations

import os
import shutil
import tempfile
import traceback
from pathlib import Path

import attrs

from gisdsl.planners.forms import whole_number_copy
from gisdsl.planners.interface import PlannerBackend, solving_under
from gisdsl.planners.isolate import CLOCKS, tail
from gisdsl.planners.registry import UnknownPlanner, backends, get_backend
from gisdsl.planners.results import SolveResult, Status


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


def run_task(task: PlanTask, backend: PlannerBackend | None = None,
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
    requirements; the compiler writes it for a site with a `travel` block), read from the
    domain as data. A file that does not read says no here: the planner's own error on it
    is the one to report."""
    from gisdsl.diagnostics import GisError
    from gisdsl.emit.reader import read_domain

    try:
        return read_domain(domain_text).numeric_fluents
    except GisError:
        return False


def numeric_fluents_refused(task: PlanTask, backend: PlannerBackend) -> SolveResult | None:
    """An `error` result, without running the planner, when the domain uses numeric fluents
    and the backend does not plan with them; None otherwise."""
    if backend.capabilities.numeric_fluents or not uses_numeric_fluents(task.domain):
        return None
    name = backend.name
    try:
        capable = sorted(n for n, b in backends().items()
                         if b.capabilities.numeric_fluents and n != name)
    except Exception:  # a broken registry must not hide the real message
        capable = []
    advice = f"; use {' or '.join(capable)}" if capable else ""
    return SolveResult(planner=task.planner, status=Status.ERROR,
                       message=f"{name} does not plan with numeric fluents (:numeric-fluents, "
                               f"the site's travel block){advice}",
                       seed=task.seed, timeout=task.timeout, anytime=task.anytime,
                       version=backend.version)


def _run_in(task: PlanTask, backend: PlannerBackend, folder: Path) -> SolveResult:
    refused = numeric_fluents_refused(task, backend)
    if refused is not None:
        return refused
    domain = folder / "domain.pddl"
    problem = folder / "problem.pddl"
    domain.write_text(task.domain)
    problem.write_text(task.problem)
    solve_domain, solve_problem, scale = domain, problem, None
    if backend.capabilities.whole_durations:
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
    result, answered = _solve(task, backend, solve_domain, solve_problem, folder / "run")
    if not answered:
        return result
    if scale is not None:
        result = result.with_plan(result.plan.scaled(1 / scale) if result.plan else None,
                                  time_scale=scale)
    if result.plan is None or result.status is not Status.SOLVED:
        return result
    return _validated(result, domain, problem, folder)


def _solve(task: PlanTask, backend: PlannerBackend, domain: Path, problem: Path,
           workdir: Path) -> tuple[SolveResult, bool]:
    """The backend's result under the task's clock, and whether the backend gave it: what
    it raises or returns wrongly is a crashed result, a clock it cannot keep an error."""
    workdir.mkdir(exist_ok=True)
    if task.clock == "cpu" and not backend.cpu_clock:
        return SolveResult(planner=task.planner, status=Status.ERROR, clock=task.clock,
                           message=f"the {task.planner} backend cannot limit CPU time: "
                                   "use --clock wall", seed=task.seed, timeout=task.timeout), False
    try:
        with solving_under(task.clock):
            result = backend.solve(domain, problem, task.timeout, task.seed, workdir,
                                   anytime=task.anytime, memory_mb=task.memory_mb)
    except Exception as exc:
        return SolveResult(planner=task.planner, status=Status.CRASHED,
                           message=f"the backend raised {type(exc).__name__}: {exc}",
                           stderr_tail=tail(traceback.format_exc()), seed=task.seed,
                           timeout=task.timeout, anytime=task.anytime, clock=task.clock), False
    if not isinstance(result, SolveResult):
        return SolveResult(planner=task.planner, status=Status.CRASHED,
                           message=f"the backend returned {type(result).__name__}, not a SolveResult",
                           seed=task.seed, timeout=task.timeout, anytime=task.anytime), False
    return result, True


def _validated(result: SolveResult, domain: Path, problem: Path, folder: Path) -> SolveResult:
    """A solved result with VAL's verdict on its plan, against the unscaled files."""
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
    and no scale asked for); see `forms.whole_number_copy`."""
    return whole_number_copy(task.domain, task.problem, task.scaled_domain,
                             task.scaled_problem, task.time_scale)


__all__ = ["PlanTask", "run_task", "uses_numeric_fluents", "numeric_fluents_refused",
           "scaled_texts"]
