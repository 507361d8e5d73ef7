"""Writing the cohorts: formats the readers read, sidecars, determinism to the byte."""

from __future__ import annotations

import hashlib

import pandas as pd
import pytest

from analysis.io.lab import LabDataset
from analysis.io.mvnx import MvnxDataset, read_mvnx
from analysis.synth import cohort
from analysis.synth.params import CoordinationCohortParams, TerrainCohortParams


def _small_jobs():
    coord = CoordinationCohortParams(
        n_corridor=1, n_stairs=1, n_champ=1, trial_minutes=(0.25, 0.3), treadmill_minutes=0.2
    )
    terr = TerrainCohortParams(n_subjects=2, trial_minutes=(0.4, 0.5), formats=["lab", "mvnx"])
    return cohort.coordination_jobs(coord, 7) + cohort.terrain_jobs(terr, 7, "D")


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    root = tmp_path_factory.mktemp("raw")
    manifest = cohort.write_cohorts(_small_jobs(), root, n_jobs=1)
    return root, manifest


def _hashes(root):
    return {
        p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file()
    }


def test_jobs_cover_the_cohort_design():
    jobs = _small_jobs()
    acts = [j.activity for j in jobs if j.cohort == "coordination"]
    assert acts == ["corridor_walking", "stairs", "champ_edgren", "champ_illinois", "champ_ttest", "treadmill"]
    assert [j.subject_id for j in jobs if j.activity == "treadmill"] == ["U001"]
    terrain = [j for j in jobs if j.cohort == "terrain"]
    assert [j.building for j in terrain] == [None, "D"]
    assert len({j.seed for j in jobs}) == len(jobs)


def test_written_files_are_read_by_the_readers(written):
    root, manifest = written
    hd = MvnxDataset(root / "coordination" / "hd", data_source="synthetic cohort")
    assert len(hd) == 6 and set(hd.index["subject"]) == {"C001", "C002", "C003", "U001"}
    tr = hd.subset(activity="stairs").trial
    assert tr.metadata["height_m"] > 1.4 and tr.n_frames > 500
    rt = read_mvnx(root / "coordination" / "realtime" / "C001" / "corridor_walking" / "C001_corridor_walking_1.mvnx")
    assert rt.n_frames == hd.subset(subject="C001").trial.n_frames
    lab = LabDataset(root / "terrain" / "lab", data_source="synthetic cohort")
    assert len(lab) == 2
    t = lab[0].trial
    assert t.labels is None or "terrain" not in t.labels.columns  # no ground truth inside the raw export
    assert t.metadata["height_m"] > 1.4
    assert (manifest["cohort"] == "terrain").sum() == 2
    assert (root / "coordination" / "trials.csv").is_file()


def test_sidecars_hold_route_and_truth(written):
    root, _ = written
    mv = root / "coordination" / "hd" / "C002" / "stairs" / "C002_stairs_1.mvnx"
    truth = cohort.read_truth(cohort.truth_path_for(mv))
    assert {"terrain", "right_heel_strike", "x_m", "z_m"} <= set(truth.columns)
    assert (mv.parent / "C002_stairs_1.route.json").is_file()
    lab_truth = cohort.read_truth(cohort.truth_path_for(root / "terrain" / "lab" / "T01" / "building_route" / "1"))
    assert {"flat_classroom", "stair_ascent"} <= set(lab_truth["terrain"])


@pytest.fixture(scope="module")
def written_again(tmp_path_factory):
    root = tmp_path_factory.mktemp("raw2")
    cohort.write_cohorts(_small_jobs(), root, n_jobs=2)
    return root


def test_same_parameters_give_byte_identical_files(written, written_again):
    """Every raw file, head-camera videos included, is byte-identical across runs (and process layouts)."""
    root, _ = written
    a, b = _hashes(root), _hashes(written_again)
    assert a == b and any(k.endswith("world.mp4") for k in a)


def test_manifest_lists_subject_anthropometrics(written):
    _, manifest = written
    assert {"subject_height_m", "subject_preferred_speed_m_s", "duration_s", "files"} <= set(manifest.columns)
    assert isinstance(manifest, pd.DataFrame)
