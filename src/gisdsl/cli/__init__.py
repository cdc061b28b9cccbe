"""The `gisdsl` command: one sub-command per stage of the pipeline.

Each sub-command lives in its own module; this group only gathers them.
"""

from __future__ import annotations

import importlib
import os
import sys

import click

from gisdsl import __version__

# module name -> the click commands it defines (a module that is missing is skipped, so a
# half-built stage never takes the whole command down).
COMMAND_MODULES = (
    "gisdsl.cli.check",
    "gisdsl.cli.compile",
    "gisdsl.cli.plugins",
    "gisdsl.cli.situations",
    "gisdsl.cli.plan",
    "gisdsl.cli.validate",
)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="gisdsl")
def cli() -> None:
    """Compile a .gis site to temporal PDDL, plan for it and validate the plans."""


def _load_commands() -> None:
    for module_name in COMMAND_MODULES:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name == module_name:
                continue
            raise
        for command in getattr(module, "COMMANDS", ()):
            cli.add_command(command)


_load_commands()


def main() -> None:
    """The console script. An unexpected failure is a bug in gisdsl: say so in one line
    (with `GISDSL_DEBUG=1` for the traceback) instead of dumping a traceback on a user."""
    try:
        cli(prog_name="gisdsl", standalone_mode=True)
    except SystemExit:
        raise
    except Exception as exc:  # pragma: no cover - only reached through a bug
        if os.environ.get("GISDSL_DEBUG"):
            raise
        click.echo(f"internal error: {type(exc).__name__}: {exc}\n"
                   "  this is a bug in gisdsl; run again with GISDSL_DEBUG=1 for the traceback "
                   "and report it", err=True)
        sys.exit(1)
