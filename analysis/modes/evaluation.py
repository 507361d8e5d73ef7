"""Naming clusters, external validation, the KNN classifier for new data and the kinematic analysis.

Examples
--------
>>> match_clusters([0, 0, 1, 1, 2], ["stair_ascent", "stair_ascent", "flat", "flat", "flat"])
{0: 'stair_ascent', 1: 'flat', 2: 'mode_2'}
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from scipy.integrate import IntegrationWarning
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


#: ``use`` and ``unit`` of the per-cycle ANOVA and Tukey HSD (:func:`kinematic_anova`).
DESCRIPTIVE_LABEL: dict[str, str] = {
    "use": "descriptive",
    "unit": "cycles (clusters formed on these features; not an inferential test)",
}
#: ``use`` and ``unit`` of the per-subject repeated-measures ANOVA (:func:`per_subject_anova`).
PER_SUBJECT_LABEL: dict[str, str] = {"use": "inferential", "unit": "subjects (mean over cycles per cluster)"}
#: Fewest complete subjects :func:`per_subject_anova` tests (two leave the sphericity estimate undefined).
MIN_SUBJECTS = 3


def kinematic_anova(features: pd.DataFrame, groups: Sequence, *, alpha: float = 0.05) -> tuple[dict, dict]:
    """One-way ANOVA across clusters for each feature, then Tukey HSD (both via :mod:`analysis.stats`).

    Descriptive only: the clusters were formed on the same cycles' curves these
    features summarise (the test is circular), and the cycles of one subject are
    repeated measures, not independent samples. Every result (the ANOVA dict
    and each Tukey row) carries :data:`DESCRIPTIVE_LABEL` (``use``, ``unit``);
    :func:`per_subject_anova` is the test over subjects.

    Returns ``(anova, tukey)``: ``feature -> result dict`` and ``feature -> list
    of pair rows``.

    Examples
    --------
    >>> f = pd.DataFrame({"x": [0.0, 0.1, 0.2, 5.0, 5.1, 5.3]})
    >>> anova, tukey = kinematic_anova(f, ["a", "a", "a", "b", "b", "b"])
    >>> anova["x"]["use"], tukey["x"][0]["use"], anova["x"]["n"]
    ('descriptive', 'descriptive', 6)
    """
    data = features.copy()
    data["group"] = [str(g) for g in groups]
    anova, tukey = {}, {}
    for f in features.columns:
        anova[f] = {**stats.anova_oneway(data, dv=f, between="group"), **DESCRIPTIVE_LABEL}
        rows = stats.tukey_hsd(data, dv=f, between="group", alpha=alpha).to_dict("records")
        tukey[f] = [{**r, **DESCRIPTIVE_LABEL} for r in rows]
    return anova, tukey


def per_subject_anova(
    features: pd.DataFrame, groups: Sequence, subjects: Sequence[str], *, alpha: float = 0.05, family: str = "anova"
) -> dict[str, dict]:
    """Repeated-measures ANOVA over subjects of each feature's per-cluster mean, with paired post hoc tests.

    Per subject, the mean of each feature over that subject's cycles in each
    cluster (``groups``: the cluster of each row of ``features``); the subjects
    that have cycles in every cluster enter :func:`analysis.stats.rm_anova`
    (cluster = within factor), then :func:`analysis.stats.pairwise_paired`
    (paired t-tests, Holm-adjusted within the feature). The features' ANOVAs
    form one family (``family``), Holm-adjusted with
    :func:`analysis.stats.adjust_family`. Fewer than :data:`MIN_SUBJECTS`
    complete subjects, fewer than two clusters, no variation, or a test the
    data leave undefined: the feature is ``{"skipped": reason, ...}``.

    Returns
    -------
    dict
        ``feature ->`` the :func:`~analysis.stats.rm_anova` dict plus
        :data:`PER_SUBJECT_LABEL`, ``subjects`` (those tested), ``cluster_means``
        (cluster -> mean over the tested subjects of their means), ``post_hoc``
        (pair rows: ``A``, ``B``, ``mean_diff``, ``t``, ``dof``, ``p_unc``,
        ``p_adj``, ``d_z``, ``d_av``, ``n``), ``post_hoc_adjust`` (``holm``) and
        the family's ``p_holm``, ``significant_holm``, ``family``, ``family_size``.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> n = 60
    >>> g = np.tile(["a", "b", "c"], n // 3)
    >>> s = np.repeat(["S1", "S2", "S3", "S4"], n // 4)
    >>> f = pd.DataFrame({"x": rng.normal(0, 1, n) + 5 * (g == "c")})
    >>> r = per_subject_anova(f, g, s)["x"]
    >>> r["n_subjects"], r["unit"], r["significant_holm"], len(r["post_hoc"])
    (4, 'subjects (mean over cycles per cluster)', True, 3)
    >>> per_subject_anova(f, g, ["S1"] * n)["x"]["skipped"]
    'fewer than 3 subjects with cycles in every cluster (S1)'
    """
    groups = np.asarray([str(x) for x in groups])
    subjects = np.asarray([str(x) for x in subjects])
    levels = sorted(set(groups))
    data = features.reset_index(drop=True).copy()
    data["cluster"], data["subject"] = groups, subjects
    present = data.groupby("subject")["cluster"].nunique()
    complete = sorted(present.index[present == len(levels)])
    base = {**PER_SUBJECT_LABEL, "subjects": complete}
    reason = None
    if len(levels) < 2:
        reason = f"fewer than 2 clusters ({', '.join(levels)})"
    elif len(complete) < MIN_SUBJECTS:
        reason = f"fewer than {MIN_SUBJECTS} subjects with cycles in every cluster ({', '.join(complete) or 'none'})"
    out: dict[str, dict] = {}
    for f in features.columns:
        if reason is not None:
            out[f] = {"skipped": reason, **base}
            continue
        means = stats.subject_means(data[data["subject"].isin(complete)], f, ["cluster"], "subject")
        if means.groupby("subject")[f].std(ddof=0).max() == 0:
            out[f] = {"skipped": "no within-subject variation across clusters", **base}
            continue
        try:
            with warnings.catch_warnings():  # pingouin's Bayes factor integral warns on very large t
                warnings.simplefilter("ignore", IntegrationWarning)
                r = stats.rm_anova(means, dv=f, within="cluster", subject="subject")
                post = stats.pairwise_paired(means, dv=f, within="cluster", subject="subject", padjust="holm")
        except (ArithmeticError, ValueError, np.linalg.LinAlgError) as e:
            out[f] = {"skipped": f"the test is undefined on these data ({type(e).__name__}: {e})", **base}
            continue
        if not np.isfinite(r["p"]):
            out[f] = {"skipped": "non-finite F (no residual variation)", **base}
            continue
        out[f] = {
            **r,
            **base,
            "cluster_means": {c: float(v) for c, v in means.groupby("cluster")[f].mean().items()},
            "post_hoc": post.to_dict("records"),
            "post_hoc_adjust": "holm",
        }
    return stats.adjust_family(out, family=family, alpha=alpha)
