"""Writing a trial in the lab's CSV layout: :func:`write_lab_trial`, every file atomically.

Also importable as ``analysis.io.lab.write_lab_trial``; the layout is
described in :mod:`analysis.io.lab`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..atomic import atomic_open, atomic_path
from .constants import JOINTS, kinematics_columns
from .lab_layout import (
    _COM,
    _RESERVED,
    _SERIES,
    FRAME_NAME_FORMAT,
    FRAMES_DIR,
    LAB_CSV_NAME,
    USER_STATS_NAME,
    _lab_column,
    _stat_key,
)
from .trial import Trial

__all__ = ["write_lab_trial"]


def write_lab_trial(
    trial: Trial,
    root: str | os.PathLike,
    *,
    frames: Any = None,
    derivatives: str | Mapping[str, pd.DataFrame] | None = "gradient",
    write_user_stats: bool = True,
    jpeg_quality: int = 90,
) -> Path:
    """Write ``trial`` in the lab's layout under ``root``; every file atomically.

    Parameters
    ----------
    trial
        Kinematics (every joint with all three planes) become ``ang_`` columns,
        the time ``relTime`` (ms), labels extra columns, and ``uid`` is
        ``<subject>/<activity>/<trial>``.
    root
        Dataset root; the trial goes to ``<root>/<subject>/<activity>/<trial>/``.
    frames
        Optional head-camera images, one per kinematics row: a sequence of
        ``(H, W, 3)`` uint8 arrays or a :class:`~analysis.io.trial.VideoStream`
        of the same length. Written as ``frames/op-00000001.jpg`` ... (JPEG,
        lossy) and named in a ``frames`` column. The lab's images are 320 x 240.
    derivatives
        ``"gradient"`` (default) writes ``vel_``/``acc_`` columns computed with
        :func:`numpy.gradient` over time; a mapping ``{"vel": df, "acc": df}``
        writes the given frames; ``None`` writes none.
    write_user_stats
        Write ``<root>/<subject>/userStats.csv`` (``Body Height``, ``Arm Span`` in
        metres, from ``trial.metadata["height_m"]``/``["arm_span_m"]``, plus the
        other raw fields of ``metadata["user_stats"]``).
    jpeg_quality
        JPEG quality of the images.

    Returns
    -------
    pathlib.Path
        The trial folder.

    Notes
    -----
    Floats are written with Python's shortest round-trip representation and read
    back with pandas' round-trip parser, so angles round-trip exactly; times go
    through milliseconds and agree to within 1e-12 s. Images are written first
    and the CSV last, so a trial folder is complete once its CSV exists.
    """
    kin = trial.kinematics
    joints = [j for j in JOINTS if j in set(trial.joints)]
    cols = kinematics_columns(joints)
    missing = [c for c in cols if c not in kin.columns]
    if missing:
        raise ValueError(f"write_lab_trial needs all three planes of every joint; trial lacks {missing}")
    n = len(kin)
    t = kin.index.to_numpy(dtype=np.float64)
    ang = kin.loc[:, cols].to_numpy(dtype=np.float64)

    trial_dir = Path(root) / trial.subject_id / trial.activity / trial.trial_id

    out: dict[str, Any] = {"relTime": t * 1000.0, "uid": [f"{trial.subject_id}/{trial.activity}/{trial.trial_id}"] * n}
    for k, (j, p) in enumerate(cols):
        out[_lab_column("ang", j, p)] = ang[:, k]
    if derivatives is not None:
        if isinstance(derivatives, str):
            if derivatives != "gradient":
                raise ValueError(f"derivatives must be 'gradient', a mapping or None, got {derivatives!r}")
            if n > 1:
                vel = np.gradient(ang, t, axis=0)
                acc = np.gradient(vel, t, axis=0)
            else:
                vel = acc = np.zeros_like(ang)
            given = {"vel": vel, "acc": acc}
        else:
            given = {}
            for prefix, df in derivatives.items():
                if prefix not in ("vel", "acc"):
                    raise ValueError(f"derivatives keys must be 'vel' or 'acc', got {prefix!r}")
                if len(df) != n:
                    raise ValueError(f"derivatives[{prefix!r}] has {len(df)} rows, kinematics {n}")
                given[prefix] = df.loc[:, cols].to_numpy(dtype=np.float64)
        for prefix, values in given.items():
            for k, (j, p) in enumerate(cols):
                out[_lab_column(prefix, j, p)] = values[:, k]
    if trial.labels is not None:
        for col in trial.labels.columns:
            name = str(col)
            if name in out or name in _RESERVED or _SERIES.match(name) or _COM.match(name):
                raise ValueError(f"label column {name!r} collides with a column of the layout")
            out[name] = trial.labels[col].to_numpy()
    table = pd.DataFrame(out)
    stats = None
    if write_user_stats:
        md = trial.metadata or {}
        if "height_m" not in md or "arm_span_m" not in md:
            raise ValueError("write_user_stats needs trial.metadata['height_m'] and ['arm_span_m']")
        stats = {"Body Height": float(md["height_m"]), "Arm Span": float(md["arm_span_m"])}
        for key, value in (md.get("user_stats") or {}).items():
            if _stat_key(key)[0] not in ("bodyheight", "armspan"):
                stats[str(key)] = value
    if frames is not None and len(frames) != n:
        raise ValueError(f"frames has {len(frames)} images, kinematics {n} rows")

    # everything validated: now touch the disk (user stats, images, and the CSV last)
    trial_dir.mkdir(parents=True, exist_ok=True)
    if stats is not None:
        with atomic_open(trial_dir.parent.parent / USER_STATS_NAME, "w", newline="") as f:
            pd.DataFrame([stats]).to_csv(f, index=False, lineterminator="\n")
    if frames is not None:
        table.insert(1, "frames", _write_frames(frames, n, trial_dir / FRAMES_DIR, jpeg_quality))
    with atomic_open(trial_dir / LAB_CSV_NAME, "w", newline="") as f:
        table.to_csv(f, index=False, lineterminator="\n")
    return trial_dir


def _write_frames(frames: Any, n: int, folder: Path, quality: int) -> list[str]:
    from PIL import Image

    folder.mkdir(parents=True, exist_ok=True)
    get = frames.frame if hasattr(frames, "frame") else frames.__getitem__
    names = []
    for i in range(n):
        img = np.asarray(get(i))
        if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] != 3:
            raise ValueError(f"frame {i}: expected an (H, W, 3) uint8 array, got {img.dtype} {img.shape}")
        name = FRAME_NAME_FORMAT % (i + 1)
        with atomic_path(folder / name) as tmp:
            Image.fromarray(img).save(tmp, format="JPEG", quality=quality)
        names.append(name)
    return names
