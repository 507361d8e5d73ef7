"""The Chapter 4 figures, each from the chapter's results tables (:class:`~analysis.coordination.chapter.CoordinationResult`).

Every function returns a new matplotlib figure in the study's style (:func:`analysis.plotting.new_figure`);
saving (with the data source stamped) is the caller's: ``save_figure(fig, "ch4/<name>", data_source=...)``.
The figure names are :data:`FIGURE_NAMES`.

Examples
--------
>>> import pandas as pd
>>> t = pd.DataFrame({"repeat": [0, 1] * 2, "activity": "flat", "joint": ["ankle"] * 2 + ["knee"] * 2,
...                   "rmse_deg": [4.0, 5.0, 3.0, 3.5]})
>>> fig = rmse_by_activity(t, ["flat"])
>>> len(fig.axes[0].patches)
2
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ..plotting import PALETTE, new_figure
from .experiments import Cohort

__all__ = [
    "FIGURE_NAMES",
    "amount_of_data",
    "error_floor",
    "validation_curves",
    "knee_ablation",
    "predictions",
    "real_mocap_rmse",
    "rmse_by_activity",
    "sensor_configuration",
    "transition",
]

#: The chapter's figures (file names under ``figures/ch4/``), in the notebook's order.
FIGURE_NAMES: tuple[str, ...] = (
    "fig4_3_predictions",
    "fig4_4_rmse_by_activity",
    "fig4_6_sensor_configuration",
    "fig4_7_amount_of_data",
    "fig4_9_knee_ablation",
    "fig4_5_transition",
    "real_mocap_rmse",
    "validation_curves",
    "error_floor",
)

#: The ankle and the knee (sagittal), as the figures show them.
_ANKLE = ("jRightAnkle", "Sagittal")
_KNEE = ("jRightKnee", "Sagittal")


def _mean_over_joints(results: pd.DataFrame, level: str) -> pd.DataFrame:
    g = results.groupby(["repeat", level, "activity"], sort=False)["rmse_deg"].mean().reset_index()
    return g.assign(joint="mean")


def _joint_mean(results: pd.DataFrame) -> pd.DataFrame:
    g = results.groupby(["repeat", "activity"], sort=False)["rmse_deg"].mean().reset_index()
    return g.assign(joint="mean")


def predictions(cohort: Cohort, kept_repeat: Mapping[str, Any], order: Sequence[str], figure_seconds: float):
    """Fig 4.3: measured and predicted ankle and knee, the first ``figure_seconds`` of one test trial per activity.

    ``kept_repeat``: one repeat's ``{"split": Split, "predictions": {part number: DataFrame}}`` (60 Hz).
    """
    fig, axes = new_figure(len(order), 2, aspect=0.25 * len(order) + 0.1, squeeze=False)
    for i, act in enumerate(order):
        k = next(k for k, p in enumerate(kept_repeat["split"].test) if cohort.index.at[p.row, "group"] == act)
        part, pred = kept_repeat["split"].test[k], kept_repeat["predictions"][k]
        seg = pred.iloc[: int(figure_seconds * 60)]
        meas = cohort.frames[part.row].loc[seg.index]
        for j, ch in enumerate([_ANKLE, _KNEE]):
            ax = axes[i, j]
            ax.plot(seg.index - seg.index[0], meas[ch], color=PALETTE[2], label="measured")
            ax.plot(seg.index - seg.index[0], seg[ch], color=PALETTE[3], ls="--", label="predicted")
            ax.set_title(f"{act}: {'ankle' if j == 0 else 'knee'} ({cohort.index.at[part.row, 'subject']})", fontsize=8)
            ax.set_ylabel("deg")
    axes[-1, 0].set_xlabel("time (s)")
    axes[-1, 1].set_xlabel("time (s)")
    axes[0, 0].legend(fontsize=7)
    return fig


def rmse_by_activity(exp1: pd.DataFrame, order: Sequence[str]):
    """Fig 4.4: RMSE of the ankle and the knee per activity (mean and SD over repeats)."""
    m = exp1.groupby(["activity", "joint"])["rmse_deg"].agg(["mean", "std"]).reindex(order, level=0).reset_index()
    fig, ax = new_figure(aspect=0.45)
    x = np.arange(len(order))
    for j, (joint, color) in enumerate([("ankle", PALETTE[3]), ("knee", PALETTE[0])]):
        d = m[m.joint == joint].set_index("activity").reindex(order)
        ax.bar(x + (j - 0.5) * 0.38, d["mean"], 0.38, yerr=d["std"].fillna(0), color=color, label=joint, capsize=3)
    ax.set_xticks(x, order)
    ax.set_ylabel("RMSE (deg)")
    ax.legend()
    return fig


def sensor_configuration(exp1: pd.DataFrame, sensors: pd.DataFrame, order: Sequence[str]):
    """Fig 4.6: RMSE (mean of ankle and knee) with full-body and lower-limb inputs, per activity."""
    fig, ax = new_figure(aspect=0.45)
    mm = _joint_mean(exp1).groupby("activity")["rmse_deg"].agg(["mean", "std"]).reindex(order)
    ml = _joint_mean(sensors).groupby("activity")["rmse_deg"].agg(["mean", "std"]).reindex(order)
    x = np.arange(len(order))
    ax.bar(x - 0.19, mm["mean"], 0.38, yerr=mm["std"].fillna(0), color=PALETTE[0], label="full body", capsize=3)
    ax.bar(x + 0.19, ml["mean"], 0.38, yerr=ml["std"].fillna(0), color=PALETTE[3], label="lower limb", capsize=3)
    ax.set_xticks(x, order)
    ax.set_ylabel("RMSE, mean of ankle and knee (deg)")
    ax.legend()
    return fig


def amount_of_data(by_n: pd.DataFrame, by_p: pd.DataFrame):
    """Fig 4.7: stairs RMSE against the number of training subjects and the percent of each subject's data."""
    fig, ax = new_figure(aspect=0.45)
    n_mean = _mean_over_joints(by_n, "n_subjects").groupby("n_subjects")["rmse_deg"].agg(["mean", "std"])
    p_mean = _mean_over_joints(by_p, "percent").groupby("percent")["rmse_deg"].agg(["mean", "std"])
    ax.errorbar(n_mean.index, n_mean["mean"], yerr=n_mean["std"].fillna(0), color=PALETTE[0], marker="o", capsize=3)
    ax.set_xlabel("training subjects", color=PALETTE[0])
    ax.set_ylabel("stairs RMSE, mean of ankle and knee (deg)")
    ax2 = ax.twiny()
    ax2.errorbar(p_mean.index, p_mean["mean"], yerr=p_mean["std"].fillna(0), color=PALETTE[1], marker="s", capsize=3)
    ax2.set_xlabel("percent of each subject's data", color=PALETTE[1])
    return fig


