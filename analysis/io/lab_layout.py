"""The lab's folder layout: file and column names, and the per-subject ``userStats.csv``.

Shared by the reader and dataset (:mod:`analysis.io.lab`) and the writer
(:mod:`analysis.io.lab_writer`); the layout itself is described in
:mod:`analysis.io.lab`.

Examples
--------
>>> _lab_column("ang", "jRightKnee", "Transverse"), _stat_key("Body Height (cm)")
('ang_jRightKnee_Trans', ('bodyheight', 'cm'))
"""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import Any

import pandas as pd

from .constants import LAB_PLANE_NAMES
from .errors import DataFormatError

__all__ = ["FRAMES_DIR", "FRAME_NAME_FORMAT", "LAB_CSV_NAME", "TIME_COLUMNS", "USER_STATS_NAME", "read_user_stats"]

#: Name of the per-trial kinematics table.
LAB_CSV_NAME = "jointDataRaw.csv"
#: Name of the per-subject anthropometrics table.
USER_STATS_NAME = "userStats.csv"
#: Folder of head-camera images, next to the CSV.
FRAMES_DIR = "frames"
#: File names of the head-camera images (numbered from 1, like ffmpeg).
FRAME_NAME_FORMAT = "op-%08d.jpg"
#: Time columns in order of preference, with their factor to seconds.
TIME_COLUMNS: dict[str, float] = {"relTime": 1e-3, "time_s": 1.0, "time": 1.0, "absTime": 1.0}

_PLANE_FROM_LAB = {**LAB_PLANE_NAMES, "Transverse": "Transverse"}
_PLANE_TO_LAB = {v: k for k, v in LAB_PLANE_NAMES.items()}
_SERIES = re.compile(r"^(ang|vel|acc)_(.+)_([A-Za-z]+)$")
_COM = re.compile(r"^COM_([xyz])$")
_UNIT = re.compile(r"^(.*?)\s*[\(\[]\s*(m|cm|mm)\s*[\)\]]\s*$", re.IGNORECASE)
_UNIT_FACTOR = {"m": 1.0, "cm": 0.01, "mm": 0.001}
_RESERVED = {*TIME_COLUMNS, "frames", "uid"}


def _lab_column(prefix: str, joint: str, plane: str) -> str:
    return f"{prefix}_{joint}_{_PLANE_TO_LAB[plane]}"


def _find_csv(trial_dir: Path) -> Path | None:
    for candidate in (trial_dir / LAB_CSV_NAME, trial_dir / "raw" / LAB_CSV_NAME):
        if candidate.is_file():
            return candidate
    return None


# --------------------------------------------------------------------------------------
# user stats
# --------------------------------------------------------------------------------------


def _stat_key(name: str) -> tuple[str, str | None]:
    name = str(name).strip()
    unit = None
    m = _UNIT.match(name)
    if m:
        name, unit = m.group(1), m.group(2).lower()
    return re.sub(r"[\s_]+", "", name).lower(), unit


def read_user_stats(path: str | os.PathLike) -> dict[str, Any]:
    """Read a subject's ``userStats.csv``; return ``height_m``, ``arm_span_m`` and the raw row.

    Accepts the lab's wide layout (a header row with ``Body Height``, ``Arm Span``
    and other columns, then one row of values) and a two-column ``name,value``
    layout. See the module notes for how units are decided.
    """
    path = Path(path)
    if not path.is_file():
        raise DataFormatError(
            path, "file", f"{USER_STATS_NAME} with 'Body Height' and 'Arm Span' for this subject", "no such file"
        )
    try:
        table = pd.read_csv(path, dtype=str, keep_default_na=False, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
        raise DataFormatError(path, "file", "a CSV table", str(err).strip()) from None
    raw: dict[str, str] = {}
    wanted = {"bodyheight", "armspan"}
    first_column = [str(table.columns[0]), *table.iloc[:, 0].astype(str)] if table.shape[1] >= 2 else []
    if wanted & {_stat_key(c)[0] for c in first_column[1:]}:
        # two-column "name,value" layout (with or without a header row)
        pairs = [(str(table.columns[0]), str(table.columns[1]))]
        pairs += [(str(a), str(b)) for a, b in table.iloc[:, :2].itertuples(index=False)]
        raw = {a.strip(): b.strip() for a, b in pairs}
    else:
        if len(table) < 1:
            raise DataFormatError(path, "line 2", "one row of values under the header", "no rows")
        raw = {str(c).strip(): str(v).strip() for c, v in table.iloc[0].items()}
    out: dict[str, Any] = {"user_stats": raw, "user_stats_units": {}}
    for key, label, meta in (("bodyheight", "Body Height", "height_m"), ("armspan", "Arm Span", "arm_span_m")):
        found = [name for name in raw if _stat_key(name)[0] == key]
        if not found:
            raise DataFormatError(path, "header", f"a {label!r} field", f"fields {list(raw)}")
        name = found[0]
        unit = _stat_key(name)[1]
        try:
            value = float(raw[name])
        except ValueError:
            raise DataFormatError(path, f"field {name!r}", "a number", repr(raw[name])) from None
        if unit is not None:
            how = f"{unit} (from the header)"
        elif 0.3 <= value <= 3.0:
            unit, how = "m", "m (value between 0.3 and 3)"
        elif 30.0 <= value <= 300.0:
            unit, how = "cm", "cm (value between 30 and 300)"
        else:
            raise DataFormatError(
                path, f"field {name!r}", "a length in metres (0.3-3) or centimetres (30-300)", repr(raw[name])
            )
        metres = value * _UNIT_FACTOR[unit]
        if not (math.isfinite(metres) and 0.3 <= metres <= 3.0):
            raise DataFormatError(path, f"field {name!r}", "a plausible human length (0.3-3 m)", f"{metres:g} m")
        out[meta] = round(metres, 12)
        out["user_stats_units"][label] = how
    return out
