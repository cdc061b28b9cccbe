"""Text to model: the `.gis` grammar, a walk over Lark's tree that builds the frozen
`Scenario`, and syntax errors said in words.

`parse_text` and `parse_file` either return a `Scenario` (ranges expanded, parents resolved)
or raise `GisError` with located diagnostics and `exc.sources = {uri: text}`; no other
exception leaves this package, whatever bytes the file holds. Checks that span several
objects (unknown names, cycles, capacities) are not done here but in `gisdsl.check`.

The modules: `grammar` (the Lark parser), `fast` (the fast reading of valid text: the
tree lark builds, by lark's table in one loop), `source` (bytes to text to model), `build` (the
`Transformer`, one method per rule) and `records` (what its lower rules build), `syntax`
(syntax errors in words), `limits` (the ranges of numbers and the totals of a site),
`located` (a reading error at a place).
"""

from __future__ import annotations

from gisdsl.codes import codes_of
from gisdsl.diagnostics import GisError
from gisdsl.parse.grammar import GRAMMAR_FILE, grammar_text, parser
from gisdsl.parse.limits import LIMITS, MAX_BOUND, MAX_BYTES, MAX_DECIMALS, MAX_DURATION, MAX_NAMES
from gisdsl.parse.source import normalise_line_ends, parse_file, parse_text, read_source

# The codes of the diagnostics this package raises (gisdsl.codes has every stage's).
PARSE_CODES = codes_of("parse")

__all__ = ["parse_text", "parse_file", "read_source", "normalise_line_ends", "parser", "grammar_text", "PARSE_CODES",
           "MAX_NAMES", "MAX_BYTES", "MAX_BOUND", "MAX_DURATION", "MAX_DECIMALS", "LIMITS",
           "GisError", "GRAMMAR_FILE"]
