"""What every command shares: a console that is rich on a terminal and plain when piped,
`--json` output, and the rule that bad input ends with exit code 2 and never a traceback."""

from __future__ import annotations

import errno
import functools
import json
import os
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable

import click
from rich.console import Console

from gisdsl.cli import EXIT_INTERRUPTED
from gisdsl.diagnostics import Diagnostic, GisError, plural, render
from gisdsl.vocabulary import FLOOR, GPP_DOMAINS

EXIT_BAD_INPUT = 2
# shared by `plan` and `validate`, so that the two say the same (one unit, one clock)
CLOCKS = ("wall", "cpu")  # gisdsl.planners.isolate.CLOCKS, without importing the planners
MEMORY_HELP = ("Address-space limit of each planner run, in MiB (1 MiB = 1,048,576 bytes); "
               "at least 16 [default: 4096, or half the machine's memory if that is less].")
CLOCK_HELP = ("What the timeout limits: wall-clock time (as published), or the CPU time of the "
              "planner's whole process tree, which a loaded machine does not change (with a "
              "wall-clock backstop of 5 x timeout + grace).")

# the options the commands share, each declared once so that it reads the same everywhere
timeout_option = click.option("--timeout", type=click.FloatRange(min=0.1), default=10.0,
                              show_default=True, help="Seconds each planner gets for each problem.")
seed_option = click.option("--seed", type=int, default=1, show_default=True,
                           help="Seed of everything drawn at random (scenes, samples, noise, "
                                "failures) and of every planner run.")
sample_option = click.option("--sample", type=click.IntRange(min=1), default=None,
                             help="Only K situations, drawn uniformly from all scene x pair "
                                  "combinations.")
db_option = click.option("--db", default="results.sqlite", show_default=True,
                         type=click.Path(dir_okay=False),
                         help="SQLite file of the results; running the same command again "
                              "resumes.")
report_option = click.option("--report", "report_dir", type=click.Path(file_okay=False),
                             default=None, help="Write the report (HTML and Markdown, with its "
                                                "figures) into DIR.")
planners_option = click.option("--planners", help="Comma-separated planners, or `all` for every "
                                                  "available one [default: the available ones "
                                                  "among kairos, lpg, aries]; `plan` runs them "
                                                  "at once, as one portfolio (without it, "
                                                  "--planner). `portfolio:A+B` is one planner: "
                                                  "A and B at once.")
memory_option = click.option("--memory", "memory_mb", type=click.IntRange(min=16), default=None,
                             help=MEMORY_HELP)
clock_option = click.option("--clock", type=click.Choice(CLOCKS), default="wall",
                            show_default=True, help=CLOCK_HELP)
executor_option = click.option("--executor", type=click.Choice(["local", "dask"]),
                               default="local", show_default=True,
                               help="Worker processes on this machine, or dask.distributed.")
gpp_option = click.option(
    "--gpp", type=click.Choice(GPP_DOMAINS), default=FLOOR, show_default=True,
    help="The domain: floor-sound (no plan leaves a part under an assembly; "
         "docs/gpp-domain.md), or as published, for fidelity to the study.")
scheduler_option = click.option("--scheduler", metavar="ADDRESS", default=None,
                                help="Dask scheduler address [default: a LocalCluster of "
                                     "--jobs workers].")


class _Console(Console):
    def on_broken_pipe(self) -> None:
        """Rich exits 1 on a closed pipe, the code of "no plan" here: let the error through to
        `gisdsl.cli.main`, which ends every command the same way (quietly, 141)."""
        self.quiet = True
        raise BrokenPipeError(errno.EPIPE, os.strerror(errno.EPIPE))


def console(stderr: bool = False) -> Console:
    """Rich on a terminal; plain text, no colour, no wrapping when piped into a file.

    Every string is printed as it is: no console markup, no emoji codes. So a path, a title
    or a name a user wrote (`out[/]`, `[red]`, `:smile:`) is never read as a style, which
    crashed on `[/]` and dropped `[red]`. A command styles its own words with `style=` or a
    `rich.text.Text`; tables and their titles are plain text the same way."""
    stream = sys.stderr if stderr else sys.stdout
    tty = stream.isatty()
    return _Console(file=stream, force_terminal=tty, no_color=not tty, soft_wrap=not tty,
                    highlight=False, markup=False, emoji=False, width=None if tty else 120)


def invoked_program() -> list[str]:
    """The program as it was invoked, for a command line to print (a resume command): the
    script's path as typed (`.venv/bin/gisdsl` after `make demo`; a bare `gisdsl` only when
    it was found on PATH), or `python -m gisdsl` when it was started through Python."""
    argv0 = sys.argv[0] if sys.argv else ""
    if not argv0 or argv0 == "-c" or Path(argv0).name in ("__main__.py", "-m"):
        return [sys.executable, "-m", "gisdsl"]
    return [argv0]


def print_json(data: Any) -> None:
    """The JSON of a result; its counts exact however many digits they have (Python refuses
    to print an int of more than 4,300 digits unless asked: a count of situations can be)."""
    limit = sys.get_int_max_str_digits()
    sys.set_int_max_str_digits(0)
    try:
        text = json.dumps(data, indent=2, sort_keys=False, default=str)
    finally:
        sys.set_int_max_str_digits(limit)
    click.echo(text)


