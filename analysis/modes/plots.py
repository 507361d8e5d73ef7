"""Figures of Chapter 5 (each returns a matplotlib figure; the notebook saves them under ``figures/ch5``)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..plotting import new_figure
from . import labels as L
from .cycles import TERRAIN

_ALG_LABEL = {"hac": "HAC (Ward)", "kmedoids": "k-medoids (FasterPAM)"}
MODE_COLOURS = {L.FLAT: "#1b9e77", L.STAIR_ASCENT: "#d95f02", L.STAIR_DESCENT: "#7570b3"}
_EXTRA_COLOURS = ("#e7298a", "#66a61e", "#e6ab02", "#a6761d", "#666666", "#1f78b4")


def mode_colour(name: str, i: int = 0) -> str:
    """Colour of a mode (manual classes fixed, extra modes from the tab10 cycle)."""
    if name in MODE_COLOURS:
        return MODE_COLOURS[name]
    digits = "".join(ch for ch in str(name) if ch.isdigit())
    return _EXTRA_COLOURS[(int(digits) if digits else i) % len(_EXTRA_COLOURS)]


def plot_k_criteria(r_ratio: dict, silhouette: dict, sse: dict, *, chosen_k: int | None = None):
    """Fig 5.3: R-ratio, within-cluster SSE and silhouette against K for each algorithm."""
    fig, axes = new_figure(1, 3, aspect=0.32)
    for alg in r_ratio:
        ks = sorted(r_ratio[alg])
        kw = {"marker": "o", "label": _ALG_LABEL.get(alg, alg)}
        axes[0].plot(ks, [r_ratio[alg][k] for k in ks], **kw)
        ks_e = sorted(sse[alg])
        axes[1].plot(ks_e, [sse[alg][k] / 1e3 for k in ks_e], **kw)
        axes[2].plot(ks, [silhouette[alg][k] for k in ks], **kw)
    for ax, title in zip(
        axes, ("(a) R-ratio", "(b) within-cluster SSE (x 10$^3$ deg$^2$)", "(c) silhouette score"), strict=True
    ):
        ax.set_xlabel("number of clusters K")
        ax.set_title(title)
        if chosen_k is not None:
            ax.axvline(chosen_k, color="0.6", lw=0.8, ls="--")
    axes[1].legend()
    return fig


def plot_dendrogram(Z: np.ndarray, k: int, names: dict[int, str] | None = None):
    """Fig 5.4: the last merges of the HAC tree down to ``k`` leaves, each leaf labelled with its size."""
    from scipy.cluster.hierarchy import dendrogram

    fig, ax = new_figure(aspect=0.45, width_in=4.5)
    d = dendrogram(
        Z,
        truncate_mode="lastp",
        p=k,
        ax=ax,
        show_contracted=False,
        color_threshold=0,
        above_threshold_color="0.3",
        no_labels=True,
    )
    # leaves of the truncated tree, left to right, are clusters 0..k-1 (clusters are numbered that way)
    xs = sorted({x for xx in d["icoord"] for x in xx if (x - 5) % 10 == 0})
    sizes = d["ivl"]
    for i, (x, size) in enumerate(zip(xs, sizes, strict=False)):
        name = names.get(i, "") if names else ""
        ax.text(
            x,
            -0.02,
            f"{i}\n{name}\n{size.strip('()')}",
            ha="center",
            va="top",
            fontsize=7,
            transform=ax.get_xaxis_transform(),
        )
    ax.set_ylabel("Ward linkage distance")
    ax.set_title(f"Last {k - 1} merges (leaf: cluster, mode, n cycles)")
    return fig


def plot_patterns(patterns_by_k: dict[int, pd.DataFrame], sizes_by_k: dict[int, dict[str, int]]):
    """Fig 5.5: mean pattern and 25th-75th percentile band of each cluster, one panel per K."""
    ks = sorted(patterns_by_k)
    fig, axes = new_figure(1, len(ks), aspect=0.34 if len(ks) > 1 else 0.6, sharey=True)
    axes = np.atleast_1d(axes)
    for ax, k in zip(axes, ks, strict=True):
        p = patterns_by_k[k]
        for i, (mode, g) in enumerate(p.groupby(L.MODE, sort=True)):
            c = mode_colour(mode, i)
            ax.fill_between(g[L.PERCENT], g[L.P25_DEG], g[L.P75_DEG], color=c, alpha=0.25, lw=0)
            ax.plot(g[L.PERCENT], g[L.MEAN_DEG], color=c, label=f"{mode} (n={sizes_by_k[k].get(mode, 0)})")
        ax.set_title(f"K = {k}")
        ax.set_xlabel("gait cycle (%)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("right knee flexion (deg)")
    return fig


def plot_timeline(table: pd.DataFrame, predicted: np.ndarray, *, title: str = ""):
    """Fig 5.6: predicted mode vs manual label of each cycle over time, with the fine ground-truth terrain."""
    modes = [*L.MODE_NAMES, *sorted(set(map(str, predicted)) - set(L.MODE_NAMES))]
    y = {m: i for i, m in enumerate(modes)}
    t = (table[L.START_S].to_numpy() + table[L.END_S].to_numpy()) / 2
    fig, ax = new_figure(aspect=0.3)
    ax.step(t, [y[m] for m in table[L.MANUAL_LABEL]], where="mid", color="0.5", lw=1.5, label="manual label")
    pred = np.asarray(predicted).astype(str)
    wrong = pred != table[L.MANUAL_LABEL].to_numpy().astype(str)
    ax.scatter(t[~wrong], [y[m] for m in pred[~wrong]], s=6, color="C0", label="KNN prediction", zorder=3)
    ax.scatter(t[wrong], [y[m] for m in pred[wrong]], s=18, color="C3", marker="x", label="disagreement", zorder=4)
    if TERRAIN in table.columns:
        special = table[TERRAIN].isin(["landing", "door"]).to_numpy()
        for ti, terr in zip(t[special], table.loc[special, TERRAIN], strict=True):
            ax.axvspan(ti - 0.5, ti + 0.5, color="#fdd49e" if terr == "landing" else "#c6dbef", lw=0, zorder=0)
    ax.set_yticks(range(len(modes)), modes)
    ax.set_xlabel("time in trial (s)")
    ax.set_title(title + " (shaded: landings orange, doors blue)")
    ax.set_ylim(-0.5, len(modes) - 0.5)
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.3), fontsize=7, ncols=3, frameon=False)
    return fig


def plot_confusion(confusion: pd.DataFrame, *, title: str = ""):
    """A confusion matrix as a heat map with counts."""
    fig, ax = new_figure(aspect=0.8, width_in=3.4)
    m = confusion.to_numpy()
    ax.imshow(m, cmap="Blues")
    for (i, j), v in np.ndenumerate(m):
        ax.text(j, i, str(v), ha="center", va="center", color="white" if v > m.max() / 2 else "black", fontsize=8)
    ax.set_xticks(range(m.shape[1]), confusion.columns, rotation=30, ha="right")
    ax.set_yticks(range(m.shape[0]), confusion.index)
    ax.set_xlabel("predicted (cluster name)")
    ax.set_ylabel("manual label")
    ax.set_title(title)
    return fig


def plot_mocap_clusters(cycles: np.ndarray, classes: np.ndarray, labels: np.ndarray):
    """Real public mocap: mean cycle per activity class (left) and per HAC cluster (right)."""
    fig, axes = new_figure(1, 2, aspect=0.34, sharey=True)
    pct = np.linspace(0, 100, cycles.shape[1])
    for ax, groups, title in (
        (axes[0], np.asarray(classes).astype(str), "by file label"),
        (axes[1], np.asarray(labels).astype(str), "by HAC cluster"),
    ):
        for i, g in enumerate(sorted(set(groups))):
            c = cycles[groups == g]
            ax.plot(pct, c.mean(axis=0), color=f"C{i}", label=f"{g} (n={len(c)})")
            ax.fill_between(pct, *np.percentile(c, [25, 75], axis=0), color=f"C{i}", alpha=0.2, lw=0)
        ax.set_title(title)
        ax.set_xlabel("gait cycle (%)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("right knee flexion (deg)")
    return fig
