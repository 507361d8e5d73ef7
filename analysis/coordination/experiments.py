"""The Chapter 4 experiments: train on leave-subjects-out splits, evaluate per activity, repeat.

A :class:`Cohort` is the ingested coordination trials in memory (one DataFrame per
trial, plus the index with each trial's activity group). :func:`run_repeats` trains
one model per repeat (repeat ``r``: held-out subjects rotated by ``r``, seed
``seed + r``) and returns one row per repeat, activity group and predicted joint
with the outcome measures of section 4.2.7: RMSE (deg), Pearson correlation, the
range of motion of the measured angle and the RMSE as a percentage of it. Each row
names its held-out test ``subject`` (repeats cycle through a group's subjects, so
repeats are not independent: the statistics average them per subject first, see
:mod:`~analysis.coordination.summary`) and the model's convergence (``best_epoch``,
``last_epoch``, ``still_improving``: :mod:`~analysis.coordination.convergence`).

Examples
--------
>>> import numpy as np
>>> t = np.linspace(0, 1, 61)
>>> m = outcome_measures(np.sin(2 * np.pi * t) * 10, np.sin(2 * np.pi * t) * 10 + 1.0)
>>> round(m["rmse_deg"], 3), round(m["pcc"], 3), round(m["rom_deg"], 1), round(m["percent_rom_error"], 2)
(1.0, 1.0, 20.0, 5.0)
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from torch import nn

from ..io.interim import InterimDataset
from .baselines import fit_linear, fit_mlp
from .cluster import map_tasks
from .convergence import model_convergence
from .model import INPUT_SETS, TARGET_CHANNELS, Channel, ModelArtifact
from .splits import ACTIVITY_GROUPS, Part, Split, activity_group, check_no_leakage, subject_split
from .training import EvalScaling, fit_coordination_model, predict_trial

#: Short joint names of the predicted channels, used as keys in the metrics.
JOINT_NAMES: dict[Channel, str] = {("jRightKnee", "Sagittal"): "knee", ("jRightAnkle", "Sagittal"): "ankle"}
#: Outcome measures, in the order they are reported.
MEASURES: tuple[str, ...] = ("rmse_deg", "pcc", "rom_deg", "percent_rom_error")
#: The convergence columns of a results table (:func:`analysis.coordination.convergence.model_convergence`).
CONVERGENCE_COLUMNS: tuple[str, ...] = ("best_epoch", "last_epoch", "still_improving")
#: Columns of a results table of :func:`run_repeats` (``subject``: the held-out test subject of that activity
#: group in that repeat).
RESULT_COLUMNS: tuple[str, ...] = (
    "repeat",
    "activity",
    "subject",
    "joint",
    *MEASURES,
    "n_frames",
    "best_val_rmse_deg",
    *CONVERGENCE_COLUMNS,
)


@dataclass
class Cohort:
    """Trials in memory: ``index`` (one row per trial: subject, activity, trial, group, ...) and ``frames``."""

    index: pd.DataFrame
    frames: list[pd.DataFrame]
    data_source: str

    def part(self, p: Part) -> pd.DataFrame:
        return p.slice(self.frames[p.row])

    def parts(self, parts: Sequence[Part]) -> list[pd.DataFrame]:
        return [self.part(p) for p in parts]


def load_cohort(
    root: str | Path, source: str, *, exclude_subjects: Sequence[str] = (), groups: Sequence[str] = ACTIVITY_GROUPS
) -> Cohort:
    """Read the ingested trials of ``source`` whose activity is in ``groups`` (``exclude_subjects`` left out)."""
    ds = InterimDataset(root, sources=[source])
    idx = ds.index
    keep = idx["activity"].map(activity_group).isin(list(groups)) & ~idx["subject"].isin(list(exclude_subjects))
    if not keep.any():
        raise ValueError(f"{root}/{source}: no trial of the activity groups {list(groups)}")
    sub = ds.subset(
        activity=sorted(idx.loc[keep, "activity"].unique()), subject=sorted(idx.loc[keep, "subject"].unique())
    )
    frames, sources = [], set()
    for row, trial in zip(sub.index.itertuples(), sub.trials(), strict=True):
        df = trial.kinematics
        df.attrs["name"] = f"{source}/{row.subject}/{row.activity}/{row.trial}"
        frames.append(df)
        sources.add(trial.data_source)
    out_idx = sub.index.copy()
    out_idx["group"] = out_idx["activity"].map(activity_group)
    return Cohort(out_idx, frames, " + ".join(sorted(sources)))


def outcome_measures(true: np.ndarray, pred: np.ndarray, rom_deg: float | None = None) -> dict[str, float]:
    """RMSE, Pearson r, range of motion (of ``true`` unless given) and RMSE as % of it."""
    true, pred = np.asarray(true, float), np.asarray(pred, float)
    ok = np.isfinite(true) & np.isfinite(pred)
    true, pred = true[ok], pred[ok]
    rmse = float(np.sqrt(np.mean((pred - true) ** 2)))
    pcc = float(np.corrcoef(true, pred)[0, 1]) if true.std() > 0 and pred.std() > 0 else float("nan")
    rom = float(np.ptp(true)) if rom_deg is None else float(rom_deg)
    return {"rmse_deg": rmse, "pcc": pcc, "rom_deg": rom, "percent_rom_error": 100 * rmse / rom if rom > 0 else np.nan}


def evaluate(
    artifact: ModelArtifact,
    cohort: Cohort,
    parts: Sequence[Part],
    *,
    eval_input_scaling: EvalScaling = "per_trial",
    keep_predictions: bool = False,
    net: nn.Module | None = None,
) -> tuple[pd.DataFrame, dict[int, pd.DataFrame]]:
    """Outcome measures per activity group and joint over the test ``parts`` (pooled per group).

    The range of motion of a group is the mean over its test trials of each trial's range.
    Returns the table and, if asked, the predictions per part (keyed by position in ``parts``).
    ``net``: the network to use (default ``artifact.build_model()``; baselines pass theirs).
    """
    net = artifact.build_model() if net is None else net
    by_group: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    preds = {}
    for k, p in enumerate(parts):
        df = cohort.part(p)
        if len(df) < artifact.window:
            continue
        pred = predict_trial(artifact, df, eval_input_scaling=eval_input_scaling, net=net)
        true = df.loc[pred.index, list(artifact.target_channels)]
        by_group.setdefault(cohort.index.at[p.row, "group"], []).append((true.to_numpy(), pred.to_numpy()))
        if keep_predictions:
            preds[k] = pred
    rows = []
    for g, pairs in by_group.items():
        for j, ch in enumerate(artifact.target_channels):
            t = np.concatenate([a[:, j] for a, _ in pairs])
            q = np.concatenate([b[:, j] for _, b in pairs])
            rom = float(np.mean([np.ptp(a[:, j]) for a, _ in pairs]))
            rows.append(
                {
                    "activity": g,
                    "joint": JOINT_NAMES.get(tuple(ch), f"{ch[0]}|{ch[1]}"),
                    **outcome_measures(t, q, rom),
                    "n_frames": int(t.size),
                }
            )
    return pd.DataFrame(rows), preds


def restrict_training(
    split: Split, cohort: Cohort, *, percent: float = 100.0, n_subjects: int | None = None, seed: int = 0
) -> Split:
    """The split with fewer training data: ``n_subjects`` (drawn with ``seed``) and/or the first ``percent`` of each trial."""
    train = list(split.train)
    if n_subjects is not None:
        subjects = sorted({cohort.index.at[p.row, "subject"] for p in train})
        if n_subjects > len(subjects):
            raise ValueError(f"{n_subjects} training subjects asked for, the split has {len(subjects)}")
        keep = set(np.random.default_rng(seed).choice(subjects, size=n_subjects, replace=False).tolist())
        train = [p for p in train if cohort.index.at[p.row, "subject"] in keep]
    if not 0 < percent <= 100:
        raise ValueError(f"percent must be in (0, 100], got {percent}")
    if percent < 100:
        train = [Part(p.row, p.start_frac, p.start_frac + (p.end_frac - p.start_frac) * percent / 100) for p in train]
    return Split(
        tuple(train),
        split.val,
        split.test,
        split.test_subjects,
        split.val_subjects,
        {**split.meta, "percent": percent, "n_subjects": n_subjects},
    )


def run_repeats(
    cohort: Cohort,
    *,
    repeats: int,
    training: Mapping[str, Any],
    input_channels: Sequence[Channel] | str = "full_body",
    target_channels: Sequence[Channel] = TARGET_CHANNELS,
    validation: str = "trial",
    val_fraction: float = 0.3,
    groups: Sequence[str] = ACTIVITY_GROUPS,
    percent: float = 100.0,
    n_subjects: int | None = None,
    seed: int = 0,
    eval_input_scaling: EvalScaling = "per_trial",
    keep_predictions: bool = False,
    progress: bool = False,
    on_model: Callable[[int, ModelArtifact, Split], None] | None = None,
    model: str = "lstm",
    mlp_hidden: Sequence[int] = (64, 64),
    n_jobs: int = 1,
) -> tuple[pd.DataFrame, dict[int, dict[int, pd.DataFrame]]]:
    """Train and evaluate one model per repeat; see the module docstring.

    Each repeat is one call of :func:`run_repeat`, run through :func:`~analysis.coordination.cluster.map_tasks`:
    in this process (``n_jobs`` 1, the default), as Ray tasks on a local Ray instance with ``n_jobs`` CPUs, or
    as Ray tasks on the cluster that ``RAY_ADDRESS`` names. Every backend gives the same table (same seeds, one
    torch thread per task).

    Parameters
    ----------
    cohort
        The trials.
    repeats
        Number of models (held-out subjects rotate, seeds ``seed + r``).
    training
        Keyword arguments of :func:`~analysis.coordination.training.fit_coordination_model`
        (window, sizes, learning rate, batch size, epochs, noise, ...).
    input_channels
        Channels or the name of an :data:`~analysis.coordination.model.INPUT_SETS` entry.
    target_channels
        Predicted channels.
    validation, val_fraction, groups
        See :func:`~analysis.coordination.splits.subject_split`.
    percent, n_subjects
        Less training data (:func:`restrict_training`).
    seed
        Base seed.
    eval_input_scaling
        How test inputs are normalised (``per_trial``: the dissertation's).
    keep_predictions
        Return the test predictions of every repeat (``{repeat: {part number: DataFrame}}``).
    progress
        tqdm bar over completed repeats.
    on_model
        Called with (repeat, artefact, split) for each repeat, in repeat order, in this process, after the
        trainings.
    model
        ``lstm`` (the coordination model), or the baselines ``linear`` and ``mlp`` (same windows).
    mlp_hidden
        Hidden layer widths of the ``mlp`` baseline.
    n_jobs
        Repeats at a time on a local Ray instance when ``RAY_ADDRESS`` is unset (1: one after the other in this
        process).

    Returns
    -------
    (pandas.DataFrame, dict)
        Columns :data:`RESULT_COLUMNS`, and the kept predictions.
    """
    if model not in REPEAT_MODELS:
        raise ValueError(f"model must be 'lstm', 'mlp' or 'linear', got {model!r}")
    channels = INPUT_SETS[input_channels] if isinstance(input_channels, str) else tuple(input_channels)
    one = functools.partial(
        run_repeat,
        training=dict(training),
        input_channels=channels,
        target_channels=target_channels,
        validation=validation,
        val_fraction=val_fraction,
        groups=groups,
        percent=percent,
        n_subjects=n_subjects,
        seed=seed,
        eval_input_scaling=eval_input_scaling,
        keep_predictions=keep_predictions,
        model=model,
        mlp_hidden=mlp_hidden,
        return_artifact=on_model is not None,
    )
    outs = map_tasks(one, range(repeats), shared=cohort, n_jobs=n_jobs, progress=progress, desc="repeats")
    tables, kept = [], {}
    for r, out in enumerate(outs):
        tables.append(out.table)
        if keep_predictions:
            kept[r] = {"split": out.split, "predictions": out.predictions}
        if on_model is not None:
            on_model(r, out.artifact, out.split)
    return pd.concat(tables, ignore_index=True)[list(RESULT_COLUMNS)], kept


#: The models :func:`run_repeats` trains.
REPEAT_MODELS: tuple[str, ...] = ("lstm", "mlp", "linear")


@dataclass
class RepeatOutput:
    """What one repeat returns: its rows of the results table, its split, kept predictions and artefact."""

    table: pd.DataFrame
    split: Split
    predictions: dict[int, pd.DataFrame]
    artifact: ModelArtifact | None


def run_repeat(
    r: int,
    cohort: Cohort,
    *,
    training: Mapping[str, Any],
    input_channels: Sequence[Channel],
    target_channels: Sequence[Channel] = TARGET_CHANNELS,
    validation: str = "trial",
    val_fraction: float = 0.3,
    groups: Sequence[str] = ACTIVITY_GROUPS,
    percent: float = 100.0,
    n_subjects: int | None = None,
    seed: int = 0,
    eval_input_scaling: EvalScaling = "per_trial",
    keep_predictions: bool = False,
    model: str = "lstm",
    mlp_hidden: Sequence[int] = (64, 64),
    return_artifact: bool = False,
) -> RepeatOutput:
    """Repeat ``r`` of :func:`run_repeats` (its split, training with seed ``seed + r``, evaluation), on its own.

    The arguments are those of :func:`run_repeats` (``input_channels`` as channels); ``return_artifact`` keeps
    the trained artefact in the output.
    """
    split = subject_split(
        cohort.index, repeat=r, validation=validation, val_fraction=val_fraction, groups=groups, seed=seed
    )
    split = restrict_training(split, cohort, percent=percent, n_subjects=n_subjects, seed=seed + r)
    check_no_leakage(cohort.index, split)
    info = {
        "test_subjects": list(split.test_subjects),
        "val_subjects": list(split.val_subjects),
        "repeat": r,
        "validation": validation,
        "percent": percent,
        "n_subjects": n_subjects,
    }
    train, val = cohort.parts(split.train), cohort.parts(split.val)
    net = None
    if model == "lstm":
        art = fit_coordination_model(
            train,
            val,
            input_channels=input_channels,
            target_channels=target_channels,
            seed=seed + r,
            data_source=cohort.data_source,
            eval_input_scaling=eval_input_scaling,
            meta=info,
            **dict(training),
        )
    elif model == "mlp":
        art, net = fit_mlp(
            train,
            val,
            input_channels=input_channels,
            target_channels=target_channels,
            hidden=mlp_hidden,
            seed=seed + r,
            data_source=cohort.data_source,
            eval_input_scaling=eval_input_scaling,
            **dict(training),
        )
    elif model == "linear":
        art, net = fit_linear(
            train,
            input_channels=input_channels,
            target_channels=target_channels,
            window=training.get("window", 10),
            train_stride=training.get("train_stride", 1),
            data_source=cohort.data_source,
        )
        art.meta["best_val_rmse_deg"] = float("nan")
    else:
        raise ValueError(f"model must be 'lstm', 'mlp' or 'linear', got {model!r}")
    table, preds = evaluate(
        art, cohort, split.test, eval_input_scaling=eval_input_scaling, keep_predictions=keep_predictions, net=net
    )
    table.insert(0, "repeat", r)
    table.insert(2, "subject", table["activity"].map(held_out_subjects(cohort, split)))
    table["best_val_rmse_deg"] = art.meta["best_val_rmse_deg"]
    for k, v in model_convergence(art.meta).items():
        table[k] = v
    return RepeatOutput(table, split, preds, art if return_artifact else None)


def held_out_subjects(cohort: Cohort, split: Split) -> dict[str, str]:
    """``{activity group: its held-out test subject}`` of a split (one per group, :func:`subject_split`)."""
    out: dict[str, str] = {}
    for p in split.test:
        g, s = cohort.index.at[p.row, "group"], str(cohort.index.at[p.row, "subject"])
        if out.setdefault(g, s) != s:
            raise ValueError(f"activity group {g!r} has two held-out subjects ({out[g]!r}, {s!r})")
    return out


def fit_default_model(
    cohort: Cohort,
    *,
    training: Mapping[str, Any],
    val_fraction: float = 0.2,
    seed: int = 0,
    input_channels: Sequence[Channel] | str = "full_body",
    eval_input_scaling: EvalScaling = "per_trial",
    meta: Mapping[str, Any] | None = None,
) -> ModelArtifact:
    """The model handed to the real-time chapter: every cohort subject trains (the unseen ones were excluded
    when the cohort was loaded); the last ``val_fraction`` of each trial is the validation set that picks the
    best evaluation, the rest trains."""
    channels = INPUT_SETS[input_channels] if isinstance(input_channels, str) else tuple(input_channels)
    train = [Part(i, 0.0, 1.0 - val_fraction) for i in range(len(cohort.frames))]
    val = [Part(i, 1.0 - val_fraction, 1.0) for i in range(len(cohort.frames))]
    info = {
        "subjects": sorted(cohort.index["subject"].unique()),
        "activities": sorted(cohort.index["activity"].unique()),
        "validation": f"last {val_fraction:.0%} of every trial",
        "input_set": input_channels if isinstance(input_channels, str) else "custom",
        **dict(meta or {}),
    }
    return fit_coordination_model(
        cohort.parts(train),
        cohort.parts(val),
        input_channels=channels,
        seed=seed,
        data_source=cohort.data_source,
        eval_input_scaling=eval_input_scaling,
        meta=info,
        **dict(training),
    )


def find_transition(
    labels: pd.Series, before: str, after: str, *, start_s: float = 0.0, min_before_s: float = 2.0
) -> float | None:
    """Time of the first change from label ``before`` (held for ``min_before_s``) to ``after`` (or None).

    ``before`` may be reached via other labels (e.g. a landing) as long as the last run of it is long enough.

    Examples
    --------
    >>> s = pd.Series(["walk"] * 180 + ["stair_descent"] * 60, index=np.arange(240) / 60)
    >>> find_transition(s, "walk", "stair_descent")
    3.0
    """
    lab = labels[labels.index >= start_s]
    v = lab.to_numpy()
    t = lab.index.to_numpy(dtype=float)
    changes = np.flatnonzero(v[1:] != v[:-1]) + 1
    prev = 0
    for c in changes:
        if v[c] == after and v[c - 1] == before and t[c] - t[prev] >= min_before_s:
            return float(t[c])
        prev = c
    return None
