"""Data overview and quality control of the ingested trials (``notebooks/01_data.ipynb``).

Works on the ingest stage's output: the per-source ``index.csv`` (identity and
QC numbers of every trial) and the interim parquet files, read lazily through
:class:`analysis.io.interim.InterimDataset`. The notebook's entry point is
:func:`analysis.overview.chapter.run` (``run(params) -> DataResult``), also
importable as ``analysis.overview.run``.
"""

from __future__ import annotations

import importlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from ..gait import CycleSegmenter, mean_sd_curves
from ..io.dataset import Dataset


def summarise(index: pd.DataFrame) -> pd.DataFrame:
    """Trials, subjects and minutes per source and activity (ok trials only)."""
    ok = index[index["status"] == "ok"]
    g = ok.groupby(["source", "data_source", "activity"], sort=True)
    out = g.agg(
        n_trials=("trial", "size"),
        n_subjects=("subject", "nunique"),
        minutes=("duration_s", lambda s: float(s.sum()) / 60.0),
        rate_hz=("sampling_rate_hz", lambda s: ";".join(f"{v:g}" for v in sorted(set(s)))),
        n_joints=("n_joints", "median"),
    ).reset_index()
    return out


def flag_trials(
    index: pd.DataFrame, *, max_missing_pct: float, max_gap_s: float, rate_tolerance: float
) -> pd.DataFrame:
    """QC flags per trial: missing values, gaps, a measured rate that disagrees with the stated one, read errors."""
    out = index[["source", "subject", "activity", "trial", "status"]].copy()
    out["flag_error"] = index["status"] != "ok"
    out["flag_missing"] = index["missing_pct"].fillna(100.0) > max_missing_pct
    out["flag_gap"] = index["max_gap_s"].fillna(np.inf) > max_gap_s
    rel = (index["measured_rate_hz"] - index["sampling_rate_hz"]).abs() / index["sampling_rate_hz"]
    out["flag_rate"] = rel.fillna(np.inf) > rate_tolerance
    out["flagged"] = out[["flag_error", "flag_missing", "flag_gap", "flag_rate"]].any(axis=1)
    return out


def joint_ranges(qc_ranges: pd.DataFrame, channels: Sequence[tuple[str, str]]) -> pd.DataFrame:
    """Median (over trials) range of motion per source, activity and channel, in degrees."""
    wanted = pd.MultiIndex.from_tuples([tuple(c) for c in channels], names=["joint", "plane"])
    r = qc_ranges.set_index(["joint", "plane"])
    r = r[r.index.isin(wanted)].reset_index()
    r["channel"] = r["joint"] + " " + r["plane"]
    return r.pivot_table(index=["source", "activity"], columns="channel", values="range_deg", aggfunc="median")


@dataclass
class ActivityCycles:
    """Normalised gait cycles of one source/activity, pooled over its trials."""

    source: str
    activity: str
    data_source: str
    channels: list[tuple[str, str]]
    cycles: np.ndarray  # (n_cycles, n_points, n_channels); NaN where a trial lacks a channel
    groups: np.ndarray  # (n_cycles,) group label of each cycle (e.g. the collection)
    n_trials: int
    n_rejected: int

    @property
    def n_cycles(self) -> int:
        return int(self.cycles.shape[0])

    def mean_sd(self) -> tuple[np.ndarray, np.ndarray]:
        return mean_sd_curves(self.cycles)

    def mean_cycle_range(self, channel: tuple[str, str]) -> float | None:
        """Range (max - min) of the mean cycle of ``channel``; ``None`` without cycles or channel."""
        channel = tuple(channel)
        if not self.n_cycles or channel not in self.channels:
            return None
        curve = np.nanmean(self.cycles[:, :, self.channels.index(channel)], axis=0)
        return None if np.all(np.isnan(curve)) else float(np.nanmax(curve) - np.nanmin(curve))


