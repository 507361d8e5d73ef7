"""The chapter end to end on the miniature cohort: roles, frame table, no leakage, both arms, metrics, figures."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis import chapters, params
from analysis.chapters import ChapterResult
from analysis.vision import chapter, study
from analysis.vision.labels import MANUAL, MODE, SUBJECT, TRANSITION
from analysis.vision.study import (
    MANUAL_TRANSITION,
    MODELS,
    ROLE,
    build_frame_table,
    check_roles_against_labels,
    resolve_roles,
    train_and_evaluate,
    training_mask,
)


def test_roles_follow_the_chapter_5_rule_and_explicit_choices():
    assert resolve_roles(["T03", "T01", "T02"]) == {"T01": "train", "T02": "test", "T03": "new_building"}
    roles = resolve_roles(["T01", "T02", "T03", "T04"], test_subject="T01", new_building_subject="T02")
    assert roles == {"T01": "test", "T02": "new_building", "T03": "train", "T04": "train"}
    with pytest.raises(ValueError, match="not a terrain subject"):
        resolve_roles(["T01", "T02", "T03"], test_subject="T09")
    with pytest.raises(ValueError, match=">= 3"):
        resolve_roles(["T01", "T02"])


def test_a_labels_file_that_clustered_the_test_subject_is_refused(mini_cohort):
    cycles = mini_cohort["cycles"].copy()
    roles = resolve_roles(cycles["subject"].unique())
    check_roles_against_labels(roles, cycles)
    cycles.loc[cycles["subject"] == "A3", "split"] = "train"
    with pytest.raises(ValueError, match="'A3'.*role 'test'"):
        check_roles_against_labels(roles, cycles)


@pytest.fixture(scope="module")
def frame_table(mini_cohort):
    roles = resolve_roles(mini_cohort["index"]["subject"])
    return build_frame_table(
        mini_cohort["index"],
        mini_cohort["cycles"],
        interim_root=mini_cohort["interim_root"],
        video_root=mini_cohort["video_root"],
        roles=roles,
        rate_hz=5.0,
        transition_window_s=2.0,
    )


def test_frame_table_tags_cycles_manual_labels_and_transitions(frame_table):
    frames, folders = frame_table
    assert set(folders) == {f"{s}/route/1" for s in ("A1", "A2", "A3", "A4")}
    assert frames.groupby(SUBJECT).size().between(145, 152).all()  # 30 s at 5 Hz
    assert dict(frames.groupby(SUBJECT)[ROLE].first()) == {
        "A1": "train",
        "A2": "train",
        "A3": "test",
        "A4": "new_building",
    }
    a1 = frames[frames[SUBJECT] == "A1"]
    # cycles run 0.5 .. 29.5 s: frames before the first cycle have no label
    assert (a1.loc[a1["time_s"] < 0.5, MODE] == "").all() and (
        a1.loc[a1["time_s"].between(0.6, 9.4), MODE] == "flat"
    ).all()
    assert set(a1[MANUAL]) == {"flat", "stair_ascent", "stair_descent"}
    # transition frames lie in the 2 s before each change of the cycle label / manual label
    t_tr = a1.loc[a1[MANUAL_TRANSITION], "time_s"].to_numpy()
    assert np.all(((t_tr >= 8.0) & (t_tr < 10.0)) | ((t_tr >= 14.0) & (t_tr < 16.0)) | ((t_tr >= 22.0) & (t_tr < 24.0)))
    assert a1[TRANSITION].sum() > 0


def test_training_frames_never_include_test_or_new_building_subjects(frame_table):
    frames, _ = frame_table
    mask = training_mask(frames)
    chosen = frames[mask]
    assert set(chosen[SUBJECT]) == {"A1", "A2"}
    assert not chosen[TRANSITION].any() and (chosen[MODE] != "").all()
    assert mask.sum() == ((frames[ROLE] == "train") & (frames[MODE] != "") & ~frames[TRANSITION]).sum()


def _params(**over):
    base = {
        "image_size": 32,
        "n_seeds": 2,
        "head_epochs": 20,
        "head_learning_rate": 0.01,
        "filter_frames": 3,
        "max_lead_s": 4.0,
        "max_lag_s": 2.0,
        "batch_size": 64,
        "num_threads": 1,
    }
    return params.validate_section("vision", {**base, **over}, profile="smoke")


@pytest.fixture(scope="module")
def results(mini_cohort, tmp_path_factory):
    """The chapter's :func:`~analysis.vision.chapter.run` on the mini cohort, the features every head saw, the cache."""
    seen = []
    real_fit = study.fit_head

    def spy(features, labels, **kw):
        seen.append(np.asarray(features).copy())
        return real_fit(features, labels, **kw)

    mp = pytest.MonkeyPatch()
    mp.setattr(study, "fit_head", spy)
    cache = tmp_path_factory.mktemp("features")
    try:
        res = chapter.run(
            _params(source="mini", transition_window_s=2.0),
            interim_root=mini_cohort["interim_root"],
            labels_path=mini_cohort["labels_path"],
            video_root=mini_cohort["video_root"],
            cache_dir=cache,
        )
    finally:
        mp.undo()
    return res, seen, cache


