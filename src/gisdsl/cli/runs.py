"""What the commands that run stored campaigns share (`validate` and `simulate`): the run
options checked before any work, the results file, the report folder, the tables, and the
resumable run that a Ctrl-C or a full disk ends without losing a stored run."""

from __future__ import annotations

import os
import shlex
import sqlite3
import sys
from pathlib import Path

import click

from gisdsl.cli import EXIT_INTERRUPTED
from gisdsl.cli.output import check_writable, fail, invoked_program


def planner_names(value: str | None) -> tuple[str, ...] | None:
    if value is None:
        return None
    out = tuple(dict.fromkeys(v.strip() for v in value.split(",") if v.strip()))
    if not out:
        raise click.BadParameter("name at least one planner")
    return out


def resume_command(file: str, config, db: str, executor: str, scheduler: str | None,
                   command: str = "validate") -> str:
    """The command line that reaches the same campaign again (same id, so it resumes),
    starting with the program as it was invoked; the configuration (a campaign's or a
    simulation's) writes its own options (`argv`)."""
    argv = [*invoked_program(), command, file, *config.argv(), "--db", db]
    if executor != "local":
        argv += ["--executor", executor] + (["--scheduler", scheduler] if scheduler else [])
    return shlex.join(argv)


def reason(exc: BaseException) -> str:
    """`No such file or directory`, not `[Errno 2] No such file or directory: 'x'`."""
    return (exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)) or \
        type(exc).__name__


def open_store(db: str, as_json: bool, hint: str | None = None, kind=None):
    """The results file (a `kind` of store: the campaign's by default), or exit 2 when it
    is not one (a folder, not SQLite, read-only)."""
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
        return kind(db)
    except (sqlite3.Error, OSError) as exc:
        fail(f"cannot use {db} as a results file: {reason(exc)}",
             hint=hint or "give --db a new file name, or a results file gisdsl wrote",
             as_json=as_json)


def writable_folder(path: str, as_json: bool) -> None:
    """Make sure the report can be written into `path` (created when missing), before any
    planning: a campaign of an hour must not end on a folder it cannot write."""
    check_writable(path, as_json, folder=True,
                   hint="give --report a folder you can write to (it is created if missing)")


def cannot_write(path: str, exc: OSError, option: str, as_json: bool) -> None:
    hints = {"--report": "give --report a folder you can write to (it is created if missing)",
             "--csv": "give --csv a file in a folder that exists and you can write to, or "
                      "--csv - for the standard output"}
    fail(f"cannot write {path}: {reason(exc)}", hint=hints[option], as_json=as_json)


def save_report(report, report_dir: str | None, as_json: bool, write=None):
    """The report's files (written by `write`: a campaign's report by default), or exit 2
    saying why they cannot be written."""
    from gisdsl.report.page import write_report

    if not report_dir:
        return None
    try:
        return (write or write_report)(report, report_dir)
    except OSError as exc:
        cannot_write(getattr(exc, "filename", None) or report_dir, exc, "--report", as_json)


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
        chosen, left_out = choose_planners(planner_names(planners), with_left_out=True)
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
        fail(f"cannot write {db}: {reason(exc)}", hint="free some space or give --db a "
             f"file you can write to; what was stored stays there. Resume with: {resume}",
             as_json=as_json)
    except KeyboardInterrupt:
        click.echo(f"\ninterrupted: {stored()} of {total} runs are stored in {db}. "
                   f"Resume with:\n  {resume}", err=True)
        sys.exit(EXIT_INTERRUPTED)


__all__ = ["resume_command", "open_store", "writable_folder", "save_report", "table_width",
           "print_grid", "check_run_options", "run_resumably", "planner_names"]
