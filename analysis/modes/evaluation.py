"""Naming clusters, external validation, the KNN classifier for new data and the kinematic analysis.

Examples
--------
>>> match_clusters([0, 0, 1, 1, 2], ["stair_ascent", "stair_ascent", "flat", "flat", "flat"])
{0: 'stair_ascent', 1: 'flat', 2: 'mode_2'}
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from scipy.optimize import linear_sum_assignment

from .. import stats
from . import labels as L

#: Columns of :func:`cycle_features`.
FEATURES: tuple[str, ...] = ("peak_flexion_deg", "peak_timing_pct", "rom_deg", "stance_flexion_deg")


def match_clusters(
    clusters: Sequence[int], manual: Sequence[str], classes: Sequence[str] = L.MODE_NAMES
) -> dict[int, str]:
    """Name each cluster by the best one-to-one assignment of clusters to manual classes.

    The assignment maximises the number of cycles whose cluster's name equals
    their manual label (Hungarian algorithm on the contingency table). Clusters
    left without a class (K larger than the number of classes) are named
    ``mode_<k>``, and so is a cluster that shares no cycle with the class the
    assignment would give it.

    Examples
    --------
    >>> match_clusters([1, 1, 0, 2, 2, 2], ["flat", "flat", "stair_descent", "flat", "flat", "stair_ascent"])
    {0: 'stair_descent', 1: 'flat', 2: 'stair_ascent'}
    """
    clusters = np.asarray(clusters, dtype=int)
    manual = np.asarray(manual).astype(str)
    ks = np.unique(clusters)
    classes = list(classes)
    table = np.array([[np.sum((clusters == k) & (manual == c)) for c in classes] for k in ks])
    rows, cols = linear_sum_assignment(-table)
    names = {int(k): L.extra_mode_name(k) for k in ks}
    for r, c in zip(rows, cols, strict=True):
        if table[r, c] > 0:  # a cluster that shares no cycle with a class is not named after it
            names[int(ks[r])] = classes[c]
    return names


def confusion_matrix(
    actual: Sequence[str], predicted: Sequence[str], classes: Sequence[str] = L.MODE_NAMES
) -> pd.DataFrame:
    """Counts with rows = actual class, columns = predicted mode (the classes, then any extra modes).

    Examples
    --------
    >>> confusion_matrix(["flat", "flat", "stair_ascent"], ["flat", "mode_3", "stair_ascent"]).values.tolist()
    [[1, 0, 0, 1], [0, 1, 0, 0], [0, 0, 0, 0]]
    """
    actual = np.asarray(actual).astype(str)
    predicted = np.asarray(predicted).astype(str)
    extra = sorted(set(predicted) - set(classes), key=lambda s: (len(s), s))
    cols = [*classes, *extra]
    rows = [*classes, *sorted(set(actual) - set(classes))]
    m = pd.DataFrame(0, index=pd.Index(rows, name="actual"), columns=pd.Index(cols, name="predicted"))
    for a, p in zip(actual, predicted, strict=True):
        m.loc[a, p] += 1
    return m


def accuracy_report(actual: Sequence[str], predicted: Sequence[str], classes: Sequence[str] = L.MODE_NAMES) -> dict:
    """Overall accuracy and per-class accuracy (recall of each actual class; NaN for an absent class).

    Examples
    --------
    >>> r = accuracy_report(["flat", "flat", "stair_ascent", "stair_ascent"], ["flat", "flat", "flat", "stair_ascent"])
    >>> r["overall"], r["per_class"]["stair_ascent"], r["n"]
    (0.75, 0.5, 4)
    """
    actual = np.asarray(actual).astype(str)
    predicted = np.asarray(predicted).astype(str)
    if actual.size == 0:
        raise ValueError("no cycles to score")
    per = {c: float(np.mean(predicted[actual == c] == c)) if np.any(actual == c) else float("nan") for c in classes}
    return {
        "overall": float(np.mean(actual == predicted)),
        "per_class": per,
        "n": int(actual.size),
        "n_per_class": {c: int(np.sum(actual == c)) for c in classes},
    }


def external_sample(n_cycles: int, n_sample: int, seed: int) -> np.ndarray:
    """Indices of ``n_sample`` random cycles (all when fewer), sorted; seeded.

    Examples
    --------
    >>> external_sample(10, 3, 0).tolist() == external_sample(10, 3, 0).tolist(), external_sample(4, 300, 0).tolist()
    (True, [0, 1, 2, 3])
    """
    if n_sample >= n_cycles:
        return np.arange(n_cycles)
    return np.sort(np.random.default_rng(seed).choice(n_cycles, size=n_sample, replace=False))


def fit_knn(X_train: np.ndarray, y_train: Sequence[int], *, n_neighbors: int = 5):
    """A scikit-learn KNN classifier (Euclidean) fitted on cluster labels."""
    from sklearn.neighbors import KNeighborsClassifier

    n = min(int(n_neighbors), len(y_train))
    return KNeighborsClassifier(n_neighbors=n).fit(np.asarray(X_train, dtype=float), np.asarray(y_train))


def split_knn(
    X: np.ndarray, clusters: np.ndarray, subjects: Sequence[str], roles: Mapping[str, str], *, n_neighbors: int = 5
) -> tuple[np.ndarray, object]:
    """Predict the cluster of every cycle of a non-training subject with a KNN fitted on the training subjects.

    ``clusters`` is only read for training cycles (it may hold -1 elsewhere).
    Returns the cluster of every cycle (training cycles keep theirs) and the classifier.

    Examples
    --------
    >>> X = np.array([[0.0], [0.1], [5.0], [5.1], [0.05], [4.9]])
    >>> cl = np.array([0, 0, 1, 1, -1, -1])
    >>> out, _ = split_knn(X, cl, ["A", "A", "A", "A", "B", "B"], {"A": "train", "B": "test"}, n_neighbors=1)
    >>> out.tolist()
    [0, 0, 1, 1, 0, 1]
    """
    subjects = np.asarray(subjects).astype(str)
    train = np.array([roles[s] == L.SPLIT_TRAIN for s in subjects])
    if not train.any():
        raise ValueError("no training cycles for the KNN")
    if (np.asarray(clusters)[train] < 0).any():
        raise ValueError("training cycles need cluster labels >= 0")
    knn = fit_knn(X[train], np.asarray(clusters)[train], n_neighbors=n_neighbors)
    out = np.asarray(clusters, dtype=int).copy()
    if (~train).any():
        out[~train] = knn.predict(X[~train])
    return out, knn


def cycle_features(cycles: np.ndarray, *, stance_window_pct: tuple[float, float] = (0.0, 30.0)) -> pd.DataFrame:
    """Kinematic features of each ``(n_points,)`` knee cycle (degrees, % of cycle).

    ``peak_flexion_deg`` and its timing ``peak_timing_pct``, the range of motion
    ``rom_deg``, and ``stance_flexion_deg``, the mean flexion over
    ``stance_window_pct`` of the cycle. A cycle starts at the contralateral
    knee's peak flexion (that leg's mid-swing), i.e. in this knee's mid-stance,
    so the first ~30 % is its mid-to-late stance.

    Examples
    --------
    >>> c = np.r_[np.zeros(60), np.linspace(0, 60, 21), np.linspace(60, 0, 20)][None, :]
    >>> cycle_features(c).round(1).to_dict("records")
    [{'peak_flexion_deg': 60.0, 'peak_timing_pct': 80.0, 'rom_deg': 60.0, 'stance_flexion_deg': 0.0}]
    """
    cycles = np.asarray(cycles, dtype=float)
    pct = np.linspace(0, 100, cycles.shape[1])
    lo, hi = stance_window_pct
    win = (pct >= lo) & (pct <= hi)
    if not win.any():
        raise ValueError(f"stance window {stance_window_pct} holds no sample of the cycle")
    return pd.DataFrame(
        {
            "peak_flexion_deg": cycles.max(axis=1),
            "peak_timing_pct": pct[np.argmax(cycles, axis=1)],
            "rom_deg": cycles.max(axis=1) - cycles.min(axis=1),
            "stance_flexion_deg": cycles[:, win].mean(axis=1),
        }
    )


def kinematic_anova(features: pd.DataFrame, groups: Sequence, *, alpha: float = 0.05) -> tuple[dict, dict]:
    """One-way ANOVA across clusters for each feature, then Tukey HSD (both via :mod:`analysis.stats`).

    Returns ``(anova, tukey)``: ``feature -> result dict`` and ``feature -> list
    of pair rows``.
    """
    data = features.copy()
    data["group"] = [str(g) for g in groups]
    anova, tukey = {}, {}
    for f in features.columns:
        anova[f] = stats.anova_oneway(data, dv=f, between="group")
        tukey[f] = stats.tukey_hsd(data, dv=f, between="group", alpha=alpha).to_dict("records")
    return anova, tukey
