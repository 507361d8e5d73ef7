"""The chapter end to end on a tiny cohort with three distinct terrains."""

from __future__ import annotations

import json

import numpy as np
import pytest

from analysis import params
from analysis.atomic import write_json_atomic
from analysis.modes import chapter
from analysis.modes import labels as L
from analysis.reporting import jsonable


@pytest.fixture(scope="module")
def result(tiny_cohort):
    interim, _ = tiny_cohort
    P = params.validate_section(
        "modes",
        {
            "source": "tiny_terrain",
            "k_max": 5,
            "n_external": 60,
            "dtw_max_cycles": 30,
            "mocap_source": None,
            "label_map": {"flat_corridor": "flat", "stair_ascent": "stair_ascent", "stair_descent": "stair_descent"},
        },
        profile="smoke",
    )
    return chapter.run_modes(P, interim_root=interim)


def test_roles_and_splits_keep_the_unseen_subjects_out_of_the_clustering(result):
    assert result.roles == {"T01": "train", "T02": "train", "T03": "test", "T04": "new_building"}
    subjects = result.cycles.table[L.SUBJECT].to_numpy()
    assert set(subjects[result.train]) == {"T01", "T02"}
    assert result.scan.n_ == int(result.train.sum())


def test_three_terrains_give_three_modes_matching_the_manual_labels(result):
    assert result.chosen_k == 3
    assert sorted(result.names[3].values()) == sorted(L.MODE_NAMES)
    assert result.external["overall"] >= 0.9  # transition strides between sections carry mixed terrain
    assert result.knn["test"]["overall"] > 0.9 and result.knn["new_building"]["overall"] > 0.9
    seg = result.segmentation
    assert seg["stride_hit_rate"] > 0.9 and seg["peak_phase_pct_iqr"] < 5


def test_label_table_and_patterns_follow_the_contract(result, tmp_path):
    a, b = chapter.write_outputs(
        result, labels_path=tmp_path / "labels.parquet", patterns_path=tmp_path / "modes.parquet"
    )
    labels = L.read_cycle_labels(a)
    assert len(labels) == len(result.cycles)
    assert set(labels[L.SPLIT]) == set(L.SPLITS)
    assert labels.groupby([L.SUBJECT, L.TRIAL])[L.CYCLE].apply(lambda c: list(c) == list(range(len(c)))).all()
    assert labels.groupby([L.SUBJECT, L.TRIAL])[L.START_S].is_monotonic_increasing.all()
    assert (labels[L.CLUSTER] < result.chosen_k).all()
    patterns = L.read_mode_patterns(b)
    assert set(patterns[L.MODE]) == set(labels[L.MODE])


def test_metrics_hold_what_the_issue_asks_and_serialise(result, tmp_path):
    m = chapter.chapter_metrics(result)
    for key in (
        "n_cycles",
        "r_ratio",
        "silhouette",
        "chosen_k",
        "external_accuracy",
        "confusion_matrix",
        "knn_test_accuracy",
        "anova",
        "tukey",
        "segmentation_match",
        "real_mocap_ari",
    ):
        assert key in m
    assert set(m["r_ratio"]) == {"hac", "kmedoids"} and set(m["r_ratio"]["hac"]) == {"2", "3", "4", "5"}
    assert m["dtw"]["n_cycles"] == 30 and m["dtw"]["k"] == 3
    assert np.sum(m["confusion_matrix"]["counts"]) == m["external_accuracy"]["n_sample"]
    write_json_atomic(tmp_path / "m.json", jsonable(m))
    assert json.loads((tmp_path / "m.json").read_text())["chosen_k"] == 3


def test_same_parameters_same_result(result, tiny_cohort):
    again = chapter.run_modes(result.params, interim_root=tiny_cohort[0])
    np.testing.assert_array_equal(again.clusters, result.clusters)
    assert chapter.chapter_metrics(again)["silhouette"] == chapter.chapter_metrics(result)["silhouette"]
