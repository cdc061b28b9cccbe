"""Renaming a name with every reference, or refusing with a reason.

A rename only ever rewrites whole names as written. A range (`corner[1..4]`) names several
symbols with one written base, so:
- on the base of a range, the rename renames the base: `corner[1..4]` becomes `c[1..4]`,
  every `corner3` written alone becomes `c3`, every other range of those names gets the new
  base; it is refused when some range or name would mix renamed and kept symbols;
- on a name declared by a range (`corner3` of `item corner[1..4]`), it is refused: one
  member of a range cannot change alone (rename the base, or write the names out).
A step line of a block for several items declares one step per item; renaming it renames
them all, with every `after` reference to any of them. Poses (derived from their bench),
generic actions and action kinds from plugins are not names of the file: refused.
"""

from __future__ import annotations

import re

from gisdsl.lsp.index import NAME, Key, Occurrence, SymbolIndex
from gisdsl.model import RESERVED_NAMES
from gisdsl.vocabulary import JOIN_ACTION, JOIN_RULE, PRECEDENCE_RULE, UPDATE_ACTION
from gisdsl.parse.grammar import keywords

_GENERATED = (UPDATE_ACTION, JOIN_ACTION, PRECEDENCE_RULE, JOIN_RULE)


class RenameRefused(Exception):
    """Why a rename cannot be done, in words for the editor."""


def renameable(index: SymbolIndex, occurrence: Occurrence) -> None:
    kind = occurrence.keys[0][0]
    if kind == "pose":
        raise RenameRefused("a pose's name is made from its bench's: rename the bench, or "
                            "change the count of poses")
    if kind == "action":
        name = occurrence.keys[0][1]
        if not any(a.name == name for a in index.site.actions):
            source = index.kinds.get(name)
            whose = (f"comes from the plugin `{source.source}`"
                     if source is not None and source.source not in ("builtin", "file")
                     else "is a generic action of the domain")
            raise RenameRefused(f"`{name}` {whose}: only an action kind defined by an "
                                "`action` line of this file can be renamed")


def _closure(index: SymbolIndex, keys: tuple[Key, ...]) -> set[Key]:
    """The symbols that must be renamed together: everything written at one place with a
    symbol of the set (a range, a shared step line), until nothing is added."""
    group = set(keys)
    todo = list(keys)
    while todo:
        key = todo.pop()
        for o in index.by_key.get(key, ()):
            for k in o.keys:
                if k not in group:
                    group.add(k)
                    todo.append(k)
    return group


def rename_edits(index: SymbolIndex, offset: int, new: str) -> list[tuple[int, int, str]]:
    """The (start, end, text) edits that rename the name at `offset` to `new`."""
    occurrence = index.at(offset)
    if occurrence is None:
        raise RenameRefused("no name of the site here")
    renameable(index, occurrence)
    if not NAME.fullmatch(new):
        raise RenameRefused(f"`{new}` is not a name: names are lower-case letters, digits "
                            "and `_`, not starting with a digit")
    kind = occurrence.keys[0][0]
    group = _closure(index, occurrence.keys)
    if kind == "step":
        return _rename_steps(index, group, new)
    if occurrence.range_text is None and group == set(occurrence.keys):
        renamed = {occurrence.keys[0]: new}
    else:
        renamed = _rename_range(index, occurrence, group, new)
    _check_clashes(index, renamed)
    edits = []
    for key in renamed:
        for o in index.by_key[key]:
            if o.range_text is not None:
                edits.append((o.start, o.end, new))
            else:
                edits.append((o.start, o.end, renamed[o.keys[0]]))
    return sorted(set(edits))


def _rename_range(index: SymbolIndex, occurrence: Occurrence, group: set[Key],
                  new: str) -> dict[Key, str]:
    if occurrence.range_text is None:
        name = occurrence.text
        declared = next((o for o in index.definitions(occurrence.keys) if o.range_text), None)
        if declared is not None:
            raise RenameRefused(f"`{name}` is one name of the range `{declared.range_text}`: "
                                "rename the range's base to rename all its names, or write "
                                "the names out")
        written = next(o for o in index.references(occurrence.keys) if o.range_text)
        line = index.text.line_col(written.start)[0] + 1
        raise RenameRefused(f"`{name}` is also written in the range `{written.range_text}` "
                            f"(line {line}), which names others too: rename the range's "
                            "base, or write the names out")
    base = occurrence.text
    renamed = {}
    for key in group:
        name = key[1]
        if key[0] != occurrence.keys[0][0] or not re.fullmatch(re.escape(base) + "[0-9]+", name):
            raise RenameRefused(f"`{name}` is written in a range with `{base}` but is not "
                                f"`{base}` and a number: rename it on its own first")
        renamed[key] = new + name[len(base):]
    for key in group:
        for o in index.by_key[key]:
            if o.range_text is not None and o.text != base:
                raise RenameRefused(f"the range `{o.range_text}` also names `{key[1]}`")
    return renamed


def _rename_steps(index: SymbolIndex, group: set[Key], new: str) -> list[tuple[int, int, str]]:
    _check_name(new, "a step")
    taken = index.declared_names()
    if new in taken:
        raise RenameRefused(f"`{new}` is already the name of the {taken[new][0]} `{new}`")
    if new in index.kinds:
        raise RenameRefused(f"`{new}` is already an action kind ({index.kinds[new].source})")
    items = {k[1] for k in group}
    for st in index.site.steps:
        if st.item in items and st.name == new:
            raise RenameRefused(f"`{st}` exists already: the item would have two steps `{new}`")
    edits = {(o.start, o.end, new) for key in group for o in index.by_key[key]}
    return sorted(edits)


def _check_name(name: str, what: str) -> None:
    if name in keywords():
        raise RenameRefused(f"`{name}` is a keyword of the language: written where the keyword "
                            f"may stand it would be read as one, so it cannot name {what}")
    if name in RESERVED_NAMES or any(g.matches(name) for g in _GENERATED):
        raise RenameRefused(f"`{name}` is a reserved name: PDDL or the domain uses it, so it "
                            f"cannot name {what}")


def _check_clashes(index: SymbolIndex, renamed: dict[Key, str]) -> None:
    taken = index.declared_names()
    steps = set(index.site.step_names)
    mine = {key[1] for key in renamed}
    for key, name in renamed.items():
        what = "an action kind" if key[0] == "action" else f"a {key[0]}"
        _check_name(name, what)
        other = taken.get(name)
        if other is not None and name not in mine:
            raise RenameRefused(f"`{name}` is already the name of the {other[0]} `{name}`")
        if name in steps:
            raise RenameRefused(f"`{name}` is already the name of a step")
        if name in index.kinds and name not in mine:
            kind = index.kinds[name]
            raise RenameRefused(f"`{name}` is already an action kind ({kind.source}): the "
                                "PDDL would have two things of that name")
