"""`gisdsl check FILE`: parse and check a site, print its diagnostics and a one-screen summary."""

from __future__ import annotations

import sys

import click
from rich.table import Table

from gisdsl.cli.output import (EXIT_BAD_INPUT, console, guarded, json_option, print_diagnostics,
                               print_json)
from gisdsl.diagnostics import GisError, plural

MAX_LISTED = 8  # start steps shown before "and N more", to keep the summary on one screen


def _rows(info: dict) -> list[tuple[str, str]]:
    agents, benches = info["agents"], info["benches"]
    kinds = ", ".join(f"{name} ({k['family'] or '?'}, {k['steps']} step{'s' * (k['steps'] != 1)})"
                      for name, k in info["action_kinds"].items()) or "-"
    starts = info["start_steps"]
    shown = ", ".join(starts[:MAX_LISTED]) + (f" and {len(starts) - MAX_LISTED} more"
                                              if len(starts) > MAX_LISTED else "")
    bench_kinds = ", ".join(f"{benches[k]} {k}" for k in ("itemsbench", "toolbench", "workbench")
                            if benches[k])
    return [
        ("scenario", f"{info['name']}" + (f" - {info['title']}" if info["title"] else "")),
        ("agents", f"{agents['total']} ({plural(agents['robots'], 'robot')}, "
                   f"{plural(agents['humans'], 'human')}), {plural(info['hands'], 'hand')}"),
        ("rooms", str(info["rooms"])),
        ("benches", f"{benches['total']}" + (f" ({bench_kinds})" if bench_kinds else "")),
        ("poses", f"{plural(info['agentposes'], 'agent pose')}, {plural(info['itemposes'], 'item pose')}, "
                  f"{plural(info['toolposes'], 'tool pose')}"),
        ("things", f"{plural(info['items'], 'item')}, {plural(info['tools'], 'tool')}"),
        ("process steps", str(info["steps"])),
        ("action kinds", kinds),
        ("start steps", f"{len(starts)}: {shown}" if starts else "0"),
    ] + ([("roles", _roles(info["roles"]))] if info.get("roles") else [])


def _roles(roles: dict) -> str:
    """`agv1 (does navigate, grasp, release), station_arm (does not navigate; reaches
    station)`: each agent with a `does` or a `reaches`, as the file says it."""
    def clauses(r: dict) -> str:
        said = ([f"does {', '.join(r['does'])}"] if r["does"] else []) + (
            [f"does not {', '.join(r['does_not'])}"] if r["does_not"] else []) + (
            [f"reaches {', '.join(r['reaches'])}"] if r["reaches"] else [])
        return "; ".join(said)
    return ", ".join(f"{name} ({clauses(r)})" for name, r in roles.items())


def print_summary(info: dict) -> None:
    """A rich table on a terminal, plain `key: value` lines when piped."""
    out = console()
    rows = _rows(info)
    if out.is_terminal:
        table = Table(title=f"gisdsl check: {info['name']}", show_header=False)
        table.add_column("what", style="bold")
        table.add_column("value")
        for key, value in rows:
            table.add_row(key, value)
        out.print(table)
        return
    width = max(len(k) for k, _ in rows)
    for key, value in rows:
        click.echo(f"{key.ljust(width)}  {value}")


@click.command("check")
@click.argument("file", type=click.Path(dir_okay=True))
@click.option("--strict", is_flag=True, help="Treat warnings as errors (exit 2).")
@json_option
@guarded
def check(file: str, strict: bool, as_json: bool) -> None:
    """Parse and check FILE: every error at once, the warnings, and a summary of the site.

    Exit code 0 when the site checks clean (warnings allowed unless --strict), 2 on errors.
    """
    from gisdsl.check import load
    from gisdsl.check.summary import SiteSummary, check_json
    from gisdsl.parse import read_source

    try:
        site = load(file, strict=strict)
    except GisError as exc:
        if not as_json:
            raise  # `guarded` prints the located diagnostics and exits 2
        parsed = getattr(exc, "parsed", None)  # a site that parses but does not check
        print_json(check_json(False, SiteSummary(*parsed) if parsed else None, exc.diagnostics))
        sys.exit(EXIT_BAD_INPUT)
    summary = SiteSummary(site.scenario, site.kinds)
    if as_json:
        print_json(check_json(True, summary, site.warnings))
        return
    if site.warnings:
        print_diagnostics(list(site.warnings), {site.scenario.uri: read_source(file)})
    print_summary(summary.as_json())


COMMANDS = [check]
