"""Generation speed of the synthetic cohort: kinematics plus MVNX writing, on one core.

Target: at least 100x real time per core (a 10-minute trial in under 6 s), MVNX
writing (both variants) included. Exits non-zero below the target.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from analysis.io.mvnx import write_mvnx
from analysis.synth.generator import generate

TARGET_X_REAL_TIME = 100.0


def main() -> int:
    worst = float("inf")
    with tempfile.TemporaryDirectory() as d:
        for activity, minutes in (("corridor_walking", 10.0), ("stairs", 10.0), ("champ_illinois", 5.0)):
            t0 = time.perf_counter()
            gen = generate(activity, minutes * 60.0, seed=1)
            t1 = time.perf_counter()
            write_mvnx(gen.hd, Path(d) / "hd.mvnx")
            write_mvnx(gen.realtime, Path(d) / "rt.mvnx")
            t2 = time.perf_counter()
            x = gen.hd.duration_s / (t2 - t0)
            worst = min(worst, x)
            print(
                f"{activity:18s} {gen.hd.duration_s / 60:5.1f} min: generate {t1 - t0:5.2f} s, "
                f"write 2 x MVNX {t2 - t1:5.2f} s -> {x:6.0f}x real time on one core"
            )
    ok = worst >= TARGET_X_REAL_TIME
    print(f"slowest: {worst:.0f}x real time (target {TARGET_X_REAL_TIME:.0f}x): {'ok' if ok else 'BELOW TARGET'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
