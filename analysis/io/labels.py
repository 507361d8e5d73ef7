"""A trial's manual labels: where they lie beside the raw trial, and how they are read and written.

The dissertation's chapters compare their results with manual labels (activity,
terrain, locomotion mode, heel strikes and toe-offs per frame). For the
synthetic cohort these are the generator's ground truth; for a real recording
they are an annotation file the user provides. Both follow one naming
convention, beside the raw trial:

================================================  ==============================================
raw trial                                         its labels
================================================  ==============================================
a file ``<folder>/<stem>.<ext>`` (e.g. MVNX)       ``<folder>/<stem>.truth.parquet``
a lab trial folder ``<trial>/`` (or its           ``<trial>/truth.parquet``
``jointDataRaw.csv``)
================================================  ==============================================

The file is a parquet table with one row per labelled frame, indexed by time in
seconds (index name ``time_s``, increasing), one column per label. The ingest
stage (:mod:`analysis.io.ingest`) copies it, unchanged, beside the trial's
interim parquet as ``<trial>.labels.parquet``; chapters read it from there
(:func:`analysis.io.interim.read_trial_labels`,
:attr:`analysis.io.interim.InterimDataset.labels_`), never from the raw data.

Examples
--------
>>> labels_path_for("raw/S01/walk/S01_walk_1.mvnx").as_posix()
'raw/S01/walk/S01_walk_1.truth.parquet'
>>> labels_path_for("raw/lab/T01/route/1/jointDataRaw.csv").as_posix()
'raw/lab/T01/route/1/truth.parquet'
>>> import tempfile, pathlib, pandas as pd
>>> table = pd.DataFrame({"mode": ["walk", "stair_ascent"]}, index=pd.Index([0.0, 0.5], name="time_s"))
>>> path = write_labels(table, pathlib.Path(tempfile.mkdtemp()) / "t.labels.parquet")
>>> read_labels(path).equals(table)
True
"""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from ..atomic import atomic_path
from .constants import TIME_INDEX
from .errors import DataFormatError

__all__ = [
    "FOLDER_LABELS_NAME",
    "INTERIM_LABELS_SUFFIX",
    "LABELS_SUFFIX",
    "labels_path_for",
    "read_labels",
    "write_labels",
]

#: Suffix of the labels file beside a raw trial file: ``<stem>.truth.parquet``.
LABELS_SUFFIX = ".truth.parquet"
#: Name of the labels file inside a raw trial folder (lab layout).
FOLDER_LABELS_NAME = "truth.parquet"
#: Suffix of the labels file beside an interim trial: ``<trial>.labels.parquet``.
INTERIM_LABELS_SUFFIX = ".labels.parquet"


def labels_path_for(raw_path: str | os.PathLike) -> Path:
    """The labels file of a raw trial file (``<stem>.truth.parquet``) or trial folder (``truth.parquet``).

    Parameters
    ----------
    raw_path
        The raw trial: a file (MVNX, BVH, ...), a lab trial folder or its ``jointDataRaw.csv``.

    Returns
    -------
    Path
        Where the labels are (whether or not the file exists).
    """
    p = Path(raw_path)
    if p.is_dir() or p.name == "jointDataRaw.csv":
        folder = p if p.is_dir() else p.parent
        return folder / FOLDER_LABELS_NAME
    return p.with_name(p.stem + LABELS_SUFFIX)


def read_labels(path: str | os.PathLike) -> pd.DataFrame:
    """Read a labels file: a parquet table indexed by increasing ``time_s``, returned as stored.

    Parameters
    ----------
    path
        A file following the convention of this module (ground truth sidecar, annotation file or interim copy).

    Returns
    -------
    DataFrame
        Exactly the stored table (columns, dtypes and values unchanged).

    Raises
    ------
    DataFormatError
        When the file is not a readable parquet table or its index is not an increasing time in seconds.
    """
    import pyarrow as pa

    path = Path(path)
    try:
        table = pd.read_parquet(path)
    except (OSError, ValueError, pa.ArrowException) as exc:
        raise DataFormatError(path, "file", "a parquet table of per-frame labels", f"unreadable data ({exc})") from exc
    index = table.index
    if index.name != TIME_INDEX or not pd.api.types.is_numeric_dtype(index.dtype):
        raise DataFormatError(
            path, "index", f"a numeric index named {TIME_INDEX!r} (seconds)", f"{index.name!r} of dtype {index.dtype}"
        )
    if not index.is_monotonic_increasing:
        raise DataFormatError(path, f"index {TIME_INDEX!r}", "increasing times", "times that decrease")
    return table


def write_labels(labels: pd.DataFrame, path: str | os.PathLike) -> Path:
    """Write a labels table to ``path`` (parquet, zstd, index kept) atomically; return the path.

    The same table always gives the same bytes, wherever it is written.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    table = pa.Table.from_pandas(labels, preserve_index=True)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd")
    return path
