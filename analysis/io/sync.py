"""Match camera frames to suit (kinematic) frames on a common clock.

Both inputs are timestamps in seconds on the *same* clock (e.g. the head
camera's :attr:`~analysis.io.pupil.PupilVideo.unix_time_s` and the suit's
unix-time stamps); converting clocks is the caller's job.

Each video frame is matched to the kinematic frame nearest in time (the earlier
one on a tie). A match is accepted when it is within ``tolerance_s``; by
default that is half the median kinematic interval plus 10 % of that interval
as slack for timestamp jitter, i.e. ``0.6 * median(diff(kin_times_s))``.

What the lab hit, and what happens:

* the camera started before the suit: the leading video frames (earlier than
  the first kinematic frame by more than the tolerance) are dropped, logged and
  counted in :attr:`SyncResult.n_leading_dropped`;
* the suit stopped before the camera: likewise for the trailing frames
  (:attr:`SyncResult.n_trailing_dropped`);
* no overlap at all (recordings mis-named): :class:`~analysis.io.errors.DataFormatError`
  giving both time ranges;
* video frames inside the overlap with no kinematic frame within the
  tolerance (the suit dropped frames: a kinematic gap wider than the
  tolerance around a video frame): :class:`~analysis.io.errors.DataFormatError`
  giving the video frames and the kinematic gap. Nothing is interpolated.

Examples
--------
>>> kin = np.arange(0, 2, 0.01)            # suit at 100 Hz, 0 to 1.99 s
>>> video = np.arange(-0.5, 2.5, 0.2)      # camera at 5 Hz, started 0.5 s early
>>> res = match_video_to_kinematics(video, kin)
>>> res.n_leading_dropped, res.n_trailing_dropped, res.video_index[:2].tolist(), res.kin_index[:2].tolist()
(3, 2, [3, 4], [10, 30])
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass

import numpy as np

from .errors import DataFormatError
from .trial import check_timestamps

__all__ = ["DEFAULT_SLACK", "SyncResult", "match_video_to_kinematics"]

logger = logging.getLogger(__name__)

#: Slack added to half a kinematic interval for the default tolerance (as a
#: fraction of the interval).
DEFAULT_SLACK = 0.1


@dataclass(frozen=True)
class SyncResult:
    """Which kinematic frame each kept video frame belongs to.

    Attributes
    ----------
    video_index
        Indices of the matched video frames (contiguous and increasing).
    kin_index
        For each of them, the index of the nearest kinematic frame.
    n_leading_dropped
        Video frames before the suit started (dropped).
    n_trailing_dropped
        Video frames after the suit stopped (dropped).
    max_abs_offset_s
        Largest ``|video time - matched kinematic time|``.
    tolerance_s
        The tolerance used.
    """

    video_index: np.ndarray
    kin_index: np.ndarray
    n_leading_dropped: int
    n_trailing_dropped: int
    max_abs_offset_s: float
    tolerance_s: float = float("nan")

    @property
    def n_matched(self) -> int:
        return int(self.video_index.size)


def _span(t: np.ndarray) -> str:
    return f"{t[0]:.3f} s to {t[-1]:.3f} s"


def match_video_to_kinematics(
    video_times_s: np.ndarray,
    kin_times_s: np.ndarray,
    *,
    tolerance_s: float | None = None,
    path: str | os.PathLike | None = None,
) -> SyncResult:
    """Match every video frame to its nearest kinematic frame (see the module docstring).

    Parameters
    ----------
    video_times_s, kin_times_s
        Strictly increasing frame times in seconds on one clock.
    tolerance_s
        Largest accepted offset; default ``(0.5 + DEFAULT_SLACK) *`` the median
        kinematic interval.
    path
        The trial or file named in log messages and errors.

    Returns
    -------
    SyncResult

    Raises
    ------
    DataFormatError
        Timestamps not strictly increasing, no overlap, or unmatched video
        frames inside the overlap.
    """
    where = os.fspath(path) if path is not None else "<video/kinematics pair>"
    v = np.asarray(video_times_s, dtype=np.float64)
    k = np.asarray(kin_times_s, dtype=np.float64)
    check_timestamps(v, where, what="video timestamps")
    check_timestamps(k, where, what="kinematic timestamps")
    if tolerance_s is None:
        if k.size < 2:
            raise ValueError(f"{where}: one kinematic frame gives no interval; pass tolerance_s")
        tol = (0.5 + DEFAULT_SLACK) * float(np.median(np.diff(k)))
    else:
        tol = float(tolerance_s)
        if not tol >= 0:
            raise ValueError(f"tolerance_s must be >= 0, got {tolerance_s}")

    first = int(np.searchsorted(v, k[0] - tol, side="left"))  # v[:first] before the suit
    stop = int(np.searchsorted(v, k[-1] + tol, side="right"))  # v[stop:] after the suit
    if first >= stop:
        raise DataFormatError(
            where,
            "time ranges",
            "video and kinematics that overlap in time",
            f"video {_span(v)} and kinematics {_span(k)} with no common time (mis-named recordings?)",
        )
    n_lead, n_trail = first, int(v.size - stop)
    if n_lead:
        logger.warning(
            "%s: camera started before the suit: dropped %d leading video frame(s) (%s; suit starts at %.3f s)",
            where,
            n_lead,
            _span(v[:first]),
            k[0],
        )
    if n_trail:
        logger.warning(
            "%s: suit stopped before the camera: dropped %d trailing video frame(s) (%s; suit stops at %.3f s)",
            where,
            n_trail,
            _span(v[stop:]),
            k[-1],
        )

    vv = v[first:stop]
    hi = np.clip(np.searchsorted(k, vv), 0, k.size - 1)
    lo = np.clip(hi - 1, 0, k.size - 1)
    nearest = np.where(np.abs(k[hi] - vv) < np.abs(vv - k[lo]), hi, lo)
    offsets = np.abs(k[nearest] - vv)
    bad = np.flatnonzero(offsets > tol)
    if bad.size:
        i0 = int(bad[0])
        # The run of unmatched frames that starts at i0 lies in one kinematic gap.
        run = bad[: int(np.argmax(np.r_[np.diff(bad) != 1, True])) + 1]
        g_hi = int(np.searchsorted(k, vv[i0]))
        g_lo = g_hi - 1
        raise DataFormatError(
            where,
            f"video frames {first + run[0]} to {first + run[-1]} ({vv[run[0]]:.3f} s to {vv[run[-1]]:.3f} s)",
            f"a kinematic frame within {tol:.4f} s of every video frame inside the overlap",
            f"none: the kinematics jump from {k[g_lo]:.3f} s to {k[g_hi]:.3f} s "
            f"(a {k[g_hi] - k[g_lo]:.3f} s gap; dropped suit frames?); "
            f"{bad.size} unmatched video frame(s) in all",
        )
    return SyncResult(
        video_index=np.arange(first, stop, dtype=np.int64),
        kin_index=nearest.astype(np.int64),
        n_leading_dropped=n_lead,
        n_trailing_dropped=n_trail,
        max_abs_offset_s=float(offsets.max()),
        tolerance_s=tol,
    )
