"""The coordination cohort as a table of trials, and leave-subjects-out splits.

Activity groups (section 4.2.7): ``flat`` = corridor walking with stops, ``stairs`` =
stair ascent and descent with flat sections, ``champ`` = the three CHAMP agility tests.

A split holds out one subject per activity group (repeat ``r`` holds out the
``r``-th subject of each group, cycling), so every repeat evaluates all three
activities on unseen subjects. The test subjects' data never trains. Validation
(``validation``):

``trial``
    the dissertation's: a validation trial from the held-out subject, the others test;
    a held-out subject with a single trial in the group has it split in time (the first
    ``val_fraction`` validates, the rest tests).
``subject``
    a separate validation subject per group (the next one in the rotation), for groups
    with at least three subjects; the held-out subject's trials all test.

Examples
--------
>>> idx = pd.DataFrame({"subject": ["A", "B", "C", "D", "D"], "activity": ["corridor_walking"] * 3 + ["champ_ttest", "champ_edgren"],
...                     "trial": ["1"] * 5})
>>> s = subject_split(idx, repeat=1, validation="trial")
>>> sorted(s.test_subjects), [idx.subject[p.row] for p in s.train]
(['B', 'D'], ['A', 'C'])
>>> [(idx.activity[p.row], p.start_frac, p.end_frac) for p in s.val]
[('corridor_walking', 0.0, 0.3), ('champ_edgren', 0.0, 1.0)]
>>> s2 = subject_split(idx, repeat=0, validation="subject")
>>> sorted(s2.test_subjects), sorted(s2.val_subjects)
(['A', 'D'], ['B'])
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import pandas as pd

ACTIVITY_GROUPS: tuple[str, ...] = ("flat", "stairs", "champ")
Validation = Literal["trial", "subject"]


def activity_group(activity: str) -> str | None:
    """``flat``, ``stairs``, ``champ`` (``champ_*``), or None for activities outside the groups (e.g. treadmill).

    Examples
    --------
    >>> activity_group("champ_illinois"), activity_group("corridor_walking"), activity_group("treadmill")
    ('champ', 'flat', None)
    """
    if activity == "corridor_walking":
        return "flat"
    if activity == "stairs":
        return "stairs"
    if activity.startswith("champ"):
        return "champ"
    return None


@dataclass(frozen=True)
class Part:
    """A part of one trial: index row ``row``, frames from ``start_frac`` to ``end_frac`` of its length."""

    row: int
    start_frac: float = 0.0
    end_frac: float = 1.0

    def slice(self, df: pd.DataFrame) -> pd.DataFrame:
        n = len(df)
        out = df.iloc[int(round(self.start_frac * n)) : int(round(self.end_frac * n))]
        out.attrs = dict(df.attrs)
        return out


@dataclass(frozen=True)
class Split:
    """Training, validation and test parts of one repeat (rows of the trial table)."""

    train: tuple[Part, ...]
    val: tuple[Part, ...]
    test: tuple[Part, ...]
    test_subjects: tuple[str, ...]
    val_subjects: tuple[str, ...] = ()
    meta: dict = field(default_factory=dict)


def subject_split(
    index: pd.DataFrame,
    *,
    repeat: int,
    validation: Validation = "trial",
    val_fraction: float = 0.3,
    groups: Sequence[str] = ACTIVITY_GROUPS,
    exclude_subjects: Sequence[str] = (),
    seed: int = 0,
) -> Split:
    """Hold out one subject per activity group; see the module docstring.

    Parameters
    ----------
    index
        One row per trial with ``subject`` and ``activity`` (rows are referred to by position).
    repeat
        Which subject of each group is held out (cycles through the group's sorted subjects).
    validation
        ``trial`` or ``subject``.
    val_fraction
        Fraction of a single held-out trial used for validation (``trial`` mode).
    groups
        Activity groups used (others are left out entirely).
    exclude_subjects
        Subjects never used (e.g. the Chapter 7 treadmill subject).
    seed
        Picks the validation trial among a held-out subject's trials.

    Returns
    -------
    Split
    """
    if validation not in ("trial", "subject"):
        raise ValueError(f"validation must be 'trial' or 'subject', got {validation!r}")
    if not 0 < val_fraction < 1:
        raise ValueError(f"val_fraction must be in (0, 1), got {val_fraction}")
    idx = index.reset_index(drop=True)
    grp = idx["activity"].map(activity_group)
    use = grp.isin(list(groups)) & ~idx["subject"].isin(list(exclude_subjects))
    rng = np.random.default_rng([seed, repeat])
    train, val, test, tests, vals = [], [], [], [], []
    for g in groups:
        rows = idx.index[use & (grp == g)]
        subjects = sorted(idx.loc[rows, "subject"].unique())
        if not subjects:
            continue
        held = subjects[repeat % len(subjects)]
        tests.append(held)
        vsub = None
        if validation == "subject":
            if len(subjects) >= 3:
                vsub = subjects[(repeat + 1) % len(subjects)]
                vals.append(vsub)
        held_rows = [r for r in rows if idx.at[r, "subject"] == held]
        for r in rows:
            s = idx.at[r, "subject"]
            if s == vsub:
                val.append(Part(int(r)))
            elif s != held:
                train.append(Part(int(r)))
        if validation == "subject":
            test.extend(Part(int(r)) for r in held_rows)
        elif len(held_rows) == 1:
            val.append(Part(int(held_rows[0]), 0.0, val_fraction))
            test.append(Part(int(held_rows[0]), val_fraction, 1.0))
        else:
            v = int(rng.integers(len(held_rows)))
            val.append(Part(int(held_rows[v])))
            test.extend(Part(int(r)) for i, r in enumerate(held_rows) if i != v)
    if not train:
        raise ValueError("the split leaves no training trial (too few subjects per group)")
    if not val:
        raise ValueError(f"validation={validation!r} leaves no validation data (a group needs >= 3 subjects)")
    return Split(
        tuple(train), tuple(val), tuple(test), tuple(tests), tuple(vals), {"repeat": repeat, "validation": validation}
    )


def check_no_leakage(index: pd.DataFrame, split: Split) -> None:
    """Raise AssertionError when a test subject has a training trial (or validation subject trains)."""
    subj = index.reset_index(drop=True)["subject"]
    train_subjects = {subj[p.row] for p in split.train}
    leaked = train_subjects & (set(split.test_subjects) | set(split.val_subjects))
    if leaked:
        raise AssertionError(f"held-out subject(s) {sorted(leaked)} in the training set")
