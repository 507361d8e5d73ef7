"""Chapter 5 end to end: segment, cluster, choose K, validate, label new data, write the hand-over files.

:func:`run` is what the notebook calls; it reads the interim terrain cohort,
never writes anything but returns a :class:`ModesResult`, whose
:meth:`~ModesResult.metrics` is ``results/ch5/metrics.json``'s mapping and
:meth:`~ModesResult.figures` the chapter's figures; :func:`write_outputs`
writes the cycle labels and reference patterns (the hand-over to Chapter 6).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
import pandas as pd

from .. import chapters, paths
from ..gait import CycleSegmenter
from ..io.interim import InterimDataset, read_trial_labels
from . import labels as L
from . import plots
from .clustering import ClusterScan, distance_matrix
from .cycles import TERRAIN, CycleSet, attach_manual_labels, extract_cycles, segmentation_match, subject_roles
from .diagnostics import error_breakdown, feature_spread, terrain_boundary, terrain_counts_by_cluster
from .evaluation import (
    accuracy_report,
    confusion_matrix,
    cycle_features,
    external_sample,
    kinematic_anova,
    match_clusters,
    per_subject_anova,
    split_knn,
)
from .mocap import cluster_public_mocap

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from .params import ModesParams

__all__ = ["ModesResult", "compare_dtw", "make_segmenter", "mocap_segmenter", "run", "write_outputs"]

#: The data source of the public-mocap figure (the rest come from the terrain cohort).
MOCAP_DATA_SOURCE = "real public mocap"


def _by_k(d: dict) -> dict:
    return {str(k): v for k, v in d.items()}


@dataclass
class ModesResult(chapters.ChapterResult):
    """Everything the chapter computes (see :func:`run`).

    Attributes
    ----------
    params
        The validated ``modes`` parameters the run used.
    data_source
        The terrain cohort's data source (``analysis.io.constants.DATA_SOURCES``).
    cycles
        Every terrain cycle, with its manual label.
    roles
        Subject -> ``train`` | ``test`` | ``new_building``.
    train
        Boolean mask over :attr:`cycles`: the training subjects' cycles (the only ones clustered).
    scan
        The fitted :class:`~analysis.modes.clustering.ClusterScan` of the training cycles.
    chosen_k
        The K whose labels are handed over.
    names
        K -> cluster -> mode name (matched on the external sample).
    clusters
        The cluster of every cycle at the chosen K (clustering for train, KNN otherwise).
    external_idx, external, confusion
        Indices (into the training cycles) of the external-validation sample, its accuracy report and confusion.
    knn, knn_confusion
        Split -> accuracy report / confusion matrix of the KNN labelling of the unseen subjects.
    anova, tukey
        K -> feature -> test result over cycles (descriptive: the clusters were formed on these cycles).
    anova_per_subject
        K -> feature -> repeated-measures ANOVA over the training subjects (per-cluster means) with
        paired post hoc tests (:func:`~analysis.modes.evaluation.per_subject_anova`).
    feature_spread
        Feature -> between- and within-subject standard deviation over the whole cohort
        (:func:`~analysis.modes.diagnostics.feature_spread`).
    error_analysis
        ``external`` / ``test`` / ``new_building`` -> agreement per terrain and per position
        (:func:`~analysis.modes.diagnostics.error_breakdown`).
    terrain_clusters
        K -> cluster name -> ground-truth terrain -> training cycles (the K values of :attr:`anova`).
    segmentation
        Peaks of the reference joint against the heel strikes (with ``per_trial``).
    timings_s
        Wall-clock seconds per step (nondeterministic).
    dtw, mocap
        The DTW comparison and the public-mocap clustering (``None`` when off / not ingested).
    """

    chapter: ClassVar[chapters.Chapter] = chapters.chapter("modes")

    params: ModesParams
    data_source: str
    cycles: CycleSet
    roles: dict[str, str]
    train: np.ndarray
    scan: ClusterScan
    chosen_k: int
    names: dict[int, dict[int, str]]
    clusters: np.ndarray
    external_idx: np.ndarray
    external: dict
    confusion: pd.DataFrame
    knn: dict[str, dict]
    knn_confusion: dict[str, pd.DataFrame]
    anova: dict[int, dict]
    tukey: dict[int, dict]
    segmentation: dict
    timings_s: dict[str, float] = field(default_factory=dict)
    dtw: dict | None = None
    mocap: dict | None = None
    anova_per_subject: dict[int, dict] = field(default_factory=dict)
    feature_spread: dict[str, dict] = field(default_factory=dict)
    error_analysis: dict[str, dict] = field(default_factory=dict)
    terrain_clusters: dict[int, dict] = field(default_factory=dict)

    @property
    def metrics_data_source(self) -> str:
        """The data behind the metrics as a whole (the terrain cohort, plus the public mocap when it ran)."""
        return self.data_source + (f" + {MOCAP_DATA_SOURCE}" if self.mocap else "")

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

    # -- tables the notebook shows ---------------------------------------------------------------------------------

    @property
    def pattern_ks(self) -> list[int]:
        """The K values of Fig 5.5 that the scan covers."""
        return [k for k in self.params.pattern_ks if k in self.scan.labels_["hac"]]

    @property
    def dendrogram_ks(self) -> list[int]:
        """The K values whose dendrogram is drawn (the chosen K and the pattern Ks the scan covers)."""
        return sorted(k for k in {self.chosen_k, *self.params.pattern_ks} if k in self.scan.labels_["hac"])

    def split_mask(self, split: str) -> np.ndarray:
        """Boolean mask over :attr:`cycles` of the subjects with role ``split``."""
        return np.array([self.roles[s] == split for s in self.cycles.table[L.SUBJECT]])

    @property
    def predicted_modes(self) -> np.ndarray:
        """The mode name of every cycle at the chosen K (:attr:`clusters` named)."""
        return np.array([self.names[self.chosen_k][int(c)] for c in self.clusters])

    def terrain_by_cluster(self, k: int) -> pd.DataFrame:
        """Ground-truth terrain (rows: ``cluster: name``) of the training cycles in each HAC cluster at ``k``."""
        train_table = self.cycles.table[self.train].reset_index(drop=True)
        named = [f"{c}: {self.names[k][int(c)]}" for c in self.scan.labels_["hac"][k]]
        return pd.crosstab(pd.Series(named, name="cluster"), train_table[TERRAIN])

    def extra_clusters(self, k: int = 4) -> pd.DataFrame:
        """The clusters at ``k`` not named after a dominant mode: size and their three most common terrains."""
        if k not in self.scan.labels_["hac"]:
            return pd.DataFrame(columns=["cluster", "name", "n_cycles", "terrain"])
        train_table = self.cycles.table[self.train].reset_index(drop=True)
        lab = self.scan.labels_["hac"][k]
        rows = []
        for c, name in self.names[k].items():
            if name in L.MODE_NAMES:
                continue
            terr = train_table.loc[lab == c, TERRAIN].value_counts(normalize=True)
            rows.append(
                {
                    "cluster": int(c),
                    "name": name,
                    "n_cycles": int((lab == c).sum()),
                    "terrain": ", ".join(f"{t} {v:.0%}" for t, v in terr.head(3).items()),
                }
            )
        return pd.DataFrame(rows, columns=["cluster", "name", "n_cycles", "terrain"])

    # -- the chapter's numbers and figures -------------------------------------------------------------------------

    def metrics(self) -> dict[str, Any]:
        """The numbers of ``results/ch5/metrics.json``."""
        scan = self.scan
        tab = self.cycles.table
        m: dict[str, Any] = {
            "n_cycles": int(len(self.cycles)),
            "n_cycles_train": int(self.train.sum()),
            "n_cycles_per_split": {s: int(sum(self.roles[x] == s for x in tab[L.SUBJECT])) for s in L.SPLITS},
            "subject_roles": self.roles,
            "manual_label_counts_train": tab.loc[self.train, L.MANUAL_LABEL].value_counts().to_dict(),
            "terrain_counts_train": tab.loc[self.train, TERRAIN].value_counts().to_dict(),
            "r_ratio": {a: _by_k(v) for a, v in scan.r_ratio_.items()},
            "silhouette": {a: _by_k(v) for a, v in scan.silhouette_.items()},
            "sse": {a: _by_k(v) for a, v in scan.sse_.items()},
            "best_k": {crit: {a: scan.best_k(crit, a) for a in scan.labels_} for crit in ("r_ratio", "silhouette")},
            "chosen_k": int(self.chosen_k),
            "cluster_sizes": {str(k): np.bincount(scan.labels_["hac"][k]).tolist() for k in scan.labels_["hac"]},
            "cluster_names": {str(k): {str(c): n for c, n in v.items()} for k, v in self.names.items()},
            "external_accuracy": self.external,
            "confusion_matrix": {
                "rows_actual": self.confusion.index.tolist(),
                "columns_predicted": self.confusion.columns.tolist(),
                "counts": self.confusion.to_numpy().tolist(),
            },
            "knn_test_accuracy": self.knn.get(L.SPLIT_TEST),
            "knn_new_building_accuracy": self.knn.get(L.SPLIT_NEW_BUILDING),
            "anova": {str(k): v for k, v in self.anova.items()},
            "tukey": {str(k): v for k, v in self.tukey.items()},
            "anova_per_subject": {str(k): v for k, v in self.anova_per_subject.items()},
            "feature_spread": self.feature_spread,
            "error_analysis": self.error_analysis,
            "terrain_by_cluster": {str(k): v for k, v in self.terrain_clusters.items()},
            "segmentation_match": {k: v for k, v in self.segmentation.items() if k != "per_trial"},
            "timings_s": self.timings_s,
        }
        if self.dtw is not None:
            m["dtw"] = self.dtw
        if self.mocap is not None:
            m["real_mocap_ari"] = self.mocap["ari"]
            m["real_mocap"] = {k: v for k, v in self.mocap.items() if k not in ("cycles", "classes", "labels")}
        else:
            m["real_mocap_ari"] = None
        return m

    def figure_names(self) -> list[str]:
        """The names of the figures this run has (file names under ``figures/ch5/``)."""
        names = ["k_criteria", *(f"dendrogram_k{k}" for k in self.dendrogram_ks), "mode_patterns"]
        names.append("confusion_external")
        names += [f"timeline_{s}" for s in (L.SPLIT_TEST, L.SPLIT_NEW_BUILDING) if self.split_mask(s).any()]
        if self.mocap is not None:
            names.append("public_mocap_clusters")
        return names

    def figure_data_source(self, name: str) -> str:
        """The data the figure ``name`` shows (printed on it by :func:`analysis.plotting.save_figure`)."""
        return MOCAP_DATA_SOURCE if name == "public_mocap_clusters" else self.data_source

    def figure(self, name: str) -> Figure:
        """Build the figure ``name`` (one of :meth:`figure_names`)."""
        builders: dict[str, Callable[[], Figure]] = {
            "k_criteria": lambda: plots.plot_k_criteria(
                self.scan.r_ratio_, self.scan.silhouette_, self.scan.sse_, chosen_k=self.chosen_k
            ),
            "mode_patterns": self._patterns_figure,
            "confusion_external": lambda: plots.plot_confusion(
                self.confusion, title=f"HAC, K = {self.chosen_k}: {self.external['n_sample']} training cycles"
            ),
            "public_mocap_clusters": lambda: plots.plot_mocap_clusters(
                self.mocap["cycles"], self.mocap["classes"], self.mocap["labels"]
            ),
        }
        for k in self.dendrogram_ks:
            builders[f"dendrogram_k{k}"] = lambda k=k: plots.plot_dendrogram(self.scan.linkage_, k, self.names[k])
        for split in (L.SPLIT_TEST, L.SPLIT_NEW_BUILDING):
            builders[f"timeline_{split}"] = lambda split=split: self._timeline_figure(split)
        if name not in self.figure_names():
            raise KeyError(f"no figure {name!r} in this run; figures: {self.figure_names()}")
        return builders[name]()

    def figures(self) -> dict[str, Figure]:
        """Every figure of the run by name (built now)."""
        return {name: self.figure(name) for name in self.figure_names()}

    def _patterns_figure(self) -> Figure:
        pat, sizes = {}, {}
        for k in self.pattern_ks:
            pat[k] = self.patterns(k)
            named = pd.Series([self.names[k][int(c)] for c in self.scan.labels_["hac"][k]])
            sizes[k] = named.value_counts().to_dict()
        return plots.plot_patterns(pat, sizes)

    def _timeline_figure(self, split: str) -> Figure:
        tab = self.cycles.table
        m = self.split_mask(split)
        subject = tab.loc[m, L.SUBJECT].iloc[0]
        return plots.plot_timeline(
            tab[m].reset_index(drop=True),
            self.predicted_modes[m],
            title=f"{split} subject {subject}: accuracy {self.knn[split]['overall']:.1%}",
        )


def make_segmenter(params: ModesParams) -> CycleSegmenter:
    """The segmenter the parameters describe (the right knee cut at left-knee peaks)."""
    return CycleSegmenter(
        reference=tuple(params.cycle_reference),
        channels=[tuple(params.channel)],
        min_peak_distance_s=params.min_peak_distance_s,
        min_prominence_deg=params.min_prominence_deg,
        min_cycle_s=params.min_cycle_s,
        max_cycle_s=params.max_cycle_s,
        max_relative_deviation=params.max_relative_deviation,
        n_points=params.n_points,
    )


def mocap_segmenter(params: ModesParams) -> CycleSegmenter:
    """The segmenter of the public mocap: :func:`make_segmenter` with the ``mocap_*`` prominence and deviation."""
    return make_segmenter(params).clone(
        min_prominence_deg=params.mocap_min_prominence_deg,
        max_relative_deviation=params.mocap_max_relative_deviation,
    )


def _truth_reader(index: pd.DataFrame, interim_root: str | Path):
    """``(subject, trial) -> manual labels`` of the trials of the interim index (read once each).

    The labels are the ones ingest wrote beside each trial (:func:`analysis.io.interim.read_trial_labels`).
    """
    rows = {(str(r.subject), str(r.trial)): r for r in index.itertuples(index=False)}
    cache: dict = {}

    def truth_of(subject: str, trial: str) -> pd.DataFrame:
        key = (str(subject), str(trial))
        if key not in cache:
            labels = read_trial_labels(interim_root, rows[key])
            if labels is None:
                raise FileNotFoundError(
                    f"{interim_root}: trial {key} of the interim index has no labels_path (no manual labels; "
                    "the ingest stage copies them from the raw trial's labels file)"
                )
            cache[key] = labels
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


def _name_clusters(labels: np.ndarray, ext: np.ndarray, manual: np.ndarray) -> dict[int, str]:
    """Cluster -> name, matched on the external sample; a cluster with no cycle in the sample is ``mode_<k>``."""
    names = match_clusters(labels[ext], manual[ext])
    for c in np.unique(labels):
        names.setdefault(int(c), L.extra_mode_name(int(c)))
    return dict(sorted(names.items()))


def run(params: ModesParams, *, progress: bool | None = None, interim_root: str | Path | None = None) -> ModesResult:
    """Run the chapter's analysis with the validated ``modes`` parameters.

    Parameters
    ----------
    params
        The validated ``modes`` section (``analysis.params.validate_section("modes", ...)``).
    progress
        Show progress bars (default: ``params.progress``).
    interim_root
        The interim data folder (default :data:`analysis.paths.INTERIM_DIR`).
    """
    P = params
    progress = P.progress if progress is None else progress
    interim_root = Path(interim_root) if interim_root is not None else None
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    ds = InterimDataset(interim_root or paths.INTERIM_DIR, sources=[P.source])
    if len(ds) == 0:
        raise FileNotFoundError(f"no trials of source {P.source!r} under {ds.root}: run the ingest stage first")
    index = ds.index
    data_source = str(index["data_source"].iloc[0]) if "data_source" in index.columns else "user data"
    cs = extract_cycles(ds, make_segmenter(P), tuple(P.channel), progress=progress)
    truth_of = _truth_reader(index, ds.root)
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
    names = {k: _name_clusters(scan.labels_["hac"][k], ext, manual_tr) for k in ks}
    hac = scan.labels_["hac"][chosen_k]
    pred_ext = np.array([names[chosen_k][int(c)] for c in hac[ext]])
    external = accuracy_report(manual_tr[ext], pred_ext)
    external["n_sample"] = int(ext.size)
    confusion = confusion_matrix(manual_tr[ext], pred_ext)

    terrain = cs.table[TERRAIN].to_numpy().astype(str)
    boundary = terrain_boundary(cs.table)
    errors = {"external": error_breakdown(terrain[train][ext], manual_tr[ext], pred_ext, boundary[train][ext])}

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
            errors[split] = error_breakdown(terrain[m], actual, pred, boundary[m])

    feats_all = cycle_features(X, stance_window_pct=tuple(P.stance_window_pct))
    feats = feats_all[train].reset_index(drop=True)
    spread = feature_spread(feats_all, subjects, cs.table[L.MANUAL_LABEL].to_numpy())
    anova, tukey, anova_subj, terrain_clusters = {}, {}, {}, {}
    for k in sorted({chosen_k, *P.pattern_ks}):
        if k in ks:
            groups = [names[k][int(c)] for c in scan.labels_["hac"][k]]
            anova[k], tukey[k] = kinematic_anova(feats, groups, alpha=P.alpha)
            anova_subj[k] = per_subject_anova(
                feats, groups, subjects[train], alpha=P.alpha, family=f"ch5.anova_per_subject.k{k}"
            )
            terrain_clusters[k] = terrain_counts_by_cluster(names[k], scan.labels_["hac"][k], terrain[train])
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
        anova_per_subject=anova_subj,
        feature_spread=spread,
        error_analysis=errors,
        terrain_clusters=terrain_clusters,
    )
    if P.dtw:
        t2 = time.perf_counter()
        res.dtw = compare_dtw(Xtr, manual_tr, P, chosen_k)
        timings["dtw"] = time.perf_counter() - t2
    if P.mocap_source:
        t3 = time.perf_counter()
        res.mocap = cluster_public_mocap(P, mocap_segmenter(P), interim_root=interim_root, progress=progress)
        timings["mocap"] = time.perf_counter() - t3
    timings["total"] = time.perf_counter() - t0
    return res


def compare_dtw(X: np.ndarray, manual: np.ndarray, params: ModesParams, k: int) -> dict:
    """The same clustering with DTW and with Euclidean distances on the same (sub)sample of training cycles.

    Both are scored on the same measures: R-ratio, silhouette, the K each
    criterion favours, and the agreement with the manual labels at ``k``
    (clusters matched on all cycles of the sample, which carry manual labels).
    """
    from sklearn.metrics import adjusted_rand_score

    P = params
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
