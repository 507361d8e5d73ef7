"""Chapter 4's statistics: held-out subjects as the unit, TOST scope, Holm families, convergence, prose."""

from __future__ import annotations

import types

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from analysis import stats
from analysis.coordination import convergence, metrics, report
from analysis.coordination.experiments import RESULT_COLUMNS
from analysis.coordination.summary import (
    UNIT_INDEPENDENT,
    UNIT_PAIRED,
    activity_tests,
    compare,
    independent_test,
    level_tests,
)

SUBJECTS = {"flat": ["F1", "F2", "F3", "F4"], "stairs": ["S1", "S2", "S3", "S4", "S5"], "champ": ["C1", "C2", "C3"]}


def results(repeats=7, seed=0, shift=None, joints=("knee", "ankle"), subjects=SUBJECTS):
    """A results table like run_repeats': repeat r holds out subjects[r % n] of each group."""
    rng = np.random.default_rng(seed)
    base = {s: rng.normal(5, 1) for g in subjects.values() for s in g}
    rows = []
    for r in range(repeats):
        model = rng.normal(0, 0.2)
        for act, subs in subjects.items():
            s = subs[r % len(subs)]
            for j in joints:
                extra = (shift or {}).get((act, j), 0.0)
                rows.append(
                    {
                        "repeat": r,
                        "activity": act,
                        "subject": s,
                        "joint": j,
                        "rmse_deg": base[s] + model + extra + rng.normal(0, 0.1) + (j == "ankle"),
                        "pcc": 0.9 - 0.01 * base[s] + rng.normal(0, 0.005),
                        "rom_deg": 50.0,
                        "percent_rom_error": 10.0,
                        "n_frames": 100,
                        "best_val_rmse_deg": 5.0,
                        "best_epoch": 10 if r % 2 else 5,
                        "last_epoch": 10,
                        "still_improving": bool(r % 3 == 0),
                    }
                )
    return pd.DataFrame(rows)[list(RESULT_COLUMNS)]


def params(**kw):
    kw.setdefault("validation", "trial")
    kw.setdefault("eval_input_scaling", "per_trial")
    return types.SimpleNamespace(
        alpha=0.05, tost_low_deg=-3.0, tost_high_deg=3.0, data_subjects=[1, 2, 3], data_percent=[50.0, 100.0], **kw
    )


def test_paired_comparisons_average_repeats_per_held_out_subject():
    a = results(seed=1)
    b = a.assign(rmse_deg=a.rmse_deg + np.random.default_rng(3).normal(0.5, 0.3, len(a)))
    r = compare(a, b)["flat"]["knee"]
    # 7 repeats cycle over 4 flat subjects: 4 units, each the mean of its repeats
    fa = a[(a.activity == "flat") & (a.joint == "knee")].groupby("subject")["rmse_deg"].mean()
    fb = b[(b.activity == "flat") & (b.joint == "knee")].groupby("subject")["rmse_deg"].mean()
    expected = stats.paired_ttest(fa.to_numpy(), fb.to_numpy())
    assert r["n"] == 4 and r["n_repeats"] == 7 and r["unit"] == UNIT_PAIRED
    assert r["p"] == pytest.approx(expected["p"]) and r["mean_diff"] == pytest.approx(expected["mean_diff"])
    by_repeat = stats.paired_ttest(
        a.query("activity == 'flat' and joint == 'knee'")["rmse_deg"],
        b.query("activity == 'flat' and joint == 'knee'")["rmse_deg"],
    )
    assert r["dof"] == 3 != by_repeat["dof"]


def test_comparisons_between_activities_are_independent_groups_of_subjects():
    t = results(seed=2)
    r = compare(t[t.activity == "champ"], t[t.activity == "flat"])["champ"]["ankle"]
    c = t.query("activity == 'champ' and joint == 'ankle'").groupby("subject")["rmse_deg"].mean()
    f = t.query("activity == 'flat' and joint == 'ankle'").groupby("subject")["rmse_deg"].mean()
    ref = sps.ttest_ind(c, f, equal_var=True)
    assert r["unit"] == UNIT_INDEPENDENT and (r["n_a"], r["n_b"], r["n"], r["dof"]) == (3, 4, 7, 5)
    assert r["t"] == pytest.approx(ref.statistic) and r["p"] == pytest.approx(ref.pvalue)
    assert r["mean_diff"] == pytest.approx(c.mean() - f.mean())
    assert "skipped" in independent_test([1.0], [2.0, 3.0])
    tost = independent_test(c, f, tost_bounds=(-3.0, 3.0))
    assert tost["test"].startswith("TOST independent") and tost["n"] == 7


