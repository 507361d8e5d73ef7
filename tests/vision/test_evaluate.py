"""Switching rule, lead times on hand-made label sequences, accuracy and confusion."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.vision.evaluate import accuracy_summary, lead_kinds, lead_times, majority_filter

F, A, D = "flat", "stair_ascent", "stair_descent"


def test_majority_filter_removes_single_frame_flicker_and_is_causal():
    raw = [F, F, F, A, F, F, A, A, A, F, A, A]
    out = majority_filter(raw, 3)
    assert out.tolist() == [F, F, F, F, F, F, F, A, A, A, A, A]
    # causal: changing the future never changes the past
    assert majority_filter(raw[:8], 3).tolist() == out[:8].tolist()
    assert majority_filter(raw, 1).tolist() == raw
    with pytest.raises(ValueError):
        majority_filter(raw, 0)


def test_lead_times_on_a_hand_made_sequence():
    t = np.arange(40) * 0.5  # 0 .. 19.5 s
    actual = [F] * 10 + [A] * 10 + [F] * 10 + [D] * 10  # changes at 5, 10, 15 s
    pred = (
        [F] * 7 + [A] * 12 + [F] * 13 + [A] * 2 + [D] * 6
    )  # A from 3.5 s, F from 9.5 s, spurious A at 16 s, D at 17 s
    table, spurious = lead_times(t, actual, pred, max_lead_s=4.0, max_lag_s=3.0)
    assert table["to_mode"].tolist() == [A, F, D]
    np.testing.assert_allclose(table["time_s"], [5.0, 10.0, 15.0])
    np.testing.assert_allclose(table["lead_s"], [1.5, 0.5, -2.0])  # vision first, first, then 2 s late
    assert not table["missed"].any() and not table["clipped"].any()
    assert spurious == 1  # the brief switch to stair_ascent at 16 s


def test_missed_and_clipped_transitions():
    t = np.arange(30) * 1.0
    actual = [F] * 10 + [A] * 10 + [F] * 10  # changes at 10 s, 20 s
    pred = [A] * 25 + [F] * 5  # stairs predicted throughout, flat only 5 s late
    table, spurious = lead_times(t, actual, pred, max_lead_s=6.0, max_lag_s=3.0)
    first, second = table.iloc[0], table.iloc[1]
    assert first["clipped"] and first["lead_s"] == pytest.approx(6.0)  # run began before the window: lower bound
    assert first["lead_limit_s"] == pytest.approx(6.0) and second["lead_limit_s"] == pytest.approx(6.0)
    assert second["missed"] and np.isnan(second["lead_s"])  # flat came 5 s late: beyond max_lag_s
    assert spurious == 1  # the late switch matched nothing


def test_lead_window_stops_at_the_previous_transition():
    t = np.arange(20) * 1.0
    actual = [F] * 5 + [A] * 3 + [F] * 12  # changes at 5 s and 8 s
    pred = [F] * 4 + [A] * 2 + [F] * 14  # A from 4 s, F from 6 s (2 s before the kinematic change)
    table, _ = lead_times(t, actual, pred, max_lead_s=10.0, max_lag_s=2.0)
    np.testing.assert_allclose(table["lead_s"], [1.0, 2.0])
    assert table["vision_switch_s"].tolist() == [4.0, 6.0]
    np.testing.assert_allclose(table["lead_limit_s"], [10.0, 3.0])  # the second window starts at the change at 5 s
    assert lead_kinds(table).tolist() == ["measured", "measured"]


def test_lead_kinds_separate_measured_clipped_negative_and_missed_leads():
    t = np.arange(40) * 0.5
    actual = [F] * 10 + [A] * 10 + [F] * 10 + [D] * 10  # changes at 5, 10, 15 s
    pred = [A] * 19 + [F] * 11 + [F] * 4 + [D] * 6  # A throughout (clipped), F 0.5 s early, D 2 s late
    table, _ = lead_times(t, actual, pred, max_lead_s=4.0, max_lag_s=3.0)
    assert lead_kinds(table).tolist() == ["clipped", "measured", "negative"]
    assert table.loc[0, "lead_s"] == pytest.approx(table.loc[0, "lead_limit_s"]) == pytest.approx(4.0)
    none = ["door"] * 40  # never shows the new terrain: every transition is missed
    assert set(lead_kinds(lead_times(t, actual, none, max_lead_s=4.0, max_lag_s=3.0)[0])) == {"missed"}


def test_accuracy_counts_unmatched_cluster_predictions_as_wrong():
    actual = [F, F, A, D, D]
    pred = [F, "mode_3", A, D, F]
    s = accuracy_summary(actual, pred, [F, A, D])
    assert s["accuracy"] == pytest.approx(0.6)
    assert s["per_class"] == {F: 0.5, A: 1.0, D: 0.5}
    assert s["confusion"].loc[D, F] == 1 and int(s["confusion"].to_numpy().sum()) == 4
    steady = accuracy_summary(actual, pred, [F, A, D], mask=np.array([1, 0, 1, 1, 1], bool))
    assert steady["accuracy"] == pytest.approx(0.75) and steady["n_frames"] == 4
