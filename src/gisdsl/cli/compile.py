"""`gisdsl compile`: a `.gis` file to `domain.pddl` and `problem.pddl`."""

from __future__ import annotations

from pathlib import Path

import click

from gisdsl.cli.output import (check_writable, console, gpp_option, guarded, json_option,
                               load_site, print_json)
from gisdsl.emit.pddl import compile_scenario


@click.command("compile")
@click.argument("file", type=click.Path(dir_okay=False))
@click.option("-o", "--output", "out_dir", type=click.Path(file_okay=False),
              help="Folder for domain.pddl and problem.pddl [default: build/<scenario>/].")
@click.option("--time-scale", type=click.IntRange(min=1), default=None,
              help="Multiply every duration by N and write whole numbers (for planners such as "
                   "Aries that reject 0.1); the scale is written as a comment into both files.")
@click.option("--max-join", type=click.IntRange(min=2), default=None,
              help="Split joins of more than N parents into partial joins over auxiliary steps "
                   "(LPG-td reads predicates of at most 8 arguments: use 3).")
@gpp_option
@click.option("--strict", is_flag=True, help="Treat warnings as errors.")
@json_option
@guarded
def compile_command(file: str, out_dir: str | None, time_scale: int | None,
                    max_join: int | None, gpp: str, strict: bool, as_json: bool) -> None:
    """Compile FILE into a PDDL 2.1 temporal domain and its main problem."""
    if out_dir:
        check_writable(out_dir, as_json, folder=True)
    site = load_site(file, as_json, strict)
    compiled = compile_scenario(site, time_scale, max_join, published=gpp == "published")
    folder = Path(out_dir) if out_dir else Path("build") / compiled.scenario
    domain, problem = compiled.write(folder)
    if as_json:
        print_json(compiled.as_json(domain, problem))
        return
    out = console()
    out.print(f"compiled [bold]{compiled.scenario}[/bold]: {len(compiled.actions)} durative "
              f"actions, {compiled.init_facts} facts in the initial state"
              + (f", time scale {time_scale}" if time_scale else ""))
    out.print(f"  domain   {domain}")
    out.print(f"  problem  {problem}")

COMMANDS = [compile_command]
