"""Localisation poses: Project Tango estimates and Vicon ground truth (Chapter 3).

Two raw forms are read and written:

* **ROS1 bags** (:func:`read_pose_bag`, :func:`write_pose_bag`) read with
  ``rosbags``. Supported message types: ``geometry_msgs/PoseStamped``,
  ``geometry_msgs/TransformStamped`` (what ``vicon_bridge`` publishes),
  ``geometry_msgs/PoseWithCovarianceStamped``, ``nav_msgs/Odometry`` and
  ``tf2_msgs/TFMessage`` / ``tf/tfMessage`` (pick one ``child_frame_id``).
  The time of a message is its header stamp (``sec + nanosec``), not the
  time the bag recorded it, unless ``time_source="bag"``.
* **The logger's CSV** (:func:`read_pose_csv`, :func:`write_pose_csv`): one
  pose per line, ``status, secs, nsecs, tx, ty, tz, qx, qy, qz, qw, counter``,
  with or without a header line.

Pose DataFrames
---------------
Index ``time_s`` (float seconds), columns
:data:`~analysis.io.constants.POSE_COLUMNS` (metres; unit quaternion, scalar
last). ``time_s`` counts from ``df.attrs["start_time_ns"]`` (an int, nanoseconds
on the source clock: ROS time, i.e. unix time) which is also given as
``df.attrs["start_time_s"]``. The streams of one bag share one start (the
earliest stamp of the streams read), so they are on one clock;
:func:`align_poses` re-bases both on the first common time.

Examples
--------
>>> import tempfile, os
>>> t = np.arange(5) * 0.1
>>> df = pd.DataFrame({"x_m": t, "y_m": 0.0, "z_m": 1.0, "qx": 0.0, "qy": 0.0, "qz": 0.0, "qw": 1.0},
...                   index=pd.Index(t, name="time_s"))
>>> tmp = tempfile.TemporaryDirectory()
>>> path = os.path.join(tmp.name, "walk.bag")
>>> write_pose_bag(path, df, df, estimate_topic="/tango/pose", truth_topic="/vicon/tablet/tablet",
...                start_time_s=1_500_000_000.0)
>>> streams = read_pose_bag(path, estimate_topic="/tango/pose", truth_topic="/vicon/tablet/tablet")
>>> streams.estimate.index.tolist(), streams.truth.attrs["start_time_ns"]
([0.0, 0.1, 0.2, 0.3, 0.4], 1500000000000000000)
>>> tmp.cleanup()
"""

from __future__ import annotations

import logging
import os
import uuid
from collections.abc import Collection
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from rosbags.rosbag1 import Reader, ReaderError, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from scipy.spatial.transform import Rotation, Slerp

from .constants import POSE_COLUMNS, TIME_INDEX
from .errors import DataFormatError
from .trial import PoseStreams, check_timestamps

__all__ = [
    "CSV_COLUMNS",
    "VALID_STATUS",
    "align_poses",
    "read_pose_bag",
    "read_pose_csv",
    "write_pose_bag",
    "write_pose_csv",
]

logger = logging.getLogger(__name__)

#: Columns of the logger's CSV, in order.
CSV_COLUMNS: tuple[str, ...] = ("status", "secs", "nsecs", "tx", "ty", "tz", "qx", "qy", "qz", "qw", "counter")

#: Status values of a valid pose: Tango's ``TANGO_POSE_VALID`` is 1 (0 is
#: initialising, 2 invalid, 3 unknown). Integers compare numerically, names
#: case-insensitively.
VALID_STATUS: tuple[int | str, ...] = (1, "TANGO_POSE_VALID", "POSE_VALID")

#: Largest accepted deviation of a quaternion's norm from 1.
QUATERNION_NORM_TOLERANCE = 1e-2

