"""Xsens MVNX (MVN Analyze / MVN Studio XML export): streaming reader and dataset.

The writer is :func:`~analysis.io.mvnx_writer.write_mvnx` and the format's names
(namespace, segments, joint connectors) are in :mod:`analysis.io.mvnx_format`;
both are importable from here too.

File structure (MVNX version 4, MVN Analyze 2018+; version 3, MVN Studio 3-4)::

    <mvnx version="4" xmlns="http://www.xsens.com/mvn/mvnx" ...>
      <mvn version="..." build="..."/>
      <comment>...</comment>
      <subject label="..." frameRate="60" segmentCount="23" recDate="..." originalFilename="...">
        <comment>...</comment>
        <segments> <segment label="Pelvis" id="1"> ... </segment> ... </segments>
        <sensors> ... </sensors>
        <joints>
          <joint label="jL5S1"><connector1>Pelvis/jL5S1</connector1><connector2>L5/jL5S1</connector2></joint>
          ...
        </joints>
        <frames segmentCount="23" sensorCount="17" jointCount="22">
          <frame time="0" type="identity"> ... </frame>         (calibration frames: skipped)
          <frame time="0" type="tpose"> ... </frame>
          <frame time="0" type="tpose-isb"> ... </frame>
          <frame time="0" index="0" tc="12:01:02:03" ms="1581000000000" type="normal">
            <orientation>...</orientation> <position>...</position> ...
            <jointAngle>x y z  x y z ...</jointAngle>          (3 values per joint of <joints>)
            <jointAngleXZY>...</jointAngleXZY>                 (optional)
          </frame>
          ...

What differs between the versions, as far as this reader is concerned (MVN Studio
4.2 user manual, MV0319P.N, section on MVNX; MVN Analyze exports): version 3 files
often start with a ``<!DOCTYPE mvnx SYSTEM ...schema.dtd>`` line (never fetched
here), name their calibration frames ``tpose``/``npose`` instead of
``identity``/``tpose``/``tpose-isb``, may write fractional ``time`` values
(``8.3`` at 120 Hz), have ``tc``/``ms`` only optionally, use ``sensorAcceleration``
instead of ``sensorFreeAcceleration``, and files of older MVN Studio releases
have no ``jointAngleXZY``. Version 4 exports write ``time`` as whole
milliseconds and carry ``index``, ``tc`` and ``ms`` on every normal frame.
Both put every element in the namespace :data:`MVNX_NAMESPACE`; files without it
are read too.

Design decisions
----------------
* **Time.** ``time_source="auto"`` (default) takes each normal frame's ``time``
  attribute (milliseconds since the start of the recording, present in versions
  3 and 4); if the first normal frame has no ``time`` it falls back to ``ms``
  (wall-clock milliseconds since the Unix epoch, version 4) and then to ``index``
  divided by ``frameRate``. The kinematics index is that time minus the first
  normal frame's time, in seconds (``metadata["time_offset_s"]`` keeps the
  offset). Version 4 rounds ``time`` to whole milliseconds, so at 60 Hz the
  intervals alternate between 16 and 17 ms; pass ``time_source="index"`` for an
  exactly uniform grid. The stated ``frameRate`` is checked against
  ``(n - 1) / (t_last - t_first)`` (robust to that rounding, unlike the median
  interval) to within ``rate_tolerance``.
* **Angles.** ``angles="jointAngle"`` (default) returns MVN's ZXY Euler joint
  angles; ``angles="jointAngleXZY"`` returns the XZY decomposition MVN
  recommends for the shoulders. Either way the components are mapped to the
  planes (x, y, z) = (Frontal, Transverse, Sagittal) (see
  :mod:`analysis.io.constants`) and ``metadata["angle_sequence"]`` says which
  sequence it was. The other element is not returned (read the file again to get
  it); ``metadata["angle_elements"]`` lists the angle elements the file has.
* **Joints.** Columns follow the canonical order of
  :data:`~analysis.io.constants.JOINTS`. File labels are matched exactly, then
  case-insensitively with or without the leading ``j`` (``RightKnee`` ->
  ``jRightKnee``). Labels that match no canonical joint are dropped and listed in
  ``metadata["ignored_joints"]``; canonical joints missing from the file are
  absent unless named in ``required_joints``.
* **Streaming.** Frames are parsed with :func:`lxml.etree.iterparse` on the
  ``frame`` end event; each frame is cleared and its processed predecessors are
  deleted, so the partial tree holds only the previous (cleared) frame plus the
  frames of lxml's current read-ahead block, whatever the file length. A cheap
  byte scan (one 1 MiB buffer) first
  counts the normal frames (upper bound) so the output arrays are allocated once;
  memory beyond the returned data does not grow with file length.
* **Strictness.** Any problem raises :class:`~analysis.io.errors.DataFormatError`
  naming the file, the place (line/column from the XML parser, or the frame's
  ``index``, its ordinal among normal frames and its line) and what was expected
  versus found. Data are never silently shortened.

Examples
--------
>>> import tempfile, pathlib
>>> import numpy as np, pandas as pd
>>> from analysis.io.constants import kinematics_columns
>>> from analysis.io.trial import Trial
>>> t = pd.Index(np.arange(4) / 60.0, name="time_s")
>>> kin = pd.DataFrame(np.arange(24.0).reshape(4, 6), index=t,
...                    columns=kinematics_columns(["jRightKnee", "jRightAnkle"]))
>>> trial = Trial("S01", "walk", "1", 60.0, kin, data_source="synthetic cohort")
>>> path = write_mvnx(trial, pathlib.Path(tempfile.mkdtemp()) / "S01_walk_1.mvnx")
>>> back = read_mvnx(path, activity="walk")
>>> back.joints, back.n_frames, back.sampling_rate_hz
(['jRightKnee', 'jRightAnkle'], 4, 60.0)
>>> float(back.kinematics.loc[:, ("jRightKnee", "Sagittal")].iloc[-1])
20.0
>>> back.metadata["calibration_frames"]
['identity', 'tpose', 'tpose-isb']
"""

