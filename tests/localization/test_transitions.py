"""Transition detection and matching: delays, missed, spurious, simultaneous and close transitions, leads."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.localization.transitions import TRANSITION_COLUMNS, detect_transitions, match_transitions


def table(*rows) -> pd.DataFrame:
    """Transitions given as (time_s, from, to)."""
    return pd.DataFrame(
        [{"time_s": t, "from_region": a, "to_region": b, "type": f"{a}->{b}"} for t, a, b in rows],
        columns=list(TRANSITION_COLUMNS),
    )


def test_detect_reports_the_first_sample_of_the_new_label_and_aliases_types():
    t = np.arange(6) * 0.5
    out = detect_transitions(t, ["W", "SA", "SA", "P", "SD", "W"], alias={"P": "W"})
    assert out["time_s"].tolist() == [0.5, 1.5, 2.0, 2.5]
    assert out["type"].tolist() == ["W->SA", "SA->W", "W->SD", "SD->W"]
    assert out["to_region"].tolist() == ["SA", "P", "SD", "W"]  # matching keeps the raw labels
    assert detect_transitions([0.0, 1.0], ["W", "W"]).empty
    with pytest.raises(ValueError, match="strictly increasing"):
        detect_transitions([0.0, 0.0], ["W", "SA"])


def test_delayed_transition_is_matched_with_its_absolute_error():
    m = match_transitions(
        table((1.0, "W", "SA"), (3.0, "SA", "W")), table((1.08, "W", "SA"), (2.9, "SA", "W")), max_lag_s=0.5
    )
    assert m.matched["error_s"].round(6).tolist() == [0.08, 0.1]
    assert m.matched["lead_s"].round(6).tolist() == [-0.08, 0.1]
    assert (m.n_missed, m.n_spurious) == (0, 0)
    assert m.mean_error_s == pytest.approx(0.09) and m.max_error_s == pytest.approx(0.1)


def test_simultaneous_transition_has_zero_error():
    m = match_transitions(table((2.0, "W", "R")), table((2.0, "W", "R")), max_lag_s=0.5)
    assert m.matched["error_s"].tolist() == [0.0] and m.n_missed == 0 and m.n_spurious == 0


def test_missed_and_spurious_transitions_are_counted():
    true = table((1.0, "W", "SA"), (5.0, "W", "R"))
    # W->SA detected; flicker back and forth near it; the ramp never detected; W->SD that never happened
    est = table((1.1, "W", "SA"), (1.2, "SA", "W"), (1.3, "W", "SA"), (7.0, "W", "SD"))
    m = match_transitions(true, est, max_lag_s=0.5)
    assert m.matched["est_time_s"].tolist() == [1.1]
    assert m.missed["to_region"].tolist() == ["R"]
    assert sorted(m.spurious["time_s"].tolist()) == [1.2, 1.3, 7.0]


def test_only_same_regions_within_the_lag_match():
    true = table((1.0, "W", "SA"))
    assert match_transitions(true, table((1.0, "W", "SD")), max_lag_s=0.5).n_missed == 1  # wrong type
    far = match_transitions(true, table((1.6, "W", "SA")), max_lag_s=0.5)  # too late
    assert (far.n_missed, far.n_spurious, len(far.matched)) == (1, 1, 0)
    assert match_transitions(true, table((1.5, "W", "SA")), max_lag_s=0.5).n_missed == 0  # bound inclusive


def test_close_transitions_are_matched_one_to_one_minimising_the_total_error():
    true = table((1.0, "W", "SA"), (1.4, "W", "SA"))
    est = table((1.15, "W", "SA"), (1.5, "W", "SA"))
    m = match_transitions(true, est, max_lag_s=0.5)
    # greedy nearest-first would pair 1.4 with 1.5 and 1.0 with 1.15 too; both estimates used once
    assert list(zip(m.matched["true_time_s"], m.matched["est_time_s"], strict=True)) == [(1.0, 1.15), (1.4, 1.5)]
    # one estimate for two true transitions: one of them is missed
    m1 = match_transitions(true, table((1.2, "W", "SA")), max_lag_s=0.5)
    assert (len(m1.matched), m1.n_missed, m1.n_spurious) == (1, 1, 0)


def test_anticipatory_matching_expects_the_announcement_a_horizon_early():
    true = table((3.0, "W", "SA"))
    m = match_transitions(true, table((2.45, "W", "SA")), max_lag_s=0.2, lead_s=0.5)
    assert m.matched["lead_s"].round(6).tolist() == [0.55] and m.n_missed == 0
    # with no lead expected the same announcement is too early to count
    assert match_transitions(true, table((2.45, "W", "SA")), max_lag_s=0.2).n_missed == 1


def test_empty_inputs():
    m = match_transitions(table(), table((1.0, "W", "SA")), max_lag_s=0.5)
    assert m.n_spurious == 1 and np.isnan(m.mean_error_s)
    assert match_transitions(table((1.0, "W", "SA")), table(), max_lag_s=0.5).n_missed == 1
    with pytest.raises(ValueError, match="max_lag_s"):
        match_transitions(table(), table(), max_lag_s=0)