def test_activity_family_is_holm_adjusted_per_measure_and_champ_vs_flat_is_its_member():
    t = results(seed=4, shift={("champ", "knee"): 3.0, ("champ", "ankle"): 3.0})
    tests, cvf = metrics.activity_metrics(t)
    for meas in ("rmse_deg", "pcc"):
        recs = [r for joint in tests[meas].values() for r in joint]
        assert len(recs) == 6
        assert all(r["family"] == f"ch4.activity.{meas}" and r["family_size"] == 6 for r in recs)
        assert all(r["p_holm"] >= r["p"] and r["unit"] == UNIT_INDEPENDENT for r in recs)
        assert stats.holm_adjust([r["p"] for r in recs]) == pytest.approx([r["p_holm"] for r in recs])
        for joint, recs in tests[meas].items():
            member = next(r for r in recs if (r["A"], r["B"]) == ("champ", "flat"))
            assert cvf[meas][joint] == {k: v for k, v in member.items() if k not in ("A", "B")}
    assert cvf["rmse_deg"]["knee"]["mean_diff"] > 2
    # one subject per activity: every pair skipped, with its reason, and nothing adjusted
    one = results(repeats=1)
    assert all("skipped" in r and "p_holm" not in r for r in activity_tests(one)["knee"])


def test_sensor_tost_scope_and_families():
    exp1 = results(seed=5)
    sensors = exp1.assign(rmse_deg=exp1.rmse_deg + np.random.default_rng(6).normal(0.1, 0.2, len(exp1)))
    on_mean, by_joint = metrics.sensor_metrics(sensors, exp1, params())
    diss = by_joint["flat"]["ankle"]
    assert diss["scope"] == "dissertation" and diss["family_size"] == 1 and diss["p_holm"] == diss["p"]
    assert diss["unit"] == UNIT_PAIRED and diss["n"] == 4 and {"p_lower", "p_upper", "ci90"} <= set(diss)
    ext = [r for a, j in by_joint.items() for k, r in j.items() if (a, k) != ("flat", "ankle")]
    ext += list(on_mean.values())
    assert len(ext) == 8 and all(r["scope"] == "extension" for r in ext)
    assert all(r["family"] == "ch4.sensor_tost.extension" and r["family_size"] == 8 for r in ext)
    assert all("equivalent_holm" in r for r in ext)
    assert set(on_mean) == {"flat", "stairs", "champ"}


def test_data_trend_and_families():
    rows = []
    for n in (1, 2, 3):
        t = results(seed=7, subjects={"stairs": SUBJECTS["stairs"]})
        noise = 0.05 * np.sin(np.arange(len(t)) * n)
        rows.append(
            t.assign(n_subjects=n, rmse_deg=t.rmse_deg - 0.8 * n + noise, train_subjects=n, train_percent=100.0)
        )
    by_n = pd.concat(rows, ignore_index=True)
    by_p = pd.concat(
        [
            by_n[by_n.n_subjects == 3].assign(percent=100.0),
            by_n[by_n.n_subjects == 3].assign(
                percent=50.0, train_percent=50.0, rmse_deg=lambda d: d.rmse_deg + 0.1 + 0.05 * np.cos(d.index)
            ),
        ],
        ignore_index=True,
    )
    m = metrics.data_metrics(by_n, by_p, params())
    trend = m["data_subjects_trend"]
    assert (trend["n_subjects_most"], trend["n_subjects_fewest"]) == (3, 1)
    assert trend["mean_diff"] == pytest.approx(-1.6, abs=0.1) and trend["n"] == 5 and trend["unit"] == UNIT_PAIRED
    member = m["data_subjects_tests"]["3_vs_1"]["mean"]
    assert trend["p"] == member["p"] and trend["p_holm"] == member["p_holm"] and trend["family_size"] == 2
    tost = m["data_percent_tost"]["50.0_vs_100.0"]["mean"]
    assert tost["scope"] == "extension" and tost["family"] == "ch4.data_percent_tost" and tost["n"] == 5
    p1 = params()
    p1.data_subjects = [1]
    one_level = metrics.data_metrics(by_n[by_n.n_subjects == 1], by_p, p1)
    assert "single number" in one_level["data_subjects_trend"]["skipped"]
    empty = metrics.data_metrics(by_n.iloc[:0], by_p.iloc[:0], params())
    assert set(empty) == {"data_skipped", "data_subjects_trend"} and "skipped" in empty["data_subjects_trend"]
    # one model per (train_subjects, train_percent, repeat): the shared level counts once
    both, keys = metrics._exp3_models(by_n, by_p)
    assert convergence.summarise_convergence(both, model_keys=keys)["n_models"] == 7 * 4


