"""What every family of checks shares: the site, its action kinds, the report, the
declarations by name, and looking a name up (with `did you mean`, built once per site)."""

from __future__ import annotations

from typing import Iterable

from gisdsl.check.report import Report, article, listed, plural_word, pose_count_of
from gisdsl.diagnostics import NearestName, SourcePosition, plural
from gisdsl.model import NOTHING, ActionKind, PoseRef, ProcessStep, Scenario, Thing
from gisdsl.vocabulary import DERIVABLE

def meant(guess: str | None, shown: str | None = None) -> str:
    """The end of an unknown-name message: `; did you mean `pallet1`?`, or nothing."""
    return f"; did you mean `{shown or guess}`?" if guess else ""


class Context:
    """The state of one check of a site, and the lookups the families of checks use."""

    def __init__(self, scenario: Scenario, kinds: dict[str, ActionKind], report: Report):
        self.s = scenario
        self.kinds = kinds
        self.r = report
        # every user declaration by name: (kind word, node); the first one wins
        self.declared: dict[str, tuple[str, object]] = {}
        self.fetched = {st.item for st in scenario.steps if self.family(st) == "fetch"}
        # Built once, used by every diagnostic: a site with 5,000 misspelt references must
        # not scan every declaration (or fuzzy-match them) 5,000 times.
        self._known: dict[tuple, list[str]] = {}
        self._nearest: dict[object, NearestName] = {}
        self._hints: dict[tuple, str] = {}
        self.workbenches = {b.name for b in scenario.benches if b.kind == "workbench"}
        self.handy_names = frozenset(a.name for a in scenario.agents if a.hands > 0)
        self.handless = [a.name for a in scenario.agents if a.hands == 0]

    def family(self, step: ProcessStep) -> str | None:
        """The step's family; None for an undefined (or wrongly derived) action."""
        kind = self.kinds.get(step.action)
        return kind.family if kind is not None and self.family_ok(kind) else None

    def known_for(self, thing: Thing) -> bool:
        """The thing has a `for` list and every name in it is an agent (else that is the error)."""
        return bool(thing.for_agents) and all(a in self.s.agent for a in thing.for_agents)

    def allowed(self, thing: str) -> frozenset[str] | None:
        """Who may handle a thing by its `for` list; None: everyone (no list, `nothing`, or a
        name that is not a thing, which is an error of its own)."""
        t = self.s.thing.get(thing) if thing != NOTHING else None
        return frozenset(t.for_agents) if t is not None and t.for_agents else None

    def lookup(self, name: str, want: tuple[str, ...], pos: SourcePosition, what: str,
               subject: str | None = None, allow_nothing: bool = False) -> object | None:
        """The declaration of `name` if it is one of `want`; else an unknown/wrong-kind error."""
        if allow_nothing and name == NOTHING:
            return NOTHING
        found = self.declared.get(name)
        if found is not None and found[0] in want:
            return found[1]
        if found is not None:
            kind_word = found[0]
            self.r.error("wrong-kind", f"`{name}` is {article(kind_word)}, not {article(what)}",
                         pos, hint=self._candidates_hint(want, what), subject=subject,
                         related=[(f"{kind_word} `{name}` is declared here", found[1].pos)])
            return None
        key = (want, allow_nothing)
        self.r.error("unknown-name", f"unknown {what} `{name}`", pos,
                     hint=self._candidates_hint(want, what, allow_nothing), subject=subject,
                     suggest=lambda: meant(self.guess(name, self.known(*key), key=key)))
        return None

    def known(self, want: tuple[str, ...], allow_nothing: bool = False) -> list[str]:
        """The declared names of the kinds in `want`, in file order (once per `want`)."""
        key = (want, allow_nothing)
        names = self._known.get(key)
        if names is None:
            names = [n for n, (k, _) in self.declared.items() if k in want]
            if allow_nothing:
                names.append(NOTHING)
            self._known[key] = names
        return names

    def guess(self, name: str, candidates: Iterable[str], key: object) -> str | None:
        """`did_you_mean`, with the candidates prepared once per set (`key` names the set)
        and each name looked for once in it."""
        nearest = self._nearest.get(key)
        if nearest is None:
            nearest = self._nearest[key] = NearestName(candidates)
        return nearest(name)

    def _candidates_hint(self, want, what, allow_nothing=False) -> str:
        key = (want, what, allow_nothing)
        hint = self._hints.get(key)
        if hint is not None:
            return hint
        names = self.known(want, allow_nothing)
        if not names:
            hint = f"declare {article(what)} first"
        elif len(names) == 1:
            hint = f"the only {what} is `{names[0]}`"
        else:
            hint = f"the {plural_word(what)} are {listed(names, 8)}"
        self._hints[key] = hint
        return hint

    @staticmethod
    def family_ok(kind: ActionKind) -> bool:
        """A kind a step may use: not one an `action` line derives from a wrong family."""
        return not (kind.source == "file" and kind.derived
                    and kind.family not in DERIVABLE)

    def pose_ref(self, ref: PoseRef, want: tuple[str | None, ...], what: str,
                 need_index: bool = False, subject: str | None = None) -> bool:
        """A pose reference names a known bench, a pose kind it `want`s (None: the whole
        bench) and an index the bench has."""
        bench = self.lookup(ref.bench, ("bench",), ref.pos, "bench", subject=subject)
        if bench is None:
            return False
        kinds = [k for k in want if k]
        expected = " or ".join(article(k.replace("pose", " pose")) for k in kinds)
        if None in want:
            expected = "a bench" + (f" or {expected}" if expected else "")
        examples = " or ".join([f"`{ref.bench}`"] * (None in want)
                               + [f"`{ref.bench}.{k}1`" for k in kinds])
        if ref.kind is None and (need_index or None not in want):
            self.r.error("wrong-pose-kind", f"{what} needs {expected} of `{ref.bench}`, not the "
                         "whole bench", ref.pos, hint=f"write {examples}", subject=subject)
            return False
        if ref.kind is None:
            return True
        if ref.kind not in want:
            self.r.error("wrong-pose-kind", f"{what} needs {expected}, not "
                         f"{article(ref.kind.replace('pose', ' pose'))} (`{ref}`)", ref.pos,
                         hint=f"write {examples}", subject=subject)
            return False
        count = pose_count_of(bench, ref.kind)
        if not 1 <= (ref.index or 0) <= count:
            words = ref.kind.replace("pose", " pose")
            has = f"has {plural(count, words)}" if count else f"has no {words}s"
            fix = (f"use `{ref.bench}.{ref.kind}1`" + (f"..`{ref.kind}{count}`" if count > 1 else "")
                   + f", or give the bench `{ref.kind}s {ref.index}`" if count else
                   f"give `{ref.bench}` `{ref.kind}s {max(ref.index or 1, 1)}`")
            self.r.error("pose-out-of-range", f"`{ref}` is out of range: `{ref.bench}` {has}",
                         ref.pos, hint=fix, subject=subject,
                         related=[(f"bench `{ref.bench}`", bench.pos)])
            return False
        return True
