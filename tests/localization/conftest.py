"""Fixtures of the Chapter 3 tests: a tiny course folder written with the project's own writers, and its ingest."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.io.course import ingest_course
from analysis.io.poses import write_pose_bag, write_pose_csv
from analysis.synth.course import course_scene

RATE_HZ = 60.0


def walk(x0: float, x1: float, y: float, duration_s: float, *, offset_m: float = 0.0) -> pd.DataFrame:
    """A straight walk at height 0.4 m, as a pose frame (``offset_m`` shifts x: the estimate's error)."""
    t = np.arange(0.0, duration_s, 1.0 / RATE_HZ)
    x = np.linspace(x0, x1, t.size) + offset_m
    df = pd.DataFrame(
        {"x_m": x, "y_m": y, "z_m": 0.4, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0}, index=pd.Index(t, name="time_s")
    )
    df.attrs["start_time_ns"] = 1_600_000_000 * 10**9
    return df


def write_course(root: Path, design: list[dict]) -> Path:
    """Write ``root/course`` with one bag, two CSVs and a scene per design row; returns the course folder."""
    course = root / "course"
    rows = []
    scene = course_scene()
    for d in design:
        folder = course / d["subject_id"]
        folder.mkdir(parents=True, exist_ok=True)
        stem = f"{d['subject_id']}_{d['speed']}_{d['map_laps']}laps_{d['trial']:02d}"
        truth = walk(d.get("x0", 0.2), d.get("x1", 3.0), 5.0, d.get("duration_s", 4.0))
        est = walk(d.get("x0", 0.2), d.get("x1", 3.0), 5.0, d.get("duration_s", 4.0), offset_m=d.get("offset_m", -0.1))
        write_pose_bag(folder / f"{stem}.bag", est, truth, estimate_topic="/tango/pose", truth_topic="/vicon/shank")
        write_pose_csv(folder / f"{stem}_tango.csv", est)
        write_pose_csv(folder / f"{stem}_vicon.csv", truth)
        (folder / f"{stem}_scene.json").write_text(json.dumps({"scene": scene, "info": {}}))
        files = ";".join(
            f"course/{d['subject_id']}/{stem}{s}" for s in (".bag", "_tango.csv", "_vicon.csv", "_scene.json")
        )
        rows.append(
            {
                "subject_id": d["subject_id"],
                "speed": d["speed"],
                "map_laps": d["map_laps"],
                "trial": d["trial"],
                "stem": stem,
                "files": files,
            }
        )
    pd.DataFrame(rows).to_csv(course / "trials.csv", index=False)
    return course


@pytest.fixture
def course_writer():
    """The writer of course folders (a fixture, so tests can vary the design)."""
    return write_course


@pytest.fixture
def tiny_course(tmp_path):
    """2 subjects x 1 map x 2 speeds x 1 trial: a walk from the floor over the stair ascent onto the platform."""
    design = [
        {"subject_id": s, "speed": sp, "map_laps": 8, "trial": 1}
        for s in ("S01", "S02")
        for sp in ("fast", "comfortable")
    ]
    return write_course(tmp_path, design)


def ingest(course: Path, out_dir: Path | None = None, **reading) -> Path:
    """Ingest a raw course folder (beside it, ``<course>_interim`` by default) and return the interim folder."""
    out_dir = out_dir if out_dir is not None else course.parent / f"{course.name}_interim"
    ingest_course("test_course", course, out_dir, progress=False, **reading)
    return out_dir


@pytest.fixture
def course_ingest():
    """The ingest of course folders (a fixture, so tests can ingest what they wrote)."""
    return ingest


@pytest.fixture
def tiny_interim(tiny_course):
    """:func:`tiny_course` ingested from its bags."""
    return ingest(tiny_course)
