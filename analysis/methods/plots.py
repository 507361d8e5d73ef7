"""The methods chapter's figure: what a TOST with ten subjects can conclude."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import pandas as pd

from ..plotting import PALETTE, new_figure

if TYPE_CHECKING:
    from .params import MethodsParams


def plot_tost_illustration(studies: Sequence[dict[str, Any]], oc: pd.DataFrame, p: MethodsParams):
    """Example studies' 90 % CIs against the bounds (left) and the equivalence / significance rates (right)."""
    fig, (ax0, ax1) = new_figure(1, 2, aspect=0.42)
    ax0.axvspan(p.tost_low_deg, p.tost_high_deg, color="0.9", zorder=0, label="equivalence bounds")
    for k, s in enumerate(studies):
        t, y = s["tost"], len(studies) - k
        ax0.plot(s["ttest"]["ci95"], [y, y], color="0.6", lw=1)
        ax0.plot(t["ci90"], [y, y], color=PALETTE[0] if t["equivalent"] else PALETTE[3], lw=4, solid_capstyle="butt")
        ax0.plot(t["mean_diff"], y, "o", color="k", ms=4)
        ax0.annotate(
            f"p_lower = {t['p_lower']:.2g}, p_upper = {t['p_upper']:.2g}",
            (t["ci90"][0], y + 0.18),
            va="bottom",
            fontsize=6,
        )
    ax0.set_yticks(range(len(studies), 0, -1), [f"true {s['true_diff']:.1f}°" for s in studies])
    ax0.set_xlabel("difference in RMSE (deg)")
    ax0.set_title("TOST: 90% CI (thick) inside the bounds\n= equivalent (blue); 95% CI thin grey")
    ax0.set_xlim(p.tost_low_deg * 1.4, p.tost_high_deg * 2.0)
    ax0.set_ylim(0.5, len(studies) + 0.7)
    ax1.plot(oc["true_diff"], oc["p_equivalent"], "o-", ms=3, label="TOST declares equivalence")
    ax1.plot(oc["true_diff"], oc["p_significant"], "s--", ms=3, label="paired t-test significant")
    ax1.axvline(p.tost_high_deg, color="0.5", lw=0.8)
    ax1.axhline(p.alpha, color="0.5", lw=0.8, ls=":")
    ax1.set_xlabel("true mean difference (deg)")
    ax1.set_ylabel("rate over simulated studies")
    ax1.set_title(f"n = {p.n_subjects} subjects, SD of difference {p.sd_diff_deg:g} deg")
    ax1.legend(loc="center right")
    return fig
