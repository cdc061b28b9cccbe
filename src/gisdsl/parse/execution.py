"""The rules of the `execution` block: its `noise` and `fail` lines, and the block itself
(at most one per file)."""

from __future__ import annotations

from gisdsl.diagnostics import did_you_mean
from gisdsl.model import NOISE_DISTRIBUTIONS, Execution, FailureRate, Noise
from gisdsl.parse.limits import MAX_DECIMALS
from gisdsl.parse.reading import rule

_SPREAD_RULE = (f"a spread is at most 3 (lognormal) or 0.5 (normal), with at most "
                f"{MAX_DECIMALS} digits after the point")
_PROBABILITY_RULE = (f"a probability is from 0 to below 1, with at most {MAX_DECIMALS} "
                     "digits after the point")


class ExecutionRules:
    """A mixin of `SiteBuilder` (it uses the readers of `RecordReader`, and the builder's
    `execution_pos`: where the first block was)."""

    @rule
    def noise_line(self, meta, children) -> list[Noise]:
        """One `Noise` per name of the list (a range is one line per agent)."""
        names_rec, dist_tok, spread_tok = children
        names = self.expand(names_rec)
        distribution = str(dist_tok)
        spread = self.number(spread_tok, "the spread {n}", _SPREAD_RULE)
        if distribution not in NOISE_DISTRIBUTIONS:
            guess = did_you_mean(distribution, NOISE_DISTRIBUTIONS)
            meant = f"; did you mean `{guess}`?" if guess else ""
            self.problems.error("unknown-name", f"unknown distribution `{distribution}`{meant}",
                                self.pos(dist_tok),
                                hint="a noise is `lognormal S` (× exp(N(0, S))) or `normal S` "
                                     "(× N(1, S))")
            return []
        if spread is None:
            return []
        refs = (("distribution", distribution, self.pos(dist_tok)),
                ("spread", str(spread_tok), self.pos(spread_tok)))
        return [Noise(name, distribution, spread, pos, refs) for name, pos in names]

    @rule
    def fail_line(self, meta, children) -> list[FailureRate]:
        action_tok, by, probability_tok = children
        probability = self.number(probability_tok, "the probability {n}", _PROBABILITY_RULE)
        if probability is None:
            return []
        agents = self.expand(by.value) if by is not None else []
        refs = (("action", str(action_tok), self.pos(action_tok)),
                *(("by", n, p) for n, p in agents),
                ("probability", str(probability_tok), self.pos(probability_tok)))
        return [FailureRate(str(action_tok), probability, tuple(n for n, _ in agents),
                            self.pos(meta), refs)]

    @rule
    def execution_block(self, meta, children) -> list[Execution]:
        """At most one block; its lines in file order (check reports duplicate lines)."""
        lines = [obj for entry in children for obj in entry]
        if self.execution_pos is not None:
            self.problems.error("duplicate-block", "a second `execution` block",
                                self.pos(meta), hint="keep one `execution` block: move its "
                                "lines into the first one",
                                related=[("the first one", self.execution_pos)])
            return []
        self.execution_pos = self.pos(meta)
        return [Execution(tuple(x for x in lines if isinstance(x, Noise)),
                          tuple(x for x in lines if isinstance(x, FailureRate)),
                          self.pos(meta))]