def test_ablation_family():
    exp1 = results(seed=8)
    abl = exp1[exp1.joint == "ankle"].assign(rmse_deg=lambda d: d.rmse_deg - 1.0 + 0.05 * np.sin(d.index))
    out = metrics.ablation_metrics(exp1, abl)
    assert set(out) == {"flat", "stairs", "champ"}
    assert all(v["test"]["family"] == "ch4.ablation_no_knee" and v["test"]["family_size"] == 3 for v in out.values())
    assert out["champ"]["test"]["n"] == 3 and out["champ"]["delta_rmse_deg"] == pytest.approx(1.0, abs=0.05)


def _curve(values, step=100):
    return [{"epoch": i + 1, "step": step * (i + 1), "val_rmse_deg": v} for i, v in enumerate(values)]


@pytest.mark.parametrize(
    "values, expected",
    [
        ([10.0 - 0.2 * i for i in range(15)], False),  # steady descent: the tail is > 2 % better
        ([10.0] * 3 + [6.0] * 12, True),  # plateau
        ([6.0] * 12 + [5.9] * 3, True),  # tail 1.7 % better: < 2 %, converged
        ([6.0] * 12 + [5.85] * 3, False),  # tail 2.5 % better
        ([6.0, 5.0, 4.0, 3.0], None),  # tail of one evaluation: no evidence either way
        ([6.0], None),
        ([], None),
    ],
)
def test_converged_rule(values, expected):
    assert convergence.converged(_curve(values)) is expected
    assert convergence.still_improving(_curve(values)) is (None if expected is None else not expected)


def test_convergence_tail_is_measured_in_steps_not_evaluations():
    # evaluations after 80 % of the steps form the tail: with uneven spacing the tail holds 3 late evaluations
    h = [{"epoch": 1, "step": 10, "val_rmse_deg": 9.0}, {"epoch": 2, "step": 50, "val_rmse_deg": 6.0}]
    h += [{"epoch": e, "step": s, "val_rmse_deg": 5.0} for e, s in [(3, 85), (4, 90), (5, 100)]]
    assert convergence.converged(h) is False  # 6.0 -> 5.0 within the last 20 % of the steps
    h[1]["step"] = 80
    assert convergence.converged(h) is False
    h[1]["val_rmse_deg"] = 5.05
    assert convergence.converged(h) is True  # 1 % better in the tail


def test_old_pair_histories_read_epochs_as_steps():
    assert convergence.val_curve([[5, 4.5]]) == [{"epoch": 5, "step": 5, "val_rmse_deg": 4.5}]
    assert convergence.converged([[e, 5.0] for e in range(1, 16)]) is True


def test_default_model_and_experiment_convergence():
    meta = {"history": [[5, 7.0], [10, 6.0], [15, 5.0]], "best_epoch": 15, "best_val_rmse_deg": 5.0}
    d = metrics.default_model_metrics(meta)
    assert d["val_curve"] == [{"epoch": e, "step": e, "val_rmse_deg": v} for e, v in meta["history"]]
    assert d["still_improving"] is None and d["converged"] is None and d["last_epoch"] == 15  # too short to judge
    long = {"history": [[e, 5.0] for e in range(1, 16)], "best_epoch": 1}
    assert metrics.default_model_metrics(long)["converged"] is True
    assert metrics.default_model_metrics({"best_epoch": 1})["val_curve"] == []
    t = results(repeats=6)
    c = metrics.convergence_metrics({"exp1": (t, ("repeat",)), "none": (None, ("repeat",))})
    assert set(c) == {"exp1"}
    assert {k: c["exp1"][k] for k in ("n_models", "n_still_improving", "best_epoch_is_last", "n_undetermined")} == {
        "n_models": 6,
        "n_still_improving": 2,
        "best_epoch_is_last": 3,
        "n_undetermined": 0,
    }
    linear = t.assign(best_epoch=np.nan, last_epoch=np.nan, still_improving=None)
    assert metrics.convergence_metrics({"linear": (linear, ("repeat",))}) == {}


