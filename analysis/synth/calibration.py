"""Calibration targets of the synthetic cohort, and the checks against them.

The generator is calibrated to published biomechanics (see
``docs/synthetic_patterns.md``) and, at the level of whole recordings, to the
ranges of motion the dissertation reports for its own Xsens recordings
(Table 4.2: ankle about 50, 78 and 46 deg and knee about 77, 100 and 70 deg for
flat ground, stairs and CHAMP). These are facts about the recordings, not
results of the analyses; the generator is never tuned to any result.

Known deviations (measured by :func:`rom_check`, shown in ``notebooks/01_data.ipynb``):
the published single-cycle sagittal ankle range of level walking and stairs
(about 25-35 and 35-50 deg, optical motion capture) is kept, which puts the
synthetic ankle ranges below the Xsens recordings' 50 and 78 deg; and the CHAMP
tests' sprints reach the knee flexion of running (100+ deg), above the
recordings' 70 deg.

Examples
--------
>>> import pandas as pd
>>> ranges = pd.DataFrame({"activity": ["stairs", "stairs"], "joint": ["jRightKnee", "jRightAnkle"],
...                        "plane": ["Sagittal", "Sagittal"], "range_deg": [95.0, 60.0], "trial": ["1", "1"],
...                        "subject": ["C1", "C1"]})
>>> rom_check(ranges)[["group", "joint", "ratio"]].round(2).to_dict("records")
[{'group': 'stairs', 'joint': 'ankle', 'ratio': 0.77}, {'group': 'stairs', 'joint': 'knee', 'ratio': 0.95}]
"""

from __future__ import annotations

import pandas as pd

#: Ranges of motion (deg) of the dissertation's own recordings, per activity group (Table 4.2).
DISSERTATION_ROM_DEG: dict[str, dict[str, float]] = {
    "flat": {"knee": 77.0, "ankle": 50.0},
    "stairs": {"knee": 100.0, "ankle": 78.0},
    "champ": {"knee": 70.0, "ankle": 46.0},
}
#: Allowed relative deviation (the issue's +/-20 %).
ROM_TOLERANCE = 0.20

ACTIVITY_GROUPS: dict[str, str] = {
    "corridor_walking": "flat",
    "classroom_walking": "flat",
    "treadmill": "flat",
    "stairs": "stairs",
    "champ_edgren": "champ",
    "champ_illinois": "champ",
    "champ_ttest": "champ",
}
_JOINTS = {"knee": "jRightKnee", "ankle": "jRightAnkle"}


def rom_check(qc_ranges: pd.DataFrame) -> pd.DataFrame:
    """Per activity group and joint: the median over trials of the trial's sagittal range vs the recordings'.

    ``qc_ranges`` is the ingest stage's ``qc_ranges.csv`` (or any table with
    ``activity, subject, trial, joint, plane, range_deg``). CHAMP ranges are
    taken per subject over the three tests together, as one recording.
    """
    r = qc_ranges[(qc_ranges["plane"] == "Sagittal") & qc_ranges["joint"].isin(_JOINTS.values())].copy()
    r["group"] = r["activity"].map(ACTIVITY_GROUPS)
    r = r.dropna(subset=["group"])
    r["recording"] = r["subject"].astype(str) + "/" + r["trial"].astype(str)
    r.loc[r["group"] == "champ", "recording"] = r["subject"].astype(str)
    if "max_deg" in r.columns and "min_deg" in r.columns:
        per = r.groupby(["group", "joint", "recording"]).agg(mx=("max_deg", "max"), mn=("min_deg", "min"))
        per = (per["mx"] - per["mn"]).rename("range_deg").reset_index()
    else:
        per = r.groupby(["group", "joint", "recording"])["range_deg"].max().reset_index()
    rows = []
    for (group, joint), sub in per.groupby(["group", "joint"], sort=True):
        name = next(k for k, v in _JOINTS.items() if v == joint)
        target = DISSERTATION_ROM_DEG[group][name]
        rom = float(sub["range_deg"].median())
        rows.append(
            {
                "group": group,
                "joint": name,
                "n_recordings": len(sub),
                "rom_deg": rom,
                "dissertation_deg": target,
                "ratio": rom / target,
                "within_tolerance": abs(rom / target - 1) <= ROM_TOLERANCE,
            }
        )
    return pd.DataFrame(rows)
