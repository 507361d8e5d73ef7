"""Figures of Chapter 3 (one per dissertation figure, plus the anticipation figure).

Every function returns a matplotlib figure in the study's style; the notebook
saves them with :func:`analysis.plotting.save_figure` (which stamps the data source).
Bars are means over subjects of per-subject means; error bars are SDs over the
trials of the condition (the dissertation's error bars).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from ..plotting import PALETTE, WIDTH_SINGLE_IN, new_figure
from .data import MAPS, SPEEDS, CourseRecording

__all__ = ["plot_anticipation", "plot_by_map", "plot_example_trial"]

CLASSIFIER_LABELS = {"instantaneous": "instantaneous (X, Y lookup)", "cnn": "time history (1D CNN)"}
SPEED_COLOURS = {"fast": PALETTE[1], "comfortable": PALETTE[0]}


def plot_example_trial(rec: CourseRecording, *, title: str = ""):
    """Fig 3.4: the region map with one trial's Vicon truth and localisation estimate (top view)."""
    from ..overview import plot_course

    scene = {"regions": [{"label": r.label, "polygon": [list(v) for v in r.polygon]} for r in rec.regions.regions]}
    return plot_course(scene, rec.truth_full, rec.estimate, title=title)


def _bars(ax, groups: Sequence[str], series: Mapping[str, tuple[Sequence[float], Sequence[float]]], colours) -> None:
    width = 0.8 / max(len(series), 1)
    x = np.arange(len(groups))
    for k, (name, (mean, sd)) in enumerate(series.items()):
        m = np.asarray(mean, dtype=float)
        s = np.nan_to_num(np.asarray(sd, dtype=float))
        ax.bar(
            x + (k - (len(series) - 1) / 2) * width,
            m,
            width,
            yerr=s,
            capsize=2,
            label=name,
            color=colours[k % len(colours)],
            error_kw={"lw": 0.8},
        )
    ax.set_xticks(x, groups)


def plot_by_map(
    trials: pd.DataFrame,
    measure: str,
    *,
    speed: str | None = None,
    classifiers: Sequence[str] = (),
    ylabel: str = "",
    title: str = "",
    scale: float = 1.0,
):
    """Bars of ``measure`` by map: per speed (``speed=None``, Fig 3.5) or per classifier for one speed (3.6-3.9).

    ``trials`` is the per-trial table of :func:`analysis.localization.protocol.trial_table`; ``scale``
    multiplies the values (e.g. 1000 for ms).
    """
    from .study import subject_means

    maps = [m for m in MAPS.values() if m in set(trials["map"])]
    sm = subject_means(trials)
    fig, ax = new_figure(width_in=WIDTH_SINGLE_IN * 1.3, aspect=0.7)
    series = {}
    if speed is None:
        clf = trials["classifier"].iloc[0]
        sm_c, tr_c = sm[sm["classifier"] == clf], trials[trials["classifier"] == clf]
        for sp in SPEEDS:
            mean = [sm_c[(sm_c["map"] == m) & (sm_c["speed"] == sp)][measure].mean() * scale for m in maps]
            sd = [tr_c[(tr_c["map"] == m) & (tr_c["speed"] == sp)][measure].std() * scale for m in maps]
            series[sp] = (mean, sd)
        colours = [SPEED_COLOURS[s] for s in SPEEDS]
    else:
        for c in classifiers:
            s_c = sm[(sm["classifier"] == c) & (sm["speed"] == speed)]
            t_c = trials[(trials["classifier"] == c) & (trials["speed"] == speed)]
            series[CLASSIFIER_LABELS.get(c, c)] = (
                [s_c[s_c["map"] == m][measure].mean() * scale for m in maps],
                [t_c[t_c["map"] == m][measure].std() * scale for m in maps],
            )
        colours = [PALETTE[5], PALETTE[2]]
    _bars(ax, maps, series, colours)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=7)
    return fig


def plot_anticipation(anticipation: pd.DataFrame, transitions: pd.DataFrame, current: pd.DataFrame):
    """Lead time of the announced transitions per horizon (left) and what it costs (right).

    ``anticipation`` / ``transitions``: per-trial and matched-transition tables of the anticipatory
    classifiers; ``current``: matched transitions of the current-region CNN (horizon 0).
    """
    fig, (ax0, ax1) = new_figure(1, 2, aspect=0.4)
    horizons = sorted(anticipation["horizon_s"].unique())
    data = [current["lead_s"].to_numpy(float)] + [
        transitions.loc[transitions["horizon_s"] == h, "lead_s"].to_numpy(float) for h in horizons
    ]
    labels = ["0 (current)"] + [f"{h:g}" for h in horizons]
    ax0.boxplot(
        [d if d.size else [np.nan] for d in data], tick_labels=labels, showfliers=True, flierprops={"markersize": 2}
    )
    ax0.axhline(0, color="0.5", lw=0.8)
    for k, h in enumerate([0.0, *horizons], start=1):
        ax0.plot([k - 0.4, k + 0.4], [h, h], color=PALETTE[3], lw=1, ls=":")
    ax0.set_xlabel("horizon trained for (s)")
    ax0.set_ylabel("lead of announcement (s)\n(> 0: before the true transition)")
    ax0.set_title("how early transitions are announced")
    per = anticipation.groupby("horizon_s")
    ax1.bar(
        np.arange(len(horizons)) - 0.2,
        per["false_per_min"].mean(),
        0.4,
        color=PALETTE[3],
        label="false announcements / min",
    )
    ax1.set_xticks(np.arange(len(horizons)), [f"{h:g}" for h in horizons])
    ax1.set_xlabel("horizon (s)")
    ax1.set_ylabel("false announcements per minute")
    ax2 = ax1.twinx()
    ax2.bar(
        np.arange(len(horizons)) + 0.2,
        100.0 * per["n_missed"].sum() / per["n_true_transitions"].sum(),
        0.4,
        color=PALETTE[5],
        label="missed transitions (%)",
    )
    ax2.set_ylabel("missed transitions (%)")
    ax1.set_title("the cost of anticipating")
    handles = ax1.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    ax1.legend(
        handles, [h.get_label() for h in handles], fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncols=2
    )
    return fig