def pool_cycles(
    trials,
    channels: Sequence[tuple[str, str]],
    segmenter: CycleSegmenter,
    *,
    source: str,
    activity: str,
    data_source: str,
) -> ActivityCycles:
    """Cut ``(trial, group label)`` pairs into cycles and pool them.

    Trials that lack the reference channel are skipped; channels a trial lacks
    are NaN for its cycles.
    """
    channels = [tuple(c) for c in channels]
    pooled, labels, n_trials, n_rej = [], [], 0, 0
    for trial, group in trials:
        kin = trial.kinematics
        if tuple(segmenter.reference) not in kin.columns:
            continue
        present = [c for c in channels if c in kin.columns]
        seg = segmenter.clone(channels=present).segment(kin)
        n_rej += seg.n_rejected_
        if seg.cycles_.shape[0] == 0:
            continue
        full = np.full((seg.cycles_.shape[0], seg.n_points, len(channels)), np.nan)
        for k, c in enumerate(present):
            full[:, :, channels.index(c)] = seg.cycles_[:, :, k]
        pooled.append(full)
        labels += [group] * full.shape[0]
        n_trials += 1
    cycles = np.concatenate(pooled) if pooled else np.empty((0, segmenter.n_points, len(channels)))
    return ActivityCycles(
        source, activity, data_source, channels, cycles, np.array(labels, dtype=object), n_trials, n_rej
    )


def activity_cycles(
    dataset: Dataset, channels: Sequence[tuple[str, str]], segmenter: CycleSegmenter, *, group_by: str | None = None
) -> list[ActivityCycles]:
    """Cut every trial of ``dataset`` into cycles and pool them per source and activity.

    ``group_by`` names an index column (default: ``collection`` when the index
    has it, else ``subject``) whose value labels each cycle, so that a figure
    can draw one curve per group.
    """
    idx = dataset.index
    idx = idx[idx["status"] == "ok"] if "status" in idx.columns else idx
    if group_by is None:
        group_by = "collection" if "collection" in idx.columns and idx["collection"].notna().any() else "subject"
    out = []
    for (source, activity), sub in dataset._with_index(idx).groupby(["source", "activity"]):
        data_source = str(sub.index["data_source"].iloc[0]) if "data_source" in sub.index.columns else ""
        groups = sub.index[group_by].astype(str).tolist()
        out.append(
            pool_cycles(
                zip(sub.trials(), groups, strict=True),
                channels,
                segmenter,
                source=source,
                activity=activity,
                data_source=data_source,
            )
        )
    return out


def terrain_cycles(
    dataset: Dataset,
    channels: Sequence[tuple[str, str]],
    segmenter: CycleSegmenter,
    truth_of,
    *,
    min_purity: float = 0.9,
) -> ActivityCycles:
    """Cycles of every trial labelled by the terrain they were walked on, from a per-frame ground truth.

    ``truth_of(row)`` returns the trial's ground truth (index ``time_s``, column
    ``terrain``) or ``None``. A cycle is kept when at least ``min_purity`` of its
    frames share one terrain; ``groups`` then holds that terrain.
    """
    channels = [tuple(c) for c in channels]
    pooled, labels, n_trials, n_rej = [], [], 0, 0
    idx = dataset.index
    for (_, row), trial in zip(idx.iterrows(), dataset.trials(), strict=True):
        truth = truth_of(row)
        kin = trial.kinematics
        if truth is None or tuple(segmenter.reference) not in kin.columns:
            continue
        present = [c for c in channels if c in kin.columns]
        seg = segmenter.clone(channels=present).segment(kin)
        n_rej += seg.n_rejected_
        t_truth = truth.index.to_numpy(dtype=float)
        terrain = truth["terrain"].to_numpy()
        for k, (start, end) in enumerate(zip(seg.cycle_table_["start_s"], seg.cycle_table_["end_s"], strict=True)):
            sel = terrain[(t_truth >= start) & (t_truth <= end)]
            if sel.size == 0:
                continue
            values, counts = np.unique(sel, return_counts=True)
            if counts.max() / sel.size < min_purity:
                n_rej += 1
                continue
            full = np.full((1, seg.n_points, len(channels)), np.nan)
            for j, c in enumerate(present):
                full[0, :, channels.index(c)] = seg.cycles_[k, :, j]
            pooled.append(full)
            labels.append(str(values[np.argmax(counts)]))
        n_trials += 1
    cycles = np.concatenate(pooled) if pooled else np.empty((0, segmenter.n_points, len(channels)))
    source = ",".join(sorted(idx["source"].unique())) if "source" in idx.columns else ""
    data_source = str(idx["data_source"].iloc[0]) if "data_source" in idx.columns and len(idx) else ""
    return ActivityCycles(
        source, "by terrain", data_source, channels, cycles, np.array(labels, dtype=object), n_trials, n_rej
    )


