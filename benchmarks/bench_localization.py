"""Speed of Chapter 3's building blocks: region lookup, transition matching, one CNN fold.

Run with ``make bench`` (or ``python benchmarks/bench_localization.py``). Prints throughputs and the time of
one training fold at the default profile's size (3 trials of ~1 min at 60 Hz, every 3rd window); not a
pass/fail test. Targets (2-core machine, idle): lookup > 1 M points/s, matching a 1-minute trial < 10 ms,
one default CNN fold < 5 s (the default stage trains 72 folds).
"""

from __future__ import annotations

import time

import numpy as np

from analysis import params
from analysis.localization.cnn import TimeHistoryClassifier, make_windows
from analysis.localization.protocol import CLASSES
from analysis.localization.regions import RegionMap
from analysis.localization.transitions import detect_transitions, match_transitions
from analysis.synth.course import course_scene


def main() -> None:
    rng = np.random.default_rng(0)
    rm = RegionMap.from_scene(course_scene())
    n = 1_000_000
    x, y = rng.uniform(-1, 9, n), rng.uniform(-1, 6, n)
    t0 = time.perf_counter()
    rm.lookup(x, y)
    dt = time.perf_counter() - t0
    print(f"region lookup (x, y):    {n / dt / 1e6:6.2f} M points/s")
    t0 = time.perf_counter()
    rm.lookup(x, y, rng.uniform(0, 0.8, n))
    print(f"region lookup (x, y, z): {n / (time.perf_counter() - t0) / 1e6:6.2f} M points/s")

    # a 1-minute trial: ~16 transitions, a noisy estimate with flicker
    t = np.arange(3600) / 60.0
    true_lab = np.array(CLASSES)[(t // 3.75).astype(int) % 5]
    est_lab = true_lab.copy()
    flip = rng.random(t.size) < 0.01
    est_lab[flip] = "W"
    true_tr, est_tr = detect_transitions(t, true_lab), detect_transitions(t, est_lab)
    reps = 50
    t0 = time.perf_counter()
    for _ in range(reps):
        match_transitions(true_tr, est_tr, max_lag_s=1.0)
    print(
        f"transition matching:     {1000 * (time.perf_counter() - t0) / reps:6.2f} ms per 1-min trial "
        f"({len(true_tr)} true, {len(est_tr)} estimated)"
    )

    P = params.validate_section(
        "localization", params.stage_parameters("localization", profile="default")["localization"], profile="default"
    )
    c = P.cnn
    xyz = np.cumsum(rng.normal(0, 0.02, (3 * 3600, 3)), axis=0)
    w = make_windows(xyz, P.window)[:: P.train_stride]
    lab = np.array(CLASSES)[rng.integers(0, 5, len(w))]
    clf = TimeHistoryClassifier(
        CLASSES,
        window=P.window,
        channels=tuple(c.channels),
        kernel_size=c.kernel_size,
        hidden_size=c.hidden_size,
        dropout=c.dropout,
        epochs=c.epochs,
        batch_size=c.batch_size,
        learning_rate=c.learning_rate,
        seed=0,
        device=c.device,
        n_threads=P.n_threads,
    )
    TimeHistoryClassifier(CLASSES, window=P.window, epochs=1, n_threads=P.n_threads).fit(w[:256], lab[:256])  # warm-up
    t0 = time.perf_counter()
    clf.fit(w, lab)
    fit_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    clf.predict(make_windows(xyz[:3600], P.window))
    print(
        f"CNN fold (default size): fit {fit_s:5.2f} s on {len(w)} windows x {c.epochs} epochs, "
        f"predict a 1-min trial {1000 * (time.perf_counter() - t0):5.1f} ms"
    )


if __name__ == "__main__":
    main()
