"""Naming clusters, accuracy, the KNN split and the kinematic analysis."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.modes import labels as L
from analysis.modes.evaluation import (
    FEATURES,
    accuracy_report,
    confusion_matrix,
    cycle_features,
    external_sample,
    kinematic_anova,
    match_clusters,
    split_knn,
)


def test_label_matching_is_the_best_one_to_one_assignment():
    # cluster 2 holds most flat cycles, cluster 0 a few flat and all ascent: greedy majority would name both 'flat'
    clusters = [0, 0, 0, 0, 1, 1, 2, 2, 2, 2, 2]
    manual = [
        "flat",
        "stair_ascent",
        "stair_ascent",
        "stair_ascent",
        "stair_descent",
        "stair_descent",
        "flat",
        "flat",
        "flat",
        "flat",
        "stair_ascent",
    ]
    assert match_clusters(clusters, manual) == {0: "stair_ascent", 1: "stair_descent", 2: "flat"}


def test_extra_clusters_get_their_own_mode_names():
    clusters = [0, 0, 1, 1, 2, 2, 3, 3]
    manual = ["flat", "flat", "flat", "stair_ascent", "stair_ascent", "stair_ascent", "stair_descent", "flat"]
    names = match_clusters(clusters, manual)
    assert sorted(names.values()) == sorted([*L.MODE_NAMES, "mode_1"]) and names[1] == "mode_1"
    # a cluster sharing nothing with the class left to it is not named after it
    assert match_clusters([0, 0, 1], ["flat", "flat", "flat"]) == {0: "flat", 1: "mode_1"}


def test_confusion_and_accuracy():
    actual = ["flat", "flat", "flat", "stair_ascent", "stair_descent", "stair_descent"]
    pred = ["flat", "flat", "stair_descent", "stair_ascent", "stair_descent", "mode_3"]
    cm = confusion_matrix(actual, pred)
    assert cm.index.tolist() == list(L.MODE_NAMES) and cm.columns.tolist() == [*L.MODE_NAMES, "mode_3"]
    assert cm.loc["flat", "flat"] == 2 and cm.loc["flat", "stair_descent"] == 1 and cm.to_numpy().sum() == 6
    r = accuracy_report(actual, pred)
    assert r["overall"] == pytest.approx(4 / 6)
    assert r["per_class"] == pytest.approx({"flat": 2 / 3, "stair_ascent": 1.0, "stair_descent": 0.5})
    with pytest.raises(ValueError):
        accuracy_report([], [])


def test_external_sample_is_seeded_and_without_replacement():
    a = external_sample(1000, 300, 5)
    assert len(a) == 300 == len(set(a)) and np.array_equal(a, external_sample(1000, 300, 5))
    assert not np.array_equal(a, external_sample(1000, 300, 6))


def test_knn_never_sees_the_unseen_subject():
    rng = np.random.default_rng(0)
    X = np.vstack([rng.normal(0, 1, (30, 5)), rng.normal(8, 1, (30, 5)), rng.normal(8, 1, (10, 5))])
    subjects = np.array(["A"] * 30 + ["B"] * 30 + ["C"] * 10)
    clusters = np.r_[np.zeros(30), np.ones(30), -np.ones(10)].astype(int)
    roles = {"A": "train", "B": "train", "C": "test"}
    out, knn = split_knn(X, clusters, subjects, roles, n_neighbors=3)
    assert knn.n_samples_fit_ == 60  # only the training subjects' cycles
    np.testing.assert_array_equal(out[:60], clusters[:60])
    assert (out[60:] == 1).all()
    # what the test subject's rows hold cannot change the predictions: they are never used for fitting
    out2, _ = split_knn(X, np.r_[clusters[:60], np.full(10, 0)], subjects, roles, n_neighbors=3)
    np.testing.assert_array_equal(out, out2)
    with pytest.raises(ValueError, match=">= 0"):
        split_knn(X, np.r_[clusters[:59], -1, clusters[60:]], subjects, roles)


def test_cycle_features_and_anova_separate_distinct_groups():
    pct = np.linspace(0, 1, 101)
    rng = np.random.default_rng(1)
    low = 10 + 50 * np.exp(-(((pct - 0.7) / 0.1) ** 2))
    high = 20 + 80 * np.exp(-(((pct - 0.5) / 0.1) ** 2))
    cycles = np.vstack([low + rng.normal(0, 1, (20, 101)), high + rng.normal(0, 1, (20, 101))])
    f = cycle_features(cycles)
    assert list(f.columns) == list(FEATURES)
    assert f["peak_flexion_deg"][:20].mean() == pytest.approx(60, abs=3)
    assert f["peak_timing_pct"][20:].median() == pytest.approx(50, abs=2)
    anova, tukey = kinematic_anova(f, ["flat"] * 20 + ["stair_ascent"] * 20)
    assert anova["peak_flexion_deg"]["p"] < 1e-10 and anova["peak_flexion_deg"]["n_groups"] == 2
    assert isinstance(tukey["rom_deg"], list) and tukey["rom_deg"][0]["p_adj"] < 1e-6
    with pytest.raises(ValueError, match="stance window"):
        cycle_features(cycles, stance_window_pct=(30.2, 30.4))


def test_features_of_a_hand_made_cycle():
    c = np.zeros(101)
    c[40] = 70.0
    c[0:10] = 5.0
    f = cycle_features(c[None, :], stance_window_pct=(0, 9)).iloc[0]
    assert (f["peak_flexion_deg"], f["peak_timing_pct"], f["rom_deg"], f["stance_flexion_deg"]) == (70, 40, 70, 5)
    assert isinstance(f, pd.Series)
