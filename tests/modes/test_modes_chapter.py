"""The chapter end to end on a tiny cohort with three distinct terrains."""

from __future__ import annotations

import json

import numpy as np
import pytest

from analysis import chapters, params
from analysis.atomic import write_json_atomic
from analysis.chapters import ChapterResult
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
    return chapter.run(P, interim_root=interim)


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
    m = result.metrics()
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
    again = chapter.run(result.params, interim_root=tiny_cohort[0])
    np.testing.assert_array_equal(again.clusters, result.clusters)
    assert again.metrics()["silhouette"] == result.metrics()["silhouette"]


def test_the_result_is_the_chapter_unit(result):
    import analysis.modes

    assert analysis.modes.run is chapter.run and isinstance(result, ChapterResult)
    assert result.chapter is chapters.chapter("modes") and result.chapter.results_key == "ch5"
    assert result.metrics_data_source == "synthetic cohort"  # no public mocap in this run


def test_figures_are_named_as_the_files_of_figures_ch5(result):
    import matplotlib.pyplot as plt

    names = result.figure_names()
    # mocap_source is null here: no public-mocap figure; pattern_ks (3, 4) and the chosen K give two dendrograms
    assert names == [
        "k_criteria",
        "dendrogram_k3",
        "dendrogram_k4",
        "mode_patterns",
        "confusion_external",
        "timeline_test",
        "timeline_new_building",
    ]
    figs = result.figures()
    assert list(figs) == names and all(hasattr(f, "savefig") for f in figs.values())
    assert result.figure_data_source("k_criteria") == "synthetic cohort"
    assert result.figure_data_source("public_mocap_clusters") == "real public mocap"
    with pytest.raises(KeyError, match="public_mocap_clusters"):
        result.figure("public_mocap_clusters")
    for f in figs.values():
        plt.close(f)


def test_extra_clusters_describe_the_clusters_beyond_the_dominant_modes(result):
    extra = result.extra_clusters(4)
    assert len(extra) == 1 and extra["name"].iloc[0] not in L.MODE_NAMES
    assert extra["n_cycles"].iloc[0] == int((result.scan.labels_["hac"][4] == extra["cluster"].iloc[0]).sum())
    assert result.extra_clusters(9).empty  # K outside the scan


def test_the_mocap_module_takes_its_segmenter_and_does_not_import_the_chapter():
    import ast
    import inspect

    from analysis.modes import mocap

    tree = ast.parse(inspect.getsource(mocap))
    imported = {(n.module or "") for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)} | {
        a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names
    }
    assert not any(m.endswith("chapter") for m in imported), imported
    assert list(inspect.signature(mocap.cluster_public_mocap).parameters)[:2] == ["params", "segmenter"]


def _tiny_params(**over):
    return params.validate_section(
        "modes",
        {
            "source": "tiny_terrain",
            "k_max": 5,
            "n_external": 60,
            "dtw": False,
            "mocap_source": None,
            "label_map": {"flat_corridor": "flat", "stair_ascent": "stair_ascent", "stair_descent": "stair_descent"},
            **over,
        },
        profile="smoke",
    )


@pytest.fixture(scope="module")
def result5(five_subject_cohort):
    """Three training subjects, and an external sample (60) smaller than the training cycles."""
    return chapter.run(_tiny_params(), interim_root=five_subject_cohort[0])


def test_per_cycle_statistics_are_labelled_descriptive(result):
    m = result.metrics()
    for k in ("3", "4"):
        for f, r in m["anova"][k].items():
            assert r["use"] == "descriptive" and r["unit"].startswith("cycles (clusters formed on these features")
            assert all(row["use"] == "descriptive" and row["unit"] == r["unit"] for row in m["tukey"][k][f])
            assert {"F", "p", "eta2", "n"} <= set(r)  # the existing fields stay


def test_per_subject_anova_is_skipped_with_two_training_subjects(result):
    r = result.metrics()["anova_per_subject"]["3"]["peak_flexion_deg"]
    assert "fewer than 3 subjects" in r["skipped"] and r["unit"] == "subjects (mean over cycles per cluster)"
    assert set(r["subjects"]) <= {"T01", "T02"}


def test_per_subject_anova_runs_over_the_training_subjects_only(result5):
    assert [s for s, r in result5.roles.items() if r == "train"] == ["T01", "T02", "T03"]
    m = result5.metrics()
    for k in ("3", "4"):
        res = m["anova_per_subject"][k]
        assert set(res) == set(m["anova"][k])
        for r in res.values():
            if "skipped" in r:
                assert r["subjects"] != ["T01", "T02", "T03"]  # skipped only when a subject lacks a cluster
                continue
            assert r["subjects"] == ["T01", "T02", "T03"] and r["n_subjects"] == 3
            assert (
                r["unit"] == "subjects (mean over cycles per cluster)" and r["family"] == f"ch5.anova_per_subject.k{k}"
            )
            assert r["dof_within"] == (len(m["cluster_sizes"][k]) - 1) * 2
            assert {"p", "p_holm", "significant_holm", "post_hoc"} <= set(r)
    assert "skipped" not in m["anova_per_subject"]["3"]["stance_flexion_deg"]


def test_every_cluster_is_named_even_when_the_external_sample_misses_it(result5):
    assert result5.external["n_sample"] == 60 < int(result5.train.sum())
    for k, names in result5.names.items():
        assert sorted(names) == sorted(set(result5.scan.labels_["hac"][k].tolist()))
    assert len(result5.label_table()) == len(result5.cycles)


def test_diagnostics_in_the_metrics_add_up(result5):
    m = result5.metrics()
    ext = m["error_analysis"]["external"]
    assert sum(r["n"] for r in ext["by_terrain"].values()) == m["external_accuracy"]["n_sample"]
    wrong = sum(r["n_wrong"] for r in ext["by_position"].values())
    assert wrong == round((1 - m["external_accuracy"]["overall"]) * m["external_accuracy"]["n_sample"])
    for c, r in ext["by_position"].items():
        assert r["n"] == m["external_accuracy"]["n_per_class"][c] and r["n_wrong_boundary"] <= r["n_boundary"]
    test = m["error_analysis"]["test"]
    assert sum(r["n"] for r in test["by_position"].values()) == m["knn_test_accuracy"]["n"]
    assert set(m["error_analysis"]) == {"external", "test", "new_building"}
    fs = m["feature_spread"]
    assert set(fs) == set(m["anova"]["3"]) and all(r["n_subjects"] == 5 for r in fs.values())
    assert all(r["between_subject_sd"] >= 0 and r["within_subject_sd"] > 0 for r in fs.values())
    for k, table in m["terrain_by_cluster"].items():
        assert sorted(sum(t.values()) for t in table.values()) == sorted(m["cluster_sizes"][k])
        assert set(table) == set(m["cluster_names"][k].values())
