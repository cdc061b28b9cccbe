"""`gisdsl validate`: plan every situation of a site with a portfolio of planners and say
whether temporal planning can be trusted there under the deadline; `gisdsl results`: what a
results file holds."""

from __future__ import annotations

import contextlib
import errno
import os
import shlex
import sqlite3
import sys
from pathlib import Path

import click

from gisdsl.cli.output import (check_writable, clock_option, console, executor_option, fail,
                               guarded, int_list, invoked_program, io_hint, json_option,
                               load_site, memory_option, print_json, scheduler_option)
from gisdsl.files import replacing

EXIT_INTERRUPTED = 130


def _names(value: str | None) -> tuple[str, ...] | None:
    if value is None:
        return None
    out = tuple(dict.fromkeys(v.strip() for v in value.split(",") if v.strip()))
    if not out:
        raise click.BadParameter("name at least one planner")
    return out


def config_from_options(planners: tuple[str, ...], nps_text: str, scenes: int, seed: int,
                        timeout: float, sample: int | None, memory_mb: int | None, clock: str):
    """The campaign configuration the options of `validate` ask for (`planners` as chosen)."""
    from gisdsl.campaign.run import CampaignConfig

    return CampaignConfig.of(planners, int_list(nps_text, "--nps"), scenes, seed, timeout,
                             sample, memory_mb, clock)


def resume_command(file: str, config, db: str, executor: str, scheduler: str | None,
                   command: str = "validate") -> str:
    """The command line that reaches the same campaign again (same id, so it resumes),
    starting with the program as it was invoked; the configuration (a campaign's or a
    simulation's) writes its own options (`argv`)."""
    argv = [*invoked_program(), command, file, *config.argv(), "--db", db]
    if executor != "local":
        argv += ["--executor", executor] + (["--scheduler", scheduler] if scheduler else [])
    return shlex.join(argv)


def _reason(exc: BaseException) -> str:
    """`No such file or directory`, not `[Errno 2] No such file or directory: 'x'`."""
    return (exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)) or \
        type(exc).__name__


def store_trouble(db: str, exc: BaseException, resume: str | None = None) -> tuple[str, str]:
    """What is wrong with a results file that failed, and what to do, by SQLite's error
    (a damaged file is not a full disk): the message and the hint."""
    reason = _reason(exc)
    name = getattr(exc, "sqlite_errorname", "") or ""
    again = f" Resume with: {resume}" if resume else ""
    if _damaged(db, name):
        return (f"the results file {db} is damaged: {reason}",
                "gisdsl cannot read it: restore it from a copy, or start a new one (validate "
                f"--db NEW.sqlite); `sqlite3 {db} .recover` may save the runs it still holds")
    if name.startswith("SQLITE_FULL") or getattr(exc, "errno", None) == errno.ENOSPC:
        return (f"cannot write {db}: {reason}", "the disk is full: free some space, or give "
                f"--db a file on another disk; what was stored stays there.{again}")
    if name.startswith(("SQLITE_READONLY", "SQLITE_CANTOPEN", "SQLITE_PERM")) or getattr(
            exc, "errno", None) in (errno.EROFS, errno.EACCES, errno.EPERM):
        return (f"cannot write {db}: {reason}", "give --db a file you can write to (a "
                f"folder that takes new files); what was stored stays there.{again}")
    return (f"cannot use {db}: {reason}", "check the file and the disk it is on; what was "
            f"stored stays there.{again}")


def _damaged(db: str, errorname: str) -> bool:
    """An SQLite file whose pages do not read back; a file that is no SQLite at all (no
    SQLite header: a text file given by mistake) is not "damaged"."""
    if errorname.startswith("SQLITE_CORRUPT"):
        return True
    if not errorname.startswith("SQLITE_NOTADB"):
        return False
    try:
        with open(db, "rb") as f:
            return f.read(16) == b"SQLite format 3\x00"
    except OSError:
        return False


@contextlib.contextmanager
def store_errors(db: str, as_json: bool, resume: str | None = None):
    """A results file that fails while it is read or written ends the command with exit 2,
    saying what is wrong with it: never an internal error."""
    try:
        yield
    except sqlite3.Error as exc:
        message, hint = store_trouble(db, exc, resume)
        fail(message, hint=hint, as_json=as_json)


