"""Region transitions: detection, matching of estimated to true transitions, temporal error (section 3.3.3).

A change of label between successive timesteps is a transition at the time of
the first sample with the new label. Estimated transitions are matched one to
one to true transitions of the same ``(from, to)`` pair whose time lies within
``max_lag_s`` of the expected time (``true time - lead_s``; ``lead_s`` is 0 for
a classifier of the current region and the horizon for an anticipatory one),
minimising the total absolute time difference (Hungarian assignment). Unmatched
true transitions are *missed*, unmatched estimated ones *spurious*. The
temporal error of a matched transition is ``|estimated time - true time|``.

Transition types are named after the regions with ``alias`` applied (the
dissertation's six types treat the platform as level walking: ``{"P": "W"}``
turns ``SA->P`` into ``SA->W``); matching always uses the raw labels.

Examples
--------
>>> t = [0.0, 0.1, 0.2, 0.3, 0.4]
>>> true = detect_transitions(t, ["W", "W", "SA", "SA", "W"])
>>> est = detect_transitions(t, ["W", "W", "W", "SA", "SA"])
>>> m = match_transitions(true, est, max_lag_s=0.5)
>>> m.matched[["type", "true_time_s", "est_time_s", "error_s"]].round(3).to_dict("records")
[{'type': 'W->SA', 'true_time_s': 0.2, 'est_time_s': 0.3, 'error_s': 0.1}]
>>> m.n_missed, m.n_spurious
(1, 0)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import linear_sum_assignment

__all__ = ["TRANSITION_COLUMNS", "TransitionMatch", "detect_transitions", "match_transitions", "transition_type"]

#: Columns of a transition table.
TRANSITION_COLUMNS: tuple[str, ...] = ("time_s", "from_region", "to_region", "type")


def transition_type(a: str, b: str, alias: Mapping[str, str] | None = None) -> str:
    """``"<a>-><b>"`` with ``alias`` applied to both ends.

    Examples
    --------
    >>> transition_type("SA", "P", {"P": "W"})
    'SA->W'
    """
    alias = alias or {}
    return f"{alias.get(a, a)}->{alias.get(b, b)}"


def detect_transitions(times, labels, *, alias: Mapping[str, str] | None = None) -> pd.DataFrame:
    """Label changes between successive timesteps.

    Parameters
    ----------
    times
        Strictly increasing times (s), one per label.
    labels
        Region labels.
    alias
        Renaming of regions in the ``type`` column only.

    Returns
    -------
    pandas.DataFrame
        :data:`TRANSITION_COLUMNS`: the time of the first sample with the new label, the labels and the type.
    """
    t = np.asarray(times, dtype=float)
    lab = np.asarray(labels).astype(str)
    if t.shape != lab.shape or t.ndim != 1:
        raise ValueError(f"times and labels must be 1-D of one length, got {t.shape} and {lab.shape}")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise ValueError("times must be strictly increasing")
    idx = np.flatnonzero(lab[1:] != lab[:-1]) + 1
    return pd.DataFrame(
        {
            "time_s": t[idx],
            "from_region": lab[idx - 1],
            "to_region": lab[idx],
            "type": [transition_type(a, b, alias) for a, b in zip(lab[idx - 1], lab[idx], strict=True)],
        },
        columns=list(TRANSITION_COLUMNS),
    )


@dataclass
class TransitionMatch:
    """Result of :func:`match_transitions`.

    Attributes
    ----------
    matched
        One row per matched pair: ``type, from_region, to_region, true_time_s, est_time_s, error_s``
        (absolute) and ``lead_s`` (true - estimated: positive = announced early).
    missed
        True transitions without an estimated one (``TRANSITION_COLUMNS``).
    spurious
        Estimated transitions without a true one.
    """

    matched: pd.DataFrame
    missed: pd.DataFrame
    spurious: pd.DataFrame

    @property
    def n_missed(self) -> int:
        return len(self.missed)

    @property
    def n_spurious(self) -> int:
        return len(self.spurious)

    @property
    def mean_error_s(self) -> float:
        """Mean temporal error over matched transitions (NaN if none)."""
        return float(self.matched["error_s"].mean()) if len(self.matched) else float("nan")

    @property
    def max_error_s(self) -> float:
        return float(self.matched["error_s"].max()) if len(self.matched) else float("nan")


_MATCH_COLUMNS = ["type", "from_region", "to_region", "true_time_s", "est_time_s", "error_s", "lead_s"]


def match_transitions(
    true: pd.DataFrame, estimated: pd.DataFrame, *, max_lag_s: float, lead_s: float = 0.0
) -> TransitionMatch:
    """Match estimated to true transitions one to one (same from/to regions, within ``max_lag_s``).

    Parameters
    ----------
    true, estimated
        Transition tables from :func:`detect_transitions`.
    max_lag_s
        Largest ``|estimated time - (true time - lead_s)|`` of a match.
    lead_s
        Expected announcement lead (the horizon of an anticipatory classifier; 0 otherwise).

    Returns
    -------
    TransitionMatch
    """
    if max_lag_s <= 0:
        raise ValueError(f"max_lag_s must be > 0, got {max_lag_s}")
    rows, used_true, used_est = [], set(), set()
    for (a, b), tg in true.groupby(["from_region", "to_region"], sort=True):
        eg = estimated[(estimated["from_region"] == a) & (estimated["to_region"] == b)]
        if eg.empty:
            continue
        tt, te = tg["time_s"].to_numpy(float), eg["time_s"].to_numpy(float)
        gap = np.abs(te[None, :] - (tt[:, None] - lead_s))
        allowed = gap <= max_lag_s
        if not allowed.any():
            continue
        cost = np.where(allowed, gap, 1e6 + gap)
        ri, ci = linear_sum_assignment(cost)
        for i, j in zip(ri, ci, strict=True):
            if allowed[i, j]:
                used_true.add(tg.index[i])
                used_est.add(eg.index[j])
                rows.append(
                    {
                        "type": tg["type"].iloc[i],
                        "from_region": a,
                        "to_region": b,
                        "true_time_s": tt[i],
                        "est_time_s": te[j],
                        "error_s": abs(te[j] - tt[i]),
                        "lead_s": tt[i] - te[j],
                    }
                )
    matched = pd.DataFrame(rows, columns=_MATCH_COLUMNS).sort_values("true_time_s", kind="stable")
    return TransitionMatch(
        matched.reset_index(drop=True),
        true.drop(index=list(used_true)).reset_index(drop=True),
        estimated.drop(index=list(used_est)).reset_index(drop=True),
    )
