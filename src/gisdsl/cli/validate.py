"""`gisdsl validate`: plan every situation of a site with a portfolio of planners and say
whether temporal planning can be trusted there under the deadline; `gisdsl results`: what a
results file holds."""

from __future__ import annotations

import sys
from pathlib import Path

import click

from gisdsl.cli.output import (clock_option, console, db_option, executor_option, fail, gpp_option,
                               guarded,
                               int_list, json_option, load_site, memory_option, planners_option,
                               print_json, report_option, sample_option, scheduler_option,
                               seed_option, timeout_option)
from gisdsl.cli.runs import (cannot_write, check_run_options, open_store, print_grid,
                             resume_command, run_resumably, save_report, store_errors,
                             writable_folder)
from gisdsl.files import replacing

def config_from_options(planners: tuple[str, ...], nps_text: str, scenes: int, seed: int,
                        timeout: float, sample: int | None, memory_mb: int | None, clock: str,
                        sample_per_nps: int | None = None, gpp: str = "floor",
                        anytime: bool = False):
    """The campaign configuration the options of `validate` ask for (`planners` as chosen)."""
    from gisdsl.campaign.run import CampaignConfig

    return CampaignConfig.of(planners, int_list(nps_text, "--nps"), scenes, seed, timeout,
                             sample, memory_mb, clock, sample_per_nps=sample_per_nps, gpp=gpp,
                             anytime=anytime)


def anytime_by_its_own_clock(anytime: bool, clock: str, as_json: bool) -> None:
    """--anytime with --clock cpu is bad input (exit 2), as for `gisdsl plan`: an anytime
    planner stops itself by its own (wall) clock to print its best plan."""
    if anytime and clock == "cpu":
        fail("--anytime and --clock cpu do not go together",
             hint="an anytime planner stops itself by its own clock to print its best plan; "
                  "use --clock wall with --anytime", as_json=as_json)


def one_way_of_sampling(sample: int | None, sample_per_nps: int | None, as_json: bool) -> None:
    """--sample and --sample-per-nps are two samples of one campaign: exit 2 for both."""
    if sample is not None and sample_per_nps is not None:
        fail("--sample and --sample-per-nps are two ways of sampling: give one of them",
             hint=f"--sample {sample} draws {sample} situations over every n_ps together; "
                  f"--sample-per-nps {sample_per_nps} draws {sample_per_nps} at each n_ps",
             as_json=as_json)


VERDICT_STYLES = {"meets": "bold green", "fails": "bold red", "not shown": "bold yellow"}


def print_report(report, out, report_paths=None) -> None:
    for grid in report.grids:
        print_grid(out, grid)
    if report.sample:
        for line in report.sample.lines:
            out.print(line)
    out.print()
    out.print(report.verdict.text, style=VERDICT_STYLES[report.verdict.outcome])
    if report.empty_note:
        out.print(report.empty_note)
    if report.unsolved_note:
        out.print(report.unsolved_note, style="yellow")
    if report.limit and (report.limit.count or report.limit.starved):
        out.print(report.limit.text, style="yellow")
    if not report.complete:
        out.print(f"{report.stored} of {report.total} runs stored: the table covers only those.",
                  style="yellow")
    if report_paths:
        out.print(f"report: {report_paths['html']}")


@click.command("validate")
@click.argument("file", type=click.Path(dir_okay=False))
@planners_option
@click.option("--nps", "nps_text", default="4,6,8,10,12", show_default=True,
              help="The numbers of process steps to do (n_ps) of the situations.")
@click.option("--scenes", type=click.IntRange(min=1), default=250, show_default=True,
              help="Random scenes per step-set pair.")
@seed_option
@timeout_option
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="Planner runs at once [default: the cores].")
@db_option
@sample_option
@click.option("--sample-per-nps", type=click.IntRange(min=1), default=None, metavar="K",
              help="Plan K situations of each n_ps, drawn uniformly from its scene x pair "
                   "combinations (all of an n_ps that has fewer); not with --sample.")
@click.option("--width", type=click.FloatRange(0, 1, min_open=True, max_open=True), default=0.05,
              show_default=True, help="Wanted full width of the 95 % interval of a sample "
                                      "(0.05 = ±2.5 %): how many runs it needs is printed.")
