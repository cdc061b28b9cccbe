"""`gisdsl lsp`: the language server for editors, over stdio (see docs/editors.md)."""

from __future__ import annotations

import click


@click.command("lsp")
@click.option("--stdio", is_flag=True, help="Talk over stdin and stdout (the default; accepted "
              "because some editors always pass it).")
def lsp(stdio: bool) -> None:
    """Run the gisdsl language server over stdio: diagnostics as `gisdsl check` gives them,
    hover, definition, references, completion, rename, the outline of the site, and
    formatting as `gisdsl fmt` does it (docs/editors.md)."""
    from gisdsl.lsp.server import build_server

    build_server().start_io()


COMMANDS = [lsp]
