"""``results/ch4/metrics.json``: :func:`chapter_metrics` from the experiments' results tables.

Descriptive summaries are over repeats (``rmse_deg.<activity>.<joint>`` etc.); every test is over held-out
subjects (:mod:`~analysis.coordination.summary`: repeats averaged per subject first; ``unit`` and ``n`` in each
test dict). Families of tests are Holm-adjusted (raw ``p`` kept, ``p_holm``, ``family``, ``family_size``):

``ch4.activity.<measure>``
    per measure, the pairwise activity comparisons of both joints (``activity_tests.<measure>.<joint>``);
    ``champ_vs_flat.<measure>.<joint>`` is the CHAMP-flat member of that family (the same test dict).
``ch4.sensor_tost.dissertation``
    the dissertation's single planned TOST (section 4.2.7, Fig 4.6): lower limb vs full body, ankle, flat
    ground, bounds +/- the MDC of sagittal ankle kinematics (``sensor_tost_by_joint.flat.ankle``, scope
    ``dissertation``; a family of one, so ``p_holm`` = ``p``).
``ch4.sensor_tost.extension``
    every other sensor TOST: the other activity/joint pairs and the knee-and-ankle means
    ``sensor_tost.<activity>`` (scope ``extension``: the bound was set for the flat-ground ankle only).
``ch4.data_subjects``
    each number of training subjects against the fewest (``data_subjects_tests``; ``data_subjects_trend`` is
    its most-vs-fewest member).
``ch4.data_percent_tost``
    each percentage against 100 % (``data_percent_tost``, scope ``extension``: section 4.2.7 plans an
    equivalence test for the percentage of data, but section 4.3.3 reports no TOST result, only "approximately
    the same", and the bound was established for flat ground, not stairs).
``ch4.ablation_no_knee``
    the knee ablation per activity (``ablation_no_knee.<activity>.test``).

Examples
--------
>>> scope_of("flat", "ankle"), scope_of("flat", "mean"), scope_of("stairs", "ankle")
('dissertation', 'extension', 'extension')
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from .convergence import converged, model_convergence, still_improving, summarise_convergence, val_curve
from .experiments import MEASURES
from .summary import activity_tests, adjust_family, compare, level_tests, mean_by, summarise, was_tested

if TYPE_CHECKING:
    from .params import CoordinationParams

__all__ = ["chapter_metrics", "floor_metrics", "joint_mean", "scope_of", "DISSERTATION_TOST"]

#: The (activity, joint) of the dissertation's TOST (section 4.2.7, Fig 4.6).
DISSERTATION_TOST = ("flat", "ankle")
#: Measures whose activity comparisons are reported (``activity_tests`` and ``champ_vs_flat``).
ACTIVITY_MEASURES = ("rmse_deg", "pcc")


def scope_of(activity: str, joint: str) -> str:
    """``dissertation`` for the dissertation's TOST (flat ground, ankle), ``extension`` otherwise."""
    return "dissertation" if (activity, joint) == DISSERTATION_TOST else "extension"


def joint_mean(results: pd.DataFrame, measure: str = "rmse_deg") -> pd.DataFrame:
    """Per repeat, activity and held-out subject, the mean over the predicted joints (joint = ``mean``)."""
    g = results.groupby(["repeat", "activity", "subject"], sort=False)[measure].mean().reset_index()
    return g.assign(joint="mean")


def _mean_over_joints(results: pd.DataFrame, level: str) -> pd.DataFrame:
    g = results.groupby(["repeat", level, "activity", "subject"], sort=False)["rmse_deg"].mean().reset_index()
    return g.assign(joint="mean")


def _level_summary(results: pd.DataFrame, level: str) -> dict[str, dict[str, float]]:
    """``{level: {mean, std}}`` of the stairs RMSE averaged over the joints (per repeat first; descriptive)."""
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


