"""The interim format: one parquet file per trial, canonical columns, metadata kept.

The ingest stage converts every raw source (MVNX, the lab's CSV export, public
mocap, ...) into ``data/interim/<source>/<subject>/<activity>/<trial>.parquet``.
Each file holds the kinematics (index ``time_s``, columns ``joint|plane``
flattened to strings such as ``"jRightKnee|Sagittal"``) and, when the source
has them, the per-frame labels as ``label|<name>`` columns. The trial's
identity, rate, data source and metadata travel in the parquet schema metadata
(key ``analysis.trial``, JSON), so a file is self-describing.

Examples
--------
>>> import tempfile, pathlib, numpy as np, pandas as pd
>>> from analysis.io.constants import kinematics_columns
>>> kin = pd.DataFrame(np.arange(6.0).reshape(2, 3), index=pd.Index([0.0, 1 / 60], name="time_s"),
...                    columns=kinematics_columns(["jRightKnee"]))
>>> trial = Trial("007", "walk", "1", 60.0, kin, metadata={"height_m": 1.8}, data_source="synthetic cohort")
>>> path = write_trial_parquet(trial, pathlib.Path(tempfile.mkdtemp()) / "t.parquet")
>>> back = read_trial_parquet(path)
>>> back.subject_id, back.metadata["height_m"], back.kinematics.equals(kin)
('007', 1.8, True)
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..atomic import atomic_path
from .constants import COLUMN_LEVELS, TIME_INDEX
from .dataset import Dataset
from .errors import DataFormatError
from .trial import Trial

METADATA_KEY = b"analysis.trial"
LABEL_PREFIX = "label|"
SEPARATOR = "|"
FORMAT_VERSION = 1


def _json_default(obj: Any) -> Any:
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (pd.Timestamp,)):
        return obj.isoformat()
    if isinstance(obj, Path):
        return obj.as_posix()
    if isinstance(obj, (set, tuple)):
        return list(obj)
    return str(obj)


def trial_to_frame(trial: Trial) -> pd.DataFrame:
    """Kinematics (and labels) as one flat DataFrame with string columns."""
    kin = trial.kinematics.copy()
    kin.columns = [f"{j}{SEPARATOR}{p}" for j, p in kin.columns]
    if trial.labels is not None:
        labels = trial.labels.copy()
        labels.index = kin.index
        labels.columns = [f"{LABEL_PREFIX}{c}" for c in labels.columns]
        kin = pd.concat([kin, labels], axis=1)
    kin.index.name = TIME_INDEX
    return kin


def write_trial_parquet(trial: Trial, path: str | os.PathLike, *, source_name: str | None = None) -> Path:
    """Write ``trial`` to ``path`` (parquet, zstd) atomically; return the path."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    table = pa.Table.from_pandas(trial_to_frame(trial), preserve_index=True)
    info = {
        "format_version": FORMAT_VERSION,
        "subject_id": trial.subject_id,
        "activity": trial.activity,
        "trial_id": trial.trial_id,
        "sampling_rate_hz": trial.sampling_rate_hz,
        "data_source": trial.data_source,
        "source_path": trial.source_path,
        "source_name": source_name,
        "metadata": trial.metadata,
    }
    meta = dict(table.schema.metadata or {})
    meta[METADATA_KEY] = json.dumps(info, default=_json_default, sort_keys=True).encode()
    table = table.replace_schema_metadata(meta)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd")
    return path


def read_trial_parquet(path: str | os.PathLike) -> Trial:
    """Read a trial written by :func:`write_trial_parquet`."""
    import pyarrow.parquet as pq

    path = Path(path)
    try:
        table = pq.read_table(path)
    except (OSError, ValueError) as exc:
        raise DataFormatError(path, "file", "a parquet file", f"unreadable data ({exc})") from exc
    meta = table.schema.metadata or {}
    if METADATA_KEY not in meta:
        raise DataFormatError(path, "schema metadata", f"key {METADATA_KEY.decode()!r}", "none (not an interim trial)")
    info = json.loads(meta[METADATA_KEY])
    df = table.to_pandas()
    label_cols = [c for c in df.columns if c.startswith(LABEL_PREFIX)]
    kin = df.drop(columns=label_cols)
    bad = [c for c in kin.columns if SEPARATOR not in c]
    if bad:
        raise DataFormatError(path, f"column {bad[0]!r}", "'joint|plane' column names", repr(bad[0]))
    kin.columns = pd.MultiIndex.from_tuples(
        [tuple(c.split(SEPARATOR, 1)) for c in kin.columns], names=list(COLUMN_LEVELS)
    )
    kin.index.name = TIME_INDEX
    labels = None
    if label_cols:
        labels = df[label_cols].rename(columns=lambda c: c[len(LABEL_PREFIX) :])
        labels.index.name = TIME_INDEX
    return Trial(
        subject_id=info["subject_id"],
        activity=info["activity"],
        trial_id=info["trial_id"],
        sampling_rate_hz=info["sampling_rate_hz"],
        kinematics=kin,
        labels=labels,
        metadata=info.get("metadata") or {},
        data_source=info["data_source"],
        source_path=info.get("source_path"),
    )


def interim_trial_path(root: Path, source: str, subject: str, activity: str, trial: str) -> Path:
    """``<root>/<source>/<subject>/<activity>/<trial>.parquet`` with path-safe names."""

    def safe(s: str) -> str:
        return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in str(s))

    return root / safe(source) / safe(subject) / safe(activity) / f"{safe(trial)}.parquet"


class InterimDataset(Dataset):
    """All interim trials under ``root`` (the ingest stage's output).

    Parameters
    ----------
    root
        Usually :data:`analysis.paths.INTERIM_DIR`.
    sources
        Restrict to these source names (sub-folders); all when ``None``.

    The index combines the sources' ``<root>/<source>/index.csv`` (written by
    the ingest stage; trials the stage skipped are left out), so creating it
    opens no trial file.
    """

    def __init__(
        self, root: str | os.PathLike, *, sources: list[str] | None = None, subset_index: pd.DataFrame | None = None
    ):
        self.root = root
        self.sources = sources
        super().__init__(subset_index=subset_index)

    def create_index(self) -> pd.DataFrame:
        idx = combine_indexes(Path(self.root))
        if idx.empty:
            raise FileNotFoundError(
                f"no <source>/index.csv under {self.root}: run the ingest stage (dvc repro ingest) first"
            )
        if self.sources is not None:
            idx = idx[idx["source"].isin(self.sources)]
        if "status" in idx.columns:
            idx = idx[idx["status"] == "ok"]
        return idx.reset_index(drop=True)

    def _load_trial(self, row: pd.Series) -> Trial:
        return read_trial_parquet(Path(self.root) / row["interim_path"])


def combine_indexes(root: Path) -> pd.DataFrame:
    """All sources' ``index.csv`` under ``root`` in one table (empty when none)."""
    parts = [
        pd.read_csv(p, dtype={"subject": str, "activity": str, "trial": str, "source": str})
        for p in sorted(Path(root).glob("*/index.csv"))
    ]
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()
