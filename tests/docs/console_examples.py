"""The ```console blocks of README.md and docs/*.md, run for real and compared.

A block is a series of `$ command` lines, each followed by its expected output (stdout and
stderr together, in the order a terminal shows them). A command line that ends with ` \\`
goes on on the next line. A line `...` in an output stands for any number of lines (doctest's
ELLIPSIS, by lines), so a long output can be shown in part. `<!-- console: slow -->` on the
line before a block runs it only under `-m slow`.

The commands of a block run one after the other with bash, in a scratch folder that holds a
copy of `examples/` and a link to the repository's `.venv` (so `.venv/bin/gisdsl` and a bare
`gisdsl` both run the installed one). Before comparing, both sides are normalised: the
scratch folder and the repository's path are dropped, times (`0.6 s`, `9 min`), campaign ids
and dates become placeholders, runs of spaces and of table rules shrink to one, and the lines
of a wrapped table row are joined, so that a wider column in a rich table (a longer time, a
longer path) does not count as a difference.

`GISDSL_UPDATE_DOCS=1` rewrites the expected outputs in place from the real runs, keeping
each block's `...` elisions (the lines before the first `...` and after the last, as many as
before, and any middle part that is still there) and its slow marker.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import attrs

ROOT = Path(__file__).resolve().parents[2]
DOCUMENTS = ("README.md", "docs")
COPIED = ("examples",)  # what the commands read, copied into the scratch folder
SLOW_MARK = "<!-- console: slow -->"
ELLIPSIS = "..."
FENCE = re.compile(r"^```(\w*)\s*$")


@attrs.frozen
class Command:
    text: str  # the command as bash gets it (continuation lines joined)
    lines: tuple[str, ...]  # as written in the block, `$ ` and ` \` included
    expected: tuple[str, ...]


@attrs.frozen
class Block:
    path: Path
    index: int  # the how-many-th console block of its file, from 0
    line: int  # of the opening fence, from 1
    slow: bool
    commands: tuple[Command, ...]

    @property
    def name(self) -> str:
        first = self.commands[0].text if self.commands else "(empty)"
        return f"{self.path.relative_to(ROOT)}:{self.line}: {first[:60]}"


def documents() -> list[Path]:
    return [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def fenced_blocks(text: str) -> list[tuple[str, int, int]]:
    """(language, line of the opening fence, line of the closing fence), from 0."""
    lines = text.splitlines()
    out, start, language = [], None, ""
    for number, line in enumerate(lines):
        match = FENCE.match(line)
        if start is None and match:
            start, language = number, match.group(1)
        elif start is not None and line.rstrip() == "```":
            out.append((language, start, number))
            start = None
    return out


def console_blocks(path: Path) -> list[Block]:
    lines = path.read_text().splitlines()
    blocks = []
    fences = [(s, e) for language, s, e in fenced_blocks(path.read_text()) if language == "console"]
    for index, (start, end) in enumerate(fences):
        slow = start > 0 and lines[start - 1].strip() == SLOW_MARK
        blocks.append(Block(path, index, start + 1, slow, parse_commands(lines[start + 1:end])))
    return blocks


def parse_commands(body: list[str]) -> tuple[Command, ...]:
    commands: list[Command] = []
    k = 0
    while k < len(body):
        if not body[k].startswith("$ "):
            raise ValueError(f"a console block must start with a `$ command` line: {body[k]!r}")
        written = [body[k]]
        while written[-1].endswith("\\") and k + 1 < len(body):
            k += 1
            written.append(body[k])
        text = " ".join(w.removeprefix("$ ").removesuffix("\\").strip() for w in written)
        k += 1
        expected = []
        while k < len(body) and not body[k].startswith("$ "):
            expected.append(body[k])
            k += 1
        commands.append(Command(text, tuple(written), tuple(expected)))
    return tuple(commands)


def scratch_folder(folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for name in COPIED:
        shutil.copytree(ROOT / name, folder / name)
    (folder / ".venv").symlink_to(ROOT / ".venv")
    return folder


def run(command: Command, folder: Path, timeout: float) -> str:
    """The command's stdout and stderr, interleaved as on a terminal (both unbuffered)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("GISDSL_") and k != "COLUMNS"}
    env.update(PATH=f"{ROOT / '.venv' / 'bin'}{os.pathsep}{env.get('PATH', '')}",
               PYTHONUNBUFFERED="1", TERM="dumb")
    done = subprocess.run(["bash", "-c", command.text], cwd=folder, env=env, text=True,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
    return shown(done.stdout, folder)


def shown(output: str, folder: Path) -> str:
    """An output as the docs show it: without the scratch folder and the repository's path."""
    for path in (str(folder.resolve()), str(folder), str(ROOT)):
        output = output.replace(path + "/", "").replace(path, ".")
    return output


_PLACEHOLDERS = [
    (re.compile(r"\b\d{4}-\d\d-\d\d[ T]\d\d:\d\d(:\d\d(\.\d+)?)?(Z|[+-]\d\d:?\d\d)?"), "<date>"),
    (re.compile(r"\b[0-9a-f]{16}\b"), "<id>"),
    (re.compile(r"(?<![\w.])\d+(\.\d+)?\s?(ms|s|sec|min|h)\b"), "<time>"),
    (re.compile(r" {2,}"), " "),
    (re.compile(r"━+"), "━"),
    (re.compile(r"─+"), "─"),
]


def normalise(line: str) -> str:
    line = line.rstrip()
    for pattern, placeholder in _PLACEHOLDERS:
        line = pattern.sub(placeholder, line)
    return line


_ROW = re.compile(r"^\s*([│┃])(.*)\1\s*$")


def normalised(lines) -> list[str]:
    """`normalise` each line, and join the lines of a rich table row that wrapped (its first
    cell blank) into one, its cells without spaces: where a long cell wraps depends on the
    width of the others (a path, a time), not on what the table says."""
    out: list[str] = []
    cells_of_last: list[str] | None = None
    for line in lines:
        line = normalise(line)
        row = _ROW.match(line)
        if not row:
            out.append(line)
            cells_of_last = None
            continue
        cells = [re.sub(r"\s+", "", c) for c in row.group(2).split(row.group(1))]
        if cells_of_last is not None and not cells[0] and len(cells) == len(cells_of_last):
            cells = [a + b for a, b in zip(cells_of_last, cells)]
            out.pop()
        out.append(row.group(1) + row.group(1).join(cells) + row.group(1))
        cells_of_last = cells
    return out


def _trimmed(lines) -> list[str]:
    lines = [line.rstrip() for line in lines]
    while lines and not lines[-1]:
        lines.pop()
    return lines


def segments(expected: list[str]) -> list[list[str]]:
    """The expected lines split at `...` lines: n elisions give n + 1 segments."""
    out: list[list[str]] = [[]]
    for line in expected:
        if line.strip() == ELLIPSIS:
            out.append([])
        else:
            out[-1].append(line)
    return out


def matches(expected, actual) -> bool:
    """Whether `actual` is `expected` with each `...` standing for any number of lines."""
    parts = [normalised(part) for part in segments(_trimmed(expected))]
    got = normalised(_trimmed(actual))
    if len(parts) == 1:
        return parts[0] == got
    head, *middle, tail = parts
    if got[:len(head)] != head or len(got) < len(head) + len(tail):
        return False
    end = len(got) - len(tail)
    if got[end:] != tail:
        return False
    k = len(head)
    for part in middle:  # leftmost first is enough: the parts are literal runs of lines
        found = _find(got, part, k, end)
        if found is None:
            return False
        k = found + len(part)
    return True


def _find(lines: list[str], part: list[str], start: int, end: int) -> int | None:
    for k in range(start, end - len(part) + 1):
        if lines[k:k + len(part)] == part:
            return k
    return None


def updated(expected, actual) -> list[str]:
    """New expected lines from a real run that keep the elisions of the old ones: each shown
    part that is still in the output stays (the head grown to where it is now, the tail to
    the end); a head or tail that is gone becomes as many lines of the new output, a middle
    part that is gone is left out."""
    actual = _trimmed(actual)
    parts = segments(_trimmed(expected))
    if len(parts) == 1:
        return actual
    head, *middle, tail = parts
    if len(actual) <= len(head) + len(tail):
        return actual
    got = [normalise(x) for x in actual]  # line by line: the new lines are taken as they are
    found = _find(got, [normalise(x) for x in head], 0, len(got)) if head else 0
    k = len(head) if found is None else found + len(head)
    found = _rfind(got, [normalise(x) for x in tail], k) if tail else len(got)
    end = max(k, len(got) - len(tail)) if found is None else found
    out = actual[:k]
    for part in middle:
        at = _find(got, [normalise(x) for x in part], k, end)
        if at is not None:
            out += [ELLIPSIS, *actual[at:at + len(part)]]
            k = at + len(part)
    return out + [ELLIPSIS, *actual[end:]]


def _rfind(lines: list[str], part: list[str], start: int) -> int | None:
    for k in range(len(lines) - len(part), start - 1, -1):
        if lines[k:k + len(part)] == part:
            return k
    return None


def rewrite(block: Block, outputs: list[list[str]]) -> None:
    """Put new expected outputs into `block`'s place in its file (found again by index, so
    that earlier blocks that changed length do not matter)."""
    current = console_blocks(block.path)[block.index]
    lines = block.path.read_text().splitlines()
    body: list[str] = []
    for command, output in zip(current.commands, outputs):
        body += [*command.lines, *updated(command.expected, output)]
    start = current.line  # the line after the opening fence, from 0
    end = start + sum(len(c.lines) + len(c.expected) for c in current.commands)
    lines[start:end] = body
    block.path.write_text("\n".join(lines) + "\n")
