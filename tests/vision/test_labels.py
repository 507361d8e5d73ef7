"""Frame sampling on the kinematics clock, cycle tagging at boundaries, transition mask, manual labels."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from analysis.io.errors import DataFormatError
from analysis.vision.labels import (
    CLUSTER,
    CYCLE,
    MODE,
    TIME,
    manual_labels_at,
    read_camera_offset,
    sample_trial_frames,
    tag_frames_with_cycles,
    transition_mask,
)

from .conftest import CAMERA_OFFSET_S


def _cycles(bounds, modes):
    return pd.DataFrame(
        {
            "start_s": bounds[:-1],
            "end_s": bounds[1:],
            "cycle": range(len(modes)),
            "cluster": [{"flat": 0, "stair_ascent": 1}[m] for m in modes],
            "mode": modes,
        }
    )


def test_frames_at_cycle_boundaries_belong_to_the_cycle_that_starts_there():
    cycles = _cycles([1.0, 2.0, 3.0], ["flat", "stair_ascent"])
    tagged = tag_frames_with_cycles([0.999, 1.0, 1.999, 2.0, 2.5, 3.0, 3.2], cycles)
    assert tagged[CYCLE].tolist() == [-1, 0, 0, 1, 1, -1, -1]
    assert tagged[MODE].tolist() == ["", "flat", "flat", "stair_ascent", "stair_ascent", "", ""]
    assert tagged[CLUSTER].tolist() == [-1, 0, 0, 1, 1, -1, -1]


def test_frames_in_a_gap_between_cycles_get_no_label_and_unsorted_cycles_are_fine():
    cycles = pd.DataFrame(
        {
            "start_s": [5.0, 0.0],
            "end_s": [6.0, 1.0],
            "cycle": [1, 0],
            "cluster": [1, 0],
            "mode": ["stair_ascent", "flat"],
        }
    )
    tagged = tag_frames_with_cycles([0.5, 2.0, 5.5], cycles)
    assert tagged[MODE].tolist() == ["flat", "", "stair_ascent"]


def test_overlapping_cycles_are_refused():
    cycles = pd.DataFrame(
        {"start_s": [0.0, 0.5], "end_s": [1.0, 1.5], "cycle": [0, 1], "cluster": [0, 0], "mode": ["flat", "flat"]}
    )
    with pytest.raises(ValueError, match="overlap"):
        tag_frames_with_cycles([0.2], cycles)


def test_transition_mask_marks_the_window_before_each_change_only():
    t = np.arange(0, 10, 0.5)
    labels = ["flat"] * 10 + ["stair_ascent"] * 6 + ["flat"] * 4  # changes at 5.0 s and 8.0 s
    mask = transition_mask(t, labels, window_s=1.0)
    assert t[mask].tolist() == [4.0, 4.5, 7.0, 7.5]
    assert not transition_mask(t, ["flat"] * t.size, window_s=3.0).any()
    assert not transition_mask(t, labels, window_s=0.0).any()


def test_transition_mask_skips_unlabelled_frames():
    t = np.arange(8.0)
    labels = ["flat", "flat", "", "", "flat", "stair_ascent", None, "stair_ascent"]
    mask = transition_mask(t, labels, window_s=2.5)
    # the gap is no change; the change to stair_ascent at 5 s marks 2.5 <= t < 5, labelled frames only
    assert mask.tolist() == [False, False, False, False, True, False, False, False]


def test_manual_labels_map_terrain_and_refuse_unknown_terrain():
    truth = pd.DataFrame(
        {"terrain": ["door", "stair_descent", "ramp_up"]}, index=pd.Index([0.0, 1.0, 2.0], name="time_s")
    )
    assert manual_labels_at(truth, [0.2, 1.1]).tolist() == ["flat", "stair_descent"]
    with pytest.raises(DataFormatError, match="ramp_up"):
        manual_labels_at(truth, [2.0], path="truth.parquet")


def test_camera_offset_errors_name_the_file(tmp_path):
    with pytest.raises(DataFormatError, match="suit_sync.json"):
        read_camera_offset(tmp_path)
    (tmp_path / "suit_sync.json").write_text(json.dumps({"camera_start_offset_s": "soon"}))
    with pytest.raises(DataFormatError, match="camera_start_offset_s"):
        read_camera_offset(tmp_path)
    (tmp_path / "suit_sync.json").write_text(json.dumps({"camera_start_offset_s": 0.25}))
    assert read_camera_offset(tmp_path) == 0.25


def test_sampled_frames_are_on_the_kinematics_clock(mini_cohort):
    folder = mini_cohort["video_root"] / "A1" / "route" / "1"
    kin_t = np.arange(30 * 60) / 60.0
    frames, video = sample_trial_frames(folder, kin_t, rate_hz=5.0, subject="A1")
    video.close()
    # the camera started 0.3 s early: its first frame(s) precede the suit and are dropped
    assert frames[TIME].iloc[0] >= -1e-9 and frames[TIME].iloc[0] < 0.2
    np.testing.assert_allclose(frames["video_time_s"] - frames[TIME], CAMERA_OFFSET_S)
    np.testing.assert_allclose(np.diff(frames[TIME]), 0.2, atol=1e-6)
    np.testing.assert_allclose(kin_t[frames["kin_index"]], frames[TIME], atol=1 / 120 + 1e-9)
    assert (frames["subject"] == "A1").all()
