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
def test_ingest_public_mocap(public_mocap_dir, tmp_path):
    table = ingest_source(
        "public_mocap",
        {"layout": "public_mocap", "root": str(public_mocap_dir)},
        out_root=tmp_path,
        max_trials=10,
        on_error="raise",
        gap_factor=1.5,
    )
    assert len(table) == 10 and (table["data_source"] == "real public mocap").all()
    assert "collection" in table.columns and table["collection"].nunique() >= 2
    assert (table["missing_pct"] == 0).all()


# ---------------------------------------------------------------------------
# manual labels through ingest; no machine path in the outputs
# ---------------------------------------------------------------------------
def _labels_table(trial, kind: str = "lab") -> pd.DataFrame:
    """A ground-truth-like table (strings, booleans, floats, integers) on the trial's time axis."""
    t = trial.kinematics.index
    n = len(t)
    return pd.DataFrame(
        {
            "terrain": np.where(np.arange(n) < n // 2, "flat_corridor", "stair_ascent"),
            "mode": "walk" if kind == "lab" else "stairs",
            "right_heel_strike": np.arange(n) % 60 == 0,
            "right_gait_phase": np.linspace(0.0, 1.0, n),
            "segment": (np.arange(n) // 50).astype("int64"),
        },
        index=pd.Index(t, name="time_s"),
    )


def _labelled_sources(root):
    """A lab source (P00 trials labelled, P01 not) and an MVNX source (every trial labelled); ``{key: labels}``."""
    lab = _lab_source(root / "lab")
    expected = {}
    for folder in sorted(lab.glob("P00/*/*")):
        tr = read_lab_trial_for(folder)
        table = _labels_table(tr)
        table.to_parquet(folder / "truth.parquet")
        expected[("lab", "P00", folder.parent.name)] = table
    mv = root / "mvnx"
    for s in range(2):
        tr = gait_trial(duration_s=2, seed=s, subject=f"S{s}", activity="walk", trial="1")
        path = write_mvnx(tr, mv / f"S{s}" / "walk" / f"S{s}_walk_1.mvnx")
        table = _labels_table(tr, kind="mvnx")
        table.to_parquet(path.with_name(f"S{s}_walk_1.truth.parquet"))
        expected[("mv", f"S{s}", "walk")] = table
    return lab, mv, expected


def read_lab_trial_for(folder):
    from analysis.io.lab import read_lab_trial

    return read_lab_trial(folder)


def _ingest_both(lab, mv, out):
    kw = dict(out_root=out, max_trials=None, on_error="raise", gap_factor=1.5)
    ingest_source("lab", {"layout": "lab", "root": str(lab), "data_source": "user data"}, **kw)
    ingest_source("mv", {"layout": "mvnx", "root": str(mv), "data_source": "synthetic cohort"}, **kw)


def test_ingest_copies_each_trials_labels_unchanged_beside_its_parquet(tmp_path):
    from analysis.io.interim import read_trial_labels

    lab, mv, expected = _labelled_sources(tmp_path / "raw")
    out = tmp_path / "interim"
    _ingest_both(lab, mv, out)
    idx = combine_indexes(out)
    assert "labels_path" in idx.columns
    for _, row in idx.iterrows():
        key = (row["source"], row["subject"], row["activity"])
        labels = read_trial_labels(out, row)
        if key in expected:
            assert row["labels_path"] == row["interim_path"].removesuffix(".parquet") + ".labels.parquet"
            assert (out / row["labels_path"]).is_file()
            pd.testing.assert_frame_equal(labels, expected[key], check_exact=True)  # dtypes, index and values
        else:
            assert pd.isna(row["labels_path"]) and labels is None
    assert sum(pd.notna(idx["labels_path"])) == len(expected) == 4
    ds = InterimDataset(out)
    one = ds.subset(source="mv", subject="S1")
    pd.testing.assert_frame_equal(one.labels_, expected[("mv", "S1", "walk")], check_exact=True)
    assert ds.subset(source="lab", subject="P01", activity="walk").labels_ is None
    with pytest.raises(ValueError, match="single-row"):
        _ = ds.labels_


def test_ingest_stops_on_an_unreadable_labels_file_or_records_it(tmp_path):
    raw = _lab_source(tmp_path / "raw")
    bad = next(raw.glob("P01/stairs/*")) / "truth.parquet"
    bad.write_bytes(b"not parquet")
    spec = {"layout": "lab", "root": str(raw)}
    with pytest.raises(DataFormatError, match=r"truth\.parquet: file: expected a parquet table"):
        ingest_source("lab", spec, out_root=tmp_path / "i1", max_trials=None, on_error="raise", gap_factor=1.5)
    table = ingest_source("lab", spec, out_root=tmp_path / "i2", max_trials=None, on_error="skip", gap_factor=1.5)
    assert (table["status"] == "ok").sum() == 3 and table["status"].str.contains("truth.parquet").sum() == 1


def test_read_labels_names_the_file_and_what_is_wrong(tmp_path):
    from analysis.io.labels import read_labels

    p = tmp_path / "a.truth.parquet"
    pd.DataFrame({"mode": ["walk"]}, index=pd.Index([0], name="frame")).to_parquet(p)
    with pytest.raises(DataFormatError, match=r"a\.truth\.parquet: index: expected a numeric index named 'time_s'"):
        read_labels(p)
    pd.DataFrame({"mode": ["walk", "run"]}, index=pd.Index([1.0, 0.5], name="time_s")).to_parquet(p)
    with pytest.raises(DataFormatError, match="expected increasing times"):
        read_labels(p)


def _output_files(out):
    return {p.relative_to(out).as_posix(): p for p in sorted(out.rglob("*")) if p.is_file()}


def test_ingest_outputs_carry_no_machine_path_and_are_byte_identical_in_two_folders(tmp_path):
    """The same raw sources ingested from two folders into two folders give the same bytes, and no absolute path."""
    import json
    import shutil

    import pyarrow.parquet as pq

    first = tmp_path / "one"
    lab, mv, _ = _labelled_sources(first / "raw")
    second = tmp_path / "elsewhere" / "deeper" / "two"
    shutil.copytree(first / "raw", second / "raw")
    outs = []
    for base in (first, second):
        out = base / "data" / "interim"
        _ingest_both(base / "raw" / "lab", base / "raw" / "mvnx", out)
        outs.append(out)
    a, b = (_output_files(o) for o in outs)
    assert a.keys() == b.keys() and any(k.endswith(".labels.parquet") for k in a)
    assert {k for k in a if k.endswith("index.csv")} == {"lab/index.csv", "mv/index.csv"}
    for rel in a:
        assert _sha(a[rel]) == _sha(b[rel]), f"{rel} differs between the two folders"
        data = a[rel].read_bytes()
        assert str(tmp_path).encode() not in data and str(first).encode() not in data, rel
    # the parquet metadata's paths are relative to the source root
    info = json.loads(pq.read_schema(a["lab/P00/walk/01.parquet"]).metadata[b"analysis.trial"])
    assert info["source_path"] == "P00/walk/01" and info["metadata"]["csv_path"] == "P00/walk/01/jointDataRaw.csv"
    info = json.loads(pq.read_schema(a["mv/S0/walk/1.parquet"]).metadata[b"analysis.trial"])
    assert info["source_path"] == "S0/walk/S0_walk_1.mvnx"
    idx = combine_indexes(outs[0]).set_index(["source", "subject", "activity"])
    assert idx.loc[("mv", "S0", "walk"), "raw_path"] == "S0/walk/S0_walk_1.mvnx"


def test_resolve_root_finds_shipped_inputs_in_the_project_and_generated_data_in_the_output_root(monkeypatch, tmp_path):
    from analysis import paths
    from analysis.io import ingest

    monkeypatch.setattr(paths, "OUTPUT_ROOT", tmp_path)
    shipped = ingest.resolve_root("data/external/public_mocap")
    assert shipped == paths.PROJECT_ROOT / "data" / "external" / "public_mocap" and shipped.is_dir()
    # generated data is never read from the project when it is missing from the output root
    assert (
        ingest.resolve_root("data/raw/synthetic/terrain/lab")
        == tmp_path / "data" / "raw" / "synthetic" / "terrain" / "lab"
    )
    (tmp_path / "data" / "external" / "public_mocap").mkdir(parents=True)
    assert ingest.resolve_root("data/external/public_mocap") == tmp_path / "data" / "external" / "public_mocap"
    assert ingest.resolve_root("no/such/folder") == tmp_path / "no" / "such" / "folder"