@executor_option
@scheduler_option
@memory_option
@clock_option
@gpp_option
@click.option("--anytime", is_flag=True,
              help="Let anytime planners improve their plans until the timeout; every "
                   "improving plan is stored (default: each planner's first plan).")
@report_option
@click.option("--target", type=click.FloatRange(0, 1), default=0.9, show_default=True,
              help="The share of problems that must be solved within the timeout.")
@click.option("--check", "check_target", is_flag=True,
              help="Exit with code 1 unless the verdict is MEETS (a FAILS or a NOT SHOWN "
                   "verdict exits 1).")
@click.option("--quiet", is_flag=True, help="No progress output.")
@json_option
@guarded
def validate(file: str, planners: str | None, nps_text: str, scenes: int, seed: int,
             timeout: float, jobs: int | None, db: str, sample: int | None,
             sample_per_nps: int | None, width: float, executor: str, scheduler: str | None,
             memory_mb: int | None, clock: str, gpp: str, anytime: bool,
             report_dir: str | None, target: float, check_target: bool, quiet: bool,
             as_json: bool) -> None:
    """Plan every situation of FILE (or a sample) with each planner and report the share
    solved within the timeout, the makespans and the plan lengths."""
    from gisdsl.campaign.executors import make_executor
    from gisdsl.campaign.progress import progress_for
    from gisdsl.campaign.sites import prepare
    from gisdsl.report.page import report_for

    int_list(nps_text, "--nps")  # a bad --nps is told before anything is loaded
    one_way_of_sampling(sample, sample_per_nps, as_json)
    anytime_by_its_own_clock(anytime, clock, as_json)
    chosen, left_out = check_run_options(file, planners, executor, scheduler, report_dir,
                                         as_json)
    site = load_site(file, as_json)
    config = config_from_options(chosen, nps_text, scenes, seed, timeout, sample, memory_mb, clock,
                                 sample_per_nps, gpp, anytime)
    campaign = prepare(site, config, path=file)
    _check_population(campaign, len(site.scenario.steps), file, as_json)
    runner = make_executor(executor, jobs, scheduler)
    resume = resume_command(file, campaign.config, db, executor, scheduler)
    with open_store(db, as_json) as store, store_errors(db, as_json, resume):
        if not as_json and not quiet:
            _announce(campaign, store, runner, db, left_out)
        progress = progress_for(campaign.config.planners, enabled=not quiet,
                                stream=sys.stderr)
        stats = run_resumably(lambda: campaign.run(store, runner, progress=progress),
                              lambda: store.count(campaign.id), campaign.total, db, resume,
                              as_json)
        report = report_for(store.campaign(campaign.id), store.runs(campaign.id, plans=False),
                            target=target, width=width, store=store)
    paths = save_report(report, report_dir, as_json)
    if as_json:
        print_json({"ok": True, "db": db, "resume": resume,
                    "report_dir": str(report_dir) if report_dir else None,
                    **stats.as_json(), **report.as_json()})
    else:
        print_report(report, console(), paths)
    if check_target and not report.verdict.meets:
        sys.exit(1)


def _check_population(campaign, steps: int, file: str, as_json: bool) -> None:
    """A campaign with no situation, or a sample larger than its situations, is bad input."""
    from gisdsl.diagnostics import plural

    config = campaign.config
    if campaign.population == 0:
        every = ",".join(map(str, range(1, min(steps, 12) + 1)))  # a long process: the first 12
        fail(f"the site has no situation with n_ps in {', '.join(map(str, config.nps))}",
             hint=f"its process has {plural(steps, 'step')}, so n_ps is from 1 to {steps}; "
                  f"`gisdsl situations {file} --count-only --nps {every}` counts them per n_ps",
             as_json=as_json)
    if config.sample and config.sample > campaign.population:
        fail(f"--sample {config.sample} is more than the {campaign.population} situations of "
             "the site", hint=f"use --sample {campaign.population} or less, or leave --sample "
             "out", as_json=as_json)