def open_store(db: str, as_json: bool, hint: str | None = None, kind=None,
               readonly: bool = False):
    """The results file (a `kind` of store: the campaign's by default; `readonly`: only
    read, as `results` does), or exit 2 when it is not one (a folder, not SQLite, damaged,
    read-only)."""
    from gisdsl.campaign.store import Store

    kind = kind or Store

    folder = Path(db).absolute().parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        fail(f"cannot use {db} as a results file: {folder} is a file, not a folder",
             hint=hint or "give --db a file name in a folder (missing folders are created)",
             as_json=as_json)
    try:
        return kind(db, readonly=True) if readonly else kind(db)
    except (sqlite3.Error, OSError) as exc:
        if _damaged(db, getattr(exc, "sqlite_errorname", "") or ""):
            fail(*store_trouble(db, exc), as_json=as_json)
        fail(f"cannot use {db} as a results file: {_reason(exc)}",
             hint=hint or "give --db a new file name, or a results file gisdsl wrote",
             as_json=as_json)


def writable_folder(path: str, as_json: bool) -> None:
    """Make sure the report can be written into `path` (created when missing), before any
    planning: a campaign of an hour must not end on a folder it cannot write."""
    check_writable(path, as_json, folder=True,
                   hint="give --report a folder you can write to (it is created if missing)")


def _cannot_write(path: str, exc: OSError, option: str, as_json: bool) -> None:
    hints = {"--report": "give --report a folder you can write to (it is created if missing)",
             "--csv": "give --csv a file in a folder that exists and you can write to, or "
                      "--csv - for the standard output"}
    hint = io_hint(exc) if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EROFS) else hints[option]
    fail(f"cannot write {path}: {_reason(exc)}", hint=hint, as_json=as_json)


def save_report(report, report_dir: str | None, as_json: bool, write=None):
    """The report's files (written by `write`: a campaign's report by default), or exit 2
    saying why they cannot be written."""
    from gisdsl.report.page import write_report

    if not report_dir:
        return None
    try:
        return (write or write_report)(report, report_dir)
    except OSError as exc:
        _cannot_write(getattr(exc, "filename", None) or report_dir, exc, "--report", as_json)


def table_width(out) -> int | None:
    """The columns a table may take: the terminal's; when piped, COLUMNS if it is set, else
    no limit (a table in a log file is as wide as it needs, nothing wraps a line)."""
    if out.is_terminal:
        return out.width
    columns = os.environ.get("COLUMNS", "").strip()
    return int(columns) if columns.isdigit() and int(columns) > 0 else None


def print_grid(out, grid) -> None:
    """A grid in the published layout when it fits, else one cell a line: never cut."""
    from gisdsl.report.tables import fitted_table, natural_width

    width = table_width(out)
    table = fitted_table(grid, width)
    # `print(width=...)` cannot go past the console's own width (120 when piped): widen the
    # console for this table, then give it back its width.
    before = out.width
    out.width = width or max(natural_width(table), len(grid.title), 20)
    try:  # within a set width the caption wraps too (piped text otherwise never wraps)
        out.print(table, soft_wrap=False if width else None)
    finally:
        out.width = before


def print_report(report, out, report_paths=None) -> None:
    for grid in report.grids:
        print_grid(out, grid)
    if report.sample:
        for line in report.sample.lines:
            out.print(line)
    out.print()
    out.print(report.verdict.text, style="bold green" if report.verdict.meets else "bold red")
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


def check_run_options(file: str, planners: str | None, executor: str, scheduler: str | None,
                      report_dir: str | None, as_json: bool):
    """What `validate` and `simulate` check before any work: the site file exists, the
    planners are known and available, --scheduler goes with Dask, the report folder can be
    written. Returns the chosen planners and the ones `all` left out (exit 2 otherwise)."""
    from gisdsl.campaign.sites import choose_planners

    if not Path(file).is_file():
        fail(f"no such file: {file}", as_json=as_json)
    if scheduler and executor != "dask":
        fail("--scheduler is an address of a Dask scheduler", hint="add --executor dask",
             as_json=as_json)
    try:
        chosen, left_out = choose_planners(_names(planners), with_left_out=True)
    except ValueError as exc:
        fail(str(exc), hint="`gisdsl planners` lists the planner backends and whether each "
             "is available here", as_json=as_json)
    if report_dir:
        writable_folder(report_dir, as_json)
    return chosen, left_out


