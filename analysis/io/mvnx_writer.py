"""Writing Xsens MVNX files: :func:`write_mvnx`, streamed and atomic, readable by :func:`~analysis.io.mvnx.read_mvnx`.

Also importable as ``analysis.io.mvnx.write_mvnx``; the file structure is
described in :mod:`analysis.io.mvnx`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from xml.sax.saxutils import escape, quoteattr

import numpy as np
import pandas as pd

from ..atomic import atomic_open
from .constants import JOINTS, kinematics_columns
from .mvnx_format import _XML_NAME, ANGLE_ELEMENTS, CALIBRATION_FRAMES, JOINT_SEGMENTS, MVNX_NAMESPACE, SEGMENTS
from .trial import Trial

__all__ = ["write_mvnx"]


def _format_ms(x: float, decimals: int | None) -> str:
    if decimals is not None:
        return f"{x:.{decimals}f}"
    return str(int(x)) if x.is_integer() else repr(x)


def _timecode(t_s: float, rate: float) -> str:
    whole = math.floor(t_s + 1e-9)
    ff = int(math.floor((t_s - whole) * rate + 1e-6))
    h, rem = divmod(whole, 3600)
    m, s = divmod(rem, 60)
    return f"{h % 24:02d}:{m:02d}:{s:02d}:{ff:02d}"


def write_mvnx(
    trial: Trial,
    path: str | os.PathLike,
    *,
    version: int = 4,
    namespace: bool = True,
    include_calibration_frames: bool = True,
    joint_angle_xzy: pd.DataFrame | None = None,
    extra_frame_elements: Mapping[str, np.ndarray] | None = None,
    time_decimals: int | None = None,
    chunk_frames: int = 512,
) -> Path:
    """Write ``trial`` as an MVNX file, streamed and atomically.

    Parameters
    ----------
    trial
        Its kinematics (every joint with all three planes, finite values) become
        ``<jointAngle>``; joints are written in canonical order and listed in
        ``<joints>`` with MVN's connectors. ``metadata`` keys ``subject_label``,
        ``recording_date``, ``original_filename``, ``comment``, ``mvn_version``,
        ``first_frame_ms`` and ``subject_attributes`` are used when present.
    path
        Target file; written to a temporary file in the same folder first.
    version
        4 (MVN Analyze: ``time``, ``index``, ``tc``, ``ms`` on normal frames;
        calibration frames identity/tpose/tpose-isb) or 3 (MVN Studio: ``time``,
        ``index``; calibration frames tpose/npose; DOCTYPE line).
    namespace
        Put the elements in :data:`MVNX_NAMESPACE`, as MVN does.
    include_calibration_frames
        Write the (empty) calibration frames before the normal frames.
    joint_angle_xzy
        Optional XZY angles, same index and columns as ``trial.kinematics``,
        written as ``<jointAngleXZY>``.
    extra_frame_elements
        Optional ``{element name: (n_frames, k) array}`` written into every normal
        frame before ``<jointAngle>`` with 6 decimals, e.g. ``orientation`` or
        ``position`` to give a file realistic size. This package never reads them.
    time_decimals
        ``None`` (default) writes ``time`` losslessly (an integer when the
        millisecond value is whole, else Python's shortest round-trip repr);
        ``0`` rounds to whole milliseconds like MVN Analyze.
    chunk_frames
        Frames formatted per write call.

    Returns
    -------
    pathlib.Path
        ``path``.

    Notes
    -----
    Angles are written with 9 significant digits of their float32 value, so
    ``read_mvnx(write_mvnx(trial))`` equals the input exactly after casting both
    to float32, and writing a read file again reproduces it byte for byte.
    Orientation, position and the other MVN channels are not written unless
    given in ``extra_frame_elements``.
    """
    path = Path(path)
    if version not in CALIBRATION_FRAMES:
        raise ValueError(f"version must be 3 or 4, got {version!r}")
    kin = trial.kinematics
    joints = [j for j in JOINTS if j in set(trial.joints)]
    cols = kinematics_columns(joints)
    missing = [c for c in cols if c not in kin.columns]
    if missing:
        raise ValueError(f"write_mvnx needs all three planes of every joint; trial lacks {missing}")
    n = len(kin)
    if n == 0:
        raise ValueError("write_mvnx needs at least one frame")
    data = kin.loc[:, cols].to_numpy(dtype=np.float64)
    _check_writable(data, cols, "trial.kinematics")
    xzy = None
    if joint_angle_xzy is not None:
        if len(joint_angle_xzy) != n or not np.array_equal(joint_angle_xzy.index.to_numpy(), kin.index.to_numpy()):
            raise ValueError("joint_angle_xzy must have the same index as trial.kinematics")
        missing = [c for c in cols if c not in joint_angle_xzy.columns]
        if missing:
            raise ValueError(f"joint_angle_xzy lacks columns {missing}")
        xzy = joint_angle_xzy.loc[:, cols].to_numpy(dtype=np.float64)
        _check_writable(xzy, cols, "joint_angle_xzy")
    extras: list[tuple[str, np.ndarray]] = []
    for name, arr in (extra_frame_elements or {}).items():
        arr = np.asarray(arr, dtype=np.float64)
        if not _XML_NAME.match(name) or name in ANGLE_ELEMENTS:
            raise ValueError(f"extra_frame_elements: {name!r} is not a usable element name")
        if arr.ndim != 2 or arr.shape[0] != n:
            raise ValueError(f"extra_frame_elements[{name!r}] must have shape ({n}, k), got {arr.shape}")
        extras.append((name, arr))

    rate = trial.sampling_rate_hz
    md = trial.metadata or {}
    t_s = kin.index.to_numpy(dtype=np.float64)
    t_ms = t_s * 1000.0
    first_ms = md.get("first_frame_ms")
    first_ms = int(first_ms) if isinstance(first_ms, (int, np.integer)) else 0
    first_index = md.get("first_frame_index")
    first_index = int(first_index) if isinstance(first_index, (int, np.integer)) else 0

    xmlns = (
        f' xmlns="{MVNX_NAMESPACE}" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
        f' xsi:schemaLocation="{MVNX_NAMESPACE} {MVNX_NAMESPACE}/schema.xsd"'
        if namespace
        else ""
    )
    subject_attrs: dict[str, str] = {str(a): str(v) for a, v in (md.get("subject_attributes") or {}).items()}
    subject_attrs.update(
        {
            "label": str(md.get("subject_label", trial.subject_id)),
            "frameRate": f"{rate:g}" if float(f"{rate:g}") == rate else repr(rate),
            "segmentCount": str(len(SEGMENTS)),
            "recDate": str(md.get("recording_date", "")),
            "originalFilename": str(md.get("original_filename", "")),
        }
    )
    comment = escape(str(md.get("comment", "")))
    head = ['<?xml version="1.0" encoding="UTF-8" standalone="no"?>\n']
    if version == 3:
        head.append(f'<!DOCTYPE mvnx SYSTEM "{MVNX_NAMESPACE}/schema.dtd">\n')
    head.append(f'<mvnx version="{version}"{xmlns}>\n')
    head.append(
        f'<mvn version={quoteattr(str(md.get("mvn_version") or "0.0.0"))} build="analysis.io.mvnx.write_mvnx"/>\n'
    )
    head.append(f"<comment>{comment}</comment>\n")
    head.append("<subject" + "".join(f" {a}={quoteattr(v)}" for a, v in subject_attrs.items()) + ">\n")
    head.append(f"<comment>{comment}</comment>\n<segments>\n")
    head.extend(f'<segment label="{s}" id="{i + 1}"/>\n' for i, s in enumerate(SEGMENTS))
    head.append("</segments>\n<joints>\n")
    for j in joints:
        parent, child = JOINT_SEGMENTS[j]
        head.append(
            f'<joint label="{j}">\n<connector1>{parent}/{j}</connector1>\n<connector2>{child}/{j}</connector2>\n</joint>\n'
        )
    head.append(f'</joints>\n<frames segmentCount="{len(SEGMENTS)}" sensorCount="0" jointCount="{len(joints)}">\n')
    if include_calibration_frames:
        for i, ftype in enumerate(CALIBRATION_FRAMES[version]):
            if version == 4:
                head.append(f'<frame time="0" type="{ftype}"/>\n')
            else:
                idx = i - len(CALIBRATION_FRAMES[version])
                head.append(f'<frame time="0" index="{idx}" type="{ftype}"/>\n')

    ang_fmt = " ".join(["%.9g"] * data.shape[1])
    extra_fmts = [(name, " ".join(["%.6f"] * arr.shape[1])) for name, arr in extras]
    with atomic_open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write("".join(head))
        for s in range(0, n, chunk_frames):
            e = min(n, s + chunk_frames)
            rows = data[s:e].astype(np.float32).tolist()
            rows_xzy = xzy[s:e].astype(np.float32).tolist() if xzy is not None else None
            rows_extra = [arr[s:e].tolist() for _, arr in extras]
            out = []
            for r in range(e - s):
                i = s + r
                tms = float(t_ms[i])
                attrs = f'time="{_format_ms(tms, time_decimals)}" index="{first_index + i}"'
                if version == 4:
                    ms = first_ms + int(round(tms - float(t_ms[0])))
                    attrs += f' tc="{_timecode(t_s[i] - t_s[0], rate)}" ms="{ms}"'
                out.append(f'<frame {attrs} type="normal">\n')
                for (name, fmt), ex in zip(extra_fmts, rows_extra, strict=True):
                    out.append(f"<{name}>{fmt % tuple(ex[r])}</{name}>\n")
                out.append(f"<jointAngle>{ang_fmt % tuple(rows[r])}</jointAngle>\n")
                if rows_xzy is not None:
                    out.append(f"<jointAngleXZY>{ang_fmt % tuple(rows_xzy[r])}</jointAngleXZY>\n")
                out.append("</frame>\n")
            f.write("".join(out))
        f.write("</frames>\n</subject>\n</mvnx>\n")
    return path


def _check_writable(data: np.ndarray, cols: pd.MultiIndex, what: str) -> None:
    bad = ~np.isfinite(data)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise ValueError(f"{what}: MVNX cannot store non-finite angles; row {r}, column {cols[c]} is {data[r, c]}")
    big = np.abs(data) > np.finfo(np.float32).max
    if big.any():
        r, c = np.argwhere(big)[0]
        raise ValueError(f"{what}: value {data[r, c]} at row {r}, column {cols[c]} overflows float32")