from __future__ import annotations

import math
import os
import warnings
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from lxml import etree

from .constants import JOINTS, PLANES, TIME_INDEX, kinematics_columns
from .dataset import Dataset
from .errors import DataFormatError
from .mvnx_format import (
    ANGLE_ELEMENTS,
    CALIBRATION_FRAMES,
    JOINT_SEGMENTS,
    MVNX_NAMESPACE,
    SEGMENTS,
    _canonical_joint,
    _local,
    _ns_of,
)
from .mvnx_writer import write_mvnx
from .trial import Trial

__all__ = [
    "ANGLE_ELEMENTS",
    "CALIBRATION_FRAMES",
    "JOINT_SEGMENTS",
    "MVNX_NAMESPACE",
    "SEGMENTS",
    "MvnxDataset",
    "read_mvnx",
    "read_mvnx_header",
    "write_mvnx",
]

_TIME_SOURCES = ("auto", "time", "ms", "index")


# --------------------------------------------------------------------------------------
# header
# --------------------------------------------------------------------------------------


def _header_from_tree(path: Path, frame: etree._Element) -> dict[str, Any]:
    """Read everything before ``<frames>`` from the partially built tree."""
    frames = frame.getparent()
    subject = frames.getparent() if frames is not None else None
    root = subject.getparent() if subject is not None else None
    chain = [_local(e.tag) for e in (frames, subject, root) if e is not None]
    if chain != ["frames", "subject", "mvnx"] or root.getparent() is not None:
        raise DataFormatError(
            path,
            f"line {frame.sourceline}",
            "<frame> elements inside <mvnx><subject><frames>",
            "<frame> inside <" + "><".join(reversed(chain)) + ">",
        )
    return _header_from_subject(path, root, subject, frames)


