"""`gisdsl lsp`: a language server for `.gis` files over stdio (pygls 2).

It says in the editor what `gisdsl check` says on the command line (the same codes,
messages, hints and related places, warnings included, with the installed plugins' action
kinds known), gives the site's outline, formats a file as `gisdsl fmt` does, and answers
hover, definition, references, completion and rename from a symbol index of every name
written in the file.

The modules: `server` (the features), `convert` (positions and diagnostics as LSP types),
`reparse` (an edit parses again only the statements it touched), `index` (the names and
where each is written), `hover`, `completion`, `rename` (what each feature says), `symbols`
(the outline).
"""

from gisdsl.lsp.server import build_server

__all__ = ["build_server"]