def knee_ablation(exp1: pd.DataFrame, ablation: pd.DataFrame, order: Sequence[str]):
    """Fig 4.9: change of the ankle RMSE without the measured right knee among the inputs, per activity."""
    without = exp1[exp1.joint == "ankle"].set_index(["repeat", "activity"])["rmse_deg"]
    with_knee = ablation[ablation.joint == "ankle"].set_index(["repeat", "activity"])["rmse_deg"]
    delta = (without - with_knee).rename("delta_rmse_deg").reset_index()
    d = delta.groupby("activity")["delta_rmse_deg"].agg(["mean", "std"]).reindex(order)
    fig, ax = new_figure(aspect=0.45)
    ax.bar(order, d["mean"], yerr=d["std"].fillna(0), color=PALETTE[3], capsize=3)
    ax.axhline(0, color="0.3", lw=0.8)
    ax.set_ylabel("ankle RMSE change without the knee (deg)")
    return fig


def transition(example: Mapping[str, Any], *, before: str, after: str, window_s: float):
    """Fig 4.5: measured and predicted ankle around a ``before`` -> ``after`` transition (``transition_example``)."""
    tt = example["time_s"] - example["t_transition_s"]
    fig, ax = new_figure(aspect=0.4)
    ax.plot(tt, example["measured"][_ANKLE], color=PALETTE[2], label="measured")
    ax.plot(tt, example["predicted"][_ANKLE], color=PALETTE[3], ls="--", label="predicted")
    ax.axvline(0, color="0.4", lw=0.8)
    ax.text(-window_s * 0.95, ax.get_ylim()[1] * 0.9, before, fontsize=8)
    ax.text(window_s * 0.05, ax.get_ylim()[1] * 0.9, after, fontsize=8)
    ax.set_xlabel("time from transition (s)")
    ax.set_ylabel("ankle (deg)")
    ax.legend(fontsize=7)
    return fig


