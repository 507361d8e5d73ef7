"""The Chapter 5 -> 6 hand-over files: contract, validation, atomic writes."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.io.errors import DataFormatError
from analysis.modes import labels as L


def _table(n=4):
    return pd.DataFrame(
        {
            L.SOURCE: "synthetic_terrain",
            L.SUBJECT: ["T01"] * n,
            L.ACTIVITY: "building_route",
            L.TRIAL: "1",
            L.CYCLE: np.arange(n),
            L.START_S: np.arange(n) * 1.1 + 0.3,
            L.END_S: np.arange(n) * 1.1 + 1.4,
            L.CLUSTER: [0, 1, 2, 0],
            L.MODE: ["flat", "stair_ascent", "mode_2", "flat"],
            L.SPLIT: "train",
            L.MANUAL_LABEL: ["flat", "stair_ascent", "stair_descent", "flat"],
        }
    )


def test_round_trip_keeps_the_contract_columns_and_types(tmp_path):
    path = L.write_cycle_labels(_table().assign(extra=1), tmp_path / "l.parquet")
    back = L.read_cycle_labels(path)
    assert tuple(back.columns) == L.LABEL_COLUMNS
    assert back[L.CYCLE].dtype == np.int64 and back[L.CLUSTER].dtype == np.int64
    assert back[L.START_S].dtype == np.float64 and back[L.TRIAL].dtype == object
    assert back[L.MODE].tolist() == ["flat", "stair_ascent", "mode_2", "flat"]


@pytest.mark.parametrize(
    ("change", "column"),
    [
        (lambda d: d.drop(columns=[L.MODE]), "columns"),
        (lambda d: d.assign(split="dev"), L.SPLIT),
        (lambda d: d.assign(manual_label="ramp"), L.MANUAL_LABEL),
        (lambda d: d.assign(mode=["flat", "ramp", "flat", "flat"]), L.MODE),
        (lambda d: d.assign(mode=["flat", "stair_ascent", "mode_2", "stair_descent"]), L.MODE),  # two names, cluster 0
        (lambda d: d.assign(end_s=d[L.START_S]), L.END_S),
        (lambda d: d.assign(cycle=[0, 1, 1, 2]), L.CYCLE),  # duplicate cycle
        (lambda d: d.assign(cluster=[0, 1, 2.5, 0]), L.CLUSTER),
    ],
)
def test_broken_tables_are_refused_naming_the_column(change, column, tmp_path):
    with pytest.raises(DataFormatError, match=column):
        L.write_cycle_labels(change(_table()), tmp_path / "l.parquet")
    assert not (tmp_path / "l.parquet").exists()


def test_reader_names_the_file_and_a_missing_file_says_what_to_run(tmp_path):
    bad = tmp_path / "bad.parquet"
    _table().assign(split="dev").to_parquet(bad)
    with pytest.raises(DataFormatError, match="bad.parquet"):
        L.read_cycle_labels(bad)
    with pytest.raises(FileNotFoundError, match="modes stage"):
        L.read_cycle_labels(tmp_path / "none.parquet")


def test_a_refused_write_leaves_the_old_file(tmp_path):
    path = L.write_cycle_labels(_table(), tmp_path / "l.parquet")
    before = path.read_bytes()
    with pytest.raises(DataFormatError):
        L.write_cycle_labels(_table().assign(split="x"), path)
    assert path.read_bytes() == before and [p.name for p in tmp_path.iterdir()] == ["l.parquet"]


def test_mode_patterns_round_trip_and_percentiles(tmp_path):
    rng = np.random.default_rng(0)
    cycles = rng.normal(0, 1, (50, 101)) + np.linspace(0, 60, 101)
    modes = np.array(["flat"] * 30 + ["stair_ascent"] * 20)
    p = L.mode_patterns(cycles, modes)
    assert len(p) == 2 * 101 and (p[L.P25_DEG] <= p[L.MEAN_DEG] + 1).all() and (p[L.P25_DEG] <= p[L.P75_DEG]).all()
    flat = p[p[L.MODE] == "flat"]
    np.testing.assert_allclose(flat[L.MEAN_DEG], cycles[:30].mean(axis=0))
    assert flat[L.PERCENT].iloc[[0, -1]].tolist() == [0.0, 100.0]
    back = L.read_mode_patterns(L.write_mode_patterns(p, tmp_path / "m.parquet"))
    pd.testing.assert_frame_equal(back, p.reset_index(drop=True))
    with pytest.raises(DataFormatError, match=L.PERCENT):
        L.write_mode_patterns(p.assign(percent=p[L.PERCENT] * 2), tmp_path / "m2.parquet")
