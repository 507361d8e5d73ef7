"""The localisation course as the chapter reads it: one :class:`CourseRecording` per trial, from the ingest.

The chapter reads the course's interim folder (``data/interim/<source>/``,
written by the ingest stage with :func:`analysis.io.course.ingest_course` from
the raw ROS bags or logger CSVs): per trial the aligned estimate and truth, the
full-rate truth and the scene. The format-reading part (the raw folder's
``trials.csv``, bags and CSVs) lives in :mod:`analysis.io.course`; its names
are re-exported here.

A missing index column, an unknown speed or a missing file raises
:class:`~analysis.io.errors.DataFormatError` or ``FileNotFoundError`` naming the
file and row.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ..io.course import DESIGN_COLUMNS, MAPS, SPEEDS, map_name, read_course_index, read_course_trial, read_design
from .regions import RegionMap

__all__ = [
    "DESIGN_COLUMNS",
    "MAPS",
    "SPEEDS",
    "CourseRecording",
    "load_course",
    "map_name",
    "read_design",
]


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


def load_course(
    interim_dir: str | os.PathLike,
    *,
    subjects: Sequence[str] | None = None,
    progress: bool = False,
) -> list[CourseRecording]:
    """Every trial of an ingested course folder (design order sorted by subject, map, speed, trial).

    Parameters
    ----------
    interim_dir
        The course's interim folder (``index.csv`` written by :func:`analysis.io.course.ingest_course`).
    subjects
        Keep only these subjects (``None``: all).
    progress
        Show a tqdm bar.

    Returns
    -------
    list of CourseRecording
    """
    from tqdm import tqdm

    interim_dir = Path(interim_dir)
    index = read_course_index(interim_dir)
    if subjects is not None:
        index = index[index["subject_id"].isin([str(s) for s in subjects])]
    index = index.sort_values(["subject_id", "map_laps", "speed", "trial"], kind="stable")
    out = []
    for r in tqdm(list(index.itertuples()), desc="course trials", unit="trial", disable=not progress):
        f = read_course_trial(interim_dir, r)
        out.append(
            CourseRecording(
                str(r.subject_id),
                str(r.speed),
                map_name(r.map_laps),
                int(r.trial),
                str(r.stem),
                f.estimate,
                f.truth,
                f.truth_full,
                RegionMap.from_file(f.scene_path),
            )
        )
    return out


def course_reading(interim_dir: str | os.PathLike) -> dict[str, object]:
    """How the ingest read the course's raw streams (``source``, topics, ``max_gap_s``), one value per key.

    Raises
    ------
    DataFormatError
        When the trials of the index were read differently.
    """
    from ..io.course import READING_COLUMNS
    from ..io.errors import DataFormatError

    index = read_course_index(interim_dir)
    out: dict[str, object] = {}
    for k, col in READING_COLUMNS.items():
        values = index[col].unique().tolist()
        if len(values) != 1:
            raise DataFormatError(Path(interim_dir) / "index.csv", f"column {col!r}", "one value", repr(values))
        out[k] = values[0]
    return out
