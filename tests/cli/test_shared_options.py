"""An option that several commands take is declared once (gisdsl.cli.output), so that it
reads the same in each command's --help: its type, default and help text."""

from __future__ import annotations

import click

from gisdsl.cli import cli

SHARED = ("--timeout", "--seed", "--db", "--report", "--sample", "--planners", "--memory",
          "--clock", "--executor", "--scheduler")


def _commands():
    ctx = click.Context(cli)
    for name in cli.list_commands(ctx):
        command = cli.get_command(ctx, name)
        yield name, command
        if isinstance(command, click.Group):
            yield from ((f"{name} {sub}", command.get_command(ctx, sub))
                        for sub in command.list_commands(ctx))


def test_every_shared_option_reads_the_same_in_every_command_that_takes_it():
    seen: dict[str, dict[str, tuple]] = {}
    for name, command in _commands():
        for param in command.params:
            if isinstance(param, click.Option) and param.opts[0] in SHARED:
                seen.setdefault(param.opts[0], {})[name] = (
                    param.help, param.default, repr(param.type), param.show_default)
    assert set(seen) == set(SHARED)
    for option, by_command in seen.items():
        assert len(by_command) >= 2, option
        assert len(set(by_command.values())) == 1, (option, by_command)
