"""`gisdsl lsp`: a language server for `.gis` files over stdio (pygls 2).

It says in the editor what `gisdsl check` says on the command line (the same codes,
messages, hints and related places, warnings included, with the installed plugins' action
kinds known), gives the site's outline and formats a file as `gisdsl fmt` does. Hover,
definition, references, completion and rename wait for the one checked `Site` of the
restructure (issue 10), which will say what every name refers to.
"""

from gisdsl.lsp.server import build_server

__all__ = ["build_server"]
