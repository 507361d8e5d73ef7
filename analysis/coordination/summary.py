"""Summaries and statistics of the Chapter 4 results tables (all tests through :mod:`analysis.stats`).

**Unit of analysis.** Repeat ``r`` holds out the ``r``-th subject of each activity group, cycling
(:func:`~analysis.coordination.splits.subject_split`), so repeats beyond the number of subjects revisit the
same people: 30 repeats over 10 subjects are 10 independent units, not 30. Every test here therefore first
averages the repeats per held-out subject (:func:`analysis.stats.subject_means`, the table's ``subject``
column) and then tests over subjects; each test dict says so in ``unit`` and gives the number of subjects
``n``. Two designs occur:

- **paired over subjects** (:data:`UNIT_PAIRED`): both sides evaluate the *same* held-out subject in the same
  repeat (two configurations on one activity: sensors, knee ablation, amount of data). Rows are matched on
  (repeat, subject), averaged per subject, then compared with a paired t-test or TOST over subjects.
- **independent groups of subjects** (:data:`UNIT_INDEPENDENT`): the two sides are different activities, and
  each activity group holds out its own subject (the groups are different people), so no subject is on both
  sides and pairing by subject is impossible. Pairing by repeat (model) would count a subject once per repeat
  again, and with 30 repeats over 10 and 11 subjects no two repeats share the same pair of subjects, so
  averaging within pairs leaves 30 dependent units. The comparison is instead made between the two groups of
  held-out subjects (each subject's mean over its repeats): Student's two-sample t-test (pooled SD; through
  :func:`analysis.stats.anova_oneway` of the two groups, whose F is t squared) with the signed effect size
  ``d_s`` (mean difference / pooled SD), or :func:`analysis.stats.tost_ind` for equivalence.

With fewer than two subjects (per side) a test is ``{"skipped": reason}``. Families of tests are
Holm-adjusted with :func:`adjust_family` (raw ``p`` kept, ``p_holm`` added).

Examples
--------
>>> import pandas as pd
>>> t = pd.DataFrame({"repeat": [0, 1, 2, 3] * 2, "activity": ["flat"] * 4 + ["champ"] * 4, "joint": "knee",
...                   "subject": ["F1", "F2", "F3", "F1"] + ["C1", "C2", "C3", "C1"],
...                   "rmse_deg": [4.0, 4.5, 4.2, 4.4, 6.0, 6.9, 6.1, 6.3]})
>>> summarise(t, ["rmse_deg"])["rmse_deg"]["flat"]["knee"]["mean"]
4.275
>>> r = compare(t[t.activity == "champ"], t[t.activity == "flat"], "rmse_deg")["champ"]["knee"]
>>> r["test"].startswith("independent"), r["n_a"], r["n_b"], round(r["mean_diff"], 2)
(True, 3, 3, 2.08)
>>> r["unit"] == UNIT_INDEPENDENT
True
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, MutableMapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from .. import stats

#: ``unit`` of the paired tests: both sides evaluate the same held-out subject.
UNIT_PAIRED = "held-out subjects (mean over repeats)"
#: ``unit`` of comparisons between activities (each holds out different subjects).
UNIT_INDEPENDENT = (
    "held-out subjects (mean over repeats); independent groups: each activity group holds out its own subjects"
)


def summarise(results: pd.DataFrame, measures: Sequence[str]) -> dict[str, dict[str, dict[str, dict[str, float]]]]:
    """``{measure: {activity: {joint: {mean, std, n}}}}`` over repeats (descriptive; std with ddof=1; 0 for one)."""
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
    """Run a paired test over subjects; with fewer than two subjects or constant differences, say why not."""
    if len(a) < 2:
        return {"skipped": f"{len(a)} held-out subject(s): a paired test over subjects needs at least 2"}
    try:
        return {**test(a, b, **kw), "unit": UNIT_PAIRED}
    except ValueError as exc:
        return {"skipped": str(exc)}


def paired_subject_means(
    a: pd.DataFrame, b: pd.DataFrame, measure: str, keys: Sequence[str] = ("activity", "joint")
) -> pd.DataFrame:
    """Rows of ``a`` and ``b`` matched on (repeat, subject, ``keys``), then averaged per subject and ``keys``.

    Columns: ``subject``, ``keys``, ``<measure>_a``, ``<measure>_b``, ``n_repeats`` (repeats averaged).

    Examples
    --------
    >>> a = pd.DataFrame({"repeat": [0, 1, 2], "subject": ["S1", "S2", "S1"], "activity": "flat", "joint": "knee",
    ...                   "rmse_deg": [4.0, 5.0, 6.0]})
    >>> paired_subject_means(a, a.assign(rmse_deg=1.0), "rmse_deg").to_dict("records")[0]
    {'subject': 'S1', 'activity': 'flat', 'joint': 'knee', 'rmse_deg_a': 5.0, 'rmse_deg_b': 1.0, 'n_repeats': 2}
    """
    keys = list(keys)
    m = a.merge(b, on=["repeat", "subject", *keys], suffixes=("_a", "_b"))
    cols = [f"{measure}_a", f"{measure}_b"]
    if m.empty:
        return pd.DataFrame(columns=["subject", *keys, *cols, "n_repeats"])
    return stats.subject_means(m, cols, keys, "subject")[["subject", *keys, *cols, "n_repeats"]]


def independent_test(
    a: Sequence[float],
    b: Sequence[float],
    *,
    tost_bounds: tuple[float, float] | None = None,
    alpha: float = 0.05,
) -> dict[str, Any]:
    """Two independent groups of subject means: Student's t-test of ``mean(a) - mean(b)``, or TOST (Welch).

    The t-test runs through :func:`analysis.stats.anova_oneway` (two groups: F = t squared, the same p);
    ``t`` carries the sign of the difference, ``dof`` = n_a + n_b - 2, ``d_s`` = difference / pooled SD.
    ``n`` is the number of subjects (n_a + n_b). Skipped with fewer than two subjects per group.

    Examples
    --------
    >>> r = independent_test([5.0, 6.0, 7.0], [1.0, 2.0, 3.0])
    >>> round(r["t"], 3), r["dof"], round(r["d_s"], 2), r["n"]
    (4.899, 4, 4.0, 6)
    """
    x, y = np.asarray(a, float), np.asarray(b, float)
    if len(x) < 2 or len(y) < 2:
        return {
            "skipped": f"{len(x)} and {len(y)} held-out subject(s): an independent-groups test needs at least 2 each"
        }
    n_a, n_b = len(x), len(y)
    diff = float(x.mean() - y.mean())
    sp = math.sqrt(((n_a - 1) * x.var(ddof=1) + (n_b - 1) * y.var(ddof=1)) / (n_a + n_b - 2))
    if sp == 0:
        return {"skipped": "no variation between the subjects of either group; the t statistic is undefined"}
    try:
        if tost_bounds is not None:
            r = stats.tost_ind(x, y, low=tost_bounds[0], high=tost_bounds[1], alpha=alpha)
            r["n"] = n_a + n_b
        else:
            data = pd.DataFrame({"y": np.concatenate([x, y]), "g": ["a"] * n_a + ["b"] * n_b})
            aov = stats.anova_oneway(data, "y", "g")
            r = {
                "test": "independent t-test (Student, pooled SD)",
                "t": math.copysign(math.sqrt(aov["F"]), diff),
                "dof": int(aov["dof_within"]),
                "p": float(aov["p"]),
                "mean_diff": diff,
                "d_s": diff / sp,
                "n": n_a + n_b,
            }
    except ValueError as exc:
        return {"skipped": str(exc)}
    return {**r, "n_a": n_a, "n_b": n_b, "unit": UNIT_INDEPENDENT}


def _note_shared(r: dict[str, Any], a: pd.Series, b: pd.Series) -> dict[str, Any]:
    """Record subjects held out on both sides (none in the study's cohorts: its activity groups are different
    people); their means are then not independent, which ``subjects_in_both`` makes visible."""
    shared = sorted(set(a) & set(b))
    if shared and "skipped" not in r:
        r["subjects_in_both"] = [str(s) for s in shared]
    return r


def compare(
    a: pd.DataFrame,
    b: pd.DataFrame,
    measure: str = "rmse_deg",
    *,
    tost_bounds: tuple[float, float] | None = None,
    alpha: float = 0.05,
    match_activity: bool = True,
) -> dict[str, dict[str, dict[str, Any]]]:
    """``a - b`` per activity and joint over held-out subjects (see the module docstring): t-test or TOST.

    Same activity on both sides (two configurations): paired over subjects (rows matched on repeat and
    subject, repeats averaged per subject). ``match_activity=False``, or a's single activity differing from
    b's (e.g. CHAMP vs flat): independent groups of subjects (:func:`independent_test`), keyed by a's activity.
    """
    acts_a, acts_b = a["activity"].unique(), b["activity"].unique()
    out: dict = {}
    if not match_activity or (len(acts_a) == 1 and len(acts_b) == 1 and acts_a[0] != acts_b[0]):
        act = acts_a[0]
        for joint in a["joint"].unique():
            ma = stats.subject_means(a[a.joint == joint], measure, [], "subject")
            mb = stats.subject_means(b[b.joint == joint], measure, [], "subject")
            r = independent_test(ma[measure], mb[measure], tost_bounds=tost_bounds, alpha=alpha)
            out.setdefault(act, {})[joint] = _note_shared(r, ma["subject"], mb["subject"])
        return out
    pairs = paired_subject_means(a, b, measure)
    for (act, joint), g in pairs.groupby(["activity", "joint"], sort=False):
        x, y = g[f"{measure}_a"].to_numpy(float), g[f"{measure}_b"].to_numpy(float)
        if tost_bounds is None:
            r = _safe(stats.paired_ttest, x, y, alpha=alpha)
        else:
            r = _safe(stats.tost_paired, x, y, low=tost_bounds[0], high=tost_bounds[1], alpha=alpha)
        if "skipped" not in r:
            r["n_repeats"] = int(g["n_repeats"].sum())
        out.setdefault(act, {})[joint] = r
    return out


def activity_tests(results: pd.DataFrame, measure: str = "rmse_deg") -> dict[str, list[dict[str, Any]]]:
    """Every pair of activities, per joint: independent groups of held-out subjects (:func:`independent_test`).

    ``{joint: [{A, B, <test>...}, ...]}`` with ``mean_diff`` = A - B (activities in sorted order). The
    activities hold out different subjects, so pairing by subject is impossible (module docstring). Not yet
    multiplicity-adjusted: :func:`adjust_family` over all joints of a measure does that.
    """
    out: dict[str, list[dict[str, Any]]] = {}
    for joint, g in results.groupby("joint", sort=False):
        means = stats.subject_means(g, measure, ["activity"], "subject")
        acts = sorted(means["activity"].unique())
        if len(acts) < 2:
            out[joint] = [{"skipped": "fewer than 2 activities"}]
            continue
        recs = []
        for i, la in enumerate(acts):
            for lb in acts[i + 1 :]:
                x, y = means[means.activity == la], means[means.activity == lb]
                r = _note_shared(independent_test(x[measure], y[measure]), x["subject"], y["subject"])
                recs.append({"A": la, "B": lb, **r})
        out[joint] = recs
    return out


def mean_by(results: pd.DataFrame, level: str, measure: str = "rmse_deg") -> dict[str, dict[str, dict[str, float]]]:
    """``{level value: {joint: {mean, std}}}`` of ``measure``, over repeats and activities (descriptive)."""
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
    """Each level of ``level`` against ``reference``, per joint, paired over held-out subjects: t-test or TOST.

    Repeat ``r`` of every level holds out the same subject (the level only restricts the training data), so
    rows are matched on (repeat, subject) and averaged per subject.

    Examples
    --------
    >>> lv = pd.DataFrame({"repeat": [0, 1, 2] * 2, "subject": ["A", "B", "A"] * 2, "n": [1] * 3 + [3] * 3,
    ...                    "activity": "stairs", "joint": "mean", "rmse_deg": [6.0, 6.5, 6.2, 5.0, 5.2, 5.0]})
    >>> r = level_tests(lv, "n", 1)["3_vs_1"]["mean"]
    >>> r["n"], round(r["mean_diff"], 2), r["unit"]
    (2, -1.2, 'held-out subjects (mean over repeats)')
    """
    out: dict = {}
    ref = results[results[level] == reference]
    for lv in sorted(results[level].unique()):
        if lv == reference:
            continue
        cur = results[results[level] == lv]
        for joint in sorted(results["joint"].unique()):
            pairs = paired_subject_means(cur[cur.joint == joint], ref[ref.joint == joint], measure, ["joint"])
            x, y = pairs[f"{measure}_a"].to_numpy(float), pairs[f"{measure}_b"].to_numpy(float)
            if tost_bounds is None:
                r = _safe(stats.paired_ttest, x, y, alpha=alpha)
            else:
                r = _safe(stats.tost_paired, x, y, low=tost_bounds[0], high=tost_bounds[1], alpha=alpha)
            if "skipped" not in r:
                r["n_repeats"] = int(pairs["n_repeats"].sum())
            out.setdefault(f"{lv}_vs_{reference}", {})[joint] = r
    return out


def adjust_family(entries: Sequence[tuple[MutableMapping[str, Any], str]], *, family: str, alpha: float = 0.05) -> int:
    """Holm-adjust the test dicts ``container[key]`` of ``entries`` as one family, in place; returns its size.

    Through :func:`analysis.stats.adjust_family`: each tested dict gains ``p_holm``, ``significant_holm``
    (``equivalent_holm`` for TOST), ``family`` and ``family_size``; skipped ones are left as they are.

    Examples
    --------
    >>> tree = {"x": {"p": 0.01}, "y": {"p": 0.04}, "z": {"skipped": "n < 2"}}
    >>> adjust_family([(tree, "x"), (tree, "y"), (tree, "z")], family="toy")
    2
    >>> tree["x"]["p_holm"], tree["y"]["family"], tree["z"]
    (0.02, 'toy', {'skipped': 'n < 2'})
    """
    named = {str(i): dict(c[k]) for i, (c, k) in enumerate(entries)}
    adjusted = stats.adjust_family(named, family=family, alpha=alpha)
    for i, (c, k) in enumerate(entries):
        c[k] = adjusted[str(i)]
    return sum("skipped" not in r for r in named.values())


def was_tested(tree: Mapping[str, Any]) -> bool:
    """Whether a test dict was run (not ``{"skipped": ...}``)."""
    return isinstance(tree, Mapping) and "skipped" not in tree and "p" in tree
