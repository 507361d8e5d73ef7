"""What notebook 04 shows of the metrics: the statistics tables (each with its ``unit``) and the sentences.

Results reach the notebook's prose only through these functions, which read ``result.metrics()``
(:func:`~analysis.coordination.metrics.chapter_metrics`); the notebook displays them with
``display(Markdown(...))``. No number here is typed: every one comes from the metrics or the parameters.

Examples
--------
>>> m = {"default_model": {"val_curve": [{"epoch": 5, "step": 50, "val_rmse_deg": 6.0},
...                                      {"epoch": 10, "step": 100, "val_rmse_deg": 5.0}],
...                        "best_epoch": 10, "last_epoch": 10, "converged": False, "stopped": "max_epochs"},
...      "convergence": {"exp1": {"n_models": 3, "n_converged": 1, "n_still_improving": 2, "n_undetermined": 0,
...                               "best_epoch_is_last": 3}}}
>>> print(convergence_markdown(m).splitlines()[0])  # doctest: +ELLIPSIS
The default model was evaluated on its validation data 2 times ... it had not converged...
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import TYPE_CHECKING, Any

import pandas as pd

from .convergence import CRITERION

if TYPE_CHECKING:
    from .params import CoordinationParams

__all__ = [
    "TEST_FIELDS",
    "convergence_markdown",
    "convergence_table",
    "floor_markdown",
    "floor_table",
    "data_trend_markdown",
    "run_design_markdown",
    "sensor_tost_markdown",
    "stats_tables",
    "test_rows",
]

#: Columns of a statistics table, in order (those no row has are left out).
TEST_FIELDS: tuple[str, ...] = (
    "test",
    "scope",
    "mean_diff",
    "t",
    "dof",
    "p",
    "p_lower",
    "p_upper",
    "ci90",
    "equivalent",
    "d_z",
    "d_s",
    "p_holm",
    "significant_holm",
    "equivalent_holm",
    "family",
    "family_size",
    "n",
    "unit",
    "skipped",
)

#: The convergence entries, in the chapter's order, with what they are.
EXPERIMENTS: dict[str, str] = {
    "exp1": "experiment 1 (by activity)",
    "exp1_validation_variant": "experiment 1 with the other validation set",
    "exp2": "experiment 2 (lower-limb inputs)",
    "exp3": "experiment 3 (amount of data)",
    "exp4": "experiment 4 (knee among the inputs)",
    "baselines_mlp": "the fully connected baseline",
    "exp7_real_mocap": "experiment 7 (real public mocap)",
}


def test_rows(rows: Iterable[tuple[Mapping[str, Any], Mapping[str, Any]]]) -> pd.DataFrame:
    """A statistics table: per ``(labels, test dict)`` the labels and the :data:`TEST_FIELDS` present.

    Examples
    --------
    >>> t = test_rows([({"activity": "flat"}, {"test": "TOST paired", "p": 0.01, "unit": "u"}),
    ...                ({"activity": "champ"}, {"skipped": "1 subject"})])
    >>> list(t.columns), t["unit"].tolist()
    (['activity', 'test', 'p', 'unit', 'skipped'], ['u', None])
    """
    recs = [{**dict(lab), **{f: r.get(f) for f in TEST_FIELDS}} for lab, r in rows]
    table = pd.DataFrame(recs)
    if table.empty:
        return pd.DataFrame(columns=["unit"])
    keep = [c for c in table.columns if c not in TEST_FIELDS or table[c].notna().any() or c == "unit"]
    return table[keep].astype(object).where(table[keep].notna(), None)


def stats_tables(m: Mapping[str, Any]) -> dict[str, pd.DataFrame]:
    """The statistics tables of notebook 04 from the metrics: ``activity_tests``, ``sensor_tost``,
    ``data_tests`` and ``knee_ablation``, one row per test with its ``unit`` (and Holm family)."""
    act = test_rows(
        ({"measure": meas, "joint": joint, "A": r.get("A"), "B": r.get("B")}, r)
        for meas, by_joint in m.get("activity_tests", {}).items()
        for joint, recs in by_joint.items()
        for r in recs
    )
    sensor = test_rows(
        [
            *(
                ({"activity": a, "joint": j}, r)
                for a, joints in m.get("sensor_tost_by_joint", {}).items()
                for j, r in joints.items()
            ),
            *(({"activity": a, "joint": "mean of knee and ankle"}, r) for a, r in m.get("sensor_tost", {}).items()),
        ]
    )
    data = test_rows(
        [
            *(({"comparison": f"{k} subjects"}, v["mean"]) for k, v in m.get("data_subjects_tests", {}).items()),
            *(({"comparison": f"{k} percent"}, v["mean"]) for k, v in m.get("data_percent_tost", {}).items()),
        ]
    )
    knee = test_rows(
        ({"activity": a, "delta_rmse_deg": r["delta_rmse_deg"]}, r["test"])
        for a, r in m.get("ablation_no_knee", {}).items()
    )
    return {"activity_tests": act, "sensor_tost": sensor, "data_tests": data, "knee_ablation": knee}


def _n(count: Any, word: str, plural: str | None = None) -> str:
    """``1 epoch``, ``2 epochs``.

    Examples
    --------
    >>> _n(1, "epoch"), _n(3, "time"), _n(2, "is", "are")
    ('1 epoch', '3 times', '2 are')
    """
    return f"{count} {word if count == 1 else (plural or word + 's')}"


def convergence_table(m: Mapping[str, Any]) -> pd.DataFrame:
    """``convergence.<experiment>`` as a table (one row per experiment; the rule is in the prose)."""
    rows = {
        EXPERIMENTS.get(k, k): {f: v for f, v in c.items() if f != "criterion"}
        for k, c in m.get("convergence", {}).items()
    }
    return pd.DataFrame.from_dict(rows, orient="index")


def _p(r: Mapping[str, Any], key: str = "p") -> str:
    return f"{r[key]:.3g}"


def sensor_tost_markdown(m: Mapping[str, Any], low: float, high: float) -> str:
    """The dissertation's TOST (flat ground, ankle) in words, and how many extension TOSTs were equivalent."""
    by_joint = m.get("sensor_tost_by_joint", {})
    r = by_joint.get("flat", {}).get("ankle")
    bounds = f"[{low:g}, {high:g}] deg"
    if r is None:
        head = "The dissertation's test (flat ground, ankle) was not run: no flat-ground ankle results."
    elif "skipped" in r:
        head = f"The dissertation's test (flat ground, ankle) was skipped: {r['skipped']}."
    else:
        verdict = "equivalent" if r["equivalent"] else "not shown equivalent"
        lo, hi = r["ci90"]
        head = (
            f"The dissertation's test (flat ground, ankle; lower limb - full body, bounds {bounds}): {verdict} "
            f"(mean difference {r['mean_diff']:.2f} deg, {r['ci_level']:.0%} CI [{lo:.2f}, {hi:.2f}] deg, "
            f"p = {_p(r)}; n = {r['n']} {r['unit']})."
        )
    ext = [
        v
        for v in [*(x for a in by_joint.values() for x in a.values()), *m.get("sensor_tost", {}).values()]
        if v.get("scope") == "extension" and "p_holm" in v
    ]
    if not ext:
        return head + " No extension TOST could be run."
    n_eq = sum(bool(v["equivalent_holm"]) for v in ext)
    return (
        head + f" Of the {len(ext)} extension TOSTs (the other activities and joints, and the knee-and-ankle "
        f"means; the same bound, which the dissertation set for the flat-ground ankle only), {n_eq} "
        f"{'is' if n_eq == 1 else 'are'} equivalent after Holm's adjustment over that family."
    )


