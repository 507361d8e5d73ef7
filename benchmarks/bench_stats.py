"""Throughput of the statistics layer: single tests and the vectorised TOST simulation.

Run with ``make bench`` (or ``python benchmarks/bench_stats.py``). Prints tests
per second; not a pass/fail test.
"""

from __future__ import annotations

import time

import numpy as np

from analysis import methods, stats


def _rate(fn, n: int) -> float:
    fn()  # warm-up (imports)
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return n / (time.perf_counter() - t0)


def main() -> None:
    rng = np.random.default_rng(0)
    a = rng.normal(8, 1.5, 10)
    b = a - rng.normal(0.5, 2.0, 10)
    print(f"paired_ttest:  {_rate(lambda: stats.paired_ttest(a, b), 200):8.0f} tests/s")
    print(f"tost_paired:   {_rate(lambda: stats.tost_paired(a, b, -3, 3), 200):8.0f} tests/s")
    n_sim = 40_000
    t0 = time.perf_counter()
    methods.simulate_tost_paired(
        n_subjects=10,
        sd_diff=2.0,
        true_diffs=np.arange(0, 4.51, 0.25),
        n_simulations=n_sim,
        low=-3,
        high=3,
        alpha=0.05,
        seed=1,
    )
    dt = time.perf_counter() - t0
    print(f"TOST simulation (19 x {n_sim} studies, full profile): {dt:.2f} s = {19 * n_sim / dt:,.0f} studies/s")


if __name__ == "__main__":
    main()
