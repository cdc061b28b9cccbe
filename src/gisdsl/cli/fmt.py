"""`gisdsl fmt FILE...`: rewrite `.gis` files in the one canonical layout (gisdsl.format).

As formatters of other languages do (black, gofmt), the files are rewritten in place,
`--check` only says which would change (exit 1), `--diff` shows how, and the status lines go
to stderr so that a diff (or the formatted text of `-`, standard input) can be piped. A file
that does not parse is left untouched and gets the located error `gisdsl check` prints.
"""

from __future__ import annotations

import difflib
import sys
from pathlib import Path

import attrs
import click

from gisdsl.cli.output import EXIT_BAD_INPUT, guarded, json_option, print_diagnostics, print_json
from gisdsl.diagnostics import Diagnostic, GisError, SourcePosition, plural
from gisdsl.files import write_file

EXIT_WOULD_CHANGE = 1
STDIN = "-"


def gis_files(paths: tuple[str, ...]) -> tuple[list[str], list[Diagnostic]]:
    """The files to format: each FILE as given, and the `.gis` files under each folder (sorted;
    hidden folders such as `.venv` skipped). A folder without any is bad input."""
    files: list[str] = []
    problems: list[Diagnostic] = []
    for given in paths:
        p = Path(given)
        if given != STDIN and p.is_dir():
            found = sorted(f for f in p.rglob("*.gis")
                           if f.is_file() and not any(part.startswith(".")
                                                      for part in f.relative_to(p).parts))
            if not found:
                problems.append(Diagnostic("error", "io", f"no .gis files under {given}",
                                           SourcePosition(given, 0, 0),
                                           hint="name .gis files or a folder that holds some"))
            files += [str(f) for f in found]
        else:
            files.append(given)
    return list(dict.fromkeys(files)), problems


def read_gis(path: str) -> bytes:
    """The bytes of a file; one that cannot be read raises the `GisError` of `gisdsl check`."""
    if path == STDIN:
        return sys.stdin.buffer.read()
    try:
        return Path(path).read_bytes()
    except OSError:
        from gisdsl.parse import parse_file

        parse_file(path)  # raises the located io error (missing, a folder, no permission)
        raise


def unified_diff(path: str, before: str, after: str) -> str:
    return "".join(difflib.unified_diff(before.splitlines(keepends=True),
                                        after.splitlines(keepends=True),
                                        fromfile=f"{path}\t(original)",
                                        tofile=f"{path}\t(formatted)"))


@attrs.define
class Formatted:
    """What `fmt` did with one file: `status` is unchanged, reformatted, would-reformat or
    error; `text` is the formatted standard input, `diff` the change asked for with --diff."""

    path: str
    status: str = "error"
    diagnostics: list[Diagnostic] = attrs.field(factory=list)
    sources: dict | None = None
    text: str | None = None
    diff: str | None = None

    @property
    def changed(self) -> bool:
        return self.status in ("reformatted", "would-reformat")

    def as_json(self) -> dict:
        data: dict = {"path": self.path}
        if self.text is not None:
            data["text"] = self.text
        data["status"] = self.status
        if self.diagnostics:
            data["diagnostics"] = [d.as_json() for d in self.diagnostics]
        if self.diff is not None:
            data["diff"] = self.diff
        return data


def format_file(path: str, write: bool, show_diff: bool) -> Formatted:
    """Format one file (or `-`): written back in place when `write` and it changes; a file
    that does not read, parse or write is left as it was, with the located error."""
    from gisdsl.format import format_text

    shown = "<stdin>" if path == STDIN else path
    done = Formatted(shown)
    try:
        data = read_gis(path)
        after = format_text(data, shown)
        before = data.decode("utf-8-sig")  # it decodes: format_text has read it
        if path == STDIN and write:
            done.text = after
        elif write and data != after.encode("utf-8"):  # a BOM alone is a change too
            write_file(path, after)  # whole or not at all, keeping its permissions
    except GisError as exc:
        done.diagnostics, done.sources = list(exc.diagnostics), getattr(exc, "sources", None)
        return done
    except OSError as exc:  # the formatted file cannot be written
        done.diagnostics = [Diagnostic("error", "io", f"cannot write {shown}: "
                                       f"{exc.strerror or type(exc).__name__}",
                                       SourcePosition(shown, 0, 0),
                                       hint="check that you may write the file and its folder")]
        return done
    differs = data != after.encode("utf-8")  # a BOM or CRLF line ends are changes too
    done.status = "unchanged" if not differs else "reformatted" if write else "would-reformat"
    if show_diff and differs:
        done.diff = unified_diff(shown, before, after)
    return done


@click.command("fmt")
@click.argument("files", nargs=-1, required=True, type=click.Path())
@click.option("--check", is_flag=True,
              help="Write nothing; list the files that would change and exit 1 if any would.")
@click.option("--diff", "show_diff", is_flag=True,
              help="Write nothing; print a unified diff of the changes instead.")
@json_option
@guarded
def fmt(files: tuple[str, ...], check: bool, show_diff: bool, as_json: bool) -> None:
    """Rewrite each FILE (or the .gis files under a folder) in the canonical layout.

    `-` formats standard input to standard output. Exit code 0 when done, 1 with --check when
    a file would change, 2 when a file cannot be read or does not parse (it is left as it was).
    """
    paths, problems = gis_files(files)
    write = not (check or show_diff)
    results = [Formatted(p.pos.uri, diagnostics=[p]) for p in problems]
    if not as_json:
        for problem in problems:
            print_diagnostics([problem])
    for path in paths:
        done = format_file(path, write, show_diff)
        results.append(done)
        if not as_json:
            _print_file(done, path)
    errors = sum(r.status == "error" for r in results)
    changed = sum(r.changed for r in results)
    unchanged = sum(r.status == "unchanged" for r in results)
    code = EXIT_BAD_INPUT if errors else EXIT_WOULD_CHANGE if check and changed else 0
    if as_json:
        print_json({"ok": code == 0, "changed": changed, "unchanged": unchanged,
                    "errors": errors, "files": [r.as_json() for r in results]})
    elif paths != [STDIN]:
        verb = "reformatted" if write else "would be reformatted"
        parts = [f"{plural(changed, 'file')} {verb}"] if changed else []
        if unchanged:
            parts.append(f"{plural(unchanged, 'file')} already formatted")
        if errors:
            parts.append(f"{plural(errors, 'file')} not formatted (errors above)")
        click.echo(", ".join(parts) or "nothing to format", err=True)
    sys.exit(code)


def _print_file(done: Formatted, path: str) -> None:
    """One file's outcome as text: its errors, the formatted standard input, its diff, and
    the status line on stderr."""
    if done.status == "error":
        print_diagnostics(done.diagnostics, done.sources)
        return
    if done.text is not None:
        sys.stdout.write(done.text)
    if done.diff is not None:
        sys.stdout.write(done.diff)
    if done.changed and path != STDIN:
        click.echo(f"{'reformatted' if done.status == 'reformatted' else 'would reformat'} "
                   f"{done.path}", err=True)


COMMANDS = [fmt]