def _announce(campaign, store, runner, db: str, left_out) -> None:
    """What is about to run, on stderr: the runs, how many are stored, where they go."""
    err = console(stderr=True)
    config = campaign.config
    already = store.count(campaign.id) if store.campaign(campaign.id) else 0
    of = f" (sampled from {campaign.population:,})" if config.sample else (
        f" ({config.sample_per_nps:,} per n_ps, sampled from {campaign.population:,})"
        if config.sample_per_nps else "")
    planners = len(config.planners)
    err.print(f"campaign {campaign.id}: {campaign.source.count():,} situations{of} x "
              f"{planners} planner{'s' * (planners != 1)} = {campaign.total:,} runs "
              f"({already:,} stored), {runner.describe()}, results in {db}")
    for name, reason in left_out:
        err.print(f"note: --planners all leaves out {name}: {reason}")
    for n, size in getattr(campaign.source, "short_strata", dict)().items():
        err.print(f"note: n_ps = {n} has {f'only {size:,}' if size else 'no'} "
                  f"situation{'s' * (size != 1)}, fewer than --sample-per-nps "
                  f"{config.sample_per_nps}" + (": every one of them is planned" if size else ""))
    if getattr(campaign.source, "scenes_short", False):
        err.print(f"note: the site has only {len(campaign.source.scene_set)} distinct "
                  f"scenes, fewer than --scenes {config.scenes}: every one of them is used")


@click.command("results")
@click.argument("db", type=click.Path(dir_okay=False))
@click.option("--campaign", "ident", default=None, help="A campaign id (or a unique prefix).")
@click.option("--csv", "csv_file", type=click.Path(dir_okay=False), default=None,
              help="Write the runs as CSV into FILE ('-' for the standard output).")
@click.option("--found-csv", "found_file", type=click.Path(dir_okay=False), default=None,
              help="Write every improving plan of each run (when found, makespan, actions, "
                   "what VAL and the floor check said) as CSV into FILE ('-' for the "
                   "standard output).")
@report_option
@click.option("--target", type=click.FloatRange(0, 1), default=0.9, show_default=True,
              help="The share of problems that must be solved.")
@json_option
@guarded
def results(db: str, ident: str | None, csv_file: str | None, found_file: str | None,
            report_dir: str | None, target: float, as_json: bool) -> None:
    """List the campaigns of a results file, or show and export one campaign's runs."""
    from gisdsl.report.page import report_for

    if csv_file == "-" and found_file == "-":
        fail("--csv - and --found-csv - would mix two tables on the standard output",
             hint="write one of them into a file", as_json=as_json)
    if not Path(db).is_file():
        fail(f"no such results file: {db}",
             hint=f"run `gisdsl validate SITE.gis --db {db}` first, or check the path",
             as_json=as_json)
    if report_dir:
        writable_folder(report_dir, as_json)
    with open_store(db, as_json, hint="`gisdsl results` reads a file that `gisdsl validate "
                    "--db FILE` wrote; check the path", readonly=True) as store, \
            store_errors(db, as_json):
        campaigns = store.campaigns()
        chosen = _chosen_campaign(store, campaigns, ident, db, report_dir, as_json)
        if csv_file:
            _export_csv(store, [chosen] if chosen else campaigns, csv_file, as_json)
        if found_file:
            _export_csv(store, [chosen] if chosen else campaigns, found_file, as_json,
                        found=True)
        if chosen is None:
            from gisdsl.simulate.store import simulations_in

            simulations = simulations_in(store.db)
            if as_json:
                print_json({"ok": True, "db": db, "campaigns": [c.as_json() for c in campaigns],
                            "simulations": [s.as_json() for s in simulations]})
            elif "-" not in (csv_file, found_file):
                if campaigns or not simulations:
                    print_grid(console(), campaigns_grid(db, campaigns))
                if simulations:
                    print_grid(console(), simulations_grid(db, simulations))
            return

        runs = store.runs(chosen.id, plans=as_json)
        report = report_for(chosen, runs, target=target, store=store)
    paths = save_report(report, report_dir, as_json)
    if as_json:
        print_json({"ok": True, "db": db, **report.as_json(),
                    "runs": [r.as_json() for r in runs]})
    elif "-" not in (csv_file, found_file):
        out = console()
        out.print(f"campaign {chosen.id}: {chosen.site} ({chosen.source}), "
                  f"{chosen.stored} of {chosen.total} runs")
        print_report(report, out, paths)


