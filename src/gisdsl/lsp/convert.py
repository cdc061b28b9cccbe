"""gisdsl's located diagnostics and model positions as LSP types.

gisdsl counts lines and columns from 1 with the end column just after the last character
(Lark's convention); LSP counts both from 0, the end also exclusive. A position on line 0 is
about the whole file (an unreadable file): it is shown on the first character.
"""

from __future__ import annotations

from lsprotocol import types

from gisdsl.diagnostics import Diagnostic, SourcePosition

SOURCE = "gisdsl"
_SEVERITY = {"error": types.DiagnosticSeverity.Error, "warning": types.DiagnosticSeverity.Warning}


def lsp_range(pos: SourcePosition | None) -> types.Range:
    if pos is None or pos.line <= 0:
        return types.Range(types.Position(0, 0), types.Position(0, 1))
    start = types.Position(pos.line - 1, max(pos.column - 1, 0))
    if pos.end_line > 0 and (pos.end_line, pos.end_column) > (pos.line, pos.column):
        end = types.Position(pos.end_line - 1, max(pos.end_column - 1, 0))
    else:
        end = types.Position(start.line, start.character + 1)
    return types.Range(start, end)


def lsp_diagnostic(d: Diagnostic, uri_of) -> types.Diagnostic:
    """One diagnostic; `uri_of(path)` turns the file names of gisdsl into document uris. The
    hint, which LSP has no field for, is the message's second line, as `check` prints it."""
    message = d.message + (f"\nhint: {d.hint}" if d.hint else "")
    related = [types.DiagnosticRelatedInformation(
        types.Location(uri_of(pos.uri), lsp_range(pos)), note) for note, pos in d.related]
    return types.Diagnostic(range=lsp_range(d.pos), message=message,
                            severity=_SEVERITY.get(d.severity, types.DiagnosticSeverity.Error),
                            code=d.code, source=SOURCE, related_information=related or None)
