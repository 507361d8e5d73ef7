"""Head-camera frames on the kinematics clock, their gait-cycle labels, transitions and manual labels.

Sections 6.2.3 and 6.2.4 of the dissertation:

* the world camera is sampled at 5 Hz (:func:`sample_trial_frames`) and each
  sampled frame is placed on the kinematics clock (the synthetic cohort's
  ``suit_sync.json`` gives how long before the suit the camera started) and
  matched to its kinematic frame with :func:`analysis.io.sync.match_video_to_kinematics`;
* every frame inside a gait cycle gets that cycle's cluster label
  (:func:`tag_frames_with_cycles`; about 5 frames per cycle);
* frames in the window before each change of the label are *transition*
  frames (:func:`transition_mask`): left out of training and of the
  steady-state accuracy;
* the unseen subject's frames carry manual labels; here the synthetic cohort's
  terrain ground truth plays that role (:func:`manual_labels_at`).

Frame tables are DataFrames with the column names below.

Examples
--------
>>> import pandas as pd
>>> cycles = pd.DataFrame({"start_s": [0.0, 1.0, 2.0], "end_s": [1.0, 2.0, 3.0],
...                        "cycle": [0, 1, 2], "cluster": [0, 0, 1], "mode": ["flat", "flat", "stair_ascent"]})
>>> tagged = tag_frames_with_cycles([0.0, 0.8, 1.0, 2.4, 3.0], cycles)
>>> tagged["mode"].tolist()
['flat', 'flat', 'flat', 'stair_ascent', '']
>>> transition_mask([0.0, 0.8, 1.0, 2.4, 3.0], tagged["mode"], window_s=1.5).tolist()
[False, False, True, False, False]
"""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ..io.errors import DataFormatError
from ..io.pupil import PupilVideo, read_pupil
from ..io.sync import match_video_to_kinematics

__all__ = [
    "CLASS_NAMES",
    "CYCLE",
    "CLUSTER",
    "FRAME",
    "KIN_INDEX",
    "MANUAL",
    "MODE",
    "SUBJECT",
    "SYNC_FILE",
    "TERRAIN_TO_CLASS",
    "TIME",
    "TRANSITION",
    "VIDEO_TIME",
    "manual_labels_at",
    "read_camera_offset",
    "sample_trial_frames",
    "tag_frames_with_cycles",
    "transition_mask",
]

# --------------------------------------------------------------------------- frame-table columns
#: Subject of the frame.
SUBJECT = "subject"
#: Index of the frame in the trial's recording (``world.mp4`` order).
FRAME = "frame"
#: Seconds from the camera's recording start.
VIDEO_TIME = "video_time_s"
#: Seconds on the kinematics clock (from the suit's first frame).
TIME = "time_s"
#: Index of the matched kinematic frame.
KIN_INDEX = "kin_index"
#: Gait cycle containing the frame (-1: none).
CYCLE = "cycle"
#: Cluster label of that cycle (-1: none).
CLUSTER = "cluster"
#: Mode name of that cycle ("" when no cycle contains the frame).
MODE = "mode"
#: The frame lies in the window before a change of the label.
TRANSITION = "transition"
#: The manual label (here: the terrain ground truth mapped to the three classes).
MANUAL = "manual_label"

#: The three terrain classes of the dissertation's manual labels.
CLASS_NAMES: tuple[str, ...] = ("flat", "stair_ascent", "stair_descent")
#: Ground-truth terrains of the synthetic cohort -> manual class. Everything walked on
#: level ground (classroom, corridor, the door, the 2-3 steps of landing between
#: flights, standing) is flat ground, as in the dissertation's labelling.
TERRAIN_TO_CLASS: dict[str, str] = {
    "flat_corridor": "flat",
    "flat_classroom": "flat",
    "landing": "flat",
    "door": "flat",
    "standing": "flat",
    "platform": "flat",
    "stair_ascent": "stair_ascent",
    "stair_descent": "stair_descent",
}

#: The synthetic cohort's camera-to-suit note beside a Pupil recording.
SYNC_FILE = "suit_sync.json"
SYNC_OFFSET_KEY = "camera_start_offset_s"


