"""Writing the numbers a chapter reports: ``results/<chapter>/metrics.json``.

Every number the study reports is written here by code, never typed into
prose. A metrics file always states the data source and the profile it came
from; the full parameter set goes to ``provenance.json`` beside it.

Examples
--------
>>> import tempfile, pathlib, json
>>> root = pathlib.Path(tempfile.mkdtemp())
>>> p = write_metrics("demo", {"rmse_deg": 1.5, "n": 3}, data_source="synthetic cohort", profile="smoke",
...                   parameters={"seed": 1}, root=root)
>>> json.loads(p.read_text())["metrics"]
{'n': 3, 'rmse_deg': 1.5}
"""

from __future__ import annotations

import datetime as _dt
import math
import platform
import subprocess
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from .atomic import write_json_atomic
from .paths import PROJECT_ROOT, RESULTS_DIR


def jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, tuples and NaN (-> ``None``) into plain JSON values."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [jsonable(v) for v in obj.tolist()]
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating, float)):
        f = float(obj)
        return None if math.isnan(f) or math.isinf(f) else f
    return obj


def git_revision(root: Path = PROJECT_ROOT) -> str | None:
    """The current commit (with ``-dirty`` when the tree has changes), or ``None`` outside git."""
    try:
        rev = subprocess.run(
            ["git", "-C", str(root), "describe", "--always", "--dirty", "--abbrev=12"],
            capture_output=True,
            text=True,
            check=True,
            timeout=60,  # git checks every tracked file for --dirty: seconds on a loaded 2-core machine
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return rev or None


def write_metrics(
    chapter: str,
    metrics: Mapping[str, Any],
    *,
    data_source: str,
    profile: str,
    parameters: Mapping[str, Any],
    root: Path = RESULTS_DIR,
) -> Path:
    """Write ``<root>/<chapter>/metrics.json`` and ``provenance.json`` atomically.

    Parameters
    ----------
    chapter
        Folder name, e.g. ``"methods"``, ``"ch4_coordination"``.
    metrics
        Nested mapping of the numbers the chapter reports.
    data_source
        Which data the numbers came from: for chapter results one of
        ``analysis.io.constants.DATA_SOURCES`` ("synthetic cohort", "real
        public mocap", "user data"); for methods checks a description such as
        ``"published worked examples"``.
    profile
        The parameter profile (smoke/default/full).
    parameters
        The exact parameters used (as the stage received them).
    """
    if not data_source:
        raise ValueError("data_source is required: every output states which data it came from")
    out_dir = root / chapter
    metrics_path = write_json_atomic(
        out_dir / "metrics.json",
        {"data_source": data_source, "profile": profile, "metrics": jsonable(metrics)},
    )
    write_json_atomic(
        out_dir / "provenance.json",
        {
            "chapter": chapter,
            "data_source": data_source,
            "profile": profile,
            "parameters": jsonable(parameters),
            "analysis_version": __version__,
            "git_revision": git_revision(),
            "python": platform.python_version(),
            "written_utc": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        },
    )
    return metrics_path
