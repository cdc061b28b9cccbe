"""The figure of the published Figure 10: normalised mean makespan (QoI 2) and number of
actions (QoI 3) per planner and n_ps, in two panels.

Drawn with the Agg backend (no display needed) and saved without the metadata that changes
from one run to the next, so the same rows give a byte-identical PNG.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from matplotlib.figure import Figure  # noqa: E402 - after choosing the backend

from gisdsl.files import replacing  # noqa: E402
from gisdsl.report.qoi import Summary  # noqa: E402

LEGEND_COLUMNS = 7  # one row for the seven planners gisdsl knows; more wrap (column by column)
PANELS = (("norm_makespan", "QoI 2: normalised mean makespan"),
          ("norm_actions", "QoI 3: normalised mean number of actions"))


def legend_label(summary: Summary, planner: str) -> str:
    """The planner's name; "(no valid plan)" after it when it has no point to show."""
    if summary.cell(planner, None).solved == 0:
        return f"{planner} (no valid plan)"
    return planner


def qoi_figure(summary: Summary) -> Figure:
    """One line per planner over n_ps, in each panel; a gap is an n_ps at which that planner
    found no valid plan, and a planner without any is marked so in the legend."""
    columns = LEGEND_COLUMNS if len(summary.planners) > LEGEND_COLUMNS else max(1, len(summary.planners))
    rows = -(-len(summary.planners) // columns)  # the legend's rows under the panels
    fig = Figure(figsize=(10, 4 + 0.25 * rows), dpi=100, layout="constrained")
    axes = fig.subplots(1, 2, sharey=True)
    markers = "osD^vP*X"
    for ax, (attr, title) in zip(axes, PANELS):
        for k, planner in enumerate(summary.planners):
            ys = [getattr(summary.cell(planner, n), attr) for n in summary.nps]
            ax.plot(list(summary.nps), [float("nan") if y is None else y for y in ys],
                    marker=markers[k % len(markers)], color=f"C{k}", label=legend_label(
                        summary, planner))
        ax.set_xticks(list(summary.nps), [str(n) for n in summary.nps])
        ax.set_xlabel("n_ps (steps to do)")
        ax.set_title(title, fontsize=11)
        ax.set_ylim(-0.05, 1.05)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("0 = best plan of that n_ps, 1 = worst")
    if summary.planners:
        # below both panels, never over a line: with seven planners a legend inside a panel
        # hides points (seen in Chromium at 1280 px)
        fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center",
                   ncol=columns, fontsize=10, frameon=False)
    return fig


def plain_text():
    """Every text of the figures made inside is drawn as written: a `$` in a name (of a
    planner, of a hand-written problem file) is not matplotlib's mathtext, which raised on a
    `$...$` that is no formula. (A text takes the setting when it is made.)"""
    return matplotlib.rc_context({"text.parse_math": False})


def save_png(fig: Figure, path: str | Path) -> Path:
    """A PNG that depends on the figure only: no software version, no date."""
    path = Path(path)
    with replacing(path) as (tmp,):
        fig.savefig(tmp, format="png", metadata={"Software": None})
    return path


def write_qoi_figure(summary: Summary, path: str | Path) -> Path:
    with plain_text():
        return save_png(qoi_figure(summary), path)
