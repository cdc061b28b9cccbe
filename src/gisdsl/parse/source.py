"""Reading a `.gis` source: bytes to text (UTF-8, no NUL, not too large), text to Lark's
tree, the tree to the frozen `Scenario`. No exception but `GisError` leaves here, whatever
bytes the file holds."""

from __future__ import annotations

import contextlib
import gc
from pathlib import Path
from typing import Iterator

from lark.exceptions import UnexpectedInput, VisitError

from gisdsl.diagnostics import GisError, SourcePosition
from gisdsl.model import Scenario
from gisdsl.parse.build import SiteBuilder
from gisdsl.parse.fast import GaveUp, fast_tree
from gisdsl.parse.grammar import parser
from gisdsl.parse.limits import MAX_BYTES, check_totals
from gisdsl.parse.located import error, line_col, with_sources
from gisdsl.parse.syntax import syntax_diagnostic


def normalise_line_ends(text: str) -> str:
    """`\\r\\n` (Windows) and a lone `\\r` (old Mac OS) as `\\n`: the one line break the parser,
    the positions of every diagnostic and the lines they show (`diagnostics.source_lines`)
    know. Done once, where a text is read; a line keeps its columns (a `\\r` ends a line)."""
    return text.replace("\r\n", "\n").replace("\r", "\n") if "\r" in text else text


@contextlib.contextmanager
def cycle_collection_paused() -> Iterator[None]:
    """Python's cycle collector paused, and restored as it was. Reading a site makes millions
    of small objects that hold no cycles (tokens, trees, the frozen model); the collector
    would scan them again and again as they pile up, which made a 3 MB file read in twice
    the time, and each doubling of it a little more than twice as slow."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            # what the read made and keeps (the model) is long-lived: it goes to the oldest
            # generation unscanned (`freeze` then `unfreeze`), not scanned as a million young
            # objects at the next allocation (a second of a site at the step limit); a full
            # collection still scans it, as any old object. Not when the program froze
            # objects of its own: `unfreeze` would let them go too.
            if gc.get_freeze_count() == 0:
                gc.freeze()
                gc.unfreeze()
            gc.enable()


def parse_text(text: str | bytes, uri: str = "<string>") -> Scenario:
    """Parse the text of a `.gis` file; `uri` is the name diagnostics show."""
    with cycle_collection_paused():
        return _parse_text(text, uri)


def _parse_text(text: str | bytes, uri: str) -> Scenario:
    if isinstance(text, (bytes, bytearray)):
        text = decode(bytes(text), uri)
    try:
        if not isinstance(text, str):
            raise error(uri, text="", code="io", message=f"expected the text of a .gis file, "
                         f"got {type(text).__name__}")
        if text.startswith("\ufeff"):
            text = text[1:]
        text = normalise_line_ends(text)
        nul = text.find("\x00")
        if nul >= 0:
            line, column = line_col(text, nul)
            raise error(uri, text, "encoding", "the file holds a NUL byte: it looks like a binary "
                         "file, not a .gis text", SourcePosition(uri, line, column, line, column + 1),
                         hint="check that the path names the .gis source")
        if len(text) > MAX_BYTES:
            raise error(uri, text[:10_000], "too-large", f"the file is {len(text) / 1e6:.1f} MB; "
                         f"gisdsl reads .gis files up to {MAX_BYTES / 1e6:.0f} MB",
                         SourcePosition(uri, 1, 1, 1, 2),
                         hint="check that the path names a .gis source, not a log or a dump")
        return _build(read_tree(text, uri), uri, text)
    except GisError as exc:
        raise with_sources(exc, uri, text if isinstance(text, str) else "")
    except RecursionError:
        raise error(uri, text if isinstance(text, str) else "", "syntax",
                     "the file nests too deeply to be read", SourcePosition(uri, 1, 1)) from None
    except Exception as exc:  # a bug of gisdsl, still said in words and located at the file
        raise error(uri, text if isinstance(text, str) else "", "internal",
                     f"internal error while reading the file: {type(exc).__name__}: {exc}",
                     SourcePosition(uri, 1, 1), hint="please report this with the file") from exc


def read_tree(text: str, uri: str):
    """The syntax tree of the text: the fast reading (`parse.fast`), and lark's own parse
    where that one gives up, which raises the syntax error (said in words here)."""
    try:
        return fast_tree(text)
    except GaveUp:
        pass
    try:
        return parser().parse(text)
    except UnexpectedInput as exc:
        raise with_sources(GisError([syntax_diagnostic(exc, text, uri)]), uri, text) from None


def parse_file(path: str | Path) -> Scenario:
    """Read and parse a `.gis` file; a missing, unreadable or undecodable file is a `GisError`."""
    uri = str(path)
    p = Path(path)
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise error(uri, "", "io", f"no such file: {uri}",
                     hint="check the path; .gis files are usually under examples/") from None
    except IsADirectoryError:
        raise error(uri, "", "io", f"{uri} is a directory, not a .gis file",
                     hint="name one .gis file inside it") from None
    except PermissionError:
        raise error(uri, "", "io", f"cannot read {uri}: permission denied",
                     hint="check the file's permissions") from None
    except OSError as exc:
        raise error(uri, "", "io", f"cannot read {uri}: {exc.strerror or exc}") from None
    text = decode(data, uri)
    return parse_text(text, uri)


def read_source(path: str | Path) -> str:
    """The text of a file for showing source lines: never fails, undecodable bytes replaced."""
    try:
        data = Path(path).read_bytes()
    except OSError:
        return ""
    return normalise_line_ends(data.decode("utf-8-sig", errors="replace"))


def decode(data: bytes, uri: str) -> str:
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        shown = normalise_line_ends(data.decode("utf-8-sig", errors="replace"))
        start = exc.start + (3 if data.startswith(b"\xef\xbb\xbf") else 0)
        before = normalise_line_ends(data[:start].decode("utf-8-sig", errors="replace"))
        line, column = before.count("\n") + 1, len(before) - (before.rfind("\n") + 1) + 1
        raise error(uri, shown, "encoding",
                     f"the file is not UTF-8 text: byte 0x{data[start]:02x} cannot be decoded",
                     SourcePosition(uri, line, column, line, column + 1),
                     hint="save the file as UTF-8; a .gis file is plain text") from None


def _build(tree, uri: str, text: str) -> Scenario:
    """The totals first (on the tree, before any range is expanded), then the walk."""
    builder = SiteBuilder(uri, text)
    check_totals(tree.children[1:], builder.problems, builder.pos)
    try:
        scenario = builder.transform(tree)
    except VisitError as exc:  # lark wraps what a rule raises; the caller words the original
        raise exc.orig_exc from None
    builder.problems.raise_if_errors()
    return scenario


def build_site(tree, uri: str, text: str) -> Scenario:
    """`parse_text` after the parse: the site of a tree of `parser()` over `text` (the
    language server parses only the statements an edit changed and builds from their trees).
    Raises `GisError` without `.sources`; the caller adds them."""
    return _build(tree, uri, text)
