"""The per-cycle (descriptive) and per-subject (inferential) cluster statistics, and the diagnostics."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis import stats
from analysis.modes.diagnostics import error_breakdown, feature_spread, terrain_boundary, terrain_counts_by_cluster
from analysis.modes.evaluation import DESCRIPTIVE_LABEL, PER_SUBJECT_LABEL, kinematic_anova, per_subject_anova


def _cohort(n_subjects=4, per_cell=6, effect=3.0, subject_sd=2.0, seed=0):
    """Features of ``n_subjects`` subjects x clusters a/b/c; cluster c is ``effect`` higher; subjects offset."""
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n_subjects):
        offset = rng.normal(0, subject_sd)
        for c in ("a", "b", "c"):
            for _ in range(per_cell):
                rows.append({"subject": f"S{i}", "cluster": c, "x": offset + effect * (c == "c") + rng.normal()})
    return pd.DataFrame(rows)


def test_per_cycle_results_are_labelled_descriptive():
    d = _cohort()
    anova, tukey = kinematic_anova(d[["x"]], d["cluster"])
    assert {k: anova["x"][k] for k in ("use", "unit")} == DESCRIPTIVE_LABEL
    assert anova["x"]["unit"].startswith("cycles") and anova["x"]["n"] == len(d)
    assert len(tukey["x"]) == 3 and all({k: r[k] for k in ("use", "unit")} == DESCRIPTIVE_LABEL for r in tukey["x"])


def test_per_subject_anova_tests_subject_means_not_cycles():
    d = _cohort()
    r = per_subject_anova(d[["x"]], d["cluster"], d["subject"], family="toy")["x"]
    means = stats.subject_means(d, "x", ["cluster"], "subject")
    expected = stats.rm_anova(means, dv="x", within="cluster", subject="subject")
    assert r["F"] == pytest.approx(expected["F"]) and r["p"] == pytest.approx(expected["p"])
    assert r["n_subjects"] == 4 and r["dof_within"] == 2 * 3  # (levels - 1)(subjects - 1), not the cycles
    assert r["unit"] == PER_SUBJECT_LABEL["unit"] and r["use"] == "inferential"
    assert r["subjects"] == ["S0", "S1", "S2", "S3"]
    assert r["family"] == "toy" and r["family_size"] == 1 and r["p_holm"] == pytest.approx(r["p"])
    post = pd.DataFrame(r["post_hoc"])
    assert set(zip(post["A"], post["B"], strict=True)) == {("a", "b"), ("a", "c"), ("b", "c")}
    assert (post["p_adj"] >= post["p_unc"]).all() and r["post_hoc_adjust"] == "holm"
    assert r["cluster_means"]["c"] - r["cluster_means"]["a"] == pytest.approx(
        means[means.cluster == "c"].x.mean() - means[means.cluster == "a"].x.mean()
    )


def test_per_subject_anova_holm_adjusts_over_the_features():
    d = _cohort()
    rng = np.random.default_rng(3)
    feats = pd.DataFrame({"x": d["x"], "noise": rng.normal(size=len(d))})
    res = per_subject_anova(feats, d["cluster"], d["subject"])
    adj = stats.holm_adjust([res["x"]["p"], res["noise"]["p"]])
    assert [res["x"]["p_holm"], res["noise"]["p_holm"]] == pytest.approx(adj)
    assert res["x"]["family_size"] == 2


def test_per_subject_anova_keeps_only_subjects_with_every_cluster_and_skips_with_a_reason():
    d = _cohort(n_subjects=4)
    d = d[~((d.subject == "S3") & (d.cluster == "b"))]  # S3 lacks cluster b
    r = per_subject_anova(d[["x"]], d["cluster"], d["subject"])["x"]
    assert r["subjects"] == ["S0", "S1", "S2"] and r["n_subjects"] == 3
    d2 = d[d.subject.isin(["S0", "S3"])]
    skipped = per_subject_anova(d2[["x"]], d2["cluster"], d2["subject"])["x"]
    assert "fewer than 3 subjects" in skipped["skipped"] and skipped["subjects"] == ["S0"]
    assert skipped["unit"] == PER_SUBJECT_LABEL["unit"] and "p_holm" not in skipped
    one = per_subject_anova(d[["x"]], ["a"] * len(d), d["subject"])["x"]
    assert "fewer than 2 clusters" in one["skipped"]


def test_terrain_boundary_marks_both_sides_of_a_change_within_each_trial():
    tab = pd.DataFrame(
        {
            "subject": ["A"] * 5 + ["B"] * 2,
            "trial": ["1"] * 5 + ["1"] * 2,
            "start_s": [4.0, 0.0, 1.0, 2.0, 3.0, 0.0, 1.0],  # out of time order on purpose
            "terrain": ["flat", "flat", "flat", "up", "flat", "up", "up"],
        }
    )
    # in time order A: flat flat up flat flat -> the cycles around 'up' and 'up' itself; B never changes
    assert terrain_boundary(tab).tolist() == [False, False, True, True, True, False, False]


def test_error_breakdown_is_a_per_terrain_confusion_with_positions():
    terrain = ["landing", "door", "corridor", "corridor", "up", "up", "up"]
    manual = ["flat", "flat", "flat", "flat", "up", "up", "up"]
    predicted = ["up", "flat", "flat", "mode_3", "up", "flat", "up"]
    boundary = [True, True, False, False, True, True, False]
    r = error_breakdown(terrain, manual, predicted, boundary)
    assert r["by_terrain"]["corridor"] == {
        "manual_label": "flat",
        "n": 2,
        "n_wrong": 1,
        "predicted": {"flat": 1, "mode_3": 1},
    }
    assert r["by_terrain"]["landing"]["predicted"] == {"up": 1}
    assert r["by_position"]["flat"] == {"n": 4, "n_wrong": 2, "n_boundary": 2, "n_wrong_boundary": 1}
    assert r["by_position"]["up"] == {"n": 3, "n_wrong": 1, "n_boundary": 2, "n_wrong_boundary": 1}
    assert sum(t["n"] for t in r["by_terrain"].values()) == 7


def test_feature_spread_separates_subject_offsets_from_cycle_noise():
    spread_sd, noise_sd = 5.0, 1.0
    rng = np.random.default_rng(0)
    subjects = np.repeat([f"S{i}" for i in range(40)], 30)
    offsets = dict(zip(np.unique(subjects), rng.normal(0, spread_sd, 40), strict=True))
    x = np.array([offsets[s] for s in subjects]) + rng.normal(0, noise_sd, subjects.size)
    # a second class with a large mean shift: pooled within classes, it must not inflate either SD
    classes = np.tile(["flat", "up"], subjects.size // 2)
    x = x + 50 * (classes == "up")
    r = feature_spread(pd.DataFrame({"x": x}), subjects, classes)["x"]
    assert r["between_subject_sd"] == pytest.approx(spread_sd, rel=0.25)
    assert r["within_subject_sd"] == pytest.approx(noise_sd, rel=0.1)
    assert r["ratio"] == pytest.approx(r["between_subject_sd"] / r["within_subject_sd"])
    assert r["n_subjects"] == 40 and set(r["per_class"]) == {"flat", "up"}
    single = feature_spread(pd.DataFrame({"x": [1.0, 2.0]}), ["A", "A"], ["flat", "flat"])["x"]
    assert np.isnan(single["between_subject_sd"]) and np.isnan(single["ratio"]) and single["within_subject_sd"] > 0


def test_terrain_counts_by_cluster_use_the_cluster_names():
    out = terrain_counts_by_cluster({0: "flat", 1: "stair_ascent"}, [1, 0, 0, 1], ["up", "corridor", "up", "up"])
    assert out == {"flat": {"corridor": 1, "up": 1}, "stair_ascent": {"up": 2}}
