"""The time-history classifier: windows, targets, training on a separable toy problem, determinism."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from analysis.localization.cnn import TimeHistoryClassifier, make_windows, region_targets


def test_windows_end_at_each_timestep_and_repeat_the_first_sample():
    xyz = np.column_stack([np.arange(30.0), np.arange(30.0) * 10, np.zeros(30)])
    w = make_windows(xyz, 20)
    assert w.shape == (30, 20, 3) and w.dtype == np.float32
    assert w[25, -1, 0] == 25 and w[25, 0, 0] == 6  # samples 6..25
    assert (w[3, :17, 0] == 0).all() and w[3, 17:, 0].tolist() == [1, 2, 3]
    with pytest.raises(ValueError):
        make_windows(xyz[:, 0], 20)


def test_targets_look_ahead_by_the_horizon():
    tt = np.arange(10) * 0.1
    lab = np.array(["W"] * 5 + ["SA"] * 5)
    assert region_targets([0.0, 0.2, 0.35], tt, lab).tolist() == ["W", "W", "W"]
    assert region_targets([0.0, 0.2, 0.35], tt, lab, horizon_s=0.3).tolist() == ["W", "SA", "SA"]
    assert region_targets([0.9], tt, lab, horizon_s=5.0).tolist() == ["SA"]  # past the end: the last label


def toy(n=600, seed=0):
    rng = np.random.default_rng(seed)
    w = rng.normal(size=(n, 10, 3)).astype(np.float32)
    y = np.where(w[:, -1, 0] > 0, "SA", "W")
    return w, y


def small(**kw):
    return TimeHistoryClassifier(
        ("W", "R", "SA", "P", "SD"),
        window=10,
        channels=(8,),
        hidden_size=16,
        epochs=6,
        batch_size=50,
        learning_rate=0.02,
        seed=3,
        device="cpu",
        n_threads=1,
        **kw,
    )


def test_classifier_learns_a_separable_problem_and_is_deterministic():
    threads_before = torch.get_num_threads()
    w, y = toy()
    a = small().fit(w, y)
    wt, yt = toy(300, seed=1)
    pa = a.predict(wt)
    assert np.mean(pa == yt) > 0.9
    assert set(np.unique(pa)) <= {"W", "SA"}
    assert a.loss_history_[-1] < a.loss_history_[0]
    b = small().fit(w, y)
    assert np.array_equal(pa, b.predict(wt))
    assert np.allclose(a.predict_proba(wt), b.predict_proba(wt))
    assert a.predict_proba(wt).shape == (300, 5)
    assert torch.get_num_threads() == threads_before  # the process's setting is restored


def test_classifier_checks_its_inputs():
    w, y = toy(50)
    with pytest.raises(ValueError, match="not among the classes"):
        small().fit(w, np.where(y == "W", "X", y))
    with pytest.raises(ValueError, match="windows must be"):
        small().fit(w[:, :5], y)
    with pytest.raises(RuntimeError, match="fit"):
        small().predict(w)
