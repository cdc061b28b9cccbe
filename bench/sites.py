"""Generated `.gis` sites of any size, for the benchmarks (deterministic for a given size)."""

from __future__ import annotations


def generated_site(items: int, agents: int, benches: int, steps_per_item: int = 2) -> str:
    """A valid site: `benches` benches in rooms of ten (a tenth of them workbenches), agents
    alternating robot and human, items stored on the item benches, tools on the tool bench,
    and each item connected to a workbench and then screwed after its predecessor's first step."""
    assert benches >= 3
    n_work = max(1, benches // 10)
    n_tool = 1
    n_item_benches = benches - n_work - n_tool
    per_bench = -(-items // n_item_benches)
    lines = [f'scenario generated "{items} items, {agents} agents, {benches} benches"', ""]
    for a in range(1, agents + 1):
        lines.append(f"{'robot' if a % 2 else 'human'} agent{a}")
    bench_names = []
    lines.append("")
    for b in range(n_item_benches):
        bench_names.append((f"pallet{b + 1}", f"itemsbench pallet{b + 1} {{ agentposes 1 itemposes {per_bench} }}"))
    bench_names.append(("tools1", f"toolbench tools1 {{ agentposes 2 toolposes {max(2, agents)} }}"))
    for w in range(n_work):
        bench_names.append((f"work{w + 1}", f"workbench work{w + 1} {{ agentposes 2 itemposes 2 toolposes 1 }}"))
    for r in range(0, len(bench_names), 10):
        lines.append(f"room room{r // 10 + 1} {{")
        lines += [f"    {decl}" for _, decl in bench_names[r:r + 10]]
        lines.append("}")
    lines.append("")
    lines.append(f"tool driver[1..{max(2, agents)}] stored tools1")
    for i in range(1, items + 1):
        lines.append(f"item part{i} stored pallet{(i - 1) // per_bench + 1}")
    lines.append("")
    lines.append("action screw_it from manipulate duration 3")
    lines.append("process {")
    for i in range(1, items + 1):
        w = (i - 1) % n_work + 1
        after = f" after part{i - 1}.step1" if i > 1 and i % 5 != 1 else ""
        lines.append(f"    part{i} {{")
        lines.append(f"        step1 connect at work{w}.itempose1{after}")
        for s in range(2, steps_per_item + 1):
            lines.append(f"        step{s} screw_it with driver1 at work{w}")
        lines.append("    }")
    lines.append("}")
    return "\n".join(lines) + "\n"
