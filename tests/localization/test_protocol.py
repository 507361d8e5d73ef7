"""The protocol: folds within subject and map, no test-trial window in training, reading the ingested course."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.io.course import read_course_index
from analysis.io.errors import DataFormatError
from analysis.localization.data import load_course, read_design
from analysis.localization.protocol import (
    evaluate_labels,
    instantaneous_predictions,
    make_folds,
    prepare_trial,
    run_cnn,
    trial_folds,
    trial_table,
)


def test_leave_one_trial_out_tests_each_trial_once_and_never_trains_on_it():
    keys = [f"S1/t{i}" for i in range(5)]
    folds = trial_folds(keys, scheme="loto")
    assert sorted(k for _, test in folds for k in test) == keys
    for train, test in folds:
        assert len(test) == 1 and not set(train) & set(test) and sorted(train + test) == keys


def test_group_kfold_partitions_the_trials():
    keys = [f"S1/t{i}" for i in range(7)]
    folds = trial_folds(keys, scheme="group_kfold", n_folds=3, seed=1)
    tests = [k for _, test in folds for k in test]
    assert len(folds) == 3 and sorted(tests) == keys
    assert all(not set(tr) & set(te) for tr, te in folds)
    assert trial_folds(keys, scheme="group_kfold", n_folds=3, seed=1) == folds  # seeded
    assert len(trial_folds(keys[:2], scheme="group_kfold", n_folds=5)) == 2  # at most one fold per trial
    with pytest.raises(ValueError, match="at least 2 trials"):
        trial_folds(keys[:1])
    with pytest.raises(ValueError, match="n_folds"):
        trial_folds(keys, scheme="group_kfold")


@pytest.fixture
def prepared(course_writer, course_ingest, tmp_path):
    design = [
        {"subject_id": s, "speed": sp, "map_laps": m, "trial": k, "duration_s": 2.0}
        for s in ("S01", "S02")
        for m in (1, 8)
        for sp in ("fast", "comfortable")
        for k in (1, 2)
    ]
    course = course_writer(tmp_path, design)
    return [prepare_trial(r, window=5) for r in load_course(course_ingest(course))]


def test_folds_stay_within_subject_and_map(prepared):
    folds = make_folds(prepared, scheme="loto")
    meta = {p.key: (p.rec.subject, p.rec.map) for p in prepared}
    assert len(folds) == len(prepared)  # 2 subjects x 2 maps x 4 trials, LOTO
    for f in folds:
        assert {meta[k] for k in (*f.train, *f.test)} == {(f.subject, f.map)}
        assert len(f.train) == 3  # both speeds of the same subject and map train
        assert {k.split("_")[1] for k in f.train} == {"fast", "comfortable"}


class SpyClassifier:
    """Records what it was trained on; predicts the first training label."""

    fitted: list = []

    def fit(self, windows, labels):
        SpyClassifier.fitted.append(windows.copy())
        self.label = labels[0]
        return self

    def predict(self, windows):
        return np.full(len(windows), self.label)


def test_no_test_trial_window_is_in_its_training_set(prepared):
    # mark every trial's windows uniquely (x offset per trial) so a leaked window would be recognisable
    for i, p in enumerate(prepared):
        p.windows = p.windows + np.float32(1000 * (i + 1))
    folds = make_folds(prepared)
    SpyClassifier.fitted = []
    preds = run_cnn(prepared, folds, lambda i: SpyClassifier(), train_stride=2)
    assert set(preds) == {p.key for p in prepared}
    by_key = {p.key: p for p in prepared}
    for f, train in zip(folds, SpyClassifier.fitted, strict=True):
        trial_of_window = np.round(train[:, 0, 0] / 1000).astype(int) - 1
        train_keys = {prepared[i].key for i in np.unique(trial_of_window)}
        assert train_keys == set(f.train) and not train_keys & set(f.test)
        assert len(train) == sum(len(by_key[k].windows[::2]) for k in f.train)


def test_bag_and_csv_give_the_same_recordings(tiny_course, course_ingest, tmp_path):
    a = load_course(course_ingest(tiny_course, tmp_path / "bag", source="bag"))
    b = load_course(course_ingest(tiny_course, tmp_path / "csv", source="csv"))
    assert [r.key for r in a] == [r.key for r in b] and len(a) == 4
    for ra, rb in zip(a, b, strict=True):
        pd.testing.assert_frame_equal(ra.estimate, rb.estimate, check_exact=False)
        pd.testing.assert_frame_equal(ra.truth, rb.truth, check_exact=False)
    assert [r.map for r in a] == ["MAP8"] * 4
    assert load_course(tmp_path / "bag", subjects=["S02"])[0].subject == "S02"


def test_measures_of_a_walk_onto_the_stairs(tiny_interim):
    p = prepare_trial(load_course(tiny_interim)[0], window=20)
    # truth walks W -> SA (x = 1.0) -> P (x = 2.12); the estimate lags 0.1 m behind
    assert p.truth_labels[0] == "W" and p.truth_labels[-1] == "P"
    res, m = evaluate_labels(p, p.instantaneous_labels, max_lag_s=1.0, alias={"P": "W"})
    assert res["n_true_transitions"] == 2 and res["n_missed"] == 0 and res["n_spurious"] == 0
    speed = (3.0 - 0.2) / 4.0  # m/s of the fixture's walk
    assert res["temporal_error_s"] == pytest.approx(0.1 / speed, abs=1.5 / 60)
    assert m.matched["type"].tolist() == ["W->SA", "SA->W"]
    assert 90 < res["rca_percent"] < 100
    perfect, _ = evaluate_labels(p, p.truth_labels, max_lag_s=1.0)
    assert perfect["rca_percent"] == 100.0
    table, trans = trial_table([p], {"instantaneous": instantaneous_predictions([p])}, max_lag_s=1.0)
    assert table["rmse_m"].iloc[0] == pytest.approx(0.1, abs=1e-6) and len(trans) == 2


def test_bad_course_folders_are_reported(tiny_course, course_ingest):
    design = pd.read_csv(tiny_course / "trials.csv")
    design.drop(columns=["files"]).to_csv(tiny_course / "trials.csv", index=False)
    with pytest.raises(DataFormatError, match="files"):
        read_design(tiny_course)
    design.assign(speed=["fast", "slow", "fast", "fast"]).to_csv(tiny_course / "trials.csv", index=False)
    with pytest.raises(DataFormatError, match="line 3, column 'speed'"):
        read_design(tiny_course)
    design.to_csv(tiny_course / "trials.csv", index=False)
    (tiny_course / "S01" / "S01_fast_8laps_01.bag").unlink()
    with pytest.raises(FileNotFoundError, match="S01_fast_8laps_01.bag"):
        course_ingest(tiny_course)
    with pytest.raises(FileNotFoundError, match="trials.csv"):
        read_design(tiny_course / "nowhere")


def test_bad_interim_folders_are_reported(tiny_interim):
    with pytest.raises(FileNotFoundError, match="index.csv"):
        load_course(tiny_interim / "nowhere")
    index = pd.read_csv(tiny_interim / "index.csv")
    index.drop(columns=["truth_full_file"]).to_csv(tiny_interim / "index.csv", index=False)
    with pytest.raises(DataFormatError, match="truth_full_file"):
        read_course_index(tiny_interim)
    index.assign(speed=["fast", "fast", "slow", "fast"]).to_csv(tiny_interim / "index.csv", index=False)
    with pytest.raises(DataFormatError, match="line 4, column 'speed'"):
        load_course(tiny_interim)
    index.to_csv(tiny_interim / "index.csv", index=False)
    (tiny_interim / index["truth_file"].iloc[0]).unlink()
    with pytest.raises(FileNotFoundError, match="truth.parquet"):
        load_course(tiny_interim)
