"""The summary of a site that `gisdsl check` prints: the counts a reader checks first (who,
where, what, how many steps, where they start). It needs only a parsed site, so a site that
parses but does not check still has one."""

from __future__ import annotations

from collections import Counter
from typing import Mapping

import attrs

from gisdsl.model import ActionKind, Scenario


@attrs.frozen
class SiteSummary:
    scenario: Scenario = attrs.field(repr=False)
    kinds: Mapping[str, ActionKind] = attrs.field(repr=False)

    def as_json(self) -> dict:
        scenario, kinds = self.scenario, self.kinds
        used = Counter(st.action for st in scenario.steps)
        benches = Counter(b.kind for b in scenario.benches)
        return {
            "name": scenario.name,
            "title": scenario.title,
            "agents": {"robots": sum(a.kind == "robot" for a in scenario.agents),
                       "humans": sum(a.kind == "human" for a in scenario.agents),
                       "total": len(scenario.agents)},
            "rooms": len(scenario.rooms),
            "benches": {"itemsbench": benches["itemsbench"], "toolbench": benches["toolbench"],
                        "workbench": benches["workbench"], "total": len(scenario.benches)},
            "agentposes": sum(b.agentposes for b in scenario.benches),
            "itemposes": sum(b.itemposes for b in scenario.benches),
            "toolposes": sum(b.toolposes for b in scenario.benches),
            "hands": sum(a.hands for a in scenario.agents),
            "items": len(scenario.items),
            "tools": len(scenario.tools),
            "steps": len(scenario.steps),
            "action_kinds": {
                name: {"family": kinds[name].family if name in kinds else None,
                       "source": kinds[name].source if name in kinds else None,
                       "steps": count}
                for name, count in used.items()
            },
            "start_steps": [str(st) for st in scenario.start_steps],
            "roles": {a.name: {"does": list(a.does), "does_not": list(a.does_not),
                               "reaches": list(a.reaches)}
                      for a in scenario.restricted_agents},
        }


def check_json(ok: bool, summary: SiteSummary | None, diagnostics) -> dict:
    """What `gisdsl check --json` prints: the verdict, the summary (None when the file does
    not parse) and every diagnostic."""
    info = summary.as_json() if summary is not None else None
    return {"ok": ok, "scenario": info["name"] if info else None, "summary": info,
            "diagnostics": [d.as_json() for d in diagnostics]}