def activity_metrics(exp1: pd.DataFrame, alpha: float = 0.05) -> tuple[dict[str, Any], dict[str, Any]]:
    """``activity_tests`` and ``champ_vs_flat``, Holm-adjusted per measure over both joints (family
    ``ch4.activity.<measure>``); ``champ_vs_flat.<measure>.<joint>`` is that family's CHAMP-flat test."""
    tests: dict[str, Any] = {}
    champ_flat: dict[str, Any] = {}
    for meas in ACTIVITY_MEASURES:
        t = activity_tests(exp1, meas)
        adjust_family(
            [(recs, i) for recs in t.values() for i in range(len(recs))], family=f"ch4.activity.{meas}", alpha=alpha
        )
        tests[meas] = t
        champ_flat[meas] = {
            joint: {k: v for k, v in r.items() if k not in ("A", "B")}
            for joint, recs in t.items()
            for r in recs
            if r.get("A") == "champ" and r.get("B") == "flat"
        }
    return tests, champ_flat


def sensor_metrics(
    sensors: pd.DataFrame, exp1: pd.DataFrame, P: CoordinationParams
) -> tuple[dict[str, Any], dict[str, Any]]:
    """``sensor_tost`` (knee-and-ankle mean per activity) and ``sensor_tost_by_joint``, with ``scope`` and Holm.

    Lower limb - full body, paired over held-out subjects. The dissertation's test (flat ankle) is a family of
    one; all the others form the extension family.
    """
    bounds, alpha = (P.tost_low_deg, P.tost_high_deg), P.alpha
    by_joint = compare(sensors, exp1, tost_bounds=bounds, alpha=alpha)
    on_mean = {
        act: v["mean"]
        for act, v in compare(joint_mean(sensors), joint_mean(exp1), tost_bounds=bounds, alpha=alpha).items()
    }
    for act, joints in by_joint.items():
        for joint, r in joints.items():
            if was_tested(r):
                r["scope"] = scope_of(act, joint)
    for r in on_mean.values():
        if was_tested(r):
            r["scope"] = "extension"
    diss = [(by_joint[a], j) for a, j in [DISSERTATION_TOST] if a in by_joint and j in by_joint[a]]
    adjust_family(diss, family="ch4.sensor_tost.dissertation", alpha=alpha)
    ext = [(j, k) for a, j in by_joint.items() for k in j if scope_of(a, k) == "extension"]
    adjust_family([*ext, *((on_mean, a) for a in on_mean)], family="ch4.sensor_tost.extension", alpha=alpha)
    return on_mean, by_joint


def ablation_metrics(exp1: pd.DataFrame, ablation: pd.DataFrame, alpha: float = 0.05) -> dict[str, Any]:
    """``ablation_no_knee.<activity>``: ankle RMSE without - with the measured knee, paired over held-out
    subjects, Holm over the activities (family ``ch4.ablation_no_knee``)."""
    with_knee = ablation[ablation.joint == "ankle"]
    without = exp1[exp1.joint == "ankle"]
    tests = compare(without, with_knee, alpha=alpha)
    abl = {}
    for act in sorted(with_knee["activity"].unique()):
        a = without[without.activity == act]["rmse_deg"].to_numpy()
        b = with_knee[with_knee.activity == act]["rmse_deg"].to_numpy()
        abl[act] = {
            "rmse_without_knee_deg": float(a.mean()),
            "rmse_with_knee_deg": float(b.mean()),
            "delta_rmse_deg": float(a.mean() - b.mean()),
            "test": tests.get(act, {}).get("ankle", {"skipped": "no paired held-out subject"}),
        }
    adjust_family([(v, "test") for v in abl.values()], family="ch4.ablation_no_knee", alpha=alpha)
    return abl


