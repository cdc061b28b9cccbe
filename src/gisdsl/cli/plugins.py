"""`gisdsl plugins`: what is installed, and what each plugin adds."""

from __future__ import annotations

import sys

import click
from rich.table import Table

from gisdsl.cli.output import console, guarded, json_option, print_diagnostics, print_json
from gisdsl.plugins import PluginInfo, action_kinds, plugin_problems, plugins


def _added(names: tuple[str, ...], lost) -> str:
    """What a plugin adds, and what it registered but lost to another plugin's name."""
    shown = list(names) + [f"{x.name} (lost to {x.kept})" for x in lost]
    return ", ".join(shown) or "-"


def _row(p: PluginInfo) -> tuple[str, ...]:
    if p.error:
        return p.name, p.version, "failed to load (below)", "-"
    return (p.name + (" (built-in)" if p.builtin else ""), p.version,
            _added(p.action_kinds, p.lost_action_kinds), _added(p.backends, p.lost_backends))


@click.command("plugins")
@json_option
@guarded
def plugins_command(as_json: bool) -> None:
    """List every plugin with its version and the action kinds and planners it adds (and the
    ones it lost to another plugin of the same name), and every installed plugin that failed
    to load, with its error."""
    from gisdsl.planners.registry import planner_problems, planner_registry

    kinds = action_kinds()  # the action kinds first, the planners after (as the traces show)
    infos = plugins(planner_registry())
    problems = plugin_problems() + planner_problems()
    if as_json:
        print_json({"plugins": [p.as_json() for p in infos],
                    "action_kinds": [k.as_json() for k in kinds.values()],
                    "problems": [d.as_json() for d in problems]})
        return
    out = console()
    table = Table(title="gisdsl plugins")
    for col in ("plugin", "version", "action kinds", "planners"):
        table.add_column(col)
    for p in infos:
        table.add_row(*_row(p))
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
