"""Summaries and statistics of the Chapter 4 results tables (all tests through :mod:`analysis.stats`).

Repeats are the paired unit: repeat ``r`` of two configurations shares its held-out
subjects, data and seed, so configurations are compared with paired tests over repeats.

Examples
--------
>>> import pandas as pd
>>> t = pd.DataFrame({"repeat": [0, 1, 2] * 2, "activity": ["flat"] * 3 + ["champ"] * 3, "joint": "knee",
...                   "rmse_deg": [4.0, 4.5, 4.2, 6.0, 6.9, 6.1]})
>>> summarise(t, ["rmse_deg"])["rmse_deg"]["flat"]["knee"]["mean"]
4.233333333333333
>>> r = compare(t[t.activity == "champ"], t[t.activity == "flat"], "rmse_deg")["champ"]["knee"]
>>> r["test"], round(r["mean_diff"], 2)
('paired t-test', 2.1)
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import pandas as pd

from .. import stats


def summarise(results: pd.DataFrame, measures: Sequence[str]) -> dict[str, dict[str, dict[str, dict[str, float]]]]:
    """``{measure: {activity: {joint: {mean, std, n}}}}`` over repeats (std with ddof=1; 0 for one repeat)."""
    out: dict = {}
    for m in measures:
        out[m] = {}
        for (act, joint), g in results.groupby(["activity", "joint"], sort=False):
            v = g[m].to_numpy(dtype=float)
            out[m].setdefault(act, {})[joint] = {
                "mean": float(np.nanmean(v)),
                "std": float(np.nanstd(v, ddof=1)) if len(v) > 1 else 0.0,
                "n": int(len(v)),
            }
    return out


def _safe(test: Callable[..., dict[str, Any]], a: np.ndarray, b: np.ndarray, **kw: Any) -> dict[str, Any]:
    """Run a paired test; with fewer than two pairs or constant differences, say why it was skipped."""
    if len(a) < 2:
        return {"skipped": f"{len(a)} paired repeat(s): a paired test needs at least 2"}
    try:
        return test(a, b, **kw)
    except ValueError as exc:
        return {"skipped": str(exc)}


def _pairs(a: pd.DataFrame, b: pd.DataFrame, measure: str, keys: Sequence[str] = ("repeat",)) -> pd.DataFrame:
    return a.merge(b, on=[*keys, "activity", "joint"], suffixes=("_a", "_b"))[
        [*keys, "activity", "joint", f"{measure}_a", f"{measure}_b"]
    ]


def compare(
    a: pd.DataFrame,
    b: pd.DataFrame,
    measure: str = "rmse_deg",
    *,
    tost_bounds: tuple[float, float] | None = None,
    alpha: float = 0.05,
    match_activity: bool = True,
) -> dict[str, dict[str, dict[str, Any]]]:
    """Paired t-test (or TOST with ``tost_bounds``) of ``a - b`` per activity and joint, paired by repeat.

    ``match_activity=False`` pairs a's single activity with b's single activity (e.g. CHAMP vs flat).
    """
    if not match_activity or (
        a["activity"].nunique() == 1 and b["activity"].nunique() == 1 and a["activity"].iloc[0] != b["activity"].iloc[0]
    ):
        b = b.assign(activity=a["activity"].iloc[0])
    out: dict = {}
    for (act, joint), g in _pairs(a, b, measure).groupby(["activity", "joint"], sort=False):
        x, y = g[f"{measure}_a"].to_numpy(float), g[f"{measure}_b"].to_numpy(float)
        if tost_bounds is None:
            r = _safe(stats.paired_ttest, x, y, alpha=alpha)
        else:
            r = _safe(stats.tost_paired, x, y, low=tost_bounds[0], high=tost_bounds[1], alpha=alpha)
        out.setdefault(act, {})[joint] = r
    return out


def activity_tests(results: pd.DataFrame, measure: str = "rmse_deg") -> dict[str, list[dict[str, Any]]]:
    """Pairwise paired t-tests (Holm) between activities over repeats, per joint."""
    out = {}
    for joint, g in results.groupby("joint", sort=False):
        if g["repeat"].nunique() < 2:
            out[joint] = [{"skipped": "fewer than 2 repeats"}]
            continue
        try:
            table = stats.pairwise_paired(g, dv=measure, within="activity", subject="repeat")
            out[joint] = table.to_dict("records")
        except ValueError as exc:
            out[joint] = [{"skipped": str(exc)}]
    return out


def mean_by(results: pd.DataFrame, level: str, measure: str = "rmse_deg") -> dict[str, dict[str, dict[str, float]]]:
    """``{level value: {joint: {mean, std}}}`` of ``measure``, over repeats and activities."""
    out: dict = {}
    for (lv, joint), g in results.groupby([level, "joint"], sort=True):
        v = g.groupby("repeat")[measure].mean().to_numpy(float)
        out.setdefault(str(lv), {})[joint] = {
            "mean": float(v.mean()),
            "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0,
        }
    return out


def level_tests(
    results: pd.DataFrame,
    level: str,
    reference: Any,
    measure: str = "rmse_deg",
    *,
    tost_bounds: tuple[float, float] | None = None,
    alpha: float = 0.05,
) -> dict[str, dict[str, Any]]:
    """Each level of ``level`` against ``reference`` (paired by repeat, per joint): t-test or TOST."""
    out: dict = {}
    ref = results[results[level] == reference]
    for lv in sorted(results[level].unique()):
        if lv == reference:
            continue
        cur = results[results[level] == lv]
        for joint in sorted(results["joint"].unique()):
            a = cur[cur.joint == joint].groupby("repeat")[measure].mean()
            b = ref[ref.joint == joint].groupby("repeat")[measure].mean()
            common = a.index.intersection(b.index)
            x, y = a.loc[common].to_numpy(float), b.loc[common].to_numpy(float)
            if tost_bounds is None:
                r = _safe(stats.paired_ttest, x, y, alpha=alpha)
            else:
                r = _safe(stats.tost_paired, x, y, low=tost_bounds[0], high=tost_bounds[1], alpha=alpha)
            out.setdefault(f"{lv}_vs_{reference}", {})[joint] = r
    return out