def _chapter(exp1, **kw):
    P = params(**kw)
    return metrics.chapter_metrics(
        P,
        exp1=exp1,
        exp1_variant=None,
        sensors=exp1.assign(rmse_deg=exp1.rmse_deg + 0.1 * np.sin(np.arange(len(exp1)))),
        ablation=exp1[exp1.joint == "ankle"].assign(rmse_deg=lambda d: d.rmse_deg - 0.5 + 0.1 * np.cos(d.index)),
        by_n=pd.DataFrame(),
        by_p=pd.DataFrame(),
        baselines=pd.DataFrame(),
        search=None,
        best=None,
        real=None,
        real_info=None,
        model_meta={"best_epoch": 2, "history": [[1, 5.0], [2, 4.0]]},
        data_source="synthetic cohort",
    )


def test_chapter_metrics_with_one_subject_per_activity_skip_every_test_with_a_reason():
    """The smoke situation: two repeats, one held-out subject each (stairs) -> no test, a reason."""
    subs = {"flat": ["F1"], "stairs": ["S1"], "champ": ["C1"]}
    m = _chapter(results(repeats=2, subjects=subs))
    assert m["n_test_subjects"] == {"flat": 1, "stairs": 1, "champ": 1}
    assert all(set(v) == {"skipped"} for a in m["sensor_tost_by_joint"].values() for v in a.values())
    assert all(set(v) == {"skipped"} for v in m["sensor_tost"].values())
    assert all(set(v["test"]) == {"skipped"} for v in m["ablation_no_knee"].values())
    assert all("skipped" in r for j in m["activity_tests"]["rmse_deg"].values() for r in j)
    assert set(m["data_subjects_trend"]) == {"skipped"}
    assert m["default_model"]["converged"] is None and m["convergence"]["exp1"]["n_models"] == 2  # too short to judge


def test_every_test_in_the_metrics_states_its_unit_and_n():
    m = _chapter(results(seed=9))

    def tests(node, path=""):
        if isinstance(node, dict):
            if "p" in node and "test" in node:
                yield path, node
            for k, v in node.items():
                yield from tests(v, f"{path}.{k}")
        elif isinstance(node, list):
            for i, v in enumerate(node):
                yield from tests(v, f"{path}[{i}]")

    found = list(tests(m))
    assert len(found) > 20
    for path, r in found:
        assert r["unit"] in (UNIT_PAIRED, UNIT_INDEPENDENT), path
        assert isinstance(r["n"], int) and r["n"] >= 2, path
        assert "p_holm" in r and "family" in r, path


def test_stats_tables_carry_the_unit():
    m = _chapter(results(seed=10))
    tables = report.stats_tables(m)
    assert set(tables) == {"activity_tests", "sensor_tost", "data_tests", "knee_ablation"}
    for name, t in tables.items():
        assert "unit" in t.columns, name
        tested = t[t["p"].notna()] if "p" in t else t.iloc[:0]
        assert tested["unit"].notna().all(), name
    s = tables["sensor_tost"]
    assert s.loc[(s.activity == "flat") & (s.joint == "ankle"), "scope"].tolist() == ["dissertation"]
    assert (s["scope"] == "extension").sum() == 8


