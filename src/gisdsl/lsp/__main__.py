"""`python -m gisdsl.lsp`: the language server over stdio, as `gisdsl lsp` starts it."""

from gisdsl.lsp.server import build_server

build_server().start_io()
