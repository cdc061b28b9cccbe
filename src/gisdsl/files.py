"""Writing a user's files whole or not at all: the one way gisdsl writes them.

Every file written for a user (`compile`'s PDDL, `fmt`'s rewrite, a plan, a CSV export, a
report, a chart) is first written to a temporary file beside its target, flushed to the
disk, and then renamed over the target (`os.replace`, atomic within one folder). A full
disk, a kill or an error on the way leaves the old file as it was, or no file: never half
of one. Files that belong together (a domain and its problem) are all written before any
replaces its target.

An `OSError` on the way names the target (`filename`), so that a command can say which
file could not be written and why (`cli.output.guarded`: exit 2).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import threading
from pathlib import Path
from typing import Iterator, Mapping

_UMASK_LOCK = threading.Lock()


def _new_file_mode() -> int:
    """The permissions `open()` would give a new file: 0o666 less the umask (which can
    only be read by setting it)."""
    with _UMASK_LOCK:
        umask = os.umask(0o022)
        os.umask(umask)
    return 0o666 & ~umask


def _mode_for(target: Path) -> int:
    """An existing file keeps its permissions; a new one gets the usual ones."""
    try:
        return target.stat().st_mode & 0o7777
    except FileNotFoundError:
        return _new_file_mode()


def _named(exc: OSError, target: Path, temps: Mapping[str, Path] | None = None) -> OSError:
    """The error, naming the target: a failed write names no file, or the temporary one."""
    if exc.filename and temps and str(exc.filename) in temps:
        target, exc.filename = temps[str(exc.filename)], None
    if exc.filename:
        return exc
    return OSError(exc.errno, exc.strerror or str(exc), str(target))


@contextlib.contextmanager
def replacing(*targets: str | os.PathLike) -> Iterator[tuple[Path, ...]]:
    """Temporary paths beside `targets`, for the block to write (they end in the target's
    suffix, so a writer that goes by it still can: `plot.png` -> `.plot.png.x1.tmp.png`).
    When the block ends without an error, each replaces its target, keeping an existing
    target's permissions; otherwise they are removed and the targets are left untouched.
    An OSError names the target it happened to (the first one when it cannot tell)."""
    paths = [Path(t) for t in targets]
    temps: dict[str, Path] = {}  # temporary path -> its target
    try:
        for target in paths:
            try:
                fd, tmp = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.",
                                           suffix=f".tmp{target.suffix}")
            except OSError as exc:
                raise _named(OSError(exc.errno, exc.strerror), target) from None
            os.close(fd)
            temps[tmp] = target
        yield tuple(Path(t) for t in temps)
        for tmp, target in temps.items():
            with open(tmp, "rb+") as written:
                os.fsync(written.fileno())
            os.chmod(tmp, _mode_for(target))
        for tmp, target in temps.items():
            os.replace(tmp, target)
    except OSError as exc:
        raise _named(exc, paths[0], temps) from None
    finally:
        for tmp in temps:
            Path(tmp).unlink(missing_ok=True)


def write_files(files: Mapping[str | os.PathLike, str | bytes]) -> None:
    """Write every file (text as UTF-8 with `\\n` line ends, or bytes) whole, and only then
    put them all in place: a full disk replaces none of them."""
    targets = list(files)
    with replacing(*targets) as temps:
        for tmp, target in zip(temps, targets):
            data = files[target]
            try:
                if isinstance(data, bytes):
                    tmp.write_bytes(data)
                else:
                    with open(tmp, "w", encoding="utf-8", newline="\n") as out:
                        out.write(data)
            except OSError as exc:  # a failed write names no file: name this one
                exc.filename = exc.filename or str(tmp)
                raise


def write_file(path: str | os.PathLike, data: str | bytes) -> None:
    """Write one file whole, or leave it as it was."""
    write_files({path: data})
