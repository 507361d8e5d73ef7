"""The notebook's result sentences are built from the metrics (no run result is typed into prose)."""

from __future__ import annotations

import copy
import re

import pytest

from analysis.modes import report as R


@pytest.fixture(scope="module")
def metrics(five_subject_cohort):
    from analysis.modes import chapter
    from tests.modes.test_modes_chapter import _tiny_params

    return chapter.run(_tiny_params(), interim_root=five_subject_cohort[0]).metrics()


def test_summary_states_the_metrics_values(metrics):
    s = R.results_summary(metrics)
    acc = metrics["external_accuracy"]
    assert f"{100 * acc['overall']:.0f} % of {acc['n']} cycles" in s
    assert f"K = {metrics['chosen_k']}." in s and f"{metrics['n_cycles']} cycles" in s
    knn = metrics["knn_test_accuracy"]
    assert f"unseen test subject: {100 * knn['overall']:.0f} % of {knn['n']}" in s
    changed = copy.deepcopy(metrics)
    changed["external_accuracy"]["overall"] = 0.123
    assert "12 % of" in R.results_summary(changed)  # the sentence follows the metrics


def test_error_sentence_counts_the_disagreements(metrics):
    ext = metrics["error_analysis"]["external"]["by_position"]
    s = R.error_sentence(metrics, "external")
    wrong = {c: r for c, r in ext.items() if r["n_wrong"]}
    if not wrong:
        assert s == "Every cycle carries the name of its manual label."
    for c, r in wrong.items():
        assert f"{R.CLASS_NAMES[c]}: {r['n_wrong']} of {r['n']} cycles" in s
        assert (
            f"{r['n_wrong_boundary']} of these {r['n_wrong']} sit at a change of terrain, where {r['n_boundary']}" in s
        )
    none = copy.deepcopy(metrics)
    for r in none["error_analysis"]["external"]["by_position"].values():
        r["n_wrong"] = 0
    assert R.error_sentence(none) == "Every cycle carries the name of its manual label."
    assert R.error_sentence(metrics, "elsewhere") == "No cycles of 'elsewhere'."


def test_error_sentence_names_the_terrains_of_a_class_with_several():
    ea = {
        "external": {
            "by_position": {"flat": {"n": 5, "n_wrong": 2, "n_boundary": 2, "n_wrong_boundary": 2}},
            "by_terrain": {
                "landing": {"manual_label": "flat", "n": 2, "n_wrong": 2, "predicted": {"stair_ascent": 2}},
                "flat_corridor": {"manual_label": "flat", "n": 3, "n_wrong": 0, "predicted": {"flat": 3}},
            },
        }
    }
    s = R.error_sentence({"error_analysis": ea})
    assert "2 in 'stair_ascent'" in s and "landing 2 of 2" in s and "flat_corridor 0 of 3" in s


def test_anova_and_spread_sentences(metrics):
    s = R.anova_sentence(metrics, 3)
    assert "T01, T02, T03" in s and "Holm" in s
    for r in metrics["anova_per_subject"]["3"].values():
        if "skipped" not in r:
            assert f"F({r['dof_between']}, {r['dof_within']}) = {r['F']:.1f}" in s
    assert R.anova_sentence(metrics, 9) == "**K = 9**: outside the scanned K values."
    sp = R.spread_sentence(metrics)
    assert sp.startswith("Across the 5 subjects") and sp.count("ratio") == len(metrics["feature_spread"])
    r = metrics["feature_spread"]["rom_deg"]
    assert f"(ratio {r['ratio']:.2f})" in sp


def test_knn_extra_cluster_and_mocap_sentences(metrics):
    s = R.knn_sentence(metrics, "test")
    assert s.startswith("KNN on the unseen test subject")
    extra = R.extra_cluster_sentence(metrics, 4)
    for name, terr in metrics["terrain_by_cluster"]["4"].items():
        if name.startswith("mode_"):
            assert f"'{name}' holds {sum(terr.values())} training cycles" in extra
    assert "no terrain table" in R.extra_cluster_sentence(metrics, 2)
    assert R.mocap_sentence(metrics) == "No public mocap in this run."


def test_sentences_take_numbers_only_from_the_metrics(metrics):
    """Every number in the summary is a value (or a rounded value, count or K) found in the metrics."""
    text = R.results_summary(metrics) + R.error_sentence(metrics) + R.spread_sentence(metrics)
    flat = []

    def walk(x):
        if isinstance(x, dict):
            for v in x.values():
                walk(v)
        elif isinstance(x, list):
            for v in x:
                walk(v)
        elif isinstance(x, int | float) and not isinstance(x, bool):
            flat.append(float(x))

    walk(metrics)
    for tok in re.findall(r"\d+(?:\.\d+)?", text):
        v = float(tok)
        assert any(
            abs(v - x) < 0.051 or abs(v - 100 * x) < 0.51 or abs(v - x) / max(abs(x), 1e-9) < 0.05 for x in flat
        ) or v in (0, 1, 2, 3, 4, 5), tok
