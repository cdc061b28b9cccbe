"""A simulation: every planner executing its plans N times from each start situation with
the site's `execution` model, each run stored as soon as it is done.

It is a campaign of another kind and runs on the campaign's machinery: the same executors
(local worker pool or Dask, worker init, SIGKILL safety), the same driving loop
(`campaign.run.drive`), the same results file (`SimulationStore`). A run is (planner, start,
index); its seed comes from the simulation seed, the start and the index alone, so every
planner meets the same noise and failure draws on run k (common random numbers) and a run
gives the same trace whichever executor ran it and however often the simulation was
interrupted and resumed. The id hashes the compiled site, its execution block and the
configuration: the same command reaches the same simulation and resumes it.
"""

from __future__ import annotations

import hashlib
import json
from datetime import datetime, timezone
from typing import Any, Callable, Iterator, Mapping, Sequence

import attrs

from gisdsl import __version__
from gisdsl.campaign.executors import Reply
from gisdsl.campaign.run import (NoProgress, Progress, RunStats, Tally, command_arguments, drive,
                                 model_hash, run_seed)
from gisdsl.check import Site
from gisdsl.model import Scenario
from gisdsl.vocabulary import FLOOR, PUBLISHED
from gisdsl.simulate.store import SimRun, SimulationInfo, SimulationStore
from gisdsl.simulate.trace import Trace

MAIN = "main"  # the start situation of the main problem
DEFAULT_RUNS = 10
DEFAULT_MAX_REPLANS = 20
DEFAULT_TIMEOUT = 10.0


@attrs.frozen
class SimulationConfig:
    """Everything that decides the runs of a simulation (and so its id). How they are
    executed (jobs, local or Dask) is not part of it: it changes no trace."""

    planners: tuple[str, ...]
    runs: int = DEFAULT_RUNS
    seed: int = 1
    timeout: float = DEFAULT_TIMEOUT
    clock: str = "wall"
    max_replans: int = DEFAULT_MAX_REPLANS
    memory_mb: int | None = None
    nps: tuple[int, ...] | None = None  # None: start from the main problem
    scenes: int | None = None  # with nps: random scenes per step-set pair, as `validate`
    sample: int | None = None  # with nps: K situations drawn uniformly
    horizon: int | None = None  # a re-plan's goal: the next n_ps steps (None: every one left)
    gpp: str = FLOOR  # the domain: floor-sound, or as published (docs/gpp-domain.md)
    replan: str = "blocking"  # or "smooth": only what depends on a failure stops
    plan_time: str | float | None = None  # a re-plan's cost on the floor clock
    overrun: float | None = None  # % over the planned duration that cancels an action

    def __attrs_post_init__(self) -> None:
        if self.nps is None and (self.scenes is not None or self.sample is not None):
            raise ValueError("scenes and sample draw situations: they need nps")
        if self.replan not in ("blocking", "smooth"):
            raise ValueError(f"replan is blocking or smooth, not {self.replan!r}")
        if not (self.plan_time in (None, "floor") or (
                isinstance(self.plan_time, (int, float)) and self.plan_time >= 0)):
            raise ValueError(f"plan_time is None, 'floor' or a number >= 0, not "
                             f"{self.plan_time!r}")

    @property
    def from_main(self) -> bool:
        return self.nps is None

    def as_json(self) -> dict:
        return {"planners": list(self.planners), "runs": self.runs, "seed": self.seed,
                "timeout": self.timeout, "clock": self.clock, "max_replans": self.max_replans,
                "memory_mb": self.memory_mb,
                "nps": None if self.nps is None else list(self.nps),
                "scenes": self.scenes, "sample": self.sample,
                # only when set: the ids of simulations without it stay what they were
                **({} if self.horizon is None else {"horizon": self.horizon}),
                # only for the floor-sound domain: the simulations of before ran on the
                # domain as published, whose PDDL (and so model hash) is unchanged
                **({} if self.gpp == PUBLISHED else {"gpp": self.gpp}),
                # only when not the default, so the ids of the simulations before them stay
                **{name: value for name, value, default in (
                    ("replan", self.replan, "blocking"), ("plan_time", self.plan_time, None),
                    ("overrun", self.overrun, None)) if value != default}}

    @classmethod
    def from_json(cls, data: dict) -> "SimulationConfig":
        return cls(planners=tuple(data["planners"]), runs=data["runs"], seed=data["seed"],
                   timeout=data["timeout"], clock=data.get("clock", "wall"),
                   max_replans=data["max_replans"], memory_mb=data.get("memory_mb"),
                   nps=None if data.get("nps") is None else tuple(data["nps"]),
                   scenes=data.get("scenes"), sample=data.get("sample"),
                   horizon=data.get("horizon"), gpp=data.get("gpp", PUBLISHED),
                   replan=data.get("replan", "blocking"), plan_time=data.get("plan_time"),
                   overrun=data.get("overrun"))

    def argv(self) -> list[str]:
        """The options of `gisdsl simulate` that give this configuration again."""
        data = self.as_json()  # the domain: only when it is not the command's default
        data.pop("gpp", None)
        if self.gpp == PUBLISHED:
            data["gpp"] = PUBLISHED
        return command_arguments(data, OPTIONS)


