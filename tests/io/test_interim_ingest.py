"""The interim format and the ingest stage (raw sources -> data/interim, index and QC)."""

from __future__ import annotations

import hashlib

import numpy as np
import pandas as pd
import pytest

from analysis.io import DataFormatError
from analysis.io.ingest import ingest_source, trial_qc
from analysis.io.interim import InterimDataset, combine_indexes, read_trial_parquet, write_trial_parquet
from analysis.io.lab import write_lab_trial
from analysis.io.mvnx import write_mvnx
from tests.gaitlike import gait_trial


def _sha(p):
    return hashlib.sha256(p.read_bytes()).hexdigest()


def test_parquet_round_trip_keeps_everything(tmp_path):
    trial = gait_trial(duration_s=2)
    trial.labels = pd.DataFrame(
        {"terrain": ["flat"] * trial.n_frames, "right_heel_strike": False}, index=trial.kinematics.index
    )
    trial.metadata["recording_date"] = pd.Timestamp("2023-05-01")
    back = read_trial_parquet(write_trial_parquet(trial, tmp_path / "a" / "t.parquet"))
    pd.testing.assert_frame_equal(back.kinematics, trial.kinematics)
    pd.testing.assert_frame_equal(back.labels, trial.labels)
    assert (back.subject_id, back.activity, back.trial_id, back.sampling_rate_hz) == ("S01", "walk", "1", 60.0)
    assert back.metadata["height_m"] == 1.75 and back.metadata["recording_date"].startswith("2023-05-01")
    assert back.data_source == "synthetic cohort"


def test_reading_a_foreign_parquet_file_names_what_is_missing(tmp_path):
    p = tmp_path / "x.parquet"
    pd.DataFrame({"a": [1.0]}).to_parquet(p)
    with pytest.raises(DataFormatError, match=r"x\.parquet: schema metadata: expected key 'analysis.trial'"):
        read_trial_parquet(p)
    (tmp_path / "y.parquet").write_bytes(b"not parquet")
    with pytest.raises(DataFormatError, match="expected a parquet file"):
        read_trial_parquet(tmp_path / "y.parquet")


def test_qc_counts_missing_values_gaps_and_rate():
    trial = gait_trial(duration_s=4)
    kin = trial.kinematics
    kin.iloc[10:20, 0] = np.nan
    keep = np.ones(len(kin), bool)
    keep[100:106] = False  # a 7-frame gap
    trial.kinematics = kin[keep]
    qc, ranges = trial_qc(trial, gap_factor=1.5)
    assert qc["n_gaps"] == 1 and qc["max_gap_s"] == pytest.approx(7 / 60)
    assert qc["missing_pct"] == pytest.approx(100 * 10 / trial.kinematics.size)
    assert qc["measured_rate_hz"] == pytest.approx(60.0) and qc["n_joints"] == 22 and qc["joints_absent"] == ""
    knee = ranges[(ranges.joint == "jRightKnee") & (ranges.plane == "Sagittal")].iloc[0]
    assert 50 < knee["range_deg"] < 70


def _lab_source(root, n_subjects=2):
    for s in range(n_subjects):
        for a, act in enumerate(("walk", "stairs")):
            write_lab_trial(
                gait_trial(duration_s=3, seed=10 * s + a, subject=f"P{s:02d}", activity=act, trial="01"), root
            )
    return root


def test_ingest_lab_source_writes_interim_index_and_qc_without_touching_raw(tmp_path):
    raw = _lab_source(tmp_path / "raw" / "lab")
    before = {p: _sha(p) for p in raw.rglob("*") if p.is_file()}
    out = tmp_path / "interim"
    table = ingest_source(
        "lab",
        {"layout": "lab", "root": str(raw), "data_source": "user data"},
        out_root=out,
        max_trials=None,
        on_error="raise",
        gap_factor=1.5,
    )
    assert len(table) == 4 and (table["status"] == "ok").all()
    assert set(table["data_source"]) == {"user data"}
    assert {p: _sha(p) for p in raw.rglob("*") if p.is_file()} == before
    idx = combine_indexes(out)
    assert len(idx) == 4 and (out / "lab" / "qc_ranges.csv").is_file()
    ds = InterimDataset(out)
    assert sorted(ds.index["subject"].unique()) == ["P00", "P01"]
    trial = ds.subset(subject="P01", activity="stairs").trial
    original = gait_trial(duration_s=3, seed=11, subject="P01", activity="stairs", trial="01")
    np.testing.assert_allclose(trial.kinematics.to_numpy(), original.kinematics.to_numpy(), atol=1e-9)


def test_ingest_mvnx_source_and_subset_spread(tmp_path):
    raw = tmp_path / "mvnx"
    for s in range(3):
        for act in ("walk", "run"):
            tr = gait_trial(duration_s=2, seed=s, subject=f"S{s}", activity=act, trial="1")
            write_mvnx(tr, raw / f"S{s}" / act / f"S{s}_{act}_1.mvnx")
    table = ingest_source(
        "mv",
        {"layout": "mvnx", "root": str(raw), "data_source": "synthetic cohort"},
        out_root=tmp_path / "interim",
        max_trials=3,
        on_error="raise",
        gap_factor=1.5,
    )
    assert len(table) == 3 and set(table["data_source"]) == {"synthetic cohort"}


def test_ingest_stops_on_a_bad_file_or_records_it_when_asked(tmp_path):
    raw = _lab_source(tmp_path / "raw")
    bad = next(raw.rglob("jointDataRaw.csv"))
    lines = bad.read_text().splitlines()
    bad.write_text("\n".join(lines[:-1] + [lines[-1].rsplit(",", 5)[0]]) + "\n")  # truncated last row
    spec = {"layout": "lab", "root": str(raw)}
    with pytest.raises(DataFormatError, match="jointDataRaw.csv"):
        ingest_source("lab", spec, out_root=tmp_path / "i1", max_trials=None, on_error="raise", gap_factor=1.5)
    table = ingest_source("lab", spec, out_root=tmp_path / "i2", max_trials=None, on_error="skip", gap_factor=1.5)
    assert (table["status"] == "ok").sum() == 3 and table["status"].str.startswith("error").sum() == 1
    assert len(InterimDataset(tmp_path / "i2")) == 3


def test_ingest_refuses_a_missing_root(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        ingest_source(
            "x",
            {"layout": "lab", "root": str(tmp_path / "nope")},
            out_root=tmp_path,
            max_trials=None,
            on_error="raise",
            gap_factor=1.5,
        )


@pytest.mark.realdata
def test_ingest_public_mocap(shared_data_dir, tmp_path):
    table = ingest_source(
        "public_mocap",
        {"layout": "public_mocap", "root": str(shared_data_dir / "mocap")},
        out_root=tmp_path,
        max_trials=10,
        on_error="raise",
        gap_factor=1.5,
    )
    assert len(table) == 10 and (table["data_source"] == "real public mocap").all()
    assert "collection" in table.columns and table["collection"].nunique() >= 2
    assert (table["missing_pct"] == 0).all()
