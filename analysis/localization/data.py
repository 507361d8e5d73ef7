"""Reading the localisation course: one :class:`CourseRecording` per trial, from ROS bags or logger CSVs.

The course folder holds ``trials.csv`` (the design: ``subject_id, speed,
map_laps, trial, stem, files``) and per trial ``<stem>.bag`` (estimate and
truth topics), ``<stem>_tango.csv`` / ``<stem>_vicon.csv`` (the logger's CSV
form) and ``<stem>_scene.json`` (the scene with the region polygons). The
streams are read with :mod:`analysis.io.poses` and put on one clock with
:func:`analysis.io.poses.align_poses` (truth interpolated at the estimate's
timestamps); the truth is also kept at its own full rate, on the same clock,
for the true transition times.

Columns of :data:`DESIGN_COLUMNS` are required in ``trials.csv``; a missing
column, an unknown speed or map, or a missing file raises
:class:`~analysis.io.errors.DataFormatError` naming the file and row.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.errors import DataFormatError
from ..io.poses import align_poses, read_pose_bag, read_pose_csv
from .regions import RegionMap

__all__ = ["DESIGN_COLUMNS", "MAPS", "SPEEDS", "CourseRecording", "load_course", "map_name", "read_design"]

#: Walking-speed conditions, in the order of the figures.
SPEEDS: tuple[str, ...] = ("fast", "comfortable")
#: Map conditions: laps used to build the map -> name.
MAPS: dict[int, str] = {1: "MAP1", 4: "MAP4", 8: "MAP8"}
DESIGN_COLUMNS: tuple[str, ...] = ("subject_id", "speed", "map_laps", "trial", "stem", "files")


def map_name(map_laps: int) -> str:
    """``MAP1``, ``MAP4``, ``MAP8`` from the laps of the map.

    Examples
    --------
    >>> map_name(4)
    'MAP4'
    """
    return MAPS.get(int(map_laps), f"MAP{int(map_laps)}")


@dataclass
class CourseRecording:
    """One course trial on one clock.

    Attributes
    ----------
    subject, speed, map, trial, stem
        Identity (``map`` is ``MAP1``/``MAP4``/``MAP8``).
    estimate
        Position estimate (``x_m, y_m, z_m``, ...) indexed by ``time_s`` from the first aligned sample.
    truth
        Ground truth interpolated at the estimate's timestamps (same index).
    truth_full
        Ground truth at its own rate, ``time_s`` on the estimate's clock, within the aligned span.
    regions
        The trial's :class:`RegionMap`.
    """

    subject: str
    speed: str
    map: str
    trial: int
    stem: str
    estimate: pd.DataFrame
    truth: pd.DataFrame
    truth_full: pd.DataFrame
    regions: RegionMap

    @property
    def key(self) -> str:
        """Unique trial id ``<subject>/<stem>``."""
        return f"{self.subject}/{self.stem}"

    @property
    def duration_s(self) -> float:
        return float(self.estimate.index[-1] - self.estimate.index[0])


def read_design(course_dir: str | os.PathLike) -> pd.DataFrame:
    """``trials.csv`` of a course folder, validated (required columns, known speeds)."""
    path = Path(course_dir) / "trials.csv"
    if not path.is_file():
        raise FileNotFoundError(
            f"{path}: no course design (trials.csv); run the generate stage or point "
            "localization.course_dir at a course folder"
        )
    design = pd.read_csv(path)
    missing = [c for c in DESIGN_COLUMNS if c not in design.columns]
    if missing:
        raise DataFormatError(path, "header", f"columns {list(DESIGN_COLUMNS)}", f"missing {missing}")
    for i, r in enumerate(design.itertuples(), start=2):
        if r.speed not in SPEEDS:
            raise DataFormatError(path, f"line {i}, column 'speed'", f"one of {SPEEDS}", repr(r.speed))
    design["subject_id"] = design["subject_id"].astype(str)
    return design


def _file(course_dir: Path, files: str, suffix: str, csv: Path, line: int) -> Path:
    for f in str(files).split(";"):
        if f.endswith(suffix):
            p = course_dir.parent / f
            if not p.is_file():
                raise FileNotFoundError(f"{p}: listed in {csv} (line {line}) but missing")
            return p
    raise DataFormatError(csv, f"line {line}, column 'files'", f"a file ending in {suffix!r}", repr(files)[:80])


def _load_one(
    course_dir: Path, row, line: int, *, source: str, estimate_topic: str, truth_topic: str, max_gap_s: float
) -> CourseRecording:
    csv = course_dir / "trials.csv"
    if source == "bag":
        streams = read_pose_bag(
            _file(course_dir, row.files, ".bag", csv, line), estimate_topic=estimate_topic, truth_topic=truth_topic
        )
        est_raw, tru_raw = streams.estimate, streams.truth
    elif source == "csv":
        est_raw = read_pose_csv(_file(course_dir, row.files, "_tango.csv", csv, line))
        tru_raw = read_pose_csv(_file(course_dir, row.files, "_vicon.csv", csv, line))
    else:
        raise ValueError(f"source must be 'bag' or 'csv', got {source!r}")
    aligned = align_poses(est_raw, tru_raw, max_gap_s=max_gap_s, on_gap="drop")
    shift_s = (int(tru_raw.attrs["start_time_ns"]) - int(aligned.estimate.attrs["start_time_ns"])) / 1e9
    t_full = tru_raw.index.to_numpy(dtype=float) + shift_s
    span = (t_full >= -1e-9) & (t_full <= float(aligned.estimate.index[-1]) + 1e-9)
    truth_full = pd.DataFrame(
        tru_raw.to_numpy()[span], columns=tru_raw.columns, index=pd.Index(t_full[span], name=aligned.truth.index.name)
    )
    regions = RegionMap.from_file(_file(course_dir, row.files, "_scene.json", csv, line))
    return CourseRecording(
        str(row.subject_id),
        str(row.speed),
        map_name(row.map_laps),
        int(row.trial),
        str(row.stem),
        aligned.estimate,
        aligned.truth,
        truth_full,
        regions,
    )


def load_course(
    course_dir: str | os.PathLike,
    *,
    source: str = "bag",
    estimate_topic: str = "/tango/pose",
    truth_topic: str = "/vicon/shank",
    max_gap_s: float = 0.1,
    subjects: Sequence[str] | None = None,
    progress: bool = False,
) -> list[CourseRecording]:
    """Every trial of a course folder (design order sorted by subject, map, speed, trial).

    Parameters
    ----------
    course_dir
        Folder with ``trials.csv``.
    source
        ``"bag"`` (ROS1 bags) or ``"csv"`` (the logger CSVs).
    estimate_topic, truth_topic
        Bag topics of the estimate and the ground truth.
    max_gap_s
        Truth gaps wider than this are not interpolated across (estimate samples in them are dropped).
    subjects
        Keep only these subjects (``None``: all).
    progress
        Show a tqdm bar.

    Returns
    -------
    list of CourseRecording
    """
    from tqdm import tqdm

    course_dir = Path(course_dir)
    design = read_design(course_dir)
    design["csv_line"] = np.arange(len(design)) + 2
    if subjects is not None:
        design = design[design["subject_id"].isin([str(s) for s in subjects])]
    design = design.sort_values(["subject_id", "map_laps", "speed", "trial"], kind="stable")
    return [
        _load_one(
            course_dir,
            r,
            int(r.csv_line),
            source=source,
            estimate_topic=estimate_topic,
            truth_topic=truth_topic,
            max_gap_s=max_gap_s,
        )
        for r in tqdm(list(design.itertuples()), desc="course trials", unit="trial", disable=not progress)
    ]
