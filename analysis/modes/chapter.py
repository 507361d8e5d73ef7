"""Chapter 5 end to end: segment, cluster, choose K, validate, label new data, write the hand-over files.

:func:`run_modes` is what the notebook calls; it reads the interim terrain
cohort, never writes anything but returns a :class:`ModesResult`;
:func:`write_outputs` writes the cycle labels and reference patterns, and
:func:`chapter_metrics` assembles ``results/ch5/metrics.json``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .. import paths
from ..gait import CycleSegmenter
from ..io.interim import InterimDataset
from . import labels as L
from .clustering import ClusterScan, distance_matrix
from .cycles import TERRAIN, CycleSet, attach_manual_labels, extract_cycles, segmentation_match, subject_roles
from .evaluation import (
    accuracy_report,
    confusion_matrix,
    cycle_features,
    external_sample,
    kinematic_anova,
    match_clusters,
    split_knn,
)

CHAPTER = "ch5"


@dataclass
class ModesResult:
    """Everything the chapter computes (see :func:`run_modes`)."""

    params: Any
    data_source: str
    cycles: CycleSet  # every terrain cycle, with manual labels
    roles: dict[str, str]
    train: np.ndarray  # boolean mask over cycles
    scan: ClusterScan
    chosen_k: int
    names: dict[int, dict[int, str]]  # K -> cluster -> mode name (matched on the external sample)
    clusters: np.ndarray  # cluster of every cycle at the chosen K (clustering for train, KNN otherwise)
    external_idx: np.ndarray  # indices into the training cycles of the external-validation sample
    external: dict
    confusion: pd.DataFrame
    knn: dict[str, dict]  # split -> accuracy report
    knn_confusion: dict[str, pd.DataFrame]
    anova: dict[int, dict]
    tukey: dict[int, dict]
    segmentation: dict
    timings_s: dict[str, float] = field(default_factory=dict)
    dtw: dict | None = None
    mocap: dict | None = None

    def label_table(self) -> pd.DataFrame:
        """The cycle-label table of the contract (:mod:`analysis.modes.labels`)."""
        t = self.cycles.table
        names = self.names[self.chosen_k]
        out = t[[L.SOURCE, L.SUBJECT, L.ACTIVITY, L.TRIAL, L.CYCLE, L.START_S, L.END_S]].copy()
        out[L.CLUSTER] = self.clusters
        out[L.MODE] = [names[int(c)] for c in self.clusters]
        out[L.SPLIT] = [self.roles[s] for s in t[L.SUBJECT]]
        out[L.MANUAL_LABEL] = t[L.MANUAL_LABEL].to_numpy()
        return L.validate_cycle_labels(out)

    def patterns(self, k: int | None = None) -> pd.DataFrame:
        """Reference patterns (mean, 25th-75th percentile) of the training cycles per mode at ``k``."""
        k = self.chosen_k if k is None else k
        lab = self.scan.labels_["hac"][k]
        names = self.names[k]
        return L.mode_patterns(self.cycles.cycles[self.train], np.array([names[int(c)] for c in lab]))


def make_segmenter(P) -> CycleSegmenter:
    """The segmenter the parameters describe (the right knee cut at left-knee peaks)."""
    return CycleSegmenter(
        reference=tuple(P.cycle_reference),
        channels=[tuple(P.channel)],
        min_peak_distance_s=P.min_peak_distance_s,
        min_prominence_deg=P.min_prominence_deg,
        min_cycle_s=P.min_cycle_s,
        max_cycle_s=P.max_cycle_s,
        max_relative_deviation=P.max_relative_deviation,
        n_points=P.n_points,
    )


def _truth_reader(index: pd.DataFrame):
    """``(subject, trial) -> ground truth`` of the raw trials named in the interim index (read once each)."""
    from ..synth.cohort import read_truth, truth_path_for

    rows = {(str(r.subject), str(r.trial)): r for r in index.itertuples(index=False)}
    cache: dict = {}

    def truth_of(subject: str, trial: str) -> pd.DataFrame:
        key = (str(subject), str(trial))
        if key not in cache:
            raw = Path(rows[key].raw_path)
            raw = raw if raw.is_absolute() else paths.PROJECT_ROOT / raw  # the index stores paths relative_to_root
            path = truth_path_for(raw)
            if not path.exists():
                raise FileNotFoundError(f"{path}: no ground truth for {key} (needed for the manual labels)")
            cache[key] = read_truth(path)
        return cache[key]

    return truth_of


def _segmentation_summary(cs: CycleSet, truth_of, reference_side: str) -> dict:
    """Peaks of the reference joint against the heel strikes of the same side (``left`` / ``right``)."""
    per = {}
    for (subject, trial), peaks in cs.peak_times_s.items():
        truth = truth_of(subject, trial)
        hs = truth.index.to_numpy(dtype=float)[truth[f"{reference_side}_heel_strike"].to_numpy(dtype=bool)]
        per[f"{subject}/{trial}"] = segmentation_match(peaks, hs)
    strides = sum(m["n_strides"] for m in per.values())
    peaks = sum(m["n_peaks"] for m in per.values())
    hit = sum(m["stride_hit_rate"] * m["n_strides"] for m in per.values() if m["n_strides"])
    matched = sum(m["peak_precision"] * m["n_peaks"] for m in per.values() if m["n_peaks"])
    return {
        "n_strides": strides,
        "n_peaks": peaks,
        "stride_hit_rate": hit / strides if strides else float("nan"),
        "peak_precision": matched / peaks if peaks else float("nan"),
        "peak_phase_pct_median": float(np.median([m["peak_phase_pct_median"] for m in per.values()])),
        "peak_phase_pct_iqr": float(np.median([m["peak_phase_pct_iqr"] for m in per.values()])),
        "n_cycles_kept": len(cs),
        "n_cycles_rejected": int(sum(cs.n_rejected.values())),
        "per_trial": per,
    }


def run_modes(P, *, interim_root: Path | None = None, progress: bool | None = None) -> ModesResult:
    """Run the chapter's analysis with the validated ``modes`` parameters ``P``."""
    progress = P.progress if progress is None else progress
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    ds = InterimDataset(interim_root or paths.INTERIM_DIR, sources=[P.source])
    if len(ds) == 0:
        raise FileNotFoundError(f"no trials of source {P.source!r} under {ds.root}: run the ingest stage first")
    index = ds.index
    data_source = str(index["data_source"].iloc[0]) if "data_source" in index.columns else "user data"
    cs = extract_cycles(ds, make_segmenter(P), tuple(P.channel), progress=progress)
    truth_of = _truth_reader(index)
    cs = attach_manual_labels(cs, truth_of, P.label_map)
    side = "left" if "Left" in P.cycle_reference[0] else "right"
    segmentation = _segmentation_summary(cs, truth_of, side)
    timings["segmentation"] = time.perf_counter() - t0

    roles = subject_roles(
        index["subject"].astype(str), test_subject=P.test_subject, new_building_subject=P.new_building_subject
    )
    subjects = cs.table[L.SUBJECT].astype(str).to_numpy()
    train = np.array([roles[s] == L.SPLIT_TRAIN for s in subjects])
    X = cs.cycles
    Xtr = X[train]
    manual_tr = cs.table.loc[train, L.MANUAL_LABEL].to_numpy().astype(str)

    t1 = time.perf_counter()
    ks = list(range(P.k_min, P.k_max + 1))
    scan = ClusterScan(k_values=ks, seed=P.seed, kmedoids_max_iter=P.kmedoids_max_iter).fit(Xtr)
    timings["clustering"] = time.perf_counter() - t1
    chosen_k = scan.best_k("r_ratio", "hac") if P.chosen_k == "auto" else int(P.chosen_k)
    if chosen_k not in ks:
        raise ValueError(f"chosen_k {chosen_k} is outside k_min..k_max {ks[0]}..{ks[-1]}")

    ext = external_sample(int(train.sum()), P.n_external, P.seed)
    names = {k: match_clusters(scan.labels_["hac"][k][ext], manual_tr[ext]) for k in ks}
    hac = scan.labels_["hac"][chosen_k]
    pred_ext = np.array([names[chosen_k][int(c)] for c in hac[ext]])
    external = accuracy_report(manual_tr[ext], pred_ext)
    external["n_sample"] = int(ext.size)
    confusion = confusion_matrix(manual_tr[ext], pred_ext)

    clusters = np.full(len(cs), -1, dtype=int)
    clusters[train] = hac
    clusters, _ = split_knn(X, clusters, subjects, roles, n_neighbors=P.knn_neighbors)
    knn, knn_conf = {}, {}
    for split in (L.SPLIT_TEST, L.SPLIT_NEW_BUILDING):
        m = np.array([roles[s] == split for s in subjects])
        if m.any():
            pred = np.array([names[chosen_k][int(c)] for c in clusters[m]])
            actual = cs.table.loc[m, L.MANUAL_LABEL].to_numpy().astype(str)
            knn[split] = accuracy_report(actual, pred)
            knn_conf[split] = confusion_matrix(actual, pred)

    feats = cycle_features(Xtr, stance_window_pct=tuple(P.stance_window_pct))
    anova, tukey = {}, {}
    for k in sorted({chosen_k, *P.pattern_ks}):
        if k in ks:
            groups = [names[k][int(c)] for c in scan.labels_["hac"][k]]
            anova[k], tukey[k] = kinematic_anova(feats, groups, alpha=P.alpha)
    timings["evaluation"] = time.perf_counter() - t1 - timings["clustering"]

    res = ModesResult(
        P,
        data_source,
        cs,
        roles,
        train,
        scan,
        chosen_k,
        names,
        clusters,
        ext,
        external,
        confusion,
        knn,
        knn_conf,
        anova,
        tukey,
        segmentation,
        timings,
    )
    if P.dtw:
        t2 = time.perf_counter()
        res.dtw = compare_dtw(Xtr, manual_tr, P, chosen_k)
        timings["dtw"] = time.perf_counter() - t2
    if P.mocap_source:
        t3 = time.perf_counter()
        from .mocap import cluster_public_mocap

        res.mocap = cluster_public_mocap(P, interim_root=interim_root, progress=progress)
        timings["mocap"] = time.perf_counter() - t3
    timings["total"] = time.perf_counter() - t0
    return res