def data_trend_markdown(m: Mapping[str, Any]) -> str:
    """``data_subjects_trend`` in words (the dissertation: error decreased with more subjects, p < 0.001)."""
    r = m.get("data_subjects_trend")
    if r is None or "skipped" in r:
        why = r["skipped"] if r else "not computed"
        return f"The more-subjects trend was not tested ({why})."
    direction = "lower" if r["mean_diff"] < 0 else "higher"
    return (
        f"With {r['n_subjects_most']} training subjects the stairs RMSE (mean of knee and ankle) was "
        f"{abs(r['mean_diff']):.2f} deg {direction} than with {r['n_subjects_fewest']} "
        f"(paired t-test over n = {r['n']} {r['unit']}: p = {_p(r)}, Holm-adjusted over the "
        f"{r['family_size']} comparisons with the fewest subjects p = {_p(r, 'p_holm')})."
    )


def convergence_markdown(m: Mapping[str, Any]) -> str:
    """What the validation curves show (``default_model`` and ``convergence.<experiment>``)."""
    d = m.get("default_model", {})
    curve = d.get("val_curve", [])
    parts = []
    if curve:
        state = {True: "it had converged", False: "it had not converged", None: "convergence cannot be judged"}[
            d.get("converged")
        ]
        why = {"converged": "training stopped on that rule", "max_epochs": "training stopped at its epoch cap"}.get(
            str(d.get("stopped")), "training ran its epochs"
        )
        parts.append(
            f"The default model was evaluated on its validation data {_n(len(curve), 'time')} (epochs "
            f"{curve[0]['epoch']} to {curve[-1]['epoch']}, {curve[-1].get('step', curve[-1]['epoch'])} optimiser "
            f"steps); its best evaluation was at epoch {d.get('best_epoch')}. By the rule used here ({CRITERION}) "
            f"{state}; {why}."
        )
    else:
        parts.append("The default model has no validation history.")
    conv = m.get("convergence", {})
    rows = []
    total = done = 0
    for key, what in EXPERIMENTS.items():
        c = conv.get(key)
        if not c:
            continue
        total, done = total + c["n_models"], done + c.get("n_converged", 0)
        und = f", {c['n_undetermined']} too short to judge" if c.get("n_undetermined") else ""
        rows.append(
            f"- {what}: {c.get('n_converged', 0)} of {c['n_models']} models converged "
            f"({c['n_still_improving']} still improving{und})"
        )
    if rows:
        parts.append(f"Over the repeated models, {done} of {total} converged:\n\n" + "\n".join(rows))
    return "\n\n".join(parts)