def _list(values) -> str:
    return ",".join(map(str, values))


# The option of `gisdsl simulate` that sets each field (every field must be here).
OPTIONS: dict[str, tuple[str, Callable[[Any], str]]] = {
    "planners": ("--planners", ",".join), "runs": ("--runs", str), "seed": ("--seed", str),
    "timeout": ("--timeout", repr), "clock": ("--clock", str),
    "max_replans": ("--max-replans", str), "memory_mb": ("--memory", str),
    "nps": ("--nps", _list), "scenes": ("--scenes", str), "sample": ("--sample", str),
    "horizon": ("--horizon", str), "gpp": ("--gpp", str), "replan": ("--replan", str),
    "plan_time": ("--plan-time", str), "overrun": ("--overrun", repr),
}


def execution_json(scenario: Scenario) -> Any:
    """The execution block as plain data, without source positions: what it changes of a
    run, so part of the simulation's fingerprint."""
    if scenario.execution is None:
        return None
    return attrs.asdict(scenario.execution, filter=lambda a, _: a.name != "pos")


def simulation_hash(domain: str, main_problem: str, scenario: Scenario) -> str:
    """The fingerprint of what is simulated: the compiled site (as a campaign's) and its
    execution block."""
    execution = json.dumps(execution_json(scenario), sort_keys=True)
    return hashlib.sha256((model_hash(domain, main_problem) + execution).encode()).hexdigest()


