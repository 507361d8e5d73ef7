"""Diagnostics of where the clustering and the KNN disagree with the manual labels, and of the cohort's spread.

Cheap summaries of tables the chapter already has, written to the metrics so that the notebook's prose can
state differences from the dissertation with their evidence:

* :func:`terrain_boundary` / :func:`error_breakdown` - which fine-grained terrains the disagreements come
  from and whether they sit at a change of terrain (the first or last cycle of a flight, a landing, a door);
* :func:`feature_spread` - the between-subject against the within-subject spread of the cycle features
  (how much an unseen subject differs from the training subjects, relative to stride-to-stride variation);
* :func:`terrain_counts_by_cluster` - the ground-truth terrains in each named cluster.

Examples
--------
>>> tab = pd.DataFrame({"subject": ["A"] * 4, "trial": ["1"] * 4, "start_s": [0.0, 1.0, 2.0, 3.0],
...                     "terrain": ["flat", "flat", "stairs", "stairs"]})
>>> terrain_boundary(tab).tolist()
[False, True, True, False]
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from . import labels as L

__all__ = ["error_breakdown", "feature_spread", "terrain_boundary", "terrain_counts_by_cluster"]

#: ``unit`` of :func:`feature_spread`.
SPREAD_UNIT = "cycles of every subject of the cohort, within each manual class (descriptive)"


def terrain_boundary(table: pd.DataFrame, terrain: str = "terrain") -> np.ndarray:
    """Whether each cycle sits at a change of terrain: its previous or next cycle of the trial has another terrain.

    Cycles are ordered by ``start_s`` within each ``(subject, trial)``; a rejected cycle leaves a gap but
    the neighbours are the kept cycles before and after it. A trial's first and last cycles are judged by
    their one neighbour. Returns a boolean array in ``table``'s row order.
    """
    out = np.zeros(len(table), dtype=bool)
    pos = np.arange(len(table))
    for _, sub in table.assign(_pos=pos).groupby([L.SUBJECT, L.TRIAL], sort=False):
        sub = sub.sort_values(L.START_S)
        t = sub[terrain].to_numpy().astype(str)
        change = t[1:] != t[:-1]
        flag = np.zeros(t.size, dtype=bool)
        flag[1:] |= change
        flag[:-1] |= change
        out[sub["_pos"].to_numpy()] = flag
    return out


def error_breakdown(
    terrain: Sequence[str], manual: Sequence[str], predicted: Sequence[str], boundary: Sequence[bool]
) -> dict:
    """Agreement with the manual labels per ground-truth terrain and per position (at a terrain boundary or not).

    Returns
    -------
    dict
        ``by_terrain``: terrain -> ``{manual_label, n, n_wrong, predicted: {mode: n}}`` (a per-terrain
        confusion row); ``by_position``: manual class -> ``{n, n_wrong, n_boundary, n_wrong_boundary}``.

    Examples
    --------
    >>> r = error_breakdown(["landing", "flat", "up", "up"], ["flat", "flat", "up", "up"],
    ...                     ["up", "flat", "up", "flat"], [True, False, False, True])
    >>> r["by_terrain"]["landing"]
    {'manual_label': 'flat', 'n': 1, 'n_wrong': 1, 'predicted': {'up': 1}}
    >>> r["by_position"]["up"]
    {'n': 2, 'n_wrong': 1, 'n_boundary': 1, 'n_wrong_boundary': 1}
    """
    terrain = np.asarray(terrain).astype(str)
    manual = np.asarray(manual).astype(str)
    predicted = np.asarray(predicted).astype(str)
    boundary = np.asarray(boundary, dtype=bool)
    wrong = predicted != manual
    by_terrain = {}
    for t in sorted(set(terrain)):
        m = terrain == t
        labels, counts = np.unique(predicted[m], return_counts=True)
        by_terrain[t] = {
            "manual_label": str(manual[m][0]),
            "n": int(m.sum()),
            "n_wrong": int(wrong[m].sum()),
            "predicted": {str(a): int(c) for a, c in zip(labels, counts, strict=True)},
        }
    by_position = {}
    for c in sorted(set(manual)):
        m = manual == c
        by_position[c] = {
            "n": int(m.sum()),
            "n_wrong": int(wrong[m].sum()),
            "n_boundary": int((m & boundary).sum()),
            "n_wrong_boundary": int((m & boundary & wrong).sum()),
        }
    return {"by_terrain": by_terrain, "by_position": by_position}


def feature_spread(features: pd.DataFrame, subjects: Sequence[str], classes: Sequence[str]) -> dict[str, dict]:
    """Between-subject and within-subject standard deviation of each cycle feature, within the manual classes.

    Within each manual class: ``between_subject_sd`` is the standard deviation (ddof 1) of the subjects'
    mean feature (subjects with at least one cycle of the class; classes with at least two such subjects),
    ``within_subject_sd`` the pooled standard deviation of the cycles around their subject's mean (subjects
    with at least two cycles of the class). The feature's values pool the classes: the root of the mean
    between-subject variance over the classes, and the root of the pooled within-subject variance. Units:
    those of the feature (deg, or % of the cycle for the peak timing).

    Returns
    -------
    dict
        ``feature -> {between_subject_sd, within_subject_sd, ratio, n_subjects, unit, per_class: {class:
        {between_subject_sd, within_subject_sd, n_subjects, n_cycles}}}`` (NaN where undefined;
        ``ratio`` = between / within).

    Examples
    --------
    >>> f = pd.DataFrame({"x": [0.0, 2.0, 10.0, 12.0]})
    >>> r = feature_spread(f, ["A", "A", "B", "B"], ["flat"] * 4)["x"]
    >>> round(r["between_subject_sd"], 3), round(r["within_subject_sd"], 3), round(r["ratio"], 3)
    (7.071, 1.414, 5.0)
    """
    subjects = np.asarray([str(s) for s in subjects])
    classes = np.asarray([str(c) for c in classes])
    out: dict[str, dict] = {}
    for f in features.columns:
        x = features[f].to_numpy(dtype=float)
        per_class, between_var, ss_within, dof_within = {}, [], 0.0, 0
        for c in sorted(set(classes)):
            m = classes == c
            d = pd.DataFrame({"s": subjects[m], "x": x[m]})
            g = d.groupby("s")["x"]
            means, n = g.mean(), g.size()
            b = float(means.std(ddof=1)) if len(means) >= 2 else float("nan")
            multi = n[n >= 2].index
            ss = float(sum(((g.get_group(s) - means[s]) ** 2).sum() for s in multi))
            dof = int(sum(n[s] - 1 for s in multi))
            w = float(np.sqrt(ss / dof)) if dof > 0 else float("nan")
            per_class[c] = {
                "between_subject_sd": b,
                "within_subject_sd": w,
                "n_subjects": int(len(means)),
                "n_cycles": int(m.sum()),
            }
            if np.isfinite(b):
                between_var.append(b**2)
            ss_within += ss
            dof_within += dof
        b = float(np.sqrt(np.mean(between_var))) if between_var else float("nan")
        w = float(np.sqrt(ss_within / dof_within)) if dof_within > 0 else float("nan")
        out[f] = {
            "between_subject_sd": b,
            "within_subject_sd": w,
            "ratio": b / w if np.isfinite(b) and np.isfinite(w) and w > 0 else float("nan"),
            "n_subjects": int(len(set(subjects))),
            "unit": SPREAD_UNIT,
            "per_class": per_class,
        }
    return out


def terrain_counts_by_cluster(names: Mapping[int, str], clusters: Sequence[int], terrain: Sequence[str]) -> dict:
    """``cluster name -> {terrain: number of cycles}`` (clusters in numeric order, terrains sorted).

    Examples
    --------
    >>> terrain_counts_by_cluster({0: "flat", 1: "mode_1"}, [0, 0, 1], ["corridor", "landing", "landing"])
    {'flat': {'corridor': 1, 'landing': 1}, 'mode_1': {'landing': 1}}
    """
    clusters = np.asarray(clusters, dtype=int)
    terrain = np.asarray(terrain).astype(str)
    out = {}
    for c in sorted(names):
        t, n = np.unique(terrain[clusters == c], return_counts=True)
        out[names[c]] = {str(a): int(b) for a, b in zip(t, n, strict=True)}
    return out
