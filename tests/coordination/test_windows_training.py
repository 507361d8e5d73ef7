"""Windowing, scalers, subject splits and training of the coordination model."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import torch

from analysis.coordination.model import INPUT_SETS, TARGET_CHANNELS, MinMaxScaler, load_artifact
from analysis.coordination.splits import Part, check_no_leakage, subject_split
from analysis.coordination.training import fit_coordination_model, predict_trial
from analysis.coordination.windows import WindowedTrials, sliding_windows, valid_window_starts, window_targets
from analysis.io.constants import kinematics_columns

IN = [("jLeftKnee", "Sagittal"), ("jLeftHip", "Sagittal")]


def toy_trial(n=900, phase=0.0, amp=1.0, offset=0.0, rate_hz=60.0):
    """Right knee/ankle are delayed, scaled copies of the inputs: learnable from a window."""
    t = np.arange(n) / rate_hz
    cols = kinematics_columns(["jLeftHip", "jLeftKnee", "jRightKnee", "jRightAnkle"])
    df = pd.DataFrame(0.0, index=pd.Index(t, name="time_s"), columns=cols)
    s = np.sin(2 * np.pi * 1.0 * t + phase)
    c = np.cos(2 * np.pi * 1.0 * t + phase)
    df[("jLeftKnee", "Sagittal")] = offset + amp * 30 * s
    df[("jLeftHip", "Sagittal")] = offset + amp * 20 * c
    df[("jRightKnee", "Sagittal")] = offset + amp * 30 * np.sin(2 * np.pi * t + phase + np.pi)
    df[("jRightAnkle", "Sagittal")] = offset + amp * 10 * np.cos(2 * np.pi * t + phase + np.pi / 2)
    return df


# -- windowing -----------------------------------------------------------------------------------


def test_sliding_windows_is_a_view_aligned_with_targets():
    x = np.arange(40.0).reshape(20, 2)
    w = sliding_windows(x, 5)
    assert w.shape == (16, 5, 2) and np.shares_memory(w, x) and not w.flags.writeable
    y = window_targets(x, 5)
    for i in range(16):
        np.testing.assert_array_equal(w[i], x[i : i + 5])
        assert y[i].tolist() == x[i + 4].tolist()  # the target is the window's last frame: no future frame


def test_windowed_trials_never_cross_trials_or_contain_future_frames():
    a = np.arange(10.0)[:, None]
    b = 100 + np.arange(7.0)[:, None]
    wt = WindowedTrials([a, b], [a, b], window=4)
    assert len(wt) == (10 - 3) + (7 - 3)
    xb, yb = wt.batch(np.arange(len(wt)))
    # every window is consecutive frames of one trial and its target equals its last input frame
    assert torch.all(xb[:, 1:, 0] - xb[:, :-1, 0] == 1)
    assert torch.equal(yb[:, 0], xb[:, -1, 0])
    assert float(xb.max()) < 107 and not ((xb < 100).any(dim=1) & (xb >= 100).any(dim=1)).any()


def test_windows_with_missing_frames_are_dropped():
    x = np.arange(12.0)[:, None]
    x[5] = np.nan
    y = x.copy()
    y[5] = 0.0
    starts = valid_window_starts(x, y, 3)
    assert starts.tolist() == [0, 1, 2, 6, 7, 8, 9]
    wt = WindowedTrials([x], [y], window=3, stride=2)
    assert wt.starts.tolist() == [0, 2, 7, 9]  # every 2nd valid window


def test_window_longer_than_trial_gives_no_window():
    assert sliding_windows(np.zeros((3, 2)), 5).shape == (0, 5, 2)
    with pytest.raises(ValueError, match="no complete training window"):
        fit_coordination_model([toy_trial(5)], [], input_channels=IN, window=10, epochs=1)


# -- scalers -------------------------------------------------------------------------------------


def test_scalers_come_from_training_trials_only():
    train = [toy_trial(300, amp=1.0), toy_trial(300, amp=2.0, offset=5.0)]
    val = [toy_trial(300, amp=10.0, offset=-50.0)]
    art = fit_coordination_model(
        train, val, input_channels=IN, window=3, hidden_size=4, num_layers=1, batch_size=512, epochs=1
    )
    x_train = [df.loc[:, IN].to_numpy() for df in train]
    y_train = [df.loc[:, list(TARGET_CHANNELS)].to_numpy() for df in train]
    expected_in = MinMaxScaler.from_trials(x_train)
    expected_out = MinMaxScaler.from_trials(y_train)
    np.testing.assert_allclose(art.input_scaler.minimum, expected_in.minimum)
    np.testing.assert_allclose(art.input_scaler.maximum, expected_in.maximum)
    np.testing.assert_allclose(art.target_scaler.minimum, expected_out.minimum)
    np.testing.assert_allclose(art.target_scaler.maximum, expected_out.maximum)
    # the averages, not the pooled extremes, and nothing from the validation trial
    assert art.target_scaler.minimum[0] == pytest.approx((-30 + (5 - 60)) / 2, abs=0.5)


def test_missing_input_channel_names_the_trial():
    df = toy_trial(100).drop(columns=[("jLeftHip", "Sagittal")])
    df.attrs["name"] = "C007/stairs/1"
    with pytest.raises(KeyError, match="C007/stairs/1"):
        fit_coordination_model([df], [], input_channels=IN, epochs=1)


# -- splits --------------------------------------------------------------------------------------


def cohort_index():
    rows = [(f"C{i:03d}", "corridor_walking") for i in range(1, 5)]
    rows += [(f"C{i:03d}", "stairs") for i in range(5, 11)]
    rows += [(f"C{i:03d}", a) for i in range(11, 15) for a in ("champ_edgren", "champ_illinois", "champ_ttest")]
    rows += [("U001", "treadmill")]
    return pd.DataFrame({"subject": [r[0] for r in rows], "activity": [r[1] for r in rows], "trial": "1"})


@pytest.mark.parametrize("validation", ["trial", "subject"])
@pytest.mark.parametrize("repeat", range(6))
def test_subject_split_has_no_leakage(validation, repeat):
    idx = cohort_index()
    s = subject_split(idx, repeat=repeat, validation=validation, exclude_subjects=["U001"])
    check_no_leakage(idx, s)
    subj = idx["subject"]
    train_s = {subj[p.row] for p in s.train}
    test_s = {subj[p.row] for p in s.test}
    assert train_s.isdisjoint(test_s) and "U001" not in train_s | test_s
    assert len(s.test_subjects) == 3  # one per activity group
    if validation == "subject":
        assert {subj[p.row] for p in s.val}.isdisjoint(train_s | test_s)
    else:
        # validation comes from the held-out subjects; a single trial is split in time without overlap
        assert {subj[p.row] for p in s.val} <= set(s.test_subjects)
        for v in s.val:
            for t in s.test:
                if t.row == v.row:
                    assert v.end_frac <= t.start_frac


def test_repeats_rotate_the_held_out_subject():
    idx = cohort_index()
    held = [subject_split(idx, repeat=r).test_subjects for r in range(4)]
    assert len({h[0] for h in held}) == 4  # the four corridor subjects in turn


def test_leakage_check_fails_on_a_leaky_split():
    idx = cohort_index()
    s = subject_split(idx, repeat=0)
    leaky = type(s)(s.train + (s.test[0],), s.val, s.test, s.test_subjects)
    with pytest.raises(AssertionError, match="held-out"):
        check_no_leakage(idx, leaky)


def test_validation_subject_needs_three_subjects():
    idx = cohort_index().iloc[[0, 1, 4, 5]]
    with pytest.raises(ValueError, match="no validation"):
        subject_split(idx, repeat=0, validation="subject")


def test_part_slices_by_fraction():
    df = toy_trial(100)
    assert len(Part(0, 0.0, 0.3).slice(df)) == 30 and len(Part(0, 0.3, 1.0).slice(df)) == 70


# -- training ------------------------------------------------------------------------------------


def test_tiny_model_overfits_and_beats_the_untrained_network():
    train = [toy_trial(600, phase=p) for p in (0.0, 0.7)]
    kw = dict(
        input_channels=IN,
        window=8,
        hidden_size=16,
        num_layers=1,
        learning_rate=1e-2,
        batch_size=128,
        noise_std=0.0,
        seed=0,
        eval_every=5,
    )
    untrained = fit_coordination_model(
        train, train, epochs=1, learning_rate=1e-9, **{k: v for k, v in kw.items() if k != "learning_rate"}
    )
    art = fit_coordination_model(train, train, epochs=40, **kw)
    assert art.meta["best_val_rmse_deg"] < 3.0 < untrained.meta["best_val_rmse_deg"]
    pred = predict_trial(art, train[0])
    true = train[0].loc[pred.index, list(TARGET_CHANNELS)].to_numpy()
    assert np.sqrt(np.mean((pred.to_numpy() - true) ** 2)) < 3.0


def test_best_validation_epoch_is_kept_and_training_is_deterministic(tmp_path):
    train, val = [toy_trial(300)], [toy_trial(300, phase=0.5)]
    kw = dict(input_channels=IN, window=4, hidden_size=8, num_layers=1, batch_size=64, epochs=6, eval_every=2, seed=3)
    a = fit_coordination_model(train, val, **kw)
    b = fit_coordination_model(train, val, **kw)
    hist = np.array([[h["epoch"], h["val_rmse_deg"]] for h in a.meta["history"]])
    assert hist[:, 0].tolist() == [2, 4, 6]
    steps = [h["step"] for h in a.meta["history"]]
    per_epoch = -(-a.meta["n_train_windows"] // 64)  # batches per epoch
    assert steps == [2 * per_epoch, 4 * per_epoch, 6 * per_epoch] and a.meta["steps"] == steps[-1]
    assert all(h["lr"] == pytest.approx(1e-3) for h in a.meta["history"])  # constant schedule by default
    walls = [h["wall_s"] for h in a.meta["history"]]
    assert walls == sorted(walls) and walls[-1] <= a.meta["train_seconds"]
    assert a.meta["stopped"] == "max_epochs" and a.meta["epochs_run"] == 6
    assert a.meta["best_val_rmse_deg"] == pytest.approx(hist[:, 1].min())
    assert a.meta["best_epoch"] == int(hist[hist[:, 1].argmin(), 0])
    for k in a.state_dict:
        assert torch.equal(a.state_dict[k], b.state_dict[k])
    # the training clock covers the epochs only; setup (the first optimiser imports torch._dynamo) is apart
    assert a.meta["setup_seconds"] >= 0 and a.meta["train_seconds"] > 0
    assert a.meta["windows_per_s"] == pytest.approx(a.meta["n_train_windows"] * 6 / a.meta["train_seconds"])
    assert a.meta["allocator"].startswith(("glibc mallopt", "C library default"))
    c = fit_coordination_model(train, val, **{**kw, "seed": 4})
    assert any(not torch.equal(a.state_dict[k], c.state_dict[k]) for k in a.state_dict)
    # the artefact round-trips and predicts the same
    back = load_artifact(a.save(tmp_path / "m.pt"))
    pd.testing.assert_frame_equal(predict_trial(a, val[0]), predict_trial(back, val[0]))


def test_training_stops_when_converged_by_the_reported_rule():
    from analysis.coordination.convergence import converged

    train, val = [toy_trial(300)], [toy_trial(300, phase=0.5)]
    kw = dict(input_channels=IN, window=4, hidden_size=8, num_layers=1, batch_size=64, eval_every=1, seed=3)
    kw.update(learning_rate=0.01, lr_schedule="plateau")
    a = fit_coordination_model(train, val, epochs=200, stop_when_converged=True, min_epochs=5, **kw)
    assert a.meta["stopped"] == "converged" and 5 <= a.meta["epochs_run"] < 200
    assert converged(a.meta["history"]) is True
    assert converged(a.meta["history"][:-1]) is not True  # it stopped at the first converged evaluation
    # without early stopping the same seed runs on: the first epochs are identical
    b = fit_coordination_model(train, val, epochs=a.meta["epochs_run"] + 2, **kw)
    assert [h["val_rmse_deg"] for h in b.meta["history"][: a.meta["epochs_run"]]] == [
        h["val_rmse_deg"] for h in a.meta["history"]
    ]
    assert b.meta["stopped"] == "max_epochs"


def test_plateau_schedule_lowers_the_rate_only_after_patience_without_a_new_best():
    train, val = [toy_trial(300)], [toy_trial(300, phase=0.5)]
    kw = dict(input_channels=IN, window=4, hidden_size=8, num_layers=1, batch_size=64, eval_every=1, seed=3)
    a = fit_coordination_model(
        train, val, epochs=40, learning_rate=0.05, lr_schedule="plateau", lr_factor=0.5, lr_patience=2, **kw
    )
    h = a.meta["history"]
    lrs = [r["lr"] for r in h]
    assert lrs[0] == pytest.approx(0.05) and min(lrs) < 0.05  # the rate was lowered at least once
    best, since = float("inf"), 0
    for prev, nxt in zip(h, h[1:], strict=False):
        since = 0 if prev["val_rmse_deg"] < best else since + 1
        best = min(best, prev["val_rmse_deg"])
        if nxt["lr"] != prev["lr"]:
            assert since >= 2 and nxt["lr"] == pytest.approx(prev["lr"] * 0.5)
            since = 0
    with pytest.raises(ValueError, match="lr_schedule"):
        fit_coordination_model(train, val, epochs=1, lr_schedule="cosine", **kw)


def test_prediction_is_causal():
    train = [toy_trial(300)]
    art = fit_coordination_model(
        train, [], input_channels=IN, window=5, hidden_size=4, num_layers=1, batch_size=64, epochs=1
    )
    df = toy_trial(200)
    p1 = predict_trial(art, df, eval_input_scaling="training")
    changed = df.copy()
    changed.iloc[150:, :] += 50.0  # future frames change
    p2 = predict_trial(art, changed, eval_input_scaling="training")
    assert p1.index[0] == df.index[4]  # the first prediction is at the first complete window's last frame
    pd.testing.assert_frame_equal(p1.loc[: df.index[149]], p2.loc[: df.index[149]])
    assert not p1.loc[df.index[150] :].equals(p2.loc[df.index[150] :])


def test_input_sets_match_the_dissertation():
    assert len(INPUT_SETS["full_body"]) == 60 and len(INPUT_SETS["lower_limb"]) == 18


def test_batches_equal_materialised_windows_for_column_major_frames():
    rng = np.random.default_rng(3)
    x = np.asfortranarray(rng.normal(size=(40, 5)))
    y = np.asfortranarray(rng.normal(size=(40, 2)))
    wt = WindowedTrials([x, x[:30] + 1.0], [y, y[:30]], window=4)
    idx = np.arange(len(wt))
    xb, yb = wt.batch(idx)
    frames = np.concatenate([x, x[:30] + 1.0])
    targets = np.concatenate([y, y[:30]])
    starts = wt.starts.numpy()
    expected = np.stack([frames[s : s + 4] for s in starts])
    np.testing.assert_allclose(xb.numpy(), expected, rtol=1e-6)
    np.testing.assert_allclose(yb.numpy(), targets[starts + 3], rtol=1e-6)
    assert len(wt) == (40 - 3) + (30 - 3)  # windows never straddle the two trials
