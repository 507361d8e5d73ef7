"""Experiments, baselines, summaries and the chapter's metrics on a tiny in-memory cohort."""

from __future__ import annotations

import types

import numpy as np
import pandas as pd
import pytest

from analysis.coordination import chapter, realmocap, search
from analysis.coordination.baselines import fit_linear
from analysis.coordination.experiments import RESULT_COLUMNS, Cohort, evaluate, restrict_training, run_repeats
from analysis.coordination.model import INPUT_SETS
from analysis.coordination.splits import Part, subject_split
from analysis.coordination.summary import compare, level_tests
from analysis.io.constants import JOINTS, kinematics_columns

TRAIN = dict(
    window=4, hidden_size=4, num_layers=1, learning_rate=1e-2, batch_size=256, epochs=1, eval_every=1, train_stride=2
)


def kin(n, seed, speed=1.0):
    rng = np.random.default_rng(seed)
    t = np.arange(n) / 60
    phase = rng.uniform(0, 2 * np.pi, size=len(JOINTS) * 3)
    amp = rng.uniform(5, 30, size=len(JOINTS) * 3)
    data = amp * np.sin(2 * np.pi * speed * t[:, None] + phase) + rng.normal(0, 0.5, (n, len(JOINTS) * 3))
    return pd.DataFrame(data, index=pd.Index(t, name="time_s"), columns=kinematics_columns(JOINTS))


def tiny_cohort(per_group=3, n=240):
    rows, frames = [], []
    for g, act in (("flat", "corridor_walking"), ("stairs", "stairs"), ("champ", "champ_ttest")):
        for i in range(per_group):
            rows.append({"subject": f"{g}{i}", "activity": act, "trial": "1", "group": g})
            frames.append(kin(n, len(frames), speed=1.0 + 0.1 * i))
    return Cohort(pd.DataFrame(rows), frames, "synthetic cohort")


@pytest.fixture(scope="module")
def cohort():
    return tiny_cohort()


def test_run_repeats_table(cohort):
    res, kept = run_repeats(cohort, repeats=2, training=TRAIN, keep_predictions=True)
    assert list(res.columns) == list(RESULT_COLUMNS)
    assert len(res) == 2 * 3 * 2 and set(res.activity) == {"flat", "stairs", "champ"}
    assert res[["rmse_deg", "rom_deg", "percent_rom_error"]].notna().all().all()
    assert set(kept) == {0, 1} and kept[0]["split"].test_subjects != kept[1]["split"].test_subjects
    # predictions are for held-out subjects only, at the window's last frame
    part = kept[0]["split"].test[0]
    pred = kept[0]["predictions"][0]
    assert cohort.index.at[part.row, "subject"] in kept[0]["split"].test_subjects
    assert pred.index[0] == cohort.part(part).index[TRAIN["window"] - 1]


def test_restrict_training_percent_and_subjects(cohort):
    split = subject_split(cohort.index, repeat=0)
    half = restrict_training(split, cohort, percent=50)
    assert [len(cohort.part(p)) for p in half.train] == [120] * len(split.train)
    one = restrict_training(split, cohort, n_subjects=1, seed=0)
    assert len({cohort.index.at[p.row, "subject"] for p in one.train}) == 1
    with pytest.raises(ValueError, match="training subjects"):
        restrict_training(split, cohort, n_subjects=99)


def test_linear_baseline_recovers_a_linear_map():
    frames = [kin(400, s) for s in range(3)]
    for df in frames:  # targets: a fixed linear function of two inputs at the same frame
        df[("jRightKnee", "Sagittal")] = 0.5 * df[("jLeftKnee", "Sagittal")] - 0.2 * df[("jLeftHip", "Frontal")]
        df[("jRightAnkle", "Sagittal")] = df[("jLeftAnkle", "Sagittal")] + 3.0
    # normalise all trials to the same extremes so that per-trial scaling keeps the map linear
    c = Cohort(
        pd.DataFrame({"subject": ["a", "b", "c"], "activity": "stairs", "trial": "1", "group": "stairs"}),
        frames,
        "synthetic cohort",
    )
    art, net = fit_linear(frames[:2], input_channels=INPUT_SETS["full_body"], window=3)
    table, _ = evaluate(art, c, [Part(2)], net=net, eval_input_scaling="training")
    assert table["pcc"].min() > 0.95


def test_summaries_skip_tests_without_pairs():
    t = pd.DataFrame({"repeat": [0], "activity": ["flat"], "joint": ["knee"], "rmse_deg": [4.0]})
    assert "skipped" in compare(t, t)["flat"]["knee"]
    lv = pd.DataFrame({"repeat": [0, 1, 0, 1], "n": [1, 1, 3, 3], "joint": "mean", "rmse_deg": [6.0, 6.5, 5.0, 5.2]})
    r = level_tests(lv, "n", 1)["3_vs_1"]["mean"]
    assert r["test"] == "paired t-test" and r["mean_diff"] == pytest.approx(-1.15)


