"""The report's first figure: every numeric finding against the dissertation's value and its tolerance band.

A forest-plot layout, one line per finding, grouped by chapter. Findings are in different units,
so each is drawn on a common scale: this run's value minus the dissertation's, divided by the
rule's tolerance (:func:`deviation`). The band from -1 to 1 is agreement for a two-sided rule;
for a bound (``at_most``, ``at_least``) the agreeing side of 0 is shaded. Points are coloured by
the ledger's status; the numbers themselves are printed at the right of each line. Values beyond
the axis are drawn at its edge with an arrow. A reference run (for example a longer profile's
``results/``) can be drawn beside this one as hollow diamonds.

Examples
--------
>>> from analysis.reference import by_id, load_reference_values
>>> ref = by_id(load_reference_values())["ch4.rmse_flat_knee_deg"]
>>> deviation(ref, 8.0)
(1.3366666666666667, 'two-sided')
>>> deviation(by_id(load_reference_values())["ch7.lag_s"], 0.1)
(1.0, 'upper')
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from ..reference import ReferenceValue
from .ledger import Ledger

#: Rules whose run value is a number on the dissertation's scale.
NUMERIC_RULES: tuple[str, ...] = (
    "within_abs",
    "within_rel",
    "within_sd",
    "at_most",
    "at_least",
    "difference",
    "close_to_metric",
)
#: Colour of each ledger status in the figure.
STATUS_COLOURS: dict[str, str] = {
    "reproduced": "#1b9e3a",
    "known difference": "#e08a00",
    "hypothesised difference": "#b06ad0",
    "unexplained": "#d62728",
    "out of range": "#8c0000",
    "stale": "#1f77b4",
}
#: Half-width of the x axis, in tolerances.
AXIS_LIMIT: float = 4.0


def deviation(ref: ReferenceValue, run: float) -> tuple[float, str] | None:
    """This run's deviation from the dissertation in units of the rule's tolerance, and the band's shape.

    Returns ``(x, band)`` with ``band`` one of ``"two-sided"`` (agreement for ``|x| <= 1``),
    ``"upper"`` (agreement for ``x <= 0``: a stated upper bound) and ``"lower"`` (``x >= 0``), or
    None when the rule has no numeric scale. For a bound with no tolerance the scale is the bound
    itself (``x`` is then the relative excess).
    """
    rule = ref.rule
    if rule.kind not in NUMERIC_RULES or not isinstance(ref.value, (int, float)):
        return None
    target = float(ref.value)
    tol = rule.tolerance or 0.0
    if rule.kind == "within_abs" or rule.kind == "difference":
        scale, band = tol, "two-sided"
    elif rule.kind == "within_rel":
        scale, band = tol * abs(target), "two-sided"
    elif rule.kind == "within_sd":
        scale, band = (rule.k or 2.0) * (ref.sd or 0.0), "two-sided"
    elif rule.kind == "close_to_metric":
        # the run value is already the difference between two metrics; the target is 0
        return (run / tol if tol else math.nan), "two-sided"
    else:
        scale = tol if tol > 0 else (abs(target) or 1.0)  # a bound of 0 (e.g. no missed transitions): counts
        band = "upper" if rule.kind == "at_most" else "lower"
        bound = target + tol if rule.kind == "at_most" else target - tol
        return ((run - bound) / scale if scale else math.nan), band
    return ((run - target) / scale if scale else math.nan), band


def forest_rows(ledger: Ledger, reference: Mapping[str, float] | None = None) -> list[dict]:
    """One dict per numeric finding: id, chapter, x, band, status, text, and the reference run's x."""
    out = []
    for lr in ledger.rows:
        ref, v = lr.row.ref, lr.row.verdict
        if ref.kind != "finding" or v.run_value is None or lr.status not in STATUS_COLOURS:
            continue
        dev = deviation(ref, v.run_value)
        if dev is None or not math.isfinite(dev[0]):
            continue
        ref_x = None
        if reference and ref.id in reference:
            rd = deviation(ref, reference[ref.id])
            ref_x = rd[0] if rd else None
        out.append(
            {
                "id": ref.id,
                "chapter": ref.chapter,
                "x": dev[0],
                "band": dev[1],
                "status": lr.status,
                "text": f"{v.run_text} vs {ref.display_value()}",
                "reference_x": ref_x,
            }
        )
    return sorted(out, key=lambda r: r["chapter"])


def forest_figure(ledger: Ledger, reference: Mapping[str, float] | None = None, *, reference_label: str = ""):
    """The figure (matplotlib), or None when no numeric finding has a value yet."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    rows = forest_rows(ledger, reference)
    if not rows:
        return None
    n = len(rows)
    fig, ax = plt.subplots(figsize=(11.5, 0.95 + 0.27 * n))
    lim = AXIS_LIMIT
    for i, r in enumerate(rows):
        y = n - 1 - i
        lo, hi = {"two-sided": (-1, 1), "upper": (-lim, 0), "lower": (0, lim)}[r["band"]]
        ax.add_patch(Rectangle((lo, y - 0.35), hi - lo, 0.7, color="#e3e3e3", lw=0, zorder=0))
        x = max(-lim, min(lim, r["x"]))
        clipped = x != r["x"]
        marker = (">" if r["x"] > 0 else "<") if clipped else "o"
        ax.plot([x], [y], marker=marker, ms=7, color=STATUS_COLOURS[r["status"]], zorder=3, ls="none")
        if r["reference_x"] is not None:
            rx = max(-lim, min(lim, r["reference_x"]))
            ax.plot([rx], [y], marker="D", ms=6, mfc="none", mec="#333", zorder=2, ls="none")
        ax.text(lim * 1.04, y, r["text"], va="center", fontsize=7.5, clip_on=False)
    ax.axvline(0, color="#777", lw=0.8, zorder=1)
    ax.set_yticks(range(n))
    ax.set_yticklabels([r["id"] for r in reversed(rows)], fontsize=7.5, family="monospace")
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-0.7, n - 0.3)
    ax.set_xlabel(
        "this run - dissertation, in tolerances of the finding's rule (grey: agreement; for a bound, the agreeing side)",
        fontsize=8,
    )
    # chapter separators and labels
    prev = None
    for i, r in enumerate(rows):
        if r["chapter"] != prev:
            if prev is not None:
                ax.axhline(n - i - 0.5, color="#999", lw=0.6, ls="--")
            ax.text(-lim + 0.05, n - 1 - i, f"Chapter {r['chapter']}", fontsize=7.5, color="#555", va="center")
        prev = r["chapter"]
    handles = [
        plt.Line2D([], [], marker="o", ls="none", color=c, label=s)
        for s, c in STATUS_COLOURS.items()
        if any(r["status"] == s for r in rows)
    ]
    if reference:
        handles.append(
            plt.Line2D([], [], marker="D", ls="none", mfc="none", mec="#333", label=reference_label or "reference")
        )
    ax.legend(
        handles=handles, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=len(handles), fontsize=8, frameon=False
    )
    fig.subplots_adjust(left=0.27, right=0.72, top=1 - 0.55 / fig.get_figheight(), bottom=0.6 / fig.get_figheight())
    return fig


def reference_values(rows: Sequence) -> dict[str, float]:
    """``id -> run value`` of a reference run's summary rows (for :func:`forest_figure`)."""
    return {r.ref.id: r.verdict.run_value for r in rows if r.verdict.run_value is not None}