_TF_TYPES = ("tf2_msgs/msg/TFMessage", "tf/msg/tfMessage")
_TF_DEF = "geometry_msgs/TransformStamped[] transforms"
_SINGLE_TYPES = {
    "geometry_msgs/msg/PoseStamped": lambda m: (m.pose.position, m.pose.orientation),
    "geometry_msgs/msg/TransformStamped": lambda m: (m.transform.translation, m.transform.rotation),
    "geometry_msgs/msg/PoseWithCovarianceStamped": lambda m: (m.pose.pose.position, m.pose.pose.orientation),
    "nav_msgs/msg/Odometry": lambda m: (m.pose.pose.position, m.pose.pose.orientation),
}
SUPPORTED_MSGTYPES: tuple[str, ...] = (*_SINGLE_TYPES, *_TF_TYPES)


# --------------------------------------------------------------------------- helpers


def _tmp_sibling(path: Path) -> Path:
    """A unique hidden name next to ``path`` (same filesystem, so ``os.replace`` is atomic)."""
    return path.with_name(f".{path.name}.{uuid.uuid4().hex}.tmp")


def _pose_frame(t_ns: np.ndarray, start_ns: int, values: np.ndarray, attrs: dict[str, Any]) -> pd.DataFrame:
    index = pd.Index((t_ns - start_ns) / 1e9, name=TIME_INDEX)
    df = pd.DataFrame(values, index=index, columns=list(POSE_COLUMNS))
    df.attrs.update({"start_time_ns": int(start_ns), "start_time_s": int(start_ns) / 1e9, **attrs})
    return df


def _check_quaternions(q: np.ndarray, path: os.PathLike | str, where) -> None:
    norm = np.linalg.norm(q, axis=1)
    bad = np.flatnonzero(~(np.abs(norm - 1.0) <= QUATERNION_NORM_TOLERANCE))
    if bad.size:
        raise DataFormatError(
            path,
            where(int(bad[0])),
            f"a unit quaternion (norm 1 +/- {QUATERNION_NORM_TOLERANCE:g})",
            f"norm {norm[bad[0]]:.6g} ({bad.size} such rows)",
        )


def _check_pose_df(df: pd.DataFrame, name: str) -> None:
    missing = [c for c in POSE_COLUMNS if c not in df.columns]
    if missing:
        raise ValueError(f"{name} lacks columns {missing}; expected {POSE_COLUMNS}")
    check_timestamps(df.index.to_numpy(dtype=np.float64), name, what="time_s")


def _absolute_ns(df: pd.DataFrame, start_time_s: float | None, name: str) -> np.ndarray:
    if start_time_s is not None:
        base = round(float(start_time_s) * 1e9)
    elif "start_time_ns" in df.attrs:
        base = int(df.attrs["start_time_ns"])
    else:
        raise ValueError(f"{name}: no df.attrs['start_time_ns']; pass start_time_s (the absolute time of time_s == 0)")
    t = base + np.round(df.index.to_numpy(dtype=np.float64) * 1e9).astype(np.int64)
    if t[0] < 0 or t[-1] >= 2**32 * 10**9:
        raise ValueError(f"{name}: absolute times must lie in [0, 2**32) s for ROS1 time, got {t[0] / 1e9} s")
    return t


# --------------------------------------------------------------------------- bags


def _typestore():
    store = get_typestore(Stores.ROS1_NOETIC)
    store.register(get_types_from_msg(_TF_DEF, _TF_TYPES[0]))
    return store


