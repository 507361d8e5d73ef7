"""R-ratio, within-cluster SSE, the clustering scan and the DTW distance."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.modes.clustering import (
    ClusterScan,
    distance_matrix,
    dtw_distance_matrix,
    r_ratio,
    within_medoid_sse,
    within_sse,
)


def _blobs(seed=0, n=25, centres=(0.0, 4.0, 9.0), dim=8):
    rng = np.random.default_rng(seed)
    X = np.vstack([rng.normal(c, 0.3, size=(n, dim)) for c in centres])
    return X, np.repeat(np.arange(len(centres)), n)


def test_r_ratio_on_a_hand_computed_example():
    # N = 6 points on a line: {0, 1}, {10, 11}, {20, 22}
    X = np.array([[0.0], [1.0], [10.0], [11.0], [20.0], [22.0]])
    e1 = within_sse(X, np.zeros(6))  # mean 64/6; sum of squares by hand
    assert e1 == pytest.approx(sum((x - 64 / 6) ** 2 for x in (0, 1, 10, 11, 20, 22)))
    e3 = within_sse(X, np.array([0, 0, 1, 1, 2, 2]))
    assert e3 == pytest.approx(0.5 + 0.5 + 2.0)
    e2 = within_sse(X, np.array([0, 0, 0, 0, 1, 1]))
    assert e2 == pytest.approx((0 - 5.5) ** 2 + (1 - 5.5) ** 2 + (10 - 5.5) ** 2 + (11 - 5.5) ** 2 + 2.0)
    r = r_ratio({1: e1, 2: e2, 3: e3}, 6)
    assert r[2] == pytest.approx((e1 / e2 - 1) * 5)
    assert r[3] == pytest.approx((e2 / e3 - 1) * 4)
    assert set(r) == {2, 3}


def test_within_medoid_sse_uses_the_best_medoid():
    D = np.abs(np.subtract.outer([0.0, 1.0, 3.0], [0.0, 1.0, 3.0]))
    # medoid 1: 1 + 0 + 4 = 5 (medoid 0: 0 + 1 + 9 = 10)
    assert within_medoid_sse(D, np.zeros(3, dtype=int)) == pytest.approx(5.0)


def test_scan_recovers_well_separated_groups_and_prefers_their_number():
    X, truth = _blobs()
    scan = ClusterScan(k_values=range(2, 7), seed=1).fit(X)
    for alg in ("hac", "kmedoids"):
        lab = scan.labels_[alg][3]
        # each true group is exactly one cluster
        assert all(len(set(lab[truth == g])) == 1 for g in range(3)) and len(set(lab)) == 3
        assert scan.best_k("r_ratio", alg) == 3 and scan.best_k("silhouette", alg) == 3
        assert set(scan.sse_[alg]) == {1, 2, 3, 4, 5, 6}
        sse = [scan.sse_[alg][k] for k in range(1, 7)]
        assert sse[0] > sse[1] > sse[2]
    # HAC clusters are numbered from the dendrogram's left: the first leaf belongs to cluster 0
    from scipy.cluster.hierarchy import leaves_list, linkage

    np.testing.assert_allclose(scan.linkage_, linkage(X, method="ward"))  # Ward from the distance matrix
    assert scan.labels_["hac"][3][leaves_list(scan.linkage_)[0]] == 0
    # k-medoids clusters by decreasing size
    sizes = np.bincount(scan.labels_["kmedoids"][4])
    assert list(sizes) == sorted(sizes, reverse=True)


def test_scan_is_deterministic_for_a_seed():
    X, _ = _blobs(seed=3, n=15, centres=(0.0, 1.0, 2.0, 3.0))
    a = ClusterScan(k_values=range(2, 6), seed=7).fit(X)
    b = ClusterScan(k_values=range(2, 6), seed=7).fit(X)
    for k in range(2, 6):
        np.testing.assert_array_equal(a.labels_["kmedoids"][k], b.labels_["kmedoids"][k])
        assert a.silhouette_["hac"][k] == b.silhouette_["hac"][k]


def test_scan_rejects_bad_settings():
    X, _ = _blobs(n=3)
    with pytest.raises(ValueError, match="K values"):
        ClusterScan(k_values=[1, 2]).fit(X)
    with pytest.raises(ValueError, match="K values"):
        ClusterScan(k_values=[2, 9]).fit(X)
    with pytest.raises(ValueError, match="metric"):
        ClusterScan(metric="cosine").fit(X)
    with pytest.raises(ValueError, match="algorithm"):
        ClusterScan(algorithms=["dbscan"]).fit(X)


def test_dtw_forgives_a_time_shift_that_euclidean_punishes():
    t = np.linspace(0, 1, 101)
    base = 60 * np.exp(-(((t - 0.6) / 0.1) ** 2))
    shifted = 60 * np.exp(-(((t - 0.66) / 0.1) ** 2))
    other = 30 * np.exp(-(((t - 0.3) / 0.2) ** 2))
    X = np.vstack([base, shifted, other])
    D_e, D_d = distance_matrix(X, "euclidean"), dtw_distance_matrix(X, window=10)
    assert np.allclose(D_d, D_d.T) and np.all(np.diag(D_d) == 0)
    assert D_d[0, 1] < 0.3 * D_e[0, 1]
    assert D_d[0, 1] < D_d[0, 2]


def test_dtw_scan_runs_with_average_linkage():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 1, 40)
    shapes = [np.sin(2 * np.pi * t), np.cos(2 * np.pi * t) * 2, t * 3]
    X = np.vstack([s + rng.normal(0, 0.05, (10, t.size)) for s in shapes])
    scan = ClusterScan(k_values=[2, 3, 4], metric="dtw", dtw_window=5).fit(X)
    assert scan.best_k("silhouette", "hac") == 3
    assert scan.linkage_ is not None and scan.r_ratio_["kmedoids"][3] > 0
