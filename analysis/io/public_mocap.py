"""The dataset of the public mocap: every BVH and ASF/AMC trial of its collections.

:class:`PublicMocapDataset` indexes the public mocap under
:func:`~analysis.io.mocap_credits.public_mocap_root` (Bandai Namco Research
Motion Dataset 1 and several exports of the CMU Graphics Lab database; each
collection's licence and credit line are in :data:`COLLECTIONS`) and reads
its trials with :func:`~analysis.io.bvh.read_bvh` and
:func:`~analysis.io.acclaim.read_asf_amc`.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .acclaim import read_asf_amc
from .bvh import read_bvh
from .dataset import Dataset
from .errors import DataFormatError
from .mocap_credits import COLLECTIONS, public_mocap_root
from .skeletons import SKELETONS
from .trial import Trial

__all__ = ["COLLECTIONS", "PublicMocapDataset", "normalise_activity"]


_ACTIVITY_WORDS: dict[str, str] = {
    "walk": "walk",
    "walk-back": "walk_backward",
    "walk backward": "walk_backward",
    "backward walk": "walk_backward",
    "walk-left": "side_step",
    "walk-right": "side_step",
    "side step": "side_step",
    "sidestep": "side_step",
    "run": "run",
    "run/jog": "jog",
    "jog": "jog",
    "dash": "dash",
    "sprint": "dash",
    "slow walk": "slow_walk",
    "brisk walk": "brisk_walk",
    "fast walk": "brisk_walk",
    "basketball - backward dribble": "walk_backward",
    "basketball - sideways dribble": "side_step",
}


def normalise_activity(description: str) -> str:
    """Map a source's activity text onto the small vocabulary used by the study.

    Known phrases map to ``walk``, ``walk_backward``, ``side_step``, ``run``,
    ``jog``, ``dash``, ``slow_walk``, ``brisk_walk``; anything else becomes a
    lower-case identifier of its words (the original text stays in the
    index's ``description`` column).

    Examples
    --------
    >>> [normalise_activity(s) for s in ("walk-back", "walk-left", "run/jog", "slow walk", "Brisk walk")]
    ['walk_backward', 'side_step', 'jog', 'slow_walk', 'brisk_walk']
    >>> normalise_activity("basketball - backward dribble"), normalise_activity("jump, balance")
    ('walk_backward', 'jump_balance')
    """
    key = " ".join(str(description).strip().lower().split())
    if key in _ACTIVITY_WORDS:
        return _ACTIVITY_WORDS[key]
    return re.sub(r"[^a-z0-9]+", "_", key).strip("_") or "unknown"


def _cmu_subject(number: str | int) -> str:
    return f"cmu-{int(number):02d}"


class PublicMocapDataset(Dataset):
    """Every BVH and ASF/AMC trial of the shared public mocap folders.

    Parameters
    ----------
    root
        The folder holding the collections (default
        :func:`~analysis.io.mocap_credits.public_mocap_root`); nothing is read
        before the index or a trial is asked for.
    drop_prepended_pose
        Passed to :func:`read_bvh`.

    Notes
    -----
    Index columns: ``subject, activity, trial, collection, format, skeleton,
    path, asf_path, description, style, rate_hz, same_take_as``; ``(subject,
    activity, trial)`` is unique.

    * Bandai Namco: the files carry no actor id (three professional actors),
      so every Bandai trial has subject ``"bandai-namco-1"`` (one group, safe
      for subject-wise splits); activity from the JSON sidecar's content id
      (checked against the file name), trial ``"<content>_<style>_<take>"``
      (the file name without its prefix, unique within the activity).
    * CMU (all exports): subject ``"cmu-NN"`` from the file name (``007_01``
      and ``07_01`` are the same person), trial ``"NN"``, activity from the
      description in ``cmu_index.csv``. The same CMU take can appear in two
      formats (16_15 as ASF/AMC and as IMUSim BVH): the first collection of
      :data:`COLLECTIONS` keeps the plain trial id, the other copy gets
      ``"<trial>-<collection>"`` and names the primary in ``same_take_as``
      (drop those rows to avoid counting a take twice).

    Examples
    --------
    >>> ds = PublicMocapDataset(root="/nonexistent/mocap")
    >>> ds.root
    '/nonexistent/mocap'
    """

    def __init__(
        self,
        root: str | os.PathLike | None = None,
        *,
        drop_prepended_pose: bool | str = "auto",
        subset_index: pd.DataFrame | None = None,
    ):
        self.root = os.fspath(public_mocap_root() if root is None else root)
        self.drop_prepended_pose = drop_prepended_pose
        super().__init__(subset_index=subset_index)

    # -- index ----------------------------------------------------------------
    def create_index(self) -> pd.DataFrame:
        root = Path(self.root)
        if not root.is_dir():
            raise FileNotFoundError(
                f"public mocap folder {root} not found; set STUDY_PUBLIC_MOCAP or pass root= (see analysis.paths)"
            )
        cmu = self._cmu_descriptions(root)
        rows: list[dict[str, Any]] = []
        for f in sorted(p for p in root.rglob("*") if p.is_file() and p.suffix.lower() in (".bvh", ".amc")):
            rel = f.relative_to(root)
            coll = rel.parts[0] if len(rel.parts) > 1 else ""
            row: dict[str, Any] = {
                "collection": coll,
                "format": "bvh" if f.suffix.lower() == ".bvh" else "asf/amc",
                "skeleton": COLLECTIONS.get(coll, {}).get("skeleton", "auto"),
                "path": str(f),
                "asf_path": None,
                "description": "",
                "style": "",
                "rate_hz": np.nan,
            }
            if row["format"] == "asf/amc":
                row["asf_path"] = str(self._asf_for(f))
            if coll.startswith("bandai"):
                row.update(self._bandai_ids(f, root / coll))
            else:
                m = re.fullmatch(r"(\d+)_(\d+)", f.stem)
                if m:
                    subj, tr = m.groups()
                    desc, rate = cmu.get((int(subj), int(tr)), ("", np.nan))
                    row.update(subject=_cmu_subject(subj), trial=f"{int(tr):02d}", description=desc)
                    if row["format"] == "asf/amc":
                        row["rate_hz"] = rate if np.isfinite(rate) else 120.0
                else:
                    row.update(subject=f.parent.name, trial=f.stem, description="")
                row["activity"] = normalise_activity(row["description"]) if row["description"] else "unknown"
            rows.append(row)
        # The same take exported twice (CMU 16_15 as ASF/AMC and as IMUSim BVH) keeps one primary row; the
        # others get a suffixed trial id so (subject, activity, trial) stays unique, and name the primary.
        order = {c: k for k, c in enumerate(COLLECTIONS)}
        for row in rows:
            row["same_take_as"] = ""
        groups: dict[tuple[str, str, str], list[dict[str, Any]]] = {}
        for row in rows:
            groups.setdefault((row["subject"], row["activity"], row["trial"]), []).append(row)
        for group in groups.values():
            group.sort(key=lambda r: (order.get(r["collection"], len(order)), r["collection"], r["path"]))
            for dup in group[1:]:
                dup["same_take_as"] = group[0]["collection"]
                dup["trial"] = f"{dup['trial']}-{dup['collection']}"
        cols = [
            "subject", "activity", "trial", "collection", "format", "skeleton", "path", "asf_path",
            "description", "style", "rate_hz", "same_take_as",
        ]  # fmt: skip
        return pd.DataFrame(rows, columns=cols)

    @staticmethod
    def _cmu_descriptions(root: Path) -> dict[tuple[int, int], tuple[str, float]]:
        out: dict[tuple[int, int], tuple[str, float]] = {}
        for csv in sorted(root.rglob("cmu_index.csv")):
            table = pd.read_csv(csv, dtype=str, encoding="latin-1")
            cols = {c.lower().strip(): c for c in table.columns}
            subj, trial = cols.get("subject"), cols.get("trial #") or cols.get("trial")
            desc = cols.get("motion description") or cols.get("description")
            rate = cols.get("framerate")
            if not (subj and trial and desc):
                raise DataFormatError(
                    csv, "header", "columns Subject, Trial #, Motion Description", str(list(table.columns))
                )
            for _, r in table.iterrows():
                try:
                    key = (int(r[subj]), int(r[trial]))
                except (TypeError, ValueError):
                    continue
                fr = pd.to_numeric(r[rate], errors="coerce") if rate else np.nan
                out.setdefault(key, (str(r[desc]).strip(), float(fr)))
        return out

    @staticmethod
    def _asf_for(amc: Path) -> Path:
        asfs = sorted(p for p in amc.parent.iterdir() if p.suffix.lower() == ".asf")
        subject = amc.stem.split("_")[0]
        for p in asfs:
            if p.stem.lower() == subject.lower():
                return p
        if len(asfs) == 1:
            return asfs[0]
        raise DataFormatError(
            amc, "folder", "one ASF skeleton next to the AMC (or <subject>.asf)", f"{[p.name for p in asfs]}"
        )

    @staticmethod
    def _bandai_ids(f: Path, coll_dir: Path) -> dict[str, Any]:
        m = re.fullmatch(r"dataset-1_(?P<content>.+)_(?P<style>[^_]+)_(?P<take>\d+)", f.stem)
        if not m:
            raise DataFormatError(f, "file name", "dataset-1_<content>_<style>_<take>.bvh", repr(f.name))
        content, style = m["content"], m["style"]
        sidecar = f.with_suffix(".json")
        if sidecar.is_file():
            ids = json.loads(sidecar.read_text(encoding="utf-8"))
            labels = {}
            for key, fname in (("content", "content_label.txt"), ("style", "style_label.txt")):
                table = coll_dir / "cfg" / fname
                if table.is_file() and key in ids:
                    names = [
                        ln.strip().removeprefix("dataset-1_") for ln in table.read_text().splitlines() if ln.strip()
                    ]
                    i = int(ids[key])
                    if not 0 <= i < len(names):
                        raise DataFormatError(sidecar, f"field {key!r}", f"an id below {len(names)}", str(i))
                    labels[key] = names[i]
            if labels.get("content", content) != content or labels.get("style", style) != style:
                raise DataFormatError(
                    sidecar,
                    "content/style ids",
                    f"labels matching the file name ({content}, {style})",
                    f"({labels.get('content')}, {labels.get('style')})",
                )
        return {
            "subject": coll_dir.name,
            "trial": f"{content}_{style}_{m['take']}",
            "description": content,
            "style": style,
            "activity": normalise_activity(content),
        }

    # -- loading --------------------------------------------------------------
    def _load_trial(self, row: pd.Series) -> Trial:
        ids = {"subject_id": row["subject"], "activity": row["activity"], "trial_id": row["trial"]}
        skeleton = row["skeleton"] if row["skeleton"] in SKELETONS else "auto"
        if row["format"] == "bvh":
            trial = read_bvh(row["path"], skeleton=skeleton, drop_prepended_pose=self.drop_prepended_pose, **ids)
        else:
            trial = read_asf_amc(
                row["asf_path"], row["path"], sampling_rate_hz=float(row["rate_hz"]), skeleton=skeleton, **ids
            )
        trial.metadata.update(
            collection=row["collection"],
            description=row["description"],
            style=row["style"],
            **{k: v for k, v in COLLECTIONS.get(row["collection"], {}).items() if k in ("licence", "credit")},
        )
        return trial
