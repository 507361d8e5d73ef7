"""The canonical trial model, timestamp checks and the Dataset base class."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.io import (
    JOINTS,
    PLANES,
    DataFormatError,
    Dataset,
    PoseStreams,
    Trial,
    check_timestamps,
    kinematics_columns,
)


def _kin(n=6, joints=("jRightKnee", "jLeftKnee"), rate=60.0):
    t = pd.Index(np.arange(n) / rate, name="time_s")
    return pd.DataFrame(np.zeros((n, 3 * len(joints))), index=t, columns=kinematics_columns(joints))


def test_constants():
    assert len(JOINTS) == 22 and len(set(JOINTS)) == 22 and JOINTS[15] == "jRightKnee"
    assert PLANES == ("Frontal", "Transverse", "Sagittal")
    with pytest.raises(ValueError, match="unknown joint"):
        kinematics_columns(["RightKnee"])


def test_trial_keeps_ids_as_strings_and_reports_shape():
    tr = Trial(7, "walk", 1, 60, _kin(), data_source="synthetic cohort")
    assert (tr.subject_id, tr.trial_id, tr.sampling_rate_hz) == ("7", "1", 60.0)
    assert tr.n_frames == 6 and tr.joints == ["jRightKnee", "jLeftKnee"]


@pytest.mark.parametrize(
    "mutate, match",
    [
        (lambda k: k.set_axis(pd.Index(k.index, name="t"), axis=0), "index must be named"),
        (
            lambda k: k.set_axis(
                pd.MultiIndex.from_tuples([("jKnee", "Sagittal")] * k.shape[1], names=["joint", "plane"]), axis=1
            ),
            "non-canonical",
        ),
        (lambda k: k.set_axis(pd.Index(np.r_[0.0, 0.0, k.index[2:]], name="time_s"), axis=0), "duplicated"),
        (lambda k: k.set_axis(list(range(k.shape[1])), axis=1), "MultiIndex"),
    ],
)
def test_trial_refuses_non_canonical_kinematics(mutate, match):
    with pytest.raises(ValueError, match=match):
        Trial("1", "walk", "1", 60, mutate(_kin()), data_source="synthetic cohort")


def test_trial_refuses_unknown_data_source_and_bad_labels():
    with pytest.raises(ValueError, match="data_source"):
        Trial("1", "walk", "1", 60, _kin(), data_source="made up")
    with pytest.raises(ValueError, match="labels have 2 rows"):
        Trial("1", "walk", "1", 60, _kin(), labels=pd.DataFrame({"terrain": [0, 1]}), data_source="synthetic cohort")


def test_check_timestamps_messages():
    check_timestamps(np.arange(10) / 60, "ok.csv", nominal_rate_hz=60)
    with pytest.raises(
        DataFormatError, match=r"x\.csv: line 5: expected timestamps strictly increasing, found .*decreasing"
    ):
        check_timestamps(np.array([0, 1, 2, 1.5]), "x.csv", first_row=2, row_label="line")
    with pytest.raises(DataFormatError, match=r"frame 1: expected finite"):
        check_timestamps(np.array([0, np.nan]), "x.csv")
    with pytest.raises(DataFormatError, match=r"sampling rate of 60 Hz .* found 100\.000 Hz"):
        check_timestamps(np.arange(10) / 100, "x.csv", nominal_rate_hz=60)
    with pytest.raises(DataFormatError, match="at least one sample"):
        check_timestamps(np.array([]), "x.csv")


def test_pose_streams_require_the_pose_columns():
    with pytest.raises(ValueError, match="lacks columns"):
        PoseStreams(estimate=pd.DataFrame({"x_m": [0.0]}))


class _Toy(Dataset):
    def __init__(self, n_subjects=3):
        self.n_subjects = n_subjects
        super().__init__()

    def create_index(self):
        rows = [
            {"subject": f"{s:02d}", "activity": a, "trial": "1", "path": f"{s}/{a}"}
            for s in range(1, self.n_subjects + 1)
            for a in ("walk", "stairs")
        ]
        return pd.DataFrame(rows)

    def _load_trial(self, row):
        return Trial(row["subject"], row["activity"], row["trial"], 60, _kin(), data_source="synthetic cohort")


def test_dataset_index_subset_groupby_iteration_and_lazy_loading():
    ds = _Toy()
    assert ds.subset_index is None  # nothing built in __init__
    assert len(ds) == 6 and ds.subset_index is not None
    walk = ds.subset(activity="walk")
    assert len(walk) == 3 and len(ds) == 6  # subset does not change the parent
    assert len(ds.subset(subject=["01", "03"], activity="stairs")) == 2
    groups = dict(ds.groupby("subject"))
    assert list(groups) == ["01", "02", "03"] and all(len(g) == 2 for g in groups.values())
    singles = list(walk)
    assert [len(s) for s in singles] == [1, 1, 1]
    assert singles[1].trial.subject_id == "02"
    assert [t.activity for t in ds.subset(subject="01").trials()] == ["walk", "stairs"]
    with pytest.raises(ValueError, match="single-row"):
        _ = ds.trial
    with pytest.raises(KeyError, match="no column 'speed'"):
        ds.subset(speed=1)
