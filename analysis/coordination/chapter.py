"""The Chapter 4 notebook's steps: experiments 1-4 and the baselines as tables, the metrics mapping, the comparison.

Each ``experiment_*`` function takes the loaded :class:`~analysis.coordination.experiments.Cohort` and the
validated ``coordination`` parameters and returns a results table (one row per repeat, activity and joint;
:data:`~analysis.coordination.experiments.RESULT_COLUMNS` plus the experiment's factor column).
:func:`chapter_metrics` turns the tables into ``results/ch4/metrics.json``'s mapping.

Examples
--------
>>> training_kwargs({"window": 10, "epochs": 3, "device": None}, progress=False)
{'window': 10, 'epochs': 3, 'device': None, 'progress': False}
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .experiments import MEASURES, RESULT_COLUMNS, Cohort, find_transition, run_repeats
from .model import INPUT_SETS
from .summary import activity_tests, compare, level_tests, mean_by, summarise

#: The ankle alone (experiment 4).
ANKLE_ONLY = (("jRightAnkle", "Sagittal"),)


def training_kwargs(training: Mapping[str, Any], *, progress: bool = False, **overrides: Any) -> dict[str, Any]:
    """``coordination.training`` as keyword arguments of ``fit_coordination_model``."""
    return {**dict(training), **overrides, "progress": progress}


def _common(P: Any) -> dict[str, Any]:
    return {
        "repeats": P.repeats,
        "seed": P.seed,
        "val_fraction": P.val_fraction,
        "eval_input_scaling": P.eval_input_scaling,
        "progress": P.progress,
    }


def experiment_activity(cohort: Cohort, P: Any, *, validation: str = "trial", keep_predictions: bool = False):
    """Experiment 1: one full-body model on all activities, evaluated per activity."""
    return run_repeats(
        cohort,
        training=training_kwargs(P.training.model_dump()),
        input_channels="full_body",
        validation=validation,
        keep_predictions=keep_predictions,
        **_common(P),
    )


def experiment_sensors(cohort: Cohort, P: Any) -> pd.DataFrame:
    """Experiment 2: the lower-limb input set (compare with experiment 1's full body)."""
    res, _ = run_repeats(
        cohort, training=training_kwargs(P.training.model_dump()), input_channels="lower_limb", **_common(P)
    )
    return res


def experiment_ablation(cohort: Cohort, P: Any) -> pd.DataFrame:
    """Experiment 4: the ankle predicted *with* the measured right knee among the inputs (ankle-only target).

    Experiment 1's ankle (inputs: everything but both targets) is the model without the knee.
    """
    res, _ = run_repeats(
        cohort,
        training=training_kwargs(P.training.model_dump()),
        input_channels=INPUT_SETS["full_body_with_knee"],
        target_channels=ANKLE_ONLY,
        **_common(P),
    )
    return res


def experiment_data(cohort: Cohort, P: Any) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Experiment 3 on stairs: number of training subjects, and percent of each subject's data.

    Returns (by subjects: column ``n_subjects``; by percent: column ``percent``). A level equal to all the
    training subjects at 100 % is trained once and shared. A cohort with a single stairs subject (nothing left
    to train on once it is held out) gives two empty tables.
    """
    stairs = cohort.index["group"] == "stairs"
    n_available = cohort.index.loc[stairs, "subject"].nunique() - 1
    if n_available < 1:
        empty = pd.DataFrame(columns=[*RESULT_COLUMNS])
        return empty.assign(n_subjects=pd.Series(dtype=int)), empty.assign(percent=pd.Series(dtype=float))
    cache: dict[tuple[int, float], pd.DataFrame] = {}

    def run(n: int, pct: float) -> pd.DataFrame:
        key = (min(n, n_available), pct)
        if key not in cache:
            res, _ = run_repeats(
                cohort,
                training=training_kwargs(P.training.model_dump()),
                groups=("stairs",),
                n_subjects=None if key[0] >= n_available else key[0],
                percent=pct,
                **_common(P),
            )
            cache[key] = res
        return cache[key]

    too_many = [n for n in P.data_subjects if n > n_available]
    if too_many:
        raise ValueError(
            f"data_subjects {too_many}: the cohort has {n_available} stairs subjects to train on "
            f"(one is held out); use a bigger cohort (profile full) or fewer subjects"
        )
    by_n = pd.concat([run(n, 100.0).assign(n_subjects=n) for n in P.data_subjects], ignore_index=True)
    by_p = pd.concat([run(n_available, float(p)).assign(percent=float(p)) for p in P.data_percent], ignore_index=True)
    return by_n, by_p


def experiment_baselines(cohort: Cohort, P: Any) -> pd.DataFrame:
    """The baselines on experiment 1's splits and windows (column ``model``)."""
    tables = []
    for kind in P.baselines:
        res, _ = run_repeats(
            cohort,
            training=training_kwargs(P.training.model_dump()),
            input_channels="full_body",
            model=kind,
            mlp_hidden=tuple(P.mlp_hidden),
            **_common(P),
        )
        tables.append(res.assign(model=kind))
    return pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()


def joint_mean(results: pd.DataFrame, measure: str = "rmse_deg") -> pd.DataFrame:
    """Per repeat and activity, the mean over the predicted joints (joint = ``mean``)."""
    g = results.groupby(["repeat", "activity"], sort=False)[measure].mean().reset_index()
    return g.assign(joint="mean")


def transition_example(
    cohort: Cohort, kept: Mapping[int, Any], *, before: str, after: str, window_s: float, raw_root: Path
) -> dict[str, Any] | None:
    """Experiment 5: measured and predicted angles around the first ``before`` -> ``after`` change of a test part.

    The labels come from the synthetic cohort's ground truth (used only to find and mark the transition).
    Returns None when no test part has such a transition (or no ground truth exists).
    """
    from ..synth.cohort import read_truth, truth_path_for

    rep = kept[min(kept)]
    for k, part in enumerate(rep["split"].test):
        if k not in rep["predictions"]:
            continue
        row = cohort.index.iloc[part.row]
        raw = row.get("raw_path")
        if not isinstance(raw, str):
            continue
        tp = truth_path_for(raw_root / raw)
        if not tp.is_file():
            continue
        labels = read_truth(tp)["mode"]
        pred = rep["predictions"][k]
        t0 = find_transition(labels, before, after, start_s=float(pred.index[0]) + window_s)
        if t0 is None or t0 + window_s > float(pred.index[-1]):
            continue
        sel = (pred.index >= t0 - window_s) & (pred.index <= t0 + window_s)
        true = cohort.frames[part.row].loc[pred.index[sel]]
        return {
            "subject": row["subject"],
            "activity": row["activity"],
            "t_transition_s": t0,
            "time_s": pred.index[sel].to_numpy(),
            "predicted": pred.loc[sel],
            "measured": true,
            "labels": labels.reindex(pred.index[sel], method="nearest"),
        }
    return None


def _tost_on_mean(a: pd.DataFrame, b: pd.DataFrame, P: Any) -> dict[str, Any]:
    out = compare(joint_mean(a), joint_mean(b), tost_bounds=(P.tost_low_deg, P.tost_high_deg), alpha=P.alpha)
    return {act: v["mean"] for act, v in out.items()}


def chapter_metrics(
    P: Any,
    *,
    exp1: pd.DataFrame,
    exp1_subject: pd.DataFrame | None,
    sensors: pd.DataFrame,
    ablation: pd.DataFrame,
    by_n: pd.DataFrame,
    by_p: pd.DataFrame,
    baselines: pd.DataFrame,
    search: pd.DataFrame | None,
    best: Mapping[str, Any] | None,
    real: pd.DataFrame | None,
    real_info: Mapping[str, Any] | None,
    model_meta: Mapping[str, Any],
    data_source: str,
) -> dict[str, Any]:
    """The ``results/ch4/metrics.json`` mapping (keys as the issue and ``analysis/reference`` read them)."""
    s1 = summarise(exp1, MEASURES)
    m: dict[str, Any] = {k: s1[k] for k in MEASURES}
    m["data_source"] = data_source
    m["n_repeats"] = int(exp1["repeat"].nunique())
    m["activity_tests"] = {meas: activity_tests(exp1, meas) for meas in ("rmse_deg", "pcc")}
    m["champ_vs_flat"] = {
        meas: compare(exp1[exp1.activity == "champ"], exp1[exp1.activity == "flat"], meas, match_activity=False).get(
            "champ", {}
        )
        for meas in ("rmse_deg", "pcc")
    }
    if exp1_subject is not None and len(exp1_subject):
        m["validation_subject"] = {k: summarise(exp1_subject, MEASURES)[k] for k in ("rmse_deg", "pcc")}
    m["lower_limb"] = {k: summarise(sensors, MEASURES)[k] for k in ("rmse_deg", "pcc")}
    m["sensor_tost"] = _tost_on_mean(sensors, exp1, P)
    m["sensor_tost_by_joint"] = compare(sensors, exp1, tost_bounds=(P.tost_low_deg, P.tost_high_deg), alpha=P.alpha)
    with_knee = ablation[ablation.joint == "ankle"]
    without = exp1[exp1.joint == "ankle"]
    tests = compare(without, with_knee)
    abl = {}
    for act in sorted(with_knee["activity"].unique()):
        a = without[without.activity == act]["rmse_deg"].to_numpy()
        b = with_knee[with_knee.activity == act]["rmse_deg"].to_numpy()
        abl[act] = {
            "rmse_without_knee_deg": float(a.mean()),
            "rmse_with_knee_deg": float(b.mean()),
            "delta_rmse_deg": float(a.mean() - b.mean()),
            "test": tests.get(act, {}).get("ankle", {}),
        }
    m["ablation_no_knee"] = abl
    if len(by_n) and len(by_p):
        m["data_subjects"] = _level_summary(by_n, "n_subjects")
        m["data_subjects_by_joint"] = mean_by(by_n, "n_subjects")
        m["data_subjects_tests"] = level_tests(
            _mean_over_joints(by_n, "n_subjects"), "n_subjects", min(P.data_subjects), alpha=P.alpha
        )
        m["data_percent"] = _level_summary(by_p, "percent")
        m["data_percent_by_joint"] = mean_by(by_p, "percent")
        m["data_percent_tost"] = level_tests(
            _mean_over_joints(by_p, "percent"),
            "percent",
            max(P.data_percent),
            tost_bounds=(P.tost_low_deg, P.tost_high_deg),
            alpha=P.alpha,
        )
    else:
        m["data_skipped"] = "the cohort has a single stairs subject: nothing trains once it is held out"
    if len(baselines):
        m["baselines"] = {kind: summarise(g, ("rmse_deg", "pcc")) for kind, g in baselines.groupby("model")}
        m["baselines"]["lstm"] = {k: s1[k] for k in ("rmse_deg", "pcc")}
    if search is not None:
        m["hyperparameters_best"] = dict(best or {})
        m["search"] = {
            "n_settings": int(len(search)),
            "best_val_rmse_deg": float(search["val_rmse_deg"].min()),
            "settings": search.to_dict("records"),
        }
    if real is not None:
        m["real_mocap"] = {
            "data_source": "real public mocap",
            **{
                c: {
                    "rmse_deg": summarise(g, ["rmse_deg"])["rmse_deg"],
                    "pcc": summarise(g, ["pcc"])["pcc"],
                    **dict((real_info or {}).get(c, {})),
                }
                for c, g in real.groupby("collection")
            },
        }
    m["default_model"] = {
        k: model_meta[k]
        for k in ("best_epoch", "best_val_rmse_deg", "n_train_windows", "train_seconds", "subjects")
        if k in model_meta
    }
    return _plain(m)


def _mean_over_joints(results: pd.DataFrame, level: str) -> pd.DataFrame:
    g = results.groupby(["repeat", level, "activity"], sort=False)["rmse_deg"].mean().reset_index()
    return g.assign(joint="mean")


def _level_summary(results: pd.DataFrame, level: str) -> dict[str, dict[str, float]]:
    """``{level: {mean, std}}`` of the stairs RMSE averaged over the joints (per repeat first)."""
    out = {}
    for lv, g in results.groupby(level, sort=True):
        v = g.groupby("repeat")["rmse_deg"].mean().to_numpy(float)
        out[f"{lv:g}"] = {"mean": float(v.mean()), "std": float(v.std(ddof=1)) if len(v) > 1 else 0.0, "n": len(v)}
    return out


def _plain(obj: Any) -> Any:
    """JSON-friendly copy (numpy scalars to Python, tuples to lists, NaN kept as float)."""
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def comparison_table(metrics: Mapping[str, Any], reference: Sequence[Any]) -> pd.DataFrame:
    """Table 4.2/4.3 values next to this run's, from ``analysis/reference`` (ids ``ch4.*`` with a metric path)."""
    rows = []
    for v in reference:
        if v.chapter != 4 or v.metric is None or v.metric.chapter != "ch4" or not isinstance(v.value, (int, float)):
            continue
        path = v.metric.path[0]
        if "*" in path or "{" in path:
            continue
        node: Any = metrics
        for key in path.split("."):
            node = node.get(key) if isinstance(node, Mapping) else None
        ours = node.get("mean") if isinstance(node, Mapping) else node
        rows.append({"quantity": v.quantity, "dissertation": v.value, "this run": ours})
    return pd.DataFrame(rows)
