"""The course's ingest (analysis.io.course) and the chapter's loader: exact, portable, byte-stable; the entry point."""

from __future__ import annotations

import hashlib
import json

import pandas as pd
import pytest

from analysis.io.course import INDEX_FILE_COLUMNS, read_design, read_raw_course_trial
from analysis.localization.data import course_reading, load_course
from analysis.localization.regions import RegionMap


def _hashes(folder):
    return {
        p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in folder.rglob("*")
        if p.is_file()
    }


@pytest.mark.parametrize("source", ["bag", "csv"])
def test_loaded_recordings_equal_the_raw_reading_bit_for_bit(tiny_course, course_ingest, tmp_path, source):
    recs = load_course(course_ingest(tiny_course, tmp_path / "interim", source=source))
    design = read_design(tiny_course)
    raw = {
        f"{r.subject_id}/{r.stem}": read_raw_course_trial(tiny_course, r, line, source=source)
        for line, r in enumerate(design.itertuples(), start=2)
    }
    assert sorted(r.key for r in recs) == sorted(raw) and len(recs) == 4
    for rec in recs:
        f = raw[rec.key]
        for got, want in ((rec.estimate, f.estimate), (rec.truth, f.truth), (rec.truth_full, f.truth_full)):
            pd.testing.assert_frame_equal(got, want, check_exact=True)
        assert rec.estimate.attrs["start_time_ns"] == f.estimate.attrs["start_time_ns"]
        assert rec.regions.labels == RegionMap.from_file(f.scene_path).labels


def test_ingest_is_byte_stable_and_holds_no_absolute_path(tiny_course, course_ingest, tmp_path):
    a = course_ingest(tiny_course, tmp_path / "one" / "synthetic_course")
    b = course_ingest(tiny_course, tmp_path / "elsewhere" / "deeper" / "synthetic_course")
    ha, hb = _hashes(a), _hashes(b)
    assert ha == hb
    index = pd.read_csv(a / "index.csv")
    files = {f for c in INDEX_FILE_COLUMNS for f in index[c]}
    assert files | {"index.csv"} == set(ha)
    assert "files" not in index.columns and index["streams_from"].eq("bag").all()
    assert index["source"].eq("test_course").all() and index["layout"].eq("course").all()
    for p in a.rglob("*"):
        if p.is_file():
            data = p.read_bytes()
            assert str(tmp_path).encode() not in data and b"/tmp" not in data, p
    # the scene is a byte copy
    first = index.iloc[0]
    src = tiny_course / first["subject_id"] / f"{first['stem']}_scene.json"
    assert (a / first["scene_file"]).read_bytes() == src.read_bytes()
    assert json.loads((a / first["scene_file"]).read_text())["scene"]
    # reingesting replaces the folder as a whole
    (a / "stale.parquet").write_bytes(b"x")
    course_ingest(tiny_course, a)
    assert _hashes(a) == ha


def test_course_reading_is_recorded_in_the_index(tiny_course, course_ingest, tmp_path):
    d = course_ingest(tiny_course, tmp_path / "csv", source="csv", max_gap_s=0.2)
    reading = course_reading(d)
    assert reading == {
        "source": "csv",
        "estimate_topic": "/tango/pose",
        "truth_topic": "/vicon/shank",
        "max_gap_s": 0.2,
    }
    assert course_reading(course_ingest(tiny_course, tmp_path / "bag"))["source"] == "bag"


def test_run_reports_the_notebook_metrics_without_dissertation_values(tiny_interim):
    from analysis.chapters import chapter
    from analysis.localization import LocalizationResult, run
    from analysis.localization.params import LocalizationParams

    params = LocalizationParams(
        course_dir=str(tiny_interim),
        window=5,
        cnn={
            "channels": [4],
            "kernel_size": 3,
            "hidden_size": 8,
            "dropout": 0.0,
            "epochs": 1,
            "batch_size": 64,
            "learning_rate": 0.01,
        },
        seed=1,
        n_threads=1,
        match_max_lag_s=1.0,
        transition_alias={"P": "W"},
        anticipation_horizons_s=[0.25],
        progress=False,
    )
    res = run(params)
    assert isinstance(res, LocalizationResult) and res.chapter is chapter("ch3")
    m = res.metrics()
    assert m["n_trials"] == 4 and m["n_subjects"] == 2 and m["source"] == "bag" and m["n_folds"] == 4
    assert set(m["rca_percent"]) == {"instantaneous", "cnn"} and "0.25" in m["anticipation"]
    assert not any("dissertation" in k for k in m)
    diag = m["diagnostics"]
    assert set(diag) == {
        "region_accuracy",
        "transition_detection",
        "transition_detection_by_piece",
        "error_field_repeatability",
    }
    walked = {k: d for k, d in diag["region_accuracy"].items() if d["n_timesteps"]}
    assert "SA/flight_up" in walked and sum(d["n_timesteps"] for d in walked.values()) == sum(
        len(p.times_s) for p in res.prepared
    )  # the walk never leaves the floor plan
    n_true = sum(d["n_true"] for k, d in diag["transition_detection"].items() if k.startswith("cnn/"))
    assert n_true == sum(v for by in m["true_transitions"]["cnn"].values() for v in by.values())
    assert n_true == sum(d["n_true"] for k, d in diag["transition_detection_by_piece"].items() if k.startswith("cnn/"))
    json.dumps(m, allow_nan=True)  # JSON-able
    figs = res.figures()
    assert set(figs) == {
        "fig3_4_example_trajectory",
        "fig3_5_localization_error",
        "fig3_6_rca_fast",
        "fig3_7_rca_comfortable",
        "fig3_8_temporal_error_fast",
        "fig3_9_temporal_error_comfortable",
        "anticipation",
    }
    import matplotlib.pyplot as plt

    for f in figs.values():
        plt.close(f)
