"""How the checks say what they find: diagnostics keyed by what was written (one error
for a block of four corners, not four), and the words of their messages."""

from __future__ import annotations

from typing import Iterable

from gisdsl.diagnostics import Diagnostic, SourcePosition

class Report:
    """Diagnostics keyed by what was written: a step block for four corners that names an
    unknown tool gives one error that lists the four steps, not four errors."""

    def __init__(self) -> None:
        self._entries: dict[tuple, list] = {}

    def add(self, severity: str, code: str, message: str, pos: SourcePosition | None,
            hint: str | None = None, related: Iterable[tuple[str, SourcePosition]] = (),
            subject: str | None = None, merge: str | None = None) -> None:
        """`merge` replaces the message in the key: diagnostics whose messages differ only in
        their subject (a cycle per item of a block) become one."""
        key = (severity, code, merge if merge is not None else message,
               pos.uri if pos else None, pos.line if pos else 0, pos.column if pos else 0)
        entry = self._entries.get(key)
        if entry is None:
            self._entries[key] = [severity, code, message, pos, hint, tuple(related), {}]
            entry = self._entries[key]
        if subject is not None:
            entry[6][subject] = None  # a dict: ordered, and a block of 5,000 items stays linear

    def error(self, code, message, pos, hint=None, related=(), subject=None, merge=None):
        self.add("error", code, message, pos, hint, related, subject, merge)

    def warning(self, code, message, pos, hint=None, related=(), subject=None, merge=None):
        self.add("warning", code, message, pos, hint, related, subject, merge)

    def split(self) -> tuple[list[Diagnostic], list[Diagnostic]]:
        out = []
        for severity, code, message, pos, hint, related, subjects in self._entries.values():
            if "{subject}" in message:
                message = message.replace("{subject}", _join(list(subjects)))
            out.append(Diagnostic(severity, code, message, pos, hint, related))
        out.sort(key=lambda d: (d.pos.line if d.pos else 0, d.pos.column if d.pos else 0))
        return [d for d in out if d.is_error], [d for d in out if not d.is_error]


def _join(subjects: list[str]) -> str:
    shown = [f"`{s}`" for s in subjects]
    if len(shown) <= 1:
        return shown[0] if shown else "it"
    if len(shown) <= 4:
        return ", ".join(shown[:-1]) + " and " + shown[-1]
    return ", ".join(shown[:3]) + f" and {len(shown) - 3} more"


def listed(names: Iterable[str], limit: int = 6) -> str:
    names = list(names)
    shown = ", ".join(f"`{n}`" for n in names[:limit])
    return shown + (f" and {len(names) - limit} more" if len(names) > limit else "")


def ref_position(node, clause: str, name: str) -> SourcePosition:
    """Where `name` was written in `clause` of `node` (from the parser's `ref_pos`)."""
    for c, n, pos in getattr(node, "ref_pos", ()):
        if c == clause and n == name:
            return pos
    return node.pos


def pose_count_of(bench, kind: str) -> int:
    """How many poses of a kind a bench has, without building their names (once per
    reference, that was quadratic in the size of a large bench)."""
    return {"agentpose": bench.agentposes, "itempose": bench.itemposes,
            "toolpose": bench.toolposes}[kind]


def plural_word(word: str) -> str:
    return word + ("es" if word.endswith(("ch", "s", "sh", "x")) else "s")


def article(word: str) -> str:
    return ("an " if word[:1] in "aeiou" else "a ") + word