def _header_from_subject(
    path: Path, root: etree._Element, subject: etree._Element, frames: etree._Element | None
) -> dict[str, Any]:
    ns = _ns_of(subject.tag)
    root_ns = _ns_of(root.tag)
    mvn = root.find(root_ns + "mvn")
    root_comment = root.find(root_ns + "comment")
    subject_comment = subject.find(ns + "comment")
    comment = ""
    for c in (subject_comment, root_comment):
        if c is not None and (c.text or "").strip():
            comment = c.text.strip()
            break
    segments = []
    seg_el = subject.find(ns + "segments")
    if seg_el is not None:
        segments = [s.get("label", "") for s in seg_el if _local(s.tag) == "segment"]
    joints: list[str] = []
    connectors: dict[str, tuple[str, str]] = {}
    joints_el = subject.find(ns + "joints")
    if joints_el is not None:
        for j in joints_el:
            if _local(j.tag) != "joint":
                continue
            label = j.get("label")
            if label is None:
                raise DataFormatError(path, f"element <joint> (line {j.sourceline})", "a label attribute", "none")
            joints.append(label)
            c1 = j.find(ns + "connector1")
            c2 = j.find(ns + "connector2")
            connectors[label] = (
                (c1.text or "").strip() if c1 is not None else "",
                (c2.text or "").strip() if c2 is not None else "",
            )
    attrs = dict(subject.attrib)
    rate_text = attrs.get("frameRate")
    where = f"element <subject> (line {subject.sourceline})"
    if rate_text is None:
        raise DataFormatError(path, where, "a frameRate attribute", "none")
    try:
        rate = float(rate_text)
    except ValueError:
        rate = math.nan
    if not (math.isfinite(rate) and rate > 0):
        raise DataFormatError(path, where, "frameRate to be a positive number (Hz)", repr(rate_text))
    return {
        "mvnx_version": root.get("version"),
        "mvn_version": mvn.get("version") if mvn is not None else None,
        "mvn_build": mvn.get("build") if mvn is not None else None,
        "namespace": ns[1:-1] if ns else None,
        "subject_label": attrs.get("label", ""),
        "frame_rate_hz": rate,
        "recording_date": attrs.get("recDate", ""),
        "original_filename": attrs.get("originalFilename", ""),
        "comment": comment,
        "subject_attributes": attrs,
        "segments": segments,
        "file_joints": joints,
        "joint_connectors": connectors,
        "frames_attributes": dict(frames.attrib) if frames is not None else {},
    }


def read_mvnx_header(path: str | os.PathLike) -> dict[str, Any]:
    """Read only the header of an MVNX file (everything before the first ``<frame>``).

    Returns the same header keys that :func:`read_mvnx` puts in ``trial.metadata``
    (``subject_label``, ``frame_rate_hz``, ``recording_date``, ``original_filename``,
    ``comment``, ``segments``, ``file_joints``, ``joint_connectors``, ...). Cheap:
    the frames are not parsed.
    """
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            context = etree.iterparse(
                fh, events=("start",), load_dtd=False, no_network=True, resolve_entities=False, remove_comments=True
            )
            for _, elem in context:
                if _local(elem.tag) == "frame":
                    return _header_from_tree(path, elem)
            root = context.root
    except etree.XMLSyntaxError as err:
        raise _syntax_error(path, err) from None
    return _header_without_frames(path, root)


def _header_without_frames(path: Path, root: etree._Element | None) -> dict[str, Any]:
    if root is None or _local(root.tag) != "mvnx":
        found = f"<{_local(root.tag)}>" if root is not None else "no root element"
        raise DataFormatError(path, "root element", "<mvnx>", found)
    ns = _ns_of(root.tag)
    subject = root.find(ns + "subject")
    if subject is None:
        raise DataFormatError(path, "element <mvnx>", "a <subject> element", "none")
    return _header_from_subject(path, root, subject, subject.find(ns + "frames"))