def print_diagnostics(diagnostics: list[Diagnostic], sources: dict[str, str] | None = None,
                      stream=None) -> None:
    stream = stream or sys.stderr
    for d in diagnostics:
        print(render(d, sources), file=stream)
    # the totals count what a `more-errors` (`more-warnings`) diagnostic stands for
    errors = sum(d.counted for d in diagnostics if d.is_error)
    warnings = sum(d.counted for d in diagnostics) - errors
    if errors or warnings:
        parts = []
        if errors:
            parts.append(plural(errors, "error"))
        if warnings:
            parts.append(plural(warnings, "warning"))
        print(", ".join(parts), file=stream)


def json_option(func: Callable) -> Callable:
    return click.option("--json", "as_json", is_flag=True,
                        help="Print the result as JSON, for scripts.")(func)


def fail(message: str, hint: str | None = None, as_json: bool = False) -> None:
    """End a command on bad input: a clear message, exit code 2."""
    if as_json:
        print_json({"ok": False, "diagnostics": [{"severity": "error", "message": message,
                                                  **({"hint": hint} if hint else {})}]})
    else:
        click.echo(f"error: {message}", err=True)
        if hint:
            click.echo(f"  hint: {hint}", err=True)
    sys.exit(EXIT_BAD_INPUT)


def guarded(func: Callable) -> Callable:
    """Turn a `GisError` into located messages and exit 2; no traceback ever reaches a user."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        as_json = kwargs.get("as_json", False)
        try:
            return func(*args, **kwargs)
        except GisError as exc:
            sources = getattr(exc, "sources", None)
            if as_json:
                print_json({"ok": False, "diagnostics": [d.as_json() for d in exc.diagnostics]})
            else:
                print_diagnostics(exc.diagnostics, sources)
            sys.exit(EXIT_BAD_INPUT)
        except KeyboardInterrupt:
            click.echo("interrupted", err=True)
            sys.exit(EXIT_INTERRUPTED)
        except OSError as exc:  # a path the user gave cannot be read or written
            if not getattr(exc, "filename", None):
                raise
            reason = exc.strerror or type(exc).__name__
            fail(f"cannot use `{exc.filename}`: {reason}", hint=io_hint(exc), as_json=as_json)

    return wrapper


def io_hint(exc: OSError) -> str:
    """What to do about a file that cannot be written, by why."""
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return ("the disk is full: free some space or write somewhere else; a file that was "
                "there is left as it was (gisdsl replaces a file only once it is whole)")
    if exc.errno == errno.EROFS:
        return "the file system is read-only: write somewhere else"
    return "check that the folder exists and that you may write there"


def _cannot_create_in(folder: Path) -> str | None:
    """Why no file can be created in `folder` (None when one can). A real file is tried, since
    `os.access` says yes to root on a read-only file system or in /proc."""
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        return exc.strerror or type(exc).__name__
    return None


def unwritable(path: str | Path, folder: bool = False, create: bool = False) -> str | None:
    """Why an output `path` cannot be written, checked before any work is done; None when it
    can. Every command that writes a file or a folder asks this one question.

    A file (`folder=False`) goes into a folder that must exist, unless `create` (then the
    nearest folder that exists must take new files). A folder (`folder=True`) is created with
    its parents when missing, so the nearest existing folder must take new files; when it
    exists, so must its `problems/` (where `situations -o` writes).
    """
    path = Path(path).expanduser()
    if not folder:
        if path.is_dir():
            return "it is a folder"
        parent = path.parent
        if not create and not parent.exists():
            return f"the folder {parent} does not exist"
        if parent.exists() and not parent.is_dir():
            return f"{parent} is a file, not a folder"
        if path.exists() and not os.access(path, os.W_OK):
            return os.strerror(errno.EACCES).lower()
        if parent.exists():
            reason = _cannot_create_in(parent)
            return f"{parent}: {reason.lower()} (it does not take new files)" if reason else None
        path = parent
    nearest = path
    while not nearest.exists() and nearest != nearest.parent:
        nearest = nearest.parent
    if not nearest.is_dir():
        return f"{nearest} is a file, not a folder"
    for inner in (nearest, nearest / "problems") if nearest == path else (nearest,):
        if inner.is_dir():
            reason = _cannot_create_in(inner)
            if reason:
                return f"{inner}: {reason.lower()} (it does not take new files)"
    return None


def check_writable(path: str, as_json: bool, folder: bool = False, create: bool = False,
                   hint: str | None = None) -> None:
    """End the command with exit code 2 when the output `path` cannot be written."""
    reason = unwritable(path, folder, create)
    if reason:
        hint = hint or ("create the folder first, or pick another path" if "does not exist" in reason
                        else "pick a path in a folder you may write in")
        fail(f"cannot write {path}: {reason}", hint=hint, as_json=as_json)


def int_list(value: str, what: str) -> tuple[int, ...]:
    """`4,6,8` for an option such as --nps: whole numbers of 1 or more, each once."""
    try:
        out = tuple(int(v) for v in value.split(",") if v.strip())
    except ValueError:
        raise click.BadParameter(f"{what} is a comma-separated list of whole numbers, "
                                 f"such as 4,6,8") from None
    if not out or any(v < 1 for v in out):
        raise click.BadParameter(f"{what} needs at least one number, each 1 or more")
    return tuple(dict.fromkeys(out))


def load_site(path: str, as_json: bool, strict: bool = False):
    """Parse and check a `.gis` file for a command: its `Site`, with the warnings printed
    (with their source lines) unless the command prints JSON. Errors end the command
    through `guarded`."""
    from gisdsl.check import load
    from gisdsl.parse import read_source

    site = load(path, strict=strict)
    if site.warnings and not as_json:
        print_diagnostics(list(site.warnings), {site.scenario.uri: read_source(path)})
    return site
