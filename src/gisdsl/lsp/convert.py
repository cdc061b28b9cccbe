"""Places in a text, as gisdsl counts them and as the editor does: the one converter.

gisdsl counts lines and columns from 1, in code points, with the end column just after the
last character (Lark's convention); the server's own places are offsets into the text, in
code points too. LSP counts lines and characters from 0, the end exclusive, and a character
is a code unit of the position encoding negotiated at `initialize`: UTF-16 unless the client
offers UTF-8 or UTF-32 (`general.positionEncodings`). An emoji is one code point, two UTF-16
units and four UTF-8 bytes, so every position that goes to the editor or comes from it is
converted here, with the text it is about, and nowhere else.

A line is what ends at `\\n` (the `\\r` of a `\\r\\n` is not on it), as gisdsl counts lines. A
position past the end of its line stands for the end of the line, one past the last line for
the end of the text, and one inside a character (between the two halves of a UTF-16 pair)
for the start of that character. A position on line 0 of gisdsl is about the whole file (an
unreadable file): it is shown on the first character.
"""

from __future__ import annotations

import bisect
import functools
import re

from lsprotocol import types

from gisdsl.diagnostics import Diagnostic, SourcePosition

SOURCE = "gisdsl"
UTF8, UTF16, UTF32 = (types.PositionEncodingKind.Utf8, types.PositionEncodingKind.Utf16,
                      types.PositionEncodingKind.Utf32)
_SEVERITY = {"error": types.DiagnosticSeverity.Error, "warning": types.DiagnosticSeverity.Warning}
_CODEC = {UTF8: ("utf-8", 1), UTF16: ("utf-16-le", 2)}  # the codec and bytes per code unit


class Positions:
    """One text's offsets (code points) and LSP positions in one encoding, both ways."""

    def __init__(self, text: str, encoding: str = UTF16):
        self.text = text
        self.encoding = encoding if encoding in (UTF8, UTF32) else UTF16
        self.starts = [0] + [m.end() for m in re.finditer("\n", text)]
        self._plain = self.encoding == UTF32 or text.isascii()  # a unit is a code point

    def _line_end(self, line: int) -> int:
        """The offset just after the last character of a line (before `\\r\\n` or `\\n`)."""
        end = self.starts[line + 1] - 1 if line + 1 < len(self.starts) else len(self.text)
        if end > self.starts[line] and self.text[end - 1] == "\r" and end < len(self.text):
            end -= 1
        return end

    def _units(self, chars: str) -> int:
        if self._plain or chars.isascii():
            return len(chars)
        codec, width = _CODEC[self.encoding]
        return len(chars.encode(codec, "surrogatepass")) // width

    def _chars(self, chars: str, units: int) -> int:
        """How many code points of `chars` its first `units` code units hold (whole ones)."""
        if self._plain or chars.isascii():
            return min(units, len(chars))
        codec, width = _CODEC[self.encoding]
        return len(chars.encode(codec, "surrogatepass")[:units * width].decode(codec, "ignore"))

    def offset(self, position: types.Position) -> int:
        """The offset in the text of a position the editor sent."""
        if position.line >= len(self.starts):
            return len(self.text)
        start = self.starts[position.line]
        return start + self._chars(self.text[start:self._line_end(position.line)],
                                   max(position.character, 0))

    def position(self, offset: int) -> types.Position:
        """The editor's position of an offset of the text."""
        offset = min(max(offset, 0), len(self.text))
        line = bisect.bisect_right(self.starts, offset) - 1
        return types.Position(line, self._units(self.text[self.starts[line]:offset]))

    def range(self, start: int, end: int) -> types.Range:
        return types.Range(self.position(start), self.position(end))

    def _source_offset(self, line: int, column: int) -> int:
        """The offset of gisdsl's line and column (from 1), kept on that line."""
        if line > len(self.starts):
            return len(self.text)
        start = self.starts[line - 1]
        end = self.starts[line] - 1 if line < len(self.starts) else len(self.text)
        return min(start + max(column - 1, 0), end)

    def source_range(self, pos: SourcePosition | None) -> types.Range:
        """The range of a place gisdsl reports; an empty one covers the character there."""
        if pos is None or pos.line <= 0:
            return types.Range(types.Position(0, 0), types.Position(0, 1))
        start = self._source_offset(pos.line, pos.column)
        end = self._source_offset(pos.end_line, pos.end_column) if pos.end_line > 0 else start
        first = self.position(start)
        if end > start:
            return types.Range(first, self.position(end))
        if start < len(self.text) and self.text[start] != "\n":
            return types.Range(first, self.position(start + 1))
        return types.Range(first, types.Position(first.line, first.character + 1))


@functools.lru_cache(maxsize=16)
def positions_of(text: str, encoding: str = UTF16) -> Positions:
    """The converter of a text (kept for the last few texts: every request of a text that
    did not change, and every edit of it, reads the same one)."""
    return Positions(text, encoding)


def lsp_diagnostic(d: Diagnostic, uri_of, positions: Positions) -> types.Diagnostic:
    """One diagnostic of the text `positions` converts (a .gis file names no other file, so
    every place of a diagnostic is in it); `uri_of(path)` turns the file names of gisdsl into
    document uris. The hint, which LSP has no field for, is the message's second line, as
    `check` prints it."""
    message = d.message + (f"\nhint: {d.hint}" if d.hint else "")
    related = [types.DiagnosticRelatedInformation(
        types.Location(uri_of(pos.uri), positions.source_range(pos)), note)
        for note, pos in d.related]
    return types.Diagnostic(range=positions.source_range(d.pos), message=message,
                            severity=_SEVERITY.get(d.severity, types.DiagnosticSeverity.Error),
                            code=d.code, source=SOURCE, related_information=related or None)