def read_pose_bag(
    path: str | os.PathLike,
    *,
    estimate_topic: str,
    truth_topic: str | None = None,
    estimate_frame: str | None = None,
    truth_frame: str | None = None,
    time_source: str = "header",
) -> PoseStreams:
    """Read the estimate (and ground-truth) pose streams of a ROS1 bag.

    Parameters
    ----------
    path
        The ``.bag`` file.
    estimate_topic, truth_topic
        Topic names (``truth_topic`` optional). Both may be the same TF topic
        when ``estimate_frame`` and ``truth_frame`` pick different frames.
    estimate_frame, truth_frame
        For TF topics only: the ``child_frame_id`` to keep; may be omitted
        when the topic carries a single child frame.
    time_source
        ``"header"`` (default): the header stamp; ``"bag"``: the time the bag
        recorded the message.

    Returns
    -------
    PoseStreams
        ``truth`` is ``None`` without ``truth_topic``. Both frames share one
        ``attrs["start_time_ns"]`` (the earliest stamp) and carry
        ``attrs["topic"]`` and ``attrs["msgtype"]``.

    Raises
    ------
    FileNotFoundError
        No such file.
    DataFormatError
        Not a readable bag, topic missing (the message lists the bag's
        topics), unsupported message type, no messages, unset (zero) or
        non-increasing stamps, or non-unit quaternions.
    """
    path = Path(path)
    if time_source not in ("header", "bag"):
        raise ValueError(f"time_source must be 'header' or 'bag', got {time_source!r}")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such bag file")
    wanted = [("estimate", estimate_topic, estimate_frame)]
    if truth_topic is not None:
        wanted.append(("truth", truth_topic, truth_frame))
    store = _typestore()
    try:
        reader = Reader(path)
        reader.open()
    except ReaderError as err:
        raise DataFormatError(
            path, "file", "an indexed ROS1 bag (format 2.0)", f"one rosbags cannot open ({err})"
        ) from None
    try:
        topics = reader.topics
        listing = ", ".join(f"{t} ({info.msgtype})" for t, info in sorted(topics.items())) or "no topics"
        for _, topic, _ in wanted:
            if topic not in topics:
                raise DataFormatError(path, f"topic {topic!r}", "a topic of the bag", f"only {listing}")
            msgtype = topics[topic].msgtype
            if msgtype not in SUPPORTED_MSGTYPES:
                raise DataFormatError(
                    path, f"topic {topic!r}", f"messages of type {', '.join(SUPPORTED_MSGTYPES)}", repr(msgtype)
                )
            if topics[topic].msgcount == 0:
                raise DataFormatError(path, f"topic {topic!r}", "at least one message", "none")
            if msgtype == _TF_TYPES[1] and msgtype not in store.types:
                store.register(get_types_from_msg(_TF_DEF, msgtype))
        connections = [c for t in dict.fromkeys(w[1] for w in wanted) for c in topics[t].connections]
        raw: dict[str, list[tuple[str, int, int, Any]]] = {t: [] for t in dict.fromkeys(w[1] for w in wanted)}
        for n, (conn, bag_ns, data) in enumerate(reader.messages(connections=connections)):
            try:
                msg = store.deserialize_ros1(data, conn.msgtype)
            except Exception as err:
                raise DataFormatError(
                    path, f"message {n} on {conn.topic!r}", f"a valid {conn.msgtype}", repr(err)
                ) from None
            if conn.msgtype in _TF_TYPES:
                for tf in msg.transforms:
                    raw[conn.topic].append(
                        (
                            tf.child_frame_id,
                            _stamp_ns(tf.header),
                            bag_ns,
                            (tf.transform.translation, tf.transform.rotation),
                        )
                    )
            else:
                raw[conn.topic].append(("", _stamp_ns(msg.header), bag_ns, _SINGLE_TYPES[conn.msgtype](msg)))
    except ReaderError as err:
        raise DataFormatError(path, "messages", "a readable ROS1 bag", f"a damaged one ({err})") from None
    finally:
        reader.close()

    streams: dict[str, tuple[np.ndarray, np.ndarray, dict[str, Any]]] = {}
    for role, topic, frame in wanted:
        rows = raw[topic]
        msgtype = topics[topic].msgtype
        if msgtype in _TF_TYPES:
            frames = sorted(set(r[0] for r in rows))
            if frame is None:
                if len(frames) != 1:
                    raise DataFormatError(
                        path, f"topic {topic!r}", f"one child frame (or pass {role}_frame)", f"child frames {frames}"
                    )
                frame = frames[0]
            rows = [r for r in rows if r[0] == frame]
            if not rows:
                raise DataFormatError(
                    path, f"topic {topic!r}", f"transforms with child_frame_id {frame!r}", f"only child frames {frames}"
                )
        t_ns = np.array([r[1] if time_source == "header" else r[2] for r in rows], dtype=np.int64)
        values = np.array([[p.x, p.y, p.z, q.x, q.y, q.z, q.w] for *_, (p, q) in rows], dtype=np.float64)
        label = f"{topic!r}" + (f" frame {frame!r}" if frame else "")
        zero = np.flatnonzero(t_ns == 0)
        if zero.size:
            raise DataFormatError(
                path, f"{label} message {zero[0]}", "a set header stamp", "0 (unset; read with time_source='bag')"
            )
        dt = np.diff(t_ns)
        bad = np.flatnonzero(dt <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise DataFormatError(
                path,
                f"{label} message {i}",
                f"{time_source} stamps strictly increasing",
                f"{t_ns[i] / 1e9:.9f} s after {t_ns[i - 1] / 1e9:.9f} s ({'duplicated' if dt[i - 1] == 0 else 'decreasing'})",
            )
        _check_quaternions(values[:, 3:], path, lambda i, label=label: f"{label} message {i}")
        attrs = {"topic": topic, "msgtype": msgtype, "source_path": os.fspath(path)}
        if frame:
            attrs["child_frame_id"] = frame
        streams[role] = (t_ns, values, attrs)

    start = min(int(s[0][0]) for s in streams.values())
    dfs = {role: _pose_frame(t_ns, start, values, attrs) for role, (t_ns, values, attrs) in streams.items()}
    return PoseStreams(dfs["estimate"], dfs.get("truth"))


def _stamp_ns(header: Any) -> int:
    return int(header.stamp.sec) * 10**9 + int(header.stamp.nanosec)


def write_pose_bag(
    path: str | os.PathLike,
    estimate_df: pd.DataFrame,
    truth_df: pd.DataFrame | None,
    *,
    estimate_topic: str,
    truth_topic: str | None = None,
    msgtype: str = "PoseStamped",
    frame_id: str = "world",
    child_frame_ids: tuple[str, str] = ("tango", "vicon"),
    start_time_s: float | None = None,
) -> None:
    """Write pose streams to a ROS1 bag (uncompressed), replacing ``path`` atomically.

    Parameters
    ----------
    estimate_df, truth_df
        Pose DataFrames; ``truth_df`` may be ``None``.
    estimate_topic, truth_topic
        Topic names; the same topic is allowed for ``msgtype="TFMessage"``.
    msgtype
        ``"PoseStamped"``, ``"TransformStamped"`` or ``"TFMessage"`` (one
        transform per message).
    frame_id, child_frame_ids
        Header frame and, for transforms, the child frames of estimate and truth.
    start_time_s
        Absolute time of ``time_s == 0``; defaults to each frame's
        ``attrs["start_time_ns"]``. Header stamps and bag times are equal.
    """
    path = Path(path)
    kind = msgtype.rsplit("/", 1)[-1]
    full = {
        "PoseStamped": "geometry_msgs/msg/PoseStamped",
        "TransformStamped": "geometry_msgs/msg/TransformStamped",
        "TFMessage": _TF_TYPES[0],
    }
    if kind not in full:
        raise ValueError(f"msgtype must be one of {tuple(full)}, got {msgtype!r}")
    streams = [("estimate", estimate_df, estimate_topic, child_frame_ids[0])]
    if truth_df is not None:
        if truth_topic is None:
            raise ValueError("truth_df given without truth_topic")
        if truth_topic == estimate_topic and (kind != "TFMessage" or child_frame_ids[0] == child_frame_ids[1]):
            raise ValueError("estimate and truth share a topic: only for TFMessage with distinct child_frame_ids")
        streams.append(("truth", truth_df, truth_topic, child_frame_ids[1]))
    store = _typestore()
    T = store.types
    messages: list[tuple[int, str, bytes]] = []
    for name, df, topic, child in streams:
        _check_pose_df(df, f"{name}_df")
        t_ns = _absolute_ns(df, start_time_s, f"{name}_df")
        v = df.loc[:, list(POSE_COLUMNS)].to_numpy(dtype=np.float64)
        for seq, (ns, row) in enumerate(zip(t_ns.tolist(), v, strict=True)):
            header = T["std_msgs/msg/Header"](
                seq=seq, stamp=T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9), frame_id=frame_id
            )
            quat = T["geometry_msgs/msg/Quaternion"](x=row[3], y=row[4], z=row[5], w=row[6])
            if kind == "PoseStamped":
                point = T["geometry_msgs/msg/Point"](x=row[0], y=row[1], z=row[2])
                msg = T[full[kind]](header=header, pose=T["geometry_msgs/msg/Pose"](position=point, orientation=quat))
            else:
                vec = T["geometry_msgs/msg/Vector3"](x=row[0], y=row[1], z=row[2])
                msg = T["geometry_msgs/msg/TransformStamped"](
                    header=header,
                    child_frame_id=child,
                    transform=T["geometry_msgs/msg/Transform"](translation=vec, rotation=quat),
                )
                if kind == "TFMessage":
                    msg = T[_TF_TYPES[0]](transforms=[msg])
            messages.append((ns, topic, bytes(store.serialize_ros1(msg, full[kind]))))
    messages.sort(key=lambda m: m[0])

    tmp = _tmp_sibling(path)
    try:
        with Writer(tmp) as writer:
            conns = {
                topic: writer.add_connection(topic, full[kind], typestore=store)
                for topic in dict.fromkeys(s[2] for s in streams)
            }
            for ns, topic, data in messages:
                writer.write(conns[topic], ns, data)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