def read_camera_offset(folder: str | os.PathLike) -> float:
    """How long (s) before the suit the camera started: ``suit_sync.json``'s ``camera_start_offset_s``.

    Kinematics time = video time (from the recording start) - this offset.

    Raises
    ------
    DataFormatError
        The file is missing, not JSON, or has no finite number under the key.
    """
    path = Path(folder) / SYNC_FILE
    if not path.is_file():
        raise DataFormatError(path, "file", f"a JSON note with {SYNC_OFFSET_KEY!r} (camera-to-suit offset)", "no file")
    try:
        note = json.loads(path.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise DataFormatError(path, "file", "a JSON object", f"invalid JSON ({err})") from None
    value = note.get(SYNC_OFFSET_KEY) if isinstance(note, dict) else None
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise DataFormatError(path, f"field {SYNC_OFFSET_KEY!r}", "a finite number (seconds)", repr(value))
    return float(value)


def sample_trial_frames(
    video_folder: str | os.PathLike,
    kin_times_s: np.ndarray,
    *,
    rate_hz: float,
    subject: str = "",
    camera_offset_s: float | None = None,
) -> tuple[pd.DataFrame, PupilVideo]:
    """The frames of one recording sampled at ``rate_hz`` and matched to the kinematics clock.

    Parameters
    ----------
    video_folder
        Pupil recording folder (``world.mp4``, timestamps, ``info.player.json``).
    kin_times_s
        The trial's kinematic frame times (seconds from the suit's start).
    rate_hz
        Sampling rate of the frames (5 Hz in the study).
    subject
        Written into the :data:`SUBJECT` column.
    camera_offset_s
        Camera start before the suit (s); read from ``suit_sync.json`` when ``None``.

    Returns
    -------
    frames : DataFrame
        One row per kept frame: :data:`SUBJECT`, :data:`FRAME` (index in the
        returned video), :data:`VIDEO_TIME`, :data:`TIME`, :data:`KIN_INDEX`.
        Frames before the suit started or after it stopped are dropped.
    video : PupilVideo
        The sampled recording; ``video.frame(frames[FRAME][i])`` is row ``i``'s image.
    """
    folder = Path(video_folder)
    offset = read_camera_offset(folder) if camera_offset_s is None else float(camera_offset_s)
    video = read_pupil(folder, target_rate_hz=rate_hz)
    video_t = np.asarray(video.timestamps_s, dtype=np.float64)
    sync = match_video_to_kinematics(video_t - offset, np.asarray(kin_times_s, dtype=np.float64), path=folder)
    frames = pd.DataFrame(
        {
            SUBJECT: subject,
            FRAME: sync.video_index,
            VIDEO_TIME: video_t[sync.video_index],
            TIME: video_t[sync.video_index] - offset,
            KIN_INDEX: sync.kin_index,
        }
    )
    return frames, video


def tag_frames_with_cycles(times_s: Sequence[float] | np.ndarray, cycles: pd.DataFrame) -> pd.DataFrame:
    """Give every frame the label of the gait cycle that contains it.

    A cycle covers ``[start_s, end_s)``: a frame exactly at a boundary belongs
    to the cycle that *starts* there (the heel strike opens the new cycle), and a
    frame at the end of the last cycle, in a gap between cycles or outside all
    of them gets no label (``cycle = cluster = -1``, ``mode = ""``).

    Parameters
    ----------
    times_s
        Frame times on the kinematics clock.
    cycles
        One trial's cycles: ``start_s``, ``end_s``, ``cycle``, ``cluster``,
        ``mode`` (the Chapter 5 labels file's columns).

    Returns
    -------
    DataFrame
        :data:`CYCLE`, :data:`CLUSTER`, :data:`MODE`, one row per frame, in order.

    Raises
    ------
    ValueError
        Cycles overlap or have ``end_s <= start_s``.
    """
    t = np.asarray(times_s, dtype=np.float64)
    c = cycles.sort_values("start_s")
    starts, ends = c["start_s"].to_numpy(np.float64), c["end_s"].to_numpy(np.float64)
    if np.any(ends <= starts):
        raise ValueError("gait cycles need end_s > start_s")
    if np.any(starts[1:] < ends[:-1] - 1e-9):
        k = int(np.flatnonzero(starts[1:] < ends[:-1] - 1e-9)[0])
        raise ValueError(
            f"gait cycles overlap: one ends at {ends[k]:.3f} s after the next starts at {starts[k + 1]:.3f} s"
        )
    idx = np.searchsorted(starts, t, side="right") - 1
    inside = (idx >= 0) & (t < ends[np.clip(idx, 0, None)]) if starts.size else np.zeros(t.size, bool)
    safe = np.clip(idx, 0, None)
    pick = lambda col, fill: np.where(inside, c[col].to_numpy()[safe] if starts.size else fill, fill)  # noqa: E731
    return pd.DataFrame(
        {
            CYCLE: pick("cycle", -1).astype(np.int64),
            CLUSTER: pick("cluster", -1).astype(np.int64),
            MODE: pick("mode", "").astype(object),
        }
    )


def transition_mask(
    times_s: Sequence[float] | np.ndarray, labels: Sequence | np.ndarray | pd.Series, *, window_s: float
) -> np.ndarray:
    """Frames in the ``window_s`` before each change of the label (the dissertation's 3 s).

    The label changes at the time of the first frame that carries the new
    label; frames with ``t_change - window_s <= t < t_change`` are transition
    frames. Unlabelled frames (``""``, ``None`` or NaN) are skipped when looking
    for changes (a stop between two flat cycles is no change) and are never
    marked themselves.

    Parameters
    ----------
    times_s
        Increasing frame times (one trial).
    labels
        Label per frame.
    window_s
        Length of the window before each change (>= 0).

    Returns
    -------
    ndarray of bool
    """
    if window_s < 0:
        raise ValueError(f"window_s must be >= 0, got {window_s}")
    t = np.asarray(times_s, dtype=np.float64)
    lab = pd.Series(labels).reset_index(drop=True)
    if lab.size != t.size:
        raise ValueError(f"{t.size} times but {lab.size} labels")
    valid = (~lab.isna() & (lab.astype(str) != "")).to_numpy()
    vi = np.flatnonzero(valid)
    vals = lab.to_numpy()[vi]
    changes = t[vi[1:][vals[1:] != vals[:-1]]] if vi.size > 1 else np.empty(0)
    mask = np.zeros(t.size, dtype=bool)
    for tc in changes:
        mask |= (t >= tc - window_s) & (t < tc)
    return mask & valid


def manual_labels_at(
    truth: pd.DataFrame, times_s: Sequence[float] | np.ndarray, *, path: str | os.PathLike = ""
) -> np.ndarray:
    """The manual label (terrain ground truth mapped by :data:`TERRAIN_TO_CLASS`) at each frame time.

    Parameters
    ----------
    truth
        A trial's manual labels (:func:`analysis.io.interim.read_trial_labels`; for the synthetic
        cohort the generator's ground truth): index ``time_s``, column ``terrain``.
    times_s
        Frame times on the kinematics clock; the nearest truth row is used.
    path
        Named in errors.

    Raises
    ------
    DataFormatError
        No ``terrain`` column, or a terrain the mapping does not know.

    Examples
    --------
    >>> truth = pd.DataFrame({"terrain": ["flat_corridor", "landing", "stair_ascent"]},
    ...                      index=pd.Index([0.0, 0.5, 1.0], name="time_s"))
    >>> manual_labels_at(truth, [0.1, 0.6, 0.9]).tolist()
    ['flat', 'flat', 'stair_ascent']
    """
    if "terrain" not in truth.columns:
        raise DataFormatError(path or "<truth>", "columns", "a 'terrain' column", f"{list(truth.columns)}")
    tt = np.asarray(truth.index, dtype=np.float64)
    t = np.asarray(times_s, dtype=np.float64)
    hi = np.clip(np.searchsorted(tt, t), 0, tt.size - 1)
    lo = np.clip(hi - 1, 0, tt.size - 1)
    nearest = np.where(np.abs(tt[hi] - t) < np.abs(t - tt[lo]), hi, lo)
    terrain = truth["terrain"].to_numpy()[nearest]
    unknown = sorted(set(terrain) - set(TERRAIN_TO_CLASS))
    if unknown:
        raise DataFormatError(
            path or "<truth>", "column 'terrain'", f"one of {sorted(TERRAIN_TO_CLASS)}", repr(unknown[0])
        )
    return np.array([TERRAIN_TO_CLASS[x] for x in terrain], dtype=object)