def test_prose_comes_from_the_metrics():
    m = _chapter(results(seed=11))
    text = report.sensor_tost_markdown(m, -3.0, 3.0)
    r = m["sensor_tost_by_joint"]["flat"]["ankle"]
    assert f"{r['mean_diff']:.2f} deg" in text and "flat ground, ankle" in text and "8 extension TOSTs" in text
    conv = report.convergence_markdown(m)
    assert "2 times" in conv and "2 of 7 models" not in conv and "undertrain" not in conv.lower()
    c = m["convergence"]["exp1"]
    assert f"{c['n_converged']} of 7 models converged ({c['n_still_improving']} still improving)" in conv
    trend = {
        "p": 0.0004,
        "p_holm": 0.0008,
        "mean_diff": -1.25,
        "n": 5,
        "unit": UNIT_PAIRED,
        "family_size": 2,
        "n_subjects_most": 3,
        "n_subjects_fewest": 1,
    }
    assert "1.25 deg lower" in report.data_trend_markdown({"data_subjects_trend": trend})
    assert "not tested" in report.data_trend_markdown({"data_subjects_trend": {"skipped": "why"}})
    T = dict(epochs=10, eval_every=5, batch_size=512, train_stride=4, learning_rate=0.003, lr_schedule="constant")
    P = types.SimpleNamespace(
        training=types.SimpleNamespace(stop_when_converged=False, **T), default_model_epochs=20, validation="trial"
    )
    design = report.run_design_markdown(P, m)
    assert "7 repeats" in design and "flat 4" in design and "champ 3" in design and "10 epochs" in design
    P.training = types.SimpleNamespace(
        **{**T, "lr_schedule": "plateau"}, stop_when_converged=True, min_epochs=4, lr_factor=0.5, lr_patience=2
    )
    P.validation = "subject"
    design = report.run_design_markdown(P, m)
    assert "until converged (at least 4 epochs, at most 10 epochs" in design and "separate subject" in design
    assert "multiplied by 0.5 after 2 evaluations" in design


def test_level_tests_keep_their_keys():
    lv = pd.DataFrame(
        {
            "repeat": [0, 1] * 2,
            "subject": ["A", "B"] * 2,
            "percent": [50.0, 50.0, 100.0, 100.0],
            "joint": "mean",
            "rmse_deg": [5.0, 5.5, 4.9, 5.1],
        }
    )
    assert set(level_tests(lv, "percent", 100.0, tost_bounds=(-3, 3))) == {"50.0_vs_100.0"}


def test_subjects_held_out_on_both_sides_are_recorded():
    t = results(seed=12, subjects={"flat": ["A", "B", "C"], "champ": ["A", "D", "E"]})
    r = compare(t[t.activity == "champ"], t[t.activity == "flat"])["champ"]["knee"]
    assert r["subjects_in_both"] == ["A"]
    clean = compare(*(results(seed=12)[lambda d, a=a: d.activity == a] for a in ("champ", "flat")))
    assert "subjects_in_both" not in clean["champ"]["knee"]


def test_convergence_table_has_one_row_per_experiment():
    m = _chapter(results(seed=13))
    t = report.convergence_table(m)
    assert list(t.index) == [report.EXPERIMENTS["exp1"], report.EXPERIMENTS["exp2"], report.EXPERIMENTS["exp4"]]
    assert "criterion" not in t.columns and t.loc[report.EXPERIMENTS["exp1"], "n_models"] == 7


def test_notebook_prose_states_no_run_result_and_shows_the_units():
    """Notebook 04: results reach prose through report.* only; Bandai is not split by subject; no 'undertrained'."""
    import re

    import nbformat

    from analysis.chapters import chapter as chapter_row
    from analysis.paths import PROJECT_ROOT

    nb = nbformat.read(PROJECT_ROOT / chapter_row("coordination").notebook, as_version=4)
    prose = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    doc = (PROJECT_ROOT / "docs" / "coordination.md").read_text()
    inputs = ("±3°", "+/-3 deg", "within 7 deg")  # the TOST bound (a parameter) and the dissertation's finding
    for text in (prose, doc):
        assert "single actor" not in text and "undertrain" not in text.lower()
        for allowed in inputs:
            text = text.replace(allowed, "")
        assert not re.search(r"\b\d+(\.\d+)?\s*(deg|degrees|°)", text)
    assert "three professional actors" in prose and "not leave-subject-out" in prose
    for fn in ("convergence_markdown", "sensor_tost_markdown", "data_trend_markdown", "run_design_markdown"):
        assert f"display(Markdown(report.{fn}(" in code, fn