def compare_dtw(X: np.ndarray, manual: np.ndarray, P, k: int) -> dict:
    """The same clustering with DTW and with Euclidean distances on the same (sub)sample of training cycles.

    Both are scored on the same measures: R-ratio, silhouette, the K each
    criterion favours, and the agreement with the manual labels at ``k``
    (clusters matched on all cycles of the sample, which carry manual labels).
    """
    from sklearn.metrics import adjusted_rand_score

    idx = external_sample(X.shape[0], P.dtw_max_cycles or X.shape[0], P.seed + 1)
    Xs, ms = X[idx], manual[idx]
    ks = list(range(P.k_min, P.k_max + 1))
    out: dict[str, Any] = {"n_cycles": int(idx.size), "window": P.dtw_window}
    scans = {}
    for metric in ("euclidean", "dtw"):
        t = time.perf_counter()
        D = distance_matrix(Xs, metric, dtw_window=P.dtw_window)
        t_dist = time.perf_counter() - t
        scan = ClusterScan(
            k_values=ks, metric=metric, dtw_window=P.dtw_window, seed=P.seed, kmedoids_max_iter=P.kmedoids_max_iter
        ).fit(Xs, distances=D)
        scans[metric] = scan
        acc = {}
        for alg in scan.labels_:
            lab = scan.labels_[alg][k]
            names = match_clusters(lab, ms)
            acc[alg] = accuracy_report(ms, [names[int(c)] for c in lab])["overall"]
        out[metric] = {
            "distance_s": t_dist,
            "total_s": time.perf_counter() - t,
            "r_ratio": scan.r_ratio_,
            "silhouette": scan.silhouette_,
            "best_k_r_ratio": {a: scan.best_k("r_ratio", a) for a in scan.labels_},
            "best_k_silhouette": {a: scan.best_k("silhouette", a) for a in scan.labels_},
            "accuracy_at_k": acc,
        }
    out["ari_dtw_vs_euclidean_at_k"] = {
        alg: float(adjusted_rand_score(scans["euclidean"].labels_[alg][k], scans["dtw"].labels_[alg][k]))
        for alg in scans["dtw"].labels_
    }
    out["k"] = int(k)
    return out


