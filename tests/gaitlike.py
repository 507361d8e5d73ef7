"""A tiny gait-like trial for tests (not a test module): knee curves with a loading and a swing peak."""

from __future__ import annotations

import numpy as np
import pandas as pd

from analysis.io import JOINTS, Trial, kinematics_columns


def knee_curve(phase: np.ndarray) -> np.ndarray:
    """Sagittal knee flexion over gait phase (0-1): ~5 deg at contact, ~18 deg loading peak, ~62 deg swing peak."""
    p = np.mod(phase, 1.0)
    return 5 + 13 * np.exp(-(((p - 0.15) / 0.06) ** 2)) + 57 * np.exp(-(((p - 0.72) / 0.11) ** 2))


def gait_trial(
    duration_s: float = 12.0,
    rate_hz: float = 60.0,
    stride_s: float = 1.1,
    seed: int = 0,
    subject: str = "S01",
    activity: str = "walk",
    trial: str = "1",
    joints=JOINTS,
) -> Trial:
    rng = np.random.default_rng(seed)
    t = np.arange(0, duration_s, 1 / rate_hz)
    phase = t / stride_s + rng.uniform()
    cols = kinematics_columns(joints)
    kin = pd.DataFrame(rng.normal(0, 0.5, (t.size, len(cols))), index=pd.Index(t, name="time_s"), columns=cols)
    if ("jRightKnee", "Sagittal") in kin.columns:
        kin[("jRightKnee", "Sagittal")] += knee_curve(phase)
    if ("jLeftKnee", "Sagittal") in kin.columns:
        kin[("jLeftKnee", "Sagittal")] += knee_curve(phase + 0.5)
    if ("jRightHip", "Sagittal") in kin.columns:
        kin[("jRightHip", "Sagittal")] += 10 + 22 * np.cos(2 * np.pi * phase)
    return Trial(
        subject,
        activity,
        trial,
        rate_hz,
        kin,
        metadata={"height_m": 1.75, "arm_span_m": 1.76},
        data_source="synthetic cohort",
    )