def run_resumably(run, stored, total: int, db: str, resume: str, as_json: bool):
    """`run()` the runs not stored yet; what stops it ends the command the same way for a
    campaign and a simulation: a Ctrl-C with 130 and the command that resumes, an executor
    that cannot run or a results file that cannot be written with 2 (what was stored
    stays). `stored()` counts the stored runs."""
    from gisdsl.campaign.executors import ExecutorUnavailable, WorkersFailing

    try:
        return run()
    except (ExecutorUnavailable, WorkersFailing) as exc:
        fail(str(exc), hint=f"{stored()} runs are stored; resume with: {resume}",
             as_json=as_json)
    except BrokenPipeError:  # the progress's reader went away: gisdsl.cli.main ends it
        raise
    except (sqlite3.Error, OSError) as exc:
        message, hint = store_trouble(db, exc, resume)
        fail(message, hint=hint, as_json=as_json)
    except KeyboardInterrupt:
        click.echo(f"\ninterrupted: {stored()} of {total} runs are stored in {db}. "
                   f"Resume with:\n  {resume}", err=True)
        sys.exit(EXIT_INTERRUPTED)


@click.command("validate")
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("--planners", help="Comma-separated planners, or `all` for every available one "
                                 "[default: the available ones among kairos, lpg, aries].")
@click.option("--nps", "nps_text", default="4,6,8,10,12", show_default=True,
              help="The numbers of process steps to do (n_ps) of the situations.")
@click.option("--scenes", type=click.IntRange(min=1), default=250, show_default=True,
              help="Random scenes per step-set pair.")
@click.option("--seed", type=int, default=1, show_default=True,
              help="Seed of the scenes, of the sample and of every planner run.")
@click.option("--timeout", type=click.FloatRange(min=0.1), default=10.0,
              show_default=True, help="Seconds each planner gets for each problem.")
@click.option("--jobs", type=click.IntRange(min=1), default=None,
              help="Planner runs at once [default: the cores].")
@click.option("--db", default="results.sqlite", show_default=True, type=click.Path(dir_okay=False),
              help="SQLite file of the results; running the same command again resumes.")
@click.option("--sample", type=click.IntRange(min=1), default=None,
              help="Plan K situations drawn uniformly from all scene x pair combinations.")
@click.option("--width", type=click.FloatRange(0, 1, min_open=True, max_open=True), default=0.05,
              show_default=True, help="Wanted full width of the 95 % interval of a sample "
                                      "(0.05 = ±2.5 %): how many runs it needs is printed.")
@executor_option
@scheduler_option
@memory_option
@clock_option
@click.option("--report", "report_dir", type=click.Path(file_okay=False), default=None,
              help="Write the HTML and Markdown report and the figure into DIR.")
@click.option("--target", type=click.FloatRange(0, 1), default=0.9, show_default=True,
              help="The share of problems that must be solved within the timeout.")
@click.option("--check", "check_target", is_flag=True,
              help="Exit with code 1 when the site does not meet the target.")
@click.option("--quiet", is_flag=True, help="No progress output.")
@json_option
@guarded
def validate(file: str, planners: str | None, nps_text: str, scenes: int, seed: int,
             timeout: float, jobs: int | None, db: str, sample: int | None, width: float,
             executor: str, scheduler: str | None, memory_mb: int | None, clock: str,
             report_dir: str | None, target: float, check_target: bool, quiet: bool,
             as_json: bool) -> None:
    """Plan every situation of FILE (or a sample) with each planner and report the share
    solved within the timeout, the makespans and the plan lengths."""
    from gisdsl.campaign.executors import make_executor
    from gisdsl.campaign.progress import progress_for
    from gisdsl.campaign.sites import prepare
    from gisdsl.report.page import report_for

    int_list(nps_text, "--nps")  # a bad --nps is told before anything is loaded
    chosen, left_out = check_run_options(file, planners, executor, scheduler, report_dir,
                                         as_json)
    site = load_site(file, as_json)
    config = config_from_options(chosen, nps_text, scenes, seed, timeout, sample, memory_mb, clock)
    campaign = prepare(site, config, path=file)
    _check_population(campaign, len(site.scenario.steps), file, as_json)
    runner = make_executor(executor, jobs, scheduler)
    resume = resume_command(file, campaign.config, db, executor, scheduler)
    with open_store(db, as_json) as store, store_errors(db, as_json, resume):
        if not as_json and not quiet:
            _announce(campaign, store, runner, db, left_out)
        progress = progress_for(chosen, enabled=not quiet, stream=sys.stderr)
        stats = run_resumably(lambda: campaign.run(store, runner, progress=progress),
                              lambda: store.count(campaign.id), campaign.total, db, resume,
                              as_json)
        report = report_for(store.campaign(campaign.id), store.runs(campaign.id, plans=False),
                            target=target, width=width)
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
    of = f" (sampled from {campaign.population:,})" if config.sample else ""
    planners = len(config.planners)
    err.print(f"campaign {campaign.id}: {campaign.source.count():,} situations{of} x "
              f"{planners} planner{'s' * (planners != 1)} = {campaign.total:,} runs "
              f"({already:,} stored), {runner.describe()}, results in {db}")
    for name, reason in left_out:
        err.print(f"note: --planners all leaves out {name}: {reason}")
    if getattr(campaign.source, "scenes_short", False):
        err.print(f"note: the site has only {len(campaign.source.scene_set)} distinct "
                  f"scenes, fewer than --scenes {config.scenes}: every one of them is used")