def floor_table(m: Mapping[str, Any], order: Iterable[str]) -> pd.DataFrame:
    """Per activity and joint: the model's RMSE (mean and SD over repeats) beside the two error floors.

    Examples
    --------
    >>> m = {"rmse_deg": {"flat": {"knee": {"mean": 8.0, "std": 1.0}}},
    ...      "error_floor_deg": {"flat": {"knee": 3.0}}, "error_floor_unseen_subject_deg": {"flat": {"knee": 3.5}}}
    >>> floor_table(m, ["flat"]).iloc[0].tolist()
    [8.0, 1.0, 3.0, 3.5, 4.5]
    """
    rows = []
    floor, unseen = m.get("error_floor_deg", {}), m.get("error_floor_unseen_subject_deg", {})
    for act in order:
        for joint, r in m.get("rmse_deg", {}).get(act, {}).items():
            if act not in floor or joint not in floor[act]:
                continue
            rows.append(
                {
                    "activity": act,
                    "joint": joint,
                    "model_rmse_deg": r["mean"],
                    "model_rmse_sd": r["std"],
                    "floor_within_trial_deg": floor[act][joint],
                    "floor_unseen_subject_deg": unseen[act][joint],
                    "above_floor_deg": r["mean"] - unseen[act][joint],
                }
            )
    return pd.DataFrame(rows).set_index(["activity", "joint"]) if rows else pd.DataFrame()


def floor_markdown(m: Mapping[str, Any]) -> str:
    """The model's error against the generator's floor, in words (or that real data have none)."""
    floor = m.get("error_floor_deg", {})
    if "none" in floor:
        return f"No error floor: {floor['none']}."
    above = m.get("above_floor_deg", {})
    if not above:
        return "No activity has both a model error and a floor."
    items = [(a, j, v) for a, js in above.items() for j, v in js.items()]
    lo, hi = min(items, key=lambda x: x[2]), max(items, key=lambda x: x[2])
    return (
        f"The model's RMSE lies between {lo[2]:.2f} deg ({lo[0]} {lo[1]}) and {hi[2]:.2f} deg ({hi[0]} {hi[1]}) "
        "above the unseen-subject floor: that part is not noise the data impose on every predictor but what "
        "the training, the amount of data or the method leave."
    )


def run_design_markdown(P: CoordinationParams, m: Mapping[str, Any]) -> str:
    """This run's design as the statistics see it: repeats, held-out subjects per activity, training budget."""
    n_sub = m.get("n_test_subjects", {})
    subj = ", ".join(f"{a} {n}" for a, n in n_sub.items())
    T = P.training
    if T.stop_when_converged:
        budget = (
            f"training until converged (at least {_n(T.min_epochs, 'epoch')}, at most {_n(T.epochs, 'epoch')}; "
            f"the default model at most {_n(P.default_model_epochs, 'epoch')})"
        )
    else:
        budget = f"{_n(T.epochs, 'epoch')} (the default model: {_n(P.default_model_epochs, 'epoch')})"
    schedule = (
        f", the learning rate multiplied by {T.lr_factor:g} after {_n(T.lr_patience, 'evaluation')} without a new best"
        if T.lr_schedule == "plateau"
        else ""
    )
    return (
        f"This run: {_n(m.get('n_repeats'), 'repeat')} per configuration, which held out {subj} distinct subjects "
        f"(the tests' n: repeats are averaged per held-out subject first); validation on a "
        f"{'separate subject' if P.validation == 'subject' else 'trial of the held-out subject'}; {budget}, "
        f"validation every {_n(T.eval_every, 'epoch')}, batches of {T.batch_size} windows at learning rate "
        f"{T.learning_rate:g}{schedule}, a stride of {T.train_stride} between training windows. "
        "With few subjects the tests have little power: 'not significant' and 'not shown equivalent' mostly "
        "reflect n."
    )
