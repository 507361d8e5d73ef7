"""Clustering knee gait cycles: HAC (Ward) and k-medoids (FasterPAM), K = 2..10, and the criteria for K.

The criteria of section 5.2.5:

* the within-cluster sum of squared distances ``e(N, K)`` (the SSE curve);
* the R-ratio, the relative reduction of within-cluster variability when a
  cluster is added, scaled by the degrees of freedom left,
  ``R(K) = (e(N, K - 1) / e(N, K) - 1) (N - K + 1)``, with ``e(N, 1)`` the
  total sum of squares (a form of Hartigan's rule; large = a big reduction,
  homogeneous clusters);
* the silhouette score (internal criterion).

With the Euclidean metric ``e`` is the sum of squared distances to the cluster
means. With dynamic time warping (the dissertation's future work) the mean is
not defined, so ``e`` is the sum of squared DTW distances to each cluster's
medoid, HAC uses average linkage (Ward's criterion assumes Euclidean
distances), and silhouettes use the DTW distances.

Examples
--------
>>> rng = np.random.default_rng(0)
>>> X = np.vstack([rng.normal(m, 0.1, size=(20, 5)) for m in (0.0, 3.0, 6.0)])
>>> scan = ClusterScan(k_values=(2, 3, 4)).fit(X)
>>> max(scan.r_ratio_["hac"], key=scan.r_ratio_["hac"].get), max(scan.silhouette_["kmedoids"],
...     key=scan.silhouette_["kmedoids"].get)
(3, 3)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from scipy.cluster.hierarchy import fcluster, leaves_list, linkage
from scipy.spatial.distance import pdist, squareform

ALGORITHMS: tuple[str, ...] = ("hac", "kmedoids")
METRICS: tuple[str, ...] = ("euclidean", "dtw")


def within_sse(X: np.ndarray, labels: np.ndarray) -> float:
    """Sum over clusters of squared Euclidean distances to the cluster mean (``e(N, K)``).

    Examples
    --------
    >>> within_sse(np.array([[0.0], [2.0], [10.0]]), np.array([0, 0, 1]))
    2.0
    """
    X = np.asarray(X, dtype=float)
    labels = np.asarray(labels)
    return float(sum(((X[labels == k] - X[labels == k].mean(axis=0)) ** 2).sum() for k in np.unique(labels)))


def within_medoid_sse(D: np.ndarray, labels: np.ndarray) -> float:
    """Sum over clusters of squared distances (from the square matrix ``D``) to the cluster's best medoid.

    Examples
    --------
    >>> D = np.abs(np.subtract.outer([0.0, 1.0, 2.0, 10.0], [0.0, 1.0, 2.0, 10.0]))
    >>> within_medoid_sse(D, np.array([0, 0, 0, 1]))
    2.0
    """
    D = np.asarray(D, dtype=float)
    labels = np.asarray(labels)
    total = 0.0
    for k in np.unique(labels):
        m = np.flatnonzero(labels == k)
        total += float((D[np.ix_(m, m)] ** 2).sum(axis=0).min())
    return total


def r_ratio(e: Mapping[int, float], n: int) -> dict[int, float]:
    """R-ratio ``(e(N, K-1) / e(N, K) - 1) (N - K + 1)`` for every K whose ``K - 1`` is also in ``e``.

    Parameters
    ----------
    e
        ``K -> e(N, K)``, including ``K = 1`` (the total sum of squares).
    n
        Number of patterns N.

    Examples
    --------
    A hand-computed case: N = 10, e(1) = 100, e(2) = 40, e(3) = 10, e(4) = 8:
    R(2) = (100/40 - 1) * 9 = 13.5, R(3) = (40/10 - 1) * 8 = 24, R(4) = (10/8 - 1) * 7 = 1.75.

    >>> r_ratio({1: 100.0, 2: 40.0, 3: 10.0, 4: 8.0}, 10)
    {2: 13.5, 3: 24.0, 4: 1.75}
    """
    out = {}
    for k in sorted(e):
        if k - 1 in e:
            out[k] = float((e[k - 1] / e[k] - 1.0) * (n - k + 1)) if e[k] > 0 else float("inf")
    return out


def dtw_distance_matrix(X: np.ndarray, *, window: int | None = None) -> np.ndarray:
    """Square matrix of DTW distances between the rows of ``X`` (dtaidistance's C implementation).

    ``window`` is the Sakoe-Chiba band in samples (``None``: unconstrained).

    Examples
    --------
    >>> X = np.array([[0.0, 1, 2, 1, 0], [0.0, 0, 1, 2, 1], [5.0, 5, 5, 5, 5]])
    >>> D = dtw_distance_matrix(X)
    >>> bool(D[0, 1] < D[0, 2]), float(D[0, 0])
    (True, 0.0)
    """
    from dtaidistance import dtw

    X = np.ascontiguousarray(X, dtype=np.double)
    kwargs = {"window": int(window)} if window else {}
    D = dtw.distance_matrix_fast(X, compact=False, parallel=False, **kwargs)
    D = np.asarray(D, dtype=float)
    D = np.where(np.isfinite(D), D, 0.0)
    D = np.maximum(D, D.T)  # dtaidistance fills only the upper triangle
    np.fill_diagonal(D, 0.0)
    return D


def distance_matrix(X: np.ndarray, metric: str = "euclidean", *, dtw_window: int | None = None) -> np.ndarray:
    """Square distance matrix of the rows of ``X`` under ``metric`` (``euclidean`` or ``dtw``)."""
    if metric == "euclidean":
        return squareform(pdist(np.asarray(X, dtype=float)))
    if metric == "dtw":
        return dtw_distance_matrix(X, window=dtw_window)
    raise ValueError(f"unknown metric {metric!r}; expected one of {METRICS}")


def relabel_by_order(labels: np.ndarray, order: np.ndarray) -> np.ndarray:
    """Renumber cluster labels 0..K-1 by first appearance along ``order`` (e.g. the dendrogram's leaves).

    Examples
    --------
    >>> relabel_by_order(np.array([5, 5, 2, 9]), np.array([3, 2, 0, 1])).tolist()
    [2, 2, 1, 0]
    """
    labels = np.asarray(labels)
    seen: dict = {}
    for i in order:
        seen.setdefault(labels[i], len(seen))
    return np.array([seen[v] for v in labels], dtype=int)


class ClusterScan:
    """Cluster one set of cycles with every algorithm at every K and compute the criteria for choosing K.

    Parameters
    ----------
    k_values
        Numbers of clusters tried (the dissertation: 2..10).
    algorithms
        Subset of ``("hac", "kmedoids")``.
    metric
        ``euclidean`` (the dissertation) or ``dtw``.
    dtw_window
        Sakoe-Chiba band in samples for DTW (``None``: unconstrained).
    kmedoids_max_iter
        FasterPAM iteration limit.
    seed
        Seed of the k-medoids random initialisation.

    Attributes
    ----------
    labels_
        ``algorithm -> K -> (n,)`` labels 0..K-1. HAC clusters are numbered from
        the left of the dendrogram, k-medoids clusters by decreasing size.
    sse_
        ``algorithm -> K -> e(N, K)`` (``K = 1`` included).
    r_ratio_, silhouette_
        ``algorithm -> K -> value``.
    linkage_
        The HAC linkage matrix (scipy format), when HAC ran.
    medoids_
        ``K -> indices`` of the k-medoids, when k-medoids ran.
    n_
        Number of cycles clustered (rows of ``X``).
    """

    def __init__(
        self,
        k_values: Sequence[int] = tuple(range(2, 11)),
        algorithms: Sequence[str] = ALGORITHMS,
        metric: str = "euclidean",
        dtw_window: int | None = None,
        kmedoids_max_iter: int = 100,
        seed: int = 0,
    ):
        self.k_values = k_values
        self.algorithms = algorithms
        self.metric = metric
        self.dtw_window = dtw_window
        self.kmedoids_max_iter = kmedoids_max_iter
        self.seed = seed

    def fit(self, X: np.ndarray, *, distances: np.ndarray | None = None) -> ClusterScan:
        """Cluster the rows of ``X``; ``distances`` (square) may be passed to reuse a matrix. Returns ``self``."""
        from sklearn.metrics import silhouette_score

        X = np.asarray(X, dtype=float)
        ks = sorted({int(k) for k in self.k_values})
        bad = [a for a in self.algorithms if a not in ALGORITHMS]
        if bad:
            raise ValueError(f"unknown algorithm(s) {bad}; expected {ALGORITHMS}")
        if self.metric not in METRICS:
            raise ValueError(f"unknown metric {self.metric!r}; expected one of {METRICS}")
        if not ks or ks[0] < 2 or ks[-1] >= X.shape[0]:
            raise ValueError(f"K values must be >= 2 and < the number of cycles ({X.shape[0]}), got {ks}")
        D = distance_matrix(X, self.metric, dtw_window=self.dtw_window) if distances is None else distances
        euclid = self.metric == "euclidean"

        def sse(labels):
            return within_sse(X, labels) if euclid else within_medoid_sse(D, labels)

        e1 = sse(np.zeros(X.shape[0], dtype=int))
        self.labels_, self.sse_, self.r_ratio_, self.silhouette_ = {}, {}, {}, {}
        self.linkage_, self.medoids_ = None, {}
        for alg in self.algorithms:
            labels = {}
            if alg == "hac":
                # Ward from the (Euclidean) distances already computed: the same tree as linkage(X, "ward")
                Z = linkage(squareform(D, checks=False), method="ward" if euclid else "average")
                self.linkage_ = Z
                leaves = leaves_list(Z)
                for k in ks:
                    labels[k] = relabel_by_order(fcluster(Z, k, criterion="maxclust"), leaves)
            else:
                import kmedoids

                D32 = D.astype(np.float32)  # FasterPAM is about 1.5x faster on float32 distances
                for k in ks:
                    res = kmedoids.fasterpam(
                        D32, k, max_iter=self.kmedoids_max_iter, init="random", random_state=self.seed, n_cpu=1
                    )
                    lab = np.asarray(res.labels, dtype=int)
                    by_size = np.argsort(-np.bincount(lab, minlength=k), kind="stable")
                    remap = np.empty(k, dtype=int)
                    remap[by_size] = np.arange(k)
                    labels[k] = remap[lab]
                    self.medoids_[k] = np.asarray(res.medoids, dtype=int)[by_size]
            self.labels_[alg] = labels
            self.sse_[alg] = {1: e1, **{k: sse(lab) for k, lab in labels.items()}}
            self.r_ratio_[alg] = {k: v for k, v in r_ratio(self.sse_[alg], X.shape[0]).items() if k in labels}
            self.silhouette_[alg] = {
                k: float(silhouette_score(D, lab, metric="precomputed")) if len(np.unique(lab)) > 1 else float("nan")
                for k, lab in labels.items()
            }
        self.n_ = int(X.shape[0])
        return self

    def best_k(self, criterion: str = "r_ratio", algorithm: str = "hac") -> int:
        """The K with the largest R-ratio (``r_ratio``) or silhouette (``silhouette``) for ``algorithm``."""
        values = {"r_ratio": self.r_ratio_, "silhouette": self.silhouette_}[criterion][algorithm]
        return int(max(values, key=lambda k: (values[k], -k)))
