"""Reading the generator's error-floor file (written by :mod:`analysis.synth.floor`).

Kept apart from the generator so that a reader (Chapter 4) depends on the file's format only, not on the
generator's code. :func:`read_error_floor` checks the structure and raises
:class:`~analysis.io.errors.DataFormatError` naming the file, the place and what was expected.

Examples
--------
>>> import json, tempfile
>>> from pathlib import Path
>>> p = Path(tempfile.mkdtemp()) / "error_floor.json"
>>> _ = p.write_text(json.dumps({"description": "", "joints": {"knee": ["jRightKnee", "Sagittal"],
...     "ankle": ["jRightAnkle", "Sagittal"]}, "by_activity": {}, "by_trial": [], "terms": {}}))
>>> read_error_floor(p)["by_activity"]
{}
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

from .errors import DataFormatError

#: The predicted channels: short name -> (joint, plane).
TARGETS: dict[str, tuple[str, str]] = {"knee": ("jRightKnee", "Sagittal"), "ankle": ("jRightAnkle", "Sagittal")}
#: Chapter 4's activity groups (a test keeps them equal to ``analysis.coordination.splits.ACTIVITY_GROUPS``).
ACTIVITY_GROUPS: tuple[str, ...] = ("flat", "stairs", "champ")

_REQUIRED = ("description", "joints", "by_activity", "by_trial", "terms")
_GROUP_FIELDS = ("within_trial_deg", "unseen_subject_deg", "subject_style_deg", "n_frames", "n_trials")


def read_error_floor(path: str | os.PathLike) -> dict:
    """Read and check an error-floor file; :class:`~analysis.io.errors.DataFormatError` names what is wrong."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise DataFormatError(path, "file", "a readable UTF-8 JSON file", type(exc).__name__) from exc
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataFormatError(path, f"line {exc.lineno} column {exc.colno}", "valid JSON", exc.msg) from exc
    if not isinstance(data, dict):
        raise DataFormatError(path, "top level", "an object", type(data).__name__)
    missing = [k for k in _REQUIRED if k not in data]
    if missing:
        raise DataFormatError(path, "top level", f"keys {list(_REQUIRED)}", f"missing {missing}")
    if data["joints"] != {name: list(jp) for name, jp in TARGETS.items()}:
        raise DataFormatError(path, "'joints'", repr({n: list(jp) for n, jp in TARGETS.items()}), repr(data["joints"]))
    groups = data["by_activity"]
    if not isinstance(groups, dict):
        raise DataFormatError(path, "'by_activity'", "an object", type(groups).__name__)
    for group, entry in groups.items():
        if group not in ACTIVITY_GROUPS:
            raise DataFormatError(path, "'by_activity'", f"groups from {list(ACTIVITY_GROUPS)}", repr(group))
        for name in TARGETS:
            where = f"'by_activity.{group}.{name}'"
            sub = entry.get(name) if isinstance(entry, dict) else None
            if not isinstance(sub, dict):
                raise DataFormatError(path, where, "an object", repr(sub))
            for key in _GROUP_FIELDS:
                value = sub.get(key)
                if (
                    isinstance(value, bool)
                    or not isinstance(value, (int, float))
                    or not math.isfinite(value)
                    or value < 0
                ):
                    raise DataFormatError(path, f"{where[:-1]}.{key}'", "a finite number >= 0", repr(value))
    if not isinstance(data["by_trial"], list):
        raise DataFormatError(path, "'by_trial'", "a list", type(data["by_trial"]).__name__)
    return data
