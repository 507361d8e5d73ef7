"""The evaluation protocol of Chapter 3: per-trial labels, folds within subject and map, classifiers, per-trial measures.

For each subject and map condition, each trial in turn (``scheme="loto"``) or
each of ``n_folds`` groups of trials (``scheme="group_kfold"``) is the test set
and the other trials of that subject and map (both speeds) train the CNN. A
test trial's windows are never in its training set (:func:`make_folds` checks
it for every fold). The instantaneous classifier needs no training.

Examples
--------
>>> keys = ["S1/a", "S1/b", "S1/c"]
>>> [(tr, te) for tr, te in trial_folds(keys, scheme="loto")]
[(['S1/b', 'S1/c'], ['S1/a']), (['S1/a', 'S1/c'], ['S1/b']), (['S1/a', 'S1/b'], ['S1/c'])]
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .cnn import TimeHistoryClassifier, make_windows, region_targets
from .data import CourseRecording
from .regions import OUTSIDE, REGION_LABELS
from .transitions import TransitionMatch, detect_transitions, match_transitions

__all__ = [
    "CLASSES",
    "Fold",
    "PreparedTrial",
    "evaluate_labels",
    "instantaneous_predictions",
    "localisation_rmse_m",
    "make_folds",
    "prepare_trial",
    "run_cnn",
    "trial_folds",
    "trial_table",
]


@dataclass
class PreparedTrial:
    """A recording with its labels: truth (at the estimate's timesteps and at full rate) and the windows."""

    rec: CourseRecording
    times_s: np.ndarray
    xyz: np.ndarray
    truth_labels: np.ndarray
    truth_full_times_s: np.ndarray
    truth_full_labels: np.ndarray
    instantaneous_labels: np.ndarray
    windows: np.ndarray

    @property
    def key(self) -> str:
        return self.rec.key


def prepare_trial(
    rec: CourseRecording, *, window: int, truth_use_z: bool = False, device_height_m: float = 0.4, z_tol_m: float = 0.0
) -> PreparedTrial:
    """Label a recording: true regions from the Vicon position, instantaneous estimate from the estimate's (X, Y).

    ``truth_use_z`` also checks the regions' floor-height ranges with the truth's Z minus ``device_height_m``.
    """
    est = rec.estimate[["x_m", "y_m", "z_m"]].to_numpy(float)
    tru = rec.truth[["x_m", "y_m", "z_m"]].to_numpy(float)
    full = rec.truth_full[["x_m", "y_m", "z_m"]].to_numpy(float)
    zkw = {"z_offset_m": device_height_m, "z_tol_m": z_tol_m}

    def truth_lookup(p):
        return rec.regions.lookup(p[:, 0], p[:, 1], p[:, 2] if truth_use_z else None, **zkw)

    return PreparedTrial(
        rec,
        rec.estimate.index.to_numpy(float),
        est,
        truth_lookup(tru),
        rec.truth_full.index.to_numpy(float),
        truth_lookup(full),
        rec.regions.lookup(est[:, 0], est[:, 1]),
        make_windows(est, window),
    )


def trial_folds(
    keys: Sequence[str], *, scheme: str = "loto", n_folds: int | None = None, seed: int = 0
) -> list[tuple[list[str], list[str]]]:
    """Train/test splits over the trials of one subject and map.

    ``loto``: each trial is the test set once. ``group_kfold``: the trials, shuffled with ``seed``, are dealt
    into ``min(n_folds, n_trials)`` groups; each group is the test set once.
    """
    keys = list(keys)
    if len(set(keys)) != len(keys):
        raise ValueError("trial keys must be unique")
    if len(keys) < 2:
        raise ValueError(f"need at least 2 trials per subject and map to train and test, got {keys}")
    if scheme == "loto":
        groups = [[k] for k in keys]
    elif scheme == "group_kfold":
        if not n_folds or n_folds < 2:
            raise ValueError("group_kfold needs n_folds >= 2")
        order = np.random.default_rng(seed).permutation(len(keys))
        k = min(int(n_folds), len(keys))
        groups = [[keys[i] for i in sorted(order[j::k])] for j in range(k)]
    else:
        raise ValueError(f"scheme must be 'loto' or 'group_kfold', got {scheme!r}")
    return [([x for x in keys if x not in g], g) for g in groups]


@dataclass(frozen=True)
class Fold:
    """One training run: the trials of ``subject`` and ``map`` split into train and test keys."""

    subject: str
    map: str
    train: tuple[str, ...]
    test: tuple[str, ...]


def make_folds(
    trials: Sequence[PreparedTrial], *, scheme: str = "loto", n_folds: int | None = None, seed: int = 0
) -> list[Fold]:
    """Folds for every subject and map condition; raises if a fold leaks (test in train, or another subject/map)."""
    by_group: dict[tuple[str, str], list[PreparedTrial]] = {}
    for p in trials:
        by_group.setdefault((p.rec.subject, p.rec.map), []).append(p)
    folds = []
    for (subject, mp), group in sorted(by_group.items()):
        meta = {p.key: (p.rec.subject, p.rec.map) for p in group}
        for train, test in trial_folds([p.key for p in group], scheme=scheme, n_folds=n_folds, seed=seed):
            if set(train) & set(test) or not train or not test:
                raise AssertionError(f"fold of {subject}/{mp} leaks or is empty: train {train}, test {test}")
            if any(meta[k] != (subject, mp) for k in (*train, *test)):
                raise AssertionError(f"fold of {subject}/{mp} mixes subjects or maps")
            folds.append(Fold(subject, mp, tuple(train), tuple(test)))
    return folds


def run_cnn(
    trials: Sequence[PreparedTrial],
    folds: Sequence[Fold],
    make_classifier: Callable[[int], TimeHistoryClassifier],
    *,
    horizon_s: float = 0.0,
    train_stride: int = 1,
    progress: bool = False,
    desc: str = "CNN folds",
) -> dict[str, np.ndarray]:
    """Train one classifier per fold and label its test trials; returns ``{trial key: labels}``.

    ``make_classifier(fold_index)`` returns an unfitted classifier. The target of a window is the true
    region at its last timestep (``horizon_s`` = 0) or ``horizon_s`` later. Windows whose target lies in no
    region are left out of training; ``train_stride`` keeps every n-th training window (neighbouring windows
    overlap in all but one timestep). Test trials are labelled at every timestep.
    """
    from tqdm import tqdm

    by_key = {p.key: p for p in trials}
    out: dict[str, np.ndarray] = {}
    for i, fold in enumerate(tqdm(folds, desc=desc, unit="fold", disable=not progress)):
        xs, ys = [], []
        for k in fold.train:
            p = by_key[k]
            y = (
                p.truth_labels
                if horizon_s == 0
                else region_targets(p.times_s, p.truth_full_times_s, p.truth_full_labels, horizon_s)
            )
            keep = np.flatnonzero(y != OUTSIDE)[::train_stride]
            xs.append(p.windows[keep])
            ys.append(y[keep])
        clf = make_classifier(i).fit(np.concatenate(xs), np.concatenate(ys))
        for k in fold.test:
            if k in out:
                raise AssertionError(f"trial {k} is a test trial of two folds")
            out[k] = clf.predict(by_key[k].windows)
    missing = set(by_key) - set(out)
    if missing:
        raise AssertionError(f"trials never tested: {sorted(missing)}")
    return out


def evaluate_labels(
    p: PreparedTrial,
    labels: np.ndarray,
    *,
    max_lag_s: float,
    alias: Mapping[str, str] | None = None,
    lead_s: float = 0.0,
    target_labels: np.ndarray | None = None,
) -> tuple[dict, TransitionMatch]:
    """Per-trial measures of one classifier's labels (at the estimate's timesteps).

    Returns ``({rca_percent, n_true_transitions, n_matched, n_missed, n_spurious, temporal_error_s,
    max_temporal_error_s, duration_s}, match)``; RCA is against ``target_labels`` (default: the current
    true region). Transitions: true ones from the full-rate truth, estimated ones from ``labels``.
    """
    labels = np.asarray(labels).astype(str)
    target = p.truth_labels if target_labels is None else np.asarray(target_labels)
    if labels.shape != target.shape:
        raise ValueError(f"{p.key}: {labels.size} labels for {target.size} timesteps")
    true = detect_transitions(p.truth_full_times_s, p.truth_full_labels, alias=alias)
    est = detect_transitions(p.times_s, labels, alias=alias)
    m = match_transitions(true, est, max_lag_s=max_lag_s, lead_s=lead_s)
    return {
        "rca_percent": float(100.0 * np.mean(labels == target)),
        "n_true_transitions": len(true),
        "n_matched": len(m.matched),
        "n_missed": m.n_missed,
        "n_spurious": m.n_spurious,
        "temporal_error_s": m.mean_error_s,
        "max_temporal_error_s": m.max_error_s,
        "duration_s": p.rec.duration_s,
    }, m


def localisation_rmse_m(p: PreparedTrial) -> float:
    """RMSE (m) of the 3-D distance between estimate and truth over the trial's timesteps."""
    d = p.xyz - p.rec.truth[["x_m", "y_m", "z_m"]].to_numpy(float)
    return float(np.sqrt(np.mean(np.sum(d * d, axis=1))))


_TRANS_ID = [
    "type",
    "from_region",
    "to_region",
    "true_time_s",
    "est_time_s",
    "error_s",
    "lead_s",
    "subject",
    "map",
    "speed",
    "trial",
    "key",
]


def trial_table(
    trials: Sequence[PreparedTrial],
    predictions: Mapping[str, Mapping[str, np.ndarray]],
    *,
    max_lag_s: float,
    alias: Mapping[str, str] | None = None,
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Per-trial measures of every classifier, and every matched transition.

    ``predictions`` maps classifier name -> trial key -> labels. Returns ``(trials, transitions)``: one row
    per trial and classifier (``subject, map, speed, trial, key, classifier, rmse_m`` and the measures of
    :func:`evaluate_labels`), and one row per matched transition (with ``classifier`` and the trial's identity).
    """
    rows, trans = [], []
    for p in trials:
        ident = {"subject": p.rec.subject, "map": p.rec.map, "speed": p.rec.speed, "trial": p.rec.trial, "key": p.key}
        rmse = localisation_rmse_m(p)
        for name, preds in predictions.items():
            res, m = evaluate_labels(p, preds[p.key], max_lag_s=max_lag_s, alias=alias)
            rows.append({**ident, "classifier": name, "rmse_m": rmse, **res})
            trans.append(m.matched.assign(classifier=name, **ident))
    trans = [t for t in trans if len(t)]
    tt = pd.concat(trans, ignore_index=True) if trans else pd.DataFrame(columns=[*_TRANS_ID, "classifier"])
    return pd.DataFrame(rows), tt


def instantaneous_predictions(trials: Sequence[PreparedTrial]) -> dict[str, np.ndarray]:
    """The instantaneous classifier's labels (point-in-polygon of the estimate's X, Y)."""
    return {p.key: p.instantaneous_labels for p in trials}


CLASSES: tuple[str, ...] = REGION_LABELS
