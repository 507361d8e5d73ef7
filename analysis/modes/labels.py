"""The hand-over files of Chapter 5: gait-cycle mode labels and the modes' reference patterns.

Chapter 5 writes :data:`analysis.paths.GAIT_CYCLE_LABELS_FILE`
(``data/processed/gait_cycle_labels.parquet``): one row per right-knee gait
cycle of every terrain-cohort trial, with the cluster it was assigned to (by
the clustering for the training subjects, by the KNN classifier for the others)
and the name of that cluster after matching it to the manual labels. Chapter 6
reads it with :func:`read_cycle_labels`, which checks the columns, their types
and their values, so a broken file fails loudly with the file and column named.

The per-mode reference trajectories (mean and 25th-75th percentiles of the
training cycles, 0..100 % of the cycle) go to :data:`GAIT_CYCLE_MODES_FILE`.

Examples
--------
>>> import tempfile, pathlib
>>> df = pd.DataFrame({SOURCE: ["s"], SUBJECT: ["T01"], ACTIVITY: ["building_route"], TRIAL: ["1"],
...                    CYCLE: [0], START_S: [1.0], END_S: [2.1], CLUSTER: [0], MODE: ["flat"],
...                    SPLIT: [SPLIT_TRAIN], MANUAL_LABEL: ["flat"]})
>>> path = write_cycle_labels(df, pathlib.Path(tempfile.mkdtemp()) / "labels.parquet")
>>> read_cycle_labels(path)[[SUBJECT, CYCLE, MODE]].to_dict("records")
[{'subject': 'T01', 'cycle': 0, 'mode': 'flat'}]
>>> write_cycle_labels(df.assign(split="dev"), path)
Traceback (most recent call last):
...
analysis.io.errors.DataFormatError: <table>: column 'split': expected values in ['new_building', 'test', 'train'], found ['dev']
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pandas as pd

from ..atomic import atomic_path
from ..io.errors import DataFormatError
from ..paths import GAIT_CYCLE_LABELS_FILE, PROCESSED_DIR

#: The per-mode reference patterns (mean and 25th-75th percentile per percent of the cycle).
GAIT_CYCLE_MODES_FILE: Path = PROCESSED_DIR / "gait_cycle_modes.parquet"

SOURCE = "source"
SUBJECT = "subject"
ACTIVITY = "activity"
TRIAL = "trial"
#: Cycle number within its trial, 0, 1, ... in time order.
CYCLE = "cycle"
#: Cycle start and end, seconds on the kinematics clock from the trial's start.
START_S = "start_s"
END_S = "end_s"
#: Cluster number 0..K-1 at the chosen K.
CLUSTER = "cluster"
#: The cluster's name after matching to the manual labels (one of MODE_NAMES or ``mode_<k>``).
MODE = "mode"
SPLIT = "split"
#: Majority ground-truth terrain class over the cycle; for evaluation only.
MANUAL_LABEL = "manual_label"

LABEL_COLUMNS: tuple[str, ...] = (
    SOURCE,
    SUBJECT,
    ACTIVITY,
    TRIAL,
    CYCLE,
    START_S,
    END_S,
    CLUSTER,
    MODE,
    SPLIT,
    MANUAL_LABEL,
)

FLAT = "flat"
STAIR_ASCENT = "stair_ascent"
STAIR_DESCENT = "stair_descent"
#: The three dominant classes of the manual labels, in table order.
MODE_NAMES: tuple[str, ...] = (FLAT, STAIR_ASCENT, STAIR_DESCENT)

SPLIT_TRAIN = "train"
SPLIT_TEST = "test"
SPLIT_NEW_BUILDING = "new_building"
SPLITS: tuple[str, ...] = (SPLIT_TRAIN, SPLIT_TEST, SPLIT_NEW_BUILDING)

#: Columns of the reference-pattern file.
PERCENT = "percent"
MEAN_DEG = "mean_deg"
P25_DEG = "p25_deg"
P75_DEG = "p75_deg"
PATTERN_COLUMNS: tuple[str, ...] = (MODE, PERCENT, MEAN_DEG, P25_DEG, P75_DEG)

_EXTRA_MODE = re.compile(r"^mode_\d+$")
_STR_COLUMNS = (SOURCE, SUBJECT, ACTIVITY, TRIAL, MODE, SPLIT, MANUAL_LABEL)


def extra_mode_name(cluster: int) -> str:
    """Name of a cluster that matched no manual label.

    Examples
    --------
    >>> extra_mode_name(3)
    'mode_3'
    """
    return f"mode_{int(cluster)}"


def is_mode_name(name: str) -> bool:
    """Whether ``name`` is a valid mode name (a manual class or ``mode_<k>``).

    Examples
    --------
    >>> is_mode_name("flat"), is_mode_name("mode_4"), is_mode_name("ramp")
    (True, True, False)
    """
    return name in MODE_NAMES or bool(_EXTRA_MODE.match(str(name)))


def _fail(path, column: str, expected: str, found) -> DataFormatError:
    return DataFormatError(path, f"column {column!r}", expected, str(found))


def _select(df: pd.DataFrame, columns: tuple[str, ...], path) -> pd.DataFrame:
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise DataFormatError(path, "columns", f"columns {list(columns)}", f"{missing} missing")
    return df.loc[:, list(columns)].reset_index(drop=True).copy()


def _finite_floats(out: pd.DataFrame, columns, path, expected: str) -> None:
    for col in columns:
        values = pd.to_numeric(out[col], errors="coerce")
        if values.isna().any() or not np.isfinite(values).all():
            raise _fail(path, col, expected, "missing or non-finite values")
        out[col] = values.astype("float64")


def _check_modes(out: pd.DataFrame, path) -> None:
    bad = sorted(m for m in set(out[MODE]) if not is_mode_name(m))
    if bad:
        raise _fail(path, MODE, f"values in {list(MODE_NAMES)} or 'mode_<k>'", bad)


def _write(out: pd.DataFrame, path: str | os.PathLike) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        out.to_parquet(tmp, index=False)
    return path


def _read(path: str | os.PathLike, what: str) -> tuple[pd.DataFrame, Path]:
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no {what}; run the modes stage (dvc repro modes) first")
    return pd.read_parquet(path), path


def validate_cycle_labels(df: pd.DataFrame, path: str | os.PathLike = "<table>") -> pd.DataFrame:
    """Check a cycle-label table against the contract and return it with canonical dtypes and column order.

    Raises :class:`~analysis.io.errors.DataFormatError` naming ``path`` and
    the offending column.
    """
    out = _select(df, LABEL_COLUMNS, path)
    for col in _STR_COLUMNS:
        if out[col].isna().any():
            raise _fail(path, col, "no missing values", f"{int(out[col].isna().sum())} missing")
        out[col] = out[col].astype(str)
    for col in (CYCLE, CLUSTER):
        values = pd.to_numeric(out[col], errors="coerce")
        if values.isna().any() or not np.all(np.equal(np.mod(values, 1), 0)) or (values < 0).any():
            raise _fail(path, col, "non-negative integers", out[col][values.isna() | (values < 0)].head(3).tolist())
        out[col] = values.astype("int64")
    _finite_floats(out, (START_S, END_S), path, "finite seconds")
    if (out[END_S] <= out[START_S]).any():
        raise _fail(path, END_S, f"{END_S} > {START_S}", f"{int((out[END_S] <= out[START_S]).sum())} cycle(s) not")
    bad = sorted(set(out[SPLIT]) - set(SPLITS))
    if bad:
        raise _fail(path, SPLIT, f"values in {sorted(SPLITS)}", bad)
    bad = sorted(set(out[MANUAL_LABEL]) - set(MODE_NAMES))
    if bad:
        raise _fail(path, MANUAL_LABEL, f"values in {list(MODE_NAMES)}", bad)
    _check_modes(out, path)
    per_cluster = out.groupby(CLUSTER)[MODE].nunique()
    if (per_cluster > 1).any():
        raise _fail(
            path, MODE, "one mode name per cluster", f"cluster(s) {per_cluster[per_cluster > 1].index.tolist()}"
        )
    keys = [SOURCE, SUBJECT, ACTIVITY, TRIAL, CYCLE]
    if out.duplicated(keys).any():
        raise _fail(path, CYCLE, "one row per (source, subject, activity, trial, cycle)", "duplicates")
    return out


def write_cycle_labels(df: pd.DataFrame, path: str | os.PathLike = GAIT_CYCLE_LABELS_FILE) -> Path:
    """Validate ``df`` and write it to ``path`` (parquet) atomically; returns the path."""
    return _write(validate_cycle_labels(df), path)


def read_cycle_labels(path: str | os.PathLike = GAIT_CYCLE_LABELS_FILE) -> pd.DataFrame:
    """Read and validate the cycle labels (Chapter 6's entry point).

    Raises ``FileNotFoundError`` when the file is absent (run the ``modes``
    stage) and :class:`~analysis.io.errors.DataFormatError` when it breaks the
    contract.
    """
    return validate_cycle_labels(*_read(path, "gait-cycle labels"))


def validate_mode_patterns(df: pd.DataFrame, path: str | os.PathLike = "<table>") -> pd.DataFrame:
    """Check a reference-pattern table (mode, percent 0..100, mean/p25/p75 in degrees)."""
    out = _select(df, PATTERN_COLUMNS, path)
    out[MODE] = out[MODE].astype(str)
    _check_modes(out, path)
    _finite_floats(out, (PERCENT, MEAN_DEG, P25_DEG, P75_DEG), path, "finite numbers")
    if ((out[PERCENT] < 0) | (out[PERCENT] > 100)).any():
        raise _fail(path, PERCENT, "values in [0, 100]", "values outside")
    if (out[P25_DEG] > out[P75_DEG]).any():
        raise _fail(path, P25_DEG, f"{P25_DEG} <= {P75_DEG}", "a larger value")
    return out


def write_mode_patterns(df: pd.DataFrame, path: str | os.PathLike = GAIT_CYCLE_MODES_FILE) -> Path:
    """Validate and write the reference patterns atomically; returns the path."""
    return _write(validate_mode_patterns(df), path)


def read_mode_patterns(path: str | os.PathLike = GAIT_CYCLE_MODES_FILE) -> pd.DataFrame:
    """Read and validate the per-mode reference patterns."""
    return validate_mode_patterns(*_read(path, "mode patterns"))


def mode_patterns(cycles: np.ndarray, modes: np.ndarray) -> pd.DataFrame:
    """Reference patterns of ``(n_cycles, n_points)`` cycles grouped by mode name.

    Examples
    --------
    >>> cyc = np.vstack([np.zeros(101), np.ones(101) * 2, np.ones(101) * 10])
    >>> p = mode_patterns(cyc, np.array(["flat", "flat", "stair_ascent"]))
    >>> p.groupby(MODE)[MEAN_DEG].first().to_dict()
    {'flat': 1.0, 'stair_ascent': 10.0}
    """
    cycles = np.asarray(cycles, dtype=float)
    modes = np.asarray(modes).astype(str)
    if cycles.ndim != 2 or cycles.shape[0] != modes.shape[0]:
        raise ValueError(f"cycles must be (n_cycles, n_points) matching {modes.shape[0]} modes, got {cycles.shape}")
    percent = np.linspace(0.0, 100.0, cycles.shape[1])
    parts = []
    for mode in sorted(set(modes)):
        c = cycles[modes == mode]
        p25, p75 = np.percentile(c, [25, 75], axis=0)
        parts.append(pd.DataFrame({MODE: mode, PERCENT: percent, MEAN_DEG: c.mean(axis=0), P25_DEG: p25, P75_DEG: p75}))
    return pd.concat(parts, ignore_index=True)
