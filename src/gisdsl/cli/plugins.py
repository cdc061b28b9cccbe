"""`gisdsl plugins`: what is installed, and what each plugin adds."""

from __future__ import annotations

import sys

import click
from rich.table import Table

from gisdsl.cli.output import console, guarded, json_option, print_diagnostics, print_json
from gisdsl.plugins import action_kinds, plugin_problems, plugins


@click.command("plugins")
@json_option
@guarded
def plugins_command(as_json: bool) -> None:
    """List every plugin with its version and the action kinds and planners it adds, and
    every installed plugin that failed to load, with its error."""
    infos = plugins()
    kinds = action_kinds()
    problems = plugin_problems()
    try:
        from gisdsl.planners import planner_problems

        problems += planner_problems()
    except ImportError:  # the planner stage is optional for listing action kinds
        pass
    if as_json:
        print_json({
            "plugins": [{"name": p.name, "version": p.version, "builtin": p.builtin,
                         "hooks": list(p.hooks), "action_kinds": list(p.action_kinds),
                         "planners": list(p.backends), "error": p.error} for p in infos],
            "action_kinds": [{"name": k.name, "family": k.family, "duration": k.duration,
                              "doc": k.doc, "source": k.source} for k in kinds.values()],
            "problems": [d.as_json() for d in problems],
        })
        return
    out = console()
    table = Table(title="gisdsl plugins")
    for col in ("plugin", "version", "action kinds", "planners"):
        table.add_column(col)
    for p in infos:
        if p.error:
            table.add_row(p.name, p.version, "failed to load (below)", "-")
            continue
        table.add_row(p.name + (" (built-in)" if p.builtin else ""), p.version,
                      ", ".join(p.action_kinds) or "-", ", ".join(p.backends) or "-")
    out.print(table)
    kinds_table = Table(title="action kinds")
    for col in ("kind", "family", "duration", "from", "what it does"):
        kinds_table.add_column(col)
    for k in kinds.values():
        kinds_table.add_row(k.name, k.family, f"{k.duration:g}", k.source, k.doc)
    out.print(kinds_table)
    if problems:
        print_diagnostics(problems, stream=sys.stdout)


COMMANDS = [plugins_command]