def write_outputs(
    res: ModesResult, *, labels_path: Path | None = None, patterns_path: Path | None = None
) -> tuple[Path, Path]:
    """Write the cycle labels and reference patterns (atomically); returns their paths."""
    a = L.write_cycle_labels(res.label_table(), labels_path or paths.GAIT_CYCLE_LABELS_FILE)
    b = L.write_mode_patterns(res.patterns(), patterns_path or L.GAIT_CYCLE_MODES_FILE)
    return a, b


def _by_k(d: dict) -> dict:
    return {str(k): v for k, v in d.items()}


def chapter_metrics(res: ModesResult) -> dict:
    """The numbers of ``results/ch5/metrics.json``."""
    scan = res.scan
    m: dict[str, Any] = {
        "n_cycles": int(len(res.cycles)),
        "n_cycles_train": int(res.train.sum()),
        "n_cycles_per_split": {s: int(sum(res.roles[x] == s for x in res.cycles.table[L.SUBJECT])) for s in L.SPLITS},
        "subject_roles": res.roles,
        "manual_label_counts_train": res.cycles.table.loc[res.train, L.MANUAL_LABEL].value_counts().to_dict(),
        "terrain_counts_train": res.cycles.table.loc[res.train, TERRAIN].value_counts().to_dict(),
        "r_ratio": {a: _by_k(v) for a, v in scan.r_ratio_.items()},
        "silhouette": {a: _by_k(v) for a, v in scan.silhouette_.items()},
        "sse": {a: _by_k(v) for a, v in scan.sse_.items()},
        "best_k": {crit: {a: scan.best_k(crit, a) for a in scan.labels_} for crit in ("r_ratio", "silhouette")},
        "chosen_k": int(res.chosen_k),
        "cluster_sizes": {str(k): np.bincount(scan.labels_["hac"][k]).tolist() for k in scan.labels_["hac"]},
        "cluster_names": {str(k): {str(c): n for c, n in v.items()} for k, v in res.names.items()},
        "external_accuracy": res.external,
        "confusion_matrix": {
            "rows_actual": res.confusion.index.tolist(),
            "columns_predicted": res.confusion.columns.tolist(),
            "counts": res.confusion.to_numpy().tolist(),
        },
        "knn_test_accuracy": res.knn.get(L.SPLIT_TEST),
        "knn_new_building_accuracy": res.knn.get(L.SPLIT_NEW_BUILDING),
        "anova": {str(k): v for k, v in res.anova.items()},
        "tukey": {str(k): v for k, v in res.tukey.items()},
        "segmentation_match": {k: v for k, v in res.segmentation.items() if k != "per_trial"},
        "timings_s": res.timings_s,
    }
    if res.dtw is not None:
        m["dtw"] = res.dtw
    if res.mocap is not None:
        m["real_mocap_ari"] = res.mocap["ari"]
        m["real_mocap"] = {k: v for k, v in res.mocap.items() if k not in ("cycles", "classes", "labels")}
    else:
        m["real_mocap_ari"] = None
    return m