def test_fitted_heads_see_exactly_the_training_frames(results, frame_table):
    res, seen, cache = results
    frames, _ = frame_table
    pd.testing.assert_frame_equal(res.frames, frames)  # run() builds the same frame table from the files
    mask = training_mask(frames)
    assert len(seen) == 2 * len(MODELS)
    for feats in seen:
        assert feats.shape[0] == mask.sum()
    # the features a head saw are the training rows of a cached feature matrix, never a test/new-building row
    cached = [np.load(p) for p in sorted(cache.glob("*.npy"))]
    assert len(cached) == 3  # pretrained once, random init once per seed
    eval_rows = frames[ROLE].isin(["test", "new_building"]).to_numpy()
    for feats in seen:
        source = next(c for c in cached if np.array_equal(c[mask], feats))
        held_out = {r.tobytes() for r in source[eval_rows]}
        assert not any(r.tobytes() in held_out for r in feats)


def test_study_learns_the_colours_and_vision_leads(results):
    res = results[0]
    m = res.metrics()
    assert res.classes == ["flat", "stair_ascent", "stair_descent"]
    for model in ("pretrained",):
        assert m["overall_accuracy"][model] > 0.7 and m["steady_state_accuracy"][model] > 0.8
        assert m["new_building_accuracy"][model] > 0.7
        # the camera shows the terrain 1 s ahead: the switch comes before the kinematic change
        assert m["lead_time_s"][model]["mean"] > 0.3
    assert m["n_transitions"] == 3
    assert set(m["overall_accuracy"]) == set(MODELS) and "efficientnet" in m["backbone"]
    assert "ImageNet" in m["weights"]["pretrained"] and "random" in m["weights"]["random_init"]
    assert set(m["statistics"]) >= {"overall_accuracy", "lead_time_mean_s"}
    assert all(r["unit"] == study.COMPARISON_UNIT for r in m["statistics"].values())
    tested = [r for r in m["statistics"].values() if "p_holm" in r]
    assert tested and all(r["family_size"] == len(tested) and r["p_holm"] >= r["p"] for r in tested)
    for model in MODELS:
        lead = m["lead_time_s"][model]
        counts = [lead[k] for k in ("n_measured", "n_clipped", "n_negative", "n_missed")]
        assert sum(counts) == lead["n_seeds"] * m["n_transitions"] and lead["n_seeds"] == 2
        assert lead["window_s"] == {"max_lead_s": 4.0, "max_lag_s": 2.0}
        seeds = res.per_seed[res.per_seed["model"] == model]
        assert lead["n_measured"] == seeds["n_lead_measured"].sum()
        assert lead["mean"] == pytest.approx(seeds["lead_time_mean_s"].mean())
        assert lead["mean_all"] == pytest.approx(seeds["lead_time_mean_all_s"].mean())
        kinds = [t["kind"] for t in lead["per_transition"]]
        measured = [t["lead_s"] for t in lead["per_transition"] if t["kind"] == "measured"]
        assert all(0 <= x < 4.0 + 1e-9 for x in measured)
        assert set(kinds) <= {"measured", "clipped", "negative", "missed"}
    assert len(m["per_seed"]) == 2 * len(MODELS)
    pred = res.predictions
    assert set(pred[ROLE]) == {"test", "new_building"} and {"pred_pretrained", "filtered_random_init"} <= set(pred)
    assert m["data_source"] == "synthetic cohort"