@click.command("results")
@click.argument("db", type=click.Path(dir_okay=False))
@click.option("--campaign", "ident", default=None, help="A campaign id (or a unique prefix).")
@click.option("--csv", "csv_file", type=click.Path(dir_okay=False), default=None,
              help="Write the runs as CSV into FILE ('-' for the standard output).")
@click.option("--report", "report_dir", type=click.Path(file_okay=False), default=None,
              help="Write the campaign's report into DIR.")
@click.option("--target", type=click.FloatRange(0, 1), default=0.9, show_default=True,
              help="The share of problems that must be solved.")
@json_option
@guarded
def results(db: str, ident: str | None, csv_file: str | None, report_dir: str | None,
            target: float, as_json: bool) -> None:
    """List the campaigns of a results file, or show and export one campaign's runs."""
    from gisdsl.report.page import report_for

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
        if chosen is None:
            if as_json:
                print_json({"ok": True, "db": db, "campaigns": [c.as_json() for c in campaigns]})
            elif csv_file != "-":
                print_grid(console(), campaigns_grid(db, campaigns))
            return

        runs = store.runs(chosen.id, plans=as_json)
        report = report_for(chosen, runs, target=target)
    paths = save_report(report, report_dir, as_json)
    if as_json:
        print_json({"ok": True, "db": db, **report.as_json(),
                    "runs": [r.as_json() for r in runs]})
    elif csv_file != "-":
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


def _export_csv(store, campaigns, csv_file: str, as_json: bool) -> None:
    """The runs of the campaigns as one CSV table (one header), into a file or stdout (-)."""
    from gisdsl.campaign.store import write_csv

    def write(stream) -> int:
        return sum(write_csv(store.runs(c.id), stream, c.id, header=(n == 0))
                   for n, c in enumerate(campaigns))

    if csv_file == "-":
        written = write(sys.stdout)
    else:
        try:  # the whole table, or the file as it was
            with replacing(csv_file) as (tmp,), open(tmp, "w", newline="") as stream:
                written = write(stream)
        except OSError as exc:
            _cannot_write(csv_file, exc, "--csv", as_json)
    if csv_file != "-" and not as_json:
        click.echo(f"{written} runs written to {csv_file}", err=True)


def campaigns_grid(db: str, campaigns):
    """The campaigns of a results file, each with its full id (what --campaign takes)."""
    from gisdsl.report.tables import Grid

    rows = []
    for c in campaigns:
        cfg = c.config
        rows.append((c.id, c.site, c.source, f"{c.stored}/{c.total}", ",".join(cfg["planners"]),
                     ",".join(map(str, cfg["nps"])), str(cfg["scenes"]),
                     str(cfg.get("sample") or "all"),
                     f"{cfg['timeout']:g}" + (" cpu" if cfg.get("clock") == "cpu" else "")))
    return Grid(f"campaigns in {db}", ("id", "site", "source", "runs", "planners", "n_ps",
                                       "scenes", "sample", "timeout"), tuple(rows),
                note="show one with: gisdsl results FILE --campaign ID (or a unique prefix)"
                if campaigns else "no campaign yet", across="setting", numeric=False)


COMMANDS = [validate, results]