def compare_mean_cycles(a: ActivityCycles, b: ActivityCycles) -> pd.DataFrame:
    """Mean-cycle agreement of two pooled sets on their common channels.

    Both sets must be cut the same way (cycles from the same reference event).
    Returns per channel the Pearson correlation of the two mean cycles, their
    ranges of motion and the relative ROM difference ``(a - b) / b``.
    """
    rows = []
    for ch in a.channels:
        if ch not in b.channels or not a.n_cycles or not b.n_cycles:
            continue
        ma = np.nanmean(a.cycles[:, :, a.channels.index(ch)], axis=0)
        mb = np.nanmean(b.cycles[:, :, b.channels.index(ch)], axis=0)
        if np.isnan(ma).all() or np.isnan(mb).all():
            continue
        rom_a, rom_b = float(np.nanmax(ma) - np.nanmin(ma)), float(np.nanmax(mb) - np.nanmin(mb))
        rows.append(
            {
                "joint": ch[0],
                "plane": ch[1],
                "r": float(np.corrcoef(ma, mb)[0, 1]),
                "rom_a_deg": rom_a,
                "rom_b_deg": rom_b,
                "rom_diff": (rom_a - rom_b) / rom_b if rom_b else np.nan,
            }
        )
    return pd.DataFrame(rows)