def simulation_id(model: str, config: SimulationConfig) -> str:
    """16 hex digits of the hash of the model, the configuration and the gisdsl version;
    never equal to a campaign id (the payload names the kind)."""
    payload = json.dumps({"kind": "simulation", "model": model, "config": config.as_json(),
                          "gisdsl": __version__}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()[:16]


def sim_seed(simulation_seed: int, start: str, index: int) -> int:
    """The seed of run `index` from `start`: of its noise, its failures and its planner
    calls; the same for every planner (they face the same floor) and on every machine."""
    return run_seed(simulation_seed, f"{start}#{index}")


@attrs.frozen
class Start:
    """Where runs start: the main problem, or one situation (scene, D done, F \\ D to do)."""

    id: str
    n_ps: int
    scene_index: int = 0
    scene: Any = None  # an emit.scene.Scene; None: the main scene
    done: frozenset = frozenset()
    goal: frozenset | None = None  # None: every step of the process


@attrs.frozen
class SimKey:
    planner: str
    situation: str
    n_ps: int
    scene: int
    index: int
    seed: int


@attrs.frozen
class SimTask:
    """What a worker needs for one run (picklable): the site, the start, the settings."""

    planner: str
    site: Site
    start: Start
    seed: int
    timeout: float
    clock: str = "wall"
    max_replans: int = DEFAULT_MAX_REPLANS
    memory_mb: int | None = None
    label: str = ""
    horizon: int | None = None
    published: bool = False  # the domain as published, not the floor-sound one
    replan: str = "blocking"
    plan_time: str | float | None = None
    overrun: float | None = None


def simulate_task(task: SimTask) -> Trace:
    """The solve function of the workers: one run of the simulator."""
    from gisdsl.simulate.run import simulate_run

    return simulate_run(task.site, task.planner, scene=task.start.scene,
                        done=task.start.done, goal=task.start.goal, seed=task.seed,
                        timeout=task.timeout, clock=task.clock, max_replans=task.max_replans,
                        memory_mb=task.memory_mb, horizon=task.horizon,
                        published=task.published, replan=task.replan,
                        plan_time=task.plan_time, overrun=task.overrun)


def sim_run_from(key: SimKey, trace: Trace, agents: Sequence[str],
                 message: str | None = None) -> SimRun:
    """The stored row of one run: its trace and the quantities read from it. A run that
    did not complete keeps its last planner call's message (why no plan came) unless it has
    its own (an exception)."""
    if message is None and not trace.completed and trace.calls:
        message = getattr(trace.calls[-1], "message", None) or None
    return SimRun(
        key.planner, key.situation, key.n_ps, key.scene, key.index, key.seed, trace.completed,
        trace.reason, trace.executed_makespan if trace.executed else None,
        trace.planned_makespan, trace.replans,
        sum(1 for c in trace.calls[1:] if c.status == "solved"), trace.planner_seconds,
        len(trace.executed), trace.failures, trace.busy(), trace.idle(tuple(agents)),
        json.dumps(trace.as_json(), sort_keys=True), message)


def sim_run_from_reply(key: SimKey, reply: Reply, agents: Sequence[str]) -> SimRun:
    """A trace, or a run that ended with `planner-error` when the worker had none to give
    (an exception, a worker that died, a result that is not a trace)."""
    if reply.ok and isinstance(reply.result, Trace):
        try:
            return sim_run_from(key, reply.result, agents)
        except Exception as exc:  # noqa: BLE001 - a garbled trace is that run's result
            error = f"the trace could not be read: {type(exc).__name__}: {exc}"
    else:
        error = reply.error or f"the worker answered {type(reply.result).__name__}, not a trace"
    return sim_run_from(key, Trace(completed=False, reason="planner-error"), agents, error)


class Simulation:
    """One site, one configuration: its id, its runs and how to simulate the ones not stored."""

    def __init__(self, site: Site, starts: Sequence[Start], config: SimulationConfig,
                 model: str, path: str = "", population: int | None = None):
        self.site = site
        self.starts = tuple(starts)
        self.config = config
        self.model_hash = model
        self.path = path
        self.population = population
        self.id = simulation_id(model, config)
        self.agents = tuple(a.name for a in site.scenario.agents)

    @property
    def total(self) -> int:
        """planners x starts x runs."""
        return len(self.config.planners) * len(self.starts) * self.config.runs

    def info(self) -> SimulationInfo:
        created = datetime.now(timezone.utc).replace(microsecond=0).isoformat()
        return SimulationInfo(self.id, self.site.scenario.name, self.path, self.model_hash,
                              self.config.as_json(), self.total, self.agents, created)

    def tasks(self, skip: set[tuple[str, str, int]] = frozenset()
              ) -> Iterator[tuple[SimKey, SimTask]]:
        """A task per (start, index, planner) not in `skip`, in that order."""
        c = self.config
        for start in self.starts:
            for index in range(c.runs):
                seed = sim_seed(c.seed, start.id, index)
                for planner in c.planners:
                    if (planner, start.id, index) in skip:
                        continue
                    key = SimKey(planner, start.id, start.n_ps, start.scene_index, index, seed)
                    yield key, SimTask(planner, self.site, start, seed,
                                       c.timeout, c.clock, c.max_replans, c.memory_mb,
                                       label=f"{start.id}#{index}", horizon=c.horizon,
                                       published=c.gpp == PUBLISHED, replan=c.replan,
                                       plan_time=c.plan_time, overrun=c.overrun)

    def run(self, store: SimulationStore, executor,
            solve: Callable[[SimTask], Any] | None = None,
            progress: Progress | None = None) -> RunStats:
        """Simulate every run not stored yet, committing each as it arrives. A
        KeyboardInterrupt passes through after the executor has stopped its workers."""
        store.open_simulation(self.info())
        skip = store.sim_done(self.id)
        tally = Tally(self.total, success="completed")
        for planner, reason, n in store.sim_tally(self.id):
            tally.count(planner, reason, n)
        return drive(executor, solve or simulate_task, self.tasks(skip),
                     lambda key, reply: sim_run_from_reply(key, reply, self.agents),
                     lambda run: store.add_sim_run(self.id, run), tally,
                     progress or NoProgress())


def starts_of(site: Site, config: SimulationConfig) -> tuple[tuple[Start, ...], int]:
    """The start situations and how many the site has to draw from: the main problem
    alone, or the situations of `nps` as `validate` lists (or samples) them."""
    if config.from_main:
        return (Start(MAIN, len(site.scenario.steps)),), 1
    from gisdsl.campaign.sites import SiteSource

    source = SiteSource(site, config.nps, config.scenes or 1, config.seed,
                        config.sample)
    starts = tuple(Start(s.id, s.n_ps, s.scene, source.scene_set.scene(s.scene, s.done),
                         frozenset(s.done), frozenset(s.todo)) for s in source.situations())
    return starts, source.population()


def prepare_simulation(site: Site, config: SimulationConfig, path: str = "") -> Simulation:
    """The simulation of a site for `config`, its planners as stored and hashed (`portfolio`
    as the members it runs here: `campaign.sites.resolved`)."""
    from gisdsl.campaign.sites import resolved
    from gisdsl.emit.pddl import compile_domain, compile_problem

    config = attrs.evolve(config, planners=resolved(config.planners, site))
    published = config.gpp == PUBLISHED
    model = simulation_hash(compile_domain(site, published=published),
                            compile_problem(site, published=published), site.scenario)
    starts, population = starts_of(site, config)
    return Simulation(site, starts, config, model, path=str(path),
                      population=population)
