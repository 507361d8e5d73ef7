"""The chapter's clustering on real public motion capture (walk, backward walk, side steps, run).

Beyond the dissertation: right-knee cycles of the ingested public mocap
(``data/interim/public_mocap``) are clustered with the same algorithms, K =
the number of activity classes, and scored against the activity of the file
each cycle came from (its index / file name) with the adjusted Rand index.
The caller builds the segmenter and hands it in, so this module needs nothing
from :mod:`analysis.modes.chapter`.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from .. import paths
from ..io.interim import InterimDataset
from . import labels as L
from .clustering import ClusterScan
from .cycles import extract_cycles

if TYPE_CHECKING:
    from ..gait import CycleSegmenter
    from .params import ModesParams

__all__ = ["cluster_public_mocap"]


def cluster_public_mocap(
    params: ModesParams,
    segmenter: CycleSegmenter,
    *,
    interim_root: str | os.PathLike | None = None,
    progress: bool = False,
) -> dict | None:
    """Cluster the public mocap's knee cycles; ``None`` when the source was not ingested.

    Parameters
    ----------
    params
        The validated ``modes`` parameters (``mocap_source``, ``mocap_label_map``, ``channel``, ``seed``, ...).
    segmenter
        The segmenter that cuts the cycles (the chapter builds it:
        :func:`analysis.modes.chapter.mocap_segmenter`).
    interim_root
        The interim data folder (default :data:`analysis.paths.INTERIM_DIR`).
    progress
        Show a progress bar.

    Returns
    -------
    dict
        ``ari`` (algorithm -> adjusted Rand index), ``k``, ``n_cycles``,
        ``n_trials``, ``cycles_per_class``, ``contingency`` (algorithm ->
        class -> cluster counts), and for figures ``cycles`` and ``classes``.
    """
    from sklearn.metrics import adjusted_rand_score

    P = params
    root = interim_root or paths.INTERIM_DIR
    try:
        ds = InterimDataset(root, sources=[P.mocap_source])
    except FileNotFoundError:
        return None
    idx = ds.index
    if len(idx) == 0:
        return None
    idx = idx[idx["activity"].isin(list(P.mocap_label_map))]
    # the same take converted twice (e.g. CMU ASF/AMC and its BVH conversion) counts once
    if "same_take_as" in idx.columns:
        idx = idx[idx["same_take_as"].isna()]
    ds = ds._with_index(idx.reset_index(drop=True))
    cs = extract_cycles(ds, segmenter, tuple(P.channel), progress=progress)
    if len(cs) == 0:
        return None
    classes = cs.table[L.ACTIVITY].map(dict(P.mocap_label_map)).to_numpy().astype(str)
    names = sorted(set(classes))
    k = len(names)
    if k < 2 or len(cs) <= k:
        return None
    scan = ClusterScan(k_values=[k], seed=P.seed, kmedoids_max_iter=P.kmedoids_max_iter).fit(cs.cycles)
    ari = {a: float(adjusted_rand_score(classes, scan.labels_[a][k])) for a in scan.labels_}
    contingency = {
        a: pd.crosstab(pd.Series(classes, name="class"), pd.Series(scan.labels_[a][k], name="cluster")).to_dict(
            orient="index"
        )
        for a in scan.labels_
    }
    contingency = {
        a: {c: {str(kk): int(v) for kk, v in row.items()} for c, row in t.items()} for a, t in contingency.items()
    }
    return {
        "ari": ari,
        "k": k,
        "n_cycles": int(len(cs)),
        "n_trials": int(len(idx)),
        "n_trials_with_cycles": int(cs.table[[L.SUBJECT, L.TRIAL]].drop_duplicates().shape[0]),
        "cycles_per_class": {c: int(np.sum(classes == c)) for c in names},
        "contingency": contingency,
        "data_source": "real public mocap",
        "cycles": cs.cycles,
        "classes": classes,
        "labels": scan.labels_["hac"][k],
    }