def plot_activity_overview(ac: ActivityCycles, *, ncols: int = 3):
    """Mean +/- SD of each channel over the pooled cycles of one activity; returns the figure."""
    from ..plotting import PALETTE, new_figure

    n = len(ac.channels)
    nrows = int(np.ceil(n / ncols))
    fig, axes = new_figure(nrows, ncols, aspect=0.3 * nrows + 0.1, squeeze=False)
    pct = np.linspace(0, 100, ac.cycles.shape[1])
    groups = sorted(set(ac.groups.tolist()))
    for k, (joint, plane) in enumerate(ac.channels):
        ax = axes.flat[k]
        drawn = False
        for g_i, g in enumerate(groups):
            c = ac.cycles[ac.groups == g, :, k]
            c = c[~np.all(np.isnan(c), axis=1)]
            if c.shape[0] == 0:
                continue
            mean = c.mean(axis=0)
            sd = c.std(axis=0, ddof=1) if c.shape[0] > 1 else np.zeros_like(mean)
            color = PALETTE[g_i % len(PALETTE)]
            style = ("-", "--", ":")[(g_i // len(PALETTE)) % 3]  # more groups than colours: vary the line style
            ax.fill_between(pct, mean - sd, mean + sd, color=color, alpha=0.2, lw=0)
            ax.plot(pct, mean, color=color, ls=style, label=f"{g} (n={c.shape[0]})")
            drawn = True
        if not drawn:
            ax.text(0.5, 0.5, "not in this source", ha="center", va="center", transform=ax.transAxes, color="0.5")
        ax.set_title(f"{joint} {plane}")
        ax.set_xlabel("% cycle")
        ax.set_ylabel("deg")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(
            handles, labels, loc="outside lower center", ncols=min(4, len(labels)), title="mean ± SD over cycles"
        )
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    fig.suptitle(
        f"{ac.source}: {ac.activity} ({ac.n_cycles} cycles, {ac.n_trials} trials; "
        "cycles start at left-knee flexion peaks)"
    )
    return fig


# ----------------------------------------------------------------------------- localisation course (ingested)


def course_errors(course_dir) -> pd.DataFrame:
    """Localisation error of every trial of an ingested course (``data/interim/<source>``, layout ``course``).

    ``course_dir`` holds the ingest's ``index.csv`` and per trial the estimate
    and the truth on the estimate's aligned timestamps
    (:func:`analysis.io.course.read_course_trial`: the streams exactly as
    :func:`analysis.io.poses.align_poses` gave them from the raw bag); the
    error is the 3-D distance. Returns one row per trial, in the index's order:
    subject, speed, map_laps, trial, rmse_m, mean_m, n, stem.
    """
    from pathlib import Path

    from ..io.course import read_course_index, read_course_trial

    course_dir = Path(course_dir)
    rows = []
    for r in read_course_index(course_dir).itertuples():
        frames = read_course_trial(course_dir, r)
        d = frames.estimate[["x_m", "y_m", "z_m"]].to_numpy() - frames.truth[["x_m", "y_m", "z_m"]].to_numpy()
        err = np.linalg.norm(d, axis=1)
        rows.append(
            {
                "subject": r.subject_id,
                "speed": r.speed,
                "map_laps": int(r.map_laps),
                "trial": int(r.trial),
                "rmse_m": float(np.sqrt(np.mean(err**2))),
                "mean_m": float(err.mean()),
                "n": int(err.size),
                "stem": r.stem,
            }
        )
    return pd.DataFrame(rows)


def plot_course(scene: dict, truth: pd.DataFrame, estimate: pd.DataFrame, *, title: str = ""):
    """Top view of the course regions with one trial's truth and estimate (columns ``x_m, y_m``)."""
    from matplotlib.patches import Polygon

    from ..plotting import PALETTE, new_figure

    fig, ax = new_figure(aspect=0.62)
    colours = {"W": "0.92", "R": "#cfe3f3", "SA": "#f6dcb8", "P": "#d9ecd0", "SD": "#f1c9c0"}
    seen = set()
    # level walking (W) usually covers everything else: draw it underneath
    for reg in sorted(scene.get("regions", []), key=lambda r: r["label"] != "W"):
        lab = reg["label"]
        ax.add_patch(
            Polygon(
                reg["polygon"],
                closed=True,
                fc=colours.get(lab, "0.85"),
                ec="0.6",
                lw=0.5,
                zorder=0 if lab == "W" else 1,
                label=None if lab in seen else f"region {lab}",
            )
        )
        seen.add(lab)
    ax.plot(truth["x_m"], truth["y_m"], color=PALETTE[0], lw=1.0, label="Vicon truth (shank device)")
    ax.plot(estimate["x_m"], estimate["y_m"], color=PALETTE[3], lw=0.6, alpha=0.8, label="Tango-like estimate")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    fig.legend(*ax.get_legend_handles_labels(), loc="outside right upper", fontsize=7)
    return fig


def camera_sample_frames(
    video,
    truth: pd.DataFrame,
    camera_start_offset_s: float,
    *,
    n_per_row: int = 4,
    lead_s: tuple[float, ...] = (3.0, 2.0, 1.0, 0.0),
):
    """Frames of a head-camera recording: level walking, and the seconds before the first stair ascent.

    ``video`` is a :class:`analysis.io.pupil.PupilVideo`; ``truth`` the trial's
    ground truth (``terrain`` per kinematics frame); kinematics time = video
    time - ``camera_start_offset_s``. Returns a figure (two rows).
    """
    from ..plotting import new_figure

    t_video = np.asarray(video.timestamps_s) - camera_start_offset_s
    terrain = truth["terrain"].to_numpy()
    t_truth = truth.index.to_numpy(dtype=float)
    onset = np.flatnonzero((terrain[1:] == "stair_ascent") & (terrain[:-1] != "stair_ascent"))
    flat = t_truth[np.isin(terrain, ["flat_corridor", "flat_classroom"])]
    picks = [
        ("level walking", float(flat[int(i)])) for i in np.linspace(0, flat.size - 1, n_per_row + 2)[1:-1].astype(int)
    ]
    if onset.size:
        t_on = float(t_truth[onset[0] + 1])
        picks += [(f"{lead:.0f} s before stairs" if lead else "stairs reached", t_on - lead) for lead in lead_s]
    fig, axes = new_figure(2, n_per_row, aspect=0.42, squeeze=False)
    for ax, (label, t) in zip(axes.flat, picks, strict=False):
        k = int(np.argmin(np.abs(t_video - t)))
        ax.imshow(video.frame(k))
        ax.set_title(f"{label}\nt = {t_video[k]:.1f} s", fontsize=7)
        ax.axis("off")
    for ax in list(axes.flat)[len(picks) :]:
        ax.axis("off")
    return fig


#: Lazy re-exports (name -> submodule): the chapter's entry point lives in :mod:`.chapter`, which imports this
#: module; it is loaded on first use, so that importing a plot from here (Chapter 3 does) does not load the chapter.
_LAZY = {"run": "chapter", "DataResult": "chapter"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
