"""Chapter 4's headline findings on this run and on a reference run, each with what the metrics say about why.

:data:`HEADLINE` names the findings the chapter is judged by (``analysis/reference/dissertation_values.yaml``
ids). :func:`findings_table` puts this run's verdict (from :func:`analysis.reference.comparison_table`) beside a
reference run's (the committed ``paper`` profile run, ``docs/reference-runs/paper/``) and adds
:func:`diagnosis`: a sentence built from the metrics only (the error floor, convergence, the tests' n and
confidence intervals), so that a finding that does not reproduce is shown with the facts that explain it. No
number here is typed: each comes from the metrics passed in.

Examples
--------
>>> m = {"rmse_deg": {"flat": {"knee": {"mean": 8.0}}}, "error_floor_unseen_subject_deg": {"flat": {"knee": 3.0}},
...      "convergence": {"exp1": {"n_models": 3, "n_converged": 3}}}
>>> diagnosis("ch4.rmse_within_7deg", m)
'largest RMSE 8.00 deg (flat knee), 5.00 deg above its unseen-subject floor of 3.00 deg; 3 of 3 models converged by the convergence rule'
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pandas as pd

#: The chapter's headline findings: reference-value id -> short name (the issue's list).
HEADLINE: dict[str, str] = {
    "ch4.rmse_within_7deg": "RMSE < 7 deg (all activities, both joints)",
    "ch4.pcc_above_085": "PCC 0.83-0.97 (generally > 0.85)",
    "ch4.lower_limb_equivalent_flat": "lower limb equivalent to full body on flat ground",
    "ch4.more_subjects_better": "more training subjects significantly better",
    "ch4.half_data_same": "half the data per subject about as good",
    "ch4.knee_ablation_matters_most_for_champ": "knee ablation matters most for CHAMP",
}


def _get(m: Mapping[str, Any], *path: str) -> Any:
    for p in path:
        if not isinstance(m, Mapping) or p not in m:
            return None
        m = m[p]
    return m


def _converged(m: Mapping[str, Any], *experiments: str) -> str:
    n = done = 0
    for e in experiments:
        c = _get(m, "convergence", e) or {}
        n, done = n + int(c.get("n_models", 0)), done + int(c.get("n_converged", 0))
    return f"{done} of {n} models converged" if n else "no convergence record"


def _largest(m: Mapping[str, Any], measure: str, pick: Any) -> tuple[str, str, float] | None:
    items = [(a, j, float(v["mean"])) for a, js in (m.get(measure) or {}).items() for j, v in js.items()]
    return pick(items, key=lambda x: x[2]) if items else None


def _test(r: Mapping[str, Any] | None) -> str:
    if not r:
        return "not tested"
    if "skipped" in r:
        return f"skipped: {r['skipped']}"
    return f"mean difference {r.get('mean_diff', float('nan')):.2f} deg, n = {r.get('n')} {r.get('unit', '')}".rstrip()


def diagnosis(finding: str, m: Mapping[str, Any]) -> str:
    """What the metrics ``m`` say about ``finding`` (one of :data:`HEADLINE`); '' for an unknown id."""
    if finding == "ch4.rmse_within_7deg":
        worst = _largest(m, "rmse_deg", max)
        if worst is None:
            return "no RMSE"
        a, j, v = worst
        floor = _get(m, "error_floor_unseen_subject_deg", a, j)
        where = f"largest RMSE {v:.2f} deg ({a} {j})"
        if floor is None:
            where += ", no known error floor (real data)"
        else:
            where += f", {v - float(floor):.2f} deg above its unseen-subject floor of {float(floor):.2f} deg"
        return f"{where}; {_converged(m, 'exp1')} by the convergence rule"
    if finding == "ch4.pcc_above_085":
        low = _largest(m, "pcc", min)
        if low is None:
            return "no PCC"
        return f"lowest PCC {low[2]:.3f} ({low[0]} {low[1]}); {_converged(m, 'exp1')}"
    if finding == "ch4.lower_limb_equivalent_flat":
        r = _get(m, "sensor_tost_by_joint", "flat", "ankle")
        if not r or "ci90" not in r:
            return _test(r)
        lo, hi = r["ci90"]
        return (
            f"90 % CI of lower limb - full body [{lo:.2f}, {hi:.2f}] deg; {_test(r)}; {_converged(m, 'exp1', 'exp2')}"
        )
    if finding == "ch4.more_subjects_better":
        r = _get(m, "data_subjects_trend")
        if not r or "skipped" in r:
            return _test(r)
        return (
            f"{r.get('n_subjects_most')} vs {r.get('n_subjects_fewest')} training subjects: {_test(r)}, "
            f"p = {r.get('p', float('nan')):.3g} (Holm {r.get('p_holm', float('nan')):.3g}); {_converged(m, 'exp3')}"
        )
    if finding == "ch4.half_data_same":
        half, full = _get(m, "data_percent", "50"), _get(m, "data_percent", "100")
        if not half or not full:
            return "no 50 % or 100 % level"
        return (
            f"50 % {half['mean']:.2f} deg vs 100 % {full['mean']:.2f} deg (difference "
            f"{half['mean'] - full['mean']:.2f} deg); {_converged(m, 'exp3')}"
        )
    if finding == "ch4.knee_ablation_matters_most_for_champ":
        c, f = _get(m, "ablation_no_knee", "champ"), _get(m, "ablation_no_knee", "flat")
        if not c or not f:
            return "no CHAMP or flat ablation"
        return (
            f"ankle RMSE increase without the knee: CHAMP {c['delta_rmse_deg']:.2f} deg, flat "
            f"{f['delta_rmse_deg']:.2f} deg; {_converged(m, 'exp1', 'exp4')}"
        )
    return ""


def dissertation_rmse(comparison: pd.DataFrame) -> dict[tuple[str, str], float]:
    """``{(activity, joint): the dissertation's RMSE}`` from a comparison table's ``ch4.rmse_<act>_<joint>_deg`` rows.

    Examples
    --------
    >>> dissertation_rmse(pd.DataFrame({"id": ["ch4.rmse_flat_knee_deg", "ch4.pcc_flat_knee"],
    ...                                 "dissertation": ["4.1 deg", "0.9"]}))
    {('flat', 'knee'): 4.1}
    """
    out = {}
    for fid, value in zip(comparison["id"], comparison["dissertation"], strict=True):
        parts = str(fid).split("_")
        if str(fid).startswith("ch4.rmse_") and len(parts) == 4 and parts[-1] == "deg":
            try:
                out[(parts[1], parts[2])] = float(str(value).split()[0])
            except ValueError:
                continue
    return out


def findings_table(
    this: pd.DataFrame,
    metrics: Mapping[str, Any],
    reference: pd.DataFrame | None = None,
    reference_metrics: Mapping[str, Any] | None = None,
    *,
    reference_label: str = "paper reference run",
) -> pd.DataFrame:
    """One row per :data:`HEADLINE` finding: the dissertation, this run, the reference run, and the diagnoses.

    ``this``/``reference``: :func:`analysis.reference.comparison_table` of this run / the reference run.
    """
    rows = []
    for fid, name in HEADLINE.items():
        r = this.set_index("id").loc[fid] if fid in set(this["id"]) else None
        row = {
            "finding": name,
            "dissertation": None if r is None else r["dissertation"],
            "this run": None if r is None else r["this run"],
            "reproduced (this run)": None if r is None else r["agrees"],
            "why (this run)": diagnosis(fid, metrics),
        }
        if reference is not None and reference_metrics is not None:
            q = reference.set_index("id").loc[fid] if fid in set(reference["id"]) else None
            row[reference_label] = None if q is None else q["this run"]
            row[f"reproduced ({reference_label})"] = None if q is None else q["agrees"]
            row[f"why ({reference_label})"] = diagnosis(fid, reference_metrics)
        rows.append(row)
    return pd.DataFrame(rows).set_index("finding")


def findings_markdown(table: pd.DataFrame, *, reference_label: str = "paper reference run") -> str:
    """:func:`findings_table` as a list: per finding, whether it reproduces on each run and the diagnosis."""
    words = {"yes": "reproduces", "no": "does not reproduce", "n/a": "not compared", "missing": "was not measured"}
    lines = []
    for name, r in table.iterrows():
        s = f"- **{name}**: {words.get(str(r['reproduced (this run)']), 'no verdict')} on this run ({r['why (this run)']})"
        key = f"reproduced ({reference_label})"
        if key in r.index:
            s += f"; {words.get(str(r[key]), 'no verdict')} on the {reference_label} ({r[f'why ({reference_label})']})"
        lines.append(s + ".")
    return "\n".join(lines)


def load_reference_run(path: str | None) -> dict[str, Any] | None:
    """A committed run's Chapter 4 ``metrics.json`` (``{"metrics", "profile", "data_source"}``), or None.

    ``path`` is relative to the project root (:data:`analysis.paths.PROJECT_ROOT`); None, or a missing file: None.
    """
    if path is None:
        return None
    import json
    from pathlib import Path

    from .. import paths

    p = Path(path) if Path(path).is_absolute() else paths.PROJECT_ROOT / path
    if not p.is_file():
        return None
    data = json.loads(p.read_text(encoding="utf-8"))
    return {"metrics": data["metrics"], "profile": data.get("profile"), "data_source": data.get("data_source")}
