"""Benchmark of Chapter 5's clustering at the dissertation's size, and the cost of the DTW variant.

The dissertation clustered 6,766 right-knee cycles of 101 points. This script
builds that many cycles by resampling the ingested terrain cohort's cycles
(``data/interim/synthetic_terrain``; each copy gets a small random time warp and
noise so that no two rows are equal) or, when nothing is ingested, from three
parametric knee patterns, and times:

* the Euclidean distance matrix, Ward linkage, k-medoids (FasterPAM) for
  K = 2..10 and the silhouettes: one :class:`analysis.modes.clustering.ClusterScan`
  fit, as the chapter runs it (target: a few seconds; the full-profile chapter
  must stay well under 2 minutes without DTW);
* the DTW distance matrix (dtaidistance, C, one thread, Sakoe-Chiba window
  ``--window``) on ``--dtw-n`` cycles, extrapolated to all cycles by the number
  of pairs (DTW is quadratic in the number of cycles); ``--dtw-full`` computes
  it in full instead.

Run as ``python benchmarks/bench_modes.py [--n 6766] [--dtw-n 500] [--window 10]``.
Prints one JSON object. Not a pytest test.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # run as a script: make the project importable without installing it
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from analysis import paths  # noqa: E402
from analysis.modes.clustering import ClusterScan, distance_matrix, dtw_distance_matrix  # noqa: E402


def _base_cycles() -> tuple[np.ndarray, str]:
    """The ingested terrain cohort's knee cycles, or parametric ones when nothing is ingested."""
    try:
        from analysis import params
        from analysis.io.interim import InterimDataset
        from analysis.modes.chapter import make_segmenter
        from analysis.modes.cycles import extract_cycles

        P = params.validate_section("modes", None, profile="default")
        ds = InterimDataset(paths.INTERIM_DIR, sources=[P.source])
        cs = extract_cycles(ds, make_segmenter(P), tuple(P.channel))
        if len(cs) >= 50:
            return cs.cycles, f"{len(cs)} cycles of {P.source}, resampled"
    except (FileNotFoundError, KeyError, ValueError):
        pass
    pct = np.linspace(0, 1, 101)
    shapes = [
        10 + 50 * np.exp(-(((pct - 0.5) / 0.1) ** 2)),
        20 + 75 * np.exp(-(((pct - 0.5) / 0.12) ** 2)),
        30 + 65 * np.exp(-(((pct - 0.45) / 0.2) ** 2)),
    ]
    return np.vstack(shapes), "three parametric knee patterns"


def make_cycles(n: int, seed: int = 0) -> tuple[np.ndarray, str]:
    """``n`` distinct cycles of 101 points resampled from the base cycles with a time warp and noise."""
    base, what = _base_cycles()
    rng = np.random.default_rng(seed)
    pick = rng.integers(0, base.shape[0], n)
    grid = np.linspace(0, 1, base.shape[1])
    out = np.empty((n, base.shape[1]))
    for i, j in enumerate(pick):
        warp = np.clip(grid + rng.normal(0, 0.01) * np.sin(np.pi * grid), 0, 1)
        out[i] = np.interp(warp, grid, base[j]) + rng.normal(0, 0.5, base.shape[1])
    return out, what


class _Timer:
    """Wall and CPU seconds of a block (the machine is shared: CPU time is the steadier number)."""

    def __enter__(self):
        self.wall, self.cpu = time.perf_counter(), time.process_time()
        return self

    def __exit__(self, *exc):
        self.wall_s, self.cpu_s = time.perf_counter() - self.wall, time.process_time() - self.cpu

    def report(self) -> dict:
        return {"wall_s": round(self.wall_s, 3), "cpu_s": round(self.cpu_s, 3)}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=6766, help="cycles to cluster (the dissertation: 6766)")
    ap.add_argument("--k-max", type=int, default=10)
    ap.add_argument("--dtw-n", type=int, default=500, help="cycles for the timed DTW matrix")
    ap.add_argument("--window", type=int, default=10, help="DTW Sakoe-Chiba window (samples; 0: none)")
    ap.add_argument("--dtw-full", action="store_true", help="compute the DTW matrix of all --n cycles")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    X, what = make_cycles(args.n, args.seed)
    out: dict = {"n_cycles": args.n, "n_points": X.shape[1], "cycles_from": what}

    from scipy.cluster.hierarchy import linkage
    from scipy.spatial.distance import squareform

    with _Timer() as t:
        D = distance_matrix(X)
    out["euclidean_distance_matrix"] = t.report()
    with _Timer() as t:
        linkage(squareform(D, checks=False), method="ward")
    out["ward_linkage"] = t.report()
    with _Timer() as t:  # HAC + k-medoids + SSE + silhouettes for every K
        scan = ClusterScan(k_values=range(2, args.k_max + 1), seed=args.seed).fit(X, distances=D)
    out["cluster_scan"] = t.report()
    with _Timer() as t:
        ClusterScan(k_values=range(2, args.k_max + 1), algorithms=["kmedoids"], seed=args.seed).fit(X, distances=D)
    out["kmedoids_only_scan"] = t.report()
    out["best_k_r_ratio_hac"] = scan.best_k("r_ratio", "hac")
    del D

    window = args.window or None
    n_dtw = args.n if args.dtw_full else min(args.dtw_n, args.n)
    with _Timer() as t:
        dtw_distance_matrix(X[:n_dtw], window=window)
    dt = t.cpu_s
    pairs = n_dtw * (n_dtw - 1) / 2
    out["dtw"] = {
        "n_cycles": n_dtw,
        "window": window,
        "matrix": t.report(),
        "cpu_us_per_pair": dt / pairs * 1e6,
        "extrapolated_full_matrix_cpu_s": dt / pairs * args.n * (args.n - 1) / 2,
        "full_matrix_mib": args.n**2 * 8 / 2**20,
    }
    out["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
