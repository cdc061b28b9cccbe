"""The `gisdsl` command: one sub-command per stage of the pipeline.

Each sub-command lives in its own module; this group only gathers them.
"""

from __future__ import annotations

import importlib
import os
import sys

import click

from gisdsl import __version__

# Each command, in the order of the pipeline, and the module that defines it. A module is
# imported only when its command runs (or for --help), so `gisdsl --version` or `gisdsl
# results` does not pay for networkx, the emitter or the planners.
COMMANDS = {
    "check": "gisdsl.cli.check",
    "fmt": "gisdsl.cli.fmt",
    "lsp": "gisdsl.cli.lsp",
    "compile": "gisdsl.cli.compile",
    "plugins": "gisdsl.cli.plugins",
    "graph": "gisdsl.cli.situations",
    "situations": "gisdsl.cli.situations",
    "plan": "gisdsl.cli.plan",
    "planners": "gisdsl.cli.plan",
    "validate": "gisdsl.cli.validate",
    "results": "gisdsl.cli.validate",
}


class _Commands(click.Group):
    def list_commands(self, ctx: click.Context) -> list[str]:
        return list(COMMANDS)

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        module = COMMANDS.get(name)
        if module is None:
            return None
        return next(c for c in importlib.import_module(module).COMMANDS if c.name == name)


@click.group(cls=_Commands, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="gisdsl")
def cli() -> None:
    """Compile a .gis site to temporal PDDL, plan for it and validate the plans."""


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