def data_metrics(by_n: pd.DataFrame, by_p: pd.DataFrame, P: CoordinationParams) -> dict[str, Any]:
    """Experiment 3: summaries, ``data_subjects_tests`` (Holm), ``data_subjects_trend``, ``data_percent_tost``."""
    alpha = P.alpha
    m: dict[str, Any] = {}
    if not (len(by_n) and len(by_p)):
        m["data_skipped"] = "the cohort has a single stairs subject: nothing trains once it is held out"
        m["data_subjects_trend"] = {"skipped": m["data_skipped"]}
        return m
    fewest, most = min(P.data_subjects), max(P.data_subjects)
    m["data_subjects"] = _level_summary(by_n, "n_subjects")
    m["data_subjects_by_joint"] = mean_by(by_n, "n_subjects")
    tests = level_tests(_mean_over_joints(by_n, "n_subjects"), "n_subjects", fewest, alpha=alpha)
    adjust_family([(v, "mean") for v in tests.values()], family="ch4.data_subjects", alpha=alpha)
    m["data_subjects_tests"] = tests
    trend = tests.get(f"{most}_vs_{fewest}", {}).get("mean")
    if most == fewest:
        trend = {"skipped": f"a single number of training subjects ({most}): no trend to test"}
    elif trend is None:
        trend = {"skipped": f"no test of {most} against {fewest} training subjects"}
    elif was_tested(trend):
        trend = {
            **trend,
            "measure": "stairs RMSE (deg), mean of knee and ankle",
            "n_subjects_most": int(most),
            "n_subjects_fewest": int(fewest),
        }
    m["data_subjects_trend"] = trend
    m["data_percent"] = _level_summary(by_p, "percent")
    m["data_percent_by_joint"] = mean_by(by_p, "percent")
    tost = level_tests(
        _mean_over_joints(by_p, "percent"),
        "percent",
        max(P.data_percent),
        tost_bounds=(P.tost_low_deg, P.tost_high_deg),
        alpha=alpha,
    )
    for v in tost.values():
        if was_tested(v["mean"]):
            v["mean"]["scope"] = "extension"
    adjust_family([(v, "mean") for v in tost.values()], family="ch4.data_percent_tost", alpha=alpha)
    m["data_percent_tost"] = tost
    return m


def convergence_metrics(tables: Mapping[str, tuple[pd.DataFrame | None, tuple[str, ...]]]) -> dict[str, Any]:
    """``convergence.<experiment>`` for each ``name: (results table, model keys)`` that has trained models."""
    out = {}
    for name, (table, keys) in tables.items():
        if table is None or table.empty or any(k not in table.columns for k in keys):
            continue
        s = summarise_convergence(table, model_keys=keys)
        if s["n_models"]:
            out[name] = s
    return out


def floor_metrics(floor: Mapping[str, Any] | None, rmse: Mapping[str, Mapping[str, Any]]) -> dict[str, Any]:
    """``error_floor_deg`` (within-trial), ``error_floor_unseen_subject_deg`` and ``above_floor_deg`` per activity/joint.

    ``above_floor_deg`` is the model's mean RMSE minus the unseen-subject floor (what training, data or method
    leave on the table). ``floor`` None (real recordings): ``error_floor_deg`` says there is no known floor.

    Examples
    --------
    >>> f = {"by_activity": {"flat": {"knee": {"within_trial_deg": 3.0, "unseen_subject_deg": 3.5}}}}
    >>> floor_metrics(f, {"flat": {"knee": {"mean": 8.0}}})["above_floor_deg"]
    {'flat': {'knee': 4.5}}
    >>> floor_metrics(None, {})["error_floor_deg"]["none"][:9]
    'real data'
    """
    if floor is None:
        return {"error_floor_deg": {"none": "real data (or no generator floor file): no known error floor"}}
    within: dict[str, dict[str, float]] = {}
    unseen: dict[str, dict[str, float]] = {}
    above: dict[str, dict[str, float]] = {}
    for act, joints in floor["by_activity"].items():
        for joint, f in joints.items():
            within.setdefault(act, {})[joint] = float(f["within_trial_deg"])
            unseen.setdefault(act, {})[joint] = float(f["unseen_subject_deg"])
            if act in rmse and joint in rmse[act]:
                above.setdefault(act, {})[joint] = float(rmse[act][joint]["mean"]) - float(f["unseen_subject_deg"])
    return {"error_floor_deg": within, "error_floor_unseen_subject_deg": unseen, "above_floor_deg": above}


def default_model_metrics(model_meta: Mapping[str, Any]) -> dict[str, Any]:
    """``default_model``: training facts, the validation curve and whether it was still improving."""
    keys = ("best_epoch", "best_step", "best_val_rmse_deg", "n_train_windows", "train_seconds", "windows_per_s")
    out = {k: model_meta[k] for k in (*keys, "stopped", "subjects") if k in model_meta}
    history = list(model_meta.get("history") or [])
    out["val_curve"] = val_curve(history)
    out["still_improving"] = still_improving(history)
    out["converged"] = converged(history)
    if history:
        c = model_convergence(model_meta)
        out["last_epoch"], out["steps"] = c["last_epoch"], c["steps"]
    return out


