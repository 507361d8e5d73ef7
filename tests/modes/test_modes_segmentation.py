"""Peak-based segmentation, manual labels from the ground truth, and the subjects' roles."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.gait import CycleSegmenter
from analysis.io.constants import kinematics_columns
from analysis.io.dataset import Dataset
from analysis.io.trial import Trial
from analysis.modes import labels as L
from analysis.modes.cycles import (
    TERRAIN,
    attach_manual_labels,
    extract_cycles,
    majority_labels,
    segmentation_match,
    subject_roles,
)

KNEE = ("jRightKnee", "Sagittal")


class _Frames(Dataset):
    def __init__(self, kins, subset_index=None):
        self.kins = kins
        super().__init__(subset_index=subset_index)

    def create_index(self):
        return pd.DataFrame(
            {"source": "s", "subject": [f"S{i}" for i in range(len(self.kins))], "activity": "walk", "trial": "1"}
        )

    def _load_trial(self, row):
        return Trial(row["subject"], "walk", "1", 60.0, self.kins[int(row["subject"][1:])])


def _known_peaks_signal(peaks_s, duration_s=12.0):
    """Left knee: Gaussian bumps (60 deg) at the given times on a 5 deg baseline; right knee: a ramp per cycle."""
    t = np.arange(0, duration_s, 1 / 60)
    left = 5 + sum(60 * np.exp(-(((t - p) / 0.08) ** 2)) for p in peaks_s)
    kin = pd.DataFrame(0.0, index=pd.Index(t, name="time_s"), columns=kinematics_columns(["jLeftKnee", "jRightKnee"]))
    kin[("jLeftKnee", "Sagittal")] = left
    kin[("jRightKnee", "Sagittal")] = np.interp(t, peaks_s, np.arange(len(peaks_s)) * 10.0)
    return kin


def test_cycles_are_cut_at_the_known_contralateral_peaks():
    peaks = np.array([0.5, 1.6, 2.8, 3.9, 5.0, 6.2, 7.3, 8.4, 9.6, 10.7])
    cs = extract_cycles(_Frames([_known_peaks_signal(peaks)]), CycleSegmenter(min_prominence_deg=15.0), KNEE)
    np.testing.assert_allclose(cs.peak_times_s[("S0", "1")], peaks, atol=1 / 60 + 1e-9)
    np.testing.assert_allclose(cs.table[L.START_S], peaks[:-1], atol=1 / 60 + 1e-9)
    np.testing.assert_allclose(cs.table[L.END_S], peaks[1:], atol=1 / 60 + 1e-9)
    assert cs.table[L.CYCLE].tolist() == list(range(len(peaks) - 1))
    assert cs.cycles.shape == (len(peaks) - 1, 101)
    # the right knee rises 10 deg over each cycle: normalised cycles start at 10 k and end at 10 (k + 1)
    np.testing.assert_allclose(cs.cycles[:, 0], np.arange(9) * 10.0, atol=1.0)
    np.testing.assert_allclose(cs.cycles[:, -1], np.arange(1, 10) * 10.0, atol=1.0)


def test_implausible_cycles_are_rejected_and_counted():
    # a 3.5 s pause between two peaks (longer than max_cycle_s) is not a cycle
    peaks = np.array([0.5, 1.6, 2.7, 6.2, 7.3, 8.4])
    cs = extract_cycles(
        _Frames([_known_peaks_signal(peaks, 10.0)]), CycleSegmenter(min_peak_distance_s=0.6, max_cycle_s=2.5), KNEE
    )
    assert len(cs) == 4 and cs.n_rejected[("S0", "1")] == 1
    assert not ((cs.table[L.START_S] < 3) & (cs.table[L.END_S] > 6)).any()


def test_small_wobbles_are_not_peaks():
    peaks = np.array([0.5, 1.6, 2.7, 3.8, 4.9, 6.0])
    kin = _known_peaks_signal(peaks, 7.0)
    t = kin.index.to_numpy()
    kin[("jLeftKnee", "Sagittal")] += 5 * np.exp(-(((t - 1.05) / 0.05) ** 2))  # 5 deg bump mid-cycle
    cs = extract_cycles(_Frames([kin]), CycleSegmenter(min_peak_distance_s=0.3, min_prominence_deg=15.0), KNEE)
    assert len(cs.peak_times_s[("S0", "1")]) == len(peaks)


def test_segmentation_match_scores_missed_and_extra_peaks():
    hs = np.arange(0.0, 6.0)  # 5 strides
    assert segmentation_match(hs[:-1] + 0.7, hs)["stride_hit_rate"] == 1.0
    m = segmentation_match(np.array([0.7, 1.7, 1.9, 3.7]), hs)  # stride 1 twice, strides 2 and 4 missed
    assert m["n_strides"] == 5 and m["stride_hit_rate"] == pytest.approx(2 / 5)
    assert m["peak_precision"] == pytest.approx(2 / 4)
    assert segmentation_match(np.array([0.5]), np.array([0.0]))["n_strides"] == 0


def test_manual_labels_are_the_majority_terrain_mapped_to_classes():
    t = np.arange(0, 10, 0.5)
    truth = pd.DataFrame({"terrain": ["flat_corridor"] * 8 + ["landing"] * 4 + ["stair_ascent"] * 8}, index=t)
    cs = extract_cycles(
        _Frames([_known_peaks_signal(np.array([0.5, 1.6, 2.7, 3.8, 4.9, 6.0]))]),
        CycleSegmenter(min_peak_distance_s=0.6),
        KNEE,
    )
    mapping = {"flat_corridor": "flat", "landing": "flat", "stair_ascent": "stair_ascent"}
    out = attach_manual_labels(cs, lambda s, tr: truth, mapping)
    assert (
        out.table[TERRAIN].tolist()
        == majority_labels(t, truth["terrain"].to_numpy(), cs.table[L.START_S], cs.table[L.END_S]).tolist()
    )
    assert set(out.table[L.MANUAL_LABEL]) <= set(L.MODE_NAMES)
    assert out.table.loc[out.table[TERRAIN] == "landing", L.MANUAL_LABEL].eq("flat").all()
    with pytest.raises(ValueError, match="missing from label_map"):
        attach_manual_labels(cs, lambda s, tr: truth, {"flat_corridor": "flat"})
    with pytest.raises(ValueError, match="manual labels must be in"):
        attach_manual_labels(cs, lambda s, tr: truth, {**mapping, "landing": "landing"})


def test_subject_roles_auto_and_explicit():
    subjects = ["T03", "T01", "T05", "T02", "T04", "T01"]
    assert subject_roles(subjects) == {
        "T01": "train",
        "T02": "train",
        "T03": "train",
        "T04": "test",
        "T05": "new_building",
    }
    roles = subject_roles(subjects, test_subject="T01", new_building_subject="T02")
    assert roles["T01"] == "test" and roles["T02"] == "new_building" and roles["T05"] == "train"
    with pytest.raises(ValueError, match="not a terrain subject"):
        subject_roles(subjects, test_subject="T09")
    with pytest.raises(ValueError, match="both"):
        subject_roles(subjects, test_subject="T05")
