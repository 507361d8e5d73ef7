"""A tiny terrain cohort written in the interim layout, with its manual labels beside each trial, for Chapter 5's tests."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.io import kinematics_columns
from analysis.io.interim import interim_labels_path, write_trial_parquet
from analysis.io.labels import write_labels
from analysis.io.trial import Trial

RATE_HZ = 60.0
#: Per terrain: stride (s) and a knee curve over the phase of the stride (0-1) that starts at heel strike.
SHAPES = {
    "flat_corridor": (
        1.1,
        lambda p: 5 + 13 * np.exp(-(((p - 0.15) / 0.06) ** 2)) + 57 * np.exp(-(((p - 0.72) / 0.11) ** 2)),
    ),
    "stair_ascent": (
        1.3,
        lambda p: 15 + 45 * np.exp(-(((p - 0.10) / 0.12) ** 2)) + 80 * np.exp(-(((p - 0.75) / 0.12) ** 2)),
    ),
    "stair_descent": (
        1.2,
        lambda p: 10 + 30 * np.exp(-(((p - 0.40) / 0.15) ** 2)) + 85 * np.exp(-(((p - 0.78) / 0.08) ** 2)),
    ),
}
ROUTE = ["flat_corridor", "stair_ascent", "flat_corridor", "stair_descent", "flat_corridor"]
STRIDES_PER_SECTION = 8


def terrain_trial(subject: str, seed: int) -> tuple[Trial, pd.DataFrame]:
    """Kinematics and truth (terrain, left heel strikes) of one route walk; phases are continuous."""
    rng = np.random.default_rng(seed)
    t_edges, terrains = [0.0], []
    for terrain in ROUTE:
        stride = SHAPES[terrain][0] * rng.uniform(0.95, 1.05)
        for _ in range(STRIDES_PER_SECTION):
            t_edges.append(t_edges[-1] + stride)
            terrains.append(terrain)
    edges = np.array(t_edges)  # right-leg heel strikes
    t = np.arange(0.0, edges[-1], 1 / RATE_HZ)
    k = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(terrains) - 1)
    phase = (t - edges[k]) / (edges[k + 1] - edges[k])
    right = np.array([SHAPES[terrains[i]][1](p) for i, p in zip(k, phase, strict=True)])
    # the left leg is half a stride behind: its curve at phase - 0.5 of the same stride's shape
    left = np.array([SHAPES[terrains[i]][1]((p - 0.5) % 1.0) for i, p in zip(k, phase, strict=True)])
    cols = kinematics_columns(["jLeftKnee", "jRightKnee"])
    kin = pd.DataFrame(rng.normal(0, 0.4, (t.size, 6)), index=pd.Index(t, name="time_s"), columns=cols)
    kin[("jRightKnee", "Sagittal")] += right
    kin[("jLeftKnee", "Sagittal")] += left
    left_hs = np.zeros(t.size, dtype=bool)
    mid = (edges[:-1] + edges[1:]) / 2  # left heel strikes half a stride after the right ones
    left_hs[np.clip(np.searchsorted(t, mid), 0, t.size - 1)] = True
    truth = pd.DataFrame(
        {"terrain": np.array(terrains, dtype=object)[k], "left_heel_strike": left_hs}, index=pd.Index(t, name="time_s")
    )
    trial = Trial(subject, "building_route", "1", RATE_HZ, kin, data_source="synthetic cohort")
    return trial, truth


@pytest.fixture(scope="session")
def tiny_cohort(tmp_path_factory):
    """``(interim_root, subjects)`` of four subjects: T01, T02 train, T03 test, T04 new building."""
    return write_cohort(tmp_path_factory.mktemp("modes_cohort"), ["T01", "T02", "T03", "T04"])


@pytest.fixture(scope="session")
def five_subject_cohort(tmp_path_factory):
    """``(interim_root, subjects)`` of five subjects: T01-T03 train (enough for the tests over subjects)."""
    return write_cohort(tmp_path_factory.mktemp("modes_cohort5"), ["T01", "T02", "T03", "T04", "T05"])


def write_cohort(root, subjects):
    """Write one route walk per subject (seeds 100, 101, ...) in the interim layout under ``root``/interim."""
    interim = root / "interim"
    rows = []
    for i, s in enumerate(subjects):
        trial, truth = terrain_trial(s, seed=100 + i)
        rel = f"tiny_terrain/{s}/building_route/1.parquet"
        write_trial_parquet(trial, interim / rel)
        labels_rel = interim_labels_path(rel).as_posix()  # the manual labels, where ingest puts them
        write_labels(truth, interim / labels_rel)
        rows.append(
            {
                "source": "tiny_terrain",
                "subject": s,
                "activity": "building_route",
                "trial": "1",
                "status": "ok",
                "data_source": "synthetic cohort",
                "interim_path": rel,
                "labels_path": labels_rel,
            }
        )
    pd.DataFrame(rows).to_csv(interim / "tiny_terrain" / "index.csv", index=False)
    return interim, subjects