def _exp3_models(by_n: pd.DataFrame, by_p: pd.DataFrame) -> tuple[pd.DataFrame | None, tuple[str, ...]]:
    """Experiment 3's models once each (a level shared by both tables was trained once)."""
    keys = ("train_subjects", "train_percent", "repeat")
    both = pd.concat([t for t in (by_n, by_p) if len(t)], ignore_index=True) if len(by_n) or len(by_p) else None
    if both is not None and all(k in both.columns for k in keys):
        return both, keys
    return None, keys


def chapter_metrics(
    P: CoordinationParams,
    *,
    exp1: pd.DataFrame,
    exp1_variant: pd.DataFrame | None,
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
    exp1_scaling: pd.DataFrame | None = None,
    error_floor: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The ``results/ch4/metrics.json`` mapping (keys as the issue and ``analysis/reference`` read them).

    ``exp1`` is validated as ``P.validation`` says; ``exp1_variant`` (if given) with the other validation set
    (``validation_variant``); ``exp1_scaling`` holds experiment 1's models evaluated with the other input scaling
    (``input_scaling_variant``); ``error_floor`` is the generator's floor file (``error_floor_deg``).
    """
    s1 = summarise(exp1, MEASURES)
    m: dict[str, Any] = {k: s1[k] for k in MEASURES}
    m["data_source"] = data_source
    m["n_repeats"] = int(exp1["repeat"].nunique())
    m["n_test_subjects"] = {str(a): int(g["subject"].nunique()) for a, g in exp1.groupby("activity", sort=False)}
    m["activity_tests"], m["champ_vs_flat"] = activity_metrics(exp1, P.alpha)
    m["validation"] = P.validation
    m["eval_input_scaling"] = P.eval_input_scaling
    if exp1_variant is not None and len(exp1_variant):
        m["validation_variant"] = {
            "validation": "trial" if P.validation == "subject" else "subject",
            **{k: summarise(exp1_variant, MEASURES)[k] for k in ("rmse_deg", "pcc")},
        }
    if exp1_scaling is not None and len(exp1_scaling):
        m["input_scaling_variant"] = {
            "eval_input_scaling": str(exp1_scaling["eval_input_scaling"].iloc[0]),
            **{k: summarise(exp1_scaling, MEASURES)[k] for k in ("rmse_deg", "pcc")},
        }
    m.update(floor_metrics(error_floor, s1["rmse_deg"]))
    m["lower_limb"] = {k: summarise(sensors, MEASURES)[k] for k in ("rmse_deg", "pcc")}
    m["sensor_tost"], m["sensor_tost_by_joint"] = sensor_metrics(sensors, exp1, P)
    m["ablation_no_knee"] = ablation_metrics(exp1, ablation, P.alpha)
    m.update(data_metrics(by_n, by_p, P))
    if len(baselines):
        m["baselines"] = {kind: summarise(g, ("rmse_deg", "pcc")) for kind, g in baselines.groupby("model")}
        m["baselines"]["lstm"] = {k: s1[k] for k in ("rmse_deg", "pcc")}
    if search is not None:
        m["hyperparameters_best"] = dict(best or {})
        m["search"] = {
            "n_settings": int(len(search)),
            "best_val_rmse_deg": float(search["val_rmse_deg"].min()),
            # where each trial ran (``cluster``) is not a result: a cluster run's metrics equal a local run's
            "settings": search.drop(columns=["cluster"], errors="ignore").to_dict("records"),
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
    m["default_model"] = default_model_metrics(model_meta)
    mlp = baselines[baselines["model"] == "mlp"] if len(baselines) and "model" in baselines else None
    m["convergence"] = convergence_metrics(
        {
            "exp1": (exp1, ("repeat",)),
            "exp1_validation_variant": (exp1_variant, ("repeat",)),
            "exp2": (sensors, ("repeat",)),
            "exp3": _exp3_models(by_n, by_p),
            "exp4": (ablation, ("repeat",)),
            "baselines_mlp": (mlp, ("repeat",)),
            "exp7_real_mocap": (real, ("collection", "fold")),
        }
    )
    return _plain(m)