def test_chapter_metrics_have_the_contract_keys(cohort):
    P = types.SimpleNamespace(
        repeats=2,
        seed=1,
        val_fraction=0.3,
        eval_input_scaling="per_trial",
        progress=False,
        training=types.SimpleNamespace(model_dump=lambda: TRAIN),
        tost_low_deg=-3.0,
        tost_high_deg=3.0,
        alpha=0.05,
        data_subjects=[1],
        data_percent=[50.0, 100.0],
        baselines=["linear"],
        mlp_hidden=[4],
    )
    exp1, _ = chapter.experiment_activity(cohort, P)
    sensors = chapter.experiment_sensors(cohort, P)
    ablation = chapter.experiment_ablation(cohort, P)
    assert set(ablation.joint) == {"ankle"}
    by_n, by_p = chapter.experiment_data(cohort, P)
    assert set(by_n.activity) == {"stairs"} and set(by_p.percent) == {50.0, 100.0}
    base = chapter.experiment_baselines(cohort, P)
    m = chapter.chapter_metrics(
        P,
        exp1=exp1,
        exp1_subject=None,
        sensors=sensors,
        ablation=ablation,
        by_n=by_n,
        by_p=by_p,
        baselines=base,
        search=None,
        best=None,
        real=None,
        real_info=None,
        model_meta={"best_epoch": 1},
        data_source="synthetic cohort",
    )
    for key in ("rmse_deg", "pcc", "rom_deg", "percent_rom_error"):
        assert set(m[key]) == {"flat", "stairs", "champ"} and set(m[key]["flat"]) == {"knee", "ankle"}
    assert {"p_lower", "p_upper", "ci90", "equivalent"} <= set(m["sensor_tost"]["flat"])
    assert set(m["data_subjects"]) == {"1"} and set(m["data_percent"]) == {"50", "100"}
    assert "delta_rmse_deg" in m["ablation_no_knee"]["champ"]
    assert set(m["baselines"]) == {"linear", "lstm"}
    P.data_subjects = [5]
    with pytest.raises(ValueError, match="stairs subjects"):
        chapter.experiment_data(cohort, P)


def test_real_mocap_channels_exclude_targets_and_incomplete_joints():
    a, b = kin(100, 0), kin(100, 1)
    b[("jLeftWrist", "Sagittal")] = np.nan
    inputs, targets = realmocap.available_channels([a, b])
    joints = {j for j, _ in inputs}
    assert "jRightKnee" not in joints and "jRightAnkle" not in joints and "jLeftWrist" not in joints
    assert targets == [("jRightKnee", "Sagittal"), ("jRightAnkle", "Sagittal")]


def test_real_mocap_folds_leave_groups_out():
    frames = [kin(200, s) for s in range(4)]
    idx = pd.DataFrame(
        {
            "subject": "x",
            "activity": ["walk", "walk", "run", "run"],
            "trial": list("abcd"),
            "style": ["s1", "s2", "s1", "s2"],
        }
    )
    idx["group"] = idx["activity"]
    idx["fold_group"] = idx["style"]
    c = Cohort(idx, frames, "real public mocap")
    table, info = realmocap.run_collection(c, n_folds=2, training=TRAIN)
    assert info["n_folds"] == 2 and set(table.fold) == {0, 1}
    assert set(table.test_groups) == {"s1", "s2"}


def test_search_space_and_best_setting():
    space = search.tune_space({"window": [5, 10], "learning_rate": [1e-4, 1e-2], "batch_size": [64]}, "window")
    assert space["window"] == {"grid_search": [5, 10]}
    res = pd.DataFrame(
        {
            "window": [10, 5],
            "learning_rate": [0.003, 0.01],
            "val_rmse_deg": [4.0, 5.0],
            "test_rmse_deg": [4.2, 5.1],
            "seconds": [1.0, 1.0],
        }
    )
    best = search.best_setting(res, {"window": 20, "epochs": 7}, {"train_stride": 8})
    assert best == {"window": 10, "epochs": 7, "train_stride": 8, "learning_rate": 0.003}


def test_data_experiment_is_skipped_with_a_single_stairs_subject():
    c = tiny_cohort(per_group=1)
    P = types.SimpleNamespace(
        repeats=1,
        seed=0,
        val_fraction=0.3,
        eval_input_scaling="per_trial",
        progress=False,
        training=types.SimpleNamespace(model_dump=lambda: TRAIN),
        data_subjects=[1],
        data_percent=[100.0],
    )
    by_n, by_p = chapter.experiment_data(c, P)
    assert by_n.empty and by_p.empty and "n_subjects" in by_n.columns and "percent" in by_p.columns
