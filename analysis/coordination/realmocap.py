"""Experiment 7: the coordination pipeline on real human motion (the public mocap, ``real public mocap``).

Each collection is its own experiment, because skeletons differ (:mod:`analysis.io.skeletons`): the inputs
are every joint the collection's skeleton maps (all three planes) except the right knee and ankle, and the
targets are the right knee and, where the skeleton has it, the right ankle (sagittal). Trials are resampled
to one rate so that a window spans the same time as in the synthetic cohort. Files are left out by group
(``style`` for Bandai Namco, ``subject`` for CMU): the groups are dealt into folds, each fold tests once; the
last fifth (in time) of every training trial validates. Results are per activity of the collection.

Only the CMU split leaves subjects out. The Bandai Namco set was performed by three professional actors and
its files carry no actor id (``data/external/public_mocap/README.md``), so leaving styles out is *not*
leave-subject-out: the same actors are in the training and the test folds, and its errors measure
generalisation to unseen styles of familiar performers, not to unseen people. Each row also records the
fold model's convergence (``best_epoch``, ``last_epoch``, ``still_improving``;
:mod:`~analysis.coordination.convergence`).

Examples
--------
>>> import numpy as np, pandas as pd
>>> from analysis.io.constants import kinematics_columns
>>> df = pd.DataFrame(np.arange(12.0).reshape(4, 3), index=np.arange(4) / 30, columns=kinematics_columns(["jLeftKnee"]))
>>> resample(df, 60.0).shape, float(resample(df, 60.0).iloc[1, 0])
((7, 3), 1.5)
>>> fold_of_groups(["b", "a", "c", "a"], 2)
{'a': 0, 'b': 1, 'c': 0}
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..io.constants import PLANES, TIME_INDEX
from ..io.interim import InterimDataset
from .convergence import model_convergence
from .experiments import Cohort, evaluate
from .model import TARGET_CHANNELS
from .splits import Part
from .training import fit_coordination_model


def resample(df: pd.DataFrame, rate_hz: float) -> pd.DataFrame:
    """Linear interpolation of every column onto a ``rate_hz`` grid from the first to the last sample."""
    t = np.asarray(df.index, dtype=float)
    new_t = t[0] + np.arange(int(np.floor((t[-1] - t[0]) * rate_hz + 1e-9)) + 1) / rate_hz
    data = np.column_stack([np.interp(new_t, t, df[c].to_numpy(float)) for c in df.columns])
    out = pd.DataFrame(data, index=pd.Index(new_t - t[0], name=TIME_INDEX), columns=df.columns)
    out.attrs = dict(df.attrs)
    return out


def fold_of_groups(groups: Sequence[str], n_folds: int) -> dict[str, int]:
    """Deal the sorted distinct groups into ``n_folds`` folds in turn."""
    return {g: i % n_folds for i, g in enumerate(sorted(set(groups)))}


def load_collection(root: str | Path, source: str, collection: str, *, group_by: str, rate_hz: float) -> Cohort:
    """The trials of one collection, resampled, with the index's ``group`` = activity and ``fold_group``."""
    ds = InterimDataset(root, sources=[source])
    if "collection" not in ds.index.columns:
        raise ValueError(f"{root}/{source}/index.csv: no 'collection' column (not the public mocap source)")
    ds = ds.subset(collection=collection)
    if len(ds) == 0:
        raise ValueError(f"{root}/{source}: no trial of collection {collection!r}")
    if group_by not in ds.index.columns:
        raise ValueError(f"{root}/{source}/index.csv: no column {group_by!r} to leave files out by")
    frames, sources = [], set()
    for row, trial in zip(ds.index.itertuples(), ds.trials(), strict=True):
        df = trial.kinematics
        df.attrs["name"] = f"{source}/{collection}/{row.trial}"
        frames.append(resample(df, rate_hz))
        sources.add(trial.data_source)
    idx = ds.index.copy()
    idx["group"] = idx["activity"]
    idx["fold_group"] = idx[group_by].astype(str)
    return Cohort(idx.reset_index(drop=True), frames, " + ".join(sorted(sources)))


def available_channels(frames: Sequence[pd.DataFrame]) -> tuple[list[tuple[str, str]], list[tuple[str, str]]]:
    """Inputs (joints every trial has, finite throughout, all planes; not the targets) and the targets present."""
    common = set.intersection(*[{c for c in df.columns if np.isfinite(df[c].to_numpy(float)).all()} for df in frames])
    targets = [c for c in TARGET_CHANNELS if c in common]
    target_joints = {"jRightKnee", "jRightAnkle"}
    joints = [
        j
        for j in dict.fromkeys(c[0] for df in frames for c in df.columns)
        if j not in target_joints and all((j, p) in common for p in PLANES)
    ]
    return [(j, p) for j in joints for p in PLANES], targets


def run_collection(
    cohort: Cohort, *, n_folds: int, training: Mapping[str, Any], seed: int = 0, val_fraction: float = 0.2
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Leave-groups-out folds over one collection; one row per fold, activity and joint, and a description.

    A group is what ``fold_group`` holds (a style for Bandai Namco: not a subject, see the module docstring).
    """
    inputs, targets = available_channels(cohort.frames)
    if not targets:
        raise ValueError("the collection has neither the right knee nor the right ankle")
    folds = fold_of_groups(cohort.index["fold_group"].tolist(), n_folds)
    n = min(n_folds, len(set(folds.values())))
    tables = []
    for k in range(n):
        test_rows = [i for i, g in enumerate(cohort.index["fold_group"]) if folds[g] == k]
        train_rows = [i for i in range(len(cohort.frames)) if i not in test_rows]
        if not train_rows or not test_rows:
            continue
        train = [Part(i, 0.0, 1.0 - val_fraction) for i in train_rows]
        val = [Part(i, 1.0 - val_fraction, 1.0) for i in train_rows]
        win = int(training.get("window", 10))
        train = [p for p in train if len(cohort.part(p)) > win]
        val = [p for p in val if len(cohort.part(p)) > win]
        art = fit_coordination_model(
            cohort.parts(train),
            cohort.parts(val),
            input_channels=inputs,
            target_channels=targets,
            seed=seed + k,
            data_source=cohort.data_source,
            **dict(training),
        )
        table, _ = evaluate(art, cohort, [Part(i) for i in test_rows])
        table.insert(0, "fold", k)
        table["test_groups"] = ", ".join(sorted(g for g, f in folds.items() if f == k))
        for key, v in model_convergence(art.meta).items():
            table[key] = v
        tables.append(table)
    if not tables:
        raise ValueError("no fold has both training and test files")
    info = {
        "input_joints": sorted({j for j, _ in inputs}),
        "n_inputs": len(inputs),
        "targets": [f"{j}|{p}" for j, p in targets],
        "n_trials": len(cohort.frames),
        "n_folds": n,
        "n_groups": len(folds),
    }
    return pd.concat(tables, ignore_index=True), info
