"""`gisdsl simulate`: execute the plans of each planner on a simulated shop floor (the site's
`execution` block: noise, failures), re-plan when an action fails, and report how often the
goal is reached, how far the executed makespan strays from the plan and how much
re-planning it took (docs/simulate.md)."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Iterable

import click

from gisdsl.cli.output import (clock_option, console, db_option, executor_option, fail, gpp_option,
                               guarded,
                               int_list, json_option, load_site, memory_option, planners_option,
                               print_json, report_option, sample_option, scheduler_option,
                               seed_option, timeout_option)
from gisdsl.cli.runs import (check_run_options, open_store, print_grid, resume_command,
                             run_resumably, save_report, store_errors)

if TYPE_CHECKING:
    from pathlib import Path

    from gisdsl.model import Scenario
    from gisdsl.report.simulation_page import SimulationReport
    from gisdsl.simulate.campaign import Simulation, SimulationConfig

VALIDATE_SCENES = 250  # validate's default: situations are drawn as validate draws them


def _gantt_path(path: str | None, as_json: bool) -> None:
    from gisdsl.cli.output import check_writable

    if path is None:
        return
    if not path.lower().endswith((".png", ".svg", ".pdf")):
        fail(f"--gantt {path}: the chart is written as PNG, SVG or PDF, by the file's suffix",
             hint="end the file name with .png, .svg or .pdf", as_json=as_json)
    check_writable(path, as_json, hint="give --gantt a file in a folder that exists and you "
                   "can write to")


def _no_such_run(index: int, runs: int, as_json: bool) -> None:
    fail(f"--gantt-run {index}: there is no run {index} (runs are numbered from 0 to "
         f"{runs - 1})", hint=f"use --gantt-run {runs - 1} or less", as_json=as_json)


def print_simulation(report, out, paths=None, gantt=None) -> None:
    for grid in report.grids:
        print_grid(out, grid)
    out.print()
    out.print(report.headline, style="bold")
    if report.errors_note:
        out.print(report.errors_note, style="yellow")
    if not report.complete:
        out.print(f"{report.stored} of {report.total} runs stored: the tables cover only those.",
                  style="yellow")
    if report.gantt is not None and (paths or gantt):
        out.print(f"Gantt chart: {report.gantt.title}")
    if gantt:
        out.print(f"gantt: {gantt}")
    if paths:
        out.print(f"report: {paths['html']}")


@click.command("simulate")
@click.argument("file", type=click.Path(dir_okay=False))
@planners_option
@click.option("--runs", type=click.IntRange(min=1), default=10, show_default=True,
              help="Runs per planner and start situation, each with its own seed.")
@seed_option
@click.option("--nps", "nps_text", default=None,
              help="Start from the situations with these numbers of steps to do, drawn as "
                   "`validate` draws them [default: the main problem].")
@click.option("--scenes", type=click.IntRange(min=1), default=None,
              help=f"With --nps: random scenes per step-set pair [default: {VALIDATE_SCENES}].")
@sample_option
@timeout_option
@clock_option
@click.option("--max-replans", type=click.IntRange(min=0), default=20, show_default=True,
              help="A run that needs more re-plans ends with the reason max-replans.")
@click.option("--horizon", type=click.IntRange(min=1), default=None,
              help="A re-plan's goal is the next N steps left, in process order, and the "
                   "run plans again when they are done [default: every step left].")
@click.option("--replan", type=click.Choice(["blocking", "smooth"]), default="blocking",
              show_default=True,
              help="After a failure: blocking stops the floor and re-plans once it is quiet; "
                   "smooth stops only the actions that depend on the failure and re-plans at "
                   "once, the rest of the floor going on.")
@click.option("--plan-time", "plan_time_text", default="none", show_default=True,
              metavar="none|floor|UNITS",
              help="What a re-plan costs on the floor clock: nothing, the planner's seconds "
                   "(on --clock), or a fixed number of time units (reproducible).")
@click.option("--overrun", type=click.FloatRange(min=0, min_open=True), default=None,
              metavar="PERCENT",
              help="Cancel an action (as failed) when it runs this many % over its planned "
                   "duration, which triggers a re-plan [default: never].")
@memory_option
@gpp_option
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="Runs at once [default: the cores].")
@executor_option
@scheduler_option
@db_option
@report_option
@click.option("--gantt", "gantt_file", type=click.Path(dir_okay=False), default=None,
              help="Write the Gantt chart of one run (planned and executed bars per agent, "
                   "failures marked) into FILE (.png, .svg or .pdf).")
@click.option("--gantt-run", type=click.IntRange(min=0), default=None,
              help="The run the Gantt chart shows: run N of the first planner at the first "
                   "start [default: its completed run with the most re-plans].")
@click.option("--quiet", is_flag=True, help="No progress output.")
@json_option
@guarded
def simulate(file: str, planners: str | None, runs: int, seed: int, nps_text: str | None,
             scenes: int | None, sample: int | None, timeout: float, clock: str,
             max_replans: int, horizon: int | None, replan: str, plan_time_text: str,
             overrun: float | None, memory_mb: int | None, gpp: str, jobs: int | None,
             executor: str,
             scheduler: str | None, db: str, report_dir: str | None, gantt_file: str | None,
             gantt_run: int | None, quiet: bool, as_json: bool) -> None:
    """Execute each planner's plans for FILE on a simulated floor, RUNS times from each start,
    re-planning from the reached state when an action fails; report completion, executed
    against planned makespan and re-planning."""
    from gisdsl.campaign.executors import make_executor
    from gisdsl.campaign.progress import progress_for
    from gisdsl.report.simulation_page import simulation_report, write_simulation_report
    from gisdsl.simulate.campaign import SimulationConfig, prepare_simulation
    from gisdsl.simulate.store import SimulationStore, trace_from_json

    nps = _start_options(nps_text, scenes, sample, gantt_run, runs, as_json)
    chosen, left_out = check_run_options(file, planners, executor, scheduler, report_dir,
                                         as_json)
    _gantt_path(gantt_file, as_json)
    site = load_site(file, as_json)
    config = SimulationConfig(chosen, runs, seed, float(timeout), clock, max_replans, memory_mb,
                              tuple(sorted(nps)) if nps else None,
                              (scenes or VALIDATE_SCENES) if nps else None, sample, horizon,
                              gpp, replan, _plan_time(plan_time_text, as_json), overrun)
    simulation = prepare_simulation(site, config, path=file)
    _check_starts(simulation, site.scenario, nps, sample, as_json)

    runner = make_executor(executor, jobs, scheduler)
    config = simulation.config  # a portfolio as its members (`campaign.sites.resolved`)
    resume = resume_command(file, config, db, executor, scheduler, command="simulate")
    with open_store(db, as_json, kind=SimulationStore) as store, \
            store_errors(db, as_json, resume):
        if not as_json and not quiet:
            already = store.sim_count(simulation.id) if store.simulation(simulation.id) else 0
            _print_plan_of_work(simulation, site.scenario, config, already, runner, db,
                                left_out)
        progress = progress_for(config.planners, enabled=not quiet, stream=sys.stderr,
                                doing="simulating", success="completed")
        stats = run_resumably(lambda: simulation.run(store, runner, progress=progress),
                              lambda: store.sim_count(simulation.id), simulation.total, db,
                              resume, as_json)
        rows = store.sim_runs(simulation.id)
        report = simulation_report(store.simulation(simulation.id), rows, trace_from_json,
                                   gantt_run)
    if gantt_run is not None and report.gantt is None:
        _no_such_run(gantt_run, runs, as_json)
    paths = save_report(report, report_dir, as_json, write=write_simulation_report)
    gantt = _write_gantt(report, gantt_file, as_json)
    if as_json:
        print_json({"ok": True, "db": db, "resume": resume,
                    "report_dir": str(report_dir) if report_dir else None,
                    "gantt_file": str(gantt) if gantt else None,
                    "ran": stats.ran, "skipped": stats.skipped, "wall_time": stats.wall_time,
                    "planner_time": stats.planner_time, **report.as_json(),
                    "runs": [r.as_json(trace=False) for r in rows]})
    else:
        print_simulation(report, console(), paths, gantt)


def _plan_time(text: str, as_json: bool) -> str | float | None:
    """--plan-time: none, floor, or a number of time units at least 0."""
    if text in ("none", "floor"):
        return None if text == "none" else "floor"
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value >= 0 or value == float("inf"):
        fail(f"--plan-time {text}: not none, floor or a number of time units",
             hint="use --plan-time floor (the planner's seconds), --plan-time 5 (five time "
                  "units per re-plan) or leave it out", as_json=as_json)
    return value


def _start_options(nps_text: str | None, scenes: int | None, sample: int | None,
                   gantt_run: int | None, runs: int, as_json: bool) -> list[int] | None:
    """The start options that contradict each other are refused before the site is even
    read: --scenes and --sample draw the situations --nps chooses."""
    nps = int_list(nps_text, "--nps") if nps_text is not None else None
    if nps is None and (scenes is not None or sample is not None):
        option = "--scenes" if scenes is not None else "--sample"
        fail(f"{option} draws start situations, which --nps chooses",
             hint="add --nps (e.g. --nps 2,4), or leave out " + option +
                  " to start from the main problem", as_json=as_json)
    if gantt_run is not None and gantt_run >= runs:
        _no_such_run(gantt_run, runs, as_json)
    return nps


def _check_starts(simulation: Simulation, scenario: Scenario, nps: list[int] | None, sample: int | None,
                  as_json: bool) -> None:
    """Refuse a simulation with nothing to start from (no situation with those n_ps) or
    with more situations asked for than the site has: both are mistakes of the options."""
    if not simulation.starts:
        steps = len(scenario.steps)
        fail(f"the site has no situation with n_ps in {', '.join(map(str, nps or ()))}",
             hint=f"its process has {steps} step{'s' * (steps != 1)}, so n_ps is from 1 to "
                  f"{steps}", as_json=as_json)
    if sample and simulation.population is not None and sample > simulation.population:
        fail(f"--sample {sample} is more than the {simulation.population} situations of the "
             "site", hint=f"use --sample {simulation.population} or less", as_json=as_json)


def _print_plan_of_work(simulation: Simulation, scenario: Scenario, config: SimulationConfig,
                        already: int, runner, db: str,
                        left_out: Iterable[tuple[str, str]]) -> None:
    """Say on stderr what is about to run and where it is stored, before the runs take
    their time; and why a site without an `execution` block simulates nothing noisy."""
    err = console(stderr=True)
    runs, planners = config.runs, len(config.planners)
    starts = "the main problem" if config.from_main else f"{len(simulation.starts):,} situations"
    err.print(f"simulation {simulation.id}: {starts} x {runs} run{'s' * (runs != 1)} x "
              f"{planners} planner{'s' * (planners != 1)} = {simulation.total:,} "
              f"runs ({already:,} stored), {runner.describe()}, results in {db}")
    for name, reason in left_out:
        err.print(f"note: --planners all leaves out {name}: {reason}")
    if scenario.execution is None:
        err.print("note: the site has no `execution` block, so execution is exact (no "
                  "noise, no failures): every run executes its first plan as planned")


def _write_gantt(report: SimulationReport, gantt_file: str | None,
                 as_json: bool) -> Path | None:
    """Write the --gantt chart; a file that cannot be written is the user's to fix (exit 2),
    not a traceback."""
    from gisdsl.report.simulation_page import write_gantt_file

    if not gantt_file:
        return None
    try:
        return write_gantt_file(report, gantt_file)
    except OSError as exc:
        fail(f"cannot write {gantt_file}: {exc.strerror or exc}",
             hint="give --gantt a file in a folder you can write to", as_json=as_json)


COMMANDS = [simulate]
