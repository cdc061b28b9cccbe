"""The long inputs of issue 21 (an attack on the landed main), as generators of `.gis` text:
sites within the documented limits that once took gigabytes or minutes. Deterministic for a
given size; `python bench/long_sites.py NAME SIZE > site.gis` writes one.

    situations: chain_site(10_000), limit_site(100_000), independent_site(200)
    check:      long_item_site(60_000), unknown_block_site(10, 10_000), fail_lines_site(140_000),
                first_error_site(5_000)
"""

from __future__ import annotations

import sys

_HEAD = ["robot robot1", "human human1", ""]


def _room(pallets: int, itemposes: int) -> list[str]:
    """A hall of `pallets` item benches of `itemposes` poses each, a tool bench and a workbench."""
    lines = ["room hall {"]
    lines += [f"    itemsbench pallet{b} {{ agentposes 1 itemposes {itemposes} }}"
              for b in range(1, pallets + 1)]
    lines += ["    toolbench tools { agentposes 1 toolposes 2 }",
              "    workbench work { agentposes 2 itemposes 2 toolposes 1 }", "}", ""]
    return lines


def _items(n: int, pallets: int, per_pallet: int) -> list[str]:
    """`item part[..]` lines, a range per pallet."""
    out = []
    for b in range(pallets):
        lo, hi = b * per_pallet + 1, min(n, (b + 1) * per_pallet)
        if lo <= hi:
            out.append(f"item part[{lo}..{hi}] stored pallet{b + 1}")
    return out


def chain_site(items: int = 10_000) -> str:
    """`items` items, each with one step after the previous item's step: a chain of `items`
    steps (about `items` pairs per n_ps)."""
    pallets = -(-items // 10_000)
    lines = [f'scenario chain "{items:,} items, one step each, in a chain"', *_HEAD,
             *_room(pallets, min(items, 10_000)), *_items(items, pallets, 10_000),
             "tool driver stored tools", "", "process {"]
    lines.append("    part1 { step1 manipulate with driver at work }")
    lines += [f"    part{i} {{ step1 manipulate with driver at work after part{i - 1}.step1 }}"
              for i in range(2, items + 1)]
    lines.append("}")
    return "\n".join(lines) + "\n"


def limit_site(steps: int = 100_000, per_item: int = 10) -> str:
    """A site at the step limit: `steps // per_item` items of `per_item` steps (a connect,
    then screws, each after the one before), each item's first step after the previous
    item's, in groups of five. Short names keep it under the 4 MB a file may have."""
    items = steps // per_item
    pallets = -(-items // 10_000)
    lines = [f'scenario at_limit "{items:,} items of {per_item} steps"', *_HEAD,
             *_room(pallets, min(items, 10_000)), *_items(items, pallets, 10_000),
             "tool d stored tools", "", "action sc from manipulate duration 3", "process {"]
    for i in range(1, items + 1):
        after = f" after part{i - 1}.s1" if i % 5 != 1 else ""
        lines.append(f"part{i} {{ s1 connect at work.itempose1{after}")
        lines += [f" s{s} sc with d at work" for s in range(2, per_item + 1)]
        lines.append("}")
    lines.append("}")
    return "\n".join(lines) + "\n"


def block_site(steps: int = 100_000, per_item: int = 10) -> str:
    """A site at the step limit in a few lines: one step block for a range of `steps //
    per_item` items (at most 10,000 a range), each item a connect and then screws, each
    step after the one before: 10,000 chains of ten."""
    items = steps // per_item
    pallets = -(-items // 10_000)
    lines = [f'scenario at_limit "{items:,} items of {per_item} steps, one block"', *_HEAD,
             *_room(pallets, min(items, 10_000)), *_items(items, pallets, 10_000),
             "tool d stored tools", "", "action sc from manipulate duration 3", "process {"]
    for b in range(pallets):
        lo, hi = b * 10_000 + 1, min(items, (b + 1) * 10_000)
        lines.append(f"    part[{lo}..{hi}] {{ s1 connect at work.itempose1")
        lines += [f"        s{s} sc with d at work" for s in range(2, per_item + 1)]
        lines.append("    }")
    lines.append("}")
    return "\n".join(lines) + "\n"


def independent_site(steps: int = 200) -> str:
    """`steps` items with one step each and no `after`: every set of steps is an ideal."""
    lines = [f'scenario independent "{steps} independent steps"', *_HEAD,
             *_room(1, steps), f"item part[1..{steps}] stored pallet1",
             "tool driver stored tools", "", "process {",
             f"    part[1..{steps}] {{ step1 manipulate with driver at work }}", "}"]
    return "\n".join(lines) + "\n"


def long_item_site(steps: int = 60_000) -> str:
    """One item with a chain of `steps` manipulate steps (each after the one before it)."""
    lines = ['scenario long_item "one item, a long chain of steps"', *_HEAD, *_room(1, 1),
             "item part stored pallet1", "tool driver stored tools", "", "process {", "    part {"]
    lines += [f"        step{s} manipulate with driver at work" for s in range(1, steps + 1)]
    lines += ["    }", "}"]
    return "\n".join(lines) + "\n"


def unknown_block_site(ranges: int = 10, size: int = 10_000) -> str:
    """`ranges` step blocks, each a range of `size` items that no line declares: `ranges` x
    `size` unknown names, each with a did-you-mean against the declared items."""
    lines = ['scenario unknown_blocks "step blocks of undeclared items"', *_HEAD,
             *_room(1, size), f"item part[1..{size}] stored pallet1", "tool driver stored tools",
             "", "process {"]
    lines += [f"    prat{r}_[1..{size}] {{ step1 manipulate with driver at work }}"
              for r in range(1, ranges + 1)]
    lines.append("}")
    return "\n".join(lines) + "\n"


def fail_lines_site(lines_count: int = 140_000) -> str:
    """An `execution` block of `lines_count` copies of one `fail` line: every copy after the
    first is a `duplicate-entry` error."""
    lines = ['scenario fails "a fail line repeated"', *_HEAD, *_room(1, 1),
             "item part stored pallet1", "tool driver stored tools", "",
             "process { part { step1 manipulate with driver at work } }", "", "execution {"]
    lines += ["    fail grasp 0.1"] * lines_count
    lines.append("}")
    return "\n".join(lines) + "\n"


def first_error_site(references: int = 5_000) -> str:
    """One misspelt declaration (the bench `palet1`), then `references` steps that name the
    items stored on it: the first error, and thousands of lines that refer to what it broke."""
    lines = ['scenario first_error "a first error, then many references"', *_HEAD,
             *_room(1, references), f"item part[1..{references}] stored palet1",
             "tool driver stored tools", "", "process {"]
    lines.append("    part1 { step1 manipulate with driver at work }")
    lines += [f"    part{i} {{ step1 manipulate with driver at palet1 after part{i - 1}.step1 }}"
              for i in range(2, references + 1)]
    lines.append("}")
    return "\n".join(lines) + "\n"


SITES = {"chain": chain_site, "limit": limit_site, "block": block_site, "independent": independent_site,
         "long-item": long_item_site, "unknown-blocks": unknown_block_site,
         "fail-lines": fail_lines_site, "first-error": first_error_site}


if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] not in SITES:
        sys.exit(f"usage: python bench/long_sites.py {{{','.join(SITES)}}} [SIZE]")
    make = SITES[sys.argv[1]]
    sys.stdout.write(make(*map(int, sys.argv[2:])))
