"""What every command shares: a console that is rich on a terminal and plain when piped,
`--json` output, and the rule that bad input ends with exit code 2 and never a traceback."""

from __future__ import annotations

import functools
import json
import sys
from typing import Any, Callable

import click
from rich.console import Console

from gisdsl.diagnostics import Diagnostic, GisError, render

EXIT_BAD_INPUT = 2


def console(stderr: bool = False) -> Console:
    """Rich on a terminal; plain text, no colour, no wrapping when piped into a file."""
    stream = sys.stderr if stderr else sys.stdout
    tty = stream.isatty()
    return Console(file=stream, force_terminal=tty, no_color=not tty, soft_wrap=not tty,
                   highlight=False, width=None if tty else 120)


def print_json(data: Any) -> None:
    click.echo(json.dumps(data, indent=2, sort_keys=False, default=str))


def print_diagnostics(diagnostics: list[Diagnostic], sources: dict[str, str] | None = None,
                      stream=None) -> None:
    stream = stream or sys.stderr
    for d in diagnostics:
        print(render(d, sources), file=stream)
    errors = sum(d.is_error for d in diagnostics)
    warnings = len(diagnostics) - errors
    if errors or warnings:
        parts = []
        if errors:
            parts.append(f"{errors} error{'s' * (errors != 1)}")
        if warnings:
            parts.append(f"{warnings} warning{'s' * (warnings != 1)}")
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
            sys.exit(130)
        except OSError as exc:  # a path the user gave cannot be read or written
            if not getattr(exc, "filename", None):
                raise
            reason = exc.strerror or type(exc).__name__
            fail(f"cannot use `{exc.filename}`: {reason}",
                 hint="check that the folder exists and that you may write there",
                 as_json=as_json)

    return wrapper