def _syntax_error(path: Path, err: etree.XMLSyntaxError) -> DataFormatError:
    line, col = err.position if err.position else (err.lineno, 0)
    if path.is_file() and path.stat().st_size == 0:
        return DataFormatError(path, "line 1", "an MVNX document", "an empty file")
    return DataFormatError(
        path,
        f"line {max(line or 0, 1)}, column {col}",
        "well-formed MVNX XML through the closing </mvnx> (is the file truncated?)",
        str(err.msg) if err.msg else str(err),
    )


# --------------------------------------------------------------------------------------
# frames
# --------------------------------------------------------------------------------------


def _normal_frame_upper_bound(path: Path, chunk_size: int = 1 << 20) -> int:
    """Count the byte string ``normal``: an upper bound on the number of normal frames.

    Lets the reader allocate its output once; costs about 5 % of the parse and one
    ``chunk_size`` buffer. A file that spells the attribute some other way
    (character references) merely makes the reader grow its arrays.
    """
    pattern = b"normal"
    keep = len(pattern) - 1  # carried over so a match straddling two reads is found once
    buf = bytearray(keep + chunk_size)
    view = memoryview(buf)
    count = filled = 0
    with open(path, "rb") as fh:
        while n := fh.readinto(view[filled:]):
            end = filled + n
            count += buf.count(pattern, 0, end)
            filled = min(keep, end)
            buf[:filled] = view[end - filled : end]
    view.release()
    return count


class _FrameStream:
    """Iterate over the complete ``<frame>`` elements of an open MVNX file.

    After each frame has been handled (when the iteration resumes) the frame is
    cleared and every earlier sibling deleted, so behind the current frame the
    partial tree keeps at most one (empty) frame; ahead of it lie only the frames
    lxml has already parsed from its read-ahead block. ``root`` is the root element once the
    iteration has finished.
    """

    def __init__(self, fh):
        self._context = etree.iterparse(
            fh,
            events=("end",),
            tag="{*}frame",
            load_dtd=False,
            no_network=True,
            resolve_entities=False,
            remove_comments=True,
        )
        self.root: etree._Element | None = None

    def __iter__(self) -> Iterator[etree._Element]:
        for _, elem in self._context:
            yield elem
            elem.clear(keep_tail=True)
            parent = elem.getparent()
            if parent is not None:
                while elem.getprevious() is not None:
                    del parent[0]
        self.root = self._context.root


def _frame_where(elem: etree._Element, ordinal: int) -> str:
    idx = elem.get("index")
    label = f'frame index="{idx}"' if idx not in (None, "") else "frame"
    return f"{label} (normal frame {ordinal}, line {elem.sourceline})"


def _stored_where(indexes: np.ndarray, lines: np.ndarray, k: int) -> str:
    idx = int(indexes[k])
    label = f'frame index="{idx}"' if idx != _NO_INDEX else "frame"
    return f"{label} (normal frame {k}, line {int(lines[k])})"


_NO_INDEX = np.iinfo(np.int64).min


def _diagnose_values(path: Path, where: str, tag: str, text: str | None, expected: int, n_joints: int) -> None:
    tokens = (text or "").split()
    if len(tokens) != expected:
        raise DataFormatError(
            path,
            f"{where}, element <{tag}>",
            f"{expected} values (3 per joint x {n_joints} joints of <joints>)",
            f"{len(tokens)} values",
        )
    for i, tok in enumerate(tokens):
        try:
            float(tok)
        except ValueError:
            raise DataFormatError(
                path, f"{where}, element <{tag}>, value {i + 1}", "a decimal number", repr(tok)
            ) from None
    raise DataFormatError(path, f"{where}, element <{tag}>", f"{expected} decimal numbers", repr((text or "")[:80]))