def real_mocap_rmse(real: pd.DataFrame):
    """Experiment 7: RMSE per collection, activity and joint on the real public mocap."""
    fig, ax = new_figure(aspect=0.45)
    rm = real.groupby(["collection", "activity", "joint"])["rmse_deg"].mean().unstack("joint")
    rm.plot.bar(ax=ax, color=[PALETTE[3], PALETTE[0]][: rm.shape[1]])
    ax.set_ylabel("RMSE (deg)")
    ax.set_xlabel("")
    return fig


def validation_curves(curves: pd.DataFrame):
    """Every trained model's validation RMSE against optimiser steps, one panel per experiment.

    ``curves``: :meth:`analysis.coordination.curves.CurveLog.frame` (experiment 3's levels share one panel).
    Each model's best evaluation is marked.
    """
    panel = curves["experiment"].str.replace(r"^exp3_.*", "exp3", regex=True)
    names = list(dict.fromkeys(panel))
    ncols = min(3, max(1, len(names)))
    nrows = int(np.ceil(len(names) / ncols))
    fig, axes = new_figure(nrows, ncols, aspect=0.28 * nrows + 0.05, squeeze=False)
    for ax, name in zip(axes.flat, names, strict=False):
        sub = curves[panel == name]
        for k, ((_, _), g) in enumerate(sub.groupby(["experiment", "model"], sort=False)):
            color = PALETTE[k % len(PALETTE)]
            ax.plot(g["step"], g["val_rmse_deg"], color=color, lw=1.0, alpha=0.85)
            b = g.loc[g["val_rmse_deg"].idxmin()]
            ax.plot(b["step"], b["val_rmse_deg"], "o", color=color, ms=3)
        ax.set_title(name, fontsize=8)
        ax.set_xlabel("optimiser steps", fontsize=7)
        ax.set_ylabel("validation RMSE (deg)", fontsize=7)
    for ax in list(axes.flat)[len(names) :]:
        ax.set_visible(False)
    return fig


def error_floor(table: pd.DataFrame, reference: Mapping[tuple[str, str], float] | None = None):
    """The model's RMSE (mean, SD over repeats) beside the generator's two error floors, per activity and joint.

    ``table``: :func:`analysis.coordination.report.floor_table`. ``reference``: optional values drawn as
    hollow diamonds (e.g. the dissertation's, keyed by (activity, joint)).
    """
    fig, ax = new_figure(aspect=0.45)
    labels = [f"{a}\n{j}" for a, j in table.index]
    x = np.arange(len(table))
    ax.bar(
        x - 0.27,
        table["model_rmse_deg"],
        0.27,
        yerr=table["model_rmse_sd"].fillna(0),
        color=PALETTE[0],
        capsize=3,
        label="model (this run)",
    )
    ax.bar(x, table["floor_unseen_subject_deg"], 0.27, color=PALETTE[3], label="floor, unseen subject")
    ax.bar(x + 0.27, table["floor_within_trial_deg"], 0.27, color=PALETTE[2], label="floor, within trial")
    if reference:
        ref = [reference.get(k, np.nan) for k in table.index]
        ax.plot(x - 0.27, ref, "D", mfc="none", mec="k", ms=6, label="dissertation")
    ax.set_xticks(x, labels)
    ax.set_ylabel("RMSE (deg)")
    ax.legend(fontsize=7)
    return fig