def _chosen_campaign(store, campaigns, ident: str | None, db: str, report_dir: str | None,
                     as_json: bool):
    """The campaign named by --campaign (an id or a unique prefix), the only one when a
    report is asked for, or None for all of them."""
    chosen = None
    if ident is not None:
        chosen = store.campaign(ident)
        if chosen is None:
            fail(f"no campaign {ident!r} in {db}" if not any(
                c.id.startswith(ident) for c in campaigns) else
                f"{ident!r} names more than one campaign", hint="`gisdsl results "
                f"{db}` lists the campaigns", as_json=as_json)
    elif len(campaigns) == 1 and report_dir:
        chosen = campaigns[0]
    if report_dir and chosen is None:
        fail("--report needs one campaign", hint="add --campaign ID", as_json=as_json)
    return chosen


def _export_csv(store, campaigns, csv_file: str, as_json: bool, found: bool = False) -> None:
    """The runs of the campaigns (`found`: their improving plans, the table found_plan) as
    one CSV table (one header), into a file or stdout (-)."""
    from gisdsl.campaign.store import write_csv, write_found_csv

    def rows(campaign):
        if found:
            return [p for plans in store.found_plans(campaign.id).values() for p in plans]
        return store.runs(campaign.id)

    def write(stream) -> int:
        table = write_found_csv if found else write_csv
        return sum(table(rows(c), stream, c.id, header=(n == 0))
                   for n, c in enumerate(campaigns))

    if csv_file == "-":
        written = write(sys.stdout)
    else:
        try:  # the whole table, or the file as it was
            with replacing(csv_file) as (tmp,), open(tmp, "w", newline="") as stream:
                written = write(stream)
        except OSError as exc:
            cannot_write(csv_file, exc, "--found-csv" if found else "--csv", as_json)
    if csv_file != "-" and not as_json:
        click.echo(f"{written} {'plans' if found else 'runs'} written to {csv_file}", err=True)


def sample_text(config: dict) -> str:
    """What a campaign samples: `60`, `20 per n_ps`, or `all`."""
    if config.get("sample_per_nps"):
        return f"{config['sample_per_nps']} per n_ps"
    return str(config.get("sample") or "all")


def campaigns_grid(db: str, campaigns):
    """The campaigns of a results file, each with its full id (what --campaign takes)."""
    from gisdsl.report.tables import Grid

    rows = []
    for c in campaigns:
        cfg = c.config
        rows.append((c.id, c.site, c.source, f"{c.stored}/{c.total}", ",".join(cfg["planners"]),
                     ",".join(map(str, cfg["nps"])), str(cfg["scenes"]),
                     sample_text(cfg),
                     f"{cfg['timeout']:g}" + (" cpu" if cfg.get("clock") == "cpu" else "")))
    return Grid(f"campaigns in {db}", ("id", "site", "source", "runs", "planners", "n_ps",
                                       "scenes", "sample", "timeout"), tuple(rows),
                note="show one with: gisdsl results FILE --campaign ID (or a unique prefix)"
                if campaigns else "no campaign yet", across="setting", numeric=False)


def simulations_grid(db: str, simulations):
    """The simulations of a results file (`gisdsl simulate --db`), with what sets each
    apart; its own command shows one (the same options reach it and resume it)."""
    from gisdsl.report.tables import Grid

    rows = []
    for s in simulations:
        cfg = s.config
        start = "main" if cfg.get("nps") is None else "n_ps " + ",".join(map(str, cfg["nps"]))
        rows.append((s.id, s.site, s.source, f"{s.stored}/{s.total}", ",".join(cfg["planners"]),
                     start, str(cfg["runs"]), cfg.get("replan", "blocking"),
                     f"{cfg['timeout']:g}" + (" cpu" if cfg.get("clock") == "cpu" else "")))
    return Grid(f"simulations in {db}", ("id", "site", "source", "runs", "planners", "start",
                                         "runs each", "re-plan", "timeout"), tuple(rows),
                note="show one with: gisdsl simulate SITE and its options --db FILE (what is "
                "stored is not run again)", across="setting", numeric=False)


COMMANDS = [validate, results]