def read_mvnx(
    path: str | os.PathLike,
    *,
    angles: str = "jointAngle",
    required_joints: Iterable[str] | None = None,
    time_source: str = "auto",
    rate_tolerance: float = 0.02,
    subject_id: str | None = None,
    activity: str = "unknown",
    trial_id: str | None = None,
    data_source: str = "user data",
) -> Trial:
    """Read the joint angles of an MVNX file into a :class:`~analysis.io.trial.Trial`.

    Parameters
    ----------
    path
        The ``.mvnx`` file (version 3 or 4, with or without the MVNX namespace).
    angles
        ``"jointAngle"`` (ZXY, default) or ``"jointAngleXZY"``.
    required_joints
        Canonical joints that must be in the file; ``None`` requires none.
    time_source
        ``"auto"`` (``time``, else ``ms``, else ``index``/frameRate), or one of
        ``"time"``, ``"ms"``, ``"index"`` explicitly. See the module notes.
    rate_tolerance
        Allowed relative difference between ``frameRate`` and the rate implied by
        the frame times.
    subject_id, activity, trial_id
        Trial identity; default to the ``<subject label>`` (or the file name when
        empty), ``"unknown"`` and the file name without extension.
    data_source
        One of :data:`~analysis.io.constants.DATA_SOURCES`.

    Returns
    -------
    Trial
        Kinematics in degrees, index ``time_s`` from the first normal frame,
        columns ``(joint, plane)`` in canonical joint order. ``metadata`` holds
        ``subject_label``, ``frame_rate_hz``, ``recording_date`` (``recDate``),
        ``original_filename``, ``comment``, ``subject_attributes`` (all of
        ``<subject>``'s attributes; ``bodyHeight``/``armSpan`` in metres also
        become ``height_m``/``arm_span_m``), ``mvnx_version``, ``mvn_version``,
        ``mvn_build``, ``namespace``, ``segments``, ``file_joints`` (labels in file
        order), ``joint_connectors`` (label -> (connector1, connector2)),
        ``joints`` (canonical names returned), ``ignored_joints``, ``angles``,
        ``angle_sequence``, ``angle_elements``, ``time_source``,
        ``time_offset_s``, ``n_normal_frames``, ``first_frame_index``,
        ``last_frame_index``, ``first_frame_tc``, ``first_frame_ms``,
        ``calibration_frames`` (types of the frames skipped before the first
        normal frame) and ``skipped_non_normal_frames`` (non-normal frames met
        after it, skipped too).

    Raises
    ------
    DataFormatError
        Malformed or truncated XML, missing ``frameRate``, a wrong number of
        values, non-numeric or non-finite values, missing, duplicated or
        decreasing frame times, a frame rate that disagrees with the frame
        times, no normal frames, or a missing required joint.
    """
    path = Path(path)
    if angles not in ANGLE_ELEMENTS:
        raise ValueError(f"angles must be one of {tuple(ANGLE_ELEMENTS)}, got {angles!r}")
    if time_source not in _TIME_SOURCES:
        raise ValueError(f"time_source must be one of {_TIME_SOURCES}, got {time_source!r}")
    required = list(required_joints) if required_joints is not None else []
    unknown = [j for j in required if j not in JOINTS]
    if unknown:
        raise ValueError(f"required_joints {unknown} are not canonical joint names (analysis.io.constants.JOINTS)")

    capacity = max(_normal_frame_upper_bound(path), 16)
    header: dict[str, Any] | None = None
    calibration: list[str] = []
    frames_parent = None
    k = 0  # normal frames so far
    buf = times = lines = indexes = None
    colsel: np.ndarray | None = None
    n_in = n_out = 0
    angle_tag = time_attr = ""
    elements_present: list[str] = []
    first_tc = first_ms = None
    late_other = 0  # non-normal frames after the first normal one (skipped, counted)

    try:
        with open(path, "rb") as fh, warnings.catch_warnings():
            # np.fromstring warns (future: raises) on unparsable text; handled below.
            warnings.simplefilter("ignore", DeprecationWarning)
            stream = _FrameStream(fh)
            for elem in stream:
                if header is None:
                    header = _header_from_tree(path, elem)
                    frames_parent = elem.getparent()
                elif elem.getparent() is not frames_parent:
                    raise DataFormatError(
                        path, f"line {elem.sourceline}", "a single <subject> with one <frames>", "another <frames>"
                    )
                ftype = elem.get("type")
                if ftype != "normal":
                    if ftype is None:
                        raise DataFormatError(
                            path, f"frame (line {elem.sourceline})", 'a type attribute ("normal", "tpose", ...)', "none"
                        )
                    if k == 0:
                        calibration.append(ftype)
                    else:
                        late_other += 1
                    continue
                if buf is None:
                    # first normal frame: set up columns, time attribute and storage
                    ns = _ns_of(elem.tag)
                    angle_tag = ns + angles
                    elements_present = [_local(c.tag) for c in elem if _local(c.tag) in ANGLE_ELEMENTS]
                    file_joints = header["file_joints"]
                    if not file_joints:
                        raise DataFormatError(
                            path, "element <joints>", "a <joints> list with at least one <joint>", "none"
                        )
                    canon = [_canonical_joint(j) for j in file_joints]
                    dup = sorted({c for c in canon if c is not None and canon.count(c) > 1})
                    if dup:
                        raise DataFormatError(path, "element <joints>", "each joint once", f"{dup} more than once")
                    header["ignored_joints"] = [j for j, c in zip(file_joints, canon, strict=True) if c is None]
                    missing = [j for j in required if j not in canon]
                    if missing:
                        raise DataFormatError(
                            path, "element <joints>", f"joints {missing} (required)", f"joints {file_joints}"
                        )
                    order = sorted((JOINTS.index(c), p) for p, c in enumerate(canon) if c is not None)
                    header["joints"] = [JOINTS[i] for i, _ in order]
                    cols = np.array([3 * p + a for _, p in order for a in range(3)], dtype=np.intp)
                    n_in = 3 * len(file_joints)
                    n_out = cols.size
                    colsel = None if np.array_equal(cols, np.arange(n_in)) else cols
                    time_attr = _pick_time_attr(path, elem, time_source, k)
                    first_tc, first_ms = elem.get("tc"), elem.get("ms")
                    buf = np.empty((capacity, n_out))
                    times = np.empty(capacity)
                    lines = np.empty(capacity, dtype=np.int64)
                    indexes = np.empty(capacity, dtype=np.int64)
                if k == capacity:
                    capacity *= 2
                    for arr in (times, lines, indexes):
                        arr.resize(capacity, refcheck=False)
                    buf.resize((capacity, n_out), refcheck=False)
                child = elem.find(angle_tag)
                if child is None:
                    present = [_local(c.tag) for c in elem]
                    raise DataFormatError(
                        path,
                        _frame_where(elem, k),
                        f"a <{angles}> element in every normal frame",
                        f"none (the frame has {present or 'no elements'})",
                    )
                text = child.text
                try:
                    vals = np.fromstring(text or "", sep=" ")
                except ValueError:
                    vals = None
                if vals is None or vals.size != n_in:
                    _diagnose_values(path, _frame_where(elem, k), angles, text, n_in, n_in // 3)
                buf[k] = vals if colsel is None else vals[colsel]
                t_text = elem.get(time_attr)
                try:
                    times[k] = float(t_text) if time_attr != "index" else int(t_text)
                except (TypeError, ValueError):
                    raise DataFormatError(
                        path,
                        _frame_where(elem, k),
                        f"a numeric {time_attr!r} attribute",
                        repr(t_text) if t_text is not None else "none",
                    ) from None
                lines[k] = elem.sourceline or 0
                idx = elem.get("index")
                try:
                    indexes[k] = int(idx) if idx else _NO_INDEX
                except ValueError:
                    indexes[k] = _NO_INDEX
                k += 1
            root = stream.root
    except etree.XMLSyntaxError as err:
        raise _syntax_error(path, err) from None

    if header is None:
        header = _header_without_frames(path, root)
    if k == 0:
        raise DataFormatError(
            path,
            "element <frames>",
            'at least one frame with type="normal"',
            f"only calibration frames {calibration}" if calibration else "no frames",
        )
    for arr in (times, lines, indexes):
        arr.resize(k, refcheck=False)
    buf.resize((k, n_out), refcheck=False)

    joints = header["joints"]
    _check_finite(path, buf, indexes, lines, angles, joints)
    rate = header["frame_rate_hz"]
    if time_attr == "index":
        times *= 1000.0 / rate
    _check_times(path, times, indexes, lines, time_attr, rate, rate_tolerance)
    t0_ms = float(times[0])
    times -= t0_ms
    times /= 1000.0

    kin = pd.DataFrame(buf, index=pd.Index(times, name=TIME_INDEX), columns=kinematics_columns(joints), copy=False)
    metadata = dict(header)
    metadata.update(
        {
            "format": "mvnx",
            "angles": angles,
            "angle_sequence": ANGLE_ELEMENTS[angles],
            "angle_elements": elements_present,
            "time_source": time_attr,
            "time_offset_s": t0_ms / 1000.0,
            "n_normal_frames": k,
            "first_frame_index": int(indexes[0]) if indexes[0] != _NO_INDEX else None,
            "last_frame_index": int(indexes[-1]) if indexes[-1] != _NO_INDEX else None,
            "first_frame_tc": first_tc,
            "first_frame_ms": int(first_ms) if first_ms and first_ms.lstrip("-").isdigit() else None,
            "calibration_frames": calibration,
            "skipped_non_normal_frames": late_other,
        }
    )
    # body dimensions: this package writes them as <subject bodyHeight="..." armSpan="..."> (metres)
    for attr, key in (("bodyHeight", "height_m"), ("armSpan", "arm_span_m")):
        value = header["subject_attributes"].get(attr)
        if value not in (None, ""):
            try:
                metadata[key] = float(value)
            except ValueError as exc:
                raise DataFormatError(path, "element <subject>", f"{attr} in metres (a number)", repr(value)) from exc
    sid = subject_id if subject_id is not None else (header["subject_label"] or path.stem)
    return Trial(
        subject_id=sid,
        activity=activity,
        trial_id=trial_id if trial_id is not None else path.stem,
        sampling_rate_hz=rate,
        kinematics=kin,
        metadata=metadata,
        data_source=data_source,
        source_path=str(path),
    )


def _pick_time_attr(path: Path, elem: etree._Element, time_source: str, k: int) -> str:
    if time_source != "auto":
        if elem.get(time_source) in (None, ""):
            raise DataFormatError(path, _frame_where(elem, k), f"a {time_source!r} attribute", "none")
        return time_source
    for attr in ("time", "ms", "index"):
        if elem.get(attr) not in (None, ""):
            return attr
    raise DataFormatError(path, _frame_where(elem, k), "a 'time' (or 'ms' or 'index') attribute", "none")


def _check_finite(
    path: Path, buf: np.ndarray, indexes: np.ndarray, lines: np.ndarray, tag: str, joints: list[str]
) -> None:
    step = 1024  # bounded temporary memory
    for s in range(0, buf.shape[0], step):
        bad = ~np.isfinite(buf[s : s + step])
        if bad.any():
            r, c = np.argwhere(bad)[0]
            k = s + int(r)
            raise DataFormatError(
                path,
                f"{_stored_where(indexes, lines, k)}, element <{tag}>, joint {joints[c // 3]} {PLANES[c % 3]}",
                "finite angles",
                repr(float(buf[k, c])),
            )


def _check_times(
    path: Path,
    t_ms: np.ndarray,
    indexes: np.ndarray,
    lines: np.ndarray,
    attr: str,
    rate: float,
    tolerance: float,
) -> None:
    if not np.all(np.isfinite(t_ms)):
        k = int(np.flatnonzero(~np.isfinite(t_ms))[0])
        raise DataFormatError(path, _stored_where(indexes, lines, k), f"a finite {attr!r} attribute", repr(t_ms[k]))
    if t_ms.size < 2:
        return
    dt = np.diff(t_ms)
    bad = np.flatnonzero(dt <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        kind = "duplicated" if dt[bad[0]] == 0 else "decreasing"
        raise DataFormatError(
            path,
            _stored_where(indexes, lines, k),
            f"frame times ({attr!r}) strictly increasing",
            f"{t_ms[k]:g} ms after {t_ms[k - 1]:g} ms ({kind})",
        )
    measured = 1000.0 * (t_ms.size - 1) / (t_ms[-1] - t_ms[0])
    if abs(measured - rate) > tolerance * rate:
        raise DataFormatError(
            path,
            "element <subject> attribute frameRate",
            f"frame times consistent with frameRate={rate:g} Hz (within {tolerance:.0%})",
            f"{measured:.3f} Hz from {t_ms.size} normal frames over {(t_ms[-1] - t_ms[0]) / 1000:.3f} s",
        )


# --------------------------------------------------------------------------------------
# dataset
# --------------------------------------------------------------------------------------


class MvnxDataset(Dataset):
    """A folder of MVNX files, one trial per file, loaded lazily.

    Naming convention (first rule that applies, per file; relative to ``root``):

    1. ``<subject>/<activity>/<name>.mvnx`` (at least two folders): subject and
       activity are the two innermost folders; the trial is ``<name>`` with a
       leading ``<subject>_<activity>_`` removed (so
       ``S01/walk/S01_walk_003.mvnx`` is trial ``003``).
    2. ``<subject>_<activity>_<trial>.mvnx`` (exactly three ``_``-separated
       parts) anywhere.
    3. Otherwise the subject is the file's ``<subject label>`` (header only is
       read), the activity ``"unknown"`` and the trial the file name.

    The index has columns ``subject, activity, trial, path, naming`` (``"path"``,
    ``"name"`` or ``"header"``: which rule applied) and ``size_bytes``.

    Parameters
    ----------
    root
        Folder to search.
    pattern
        Glob relative to ``root``.
    angles, required_joints, time_source, data_source
        Passed to :func:`read_mvnx`.

    Examples
    --------
    >>> ds = MvnxDataset("/nonexistent")
    >>> len(ds)
    0
    """

    def __init__(
        self,
        root: str | os.PathLike,
        *,
        pattern: str = "**/*.mvnx",
        angles: str = "jointAngle",
        required_joints: Iterable[str] | None = None,
        time_source: str = "auto",
        data_source: str = "user data",
        subset_index: pd.DataFrame | None = None,
    ):
        self.root = root
        self.pattern = pattern
        self.angles = angles
        self.required_joints = required_joints
        self.time_source = time_source
        self.data_source = data_source
        super().__init__(subset_index=subset_index)

    def create_index(self) -> pd.DataFrame:
        root = Path(self.root)
        rows = []
        files = sorted(p for p in root.glob(self.pattern) if p.is_file()) if root.is_dir() else []
        for p in files:
            rel = p.relative_to(root)
            if any(part.startswith(".") for part in rel.parts):
                continue  # hidden files, including atomic writers' temporaries
            stem = p.stem
            tokens = stem.split("_")
            if len(rel.parts) >= 3:
                subject, activity = rel.parts[-3], rel.parts[-2]
                prefix = f"{subject}_{activity}_"
                trial = stem[len(prefix) :] if stem.startswith(prefix) and len(stem) > len(prefix) else stem
                naming = "path"
            elif len(tokens) == 3 and all(tokens):
                subject, activity, trial = tokens
                naming = "name"
            else:
                subject = read_mvnx_header(p)["subject_label"] or stem
                activity, trial, naming = "unknown", stem, "header"
            rows.append(
                {
                    "subject": subject,
                    "activity": activity,
                    "trial": trial,
                    "path": str(p),
                    "naming": naming,
                    "size_bytes": p.stat().st_size,
                }
            )
        return pd.DataFrame(rows, columns=["subject", "activity", "trial", "path", "naming", "size_bytes"])

    def _load_trial(self, row: pd.Series) -> Trial:
        return read_mvnx(
            row["path"],
            angles=self.angles,
            required_joints=self.required_joints,
            time_source=self.time_source,
            subject_id=row["subject"],
            activity=row["activity"],
            trial_id=row["trial"],
            data_source=self.data_source,
        )
