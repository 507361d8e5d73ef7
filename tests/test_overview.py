"""Data overview: summaries, QC flags, pooled cycles and the overview figure."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis import overview
from analysis.gait import CycleSegmenter
from analysis.io.ingest import ingest_source
from analysis.io.interim import InterimDataset
from analysis.io.lab import write_lab_trial
from tests.gaitlike import gait_trial


def _index(**over):
    base = dict(
        source="s",
        subject="1",
        activity="walk",
        trial="1",
        status="ok",
        data_source="synthetic cohort",
        duration_s=60.0,
        sampling_rate_hz=60.0,
        measured_rate_hz=60.0,
        missing_pct=0.0,
        max_gap_s=0.0,
        n_joints=22,
    )
    return {**base, **over}


def test_summary_and_flags():
    idx = pd.DataFrame(
        [
            _index(),
            _index(subject="2", missing_pct=5.0),
            _index(subject="3", max_gap_s=0.5),
            _index(subject="4", measured_rate_hz=50.0),
            _index(activity="stairs", duration_s=120.0),
            _index(subject="5", status="error: bad", duration_s=np.nan),
        ]
    )
    s = overview.summarise(idx).set_index("activity")
    assert s.loc["walk", "n_trials"] == 4 and s.loc["walk", "minutes"] == pytest.approx(4.0)
    assert s.loc["stairs", "minutes"] == pytest.approx(2.0)
    f = overview.flag_trials(idx, max_missing_pct=1, max_gap_s=0.1, rate_tolerance=0.02)
    assert f["flagged"].tolist() == [False, True, True, True, False, True]
    assert f.loc[1, "flag_missing"] and f.loc[2, "flag_gap"] and f.loc[3, "flag_rate"] and f.loc[5, "flag_error"]


def test_pooled_cycles_per_activity_and_figure(tmp_path):
    raw = tmp_path / "raw"
    for s in range(3):
        write_lab_trial(gait_trial(duration_s=8, seed=s, subject=f"P{s}", activity="walk"), raw)
        write_lab_trial(gait_trial(duration_s=8, seed=s, stride_s=0.75, subject=f"P{s}", activity="run"), raw)
    out = tmp_path / "interim"
    ingest_source(
        "lab", {"layout": "lab", "root": str(raw)}, out_root=out, max_trials=None, on_error="raise", gap_factor=1.5
    )
    channels = [("jRightKnee", "Sagittal"), ("jRightHip", "Sagittal"), ("jRightWrist", "Sagittal")]
    acs = {a.activity: a for a in overview.activity_cycles(InterimDataset(out), channels, CycleSegmenter())}
    assert set(acs) == {"walk", "run"}
    walk = acs["walk"]
    assert walk.n_trials == 3 and walk.n_cycles >= 15 and set(walk.groups) == {"P0", "P1", "P2"}
    assert walk.mean_cycle_range(("jRightKnee", "Sagittal")) == pytest.approx(57, abs=6)
    assert walk.mean_cycle_range(("jLeftAnkle", "Sagittal")) is None
    assert acs["run"].n_cycles > walk.n_cycles  # shorter strides, more cycles in the same time
    fig = overview.plot_activity_overview(walk)
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 3