def test_the_result_is_the_chapter_unit_with_its_figures(results):
    import matplotlib.pyplot as plt

    import analysis.vision

    res = results[0]
    assert analysis.vision.run is chapter.run and isinstance(res, ChapterResult)
    assert res.chapter is chapters.chapter("vision") and res.chapter.results_key == "ch6"
    figs = res.figures()
    assert list(figs) == list(chapter.FIGURE_NAMES) and all(hasattr(f, "savefig") for f in figs.values())
    for f in figs.values():
        plt.close(f)
    examples = res.example_frames(2)
    assert set(examples) <= set(res.classes) and all(1 <= len(v) <= 2 for v in examples.values())
    assert all(img.ndim == 3 and img.shape[2] == 3 for v in examples.values() for img, _, _ in v)
    assert list(res.lead_table()["transition"]) == ["a", "b", "c"]
    assert (
        res.accuracy_table().loc["pretrained", "overall accuracy (%)"]
        == 100 * res.metrics()["overall_accuracy"]["pretrained"]
    )
    assert "efficientnet" in res.figure_data_source and res.figure_data_source.startswith("synthetic cohort")
    with pytest.raises(KeyError, match="no figure"):
        res.figure("dendrogram")


def test_a_source_mixing_data_sources_is_refused(mini_cohort, tmp_path):
    import shutil

    interim = tmp_path / "interim"
    shutil.copytree(mini_cohort["interim_root"], interim)
    index = pd.read_csv(interim / "mini" / "index.csv", dtype=str)
    index.loc[0, "data_source"] = "user data"
    index.to_csv(interim / "mini" / "index.csv", index=False)
    with pytest.raises(RuntimeError, match="mixes data sources"):
        chapter.run(_params(source="mini"), interim_root=interim, labels_path=mini_cohort["labels_path"])


def test_same_parameters_give_the_same_metrics_with_or_without_the_cache(frame_table, results):
    frames, folders = frame_table
    again = train_and_evaluate(frames, folders, _params(n_seeds=1), cache_dir=None)  # per-seed: not on n_seeds
    first = results[0].per_seed
    pd.testing.assert_frame_equal(again.per_seed, first[first["seed"] == first["seed"].min()].reset_index(drop=True))


def test_missing_recordings_or_cycle_labels_are_named(mini_cohort, tmp_path):
    roles = resolve_roles(mini_cohort["index"]["subject"])
    kw = dict(
        interim_root=mini_cohort["interim_root"],
        roles=roles,
        rate_hz=5.0,
        transition_window_s=2.0,
    )
    one = mini_cohort["index"].iloc[:1]
    with pytest.raises(FileNotFoundError, match="A1/route/1.*video_root"):
        build_frame_table(one, mini_cohort["cycles"], video_root=tmp_path, **kw)
    no_a1 = mini_cohort["cycles"][mini_cohort["cycles"]["subject"] != "A1"]
    with pytest.raises(ValueError, match="no cycle of trial A1/route/1"):
        build_frame_table(one, no_a1, video_root=mini_cohort["video_root"], **kw)


def test_fine_tuning_path_runs_on_training_frames_only(frame_table, monkeypatch):
    frames, folders = frame_table
    seen = []
    real = study.fine_tune

    def spy(backbone, head, images, labels, **kw):
        seen.append(len(images))
        return real(backbone, head, images, labels, **kw)

    monkeypatch.setattr(study, "fine_tune", spy)
    res = train_and_evaluate(
        frames, folders, _params(n_seeds=1, finetune_epochs=1, finetune_batch_size=64, head_epochs=5), cache_dir=None
    )
    assert seen == [int(training_mask(frames).sum())] * len(MODELS)
    assert res.per_seed["overall_accuracy"].between(0, 1).all() and len(res.per_seed) == len(MODELS)
