"""Accuracy, confusion matrices, the switching rule and transition lead times (section 6.2.5).

Switching rule
--------------
The classifier's per-frame predictions are smoothed by a *causal* majority
filter over the last ``filter_frames`` frames (:func:`majority_filter`; on a
tie the previous output is kept), which is what a controller could run on
line. A *switch* is a frame whose filtered prediction differs from the
previous frame's.

Lead time
---------
For each change of the actual (kinematic / manual) label from ``A`` to ``B``
at ``t_k`` (the time of the first frame labelled ``B``), the vision switch is
searched in the window ``[lo, hi]`` with ``lo = max(t_k - max_lead_s,
previous change)`` and ``hi = min(t_k + max_lag_s, next change)``:

* if the filtered prediction is ``B`` at ``t_k``, the switch is the start of
  that run of ``B`` (clipped to ``lo`` when the run began earlier);
* otherwise it is the first switch to ``B`` after ``t_k`` and up to ``hi``;
* otherwise the transition is *missed*.

``lead_s = t_k - t_switch``: positive when vision switched first (it
anticipated the terrain), negative when it lagged. Switches that are not the
matched switch of any transition are *spurious*.

Kinds of lead (:func:`lead_kinds`): a lead is *measured* when vision's switch
lies inside the window at or before ``t_k`` (``0 <= lead_s`` and not clipped;
a lead of exactly 0, the switch on ``t_k``'s own frame, counts as measured:
vision was not late), *clipped* when the run of ``B`` began before ``lo``
(``lead_s`` is then the window's limit, ``t_k - lo``, a lower bound rather
than a measurement), *negative* when vision switched after ``t_k`` (a lag),
and *missed* when no switch was found.

Examples
--------
>>> t = np.arange(10) * 0.2
>>> actual    = ["flat"] * 6 + ["stair_ascent"] * 4
>>> predicted = ["flat"] * 3 + ["stair_ascent"] * 7
>>> table, spurious = lead_times(t, actual, predicted, max_lead_s=3.0, max_lag_s=1.0)
>>> round(float(table.loc[0, "lead_s"]), 3), bool(table.loc[0, "missed"]), spurious
(0.6, False, 0)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

__all__ = [
    "LEAD_COLUMNS",
    "LEAD_KINDS",
    "accuracy_summary",
    "confusion",
    "lead_kinds",
    "lead_times",
    "majority_filter",
    "switch_indices",
]

#: Columns of the lead-time table, one row per actual transition.
LEAD_COLUMNS = (
    "transition",
    "time_s",
    "from_mode",
    "to_mode",
    "vision_switch_s",
    "lead_s",
    "missed",
    "clipped",
    "lead_limit_s",
)


def majority_filter(labels: Sequence | np.ndarray, n_frames: int) -> np.ndarray:
    """Causal majority vote over the last ``n_frames`` labels (ties keep the previous output).

    Examples
    --------
    >>> majority_filter(list("aabab" "bbba"), 3).tolist()
    ['a', 'a', 'a', 'a', 'b', 'b', 'b', 'b', 'b']
    """
    lab = np.asarray(labels, dtype=object)
    if n_frames < 1:
        raise ValueError(f"n_frames must be >= 1, got {n_frames}")
    if n_frames == 1 or lab.size == 0:
        return lab.copy()
    out = np.empty_like(lab)
    counts: dict = {}
    for i, x in enumerate(lab):
        counts[x] = counts.get(x, 0) + 1
        if i >= n_frames:
            old = lab[i - n_frames]
            counts[old] -= 1
        best = max(counts.values())
        prev = out[i - 1] if i else None
        if prev is not None and counts.get(prev, 0) == best:
            out[i] = prev
        else:  # most votes; among tied labels the most recent one
            tied = {k for k, v in counts.items() if v == best}
            j = i
            while lab[j] not in tied:
                j -= 1
            out[i] = lab[j]
    return out


def switch_indices(labels: Sequence | np.ndarray) -> np.ndarray:
    """Indices ``i > 0`` where ``labels[i] != labels[i - 1]``."""
    lab = np.asarray(labels, dtype=object)
    return np.flatnonzero(lab[1:] != lab[:-1]) + 1 if lab.size > 1 else np.empty(0, np.int64)


def lead_times(
    times_s: Sequence[float] | np.ndarray,
    actual: Sequence | np.ndarray,
    predicted: Sequence | np.ndarray,
    *,
    max_lead_s: float,
    max_lag_s: float,
) -> tuple[pd.DataFrame, int]:
    """Lead time of the vision switch for every change of the actual label (rule in the module docstring).

    Parameters
    ----------
    times_s
        Increasing frame times of one trial.
    actual
        Actual label per frame (the test subject's manual labels).
    predicted
        The (already filtered) predicted label per frame.
    max_lead_s, max_lag_s
        How far before / after the actual change a vision switch is searched.

    Returns
    -------
    table : DataFrame
        One row per actual transition (columns :data:`LEAD_COLUMNS`; ``lead_s``
        is NaN when missed; ``clipped``: the run of the new label began before
        the window, so ``lead_s`` is a lower bound; ``lead_limit_s``: the
        window's early limit as a lead, ``t_k - lo``, which a clipped lead
        equals: ``max_lead_s`` or, after a shorter section, the time since the
        previous change).
    n_spurious : int
        Switches of the prediction not matched to any transition.
    """
    t = np.asarray(times_s, dtype=np.float64)
    a = np.asarray(actual, dtype=object)
    p = np.asarray(predicted, dtype=object)
    if not (t.size == a.size == p.size):
        raise ValueError(f"times, actual and predicted differ in length: {t.size}, {a.size}, {p.size}")
    changes = switch_indices(a)
    p_switch = switch_indices(p)
    matched: set[int] = set()
    rows = []
    for j, k in enumerate(changes):
        tk = t[k]
        lo = max(tk - max_lead_s, t[changes[j - 1]] if j else -np.inf)
        hi = min(tk + max_lag_s, t[changes[j + 1]] if j + 1 < changes.size else np.inf)
        target = a[k]
        switch_t, clipped = np.nan, False
        if p[k] == target:
            starts = p_switch[p_switch <= k]
            start = int(starts[-1]) if starts.size else 0  # first frame of the run of `target` holding t_k
            if t[start] < lo:
                switch_t, clipped = lo, True
            else:
                switch_t = t[start]
                matched.add(start)
        else:
            later = p_switch[(p_switch > k) & (t[p_switch] <= hi)]
            hit = [int(i) for i in later if p[i] == target]
            if hit:
                switch_t = t[hit[0]]
                matched.add(hit[0])
        missed = bool(np.isnan(switch_t))
        rows.append(
            {
                "transition": j,
                "time_s": float(tk),
                "from_mode": a[k - 1],
                "to_mode": target,
                "vision_switch_s": float(switch_t),
                "lead_s": float(tk - switch_t) if not missed else np.nan,
                "missed": missed,
                "clipped": bool(clipped),
                "lead_limit_s": float(tk - lo),
            }
        )
    table = pd.DataFrame(rows, columns=list(LEAD_COLUMNS))
    n_spurious = int(sum(1 for i in p_switch if int(i) not in matched))
    return table, n_spurious


#: The kinds of a transition's lead (module docstring), in report order.
LEAD_KINDS = ("measured", "clipped", "negative", "missed")


def lead_kinds(table: pd.DataFrame) -> np.ndarray:
    """The kind of each row of a :func:`lead_times` table: one of :data:`LEAD_KINDS`.

    Examples
    --------
    >>> tab = pd.DataFrame({"lead_s": [1.2, 0.0, 6.0, -0.4, np.nan],
    ...                     "missed": [False, False, False, False, True],
    ...                     "clipped": [False, False, True, False, False]})
    >>> lead_kinds(tab).tolist()
    ['measured', 'measured', 'clipped', 'negative', 'missed']
    """
    lead = table["lead_s"].to_numpy(float)
    missed = table["missed"].to_numpy(bool)
    clipped = table["clipped"].to_numpy(bool) & ~missed
    kinds = np.where(missed, "missed", np.where(clipped, "clipped", np.where(lead < 0, "negative", "measured")))
    return kinds.astype(object)


def confusion(actual: Sequence, predicted: Sequence, classes: Sequence[str]) -> pd.DataFrame:
    """Confusion counts: rows actual, columns predicted, in ``classes`` order (labels outside it are dropped).

    Examples
    --------
    >>> confusion(["a", "a", "b"], ["a", "b", "b"], ["a", "b"]).to_numpy().tolist()
    [[1, 1], [0, 1]]
    """
    cls = list(classes)
    pos = {c: i for i, c in enumerate(cls)}
    m = np.zeros((len(cls), len(cls)), dtype=np.int64)
    for x, y in zip(actual, predicted, strict=True):
        if x in pos and y in pos:
            m[pos[x], pos[y]] += 1
    return pd.DataFrame(m, index=pd.Index(cls, name="actual"), columns=pd.Index(cls, name="predicted"))


def accuracy_summary(
    actual: Sequence | np.ndarray,
    predicted: Sequence | np.ndarray,
    classes: Sequence[str],
    *,
    mask: np.ndarray | None = None,
) -> dict:
    """Accuracy (fraction correct), per-class recall and the confusion matrix over the frames in ``mask``.

    Predictions outside ``classes`` (an unmatched extra cluster) count as wrong.

    Examples
    --------
    >>> s = accuracy_summary(["a", "a", "b", "b"], ["a", "b", "b", "b"], ["a", "b"])
    >>> s["accuracy"], s["per_class"]
    (0.75, {'a': 0.5, 'b': 1.0})
    """
    a = np.asarray(actual, dtype=object)
    p = np.asarray(predicted, dtype=object)
    keep = np.ones(a.size, bool) if mask is None else np.asarray(mask, bool)
    a, p = a[keep], p[keep]
    per_class = {c: (float(np.mean(p[a == c] == c)) if np.any(a == c) else float("nan")) for c in classes}
    return {
        "accuracy": float(np.mean(a == p)) if a.size else float("nan"),
        "n_frames": int(a.size),
        "per_class": per_class,
        "confusion": confusion(a, p, classes),
    }


def seconds_to_nearest_change(time_s: Sequence[float] | np.ndarray, labels: Sequence | np.ndarray) -> np.ndarray:
    """Per frame, the seconds to the nearest change of ``labels`` (the first frame of a new label); inf if none.

    Examples
    --------
    >>> seconds_to_nearest_change([0.0, 0.2, 0.4, 0.6], ["a", "a", "b", "b"]).round(2).tolist()
    [0.4, 0.2, 0.0, 0.2]
    """
    t = np.asarray(time_s, float)
    changes = t[switch_indices(labels)]
    if changes.size == 0:
        return np.full(t.shape, np.inf)
    return np.abs(t[:, None] - changes[None, :]).min(axis=1)


def accuracy_by_distance(
    distance_s: Sequence[float] | np.ndarray, correct: Sequence[bool] | np.ndarray, edges_s: Sequence[float]
) -> list[dict[str, Any]]:
    """Accuracy of frames grouped by their seconds to the nearest change (:func:`seconds_to_nearest_change`).

    Bins ``[a, b)`` from ``edges_s``, the last ``[edges_s[-1], inf)`` (``to_s`` None). One row per bin:
    ``from_s``, ``to_s``, ``n_frames``, ``accuracy`` (NaN for an empty bin): where a classifier's errors
    sit, at the changes or in the steady state.

    Examples
    --------
    >>> t = np.arange(8) * 1.0
    >>> d = seconds_to_nearest_change(t, list("aaaabbbb"))
    >>> rows = accuracy_by_distance(d, np.array(list("aaaabbbb")) == np.array(list("aaabbbbb")), [0, 2])
    >>> [(r["from_s"], r["n_frames"], r["accuracy"]) for r in rows]
    [(0.0, 3, 0.6666666666666666), (2.0, 5, 1.0)]
    """
    dist = np.asarray(distance_s, float)
    right = np.asarray(correct, bool)
    bounds = [*map(float, edges_s), np.inf]
    rows = []
    for lo, hi in zip(bounds[:-1], bounds[1:], strict=True):
        sel = (dist >= lo) & (dist < hi)
        rows.append(
            {
                "from_s": lo,
                "to_s": hi if np.isfinite(hi) else None,
                "n_frames": int(sel.sum()),
                "accuracy": float(right[sel].mean()) if sel.any() else float("nan"),
            }
        )
    return rows