# --------------------------------------------------------------------------- CSV


def _parse_int(token: str) -> int:
    try:
        return int(token)
    except ValueError:
        value = float(token)  # raises ValueError for text
        if not value.is_integer():
            raise ValueError(token) from None
        return int(value)


def _status_matcher(valid_status: Collection[int | str]):
    ints = {int(s) for s in valid_status if not isinstance(s, str)}
    names = {s.strip().upper() for s in valid_status if isinstance(s, str)}

    def is_valid(token: str) -> bool:
        try:
            return _parse_int(token) in ints
        except ValueError:
            return token.upper() in names

    return is_valid


def _is_number(token: str) -> bool:
    try:
        float(token)
    except ValueError:
        return False
    return True


def read_pose_csv(
    path: str | os.PathLike,
    *,
    valid_status: Collection[int | str] = VALID_STATUS,
) -> pd.DataFrame:
    """Read the pose logger's CSV (``status, secs, nsecs, tx, ty, tz, qx, qy, qz, qw, counter``).

    A first line whose value columns (all but ``status``) are not numbers is a
    header and is skipped; columns are taken by position either way. Blank
    lines are ignored.

    Parameters
    ----------
    path
        The CSV file.
    valid_status
        Status values of a usable pose (see :data:`VALID_STATUS`: Tango's
        ``TANGO_POSE_VALID`` = 1). Other rows are dropped and counted in
        ``df.attrs["n_invalid_dropped"]``.

    Returns
    -------
    pandas.DataFrame
        Valid poses, ``time_s`` from the first valid row
        (``attrs["start_time_ns"]``). ``attrs["n_missing_messages"]`` counts
        the messages the counter skipped (forward jumps).

    Raises
    ------
    DataFormatError
        Wrong number of columns, non-numeric values, ``nsecs`` outside
        [0, 1e9), counter repeated or going backwards (checked on all rows),
        time not strictly increasing or non-unit quaternions (checked on valid
        rows), or no valid row.

    Examples
    --------
    >>> import tempfile, os
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp.name, "poses.csv")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("0,100,0,0,0,0,0,0,0,1,1\\n1,100,500000000,1,0,0,0,0,0,1,2\\n1,101,0,2,0,0,0,0,0,1,4\\n")
    >>> df = read_pose_csv(path)
    >>> df.index.tolist(), df["x_m"].tolist(), df.attrs["n_invalid_dropped"], df.attrs["n_missing_messages"]
    ([0.0, 0.5], [1.0, 2.0], 1, 1)
    >>> tmp.cleanup()
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such pose CSV")
    is_valid = _status_matcher(valid_status)
    n_cols = len(CSV_COLUMNS)
    linenos: list[int] = []
    status_ok: list[bool] = []
    ints: list[tuple[int, int, int]] = []
    floats: list[list[float]] = []
    with open(path, encoding="utf-8", errors="replace", newline="") as fh:
        first = True
        for lineno, line in enumerate(fh, start=1):
            if not line.strip():
                continue
            fields = [f.strip() for f in line.rstrip("\r\n").split(",")]
            if len(fields) != n_cols:
                raise DataFormatError(
                    path,
                    f"line {lineno}",
                    f"{n_cols} comma-separated values ({', '.join(CSV_COLUMNS)})",
                    f"{len(fields)} values",
                )
            if first:
                first = False
                if not any(_is_number(f) for f in fields[1:]):
                    continue  # header line
            row_f = []
            for name, token in zip(CSV_COLUMNS[3:10], fields[3:10], strict=True):
                try:
                    row_f.append(float(token))
                except ValueError:
                    raise DataFormatError(path, f"line {lineno}, column {name!r}", "a number", repr(token)) from None
            row_i = []
            for name, k in (("secs", 1), ("nsecs", 2), ("counter", 10)):
                try:
                    row_i.append(_parse_int(fields[k]))
                except ValueError:
                    raise DataFormatError(
                        path, f"line {lineno}, column {name!r}", "an integer", repr(fields[k])
                    ) from None
            if not 0 <= row_i[1] < 10**9:
                raise DataFormatError(path, f"line {lineno}, column 'nsecs'", "an integer in [0, 1e9)", str(row_i[1]))
            if not fields[0]:
                raise DataFormatError(path, f"line {lineno}, column 'status'", "a status value", "an empty field")
            linenos.append(lineno)
            status_ok.append(is_valid(fields[0]))
            ints.append((row_i[0], row_i[1], row_i[2]))
            floats.append(row_f)
    if not linenos:
        raise DataFormatError(path, "file", "pose rows", "no data rows")
    lines = np.asarray(linenos)
    iv = np.asarray(ints, dtype=np.int64)
    counter = iv[:, 2]
    dc = np.diff(counter)
    back = np.flatnonzero(dc <= 0)
    if back.size:
        i = back[0] + 1
        kind = "repeated" if dc[back[0]] == 0 else "a jump backwards"
        raise DataFormatError(
            path,
            f"line {lines[i]}, column 'counter'",
            "a counter larger than the previous row's",
            f"{counter[i]} after {counter[i - 1]} ({kind})",
        )
    ok = np.asarray(status_ok)
    n_invalid = int((~ok).sum())
    if not ok.any():
        raise DataFormatError(
            path,
            "column 'status'",
            f"at least one row with a valid status {tuple(valid_status)}",
            f"none in {len(ok)} rows",
        )
    t_ns = iv[ok, 0] * 10**9 + iv[ok, 1]
    vlines = lines[ok]
    dt = np.diff(t_ns)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        i = bad[0] + 1
        kind = "duplicated" if dt[bad[0]] == 0 else "decreasing"
        raise DataFormatError(
            path,
            f"line {vlines[i]}",
            "time (secs + nsecs) strictly increasing over valid rows",
            f"{t_ns[i] / 1e9:.9f} s after {t_ns[i - 1] / 1e9:.9f} s ({kind})",
        )
    values = np.asarray(floats, dtype=np.float64)[ok]
    _check_quaternions(values[:, 3:], path, lambda i: f"line {vlines[i]}")
    if n_invalid:
        logger.info("%s: dropped %d of %d rows with a status not in %s", path, n_invalid, len(ok), tuple(valid_status))
    attrs = {
        "n_invalid_dropped": n_invalid,
        "n_missing_messages": int((dc - 1).sum()),
        "source_path": os.fspath(path),
    }
    return _pose_frame(t_ns, int(t_ns[0]), values, attrs)


def write_pose_csv(
    path: str | os.PathLike,
    df: pd.DataFrame,
    *,
    header: bool = True,
    status: int | str = 1,
    start_time_s: float | None = None,
) -> None:
    """Write ``df`` in the logger's CSV form, replacing ``path`` atomically.

    Every row gets ``status`` and a counter from 1; times are
    ``start_time_s`` (default ``df.attrs["start_time_ns"]``) plus ``time_s``.
    Floats are written with ``repr`` so they read back exactly.
    """
    path = Path(path)
    _check_pose_df(df, "df")
    t_ns = _absolute_ns(df, start_time_s, "df")
    values = df.loc[:, list(POSE_COLUMNS)].to_numpy(dtype=np.float64)
    lines = [",".join(CSV_COLUMNS)] if header else []
    for k, (ns, row) in enumerate(zip(t_ns.tolist(), values.tolist(), strict=True), start=1):
        floats = ",".join(repr(x) for x in row)
        lines.append(f"{status},{ns // 10**9},{ns % 10**9},{floats},{k}")
    tmp = _tmp_sibling(path)
    try:
        tmp.write_text("\n".join(lines) + "\n", encoding="utf-8")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


# --------------------------------------------------------------------------- alignment


def _clock(df: pd.DataFrame) -> tuple[np.ndarray, int | None]:
    start = df.attrs.get("start_time_ns")
    return df.index.to_numpy(dtype=np.float64), None if start is None else int(start)


def align_poses(
    estimate: pd.DataFrame,
    truth: pd.DataFrame,
    *,
    max_gap_s: float = 0.1,
    on_gap: str = "raise",
) -> PoseStreams:
    """Resample the ground truth onto the estimate's timestamps, within their overlap.

    Positions are interpolated linearly and orientations by spherical linear
    interpolation (:class:`scipy.spatial.transform.Slerp`), each output
    quaternion on the same hemisphere as the truth sample before it. Estimate
    samples outside the truth's time range are dropped (counted in
    ``attrs["n_outside_overlap"]``); nothing is extrapolated.

    Parameters
    ----------
    estimate, truth
        Pose DataFrames. When both have ``attrs["start_time_ns"]`` they are put
        on one clock with it; when neither has, their ``time_s`` indices are
        taken to be on one clock already.
    max_gap_s
        Largest truth interval to interpolate across (default 0.1 s, ten
        frames of 100 Hz Vicon).
    on_gap
        ``"raise"`` (default): a ``ValueError`` naming the gap; ``"drop"``: drop
        the estimate samples inside such gaps (``attrs["n_in_gaps"]``).

    Returns
    -------
    PoseStreams
        Both frames on the same index ``time_s``, zero at the first aligned
        sample, whose absolute time is ``attrs["start_time_ns"]`` /
        ``attrs["start_time_s"]`` (on the inputs' clock).

    Examples
    --------
    >>> def poses(t, x, qz, qw):
    ...     return pd.DataFrame({"x_m": x, "y_m": 0.0, "z_m": 0.0, "qx": 0.0, "qy": 0.0, "qz": qz, "qw": qw},
    ...                         index=pd.Index(t, name="time_s"))
    >>> r = 2 ** -0.5                             # truth turns 0, 90, 180 degrees about z
    >>> truth = poses([0.0, 0.1, 0.2], [0.0, 1.0, 2.0], [0.0, r, 1.0], [1.0, r, 0.0])
    >>> est = poses([-0.05, 0.05, 0.15], 0.0, 0.0, 1.0)
    >>> out = align_poses(est, truth)             # the sample at -0.05 s is outside the overlap
    >>> out.truth.index.round(9).tolist(), out.truth["x_m"].round(6).tolist(), out.truth["qz"].round(4).tolist()
    ([0.0, 0.1], [0.5, 1.5], [0.3827, 0.9239])
    >>> out.truth.attrs["n_outside_overlap"]
    1
    """
    if on_gap not in ("raise", "drop"):
        raise ValueError(f"on_gap must be 'raise' or 'drop', got {on_gap!r}")
    _check_pose_df(estimate, "estimate")
    _check_pose_df(truth, "truth")
    te_all, e0 = _clock(estimate)
    tt, t0 = _clock(truth)
    if (e0 is None) != (t0 is None):
        raise ValueError("only one of estimate and truth has attrs['start_time_ns']; they cannot be put on one clock")
    base = e0 if e0 is not None else 0
    if e0 is not None and t0 is not None:
        tt = tt + (t0 - e0) / 1e9
    if tt.size < 2:
        raise ValueError("truth needs at least two samples to interpolate")
    lo, hi = max(te_all[0], tt[0]), min(te_all[-1], tt[-1])
    if lo > hi:
        raise ValueError(
            f"estimate ({te_all[0]:.3f} s to {te_all[-1]:.3f} s) and truth ({tt[0]:.3f} s to {tt[-1]:.3f} s) "
            "do not overlap in time"
        )
    inside = (te_all >= tt[0]) & (te_all <= tt[-1])
    n_outside = int((~inside).sum())
    keep = np.flatnonzero(inside)
    te = te_all[keep]
    b = np.clip(np.searchsorted(tt, te, side="right"), 1, tt.size - 1)
    a = b - 1
    on_sample = (tt[a] == te) | (tt[b] == te)
    in_gap = ((tt[b] - tt[a]) > max_gap_s) & ~on_sample
    n_in_gaps = int(in_gap.sum())
    if n_in_gaps:
        g = int(np.flatnonzero(in_gap)[0])
        if on_gap == "raise":
            raise ValueError(
                f"truth has a {tt[b[g]] - tt[a[g]]:.3f} s gap ({tt[a[g]]:.3f} s to {tt[b[g]]:.3f} s on the estimate's "
                f"time_s) wider than max_gap_s={max_gap_s:g}; {n_in_gaps} estimate sample(s) fall in gaps "
                "(on_gap='drop' drops them)"
            )
        keep, te, a = keep[~in_gap], te[~in_gap], a[~in_gap]
        if keep.size == 0:
            raise ValueError("every estimate sample in the overlap falls in a truth gap")
    tv = truth.loc[:, list(POSE_COLUMNS)].to_numpy(dtype=np.float64)
    pos = np.column_stack([np.interp(te, tt, tv[:, k]) for k in range(3)])
    quat = Slerp(tt, Rotation.from_quat(tv[:, 3:]))(te).as_quat()
    flip = np.einsum("ij,ij->i", quat, tv[a, 3:]) < 0
    quat[flip] *= -1.0

    start_ns = base + round(te[0] * 1e9)
    index = pd.Index(te - te[0], name=TIME_INDEX)
    attrs = {
        "start_time_ns": int(start_ns),
        "start_time_s": int(start_ns) / 1e9,
        "n_outside_overlap": n_outside,
        "n_in_gaps": n_in_gaps,
        "max_gap_s": float(max_gap_s),
    }
    est_out = pd.DataFrame(
        estimate.loc[:, list(POSE_COLUMNS)].to_numpy(dtype=np.float64)[keep], index=index, columns=list(POSE_COLUMNS)
    )
    tru_out = pd.DataFrame(np.column_stack([pos, quat]), index=index.copy(), columns=list(POSE_COLUMNS))
    for df, src in ((est_out, estimate), (tru_out, truth)):
        df.attrs.update({k: v for k, v in src.attrs.items() if k in ("topic", "source_path", "msgtype")})
        df.attrs.update(attrs)
    return PoseStreams(est_out, tru_out)
