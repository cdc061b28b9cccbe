"""The `gisdsl` command: one sub-command per stage of the pipeline.

Each sub-command lives in its own module; this group only gathers them.
"""

from __future__ import annotations

import errno
import os
import signal
import sys
from typing import Callable

import click

from gisdsl import __version__


def _check():
    from gisdsl.cli import check
    return check.COMMANDS


def _fmt():
    from gisdsl.cli import fmt
    return fmt.COMMANDS


def _lsp():
    from gisdsl.cli import lsp
    return lsp.COMMANDS


def _compile():
    from gisdsl.cli import compile
    return compile.COMMANDS


def _plugins():
    from gisdsl.cli import plugins
    return plugins.COMMANDS


def _situations():
    from gisdsl.cli import situations
    return situations.COMMANDS


def _explain():
    from gisdsl.cli import explain
    return explain.COMMANDS


def _plan():
    from gisdsl.cli import plan
    return plan.COMMANDS


def _validate():
    from gisdsl.cli import validate
    return validate.COMMANDS


def _simulate():
    from gisdsl.cli import simulate
    return simulate.COMMANDS


def _export():
    from gisdsl.cli import export
    return export.COMMANDS


# Each command, in the order of the pipeline, and the module that defines it. A module is
# imported only when its command runs (or for --help), so `gisdsl --version` or `gisdsl
# results` does not pay for networkx, the emitter or the planners.
COMMANDS: dict[str, Callable[[], list[click.Command]]] = {
    "check": _check, "fmt": _fmt, "lsp": _lsp, "compile": _compile, "plugins": _plugins,
    "graph": _situations, "situations": _situations, "explain": _explain, "plan": _plan,
    "planners": _plan, "validate": _validate, "results": _validate, "simulate": _simulate,
    "export": _export,
}


# Every exit code of every command: one table, shown by `gisdsl --help` and in the README.
EXIT_CODES = (
    (0, "success: the site checks clean (warnings allowed), the files are written, plan found "
        "a valid plan, validate --check: the verdict is MEETS"),
    (1, "plan, export: no valid plan (the status says why); validate --check: the verdict is FAILS or NOT SHOWN; "
        "fmt --check: a file would change; planners install: a build failed (nothing of it "
        "installed); an internal error (a bug in gisdsl)"),
    (2, "bad input: a file with errors, check --strict with warnings, an unknown option, "
        "planner or campaign, an output path that cannot be written; planners install: a "
        "missing prerequisite or a source that does not match its pin"),
    (130, "interrupted (Ctrl-C or SIGTERM); validate and simulate print how to resume, and "
          "every stored run is kept"),
    (141, "the output was cut: the reader of a pipe went away (`gisdsl ... | head -1`)"),
)
EXIT_INTERRUPTED = 130  # 128 + SIGINT
EXIT_PIPE_CLOSED = 141  # 128 + SIGPIPE, what a shell reports for a program a pipe ended


class PipeClosed(Exception):
    """The reader of stdout (or stderr) went away. Not an OSError, so click does not turn it
    into its exit code 1, which means "no plan" or "target not met" here."""


def _pipe_guarded(call):
    try:
        return call()
    except OSError as exc:
        if exc.errno == errno.EPIPE:
            raise PipeClosed() from None
        raise


def _epilog() -> str:
    rows = "\n".join(f"  {code:<5}{meaning}" for code, meaning in EXIT_CODES)
    return f"\b\nExit codes (every command):\n{rows}"


class _Commands(click.Group):
    def make_context(self, *args, **kwargs) -> click.Context:  # --help, --version, usage errors
        return _pipe_guarded(lambda: super(_Commands, self).make_context(*args, **kwargs))

    def invoke(self, ctx: click.Context):  # every command and its own --help
        try:
            return _pipe_guarded(lambda: super(_Commands, self).invoke(ctx))
        except KeyboardInterrupt:  # click's own answer is "Aborted!" and 1, the "no plan" code
            click.echo("interrupted", err=True)
            sys.exit(EXIT_INTERRUPTED)

    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(COMMANDS)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        commands = COMMANDS.get(name)
        if commands is None:
            return None
        return next(c for c in commands() if c.name == name)


@click.group(cls=_Commands, context_settings={"help_option_names": ["-h", "--help"]},
             epilog=_epilog())
@click.version_option(__version__, prog_name="gisdsl")
def cli() -> None:
    """Compile a .gis site to temporal PDDL, plan for it and validate the plans."""


def main() -> None:
    """The console script. An unexpected failure is a bug in gisdsl: say so in one line
    (with `GISDSL_DEBUG=1` for the traceback) instead of dumping a traceback on a user.
    Output cut by a closed pipe ends quietly with 141, whenever it is noticed."""
    _interrupt_on_sigterm()
    try:
        try:
            cli(prog_name="gisdsl", standalone_mode=True)
        finally:
            _flush()  # a closed pipe noticed now, not by the interpreter at shutdown
    except PipeClosed:
        _exit_pipe_closed()
    except SystemExit:
        raise
    except Exception as exc:  # pragma: no cover - only reached through a bug
        if os.environ.get("GISDSL_DEBUG"):
            raise
        click.echo(f"internal error: {type(exc).__name__}: {exc}\n"
                   "  this is a bug in gisdsl; run again with GISDSL_DEBUG=1 for the traceback "
                   "and report it", err=True)
        sys.exit(1)


def _interrupt_on_sigterm() -> None:
    """SIGTERM (`kill`, `timeout`, a job scheduler) ends a command as Ctrl-C does: the
    planners it runs are killed (a portfolio's members too), the stored runs stay, and it
    exits 130. Python's default would end it at once and leave its planners running: each
    has a session of its own, out of reach of a signal to this process's group."""
    def interrupted(signum, frame):
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, interrupted)


def _flush() -> None:
    for stream in (sys.stdout, sys.stderr):
        if not stream.closed:  # the language server closes stdout when its client exits
            _pipe_guarded(stream.flush)


def _exit_pipe_closed() -> None:
    """Exit 141 without a message. Python flushes stdout and stderr again at shutdown: point
    both at /dev/null first (as the Python docs advise for SIGPIPE), so that the data still
    buffered for the closed pipe is dropped instead of reported."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    for stream in (sys.stdout, sys.stderr):
        try:
            os.dup2(devnull, stream.fileno())
        except (OSError, ValueError):  # a stream without a file descriptor (a test runner)
            pass
    sys.exit(EXIT_PIPE_CLOSED)
